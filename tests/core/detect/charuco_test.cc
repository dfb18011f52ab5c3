#include "core/detect/charuco.h"

#include "core/detect/board.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

constexpr int kImageWidth = 640;
constexpr int kImageHeight = 480;
// Supersampling factor of the renderer.
constexpr int kSupersample = 4;
// Texture px per square of the drawn board before the warp.
constexpr int kTextureSquare = 100;
constexpr int kTextureMargin = 50;
// Sensor noise (grey levels) and optical blur (final-image px) of the
// renderings, a good webcam's (as chessboard_test.cc).
constexpr double kNoiseSigma = 2.0;
constexpr double kBlurSigmaPx = 0.8;

BoardSpec Charuco5x7() {
  BoardSpec spec;
  std::string error;
  CHECK(ParseBoardSpec("charuco:5x7:0.04:0.03:DICT_4X4_50", &spec, &error))
      << error;
  return spec;
}

struct Rendering {
  cv::Mat image;                       // 8-bit gray, 640x480
  std::vector<Eigen::Vector2d> truth;  // every corner, by id (may be outside)
};

// The board drawn by DrawCharucoBoard, mapped by the homography
// `image_from_texture` (texture px -> final-image px, both with (0,0) the
// centre of the top-left pixel), rendered at kSupersample x, area-downsampled,
// blurred and noised. cv::warpPerspective sets dst(x) = src(H^-1 x) with the
// pixel-centre convention on both sides, and INTER_AREA by F maps final pixel
// u to hi-res point F u + (F - 1) / 2, so the hi-res homography is
// S * image_from_texture with S = [F 0 (F-1)/2; 0 F (F-1)/2; 0 0 1].
Rendering Render(const BoardSpec& spec,
                 const cv::Matx33d& image_from_texture,
                 double blur_sigma_px = kBlurSigmaPx,
                 double noise_sigma = kNoiseSigma) {
  const cv::Mat texture =
      DrawCharucoBoard(spec, kTextureSquare, kTextureMargin);
  constexpr double kF = kSupersample;
  const cv::Matx33d hi_from_image(
      kF, 0, (kF - 1) / 2, 0, kF, (kF - 1) / 2, 0, 0, 1);
  cv::Mat hi;
  cv::warpPerspective(
      texture,
      hi,
      cv::Mat(hi_from_image * image_from_texture),
      cv::Size(kImageWidth * kSupersample, kImageHeight * kSupersample),
      cv::INTER_LINEAR,
      cv::BORDER_CONSTANT,
      cv::Scalar(128));
  cv::Mat image;
  cv::resize(
      hi, image, cv::Size(kImageWidth, kImageHeight), 0, 0, cv::INTER_AREA);
  cv::Mat image_f;
  image.convertTo(image_f, CV_64F);
  if (blur_sigma_px > 0.0) {
    cv::GaussianBlur(image_f, image_f, cv::Size(0, 0), blur_sigma_px);
  }
  if (noise_sigma > 0.0) {
    cv::Mat noise(image_f.size(), CV_64F);
    std::normal_distribution<double> normal(0.0, noise_sigma);
    for (int y = 0; y < noise.rows; ++y) {
      for (int x = 0; x < noise.cols; ++x) {
        noise.at<double>(y, x) = normal(Random());
      }
    }
    image_f += noise;
  }
  Rendering rendering;
  image_f.convertTo(rendering.image, CV_8U);
  for (const Eigen::Vector2d& t :
       DrawnCharucoCorners(spec, kTextureSquare, kTextureMargin)) {
    const cv::Vec3d p = image_from_texture * cv::Vec3d(t.x(), t.y(), 1.0);
    rendering.truth.emplace_back(p[0] / p[2], p[1] / p[2]);
  }
  return rendering;
}

// The homography taking the drawn board's four outer corners (texture px) to
// `quad` (final-image px, top-left, top-right, bottom-right, bottom-left).
cv::Matx33d HomographyTo(const BoardSpec& spec,
                         const std::vector<cv::Point2f>& quad) {
  const float w = spec.squares_x * kTextureSquare;
  const float h = spec.squares_y * kTextureSquare;
  const float m = kTextureMargin - 0.5f;
  const std::vector<cv::Point2f> board = {
      {m, m}, {m + w, m}, {m + w, m + h}, {m, m + h}};
  return cv::Matx33d(cv::getPerspectiveTransform(board, quad));
}

struct Errors {
  double rms = 0.0;
  double max = 0.0;
  int count = 0;
};

Errors CompareToTruth(const CharucoDetection& detection,
                      const Rendering& rendering) {
  Errors errors;
  double sum2 = 0.0;
  for (size_t id = 0; id < detection.corners.size(); ++id) {
    if (!detection.corners[id]) continue;
    const double e = (*detection.corners[id] - rendering.truth[id]).norm();
    sum2 += e * e;
    errors.max = std::max(errors.max, e);
    ++errors.count;
  }
  if (errors.count > 0) errors.rms = std::sqrt(sum2 / errors.count);
  return errors;
}

// Per-corner error bounds, from the measurement in charuco.cc: over 240
// corners of 10 random perspective views (0.8 px blur, 2 grey levels of
// noise) the refined corners are 0.045 px RMS, 0.095 px at most, unbiased
// (mean 0.002 px). A single corner is allowed 0.15 px so that a test does not
// sit on the measured maximum; the RMS bound 0.08 is about twice the
// measurement. Raw interpolateCornersCharuco corners (0.76 px RMS, +0.5 px
// bias) fail both.
constexpr double kCornerTolPx = 0.15;
constexpr double kRmsTolPx = 0.08;

// A perspective view of the whole board.
const std::vector<cv::Point2f> kPerspectiveQuad = {
    {170, 50}, {450, 80}, {490, 420}, {120, 440}};

void ExpectCornersNearTruth(const CharucoDetection& detection,
                            const Rendering& rendering) {
  ASSERT_EQ(detection.corners.size(), rendering.truth.size());
  for (size_t id = 0; id < detection.corners.size(); ++id) {
    if (!detection.corners[id]) continue;
    // Compared with the truth of the same id, so a wrong id fails here.
    EXPECT_LT((*detection.corners[id] - rendering.truth[id]).norm(),
              kCornerTolPx)
        << "corner id " << id << " at " << detection.corners[id]->transpose()
        << ", truth " << rendering.truth[id].transpose();
  }
  const Errors errors = CompareToTruth(detection, rendering);
  EXPECT_EQ(errors.count, detection.num_corners);
  EXPECT_LT(errors.rms, kRmsTolPx);
}

TEST(Charuco, DrawnBoardLayout) {
  const BoardSpec spec = Charuco5x7();
  const cv::Mat board = DrawCharucoBoard(spec, 40, 10);
  ASSERT_EQ(board.type(), CV_8UC1);
  EXPECT_EQ(board.cols, 5 * 40 + 20);
  EXPECT_EQ(board.rows, 7 * 40 + 20);
  // White margin; the top-left square is black in OpenCV 4.6 and the square
  // right of it white with a marker, whose white rim is 5 px wide here.
  EXPECT_EQ(board.at<uint8_t>(2, 2), 255);
  EXPECT_EQ(board.at<uint8_t>(10 + 20, 10 + 20), 0);
  EXPECT_EQ(board.at<uint8_t>(10 + 2, 10 + 40 + 2), 255);
  const std::vector<Eigen::Vector2d> corners =
      DrawnCharucoCorners(spec, 40, 10);
  ASSERT_EQ(corners.size(), 24u);
  EXPECT_EQ(corners[0], Eigen::Vector2d(49.5, 49.5));
  EXPECT_EQ(corners[5], Eigen::Vector2d(89.5, 89.5));  // id 5 = (r 1, c 1)
}

TEST(Charuco, DetectsDrawnBoardExactly) {
  const BoardSpec spec = Charuco5x7();
  const cv::Mat board = DrawCharucoBoard(spec, 60, 30);
  const CharucoDetection detection = DetectCharuco(board, spec);
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_EQ(detection.num_corners, 24);
  EXPECT_EQ(detection.num_markers, 17);
  const std::vector<Eigen::Vector2d> truth = DrawnCharucoCorners(spec, 60, 30);
  for (int id = 0; id < 24; ++id) {
    ASSERT_TRUE(detection.corners[id].has_value()) << id;
    // A binary image without blur: the saddle is found to pixel-locking
    // accuracy.
    EXPECT_LT((*detection.corners[id] - truth[id]).norm(), kCornerTolPx) << id;
  }
}

TEST(Charuco, PerspectiveViewWithinTolerance) {
  const BoardSpec spec = Charuco5x7();
  const Rendering rendering =
      Render(spec, HomographyTo(spec, kPerspectiveQuad));
  const CharucoDetection detection = DetectCharuco(rendering.image, spec);
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_TRUE(detection.reason.empty());
  EXPECT_EQ(detection.num_corners, 24);
  EXPECT_EQ(detection.num_markers, 17);
  ExpectCornersNearTruth(detection, rendering);
}

TEST(Charuco, RandomViewsWithinTolerance) {
  const BoardSpec spec = Charuco5x7();
  std::uniform_real_distribution<float> jitter(-40.0f, 40.0f);
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<cv::Point2f> quad = {
        {150 + jitter(Random()), 40 + jitter(Random())},
        {470 + jitter(Random()), 60 + jitter(Random())},
        {500 + jitter(Random()), 430 + jitter(Random())},
        {130 + jitter(Random()), 440 + jitter(Random())}};
    const Rendering rendering = Render(spec, HomographyTo(spec, quad));
    const CharucoDetection detection = DetectCharuco(rendering.image, spec);
    ASSERT_TRUE(detection.found)
        << "trial " << trial << ": " << detection.reason;
    EXPECT_EQ(detection.num_corners, 24) << "trial " << trial;
    ExpectCornersNearTruth(detection, rendering);
  }
}

// The ids name the physical corner: with the board upside down, id 0 is at
// the bottom right of the image.
TEST(Charuco, IdsFollowTheBoardWhenRotated) {
  const BoardSpec spec = Charuco5x7();
  const std::vector<cv::Point2f> rotated = {kPerspectiveQuad[2],
                                            kPerspectiveQuad[3],
                                            kPerspectiveQuad[0],
                                            kPerspectiveQuad[1]};
  const Rendering rendering = Render(spec, HomographyTo(spec, rotated));
  const CharucoDetection detection = DetectCharuco(rendering.image, spec);
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_EQ(detection.num_corners, 24);
  ExpectCornersNearTruth(detection, rendering);
  ASSERT_TRUE(detection.corners[0] && detection.corners[23]);
  EXPECT_GT(detection.corners[0]->x(), detection.corners[23]->x());
  EXPECT_GT(detection.corners[0]->y(), detection.corners[23]->y());
}

// Part of the board outside the image: the visible corners are found with
// their ids, the others are std::nullopt.
TEST(Charuco, PartialView) {
  const BoardSpec spec = Charuco5x7();
  // The board is ~470 px wide, its left ~40% beyond the left image edge.
  const std::vector<cv::Point2f> quad = {
      {-190, 20}, {280, 40}, {300, 460}, {-210, 470}};
  const Rendering rendering = Render(spec, HomographyTo(spec, quad));
  const CharucoDetection detection = DetectCharuco(rendering.image, spec);
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_GE(detection.num_corners, 6);
  EXPECT_LT(detection.num_corners, 24);
  int visible_truth = 0;
  for (int id = 0; id < 24; ++id) {
    const Eigen::Vector2d& t = rendering.truth[id];
    const bool inside = t.x() > 0 && t.x() < kImageWidth - 1 && t.y() > 0 &&
                        t.y() < kImageHeight - 1;
    visible_truth += inside ? 1 : 0;
    if (detection.corners[id]) {
      EXPECT_TRUE(inside) << "corner id " << id << " reported off the image";
    }
  }
  EXPECT_LE(detection.num_corners, visible_truth);
  ExpectCornersNearTruth(detection, rendering);
}

TEST(Charuco, BgrAndBgraGiveTheSameCorners) {
  const BoardSpec spec = Charuco5x7();
  const Rendering rendering =
      Render(spec, HomographyTo(spec, kPerspectiveQuad));
  cv::Mat bgr;
  cv::Mat bgra;
  cv::cvtColor(rendering.image, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(rendering.image, bgra, cv::COLOR_GRAY2BGRA);
  const CharucoDetection gray = DetectCharuco(rendering.image, spec);
  ASSERT_TRUE(gray.found) << gray.reason;
  for (const cv::Mat& image : {bgr, bgra}) {
    const CharucoDetection color = DetectCharuco(image, spec);
    ASSERT_TRUE(color.found) << color.reason;
    ASSERT_EQ(color.corners.size(), gray.corners.size());
    for (size_t id = 0; id < gray.corners.size(); ++id) {
      ASSERT_EQ(color.corners[id].has_value(), gray.corners[id].has_value());
      if (gray.corners[id]) {
        EXPECT_LT((*color.corners[id] - *gray.corners[id]).norm(), 1e-9);
      }
    }
  }
}

TEST(Charuco, NoBoardIsNotFound) {
  const BoardSpec spec = Charuco5x7();
  cv::Mat image(kImageHeight, kImageWidth, CV_8UC1);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 3.0);
  const CharucoDetection detection = DetectCharuco(image, spec);
  EXPECT_FALSE(detection.found);
  EXPECT_FALSE(detection.reason.empty());
  EXPECT_TRUE(detection.corners.empty());
  EXPECT_EQ(detection.num_corners, 0);
}

TEST(Charuco, WrongDictionaryFindsNothing) {
  const BoardSpec spec = Charuco5x7();
  const Rendering rendering =
      Render(spec, HomographyTo(spec, kPerspectiveQuad));
  BoardSpec wrong = spec;
  wrong.dictionary = "DICT_6X6_50";
  const CharucoDetection detection = DetectCharuco(rendering.image, wrong);
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason, "no ArUco marker of DICT_6X6_50 found");
  EXPECT_EQ(detection.num_markers, 0);
  EXPECT_TRUE(detection.corners.empty());
}

// Markers of the same dictionary that are not on the board (here: part of a
// larger board) are ignored instead of voting for corners.
TEST(Charuco, MarkersOfAnotherBoardAreIgnored) {
  BoardSpec large;
  std::string error;
  ASSERT_TRUE(
      ParseBoardSpec("charuco:9x9:0.04:0.03:DICT_4X4_50", &large, &error))
      << error;
  BoardSpec small;
  ASSERT_TRUE(
      ParseBoardSpec("charuco:3x3:0.04:0.03:DICT_4X4_50", &small, &error))
      << error;
  // Crop the large board's bottom-right corner: markers 30-39, none of which
  // (ids 0-3) belongs to the 3x3 board.
  const cv::Mat large_image = DrawCharucoBoard(large, 60, 30);
  const cv::Mat crop =
      large_image(cv::Rect(30 + 5 * 60, 30 + 5 * 60, 4 * 60 + 30, 4 * 60 + 30))
          .clone();
  const CharucoDetection detection = DetectCharuco(crop, small, 1);
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.num_markers, 0);
  EXPECT_NE(detection.reason.find("no marker of this board found"),
            std::string::npos)
      << detection.reason;
}

TEST(Charuco, TooFewCornersIsNotFound) {
  const BoardSpec spec = Charuco5x7();
  const Rendering rendering =
      Render(spec, HomographyTo(spec, kPerspectiveQuad));
  const CharucoDetection detection =
      DetectCharuco(rendering.image, spec, /*min_corners=*/25);
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason, "only 24 ChArUco corners found (need 25)");
  // The corners that were found are still there, for the log.
  EXPECT_EQ(detection.num_corners, 24);
  EXPECT_EQ(detection.corners.size(), 24u);
}

TEST(Charuco, UnusableImages) {
  const BoardSpec spec = Charuco5x7();
  EXPECT_EQ(DetectCharuco(cv::Mat(), spec).reason, "empty image");
  EXPECT_EQ(
      DetectCharuco(cv::Mat(48, 64, CV_16UC1, cv::Scalar(0)), spec).reason,
      "unsupported image depth (need 8-bit gray, BGR or BGRA)");
  EXPECT_FALSE(
      DetectCharuco(cv::Mat(48, 64, CV_8UC2, cv::Scalar(0)), spec).found);
}

TEST(Charuco, DetectBoardWrapsDetectCharuco) {
  const BoardSpec spec = Charuco5x7();
  const Rendering rendering =
      Render(spec, HomographyTo(spec, kPerspectiveQuad));
  const BoardDetection detection =
      DetectBoard(rendering.image, spec, ChessboardOptions(), "img3.png");
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_EQ(detection.detector, "charuco");
  EXPECT_EQ(detection.corners.size(), 24u);
  EXPECT_EQ(detection.description,
            "img3.png: 24/24 corners (charuco, 17 markers)");
  const BoardDetection none =
      DetectBoard(cv::Mat(kImageHeight, kImageWidth, CV_8UC1, cv::Scalar(128)),
                  spec,
                  ChessboardOptions(),
                  "x.png");
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.description,
            "x.png: skipped: no ArUco marker of DICT_4X4_50 found");
}

}  // namespace
}  // namespace calib
