#include "core/detect/charuco.h"

#include <glog/logging.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace calib {
namespace {

// Half-size of the cornerSubPix window = round(kWindowFactor * free * s),
// clamped to [kMinHalfWindowPx, kMaxHalfWindowPx], where s is the smallest
// distance between neighbouring detected corners and free = (square_m -
// marker_m) / (2 square_m) is the fraction of the spacing between a corner and
// the nearest marker corner (along each axis): unlike on a chessboard, the
// nearest edge that does not pass through the corner is a marker's border, not
// the far side of a square. See docs/detection.md, "ChArUco".
// Measured on rendered 5x7 boards (marker/square 0.75, spacing ~64 px, so 8 px
// from a corner to the nearest marker corner), RMS / max error over 240
// corners with 0.8 px blur: factor 0.4: 0.077 / 0.16 px, 0.6: 0.050 / 0.10,
// 0.7: 0.045 / 0.095, 0.8: 0.043 / 0.095, 1.0: 0.046 / 0.24 (the window
// starts to take in the marker's corner), 1.3: 0.13 / 0.44. With 1.5 px blur
// 0.4 breaks down (0.46 / 1.5 px: the window is narrower than the blurred
// edges), 0.7 gives 0.047 / 0.11. 0.7 leaves margin on both sides.
// Smaller boards in the image are less accurate whatever the window: a 12x9
// board at ~28 px spacing (3.5 px to the marker, h = 2) gives 0.10 / 0.09 /
// 0.35 px RMS sharp / 0.8 px / 1.5 px blur, because no window both clears the
// marker and covers a blurred edge. A minimum of 3 px helps there (0.08 px at
// 1.5 px blur) but hurts elsewhere (8x6 at ~38 px, sharp: max 0.42 px instead
// of 0.17), so the minimum stays 2. OpenCV's own corners are at 0.7 px RMS in
// all these cases.
constexpr double kWindowFactor = 0.7;
constexpr int kMinHalfWindowPx = 2;
constexpr int kMaxHalfWindowPx = 15;

void CheckCharucoSpec(const BoardSpec& spec) {
  CHECK(spec.kind == BoardKind::kCharuco);
  CHECK_GE(spec.squares_x, 3);
  CHECK_GE(spec.squares_y, 3);
  CHECK_EQ(spec.board.cols, spec.squares_x - 1);
  CHECK_EQ(spec.board.rows, spec.squares_y - 1);
  CHECK_GT(spec.board.square_m, 0.0);
  CHECK_GT(spec.marker_m, 0.0);
  CHECK_LT(spec.marker_m, spec.board.square_m);
  CHECK_GE(ArucoDictionaryId(spec.dictionary), 0)
      << "unknown dictionary " << spec.dictionary;
}

cv::Ptr<cv::aruco::CharucoBoard> MakeBoard(const BoardSpec& spec) {
  return cv::aruco::CharucoBoard::create(
      spec.squares_x,
      spec.squares_y,
      static_cast<float>(spec.board.square_m),
      static_cast<float>(spec.marker_m),
      cv::aruco::getPredefinedDictionary(ArucoDictionaryId(spec.dictionary)));
}

// Smallest distance between detected row or column neighbours (px); infinity
// when no two neighbours were detected.
double SmallestSpacing(const BoardSpec& spec,
                       const std::vector<std::optional<Eigen::Vector2d>>& c) {
  double spacing = std::numeric_limits<double>::infinity();
  for (int r = 0; r < spec.board.rows; ++r) {
    for (int col = 0; col < spec.board.cols; ++col) {
      const auto& p = c[r * spec.board.cols + col];
      if (!p) continue;
      if (col + 1 < spec.board.cols && c[r * spec.board.cols + col + 1]) {
        spacing =
            std::min(spacing, (*c[r * spec.board.cols + col + 1] - *p).norm());
      }
      if (r + 1 < spec.board.rows && c[(r + 1) * spec.board.cols + col]) {
        spacing = std::min(spacing,
                           (*c[(r + 1) * spec.board.cols + col] - *p).norm());
      }
    }
  }
  return spacing;
}

}  // namespace

CharucoDetection DetectCharuco(const cv::Mat& image,
                               const BoardSpec& spec,
                               int min_corners) {
  CheckCharucoSpec(spec);
  CHECK_GE(min_corners, 1);
  CharucoDetection detection;
  try {
    cv::Mat gray;
    if (!ToGray(image, &gray, &detection.reason)) return detection;
    const cv::Ptr<cv::aruco::CharucoBoard> board = MakeBoard(spec);

    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(
        gray, board->dictionary, marker_corners, marker_ids);
    // Markers of the same dictionary that are not on this board (another
    // board in view, or a larger board) must not vote for corners.
    std::vector<std::vector<cv::Point2f>> board_corners;
    std::vector<int> board_ids;
    for (size_t i = 0; i < marker_ids.size(); ++i) {
      if (std::find(board->ids.begin(), board->ids.end(), marker_ids[i]) !=
          board->ids.end()) {
        board_corners.push_back(marker_corners[i]);
        board_ids.push_back(marker_ids[i]);
      }
    }
    detection.num_markers = static_cast<int>(board_ids.size());
    if (board_ids.empty()) {
      detection.reason =
          marker_ids.empty()
              ? "no ArUco marker of " + spec.dictionary + " found"
              : "no marker of this board found (" +
                    std::to_string(marker_ids.size()) + " other " +
                    spec.dictionary + " markers)";
      return detection;
    }

    std::vector<cv::Point2f> points;
    std::vector<int> ids;
    cv::aruco::interpolateCornersCharuco(
        board_corners, board_ids, gray, board, points, ids);
    const int num_ids = spec.board.cols * spec.board.rows;
    std::vector<std::optional<Eigen::Vector2d>> corners(num_ids);
    for (size_t i = 0; i < ids.size() && i < points.size(); ++i) {
      if (ids[i] < 0 || ids[i] >= num_ids) continue;
      if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y)) continue;
      corners[ids[i]] = Eigen::Vector2d(points[i].x, points[i].y);
    }

    // Refine with a window that stays clear of the marker borders.
    const double spacing = SmallestSpacing(spec, corners);
    if (std::isfinite(spacing)) {
      const double free_fraction =
          (spec.board.square_m - spec.marker_m) / (2.0 * spec.board.square_m);
      const int half_window =
          std::clamp(static_cast<int>(
                         std::lround(kWindowFactor * free_fraction * spacing)),
                     kMinHalfWindowPx,
                     kMaxHalfWindowPx);
      std::vector<cv::Point2f> refined;
      std::vector<int> refined_ids;
      for (int id = 0; id < num_ids; ++id) {
        if (!corners[id]) continue;
        refined.emplace_back(static_cast<float>(corners[id]->x()),
                             static_cast<float>(corners[id]->y()));
        refined_ids.push_back(id);
      }
      cv::cornerSubPix(
          gray,
          refined,
          cv::Size(half_window, half_window),
          cv::Size(-1, -1),
          cv::TermCriteria(
              cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
      for (size_t i = 0; i < refined.size(); ++i) {
        // A corner that diverged is dropped rather than kept unrefined.
        if (std::isfinite(refined[i].x) && std::isfinite(refined[i].y)) {
          corners[refined_ids[i]] = Eigen::Vector2d(refined[i].x, refined[i].y);
        } else {
          corners[refined_ids[i]].reset();
        }
      }
    }

    detection.num_corners = static_cast<int>(std::count_if(
        corners.begin(), corners.end(), [](const auto& c) { return c; }));
    if (detection.num_corners == 0) {
      detection.reason = "no ChArUco corner found (" +
                         std::to_string(detection.num_markers) +
                         " markers, too few adjacent to a corner)";
      return detection;
    }
    detection.corners = std::move(corners);
    if (detection.num_corners < min_corners) {
      detection.reason = "only " + std::to_string(detection.num_corners) +
                         " ChArUco corners found (need " +
                         std::to_string(min_corners) + ")";
      return detection;
    }
    detection.found = true;
  } catch (const cv::Exception& e) {
    detection = CharucoDetection();
    detection.reason = std::string("OpenCV error: ") + e.what();
  }
  return detection;
}

cv::Mat DrawCharucoBoard(const BoardSpec& spec,
                         int pixels_per_square,
                         int margin_px) {
  CheckCharucoSpec(spec);
  CHECK_GE(pixels_per_square, 8);
  CHECK_GE(margin_px, 0);
  const cv::Size size(spec.squares_x * pixels_per_square + 2 * margin_px,
                      spec.squares_y * pixels_per_square + 2 * margin_px);
  cv::Mat image;
  MakeBoard(spec)->draw(size, image, margin_px, 1);
  CHECK_EQ(image.type(), CV_8UC1);
  return image;
}

std::vector<Eigen::Vector2d> DrawnCharucoCorners(const BoardSpec& spec,
                                                 int pixels_per_square,
                                                 int margin_px) {
  std::vector<Eigen::Vector2d> corners;
  for (int id = 0; id < spec.board.cols * spec.board.rows; ++id) {
    corners.emplace_back(
        margin_px + (id % spec.board.cols + 1) * pixels_per_square - 0.5,
        margin_px + (id / spec.board.cols + 1) * pixels_per_square - 0.5);
  }
  return corners;
}

}  // namespace calib
