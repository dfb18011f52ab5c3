#pragma once

// OpenCV's rational distortion model (CALIB_RATIONAL_MODEL: 8 coefficients),
// which ROS calls `rational_polynomial`. docs/camera_models.md has the
// equations next to the other models; docs/conventions.md the frames and the
// pixel convention.

#include "core/camera/perspective.h"
#include "core/camera/radtan5.h"

#include <array>

namespace calib {

// Perspective projection with a rational radial term and Brown-Conrady
// tangential terms (Claus & Fitzgibbon, "A rational function lens distortion
// model for general cameras", CVPR 2005, for the rational radial idea; the
// exact form is OpenCV's calib3d "Detailed description"):
//   x = X / Z,  y = Y / Z,  r^2 = x^2 + y^2,
//   radial = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6),
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),
//   y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y,
//   u = fx x_d + cx,  v = fy y_d + cy,
// pixel (0, 0) the centre of the top-left pixel. This is exactly
// cv::projectPoints with distCoeffs = [k1, k2, p1, p2, k3, k4, k5, k6].
// With k4 = k5 = k6 = 0 it is Radtan5Model.
//
// Parameters (kNumParams = 12), in this order:
//   [fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6]
// fx..cy in pixels, the rest unitless; the last 8 are OpenCV's distCoeffs
// order and ROS rational_polynomial's D.
struct Rational8Model : PerspectiveModel<Rational8Model> {
  static constexpr int kNumParams = 12;
  // Indices into the parameter vector (libmv's OFFSET_* style).
  enum ParamOffset : int {
    kFx = 0,
    kFy,
    kCx,
    kCy,
    kK1,
    kK2,
    kP1,
    kP2,
    kK3,
    kK4,
    kK5,
    kK6
  };

  // Registry traits (model_traits.h).
  static constexpr const char* kName = "rational8";
  static constexpr const char* kRosName = "rational_polynomial";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  static constexpr std::array<int, 5> kOpenCvLengths = {4, 5, 8, 12, 14};
  static constexpr int kOpenCvMinLength = 0;
  static constexpr std::array<double, kNumParams> kTypicalParams640x480 = {
      // Radial (1 - 0.1 r^2 + 0.02 r^4) / (1 + 0.15 r^2) ~ 1 - 0.25 r^2: the
      // same barrel as radtan5's, in the rational form.
      520.0,
      520.0,
      319.5,
      239.5,
      -0.1,
      0.02,
      0.0,
      0.0,
      0.0,
      0.15,
      0.0,
      0.0};

  // The radial term alone (tangential terms left out), r times it.
  static double DistortedRadius(const double* params, double r) {
    const double r2 = r * r;
    return r *
           (1.0 + r2 * (params[kK1] + r2 * (params[kK2] + r2 * params[kK3]))) /
           (1.0 + r2 * (params[kK4] + r2 * (params[kK5] + r2 * params[kK6])));
  }

  // Normalized undistorted (x, y) -> normalized distorted (x_d, y_d), the
  // equations above. Where the denominator vanishes the result is not finite
  // (Project then still returns true, as OpenCV does; Unproject fails).
  // Instantiable with ceres::Jet.
  template <typename T>
  static void Distort(const T* params, const T* undistorted, T* distorted) {
    // Radtan5Model::RadialPolynomial reads k1, k2, k3 at radtan5's offsets.
    static_assert(static_cast<int>(kK1) == Radtan5Model::kK1 &&
                  static_cast<int>(kK2) == Radtan5Model::kK2 &&
                  static_cast<int>(kK3) == Radtan5Model::kK3);
    DistortRadialTangential(
        undistorted,
        params[kP1],
        params[kP2],
        [&](const T& r2) {
          const T numerator = Radtan5Model::RadialPolynomial(params, r2);
          const T denominator =
              T(1.0) +
              r2 * (params[kK4] + r2 * (params[kK5] + r2 * params[kK6]));
          return numerator / denominator;
        },
        distorted);
  }
};

}  // namespace calib
