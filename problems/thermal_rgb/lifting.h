#pragma once

// Lifting the chessboard corners found in the RGB image of an RGB-D camera to
// 3-D points in the RGB camera frame with the aligned depth image
// (docs/calib_thermal.md, "Depth lifting").
//
// The depth image is the RGB camera's: pixel (u, v) holds z of the point seen
// at that pixel in the RGB frame (metres = value * depth_scale_m; 0 = no
// depth), as a RealSense "aligned to colour" depth stream does.

#include "core/camera/camera_model.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib::thermal_rgb {

enum class LiftMethod {
  // Fit the board plane robustly to the valid depth pixels inside the board's
  // outline and intersect each corner's ray with it: every corner is lifted,
  // also those on depth holes, and the depth noise of single pixels (and the
  // glare of metallic squares) averages out over thousands of pixels.
  kPlane,
  // The reference tool's lifting: the depth at the corner's pixel; where it is
  // 0, the mean of the non-zero depths in a kernel_size x kernel_size window
  // (inside the image). A corner whose window has no depth is dropped.
  kWindow,
};

// "plane" or "window".
std::string LiftMethodName(LiftMethod method);
std::optional<LiftMethod> LiftMethodFromName(std::string_view name);

struct LiftOptions {
  LiftMethod method = LiftMethod::kPlane;
  // Metres per depth unit (RealSense: 0.001).
  double depth_scale_m = 0.001;
  // kWindow: the side of the hole-filling window (odd, 1..51), the reference
  // tool's `kernel_size` (its README runs it with 7).
  int kernel_size = 7;
  // kPlane: the board outline is the inner corners' grid grown by this many
  // squares on every side (the outer squares reach 1 square beyond the inner
  // corners; 0.5 keeps a margin from the board's edge, where depth bleeds
  // into the background).
  double outline_margin_squares = 0.5;
  // kPlane: a depth pixel is an inlier of the plane when its distance to it
  // is below max(plane_inlier_min_m, plane_inlier_fraction * z) (RealSense
  // D435 noise is ~1 % of z at short range), or below 3 robust sigmas of the
  // depth noise (1.4826 x the median absolute deviation of the distances)
  // when that is larger.
  double plane_inlier_min_m = 0.003;
  double plane_inlier_fraction = 0.01;
  // kPlane: at least this many valid depth pixels inside the outline.
  int min_plane_pixels = 50;

  bool Check(std::string* error) const;
};

// The board plane fitted to the depth pixels, in the RGB frame.
struct BoardPlane {
  // Unit normal, pointing towards the camera side (normal . p + offset = 0 on
  // the plane, offset > 0 for a plane in front of the camera).
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;
  // RMS distance of the inlier pixels to the plane (m).
  double rms_m = 0.0;
  int num_pixels = 0;   // valid depth pixels inside the outline
  int num_inliers = 0;  // of them, within the inlier distance
  // The outline (4 points, RGB pixels) whose pixels were used.
  std::vector<Eigen::Vector2d> outline_px;
};

struct LiftResult {
  // One per input corner: the point in the RGB frame (m), or std::nullopt
  // when it could not be lifted.
  std::vector<std::optional<Eigen::Vector3d>> p_in_rgb;
  // kWindow: the corners filled from the window (their own pixel had no
  // depth).
  int num_filled = 0;
  // Corners without a point (window without depth; ray parallel to or behind
  // the plane).
  int num_dropped = 0;
  // The board plane (kPlane; also computed for kWindow when possible, for the
  // warp's hole filling and the report).
  std::optional<BoardPlane> plane;
  // Why no corner at all could be lifted ("no depth inside the board outline
  // (0 of 31250 pixels valid)"); empty otherwise.
  std::string failure;
};

// Lifts `rgb_corners` (px, (0,0) = centre of the top-left pixel; the cols x
// rows grid of BoardCornerPoints' order, so that the board outline can be
// drawn) of an RGB image whose camera is `rgb` with `depth` (CV_16UC1 of the
// RGB image size; CHECKed). The corner rays come from rgb's model (Unproject:
// its distortion is used). Deterministic (the plane's RANSAC draws from a
// fixed seed). CHECKs options.Check() and cols * rows == rgb_corners.size().
LiftResult LiftCorners(const CameraSpec& rgb,
                       const cv::Mat& depth,
                       int cols,
                       int rows,
                       const std::vector<Eigen::Vector2d>& rgb_corners,
                       const LiftOptions& options);

}  // namespace calib::thermal_rgb
