#include "core/solvers/homography.h"

#include "core/solvers/decompositions.h"

#include <Eigen/Eigenvalues>
#include <glog/logging.h>

#include <cmath>

namespace calib {
namespace {

// Ratio of the second to the first singular value of a centred 2-D point set
// below which the set is a line (then no homography is fixed): far above the
// 1e-16 round-off of a true line, far below any real board.
constexpr double kCollinearRatio = 1e-6;
// Ratio of the 8th to the 1st singular value of the normalized 2N x 9 system
// below which the null space is more than one-dimensional: the normalized
// system of a valid configuration has all its first 8 singular values
// O(0.1..1).
constexpr double kRankRatio = 1e-9;

// The similarity of H&Z Algorithm 4.2 step (i) for one point set: centroid to
// the origin, mean distance sqrt(2). False when the points coincide or lie on a
// line.
bool NormalizingTransform(const std::vector<Eigen::Vector2d>& points,
                          const char* name,
                          Eigen::Matrix3d* transform,
                          std::string* why) {
  const double n = static_cast<double>(points.size());
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) centroid += p;
  centroid /= n;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  double mean_distance = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d d = p - centroid;
    scatter.noalias() += d * d.transpose();
    mean_distance += d.norm();
  }
  mean_distance /= n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver;
  solver.computeDirect(scatter, Eigen::EigenvaluesOnly);
  const double first = std::sqrt(std::max(0.0, solver.eigenvalues()(1)));
  const double second = std::sqrt(std::max(0.0, solver.eigenvalues()(0)));
  if (!(mean_distance > 0.0) || !(first > 0.0)) {
    *why = std::string("all ") + name + " coincide";
    return false;
  }
  if (!(second > kCollinearRatio * first)) {
    *why = std::string("the ") + name +
           " are collinear: a homography needs points spanning the plane";
    return false;
  }
  const double scale = std::sqrt(2.0) / mean_distance;
  *transform << scale, 0.0, -scale * centroid.x(), 0.0, scale,
      -scale * centroid.y(), 0.0, 0.0, 1.0;
  return true;
}

}  // namespace

std::optional<Eigen::Matrix3d> EstimateHomography(
    const std::vector<Eigen::Vector2d>& p_on_plane,
    const std::vector<Eigen::Vector2d>& pixels,
    std::string* why) {
  const auto fail =
      [&](const std::string& reason) -> std::optional<Eigen::Matrix3d> {
    VLOG(1) << "homography: " << reason;
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  if (p_on_plane.size() != pixels.size()) {
    return fail("plane points and pixels differ in number (" +
                std::to_string(p_on_plane.size()) + " vs " +
                std::to_string(pixels.size()) + ")");
  }
  const int n = static_cast<int>(p_on_plane.size());
  if (n < 4) {
    return fail("needs at least 4 point correspondences, got " +
                std::to_string(n));
  }
  for (int i = 0; i < n; ++i) {
    if (!p_on_plane[i].allFinite() || !pixels[i].allFinite()) {
      return fail("point " + std::to_string(i) + " is not finite");
    }
  }
  std::string reason;
  Eigen::Matrix3d t_plane, t_pixels;
  if (!NormalizingTransform(p_on_plane, "plane points", &t_plane, &reason) ||
      !NormalizingTransform(pixels, "pixels", &t_pixels, &reason)) {
    return fail(reason);
  }
  // H&Z eq. (4.3) with w' = 1, the two independent rows per correspondence,
  // written for h = [row 0; row 1; row 2] of H:
  //   [ x^T   0^T  -u x^T ] h = 0
  //   [ 0^T   x^T  -v x^T ] h = 0.
  // Dynamic-size (MatrixXd) rather than Dynamic x 9: JacobiSVD of a fixed
  // column count also instantiates its QR preconditioner for the 9 x Dynamic
  // transpose, and made this small file one of the slowest of the project to
  // compile (27 s at -O3); the MatrixXd one is compiled once for all its users
  // (core/solvers/decompositions.h).
  Eigen::MatrixXd a(2 * n, 9);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x = t_plane * p_on_plane[i].homogeneous();
    const Eigen::Vector3d y = t_pixels * pixels[i].homogeneous();
    a.row(2 * i) << x.transpose(), Eigen::RowVector3d::Zero(),
        -y.x() * x.transpose();
    a.row(2 * i + 1) << Eigen::RowVector3d::Zero(), x.transpose(),
        -y.y() * x.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();  // descending, min(2n, 9) values
  if (!(sigma(7) > kRankRatio * sigma(0))) {
    return fail(
        "the correspondences do not fix a homography (degenerate "
        "configuration, e.g. 3 of 4 points on a line)");
  }
  const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
  Eigen::Matrix3d h_normalized;
  h_normalized << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  // H&Z Algorithm 4.2 (iii): denormalize.
  Eigen::Matrix3d homography = t_pixels.inverse() * h_normalized * t_plane;
  homography /= homography.norm();
  int positive = 0;
  for (int i = 0; i < n; ++i) {
    if (homography.row(2).dot(p_on_plane[i].homogeneous()) > 0.0) ++positive;
  }
  if (positive != 0 && positive != n) {
    return fail(
        "the points lie on both sides of the plane's line at infinity: no "
        "camera sees such a set");
  }
  if (positive == 0) homography = -homography;
  if (!homography.allFinite()) return fail("the homography is not finite");
  return homography;
}

}  // namespace calib
