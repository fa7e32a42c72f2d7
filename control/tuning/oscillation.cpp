#include <algorithm>
#include <cmath>

#include "control/tuning/response.hpp"

namespace control::tuning {

const char* to_string(OscillationKind k) noexcept {
  switch (k) {
    case OscillationKind::kNone:
      return "none";
    case OscillationKind::kDecaying:
      return "decaying";
    case OscillationKind::kGrowing:
      return "growing";
  }
  return "?";
}

OscillationAnalysis analyse_oscillation(const Response& r) {
  OscillationAnalysis out;
  const std::vector<double>& y = r.y;
  if (y.size() < 3 || !(r.dt_s > 0.0)) return out;
  double scale = 0.0;
  for (double v : y) scale = std::max(scale, std::abs(v - y.front()));
  if (scale == 0.0) return out;
  // Swings below this are round-off of a settled response, not oscillation.
  const double noise = 1e-9 * scale;

  struct Extremum {
    double t, v;
  };
  std::vector<Extremum> ext;
  for (std::size_t i = 1; i + 1 < y.size(); ++i) {
    const double a = y[i] - y[i - 1], b = y[i + 1] - y[i];
    // A strict sign change of the slope (a plateau counts once, at its end).
    if (!((a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0))) continue;
    const double den = y[i - 1] - 2.0 * y[i] + y[i + 1];
    double d = den != 0.0 ? 0.5 * (y[i - 1] - y[i + 1]) / den : 0.0;
    d = std::clamp(d, -0.5, 0.5);
    const Extremum e{(static_cast<double>(i) + d) * r.dt_s, y[i] - 0.25 * (y[i - 1] - y[i + 1]) * d};
    if (!ext.empty() && std::abs(e.v - ext.back().v) < noise) {
      ext.pop_back();  // a wiggle at noise level: it and its partner are not a swing
      continue;
    }
    ext.push_back(e);
  }
  out.extrema = ext.size();
  if (ext.size() < 5) return out;  // fewer than two full periods
  std::vector<double> swing(ext.size() - 1);
  for (std::size_t j = 0; j + 1 < ext.size(); ++j) swing[j] = std::abs(ext[j + 1].v - ext[j].v);
  // The later half: the fast modes of the start have decayed, the dominant pair remains.
  const std::size_t first = swing.size() / 2 >= 2 ? swing.size() / 2 - 2 : 0;
  double g = 0.0, per = 0.0;
  std::size_t n = 0;
  for (std::size_t j = first; j + 2 < swing.size(); ++j) {
    g += std::log(swing[j + 2] / swing[j]);
    per += ext[j + 2].t - ext[j].t;
    ++n;
  }
  if (n == 0) {
    g = std::log(swing[2] / swing[0]);
    per = ext[2].t - ext[0].t;
    n = 1;
  }
  out.growth_per_period = g / static_cast<double>(n);
  out.period_s = per / static_cast<double>(n);
  out.kind = out.growth_per_period > 0.0 ? OscillationKind::kGrowing : OscillationKind::kDecaying;
  return out;
}

}  // namespace control::tuning
