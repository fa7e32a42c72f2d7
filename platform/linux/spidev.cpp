#include "platform/linux/spidev.hpp"

#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "platform/linux/system_ioctl.hpp"

namespace platform {

using hal::Status;

namespace {
Status spi_errno_status(int e) noexcept {
  if (e == ENODEV || e == ENOENT || e == ENXIO) return Status::kNoDevice;
  if (e == ETIMEDOUT) return Status::kTimeout;
  if (e == EINVAL) return Status::kInvalidArgument;
  return Status::kBusError;
}
}  // namespace

SpiDev::SpiDev(const SpiDevConfig& config, IoctlFn ioctl_fn)
    : config_(config), ioctl_(ioctl_fn != nullptr ? ioctl_fn : &system_ioctl) {}

SpiDev::~SpiDev() {
  if (fd_ >= 0) ::close(fd_);
}

Status SpiDev::open() noexcept {
  if (fd_ >= 0) return Status::kOk;
  fd_ = ::open(config_.path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) return spi_errno_status(errno);
  uint8_t mode = config_.mode, bits = config_.bits_per_word;
  uint32_t speed = config_.speed_hz;
  Status s = Status::kOk;
  if (ioctl_(fd_, SPI_IOC_WR_MODE, &mode) < 0 || ioctl_(fd_, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0 ||
      ioctl_(fd_, SPI_IOC_WR_MAX_SPEED_HZ, &speed) < 0) {
    s = errno == ENOTTY ? Status::kNoDevice : spi_errno_status(errno);
  } else {
    uint8_t mode_rb = 0, bits_rb = 0;
    uint32_t speed_rb = 0;
    if (ioctl_(fd_, SPI_IOC_RD_MODE, &mode_rb) < 0 || ioctl_(fd_, SPI_IOC_RD_BITS_PER_WORD, &bits_rb) < 0 ||
        ioctl_(fd_, SPI_IOC_RD_MAX_SPEED_HZ, &speed_rb) < 0) {
      s = spi_errno_status(errno);
    } else if (mode_rb != config_.mode || bits_rb != config_.bits_per_word || speed_rb != config_.speed_hz) {
      s = Status::kBadData;
    }
  }
  if (s != Status::kOk) {
    ::close(fd_);
    fd_ = -1;
  }
  return s;
}

Status SpiDev::transfer(std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (fd_ < 0) return Status::kNotReady;
  if (tx.size() != rx.size() || tx.empty() || tx.size() > 4096) return Status::kInvalidArgument;
  spi_ioc_transfer t;
  std::memset(&t, 0, sizeof t);
  t.tx_buf = reinterpret_cast<uintptr_t>(tx.data());
  t.rx_buf = reinterpret_cast<uintptr_t>(rx.data());
  t.len = static_cast<uint32_t>(tx.size());
  t.speed_hz = config_.speed_hz;
  t.bits_per_word = config_.bits_per_word;
  const int r = ioctl_(fd_, SPI_IOC_MESSAGE(1), &t);
  if (r < 0) return spi_errno_status(errno);
  return static_cast<std::size_t>(r) == tx.size() ? Status::kOk : Status::kBusError;
}

}  // namespace platform
