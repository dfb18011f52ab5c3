#pragma once
// Options and results of hand-eye calibration from robot and camera poses (AX=XB, AX=YB).
// docs/handeye_poses.md is the math.
#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"
#include "core/optim/solve.h"
#include "core/solvers/hand_eye.h"

#include <Eigen/Core>
#include <ceres/solver.h>

#include <string>
#include <vector>

namespace calib::handeye {

// Which closed forms seed the refinement: the AX=XB family (Park-Martin, Tsai-Lenz,
// Daniilidis, each followed by Y given X) or Shah's AX=YB (both unknowns at once).
enum class Mode { kAxxb, kAxyb };

struct Options {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  Mode mode = Mode::kAxxb;
  // "auto": the seed with the lowest robust residual is kept; or one name of
  // SeedNames(mode) to force it.
  std::string seed = "auto";
  MotionPairOptions pairs;

  // Robust loss of each station's whitened 6-D residual; its scale in sigmas of that residual
  // (0 = 3).
  LossType loss = LossType::kCauchy;
  double loss_scale = 0.0;
  // Known 1-sigma of each rotation component (deg) and translation component (m) of a
  // station's camera-pose residual; 0 = estimated robustly from the residuals.
  double sigma_rotation_deg = 0.0;
  double sigma_translation_m = 0.0;
  // A station is an outlier when its whitened residual norm exceeds this (chi with 6 degrees
  // of freedom: P(> 5) = 3e-4).
  double outlier_sigma = 5.0;
  // k of the k-fold held-out check (0 = none; capped at the number of stations).
  int folds = 5;
  // Also try the inputs inverted and warn when one fits far better.
  bool check_direction = true;

  SolveOptions solve;
  bool Check(std::string* error) const;
};

// The seed names of a mode: axxb {"park", "tsai", "daniilidis"}, axyb {"shah"}.
std::vector<std::string> SeedNames(Mode mode);

// Residual of one station: the measured camera_from_target against the one X
// and Y predict, in the camera frame: the angle of R_pred R_meas^T and the
// distance |t_pred - t_meas| of the target's position (cost_functions.h).
struct StationError {
  double rotation_deg = 0.0;    // angle of the rotation residual
  double translation_mm = 0.0;  // norm of the translation residual
};

// X and Y with their joint covariance.
struct Estimate {
  std::string name;  // "park", ..., "refined"
  bool ok = false;
  std::string message;  // why not ok
  Rigid3 x;
  Rigid3 y;
  // 12x12 over [X rotation vector (rad, left correction, in X's target frame), X translation (m),
  // the same for Y]; empty when not computed (covariance_message says why).
  Eigen::MatrixXd covariance;
  std::string covariance_message;
  std::vector<StationError> errors;  // per station (input order)
  double rms_rotation_deg = 0.0;     // over all stations
  double rms_translation_mm = 0.0;
  double robust_cost =
      0.0;  // median whitened residual norm, the seed selection criterion
  double seconds = 0.0;  // time spent on this estimate
};

struct MotionDiversity {
  int num_pairs = 0;          // motion pairs used by the AX=XB seeds
  int num_pairs_skipped = 0;  // left out for too little rotation
  double max_pair_rotation_deg = 0.0;
  double median_pair_rotation_deg = 0.0;
  // Ratio of the smallest to the largest eigenvalue of the scatter of the pairs' rotation
  // axes (0: all about one axis; about 1 for axes spread over the sphere).
  double axis_spread = 0.0;
  Eigen::Vector3d dominant_axis =
      Eigen::Vector3d::Zero();  // in the gripper frame
  bool ok = true;
  std::string warning;  // what motions to add, when !ok
};

struct DirectionCheck {
  bool suspicious = false;
  // RMS rotation residual (deg) of the kept seed with the inputs as given, and
  // of the Park-Martin seed with the robot poses inverted (which fits as well
  // as the camera poses inverted, or the other setup).
  double given_rms_rotation_deg = 0.0;
  double best_rms_rotation_deg = 0.0;
  // The suggested fix: invert_robot alone (one input inverted, or the wrong
  // setup), or both (X implausibly long: both inputs inverted).
  bool invert_robot = false;
  bool invert_camera = false;
  std::string advice;  // what to change in the file or the flags
};

struct Result {
  bool ok = false;
  std::string message;  // why the data could not be calibrated
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  Mode mode = Mode::kAxxb;

  std::vector<Estimate>
      seeds;           // every closed form of the mode, in SeedNames order
  int kept_seed = -1;  // index into seeds
  Estimate refined;

  double sigma_rotation_deg = 0.0;
  double sigma_translation_m = 0.0;
  bool sigma_estimated = true;
  LossType loss = LossType::kCauchy;
  double loss_scale = 0.0;  // in sigmas of the whitened residual

  // Per station: whitened residual norm at the refined solution, the robust weight, outlier.
  std::vector<double> whitened_norms;
  std::vector<double> weights;
  std::vector<bool> is_outlier;
  int num_outliers = 0;
  double outlier_threshold = 0.0;  // whitened norm above which a station is one

  MotionDiversity diversity;
  DirectionCheck direction;

  // k-fold held-out prediction error of each station's camera pose (NaN when not computed),
  // and their RMS over the inliers.
  int folds = 0;
  std::vector<StationError> holdout_errors;
  double holdout_rms_rotation_deg = 0.0;
  double holdout_rms_translation_mm = 0.0;

  ceres::Solver::Summary summary;  // of the final stage
  std::vector<ReportSolverRun> solver_runs;
};

}  // namespace calib::handeye
