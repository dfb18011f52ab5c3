#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace calib {

// Chessboard corner detection on top of OpenCV (docs/detection.md).
//
// Pipeline: cv::findChessboardCornersSB (CALIB_CB_NORMALIZE_IMAGE), falling
// back to the classic cv::findChessboardCorners (ADAPTIVE_THRESH |
// NORMALIZE_IMAGE); the corners of either are then refined by cv::cornerSubPix
// with a window adapted to the corner spacing, and put in a fixed order
// (NormalizeCornerOrder).
struct ChessboardOptions {
  // Inner corners per row and per column, as OpenCV's patternSize: the OpenCV
  // sample images left*.jpg are cols = 9, rows = 6. Both must be set (>= 3).
  int cols = 0;
  int rows = 0;

  // Try cv::findChessboardCornersSB first.
  bool use_sb = true;
  // Add CALIB_CB_EXHAUSTIVE | CALIB_CB_ACCURACY to the SB flags. Off: on the
  // 13 OpenCV samples it finds nothing more, is ~4x slower (0.3-0.6 s vs
  // 0.06-0.2 s per image) and its corners calibrate no better (RMS 0.256 vs
  // 0.258 px) than the plain SB corners.
  bool sb_exhaustive = false;
  // Try the classic cv::findChessboardCorners (with CALIB_CB_FAST_CHECK)
  // when SB finds nothing (or when use_sb is false). The classic detector
  // also accepts part of a larger board, so its result is rejected when a
  // grid one column or one row larger fits as well (on the 13 samples this
  // rejects one true 9x6, left12, where a spurious 10x6 fits; SB finds it).
  bool use_classic = true;
  // The larger-grid check above: two more classic calls when the classic
  // detector succeeds (they fail, in 0.2 s on the samples, up to ~1 s on a
  // sharp rendered board). Off only for tests and known-good data.
  bool check_larger_board = true;

  // Refine the detector's corners with cv::cornerSubPix (SB corners too: on
  // left02 a raw SB corner is 1.1 px off, the refined one 0.25 px).
  bool refine = true;
  // Half-size of the cornerSubPix window = round(window_factor * spacing),
  // clamped to [min_half_window_px, max_half_window_px], where spacing is the
  // smallest distance between neighbouring corners of the detection. The
  // window must not reach the edges of the neighbouring squares; on the
  // samples 0.2-0.35 all work and 0.4 already breaks on 5 of 13 views.
  // Setting min = max forces a fixed window (11 = OpenCV's tutorial's 23x23).
  double window_factor = 0.3;
  int min_half_window_px = 2;
  int max_half_window_px = 15;

  // Whether the options are usable; if not, false with the reason in *error
  // (when not null). Mirrors ceres::Solver::Options::IsValid.
  bool Check(std::string* error) const;
};

struct ChessboardDetection {
  bool found = false;
  // Why nothing was found ("no 9x6 chessboard found", "empty image", ...);
  // empty when found.
  std::string reason;
  // cols * rows corners, row-major (corners[r * cols + c]) as OpenCV's layout,
  // in pixels with (0,0) the centre of the top-left pixel; in the order of
  // NormalizeCornerOrder. Empty when not found.
  std::vector<Eigen::Vector2d> corners;
  // "sb" or "classic": which OpenCV detector found the board.
  std::string detector;
  // Smallest distance between neighbouring corners (px), before refinement.
  double corner_spacing_px = 0.0;
  // Half-size of the cornerSubPix window used (px); 0 when not refined.
  int refine_half_window_px = 0;
};

// Detects a cols x rows chessboard in `image` (8-bit, 1 channel gray, 3
// channels BGR or 4 channels BGRA). Never throws and never CHECKs on the
// image: a failure, including an OpenCV exception, is found = false with the
// reason ("empty image", "unsupported image depth ...", "no 9x6 chessboard
// found", "no 8x6 chessboard found: a 9x6 grid fits too (wrong board
// size?)", "OpenCV error: ..."). CHECKs that options.Check() holds.
// Cost on 640x480: 0.06-0.25 s when SB finds the board, ~0.2-0.35 s when
// nothing is found.
ChessboardDetection DetectChessboard(const cv::Mat& image,
                                     const ChessboardOptions& options);

// The fixed corner order, so that all views of a board agree with each other
// and do not depend on which end OpenCV starts from (SB and classic start at
// opposite ends on every sample image). Of the layouts that keep the
// cols x rows row-major shape (the grid's symmetries: 180-degree rotation,
// mirrors, and the 90-degree rotations when cols == rows), keep those whose
// rows and columns form a right-handed pair in the image (x right, y down:
// cross(row direction, column direction) > 0, i.e. the board's z axis points
// away from the camera), and of those take:
//   cols != rows: the one whose rows run right or down (row.x + row.y > 0),
//     so an upright board starts at its top-left corner with rows running
//     right, and a board held portrait starts at its top-right corner with
//     rows running down; the rule flips only for boards rolled near 45 deg;
//   cols == rows: the one whose rows run closest to +x (flips near +-45 deg).
// Row / column directions are averaged over all rows / columns. CHECKs that
// corners holds cols * rows points.
void NormalizeCornerOrder(int cols,
                          int rows,
                          std::vector<Eigen::Vector2d>* corners);

// Smallest distance (px) between row or column neighbours of a cols x rows
// row-major grid; infinity for fewer than 2 corners in both directions.
double SmallestCornerSpacing(int cols,
                             int rows,
                             const std::vector<Eigen::Vector2d>& corners);

// The sub-pixel step of DetectChessboard on its own: cv::cornerSubPix of
// `corners` (any number, in place) on `gray` (1 channel, 8-bit or float,
// CHECKed)
// with the window of options (half-size round(window_factor * spacing_px)
// clamped to [min_half_window_px, max_half_window_px]; options.refine and the
// board size are not used). Returns the half-size used, or 0, leaving
// *corners untouched, when a corner came out non-finite. For detectors that
// find the board on a pre-processed image and refine on the original one
// (thermal.h: CLAHE moves cornerSubPix's corners by up to 0.7 px).
int RefineChessboardCorners(const cv::Mat& gray,
                            const ChessboardOptions& options,
                            double spacing_px,
                            std::vector<Eigen::Vector2d>* corners);

// One line for the per-image log / report:
//   "left01.jpg: 54 corners (sb, spacing 28.2 px, window 8 px)"
//   "left10.jpg: skipped: no 9x6 chessboard found"
std::string DescribeDetection(const std::string& image_name,
                              const ChessboardDetection& detection);

// `image` as 8-bit gray (a view of it when it already is), for the
// detectors: 8-bit gray, BGR or BGRA are accepted; anything else is false
// with the reason ("empty image", "unsupported image depth ...",
// "unsupported number of channels 2 ...").
bool ToGray(const cv::Mat& image, cv::Mat* gray, std::string* reason);

}  // namespace calib
