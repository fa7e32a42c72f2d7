#include "firmware/app/controller_factory.hpp"

#include "control/lqr/lqr.hpp"
#include "control/pid/pid_linear.hpp"
#include "control/pid/pid_model_based.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/pid_config.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace firmware {

namespace {
/// Adapter for controllers that keep their state inside (Lqr, Lqi): step(sp, in) and reset().
template <class C>
class StatefulSlot final : public ControllerSlot {
 public:
  StatefulSlot(C c, const char* name) : c_(std::move(c)), name_(name) {}
  [[nodiscard]] control::ControlOutput step(const control::ControlInput& in,
                                            const control::Setpoint& sp) noexcept override {
    return c_.step(sp, in);
  }
  void reset(const control::ControlInput&, const control::Setpoint&) noexcept override { c_.reset(); }
  [[nodiscard]] const char* name() const noexcept override { return name_; }

 private:
  C c_;
  const char* name_;
};
}  // namespace

BuiltController make_controller(const std::string& controller_file, const control::VehicleParams& model,
                                const std::string& vehicle_file) {
  const config::TomlDoc doc = config::TomlDoc::load(controller_file);
  // [controller] type names the law; an LQR file without it is lqr, or lqi when it has an [lqi] table.
  std::string type;
  if (doc.has("controller.type")) {
    type = doc.string("controller.type");
  } else if (doc.has("lqr")) {
    type = doc.has("lqi") ? "lqi" : "lqr";
  } else {
    doc.fail("controller.type", "required key is missing (pid_linear, pid_model_based, lqr or lqi)");
  }
  BuiltController b;
  b.type = type;
  b.file = controller_file;
  if (type == "pid_linear" || type == "pid_model_based") {
    const config::PidConfig c = config::parse_pid_config(doc);
    if (c.type == config::PidType::kLinear) {
      b.slot = make_slot(control::PidLinear(c.linear()), "pid_linear");
    } else {
      b.slot = make_slot(control::PidModelBased(c.model_based(), model), "pid_model_based");
    }
    return b;
  }
  if (type == "lqr" || type == "lqi") {
    doc.check_known("", {"controller", "lqr", "lqi"});
    doc.check_known("controller", {"type", "name", "description", "gains_file"});
    const config::LqrConfig c = config::parse_lqr_config(doc);
    control::LqrGains gains;
    if (doc.has("controller.gains_file")) {
      // Precomputed by `rov-design lqr --write`; refused when designed from another vehicle file.
      const std::string gf = doc.string("controller.gains_file");
      gains = config::load_lqr_gains(config::resolve_path(gf, controller_file), vehicle_file).gains;
    } else {
      gains = control::pack_gains(config::design_lqr(model, c, doc), c.integral_limit);
    }
    if (type == "lqi") {
      if (!gains.has_lqi) doc.fail("controller.type", "type lqi needs an [lqi] table (integral weights)");
      b.slot = std::make_unique<StatefulSlot<control::Lqi>>(control::Lqi(gains, model), "lqi");
    } else {
      b.slot = std::make_unique<StatefulSlot<control::Lqr>>(control::Lqr(gains, model), "lqr");
    }
    return b;
  }
  doc.fail("controller.type", "must be one of pid_linear, pid_model_based, lqr, lqi");
}

}  // namespace firmware
