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

std::vector<MoveMetrics> move_metrics(const std::vector<LogRecord>& rec, const std::vector<Move>& moves) {
  std::vector<MoveMetrics> out;
  if (rec.empty()) return out;
  double armed_s = rec.back().t_s;
  for (const auto& r : rec)
    if (r.mode == 1) {
      armed_s = r.t_s;
      break;
    }
  for (std::size_t i = 0; i < moves.size(); ++i) {
    MoveMetrics m;
    m.move = moves[i];
    m.start_s = std::max(moves[i].t_s, armed_s);
    m.end_s = i + 1 < moves.size() ? moves[i + 1].t_s : rec.back().t_s;
    // Records of [start_s, end_s): k0 the first, k1 one past the last.
    std::size_t k0 = 0;
    while (k0 < rec.size() && rec[k0].t_s < m.start_s) ++k0;
    std::size_t k1 = k0;
    if (i + 1 == moves.size()) k1 = rec.size();
    while (k1 < rec.size() && rec[k1].t_s < m.end_s) ++k1;
    if (k0 >= k1) {
      out.push_back(m);  // not reached: the run ended (or was never armed) before this move
      continue;
    }
    auto err = [&](const LogRecord& r, int d) {
      const double e = m.move.to(d) - r.eta_true(d);
      return d >= 3 ? control::wrap_angle(e) : e;
    };
    bool all = true;
    double slowest = 0.0;
    for (int d = 0; d < 6; ++d) {
      // The commanded step of this axis (not what is left of the previous move's error).
      const double step = d >= 3 ? control::wrap_angle(m.move.to(d) - m.move.from(d)) : m.move.to(d) - m.move.from(d);
      if (std::abs(step) >= 1e-3) {
        double worst = 0.0;
        for (std::size_t k = k0; k < k1; ++k) worst = std::max(worst, -err(rec[k], d) * (step > 0 ? 1.0 : -1.0));
        m.overshoot_pct = std::max(m.overshoot_pct, 100.0 * worst / std::abs(step));
      }
      const double band = std::max(0.02 * std::abs(step), kSettlingBandFloor);
      std::optional<std::size_t> last_out;
      for (std::size_t k = k0; k < k1; ++k)
        if (std::abs(err(rec[k], d)) > band) last_out = k;
      auto& st = m.settling_s[static_cast<std::size_t>(d)];
      if (!last_out) st = 0.0;
      else if (*last_out + 1 < k1) st = rec[*last_out + 1].t_s - m.start_s;
      if (st) slowest = std::max(slowest, *st);
      else all = false;
    }
    if (all) m.settled_s = slowest;
    for (std::size_t k = k0; k < k1; ++k) {
      if (rec[k].t_s < m.end_s - kHoldWindowS) continue;
      for (int d = 0; d < 6; ++d) {
        double& h = d < 3 ? m.hold_max_err_m : m.hold_max_err_rad;
        h = std::max(h, std::abs(err(rec[k], d)));
      }
    }
    out.push_back(m);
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
