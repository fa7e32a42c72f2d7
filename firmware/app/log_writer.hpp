#pragma once
/// rov-sim's log.csv, streamed to disk while the mission flies (docs/README "How outputs report failure"): a
/// bounded queue between the loop thread and a writer thread, so memory does not grow with the mission's
/// length. In simulated time a full queue makes the loop wait (nothing is lost); in real time the loop never
/// waits and a record that finds the queue full is dropped and counted.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "firmware/loop/log_ring.hpp"

namespace firmware {

/// The CSV header and one row (one definition of the log's columns). Returns the row's length.
extern const char* const kLogCsvHeader;
std::size_t format_log_row(const LogRecord& r, const control::Vec6& nu_true, char* buf,
                           std::size_t cap) noexcept;

class LogWriter {
 public:
  /// Opens path and writes the header; throws OutputError naming the path and the reason.
  LogWriter(const std::string& path, bool realtime, std::size_t capacity = 4096);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Loop thread, after each step's records are popped.
  void push(const LogRecord& r, const control::Vec6& nu_true);
  /// Drains the queue, closes the file; throws OutputError when any write failed (a full disk).
  void finish();

  [[nodiscard]] uint64_t written() const noexcept { return written_; }
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  struct Item {
    LogRecord r;
    control::Vec6 nu_true;
  };
  void run();

  std::string path_;
  bool realtime_;
  std::size_t capacity_;
  std::FILE* file_ = nullptr;
  std::mutex m_;
  std::condition_variable not_empty_, not_full_;
  std::deque<Item> queue_;
  bool done_ = false, finished_ = false;
  int error_ = 0;  ///< errno of the first failed write
  uint64_t written_ = 0, dropped_ = 0;
  std::thread thread_;
};

}  // namespace firmware
