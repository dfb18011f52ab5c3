#include "core/detect/frame_selection.h"

#include "core/solvers/decompositions.h"

#include <Eigen/Dense>
#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace calib {
namespace {

// ROS's param_ranges: a parameter's progress bar is full when the kept frames
// span this much of it.
constexpr BoardCoverage kProgressRanges{0.7, 0.7, 0.4, 0.5};

// EstimateBoardBlur gives up on boxes smaller than this (px per side) and on
// contrasts below this (grey levels).
constexpr int kMinBlurBoxPx = 8;
constexpr double kMinBlurContrast = 10.0;

// The board-to-image homography (board (column, row) -> pixel) fitted to the
// detected corners by the normalized DLT (Hartley & Zisserman, Alg. 4.2);
// std::nullopt when degenerate.
std::optional<Eigen::Matrix3d> FitGridHomography(
    int cols, const std::vector<std::optional<Eigen::Vector2d>>& corners) {
  std::vector<Eigen::Vector2d> from;
  std::vector<Eigen::Vector2d> to;
  for (size_t i = 0; i < corners.size(); ++i) {
    if (!corners[i]) continue;
    from.emplace_back(static_cast<double>(i % cols),
                      static_cast<double>(i / cols));
    to.push_back(*corners[i]);
  }
  if (from.size() < 4) return std::nullopt;
  // Similarity normalizations: centroid at 0, mean distance sqrt(2).
  const auto normalization = [](const std::vector<Eigen::Vector2d>& points) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    double spread = 0.0;
    for (const Eigen::Vector2d& p : points) spread += (p - mean).norm();
    spread /= static_cast<double>(points.size());
    Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
    const double s = spread > 0.0 ? std::sqrt(2.0) / spread : 1.0;
    t(0, 0) = t(1, 1) = s;
    t.block<2, 1>(0, 2) = -s * mean;
    return t;
  };
  const Eigen::Matrix3d t_from = normalization(from);
  const Eigen::Matrix3d t_to = normalization(to);
  Eigen::MatrixXd a(2 * from.size(), 9);
  for (size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d p = t_from * from[i].homogeneous();
    const Eigen::Vector3d q = t_to * to[i].homogeneous();
    a.row(2 * i) << 0, 0, 0, -p.transpose(), q.y() * p.transpose();
    a.row(2 * i + 1) << p.transpose(), 0, 0, 0, -q.x() * p.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  // Degenerate (collinear points): a second null vector.
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv(7) > 1e-9 * sv(0))) return std::nullopt;
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d h_normalized;
  h_normalized << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Eigen::Matrix3d result = t_to.inverse() * h_normalized * t_from;
  if (!result.allFinite() || std::abs(result.determinant()) < 1e-300) {
    return std::nullopt;
  }
  return result;
}

// The angle (rad) at b between b->a and b->c.
double Angle(const Eigen::Vector2d& a,
             const Eigen::Vector2d& b,
             const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = a - b;
  const Eigen::Vector2d cb = c - b;
  const double cosine = ab.dot(cb) / (ab.norm() * cb.norm());
  return std::acos(std::clamp(cosine, -1.0, 1.0));
}

double Clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

std::string Format(const char* format, double a, double b) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

}  // namespace

std::optional<BoardCoverage> ComputeBoardCoverage(
    int cols,
    int rows,
    const std::vector<std::optional<Eigen::Vector2d>>& corners,
    const Eigen::Vector2i& image_size) {
  CHECK_GE(cols, 1);
  CHECK_GE(rows, 1);
  CHECK_EQ(corners.size(), static_cast<size_t>(cols) * rows);
  CHECK_GT(image_size.x(), 0);
  CHECK_GT(image_size.y(), 0);
  int min_c = cols, max_c = -1, min_r = rows, max_r = -1;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int count = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto& p = corners[r * cols + c];
      if (!p) continue;
      min_c = std::min(min_c, c);
      max_c = std::max(max_c, c);
      min_r = std::min(min_r, r);
      max_r = std::max(max_r, r);
      mean += *p;
      ++count;
    }
  }
  if (count < 4 || max_c <= min_c || max_r <= min_r) return std::nullopt;
  mean /= count;

  // The outer quadrilateral (top-left, top-right, bottom-right, bottom-left in
  // board terms): detected corners where there are, the fitted homography
  // where not. A whole board needs no fit, and the result is exactly ROS's.
  const std::array<std::pair<int, int>, 4> quad_rc = {
      {{min_r, min_c}, {min_r, max_c}, {max_r, max_c}, {max_r, min_c}}};
  std::optional<Eigen::Matrix3d> homography;
  std::array<Eigen::Vector2d, 4> quad;
  for (int i = 0; i < 4; ++i) {
    const auto [r, c] = quad_rc[i];
    const auto& p = corners[r * cols + c];
    if (p) {
      quad[i] = *p;
      continue;
    }
    if (!homography) {
      homography = FitGridHomography(cols, corners);
      if (!homography) return std::nullopt;
    }
    const Eigen::Vector3d q = *homography * Eigen::Vector3d(c, r, 1.0);
    if (!(std::abs(q.z()) > 1e-12)) return std::nullopt;
    quad[i] = q.hnormalized();
  }

  // Area from the diagonals: |d1 x d2| / 2 holds for any simple quadrilateral.
  const Eigen::Vector2d d1 = quad[2] - quad[0];
  const Eigen::Vector2d d2 = quad[3] - quad[1];
  const double area = std::abs(d1.x() * d2.y() - d1.y() * d2.x()) / 2.0;
  const double width = image_size.x();
  const double height = image_size.y();
  const double border = std::sqrt(area);

  BoardCoverage coverage;
  // A board larger than the image on one axis leaves no room to move on it:
  // (width - border) <= 0; ROS divides anyway (giving inf or a negative
  // number, then clipped); here the position is the centre, 0.5.
  coverage.x = width > border
                   ? Clamp01((mean.x() - border / 2) / (width - border))
                   : 0.5;
  coverage.y = height > border
                   ? Clamp01((mean.y() - border / 2) / (height - border))
                   : 0.5;
  coverage.size = std::sqrt(area / (width * height));
  const double angle = Angle(quad[0], quad[1], quad[2]);
  coverage.skew = std::isfinite(angle)
                      ? std::min(1.0, 2.0 * std::abs(M_PI / 2.0 - angle))
                      : 1.0;
  return coverage;
}

double CoverageDistance(const BoardCoverage& a, const BoardCoverage& b) {
  return std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.size - b.size) +
         std::abs(a.skew - b.skew);
}

std::optional<double> EstimateBoardBlur(
    const cv::Mat& gray,
    int cols,
    int rows,
    const std::vector<std::optional<Eigen::Vector2d>>& corners) {
  CHECK_EQ(corners.size(), static_cast<size_t>(cols) * rows);
  if (gray.empty()) return std::nullopt;
  CHECK_EQ(gray.type(), CV_8UC1);
  Eigen::Vector2d lo =
      Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : corners) {
    if (!p) continue;
    lo = lo.cwiseMin(*p);
    hi = hi.cwiseMax(*p);
  }
  if (!lo.allFinite() || !hi.allFinite()) return std::nullopt;
  const int x0 = std::max(0, static_cast<int>(std::floor(lo.x())));
  const int y0 = std::max(0, static_cast<int>(std::floor(lo.y())));
  const int x1 = std::min(gray.cols, static_cast<int>(std::ceil(hi.x())) + 1);
  const int y1 = std::min(gray.rows, static_cast<int>(std::ceil(hi.y())) + 1);
  if (x1 - x0 < kMinBlurBoxPx || y1 - y0 < kMinBlurBoxPx) return std::nullopt;
  const cv::Mat box = gray(cv::Rect(x0, y0, x1 - x0, y1 - y0));

  // Contrast: the spread between the dark and the bright squares, taken as
  // the 5th and 95th percentiles of the grey levels (robust to noise and to
  // the few pixels of markers or glare).
  std::array<int, 256> histogram{};
  for (int y = 0; y < box.rows; ++y) {
    const uint8_t* row = box.ptr<uint8_t>(y);
    for (int x = 0; x < box.cols; ++x) ++histogram[row[x]];
  }
  const auto percentile_level = [&](double fraction) {
    const double target = fraction * box.total();
    double sum = 0.0;
    for (int level = 0; level < 256; ++level) {
      sum += histogram[level];
      if (sum >= target) return level;
    }
    return 255;
  };
  const double contrast = percentile_level(0.95) - percentile_level(0.05);
  if (contrast < kMinBlurContrast) return std::nullopt;

  // Steepest edges: the 99th percentile of the gradient magnitude (Sobel / 8
  // = grey levels per px), inside the box only (the Sobel border is dropped).
  cv::Mat dx, dy;
  cv::Sobel(box, dx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(box, dy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  std::vector<float> magnitudes;
  magnitudes.reserve((box.rows - 2) * (box.cols - 2));
  for (int y = 1; y + 1 < box.rows; ++y) {
    for (int x = 1; x + 1 < box.cols; ++x) {
      magnitudes.push_back(std::hypot(dx.at<float>(y, x), dy.at<float>(y, x)));
    }
  }
  const size_t k = static_cast<size_t>(0.99 * (magnitudes.size() - 1));
  std::nth_element(
      magnitudes.begin(), magnitudes.begin() + k, magnitudes.end());
  const double steepest = magnitudes[k];
  if (!(steepest > 0.0)) return std::nullopt;
  // A step of height C blurred by a Gaussian of sigma s has the largest slope
  // C / (sqrt(2 pi) s).
  return contrast / (std::sqrt(2.0 * M_PI) * steepest);
}

bool FrameSelectionOptions::Check(std::string* error) const {
  std::string why;
  if (!(std::isfinite(min_difference) && min_difference >= 0.0)) {
    why = "min_difference must be a finite number >= 0";
  } else if (!std::isfinite(max_speed_px)) {
    why = "max_speed_px must be finite (<= 0 turns the speed test off)";
  } else if (!std::isfinite(max_blur_px)) {
    why = "max_blur_px must be finite (<= 0 turns the blur test off)";
  }
  if (why.empty()) return true;
  if (error != nullptr) *error = why;
  return false;
}

FrameSelector::FrameSelector(const FrameSelectionOptions& options)
    : options_(options) {
  std::string error;
  CHECK(options_.Check(&error)) << error;
}

FrameSelector::Decision FrameSelector::Offer(
    const cv::Mat& gray,
    int cols,
    int rows,
    const std::vector<std::optional<Eigen::Vector2d>>& corners) {
  const int frame = num_offered_++;
  CHECK(corners.empty() || corners.size() == static_cast<size_t>(cols) * rows)
      << corners.size() << " corners for a " << cols << "x" << rows << " board";
  if (!corners.empty()) {
    if (cols_ == 0) {
      cols_ = cols;
      rows_ = rows;
    }
    CHECK(!gray.empty()) << "a detection needs its image";
    CHECK(cols == cols_ && rows == rows_)
        << "board changed from " << cols_ << "x" << rows_ << " to " << cols
        << "x" << rows;
  }
  const bool any = std::any_of(
      corners.begin(), corners.end(), [](const auto& c) { return c; });
  if (!any) {
    last_reason_ = "no board";
    return Decision::kNoBoard;
  }

  // The speed test compares with the previous detection, and this one becomes
  // the next reference, whatever is decided below.
  std::vector<std::optional<Eigen::Vector2d>> previous =
      std::move(previous_corners_);
  const int previous_frame = previous_frame_;
  previous_corners_ = corners;
  previous_frame_ = frame;

  const std::optional<BoardCoverage> coverage = ComputeBoardCoverage(
      cols, rows, corners, Eigen::Vector2i(gray.cols, gray.rows));
  if (!coverage) {
    last_reason_ = "no board (corners do not span 2 rows and 2 columns)";
    return Decision::kNoBoard;
  }

  if (options_.max_speed_px > 0.0 && !previous.empty()) {
    double sum = 0.0;
    int count = 0;
    for (size_t i = 0; i < corners.size(); ++i) {
      if (corners[i] && previous[i]) {
        sum += (*corners[i] - *previous[i]).norm();
        ++count;
      }
    }
    if (count > 0) {
      const double speed = sum / count / (frame - previous_frame);
      if (speed > options_.max_speed_px) {
        last_reason_ = Format(
            "board moving %.1f px/frame > %.1f", speed, options_.max_speed_px);
        return Decision::kMoving;
      }
    }
  }

  for (size_t k = 0; k < kept_coverage_.size(); ++k) {
    const double distance = CoverageDistance(*coverage, kept_coverage_[k]);
    if (distance <= options_.min_difference) {
      last_reason_ =
          "similar to kept frame " + std::to_string(kept_frames_[k]) +
          Format(" (distance %.2f <= %.2g)", distance, options_.min_difference);
      return Decision::kSimilar;
    }
  }

  if (options_.max_blur_px > 0.0) {
    // A board whose blur cannot be measured (too small or no contrast) is not
    // refused for it.
    const std::optional<double> blur =
        EstimateBoardBlur(gray, cols, rows, corners);
    if (blur && *blur > options_.max_blur_px) {
      last_reason_ = Format(
          "blurred (edge blur %.2f px > %.2f)", *blur, options_.max_blur_px);
      return Decision::kBlurred;
    }
  }

  kept_frames_.push_back(frame);
  kept_coverage_.push_back(*coverage);
  char buffer[128];
  std::snprintf(buffer,
                sizeof(buffer),
                "kept (x %.2f, y %.2f, size %.2f, skew %.2f)",
                coverage->x,
                coverage->y,
                coverage->size,
                coverage->skew);
  last_reason_ = buffer;
  return Decision::kKeep;
}

CoverageSummary FrameSelector::Summary() const {
  CoverageSummary summary;
  if (kept_coverage_.empty()) return summary;
  summary.min = summary.max = kept_coverage_[0];
  for (const BoardCoverage& c : kept_coverage_) {
    summary.min.x = std::min(summary.min.x, c.x);
    summary.min.y = std::min(summary.min.y, c.y);
    summary.min.size = std::min(summary.min.size, c.size);
    summary.min.skew = std::min(summary.min.skew, c.skew);
    summary.max.x = std::max(summary.max.x, c.x);
    summary.max.y = std::max(summary.max.y, c.y);
    summary.max.size = std::max(summary.max.size, c.size);
    summary.max.skew = std::max(summary.max.skew, c.skew);
  }
  summary.progress.x =
      std::min(1.0, (summary.max.x - summary.min.x) / kProgressRanges.x);
  summary.progress.y =
      std::min(1.0, (summary.max.y - summary.min.y) / kProgressRanges.y);
  summary.progress.size = std::min(
      1.0, (summary.max.size - summary.min.size) / kProgressRanges.size);
  summary.progress.skew = std::min(
      1.0, (summary.max.skew - summary.min.skew) / kProgressRanges.skew);
  return summary;
}

const char* DecisionName(FrameSelector::Decision decision) {
  switch (decision) {
    case FrameSelector::Decision::kKeep:
      return "keep";
    case FrameSelector::Decision::kSimilar:
      return "similar";
    case FrameSelector::Decision::kMoving:
      return "moving";
    case FrameSelector::Decision::kBlurred:
      return "blurred";
    case FrameSelector::Decision::kNoBoard:
      return "no board";
  }
  return "unknown";
}

}  // namespace calib
