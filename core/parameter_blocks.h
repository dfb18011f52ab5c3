#pragma once

// The parameter-block layouts shared by every calibration problem. This file is
// the one place they are written down.
//
// Pose block (7 doubles): [qx, qy, qz, qw, tx, ty, tz] of a transform
// target_from_source, quaternion in Eigen's storage order (as COLMAP's
// Rigid3d), translation in metres. Its manifold is
// ProductManifold<EigenQuaternionManifold, EuclideanManifold<3>>, whose tangent
// (6) is [delta_q (3), delta_t (3)]. Ceres' quaternion update is applied on the
// left,
//   Plus(q, delta) = [cos|delta|; sin|delta| delta/|delta|] * q,
// so delta_q is HALF the rotation vector of a small rotation applied in the
// target frame: multiply rotation variances by 4 (sigmas by 2) to get radians.
// PoseCovarianceFromTangent() in core/optim/covariance.h does that.

#include "core/geometry/rigid3.h"

#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>

#include <array>
#include <vector>

namespace calib {

constexpr int kPoseBlockSize = 7;
constexpr int kPoseTangentSize = 6;
// Offsets into a pose block (libmv's OFFSET_* style).
enum PoseBlockOffset {
  kPoseQx = 0,
  kPoseQy,
  kPoseQz,
  kPoseQw,
  kPoseTx,
  kPoseTy,
  kPoseTz
};

using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold,
                                            ceres::EuclideanManifold<3>>;

// A new pose manifold; the ceres::Problem that receives it takes ownership.
inline ceres::Manifold* CreatePoseManifold() { return new PoseManifold(); }

inline std::array<double, kPoseBlockSize> PoseBlockFromRigid3(
    const Rigid3& rigid) {
  const Eigen::Quaterniond q = rigid.rotation.normalized();
  return {q.x(),
          q.y(),
          q.z(),
          q.w(),
          rigid.translation.x(),
          rigid.translation.y(),
          rigid.translation.z()};
}

inline Rigid3 Rigid3FromPoseBlock(const double* block) {
  return Rigid3(
      Eigen::Quaterniond(
          block[kPoseQw], block[kPoseQx], block[kPoseQy], block[kPoseQz]),
      Eigen::Vector3d(block[kPoseTx], block[kPoseTy], block[kPoseTz]));
}

// Adds the `size` parameters at `values` to *problem with the entries listed
// in `held` (indices in [0, size), sorted, no repeats) held at their current
// values: the whole block constant when every entry is held, a
// ceres::SubsetManifold when some are (the problem takes ownership of it), a
// free block when none is. The intrinsics of a calibration with --fix.
inline void AddPartlyHeldBlock(ceres::Problem* problem,
                               double* values,
                               int size,
                               const std::vector<int>& held) {
  problem->AddParameterBlock(values, size);
  if (static_cast<int>(held.size()) == size) {
    problem->SetParameterBlockConstant(values);
  } else if (!held.empty()) {
    problem->SetManifold(values, new ceres::SubsetManifold(size, held));
  }
}

}  // namespace calib
