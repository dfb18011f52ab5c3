#include "core/geometry/point_cloud.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace calib {
namespace {

// Flips `axis` so its largest-magnitude component is positive: eigenvectors
// have no sign of their own, and a fixed rule keeps the frame reproducible.
Eigen::Vector3d CanonicalSign(const Eigen::Vector3d& axis) {
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  return axis[largest] < 0.0 ? Eigen::Vector3d(-axis) : axis;
}

}  // namespace

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points) {
  PrincipalAxes result;
  if (points.empty()) return result;
  const double n = static_cast<double>(points.size());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  result.centroid = sum / n;
  // Two passes (centroid, then the scatter about it): one pass with
  // E[pp^T] - c c^T loses every digit on clouds far from the origin.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d d = p - result.centroid;
    covariance.selfadjointView<Eigen::Lower>().rankUpdate(d);
  }
  covariance = covariance.selfadjointView<Eigen::Lower>();
  covariance /= n;
  // The iterative (QR) solver, not computeDirect: the closed-form cubic loses
  // the small eigenvalues' vectors on thin (near-planar, near-linear) sets.
  if (!covariance.allFinite()) return result;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return result;
  // Eigen sorts ascending; we want descending.
  const Eigen::Vector3d first = CanonicalSign(solver.eigenvectors().col(2));
  const Eigen::Vector3d second = CanonicalSign(solver.eigenvectors().col(1));
  result.axes.col(0) = first;
  result.axes.col(1) = second;
  result.axes.col(2) = first.cross(second).normalized();
  for (int i = 0; i < 3; ++i) {
    // Round-off can make a zero variance slightly negative.
    result.variances[i] = std::max(0.0, solver.eigenvalues()[2 - i]);
  }
  return result;
}

double BoundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 0.0;
  Eigen::Vector3d lo = points.front();
  Eigen::Vector3d hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

}  // namespace calib
