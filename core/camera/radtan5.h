#pragma once

// OpenCV's 5-coefficient distortion model (radial k1, k2, k3 and tangential
// p1, p2), which ROS calls `plumb_bob`. docs/camera_models.md has the equations
// next to the other models; docs/conventions.md the frames and the pixel
// convention.

#include "core/camera/perspective.h"

#include <array>

namespace calib {

// Brown-Conrady distortion around a radial factor, the part radtan5 and
// rational8 share: with r^2 = x^2 + y^2 of the normalized undistorted (x, y),
//   x_d = x radial(r^2) + 2 p1 x y + p2 (r^2 + 2 x^2),
//   y_d = y radial(r^2) + p1 (r^2 + 2 y^2) + 2 p2 x y.
// `radial(const T& r2)` returns the model's radial factor. Instantiable with
// ceres::Jet.
template <typename T, typename Radial>
void DistortRadialTangential(const T* undistorted,
                             const T& p1,
                             const T& p2,
                             const Radial& radial,
                             T* distorted) {
  const T& x = undistorted[0];
  const T& y = undistorted[1];
  const T x2 = x * x;
  const T y2 = y * y;
  const T xy = x * y;
  const T r2 = x2 + y2;
  const T factor = radial(r2);
  distorted[0] = x * factor + T(2.0) * p1 * xy + p2 * (r2 + T(2.0) * x2);
  distorted[1] = y * factor + p1 * (r2 + T(2.0) * y2) + T(2.0) * p2 * xy;
}

// Perspective projection with Brown-Conrady radial-tangential distortion
// (D. C. Brown, "Decentering distortion of lenses", Photogrammetric
// Engineering 32(3), 1966, eqs. 8-9, with the sign and order of OpenCV's
// calib3d "Detailed description"):
//   x = X / Z,  y = Y / Z,  r^2 = x^2 + y^2,
//   radial = 1 + k1 r^2 + k2 r^4 + k3 r^6,
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),
//   y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y,
//   u = fx x_d + cx,  v = fy y_d + cy,
// pixel (0, 0) the centre of the top-left pixel. This is exactly
// cv::projectPoints with distCoeffs = [k1, k2, p1, p2, k3].
//
// Parameters (kNumParams = 9), in this order:
//   [fx, fy, cx, cy, k1, k2, p1, p2, k3]
// fx..cy in pixels, the rest unitless; [k1, k2, p1, p2, k3] is OpenCV's
// distCoeffs order and ROS plumb_bob's D.
struct Radtan5Model : PerspectiveModel<Radtan5Model> {
  static constexpr int kNumParams = 9;
  // Indices into the parameter vector (libmv's OFFSET_* style).
  enum ParamOffset : int { kFx = 0, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3 };

  // Registry traits (model_traits.h).
  static constexpr const char* kName = "radtan5";
  static constexpr const char* kRosName = "plumb_bob";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  static constexpr std::array<int, 5> kOpenCvLengths = {4, 5, 8, 12, 14};
  static constexpr int kOpenCvMinLength = 0;
  static constexpr std::array<double, kNumParams> kTypicalParams640x480 = {
      520.0, 520.0, 319.5, 239.5, -0.25, 0.08, 0.0, 0.0, 0.0};

  // The radial term alone (tangential terms left out), r times it.
  static double DistortedRadius(const double* params, double r) {
    const double r2 = r * r;
    return r *
           (1.0 + r2 * (params[kK1] + r2 * (params[kK2] + r2 * params[kK3])));
  }

  // Normalized undistorted (x, y) -> normalized distorted (x_d, y_d), the
  // equations above. Instantiable with ceres::Jet.
  template <typename T>
  static void Distort(const T* params, const T* undistorted, T* distorted) {
    DistortRadialTangential(
        undistorted,
        params[kP1],
        params[kP2],
        [&](const T& r2) { return RadialPolynomial(params, r2); },
        distorted);
  }

  // 1 + k1 r^2 + k2 r^4 + k3 r^6 (rational8's numerator too: its k1, k2, k3
  // sit at the same offsets).
  template <typename T>
  static T RadialPolynomial(const T* params, const T& r2) {
    return T(1.0) + r2 * (params[kK1] + r2 * (params[kK2] + r2 * params[kK3]));
  }
};

}  // namespace calib
