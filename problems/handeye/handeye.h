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

// Step 1 of Calibrate alone: every closed form of options.mode (each with its
// station errors and its least-squares covariance at its own values), the kept
// one (Result::kept_seed), the motion diversity and the direction check of the
// inputs. Result::ok is true when a closed form was kept; Result::refined and
// the per-station flags are empty until Refine(). ok == false with the reason
// as Calibrate().
Result Seed(const std::vector<Rigid3>& base_from_gripper,
            const std::vector<Rigid3>& camera_from_target,
            const Options& options);

// Steps 2-3 of Calibrate alone, from `seeded` (Seed()'s result, ok, whose
// kept estimate the caller may have replaced): the staged robust refinement
// of X and Y (core/optim/staged_solve.h), outliers, covariance, direction
// check of the result and the k-fold held-out errors. `options` must be those
// Seed() checked.
Result Refine(const std::vector<Rigid3>& base_from_gripper,
              const std::vector<Rigid3>& camera_from_target,
              const Result& seeded,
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
