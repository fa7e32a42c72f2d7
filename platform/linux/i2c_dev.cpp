#include "platform/linux/i2c_dev.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "platform/linux/system_ioctl.hpp"

namespace platform {

using hal::Status;

Status i2c_errno_status(int err) noexcept {
  switch (err) {
    case ENXIO:
    case EREMOTEIO:
      return Status::kNack;
    case ETIMEDOUT:
      return Status::kTimeout;
    case ENODEV:
    case ENOENT:
      return Status::kNoDevice;
    case EOPNOTSUPP:
      return Status::kNotSupported;
    case EINVAL:
      return Status::kInvalidArgument;
    default:
      return Status::kBusError;  // EIO, EAGAIN (arbitration lost), EPROTO, ...
  }
}

I2cDev::I2cDev(const I2cDevConfig& config, IoctlFn ioctl_fn)
    : config_(config), ioctl_(ioctl_fn != nullptr ? ioctl_fn : &system_ioctl) {}

I2cDev::~I2cDev() {
  if (fd_ >= 0) ::close(fd_);
}

Status I2cDev::open() noexcept {
  if (fd_ >= 0) return Status::kOk;
  fd_ = ::open(config_.path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0)
    return errno == ENOENT || errno == ENODEV || errno == ENXIO ? Status::kNoDevice : Status::kBusError;
  unsigned long funcs = 0;
  if (ioctl_(fd_, I2C_FUNCS, &funcs) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    return e == ENOTTY ? Status::kNoDevice : i2c_errno_status(e);  // ENOTTY: not an i2c-dev node
  }
  funcs_ = funcs;
  use_rdwr_ = (funcs_ & I2C_FUNC_I2C) != 0 && !config_.force_smbus;
  if (!use_rdwr_ && (funcs_ & I2C_FUNC_SMBUS_BYTE_DATA) != I2C_FUNC_SMBUS_BYTE_DATA)
    return Status::kNotSupported;
  // Adapter-level timeout and retries. Not every bus driver honours them; failure is not fatal.
  const unsigned long ticks = static_cast<unsigned long>((config_.timeout_ms + 9) / 10);
  (void)ioctl_(fd_, I2C_TIMEOUT, reinterpret_cast<void*>(ticks));
  (void)ioctl_(fd_, I2C_RETRIES, reinterpret_cast<void*>(static_cast<unsigned long>(0)));
  return Status::kOk;
}

Status I2cDev::write_read(uint8_t address, std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (fd_ < 0) return Status::kNotReady;
  if (address > 0x7F || (tx.empty() && rx.empty())) return Status::kInvalidArgument;
  Status s = Status::kOk;
  for (int attempt = 0; attempt <= config_.retries; ++attempt) {
    s = once(address, tx, rx);
    if (s != Status::kNack && s != Status::kTimeout && s != Status::kBusError) return s;
    if (attempt < config_.retries) ++retried_;
  }
  return s;
}

Status I2cDev::once(uint8_t address, std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (!use_rdwr_) return smbus(address, tx, rx);
  i2c_msg msgs[2]{};
  uint32_t n = 0;
  if (!tx.empty()) {
    msgs[n].addr = address;
    msgs[n].flags = 0;
    msgs[n].len = static_cast<uint16_t>(tx.size());
    msgs[n].buf = const_cast<uint8_t*>(tx.data());  // the kernel only reads a write message's buffer
    ++n;
  }
  if (!rx.empty()) {
    msgs[n].addr = address;
    msgs[n].flags = I2C_M_RD;
    msgs[n].len = static_cast<uint16_t>(rx.size());
    msgs[n].buf = rx.data();
    ++n;
  }
  i2c_rdwr_ioctl_data data{msgs, n};
  if (ioctl_(fd_, I2C_RDWR, &data) < 0) return i2c_errno_status(errno);
  return Status::kOk;
}

Status I2cDev::smbus(uint8_t address, std::span<const uint8_t> tx, std::span<uint8_t> rx) noexcept {
  if (slave_address_ != address) {
    if (ioctl_(fd_, I2C_SLAVE, reinterpret_cast<void*>(static_cast<unsigned long>(address))) < 0) {
      return i2c_errno_status(errno);
    }
    slave_address_ = address;
  }
  i2c_smbus_data data{};
  i2c_smbus_ioctl_data args{};
  args.data = &data;
  unsigned long need = 0;
  if (tx.size() == 1 && rx.empty()) {
    args = {I2C_SMBUS_WRITE, tx[0], I2C_SMBUS_BYTE, nullptr};
    need = I2C_FUNC_SMBUS_WRITE_BYTE;
  } else if (tx.size() == 2 && rx.empty()) {
    data.byte = tx[1];
    args = {I2C_SMBUS_WRITE, tx[0], I2C_SMBUS_BYTE_DATA, &data};
    need = I2C_FUNC_SMBUS_WRITE_BYTE_DATA;
  } else if (tx.size() >= 3 && tx.size() <= 1 + I2C_SMBUS_BLOCK_MAX && rx.empty()) {
    data.block[0] = static_cast<uint8_t>(tx.size() - 1);
    std::memcpy(&data.block[1], tx.data() + 1, tx.size() - 1);
    args = {I2C_SMBUS_WRITE, tx[0], I2C_SMBUS_I2C_BLOCK_DATA, &data};
    need = I2C_FUNC_SMBUS_WRITE_I2C_BLOCK;
  } else if (tx.empty() && rx.size() == 1) {
    args = {I2C_SMBUS_READ, 0, I2C_SMBUS_BYTE, &data};
    need = I2C_FUNC_SMBUS_READ_BYTE;
  } else if (tx.size() == 1 && rx.size() == 1) {
    args = {I2C_SMBUS_READ, tx[0], I2C_SMBUS_BYTE_DATA, &data};
    need = I2C_FUNC_SMBUS_READ_BYTE_DATA;
  } else if (tx.size() == 1 && rx.size() >= 2 && rx.size() <= I2C_SMBUS_BLOCK_MAX) {
    data.block[0] = static_cast<uint8_t>(rx.size());
    args = {I2C_SMBUS_READ, tx[0], I2C_SMBUS_I2C_BLOCK_DATA, &data};
    need = I2C_FUNC_SMBUS_READ_I2C_BLOCK;
  } else {
    return Status::kNotSupported;
  }
  if ((funcs_ & need) != need) return Status::kNotSupported;
  if (ioctl_(fd_, I2C_SMBUS, &args) < 0) return i2c_errno_status(errno);
  if (args.read_write == I2C_SMBUS_READ) {
    if (args.size == I2C_SMBUS_I2C_BLOCK_DATA) {
      if (data.block[0] < rx.size()) return Status::kBadData;  // short block
      std::memcpy(rx.data(), &data.block[1], rx.size());
    } else {
      rx[0] = data.byte;
    }
  }
  return Status::kOk;
}

}  // namespace platform
