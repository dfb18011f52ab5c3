#pragma once

// Lifting the chessboard corners found in the RGB image of an RGB-D camera to
// 3-D points in the RGB camera frame with the aligned depth image
// (docs/calib_thermal.md, "Depth lifting").
//
// The depth image is the RGB camera's: pixel (u, v) holds z of the point seen
// at that pixel in the RGB frame (metres = value * depth_scale_m; 0 = no
// depth), as a RealSense "aligned to colour" depth stream does.

#include "core/camera/camera_model.h"
#include "core/geometry/planar_board.h"
#include "problems/thermal_rgb/thermal_rgb_types.h"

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

// The depth-lifted board against the board the RGB image shows alone
// (docs/calib_thermal.md, "Depth against the RGB image"): the RGB corners and
// the RGB intrinsics give the board's pose without the depth (SolvePnP on the
// board's corners), and each lifted corner should lie where that pose puts
// it. A depth image of something else at about the board's distance (a wall:
// the wrong topic, a depth camera that lost the board), depth not aligned to
// the colour image, or RGB intrinsics of another camera show as a tilted or
// shifted board.
struct LiftAgreement {
  bool ok = false;  // false: fewer than 4 lifted corners, or no PnP pose
  // Between the plane of the lifted corners and the PnP board (deg).
  double normal_angle_deg = 0.0;
  // RMS 3-D distance of the lifted corners to where the PnP pose puts them
  // (m), and the PnP board centre's distance from the camera (m).
  double rms_distance_m = 0.0;
  double board_distance_m = 0.0;
  int num_points = 0;
};

// `rgb_px` in the order of `board`'s corners (the detector's: either of the
// chessboard's two orders works, since both are the same physical points),
// `p_in_rgb` the lifted corners (nullopt = not lifted), of equal size.
LiftAgreement CompareLiftWithRgbPose(
    const CameraSpec& rgb,
    const PlanarBoard& board,
    const std::vector<Eigen::Vector2d>& rgb_px,
    const std::vector<std::optional<Eigen::Vector3d>>& p_in_rgb);

// A frame whose lift disagrees with its RGB pose by more than either bound is
// left out of the calibration, with a warning giving both numbers; the PnP
// pose's own uncertainty at 1-2 m is a few mm and a fraction of a degree for
// a board of 30 corners, the depth's ~1 % of z (docs/calib_thermal.md).
inline constexpr double kMaxLiftAngleDeg = 5.0;
inline constexpr double kMaxLiftRmsFractionOfDistance = 0.03;

// Leaves out of *frames the frames whose depth-lifted board disagrees with the
// board their RGB corners show alone (CompareLiftWithRgbPose past
// kMaxLiftAngleDeg or kMaxLiftRmsFractionOfDistance of the board's distance),
// and their entries of *indices (parallel to *frames: the caller's numbers of
// the frames). Each one left out is a line of *dropped with both numbers, the
// bounds and the likely causes; each kept frame that could be compared a line
// of *agreements ("frame 0: depth agrees with the RGB pose to 0.02 deg, 0.04
// mm RMS"). CHECKs that *indices is as long as *frames.
void DropFramesWhoseDepthDisagrees(const CameraSpec& rgb,
                                   const PlanarBoard& board,
                                   std::vector<FrameObservations>* frames,
                                   std::vector<int>* indices,
                                   std::vector<std::string>* dropped,
                                   std::vector<std::string>* agreements);

}  // namespace calib::thermal_rgb
