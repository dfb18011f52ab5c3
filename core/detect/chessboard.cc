#include "core/detect/chessboard.h"

#include <glog/logging.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace calib {
namespace {

std::string BoardName(const ChessboardOptions& options) {
  return std::to_string(options.cols) + "x" + std::to_string(options.rows);
}

std::vector<Eigen::Vector2d> ToEigen(const std::vector<cv::Point2f>& points) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const cv::Point2f& p : points) out.emplace_back(p.x, p.y);
  return out;
}

bool AllFinite(const std::vector<cv::Point2f>& points) {
  return std::all_of(points.begin(), points.end(), [](const cv::Point2f& p) {
    return std::isfinite(p.x) && std::isfinite(p.y);
  });
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// cornerSubPix with the adaptive window (RefineChessboardCorners); the
// half-size used, or 0 when a corner came out non-finite (*points is then
// changed all the same).
int RefineSubPix(const cv::Mat& gray,
                 const ChessboardOptions& options,
                 double spacing_px,
                 std::vector<cv::Point2f>* points) {
  // The window must stay inside the four squares around the corner: any
  // edge in it that does not pass through the corner biases cornerSubPix. On
  // the OpenCV sample left02 (spacing 21.6 px) a fixed half-size 11 (23x23
  // px) pulls corners up to 7.5 px off.
  const int half_window = std::clamp(
      static_cast<int>(std::lround(options.window_factor * spacing_px)),
      options.min_half_window_px,
      options.max_half_window_px);
  cv::cornerSubPix(
      gray,
      *points,
      cv::Size(half_window, half_window),
      cv::Size(-1, -1),
      cv::TermCriteria(
          cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
  return AllFinite(*points) ? half_window : 0;
}

}  // namespace

bool ChessboardOptions::Check(std::string* error) const {
  std::string why;
  if (cols < 3 || rows < 3) {
    why =
        "the board needs at least 3x3 inner corners (cols and rows, as "
        "OpenCV's patternSize), got " +
        std::to_string(cols) + "x" + std::to_string(rows);
  } else if (!use_sb && !use_classic) {
    why = "no detector enabled (use_sb and use_classic are both false)";
  } else if (!(window_factor > 0.0 && window_factor <= 0.5)) {
    why = "window_factor must be in (0, 0.5], got " +
          std::to_string(window_factor);
  } else if (min_half_window_px < 1 ||
             max_half_window_px < min_half_window_px) {
    why = "need 1 <= min_half_window_px <= max_half_window_px, got " +
          std::to_string(min_half_window_px) + " and " +
          std::to_string(max_half_window_px);
  }
  if (why.empty()) return true;
  if (error != nullptr) *error = why;
  return false;
}

double SmallestCornerSpacing(int cols,
                             int rows,
                             const std::vector<Eigen::Vector2d>& corners) {
  CHECK_EQ(static_cast<int>(corners.size()), cols * rows);
  double spacing = std::numeric_limits<double>::infinity();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d& p = corners[r * cols + c];
      if (c + 1 < cols) {
        spacing = std::min(spacing, (corners[r * cols + c + 1] - p).norm());
      }
      if (r + 1 < rows) {
        spacing = std::min(spacing, (corners[(r + 1) * cols + c] - p).norm());
      }
    }
  }
  return spacing;
}

void NormalizeCornerOrder(int cols,
                          int rows,
                          std::vector<Eigen::Vector2d>* corners) {
  CHECK(corners != nullptr);
  CHECK_EQ(static_cast<int>(corners->size()), cols * rows);
  CHECK_GE(cols, 2);
  CHECK_GE(rows, 2);
  const std::vector<Eigen::Vector2d> old = *corners;
  // A candidate layout: new (r, c) = old (r', c') with, before flips,
  // (r', c') = transpose ? (c, r) : (r, c); then r' -> rows - 1 - r' and/or
  // c' -> cols - 1 - c' (in the old grid's extents).
  struct Layout {
    bool transpose, flip_rows, flip_cols;
  };
  const auto source_index = [&](const Layout& layout, int r, int c) {
    int old_r = layout.transpose ? c : r;
    int old_c = layout.transpose ? r : c;
    if (layout.flip_rows) old_r = rows - 1 - old_r;
    if (layout.flip_cols) old_c = cols - 1 - old_c;
    return old_r * cols + old_c;
  };
  const Eigen::Vector2d preferred_row =
      cols == rows ? Eigen::Vector2d(1.0, 0.0) : Eigen::Vector2d(1.0, 1.0);
  bool have_best = false;
  bool best_right_handed = false;
  double best_score = -std::numeric_limits<double>::infinity();
  Layout best{false, false, false};
  for (int transpose = 0; transpose < (cols == rows ? 2 : 1); ++transpose) {
    for (int flip_rows = 0; flip_rows < 2; ++flip_rows) {
      for (int flip_cols = 0; flip_cols < 2; ++flip_cols) {
        const Layout layout{transpose == 1, flip_rows == 1, flip_cols == 1};
        Eigen::Vector2d row_direction = Eigen::Vector2d::Zero();
        for (int r = 0; r < rows; ++r) {
          row_direction += old[source_index(layout, r, cols - 1)] -
                           old[source_index(layout, r, 0)];
        }
        Eigen::Vector2d column_direction = Eigen::Vector2d::Zero();
        for (int c = 0; c < cols; ++c) {
          column_direction += old[source_index(layout, rows - 1, c)] -
                              old[source_index(layout, 0, c)];
        }
        const bool right_handed = Cross(row_direction, column_direction) > 0.0;
        const double norm = row_direction.norm();
        const double score =
            norm > 0.0 ? row_direction.dot(preferred_row) / norm : 0.0;
        // Right-handedness first, then the score; ties keep the earlier
        // layout (identity first), so the result is deterministic.
        if (!have_best || (right_handed && !best_right_handed) ||
            (right_handed == best_right_handed && score > best_score)) {
          have_best = true;
          best_right_handed = right_handed;
          best_score = score;
          best = layout;
        }
      }
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      (*corners)[r * cols + c] = old[source_index(best, r, c)];
    }
  }
}

ChessboardDetection DetectChessboard(const cv::Mat& image,
                                     const ChessboardOptions& options) {
  std::string options_error;
  CHECK(options.Check(&options_error)) << options_error;
  ChessboardDetection detection;
  const cv::Size pattern_size(options.cols, options.rows);
  const size_t num_corners = static_cast<size_t>(options.cols) * options.rows;
  try {
    cv::Mat gray;
    if (!ToGray(image, &gray, &detection.reason)) return detection;

    std::vector<cv::Point2f> points;
    bool found = false;
    if (options.use_sb) {
      int flags = cv::CALIB_CB_NORMALIZE_IMAGE;
      if (options.sb_exhaustive) {
        flags |= cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY;
      }
      found = cv::findChessboardCornersSB(gray, pattern_size, points, flags) &&
              points.size() == num_corners && AllFinite(points);
      if (found) detection.detector = "sb";
    }
    if (!found && options.use_classic) {
      // FAST_CHECK: on images without a board the classic detector gives up
      // in ~10 ms instead of 130-320 ms; it still finds all 13 samples.
      constexpr int kClassicFlags = cv::CALIB_CB_ADAPTIVE_THRESH |
                                    cv::CALIB_CB_NORMALIZE_IMAGE |
                                    cv::CALIB_CB_FAST_CHECK;
      points.clear();
      found = cv::findChessboardCorners(
                  gray, pattern_size, points, kClassicFlags) &&
              points.size() == num_corners && AllFinite(points);
      if (found && options.check_larger_board) {
        // Unlike SB, the classic detector accepts part of a larger board
        // (8x6 on 11 of the 13 9x6 samples): if a grid one column or one
        // row larger fits too, the board size is wrong (or ambiguous), and
        // a partial grid would shift the board frame from view to view.
        std::vector<cv::Point2f> larger;
        for (const cv::Size& bigger :
             {cv::Size(options.cols + 1, options.rows),
              cv::Size(options.cols, options.rows + 1)}) {
          if (cv::findChessboardCorners(gray, bigger, larger, kClassicFlags)) {
            detection.reason = "no " + BoardName(options) +
                               " chessboard found: a " +
                               std::to_string(bigger.width) + "x" +
                               std::to_string(bigger.height) +
                               " grid fits too (wrong board size?)";
            return detection;
          }
        }
      }
      if (found) detection.detector = "classic";
    }
    if (!found) {
      detection.detector.clear();
      detection.reason = "no " + BoardName(options) + " chessboard found";
      return detection;
    }

    detection.corner_spacing_px =
        SmallestCornerSpacing(options.cols, options.rows, ToEigen(points));
    if (options.refine) {
      const int half_window =
          RefineSubPix(gray, options, detection.corner_spacing_px, &points);
      if (half_window == 0) {
        detection.detector.clear();
        detection.reason = "sub-pixel refinement gave non-finite corners";
        return detection;
      }
      detection.refine_half_window_px = half_window;
    }
    detection.corners = ToEigen(points);
    NormalizeCornerOrder(options.cols, options.rows, &detection.corners);
    detection.found = true;
  } catch (const cv::Exception& e) {
    detection = ChessboardDetection();
    detection.reason = std::string("OpenCV error: ") + e.what();
  }
  return detection;
}

int RefineChessboardCorners(const cv::Mat& gray,
                            const ChessboardOptions& options,
                            double spacing_px,
                            std::vector<Eigen::Vector2d>* corners) {
  CHECK(corners != nullptr);
  CHECK(gray.type() == CV_8UC1 || gray.type() == CV_32FC1)
      << "RefineChessboardCorners needs an 8-bit or float 1-channel image";
  std::vector<cv::Point2f> points;
  points.reserve(corners->size());
  for (const Eigen::Vector2d& p : *corners) {
    points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  const int half_window = RefineSubPix(gray, options, spacing_px, &points);
  if (half_window > 0) *corners = ToEigen(points);
  return half_window;
}

std::string DescribeDetection(const std::string& image_name,
                              const ChessboardDetection& detection) {
  std::ostringstream out;
  out << image_name << ": ";
  if (!detection.found) {
    out << "skipped: " << detection.reason;
    return out.str();
  }
  out.setf(std::ios::fixed);
  out.precision(1);
  out << detection.corners.size() << " corners (" << detection.detector
      << ", spacing " << detection.corner_spacing_px << " px";
  if (detection.refine_half_window_px > 0) {
    out << ", window " << detection.refine_half_window_px << " px";
  }
  out << ")";
  return out.str();
}

bool ToGray(const cv::Mat& image, cv::Mat* gray, std::string* reason) {
  if (image.empty()) {
    *reason = "empty image";
    return false;
  }
  if (image.depth() != CV_8U) {
    *reason = "unsupported image depth (need 8-bit gray, BGR or BGRA)";
    return false;
  }
  switch (image.channels()) {
    case 1:
      *gray = image;
      return true;
    case 3:
      cv::cvtColor(image, *gray, cv::COLOR_BGR2GRAY);
      return true;
    case 4:
      cv::cvtColor(image, *gray, cv::COLOR_BGRA2GRAY);
      return true;
    default:
      *reason = "unsupported number of channels " +
                std::to_string(image.channels()) +
                " (need 8-bit gray, BGR or BGRA)";
      return false;
  }
}

}  // namespace calib
