#pragma once

#include "core/parameter_blocks.h"
#include "core/solvers/hand_eye.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

namespace calib::handeye {

// The camera pose that X and Y predict for a robot pose A = base_from_gripper
// (core/solvers/hand_eye.h: A X = Y C):
//   eye_in_hand: camera_from_target = X^-1 A^-1 Y
//   eye_to_hand: camera_from_target = Y^-1 A X
template <typename T>
void PredictCameraPose(HandEyeSetup setup,
                       const Eigen::Quaternion<T>& q_a,
                       const Eigen::Matrix<T, 3, 1>& t_a,
                       const Eigen::Quaternion<T>& q_x,
                       const Eigen::Matrix<T, 3, 1>& t_x,
                       const Eigen::Quaternion<T>& q_y,
                       const Eigen::Matrix<T, 3, 1>& t_y,
                       Eigen::Quaternion<T>* q_pred,
                       Eigen::Matrix<T, 3, 1>* t_pred) {
  if (setup == HandEyeSetup::kEyeInHand) {
    const Eigen::Quaternion<T> q_x_inv = q_x.conjugate();
    const Eigen::Quaternion<T> q_a_inv = q_a.conjugate();
    // A^-1 Y: rotation q_a^-1 q_y, translation q_a^-1 (t_y - t_a).
    const Eigen::Matrix<T, 3, 1> t_ainv_y = q_a_inv * (t_y - t_a);
    *q_pred = q_x_inv * q_a_inv * q_y;
    *t_pred = q_x_inv * (t_ainv_y - t_x);
  } else {
    const Eigen::Quaternion<T> q_y_inv = q_y.conjugate();
    *q_pred = q_y_inv * q_a * q_x;
    *t_pred = q_y_inv * (q_a * t_x + t_a - t_y);
  }
}

// PredictCameraPose for the robot pose `a`, with X and Y read from their pose
// blocks (core/parameter_blocks.h, 7 each): what every residual through the
// chain starts from.
template <typename T>
void PredictCameraPoseFromBlocks(HandEyeSetup setup,
                                 const Rigid3& a,
                                 const T* const x,
                                 const T* const y,
                                 Eigen::Quaternion<T>* q_pred,
                                 Eigen::Matrix<T, 3, 1>* t_pred) {
  const Eigen::Map<const Eigen::Quaternion<T>> q_x(x + kPoseQx);
  const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_x(x + kPoseTx);
  const Eigen::Map<const Eigen::Quaternion<T>> q_y(y + kPoseQx);
  const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_y(y + kPoseTx);
  PredictCameraPose<T>(setup,
                       a.rotation.cast<T>(),
                       a.translation.cast<T>(),
                       Eigen::Quaternion<T>(q_x),
                       Eigen::Matrix<T, 3, 1>(t_x),
                       Eigen::Quaternion<T>(q_y),
                       Eigen::Matrix<T, 3, 1>(t_y),
                       q_pred,
                       t_pred);
}

// The whitened 6-D residual of one station, in the camera frame:
//   r = [ log(R_pred R_meas^T) / sigma_rot ;  (t_pred - t_meas) / sigma_t ]
// with (R_meas, t_meas) the measured camera_from_target and (R_pred, t_pred)
// the prediction above; rotation vector in rad, translation (the target's
// position in the camera frame) in metres. A pose from an image is noisy in
// the target's orientation, about the target itself, much more than in its
// position: with that noise the two parts are independent. (The error
// transform pred * meas^-1 would instead carry the rotation error times the
// target's distance in its translation: 13.5 mm instead of 1.6 mm of
// translation sigma on the camodocal stations.) Parameter blocks: X and Y
// (core/parameter_blocks.h pose blocks, 7 each).
struct StationResidual {
  StationResidual(HandEyeSetup setup,
                  const Rigid3& base_from_gripper,
                  const Rigid3& camera_from_target,
                  double sigma_rotation_rad,
                  double sigma_translation_m)
      : setup_(setup),
        a_(base_from_gripper),
        b_(camera_from_target),
        inv_sigma_r_(1.0 / sigma_rotation_rad),
        inv_sigma_t_(1.0 / sigma_translation_m) {}

  template <typename T>
  bool operator()(const T* const x, const T* const y, T* residuals) const {
    Eigen::Quaternion<T> q_pred;
    Eigen::Matrix<T, 3, 1> t_pred;
    PredictCameraPoseFromBlocks(setup_, a_, x, y, &q_pred, &t_pred);
    Eigen::Quaternion<T> q_err = q_pred * b_.rotation.conjugate().cast<T>();
    const Eigen::Matrix<T, 3, 1> t_err = t_pred - b_.translation.cast<T>();
    if (q_err.w() < T(0)) q_err.coeffs() = -q_err.coeffs();
    // Ceres' rotation.h takes quaternions as [w, x, y, z].
    const T wxyz[4] = {q_err.w(), q_err.x(), q_err.y(), q_err.z()};
    T rotation_vector[3];
    ceres::QuaternionToAngleAxis(wxyz, rotation_vector);
    for (int k = 0; k < 3; ++k) {
      residuals[k] = rotation_vector[k] * T(inv_sigma_r_);
      residuals[3 + k] = t_err[k] * T(inv_sigma_t_);
    }
    return true;
  }

  static ceres::CostFunction* Create(HandEyeSetup setup,
                                     const Rigid3& base_from_gripper,
                                     const Rigid3& camera_from_target,
                                     double sigma_rotation_rad,
                                     double sigma_translation_m) {
    return new ceres::AutoDiffCostFunction<StationResidual,
                                           6,
                                           kPoseBlockSize,
                                           kPoseBlockSize>(
        new StationResidual(setup,
                            base_from_gripper,
                            camera_from_target,
                            sigma_rotation_rad,
                            sigma_translation_m));
  }

 private:
  const HandEyeSetup setup_;
  const Rigid3 a_;
  const Rigid3 b_;
  const double inv_sigma_r_;
  const double inv_sigma_t_;
};

}  // namespace calib::handeye
