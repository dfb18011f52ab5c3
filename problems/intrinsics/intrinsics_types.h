#pragma once

// The inputs, options and results of a camera calibration (calib_camera).
// docs/calib_camera.md has the math: the residual, the seed, the two stages,
// the covariance, and every metric.

#include "core/camera/camera_model.h"
#include "core/geometry/planar_board.h"
#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"
#include "core/optim/solve.h"
#include "core/optim/staged_solve.h"

#include <Eigen/Core>
#include <ceres/solver.h>

#include <optional>
#include <string>
#include <vector>

namespace calib::intrinsics {

// The corners of one board in one image.
struct View {
  std::string name;  // image file name or "frame 12": used in every message
  // Board position of each corner: r * cols + c for the corner in board row r,
  // column c (the corner id of core/geometry/planar_board.h; ChArUco ids).
  std::vector<int> ids;
  // The observed pixel of each corner (px, (0,0) the centre of the top-left
  // pixel), same order as ids.
  std::vector<Eigen::Vector2d> pixels;
  // Per corner weight w (the corners file's 2^-level): the corner's sigma is
  // sigma / w, as in mrcal. Empty = all 1.
  std::vector<double> weights;
};

struct Options {
  CameraModelType model = CameraModelType::kRadtan5;
  // Parameter names (ParamNames(model)) held at their seed value.
  std::vector<std::string> fixed;
  // Robust loss of each corner's 2-D residual (px) in the first stage. With
  // kNone the calibration is plain least squares over every corner, exactly
  // cv::calibrateCamera's objective: outliers are flagged but kept.
  LossType loss = LossType::kCauchy;
  // Where the loss stops being quadratic (px); 0 = automatic,
  // kAutoLossScaleSigmas robust sigmas of the seed's residuals, at least
  // kMinAutoLossScalePx.
  double loss_scale_px = 0.0;
  // A corner is an outlier when its residual norm exceeds outlier_sigma times
  // the per-axis sigma. |r| / sigma of a 2-D Gaussian residual is Rayleigh:
  // P(|r| > 5 sigma) = exp(-12.5) = 3.7e-6, one clean corner in 270000.
  double outlier_sigma = 5.0;
  // The projection-uncertainty and distortion maps: grid columns (rows follow
  // the image's aspect).
  int map_columns = 32;
  SolveOptions solve;
  bool Check(std::string* error) const;
};

// The closed-form seed uses at most this many views (evenly spaced); the
// refinement uses all.
constexpr int kMaxSeedViews = 24;

// One estimate of the camera.
struct Estimate {
  std::vector<double> params;  // NumParams(model), ParamNames order
  // Covariance of params (px^2 for fx..cy; rows and columns of fixed
  // parameters are zero); empty when not computed (covariance_message says
  // why).
  Eigen::MatrixXd covariance;
  std::string covariance_message;
  // camera_from_board of each used view (Result::views order).
  std::vector<Rigid3> camera_from_board;
  double rms_error_px = 0.0;  // over every corner and both axes
};

// One corner's residual at the refined solution.
struct CornerResidual {
  int view = 0;  // index into Result::views
  int id = 0;    // board position (View::ids)
  Eigen::Vector2d observed = Eigen::Vector2d::Zero();
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();  // projected - observed
  double weight = 1.0;                                 // the input weight w
  double robust_weight = 1.0;  // rho' of the last robust stage's loss
  bool outlier = false;
};

struct ViewStats {
  std::string name;
  int num_corners = 0;
  int num_outliers = 0;
  double rms_error_px = 0.0;         // all corners, both axes
  double inlier_rms_error_px = 0.0;  // inliers only
  // ROS's linearity error (docs): NaN when no board row has 3 corners.
  double linearity_px = 0.0;
  double inlier_linearity_px = 0.0;
  Rigid3 camera_from_board;
  // 1-sigma of the pose: rotation (deg, rotation vector) and translation (m).
  Eigen::Vector3d rotation_sigma_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_sigma_m = Eigen::Vector3d::Zero();
};

// Residual statistics over a set of corners, both axes.
struct ResidualStats {
  int num_corners = 0;
  double rms_px = 0.0;
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d std_px = Eigen::Vector2d::Zero();
  double linearity_px = 0.0;  // RMS over the views' rows (docs)
};

// Grids over the image: values(i, j) at pixel (j * (width - 1) / (cols - 1),
// i * (height - 1) / (rows - 1)); NaN where the model cannot unproject.
struct ImageMaps {
  // The 1-sigma (largest axis of the 2x2 covariance) of the pixel of a fixed
  // camera-frame ray under the intrinsics' covariance (px).
  Eigen::MatrixXd projection_sigma_px;
  // |pixel - pinhole pixel of the same ray| (px): how far the lens moves it;
  // NaN also where the ray is not in front of the camera (fisheye beyond
  // 90 deg).
  Eigen::MatrixXd distortion_px;
  // Grid pixels the model could not unproject.
  int num_not_invertible = 0;
};

struct Result {
  bool ok = false;
  std::string message;
  CameraModelType model = CameraModelType::kRadtan5;
  Eigen::Vector2i image_size = Eigen::Vector2i::Zero();
  std::vector<bool> fixed;  // per parameter
  Estimate closed_form;
  Estimate refined;
  // Views used, and those dropped with the reason ("left10.jpg: 3 corners,
  // at least 4 needed").
  std::vector<ViewStats> views;
  // The input index (into Calibrate's `views`) of each view of `views`, and
  // of refined.camera_from_board; after Seed(), of each view of
  // closed_form.camera_from_board.
  std::vector<int> view_indices;
  std::vector<std::string> skipped_views;
  std::vector<CornerResidual> corners;
  LossType loss = LossType::kCauchy;
  double loss_scale_px = 0.0;
  // Per-axis sigma of the final fit's residuals, sqrt(SSR / (m - n)) with m
  // the number of residuals fitted (2 per corner: the inliers with a robust
  // loss, every corner with kNone) and n the free parameters.
  double sigma_px = 0.0;
  int degrees_of_freedom = 0;  // m - n
  double outlier_threshold_px = 0.0;
  int num_outliers = 0;
  ResidualStats all;      // every corner
  ResidualStats inliers;  // without the outliers
  // Checks: radial distortion monotonic up to the image corners, the model
  // invertible over the whole image.
  bool distortion_monotonic = true;
  bool invertible_over_image = true;
  ImageMaps maps;
  std::vector<std::string> warnings;
  std::vector<ceres::Solver::Summary> summaries;  // one per stage
  std::vector<std::string> stage_names;
};

}  // namespace calib::intrinsics
