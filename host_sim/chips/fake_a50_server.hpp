#pragma once
/// A fake Water Linked DVL A50 on loopback: a TCP server (127.0.0.1, ephemeral port) speaking json_v3 — it
/// streams "velocity" and "position_local" reports at a rate, answers "reset_dead_reckoning" and
/// "calibrate_gyro" with a "response" line, and injects faults: dropped connections, garbage and overlong
/// lines, reports cut into tiny TCP segments. Runs its own thread; every setter is thread-safe.
/// Test/simulation only (allocates freely).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace host_sim::chips {

struct A50Velocity {
  double vx = 0.0, vy = 0.0, vz = 0.0;
  double altitude_m = 2.0;
  double fom = 0.002;
  bool valid = true;
  int status = 0;
};
struct A50Position {
  double x = 0.0, y = 0.0, z = 0.0;
  double roll_deg = 0.0, pitch_deg = 0.0, yaw_deg = 0.0;
  double std_m = 0.1;
  int status = 0;
};

class FakeA50Server {
 public:
  FakeA50Server();  ///< binds and starts listening; throws std::runtime_error when it cannot
  ~FakeA50Server();
  FakeA50Server(const FakeA50Server&) = delete;
  FakeA50Server& operator=(const FakeA50Server&) = delete;

  [[nodiscard]] uint16_t port() const noexcept { return port_; }

  /// Periodic reports (0 Hz = none); the contents are taken at each send.
  void set_rate_hz(double hz);
  void set_velocity(const A50Velocity& v);
  void set_position(const A50Position& p);
  /// Queue raw bytes to the connected client (sent in order with the reports).
  void send_raw(const std::string& bytes);
  /// Send every outgoing write in segments of at most `n` bytes (0 = whole).
  void set_chunk_bytes(std::size_t n);
  /// Close the current client connection now (the server keeps listening).
  void drop_client();
  /// Whether command responses report success.
  void set_command_success(bool ok);

  [[nodiscard]] std::vector<std::string> commands_received() const;
  [[nodiscard]] int accepted() const noexcept { return accepted_.load(); }
  [[nodiscard]] bool client_connected() const noexcept { return client_fd_.load() >= 0; }

  /// json_v3 report lines as the A50 writes them (with transducers and fields the driver does not use).
  [[nodiscard]] static std::string velocity_line(const A50Velocity& v, int64_t time_of_validity_us);
  [[nodiscard]] static std::string position_line(const A50Position& p, double ts_s);

 private:
  void run();
  void send_all(int fd, const std::string& bytes);

  int listen_fd_ = -1;
  uint16_t port_ = 0;
  std::atomic<int> client_fd_{-1};
  std::atomic<bool> stop_{false};
  std::atomic<int> accepted_{0};
  mutable std::mutex mu_;
  double rate_hz_ = 0.0;
  A50Velocity velocity_;
  A50Position position_;
  std::string outbox_;
  std::size_t chunk_ = 0;
  bool drop_ = false;
  bool success_ = true;
  std::vector<std::string> commands_;
  std::thread thread_;
};

}  // namespace host_sim::chips
