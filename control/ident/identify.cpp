#include "control/ident/identify.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "control/linalg/decompositions.hpp"
#include "control/model/kinematics.hpp"
#include "control/model/model.hpp"

namespace control::ident {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr const char* kDof[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
constexpr const char* kAdded[6] = {"X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot"};
constexpr const char* kLin[6] = {"X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r"};
constexpr const char* kQuad[6] = {"X_u|u|", "Y_v|v|", "Z_w|w|", "K_p|p|", "M_q|q|", "N_r|r|"};
constexpr const char* kRate[6] = {"u", "v", "w", "p", "q", "r"};
constexpr double kZ95 = 1.959963984540054;

/// A window [a, b] of samples and what does not depend on the unknowns or on the thruster lag. Every integral
/// is weighted by the window's weight w (Weights), and "Δν" is ∫ẇ-weighted: −∫ẇν.
struct Window {
  std::size_t a = 0, b = 0;
  Vec6 dnu = Vec6::Zero();                                                  ///< −∫ẇν
  Vec6 int_nu = Vec6::Zero();                                               ///< ∫wν
  Vec6 int_qnu = Vec6::Zero();                                              ///< ∫w|ν|ν
  Vec6 int_crb = Vec6::Zero();                                              ///< ∫wC_RB(ν)ν
  /// ∫wC_A(ν)ν per unit added mass: column i for M_A = e_i e_iᵀ. C_A(ν)ν is linear in M_A's diagonal, so a
  /// fit's ∫wC_A(ν)ν for any added mass a is this times a (the fit's passes and thruster-lag grid reuse it).
  Mat6 int_ca_unit = Mat6::Zero();
  RestoringRegressors int_g = RestoringRegressors::Zero();                  ///< ∫wG(η)
  Vec6 offdiag = Vec6::Zero();                                              ///< Σ_{k≠j} M_RB,jk Δν_k
};

/// The window's weight w(t): 0 at both ends, rising linearly to 1 over the first `ramp` steps and falling
/// over the last (ramp 0: w = 1, the plain integral). Multiplying the equation by w and integrating by parts,
/// ∫w M ν̇ = −M ∫ẇ ν: with ramps, the velocity enters as the difference of its means over the two ramps
/// instead of two single samples, so the estimate's rate noise in that term drops by about √ramp.
struct Weights {
  std::vector<double> dnu;    ///< per sample of the window: −∫ẇν = Σ dnu_i ν_i
  std::vector<double> integ;  ///< per sample: ∫wf = Σ integ_i f_i (trapezoid)
  std::vector<double> step;   ///< per step (sample i to i + 1): ∫w over it
};

Weights make_weights(std::size_t len, std::size_t ramp, double dt) {
  Weights w;
  w.dnu.assign(len + 1, 0.0);
  w.integ.assign(len + 1, 0.0);
  w.step.assign(len, 0.0);
  if (ramp == 0) {
    w.dnu.front() = -1.0;
    w.dnu.back() = 1.0;
    for (std::size_t i = 0; i <= len; ++i) w.integ[i] = (i == 0 || i == len) ? 0.5 * dt : dt;
    for (std::size_t i = 0; i < len; ++i) w.step[i] = dt;
    return w;
  }
  std::vector<double> wt(len + 1, 1.0);
  const double r = static_cast<double>(ramp);
  for (std::size_t i = 0; i <= len; ++i)
    wt[i] = std::min({1.0, static_cast<double>(i) / r, static_cast<double>(len - i) / r});
  for (std::size_t i = 0; i <= len; ++i) w.integ[i] = dt * wt[i];  // w is 0 at both ends
  for (std::size_t i = 0; i < len; ++i) {
    w.step[i] = 0.5 * dt * (wt[i] + wt[i + 1]);
    // ẇ over step i is (wt[i+1] − wt[i]) / dt; −∫ẇν over it by the trapezoid.
    const double dw = wt[i + 1] - wt[i];
    w.dnu[i] -= 0.5 * dw;
    w.dnu[i + 1] -= 0.5 * dw;
  }
  return w;
}

/// One column of a DoF's regression.
struct Column {
  std::string name, unit;
  double prior = 0.0;
  bool fixed = false;  ///< kept at the prior (moved to the right-hand side)
  VectorXd x;
};

struct Solved {
  VectorXd theta, ci;  ///< over all columns (fixed ones: prior, ci 0)
  double rss = 0.0;
  std::size_t dof = 0;  ///< rows − free columns
  double residual_rms = 0.0, y_rms = 0.0;
};

Solved solve(const std::vector<Column>& cols, const VectorXd& y, double weight_s) {
  const Eigen::Index n = y.size();
  std::vector<int> free;
  VectorXd rhs = y;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (cols[c].fixed)
      rhs -= cols[c].prior * cols[c].x;
    else
      free.push_back(static_cast<int>(c));
  }
  const auto p = static_cast<Eigen::Index>(free.size());
  MatrixXd a(n, p);
  for (Eigen::Index k = 0; k < p; ++k)
    a.col(k) = cols[static_cast<std::size_t>(free[static_cast<std::size_t>(k)])].x;
  // Columns scaled to unit norm before the QR: Δν, ∫ν and ∫|ν|ν differ by orders of magnitude.
  VectorXd scale = a.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < p; ++k)
    if (scale(k) > 0) a.col(k) /= scale(k);
  Solved s;
  s.theta = VectorXd::Zero(static_cast<Eigen::Index>(cols.size()));
  s.ci = VectorXd::Zero(static_cast<Eigen::Index>(cols.size()));
  VectorXd th = VectorXd::Zero(p);
  MatrixXd cov = MatrixXd::Zero(p, p);
  if (p > 0) {
    const linalg::LeastSquares ls = linalg::least_squares(a, rhs);
    th = ls.x.col(0);
    VectorXd r = rhs;
    for (Eigen::Index k = 0; k < p; ++k) r -= th(k) * a.col(k);
    s.rss = r.squaredNorm();
    s.dof = static_cast<std::size_t>(std::max<Eigen::Index>(n - p, 1));
    // (AᵀA)⁻¹σ² where A has full column rank; AᵀA column by column (p ≤ 5): no general matrix product here.
    MatrixXd ata(p, p);
    for (Eigen::Index i = 0; i < p; ++i)
      for (Eigen::Index k = 0; k < p; ++k) ata(i, k) = a.col(i).dot(a.col(k));
    const double sigma2 = s.rss / static_cast<double>(s.dof);
    cov = ls.rank == p ? MatrixXd(linalg::least_squares(ata, MatrixXd::Identity(p, p)).x * sigma2)
                       : MatrixXd(MatrixXd::Constant(p, p, std::numeric_limits<double>::infinity()));
  } else {
    s.rss = rhs.squaredNorm();
    s.dof = static_cast<std::size_t>(n);
  }
  for (std::size_t c = 0; c < cols.size(); ++c) s.theta(static_cast<Eigen::Index>(c)) = cols[c].prior;
  for (Eigen::Index k = 0; k < p; ++k) {
    const auto c = static_cast<Eigen::Index>(free[static_cast<std::size_t>(k)]);
    s.theta(c) = th(k) / scale(k);
    s.ci(c) = kZ95 * std::sqrt(std::max(cov(k, k), 0.0)) / scale(k);
  }
  s.residual_rms = std::sqrt(s.rss / static_cast<double>(std::max<Eigen::Index>(n, 1))) / weight_s;
  s.y_rms = std::sqrt(y.squaredNorm() / static_cast<double>(std::max<Eigen::Index>(n, 1))) / weight_s;
  return s;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

RestoringRegressors restoring_regressors(const Vec6& eta) noexcept {
  const double sp = std::sin(eta(3)), cp = std::cos(eta(3)), st = std::sin(eta(4)), ct = std::cos(eta(4));
  // Columns: ρ = [W − B, x_gW − x_bB, y_gW − y_bB, z_gW − z_bB]
  RestoringRegressors r = RestoringRegressors::Zero();
  r(0, 0) = st;
  r(1, 0) = -ct * sp;
  r(2, 0) = -ct * cp;
  r(3, 2) = -ct * cp;
  r(3, 3) = ct * sp;
  r(4, 1) = ct * cp;
  r(4, 3) = st;
  r(5, 1) = -ct * sp;
  r(5, 2) = -st;
  return r;
}

Result identify(const std::vector<Sample>& s, const VehicleParams& prior, const Options& opt) {
  const auto usable =
      static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](const Sample& x) { return x.usable; }));
  if (usable < 100)
    throw std::invalid_argument("the logs hold " + std::to_string(usable) +
                                " usable steps (thrusters armed, none failed): need at least 100");
  std::vector<double> dts;
  for (std::size_t k = 1; k < s.size(); ++k) dts.push_back(s[k].t_s - s[k - 1].t_s);
  std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2), dts.end());
  const double dt = dts[dts.size() / 2];
  if (!(dt > 0.0 && dt < 1.0))
    throw std::invalid_argument("the log's step is " + fmt(dt) + " s: not a control loop's");
  const auto len = static_cast<std::size_t>(std::max(2.0, std::round(opt.window_s / dt)));
  const double window_s = static_cast<double>(len) * dt;
  const auto ramp = std::min(static_cast<std::size_t>(std::max(0.0, std::round(opt.ramp_s / dt))), len / 2);
  const Weights wts = make_weights(len, ramp, dt);
  // The window equation's residual as a mean force: over ∫w (the window's length when ramp is 0).
  double weight_s = 0.0;
  for (double h : wts.step) weight_s += h;

  const Model model(prior);
  const Mat6& mrb = model.M_rb();
  std::vector<Window> win;
  for (std::size_t a = 0; a + len < s.size();) {
    bool ok = true;
    std::size_t bad = a;
    for (std::size_t k = a; k <= a + len && ok; ++k) {
      const bool gap = k > a && std::abs(s[k].t_s - s[k - 1].t_s - dt) > 0.5 * dt;
      if (!s[k].usable || gap) {
        ok = false;
        bad = k;
      }
    }
    if (!ok) {
      a = bad + 1;
      continue;
    }
    Window w;
    w.a = a;
    w.b = a + len;
    for (std::size_t k = a; k <= w.b; ++k) {
      const double h = wts.integ[k - a];
      const Vec6& nu = s[k].nu;
      w.dnu += wts.dnu[k - a] * nu;
      w.int_nu += h * nu;
      w.int_qnu += h * nu.cwiseAbs().cwiseProduct(nu);
      w.int_crb += h * coriolis_force(mrb, nu);
      for (int i = 0; i < 6; ++i) w.int_ca_unit.col(i) += h * coriolis_force_diagonal(Vec6::Unit(i), nu);
      // The attitude at the rates' time: the estimate's taken back by its lead along the Euler rates.
      Vec6 eta = s[k].eta;
      if (s[k].attitude_lead_s != 0.0)
        eta.segment<3>(3) -= s[k].attitude_lead_s * (euler_rate_map(eta(3), eta(4)).t * nu.tail<3>());
      w.int_g += h * restoring_regressors(eta);
    }
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        if (k != j) w.offdiag(j) += mrb(j, k) * w.dnu(k);
    win.push_back(w);
    a += len;
  }
  const auto n = static_cast<Eigen::Index>(win.size());
  if (n < 20)
    throw std::invalid_argument("the logs hold " + std::to_string(win.size()) + " windows of " +
                                fmt(window_s) + " s with the thrusters armed: need at least 20");

  // The ρ of the prior (ρ = r_g W − r_b B).
  const double wb0 = prior.weight_n - prior.buoyancy_n;
  const Vec3 rho0 = prior.cg_m * prior.weight_n - prior.cb_m * prior.buoyancy_n;

  Result res;
  res.samples = s.size();
  struct Fit {
    std::array<Solved, 6> dof;
    double wb = 0.0, wb_ci = 0.0;
    Vec3 rho = Vec3::Zero(), rho_ci = Vec3::Zero();
    Vec6 added = Vec6::Zero();
  };
  // Everything for one thruster time constant.
  const auto fit_at = [&](double tc) {
    // Exact mean over each step of the first-order lag of the step-held commanded wrench.
    std::vector<Vec6> tau_bar(s.size());
    Vec6 f = Vec6::Zero();
    const double e = tc > 0.0 ? std::exp(-dt / tc) : 0.0;
    const double mean_share = tc > 0.0 ? tc / dt * (1.0 - e) : 0.0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      tau_bar[k] = s[k].tau_cmd + (f - s[k].tau_cmd) * mean_share;
      f = s[k].tau_cmd + (f - s[k].tau_cmd) * e;
    }
    std::vector<Vec6> int_tau(win.size(), Vec6::Zero());
    for (std::size_t w = 0; w < win.size(); ++w)
      for (std::size_t k = win[w].a; k < win[w].b; ++k) int_tau[w] += wts.step[k - win[w].a] * tau_bar[k];

    Fit fit;
    fit.added = prior.added_mass;
    fit.wb = wb0;
    fit.rho = rho0;
    for (int iter = 0; iter < 2; ++iter) {
      // C_A(ν)ν with the added mass of the previous pass.
      std::vector<Vec6> int_ca(win.size());
      for (std::size_t w = 0; w < win.size(); ++w) int_ca[w] = win[w].int_ca_unit * fit.added;
      // Heave first (W − B), then roll and pitch (ρ), then the others with those known.
      for (int j : {2, 3, 4, 0, 1, 5}) {
        std::vector<Column> cols;
        const auto col = [&](std::string name, std::string unit, double pr, auto get) {
          Column c;
          c.name = std::move(name);
          c.unit = std::move(unit);
          c.prior = pr;
          c.fixed = !opt.dofs[static_cast<std::size_t>(j)];
          for (const std::string& k : opt.keep)
            if (k == c.name) c.fixed = true;
          c.x.resize(n);
          for (Eigen::Index w = 0; w < n; ++w) c.x(w) = get(win[static_cast<std::size_t>(w)]);
          cols.push_back(std::move(c));
        };
        const bool lin = j < 3;
        col(kAdded[j], lin ? "kg" : "kg·m²", prior.added_mass(j) + mrb(j, j),
            [j](const Window& w) { return w.dnu(j); });
        col(kLin[j], lin ? "N·s/m" : "N·m·s/rad", prior.linear_damping(j),
            [j](const Window& w) { return w.int_nu(j); });
        col(kQuad[j], lin ? "N·s²/m²" : "N·m·s²/rad²", prior.quadratic_damping(j),
            [j](const Window& w) { return w.int_qnu(j); });
        VectorXd y(n);
        for (Eigen::Index w = 0; w < n; ++w) {
          const Window& wi = win[static_cast<std::size_t>(w)];
          y(w) = int_tau[static_cast<std::size_t>(w)](j) - wi.offdiag(j) - wi.int_crb(j) -
                 int_ca[static_cast<std::size_t>(w)](j);
        }
        // Restoring: fitted where this DoF carries it, known (from the fits before) elsewhere.
        const auto known_g = [&](int i, double value) {
          for (Eigen::Index w = 0; w < n; ++w) y(w) -= value * win[static_cast<std::size_t>(w)].int_g(j, i);
        };
        if (j == 2) {
          col("W-B", "N", wb0, [](const Window& w) { return w.int_g(2, 0); });
        } else if (j == 3) {
          known_g(0, fit.wb);
          col("rho_y", "N·m", rho0(1), [](const Window& w) { return w.int_g(3, 2); });
          col("rho_z", "N·m", rho0(2), [](const Window& w) { return w.int_g(3, 3); });
        } else if (j == 4) {
          known_g(0, fit.wb);
          col("rho_x", "N·m", rho0(0), [](const Window& w) { return w.int_g(4, 1); });
          col("rho_z", "N·m", rho0(2), [](const Window& w) { return w.int_g(4, 3); });
        } else {
          known_g(0, fit.wb);
          known_g(1, fit.rho(0));
          known_g(2, fit.rho(1));
          known_g(3, fit.rho(2));
        }
        Solved so = solve(cols, y, weight_s);
        fit.added(j) = so.theta(0) - mrb(j, j);
        if (j == 2) {
          fit.wb = so.theta(3);
          fit.wb_ci = so.ci(3);
        } else if (j == 3 || j == 4) {
          const int i = j == 3 ? 1 : 0;
          fit.rho(i) = so.theta(3);
          fit.rho_ci(i) = so.ci(3);
        }
        fit.dof[static_cast<std::size_t>(j)] = std::move(so);
      }
      // ρ_z from roll and pitch, weighted by their variances.
      const Solved& r = fit.dof[3];
      const Solved& p = fit.dof[4];
      const double vr = r.ci(4) * r.ci(4), vp = p.ci(4) * p.ci(4);
      if (vr > 0 && vp > 0) {
        fit.rho(2) = (r.theta(4) / vr + p.theta(4) / vp) / (1 / vr + 1 / vp);
        fit.rho_ci(2) = 1.0 / std::sqrt(1 / vr + 1 / vp);
      } else if (vr > 0 || vp > 0) {
        fit.rho(2) = vr > 0 ? r.theta(4) : p.theta(4);
        fit.rho_ci(2) = std::sqrt(vr > 0 ? vr : vp);
      } else {
        fit.rho(2) = rho0(2);
      }
    }
    return fit;
  };

  // The thruster lag: the time constant of least residual (each DoF's residual in units of its own noise),
  // with the interval where that criterion stays within χ²₁(95 %) = 3.84 of its least value.
  std::vector<double> grid{prior.thruster_time_constant_s};
  if (opt.fit_time_constant) {
    grid.clear();
    for (double tc = 0.0; tc <= opt.max_time_constant_s + 1e-12; tc += opt.time_constant_step_s)
      grid.push_back(tc);
  }
  std::vector<std::array<double, 6>> rss(grid.size());
  std::size_t best = 0;
  {
    std::vector<Fit> fits;
    fits.reserve(grid.size());
    for (std::size_t g = 0; g < grid.size(); ++g) {
      fits.push_back(fit_at(grid[g]));
      for (int j = 0; j < 6; ++j)
        rss[g][static_cast<std::size_t>(j)] = fits.back().dof[static_cast<std::size_t>(j)].rss;
    }
    const auto crit = [&](std::size_t g, const std::array<double, 6>& sigma2) {
      double c = 0.0;
      for (int j = 0; j < 6; ++j)
        if (opt.dofs[static_cast<std::size_t>(j)] && sigma2[static_cast<std::size_t>(j)] > 0)
          c += rss[g][static_cast<std::size_t>(j)] / sigma2[static_cast<std::size_t>(j)];
      return c;
    };
    std::array<double, 6> min_rss{};
    for (int j = 0; j < 6; ++j) {
      min_rss[static_cast<std::size_t>(j)] = std::numeric_limits<double>::infinity();
      for (auto& r : rss)
        min_rss[static_cast<std::size_t>(j)] =
            std::min(min_rss[static_cast<std::size_t>(j)], r[static_cast<std::size_t>(j)]);
    }
    for (std::size_t g = 1; g < grid.size(); ++g)
      if (crit(g, min_rss) < crit(best, min_rss)) best = g;
    std::array<double, 6> sigma2{};
    for (int j = 0; j < 6; ++j)
      sigma2[static_cast<std::size_t>(j)] =
          rss[best][static_cast<std::size_t>(j)] /
          static_cast<double>(fits[best].dof[static_cast<std::size_t>(j)].dof);
    const double c0 = crit(best, sigma2);
    std::size_t lo = best, hi = best;
    while (lo > 0 && crit(lo - 1, sigma2) - c0 <= 3.84) --lo;
    while (hi + 1 < grid.size() && crit(hi + 1, sigma2) - c0 <= 3.84) ++hi;
    res.time_constant_s = grid[best];
    res.time_constant_lo_s = grid[lo];
    res.time_constant_hi_s = grid[hi];
    const Fit& f = fits[best];

    // Estimates, the vehicle and the excitation checks.
    VehicleParams& v = res.vehicle;
    v = prior;
    for (int j = 0; j < 6; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const Solved& so = f.dof[ju];
      DofFit& df = res.dofs[ju];
      df.fitted = opt.dofs[ju];
      df.windows = win.size();
      for (const Window& w : win)
        for (std::size_t k = w.a; k <= w.b; ++k) df.peak_rate = std::max(df.peak_rate, std::abs(s[k].nu(j)));
      df.residual_rms = so.residual_rms;
      df.residual_pct = so.y_rms > 0 ? 100.0 * so.residual_rms / so.y_rms : 0.0;
      const bool lin = j < 3;
      const std::string rate_unit = lin ? "m/s" : "rad/s";
      const auto add = [&](std::string name, std::string unit, double value, double ci, double pr,
                           bool fitted) {
        Estimate e;
        e.name = std::move(name);
        e.unit = std::move(unit);
        e.value = value;
        e.ci95 = ci;
        e.prior = pr;
        e.fitted = fitted && ci > 0.0;
        if (e.fitted) {
          if (df.peak_rate < 0.02) {
            e.excited = false;
            e.why = std::string(kDof[j]) + " never moved (peak |" + kRate[j] + "| " + fmt(df.peak_rate) +
                    " " + rate_unit + " in the logs): fly the identification manoeuvre's " + kDof[j] +
                    " segments";
          } else if (!(ci <= opt.max_rel_ci * std::abs(value))) {
            e.excited = false;
            e.why = "95 % interval ±" + fmt(ci) + " is " + fmt(100.0 * ci / std::abs(value)) +
                    " % of the estimate " + fmt(value) + " (limit " + fmt(100.0 * opt.max_rel_ci) +
                    " %): the " + kDof[j] +
                    " motion in the logs does not excite it (fly doublets at several speeds and a chirp)";
          } else if (!(value > 0.0)) {
            e.excited = false;
            e.why = "fits " + fmt(value) + ", not physical (must be > 0): the " + kDof[j] +
                    " motion does not excite it";
          }
        }
        res.estimates.push_back(e);
        if (e.fitted && !e.excited) res.not_excited.push_back(e.name + ": " + e.why);
      };
      const std::string sname = std::string(" ") + kDof[j] + " (";
      add("added mass" + sname + kAdded[j] + ")", lin ? "kg" : "kg·m²", f.added(j), so.ci(0),
          prior.added_mass(j), df.fitted);
      add("linear damping" + sname + kLin[j] + ")", lin ? "N·s/m" : "N·m·s/rad", so.theta(1), so.ci(1),
          prior.linear_damping(j), df.fitted);
      add("quadratic damping" + sname + kQuad[j] + ")", lin ? "N·s²/m²" : "N·m·s²/rad²", so.theta(2),
          so.ci(2), prior.quadratic_damping(j), df.fitted);
      if (df.fitted && so.ci(0) > 0) v.added_mass(j) = f.added(j);
      if (df.fitted && so.ci(1) > 0) v.linear_damping(j) = so.theta(1);
      if (df.fitted && so.ci(2) > 0) v.quadratic_damping(j) = so.theta(2);
    }
    // Net buoyancy and the centre of gravity: r_g = (ρ + r_b B) / W with W from the file (weigh the vehicle).
    if (opt.dofs[2]) {
      Estimate e;
      e.name = "net buoyancy (W-B)";
      e.unit = "N";
      e.value = f.wb;
      e.ci95 = f.wb_ci;
      e.prior = wb0;
      e.fitted = f.wb_ci > 0;
      if (e.fitted && !(f.wb_ci <= opt.max_buoyancy_ci_n)) {
        e.excited = false;
        e.why = "95 % interval ±" + fmt(f.wb_ci) + " N (limit " + fmt(opt.max_buoyancy_ci_n) +
                " N): hold depth longer or fly the heave segments";
        res.not_excited.push_back(e.name + ": " + e.why);
      }
      res.estimates.push_back(e);
      if (e.fitted) v.buoyancy_n = v.weight_n - f.wb;
    }
    const char* axis[3] = {"x", "y", "z"};
    const bool have[3] = {opt.dofs[4], opt.dofs[3], opt.dofs[3] || opt.dofs[4]};
    for (int i = 0; i < 3; ++i) {
      if (!have[i]) continue;
      Estimate e;
      e.name = std::string("CG offset from CB ") + axis[i] + " (r_g - r_b)";
      e.unit = "m";
      const double rg = (f.rho(i) + prior.cb_m(i) * v.buoyancy_n) / v.weight_n;
      e.value = rg - prior.cb_m(i);
      e.ci95 = f.rho_ci(i) / v.weight_n;
      e.prior = prior.cg_m(i) - prior.cb_m(i);
      e.fitted = f.rho_ci(i) > 0;
      if (e.fitted && !(e.ci95 <= opt.max_cg_ci_m)) {
        e.excited = false;
        e.why = "95 % interval ±" + fmt(e.ci95) + " m (limit " + fmt(opt.max_cg_ci_m) + " m): fly the " +
                (i == 0   ? "pitch"
                 : i == 1 ? "roll"
                          : "roll and pitch") +
                " segments";
        res.not_excited.push_back(e.name + ": " + e.why);
      }
      res.estimates.push_back(e);
      if (e.fitted) v.cg_m(i) = rg;
    }
    if (opt.fit_time_constant) {
      Estimate e;
      e.name = "thruster time constant";
      e.unit = "s";
      e.value = res.time_constant_s;
      e.ci95 = 0.5 * (res.time_constant_hi_s - res.time_constant_lo_s);
      e.prior = prior.thruster_time_constant_s;
      e.fitted = true;
      const bool at_edge = best + 1 == grid.size();
      if (at_edge || res.time_constant_hi_s - res.time_constant_s > opt.max_time_constant_ci_s ||
          res.time_constant_s - res.time_constant_lo_s > opt.max_time_constant_ci_s) {
        e.excited = false;
        e.why = "95 % interval [" + fmt(res.time_constant_lo_s) + ", " + fmt(res.time_constant_hi_s) +
                "] s on the grid 0…" + fmt(opt.max_time_constant_s) +
                " s: the logs do not tell the lag (fly the chirps)";
        res.not_excited.push_back(e.name + ": " + e.why);
      }
      res.estimates.push_back(e);
      v.thruster_time_constant_s = res.time_constant_s;
    }
  }
  return res;
}

}  // namespace control::ident
