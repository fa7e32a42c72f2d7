#include "firmware/app/controller_factory.hpp"

#include <cmath>
#include <filesystem>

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
                                const std::string& vehicle_file, LqrDesigner designer,
                                double loop_rate_hz) {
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
    if (!(loop_rate_hz > 0.0) || !std::isfinite(loop_rate_hz))
      throw config::ConfigError(controller_file + ": loop rate " + std::to_string(loop_rate_hz) +
                                " Hz: must be finite and > 0");
    doc.check_known("", {"controller", "lqr", "lqi"});
    doc.check_known("controller", {"type", "name", "description", "gains_file"});
    const config::LqrConfig c = config::parse_lqr_config(doc);
    control::LqrGains gains;
    if (doc.has("controller.gains_file")) {
      // Precomputed by `rov-design lqr`; refused when stale (vehicle or controller file changed), designed
      // for another W/B/added mass, or not stable on this vehicle at this loop rate.
      b.gains_file = config::resolve_path(doc.string("controller.gains_file"), controller_file);
      gains =
          config::load_flight_gains(b.gains_file, controller_file, vehicle_file, model, loop_rate_hz).gains;
    } else {
      if (designer == nullptr) {
        const std::filesystem::path stem = std::filesystem::path(controller_file).stem();
        const std::string out =
            (std::filesystem::path(controller_file).parent_path() / (stem.string() + "_gains.toml")).string();
        doc.fail("controller.gains_file",
                 "required: the vehicle flies precomputed LQR/LQI gains only (no design at start); make them "
                 "with `" +
                     config::lqr_gains_command(vehicle_file, controller_file, out) +
                     "` and name the file here: [controller] gains_file = \"" + stem.string() +
                     "_gains.toml\"");
      }
      gains = designer(model, c, doc);
      b.designed_at_start = true;
      // The CARE makes the continuous loop stable; the loop sampled at loop_rate_hz is checked here.
      for (const config::LqrGainStability& s : config::lqr_gains_stability(gains, model, loop_rate_hz)) {
        const std::string why = config::lqr_instability(s, loop_rate_hz);
        if (!why.empty()) doc.fail("lqr.design_points_rad", why);
      }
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
