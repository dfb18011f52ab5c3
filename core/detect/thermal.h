#pragma once

#include "core/detect/chessboard.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// Chessboard detection in thermal (LWIR) images (docs/detection.md, "Thermal
// images"), on top of DetectChessboard.
//
// A heated board seen by a thermal camera differs from a printed board seen by
// a colour camera in three ways that break DetectChessboard as is: the levels
// are often inverted (black paint emits more, so the squares that are black
// in RGB are bright), the contrast is low and uneven (the board cools from its
// edges), and the board's frame or edge can show as a bright rim right around
// the outer squares, with no quiet zone. The pipeline:
//   1. ThermalTo8Bit (16-bit radiometric counts -> 8-bit by a percentile
//      stretch);
//   2. for each pre-processed image in turn (below), DetectChessboard
//      without sub-pixel refinement;
//   3. the first detection that passes the grid checks (below) is refined by
//      RefineChessboardCorners on the levels before CLAHE (CLAHE biases
//      cornerSubPix; 16-bit input: on the stretched counts as floats) and
//      returned.
// The pre-processed images, in the order tried: CLAHE (contrast-limited
// adaptive histogram equalisation) in the first polarity, CLAHE in the second
// polarity, then without CLAHE in the first and in the second polarity (only
// the requested polarity when it is not kAuto; without the CLAHE images when
// clahe_clip_limit is 0). SB works on the CLAHE image of the real frame in
// either polarity; the classic detector needs the outer squares dark, i.e. the
// right polarity.

// The levels of a board in a thermal image with respect to the printed board
// (and to an RGB image of it).
//   kNormal: black squares dark, as printed;
//   kInverted: black squares bright (the usual case for a heated board);
//   kAuto: not known; try both.
enum class ThermalPolarity { kAuto, kNormal, kInverted };

// "auto", "normal", "inverted".
std::string ThermalPolarityName(ThermalPolarity p);
// The polarity of a name of ThermalPolarityName (exact, lower case);
// std::nullopt for any other text.
std::optional<ThermalPolarity> ThermalPolarityFromName(std::string_view name);

struct ThermalDetectionOptions {
  // Which polarities to try. kAuto tries kInverted first, then kNormal: a
  // heated board usually shows inverted (the case of the real frame in
  // docs/detection.md), and the classic detector, the fallback, finds a board
  // only in the right polarity, so the likely one first saves a failing
  // attempt (0.3-0.7 s) on most frames. A fixed polarity tries only that one
  // (half the cost when nothing is found).
  ThermalPolarity polarity = ThermalPolarity::kAuto;

  // 16-bit images only (ThermalTo8Bit): the counts at these percentiles of
  // all pixels map to 0 and 255, linearly, clipped outside. 1 and 99: the
  // hottest and coldest 1 % (hot spots, dead pixels) do not set the range;
  // the board needs much more than 1 % of the frame to be seen at all.
  // 0 <= low < high <= 100.
  double stretch_low_percent = 1.0;
  double stretch_high_percent = 99.0;

  // CLAHE (cv::createCLAHE) on the 8-bit image before the first attempts;
  // clip limit 0 = no CLAHE images. 2.0 with 4x4 tiles: on the real frame SB
  // finds the board after CLAHE with clip 1-3 and 4x4 tiles (8x8 tiles leave
  // it to the classic detector, 5x slower), and not at all without CLAHE.
  // clahe_clip_limit >= 0, clahe_tiles in [1, 64].
  double clahe_clip_limit = 2.0;
  int clahe_tiles = 4;

  // The grid checks (below): a neighbouring step along a row or column may
  // differ from the previous one by at most this fraction of their mean
  // length. Perspective and lens distortion change the step slowly (< 10 %
  // from one square to the next on the real frame, with its strong barrel
  // distortion); a grid snapped to a rim or to clutter jumps. In (0, 2].
  double max_step_change = 0.4;
  // The square check (below): every two neighbouring squares of the board,
  // its outer ring included, must differ in the board's sense by at least
  // this fraction of the median difference between neighbouring squares
  // inside the corners. Measured weakest pair: 19 % on the real thermal frame
  // (cool outer squares at the bottom left), 56 % on the RGB frame, ~100 % on
  // renders; a false grid with a row or column on the bright rim has a ring
  // of background squares beyond it, 0 % (renders) and -4 % (the false 7x5
  // that SB finds on the real frame). In [0, 1).
  double min_square_contrast = 0.1;
  // Look for a grid one column or one row larger on the same pre-processed
  // image after a detection (the larger-grid check below). Off only for tests
  // and known-good data.
  bool check_larger_board = true;

  // The detector options. cols and rows are overwritten by the arguments of
  // DetectThermalChessboard; its check_larger_board (the classic detector's
  // own check) is kept.
  ChessboardOptions chessboard;

  // Whether the options are usable (the ranges above, and chessboard.Check()
  // with cols = rows = 3 standing in for the call's size); if not, false with
  // the reason in *error (when not null).
  bool Check(std::string* error) const;
};

struct ThermalDetection {
  bool found = false;
  // Why not found ("empty image", "no 6x5 chessboard found (tried 4
  // pre-processed images)", ...); empty when found.
  std::string reason;
  // cols * rows corners, row-major (corners[r * cols + c]), in the order of
  // NormalizeCornerOrder, which depends on the corners' geometry only: an
  // inverted board gives the same order as the same board in normal levels.
  // Pixels, (0,0) the centre of the top-left pixel. Empty when not found.
  std::vector<Eigen::Vector2d> corners;
  // The levels of the board as found (kNormal or kInverted, never kAuto),
  // measured on the corners: kNormal when the squares of the same colour as
  // the outer square beyond corners[0] (the board's (-s, -s) square: black on
  // a printed board, as in BoardRenderer's images and OpenCV's pattern) are
  // darker than the others, kInverted when brighter. This is measured rather
  // than taken from the attempt that succeeded because SB often finds a board
  // in either polarity of the image (which one worked is in preprocessing).
  // Since the corner order is geometric, a board with an even number of
  // squares on one side (6x5 inner corners = 7x6 squares) turned by 180
  // degrees reads as the other polarity; for views of one board by an RGB and
  // a thermal camera side by side it tells whether the thermal levels are
  // inverted (the real RGB frame: kNormal; the real thermal frame:
  // kInverted). kNormal when not found.
  ThermalPolarity polarity = ThermalPolarity::kNormal;
  // "sb" or "classic": which OpenCV detector found the board.
  std::string detector;
  // What was done to the image before the detector, e.g. "CLAHE 2.0/4x4,
  // inverted" or "16-bit stretch 1..99 % (3012..8991 counts), CLAHE 2.0/4x4,
  // normal".
  std::string preprocessing;
  // One line like DescribeDetection's:
  //   "thermal0000.jpg: 30 corners (sb, spacing 32.5 px, window 10 px;
  //    CLAHE 2.0/4x4, inverted; board inverted)"
  //   "x.png: skipped: no 6x5 chessboard found (tried 4 pre-processed images)"
  std::string description;
  // Smallest distance between neighbouring corners (px) and the cornerSubPix
  // half-window, as in ChessboardDetection.
  double corner_spacing_px = 0.0;
  int refine_half_window_px = 0;
};

// The 8-bit grey image of a thermal frame, for the detectors:
//   - 8-bit, 1, 3 or 4 channels: as ToGray (a view when already grey);
//   - 16-bit unsigned, 1 channel (raw radiometric counts): stretched linearly
//     so that the stretch_low_percent / stretch_high_percent percentiles of
//     ThermalDetectionOptions' defaults (1 and 99) map to 0 and 255, clipped;
//     a flat image (both percentiles equal) maps to 0;
//   - anything else: false with the reason ("empty image", "unsupported image
//     depth ...", "unsupported number of channels 2 ...").
// Never throws.
bool ThermalTo8Bit(const cv::Mat& image, cv::Mat* gray, std::string* reason);

// As above with explicit percentiles (0 <= low < high <= 100, CHECKed); when
// `range` is not null, the counts mapped to 0 and 255 are stored in it (for an
// 8-bit input: 0 and 255).
bool ThermalTo8Bit(const cv::Mat& image,
                   double low_percent,
                   double high_percent,
                   cv::Mat* gray,
                   std::string* reason,
                   cv::Vec2d* range = nullptr);

// The geometric grid checks of DetectThermalChessboard (the first three
// there: inside the image, no fold, steady steps) on a cols x rows row-major
// grid of corners: true, or false with the
// reason in *why ("corner 3 lies outside the image", "the square between
// corners 7 and 14 is folded or not convex", "the corner step changes by 63 %
// along row 2 (at most 40 %)"). CHECKs the sizes (cols, rows >= 2,
// corners.size() == cols * rows) and that why is not null.
bool PlausibleChessboardGrid(int cols,
                             int rows,
                             const std::vector<Eigen::Vector2d>& corners,
                             const cv::Size& image_size,
                             double max_step_change,
                             std::string* why);

// Finds a cols x rows (inner corners) chessboard in a thermal image (8-bit or
// 16-bit, see ThermalTo8Bit), as described at the top of this file.
//
// Grid checks. A detection is accepted only when
//   - all corners lie inside the image ([0, width - 1] x [0, height - 1]);
//   - every square between four neighbouring corners is a convex quadrilateral
//     of the same orientation as the others (no fold);
//   - along every row and every column, consecutive steps between corners
//     differ by at most max_step_change times their mean length;
//   - the squares alternate: the (cols + 1) x (rows + 1) squares, the outer
//     ring found by extrapolating the corner grid one step outwards, are
//     sampled around their centres (on the levels before CLAHE; squares
//     whose window leaves the image are skipped), and every two neighbouring
//     squares must differ in the board's sense by at least
//     min_square_contrast of the median difference inside the corners. This
//     is what catches a grid snapped to a bright rim: beyond a row of corners
//     on the rim there is no row of squares, only background;
//   - (check_larger_board) no (cols + 1) x rows or cols x (rows + 1) grid that
//     passes the checks above is found by SB (non-exhaustive) in the same
//     pre-processed image (for a classic detection, DetectChessboard has
//     already looked for larger classic grids when
//     chessboard.check_larger_board is set, and rejects on any):
//     either it contains the detection (all corners within a quarter of the
//     spacing of its corners: the board is larger than asked for, and a part
//     of it would shift the board frame between views) or it lies elsewhere
//     (two plausible boards: ambiguous). A larger grid that fails the checks
//     is ignored: such as the false 6x6 board that OpenCV's exhaustive SB
//     finds on the CLAHE image of the real frame, the true 6x5 plus a row
//     along the bright rim above it, whose steps along that row change by
//     57 % (the true board's change by at most 6 %).
// A detection that fails a check is dropped and the next pre-processed image
// tried; the reason of the last failure is kept when none succeeds.
//
// Never throws and never CHECKs on the image (all failures are found = false
// with the reason); CHECKs that options.Check() holds and cols, rows >= 3.
// `image_name` is used only for the description. Cost: docs/detection.md.
ThermalDetection DetectThermalChessboard(const cv::Mat& image,
                                         int cols,
                                         int rows,
                                         const ThermalDetectionOptions& options,
                                         const std::string& image_name);

}  // namespace calib
