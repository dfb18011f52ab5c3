#pragma once

#include "core/detect/board.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// ChArUco corner detection with OpenCV 4.6's aruco module (the pre-4.7 API:
// cv::aruco::detectMarkers, then cv::aruco::interpolateCornersCharuco from
// local marker homographies; docs/detection.md, "ChArUco").
//
// Corner ids: OpenCV numbers the (squares_x - 1) x (squares_y - 1) inner
// corners row-major, id = r * cols + c, starting at the inner corner next to
// the board's top-left square (as drawn by DrawCharucoBoard; in 4.6 that
// square is black). The detection is indexed by id, which is the index of
// BoardCornerPoints(spec.board) (that is, OpenCV's chessboardCorners shifted
// by one square; see core/geometry/planar_board.h). Unlike a chessboard, the ids identify the
// physical corner whatever the board's rotation in the image.
struct CharucoDetection {
  bool found = false;
  // Why not found ("no ArUco marker of DICT_4X4_50 found", "only 4 ChArUco
  // corners found (need 6)", "OpenCV error: ..."); empty when found.
  std::string reason;
  // cols * rows entries by corner id, pixels with (0,0) the centre of the
  // top-left pixel; std::nullopt for corners not found. Filled (partially)
  // even when found is false because there were too few corners, empty when
  // nothing was found.
  std::vector<std::optional<Eigen::Vector2d>> corners;
  // Markers of this board detected (ids outside the board are ignored).
  int num_markers = 0;
  // Corners present in `corners`.
  int num_corners = 0;
};

// Detects the ChArUco board `spec` (kind kCharuco) in `image` (8-bit gray,
// BGR or BGRA). found is true when at least `min_corners` (>= 1) corners were
// interpolated. The corners are interpolated by OpenCV and then refined by
// cv::cornerSubPix with a window adapted to the corner spacing and to the gap
// between corner and marker: interpolateCornersCharuco's own corners are off
// by about +0.5 px in x and in y (0.76 px RMS on rendered boards), the refined
// ones are unbiased, 0.045 px RMS (docs/detection.md). Never throws: image
// problems and OpenCV exceptions are found = false with the reason. CHECKs
// that spec is a valid ChArUco spec and min_corners >= 1.
CharucoDetection DetectCharuco(const cv::Mat& image,
                               const BoardSpec& spec,
                               int min_corners = 6);

// The board drawn by cv::aruco::CharucoBoard::draw as an 8-bit gray image of
// (squares_x * pixels_per_square + 2 * margin_px) x (squares_y *
// pixels_per_square + 2 * margin_px) pixels, white margin. Square (x, y)
// covers pixels [margin + x * pps, margin + (x + 1) * pps - 1], so inner
// corner id i is at pixel (margin + (i % cols + 1) * pps - 0.5, margin +
// (i / cols + 1) * pps - 0.5). For tests and demos; CHECKs that spec is a valid
// ChArUco spec, pixels_per_square >= 8 and margin_px >= 0.
cv::Mat DrawCharucoBoard(const BoardSpec& spec,
                         int pixels_per_square,
                         int margin_px);

// Where DrawCharucoBoard puts the inner corners (pixels, by id).
std::vector<Eigen::Vector2d> DrawnCharucoCorners(const BoardSpec& spec,
                                                 int pixels_per_square,
                                                 int margin_px);

}  // namespace calib
