#pragma once

// The double-sphere camera model of Usenko, Demmel and Cremers for wide-angle
// and fisheye lenses (Basalt's `ds`, Kalibr's `ds-none`). ROS has no
// distortion_model for it. docs/camera_models.md has the equations next to the
// other models; docs/conventions.md the frames and the pixel convention.

#include "core/camera/kannala_brandt4.h"
#include "core/camera/model_traits.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace calib {

// V. Usenko, N. Demmel, D. Cremers, "The Double Sphere Camera Model", 3DV
// 2018 (arXiv:1807.08957), eqs. 40-47. A point is projected on a unit sphere,
// then on a second unit sphere shifted by xi along the optical axis, then by a
// pinhole whose centre is shifted by alpha / (1 - alpha) (eqs. 40-42):
//   d1 = sqrt(X^2 + Y^2 + Z^2),
//   d2 = sqrt(X^2 + Y^2 + (xi d1 + Z)^2),
//   u = fx X / (alpha d2 + (1 - alpha) (xi d1 + Z)) + cx,
//   v = fy Y / (alpha d2 + (1 - alpha) (xi d1 + Z)) + cy,
// pixel (0, 0) the centre of the top-left pixel. The projection is valid
// (eqs. 43-45) on
//   Omega = {(X, Y, Z) : Z > -w2 d1},
//   w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1),
//   w1 = alpha / (1 - alpha) if alpha <= 0.5, (1 - alpha) / alpha otherwise,
// a cone around the optical axis that can reach beyond 90 degrees (Z < 0).
// The unprojection is closed-form (eqs. 46-47):
//   mx = (u - cx) / fx,  my = (v - cy) / fy,  r^2 = mx^2 + my^2,
//   mz = (1 - alpha^2 r^2) / (alpha sqrt(1 - (2 alpha - 1) r^2) + 1 - alpha),
//   ray = (mz xi + sqrt(mz^2 + (1 - xi^2) r^2)) / (mz^2 + r^2) (mx, my, mz)
//         - (0, 0, xi),
// a unit vector, defined for r^2 <= 1 / (2 alpha - 1) when alpha > 0.5 and for
// every pixel otherwise.
//
// Special cases: xi = 0, alpha = 0 is the pinhole (the denominator is Z);
// alpha = 0 is the unified camera model of Mei and Rives with the mirror
// parameter xi (denominator xi d1 + Z); xi = 0, alpha = 0.5 is the
// stereographic projection r = 2 tan(theta / 2) (denominator (d1 + Z) / 2).
//
// Parameters (kNumParams = 6), in this order: [fx, fy, cx, cy, xi, alpha],
// fx..cy in pixels, xi and alpha unitless (the paper's range: xi in [-1, 1],
// alpha in [0, 1]).
struct DoubleSphereModel {
  static constexpr int kNumParams = 6;
  // Indices into the parameter vector (libmv's OFFSET_* style).
  enum ParamOffset : int { kFx = 0, kFy, kCx, kCy, kXi, kAlpha };

  // Registry traits (model_traits.h).
  static constexpr const char* kName = "double_sphere";
  // ROS has no double-sphere distortion_model.
  static constexpr const char* kRosName = nullptr;
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "xi", "alpha"};
  // Files carry [xi, alpha] as the "distortion coefficients".
  static constexpr std::array<int, 1> kOpenCvLengths = {2};
  static constexpr int kOpenCvMinLength = 0;
  static constexpr bool kPerspective = false;
  static constexpr CameraSeed kSeed = CameraSeed::kKannalaBrandt;
  // A wide-angle lens, about 150 degrees across the diagonal.
  static constexpr std::array<double, kNumParams> kTypicalParams640x480 = {
      250.0, 250.0, 319.5, 239.5, -0.2, 0.6};
  static constexpr double kMaxRadius = 3.14159265358979323846;

  // The pixel of a point p_in_camera (any unit, only the direction matters).
  // Returns false, leaving `pixel` untouched, outside Omega (eq. 43) and where
  // the denominator is not positive (the origin). Instantiable with
  // ceres::Jet: d1 > 0 and d2 > 0 on Omega, so both square roots have
  // derivatives wherever the projection is valid.
  template <typename T>
  static bool Project(const T* params, const T* p_in_camera, T* pixel) {
    using std::sqrt;
    const T& x = p_in_camera[0];
    const T& y = p_in_camera[1];
    const T& z = p_in_camera[2];
    const T& xi = params[kXi];
    const T& alpha = params[kAlpha];
    const T r2 = x * x + y * y;
    const T d1_squared = r2 + z * z;
    if (!(d1_squared > T(0.0))) return false;
    const T d1 = sqrt(d1_squared);
    const T w1 =
        alpha > T(0.5) ? (T(1.0) - alpha) / alpha : alpha / (T(1.0) - alpha);
    const T w2_denominator_squared = T(2.0) * w1 * xi + xi * xi + T(1.0);
    if (!(w2_denominator_squared > T(0.0))) return false;
    const T w2 = (w1 + xi) / sqrt(w2_denominator_squared);
    if (!(z > -w2 * d1)) return false;
    const T k = xi * d1 + z;
    const T d2 = sqrt(r2 + k * k);
    const T denominator = alpha * d2 + (T(1.0) - alpha) * k;
    if (!(denominator > T(0.0))) return false;
    const T inverse = T(1.0) / denominator;
    pixel[0] = params[kFx] * (x * inverse) + params[kCx];
    pixel[1] = params[kFy] * (y * inverse) + params[kCy];
    return true;
  }

  // The unit ray with Project(ray) == pixel, in closed form (eqs. 46-47).
  // Returns false when a focal length is zero, when alpha > 0.5 and r^2 >
  // 1 / (2 alpha - 1) (outside the image of the lens), when a square root's
  // argument is negative (|xi| > 1 far out), or when the ray falls outside
  // Omega (then no point projects to the pixel).
  static bool Unproject(const double* params,
                        const double* pixel,
                        double* ray) {
    const double xi = params[kXi];
    const double alpha = params[kAlpha];
    const double mx = (pixel[0] - params[kCx]) / params[kFx];
    const double my = (pixel[1] - params[kCy]) / params[kFy];
    if (!std::isfinite(mx) || !std::isfinite(my)) return false;
    const double r2 = mx * mx + my * my;
    const double inner = 1.0 - (2.0 * alpha - 1.0) * r2;
    if (!(inner >= 0.0)) return false;
    const double mz =
        (1.0 - alpha * alpha * r2) / (alpha * std::sqrt(inner) + 1.0 - alpha);
    const double outer = mz * mz + (1.0 - xi * xi) * r2;
    if (!(outer >= 0.0)) return false;
    const double scale = (mz * xi + std::sqrt(outer)) / (mz * mz + r2);
    const double result[3] = {scale * mx, scale * my, scale * mz - xi};
    if (!std::isfinite(result[0]) || !std::isfinite(result[1]) ||
        !std::isfinite(result[2])) {
      return false;
    }
    // The ray must be one the projection accepts (and maps back to `pixel`).
    double back[2];
    if (!Project(params, result, back)) return false;
    std::copy(result, result + 3, ray);
    return true;
  }

  // The radius (normalized, as mx, my) of a ray at field angle r (rad); NaN
  // outside Omega.
  static double DistortedRadius(const double* params, double r) {
    const double p[3] = {std::sin(r), 0.0, std::cos(r)};
    double pixel[2];
    const double unit[kNumParams] = {
        1.0, 1.0, 0.0, 0.0, params[kXi], params[kAlpha]};
    if (!Project(unit, p, pixel)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    return pixel[0];
  }

  // From a Kannala-Brandt seed [fx, fy, cx, cy, k1, k2, k3, k4]: the double
  // sphere with the same principal point whose radial profile is closest to
  // the seed's over the field angles the image covers. A small least squares
  // on kSeedSamples angles theta_i (from 0 to the angle of the image corner
  // farthest from the principal point, or to where the seed's theta_d stops
  // rising): residual s g(theta_i; xi, alpha) - theta_d(theta_i), with
  // g the double sphere's normalized radius (DistortedRadius) and s =
  // fx_ds / fx_kb; s in closed form for each (xi, alpha), (xi, alpha) by a
  // coarse-to-fine grid over xi in [-1, 1], alpha in [0, 1) (the cost is
  // flat along a valley where xi and alpha trade off: a grid does not get
  // lost there, and the refinement that follows moves along it anyway).
  // Then fx = s fx_kb, fy = s fy_kb. False when the seed covers less than a
  // degree or no grid node is valid at every angle.
  static bool ParamsFromSeed(const double* seed,
                             const Eigen::Vector2i& image_size,
                             double* params) {
    double corner_radius = 0.0;
    for (const double u : {0.0, image_size.x() - 1.0}) {
      for (const double v : {0.0, image_size.y() - 1.0}) {
        corner_radius = std::max(corner_radius,
                                 std::hypot((u - seed[kCx]) / seed[kFx],
                                            (v - seed[kCy]) / seed[kFy]));
      }
    }
    constexpr double kPi = 3.14159265358979323846;
    constexpr double kStep = 1e-3;
    double max_theta = 0.0;
    double previous = 0.0;
    for (double theta = kStep; theta < kPi - kStep; theta += kStep) {
      const double theta_d = KannalaBrandt4Model::DistortTheta(seed, theta);
      if (!(theta_d > previous)) break;
      max_theta = theta;
      previous = theta_d;
      if (theta_d >= corner_radius) break;
    }
    if (!(max_theta > kPi / 180.0)) return false;
    std::array<double, kSeedSamples> theta, theta_d;
    for (int i = 0; i < kSeedSamples; ++i) {
      theta[i] = max_theta * (i + 1) / kSeedSamples;
      theta_d[i] = KannalaBrandt4Model::DistortTheta(seed, theta[i]);
    }
    // Sum of squared residuals at (xi, alpha) with the best scale, or +inf.
    auto cost = [&](double xi, double alpha, double* scale) {
      const double shape[kNumParams] = {1.0, 1.0, 0.0, 0.0, xi, alpha};
      double gg = 0.0, gt = 0.0, tt = 0.0;
      for (int i = 0; i < kSeedSamples; ++i) {
        const double g = DistortedRadius(shape, theta[i]);
        if (!std::isfinite(g) || !(g > 0.0)) {
          return std::numeric_limits<double>::infinity();
        }
        gg += g * g;
        gt += g * theta_d[i];
        tt += theta_d[i] * theta_d[i];
      }
      *scale = gt / gg;
      return tt - gt * gt / gg;
    };
    double best = std::numeric_limits<double>::infinity();
    double best_xi = 0.0, best_alpha = 0.5, best_scale = 1.0;
    double step = 0.02;
    double xi_lo = -1.0, xi_hi = 1.0, alpha_lo = 0.0, alpha_hi = 0.98;
    for (int level = 0; level < 3; ++level) {
      for (double xi = xi_lo; xi <= xi_hi + 1e-12; xi += step) {
        for (double alpha = alpha_lo; alpha <= alpha_hi + 1e-12;
             alpha += step) {
          double scale = 0.0;
          const double c = cost(xi, alpha, &scale);
          if (c < best) {
            best = c;
            best_xi = xi;
            best_alpha = alpha;
            best_scale = scale;
          }
        }
      }
      xi_lo = std::max(-1.0, best_xi - step);
      xi_hi = std::min(1.0, best_xi + step);
      alpha_lo = std::max(0.0, best_alpha - step);
      alpha_hi = std::min(0.999, best_alpha + step);
      step /= 10.0;
    }
    if (!std::isfinite(best)) return false;
    params[kFx] = best_scale * seed[kFx];
    params[kFy] = best_scale * seed[kFy];
    params[kCx] = seed[kCx];
    params[kCy] = seed[kCy];
    params[kXi] = best_xi;
    params[kAlpha] = best_alpha;
    return true;
  }

 private:
  // Field angles of the seed's fit: a smooth profile over at most 180
  // degrees, 40 samples are plenty.
  static constexpr int kSeedSamples = 40;
};

}  // namespace calib
