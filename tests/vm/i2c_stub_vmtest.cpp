// Real-kernel check of the i2c-dev backend (run in the qemu VM: i2c-dev + i2c-stub chip_addr=0x40,0x76).
// i2c-stub is SMBus-only (no I2C_FUNC_I2C), so platform::I2cDev must take its SMBus fallback; the PCA9685 and
// ESC drivers run unchanged through /dev/i2c-N and every register is read back through the kernel. The MS5837
// driver then runs its PROM/CRC and conversion sequence against stub registers preloaded with the datasheet
// example (the stub has no command semantics, so the test stages D1/D2 in registers 0x00..0x02 itself).
// Prints "PASS name" / "FAIL name: why" lines; exit 0 only when every check passed.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include <linux/i2c.h>

#include "drivers/esc_pwm/esc_pwm.hpp"
#include "drivers/ms5837/ms5837.hpp"
#include "drivers/pca9685/pca9685.hpp"
#include "platform/linux/i2c_dev.hpp"
#include "platform/linux/linux_clock.hpp"

namespace {

int failures = 0;
void check(bool ok, const char* name, const std::string& why = "") {
  std::printf("%s %s%s%s\n", ok ? "PASS" : "FAIL", name, ok ? "" : ": ", ok ? "" : why.c_str());
  if (!ok) ++failures;
}

std::string find_stub_adapter() {
  for (int n = 0; n < 16; ++n) {
    std::ifstream f("/sys/bus/i2c/devices/i2c-" + std::to_string(n) + "/name");
    std::string name;
    if (f && std::getline(f, name) && name.find("stub") != std::string::npos)
      return "/dev/i2c-" + std::to_string(n);
  }
  return "/dev/i2c-0";
}

uint8_t reg(platform::I2cDev& dev, uint8_t addr, uint8_t r) {
  uint8_t tx[1] = {r};
  uint8_t rx[1] = {0xEE};
  if (dev.write_read(addr, tx, rx) != hal::Status::kOk) return 0xEE;
  return rx[0];
}

}  // namespace

int main() {
  const std::string path = find_stub_adapter();
  std::printf("adapter %s\n", path.c_str());
  platform::I2cDev dev({path, 1, 20, false});
  const hal::Status open = dev.open();
  check(open == hal::Status::kOk, "i2c.open", hal::to_string(open));
  if (open != hal::Status::kOk) return 1;
  check((dev.functionality() & I2C_FUNC_I2C) == 0 && !dev.uses_rdwr(), "i2c.smbus_fallback_selected",
        "functionality " + std::to_string(dev.functionality()));

  platform::linux_os::LinuxClock clock;
  drivers::Pca9685 pca(dev, clock, {0x40, 24.576e6, true, 400.0, true});
  {
    drivers::EscPwm esc(pca, clock, drivers::default_esc_pwm_config(), nullptr);
    const hal::Status s = esc.init();
    check(s == hal::Status::kOk, "pca9685.init", hal::to_string(s));
    check(reg(dev, 0x40, 0xFE) == 14, "pca9685.prescale_400hz_24.576mhz",
          std::to_string(reg(dev, 0x40, 0xFE)));
    check((reg(dev, 0x40, 0x00) & 0x70) == 0x60, "pca9685.mode1_extclk_ai_awake",
          std::to_string(reg(dev, 0x40, 0x00)));
    check(reg(dev, 0x40, 0x01) == 0x04, "pca9685.mode2_totem_pole");
    const int all_off = reg(dev, 0x40, 0xFC) | (reg(dev, 0x40, 0xFD) << 8);
    check(all_off == 2458, "pca9685.all_led_neutral_1500us", std::to_string(all_off));
    (void)esc.arm();
    const std::array<double, 8> u{1.0, -1.0, 0.5, -0.5, 0.0, 0.25, -0.25, 0.75};
    const hal::Status w = esc.write(u);
    check(w == hal::Status::kOk, "esc.write", hal::to_string(w));
    bool ok = true;
    std::string why;
    for (int ch = 0; ch < 8; ++ch) {
      const uint8_t base = static_cast<uint8_t>(0x06 + 4 * ch);
      const int off = reg(dev, 0x40, base + 2) | (reg(dev, 0x40, base + 3) << 8);
      const int on = reg(dev, 0x40, base) | (reg(dev, 0x40, base + 1) << 8);
      const int want = pca.us_to_ticks(drivers::EscPwm::command_to_us({}, u[static_cast<std::size_t>(ch)]));
      if (off != want || on != 0) {
        ok = false;
        why += "ch" + std::to_string(ch) + " off=" + std::to_string(off) + " want " + std::to_string(want) +
               "; ";
      }
    }
    check(ok, "pca9685.led_registers_readback", why);
    esc.disarm();
    const int neutral = reg(dev, 0x40, 0xFC) | (reg(dev, 0x40, 0xFD) << 8);
    check(neutral == 2458, "esc.disarm_all_led_neutral", std::to_string(neutral));
  }

  // MS5837 on the stub: stage the datasheet PROM (with its CRC) at 0xA0..0xAD.
  drivers::Ms5837Prom prom{0, 34982, 36352, 20328, 22354, 26646, 26146};
  prom[0] = static_cast<uint16_t>(drivers::ms5837_crc4(prom) << 12);
  uint8_t tx[15] = {0xA0};
  for (int i = 0; i < 7; ++i) {
    tx[1 + 2 * i] = static_cast<uint8_t>(prom[static_cast<std::size_t>(i)] >> 8);
    tx[2 + 2 * i] = static_cast<uint8_t>(prom[static_cast<std::size_t>(i)] & 0xFF);
  }
  check(dev.write(0x76, tx) == hal::Status::kOk, "ms5837.stage_prom");
  auto stage_adc = [&](uint32_t v) {
    const uint8_t b[4] = {0x00, static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 8),
                          static_cast<uint8_t>(v)};
    return dev.write(0x76, b);
  };
  drivers::Ms5837 ms(dev, clock, {});
  const hal::Status mi = ms.init();
  check(mi == hal::Status::kOk, "ms5837.init_prom_crc_via_i2c_block_read", hal::to_string(mi));
  hal::DepthSample sample;
  // Non-blocking sequence on real time: D1 starts, its ADC read waits ≥ 9.04 ms (OSR 4096), D2 likewise.
  (void)stage_adc(4958179u);
  const hal::Status r1 = ms.read(sample);   // issues D1
  const hal::Status r1b = ms.read(sample);  // too early: nothing read, still kNotReady
  clock.sleep_until_ns(clock.now_ns() + 10'000'000);
  const hal::Status r2 = ms.read(sample);  // reads D1, issues D2
  (void)stage_adc(6815414u);
  clock.sleep_until_ns(clock.now_ns() + 10'000'000);
  const hal::Status rs = ms.read(sample);  // reads D2, computes
  check(r1 == hal::Status::kNotReady && r1b == hal::Status::kNotReady && r2 == hal::Status::kNotReady,
        "ms5837.non_blocking_sequence");
  check(rs == hal::Status::kOk && sample.pressure_pa == 399980.0 && sample.temperature_c == 19.81,
        "ms5837.datasheet_example_through_kernel",
        std::string(hal::to_string(rs)) + " p=" + std::to_string(sample.pressure_pa) +
            " t=" + std::to_string(sample.temperature_c));
  std::printf("%s i2c_stub_vmtest (%d failure(s))\n", failures == 0 ? "PASS" : "FAIL", failures);
  return failures == 0 ? 0 : 1;
}
