// spidev and GPIO v2 backends against an emulated kernel ioctl (no spidev/gpio emulation in the test kernel).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/gpio.h>
#include <linux/spi/spidev.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "drivers/icm20602/icm20602.hpp"
#include "drivers/leak/leak_probe.hpp"
#include "host_sim/chips/fake_icm20602.hpp"
#include "host_sim/chips/manual_clock.hpp"
#include "platform/linux/gpio_chardev.hpp"
#include "platform/linux/spidev.hpp"

namespace {

using hal::Status;

struct SpiKernel {
  uint8_t mode = 0xEE, bits = 0;
  uint32_t speed = 0;
  uint32_t max_speed = 50'000'000;
  host_sim::chips::FakeIcm20602* chip = nullptr;
  int messages = 0;
};
SpiKernel* spi_k = nullptr;

int spi_ioctl(int, unsigned long req, void* arg) {
  if (req == SPI_IOC_WR_MODE) {
    spi_k->mode = *static_cast<uint8_t*>(arg);
  } else if (req == SPI_IOC_WR_BITS_PER_WORD) {
    spi_k->bits = *static_cast<uint8_t*>(arg);
  } else if (req == SPI_IOC_WR_MAX_SPEED_HZ) {
    const uint32_t s = *static_cast<uint32_t*>(arg);
    spi_k->speed = s > spi_k->max_speed ? spi_k->max_speed : s;  // controller clamps
  } else if (req == SPI_IOC_RD_MODE) {
    *static_cast<uint8_t*>(arg) = spi_k->mode;
  } else if (req == SPI_IOC_RD_BITS_PER_WORD) {
    *static_cast<uint8_t*>(arg) = spi_k->bits;
  } else if (req == SPI_IOC_RD_MAX_SPEED_HZ) {
    *static_cast<uint32_t*>(arg) = spi_k->speed;
  } else if (req == SPI_IOC_MESSAGE(1)) {
    auto* t = static_cast<spi_ioc_transfer*>(arg);
    ++spi_k->messages;
    const std::span<const uint8_t> tx(reinterpret_cast<const uint8_t*>(t->tx_buf), t->len);
    const std::span<uint8_t> rx(reinterpret_cast<uint8_t*>(t->rx_buf), t->len);
    if (spi_k->chip->transfer(tx, rx) != Status::kOk) {
      errno = EIO;
      return -1;
    }
    return static_cast<int>(t->len);
  } else {
    errno = ENOTTY;
    return -1;
  }
  return 0;
}

TEST(SpiDev, ConfiguresReadsBackAndRunsTheImuDriver) {
  SpiKernel kernel;
  host_sim::chips::FakeIcm20602 chip;
  kernel.chip = &chip;
  spi_k = &kernel;
  platform::SpiDev dev({"/dev/null", 3, 8, 1'000'000}, &spi_ioctl);
  ASSERT_EQ(dev.open(), Status::kOk);
  EXPECT_EQ(kernel.mode, 3);
  EXPECT_EQ(kernel.speed, 1'000'000u);
  host_sim::chips::ManualClock clock;
  drivers::Icm20602 imu(dev, clock, {});
  ASSERT_EQ(imu.init(), Status::kOk);
  chip.set_sample({0.1, 0.2, 0.3}, {0.0, 0.0, 9.80665}, 30.0);
  hal::ImuSample s;
  ASSERT_EQ(imu.read(s), Status::kOk);
  EXPECT_NEAR(s.gyro_radps[0], 0.1, 0.002);
  EXPECT_NEAR(s.accel_mps2[2], -9.80665, 0.01);
  chip.fail_next(1, Status::kBusError);
  EXPECT_EQ(imu.read(s), Status::kBusError);
  // Speed the controller cannot do: read back differs → refused.
  kernel.max_speed = 500'000;
  platform::SpiDev fast({"/dev/null", 0, 8, 8'000'000}, &spi_ioctl);
  EXPECT_EQ(fast.open(), Status::kBadData);
  std::array<uint8_t, 2> b{};
  EXPECT_EQ(fast.transfer(b, b), Status::kNotReady);
  spi_k = nullptr;
  platform::SpiDev missing({"/dev/spidev-none", 0, 8, 1'000'000});
  EXPECT_EQ(missing.open(), Status::kNoDevice);
#ifndef ROV_UNDER_EMULATION  // qemu-user answers the SPI ioctls it does not translate with ENOSYS, not ENOTTY
  platform::SpiDev not_spi({"/dev/null", 0, 8, 1'000'000});  // real ioctl on /dev/null: ENOTTY
  EXPECT_EQ(not_spi.open(), Status::kNoDevice);
#endif
}

struct GpioKernel {
  gpio_v2_line_request last{};
  bool level = false;
  int line_fd = -1;
  int sets = 0;
};
GpioKernel* gpio_k = nullptr;

int gpio_ioctl(int fd, unsigned long req, void* arg) {
  if (req == GPIO_V2_GET_LINE_IOCTL) {
    auto* r = static_cast<gpio_v2_line_request*>(arg);
    gpio_k->last = *r;
    if (r->num_lines != 1 || r->offsets[0] > 53) {
      errno = EINVAL;
      return -1;
    }
    gpio_k->line_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    r->fd = gpio_k->line_fd;
    if (r->config.num_attrs == 1) gpio_k->level = (r->config.attrs[0].attr.values & 1) != 0;
    return 0;
  }
  if (fd != gpio_k->line_fd) {
    errno = EBADF;
    return -1;
  }
  auto* v = static_cast<gpio_v2_line_values*>(arg);
  if (req == GPIO_V2_LINE_GET_VALUES_IOCTL) {
    v->bits = gpio_k->level ? 1 : 0;
    return 0;
  }
  if (req == GPIO_V2_LINE_SET_VALUES_IOCTL) {
    if (v->mask & 1) gpio_k->level = (v->bits & 1) != 0;
    ++gpio_k->sets;
    return 0;
  }
  errno = ENOTTY;
  return -1;
}

TEST(GpioChardev, InputRequestFeedsTheLeakProbe) {
  GpioKernel kernel;
  gpio_k = &kernel;
  platform::GpioChardevConfig cfg;
  cfg.chip_path = "/dev/null";
  cfg.line = 27;
  cfg.bias = platform::GpioBias::kPullDown;
  platform::GpioChardev line(cfg, &gpio_ioctl);
  ASSERT_EQ(line.open(), Status::kOk);
  EXPECT_EQ(kernel.last.offsets[0], 27u);
  EXPECT_EQ(kernel.last.num_lines, 1u);
  EXPECT_EQ(kernel.last.config.flags, GPIO_V2_LINE_FLAG_INPUT | GPIO_V2_LINE_FLAG_BIAS_PULL_DOWN);
  EXPECT_STREQ(kernel.last.consumer, "rovctl");
  EXPECT_EQ(line.write(true), Status::kNotSupported);
  host_sim::chips::ManualClock clock;
  drivers::LeakProbe probe(line, clock, {true, 0});
  bool leak = true;
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_FALSE(leak);
  kernel.level = true;
  ASSERT_EQ(probe.read(leak), Status::kOk);
  EXPECT_TRUE(leak);
  gpio_k = nullptr;
}

TEST(GpioChardev, OutputWithInitialLevelAndErrors) {
  GpioKernel kernel;
  gpio_k = &kernel;
  platform::GpioChardevConfig cfg;
  cfg.chip_path = "/dev/null";
  cfg.line = 26;
  cfg.output = true;
  cfg.initial_level = true;  // /OE high = PWM outputs off until the ESC driver enables them
  platform::GpioChardev oe(cfg, &gpio_ioctl);
  ASSERT_EQ(oe.open(), Status::kOk);
  EXPECT_EQ(kernel.last.config.flags, GPIO_V2_LINE_FLAG_OUTPUT);
  EXPECT_EQ(kernel.last.config.attrs[0].attr.id, static_cast<uint32_t>(GPIO_V2_LINE_ATTR_ID_OUTPUT_VALUES));
  EXPECT_TRUE(kernel.level);
  ASSERT_EQ(oe.write(false), Status::kOk);
  EXPECT_FALSE(kernel.level);
  cfg.line = 99;
  platform::GpioChardev bad(cfg, &gpio_ioctl);
  EXPECT_EQ(bad.open(), Status::kInvalidArgument);
  gpio_k = nullptr;
  cfg.chip_path = "/dev/gpiochip-none";
  platform::GpioChardev missing(cfg);
  EXPECT_EQ(missing.open(), Status::kNoDevice);
  bool level = false;
  EXPECT_EQ(missing.read(level), Status::kNotReady);
}

}  // namespace
