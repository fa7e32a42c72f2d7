#include "firmware/configio/lqr_design_config.hpp"

#include "control/allocation/allocator.hpp"
#include "control/model/model.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "firmware/util/json.hpp"

namespace firmware::config {

std::vector<control::LqrPointDesign> design_lqr(const control::VehicleParams& p, const LqrConfig& cfg,
                                                const TomlDoc& doc) {
  const control::Model model(p);
  const control::Allocator alloc(p);
  std::vector<control::LqrPointDesign> out;
  for (std::size_t i = 0; i < cfg.design_points_rad.size(); ++i) {
    const auto [roll, pitch] = cfg.design_points_rad[i];
    const std::string where = " (design point " + std::to_string(i) + ": roll " + json::number(roll) +
                              ", pitch " + json::number(pitch) + ")";
    control::Vec6 eta0 = control::Vec6::Zero();
    eta0(control::kRoll) = roll;
    eta0(control::kPitch) = pitch;
    // The operating point must be one the thrusters can hold: its trim g(η₀) within |u| ≤ 1.
    const control::AllocationResult trim = alloc.allocate(model.g(eta0));
    if (trim.saturated)
      doc.fail("lqr.design_points_rad",
               "the thrusters cannot hold this attitude: its trim tau0 = g(eta0) needs " +
                   json::number(trim.u.cwiseAbs().maxCoeff() / trim.scale[0]) + " of full thrust" + where);
    control::LqrPointDesign d = control::design_lqr_point(model, roll, pitch, cfg.weights);
    auto refuse = [&](const control::CareResult& r, const std::string& weight_key) {
      const std::string key = r.status == control::CareStatus::kNotStabilizable
                                  ? std::string("lqr.design_points_rad")
                                  : weight_key;
      doc.fail(key, r.message + where);
    };
    if (!d.lqr.ok()) refuse(d.lqr, "lqr.q");
    if (d.lqi_requested && !d.lqi.ok()) refuse(d.lqi, "lqi.q_integral");
    out.push_back(std::move(d));
  }
  return out;
}

LqrDesign design_lqr_gains_file(const control::VehicleParams& p, const std::string& vehicle_path,
                                const std::string& controller_path, bool added_mass) {
  const TomlDoc doc = TomlDoc::load(controller_path);
  const LqrConfig cfg = parse_lqr_config(doc);
  LqrDesign d;
  d.designs = design_lqr(p, cfg, doc);
  LqrGainsFile& f = d.file;
  f.gains = control::pack_gains(d.designs, cfg.integral_limit);
  f.gains.has_lqi = cfg.lqi && f.gains.has_lqi;
  f.vehicle_file = vehicle_path;
  f.vehicle_hash = file_hash(vehicle_path);
  f.controller_file = controller_path;
  f.controller_hash = file_hash(controller_path);
  f.weight_n = p.weight_n;
  f.buoyancy_n = p.buoyancy_n;
  f.added_mass = added_mass;
  return d;
}

control::LqrGains design_lqr_gains(const control::VehicleParams& p, const LqrConfig& cfg,
                                   const TomlDoc& doc) {
  return control::pack_gains(design_lqr(p, cfg, doc), cfg.integral_limit);
}

}  // namespace firmware::config
