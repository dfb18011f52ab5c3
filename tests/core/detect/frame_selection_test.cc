#include "core/detect/frame_selection.h"

#include "tests/testing/random.h"

#include <Eigen/Core>
#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;
using Corners = std::vector<std::optional<Eigen::Vector2d>>;

constexpr int kWidth = 640;
constexpr int kHeight = 480;

// A cols x rows grid of inner corners mapped by the homography H (grid
// (column, row) -> px).
Corners GridCorners(int cols, int rows, const Eigen::Matrix3d& h) {
  Corners corners;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      corners.emplace_back((h * Eigen::Vector3d(c, r, 1.0)).hnormalized());
    }
  }
  return corners;
}

// A fronto-parallel grid: corner (0, 0) at `origin`, `spacing` px apart.
Corners FrontoParallel(int cols,
                       int rows,
                       const Eigen::Vector2d& origin,
                       double spacing) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  h(0, 0) = h(1, 1) = spacing;
  h.block<2, 1>(0, 2) = origin;
  return GridCorners(cols, rows, h);
}

// A chessboard of cols x rows inner corners, `spacing` px per square, corner
// (0, 0) at `origin`, rendered at 4x and area-downsampled (pixel centres as in
// chessboard_test.cc), then blurred by `blur_sigma_px` and noised with 2 grey
// levels.
cv::Mat RenderChessboard(int cols,
                         int rows,
                         const Eigen::Vector2d& origin,
                         double spacing,
                         double blur_sigma_px,
                         int black = 30,
                         int white = 220) {
  constexpr int kF = 4;
  cv::Mat hi(kHeight * kF, kWidth * kF, CV_8UC1, cv::Scalar(128));
  for (int y = 0; y < hi.rows; ++y) {
    for (int x = 0; x < hi.cols; ++x) {
      // Final-image point of this hi-res pixel centre.
      const double u = (x - (kF - 1) / 2.0) / kF;
      const double v = (y - (kF - 1) / 2.0) / kF;
      const double c = (u - origin.x()) / spacing;
      const double r = (v - origin.y()) / spacing;
      if (c < -1 || c >= cols || r < -1 || r >= rows) continue;
      const int sc = static_cast<int>(std::floor(c)) + 1;
      const int sr = static_cast<int>(std::floor(r)) + 1;
      hi.at<uint8_t>(y, x) = (sc + sr) % 2 == 0 ? black : white;
    }
  }
  cv::Mat image;
  cv::resize(hi, image, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
  cv::Mat f;
  image.convertTo(f, CV_64F);
  if (blur_sigma_px > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), blur_sigma_px);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int y = 0; y < f.rows; ++y) {
    for (int x = 0; x < f.cols; ++x) f.at<double>(y, x) += noise(Random());
  }
  f.convertTo(image, CV_8U);
  return image;
}

// Hand-computed values are exact up to rounding.
constexpr double kTol = 1e-9;
const Eigen::Vector2i kImageSize(kWidth, kHeight);

// A 9x7 grid 40 px apart spans 320 x 240 px: half the image's width and
// height, a quarter of its area.
constexpr int kCols = 9;
constexpr int kRows = 7;
constexpr double kSpacing = 40.0;

TEST(BoardCoverage, CentredFrontoParallelBoard) {
  const Corners corners =
      FrontoParallel(kCols, kRows, Eigen::Vector2d(160, 120), kSpacing);
  const std::optional<BoardCoverage> coverage =
      ComputeBoardCoverage(kCols, kRows, corners, kImageSize);
  ASSERT_TRUE(coverage.has_value());
  // Area 320 * 240 = 76800 px^2, a quarter of 640 * 480: size sqrt(1/4).
  EXPECT_NEAR(coverage->size, 0.5, kTol);
  // Centred: (320 - b/2) / (640 - b) = 0.5 for any b, and so is y.
  EXPECT_NEAR(coverage->x, 0.5, kTol);
  EXPECT_NEAR(coverage->y, 0.5, kTol);
  EXPECT_NEAR(coverage->skew, 0.0, kTol);
}

TEST(BoardCoverage, BoardInTheTopLeftCorner) {
  const Corners corners =
      FrontoParallel(kCols, kRows, Eigen::Vector2d(0, 0), kSpacing);
  const BoardCoverage coverage =
      *ComputeBoardCoverage(kCols, kRows, corners, kImageSize);
  // b = sqrt(76800) = 277.128; mean (160, 120): x = (160 - b/2) / (640 - b)
  // = 21.436 / 362.872, y = (120 - b/2) / (480 - b) < 0, clipped.
  const double b = std::sqrt(76800.0);
  EXPECT_NEAR(coverage.x, (160 - b / 2) / (640 - b), kTol);
  EXPECT_NEAR(coverage.x, 0.059073, 1e-6);
  EXPECT_EQ(coverage.y, 0.0);
  EXPECT_NEAR(coverage.size, 0.5, kTol);
  // The bottom-right corner, mean (480, 360): x = (480 - b/2) / (640 - b) =
  // 1 - 0.059073 (the mirror image), y = (360 - b/2) / (480 - b) = 1.09,
  // clipped.
  const BoardCoverage far = *ComputeBoardCoverage(
      kCols,
      kRows,
      FrontoParallel(kCols, kRows, Eigen::Vector2d(320, 240), kSpacing),
      kImageSize);
  EXPECT_NEAR(far.x, 1.0 - coverage.x, kTol);
  EXPECT_EQ(far.y, 1.0);
}

TEST(BoardCoverage, ShearGivesSkew) {
  // A 9x9 grid 25 px apart (200 x 200 px) sheared so that its columns lean by
  // 10 degrees: the angle at the top-right corner is 100 degrees, skew
  // 2 * 10 deg = 0.349 rad; the area stays 200 * 200 (a parallelogram).
  const double lean = 10.0 * M_PI / 180.0;
  Eigen::Matrix3d h;
  h << 25, 25 * std::tan(lean), 100, 0, 25, 100, 0, 0, 1;
  const BoardCoverage coverage =
      *ComputeBoardCoverage(9, 9, GridCorners(9, 9, h), kImageSize);
  EXPECT_NEAR(coverage.skew, 2 * lean, kTol);
  EXPECT_NEAR(coverage.size, std::sqrt(40000.0 / (640 * 480)), kTol);
  // 40 degrees: 2 * 0.698 rad, clipped to 1.
  h(0, 1) = 25 * std::tan(40.0 * M_PI / 180.0);
  EXPECT_EQ(ComputeBoardCoverage(9, 9, GridCorners(9, 9, h), kImageSize)->skew,
            1.0);
}

TEST(BoardCoverage, PerspectiveQuadArea) {
  // A trapezoid: top edge (200,100)-(440,100), bottom (100,400)-(540,400).
  // Area (240 + 440) / 2 * 300 = 102000.
  const std::vector<Eigen::Vector2d> quad = {
      {200, 100}, {440, 100}, {540, 400}, {100, 400}};
  // Only the four outer corners of a 2x2 grid.
  const Corners corners = {quad[0], quad[1], quad[3], quad[2]};
  const BoardCoverage coverage =
      *ComputeBoardCoverage(2, 2, corners, kImageSize);
  EXPECT_NEAR(coverage.size, std::sqrt(102000.0 / (640 * 480)), kTol);
  // Angle at the top-right corner between (-240, 0) and (100, 300):
  // cos = -24000 / (240 * 316.23) -> 108.43 deg, skew 2 * 18.43 deg.
  EXPECT_NEAR(coverage.skew, 2 * std::atan2(100.0, 300.0), kTol);
}

// A partial (ChArUco) view: the quadrilateral of the detected extremes,
// missing extreme corners taken from the fitted homography.
TEST(BoardCoverage, PartialDetectionUsesDetectedExtremes) {
  Corners corners =
      FrontoParallel(kCols, kRows, Eigen::Vector2d(160, 120), kSpacing);
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < 3; ++c) corners[r * kCols + c].reset();
  }
  corners[0 * kCols + 8].reset();  // the top-right extreme itself
  corners[6 * kCols + 3].reset();  // and the bottom-left one
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int count = 0;
  for (const auto& p : corners) {
    if (p) {
      mean += *p;
      ++count;
    }
  }
  mean /= count;
  const BoardCoverage coverage =
      *ComputeBoardCoverage(kCols, kRows, corners, kImageSize);
  // Columns 3..8: 5 * 40 = 200 px wide, 240 px high.
  const double area = 200.0 * 240.0;
  const double b = std::sqrt(area);
  EXPECT_NEAR(coverage.size, std::sqrt(area / (640 * 480)), 1e-6);
  EXPECT_NEAR(coverage.x, (mean.x() - b / 2) / (640 - b), 1e-6);
  EXPECT_NEAR(coverage.y, (mean.y() - b / 2) / (480 - b), 1e-6);
  EXPECT_NEAR(coverage.skew, 0.0, 1e-6);
}

TEST(BoardCoverage, TooFewCornersHasNoCoverage) {
  Corners corners(kCols * kRows);
  EXPECT_FALSE(ComputeBoardCoverage(kCols, kRows, corners, kImageSize));
  // One row only.
  for (int c = 0; c < kCols; ++c) corners[c] = Eigen::Vector2d(10 + c, 10);
  EXPECT_FALSE(ComputeBoardCoverage(kCols, kRows, corners, kImageSize));
  // Three corners spanning 2 rows and 2 columns.
  Corners three(kCols * kRows);
  three[0] = Eigen::Vector2d(0, 0);
  three[1] = Eigen::Vector2d(40, 0);
  three[kCols] = Eigen::Vector2d(0, 40);
  EXPECT_FALSE(ComputeBoardCoverage(kCols, kRows, three, kImageSize));
}

TEST(BoardCoverage, Distance) {
  EXPECT_NEAR(
      CoverageDistance({0.1, 0.2, 0.3, 0.4}, {0.2, 0.1, 0.5, 0.0}), 0.8, kTol);
}

TEST(EstimateBoardBlur, SharpAndBlurredBoards) {
  const Eigen::Vector2d origin(100.3, 80.7);
  const Corners corners = FrontoParallel(kCols, kRows, origin, kSpacing);
  // Measured (see frame_selection.h): ~0.81 sharp, ~2.1 at sigma 2, ~3.0 at
  // sigma 3 for this spacing; the bounds leave ~0.1 px.
  const double sharp =
      *EstimateBoardBlur(RenderChessboard(kCols, kRows, origin, kSpacing, 0.0),
                         kCols,
                         kRows,
                         corners);
  EXPECT_GT(sharp, 0.7);
  EXPECT_LT(sharp, 0.95);
  const double blurred =
      *EstimateBoardBlur(RenderChessboard(kCols, kRows, origin, kSpacing, 2.0),
                         kCols,
                         kRows,
                         corners);
  EXPECT_GT(blurred, 2.0);
  EXPECT_LT(blurred, 2.3);
  // The contrast does not matter.
  const double low_contrast = *EstimateBoardBlur(
      RenderChessboard(kCols, kRows, origin, kSpacing, 2.0, 100, 150),
      kCols,
      kRows,
      corners);
  EXPECT_NEAR(low_contrast, blurred, 0.1);
  // A uniform image has no edges to measure.
  EXPECT_FALSE(EstimateBoardBlur(
      cv::Mat(kHeight, kWidth, CV_8UC1, 128), kCols, kRows, corners));
}

FrameSelectionOptions NoImageTests() {
  FrameSelectionOptions options;
  options.max_blur_px = 0.0;  // the corner-only tests pass a blank image
  return options;
}

const cv::Mat& Blank() {
  static const cv::Mat blank(kHeight, kWidth, CV_8UC1, cv::Scalar(128));
  return blank;
}

TEST(FrameSelector, SamePoseTwiceIsSimilar) {
  FrameSelector selector(NoImageTests());
  const Corners corners =
      FrontoParallel(kCols, kRows, Eigen::Vector2d(160, 120), kSpacing);
  EXPECT_EQ(selector.Offer(Blank(), kCols, kRows, corners),
            FrameSelector::Decision::kKeep);
  EXPECT_EQ(selector.last_reason(),
            "kept (x 0.50, y 0.50, size 0.50, skew 0.00)");
  EXPECT_EQ(selector.Offer(Blank(), kCols, kRows, corners),
            FrameSelector::Decision::kSimilar);
  EXPECT_EQ(selector.last_reason(),
            "similar to kept frame 0 (distance 0.00 <= 0.2)");
  EXPECT_EQ(selector.num_kept(), 1);
  EXPECT_EQ(selector.kept_frames(), std::vector<int>{0});
}

// A board dragged slowly (1 px per frame) to the right: a frame is kept each
// time it has moved more than 0.2 in x from every kept frame.
TEST(FrameSelector, SlowlyMovedBoardIsKeptAgain) {
  FrameSelector selector(NoImageTests());
  std::vector<int> kept;
  for (int frame = 0; frame <= 160; ++frame) {
    const Corners corners = FrontoParallel(
        kCols, kRows, Eigen::Vector2d(80 + frame, 120), kSpacing);
    const FrameSelector::Decision decision =
        selector.Offer(Blank(), kCols, kRows, corners);
    if (decision == FrameSelector::Decision::kKeep) kept.push_back(frame);
    ASSERT_NE(decision, FrameSelector::Decision::kMoving) << frame;
  }
  // x moves by 1 / (640 - 277.13) per frame: kept when more than 0.2 * 362.87
  // = 72.6 px from the last kept frame, at frames 0, 73, 146.
  EXPECT_EQ(kept, (std::vector<int>{0, 73, 146}));
  EXPECT_EQ(selector.kept_frames(), kept);
  const CoverageSummary summary = selector.Summary();
  EXPECT_NEAR(
      summary.max.x - summary.min.x, 146 / (640 - std::sqrt(76800.0)), 1e-9);
  EXPECT_NEAR(summary.progress.x, (summary.max.x - summary.min.x) / 0.7, 1e-9);
  EXPECT_EQ(summary.progress.size, 0.0);
}

TEST(FrameSelector, MovedBoardIsKept) {
  FrameSelectionOptions options = NoImageTests();
  options.max_speed_px = 0.0;  // off: the board jumps
  FrameSelector selector(options);
  EXPECT_EQ(selector.Offer(
                Blank(),
                kCols,
                kRows,
                FrontoParallel(kCols, kRows, Eigen::Vector2d(0, 0), kSpacing)),
            FrameSelector::Decision::kKeep);
  EXPECT_EQ(
      selector.Offer(
          Blank(),
          kCols,
          kRows,
          FrontoParallel(kCols, kRows, Eigen::Vector2d(320, 240), kSpacing)),
      FrameSelector::Decision::kKeep);
  EXPECT_EQ(selector.num_kept(), 2);
}

TEST(FrameSelector, FastMotionIsMoving) {
  FrameSelector selector(NoImageTests());
  ASSERT_EQ(selector.Offer(
                Blank(),
                kCols,
                kRows,
                FrontoParallel(kCols, kRows, Eigen::Vector2d(0, 0), kSpacing)),
            FrameSelector::Decision::kKeep);
  // 100 px in one frame.
  EXPECT_EQ(
      selector.Offer(
          Blank(),
          kCols,
          kRows,
          FrontoParallel(kCols, kRows, Eigen::Vector2d(100, 0), kSpacing)),
      FrameSelector::Decision::kMoving);
  EXPECT_EQ(selector.last_reason(), "board moving 100.0 px/frame > 2.0");
  // Standing still again at the new place: a new view.
  EXPECT_EQ(
      selector.Offer(
          Blank(),
          kCols,
          kRows,
          FrontoParallel(kCols, kRows, Eigen::Vector2d(100, 0), kSpacing)),
      FrameSelector::Decision::kKeep);
  // 100 px over 50 frames without a board: 2 px per frame, not too fast.
  for (int i = 0; i < 49; ++i) {
    EXPECT_EQ(selector.Offer(Blank(), kCols, kRows, {}),
              FrameSelector::Decision::kNoBoard);
    EXPECT_EQ(selector.last_reason(), "no board");
  }
  EXPECT_EQ(
      selector.Offer(
          Blank(),
          kCols,
          kRows,
          FrontoParallel(kCols, kRows, Eigen::Vector2d(200, 0), kSpacing)),
      FrameSelector::Decision::kKeep)
      << selector.last_reason();
  EXPECT_EQ(selector.kept_frames(), (std::vector<int>{0, 2, 52}));
}

TEST(FrameSelector, BlurredImageIsBlurred) {
  const Eigen::Vector2d origin(160.3, 120.7);
  const Corners corners = FrontoParallel(kCols, kRows, origin, kSpacing);
  FrameSelector sharp_selector{FrameSelectionOptions()};
  EXPECT_EQ(sharp_selector.Offer(
                RenderChessboard(kCols, kRows, origin, kSpacing, 0.8),
                kCols,
                kRows,
                corners),
            FrameSelector::Decision::kKeep)
      << sharp_selector.last_reason();
  FrameSelector blurred_selector{FrameSelectionOptions()};
  EXPECT_EQ(blurred_selector.Offer(
                RenderChessboard(kCols, kRows, origin, kSpacing, 3.0),
                kCols,
                kRows,
                corners),
            FrameSelector::Decision::kBlurred);
  EXPECT_EQ(blurred_selector.last_reason().substr(0, 19),
            "blurred (edge blur ");
  EXPECT_EQ(blurred_selector.num_kept(), 0);
}

TEST(FrameSelector, PartialDetections) {
  FrameSelector selector(NoImageTests());
  Corners corners(kCols * kRows);
  corners[0] = Eigen::Vector2d(10, 10);
  EXPECT_EQ(selector.Offer(Blank(), kCols, kRows, corners),
            FrameSelector::Decision::kNoBoard);
  EXPECT_EQ(selector.last_reason(),
            "no board (corners do not span 2 rows and 2 columns)");
  Corners full =
      FrontoParallel(kCols, kRows, Eigen::Vector2d(160, 120), kSpacing);
  for (int i = 0; i < kCols * kRows; i += 2) full[i].reset();
  EXPECT_EQ(selector.Offer(Blank(), kCols, kRows, full),
            FrameSelector::Decision::kKeep);
}

TEST(FrameSelectionOptions, Check) {
  std::string error;
  EXPECT_TRUE(FrameSelectionOptions().Check(&error));
  FrameSelectionOptions options;
  options.min_difference = -0.1;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_EQ(error, "min_difference must be a finite number >= 0");
  options = FrameSelectionOptions();
  options.max_speed_px = std::nan("");
  EXPECT_FALSE(options.Check(nullptr));
  options = FrameSelectionOptions();
  options.max_blur_px = INFINITY;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_EQ(DecisionName(FrameSelector::Decision::kMoving),
            std::string("moving"));
}

}  // namespace
}  // namespace calib
