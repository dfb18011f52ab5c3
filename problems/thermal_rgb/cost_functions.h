#pragma once

// Residuals of the thermal-to-RGB refinement (docs/calib_thermal.md,
// "Refinement"). Header-only AutoDiff functors in the Snavely/COLMAP shape.

#include "core/camera/radtan5.h"
#include "core/parameter_blocks.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>

#include <vector>

namespace calib::thermal_rgb {

// The thermal reprojection error of a corner whose point in the RGB frame is
// a constant: weight * (Project(params, thermal_from_rgb * p_in_rgb) -
// observed), px * weight. Blocks: thermal radtan5 params (9), thermal_from_rgb
// pose (7, core/parameter_blocks.h).
struct ThermalCornerResidual {
  ThermalCornerResidual(const Eigen::Vector3d& p_in_rgb,
                        const Eigen::Vector2d& observed_px,
                        double weight)
      : p_in_rgb_(p_in_rgb), observed_px_(observed_px), weight_(weight) {}

  template <typename T>
  bool operator()(const T* const params,
                  const T* const thermal_from_rgb,
                  T* residuals) const {
    const Eigen::Matrix<T, 3, 1> p = p_in_rgb_.cast<T>();
    return Residual(params, thermal_from_rgb, p.data(), residuals);
  }

  // Shared with ThermalPointResidual.
  template <typename T>
  static bool ProjectThrough(const T* const params,
                             const T* const thermal_from_rgb,
                             const T* const p_in_rgb,
                             T* pixel) {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(thermal_from_rgb +
                                                          kPoseQx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(
        thermal_from_rgb + kPoseTx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(p_in_rgb);
    const Eigen::Matrix<T, 3, 1> p_in_thermal = rotation * p + translation;
    return Radtan5Model::Project(params, p_in_thermal.data(), pixel);
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& p_in_rgb,
                                     const Eigen::Vector2d& observed_px,
                                     double weight) {
    return new ceres::AutoDiffCostFunction<ThermalCornerResidual,
                                           2,
                                           Radtan5Model::kNumParams,
                                           kPoseBlockSize>(
        new ThermalCornerResidual(p_in_rgb, observed_px, weight));
  }

 private:
  template <typename T>
  bool Residual(const T* const params,
                const T* const thermal_from_rgb,
                const T* const p_in_rgb,
                T* residuals) const {
    T pixel[2];
    if (!ProjectThrough(params, thermal_from_rgb, p_in_rgb, pixel)) {
      return false;
    }
    residuals[0] = (pixel[0] - T(observed_px_.x())) * T(weight_);
    residuals[1] = (pixel[1] - T(observed_px_.y())) * T(weight_);
    return true;
  }

  const Eigen::Vector3d p_in_rgb_;
  const Eigen::Vector2d observed_px_;
  const double weight_;
};

// The same residual with the point as a parameter block (3, metres in the
// RGB frame): used when depth noise is modelled.
struct ThermalPointResidual {
  ThermalPointResidual(const Eigen::Vector2d& observed_px, double weight)
      : observed_px_(observed_px), weight_(weight) {}

  template <typename T>
  bool operator()(const T* const params,
                  const T* const thermal_from_rgb,
                  const T* const p_in_rgb,
                  T* residuals) const {
    T pixel[2];
    if (!ThermalCornerResidual::ProjectThrough(
            params, thermal_from_rgb, p_in_rgb, pixel)) {
      return false;
    }
    residuals[0] = (pixel[0] - T(observed_px_.x())) * T(weight_);
    residuals[1] = (pixel[1] - T(observed_px_.y())) * T(weight_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px,
                                     double weight) {
    return new ceres::AutoDiffCostFunction<ThermalPointResidual,
                                           2,
                                           Radtan5Model::kNumParams,
                                           kPoseBlockSize,
                                           3>(
        new ThermalPointResidual(observed_px, weight));
  }

 private:
  const Eigen::Vector2d observed_px_;
  const double weight_;
};

// What the RGB-D camera measured about a corner's point p (parameter block of
// 3, RGB frame): its RGB pixel (through the RGB model `Model`, whose
// parameters are constants) and its lifted depth. Residuals: (Project(p) -
// rgb_px) / rgb_sigma_px (2) and (p.z - z_lifted) / depth_sigma_m (1).
template <typename Model>
struct RgbDepthPrior {
  RgbDepthPrior(const std::vector<double>& rgb_params,
                const Eigen::Vector2d& rgb_px,
                double lifted_z_m,
                double rgb_sigma_px,
                double depth_sigma_m)
      : rgb_params_(rgb_params),
        rgb_px_(rgb_px),
        lifted_z_m_(lifted_z_m),
        rgb_sigma_px_(rgb_sigma_px),
        depth_sigma_m_(depth_sigma_m) {}

  template <typename T>
  bool operator()(const T* const p_in_rgb, T* residuals) const {
    T params[Model::kNumParams];
    for (int i = 0; i < Model::kNumParams; ++i) params[i] = T(rgb_params_[i]);
    T pixel[2];
    if (!Model::Project(params, p_in_rgb, pixel)) return false;
    residuals[0] = (pixel[0] - T(rgb_px_.x())) / T(rgb_sigma_px_);
    residuals[1] = (pixel[1] - T(rgb_px_.y())) / T(rgb_sigma_px_);
    residuals[2] = (p_in_rgb[2] - T(lifted_z_m_)) / T(depth_sigma_m_);
    return true;
  }

  static ceres::CostFunction* Create(const std::vector<double>& rgb_params,
                                     const Eigen::Vector2d& rgb_px,
                                     double lifted_z_m,
                                     double rgb_sigma_px,
                                     double depth_sigma_m) {
    return new ceres::AutoDiffCostFunction<RgbDepthPrior, 3, 3>(
        new RgbDepthPrior(
            rgb_params, rgb_px, lifted_z_m, rgb_sigma_px, depth_sigma_m));
  }

 private:
  const std::vector<double> rgb_params_;
  const Eigen::Vector2d rgb_px_;
  const double lifted_z_m_;
  const double rgb_sigma_px_;
  const double depth_sigma_m_;
};

}  // namespace calib::thermal_rgb
