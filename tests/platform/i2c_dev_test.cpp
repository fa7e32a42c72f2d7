// i2c-dev backend against an emulated kernel: the ioctl entry point is replaced by a function that behaves
// like a full I²C adapter (I2C_RDWR routed to the register-level fakes) or like i2c-stub (SMBus only, 256
// byte registers per address). The real-kernel run of the same path is tests/vm/i2c_stub_pca9685_check.cpp.
#include "platform/linux/i2c_dev.hpp"

#include <gtest/gtest.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <array>
#include <cerrno>
#include <vector>

#include "drivers/esc_pwm/esc_pwm.hpp"
#include "drivers/ms5837/ms5837.hpp"
#include "drivers/pca9685/pca9685.hpp"
#include "host_sim/chips/fake_i2c.hpp"
#include "host_sim/chips/fake_ms5837.hpp"
#include "host_sim/chips/fake_pca9685.hpp"
#include "host_sim/chips/manual_clock.hpp"

namespace {

using hal::Status;

struct Kernel {
  unsigned long funcs = 0;
  host_sim::chips::FakeI2cBus* bus = nullptr;
  std::array<std::array<uint8_t, 256>, 128> stub{};
  std::array<uint8_t, 128> stub_ptr{};
  long slave = -1;
  int fail_errno = 0;
  int fail_count = 0;
  std::vector<unsigned long> requests;
  std::vector<uint32_t> rdwr_msg_counts;
};
Kernel* k = nullptr;

int fake_ioctl(int, unsigned long req, void* arg) {
  k->requests.push_back(req);
  if ((req == I2C_RDWR || req == I2C_SMBUS) && k->fail_count > 0) {
    --k->fail_count;
    errno = k->fail_errno;
    return -1;
  }
  switch (req) {
    case I2C_FUNCS:
      *static_cast<unsigned long*>(arg) = k->funcs;
      return 0;
    case I2C_TIMEOUT:
    case I2C_RETRIES:
      return 0;
    case I2C_SLAVE:
      k->slave = reinterpret_cast<long>(arg);
      return 0;
    case I2C_RDWR: {
      if (!(k->funcs & I2C_FUNC_I2C)) {
        errno = EOPNOTSUPP;
        return -1;
      }
      auto* d = static_cast<i2c_rdwr_ioctl_data*>(arg);
      k->rdwr_msg_counts.push_back(d->nmsgs);
      std::span<const uint8_t> tx;
      std::span<uint8_t> rx;
      for (uint32_t i = 0; i < d->nmsgs; ++i) {
        if (d->msgs[i].flags & I2C_M_RD) {
          rx = {d->msgs[i].buf, d->msgs[i].len};
        } else {
          tx = {d->msgs[i].buf, d->msgs[i].len};
        }
      }
      const Status s = k->bus->write_read(static_cast<uint8_t>(d->msgs[0].addr), tx, rx);
      if (s == Status::kNack) {
        errno = ENXIO;
        return -1;
      }
      return s == Status::kOk ? static_cast<int>(d->nmsgs) : (errno = EIO, -1);
    }
    case I2C_SMBUS: {  // i2c-stub semantics (drivers/i2c/i2c-stub.c): byte pointer, byte data, i2c block
      auto* a = static_cast<i2c_smbus_ioctl_data*>(arg);
      if (k->slave < 0 || k->slave > 127) {
        errno = ENXIO;
        return -1;
      }
      auto& regs = k->stub[static_cast<std::size_t>(k->slave)];
      auto& ptr = k->stub_ptr[static_cast<std::size_t>(k->slave)];
      switch (a->size) {
        case I2C_SMBUS_BYTE:
          if (a->read_write == I2C_SMBUS_WRITE) {
            ptr = a->command;
          } else {
            a->data->byte = regs[ptr++];
          }
          return 0;
        case I2C_SMBUS_BYTE_DATA:
          if (a->read_write == I2C_SMBUS_WRITE) {
            regs[a->command] = a->data->byte;
          } else {
            a->data->byte = regs[a->command];
          }
          ptr = static_cast<uint8_t>(a->command + 1);
          return 0;
        case I2C_SMBUS_I2C_BLOCK_DATA: {
          const int n = a->data->block[0];
          if (n < 1 || n > I2C_SMBUS_BLOCK_MAX || a->command + n > 256) {
            errno = EINVAL;
            return -1;
          }
          for (int i = 0; i < n; ++i) {
            if (a->read_write == I2C_SMBUS_WRITE) {
              regs[static_cast<std::size_t>(a->command + i)] = a->data->block[1 + i];
            } else {
              a->data->block[1 + i] = regs[static_cast<std::size_t>(a->command + i)];
            }
          }
          return 0;
        }
        default:
          errno = EOPNOTSUPP;
          return -1;
      }
    }
    default:
      errno = ENOTTY;
      return -1;
  }
}

// i2c-stub's functionality (no I2C_FUNC_I2C).
constexpr unsigned long kStubFuncs = I2C_FUNC_SMBUS_QUICK | I2C_FUNC_SMBUS_BYTE | I2C_FUNC_SMBUS_BYTE_DATA |
                                     I2C_FUNC_SMBUS_WORD_DATA | I2C_FUNC_SMBUS_I2C_BLOCK;

class I2cDevTest : public ::testing::Test {
 protected:
  void SetUp() override { k = &kernel; }
  void TearDown() override { k = nullptr; }
  Kernel kernel;
  host_sim::chips::ManualClock clock;
};

TEST(I2cDevErrors, MissingNodeAndNonI2cNode) {
  platform::I2cDev missing({"/dev/i2c-does-not-exist", 2, 20, false});
  EXPECT_EQ(missing.open(), Status::kNoDevice);
  std::array<uint8_t, 1> b{};
  EXPECT_EQ(missing.write_read(0x40, b, {}), Status::kNotReady);
#ifndef ROV_UNDER_EMULATION  // qemu-user answers the I2C ioctls it does not translate with ENOSYS, not ENOTTY
  platform::I2cDev null_dev({"/dev/null", 2, 20, false});  // real ioctl: ENOTTY
  EXPECT_EQ(null_dev.open(), Status::kNoDevice);
#endif
  EXPECT_EQ(platform::i2c_errno_status(EREMOTEIO), Status::kNack);
  EXPECT_EQ(platform::i2c_errno_status(ETIMEDOUT), Status::kTimeout);
  EXPECT_EQ(platform::i2c_errno_status(EAGAIN), Status::kBusError);
}

TEST_F(I2cDevTest, RdwrPathDrivesPca9685AndMs5837) {
  host_sim::chips::FakeI2cBus bus;
  host_sim::chips::FakePca9685 pca_chip;
  host_sim::chips::FakeMs5837 ms_chip(clock);
  bus.attach(0x40, &pca_chip);
  bus.attach(0x76, &ms_chip);
  kernel.bus = &bus;
  kernel.funcs = I2C_FUNC_I2C | I2C_FUNC_SMBUS_EMUL;
  platform::I2cDev dev({"/dev/null", 2, 20, false}, &fake_ioctl);
  ASSERT_EQ(dev.open(), Status::kOk);
  EXPECT_TRUE(dev.uses_rdwr());
  drivers::Pca9685 pca(dev, clock, {0x40, 24.576e6, true, 50.0, true});
  drivers::EscPwm esc(pca, clock, drivers::default_esc_pwm_config(), nullptr);
  ASSERT_EQ(esc.init(), Status::kOk);
  EXPECT_EQ(pca_chip.reg(0xFE), 119);
  ASSERT_EQ(esc.arm(), Status::kOk);
  std::array<double, 8> u{0.5, -0.5, 0, 0, 0, 0, 0, 1.0};
  ASSERT_EQ(esc.write(u), Status::kOk);
  EXPECT_EQ(pca_chip.off_ticks(0), pca.us_to_ticks(1700.0));
  EXPECT_EQ(pca_chip.off_ticks(7), pca.us_to_ticks(1900.0));
  drivers::Ms5837 ms(dev, clock, {});
  ASSERT_EQ(ms.init(), Status::kOk);
  hal::DepthSample s;
  for (int i = 0; i < 100 && ms.read(s) == Status::kNotReady; ++i) clock.advance_ns(1'000'000);
  EXPECT_DOUBLE_EQ(s.pressure_pa, 399980.0);
  // Register reads are one I2C_RDWR with two messages (write + read, repeated start).
  bool saw_combined = false;
  for (uint32_t n : kernel.rdwr_msg_counts) saw_combined = saw_combined || n == 2;
  EXPECT_TRUE(saw_combined);
  for (unsigned long r : kernel.requests) EXPECT_NE(r, static_cast<unsigned long>(I2C_SMBUS));
}

TEST_F(I2cDevTest, SmbusFallbackOnStubAdapter) {
  kernel.funcs = kStubFuncs;
  platform::I2cDev dev({"/dev/null", 2, 20, false}, &fake_ioctl);
  ASSERT_EQ(dev.open(), Status::kOk);
  EXPECT_FALSE(dev.uses_rdwr());
  drivers::Pca9685 pca(dev, clock, {0x40, 24.576e6, true, 400.0, true});
  drivers::EscPwm esc(pca, clock, drivers::default_esc_pwm_config(), nullptr);
  ASSERT_EQ(esc.init(), Status::kOk);  // readback of MODE1/PRE_SCALE through READ_BYTE_DATA
  const auto& regs = kernel.stub[0x40];
  EXPECT_EQ(regs[0xFE], 14);
  EXPECT_EQ(regs[0x00] & 0x70, 0x60);  // EXTCLK | AI, awake
  EXPECT_EQ(regs[0x01], 0x04);
  EXPECT_EQ(regs[0xFC] | (regs[0xFD] << 8), 2458);  // ALL_LED_OFF = neutral
  ASSERT_EQ(esc.arm(), Status::kOk);
  std::array<double, 8> u{1.0, 0, 0, 0, 0, 0, 0, -1.0};
  ASSERT_EQ(esc.write(u), Status::kOk);  // 8 channels = 32 data bytes = one I2C block write
  EXPECT_EQ(regs[0x08] | (regs[0x09] << 8), 3113);
  EXPECT_EQ(regs[0x06 + 28 + 2] | (regs[0x06 + 28 + 3] << 8), 1802);
  for (unsigned long r : kernel.requests) EXPECT_NE(r, static_cast<unsigned long>(I2C_RDWR));
  // A transaction with no SMBus equivalent.
  std::array<uint8_t, 40> big{};
  EXPECT_EQ(dev.write_read(0x40, big, {}), Status::kNotSupported);
  std::array<uint8_t, 2> two{};
  std::array<uint8_t, 4> rx{};
  EXPECT_EQ(dev.write_read(0x40, two, rx), Status::kNotSupported);
  // Missing capability: an adapter without I²C block support refuses block writes.
  kernel.funcs = I2C_FUNC_SMBUS_BYTE | I2C_FUNC_SMBUS_BYTE_DATA;
  platform::I2cDev small({"/dev/null", 0, 20, false}, &fake_ioctl);
  ASSERT_EQ(small.open(), Status::kOk);
  std::array<uint8_t, 5> five{0x06, 1, 2, 3, 4};
  EXPECT_EQ(small.write_read(0x40, five, {}), Status::kNotSupported);
}

TEST_F(I2cDevTest, RetriesNackThenGivesUp) {
  kernel.funcs = kStubFuncs;
  platform::I2cDev dev({"/dev/null", 2, 20, false}, &fake_ioctl);
  ASSERT_EQ(dev.open(), Status::kOk);
  const std::array<uint8_t, 2> w{0x00, 0x10};
  kernel.fail_errno = ENXIO;
  kernel.fail_count = 2;
  EXPECT_EQ(dev.write_read(0x40, w, {}), Status::kOk);
  EXPECT_EQ(dev.retried(), 2u);
  kernel.fail_errno = ETIMEDOUT;
  kernel.fail_count = 3;
  EXPECT_EQ(dev.write_read(0x40, w, {}), Status::kTimeout);
  kernel.fail_errno = EINVAL;
  kernel.fail_count = 1;
  EXPECT_EQ(dev.write_read(0x40, w, {}), Status::kInvalidArgument);  // not retried
  EXPECT_EQ(kernel.fail_count, 0);
}

TEST_F(I2cDevTest, AdapterWithoutByteDataIsRefused) {
  kernel.funcs = I2C_FUNC_SMBUS_QUICK;
  platform::I2cDev dev({"/dev/null", 2, 20, false}, &fake_ioctl);
  EXPECT_EQ(dev.open(), Status::kNotSupported);
}

}  // namespace
