#include "core/detect/chessboard.h"

#include "tests/testing/random.h"

#include <Eigen/Core>
#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// ---------------------------------------------------------------------------
// Synthetic boards.

constexpr int kCols = 9;
constexpr int kRows = 6;
constexpr int kImageWidth = 640;
constexpr int kImageHeight = 480;
// Supersampling factor of the renderer.
constexpr int kSupersample = 4;
// Side of one square in the board texture (texture px).
constexpr int kTextureSquare = 64;
constexpr int kBlack = 30;
constexpr int kWhite = 220;
constexpr int kBackground = 128;
// Sensor noise of the rendered images (grey levels), a good webcam's.
constexpr double kNoiseSigma = 2.0;
// Corners on an anti-aliased, noisy rendering with edges ~1 px wide: the
// error is not a bias (mean 0.005 px) but pixel-locking of the gradient-based
// cornerSubPix on such sharp edges, measured 0.058 px RMS with or without
// noise, for any texture resolution; a tenth of a pixel leaves margin.
constexpr double kSyntheticRmsTol = 0.1;
// With 0.8 px of optical blur (a real lens) pixel-locking fades: measured
// 0.03 px RMS.
constexpr double kBlurSigmaPx = 0.8;
constexpr double kBlurredRmsTol = 0.05;

struct RenderedBoard {
  cv::Mat image;  // 8-bit gray, kImageWidth x kImageHeight
  std::vector<Eigen::Vector2d> corners;  // true inner corners, row-major
};

// A kCols x kRows (inner corners) board whose outer square corners appear at
// `outer` (top-left, top-right, bottom-right, bottom-left square corner of the
// board, final-image px), rendered at kSupersample x and area-downsampled.
//
// Pixel-centre convention, (0,0) = centre of the top-left pixel, in all three
// images:
//  - texture: square (i, j) covers texture pixels [S (i+1), S (i+2) - 1] in x
//    (S = kTextureSquare, one white square of margin), i.e. the continuous
//    interval [S (i+1) - 1/2, S (i+2) - 1/2]; inner corner (c, r) joins
//    squares c and c+1, so it is at t = (S (c+2) - 1/2, S (r+2) - 1/2).
//  - cv::warpPerspective(texture, hi, H) sets hi(x) = texture(H^-1 x) with the
//    same convention on both sides, so a texture point t lands at H t.
//  - INTER_AREA by the integer factor F averages hi-res pixels F u ... F u +
//    F - 1, whose centres average to F u + (F - 1) / 2: a final-image point u
//    is the hi-res point F u + (F - 1) / 2, and back u = (x - (F - 1) / 2) / F.
// `blur_sigma_px` > 0 adds a Gaussian blur (final-image px) before the noise.
RenderedBoard RenderBoard(const std::array<cv::Point2d, 4>& outer,
                          double noise_sigma,
                          double blur_sigma_px = 0.0) {
  constexpr int kS = kTextureSquare;
  constexpr double kF = kSupersample;
  cv::Mat texture(
      (kRows + 3) * kS, (kCols + 3) * kS, CV_8U, cv::Scalar(kWhite));
  for (int j = 0; j <= kRows; ++j) {
    for (int i = 0; i <= kCols; ++i) {
      if ((i + j) % 2 != 0) continue;
      texture(cv::Rect((i + 1) * kS, (j + 1) * kS, kS, kS)).setTo(kBlack);
    }
  }
  const auto to_hi = [&](const cv::Point2d& u) {
    return cv::Point2f(static_cast<float>(kF * u.x + (kF - 1) / 2),
                       static_cast<float>(kF * u.y + (kF - 1) / 2));
  };
  const double lo = kS - 0.5;
  const double hi_x = (kCols + 2) * kS - 0.5;
  const double hi_y = (kRows + 2) * kS - 0.5;
  const std::array<cv::Point2f, 4> texture_points = {cv::Point2f(lo, lo),
                                                     cv::Point2f(hi_x, lo),
                                                     cv::Point2f(hi_x, hi_y),
                                                     cv::Point2f(lo, hi_y)};
  std::array<cv::Point2f, 4> image_points;
  for (int k = 0; k < 4; ++k) image_points[k] = to_hi(outer[k]);
  const cv::Mat hi_from_texture =
      cv::getPerspectiveTransform(texture_points.data(), image_points.data());
  cv::Mat hi;
  cv::warpPerspective(
      texture,
      hi,
      hi_from_texture,
      cv::Size(kSupersample * kImageWidth, kSupersample * kImageHeight),
      cv::INTER_LINEAR,
      cv::BORDER_CONSTANT,
      cv::Scalar(kBackground));
  cv::Mat image;
  cv::resize(
      hi, image, cv::Size(kImageWidth, kImageHeight), 0, 0, cv::INTER_AREA);
  if (blur_sigma_px > 0.0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), blur_sigma_px);
  }
  cv::Mat noisy(image.size(), CV_64F);
  image.convertTo(noisy, CV_64F);
  std::normal_distribution<double> normal(0.0, noise_sigma);
  for (int y = 0; y < noisy.rows; ++y) {
    for (int x = 0; x < noisy.cols; ++x)
      noisy.at<double>(y, x) += normal(Random());
  }
  RenderedBoard board;
  noisy.convertTo(board.image, CV_8U);  // rounds and saturates

  Eigen::Matrix3d h;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h(r, c) = hi_from_texture.at<double>(r, c);
  }
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const Eigen::Vector3d t(kS * (c + 2) - 0.5, kS * (r + 2) - 0.5, 1.0);
      const Eigen::Vector2d x = (h * t).hnormalized();
      board.corners.push_back((x - Eigen::Vector2d::Constant((kF - 1) / 2)) /
                              kF);
    }
  }
  return board;
}

// A tilted, perspective view; its rows run right and its columns down, so the
// texture's row-major order already satisfies NormalizeCornerOrder.
RenderedBoard TiltedBoard(double blur_sigma_px = 0.0) {
  return RenderBoard({cv::Point2d(122.3, 93.7),
                      cv::Point2d(521.6, 118.2),
                      cv::Point2d(497.1, 402.9),
                      cv::Point2d(138.8, 371.4)},
                     kNoiseSigma,
                     blur_sigma_px);
}

ChessboardOptions Options9x6() {
  ChessboardOptions options;
  options.cols = kCols;
  options.rows = kRows;
  return options;
}

double RmsDistance(const std::vector<Eigen::Vector2d>& a,
                   const std::vector<Eigen::Vector2d>& b) {
  CHECK_EQ(a.size(), b.size());
  double sum = 0.0;
  for (size_t k = 0; k < a.size(); ++k) sum += (a[k] - b[k]).squaredNorm();
  return std::sqrt(sum / a.size());
}

double MaxDistance(const std::vector<Eigen::Vector2d>& a,
                   const std::vector<Eigen::Vector2d>& b) {
  CHECK_EQ(a.size(), b.size());
  double max = 0.0;
  for (size_t k = 0; k < a.size(); ++k)
    max = std::max(max, (a[k] - b[k]).norm());
  return max;
}

// Whether `corners` obey the documented order rule for a non-square board:
// rows run right or down, rows x columns right-handed in the image.
void ExpectOrderRule(const std::vector<Eigen::Vector2d>& corners) {
  ASSERT_EQ(corners.size(), static_cast<size_t>(kCols * kRows));
  const Eigen::Vector2d row = corners[kCols - 1] - corners[0];
  const Eigen::Vector2d column = corners[(kRows - 1) * kCols] - corners[0];
  EXPECT_GT(row.x() + row.y(), 0.0);
  EXPECT_GT(row.x() * column.y() - row.y() * column.x(), 0.0);
}

TEST(ChessboardOptions, Check) {
  std::string error;
  EXPECT_TRUE(Options9x6().Check(&error)) << error;
  ChessboardOptions options;
  EXPECT_FALSE(options.Check(&error));  // cols, rows unset
  EXPECT_NE(error.find("3x3"), std::string::npos) << error;
  options = Options9x6();
  options.use_sb = options.use_classic = false;
  EXPECT_FALSE(options.Check(&error));
  options = Options9x6();
  options.window_factor = 0.7;
  EXPECT_FALSE(options.Check(&error));
  options = Options9x6();
  options.min_half_window_px = 5;
  options.max_half_window_px = 4;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_FALSE(options.Check(nullptr));
}

TEST(Chessboard, SyntheticBoardWithinATenthOfAPixel) {
  const RenderedBoard board = TiltedBoard();
  for (const bool use_sb : {true, false}) {
    ChessboardOptions options = Options9x6();
    options.use_sb = use_sb;
    // Its two failing classic calls cost ~1 s on this sharp rendering; the
    // check is tested on left02.
    options.check_larger_board = false;
    const ChessboardDetection detection =
        DetectChessboard(board.image, options);
    ASSERT_TRUE(detection.found) << detection.reason;
    EXPECT_EQ(detection.detector, use_sb ? "sb" : "classic");
    EXPECT_TRUE(detection.reason.empty());
    ASSERT_EQ(detection.corners.size(), board.corners.size());
    const double rms = RmsDistance(detection.corners, board.corners);
    LOG(INFO) << detection.detector << ": RMS " << rms << " px, max "
              << MaxDistance(detection.corners, board.corners) << " px, "
              << DescribeDetection("synthetic", detection);
    EXPECT_LT(rms, kSyntheticRmsTol);
    // Row neighbours ~40 px apart, the closest column neighbours ~43 px.
    EXPECT_NEAR(detection.corner_spacing_px, 39.0, 4.0);
    EXPECT_EQ(detection.refine_half_window_px,
              std::lround(0.3 * detection.corner_spacing_px));
  }
}

TEST(Chessboard, BlurredSyntheticBoardWithinFiveHundredthsOfAPixel) {
  const RenderedBoard board = TiltedBoard(kBlurSigmaPx);
  const ChessboardDetection detection =
      DetectChessboard(board.image, Options9x6());
  ASSERT_TRUE(detection.found) << detection.reason;
  const double rms = RmsDistance(detection.corners, board.corners);
  LOG(INFO) << "blurred: RMS " << rms << " px";
  EXPECT_LT(rms, kBlurredRmsTol);
}

TEST(Chessboard, BgrInputGivesTheSameCorners) {
  const RenderedBoard board = TiltedBoard();
  cv::Mat bgr;
  cv::cvtColor(board.image, bgr, cv::COLOR_GRAY2BGR);
  const ChessboardDetection gray = DetectChessboard(board.image, Options9x6());
  const ChessboardDetection color = DetectChessboard(bgr, Options9x6());
  ASSERT_TRUE(gray.found && color.found);
  EXPECT_LT(MaxDistance(gray.corners, color.corners), 1e-6);
}

TEST(Chessboard, RotatedHalfATurnKeepsTheOrderRule) {
  const RenderedBoard board = TiltedBoard();
  cv::Mat rotated;
  cv::rotate(board.image, rotated, cv::ROTATE_180);
  // Pixel (x, y) goes to (W - 1 - x, H - 1 - y), centres included; the board
  // now starts at what was its last corner.
  const int n = kCols * kRows;
  std::vector<Eigen::Vector2d> expected(n);
  for (int k = 0; k < n; ++k) {
    expected[k] = Eigen::Vector2d(kImageWidth - 1, kImageHeight - 1) -
                  board.corners[n - 1 - k];
  }
  for (const bool use_sb : {true, false}) {
    ChessboardOptions options = Options9x6();
    options.use_sb = use_sb;
    // Its two failing classic calls cost ~1 s on this sharp rendering; the
    // check is tested on left02.
    options.check_larger_board = false;
    const ChessboardDetection upright = DetectChessboard(board.image, options);
    const ChessboardDetection turned = DetectChessboard(rotated, options);
    ASSERT_TRUE(upright.found && turned.found) << turned.reason;
    ExpectOrderRule(upright.corners);
    ExpectOrderRule(turned.corners);
    EXPECT_LT(RmsDistance(turned.corners, expected), kSyntheticRmsTol);
    // The first corner is the top-left one of the grid's four in both images.
    for (const auto* corners : {&upright.corners, &turned.corners}) {
      const auto sum = [&](int k) {
        return (*corners)[k].x() + (*corners)[k].y();
      };
      EXPECT_LT(sum(0), sum(kCols - 1));
      EXPECT_LT(sum(0), sum(n - kCols));
      EXPECT_LT(sum(0), sum(n - 1));
    }
  }
}

TEST(Chessboard, NoBoardIsNotFound) {
  cv::Mat image(kImageHeight, kImageWidth, CV_8U);
  cv::randu(image, cv::Scalar(0), cv::Scalar(256));
  cv::GaussianBlur(image, image, cv::Size(0, 0), 3.0);
  const ChessboardDetection detection = DetectChessboard(image, Options9x6());
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason, "no 9x6 chessboard found");
}

TEST(Chessboard, UnusableImagesGiveAReason) {
  const ChessboardOptions options = Options9x6();
  EXPECT_EQ(DetectChessboard(cv::Mat(), options).reason, "empty image");
  const ChessboardDetection deep =
      DetectChessboard(cv::Mat(48, 64, CV_16U, cv::Scalar(0)), options);
  EXPECT_FALSE(deep.found);
  EXPECT_NE(deep.reason.find("depth"), std::string::npos);
  const ChessboardDetection two =
      DetectChessboard(cv::Mat(48, 64, CV_8UC2, cv::Scalar(0, 0)), options);
  EXPECT_FALSE(two.found);
  EXPECT_NE(two.reason.find("channels"), std::string::npos);
  // Smaller than the board's smallest possible image: OpenCV finds nothing
  // (or throws, which must not leave DetectChessboard).
  const ChessboardDetection tiny =
      DetectChessboard(cv::Mat(2, 2, CV_8U, cv::Scalar(7)), options);
  EXPECT_FALSE(tiny.found);
  EXPECT_FALSE(tiny.reason.empty());
}

// All layouts of one grid that keep its shape normalise to the same order.
void ExpectAllLayoutsAgree(int cols, int rows, double roll_rad) {
  std::vector<Eigen::Vector2d> grid;
  const Eigen::Rotation2Dd roll(roll_rad);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      grid.push_back(Eigen::Vector2d(320, 240) +
                     roll * Eigen::Vector2d(30.0 * c, 28.0 * r));
    }
  }
  std::vector<Eigen::Vector2d> reference = grid;
  NormalizeCornerOrder(cols, rows, &reference);
  for (int transpose = 0; transpose < (cols == rows ? 2 : 1); ++transpose) {
    for (int flip_rows = 0; flip_rows < 2; ++flip_rows) {
      for (int flip_cols = 0; flip_cols < 2; ++flip_cols) {
        std::vector<Eigen::Vector2d> layout(grid.size());
        for (int r = 0; r < rows; ++r) {
          for (int c = 0; c < cols; ++c) {
            int sr = transpose ? c : r;
            int sc = transpose ? r : c;
            if (flip_rows) sr = rows - 1 - sr;
            if (flip_cols) sc = cols - 1 - sc;
            layout[r * cols + c] = grid[sr * cols + sc];
          }
        }
        NormalizeCornerOrder(cols, rows, &layout);
        EXPECT_EQ(RmsDistance(layout, reference), 0.0)
            << cols << "x" << rows << " roll " << roll_rad << " layout "
            << transpose << flip_rows << flip_cols;
      }
    }
  }
}

TEST(NormalizeCornerOrder, AllLayoutsAgree) {
  for (const double roll : {0.0, 0.3, -0.6, 1.4, 2.0, 3.0, -2.5}) {
    ExpectAllLayoutsAgree(9, 6, roll);
    ExpectAllLayoutsAgree(5, 5, roll);
  }
}

TEST(NormalizeCornerOrder, UprightAndPortraitBoards) {
  // Upright: rows run right, the first corner is the top-left one.
  std::vector<Eigen::Vector2d> upright;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c)
      upright.emplace_back(100 + 30 * c, 50 + 30 * r);
  }
  std::vector<Eigen::Vector2d> reversed(upright.rbegin(), upright.rend());
  NormalizeCornerOrder(kCols, kRows, &reversed);
  EXPECT_EQ(RmsDistance(reversed, upright), 0.0);
  // Portrait (a quarter turn clockwise): rows run down, the first corner is the
  // top-right one.
  std::vector<Eigen::Vector2d> portrait;
  for (const Eigen::Vector2d& p : upright)
    portrait.emplace_back(500 - p.y(), p.x());
  std::vector<Eigen::Vector2d> normalized(portrait.rbegin(), portrait.rend());
  NormalizeCornerOrder(kCols, kRows, &normalized);
  EXPECT_EQ(RmsDistance(normalized, portrait), 0.0);
  EXPECT_EQ(normalized[0], Eigen::Vector2d(450, 100));
}

// ---------------------------------------------------------------------------
// The OpenCV sample images (Debian's opencv-doc).

const char kSampleFolder[] = "/usr/share/doc/opencv-doc/examples/data";
constexpr int kNumSamples = 13;  // left01 ... left14, there is no left10

// Loads left*.jpg, or left*.jpg.gz (decompressed in a temporary folder that is
// removed again); an empty image when neither is there.
cv::Mat LoadSample(const std::string& name) {
  const std::filesystem::path plain =
      std::filesystem::path(kSampleFolder) / name;
  if (std::filesystem::exists(plain)) {
    return cv::imread(plain.string(), cv::IMREAD_GRAYSCALE);
  }
  const std::filesystem::path gz = plain.string() + ".gz";
  if (!std::filesystem::exists(gz)) return cv::Mat();
  std::string folder =
      (std::filesystem::temp_directory_path() / "calib_detect_XXXXXX").string();
  if (::mkdtemp(folder.data()) == nullptr) return cv::Mat();
  const std::filesystem::path out = std::filesystem::path(folder) / name;
  const std::string command =
      "gzip -dc '" + gz.string() + "' > '" + out.string() + "'";
  cv::Mat image;
  if (std::system(command.c_str()) == 0) {
    image = cv::imread(out.string(), cv::IMREAD_GRAYSCALE);
  }
  std::filesystem::remove_all(folder);
  return image;
}

// Detects every sample once per binary with the options the tests compare.
class OpenCvSamples : public ::testing::Test {
 protected:
  struct Sample {
    std::string name;
    cv::Mat image;
    ChessboardDetection detection;  // the default pipeline
    ChessboardDetection raw_sb;     // SB without refinement
  };

  static void SetUpTestSuite() {
    samples_ = new std::vector<Sample>;
    ChessboardOptions raw = Options9x6();
    raw.refine = false;
    raw.use_classic = false;
    for (int i = 1; i <= 14; ++i) {
      if (i == 10) continue;
      Sample sample;
      sample.name =
          "left" + std::string(i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
      sample.image = LoadSample(sample.name);
      if (!sample.image.empty()) {
        sample.detection = DetectChessboard(sample.image, Options9x6());
        sample.raw_sb = DetectChessboard(sample.image, raw);
      }
      samples_->push_back(sample);
    }
  }
  static void TearDownTestSuite() {
    delete samples_;
    samples_ = nullptr;
  }

  static const Sample& Find(const std::string& name) {
    for (const Sample& sample : *samples_) {
      if (sample.name == name) return sample;
    }
    LOG(FATAL) << name;
  }

  // cv::calibrateCamera (radtan5) on one detection per sample; the RMS
  // reprojection error (px) over all corners.
  static double CalibrationRms(
      const std::vector<std::vector<Eigen::Vector2d>>& views) {
    std::vector<cv::Point3f> board;
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kCols; ++c)
        board.emplace_back(0.025f * c, 0.025f * r, 0.0f);
    }
    std::vector<std::vector<cv::Point3f>> object_points;
    std::vector<std::vector<cv::Point2f>> image_points;
    for (const auto& view : views) {
      object_points.push_back(board);
      image_points.emplace_back();
      for (const Eigen::Vector2d& p : view) {
        image_points.back().emplace_back(static_cast<float>(p.x()),
                                         static_cast<float>(p.y()));
      }
    }
    cv::Mat camera_matrix, distortion;
    std::vector<cv::Mat> rvecs, tvecs;
    return cv::calibrateCamera(object_points,
                               image_points,
                               cv::Size(640, 480),
                               camera_matrix,
                               distortion,
                               rvecs,
                               tvecs);
  }

  static std::vector<Sample>* samples_;
};

std::vector<OpenCvSamples::Sample>* OpenCvSamples::samples_ = nullptr;

TEST_F(OpenCvSamples, AllThirteenFoundWith54Corners) {
  ASSERT_EQ(samples_->size(), static_cast<size_t>(kNumSamples));
  for (const Sample& sample : *samples_) {
    ASSERT_FALSE(sample.image.empty())
        << sample.name << " not found in " << kSampleFolder
        << " (install opencv-doc)";
    EXPECT_EQ(sample.image.size(), cv::Size(640, 480)) << sample.name;
    EXPECT_TRUE(sample.detection.found)
        << DescribeDetection(sample.name, sample.detection);
    EXPECT_EQ(sample.detection.corners.size(), 54u) << sample.name;
    // SB finds all of them; the classic fallback is not needed here.
    EXPECT_EQ(sample.detection.detector, "sb") << sample.name;
    ExpectOrderRule(sample.detection.corners);
    LOG(INFO) << DescribeDetection(sample.name, sample.detection);
  }
}

TEST_F(OpenCvSamples, OccludedBoardIsNotFound) {
  cv::Mat image = Find("left02.jpg").image.clone();
  // Cover the right half, where about half of the board's corners are.
  image(cv::Rect(320, 0, 320, 480)).setTo(128);
  const ChessboardDetection detection = DetectChessboard(image, Options9x6());
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason, "no 9x6 chessboard found");
  EXPECT_TRUE(detection.corners.empty());
  EXPECT_TRUE(detection.detector.empty());
  EXPECT_EQ(DescribeDetection("left02.jpg", detection),
            "left02.jpg: skipped: no 9x6 chessboard found");
}

TEST_F(OpenCvSamples, WrongBoardSizeIsNotFound) {
  const cv::Mat& image = Find("left02.jpg").image;
  ChessboardOptions options;
  options.cols = 10;  // larger than the board
  options.rows = 7;
  ChessboardDetection detection = DetectChessboard(image, options);
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason, "no 10x7 chessboard found");
  // Smaller than the board: SB finds nothing, the classic detector accepts
  // 8 of the 9 columns, and the larger-grid check rejects them.
  options.cols = 8;
  options.rows = 6;
  detection = DetectChessboard(image, options);
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason,
            "no 8x6 chessboard found: a 9x6 grid fits too (wrong board size?)");
  EXPECT_TRUE(detection.corners.empty());
  // Without the check the partial grid comes through.
  options.check_larger_board = false;
  detection = DetectChessboard(image, options);
  EXPECT_TRUE(detection.found);
  EXPECT_EQ(detection.detector, "classic");
  EXPECT_EQ(detection.corners.size(), 48u);
}

// left02: spacing 21.6 px. Measured: the classic detector refined with the
// adaptive window (half-size 7) lies 0.23 px RMS from the raw SB corners
// (max 1.3 px, at corner 8 where SB itself is off: after calibrating all views
// its residual is 1.1 px against 0.25 px for the refined corner); a fixed
// half-size 11 (23x23 px, wider than a square) lies 1.56 px RMS from SB,
// max 7.5 px: its window takes in edges of the neighbouring squares.
TEST_F(OpenCvSamples, Left02AdaptiveWindowAgreesWithSbAndFixed11DoesNot) {
  const Sample& left02 = Find("left02.jpg");
  ASSERT_TRUE(left02.raw_sb.found) << left02.raw_sb.reason;
  ChessboardOptions adaptive = Options9x6();
  adaptive.use_sb = false;
  adaptive.check_larger_board = false;  // tested above; saves 4 classic calls
  ChessboardOptions fixed = adaptive;
  fixed.min_half_window_px = fixed.max_half_window_px = 11;
  const ChessboardDetection classic_adaptive =
      DetectChessboard(left02.image, adaptive);
  const ChessboardDetection classic_fixed =
      DetectChessboard(left02.image, fixed);
  ASSERT_TRUE(classic_adaptive.found && classic_fixed.found);
  EXPECT_EQ(classic_adaptive.detector, "classic");
  EXPECT_EQ(classic_fixed.refine_half_window_px, 11);
  EXPECT_LE(classic_adaptive.refine_half_window_px, 8);

  const double adaptive_rms =
      RmsDistance(classic_adaptive.corners, left02.raw_sb.corners);
  const double adaptive_max =
      MaxDistance(classic_adaptive.corners, left02.raw_sb.corners);
  const double fixed_rms =
      RmsDistance(classic_fixed.corners, left02.raw_sb.corners);
  const double fixed_max =
      MaxDistance(classic_fixed.corners, left02.raw_sb.corners);
  LOG(INFO) << "left02 vs raw SB: adaptive (half-size "
            << classic_adaptive.refine_half_window_px << ") RMS "
            << adaptive_rms << " max " << adaptive_max << "; fixed 11 RMS "
            << fixed_rms << " max " << fixed_max << " px";
  EXPECT_LT(adaptive_rms, 0.3);
  EXPECT_GT(fixed_rms, 1.0);
  EXPECT_GT(fixed_max, 5.0);
  // The default pipeline (SB, then the adaptive window) lands on the same
  // points as classic + adaptive window.
  EXPECT_LT(RmsDistance(left02.detection.corners, classic_adaptive.corners),
            0.05);
}

// Independent of which detector is "right": corners that calibrate to a lower
// reprojection error are more accurate. Measured (radtan5, 13 views): default
// pipeline 0.179 px, raw SB 0.258 px, classic + fixed half-size 11 0.41 px.
TEST_F(OpenCvSamples, RefinedCornersCalibrateBetterThanRawSb) {
  std::vector<std::vector<Eigen::Vector2d>> refined, raw;
  for (const Sample& sample : *samples_) {
    ASSERT_TRUE(sample.detection.found && sample.raw_sb.found) << sample.name;
    refined.push_back(sample.detection.corners);
    raw.push_back(sample.raw_sb.corners);
  }
  const double refined_rms = CalibrationRms(refined);
  const double raw_rms = CalibrationRms(raw);
  LOG(INFO) << "calibrateCamera RMS: refined " << refined_rms << " px, raw SB "
            << raw_rms << " px";
  EXPECT_LT(refined_rms, 0.2);
  EXPECT_LT(refined_rms, 0.8 * raw_rms);
}

}  // namespace
}  // namespace calib
