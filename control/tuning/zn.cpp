#include "control/tuning/zn.hpp"

#include <cmath>
#include <sstream>

namespace control::tuning {

std::array<ZnRule, kZnRules> zn_rules(double ku, double tu) noexcept {
  return {{
      {"classic_pid", 0.6 * ku, 1.2 * ku / tu, 0.075 * ku * tu},
      {"p", 0.5 * ku, 0.0, 0.0},
      {"pi", 0.45 * ku, 0.54 * ku / tu, 0.0},
      {"pd", 0.8 * ku, 0.0, 0.1 * ku * tu},
      {"pessen_integration", 0.7 * ku, 1.75 * ku / tu, 0.105 * ku * tu},
      {"some_overshoot", ku / 3.0, (2.0 / 3.0) * ku / tu, ku * tu / 9.0},
      {"no_overshoot", 0.2 * ku, 0.4 * ku / tu, ku * tu / 15.0},
  }};
}

namespace {
/// Unstable: the swings grow, or the output ran away.
bool unstable(const Response& r, const OscillationAnalysis& a) {
  return a.kind == OscillationKind::kGrowing || r.diverged;
}
}  // namespace

ZnResult find_ultimate_gain(const Experiment& experiment, const ZnSearchOptions& o) {
  ZnResult res;
  if (!(o.kp_min > 0.0) || !(o.kp_max > o.kp_min) || !(o.rel_tol > 0.0) || !(o.growth > 1.0)) {
    res.reason = "invalid search options (need 0 < kp_min < kp_max, rel_tol > 0, growth > 1)";
    return res;
  }
  auto run = [&](double k, OscillationAnalysis& a) {
    const Response r = experiment(k);
    ++res.experiments;
    res.saturated = res.saturated || r.saturated;
    a = analyse_oscillation(r);
    if (r.diverged && a.kind != OscillationKind::kGrowing) {
      // Runs away without oscillating (a real unstable pole): not the marginal oscillation ZN looks for.
      return -1;
    }
    return unstable(r, a) ? 1 : 0;
  };
  OscillationAnalysis a;
  double k_lo = 0.0, k_hi = 0.0;
  const int first = run(o.kp_min, a);
  if (first != 0) {
    std::ostringstream os;
    os << "the loop is already unstable at the smallest gain tried, K_P = " << o.kp_min
       << (first < 0 ? " (it diverges without oscillating)" : "") << ": lower --kp-min";
    res.reason = os.str();
    return res;
  }
  k_lo = o.kp_min;
  for (double k = o.kp_min * o.growth;; k *= o.growth) {
    if (k > o.kp_max) k = o.kp_max;
    const int v = run(k, a);
    if (v < 0) {
      std::ostringstream os;
      os << "at K_P = " << k
         << " the loop diverges without oscillating (a real closed-loop pole crosses zero): "
         << "no ultimate oscillation to measure";
      res.reason = os.str();
      return res;
    }
    if (v > 0) {
      k_hi = k;
      break;
    }
    k_lo = k;
    if (k >= o.kp_max) {
      std::ostringstream os;
      os << "no sustained oscillation up to K_P = " << o.kp_max << " (last response: " << to_string(a.kind);
      if (a.kind == OscillationKind::kDecaying) os << ", swing growth per period " << a.growth_per_period;
      os << "): the loop's phase lag does not reach -180 deg before the gain bound, so K_U is beyond the "
            "search "
            "range (or infinite)";
      res.reason = os.str();
      res.k_stable = k_lo;
      return res;
    }
  }
  while (k_hi - k_lo > o.rel_tol * k_hi) {
    const double k = 0.5 * (k_lo + k_hi);
    const int v = run(k, a);
    if (v != 0)
      k_hi = k;
    else
      k_lo = k;
  }
  res.k_stable = k_lo;
  res.k_unstable = k_hi;
  res.ku = 0.5 * (k_lo + k_hi);
  (void)run(res.ku, res.at_ku);
  if (res.at_ku.kind == OscillationKind::kNone || !(res.at_ku.period_s > 0.0)) {
    res.reason = "bracketed K_U but the response at K_U shows no measurable oscillation period";
    return res;
  }
  res.tu_s = res.at_ku.period_s;
  res.found = true;
  return res;
}

}  // namespace control::tuning
