#pragma once
/// The Navigator's magnetometer, whichever revision the board is: MMC5983MA on SPI (newer boards) or AK09915
/// on I²C (older). init() probes the MMC5983MA product ID first (an SPI read has no side effect on an absent
/// chip), then the AK09915 WIA registers, and runs the start-up of the one that answered.
#include <optional>

#include "drivers/ak09915/ak09915.hpp"
#include "drivers/mmc5983ma/mmc5983ma.hpp"

namespace drivers {

enum class MagModel : uint8_t { kNone, kMmc5983ma, kAk09915 };
[[nodiscard]] const char* to_string(MagModel m) noexcept;

class AutoMagnetometer final : public hal::Magnetometer {
 public:
  /// Either bus may be null (that chip is not wired on this board).
  AutoMagnetometer(hal::SpiBus* spi, hal::I2cBus* i2c, hal::Clock& clock, const Mmc5983maConfig& mmc,
                   const Ak09915Config& ak) noexcept;
  /// kNoDevice when neither chip identifies; otherwise the chosen driver's init() status.
  [[nodiscard]] hal::Status init() noexcept;
  [[nodiscard]] hal::Status read(hal::MagSample& out) noexcept override;
  [[nodiscard]] MagModel model() const noexcept { return model_; }

 private:
  std::optional<Mmc5983ma> mmc_;
  std::optional<Ak09915> ak_;
  MagModel model_ = MagModel::kNone;
};

}  // namespace drivers
