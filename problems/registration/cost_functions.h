#pragma once

#include "core/parameter_blocks.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>

namespace calib::registration {

// The whitened 3-D distance of one point pair under a similarity
// target_from_source:
//   r = (s * R * p_in_source + t - p_in_target) / sigma      (3 residuals, in
//   sigmas)
// Parameter blocks: the pose target_from_source (core/parameter_blocks.h, 7)
// and the scale s (1; held constant at 1 for a rigid transform).
struct PointDistanceResidual {
  PointDistanceResidual(const Eigen::Vector3d& p_in_source,
                        const Eigen::Vector3d& p_in_target,
                        double sigma_m)
      : p_in_source_(p_in_source),
        p_in_target_(p_in_target),
        inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* const target_from_source,
                  const T* const scale,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(target_from_source +
                                                          kPoseQx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(
        target_from_source + kPoseTx);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residuals);
    r = (scale[0] * (rotation * p_in_source_.cast<T>()) + translation -
         p_in_target_.cast<T>()) *
        T(inv_sigma_);
    return true;
  }

  // sigma_m > 0 (CHECKed by the caller's Options::Check).
  static ceres::CostFunction* Create(const Eigen::Vector3d& p_in_source,
                                     const Eigen::Vector3d& p_in_target,
                                     double sigma_m) {
    return new ceres::
        AutoDiffCostFunction<PointDistanceResidual, 3, kPoseBlockSize, 1>(
            new PointDistanceResidual(p_in_source, p_in_target, sigma_m));
  }

 private:
  const Eigen::Vector3d p_in_source_;
  const Eigen::Vector3d p_in_target_;
  const double inv_sigma_;
};

// The whitened point-to-plane distance of one ICP correspondence under the
// rigid target_from_source:
//   r = n . (R * p_in_source + t - q_in_target) / sigma       (1 residual)
// with n the unit normal of the target surface at q. Parameter block: the pose
// target_from_source (core/parameter_blocks.h, 7).
struct PointToPlaneResidual {
  PointToPlaneResidual(const Eigen::Vector3d& p_in_source,
                       const Eigen::Vector3d& q_in_target,
                       const Eigen::Vector3d& normal_in_target,
                       double sigma_m)
      : p_in_source_(p_in_source),
        // n . q once, so the residual is n . (R p + t) - n . q.
        n_dot_q_(normal_in_target.dot(q_in_target)),
        normal_(normal_in_target),
        inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* const target_from_source, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(target_from_source +
                                                          kPoseQx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(
        target_from_source + kPoseTx);
    const Eigen::Matrix<T, 3, 1> y =
        rotation * p_in_source_.cast<T>() + translation;
    residual[0] = (normal_.cast<T>().dot(y) - T(n_dot_q_)) * T(inv_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& p_in_source,
                                     const Eigen::Vector3d& q_in_target,
                                     const Eigen::Vector3d& normal_in_target,
                                     double sigma_m) {
    return new ceres::
        AutoDiffCostFunction<PointToPlaneResidual, 1, kPoseBlockSize>(
            new PointToPlaneResidual(
                p_in_source, q_in_target, normal_in_target, sigma_m));
  }

 private:
  const Eigen::Vector3d p_in_source_;
  const double n_dot_q_;
  const Eigen::Vector3d normal_;
  const double inv_sigma_;
};

}  // namespace calib::registration
