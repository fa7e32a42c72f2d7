#pragma once
/// Type erasure for the controllers. The PIDs (PidLinear, PidModelBased) are const objects with
/// `step(in, sp, state)` and `reset(state, in, sp)`: ControllerSlotOf owns the object and its state. Lqr and Lqi
/// keep their state inside (`step(sp, in)`, `reset()`; StatefulSlot in firmware/app/controller_factory.cpp).
/// Built at start-up, nothing allocates afterwards.
#include <memory>

#include "control/types.hpp"

namespace firmware {

class ControllerSlot {
 public:
  virtual ~ControllerSlot() = default;
  [[nodiscard]] virtual control::ControlOutput step(const control::ControlInput& in,
                                                    const control::Setpoint& sp) noexcept = 0;
  /// (Re-)enable at arming or after manual mode: the PIDs' reset() starts the derivative filters from the current
  /// state with the integrals zeroed, Lqi zeroes its integral, Lqr has nothing to reset. (The PIDs' bumpless
  /// transfer, reset_bumpless, is not used here.)
  virtual void reset(const control::ControlInput& in, const control::Setpoint& sp) noexcept = 0;
  [[nodiscard]] virtual const char* name() const noexcept = 0;
};

template <class C>
class ControllerSlotOf final : public ControllerSlot {
 public:
  ControllerSlotOf(C c, const char* name) : c_(std::move(c)), name_(name) {}
  [[nodiscard]] control::ControlOutput step(const control::ControlInput& in,
                                            const control::Setpoint& sp) noexcept override {
    return c_.step(in, sp, s_);
  }
  void reset(const control::ControlInput& in, const control::Setpoint& sp) noexcept override { c_.reset(s_, in, sp); }
  [[nodiscard]] const char* name() const noexcept override { return name_; }
  [[nodiscard]] const C& controller() const noexcept { return c_; }

 private:
  C c_;
  typename C::State s_{};
  const char* name_;
};

template <class C>
std::unique_ptr<ControllerSlot> make_slot(C c, const char* name) {
  return std::make_unique<ControllerSlotOf<C>>(std::move(c), name);
}

}  // namespace firmware
