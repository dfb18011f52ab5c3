#pragma once
// Plausibility checks of the views of a camera calibration (issue 14, item 1;
// docs/calib_camera.md, "Consistency checks"): a board behind the camera, or
// where the lens model does not see (the view is dropped), a board seen edge-on, a view whose corners fit the model
// far worse than the others' (warnings). Corner outliers and views with more
// outlier corners than inliers are the refinement's (intrinsics.cc's veto).
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "problems/intrinsics/intrinsics_types.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calib::intrinsics {

// A view whose normal is further than this from the ray to the board's centre
// is seen edge-on (deg).
constexpr double kMaxViewingAngleDeg = 85.0;
// A view whose inlier RMS exceeds both this many times the median view's and
// kMinFarViewRmsPx is far beyond the others.
constexpr double kFarViewRmsRatio = 2.0;
constexpr double kMinFarViewRmsPx = 0.25;

// The smallest camera-frame z (m) of the board points p_on_board (board
// frame, z = 0) under camera_from_board; +inf for no points.
double MinBoardDepthM(const Rigid3& camera_from_board,
                      const std::vector<Eigen::Vector2d>& p_on_board);

// The angle (deg, 0..90) between the board's normal and the ray from the
// camera to the centroid of p_on_board.
double ViewingAngleDeg(const Rigid3& camera_from_board,
                       const std::vector<Eigen::Vector2d>& p_on_board);

// A board corner that the lens model does not see.
struct UnseenCorner {
  double z_m = 0.0;            // its depth in the camera frame
  double incidence_deg = 0.0;  // its angle from the optical axis, 0..180
  bool folds_back = false;     // projected, but past the fold (below)
};

// The first corner of p_on_board (board frame, z = 0) under camera_from_board
// that `model` with `params` does not see, or std::nullopt when it sees them
// all. "Behind the camera" depends on the model: a corner is unseen where
// Project fails (Z <= 0 for the perspective models, outside the double
// sphere's cone, camera_model.h), or, for the models that are not
// perspective, where the pixel it projects to unprojects to another
// direction (beyond the angle at which a Kannala-Brandt lens's theta_d(theta)
// stops increasing, the projection folds back: two directions share each
// pixel there). A fisheye with more
// than 180 degrees of field sees corners with Z < 0, and they are kept.
std::optional<UnseenCorner> FirstUnseenCorner(
    CameraModelType model,
    const std::vector<double>& params,
    const Rigid3& camera_from_board,
    const std::vector<Eigen::Vector2d>& p_on_board);

// Why a view is dropped for a corner its model does not see: "left3.png: the
// board is behind the camera at the closed-form seed (a corner at z = -0.012
// m in the camera frame): an implausible pose, view dropped"; for a corner at
// Z > 0, or one a wide-angle model projects but past its fold, the angle and
// the model say why.
std::string BehindCameraMessage(const std::string& view_name,
                                const UnseenCorner& corner,
                                CameraModelType model,
                                const std::string& when);

// Warnings for result.views (refined poses): edge-on boards (with
// p_on_board[v] the board points of result.views[v]) and views whose inlier
// RMS is far beyond the median view's.
std::vector<std::string> ViewWarnings(
    const std::vector<ViewStats>& views,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board);

}  // namespace calib::intrinsics
