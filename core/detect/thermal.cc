#include "core/detect/thermal.h"

#include "core/optim/robust_scale.h"
#include "core/report/number_format.h"

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace calib {
namespace {

constexpr char kAccepted[] =
    "need 8-bit gray, BGR or BGRA, or 16-bit 1-channel counts";

std::string SizeName(int cols, int rows) {
  return std::to_string(cols) + "x" + std::to_string(rows);
}

// Percentile stretch of a CV_16UC1 image to CV_8UC1 (see ThermalTo8Bit).
void Stretch16(const cv::Mat& image,
               double low_percent,
               double high_percent,
               cv::Mat* gray,
               cv::Vec2d* range) {
  std::vector<int64_t> histogram(65536, 0);
  for (int y = 0; y < image.rows; ++y) {
    const uint16_t* row = image.ptr<uint16_t>(y);
    for (int x = 0; x < image.cols; ++x) ++histogram[row[x]];
  }
  const int64_t n = static_cast<int64_t>(image.rows) * image.cols;
  // The value of rank floor(p / 100 * (n - 1)) in the sorted pixels.
  const auto percentile = [&](double p) {
    const int64_t rank = static_cast<int64_t>(
        std::floor(p / 100.0 * static_cast<double>(n - 1)));
    int64_t seen = 0;
    for (int v = 0; v < 65536; ++v) {
      seen += histogram[v];
      if (seen > rank) return v;
    }
    return 65535;
  };
  const int low = percentile(low_percent);
  const int high = percentile(high_percent);
  if (range != nullptr) *range = cv::Vec2d(low, high);
  if (high <= low) {
    *gray = cv::Mat::zeros(image.size(), CV_8UC1);
    return;
  }
  const double scale = 255.0 / (high - low);
  image.convertTo(*gray, CV_8U, scale, -low * scale);  // saturates
}

}  // namespace

bool PlausibleChessboardGrid(int cols,
                             int rows,
                             const std::vector<Eigen::Vector2d>& corners,
                             const cv::Size& image_size,
                             double max_step_change,
                             std::string* why) {
  CHECK(why != nullptr);
  CHECK_GE(cols, 2);
  CHECK_GE(rows, 2);
  CHECK_EQ(static_cast<int>(corners.size()), cols * rows);
  const auto at = [&](int r, int c) -> const Eigen::Vector2d& {
    return corners[r * cols + c];
  };
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d& p = corners[i];
    if (!(p.x() >= 0.0 && p.y() >= 0.0 && p.x() <= image_size.width - 1 &&
          p.y() <= image_size.height - 1)) {
      *why = "corner " + std::to_string(i) + " lies outside the image";
      return false;
    }
  }
  // Orientation of every corner of every cell (p00, p01, p11, p10 in turn).
  int sign = 0;
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const Eigen::Vector2d quad[4] = {
          at(r, c), at(r, c + 1), at(r + 1, c + 1), at(r + 1, c)};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d a = quad[(k + 1) % 4] - quad[k];
        const Eigen::Vector2d b = quad[(k + 2) % 4] - quad[(k + 1) % 4];
        const double cross = a.x() * b.y() - a.y() * b.x();
        const int s = cross > 0.0 ? 1 : (cross < 0.0 ? -1 : 0);
        if (s == 0 || (sign != 0 && s != sign)) {
          *why = "the square between corners " + std::to_string(r * cols + c) +
                 " and " + std::to_string((r + 1) * cols + c + 1) +
                 " is folded or not convex";
          return false;
        }
        sign = s;
      }
    }
  }
  // Step changes along rows (dr = 0, dc = 1) and columns (dr = 1, dc = 0).
  const auto check_line =
      [&](int r0, int c0, int dr, int dc, int n, const std::string& line) {
        for (int k = 0; k + 2 < n; ++k) {
          const Eigen::Vector2d& p0 = at(r0 + k * dr, c0 + k * dc);
          const Eigen::Vector2d& p1 = at(r0 + (k + 1) * dr, c0 + (k + 1) * dc);
          const Eigen::Vector2d& p2 = at(r0 + (k + 2) * dr, c0 + (k + 2) * dc);
          const Eigen::Vector2d d1 = p1 - p0;
          const Eigen::Vector2d d2 = p2 - p1;
          const double mean_length = 0.5 * (d1.norm() + d2.norm());
          const double change = (d2 - d1).norm();
          if (!(change <= max_step_change * mean_length)) {
            *why = "the corner step changes by " +
                   std::to_string(static_cast<int>(std::lround(
                       mean_length > 0.0 ? 100.0 * change / mean_length
                                         : 999.0))) +
                   " % along " + line + " (at most " +
                   std::to_string(
                       static_cast<int>(std::lround(100.0 * max_step_change))) +
                   " %)";
            return false;
          }
        }
        return true;
      };
  for (int r = 0; r < rows; ++r) {
    if (!check_line(r, 0, 0, 1, cols, "row " + std::to_string(r))) {
      return false;
    }
  }
  for (int c = 0; c < cols; ++c) {
    if (!check_line(0, c, 1, 0, rows, "column " + std::to_string(c))) {
      return false;
    }
  }
  return true;
}

namespace {

// Whether every corner of `small` lies within `tolerance_px` of a corner of
// `large`.
bool ContainedIn(const std::vector<Eigen::Vector2d>& small,
                 const std::vector<Eigen::Vector2d>& large,
                 double tolerance_px) {
  for (const Eigen::Vector2d& p : small) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& q : large) {
      nearest = std::min(nearest, (q - p).norm());
    }
    if (!(nearest <= tolerance_px)) return false;
  }
  return true;
}

// The squares of a cols x rows grid of inner corners: the (cols + 1) x
// (rows + 1) squares of the board, the outer ring by extrapolating the corner
// grid one step outwards (p_outside = 2 p_edge - p_inner, good to a few px
// under the lens distortion of the real frame). Square (i, j), i in [0, rows],
// j in [0, cols], lies between extended corners (i - 1 .. i, j - 1 .. j);
// square (0, 0) is the outer square beyond corner 0, and squares with i + j
// even have its colour.
struct Squares {
  int num_rows = 0;  // rows + 1
  int num_cols = 0;  // cols + 1
  // Mean grey in a window around each square's centre, row-major; NaN where
  // the window leaves the image.
  std::vector<double> mean;
  double at(int i, int j) const { return mean[i * num_cols + j]; }
};

Squares SampleSquares(const cv::Mat& gray,
                      int cols,
                      int rows,
                      const std::vector<Eigen::Vector2d>& corners,
                      double spacing_px) {
  // Extended corners (rows + 2) x (cols + 2); extended (a, b) = corner
  // (a - 1, b - 1).
  const int ext_cols = cols + 2;
  std::vector<Eigen::Vector2d> ext((rows + 2) * ext_cols);
  const auto e = [&](int a, int b) -> Eigen::Vector2d& {
    return ext[a * ext_cols + b];
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) e(r + 1, c + 1) = corners[r * cols + c];
    e(r + 1, 0) = 2.0 * e(r + 1, 1) - e(r + 1, 2);
    e(r + 1, cols + 1) = 2.0 * e(r + 1, cols) - e(r + 1, cols - 1);
  }
  for (int b = 0; b < ext_cols; ++b) {
    e(0, b) = 2.0 * e(1, b) - e(2, b);
    e(rows + 1, b) = 2.0 * e(rows, b) - e(rows - 1, b);
  }
  Squares squares;
  squares.num_rows = rows + 1;
  squares.num_cols = cols + 1;
  squares.mean.assign(squares.num_rows * squares.num_cols,
                      std::numeric_limits<double>::quiet_NaN());
  const int half = std::max(1, static_cast<int>(0.15 * spacing_px));
  const cv::Rect inside(0, 0, gray.cols, gray.rows);
  for (int i = 0; i < squares.num_rows; ++i) {
    for (int j = 0; j < squares.num_cols; ++j) {
      const Eigen::Vector2d centre =
          0.25 * (e(i, j) + e(i, j + 1) + e(i + 1, j) + e(i + 1, j + 1));
      if (!std::isfinite(centre.x()) || !std::isfinite(centre.y()) ||
          std::abs(centre.x()) > 1e6 || std::abs(centre.y()) > 1e6) {
        continue;
      }
      const cv::Rect window(static_cast<int>(std::lround(centre.x())) - half,
                            static_cast<int>(std::lround(centre.y())) - half,
                            2 * half + 1,
                            2 * half + 1);
      if ((window & inside) != window) continue;
      squares.mean[i * squares.num_cols + j] = cv::mean(gray(window))[0];
    }
  }
  return squares;
}

// The board's levels (ThermalDetection::polarity) from the squares between
// inner corners only (the outer ring may be cut by the image border).
ThermalPolarity MeasurePolarity(const Squares& squares) {
  double sum_even = 0.0;
  double sum_odd = 0.0;
  int num_even = 0;
  int num_odd = 0;
  for (int i = 1; i + 1 < squares.num_rows; ++i) {
    for (int j = 1; j + 1 < squares.num_cols; ++j) {
      const double mean = squares.at(i, j);
      if (std::isnan(mean)) continue;
      if ((i + j) % 2 == 0) {
        sum_even += mean;
        ++num_even;
      } else {
        sum_odd += mean;
        ++num_odd;
      }
    }
  }
  if (num_even == 0 || num_odd == 0) return ThermalPolarity::kNormal;
  return sum_even / num_even <= sum_odd / num_odd ? ThermalPolarity::kNormal
                                                  : ThermalPolarity::kInverted;
}

// The square check of DetectThermalChessboard: every two neighbouring squares
// (outer ring included, where inside the image) differ in the board's sense
// by at least min_fraction of the median difference between neighbouring
// squares inside the corners.
bool SquaresAlternate(const Squares& squares,
                      int cols,
                      double min_fraction,
                      std::string* why) {
  const ThermalPolarity polarity = MeasurePolarity(squares);
  // Sign that makes (even square - odd square) positive.
  const double sense = polarity == ThermalPolarity::kInverted ? 1.0 : -1.0;
  struct Pair {
    int i0, j0, i1, j1;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < squares.num_rows; ++i) {
    for (int j = 0; j < squares.num_cols; ++j) {
      if (j + 1 < squares.num_cols) pairs.push_back({i, j, i, j + 1});
      if (i + 1 < squares.num_rows) pairs.push_back({i, j, i + 1, j});
    }
  }
  const auto inner = [&](int i, int j) {
    return i >= 1 && j >= 1 && i + 1 < squares.num_rows &&
           j + 1 < squares.num_cols;
  };
  const auto contrast = [&](const Pair& p) {
    const double even_minus_odd =
        (p.i0 + p.j0) % 2 == 0
            ? squares.at(p.i0, p.j0) - squares.at(p.i1, p.j1)
            : squares.at(p.i1, p.j1) - squares.at(p.i0, p.j0);
    return sense * even_minus_odd;
  };
  std::vector<double> inner_contrasts;
  for (const Pair& p : pairs) {
    if (inner(p.i0, p.j0) && inner(p.i1, p.j1)) {
      const double c = contrast(p);
      if (!std::isnan(c)) inner_contrasts.push_back(c);
    }
  }
  if (inner_contrasts.empty()) {
    *why = "no square between the corners lies inside the image";
    return false;
  }
  const double reference = Median(std::move(inner_contrasts));
  if (!(reference > 0.0)) {
    *why = "the squares between the corners do not alternate";
    return false;
  }
  // The weakest pair.
  const Pair* weakest = nullptr;
  double weakest_contrast = std::numeric_limits<double>::infinity();
  for (const Pair& p : pairs) {
    const double c = contrast(p);
    if (!std::isnan(c) && c < weakest_contrast) {
      weakest_contrast = c;
      weakest = &p;
    }
  }
  if (weakest != nullptr && weakest_contrast < min_fraction * reference) {
    // Name the squares by the inner corner nearest to them.
    const int r = std::clamp(weakest->i1 - 1, 0, squares.num_rows - 2);
    const int k = std::clamp(weakest->j1 - 1, 0, squares.num_cols - 2);
    *why = "the squares near corner " + std::to_string(r * cols + k) +
           " do not alternate (contrast " +
           std::to_string(static_cast<int>(
               std::lround(100.0 * weakest_contrast / reference))) +
           " % of the board's median " + FormatFixed(reference, 1) +
           " grey levels, at least " +
           std::to_string(static_cast<int>(std::lround(100.0 * min_fraction))) +
           " %)";
    return false;
  }
  return true;
}

}  // namespace

std::string ThermalPolarityName(ThermalPolarity p) {
  switch (p) {
    case ThermalPolarity::kAuto:
      return "auto";
    case ThermalPolarity::kNormal:
      return "normal";
    case ThermalPolarity::kInverted:
      return "inverted";
  }
  LOG(FATAL) << "unknown ThermalPolarity " << static_cast<int>(p);
  return "";
}

std::optional<ThermalPolarity> ThermalPolarityFromName(std::string_view name) {
  for (ThermalPolarity p : {ThermalPolarity::kAuto,
                            ThermalPolarity::kNormal,
                            ThermalPolarity::kInverted}) {
    if (name == ThermalPolarityName(p)) return p;
  }
  return std::nullopt;
}

bool ThermalDetectionOptions::Check(std::string* error) const {
  std::string why;
  ChessboardOptions sized = chessboard;
  sized.cols = 3;
  sized.rows = 3;
  if (polarity != ThermalPolarity::kAuto &&
      polarity != ThermalPolarity::kNormal &&
      polarity != ThermalPolarity::kInverted) {
    why = "unknown polarity " + std::to_string(static_cast<int>(polarity));
  } else if (!(stretch_low_percent >= 0.0 &&
               stretch_low_percent < stretch_high_percent &&
               stretch_high_percent <= 100.0)) {
    why = "need 0 <= stretch_low_percent < stretch_high_percent <= 100, got " +
          std::to_string(stretch_low_percent) + " and " +
          std::to_string(stretch_high_percent);
  } else if (!(clahe_clip_limit >= 0.0 && std::isfinite(clahe_clip_limit))) {
    why = "clahe_clip_limit must be finite and >= 0, got " +
          std::to_string(clahe_clip_limit);
  } else if (clahe_tiles < 1 || clahe_tiles > 64) {
    why = "clahe_tiles must be in [1, 64], got " + std::to_string(clahe_tiles);
  } else if (!(max_step_change > 0.0 && max_step_change <= 2.0)) {
    why = "max_step_change must be in (0, 2], got " +
          std::to_string(max_step_change);
  } else if (!(min_square_contrast >= 0.0 && min_square_contrast < 1.0)) {
    why = "min_square_contrast must be in [0, 1), got " +
          std::to_string(min_square_contrast);
  } else if (!sized.Check(&why)) {
    why = "chessboard options: " + why;
  }
  if (why.empty()) return true;
  if (error != nullptr) *error = why;
  return false;
}

bool ThermalTo8Bit(const cv::Mat& image,
                   double low_percent,
                   double high_percent,
                   cv::Mat* gray,
                   std::string* reason,
                   cv::Vec2d* range) {
  CHECK(gray != nullptr);
  CHECK(reason != nullptr);
  CHECK(low_percent >= 0.0 && low_percent < high_percent &&
        high_percent <= 100.0)
      << "bad percentiles " << low_percent << ", " << high_percent;
  try {
    if (image.empty()) {
      *reason = "empty image";
      return false;
    }
    if (image.depth() != CV_8U && image.depth() != CV_16U) {
      *reason = "unsupported image type " + cv::typeToString(image.type()) +
                " (" + kAccepted + ")";
      return false;
    }
    if (image.depth() == CV_16U) {
      if (image.channels() != 1) {
        *reason = "unsupported number of channels " +
                  std::to_string(image.channels()) + " for a 16-bit image (" +
                  kAccepted + ")";
        return false;
      }
      Stretch16(image, low_percent, high_percent, gray, range);
      return true;
    }
    if (image.channels() != 1 && image.channels() != 3 &&
        image.channels() != 4) {
      *reason = "unsupported number of channels " +
                std::to_string(image.channels()) + " (" + kAccepted + ")";
      return false;
    }
    if (range != nullptr) *range = cv::Vec2d(0.0, 255.0);
    return ToGray(image, gray, reason);
  } catch (const cv::Exception& e) {
    *reason = std::string("OpenCV error: ") + e.what();
    return false;
  }
}

bool ThermalTo8Bit(const cv::Mat& image, cv::Mat* gray, std::string* reason) {
  const ThermalDetectionOptions defaults;
  return ThermalTo8Bit(image,
                       defaults.stretch_low_percent,
                       defaults.stretch_high_percent,
                       gray,
                       reason);
}

namespace {

// One pre-processed image to try: with or without CLAHE, in one polarity.
struct Attempt {
  bool clahe;
  ThermalPolarity polarity;
};

// The pre-processed images in the order tried (thermal.h): CLAHE (when on)
// in each polarity, then without CLAHE in each polarity.
std::vector<Attempt> PreprocessingAttempts(
    const ThermalDetectionOptions& options) {
  std::vector<ThermalPolarity> polarities;
  if (options.polarity == ThermalPolarity::kAuto) {
    polarities = {ThermalPolarity::kInverted, ThermalPolarity::kNormal};
  } else {
    polarities = {options.polarity};
  }
  std::vector<Attempt> attempts;
  if (options.clahe_clip_limit > 0.0) {
    for (ThermalPolarity p : polarities) attempts.push_back({true, p});
  }
  for (ThermalPolarity p : polarities) attempts.push_back({false, p});
  return attempts;
}

// Sets *why when a plausible (cols+1)x rows or cols x (rows+1) grid is found in
// input too (SB only): the board size is wrong or the detection ambiguous.
void LargerGridFits(const cv::Mat& input,
                    const cv::Mat& gray,
                    int cols,
                    int rows,
                    const ChessboardOptions& chessboard,
                    const ThermalDetectionOptions& options,
                    const ChessboardDetection& found,
                    std::string* why) {
  ChessboardOptions larger = chessboard;
  // SB only: for a classic detection DetectChessboard has already run
  // the classic larger-grid check (chessboard.check_larger_board), and
  // classic calls on a larger size cost 0.2-0.7 s each on the real
  // frame (FAST_CHECK passes, the grid search then fails).
  larger.use_sb = true;
  larger.use_classic = false;
  larger.refine = false;
  larger.check_larger_board = false;
  for (const std::pair<int, int>& size :
       {std::make_pair(cols + 1, rows), std::make_pair(cols, rows + 1)}) {
    larger.cols = size.first;
    larger.rows = size.second;
    const ChessboardDetection big = DetectChessboard(input, larger);
    std::string big_why;
    if (!big.found ||
        !PlausibleChessboardGrid(size.first,
                                 size.second,
                                 big.corners,
                                 input.size(),
                                 options.max_step_change,
                                 &big_why) ||
        !SquaresAlternate(SampleSquares(gray,
                                        size.first,
                                        size.second,
                                        big.corners,
                                        big.corner_spacing_px),
                          size.first,
                          options.min_square_contrast,
                          &big_why)) {
      continue;
    }
    const std::string big_name = SizeName(size.first, size.second);
    if (ContainedIn(
            found.corners, big.corners, 0.25 * found.corner_spacing_px)) {
      *why = "a " + big_name + " grid fits too (wrong board size?)";
    } else {
      *why = "a " + big_name + " grid fits elsewhere too (ambiguous)";
    }
    break;
  }
}

// Refines *found's corners to sub-pixel on refine_image; false with
// *last_rejection when that gives non-finite corners or an implausible grid.
bool RefineFound(const cv::Mat& refine_image,
                 const ChessboardOptions& chessboard,
                 int cols,
                 int rows,
                 const cv::Size& size,
                 double max_step_change,
                 const std::string& preprocessing,
                 ChessboardDetection* found,
                 std::string* last_rejection) {
  std::string why;
  found->refine_half_window_px = RefineChessboardCorners(
      refine_image, chessboard, found->corner_spacing_px, &found->corners);
  if (found->refine_half_window_px == 0) {
    *last_rejection =
        preprocessing + ": sub-pixel refinement gave non-finite corners";
    return false;
  }
  if (!PlausibleChessboardGrid(
          cols, rows, found->corners, size, max_step_change, &why)) {
    *last_rejection =
        preprocessing + ": implausible grid after refinement: " + why;
    return false;
  }
  return true;
}

// Fills *detection from an accepted detection: its corners, detector and
// pre-processing, the board's measured polarity and the one-line description.
void FillDetection(const ChessboardDetection& found,
                   const cv::Mat& gray,
                   int cols,
                   int rows,
                   const std::string& preprocessing,
                   const std::string& image_name,
                   ThermalDetection* detection) {
  detection->found = true;
  detection->corners = found.corners;
  detection->detector = found.detector;
  detection->preprocessing = preprocessing;
  detection->corner_spacing_px = found.corner_spacing_px;
  detection->refine_half_window_px = found.refine_half_window_px;
  detection->polarity = MeasurePolarity(
      SampleSquares(gray, cols, rows, found.corners, found.corner_spacing_px));
  std::string line = DescribeDetection(image_name, found);
  line.pop_back();  // the closing parenthesis
  detection->description = line + "; " + preprocessing + "; board " +
                           ThermalPolarityName(detection->polarity) + ")";
}

}  // namespace

ThermalDetection DetectThermalChessboard(const cv::Mat& image,
                                         int cols,
                                         int rows,
                                         const ThermalDetectionOptions& options,
                                         const std::string& image_name) {
  std::string options_error;
  CHECK(options.Check(&options_error)) << options_error;
  CHECK_GE(cols, 3);
  CHECK_GE(rows, 3);
  ThermalDetection detection;
  const auto fail = [&](const std::string& reason) {
    detection = ThermalDetection();
    detection.reason = reason;
    detection.description = image_name + ": skipped: " + reason;
    return detection;
  };
  try {
    cv::Mat gray;
    cv::Vec2d range;
    std::string reason;
    if (!ThermalTo8Bit(image,
                       options.stretch_low_percent,
                       options.stretch_high_percent,
                       &gray,
                       &reason,
                       &range)) {
      return fail(reason);
    }
    std::string base;
    if (image.depth() == CV_16U) {
      base = "16-bit stretch " + FormatFixed(options.stretch_low_percent, 0) +
             ".." + FormatFixed(options.stretch_high_percent, 0) + " % (" +
             FormatFixed(range[0], 0) + ".." + FormatFixed(range[1], 0) +
             " counts), ";
    }

    // The pre-processed images, in the order tried (thermal.h).
    const std::vector<Attempt> attempts = PreprocessingAttempts(options);
    cv::Mat equalised;
    if (options.clahe_clip_limit > 0.0) {
      cv::createCLAHE(options.clahe_clip_limit,
                      cv::Size(options.clahe_tiles, options.clahe_tiles))
          ->apply(gray, equalised);
    }
    const std::string clahe_name = "CLAHE " +
                                   FormatFixed(options.clahe_clip_limit, 1) +
                                   "/" + std::to_string(options.clahe_tiles) +
                                   "x" + std::to_string(options.clahe_tiles);

    ChessboardOptions chessboard = options.chessboard;
    chessboard.cols = cols;
    chessboard.rows = rows;
    // The detectors run on the pre-processed images, cornerSubPix on the
    // levels before CLAHE: CLAHE's tile-wise mapping biases it (on the real
    // frames its corners fit a homography worse, 0.50 vs 0.46 px RMS on the
    // thermal, 0.47 vs 0.35 px on the RGB frame). For 16-bit input on the
    // stretched counts as floats, without the 8-bit rounding.
    ChessboardOptions unrefined = chessboard;
    unrefined.refine = false;
    cv::Mat refine_image = gray;
    if (image.depth() == CV_16U && range[1] > range[0]) {
      const double scale = 255.0 / (range[1] - range[0]);
      image.convertTo(refine_image, CV_32F, scale, -range[0] * scale);
    }
    const std::string board = SizeName(cols, rows);
    std::string last_rejection;
    for (const Attempt& attempt : attempts) {
      const std::string preprocessing =
          base + (attempt.clahe ? clahe_name : std::string("no CLAHE")) + ", " +
          ThermalPolarityName(attempt.polarity);
      cv::Mat input = attempt.clahe ? equalised : gray;
      if (attempt.polarity == ThermalPolarity::kInverted) {
        cv::Mat inverted;
        cv::bitwise_not(input, inverted);
        input = inverted;
      }
      ChessboardDetection found = DetectChessboard(input, unrefined);
      if (!found.found) {
        // DetectChessboard's rejections (a larger grid, non-finite corners)
        // are worth reporting; plain "not found" is not.
        if (found.reason != "no " + board + " chessboard found") {
          last_rejection = preprocessing + ": " + found.reason;
        }
        continue;
      }
      std::string why;
      if (!PlausibleChessboardGrid(cols,
                                   rows,
                                   found.corners,
                                   input.size(),
                                   options.max_step_change,
                                   &why) ||
          !SquaresAlternate(
              SampleSquares(
                  gray, cols, rows, found.corners, found.corner_spacing_px),
              cols,
              options.min_square_contrast,
              &why)) {
        last_rejection = preprocessing + ": implausible grid: " + why;
        continue;
      }
      if (options.check_larger_board) {
        LargerGridFits(
            input, gray, cols, rows, chessboard, options, found, &why);
        if (!why.empty()) {
          last_rejection = preprocessing + ": " + why;
          continue;
        }
      }
      if (chessboard.refine && !RefineFound(refine_image,
                                            chessboard,
                                            cols,
                                            rows,
                                            input.size(),
                                            options.max_step_change,
                                            preprocessing,
                                            &found,
                                            &last_rejection)) {
        continue;
      }
      FillDetection(
          found, gray, cols, rows, preprocessing, image_name, &detection);
      return detection;
    }
    std::string reason_text = "no " + board + " chessboard found";
    if (!last_rejection.empty()) {
      reason_text += " (rejected: " + last_rejection + ")";
    }
    reason_text += " (tried " + std::to_string(attempts.size()) +
                   (attempts.size() == 1 ? " pre-processed image)"
                                         : " pre-processed images)");
    return fail(reason_text);
  } catch (const cv::Exception& e) {
    return fail(std::string("OpenCV error: ") + e.what());
  }
}

}  // namespace calib
