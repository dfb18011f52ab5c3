#pragma once

// The inverse of the distortion of a perspective camera model, by Newton's
// method. Shared by Radtan5Model and Rational8Model; not part of the public
// camera API (use the models' Unproject()).

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>

namespace calib::camera_internal {

// Newton converges quadratically from the distorted point for any lens whose
// distortion is invertible over the image; 20 steps are far more than a
// well-posed pixel needs (typically 3-6), so hitting the limit means no
// solution on the invertible branch.
constexpr int kMaxNewtonIterations = 20;
// The residual |Distort(x) - x_d| at convergence, in normalized image
// coordinates relative to 1 + |x_d|: a few ulps above the round-off of
// evaluating a 6th-degree polynomial, 1e-10 px at f = 1000 px.
constexpr double kNewtonResidualTol = 1e-13;

// Solves Model::Distort(params, undistorted) = distorted for `undistorted`
// (normalized image coordinates, 2 each), starting from `distorted`; once the
// residual is within kNewtonResidualTol, one more step polishes the solution
// to round-off. The 2x2
// Jacobian comes from Model::Distort instantiated with ceres::Jet<double, 2>.
//
// Returns false, leaving `undistorted` untouched, when the iteration does not
// reach kNewtonResidualTol within kMaxNewtonIterations, when it produces a
// non-finite value, or when the solution lies where the distortion folds the
// image over (Jacobian determinant <= 0): that solution is a second preimage
// of the pixel beyond the radius where the radial distortion stops being
// monotonic, not the ray the lens saw.
template <typename Model>
bool UndistortByNewton(const double* params,
                       const double* distorted,
                       double* undistorted) {
  using Jet2 = ceres::Jet<double, 2>;
  Jet2 jet_params[Model::kNumParams];
  for (int i = 0; i < Model::kNumParams; ++i) jet_params[i] = Jet2(params[i]);

  const double tolerance =
      kNewtonResidualTol *
      (1.0 + std::max(std::abs(distorted[0]), std::abs(distorted[1])));
  double x[2] = {distorted[0], distorted[1]};
  for (int iteration = 0; iteration <= kMaxNewtonIterations; ++iteration) {
    const Jet2 jet_x[2] = {Jet2(x[0], 0), Jet2(x[1], 1)};
    Jet2 jet_distorted[2];
    Model::Distort(jet_params, jet_x, jet_distorted);
    const double e0 = jet_distorted[0].a - distorted[0];
    const double e1 = jet_distorted[1].a - distorted[1];
    const double j00 = jet_distorted[0].v[0];
    const double j01 = jet_distorted[0].v[1];
    const double j10 = jet_distorted[1].v[0];
    const double j11 = jet_distorted[1].v[1];
    const double det = j00 * j11 - j01 * j10;
    if (!std::isfinite(e0) || !std::isfinite(e1) || !std::isfinite(det) ||
        det == 0.0) {
      return false;
    }
    const bool converged = std::max(std::abs(e0), std::abs(e1)) <= tolerance;
    x[0] -= (j11 * e0 - j01 * e1) / det;
    x[1] -= (j00 * e1 - j10 * e0) / det;
    if (converged) {
      // The step just taken from a point within the tolerance brings the
      // residual down to round-off (quadratic convergence).
      if (!(det > 0.0)) return false;
      undistorted[0] = x[0];
      undistorted[1] = x[1];
      return true;
    }
  }
  return false;
}

}  // namespace calib::camera_internal
