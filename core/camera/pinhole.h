#pragma once

// The pinhole camera model: a perspective projection and the intrinsic matrix
// K, no distortion. docs/camera_models.md has the equations next to the other
// models; docs/conventions.md the frames and the pixel convention.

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
struct PinholeModel {
  static constexpr int kNumParams = 4;
  // Indices into the parameter vector (libmv's OFFSET_* style).
  enum ParamOffset : int { kFx = 0, kFy, kCx, kCy };

  // Normalized image coordinates -> normalized image coordinates: the
  // identity. Present so that every perspective model has the same shape.
  template <typename T>
  static void Distort(const T* /*params*/, const T* undistorted, T* distorted) {
    distorted[0] = undistorted[0];
    distorted[1] = undistorted[1];
  }

  // The pixel of a point p_in_camera (any unit, only the direction matters).
  // Returns false, leaving `pixel` untouched, when the point is not in front
  // of the camera (Z <= 0), where the perspective projection is undefined.
  // Instantiable with ceres::Jet.
  template <typename T>
  static bool Project(const T* params, const T* p_in_camera, T* pixel) {
    if (!(p_in_camera[2] > T(0.0))) return false;
    const T inverse_z = T(1.0) / p_in_camera[2];
    pixel[0] = params[kFx] * (p_in_camera[0] * inverse_z) + params[kCx];
    pixel[1] = params[kFy] * (p_in_camera[1] * inverse_z) + params[kCy];
    return true;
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
