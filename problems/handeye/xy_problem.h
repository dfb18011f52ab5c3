#pragma once

// The unknowns every hand-eye refinement shares: X and Y of A_i X = Y C_i
// (core/solvers/hand_eye.h) as two pose blocks, for the staged solve
// (core/optim/staged_solve.h). The station problem (camera poses) and the
// corner problem (board corners through the robot chain) derive from it and
// add only their observations.

#include "core/geometry/rigid3.h"
#include "core/optim/staged_solve.h"
#include "core/parameter_blocks.h"

#include <Eigen/Core>
#include <ceres/problem.h>

#include <array>
#include <vector>

namespace calib::handeye {

class XyProblem : public StagedProblem {
 public:
  XyProblem(const Rigid3& x0, const Rigid3& y0)
      : x_(PoseBlockFromRigid3(x0)), y_(PoseBlockFromRigid3(y0)) {}

  int NumFreeParameters() const override { return 12; }
  void AddParameterBlocks(ceres::Problem* problem) override {
    problem->AddParameterBlock(x_.data(), kPoseBlockSize, CreatePoseManifold());
    problem->AddParameterBlock(y_.data(), kPoseBlockSize, CreatePoseManifold());
  }
  std::vector<const double*> CovarianceBlocks() const override {
    return {x_.data(), y_.data()};
  }

  Rigid3 X() const { return Rigid3FromPoseBlock(x_.data()); }
  Rigid3 Y() const { return Rigid3FromPoseBlock(y_.data()); }

 protected:
  double* x() { return x_.data(); }
  double* y() { return y_.data(); }

 private:
  std::array<double, kPoseBlockSize> x_;
  std::array<double, kPoseBlockSize> y_;
};

// [X rotation vector (rad), X translation (m), Y rotation vector, Y
// translation] from the 12 x 12 tangent covariance of CovarianceBlocks()
// (Ceres' quaternion tangent is half the rotation vector: those rows and
// columns double).
inline Eigen::MatrixXd TwoPoseCovariance(const Eigen::MatrixXd& tangent) {
  Eigen::VectorXd d(12);
  d << 2, 2, 2, 1, 1, 1, 2, 2, 2, 1, 1, 1;
  return d.asDiagonal() * tangent * d.asDiagonal();
}

}  // namespace calib::handeye
