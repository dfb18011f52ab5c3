#pragma once

// The Kannala-Brandt fisheye model with four coefficients: OpenCV's
// cv::fisheye, ROS `equidistant`, Kalibr's `pinhole-equi` (mrcal has no
// equivalent model). docs/camera_models.md has the equations next to the other
// models; docs/conventions.md the frames and the pixel convention.

#include "core/camera/model_traits.h"

#include <Eigen/Core>
#include <ceres/jet.h>

#include <array>
#include <cmath>

namespace calib {

// Kannala & Brandt, "A generic camera model and calibration method for
// conventional, wide-angle, and fish-eye lenses", IEEE TPAMI 28(8), 2006,
// eq. 6 truncated after theta^9 with its first coefficient fixed to 1 (the
// focal length absorbs it), as cv::fisheye:
//   theta = atan2(sqrt(X^2 + Y^2), Z)        (angle from the optical axis)
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   x_d = theta_d X / sqrt(X^2 + Y^2),  y_d = theta_d Y / sqrt(X^2 + Y^2)
//   u = fx x_d + cx,  v = fy y_d + cy,
// pixel (0, 0) the centre of the top-left pixel.
//
// For Z > 0 this is exactly cv::fisheye::projectPoints (alpha = 0), which
// computes theta = atan(r) with r = |(X / Z, Y / Z)|. Unlike OpenCV's, this
// projection is also defined behind the image plane: theta runs over [0, pi),
// so a point with Z = 0 is at theta = pi / 2 and a point with Z < 0 beyond it,
// as a lens with a field of view over 180 degrees sees it. (OpenCV divides by
// Z first, so it maps a point with Z < 0 to the pixel of its mirror image
// -p_in_camera.) The projection is undefined only on the negative optical axis
// (theta = pi, X = Y = 0, Z < 0, every direction of the image plane at once)
// and at the origin; Project returns false there. Near theta = pi the pixel
// depends ever more strongly on the direction of (X, Y): valid, but ill
// conditioned. Whether such angles are inside the lens is the calibration's
// business (a real lens's theta_d stops being monotonic somewhere; Unproject
// fails beyond that).
//
// Parameters (kNumParams = 8), in this order: [fx, fy, cx, cy, k1, k2, k3, k4],
// fx..cy in pixels, k1..k4 unitless (theta in radians); [k1, k2, k3, k4] is
// OpenCV fisheye's D and ROS equidistant's D.
struct KannalaBrandt4Model {
  static constexpr int kNumParams = 8;
  // Indices into the parameter vector (libmv's OFFSET_* style).
  enum ParamOffset : int { kFx = 0, kFy, kCx, kCy, kK1, kK2, kK3, kK4 };

  // Registry traits (model_traits.h).
  static constexpr const char* kName = "kannala_brandt4";
  static constexpr const char* kRosName = "equidistant";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
  static constexpr std::array<int, 1> kOpenCvLengths = {4};
  static constexpr int kOpenCvMinLength = 0;
  static constexpr bool kPerspective = false;
  static constexpr CameraSeed kSeed = CameraSeed::kKannalaBrandt;
  // A wide-angle lens, about 100 degrees across the diagonal.
  static constexpr std::array<double, kNumParams> kTypicalParams640x480 = {
      360.0, 360.0, 319.5, 239.5, -0.02, 0.01, -0.005, 0.001};
  // theta is walked up to pi (a lens seeing all around).
  static constexpr double kMaxRadius = 3.14159265358979323846;

  // theta_d(theta) (r is the field angle theta, rad).
  static double DistortedRadius(const double* params, double r) {
    return DistortTheta(params, r);
  }

  // The seed is this model's own fit: copied.
  static bool ParamsFromSeed(const double* seed,
                             const Eigen::Vector2i& /*image_size*/,
                             double* params) {
    for (int i = 0; i < kNumParams; ++i) params[i] = seed[i];
    return true;
  }

  // Below this (X^2 + Y^2) / Z^2 = tan^2(theta), Project evaluates theta / r
  // by its Taylor series instead of atan2(r, Z) / r: sqrt(r^2) has no
  // derivative at r = 0, so a ceres::Jet through it would be NaN on the axis.
  // The series is truncated after u^3 (u = tan^2 theta), so its error is
  // u^4 / 9 < 1.2e-17 relative, below double round-off.
  static constexpr double kSeriesTanThetaSquared = 1e-4;

  // The polynomial theta_d(theta) above. Instantiable with ceres::Jet.
  template <typename T>
  static T DistortTheta(const T* params, const T& theta) {
    const T theta2 = theta * theta;
    return theta * Polynomial(params, theta2);
  }

  // The pixel of a point p_in_camera (any unit, only the direction matters).
  // Returns false, leaving `pixel` untouched, on the negative optical axis and
  // at the origin (see above); true everywhere else, including Z <= 0.
  // Instantiable with ceres::Jet: on and near the optical axis it uses a
  // series in (X^2 + Y^2) / Z^2, which is smooth there, instead of
  // sqrt(X^2 + Y^2).
  template <typename T>
  static bool Project(const T* params, const T* p_in_camera, T* pixel) {
    using std::atan2;
    using std::sqrt;
    const T& x = p_in_camera[0];
    const T& y = p_in_camera[1];
    const T& z = p_in_camera[2];
    const T r2 = x * x + y * y;
    // theta / r (r = sqrt(X^2 + Y^2)) and theta^2.
    T theta_over_r;
    T theta2;
    if (z > T(0.0) && r2 < T(kSeriesTanThetaSquared) * z * z) {
      // atan(s) / s = 1 - s^2 / 3 + s^4 / 5 - s^6 / 7 + ..., s = r / Z.
      const T u = r2 / (z * z);
      const T atan_s_over_s =
          T(1.0) - u * (T(1.0 / 3.0) - u * (T(1.0 / 5.0) - u * T(1.0 / 7.0)));
      theta_over_r = atan_s_over_s / z;
      theta2 = u * atan_s_over_s * atan_s_over_s;
    } else {
      // Here r > 0 unless the point is on the optical axis with Z <= 0.
      if (!(r2 > T(0.0))) return false;
      const T r = sqrt(r2);
      const T theta = atan2(r, z);
      theta_over_r = theta / r;
      theta2 = theta * theta;
    }
    const T scale = theta_over_r * Polynomial(params, theta2);
    pixel[0] = params[kFx] * (scale * x) + params[kCx];
    pixel[1] = params[kFy] * (scale * y) + params[kCy];
    return true;
  }

  // The unit ray with Project(ray) == pixel. theta_d = |((u - cx) / fx,
  // (v - cy) / fy)| is inverted by Newton's method from theta = theta_d.
  // Returns false when a focal length is zero, Newton does not converge, or it
  // converges to theta outside [0, pi) or where theta_d(theta) is decreasing
  // (the pixel is beyond the largest theta_d the lens model reaches
  // monotonically). Rays with Z <= 0 are returned when the lens sees them.
  static bool Unproject(const double* params,
                        const double* pixel,
                        double* ray) {
    const double mx = (pixel[0] - params[kCx]) / params[kFx];
    const double my = (pixel[1] - params[kCy]) / params[kFy];
    if (!std::isfinite(mx) || !std::isfinite(my)) return false;
    const double theta_d = std::hypot(mx, my);
    if (theta_d == 0.0) {
      ray[0] = 0.0;
      ray[1] = 0.0;
      ray[2] = 1.0;
      return true;
    }
    const double tolerance = kNewtonResidualTol * (1.0 + theta_d);
    double theta = theta_d;
    ceres::Jet<double, 1> jet_params[kNumParams];
    for (int i = 0; i < kNumParams; ++i) jet_params[i].a = params[i];
    for (int iteration = 0; iteration <= kMaxNewtonIterations; ++iteration) {
      const ceres::Jet<double, 1> jet_theta(theta, 0);
      const ceres::Jet<double, 1> f = DistortTheta(jet_params, jet_theta);
      const double error = f.a - theta_d;
      const double slope = f.v[0];
      if (!std::isfinite(error) || !std::isfinite(slope) || slope == 0.0) {
        return false;
      }
      const bool converged = std::abs(error) <= tolerance;
      // Once within the tolerance, this last step polishes theta to round-off.
      theta -= error / slope;
      if (converged) {
        constexpr double kPi = 3.14159265358979323846;
        if (!(slope > 0.0) || !(theta >= 0.0) || !(theta < kPi)) return false;
        const double sin_theta_over_theta_d = std::sin(theta) / theta_d;
        ray[0] = mx * sin_theta_over_theta_d;
        ray[1] = my * sin_theta_over_theta_d;
        ray[2] = std::cos(theta);
        return true;
      }
    }
    return false;
  }

 private:
  // Newton reaches double precision in a handful of steps on the monotonic
  // part of theta_d(theta); more than 20 means there is no such solution.
  static constexpr int kMaxNewtonIterations = 20;
  // |theta_d(theta) - theta_d| at convergence, relative to 1 + theta_d:
  // a few ulps above the round-off of the degree-9 polynomial.
  static constexpr double kNewtonResidualTol = 1e-13;

  // 1 + k1 t + k2 t^2 + k3 t^3 + k4 t^4 at t = theta^2, by Horner's rule.
  template <typename T>
  static T Polynomial(const T* params, const T& theta2) {
    return T(1.0) +
           theta2 * (params[kK1] +
                     theta2 * (params[kK2] +
                               theta2 * (params[kK3] + theta2 * params[kK4])));
  }
};

}  // namespace calib
