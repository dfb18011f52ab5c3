#include "core/geometry/rigid3.h"

#include <Eigen/SVD>

#include <cmath>

namespace calib {

Eigen::Matrix4d Rigid3::ToMatrix4() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix<double, 3, 4> Rigid3::ToMatrix3x4() const {
  return ToMatrix4().topRows<3>();
}

Rigid3 Rigid3::Inverse() const {
  const Eigen::Quaterniond inverse_rotation = rotation.conjugate();
  return Rigid3(inverse_rotation, -(inverse_rotation * translation));
}

Eigen::Vector3d Rigid3::RotationVector() const {
  return RotationVectorFromQuaternion(rotation);
}

Rigid3 operator*(const Rigid3& a_from_b, const Rigid3& b_from_c) {
  return Rigid3(
      a_from_b.rotation * b_from_c.rotation,
      a_from_b.rotation * b_from_c.translation + a_from_b.translation);
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0
                ? -1.0
                : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

bool Rigid3FromMatrix4(const Eigen::Matrix4d& matrix,
                       Rigid3* rigid,
                       double tolerance) {
  if (!matrix.allFinite()) return false;
  const Eigen::RowVector4d bottom(0.0, 0.0, 0.0, 1.0);
  if ((matrix.bottomRows<1>() - bottom).cwiseAbs().maxCoeff() > tolerance)
    return false;
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
          tolerance ||
      r.determinant() <= 0.0) {
    return false;
  }
  *rigid = Rigid3(Eigen::Quaterniond(NearestRotation(r)),
                  matrix.topRightCorner<3, 1>());
  return true;
}

Eigen::Quaterniond QuaternionFromRotationVector(
    const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  // sin(angle/2)/angle -> 1/2 - angle^2/48 near zero; the series keeps full
  // precision.
  const double half_sinc =
      angle < 1e-8 ? 0.5 - angle * angle / 48.0 : std::sin(0.5 * angle) / angle;
  const Eigen::Vector3d xyz = half_sinc * rotation_vector;
  return Eigen::Quaterniond(std::cos(0.5 * angle), xyz.x(), xyz.y(), xyz.z());
}

Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  // Both q and -q are the same rotation; w >= 0 gives the angle in [0, pi].
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double sin_half = q.vec().norm();
  if (sin_half < 1e-12)
    return 2.0 * q.vec();  // angle ~ 2 sin(angle/2) for tiny angles
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return (angle / sin_half) * q.vec();
}

Eigen::Matrix3d SkewSymmetric(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d SO3LeftJacobianInverse(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d skew = SkewSymmetric(phi);
  // The coefficient tends to 1/12 + theta^2/720 as theta -> 0.
  const double c = theta < 1e-4 ? 1.0 / 12.0 + theta * theta / 720.0
                                : 1.0 / (theta * theta) -
                                      (1.0 + std::cos(theta)) /
                                          (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() - 0.5 * skew + c * skew * skew;
}

double RotationAngleBetween(const Eigen::Quaterniond& a,
                            const Eigen::Quaterniond& b) {
  return RotationVectorFromQuaternion(a.conjugate() * b).norm();
}

}  // namespace calib
