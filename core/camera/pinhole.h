#pragma once

// The pinhole camera model: a perspective projection and the intrinsic matrix
// K, no distortion. docs/camera_models.md has the equations next to the other
// models; docs/conventions.md the frames and the pixel convention.

#include "core/camera/perspective.h"

#include <array>
#include <cmath>

namespace calib {

// Pinhole projection (Hartley & Zisserman, "Multiple View Geometry", 2nd ed.,
// eq. 6.4, with zero skew):
//   x = X / Z,  y = Y / Z,
//   u = fx x + cx,  v = fy y + cy,
// for a point (X, Y, Z) in the camera frame (x right, y down, z forward) and a
// pixel (u, v) whose (0, 0) is the centre of the top-left pixel. It is
// cv::projectPoints with no distortion coefficients, and ROS `plumb_bob` with
// D = 0.
//
// Parameters (kNumParams = 4), in this order: [fx, fy, cx, cy], in pixels.
struct PinholeModel : PerspectiveModel<PinholeModel> {
  static constexpr int kNumParams = 4;
  // Indices into the parameter vector (libmv's OFFSET_* style).
  enum ParamOffset : int { kFx = 0, kFy, kCx, kCy };

  // Registry traits (model_traits.h).
  static constexpr const char* kName = "pinhole";
  // ROS cannot say "pinhole": plumb_bob with D = 0 (read back as radtan5).
  static constexpr const char* kRosName = "plumb_bob";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy"};
  static constexpr std::array<int, 0> kOpenCvLengths = {};
  static constexpr int kOpenCvMinLength = 5;
  static constexpr std::array<double, kNumParams> kTypicalParams640x480 = {
      520.0, 520.0, 319.5, 239.5};

  // No distortion: r.
  static double DistortedRadius(const double* /*params*/, double r) {
    return r;
  }

  // Normalized image coordinates -> normalized image coordinates: the
  // identity. Present so that every perspective model has the same shape.
  template <typename T>
  static void Distort(const T* /*params*/, const T* undistorted, T* distorted) {
    distorted[0] = undistorted[0];
    distorted[1] = undistorted[1];
  }

  // The ray (x, y, 1) of a pixel: Project(ray) == pixel. Returns false when a
  // focal length is zero or a result is not finite.
  static bool Unproject(const double* params,
                        const double* pixel,
                        double* ray) {
    ray[0] = (pixel[0] - params[kCx]) / params[kFx];
    ray[1] = (pixel[1] - params[kCy]) / params[kFy];
    ray[2] = 1.0;
    return std::isfinite(ray[0]) && std::isfinite(ray[1]);
  }
};

}  // namespace calib
