#pragma once
#include "problems/handeye/handeye_types.h"

#include <vector>

namespace calib::handeye {

// X and Y of A_i X = Y C_i (core/solvers/hand_eye.h) from robot poses base_from_gripper[i]
// and camera poses camera_from_target[i] (same size, CHECK):
//   1. every closed form of options.mode; the one with the lowest robust cost is kept;
//   2. one Ceres problem over X and Y, one whitened 6-D residual block per station in
//      options.loss; sigmas re-estimated between stages; outliers by options.outlier_sigma,
//      then least squares on the inliers;
//   3. covariance of X and Y; motion diversity; direction check; k-fold held-out errors.
// Never throws; ok == false with the reason on degenerate data (fewer than 3 stations, no
// rotation).
Result Calibrate(const std::vector<Rigid3>& base_from_gripper,
                 const std::vector<Rigid3>& camera_from_target,
                 const Options& options);

// The camera poses X and Y predict for the robot poses (same size as base_from_gripper).
std::vector<Rigid3> PredictCameraFromTarget(
    HandEyeSetup setup,
    const Rigid3& x,
    const Rigid3& y,
    const std::vector<Rigid3>& base_from_gripper);

// The camera-pose residual of every station under estimate->x, ->y: fills
// estimate->errors and the RMS values.
void FillStationErrors(HandEyeSetup setup,
                       const std::vector<Rigid3>& base_from_gripper,
                       const std::vector<Rigid3>& camera_from_target,
                       Estimate* estimate);

}  // namespace calib::handeye
