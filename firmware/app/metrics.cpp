#include "firmware/app/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "control/types.hpp"

namespace firmware {

std::array<DofMetrics, 6> dof_metrics(const std::vector<LogRecord>& rec) {
  std::array<DofMetrics, 6> out{};
  if (rec.empty()) return out;
  const double t_end = rec.back().t_s;
  for (int d = 0; d < 6; ++d) {
    const bool angle = d >= 3;
    auto err = [&](const LogRecord& r) {
      const double e = r.eta_d(d) - r.eta_true(d);
      return angle ? control::wrap_angle(e) : e;
    };
    DofMetrics& m = out[static_cast<std::size_t>(d)];
    m.final = rec.back().eta_true(d);
    m.target = rec.back().eta_d(d);
    // Last set-point change.
    std::size_t k0 = 0;
    for (std::size_t k = 1; k < rec.size(); ++k)
      if (std::abs(rec[k].eta_d(d) - rec[k - 1].eta_d(d)) > 1e-12) k0 = k;
    // The step is measured from where the vehicle was when the set-point changed.
    double step = m.target - rec[k0].eta_true(d);
    if (angle) step = control::wrap_angle(step);
    // Steady-state error over the last second.
    double sum = 0.0;
    int n = 0;
    for (auto it = rec.rbegin(); it != rec.rend() && it->t_s >= t_end - 1.0; ++it) {
      sum += err(*it);
      ++n;
    }
    m.steady_state_error = n ? std::abs(sum / n) : 0.0;
    if (std::abs(step) >= 1e-3) {
      double worst = 0.0;
      for (std::size_t k = k0; k < rec.size(); ++k) worst = std::max(worst, -err(rec[k]) * (step > 0 ? 1.0 : -1.0));
      m.overshoot_pct = 100.0 * worst / std::abs(step);
    }
    const double band = std::max(0.02 * std::abs(step), kSettlingBandFloor);
    std::optional<std::size_t> last_out;
    for (std::size_t k = k0; k < rec.size(); ++k)
      if (std::abs(err(rec[k])) > band) last_out = k;
    if (!last_out) {
      m.settling_time_s = 0.0;
    } else if (*last_out + 1 < rec.size()) {
      m.settling_time_s = rec[*last_out + 1].t_s - rec[k0].t_s;
    }
    for (std::size_t k = 1; k < rec.size(); ++k)
      if (rec[k].mode == 1) m.iae += std::abs(err(rec[k])) * (rec[k].t_s - rec[k - 1].t_s);
  }
  return out;
}

std::array<ThrusterMetrics, 8> thruster_metrics(const std::vector<LogRecord>& rec) {
  std::array<ThrusterMetrics, 8> out{};
  if (rec.empty()) return out;
  for (int i = 0; i < 8; ++i) {
    auto& m = out[static_cast<std::size_t>(i)];
    m.final = rec.back().u(i);
    for (const auto& r : rec) m.max_abs = std::max(m.max_abs, std::abs(r.u(i)));
  }
  return out;
}

}  // namespace firmware
