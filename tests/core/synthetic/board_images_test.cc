#include "core/synthetic/board_images.h"

#include "core/camera/camera_model.h"
#include "core/detect/chessboard.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

const Eigen::Vector2i kImageSize(640, 480);

// The default camera of calib_synth: 640x480, moderate barrel distortion.
std::vector<double> Radtan5Params() {
  return {520.0, 520.0, 319.5, 239.5, -0.25, 0.08, 0.0, 0.0, 0.0};
}
// A wide-angle lens (about 100 deg across the diagonal).
std::vector<double> KannalaBrandt4Params() {
  return {360.0, 360.0, 319.5, 239.5, -0.02, 0.01, -0.005, 0.001};
}

// Float storage of the rays: relative round-off of a float, with room for
// the components of a unit-ish vector.
constexpr double kRayFloatTol = 1e-6;

TEST(BoardRenderer, SubsamplesTileThePixelAroundItsCentre) {
  // Pixel (0, 0) is centred on (0, 0); one subsample sits at the centre.
  EXPECT_EQ(BoardRenderer::SubsamplePosition(7, 3, 0, 0, 1),
            Eigen::Vector2d(7.0, 3.0));
  // 2x2: cells of 0.5 px, sheared by a quarter cell.
  EXPECT_EQ(BoardRenderer::SubsamplePosition(0, 0, 0, 0, 2),
            Eigen::Vector2d(-0.375, -0.375));
  EXPECT_EQ(BoardRenderer::SubsamplePosition(0, 0, 1, 1, 2),
            Eigen::Vector2d(0.375, 0.375));
  // i is along x, j along y.
  EXPECT_EQ(BoardRenderer::SubsamplePosition(7, 3, 3, 0, 4),
            Eigen::Vector2d(7.28125, 2.71875));
  for (const int n : {1, 2, 3, 4, 5, 8}) {
    std::vector<double> xs, ys;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d p =
            BoardRenderer::SubsamplePosition(10, 20, i, j, n);
        EXPECT_GT(p.x(), 9.5);
        EXPECT_LT(p.x(), 10.5);
        EXPECT_GT(p.y(), 19.5);
        EXPECT_LT(p.y(), 20.5);
        xs.push_back(p.x());
        ys.push_back(p.y());
        mean += p / (n * n);
      }
    }
    EXPECT_LT((mean - Eigen::Vector2d(10, 20)).norm(), 1e-12) << n;
    // n^2 distinct positions along each axis, evenly spaced by 1/n^2.
    std::sort(xs.begin(), xs.end());
    std::sort(ys.begin(), ys.end());
    for (int k = 1; k < n * n; ++k) {
      EXPECT_NEAR(xs[k] - xs[k - 1], 1.0 / (n * n), 1e-12);
      EXPECT_NEAR(ys[k] - ys[k - 1], 1.0 / (n * n), 1e-12);
    }
  }
}

TEST(BoardRenderer, PrecomputedRaysEqualPerPixelUnproject) {
  for (const auto& [type, params] :
       {std::make_pair(CameraModelType::kRadtan5, Radtan5Params()),
        std::make_pair(CameraModelType::kKannalaBrandt4,
                       KannalaBrandt4Params())}) {
    SCOPED_TRACE(CameraModelName(type));
    BoardImageOptions options;
    options.supersampling = 3;
    const BoardRenderer renderer(type, params, kImageSize, options);
    int checked = 0;
    // Every 7th pixel keeps the test fast and still hits all image regions
    // and every subsample index.
    for (int v = 0; v < kImageSize.y(); v += 7) {
      for (int u = 0; u < kImageSize.x(); u += 7) {
        for (int j = 0; j < 3; ++j) {
          for (int i = 0; i < 3; ++i) {
            Eigen::Vector3d expected;
            const bool ok =
                Unproject(type,
                          params.data(),
                          BoardRenderer::SubsamplePosition(u, v, i, j, 3),
                          &expected);
            const std::optional<Eigen::Vector3d> ray =
                renderer.SubsampleRay(u, v, i, j);
            ASSERT_EQ(ray.has_value(), ok) << u << " " << v;
            if (!ok) continue;
            EXPECT_LT((*ray - expected).norm(), kRayFloatTol * expected.norm())
                << u << " " << v << " " << i << " " << j;
            ++checked;
          }
        }
      }
    }
    EXPECT_GT(checked, 50000);
  }
}

TEST(BoardRenderer, PixelValuesFollowThePixelCentreConvention) {
  // A pinhole camera and a fronto-parallel board whose inner corner (0, 0)
  // projects exactly onto the centre of pixel (100, 80).
  const std::vector<double> params = {500.0, 500.0, 319.5, 239.5};
  BoardImageOptions options;
  options.supersampling = 4;
  const BoardRenderer renderer(
      CameraModelType::kPinhole, params, kImageSize, options);
  const double depth = 1.0;
  const Rigid3 camera_from_board(
      Eigen::Quaterniond::Identity(),
      Eigen::Vector3d((100.0 - 319.5) / 500.0 * depth,
                      (80.0 - 239.5) / 500.0 * depth,
                      depth));
  // 0.025 m at 1 m and 500 px: a square is 12.5 px.
  const double black = options.black_level;
  const double white = options.white_level;
  // The four squares around the corner each cover a quarter of the pixel.
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 100, 80),
                   (black + white) / 2.0);
  // Square (1, 1) of the (cols+1) x (rows+1) board, right-down of the corner,
  // is black like the top-left outer square; its neighbours are white.
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 106, 86), black);
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 94, 86), white);
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 106, 74), white);
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 94, 74), black);
  // The outer squares end at 87.5 px left of the corner... the margin (one
  // square, 12.5 px) is white, then the background.
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 100 - 19, 86),
                   white);
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 100 - 30, 86),
                   options.background_level);
  // The corner pixel lies on the vertical edge: pixel 99 is half-covered by
  // the edge at u = 99.5... no: the edge is at u = 100 (the corner), so
  // pixel (100, 86) straddles black (right) and white (left) equally.
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 100, 86),
                   (black + white) / 2.0);
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 101, 86), black);
  EXPECT_DOUBLE_EQ(renderer.RenderPixel(camera_from_board, 99, 86), white);

  std::vector<Eigen::Vector2d> corners;
  ASSERT_TRUE(ProjectBoardCorners(CameraModelType::kPinhole,
                                  params,
                                  options.board,
                                  camera_from_board,
                                  &corners));
  ASSERT_EQ(corners.size(), 54u);
  EXPECT_LT((corners[0] - Eigen::Vector2d(100.0, 80.0)).norm(), 1e-9);
  EXPECT_LT((corners[1] - Eigen::Vector2d(112.5, 80.0)).norm(), 1e-9);
  EXPECT_LT((corners[9] - Eigen::Vector2d(100.0, 92.5)).norm(), 1e-9);
}

struct AccuracyStats {
  double rms_px = 0.0;
  double max_px = 0.0;
  int num_detected_views = 0;
  double render_ms = 0.0;
};

// Renders `num_views` random poses noise-free with blur 0.5 px, detects the
// board and compares the detected corners with the projected truth.
AccuracyStats MeasureDetectionAccuracy(CameraModelType type,
                                       const std::vector<double>& params,
                                       int num_views) {
  BoardImageOptions options;
  options.blur_sigma_px = 0.5;
  options.noise_sigma = 0.0;
  const BoardRenderer renderer(type, params, kImageSize, options);
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = num_views;
  const std::optional<std::vector<Rigid3>> poses = RandomBoardPoses(
      type, params, kImageSize, options.board, pose_options, &Random());
  CHECK(poses.has_value());

  ChessboardOptions detect_options;
  detect_options.cols = options.board.cols;
  detect_options.rows = options.board.rows;
  AccuracyStats stats;
  double sum_squared = 0.0;
  int count = 0;
  double render_seconds = 0.0;
  for (const Rigid3& pose : *poses) {
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat image = renderer.Render(pose, nullptr);
    render_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    const ChessboardDetection detection =
        DetectChessboard(image, detect_options);
    if (!detection.found) continue;
    ++stats.num_detected_views;
    std::vector<Eigen::Vector2d> truth;
    CHECK(ProjectBoardCorners(type, params, options.board, pose, &truth));
    for (size_t k = 0; k < truth.size(); ++k) {
      const double error = (detection.corners[k] - truth[k]).norm();
      sum_squared += error * error;
      stats.max_px = std::max(stats.max_px, error);
      ++count;
    }
  }
  stats.rms_px = count > 0 ? std::sqrt(sum_squared / count) : 0.0;
  stats.render_ms = 1000.0 * render_seconds / poses->size();
  return stats;
}

// The error of the detector (SB + cornerSubPix) on noise-free images (4x4
// supersampling, blur 0.5 px) against the projected truth. Measured over the
// 10 random views here (tilts up to 45 deg, corner spacing 13-40 px): RMS
// 0.048 px, max 0.12 px (radtan5); RMS 0.057 px, max 0.21 px
// (kannala_brandt4). The renderer is not what limits it: at 8x8
// supersampling the max drops only to ~0.1 px (RMS 0.03-0.06 px), and a
// distortion-free fronto-parallel board shows the same RMS, so the floor is
// cornerSubPix's own bias on an 8-bit image with sharp edges (blur 1 px
// lowers it to RMS ~0.035 px). A wrong pixel convention would show 0.5 px.
// The bounds leave ~1.5x room on the measured values; RMS < 0.1 px is what
// the intrinsics tests rely on.
constexpr double kMaxCornerErrorPx = 0.3;
constexpr double kRmsCornerErrorPx = 0.08;

TEST(BoardRenderer, DetectedCornersMatchTheTruthRadtan5) {
  const AccuracyStats stats =
      MeasureDetectionAccuracy(CameraModelType::kRadtan5, Radtan5Params(), 10);
  LOG(INFO) << "radtan5: " << stats.num_detected_views
            << "/10 views detected, corner error RMS " << stats.rms_px
            << " px, max " << stats.max_px << " px, render " << stats.render_ms
            << " ms per image";
  EXPECT_EQ(stats.num_detected_views, 10);
  EXPECT_LT(stats.max_px, kMaxCornerErrorPx);
  EXPECT_LT(stats.rms_px, kRmsCornerErrorPx);
}

TEST(BoardRenderer, DetectedCornersMatchTheTruthKannalaBrandt4) {
  const AccuracyStats stats = MeasureDetectionAccuracy(
      CameraModelType::kKannalaBrandt4, KannalaBrandt4Params(), 10);
  LOG(INFO) << "kannala_brandt4: " << stats.num_detected_views
            << "/10 views detected, corner error RMS " << stats.rms_px
            << " px, max " << stats.max_px << " px, render " << stats.render_ms
            << " ms per image";
  EXPECT_EQ(stats.num_detected_views, 10);
  EXPECT_LT(stats.max_px, kMaxCornerErrorPx);
  EXPECT_LT(stats.rms_px, kRmsCornerErrorPx);
}

TEST(RandomBoardPoses, KeepTheBoardInViewAndCoverTheImage) {
  const std::vector<double> params = Radtan5Params();
  const PlanarBoard board = BoardImageOptions().board;
  RandomBoardPoseOptions options;
  options.num_poses = 20;
  const std::optional<std::vector<Rigid3>> poses = RandomBoardPoses(
      CameraModelType::kRadtan5, params, kImageSize, board, options, &Random());
  ASSERT_TRUE(poses.has_value());
  ASSERT_EQ(poses->size(), 20u);
  // Distances from each frame corner and from the centre to the nearest
  // corner of any view.
  const std::vector<Eigen::Vector2d> targets = {
      {0, 0}, {639, 0}, {639, 479}, {0, 479}, {319.5, 239.5}};
  std::vector<double> nearest(targets.size(), 1e9);
  double max_tilt_deg = 0.0;
  for (const Rigid3& pose : *poses) {
    std::vector<Eigen::Vector2d> corners;
    ASSERT_TRUE(ProjectBoardCorners(
        CameraModelType::kRadtan5, params, board, pose, &corners));
    for (const Eigen::Vector2d& c : corners) {
      EXPECT_GE(c.x(), options.border_margin_px);
      EXPECT_GE(c.y(), options.border_margin_px);
      EXPECT_LE(c.x(), 639 - options.border_margin_px);
      EXPECT_LE(c.y(), 479 - options.border_margin_px);
      for (size_t t = 0; t < targets.size(); ++t) {
        nearest[t] = std::min(nearest[t], (c - targets[t]).norm());
      }
    }
    const Eigen::Vector3d normal = pose.rotation * Eigen::Vector3d::UnitZ();
    const double tilt_deg = std::acos(normal.z()) * 180.0 / M_PI;
    EXPECT_LE(tilt_deg, options.max_tilt_deg + 1e-9);
    max_tilt_deg = std::max(max_tilt_deg, tilt_deg);
  }
  // A corner within 20 % of the image diagonal (160 px) of each frame corner
  // (the nearest possible is ~60 px: the 15 px margin plus an outer square
  // along both axes; measured 60-125 px): the set reaches into the corners.
  for (size_t t = 0; t < 4; ++t) EXPECT_LT(nearest[t], 160.0) << t;
  EXPECT_LT(nearest[4], 20.0);
  // Tilts are spread up to the maximum.
  EXPECT_GT(max_tilt_deg, 25.0);
}

TEST(RandomBoardPoses, FailsWhenTheBoardCannotFit) {
  RandomBoardPoseOptions options;
  options.num_poses = 3;
  options.border_margin_px = 300.0;  // more than half the image height
  options.max_attempts_per_pose = 20;
  EXPECT_FALSE(RandomBoardPoses(CameraModelType::kRadtan5,
                                Radtan5Params(),
                                kImageSize,
                                BoardImageOptions().board,
                                options,
                                &Random())
                   .has_value());
}

TEST(BoardRenderer, DeterministicForAFixedSeed) {
  BoardImageOptions options;
  options.noise_sigma = 2.0;
  options.supersampling = 2;
  const BoardRenderer renderer(
      CameraModelType::kRadtan5, Radtan5Params(), kImageSize, options);
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = 3;
  std::vector<cv::Mat> images[2];
  std::vector<Rigid3> poses[2];
  for (int run = 0; run < 2; ++run) {
    std::mt19937_64 rng(42);
    poses[run] = *RandomBoardPoses(CameraModelType::kRadtan5,
                                   Radtan5Params(),
                                   kImageSize,
                                   options.board,
                                   pose_options,
                                   &rng);
    for (const Rigid3& pose : poses[run]) {
      images[run].push_back(renderer.Render(pose, &rng));
    }
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(poses[0][k].rotation.coeffs(), poses[1][k].rotation.coeffs());
    EXPECT_EQ(poses[0][k].translation, poses[1][k].translation);
    EXPECT_EQ(cv::norm(images[0][k], images[1][k], cv::NORM_INF), 0.0);
  }
  // Another seed gives other poses.
  std::mt19937_64 other(43);
  const std::vector<Rigid3> other_poses =
      *RandomBoardPoses(CameraModelType::kRadtan5,
                        Radtan5Params(),
                        kImageSize,
                        options.board,
                        pose_options,
                        &other);
  EXPECT_NE(other_poses[0].translation, poses[0][0].translation);
}

TEST(BoardRenderer, NoiseHasTheRequestedSigma) {
  BoardImageOptions options;
  options.supersampling = 1;
  options.blur_sigma_px = 0.0;
  options.noise_sigma = 3.0;
  const BoardRenderer renderer(
      CameraModelType::kPinhole, {500, 500, 319.5, 239.5}, kImageSize, options);
  // The board far behind the camera: every pixel shows the background (128),
  // far from the clipping at 0 and 255.
  const Rigid3 behind(Eigen::Quaterniond::Identity(),
                      Eigen::Vector3d(0.0, 0.0, -1.0));
  const cv::Mat image = renderer.Render(behind, &Random());
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  // 307200 pixels: the sample sigma is within 1 % of sigma (3 standard
  // errors); rounding to integers adds 1/12 to the variance.
  const double expected = std::sqrt(9.0 + 1.0 / 12.0);
  EXPECT_NEAR(stddev[0], expected, 0.03 * expected);
  EXPECT_NEAR(mean[0], 128.0, 0.05);
}

TEST(BoardImageOptions, CheckNamesTheProblem) {
  BoardImageOptions options;
  std::string error;
  EXPECT_TRUE(options.Check(&error));
  options.supersampling = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_EQ(error, "supersampling must be in [1, 16]");
  options = BoardImageOptions();
  options.board.square_m = -1.0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_EQ(error, "board.square_m must be positive");
}

TEST(InterpolatePose, EndsAndMiddle) {
  const Rigid3 a(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1));
  const Rigid3 b(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(0.2, 0, 1));
  EXPECT_LT(
      RotationAngleBetween(InterpolatePose(a, b, 0.0).rotation, a.rotation),
      1e-12);
  EXPECT_LT(
      RotationAngleBetween(InterpolatePose(a, b, 1.0).rotation, b.rotation),
      1e-12);
  const Rigid3 middle = InterpolatePose(a, b, 0.5);
  EXPECT_NEAR(RotationAngleBetween(middle.rotation, a.rotation), 0.2, 1e-12);
  EXPECT_LT((middle.translation - Eigen::Vector3d(0.1, 0, 1)).norm(), 1e-12);
}

}  // namespace
}  // namespace calib
