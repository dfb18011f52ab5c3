// SolvePnPBothCornerOrders: a synthetic chessboard seen at a known pose, both
// corner orders.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "core/solvers/pnp.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

namespace calib {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Noise-free pixels: SQPnP on exact rays plus LM, exact up to round-off (and
// the Newton inversion of the distortion, ~1e-12 px), as pnp_test.cc.
constexpr double kExactTol = 1e-9;
// The board: 9x6 inner corners, 25 mm squares; corner (r, c) at (c s, r s, 0),
// index r * cols + c.
constexpr int kCols = 9;
constexpr int kRows = 6;
constexpr double kSquareM = 0.025;

CameraSpec Radtan5Camera() {
  return {CameraModelType::kRadtan5,
          {535.2, 534.8, 322.1, 241.7, -0.28, 0.07, 1e-4, -2e-4, -0.01},
          {640, 480}};
}

std::vector<std::optional<Eigen::Vector3d>> BoardPoints() {
  std::vector<std::optional<Eigen::Vector3d>> points;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c)
      points.emplace_back(Eigen::Vector3d(c * kSquareM, r * kSquareM, 0.0));
  return points;
}

// camera_from_board: the board centre 0.5 m in front of the camera, tilted
// 25 deg about an in-plane axis and rolled 10 deg.
Rigid3 TruePose() {
  const Eigen::Quaterniond rotation =
      Eigen::Quaterniond(
          Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ())) *
      Eigen::Quaterniond(Eigen::AngleAxisd(
          25 * kDeg, Eigen::Vector3d(1.0, 0.5, 0.0).normalized()));
  const Eigen::Vector3d centre_in_board(4 * kSquareM, 2.5 * kSquareM, 0.0);
  const Eigen::Vector3d centre_in_camera(0.02, -0.01, 0.5);
  return Rigid3(rotation, centre_in_camera - rotation * centre_in_board);
}

// board_from_board of the half turn about the board's normal through its
// centre: corner index i goes to n - 1 - i.
Rigid3 HalfTurn() {
  const Eigen::Vector3d centre(
      (kCols - 1) * kSquareM / 2, (kRows - 1) * kSquareM / 2, 0.0);
  return Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
      2.0 * centre);
}

std::vector<std::optional<Eigen::Vector2d>> ProjectAll(
    const CameraSpec& camera,
    const Rigid3& pose,
    const std::vector<std::optional<Eigen::Vector3d>>& points) {
  std::vector<std::optional<Eigen::Vector2d>> pixels;
  for (const auto& p : points) {
    Eigen::Vector2d pixel;
    EXPECT_TRUE(Project(camera.type, camera.params.data(), pose * *p, &pixel));
    pixels.emplace_back(pixel);
  }
  return pixels;
}

void ExpectPoseNear(const Rigid3& estimate, const Rigid3& truth, double tol) {
  EXPECT_LT(RotationAngleBetween(estimate.rotation, truth.rotation), tol);
  EXPECT_LT((estimate.translation - truth.translation).norm(), tol);
}

TEST(SolvePnPBothCornerOrders, ReversedOrderIsTheHalfTurn) {
  const CameraSpec camera = Radtan5Camera();
  const auto points = BoardPoints();
  const Rigid3 truth = TruePose();
  const auto pixels = ProjectAll(camera, truth, points);
  const CornerOrdersPnP both = SolvePnPBothCornerOrders(camera, points, pixels);
  const int n = kCols * kRows;

  ASSERT_TRUE(both.as_detected.camera_from_points.has_value());
  ExpectPoseNear(*both.as_detected.camera_from_points, truth, kExactTol);
  EXPECT_LT(both.as_detected.rms_px, kExactTol);
  EXPECT_NEAR(both.as_detected.angle_deg,
              truth.RotationVector().norm() / kDeg,
              kExactTol);
  ASSERT_EQ(both.as_detected.corners.size(), static_cast<size_t>(n));
  ASSERT_EQ(both.as_detected.pixels.size(), static_cast<size_t>(n));
  EXPECT_EQ(both.as_detected.corners[5], 5);
  EXPECT_EQ(both.as_detected.pixels[5], *pixels[5]);

  // The reversed order fits as well (a chessboard is symmetric under the half
  // turn), with the board turned by 180 deg about its centre.
  ASSERT_TRUE(both.reversed.camera_from_points.has_value());
  ExpectPoseNear(
      *both.reversed.camera_from_points, truth * HalfTurn(), kExactTol);
  EXPECT_LT(both.reversed.rms_px, kExactTol);
  EXPECT_NEAR(
      RotationAngleBetween(both.reversed.camera_from_points->rotation,
                           both.as_detected.camera_from_points->rotation),
      M_PI,
      kExactTol);
  ASSERT_EQ(both.reversed.pixels.size(), static_cast<size_t>(n));
  EXPECT_EQ(both.reversed.corners[5], 5);
  EXPECT_EQ(both.reversed.pixels[5], *pixels[n - 1 - 5]);
}

// Points lifted into another camera that looks the same way (thermal_from_rgb
// near the identity): the true order is the one with the small rotation, and
// the reversed one rotates by nearly 180 deg.
TEST(SolvePnPBothCornerOrders, TrueOrderHasTheSmallerRotation) {
  const CameraSpec camera = Radtan5Camera();
  const Rigid3 rgb_from_board = TruePose();
  std::vector<std::optional<Eigen::Vector3d>> p_in_rgb;
  for (const auto& p : BoardPoints())
    p_in_rgb.emplace_back(rgb_from_board * *p);
  const Rigid3 thermal_from_rgb(
      Eigen::Quaterniond(Eigen::AngleAxisd(
          3 * kDeg, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())),
      Eigen::Vector3d(-0.05, 0.002, 0.01));
  const auto pixels = ProjectAll(camera, thermal_from_rgb, p_in_rgb);
  const CornerOrdersPnP both =
      SolvePnPBothCornerOrders(camera, p_in_rgb, pixels);
  ASSERT_TRUE(both.as_detected.camera_from_points.has_value());
  ASSERT_TRUE(both.reversed.camera_from_points.has_value());
  ExpectPoseNear(
      *both.as_detected.camera_from_points, thermal_from_rgb, kExactTol);
  EXPECT_NEAR(both.as_detected.angle_deg, 3.0, kExactTol);
  // The reversed pose composes the 3 deg rotation with a half turn (about the
  // board's normal), so it rotates by at least 177 deg.
  EXPECT_GT(both.reversed.angle_deg, 150.0);
  EXPECT_LT(both.reversed.rms_px, kExactTol);
}

// Missing entries: a point without depth drops its pair in both orders; a
// pixel not seen drops the pair of the corner it belongs to in each order.
TEST(SolvePnPBothCornerOrders, MissingEntriesDropTheirPairs) {
  const CameraSpec camera = Radtan5Camera();
  auto points = BoardPoints();
  const Rigid3 truth = TruePose();
  auto pixels = ProjectAll(camera, truth, points);
  const int n = kCols * kRows;
  points[0].reset();
  pixels[1].reset();
  const CornerOrdersPnP both = SolvePnPBothCornerOrders(camera, points, pixels);
  // As detected: corners 0 (no point) and 1 (no pixel) are out.
  ASSERT_EQ(both.as_detected.corners.size(), static_cast<size_t>(n - 2));
  EXPECT_EQ(both.as_detected.corners.front(), 2);
  // Reversed: corner 0 (no point) and corner n - 2 (its pixel n - 1 - (n - 2)
  // = 1 is missing) are out.
  ASSERT_EQ(both.reversed.corners.size(), static_cast<size_t>(n - 2));
  EXPECT_EQ(both.reversed.corners.front(), 1);
  EXPECT_EQ(both.reversed.corners.back(), n - 1);
  ASSERT_TRUE(both.as_detected.camera_from_points.has_value());
  ASSERT_TRUE(both.reversed.camera_from_points.has_value());
  ExpectPoseNear(*both.as_detected.camera_from_points, truth, kExactTol);
  ExpectPoseNear(
      *both.reversed.camera_from_points, truth * HalfTurn(), kExactTol);
}

TEST(SolvePnPBothCornerOrders, TooFewPairsGiveNoPose) {
  const CameraSpec camera = Radtan5Camera();
  auto points = BoardPoints();
  auto pixels = ProjectAll(camera, TruePose(), points);
  // Only corners 0..2 keep a point: 3 pairs in either order.
  for (size_t i = 3; i < points.size(); ++i) points[i].reset();
  const CornerOrdersPnP both = SolvePnPBothCornerOrders(camera, points, pixels);
  EXPECT_FALSE(both.as_detected.camera_from_points.has_value());
  EXPECT_FALSE(both.reversed.camera_from_points.has_value());
  EXPECT_TRUE(std::isnan(both.as_detected.rms_px));
  EXPECT_TRUE(std::isnan(both.reversed.angle_deg));
  EXPECT_EQ(both.as_detected.corners.size(), 3u);
}

}  // namespace
}  // namespace calib
