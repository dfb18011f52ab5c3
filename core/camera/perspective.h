#pragma once

// The projection and unprojection shared by every perspective camera model (a
// pinhole followed by a distortion of the normalized image plane), written
// once: PinholeModel, Radtan5Model and Rational8Model derive from
// PerspectiveModel<Self> and supply only their Distort().

#include "core/camera/model_traits.h"
#include "core/camera/undistort.h"

#include <Eigen/Core>

#include <cmath>

namespace calib {

// CRTP base of a perspective model `Derived`, which must declare
//   kNumParams, the offsets kFx, kFy, kCx, kCy (0..3), and
//   template <typename T>
//   static void Distort(const T* params, const T* undistorted, T* distorted);
// mapping normalized undistorted (x, y) = (X / Z, Y / Z) to normalized
// distorted (x_d, y_d). It provides:
//   x = X / Z,  y = Y / Z,  (x_d, y_d) = Distort(x, y),
//   u = fx x_d + cx,  v = fy y_d + cy,
// with pixel (0, 0) at the centre of the top-left pixel (docs/conventions.md).
template <typename Derived>
struct PerspectiveModel {
  static constexpr bool kPerspective = true;
  static constexpr CameraSeed kSeed = CameraSeed::kZhang;
  // Undistorted radius (tan of the field angle) up to which the lens is
  // checked for monotonicity: 88.9 degrees.
  static constexpr double kMaxRadius = 50.0;

  // The pixel of a point p_in_camera (any unit, only the direction matters).
  // Returns false, leaving `pixel` untouched, when the point is not in front
  // of the camera (Z <= 0), where the perspective projection is undefined. No
  // other check: beyond the radius where the distortion stops being monotonic
  // the projection folds back, as OpenCV's does. Instantiable with ceres::Jet.
  template <typename T>
  static bool Project(const T* params, const T* p_in_camera, T* pixel) {
    if (!(p_in_camera[2] > T(0.0))) return false;
    const T inverse_z = T(1.0) / p_in_camera[2];
    const T undistorted[2] = {p_in_camera[0] * inverse_z,
                              p_in_camera[1] * inverse_z};
    T distorted[2];
    Derived::Distort(params, undistorted, distorted);
    pixel[0] = params[Derived::kFx] * distorted[0] + params[Derived::kCx];
    pixel[1] = params[Derived::kFy] * distorted[1] + params[Derived::kCy];
    return true;
  }

  // The ray (x, y, 1) with Project(ray) == pixel, by Newton's method on the
  // distortion (camera_internal::UndistortByNewton). Returns false when a
  // focal length is zero, or Newton does not converge to a point where the
  // distortion is locally invertible (the pixel lies outside the image of the
  // monotonic part of the lens).
  static bool Unproject(const double* params,
                        const double* pixel,
                        double* ray) {
    const double distorted[2] = {
        (pixel[0] - params[Derived::kCx]) / params[Derived::kFx],
        (pixel[1] - params[Derived::kCy]) / params[Derived::kFy]};
    if (!std::isfinite(distorted[0]) || !std::isfinite(distorted[1])) {
      return false;
    }
    if (!camera_internal::UndistortByNewton<Derived>(params, distorted, ray)) {
      return false;
    }
    ray[2] = 1.0;
    return true;
  }

  // From Zhang's seed [fx, fy, cx, cy, k1, k2]: K, and k1, k2 into the first
  // two distortion slots (4, 5) when the model has them, zeros elsewhere.
  static bool ParamsFromSeed(const double* seed,
                             const Eigen::Vector2i& /*image_size*/,
                             double* params) {
    for (int i = 0; i < Derived::kNumParams; ++i) {
      params[i] = i < NumSeedParams(kSeed) ? seed[i] : 0.0;
    }
    return true;
  }
};

}  // namespace calib
