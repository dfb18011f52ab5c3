#pragma once

#include "core/detect/chessboard.h"
#include "core/geometry/planar_board.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// The calibration board of --board (docs/detection.md, "Board specification").
enum class BoardKind { kChessboard, kCharuco };

// The board's geometry (inner corners, square side, corner order and frame:
// core/geometry/planar_board.h) with the detection extras beside it.
struct BoardSpec {
  BoardKind kind = BoardKind::kChessboard;
  // Inner corners and square side. Chessboard: cols x rows is OpenCV's
  // patternSize. ChArUco: cols and rows are squares_x - 1 and squares_y - 1
  // (set by ParseBoardSpec).
  PlanarBoard board;
  // ChArUco only: squares per row and per column, as
  // cv::aruco::CharucoBoard::create's squaresX, squaresY.
  int squares_x = 0;
  int squares_y = 0;
  // ChArUco only: side of one ArUco marker (m),
  // 0 < marker_m < board.square_m.
  double marker_m = 0.0;
  // ChArUco only: a cv::aruco::PREDEFINED_DICTIONARY_NAME name, e.g.
  // "DICT_4X4_50".
  std::string dictionary;
};

// Parses a board specification:
//   chessboard:COLSxROWS:SQUARE_M                      e.g.
//   chessboard:9x6:0.025 charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICT
//   e.g.
//     charuco:5x7:0.04:0.03:DICT_4X4_50
// COLSxROWS counts inner corners (>= 3 each: OpenCV's chessboard detectors
// refuse fewer; <= 1000 each); SQUARES_XxSQUARES_Y counts squares (>= 3 each,
// so that the inner corners are not all on one line); sizes are finite positive
// metres, the marker smaller than the square; DICT is one of the predefined
// ArUco dictionaries and must hold at least the board's floor(squares_x *
// squares_y / 2) markers (DICT_4X4_50 holds 50, a 5x7 board needs 17).
// Surrounding whitespace is ignored, the kind and the dictionary name are
// case-sensitive. On success fills *spec and returns true; otherwise returns
// false with one line in *error (when not null) that says what is wrong and
// quotes the bad part, without the flag name ("square size '-1' must be a
// positive number of metres"). CHECKs that spec is not null.
bool ParseBoardSpec(std::string_view text, BoardSpec* spec, std::string* error);

// The text form ParseBoardSpec reads back to the same spec (sizes with the
// shortest decimal that round-trips the double), e.g. "chessboard:9x6:0.025".
std::string BoardSpecToString(const BoardSpec& spec);

// The number of ArUco markers a predefined dictionary holds (50 for
// "DICT_4X4_50", 1024 for "DICT_ARUCO_ORIGINAL"), or 0 for an unknown name.
int ArucoDictionarySize(std::string_view name);

// The cv::aruco::PREDEFINED_DICTIONARY_NAME value of a predefined dictionary
// name (0 for "DICT_4X4_50"), or -1 for an unknown name.
int ArucoDictionaryId(std::string_view name);

struct BoardDetection {
  bool found = false;
  // Why the board was not found; empty when found.
  std::string reason;
  // cols * rows entries by board position (index r * cols + c, the order of
  // BoardCornerPoints(spec.board)), in pixels with (0,0) the centre of the
  // top-left pixel; std::nullopt for a corner not seen (ChArUco partial views;
  // a chessboard is found whole or not at all). Empty when not found.
  std::vector<std::optional<Eigen::Vector2d>> corners;
  // Which detector found the board: "sb", "classic" or "charuco"; empty when
  // not found.
  std::string detector;
  // One line for the per-image log / report:
  //   "left01.jpg: 54 corners (sb, spacing 28.2 px, window 8 px)"
  //   "img3.png: 17/24 corners (charuco, 9 markers)"
  //   "x.png: skipped: <reason>"
  std::string description;
};

// Detects `spec`'s board in `image` (8-bit gray, BGR or BGRA). Chessboard:
// DetectChessboard with chessboard_options (its cols and rows are replaced by
// the spec's; the corner order is NormalizeCornerOrder's). ChArUco:
// DetectCharuco (charuco.h) with its default minimum number of corners;
// chessboard_options is not used. Never throws; every failure is found = false
// with the reason. `image_name` is used only for the description. CHECKs that
// the spec is a valid parse result and that chessboard_options (with the
// spec's size) passes Check().
BoardDetection DetectBoard(const cv::Mat& image,
                           const BoardSpec& spec,
                           const ChessboardOptions& chessboard_options,
                           const std::string& image_name);

}  // namespace calib
