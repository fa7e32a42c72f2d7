#pragma once
/// hal::SpiBus over Linux spidev (/dev/spidevB.C; uAPI linux/spi/spidev.h). open() sets mode, bits per word
/// and maximum speed and reads each back (kBadData when the controller did not take a value). transfer() is
/// one full-duplex SPI_IOC_MESSAGE(1) with chip select held for the whole buffer. spidev offers no timeout:
/// the kernel's spi_sync() completes or fails on its own (a few µs for the IMU burst); this is documented in
/// docs/drivers.md. No emulation exists in the test kernel, so the file stays small and is checked against
/// the uAPI header.
#include <cstdint>
#include <span>
#include <string>

#include "hal/buses.hpp"

namespace platform {

struct SpiDevConfig {
  std::string path = "/dev/spidev1.0";
  uint8_t mode = 0;  ///< SPI_MODE_0 (CPOL 0, CPHA 0); the ICM-20602 accepts modes 0 and 3
  uint8_t bits_per_word = 8;
  uint32_t speed_hz = 1'000'000;  ///< ICM-20602: ≤ 1 MHz for register writes, ≤ 10 MHz for data reads
};

class SpiDev final : public hal::SpiBus {
 public:
  using IoctlFn = int (*)(int fd, unsigned long request, void* arg);
  explicit SpiDev(const SpiDevConfig& config, IoctlFn ioctl_fn = nullptr);
  ~SpiDev() override;
  SpiDev(const SpiDev&) = delete;
  SpiDev& operator=(const SpiDev&) = delete;

  [[nodiscard]] hal::Status open() noexcept;
  [[nodiscard]] hal::Status transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept override;

 private:
  SpiDevConfig config_;
  IoctlFn ioctl_;
  int fd_ = -1;
};

}  // namespace platform
