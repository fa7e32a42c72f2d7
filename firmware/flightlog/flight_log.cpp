#include "firmware/flightlog/flight_log.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "firmware/configio/toml_doc.hpp"
#include "platform/linux/rt_setup.hpp"

namespace firmware::flightlog {

namespace fs = std::filesystem;

namespace {
constexpr std::size_t kBlockTargetBytes = 32 * 1024;
constexpr uint64_t kMinFileBytes = 64 * 1024;
/// The writer polls (the loop never signals it: a wake-up call is a syscall on the loop thread). 20 ms: 50
/// wake-ups a second; a 100 Hz loop fills about 11 of the queue's 8192 slots meanwhile.
constexpr auto kIdleSleep = std::chrono::milliseconds(20);

void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

long session_of(const std::string& name) {
  return log_session_of(name);
}

std::vector<fs::path> logs_in(const std::string& dir) {
  std::vector<fs::path> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec) && session_of(e.path().filename().string()) >= 0) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}
}  // namespace

void check_options(const FlightLogOptions& o, const std::string& what) {
  if (o.dir.empty()) throw config::ConfigError(what + " = \"\": name a folder");
  std::error_code ec;
  if (fs::exists(o.dir, ec) && !fs::is_directory(o.dir, ec))
    throw config::ConfigError(what + " = \"" + o.dir + "\": not a folder");
  fs::create_directories(o.dir, ec);
  if (ec || !fs::is_directory(o.dir, ec))
    throw config::ConfigError(what + " = \"" + o.dir + "\": cannot create the folder (" + ec.message() + ")");
  if (::access(o.dir.c_str(), W_OK | X_OK) != 0)
    throw config::ConfigError(what + " = \"" + o.dir + "\": cannot write there (" + std::strerror(errno) +
                              ")");
  if (o.max_file_bytes < kMinFileBytes)
    throw config::ConfigError(what + "-file-mb: " + std::to_string(o.max_file_bytes) +
                              " bytes: must be at least 64 KiB");
  if (o.max_total_bytes < o.max_file_bytes)
    throw config::ConfigError(what + "-total-mb: " + std::to_string(o.max_total_bytes) +
                              " bytes: must be at least the file size cap (" +
                              std::to_string(o.max_file_bytes) + " bytes)");
  if (!(o.flush_interval_s > 0.0 && o.flush_interval_s <= 60.0))
    throw config::ConfigError(what + ": flush interval " + std::to_string(o.flush_interval_s) +
                              " s: must be in (0, 60]");
}

FlightLogOptions options_from_cli(const std::string& dir, double file_mib, double total_mib) {
  if (!(file_mib >= 0.0625 && file_mib <= 4096.0))
    throw config::ConfigError("--log-file-mb = " + std::to_string(file_mib) + ": must be in 0.0625…4096");
  if (!(total_mib >= file_mib && total_mib <= 1048576.0))
    throw config::ConfigError("--log-total-mb = " + std::to_string(total_mib) +
                              ": must be at least --log-file-mb (" + std::to_string(file_mib) +
                              ") and at most 1048576");
  FlightLogOptions o;
  o.dir = dir;
  o.max_file_bytes = static_cast<uint64_t>(file_mib * 1048576.0);
  o.max_total_bytes = static_cast<uint64_t>(total_mib * 1048576.0);
  check_options(o, "--log");
  return o;
}

FlightLog::FlightLog(const FlightLogOptions& o, const Meta& meta)
    : opt_(o), queue_(o.queue_records, o.wait_when_full) {
  check_options(o, "--log");
  long highest = 0;
  for (const fs::path& p : logs_in(o.dir)) highest = std::max(highest, session_of(p.filename().string()));
  session_ = static_cast<unsigned>(highest + 1);
  Meta m = meta;
  m.emplace_back("session", std::to_string(session_));
  header_ = header_text(m);
  block_.reserve(kBlockTargetBytes + kMaxRecordBytes + 16);
  open_next();
  if (file_ == nullptr) throw std::runtime_error(error_);
  thread_ = std::thread([this] { run(); });
}

FlightLog::~FlightLog() {
  (void)close();
}

void FlightLog::fail(const std::string& what) {
  std::lock_guard<std::mutex> l(m_);
  if (error_.empty()) error_ = what;
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

void FlightLog::open_next() {
  const uint32_t part = stats_.files;
  char name[32];
  std::snprintf(name, sizeof name, "log-%06u-%03u%s", session_ % 1000000u, part % 1000u, kFileSuffix);
  const std::string path = (fs::path(opt_.dir) / name).string();
  if (file_ != nullptr) {
    if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0)
      return fail("cannot write " + files_.back() + " (" + std::strerror(errno) + ")");
    std::fclose(file_);
    file_ = nullptr;
  }
  std::FILE* f = std::fopen(path.c_str(), "wbx");
  if (f == nullptr) return fail("cannot create " + path + " (" + std::strerror(errno) + ")");
  std::vector<uint8_t> h(kFileMagic.begin(), kFileMagic.end());
  put_u32(h, static_cast<uint32_t>(header_.size()));
  h.insert(h.end(), header_.begin(), header_.end());
  put_u32(h, crc32(reinterpret_cast<const uint8_t*>(header_.data()), header_.size()));
  {
    std::lock_guard<std::mutex> l(m_);
    file_ = f;
    files_.push_back(path);
    ++stats_.files;
  }
  if (std::fwrite(h.data(), 1, h.size(), f) != h.size())
    return fail("cannot write " + path + " (" + std::strerror(errno) + ")");
  file_bytes_ = h.size();
  {
    std::lock_guard<std::mutex> l(m_);
    stats_.bytes_written += h.size();
  }
  enforce_total_cap();
}

void FlightLog::enforce_total_cap() {
  // Room for the current file to grow to its cap: the other logs get what remains, the oldest go first.
  const std::string current = files_.empty() ? "" : files_.back();
  std::error_code ec;
  uint64_t others = 0;
  std::vector<fs::path> logs = logs_in(opt_.dir);
  for (const fs::path& p : logs)
    if (p.string() != current) others += fs::file_size(p, ec);
  for (const fs::path& p : logs) {
    if (others + opt_.max_file_bytes <= opt_.max_total_bytes) break;
    if (p.string() == current) continue;
    const uint64_t sz = fs::file_size(p, ec);
    if (fs::remove(p, ec)) {
      others -= std::min(others, sz);
      std::lock_guard<std::mutex> l(m_);
      ++stats_.files_deleted;
    }
  }
}

void FlightLog::append_stats(double t_s) {
  LogStatsRecord s{};
  s.t_s = t_s;
  s.records_pushed = queue_.pushed();
  s.records_dropped = queue_.dropped();
  s.bytes_written = file_bytes_;
  s.file_index = stats_.files == 0 ? 0 : stats_.files - 1;
  s.writer_cpu_s = static_cast<float>(thread_cpu_s());
  block_.push_back(static_cast<uint8_t>(RecordType::kLogStats));
  const auto* p = reinterpret_cast<const uint8_t*>(&s);
  block_.insert(block_.end(), p, p + sizeof s);
}

void FlightLog::write_block(bool sync) {
  if (file_ != nullptr && !block_.empty()) {
    const uint64_t need = 12 + block_.size();
    if (file_bytes_ + need > opt_.max_file_bytes && file_bytes_ > header_.size() + 16) open_next();
  }
  if (file_ != nullptr && !block_.empty()) {
    std::vector<uint8_t> h;
    put_u32(h, kBlockMagic);
    put_u32(h, static_cast<uint32_t>(block_.size()));
    put_u32(h, crc32(block_.data(), block_.size()));
    if (std::fwrite(h.data(), 1, h.size(), file_) != h.size() ||
        std::fwrite(block_.data(), 1, block_.size(), file_) != block_.size())
      return fail("cannot write " + files_.back() + " (" + std::strerror(errno) + ")");
    file_bytes_ += h.size() + block_.size();
    std::lock_guard<std::mutex> l(m_);
    stats_.bytes_written += h.size() + block_.size();
  }
  block_.clear();
  if (file_ == nullptr) return;
  if (std::fflush(file_) != 0)
    return fail("cannot write " + files_.back() + " (" + std::strerror(errno) + ")");
  if (sync && ::fdatasync(fileno(file_)) != 0)
    return fail("cannot sync " + files_.back() + " (" + std::strerror(errno) + ")");
}

void FlightLog::run() {
  (void)platform::linux_os::run_as_background_thread("rov-flightlog");
  using Clock = std::chrono::steady_clock;
  const auto interval =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.flush_interval_s));
  auto last_flush = Clock::now();
  uint64_t written = 0;
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    bool got = false;
    while (const Slot* s = queue_.front()) {
      block_.push_back(s->type);
      block_.insert(block_.end(), s->bytes, s->bytes + s->size);
      std::memcpy(&last_t_s_, s->bytes, sizeof last_t_s_);
      queue_.release();
      got = true;
      ++written;
      if (block_.size() >= kBlockTargetBytes) write_block(false);
    }
    const bool sync = queue_.take_flush_request();
    const auto now = Clock::now();
    if (sync || stopping || now - last_flush >= interval) {
      append_stats(last_t_s_);
      write_block(sync || stopping);
      last_flush = now;
      std::lock_guard<std::mutex> l(m_);
      stats_.records_written = written;
      stats_.records_dropped = queue_.dropped();
      stats_.writer_cpu_s = thread_cpu_s();
    }
    if (stopping) break;
    if (!got) std::this_thread::sleep_for(kIdleSleep);
  }
}

std::string FlightLog::close() {
  if (closed_) return error_;
  closed_ = true;
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  queue_.close();
  std::lock_guard<std::mutex> l(m_);
  if (file_ != nullptr) {
    if (std::fclose(file_) != 0 && error_.empty())
      error_ = "cannot write " + files_.back() + " (" + std::strerror(errno) + ")";
    file_ = nullptr;
  }
  return error_;
}

FlightLog::Stats FlightLog::stats() const {
  std::lock_guard<std::mutex> l(m_);
  return stats_;
}

std::vector<std::string> FlightLog::files() const {
  std::lock_guard<std::mutex> l(m_);
  return files_;
}

}  // namespace firmware::flightlog
