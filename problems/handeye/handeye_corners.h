#pragma once
// Hand-eye refinement on board corners (--images): the corners' reprojection
// through the kinematic chain instead of the camera poses PnP made of them.
#include "core/camera/camera_model.h"
#include "problems/handeye/handeye_types.h"

#include <Eigen/Core>

#include <vector>

namespace calib::handeye {

// The board corners seen at one station: points in the target frame and their
// pixels (same size).
struct StationCorners {
  std::vector<Eigen::Vector3d> p_in_target;
  std::vector<Eigen::Vector2d> pixels;
};

struct CornerOptions {
  LossType loss = LossType::kCauchy;
  // Where the loss stops being quadratic (px); 0 = 3 x the estimated corner
  // sigma.
  double loss_scale_px = 0.0;
  // A corner is an outlier when its reprojection error exceeds this many
  // corner sigmas (Rayleigh: P(> 5 sigma) = 4e-6).
  double outlier_sigma = 5.0;
  SolveOptions solve;
};

struct CornerRefinement {
  bool ok = false;
  std::string message;
  // X and Y with their covariance (scaled by the corner residual variance);
  // errors = the camera-pose residuals against the PnP poses given.
  Estimate refined;
  double sigma_px = 0.0;  // per axis, from the inlier corners
  double rms_px = 0.0;    // per axis, inlier corners
  int num_corners = 0;
  int num_outlier_corners = 0;
  std::vector<double> station_rms_px;        // per station (NaN when unused)
  std::vector<int> station_outlier_corners;  // per station
  std::vector<ReportSolverRun> solver_runs;
};

// Refines X and Y from `start` (a poses result's refined X, Y) on the corner
// reprojection errors of the stations with use[i] (the inliers of the poses
// step): one 2-D residual block per corner through
//   camera_from_target_i = eye_in_hand: X^-1 A_i^-1 Y; eye_to_hand: Y^-1 A_i X
// and the fixed intrinsics of `camera`; two robust stages with the corner
// sigma re-estimated, outlier corners by options.outlier_sigma, least squares
// on the inlier corners, covariance. The robot poses are taken as exact: their
// noise is not in the model (docs/handeye.md).
CornerRefinement RefineWithCorners(
    HandEyeSetup setup,
    const std::vector<Rigid3>& base_from_gripper,
    const std::vector<Rigid3>& camera_from_target,
    const std::vector<StationCorners>& corners,
    const CameraSpec& camera,
    const Estimate& start,
    const std::vector<bool>& use,
    const CornerOptions& options);

// For boards whose corner order is ambiguous (a chessboard whose detected
// order can flip by a half turn): per station, the index of the candidate
// camera pose that agrees with the robot's motion. The rotation angle between
// two stations is the same for the robot and the camera (A X = X B preserves
// it), so each station takes the candidate whose angles to the other
// stations' chosen poses best match the robot's (median absolute
// difference), in two passes from station 0's candidate 0; then, when more
// than half of the stations with two candidates took the second, every choice
// is swapped, so the target frame is the one most detections give.
std::vector<int> ChooseConsistentCandidates(
    const std::vector<Rigid3>& base_from_gripper,
    const std::vector<std::vector<Rigid3>>& candidates);

}  // namespace calib::handeye
