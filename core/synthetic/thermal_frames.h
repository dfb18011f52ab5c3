#pragma once

// Synthetic RGB + depth + thermal triplets of a heated chessboard with known
// ground truth, for the thermal-to-RGB tests and the demo (calib_synth
// --kind=thermal_frames, docs/formats.md "Synthetic thermal frames").
//
// The rig imitates the lab's (an Intel RealSense D435 colour camera with its
// depth registered to the colour image, and a thermal camera mounted beside
// it): per frame
//   - rgb: the board as the colour camera sees it (black squares dark);
//   - depth: z of the first surface along each RGB pixel's ray, in depth units
//     (1 mm), aligned to the RGB pixel grid, 0 = no depth (holes);
//   - thermal: the board as the thermal camera sees it, polarity inverted (the
//     RGB-black squares are bright), with a bright rim just outside the
//     squares.
// The board follows core/synthetic/board_images.h (a PlanarBoard, corner
// order of BoardCornerPoints3); camera_from_board poses are p_in_camera =
// camera_from_board * p_on_board, metres; thermal_from_rgb is p_in_thermal =
// thermal_from_rgb * p_in_rgb (docs/conventions.md).

#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {

// The RGB-D camera (depth registered to its colour image) and the thermal
// camera (CameraSpec: core/camera/camera_model.h).
struct ThermalRig {
  CameraSpec rgb;
  CameraSpec thermal;
  // p_in_thermal = thermal_from_rgb * p_in_rgb (translation in metres).
  Rigid3 thermal_from_rgb;
};

// Whether the rig is usable: params.size() == NumParams(type) for both
// cameras, fx, fy > 0, image sizes in [16, 8192], every value finite. If not,
// false with the reason ("thermal: ..." or "rgb: ...") in *error (when not
// null).
bool CheckThermalRig(const ThermalRig& rig, std::string* error);

// A rig like the lab's example (/work/shared/data/cali_thermal):
//   rgb: pinhole 640x480, [612.71576, 612.72723, 323.80862, 238.39876] (the
//     D435's rgb_intrinsic.txt);
//   thermal: radtan5 640x512, fx = 768, fy = 767.5, cx = 321.3, cy = 250.7,
//     k1 = -0.35, k2 = 0.12, p1 = 0.001, p2 = -0.0005, k3 = 0: a strong barrel
//     whose radial map r -> r (1 + k1 r^2 + k2 r^4) is strictly increasing (its
//     derivative >= 0.54), so the lens is invertible over the whole image;
//   thermal_from_rgb: the thermal camera 4.5 cm to the right of the RGB one
//     and 1 cm above it, turned ~4 deg towards it (toe-in, so the two views
//     overlap at the board's distance), ~1 deg of pitch and ~0.5 deg of roll.
ThermalRig DefaultThermalRig();

// How RenderThermalFrames places the board and renders the three images.
struct ThermalFrameOptions {
  // The lab's board: 6 x 5 inner corners (7 x 6 squares) of 20.5 mm, with a
  // margin of half a square around the squares (the physical board's extent:
  // what the depth camera sees; paper-white in the RGB image).
  PlanarBoard board{6, 5, 0.0205};
  double margin_squares = 0.5;
  // Number of frames, >= 1 (and <= 10000).
  int num_frames = 6;

  // ---- Board poses (drawn in the RGB camera frame). ----
  // z (m) of the board's centre (the middle of its inner corners) in the RGB
  // frame, uniform in [min_distance_m, max_distance_m]; 0 < min <= max.
  double min_distance_m = 0.28;
  double max_distance_m = 0.42;
  // Angle (deg) between the board normal and the RGB optical axis, uniform in
  // [min_tilt_deg, max_tilt_deg], 0 <= min <= max < 80. The tilt axis (in the
  // board plane) of frame k is at 360 * k / num_frames deg plus a uniform
  // +-15 deg, so the frames see the board in different orientations (Zhang's
  // intrinsics need >= 3 views of different orientation).
  double min_tilt_deg = 10.0;
  double max_tilt_deg = 35.0;
  // Rotation about the optical axis, uniform in [-max_roll_deg, max_roll_deg],
  // in [0, 40] (kept below 45 deg, where the chessboard detector's corner
  // order flips).
  double max_roll_deg = 15.0;
  // Every inner corner lands at least this far (px) inside both images, and
  // the outer edge of the board (squares and margin) inside both images; >= 0.
  double border_margin_px = 20.0;
  // Draws per frame before RenderThermalFrames gives up, >= 1.
  int max_attempts_per_frame = 2000;

  // ---- RGB image (rendered as grey, stored as BGR with B = G = R). ----
  // Supersampling, blur and noise as BoardImageOptions (same units and
  // ranges); levels: black squares, white squares and margin, background.
  int supersampling = 4;
  double rgb_blur_sigma_px = 0.5;
  double rgb_noise_sigma = 2.0;
  double rgb_black_level = 30.0;
  double rgb_white_level = 220.0;
  double rgb_background_level = 110.0;

  // ---- Thermal image (8-bit grey). ----
  // A thermal lens is softer than a colour one.
  double thermal_blur_sigma_px = 1.0;
  double thermal_noise_sigma = 2.0;
  // Grey levels (0..255) of the RGB-black squares (hot: bright), the
  // RGB-white squares (dark), the margin, the rim and the background. As in
  // the lab's example, the margin looks like the background (the board's
  // edge shows only as the rim).
  double thermal_black_square_level = 210.0;
  double thermal_white_square_level = 70.0;
  double thermal_margin_level = 100.0;
  double thermal_rim_level = 170.0;
  double thermal_background_level = 100.0;
  // Width of the rim (in squares), a band just outside the squares, inside
  // the margin: in [0, margin_squares]; 0 = no rim. 0.08 squares is
  // ~4 px at the default distances.
  double thermal_rim_width_squares = 0.08;

  // ---- Depth image (CV_16UC1, aligned to the RGB pixel grid). ----
  // One ray per RGB pixel centre (no supersampling): depth = z in the RGB
  // frame of the first surface the ray meets, the board (squares and margin)
  // or else the background wall.
  // Sigma (m) of i.i.d. Gaussian noise added to z before quantisation, in
  // [0, 0.1].
  double depth_noise_m = 0.0005;
  // Metres per depth unit, in [1e-5, 0.1] (the D435's 1 mm). z is rounded to
  // the nearest unit; values above 65535 units become 0 (no depth).
  double depth_unit_m = 0.001;
  // A wall perpendicular to the RGB optical axis at this z (m) behind the
  // board; 0 = no background depth (0 where the ray misses the board).
  // Otherwise in [max_distance_m + 0.2, 60] so it is behind every board.
  double background_depth_m = 0.8;
  // Random zero-depth blobs on the board: discs of radius
  // depth_blob_radius_squares (squares, in (0, 5]) on the board plane, centred
  // uniformly over the board (squares and margin); as many as make their
  // summed area this fraction (in [0, 1]) of the board's area (overlaps count
  // twice, so the zeroed fraction is somewhat smaller). 0 = none.
  double depth_blob_fraction = 0.02;
  double depth_blob_radius_squares = 0.6;
  // Per frame, this many zero discs of radius corner_hole_radius_squares
  // (squares, in (0, 0.5]) centred exactly on distinct random inner corners
  // (like the real example's blob over 2 corners); in [0, cols * rows].
  int num_corner_holes = 1;
  double corner_hole_radius_squares = 0.3;

  // Whether the options are usable; if not, false with the reason (naming the
  // field) in *error (when not null).
  bool Check(std::string* error) const;

  // The BoardImageOptions of the RGB and of the thermal render.
  BoardImageOptions RgbImageOptions() const;
  BoardImageOptions ThermalImageOptions() const;
};

// One frame with its ground truth.
struct ThermalFrame {
  cv::Mat rgb;      // CV_8UC3 BGR, rig.rgb.image_size
  cv::Mat depth;    // CV_16UC1, depth units (options.depth_unit_m), 0 = none
  cv::Mat thermal;  // CV_8UC1, rig.thermal.image_size
  // p_in_rgb = rgb_from_board * p_on_board; the thermal camera sees the board
  // at rig.thermal_from_rgb * rgb_from_board.
  Rigid3 rgb_from_board;
  // True pixels of the inner corners, BoardCornerPoints3 order: their
  // projection through the RGB model at rgb_from_board, and through the
  // thermal model at thermal_from_rgb * rgb_from_board.
  std::vector<Eigen::Vector2d> rgb_corners;
  std::vector<Eigen::Vector2d> thermal_corners;
  // Indices (ascending) of the corners whose depth pixel (the RGB pixel
  // nearest to rgb_corners[i], i.e. both coordinates rounded) is 0: every
  // corner hole's corner, and any other corner a random blob happens to hit.
  std::vector<int> corners_in_holes;
};

// Board poses for `num_frames` frames (rgb_from_board, see the pose fields of
// ThermalFrameOptions): every pose keeps the whole board (squares and margin)
// in front of both cameras, its front side facing both, the corners at least
// border_margin_px inside both images, the outer edge inside both images, and
// every corner round-tripping through the thermal lens. Deterministic for a
// given rng state. std::nullopt, with a LOG(WARNING), when a frame cannot be
// placed within max_attempts_per_frame draws (the board too large for the
// images at these distances, or the cameras' views do not overlap). CHECKs
// CheckThermalRig and options.Check.
std::optional<std::vector<Rigid3>> RandomThermalBoardPoses(
    const ThermalRig& rig,
    const ThermalFrameOptions& options,
    std::mt19937_64* rng);

// The depth image (CV_16UC1 of rig.rgb.image_size) of the board at
// rgb_from_board, with noise from rng (null allowed when
// options.depth_noise_m == 0) but without holes; for RenderThermalFrames and
// tests. Pixels whose ray the RGB model cannot unproject get 0.
cv::Mat RenderDepth(const CameraSpec& rgb,
                    const Rigid3& rgb_from_board,
                    const ThermalFrameOptions& options,
                    std::mt19937_64* rng);

// options.num_frames frames: the poses of RandomThermalBoardPoses, then per
// frame (in this order, all from rng) the RGB image's noise, the thermal
// image's noise, the corner holes, the random blobs and the depth noise.
// Deterministic for a given rng state. std::nullopt (LOG(WARNING)) when the
// poses cannot be placed. CHECKs CheckThermalRig(rig), options.Check() and
// rng != nullptr. Costs two BoardRenderer constructions (~1.2 s each for
// 640x480 at supersampling 4) plus ~0.1 s per frame.
std::optional<std::vector<ThermalFrame>> RenderThermalFrames(
    const ThermalRig& rig,
    const ThermalFrameOptions& options,
    std::mt19937_64* rng);

}  // namespace calib
