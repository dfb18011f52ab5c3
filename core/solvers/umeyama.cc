#include "core/solvers/umeyama.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace calib {
namespace {

// Spread (RMS distance to the centroid) below which a point set is one point
// (m).
constexpr double kCoincidentSpreadM = 1e-9;
// Ratio of the second to the first singular value of the centred points below
// which a point set is a line: then a rotation about that line is not fixed by
// the data.
constexpr double kCollinearRatio = 1e-6;

// Sums of a point-pair set about fixed reference points (centred near the
// centroids so that downdating stays exact to rounding): count, first moments,
// cross moment, second moment of the source.
struct PairMoments {
  double n = 0.0;
  Eigen::Vector3d sum_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_ts = Eigen::Matrix3d::Zero();  // sum t s^T
  double sum_ss = 0.0;                               // sum |s|^2

  void Add(const Eigen::Vector3d& s, const Eigen::Vector3d& t, double sign) {
    n += sign;
    sum_s += sign * s;
    sum_t += sign * t;
    sum_ts.noalias() += sign * t * s.transpose();
    sum_ss += sign * s.squaredNorm();
  }
};

// Umeyama's closed form from moments about the references ref_s, ref_t; points
// in the moments are relative to them. Returns false when the cross-covariance
// is too weak to fix a rotation (rank < 2).
bool SolveFromMoments(const PairMoments& m,
                      const Eigen::Vector3d& ref_s,
                      const Eigen::Vector3d& ref_t,
                      bool with_scale,
                      Rigid3* target_from_source,
                      double* scale) {
  if (m.n < 3.0) return false;
  const Eigen::Vector3d mean_s = m.sum_s / m.n;
  const Eigen::Vector3d mean_t = m.sum_t / m.n;
  // Umeyama (38): Sigma = 1/n sum (t - mu_t)(s - mu_s)^T.
  const Eigen::Matrix3d sigma = m.sum_ts / m.n - mean_t * mean_s.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d(1) > kCollinearRatio * d(0))) return false;
  // Umeyama (39)-(40): S = diag(1, 1, -1) when det(U) det(V) < 0, which turns a
  // reflection (coplanar points, or noise) into the nearest rotation.
  Eigen::Vector3d s_diag(1.0, 1.0, 1.0);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0)
    s_diag(2) = -1.0;
  const Eigen::Matrix3d rotation =
      svd.matrixU() * s_diag.asDiagonal() * svd.matrixV().transpose();
  double c = 1.0;
  if (with_scale) {
    // Umeyama (36), (42): sigma_s^2 = 1/n sum |s - mu_s|^2, c = tr(D S) /
    // sigma_s^2.
    const double variance_s = m.sum_ss / m.n - mean_s.squaredNorm();
    if (!(variance_s > 0.0)) return false;
    c = d.dot(s_diag) / variance_s;
  }
  // Back to absolute coordinates: t = (ref_t + mu_t) - c R (ref_s + mu_s).
  const Eigen::Vector3d translation =
      (ref_t + mean_t) - c * (rotation * (ref_s + mean_s));
  *target_from_source = Rigid3(Eigen::Quaterniond(rotation), translation);
  if (scale != nullptr) *scale = c;
  return true;
}

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return points.empty()
             ? sum
             : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

// The eigenvalues of a scatter matrix, ascending. The iterative solver, not
// computeDirect: the closed form's error near a double eigenvalue (the two
// zero ones of a line) is about 1e-8 of the largest, which put the second
// singular value of points exactly on a line (20 points along x) at 6e-5 of
// the first, past the collinearity threshold; the iterative one's error is
// ~1e-16 of the largest eigenvalue, far below the threshold (1e-12 of it).
Eigen::Vector3d ScatterEigenvalues(const Eigen::Matrix3d& scatter) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(
      scatter, Eigen::EigenvaluesOnly);
  return solver.eigenvalues();
}

// The degeneracy tests of CheckPointSet on the scatter matrix
// sum (p - mu)(p - mu)^T of n points.
bool CheckScatter(const Eigen::Matrix3d& scatter,
                  size_t n,
                  const std::string& name,
                  std::string* why) {
  const auto fail = [&](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (n < 3) {
    return fail("needs at least 3 point pairs, got " + std::to_string(n));
  }
  if (!scatter.allFinite()) {
    return fail("the " + name +
                " points are too far apart to compute with (coordinates near "
                "the range of a double): check the units");
  }
  const Eigen::Vector3d eigenvalues = ScatterEigenvalues(scatter);
  const double spread =
      std::sqrt(std::max(0.0, eigenvalues.sum()) / static_cast<double>(n));
  if (!(spread > kCoincidentSpreadM)) {
    char spread_text[32];
    std::snprintf(spread_text, sizeof(spread_text), "%.3g", spread);
    return fail("all " + name + " points coincide (spread " + spread_text +
                " m): a rotation needs points at 3 or more places");
  }
  // Singular values of the centred points are the square roots of the scatter
  // eigenvalues.
  const double first = std::sqrt(std::max(0.0, eigenvalues(2)));
  const double second = std::sqrt(std::max(0.0, eigenvalues(1)));
  if (!(second > kCollinearRatio * first)) {
    return fail("the " + name +
                " points are collinear: a rotation about their line is not "
                "determined; add points off that line");
  }
  return true;
}

// sum (p - mu)(p - mu)^T, about the centroid mu (two passes: no precision
// lost for points far from the origin).
Eigen::Matrix3d Scatter(const std::vector<Eigen::Vector3d>& points) {
  const Eigen::Vector3d centroid = Centroid(points);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d d = p - centroid;
    scatter.noalias() += d * d.transpose();
  }
  return scatter;
}

}  // namespace

bool CheckPointSet(const std::vector<Eigen::Vector3d>& points,
                   const std::string& name,
                   std::string* why) {
  return CheckScatter(Scatter(points), points.size(), name, why);
}

Eigen::Vector3d PrincipalSpreads(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d eigenvalues = ScatterEigenvalues(Scatter(points));
  const double n = static_cast<double>(points.size());
  Eigen::Vector3d spreads;
  for (int k = 0; k < 3; ++k)
    spreads[k] = std::sqrt(std::max(0.0, eigenvalues(2 - k)) / n);
  return spreads;
}

std::optional<Rigid3> SeedTargetFromSource(
    const std::vector<Eigen::Vector3d>& source,
    const std::vector<Eigen::Vector3d>& target,
    bool with_scale,
    double* scale,
    std::string* why) {
  CHECK_EQ(source.size(), target.size());
  CHECK(with_scale == false || scale != nullptr);
  const size_t n = source.size();
  const auto fail = [&](const std::string& reason) -> std::optional<Rigid3> {
    VLOG(1) << "closed form: " << reason;
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  if (n < 3)
    return fail("needs at least 3 point pairs, got " + std::to_string(n));
  // Two passes: centroids first, then every second moment about them (the
  // cross-covariance and both scatters, for the degeneracy tests), so that
  // points far from the origin lose no precision.
  const Eigen::Vector3d ref_s = Centroid(source);
  const Eigen::Vector3d ref_t = Centroid(target);
  Eigen::Matrix3d scatter_s = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d scatter_t = Eigen::Matrix3d::Zero();
  PairMoments moments;
  moments.n = static_cast<double>(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d ds = source[i] - ref_s;
    const Eigen::Vector3d dt = target[i] - ref_t;
    scatter_s.noalias() += ds * ds.transpose();
    scatter_t.noalias() += dt * dt.transpose();
    moments.sum_ts.noalias() += dt * ds.transpose();
  }
  // About the centroids the first moments vanish; sum |s|^2 is the trace.
  moments.sum_ss = scatter_s.trace();
  std::string reason;
  if (!CheckScatter(scatter_s, n, "source", &reason) ||
      !CheckScatter(scatter_t, n, "target", &reason)) {
    return fail(reason);
  }
  Rigid3 result;
  double c = 1.0;
  if (!SolveFromMoments(moments, ref_s, ref_t, with_scale, &result, &c)) {
    return fail(
        "the cross-covariance of the two point sets has rank < 2: the sets do "
        "not correspond (or the scale is degenerate)");
  }
  if (scale != nullptr) *scale = c;
  return result;
}

std::vector<double> LeaveOneOutErrors(
    const std::vector<Eigen::Vector3d>& source,
    const std::vector<Eigen::Vector3d>& target,
    const std::vector<bool>& in_subset,
    bool with_scale) {
  CHECK_EQ(source.size(), target.size());
  CHECK_EQ(source.size(), in_subset.size());
  const size_t n = source.size();
  std::vector<double> errors(n, std::numeric_limits<double>::quiet_NaN());
  // References: centroids of the subset.
  Eigen::Vector3d ref_s = Eigen::Vector3d::Zero(),
                  ref_t = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!in_subset[i]) continue;
    ref_s += source[i];
    ref_t += target[i];
    count += 1.0;
  }
  if (count < 3.0) return errors;
  ref_s /= count;
  ref_t /= count;
  PairMoments all;
  for (size_t i = 0; i < n; ++i) {
    if (in_subset[i]) all.Add(source[i] - ref_s, target[i] - ref_t, 1);
  }
  Rigid3 full;
  double full_scale = 1.0;
  const bool full_ok =
      SolveFromMoments(all, ref_s, ref_t, with_scale, &full, &full_scale);
  for (size_t i = 0; i < n; ++i) {
    Rigid3 fit;
    double c = 1.0;
    bool ok;
    if (in_subset[i]) {
      PairMoments reduced = all;
      reduced.Add(source[i] - ref_s, target[i] - ref_t, -1);
      ok = SolveFromMoments(reduced, ref_s, ref_t, with_scale, &fit, &c);
    } else {
      ok = full_ok;
      fit = full;
      c = full_scale;
    }
    if (!ok) continue;
    const Eigen::Vector3d predicted =
        c * (fit.rotation * source[i]) + fit.translation;
    errors[i] = (predicted - target[i]).norm();
  }
  return errors;
}

}  // namespace calib
