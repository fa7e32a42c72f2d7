#include "control/estimation/mag_fit.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>

#include "control/linalg/decompositions.hpp"

namespace control {

const char* to_string(MagFitStatus s) noexcept {
  switch (s) {
    case MagFitStatus::kOk:
      return "ok";
    case MagFitStatus::kTooFewSamples:
      return "too few samples";
    case MagFitStatus::kDegenerate:
      return "degenerate samples (all in a plane or a cone: turn the vehicle in roll and pitch too)";
    case MagFitStatus::kNotAnEllipsoid:
      return "the fitted quadric is not an ellipsoid";
    case MagFitStatus::kImplausibleField:
      return "fitted semi-axes outside 5-500 uT: not the Earth field seen under many attitudes (vehicle kept "
             "still?)";
    case MagFitStatus::kPoorCoverage:
      return "poor attitude coverage (turn the vehicle through roll, pitch and yaw)";
    case MagFitStatus::kPoorFit:
      return "residual too large (field not constant during the recording?)";
  }
  return "?";
}

namespace {
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

Vec9 design_row(const Vec3& p) noexcept {
  Vec9 d;
  d << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), 2 * p.x() * p.y(), 2 * p.x() * p.z(), 2 * p.y() * p.z(),
      2 * p.x(), 2 * p.y(), 2 * p.z();
  return d;
}

/// 6 face and 8 corner directions of a cube.
std::array<Vec3, 14> cells() noexcept {
  std::array<Vec3, 14> c;
  std::size_t k = 0;
  for (int a = 0; a < 3; ++a)
    for (int s : {-1, 1}) {
      Vec3 v = Vec3::Zero();
      v(a) = s;
      c[k++] = v;
    }
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) c[k++] = Vec3(sx, sy, sz).normalized();
  return c;
}
}  // namespace

MagFitResult fit_magnetometer(std::span<const Vec3> raw, const MagFitOptions& opt) {
  MagFitResult r;
  r.samples = raw.size();
  if (raw.size() < std::max<std::size_t>(opt.min_samples, 9)) return r;

  // Centre and scale first: the quadric's normal equations mix powers 1 and 2 of the coordinates.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : raw) mean += p;
  mean /= static_cast<double>(raw.size());
  double ms = 0.0;
  for (const Vec3& p : raw) ms += (p - mean).squaredNorm();
  const double scale = std::sqrt(ms / static_cast<double>(raw.size()));
  if (!(scale > 1e-9)) {
    r.status = MagFitStatus::kDegenerate;
    return r;
  }
  Mat9 n = Mat9::Zero();
  Vec9 rhs = Vec9::Zero();
  for (const Vec3& p : raw) {
    const Vec9 d = design_row((p - mean) / scale);
    n.noalias() += d * d.transpose();
    rhs += d;
  }
  const Eigen::VectorXd n_values = linalg::symmetric_eigenvalues(n);
  if (n_values(0) < 1e-9 * n_values(8)) {
    r.status = MagFitStatus::kDegenerate;
    return r;
  }
  const Vec9 v = n.ldlt().solve(rhs);
  Mat3 m;
  m << v(0), v(3), v(4), v(3), v(1), v(5), v(4), v(5), v(2);
  const Vec3 g(v(6), v(7), v(8));
  if (!(linalg::symmetric_eigenvalues(m).minCoeff() > 0)) {
    r.status = MagFitStatus::kNotAnEllipsoid;
    return r;
  }
  const Vec3 c = -m.inverse() * g;  // centre in scaled coordinates
  const double k = 1.0 + c.dot(m * c);
  if (!(k > 0)) {
    r.status = MagFitStatus::kNotAnEllipsoid;
    return r;
  }
  // Back to µT: (x − b)ᵀ Q (x − b) = 1 with b = mean + scale·c and Q = M / (k·scale²).
  const Vec3 b = mean + scale * c;
  const Mat3 q = m / (k * scale * scale);
  const linalg::SymmetricEigen qe = linalg::symmetric_eigen(q);
  const Vec3 q_values = qe.values;
  const Mat3 q_vectors = qe.vectors;
  const Vec3 semi = q_values.cwiseSqrt().cwiseInverse();  // semi-axes
  r.axis_ratio = semi.maxCoeff() / semi.minCoeff();
  r.radius_ut = opt.field_ut > 0 ? opt.field_ut : std::cbrt(semi(0) * semi(1) * semi(2));
  const Mat3 q_sqrt =
      q_vectors * q_values.cwiseSqrt().asDiagonal() * q_vectors.transpose();
  r.calibration.hard_iron_ut = b;
  r.calibration.soft_iron = r.radius_ut * q_sqrt;
  if (semi.minCoeff() < 5.0 || semi.maxCoeff() > 500.0) {
    r.status = MagFitStatus::kImplausibleField;
    return r;
  }

  const std::array<Vec3, 14> dirs = cells();
  std::array<std::size_t, 14> count{};
  double sq = 0.0;
  for (const Vec3& p : raw) {
    const Vec3 u = r.calibration.soft_iron * (p - b);
    const double norm = u.norm();
    sq += (norm / r.radius_ut - 1.0) * (norm / r.radius_ut - 1.0);
    std::size_t best = 0;
    double best_dot = -2.0;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const double dot = dirs[i].dot(u) / norm;
      if (dot > best_dot) {
        best_dot = dot;
        best = i;
      }
    }
    ++count[best];
  }
  r.residual_pct = 100.0 * std::sqrt(sq / static_cast<double>(raw.size()));
  // A cell counts when it holds a fair share of its expected samples (a few stray points do not make
  // coverage).
  const double expected = static_cast<double>(raw.size()) / dirs.size();
  std::size_t filled = 0;
  for (std::size_t c14 : count) filled += static_cast<double>(c14) >= std::max(3.0, 0.1 * expected) ? 1 : 0;
  r.coverage = static_cast<double>(filled) / dirs.size();
  if (r.coverage < opt.min_coverage) {
    r.status = MagFitStatus::kPoorCoverage;
  } else if (r.residual_pct > opt.max_residual_pct) {
    r.status = MagFitStatus::kPoorFit;
  } else {
    r.status = MagFitStatus::kOk;
  }
  return r;
}

}  // namespace control
