#include "platform/linux/gpio_chardev.hpp"

#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "platform/linux/system_ioctl.hpp"

namespace platform {

using hal::Status;

namespace {
Status gpio_errno_status(int e) noexcept {
  if (e == ENODEV || e == ENOENT || e == ENXIO || e == ENOTTY) return Status::kNoDevice;
  if (e == EINVAL) return Status::kInvalidArgument;
  if (e == EBUSY) return Status::kNotReady;  // line held by another consumer
  return Status::kBusError;
}
}  // namespace

GpioChardev::GpioChardev(const GpioChardevConfig& config, IoctlFn ioctl_fn)
    : config_(config), ioctl_(ioctl_fn != nullptr ? ioctl_fn : &system_ioctl) {}

GpioChardev::~GpioChardev() {
  if (line_fd_ >= 0) ::close(line_fd_);
}

Status GpioChardev::open() noexcept {
  if (line_fd_ >= 0) return Status::kOk;
  const int chip = ::open(config_.chip_path.c_str(), O_RDWR | O_CLOEXEC);
  if (chip < 0) return gpio_errno_status(errno);
  gpio_v2_line_request req;
  std::memset(&req, 0, sizeof req);
  req.offsets[0] = config_.line;
  req.num_lines = 1;
  std::strncpy(req.consumer, config_.consumer.c_str(), GPIO_MAX_NAME_SIZE - 1);
  uint64_t flags = config_.output ? GPIO_V2_LINE_FLAG_OUTPUT : GPIO_V2_LINE_FLAG_INPUT;
  switch (config_.bias) {
    case GpioBias::kPullUp:
      flags |= GPIO_V2_LINE_FLAG_BIAS_PULL_UP;
      break;
    case GpioBias::kPullDown:
      flags |= GPIO_V2_LINE_FLAG_BIAS_PULL_DOWN;
      break;
    case GpioBias::kDisabled:
      flags |= GPIO_V2_LINE_FLAG_BIAS_DISABLED;
      break;
    case GpioBias::kAsIs:
      break;
  }
  req.config.flags = flags;
  if (config_.output) {
    req.config.num_attrs = 1;
    req.config.attrs[0].attr.id = GPIO_V2_LINE_ATTR_ID_OUTPUT_VALUES;
    req.config.attrs[0].attr.values = config_.initial_level ? 1 : 0;
    req.config.attrs[0].mask = 1;
  }
  const int r = ioctl_(chip, GPIO_V2_GET_LINE_IOCTL, &req);
  const int e = errno;
  ::close(chip);
  if (r < 0) return gpio_errno_status(e);
  line_fd_ = req.fd;
  return Status::kOk;
}

Status GpioChardev::read(bool& level) noexcept {
  if (line_fd_ < 0) return Status::kNotReady;
  gpio_v2_line_values v{0, 1};
  if (ioctl_(line_fd_, GPIO_V2_LINE_GET_VALUES_IOCTL, &v) < 0) return gpio_errno_status(errno);
  level = (v.bits & 1) != 0;
  return Status::kOk;
}

Status GpioChardev::write(bool level) noexcept {
  if (line_fd_ < 0) return Status::kNotReady;
  if (!config_.output) return Status::kNotSupported;
  gpio_v2_line_values v{level ? 1ull : 0ull, 1};
  if (ioctl_(line_fd_, GPIO_V2_LINE_SET_VALUES_IOCTL, &v) < 0) return gpio_errno_status(errno);
  return Status::kOk;
}

}  // namespace platform
