#pragma once

// Synthetic images of a planar chessboard with known ground truth (camera
// model, intrinsics, board poses, corner pixels), for the intrinsics tests and
// the demo (calib_synth --kind=board_images).
//
// The board follows the detector's convention (core/geometry/planar_board.h):
// a board of cols x rows INNER corners, inner corner (r, c) at (c * s, r * s,
// 0) in the board frame (s the square size, metres), row-major index r * cols
// + c. Its squares are those of a (cols + 1) x (rows + 1) chessboard, so they
// cover [-s, cols * s] x [-s, rows * s] on the board plane; the outer square
// at the board's (-s, -s) corner is black. Around the squares there is a white
// margin (paper) of `margin_squares` squares; beyond it, and where a ray
// misses the board, the image shows a flat mid-grey background.
//
// Images are rendered by inverse mapping: each (sub)pixel's ray from the
// camera model's Unproject is intersected with the board plane and the colour
// at the hit point is looked up; subsamples are averaged (a box filter over
// the pixel's area), then optionally blurred and given Gaussian noise. Pixel
// (0, 0) is the centre of the top-left pixel (docs/conventions.md), so the
// pixel (u, v) covers [u - 0.5, u + 0.5] x [v - 0.5, v + 0.5].

#include "core/camera/camera_model.h"
#include "core/geometry/planar_board.h"
#include "core/geometry/rigid3.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {

// How BoardRenderer draws the board: the printed board (its geometry and the
// paper around it), the anti-aliasing, the lens blur, the noise and the grey
// levels.
struct BoardImageOptions {
  // Inner corners and square side (core/geometry/planar_board.h); cols and
  // rows in [2, 1000].
  PlanarBoard board{9, 6, 0.025};
  // White paper around the squares, in squares, in [0, 100] (>= 1 so that the
  // detector sees a quiet zone around the outer squares).
  double margin_squares = 1.0;
  // Subsamples per pixel along each axis (supersampling x supersampling per
  // pixel, see BoardRenderer::SubsamplePosition): the anti-aliasing, in
  // [1, 16]. The rays take 12 * supersampling^2 bytes per pixel (59 MB for
  // 640x480 at 4, 236 MB at 8).
  int supersampling = 4;
  // Sigma (px) of a Gaussian blur applied after the box filter of the
  // supersampling (the lens' point spread); 0 = none.
  double blur_sigma_px = 0.5;
  // Sigma (grey levels of 0..255) of i.i.d. Gaussian noise added to every
  // pixel after the blur; 0 = none. The result is rounded and clipped to
  // 0..255.
  double noise_sigma = 0.0;
  // Grey levels (0..255) of the black squares, the white squares and margin,
  // and the background. Black and white are kept away from 0 and 255 so that
  // the noise is not clipped on the board.
  double black_level = 25.0;
  double white_level = 230.0;
  double background_level = 128.0;
  // Grey level (0..255) of the margin (the paper around the squares);
  // negative (the default) = white_level. A thermal image of a heated board
  // has a margin unlike either square colour.
  double margin_level = -1.0;
  // A rim of grey level rim_level (0..255) just outside the squares: a band
  // of this width (squares, in [0, margin_squares]) on the inner side
  // of the margin; 0 (the default) = no rim. The bright edge of a heated
  // board in a thermal image.
  double rim_width_squares = 0.0;
  double rim_level = 255.0;

  // Whether the options are usable; if not, false with the reason in *error
  // (when not null).
  bool Check(std::string* error) const;
};

// Renders a board seen by one camera. The rays of every subsample are
// computed once in the constructor (one Unproject each; they do not depend on
// the board pose), so each Render() is only a plane intersection per
// subsample. Measured for 640x480 at 4x4 supersampling on one (shared) core:
// the constructor ~1.2 s, Render() ~25 ms without noise and 35-55 ms with it.
//
// Thread-safe for concurrent Render() calls with different rngs.
class BoardRenderer {
 public:
  // `params` holds NumParams(type) intrinsics of model `type`
  // (core/camera/camera_model.h); image_size is (width, height) in pixels,
  // both >= 1. CHECKs these sizes and options.Check(). A subsample whose
  // Unproject fails (outside the invertible part of the lens) shows the
  // background.
  BoardRenderer(CameraModelType type,
                std::vector<double> params,
                const Eigen::Vector2i& image_size,
                const BoardImageOptions& options);

  // The 8-bit, 1-channel image (rows = height, cols = width) of the board at
  // `camera_from_board` (p_in_camera = camera_from_board * p_on_board, metres).
  // `rng` draws the noise (row-major, one normal deviate per pixel) and is not
  // used when options.noise_sigma == 0 (then it may be null). Deterministic:
  // the same pose and rng state give the same image.
  cv::Mat Render(const Rigid3& camera_from_board, std::mt19937_64* rng) const;

  // The noise-free, unblurred, unquantised grey level (0..255) of the
  // subsample mean of pixel (u, v) at `camera_from_board`; for tests.
  double RenderPixel(const Rigid3& camera_from_board, int u, int v) const;

  // The image position of subsample (i, j) (i along x, j along y, each in
  // [0, supersampling)) of pixel (u, v), with n = supersampling:
  //   (u - 0.5 + (i + (j + 0.5) / n) / n,  v - 0.5 + (j + (i + 0.5) / n) / n),
  // a regular n x n grid over the pixel's area, sheared so that the n^2
  // subsamples have n^2 distinct x and y positions (anti-aliases the near-
  // axis-aligned edges of a chessboard to 1/n^2 px instead of 1/n); their
  // mean is the pixel's centre (u, v).
  static Eigen::Vector2d SubsamplePosition(
      int u, int v, int i, int j, int supersampling);

  // The precomputed ray of subsample (i, j) of pixel (u, v) (the model's
  // Unproject at SubsamplePosition, stored as floats), or std::nullopt where
  // Unproject failed. CHECKs the indices.
  std::optional<Eigen::Vector3d> SubsampleRay(int u, int v, int i, int j) const;

  CameraModelType model_type() const { return type_; }
  const std::vector<double>& params() const { return params_; }
  const Eigen::Vector2i& image_size() const { return image_size_; }
  const BoardImageOptions& options() const { return options_; }

 private:
  // The mean grey level of one pixel's subsamples; `board_from_camera_*` are
  // the rotation and the camera centre in the board frame.
  double PixelValue(const Eigen::Matrix3d& board_from_camera_rotation,
                    const Eigen::Vector3d& camera_center_in_board,
                    int u,
                    int v) const;

  CameraModelType type_;
  std::vector<double> params_;
  Eigen::Vector2i image_size_;
  BoardImageOptions options_;
  // Per pixel (row-major), per subsample (j * n + i): x, y, z of the ray; x is
  // NaN where Unproject failed.
  std::vector<float> rays_;
};

// The pixels of the inner corners of `board` (row-major, as
// BoardCornerPoints3) seen by camera (type, params) at `camera_from_board`.
// False, leaving *pixels untouched, when a corner does not project (behind
// the camera, or the model's Project fails).
bool ProjectBoardCorners(CameraModelType type,
                         const std::vector<double>& params,
                         const PlanarBoard& board,
                         const Rigid3& camera_from_board,
                         std::vector<Eigen::Vector2d>* pixels);

// How RandomBoardPoses waves the board.
struct RandomBoardPoseOptions {
  int num_poses = 20;
  // Every inner corner lands at least this far (px) inside the image border,
  // and the outer edge of the squares stays inside the image, so the detector
  // sees the whole board.
  double border_margin_px = 15.0;
  // The board (its squares, without the margin) spans this fraction of the
  // image width (or height, whichever is tighter) before tilting; drawn
  // uniformly per pose. This sets the distance.
  double min_size_fraction = 0.4;
  double max_size_fraction = 0.7;
  // Angle between the board normal and the optical axis, uniform in [0,
  // max_tilt_deg], about a uniformly random axis in the board plane.
  double max_tilt_deg = 45.0;
  // Rotation about the optical axis, uniform in [-max_roll_deg,
  // max_roll_deg]. Kept well below 45 deg: there the detector's corner order
  // (NormalizeCornerOrder) flips and detections no longer match the truth
  // index for index.
  double max_roll_deg = 20.0;
  // Attempts per pose before giving up (a pose whose board leaves the image is
  // redrawn, somewhat smaller each time).
  int max_attempts_per_pose = 200;
};

// Board poses camera_from_board like a person waving a board in front of the
// camera: pose k places the board centre towards one of nine anchors (image
// centre, the four frame corners, the four edge midpoints, in turn), pushed as
// far towards it as the board size allows, with random tilt and roll, so that
// the set covers the whole image. Every pose keeps the whole board in view
// (see border_margin_px) and its corners round-trip through the model
// (Unproject(Project(p)) has p's direction, so no corner lies where the lens
// folds back). Deterministic for a given rng state. std::nullopt, with a
// LOG(WARNING), when some pose cannot be placed within max_attempts_per_pose
// (board too large for the image or the lens); CHECKs sizes and
// num_poses >= 0.
std::optional<std::vector<Rigid3>> RandomBoardPoses(
    CameraModelType type,
    const std::vector<double>& params,
    const Eigen::Vector2i& image_size,
    const PlanarBoard& board,
    const RandomBoardPoseOptions& options,
    std::mt19937_64* rng);

// The orientation of a randomly placed board (RandomBoardPoses,
// RandomThermalBoardPoses): tilted by `tilt` rad about the board-plane axis at
// `tilt_axis_angle` rad from board x, then rolled by `roll` rad about camera z;
// all zero faces the camera with board axes along camera axes.
Eigen::Quaterniond TiltedBoardRotation(double roll,
                                       double tilt,
                                       double tilt_axis_angle);

// A pose between a and b: the rotation by slerp, the translation linearly;
// fraction 0 gives a, 1 gives b. For smooth video between views.
Rigid3 InterpolatePose(const Rigid3& a, const Rigid3& b, double fraction);

}  // namespace calib
