#include "firmware/app/log_writer.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "firmware/app/sim_runner.hpp"
#include "platform/linux/rt_setup.hpp"

namespace firmware {

const char* const kLogCsvHeader =
    "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,x_d,y_d,z_d,phi_d,theta_d,psi_d,tau_1,tau_2,tau_3,tau_4,tau_5,tau_6,"
    "u_1,u_2,u_3,u_4,u_5,u_6,u_7,u_8,mode,step_us,est_x,est_y,est_z,est_phi,est_theta,est_psi,est_u,est_v,"
    "est_w,est_p,est_q,est_r,saturated\n";

std::size_t format_log_row(const LogRecord& r, const control::Vec6& nu_true, char* buf,
                           std::size_t cap) noexcept {
  std::size_t n = 0;
  const auto put = [&](double v) {
    if (n < cap) {
      const int k = std::snprintf(buf + n, cap - n, "%.6g,", v);
      if (k > 0) n += static_cast<std::size_t>(k);
    }
  };
  put(r.t_s);
  for (int i = 0; i < 6; ++i) put(r.eta_true(i));
  for (int i = 0; i < 6; ++i) put(nu_true(i));
  for (int i = 0; i < 6; ++i) put(r.eta_d(i));
  for (int i = 0; i < 6; ++i) put(r.tau(i));
  for (int i = 0; i < 8; ++i) put(r.u(i));
  if (n < cap) {
    const int k = std::snprintf(buf + n, cap - n, "%s,", to_string(static_cast<Mode>(r.mode)));
    if (k > 0) n += static_cast<std::size_t>(k);
  }
  put(r.step_us);
  for (int i = 0; i < 6; ++i) put(r.eta(i));
  for (int i = 0; i < 6; ++i) put(r.nu(i));
  if (n < cap) {
    const int k = std::snprintf(buf + n, cap - n, "%d\n", r.saturated ? 1 : 0);
    if (k > 0) n += static_cast<std::size_t>(k);
  }
  return n < cap ? n : cap;
}

LogWriter::LogWriter(const std::string& path, bool realtime, std::size_t capacity)
    : path_(path), realtime_(realtime), capacity_(capacity == 0 ? 1 : capacity) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw OutputError("cannot write " + path + " (" + std::strerror(errno) + ")");
  if (std::fputs(kLogCsvHeader, file_) < 0) error_ = errno;
  thread_ = std::thread([this] { run(); });
}

LogWriter::~LogWriter() {
  {
    std::lock_guard<std::mutex> l(m_);
    done_ = true;
  }
  not_empty_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (file_ != nullptr) std::fclose(file_);
}

void LogWriter::push(const LogRecord& r, const control::Vec6& nu_true) {
  std::unique_lock<std::mutex> l(m_);
  if (queue_.size() >= capacity_) {
    if (realtime_) {
      ++dropped_;
      return;
    }
    not_full_.wait(l, [this] { return queue_.size() < capacity_ || done_; });
  }
  queue_.push_back(Item{r, nu_true});
  l.unlock();
  not_empty_.notify_one();
}

void LogWriter::run() {
  (void)platform::linux_os::run_as_background_thread("rov-csvlog");
  char row[1024];
  for (;;) {
    std::unique_lock<std::mutex> l(m_);
    not_empty_.wait(l, [this] { return !queue_.empty() || done_; });
    if (queue_.empty() && done_) return;
    const Item it = queue_.front();
    queue_.pop_front();
    l.unlock();
    not_full_.notify_one();
    const std::size_t n = format_log_row(it.r, it.nu_true, row, sizeof row);
    if (std::fwrite(row, 1, n, file_) != n && error_ == 0) error_ = errno;
    ++written_;
  }
}

void LogWriter::finish() {
  if (finished_) return;
  finished_ = true;
  {
    std::lock_guard<std::mutex> l(m_);
    done_ = true;
  }
  not_empty_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (std::fflush(file_) != 0 && error_ == 0) error_ = errno;
  if (std::fclose(file_) != 0 && error_ == 0) error_ = errno;
  file_ = nullptr;
  if (error_ != 0) throw OutputError("cannot write " + path_ + " (" + std::strerror(error_) + ")");
}

}  // namespace firmware
