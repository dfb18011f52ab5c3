#pragma once

// Inputs, options and results of the thermal-to-RGB calibration
// (thermal_rgb.h; the math is in docs/calib_thermal.md).

#include "core/camera/camera_model.h"
#include "core/geometry/planar_board.h"
#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"
#include "core/optim/solve.h"
#include "core/report/report.h"

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace calib::thermal_rgb {

// The thermal camera is always radtan5 ([fx, fy, cx, cy, k1, k2, p1, p2, k3],
// OpenCV's model): the lab's camera_model.txt holds exactly these.
inline constexpr CameraModelType kThermalModel = CameraModelType::kRadtan5;

// One frame's corners: the board's corners found in the RGB image, lifted to
// 3-D, and the same board's corners found in the thermal image. Both lists
// have one entry per board corner (cols x rows); the thermal list is in the
// detector's order, which may be the RGB order reversed (the chessboard's
// 180-degree ambiguity): Calibrate resolves it.
struct FrameObservations {
  std::string name;                     // for messages ("frame 2")
  std::vector<Eigen::Vector2d> rgb_px;  // RGB corner pixels
  std::vector<std::optional<Eigen::Vector3d>> p_in_rgb;  // lifted; nullopt =
                                                         // no depth (dropped)
  std::vector<Eigen::Vector2d> thermal_px;  // thermal corner pixels
};

// Which order the thermal corners are in relative to the RGB corners.
enum class CornerOrder { kAuto, kAsDetected, kReversed };

struct Options {
  // The board (inner corners and square size), for the Zhang seed.
  PlanarBoard board;
  // Thermal image size (px).
  Eigen::Vector2i thermal_image_size = Eigen::Vector2i::Zero();
  // The RGB camera (used only when depth_sigma_m > 0: the points are then
  // also re-projected into it).
  CameraSpec rgb;
  // A thermal intrinsics guess (radtan5, 9 values); without it the seed is
  // Zhang's on the thermal views, which needs at least 3 frames.
  std::optional<std::vector<double>> thermal_guess;
  // Hold the thermal intrinsics at the guess (or at Zhang's seed) and solve
  // only thermal_from_rgb. They are held anyway with a single frame.
  bool fix_intrinsics = false;
  // Intrinsics held at their seed when the others are refined (radtan5
  // names). Default k3: a 6x5 board in a few frames does not determine a
  // sixth-order radial term (the lab's guess has k3 = 0 too).
  std::vector<std::string> fixed = {"k3"};
  // kAuto: the order whose thermal_from_rgb rotates less (it must be under
  // 90 degrees), per frame. The others force an order (tests).
  CornerOrder order = CornerOrder::kAuto;
  // Robust loss on the thermal reprojection error (px); scale 0 = automatic
  // (3 x the robust sigma, re-estimated once).
  LossType loss = LossType::kCauchy;
  double loss_scale_px = 0.0;
  // Corners whose thermal error exceeds outlier_sigma x the robust sigma are
  // outliers (dropped from the final least squares); 0 = no rejection.
  double outlier_sigma = 5.0;
  // > 0: the 3-D points become parameters, tied to their lifted depth with
  // this sigma (m) and to their RGB pixel with rgb_sigma_px, so depth noise
  // enters the fit and the covariance. 0: the lifted points are exact.
  double depth_sigma_m = 0.0;
  double rgb_sigma_px = 0.1;
  SolveOptions solve;

  bool Check(std::string* error) const;
};

struct FrameResult {
  std::string name;
  // Whether the frame was used: enough corners with a lifted point, and a
  // thermal PnP for the chosen corner order (Seed()).
  bool used = false;
  // Whether the thermal corners were used reversed, and the rotation angle of
  // the per-frame thermal_from_rgb for each order (deg; NaN when PnP failed).
  bool reversed = false;
  double angle_as_detected_deg = 0.0;
  double angle_reversed_deg = 0.0;
  double pnp_rms_as_detected_px = 0.0;
  double pnp_rms_reversed_px = 0.0;
  // The per-frame PnP thermal_from_rgb (the chosen order).
  Rigid3 pnp_thermal_from_rgb;
  int num_corners = 0;        // in the frame
  int num_without_depth = 0;  // dropped: no lifted point
  int num_outliers = 0;       // flagged by the k-sigma rule
  // Thermal RMS per axis over the used inliers (px); NaN for a frame that
  // was not used.
  double rms_px = std::numeric_limits<double>::quiet_NaN();
  // Per corner (RGB order): thermal residual (predicted - observed, px); NaN
  // for a corner without a point.
  std::vector<Eigen::Vector2d> residuals_px;
  std::vector<bool> outlier;
};

struct Result {
  bool ok = false;
  std::string message;  // why not ok

  // Closed form (seed) and refined thermal intrinsics (radtan5) and
  // thermal_from_rgb.
  std::vector<double> seed_params;
  std::vector<double> params;
  Rigid3 seed_thermal_from_rgb;
  Rigid3 thermal_from_rgb;
  std::string seed_method;  // one line: "PnP per frame with the given ..."
  bool intrinsics_refined = false;
  std::string intrinsics_note;  // why held, or which were fixed

  // Covariance of thermal_from_rgb as [rotation vector of a left correction
  // (rad), translation (m)] (core/optim/covariance.h), and of the free
  // intrinsics (indices into params). has_* false when not computable (the
  // message then says why).
  bool has_covariance = false;
  std::string covariance_message;
  Eigen::Matrix<double, 6, 6> pose_covariance =
      Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<int> free_params;
  Eigen::MatrixXd intrinsics_covariance;
  // The same at the seed (the Jacobian there, its own residual variance).
  bool has_seed_covariance = false;
  Eigen::Matrix<double, 6, 6> seed_pose_covariance =
      Eigen::Matrix<double, 6, 6>::Zero();

  // Thermal reprojection RMS per axis (px): seed over all used corners,
  // refined over all and over the inliers; the robust sigma and the outlier
  // threshold (px) and the residual variance factor of the final fit.
  double seed_rms_px = 0.0;
  double rms_px = 0.0;
  double inlier_rms_px = 0.0;
  double sigma_px = 0.0;
  double outlier_threshold_px = 0.0;
  double loss_scale_px = 0.0;
  int num_used = 0;      // corners with a point
  int num_outliers = 0;  // of them flagged
  int num_reversed_frames = 0;

  std::vector<FrameResult> frames;
  std::vector<ReportSolverRun> solver_runs;
  std::vector<std::string> warnings;
};

}  // namespace calib::thermal_rgb
