#pragma once

// The residual of camera calibration: one board corner in one view.

#include "core/parameter_blocks.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>

namespace calib::intrinsics {

// The weighted reprojection error of one corner (2 residuals, px times the
// corner's weight w):
//   p_in_camera = camera_from_board * (x_b, y_b, 0),
//   r = w (Project(params, p_in_camera) - observed).
// Parameter blocks: the model's parameters (Model::kNumParams) and the pose
// camera_from_board (core/parameter_blocks.h, 7). Fails (returns false, which
// Ceres treats as an infeasible step) when the corner is behind the camera.
template <typename Model>
struct CornerReprojectionResidual {
  CornerReprojectionResidual(const Eigen::Vector2d& p_on_board,
                             const Eigen::Vector2d& observed,
                             double weight)
      : p_on_board_(p_on_board), observed_(observed), weight_(weight) {}

  template <typename T>
  bool operator()(const T* const params,
                  const T* const camera_from_board,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(camera_from_board +
                                                          kPoseQx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(
        camera_from_board + kPoseTx);
    const Eigen::Matrix<T, 3, 1> p_on_board(
        T(p_on_board_.x()), T(p_on_board_.y()), T(0.0));
    const Eigen::Matrix<T, 3, 1> p_in_camera =
        rotation * p_on_board + translation;
    T pixel[2];
    if (!Model::Project(params, p_in_camera.data(), pixel)) return false;
    residuals[0] = (pixel[0] - T(observed_.x())) * T(weight_);
    residuals[1] = (pixel[1] - T(observed_.y())) * T(weight_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& p_on_board,
                                     const Eigen::Vector2d& observed,
                                     double weight) {
    return new ceres::AutoDiffCostFunction<CornerReprojectionResidual,
                                           2,
                                           Model::kNumParams,
                                           kPoseBlockSize>(
        new CornerReprojectionResidual(p_on_board, observed, weight));
  }

 private:
  const Eigen::Vector2d p_on_board_;
  const Eigen::Vector2d observed_;
  const double weight_;
};

// The pixel of a fixed camera-frame ray as a function of the model's
// parameters (2 residuals = the pixel): its Jacobian carries the intrinsics'
// covariance to the image (the projection-uncertainty map).
template <typename Model>
struct RayProjection {
  explicit RayProjection(const Eigen::Vector3d& ray) : ray_(ray) {}

  template <typename T>
  bool operator()(const T* const params, T* pixel) const {
    const T ray[3] = {T(ray_.x()), T(ray_.y()), T(ray_.z())};
    return Model::Project(params, ray, pixel);
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& ray) {
    return new ceres::AutoDiffCostFunction<RayProjection, 2, Model::kNumParams>(
        new RayProjection(ray));
  }

 private:
  const Eigen::Vector3d ray_;
};

}  // namespace calib::intrinsics
