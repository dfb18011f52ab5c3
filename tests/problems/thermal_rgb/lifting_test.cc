// Depth lifting of RGB corners against a synthetic depth image of a known
// board plane.
#include "problems/thermal_rgb/lifting.h"

#include "core/geometry/rigid3.h"
#include "tests/testing/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace calib::thermal_rgb {
namespace {

using testing::Random;

constexpr int kCols = 6;
constexpr int kRows = 5;
constexpr double kSquareM = 0.0205;

CameraSpec RgbCamera() {
  return {CameraModelType::kPinhole,
          {612.7, 612.7, 323.8, 238.4},
          Eigen::Vector2i(640, 480)};
}

struct PlaneScene {
  Rigid3 rgb_from_board;
  std::vector<Eigen::Vector3d> points;  // true corners in the RGB frame
  std::vector<Eigen::Vector2d> pixels;  // their RGB pixels
  cv::Mat depth;                        // CV_16UC1, mm
};

// A board 0.3 m away, tilted 20 deg about x and 10 about y; depth = z of the
// board plane at every pixel (the board plane extends over the whole image),
// plus Gaussian noise of `noise_m`, quantised to 1 mm.
PlaneScene MakePlaneScene(double noise_m) {
  PlaneScene scene;
  const Eigen::Quaterniond rotation =
      QuaternionFromRotationVector(Eigen::Vector3d(0.35, 0.17, 0.05));
  const Eigen::Vector3d centre(
      0.5 * (kCols - 1) * kSquareM, 0.5 * (kRows - 1) * kSquareM, 0.0);
  scene.rgb_from_board =
      Rigid3(rotation, Eigen::Vector3d(0.01, -0.005, 0.3) - rotation * centre);
  const CameraSpec rgb = RgbCamera();
  for (int i = 0; i < kCols * kRows; ++i) {
    const Eigen::Vector3d p =
        scene.rgb_from_board *
        Eigen::Vector3d((i % kCols) * kSquareM, (i / kCols) * kSquareM, 0.0);
    Eigen::Vector2d pixel;
    EXPECT_TRUE(Project(rgb.type, rgb.params.data(), p, &pixel));
    scene.points.push_back(p);
    scene.pixels.push_back(pixel);
  }
  const Eigen::Vector3d normal = rotation * Eigen::Vector3d::UnitZ();
  const double offset = -normal.dot(scene.rgb_from_board.translation);
  std::normal_distribution<double> normal_noise(0.0, 1.0);
  scene.depth = cv::Mat(480, 640, CV_16UC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray((u - 323.8) / 612.7, (v - 238.4) / 612.7, 1.0);
      const double z =
          -offset / normal.dot(ray) + noise_m * normal_noise(Random());
      scene.depth.at<uint16_t>(v, u) =
          static_cast<uint16_t>(std::lround(z * 1000.0));
    }
  }
  return scene;
}

void ZeroDisc(const Eigen::Vector2d& centre, int radius, cv::Mat* depth) {
  for (int v = -radius; v <= radius; ++v) {
    for (int u = -radius; u <= radius; ++u) {
      if (u * u + v * v > radius * radius) continue;
      const int x = static_cast<int>(std::lround(centre.x())) + u;
      const int y = static_cast<int>(std::lround(centre.y())) + v;
      if (x >= 0 && y >= 0 && x < depth->cols && y < depth->rows) {
        depth->at<uint16_t>(y, x) = 0;
      }
    }
  }
}

TEST(LiftCorners, PlaneRecoversTheCornersThroughQuantisationAndNoise) {
  PlaneScene scene = MakePlaneScene(0.002);
  LiftOptions options;
  const LiftResult result = LiftCorners(
      RgbCamera(), scene.depth, kCols, kRows, scene.pixels, options);
  ASSERT_TRUE(result.failure.empty()) << result.failure;
  ASSERT_TRUE(result.plane.has_value());
  EXPECT_EQ(result.num_dropped, 0);
  // Thousands of pixels average the 2 mm noise and the 1 mm steps down to a
  // fraction of a millimetre per corner.
  for (size_t i = 0; i < scene.points.size(); ++i) {
    ASSERT_TRUE(result.p_in_rgb[i].has_value());
    EXPECT_LT((*result.p_in_rgb[i] - scene.points[i]).norm(), 3e-4) << i;
  }
  const Eigen::Vector3d normal =
      scene.rgb_from_board.rotation * Eigen::Vector3d::UnitZ();
  EXPECT_GT(std::abs(result.plane->normal.dot(normal)), 0.9999);
  EXPECT_GT(result.plane->offset_m, 0.0);
  EXPECT_NEAR(result.plane->rms_m, std::sqrt(0.002 * 0.002 + 1e-6 / 12), 5e-4);
}

TEST(LiftCorners, PlaneLiftsCornersOnDepthHolesAndIgnoresGlare) {
  PlaneScene scene = MakePlaneScene(0.001);
  ZeroDisc(scene.pixels[26], 12, &scene.depth);
  ZeroDisc(scene.pixels[27], 12, &scene.depth);
  // Glare: a patch of depth 50 mm too near on the board.
  for (int v = 0; v < 20; ++v) {
    for (int u = 0; u < 20; ++u) {
      const int x = static_cast<int>(scene.pixels[8].x()) + u;
      const int y = static_cast<int>(scene.pixels[8].y()) + v;
      scene.depth.at<uint16_t>(y, x) -= 50;
    }
  }
  const LiftResult result = LiftCorners(
      RgbCamera(), scene.depth, kCols, kRows, scene.pixels, LiftOptions());
  ASSERT_TRUE(result.failure.empty()) << result.failure;
  EXPECT_EQ(result.num_dropped, 0);
  for (size_t i = 0; i < scene.points.size(); ++i) {
    EXPECT_LT((*result.p_in_rgb[i] - scene.points[i]).norm(), 3e-4) << i;
  }
  EXPECT_LT(result.plane->num_inliers, result.plane->num_pixels);
}

TEST(LiftCorners, WindowFillsHolesFromTheWindowAndDropsEmptyWindows) {
  PlaneScene scene = MakePlaneScene(0.0);
  ZeroDisc(scene.pixels[0], 2, &scene.depth);    // the 7x7 window sees depth
  ZeroDisc(scene.pixels[29], 10, &scene.depth);  // it does not
  LiftOptions options;
  options.method = LiftMethod::kWindow;
  options.kernel_size = 7;
  const LiftResult result = LiftCorners(
      RgbCamera(), scene.depth, kCols, kRows, scene.pixels, options);
  EXPECT_EQ(result.num_filled, 1);
  EXPECT_EQ(result.num_dropped, 1);
  EXPECT_FALSE(result.p_in_rgb[29].has_value());
  ASSERT_TRUE(result.p_in_rgb[0].has_value());
  // The window takes the nearest pixel's depth: within the 1 mm quantisation
  // plus the depth change over a few pixels of a tilted board.
  for (size_t i = 0; i + 1 < scene.points.size(); ++i) {
    EXPECT_LT(std::abs(result.p_in_rgb[i]->z() - scene.points[i].z()), 2.5e-3)
        << i;
  }
}

TEST(LiftCorners, AllZeroDepthAtTheBoardIsAFailureWithAReason) {
  PlaneScene scene = MakePlaneScene(0.0);
  scene.depth.setTo(0);
  for (LiftMethod method : {LiftMethod::kPlane, LiftMethod::kWindow}) {
    LiftOptions options;
    options.method = method;
    const LiftResult result = LiftCorners(
        RgbCamera(), scene.depth, kCols, kRows, scene.pixels, options);
    EXPECT_EQ(result.num_dropped, kCols * kRows);
    EXPECT_FALSE(result.failure.empty());
    if (method == LiftMethod::kPlane) {
      EXPECT_NE(result.failure.find("no usable depth inside the board outline"),
                std::string::npos)
          << result.failure;
    }
  }
}

TEST(LiftCorners, WindowAtTheImageBorderStaysInside) {
  PlaneScene scene = MakePlaneScene(0.0);
  std::vector<Eigen::Vector2d> pixels = scene.pixels;
  pixels[0] = Eigen::Vector2d(0.2, 0.3);
  pixels[1] = Eigen::Vector2d(639.4, 479.4);
  ZeroDisc(pixels[0], 1, &scene.depth);
  ZeroDisc(pixels[1], 1, &scene.depth);
  LiftOptions options;
  options.method = LiftMethod::kWindow;
  const LiftResult result =
      LiftCorners(RgbCamera(), scene.depth, kCols, kRows, pixels, options);
  EXPECT_TRUE(result.p_in_rgb[0].has_value());
  EXPECT_TRUE(result.p_in_rgb[1].has_value());
}

PlanarBoard Board() { return PlanarBoard{kCols, kRows, kSquareM}; }

// The lift of the true board plane agrees with the RGB pose to well within
// the bounds: PnP of 30 exact pixels and corners lifted to 0.3 mm.
TEST(CompareLiftWithRgbPose, TheBoardsOwnDepthAgrees) {
  PlaneScene scene = MakePlaneScene(0.002);
  const LiftResult lift = LiftCorners(
      RgbCamera(), scene.depth, kCols, kRows, scene.pixels, LiftOptions());
  ASSERT_TRUE(lift.failure.empty()) << lift.failure;
  const LiftAgreement agreement =
      CompareLiftWithRgbPose(RgbCamera(), Board(), scene.pixels, lift.p_in_rgb);
  ASSERT_TRUE(agreement.ok);
  EXPECT_EQ(agreement.num_points, kCols * kRows);
  EXPECT_LT(agreement.normal_angle_deg, 0.2);
  EXPECT_LT(agreement.rms_distance_m, 5e-4);
  EXPECT_NEAR(agreement.board_distance_m, 0.3, 1e-3);
  EXPECT_LT(agreement.normal_angle_deg, kMaxLiftAngleDeg);
  EXPECT_LT(agreement.rms_distance_m,
            kMaxLiftRmsFractionOfDistance * agreement.board_distance_m);
}

// A flat wall at the board's distance (the wrong depth topic): the lifted
// "board" lies in the wall, tilted from the RGB board by the board's own
// tilt, and its corners are off by centimetres: past both bounds.
TEST(CompareLiftWithRgbPose, AWallAtTheBoardsDistanceDisagreesByTheBoardsTilt) {
  PlaneScene scene = MakePlaneScene(0.0);
  scene.depth.setTo(300);  // mm: a wall facing the camera at 0.3 m
  const LiftResult lift = LiftCorners(
      RgbCamera(), scene.depth, kCols, kRows, scene.pixels, LiftOptions());
  ASSERT_TRUE(lift.failure.empty()) << lift.failure;
  const LiftAgreement agreement =
      CompareLiftWithRgbPose(RgbCamera(), Board(), scene.pixels, lift.p_in_rgb);
  ASSERT_TRUE(agreement.ok);
  const Eigen::Vector3d normal =
      scene.rgb_from_board.rotation * Eigen::Vector3d::UnitZ();
  const double tilt_deg = std::acos(std::abs(normal.z())) * 180.0 / M_PI;
  EXPECT_NEAR(agreement.normal_angle_deg, tilt_deg, 0.1);
  EXPECT_GT(agreement.normal_angle_deg, kMaxLiftAngleDeg);
  EXPECT_GT(agreement.rms_distance_m,
            kMaxLiftRmsFractionOfDistance * agreement.board_distance_m);
}

// The chessboard's other corner order (pixels and lifted points reversed) is
// the same physical board: the same agreement.
TEST(CompareLiftWithRgbPose, EitherCornerOrderGivesTheSameAgreement) {
  PlaneScene scene = MakePlaneScene(0.002);
  const LiftResult lift = LiftCorners(
      RgbCamera(), scene.depth, kCols, kRows, scene.pixels, LiftOptions());
  ASSERT_TRUE(lift.failure.empty());
  std::vector<Eigen::Vector2d> pixels(scene.pixels.rbegin(),
                                      scene.pixels.rend());
  std::vector<std::optional<Eigen::Vector3d>> points(lift.p_in_rgb.rbegin(),
                                                     lift.p_in_rgb.rend());
  const LiftAgreement forward =
      CompareLiftWithRgbPose(RgbCamera(), Board(), scene.pixels, lift.p_in_rgb);
  const LiftAgreement reversed =
      CompareLiftWithRgbPose(RgbCamera(), Board(), pixels, points);
  ASSERT_TRUE(forward.ok && reversed.ok);
  EXPECT_NEAR(reversed.normal_angle_deg, forward.normal_angle_deg, 1e-6);
  EXPECT_NEAR(reversed.rms_distance_m, forward.rms_distance_m, 1e-9);
}

TEST(CompareLiftWithRgbPose, FewerThanFourLiftedCornersCannotBeCompared) {
  PlaneScene scene = MakePlaneScene(0.0);
  std::vector<std::optional<Eigen::Vector3d>> points(kCols * kRows);
  for (int i = 0; i < 3; ++i) points[i] = scene.points[i];
  EXPECT_FALSE(
      CompareLiftWithRgbPose(RgbCamera(), Board(), scene.pixels, points).ok);
}

TEST(LiftMethod, NamesRoundTrip) {
  for (LiftMethod method : {LiftMethod::kPlane, LiftMethod::kWindow}) {
    EXPECT_EQ(LiftMethodFromName(LiftMethodName(method)), method);
  }
  EXPECT_FALSE(LiftMethodFromName("Plane").has_value());
}

}  // namespace
}  // namespace calib::thermal_rgb
