#pragma once
/// hal::GpioLine over the GPIO character device, uAPI v2 (linux/gpio.h: GPIO_V2_GET_LINE_IOCTL, line values
/// ioctls); no sysfs. One requested line per object; the line fd stays open (the kernel releases the line
/// when it closes). Levels are physical: active-low handling belongs to the drivers. The test kernel has no
/// GPIO emulation wired here (gpio-sim needs configfs), so the file stays small and is checked against the
/// uAPI header.
#include <cstdint>
#include <span>
#include <string>

#include "hal/buses.hpp"

namespace platform {

enum class GpioBias : uint8_t { kAsIs, kPullUp, kPullDown, kDisabled };

struct GpioChardevConfig {
  std::string chip_path = "/dev/gpiochip0";
  uint32_t line = 27;
  bool output = false;
  bool initial_level = false;  ///< outputs only: level set atomically with the request
  GpioBias bias = GpioBias::kAsIs;
  std::string consumer = "rovctl";
};

class GpioChardev final : public hal::GpioLine {
 public:
  using IoctlFn = int (*)(int fd, unsigned long request, void* arg);
  explicit GpioChardev(const GpioChardevConfig& config, IoctlFn ioctl_fn = nullptr);
  ~GpioChardev() override;
  GpioChardev(const GpioChardev&) = delete;
  GpioChardev& operator=(const GpioChardev&) = delete;

  [[nodiscard]] hal::Status open() noexcept;
  [[nodiscard]] hal::Status read(bool& level) noexcept override;
  /// kNotSupported on an input line.
  [[nodiscard]] hal::Status write(bool level) noexcept override;

 private:
  GpioChardevConfig config_;
  IoctlFn ioctl_;
  int line_fd_ = -1;
};

}  // namespace platform
