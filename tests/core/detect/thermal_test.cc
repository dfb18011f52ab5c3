#include "core/detect/thermal.h"

#include "core/camera/camera_model.h"
#include "core/detect/chessboard.h"
#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// ---------------------------------------------------------------------------
// A thermal-like camera and board.

constexpr int kCols = 6;
constexpr int kRows = 5;
constexpr double kSquareM = 0.0205;
const Eigen::Vector2i kImageSize(640, 512);
// Blur (px) and noise (grey levels) of the renders: a thermal lens is soft,
// and an LWIR sensor's noise after an 8-bit mapping is a few levels.
constexpr double kBlurSigmaPx = 1.0;
constexpr double kNoiseSigma = 2.0;
// Corner error on these renders: with 1 px of blur and 2 levels of noise
// cornerSubPix is measured at 0.02-0.04 px RMS (max < 0.1 px) on them; the
// bound leaves several times that (and is far below the 0.5 px of a pixel
// convention error or of a corner snapped to the wrong edge).
constexpr double kRmsTolPx = 0.15;
constexpr double kMaxTolPx = 0.4;

// radtan5 [fx, fy, cx, cy, k1, k2, p1, p2, k3], close to the real thermal
// camera's (fx 768, k1 -0.50, k2 0.27), with barrel distortion as strong as
// can be had while staying invertible over the image (see the LensIsInvertible
// test).
std::vector<double> ThermalParams() {
  return {770.0, 770.0, 318.0, 254.0, -0.35, 0.12, 0.0005, -0.0003, 0.0};
}

BoardImageOptions ImageOptions(bool inverted) {
  BoardImageOptions options;
  options.board = PlanarBoard{kCols, kRows, kSquareM};
  options.margin_squares = 0.6;
  options.blur_sigma_px = kBlurSigmaPx;
  options.noise_sigma = kNoiseSigma;
  // Inverted as a heated board: the printed black squares bright. Both
  // renders have the same contrast and background.
  options.black_level = inverted ? 200.0 : 60.0;
  options.white_level = inverted ? 60.0 : 200.0;
  options.background_level = 110.0;
  return options;
}

// The board ~280 px wide near the image centre (as on the real frame, ~250
// px), tilted 20 deg about x and 12 deg about y, rolled 4 deg, so that the
// board's (-s, -s) outer square is at the top left.
Rigid3 CameraFromBoard() {
  const Eigen::Quaterniond rotation =
      Eigen::AngleAxisd(4.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(12.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(-20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d centre_on_board(
      0.5 * (kCols - 1) * kSquareM, 0.5 * (kRows - 1) * kSquareM, 0.0);
  const Eigen::Vector3d centre_in_camera(0.012, -0.008, 0.40);
  return Rigid3(rotation, centre_in_camera - rotation * centre_on_board);
}

// One renderer per level set (the constructor takes ~1-2 s: the rays).
const BoardRenderer& Renderer(bool inverted) {
  if (inverted) {
    static const BoardRenderer renderer(CameraModelType::kRadtan5,
                                        ThermalParams(),
                                        kImageSize,
                                        ImageOptions(true));
    return renderer;
  }
  static const BoardRenderer renderer(CameraModelType::kRadtan5,
                                      ThermalParams(),
                                      kImageSize,
                                      ImageOptions(false));
  return renderer;
}

std::vector<Eigen::Vector2d> TrueCorners(const Rigid3& camera_from_board) {
  std::vector<Eigen::Vector2d> truth;
  CHECK(ProjectBoardCorners(CameraModelType::kRadtan5,
                            ThermalParams(),
                            ImageOptions(false).board,
                            camera_from_board,
                            &truth));
  return truth;
}

struct Errors {
  double rms_px = 0.0;
  double max_px = 0.0;
};

Errors CornerErrors(const std::vector<Eigen::Vector2d>& found,
                    const std::vector<Eigen::Vector2d>& truth) {
  CHECK_EQ(found.size(), truth.size());
  Errors errors;
  double sum_squared = 0.0;
  for (size_t i = 0; i < found.size(); ++i) {
    const double error = (found[i] - truth[i]).norm();
    sum_squared += error * error;
    errors.max_px = std::max(errors.max_px, error);
  }
  errors.rms_px = std::sqrt(sum_squared / found.size());
  return errors;
}

// The 8-bit render as radiometric counts: 0..255 -> 3000..9000.
cv::Mat To16Bit(const cv::Mat& image8) {
  cv::Mat counts;
  image8.convertTo(counts, CV_16U, 6000.0 / 255.0, 3000.0);
  return counts;
}

// Draws a bright closed line (level 235, ~2 px wide) around the board's
// squares, `offset_squares` outside their outer edge, following the lens
// distortion (each edge sampled at 40 points): the real frame's rim.
void DrawRim(const Rigid3& camera_from_board,
             double offset_squares,
             cv::Mat* image) {
  const double s = kSquareM;
  const double d = offset_squares * s;
  const Eigen::Vector2d outline[4] = {{-s - d, -s - d},
                                      {kCols * s + d, -s - d},
                                      {kCols * s + d, kRows * s + d},
                                      {-s - d, kRows * s + d}};
  const std::vector<double> params = ThermalParams();
  std::vector<cv::Point> polygon;
  constexpr int kSamples = 40;
  for (int edge = 0; edge < 4; ++edge) {
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector2d p_on_board =
          outline[edge] +
          (outline[(edge + 1) % 4] - outline[edge]) * k / kSamples;
      Eigen::Vector2d pixel;
      CHECK(Project(CameraModelType::kRadtan5,
                    params.data(),
                    camera_from_board *
                        Eigen::Vector3d(p_on_board.x(), p_on_board.y(), 0.0),
                    &pixel));
      // cv::polylines with shift 4 takes 1/16 px fixed point.
      polygon.emplace_back(static_cast<int>(std::lround(pixel.x() * 16.0)),
                           static_cast<int>(std::lround(pixel.y() * 16.0)));
    }
  }
  cv::polylines(*image,
                std::vector<std::vector<cv::Point>>{polygon},
                /*isClosed=*/true,
                cv::Scalar(235),
                /*thickness=*/2,
                cv::LINE_AA,
                /*shift=*/4);
}

ThermalDetection Detect(const cv::Mat& image,
                        ThermalPolarity polarity,
                        const std::string& name = "render") {
  ThermalDetectionOptions options;
  options.polarity = polarity;
  return DetectThermalChessboard(image, kCols, kRows, options, name);
}

// ---------------------------------------------------------------------------
// Rendered boards against their truth.

TEST(ThermalLens, IsInvertibleOverTheImage) {
  // The radial factor r_d = r (1 + k1 r^2 + k2 r^4) must grow with r out to
  // the image corners, or the renderer's Unproject would fold: d r_d / d r =
  // 1 + 3 k1 r^2 + 5 k2 r^4 > 0 (for k1 = -0.35, k2 = 0.12 its minimum over all
  // r^2 is 1 - 9 k1^2 / (20 k2) = 0.54).
  const std::vector<double> params = ThermalParams();
  for (double r = 0.0; r < 1.0; r += 0.01) {
    EXPECT_GT(1.0 + 3.0 * params[4] * r * r + 5.0 * params[5] * r * r * r * r,
              0.5)
        << "r = " << r;
  }
  // Every image corner unprojects and projects back.
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0),
                                        Eigen::Vector2d(639, 0),
                                        Eigen::Vector2d(0, 511),
                                        Eigen::Vector2d(639, 511)}) {
    Eigen::Vector3d ray;
    ASSERT_TRUE(
        Unproject(CameraModelType::kRadtan5, params.data(), corner, &ray));
    Eigen::Vector2d back;
    ASSERT_TRUE(Project(CameraModelType::kRadtan5, params.data(), ray, &back));
    EXPECT_LT((back - corner).norm(), 1e-6);
  }
}

TEST(DetectThermalChessboard, FindsAnInvertedRenderInAutoAndInverted) {
  const Rigid3 pose = CameraFromBoard();
  const cv::Mat image = Renderer(/*inverted=*/true).Render(pose, &Random());
  const std::vector<Eigen::Vector2d> truth = TrueCorners(pose);
  for (ThermalPolarity polarity :
       {ThermalPolarity::kAuto, ThermalPolarity::kInverted}) {
    SCOPED_TRACE(ThermalPolarityName(polarity));
    const ThermalDetection detection = Detect(image, polarity);
    ASSERT_TRUE(detection.found) << detection.reason;
    EXPECT_TRUE(detection.reason.empty());
    ASSERT_EQ(detection.corners.size(), truth.size());
    const Errors errors = CornerErrors(detection.corners, truth);
    LOG(INFO) << detection.description << ": RMS " << errors.rms_px
              << " px, max " << errors.max_px << " px";
    EXPECT_LT(errors.rms_px, kRmsTolPx);
    EXPECT_LT(errors.max_px, kMaxTolPx);
    EXPECT_EQ(detection.polarity, ThermalPolarity::kInverted);
    // The first attempt is the inverted CLAHE image in both cases.
    EXPECT_EQ(detection.preprocessing, "CLAHE 2.0/4x4, inverted");
    EXPECT_NE(detection.description.find("render: 30 corners ("),
              std::string::npos)
        << detection.description;
  }
}

TEST(DetectThermalChessboard, NormalAloneOnAnInvertedRender) {
  // SB does not care which squares are dark, so the normal-levels CLAHE image
  // already shows the board; its measured polarity is still inverted.
  const Rigid3 pose = CameraFromBoard();
  const cv::Mat image = Renderer(/*inverted=*/true).Render(pose, &Random());
  const ThermalDetection detection = Detect(image, ThermalPolarity::kNormal);
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_EQ(detection.preprocessing, "CLAHE 2.0/4x4, normal");
  EXPECT_EQ(detection.polarity, ThermalPolarity::kInverted);
  EXPECT_LT(CornerErrors(detection.corners, TrueCorners(pose)).rms_px,
            kRmsTolPx);

  // The classic detector alone needs the right polarity: it looks for dark
  // quadrilaterals, and the inverted board's dark squares (the printed white
  // ones) do not reach the board's outer corners.
  ThermalDetectionOptions classic;
  classic.chessboard.use_sb = false;
  classic.polarity = ThermalPolarity::kNormal;
  EXPECT_FALSE(
      DetectThermalChessboard(image, kCols, kRows, classic, "render").found);
  classic.polarity = ThermalPolarity::kInverted;
  const ThermalDetection inverted =
      DetectThermalChessboard(image, kCols, kRows, classic, "render");
  ASSERT_TRUE(inverted.found) << inverted.reason;
  EXPECT_EQ(inverted.detector, "classic");
  EXPECT_LT(CornerErrors(inverted.corners, TrueCorners(pose)).rms_px,
            kRmsTolPx);
}

TEST(DetectThermalChessboard, FindsANormalRenderWithTheSameCornerOrder) {
  const Rigid3 pose = CameraFromBoard();
  const std::vector<Eigen::Vector2d> truth = TrueCorners(pose);
  const cv::Mat normal = Renderer(/*inverted=*/false).Render(pose, &Random());
  const cv::Mat inverted = Renderer(/*inverted=*/true).Render(pose, &Random());
  for (ThermalPolarity polarity :
       {ThermalPolarity::kAuto, ThermalPolarity::kNormal}) {
    SCOPED_TRACE(ThermalPolarityName(polarity));
    const ThermalDetection detection = Detect(normal, polarity);
    ASSERT_TRUE(detection.found) << detection.reason;
    EXPECT_EQ(detection.polarity, ThermalPolarity::kNormal);
    const Errors errors = CornerErrors(detection.corners, truth);
    EXPECT_LT(errors.rms_px, kRmsTolPx);
    EXPECT_LT(errors.max_px, kMaxTolPx);
  }
  // Index by index, the inverted board's corners are the normal board's
  // (both within the tolerance of the same truth, which is in board order),
  // whichever polarity the detector ran on.
  const ThermalDetection a = Detect(normal, ThermalPolarity::kAuto);
  for (ThermalPolarity polarity : {ThermalPolarity::kAuto,
                                   ThermalPolarity::kNormal,
                                   ThermalPolarity::kInverted}) {
    const ThermalDetection b = Detect(inverted, polarity);
    ASSERT_TRUE(a.found && b.found);
    EXPECT_LT(CornerErrors(a.corners, b.corners).max_px, 2 * kMaxTolPx)
        << ThermalPolarityName(polarity);
    EXPECT_LT(CornerErrors(b.corners, truth).max_px, kMaxTolPx);
  }
  // The order is NormalizeCornerOrder's: corner 0 at the top left, rows
  // running right.
  EXPECT_LT(a.corners[0].x(), a.corners[kCols - 1].x());
  EXPECT_LT(a.corners[0].y(), a.corners[(kRows - 1) * kCols].y());
}

TEST(DetectThermalChessboard, Finds16BitCounts) {
  const Rigid3 pose = CameraFromBoard();
  const std::vector<Eigen::Vector2d> truth = TrueCorners(pose);
  for (bool inverted : {true, false}) {
    SCOPED_TRACE(inverted ? "inverted" : "normal");
    const cv::Mat counts = To16Bit(Renderer(inverted).Render(pose, &Random()));
    ASSERT_EQ(counts.type(), CV_16UC1);
    const ThermalDetection detection = Detect(counts, ThermalPolarity::kAuto);
    ASSERT_TRUE(detection.found) << detection.reason;
    const Errors errors = CornerErrors(detection.corners, truth);
    LOG(INFO) << detection.description << ": RMS " << errors.rms_px
              << " px, max " << errors.max_px << " px";
    EXPECT_LT(errors.rms_px, kRmsTolPx);
    EXPECT_LT(errors.max_px, kMaxTolPx);
    EXPECT_EQ(detection.polarity,
              inverted ? ThermalPolarity::kInverted : ThermalPolarity::kNormal);
    EXPECT_EQ(detection.preprocessing.rfind("16-bit stretch 1..99 % (", 0), 0u)
        << detection.preprocessing;
  }
}

TEST(ThermalTo8Bit, StretchesBetweenThePercentiles) {
  // A ramp of 10000 distinct counts 1000..10999: the 1st and 99th percentiles
  // are 1099 and 10899 (ranks 99 and 9899).
  cv::Mat counts(100, 100, CV_16UC1);
  for (int i = 0; i < 10000; ++i) {
    counts.at<uint16_t>(i / 100, i % 100) = static_cast<uint16_t>(1000 + i);
  }
  cv::Mat gray;
  std::string reason;
  cv::Vec2d range;
  ASSERT_TRUE(ThermalTo8Bit(counts, 1.0, 99.0, &gray, &reason, &range));
  EXPECT_EQ(range[0], 1099.0);
  EXPECT_EQ(range[1], 10899.0);
  ASSERT_EQ(gray.type(), CV_8UC1);
  EXPECT_EQ(gray.at<uint8_t>(0, 0), 0);      // below the range: clipped
  EXPECT_EQ(gray.at<uint8_t>(0, 99), 0);     // 1099
  EXPECT_EQ(gray.at<uint8_t>(49, 98), 127);  // 5998: 127.47
  EXPECT_EQ(gray.at<uint8_t>(98, 99), 255);  // 10899
  EXPECT_EQ(gray.at<uint8_t>(99, 99), 255);  // above: clipped
  // The default overload uses 1 and 99 too.
  cv::Mat same;
  ASSERT_TRUE(ThermalTo8Bit(counts, &same, &reason));
  EXPECT_EQ(cv::norm(gray, same, cv::NORM_INF), 0.0);
  // A flat frame maps to 0.
  ASSERT_TRUE(ThermalTo8Bit(
      cv::Mat(10, 10, CV_16UC1, cv::Scalar(5000)), &gray, &reason));
  EXPECT_EQ(cv::countNonZero(gray), 0);
  // 8-bit input passes through ToGray.
  const cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(ThermalTo8Bit(bgr, &gray, &reason));
  EXPECT_EQ(gray.type(), CV_8UC1);
}

TEST(DetectThermalChessboard, FindsTheTrueBoardInsideABrightRim) {
  const Rigid3 pose = CameraFromBoard();
  const std::vector<Eigen::Vector2d> truth = TrueCorners(pose);
  for (bool inverted : {true, false}) {
    SCOPED_TRACE(inverted ? "inverted" : "normal");
    cv::Mat image = Renderer(inverted).Render(pose, &Random());
    // The rim in the board's margin, a third of a square outside the outer
    // squares (as close as on the real frame).
    DrawRim(pose, 0.3, &image);
    // On the inverted render SB finds nothing (the rim, next to the bright
    // outer squares, takes away the quiet zone) and the classic detector finds
    // the board, on the first image (CLAHE, inverted); SB finds the normal
    // one.
    const ThermalDetection detection = Detect(image, ThermalPolarity::kAuto);
    ASSERT_TRUE(detection.found) << detection.reason;
    ASSERT_EQ(detection.corners.size(), truth.size());
    const Errors errors = CornerErrors(detection.corners, truth);
    LOG(INFO) << detection.description << ": RMS " << errors.rms_px
              << " px, max " << errors.max_px << " px";
    EXPECT_LT(errors.rms_px, kRmsTolPx);
    EXPECT_LT(errors.max_px, kMaxTolPx);
    EXPECT_EQ(detection.polarity,
              inverted ? ThermalPolarity::kInverted : ThermalPolarity::kNormal);
    // A 7x5 or 6x6 board is not there. SB does find a 7x5 grid with a
    // column on the rim, on some of the pre-processed images of the inverted
    // render: the grid checks must reject it (the classic detector is left
    // out: it finds none, slowly, 1-5 s per call here).
    ThermalDetectionOptions sb_only;
    sb_only.chessboard.use_classic = false;
    for (const cv::Size& larger :
         {cv::Size(kCols + 1, kRows), cv::Size(kCols, kRows + 1)}) {
      const ThermalDetection wrong = DetectThermalChessboard(
          image, larger.width, larger.height, sb_only, "rim");
      EXPECT_FALSE(wrong.found) << larger << ": " << wrong.description;
      LOG(INFO) << wrong.description;
    }
  }
}

TEST(DetectThermalChessboard, RejectsPartOfALargerBoard) {
  // A 7x5 board asked for as 6x5: not found (SB does not return part of a
  // board; the classic detector's part is caught by the larger-grid check).
  BoardImageOptions options = ImageOptions(/*inverted=*/true);
  options.board.cols = kCols + 1;
  options.supersampling = 2;
  const BoardRenderer renderer(
      CameraModelType::kRadtan5, ThermalParams(), kImageSize, options);
  const cv::Mat image = renderer.Render(CameraFromBoard(), &Random());
  ASSERT_TRUE(DetectThermalChessboard(
                  image, kCols + 1, kRows, ThermalDetectionOptions(), "7x5")
                  .found);
  const ThermalDetection detection =
      Detect(image, ThermalPolarity::kAuto, "7x5");
  EXPECT_FALSE(detection.found) << detection.description;
  EXPECT_EQ(detection.reason.rfind("no 6x5 chessboard found", 0), 0u)
      << detection.reason;
  LOG(INFO) << detection.description;
}

TEST(DetectThermalChessboard, NothingInAFlatNoisyFrame) {
  cv::Mat image(kImageSize.y(), kImageSize.x(), CV_8UC1);
  cv::randn(image, cv::Scalar(110), cv::Scalar(5));
  const ThermalDetection detection =
      Detect(image, ThermalPolarity::kAuto, "flat.png");
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason,
            "no 6x5 chessboard found (tried 4 pre-processed images)");
  EXPECT_EQ(detection.description,
            "flat.png: skipped: no 6x5 chessboard found (tried 4 pre-processed "
            "images)");
  EXPECT_TRUE(detection.corners.empty());
  // One polarity, no CLAHE: one image.
  ThermalDetectionOptions options;
  options.polarity = ThermalPolarity::kInverted;
  options.clahe_clip_limit = 0.0;
  EXPECT_EQ(DetectThermalChessboard(image, kCols, kRows, options, "f").reason,
            "no 6x5 chessboard found (tried 1 pre-processed image)");
}

TEST(DetectThermalChessboard, BadImagesAreReasonsNotCrashes) {
  struct Case {
    cv::Mat image;
    std::string reason_start;
  };
  const std::vector<Case> cases = {
      {cv::Mat(), "empty image"},
      {cv::Mat(64, 64, CV_32FC1, cv::Scalar(0.5)),
       "unsupported image type CV_32FC1"},
      {cv::Mat(64, 64, CV_8UC2, cv::Scalar(1, 2)),
       "unsupported number of channels 2"},
      {cv::Mat(64, 64, CV_16UC3, cv::Scalar(1, 2, 3)),
       "unsupported number of channels 3 for a 16-bit image"},
      {cv::Mat(64, 64, CV_16SC1, cv::Scalar(7)),
       "unsupported image type CV_16SC1"},
  };
  for (const Case& c : cases) {
    const ThermalDetection detection =
        Detect(c.image, ThermalPolarity::kAuto, "bad.png");
    EXPECT_FALSE(detection.found);
    EXPECT_EQ(detection.reason.rfind(c.reason_start, 0), 0u)
        << detection.reason;
    EXPECT_EQ(detection.description, "bad.png: skipped: " + detection.reason);
    cv::Mat gray;
    std::string reason;
    EXPECT_FALSE(ThermalTo8Bit(c.image, &gray, &reason));
    EXPECT_EQ(reason, detection.reason);
  }
  // A tiny image: nothing found, no exception.
  EXPECT_FALSE(
      Detect(cv::Mat(3, 3, CV_8UC1, cv::Scalar(9)), ThermalPolarity::kAuto)
          .found);
}

// ---------------------------------------------------------------------------
// Grid checks, names, options.

std::vector<Eigen::Vector2d> RegularGrid(int cols, int rows) {
  std::vector<Eigen::Vector2d> grid;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) grid.emplace_back(100 + 30 * c, 80 + 30 * r);
  }
  return grid;
}

TEST(PlausibleChessboardGrid, AcceptsARegularGridAndRejectsBadOnes) {
  const cv::Size size(640, 512);
  std::string why;
  std::vector<Eigen::Vector2d> grid = RegularGrid(kCols, kRows);
  EXPECT_TRUE(PlausibleChessboardGrid(kCols, kRows, grid, size, 0.4, &why))
      << why;
  // A smooth perspective-like change of the step is fine: steps 30, 33, 36.3
  // (10 % each).
  std::vector<Eigen::Vector2d> growing = grid;
  for (Eigen::Vector2d& p : growing) {
    const double t = (p.x() - 100.0) / 30.0;
    p.x() = 100.0 + 30.0 * (std::pow(1.1, t) - 1.0) / 0.1;
  }
  EXPECT_TRUE(PlausibleChessboardGrid(kCols, kRows, growing, size, 0.4, &why))
      << why;
  // Corner 8 (row 1, column 2) pulled 12 px (0.4 squares) along its row:
  // steps 30, 42, 18 (33 % then 80 %).
  std::vector<Eigen::Vector2d> jumped = grid;
  jumped[8].x() += 12.0;
  EXPECT_FALSE(PlausibleChessboardGrid(kCols, kRows, jumped, size, 0.4, &why));
  EXPECT_EQ(why, "the corner step changes by 80 % along row 1 (at most 40 %)");
  // Alternating steps along row 0, as a row snapped to a rim: 20, 40, 20 ...
  std::vector<Eigen::Vector2d> alternating = grid;
  for (int c = 1; c < kCols; c += 2) alternating[c].x() -= 10.0;
  EXPECT_FALSE(
      PlausibleChessboardGrid(kCols, kRows, alternating, size, 0.4, &why));
  // Two corners swapped: a fold.
  std::vector<Eigen::Vector2d> folded = grid;
  std::swap(folded[7], folded[8]);
  EXPECT_FALSE(PlausibleChessboardGrid(kCols, kRows, folded, size, 0.4, &why));
  EXPECT_NE(why.find("folded"), std::string::npos) << why;
  // Outside the image.
  std::vector<Eigen::Vector2d> outside = grid;
  for (Eigen::Vector2d& p : outside) p.x() -= 100.5;
  EXPECT_FALSE(PlausibleChessboardGrid(kCols, kRows, outside, size, 0.4, &why));
  EXPECT_EQ(why, "corner 0 lies outside the image");
}

TEST(ThermalPolarity, NamesRoundTrip) {
  for (ThermalPolarity p : {ThermalPolarity::kAuto,
                            ThermalPolarity::kNormal,
                            ThermalPolarity::kInverted}) {
    EXPECT_EQ(ThermalPolarityFromName(ThermalPolarityName(p)), p);
  }
  EXPECT_EQ(ThermalPolarityName(ThermalPolarity::kInverted), "inverted");
  EXPECT_FALSE(ThermalPolarityFromName("Auto").has_value());
  EXPECT_FALSE(ThermalPolarityFromName("").has_value());
}

TEST(ThermalDetectionOptions, CheckNamesTheBadField) {
  std::string error;
  EXPECT_TRUE(ThermalDetectionOptions().Check(&error)) << error;
  ThermalDetectionOptions options;
  options.stretch_low_percent = 99.0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("stretch_low_percent"), std::string::npos) << error;
  options = ThermalDetectionOptions();
  options.clahe_clip_limit = -1.0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("clahe_clip_limit"), std::string::npos) << error;
  options = ThermalDetectionOptions();
  options.clahe_tiles = 0;
  EXPECT_FALSE(options.Check(&error));
  options = ThermalDetectionOptions();
  options.max_step_change = 0.0;
  EXPECT_FALSE(options.Check(&error));
  options = ThermalDetectionOptions();
  options.chessboard.use_sb = false;
  options.chessboard.use_classic = false;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_EQ(error.rfind("chessboard options: ", 0), 0u) << error;
  EXPECT_FALSE(options.Check(nullptr));
}

// ---------------------------------------------------------------------------
// The real frames of /work/shared/data/cali_thermal (not in the repository:
// no licence; the tests skip without it).

std::filesystem::path ThermalDataDir() {
  // This file is <repo>/tests/core/detect/thermal_test.cc.
  const std::filesystem::path repo = std::filesystem::path(__FILE__)
                                         .parent_path()
                                         .parent_path()
                                         .parent_path()
                                         .parent_path();
  return repo / ".." / "shared" / "data" / "cali_thermal" / "example_input";
}

// RMS distance (px) of `corners` from the homography that best fits them to
// the board after undistorting them with (K, D): how well they fit a plane
// grid seen by that camera.
double PlaneFitRmsPx(const std::vector<Eigen::Vector2d>& corners,
                     const cv::Matx33d& K,
                     const cv::Vec<double, 5>& D) {
  std::vector<cv::Point2f> pixels, undistorted, board;
  for (const Eigen::Vector2d& p : corners) pixels.emplace_back(p.x(), p.y());
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) board.emplace_back(c, r);
  }
  cv::undistortPoints(pixels, undistorted, K, D, cv::noArray(), K);
  const cv::Mat H = cv::findHomography(board, undistorted, 0);
  std::vector<cv::Point2f> fitted;
  cv::perspectiveTransform(board, fitted, H);
  double sum_squared = 0.0;
  for (size_t i = 0; i < fitted.size(); ++i) {
    const cv::Point2f d = fitted[i] - undistorted[i];
    sum_squared += d.dot(d);
  }
  return std::sqrt(sum_squared / fitted.size());
}

class RealFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(ThermalDataDir() / "thermal0000.jpg")) {
      GTEST_SKIP() << "the cali_thermal example data is not at "
                   << ThermalDataDir()
                   << " (it is not in the repository; see "
                      "docs/detection.md, \"Thermal images\")";
    }
  }
};

TEST_F(RealFrames, ThermalFrame) {
  const cv::Mat image = cv::imread(
      (ThermalDataDir() / "thermal0000.jpg").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.type(), CV_8UC1);
  ASSERT_EQ(image.size(), cv::Size(640, 512));
  const ThermalDetection detection =
      Detect(image, ThermalPolarity::kAuto, "thermal0000.jpg");
  ASSERT_TRUE(detection.found) << detection.reason;
  LOG(INFO) << detection.description;
  ASSERT_EQ(detection.corners.size(), 30u);
  EXPECT_EQ(detection.polarity, ThermalPolarity::kInverted);
  EXPECT_EQ(detection.detector, "sb");
  // The board is ~250 x 230 px near the centre: the corners (one square in
  // from its edge) span ~185 x 150 px around (280, 300).
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const Eigen::Vector2d& p : detection.corners) {
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  EXPECT_NEAR(max_x - min_x, 185.0, 15.0);
  EXPECT_NEAR(max_y - min_y, 150.0, 15.0);
  EXPECT_NEAR(0.5 * (min_x + max_x), 282.0, 15.0);
  EXPECT_NEAR(0.5 * (min_y + max_y), 298.0, 15.0);
  // Undistorted with the camera model that came with the frame
  // (thermal_intrinsic.txt), the corners fit a plane grid to 0.46 px RMS (a
  // warped heated board, a soft JPEG); a corner on the wrong edge would be
  // 10+ px off.
  const double fit_px = PlaneFitRmsPx(
      detection.corners,
      cv::Matx33d(767.94273, 0, 317.24475, 0, 767.06879, 231.64493, 0, 0, 1),
      cv::Vec<double, 5>(-0.50404, 0.26894, 0.00345, -0.00075, 0.0));
  LOG(INFO) << "plane fit " << fit_px << " px RMS";
  EXPECT_LT(fit_px, 0.7);
  // Every route to the board gives the same corners: the inverted polarity
  // alone, and without CLAHE (the classic detector on the inverted image),
  // since all refine on the same image.
  ThermalDetectionOptions options;
  options.polarity = ThermalPolarity::kInverted;
  options.clahe_clip_limit = 0.0;
  const ThermalDetection classic =
      DetectThermalChessboard(image, kCols, kRows, options, "t");
  ASSERT_TRUE(classic.found) << classic.reason;
  EXPECT_EQ(classic.detector, "classic");
  EXPECT_LT(CornerErrors(classic.corners, detection.corners).max_px, 0.05);
  // The plain detector finds nothing here (why this module exists).
  ChessboardOptions plain;
  plain.cols = kCols;
  plain.rows = kRows;
  EXPECT_FALSE(DetectChessboard(image, plain).found);
}

TEST_F(RealFrames, RgbFrame) {
  const cv::Mat image = cv::imread((ThermalDataDir() / "rgb0000.jpg").string(),
                                   cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  const ThermalDetection detection =
      Detect(image, ThermalPolarity::kAuto, "rgb0000.jpg");
  ASSERT_TRUE(detection.found) << detection.reason;
  LOG(INFO) << detection.description;
  ASSERT_EQ(detection.corners.size(), 30u);
  EXPECT_EQ(detection.polarity, ThermalPolarity::kNormal);
  // The same corners as DetectChessboard's (refined on the same image).
  ChessboardOptions plain;
  plain.cols = kCols;
  plain.rows = kRows;
  const ChessboardDetection reference = DetectChessboard(image, plain);
  ASSERT_TRUE(reference.found) << reference.reason;
  EXPECT_LT(CornerErrors(detection.corners, reference.corners).max_px, 0.05);
}

}  // namespace
}  // namespace calib
