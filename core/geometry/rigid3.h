#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace calib {

// A rigid transform target_from_source: p_in_target = rotation * p_in_source +
// translation.
//
// The rotation is a unit quaternion (Eigen storage order [x, y, z, w], as the
// pose parameter block of core/parameter_blocks.h), the translation is in
// metres. Names follow the `target_from_source` convention of
// docs/conventions.md: `robot_from_camera * p_in_camera` gives `p_in_robot`.
struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : rotation(rotation.normalized()), translation(translation) {}

  // The 4x4 homogeneous matrix [R t; 0 0 0 1].
  Eigen::Matrix4d ToMatrix4() const;
  // The 3x4 matrix [R t].
  Eigen::Matrix<double, 3, 4> ToMatrix3x4() const;

  // source_from_target.
  Rigid3 Inverse() const;

  // The rotation as a rotation vector (axis * angle, radians), angle in [0,
  // pi].
  Eigen::Vector3d RotationVector() const;

  Eigen::Vector3d operator*(const Eigen::Vector3d& p_in_source) const {
    return rotation * p_in_source + translation;
  }
};

// Composition: (a_from_b * b_from_c) = a_from_c.
Rigid3 operator*(const Rigid3& a_from_b, const Rigid3& b_from_c);

// From a 4x4 matrix whose top-left 3x3 block is a rotation. The block is
// projected onto SO(3) (nearest rotation in the Frobenius norm, by SVD), so a
// matrix printed with 8 decimals reads back as a valid rotation. Returns false,
// leaving *rigid untouched, when the bottom row is not [0 0 0 1] (within
// `tolerance`), the block is not a rotation within `tolerance` (R^T R = I, det
// R = +1), or any entry is not finite.
bool Rigid3FromMatrix4(const Eigen::Matrix4d& matrix,
                       Rigid3* rigid,
                       double tolerance = 1e-6);

// The rotation of a rotation vector (axis * angle, radians). Exact near zero.
Eigen::Quaterniond QuaternionFromRotationVector(
    const Eigen::Vector3d& rotation_vector);

// The rotation vector of a quaternion (need not be normalized), angle in [0,
// pi].
Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q);

// The nearest rotation to a 3x3 matrix in the Frobenius norm (SVD, det fixed to
// +1).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);

// The inverse left Jacobian of SO(3) at rotation vector phi: for a small
// rotation delta applied on the left, RotationVector(exp(delta) exp(phi)) = phi
// + J_l^-1(phi) delta + O(delta^2). Closed form (Barfoot, "State Estimation for
// Robotics", eq. 7.77):
//   J_l^-1 = I - 1/2 [phi]x + (1/theta^2 - (1 + cos theta) / (2 theta sin
//   theta)) [phi]x^2.
// Used to carry a covariance of a left correction over to the rotation-vector
// components.
Eigen::Matrix3d SO3LeftJacobianInverse(const Eigen::Vector3d& phi);

// [v]x, the cross-product matrix: [v]x w = v x w.
Eigen::Matrix3d SkewSymmetric(const Eigen::Vector3d& v);

// The angle (radians, in [0, pi]) of the rotation a^-1 * b: how far apart two
// rotations are.
double RotationAngleBetween(const Eigen::Quaterniond& a,
                            const Eigen::Quaterniond& b);

}  // namespace calib
