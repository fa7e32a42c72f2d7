#pragma once
/// hal::I2cBus over Linux i2c-dev (/dev/i2c-N; uAPI linux/i2c-dev.h and linux/i2c.h). Adapters that report
/// I2C_FUNC_I2C get plain I²C: one I2C_RDWR ioctl per transaction, write then read with a repeated start.
/// SMBus-only adapters (i2c-stub, some PMIC buses) get the SMBus ioctl that matches the transaction's shape:
///   tx=1,rx=0 WRITE_BYTE · tx=2,rx=0 WRITE_BYTE_DATA · tx=3..33,rx=0 WRITE_I2C_BLOCK_DATA ·
///   tx=0,rx=1 READ_BYTE · tx=1,rx=1 READ_BYTE_DATA · tx=1,rx=2..32 READ_I2C_BLOCK_DATA;
/// anything else, or a shape whose I2C_FUNC_SMBUS_* bit is missing, is kNotSupported.
/// Per-transfer timeout: I2C_TIMEOUT (10 ms units) and adapter-level I2C_RETRIES; on top,
/// NACK/timeout/arbitration loss are retried `retries` times. errno maps to hal::Status (ENXIO/EREMOTEIO →
/// kNack, ETIMEDOUT → kTimeout).
#include <cstdint>
#include <span>
#include <string>

#include "hal/buses.hpp"

namespace platform {

struct I2cDevConfig {
  std::string path = "/dev/i2c-1";
  int retries = 2;
  int timeout_ms = 20;
  bool force_smbus = false;  ///< take the SMBus path even on a full I²C adapter (tests)
};

class I2cDev final : public hal::I2cBus {
 public:
  /// Kernel entry point; tests substitute an emulated adapter.
  using IoctlFn = int (*)(int fd, unsigned long request, void* arg);

  explicit I2cDev(const I2cDevConfig& config, IoctlFn ioctl_fn = nullptr);
  ~I2cDev() override;
  I2cDev(const I2cDev&) = delete;
  I2cDev& operator=(const I2cDev&) = delete;

  /// Opens the device and reads I2C_FUNCS (kNoDevice when the node is missing, kNotSupported when the adapter
  /// offers neither I²C nor byte-data SMBus).
  [[nodiscard]] hal::Status open() noexcept;
  [[nodiscard]] hal::Status write_read(uint8_t address, std::span<const uint8_t> tx,
                                       std::span<uint8_t> rx) noexcept override;

  [[nodiscard]] unsigned long functionality() const noexcept { return funcs_; }
  [[nodiscard]] bool uses_rdwr() const noexcept { return use_rdwr_; }
  [[nodiscard]] uint32_t retried() const noexcept { return retried_; }

 private:
  [[nodiscard]] hal::Status once(uint8_t address, std::span<const uint8_t> tx,
                                 std::span<uint8_t> rx) noexcept;
  [[nodiscard]] hal::Status smbus(uint8_t address, std::span<const uint8_t> tx,
                                  std::span<uint8_t> rx) noexcept;

  I2cDevConfig config_;
  IoctlFn ioctl_;
  int fd_ = -1;
  unsigned long funcs_ = 0;
  bool use_rdwr_ = false;
  int slave_address_ = -1;
  uint32_t retried_ = 0;
};

/// errno after a failed i2c-dev ioctl → Status.
[[nodiscard]] hal::Status i2c_errno_status(int err) noexcept;

}  // namespace platform
