// ImageStationsFromImages on chessboard images rendered at known hand-eye
// stations (core/synthetic), and its failures.
#include "problems/handeye/handeye_images.h"

#include "core/detect/board.h"
#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/robot_motions.h"
#include "tests/testing/temp_dir.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

namespace fs = std::filesystem;

constexpr int kCols = 9;
constexpr int kRows = 6;
constexpr double kSquareM = 0.025;
constexpr int kNumStations = 6;
// PnP of one board's rendered corners (detection errors of a few 0.1 px, the
// board 0.4-0.8 m away): a few 0.1 deg and ~1 mm here; a wrong corner
// order is off by ~180 deg and the board's size (0.24 m).
constexpr double kRotationTolRad = 1.0 * M_PI / 180.0;
constexpr double kTranslationTolM = 0.005;
// RMS per axis of the corners' reprojection through the chosen pose: the
// detection error (the app test's corner sigma is 0.02-0.5 px); corners of
// the other order would be tens of pixels off.
constexpr double kReprojectionRmsPx = 0.5;

CameraSpec Camera() {
  return {CameraModelType::kPinhole, {520.0, 520.0, 319.5, 239.5}, {640, 480}};
}

BoardSpec Board() {
  BoardSpec board;
  std::string error;
  EXPECT_TRUE(ParseBoardSpec("chessboard:9x6:0.025", &board, &error)) << error;
  return board;
}

// target_from_flipped: the half turn about the board centre's normal that
// reverses the corner order.
Rigid3 HalfTurn() {
  return Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d((kCols - 1) * kSquareM, (kRows - 1) * kSquareM, 0.0));
}

class ImageStationsTest : public calib::testing::TempDirTest {
 protected:
  // Noise-free eye-in-hand stations whose board is in view, each rendered to
  // folder_/station_k.png.
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    RobotMotionOptions options;
    options.num_stations = kNumStations;
    options.camera_rotation_sigma_deg = 0.0;
    options.camera_translation_sigma_m = 0.0;
    options.camera = Camera();
    options.board = PlanarBoard{kCols, kRows, kSquareM};
    std::mt19937_64 rng(11);
    std::string error;
    const auto motions = SynthesizeRobotMotions(options, &rng, &error);
    ASSERT_TRUE(motions.has_value()) << error;
    motions_ = *motions;
    BoardImageOptions image_options;
    image_options.board = PlanarBoard{kCols, kRows, kSquareM};
    image_options.supersampling = 1;
    const CameraSpec camera = Camera();
    const BoardRenderer renderer(
        camera.type, camera.params, camera.image_size, image_options);
    for (int k = 0; k < kNumStations; ++k) {
      const fs::path path = folder_ / ("station_" + std::to_string(k) + ".png");
      ASSERT_TRUE(cv::imwrite(
          path.string(),
          renderer.Render(motions_.true_camera_from_target[k], nullptr)));
      paths_.push_back(path.string());
    }
    robot_ = motions_.measured;
    robot_.camera_from_target.clear();
    robot_.path = "robot_poses.txt";
  }
  // A uniform grey image at folder_/name (no board in it).
  std::string Blank(const std::string& name, int cols = 640, int rows = 480) {
    const fs::path path = folder_ / name;
    EXPECT_TRUE(cv::imwrite(path.string(), cv::Mat(rows, cols, CV_8UC1, 128)));
    return path.string();
  }
  // robot_ with its first n stations, for n images.
  StationPoses Robot(int n) const {
    StationPoses robot = robot_;
    robot.base_from_gripper.resize(n);
    robot.line_numbers.resize(n);
    robot.labels.resize(n);
    return robot;
  }

  RobotMotions motions_;
  std::vector<std::string> paths_;
  StationPoses robot_;
};

TEST_F(ImageStationsTest, RenderedStationsGiveTheTruePosesInOneFrame) {
  const ImageStations stations = ImageStationsFromImages(
      paths_, Board(), Camera(), robot_, ImageStationsOptions());
  ASSERT_TRUE(stations.ok()) << stations.message;
  EXPECT_EQ(stations.message, "");
  EXPECT_EQ(stations.num_images, kNumStations);
  EXPECT_TRUE(stations.skipped.empty());
  ASSERT_EQ(stations.poses.size(), kNumStations);
  ASSERT_EQ(stations.poses.camera_from_target.size(),
            static_cast<size_t>(kNumStations));
  ASSERT_EQ(stations.corners.size(), static_cast<size_t>(kNumStations));
  EXPECT_EQ(stations.poses.path, "robot_poses.txt");
  // The target frame is the truth's or the half-turned one, the same for
  // every station (the robot's motion decides the order).
  const Rigid3 flipped_0 = motions_.true_camera_from_target[0] * HalfTurn();
  const bool flipped =
      RotationAngleBetween(stations.poses.camera_from_target[0].rotation,
                           flipped_0.rotation) < kRotationTolRad;
  for (int k = 0; k < kNumStations; ++k) {
    SCOPED_TRACE("station " + std::to_string(k));
    EXPECT_EQ(stations.poses.labels[k],
              "station_" + std::to_string(k) + ".png");
    EXPECT_EQ(stations.poses.line_numbers[k], robot_.line_numbers[k]);
    EXPECT_TRUE(stations.poses.base_from_gripper[k].rotation.isApprox(
        robot_.base_from_gripper[k].rotation));
    const Rigid3 truth = flipped
                             ? motions_.true_camera_from_target[k] * HalfTurn()
                             : motions_.true_camera_from_target[k];
    const Rigid3& pose = stations.poses.camera_from_target[k];
    EXPECT_LT(RotationAngleBetween(pose.rotation, truth.rotation),
              kRotationTolRad);
    EXPECT_LT((pose.translation - truth.translation).norm(), kTranslationTolM);
    // The corners are those of the chosen order: they reproject through the
    // pose to their pixels within the detection error.
    ASSERT_EQ(stations.corners[k].pixels.size(),
              static_cast<size_t>(kCols * kRows));
    double sum_squares = 0.0;
    for (size_t j = 0; j < stations.corners[k].pixels.size(); ++j) {
      Eigen::Vector2d pixel;
      ASSERT_TRUE(Project(Camera().type,
                          Camera().params.data(),
                          pose * stations.corners[k].p_in_target[j],
                          &pixel));
      sum_squares += (pixel - stations.corners[k].pixels[j]).squaredNorm();
    }
    EXPECT_LT(
        std::sqrt(sum_squares / (2.0 * stations.corners[k].pixels.size())),
        kReprojectionRmsPx);
  }
}

TEST_F(ImageStationsTest, UnreadableImageFails) {
  std::vector<std::string> paths = paths_;
  paths[1] = (folder_ / "missing.png").string();
  const ImageStations stations = ImageStationsFromImages(
      paths, Board(), Camera(), robot_, ImageStationsOptions());
  EXPECT_EQ(stations.failure, ImageStationsFailure::kUnreadableImage);
  EXPECT_EQ(stations.failed_image, paths[1]);
  EXPECT_EQ(stations.message,
            paths[1] + ": cannot read the image: No such file or directory");
}

TEST_F(ImageStationsTest, ImageOfAnotherSizeFails) {
  std::vector<std::string> paths = paths_;
  paths[2] = Blank("small.png", 320, 240);
  const ImageStations stations = ImageStationsFromImages(
      paths, Board(), Camera(), robot_, ImageStationsOptions());
  EXPECT_EQ(stations.failure, ImageStationsFailure::kImageSizeMismatch);
  EXPECT_EQ(stations.failed_image, paths[2]);
  EXPECT_EQ(stations.failed_image_size, Eigen::Vector2i(320, 240));
  EXPECT_EQ(stations.message,
            paths[2] + ": image is 320x240 but the intrinsics are for 640x480");
  // Without an image size in the camera any size is taken (here: skipped,
  // no board in it).
  CameraSpec camera = Camera();
  camera.image_size = Eigen::Vector2i::Zero();
  const ImageStations any_size = ImageStationsFromImages(
      paths, Board(), camera, robot_, ImageStationsOptions());
  EXPECT_TRUE(any_size.ok()) << any_size.message;
  EXPECT_EQ(any_size.poses.size(), kNumStations - 1);
  ASSERT_EQ(any_size.skipped.size(), 1u);
  EXPECT_EQ(any_size.skipped[0].rfind("small.png: ", 0), 0u)
      << any_size.skipped[0];
}

TEST_F(ImageStationsTest, NoBoardInTheFirstImagesStopsEarly) {
  // 3 blank images first, then the boards: stopped after the third.
  std::vector<std::string> paths = {
      Blank("a.png"), Blank("b.png"), Blank("c.png")};
  paths.insert(paths.end(), paths_.begin(), paths_.begin() + 2);
  const ImageStations stations = ImageStationsFromImages(
      paths, Board(), Camera(), Robot(5), ImageStationsOptions());
  EXPECT_EQ(stations.failure, ImageStationsFailure::kBoardNotInFirstImages);
  ASSERT_EQ(stations.skipped.size(), 3u);
  EXPECT_EQ(stations.message,
            "the board was found in none of the first 3 of 5 images (first: " +
                stations.skipped[0] + ")");
  EXPECT_EQ(stations.skipped[0].rfind("a.png: ", 0), 0u) << stations.skipped[0];
}

TEST_F(ImageStationsTest, TooFewBoardsFail) {
  // One blank image and 2 boards: 3 images (no early stop), 2 stations.
  std::vector<std::string> paths = {Blank("a.png"), paths_[0], paths_[1]};
  const ImageStations stations = ImageStationsFromImages(
      paths, Board(), Camera(), Robot(3), ImageStationsOptions());
  EXPECT_EQ(stations.failure, ImageStationsFailure::kTooFewStations);
  ASSERT_EQ(stations.skipped.size(), 1u);
  EXPECT_EQ(stations.message,
            "the board was found in 2 of 3 images; need at least 3 stations "
            "(first: " +
                stations.skipped[0] + ")");
  // With min_stations = 2 the same images are enough.
  ImageStationsOptions options;
  options.min_stations = 2;
  EXPECT_TRUE(
      ImageStationsFromImages(paths, Board(), Camera(), Robot(3), options)
          .ok());
}

}  // namespace
}  // namespace calib::handeye
