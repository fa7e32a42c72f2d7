#include "drivers/magnetometer/auto_magnetometer.hpp"

namespace drivers {

const char* to_string(MagModel m) noexcept {
  switch (m) {
    case MagModel::kNone:
      return "none";
    case MagModel::kMmc5983ma:
      return "mmc5983ma";
    case MagModel::kAk09915:
      return "ak09915";
  }
  return "?";
}

AutoMagnetometer::AutoMagnetometer(hal::SpiBus* spi, hal::I2cBus* i2c, hal::Clock& clock,
                                   const Mmc5983maConfig& mmc, const Ak09915Config& ak) noexcept {
  if (spi != nullptr) mmc_.emplace(*spi, clock, mmc);
  if (i2c != nullptr) ak_.emplace(*i2c, clock, ak);
}

hal::Status AutoMagnetometer::init() noexcept {
  model_ = MagModel::kNone;
  if (mmc_ && mmc_->identify() == hal::Status::kOk) {
    model_ = MagModel::kMmc5983ma;
    return mmc_->init();
  }
  if (ak_ && ak_->identify() == hal::Status::kOk) {
    model_ = MagModel::kAk09915;
    return ak_->init();
  }
  return hal::Status::kNoDevice;
}

hal::Status AutoMagnetometer::read(hal::MagSample& out) noexcept {
  switch (model_) {
    case MagModel::kMmc5983ma:
      return mmc_->read(out);
    case MagModel::kAk09915:
      return ak_->read(out);
    case MagModel::kNone:
      break;
  }
  return hal::Status::kNoDevice;
}

}  // namespace drivers
