#include "core/solvers/pnp.h"

#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "tests/testing/random.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

constexpr double kDeg = M_PI / 180.0;
// Noise-free pixels: SQPnP on exact rays plus LM, exact up to round-off (and
// the Newton inversion of the distortion, ~1e-12 px).
constexpr double kExactTol = 1e-9;
constexpr double kNoiseSigmaPx = 0.1;
constexpr int kNumDraws = 100;
// The board: 9x6 inner corners, 25 mm squares; corner (r, c) at (c s, r s, 0).
constexpr int kCols = 9;
constexpr int kRows = 6;
constexpr double kSquareM = 0.025;

// The models with the parameters of tests/core/camera/camera_models_test.cc.
std::vector<CameraSpec> AllCameras() {
  return {
      {CameraModelType::kPinhole, {535.2, 534.8, 322.1, 241.7}, {640, 480}},
      {CameraModelType::kRadtan5,
       {535.2, 534.8, 322.1, 241.7, -0.28, 0.07, 1e-4, -2e-4, -0.01},
       {640, 480}},
      {CameraModelType::kRational8,
       {480.3,
        479.8,
        319.2,
        240.6,
        0.35,
        -0.02,
        2e-4,
        -1e-4,
        0.001,
        0.68,
        0.05,
        0.004},
       {640, 480}},
      {CameraModelType::kKannalaBrandt4,
       {381.2, 380.6, 639.5, 511.5, 0.02, -0.005, 0.001, -0.0001},
       {1280, 1024}},
  };
}

std::vector<Eigen::Vector3d> BoardPoints() {
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c)
      points.emplace_back(c * kSquareM, r * kSquareM, 0.0);
  return points;
}

// camera_from_board: the board centre 0.5 m in front of the camera, a little
// off the axis, tilted 25 deg about an in-plane axis and rolled 10 deg.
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

std::vector<Eigen::Vector2d> ProjectAll(
    const CameraSpec& camera,
    const Rigid3& pose,
    const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p : points) {
    Eigen::Vector2d pixel;
    EXPECT_TRUE(Project(camera.type, camera.params.data(), pose * p, &pixel));
    pixels.push_back(pixel);
  }
  return pixels;
}

// The pose error [rotation vector of R_est R_true^T; t_est - t_true]: the
// left perturbation of PoseJacobian.
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3& estimate,
                                      const Rigid3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                             truth.rotation.inverse());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

Rigid3 Perturbed(const Rigid3& pose, const Eigen::Matrix<double, 6, 1>& d) {
  return Rigid3(QuaternionFromRotationVector(d.head<3>()) * pose.rotation,
                pose.translation + d.tail<3>());
}

// d pixels / d [left rotation, translation] at `pose`, by central differences.
Eigen::MatrixXd PoseJacobian(const CameraSpec& camera,
                             const Rigid3& pose,
                             const std::vector<Eigen::Vector3d>& points) {
  constexpr double kStep = 1e-6;
  Eigen::MatrixXd jacobian(2 * points.size(), 6);
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d[k] = kStep;
    const auto plus = ProjectAll(camera, Perturbed(pose, d), points);
    const auto minus = ProjectAll(camera, Perturbed(pose, -d), points);
    for (size_t i = 0; i < points.size(); ++i)
      jacobian.block<2, 1>(2 * i, k) = (plus[i] - minus[i]) / (2 * kStep);
  }
  return jacobian;
}

TEST(SolvePnP, NoiseFreeBoardGivesTheTruePoseForEveryModel) {
  const std::vector<Eigen::Vector3d> points = BoardPoints();
  const Rigid3 truth = TruePose();
  for (const CameraSpec& camera : AllCameras()) {
    SCOPED_TRACE(CameraModelName(camera.type));
    const auto pixels = ProjectAll(camera, truth, points);
    double rms = -1.0;
    const std::optional<Rigid3> pose = SolvePnP(camera, points, pixels, &rms);
    ASSERT_TRUE(pose.has_value());
    EXPECT_LT(RotationAngleBetween(pose->rotation, truth.rotation), kExactTol);
    EXPECT_LT((pose->translation - truth.translation).norm(), kExactTol);
    EXPECT_GE(rms, 0.0);
    EXPECT_LT(rms, 1e-8);
    // rms_px may be null.
    EXPECT_TRUE(SolvePnP(camera, points, pixels, nullptr).has_value());
  }
}

// With Gaussian pixel noise the pose error follows the least-squares
// covariance sigma^2 (J^T J)^-1 (J: pixels by pose at the truth). Over 100
// draws the mean of the squared Mahalanobis error is chi^2_6 / 100: mean 6,
// standard deviation sqrt(12 / 100) = 0.35, so [4.5, 7.5] is +-4 standard
// deviations (plus the small nonlinearity at 0.1 px). Every single draw stays
// below 40 (P(chi^2_6 > 40) = 5e-7). The RMS per axis estimates sigma with
// 2N - 6 degrees of freedom: E[rms^2] = sigma^2 (2N - 6) / 2N; the mean of
// 100 draws of rms^2 has a relative spread of sqrt(2 / (100 (2N - 6))) = 1.4%
// for N = 54, so 7% is 5 of them.
TEST(SolvePnP, PixelNoiseGivesAPoseErrorConsistentWithTheNoise) {
  const std::vector<Eigen::Vector3d> points = BoardPoints();
  const Rigid3 truth = TruePose();
  const double n = static_cast<double>(points.size());
  std::normal_distribution<double> noise(0.0, kNoiseSigmaPx);
  for (const CameraSpec& camera : AllCameras()) {
    SCOPED_TRACE(CameraModelName(camera.type));
    const auto exact = ProjectAll(camera, truth, points);
    const Eigen::MatrixXd jacobian = PoseJacobian(camera, truth, points);
    const Eigen::Matrix<double, 6, 6> information =
        jacobian.transpose() * jacobian / (kNoiseSigmaPx * kNoiseSigmaPx);
    double sum_mahalanobis2 = 0.0, sum_rms2 = 0.0;
    for (int draw = 0; draw < kNumDraws; ++draw) {
      std::vector<Eigen::Vector2d> pixels = exact;
      for (Eigen::Vector2d& pixel : pixels)
        pixel += Eigen::Vector2d(noise(Random()), noise(Random()));
      double rms = -1.0;
      const std::optional<Rigid3> pose = SolvePnP(camera, points, pixels, &rms);
      ASSERT_TRUE(pose.has_value()) << "draw " << draw;
      const Eigen::Matrix<double, 6, 1> e = PoseError(*pose, truth);
      const double mahalanobis2 = e.dot(information * e);
      EXPECT_LT(mahalanobis2, 40.0) << "draw " << draw;
      sum_mahalanobis2 += mahalanobis2;
      sum_rms2 += rms * rms;
    }
    EXPECT_NEAR(sum_mahalanobis2 / kNumDraws, 6.0, 1.5);
    const double expected_rms2 =
        kNoiseSigmaPx * kNoiseSigmaPx * (2 * n - 6) / (2 * n);
    EXPECT_NEAR(sum_rms2 / kNumDraws, expected_rms2, 0.07 * expected_rms2);
  }
}

TEST(SolvePnP, FewerThanFourPointsGiveNothing) {
  const std::vector<Eigen::Vector3d> board = BoardPoints();
  for (const CameraSpec& camera : AllCameras()) {
    SCOPED_TRACE(CameraModelName(camera.type));
    const std::vector<Eigen::Vector3d> points(board.begin(), board.begin() + 3);
    const auto pixels = ProjectAll(camera, TruePose(), points);
    double rms = -1.0;
    EXPECT_FALSE(SolvePnP(camera, points, pixels, &rms).has_value());
    EXPECT_FALSE(SolvePnP(camera, {}, {}, &rms).has_value());
    // Four are enough.
    const std::vector<Eigen::Vector3d> four = {
        board[0], board[8], board[45], board[53]};
    EXPECT_TRUE(
        SolvePnP(camera, four, ProjectAll(camera, TruePose(), four), &rms)
            .has_value());
  }
}

// A pixel whose ray the model cannot give: far outside the image, where the
// distortion polynomial has no inverse (radtan5's barrel distortion turns
// back), or where the fisheye's ray points backwards (the image corner of the
// 180-degree lens is at about 120 degrees from the axis).
TEST(SolvePnP, APixelThatCannotBeUnprojectedGivesNothing) {
  const std::vector<Eigen::Vector3d> points = BoardPoints();
  for (const CameraSpec& camera : AllCameras()) {
    if (camera.type == CameraModelType::kPinhole)
      continue;  // always invertible
    SCOPED_TRACE(CameraModelName(camera.type));
    std::vector<Eigen::Vector2d> pixels =
        ProjectAll(camera, TruePose(), points);
    const Eigen::Vector2d bad = camera.type == CameraModelType::kKannalaBrandt4
                                    ? Eigen::Vector2d(0.0, 0.0)
                                    : Eigen::Vector2d(1e5, 1e5);
    Eigen::Vector3d ray;
    const bool unprojects =
        Unproject(camera.type, camera.params.data(), bad, &ray);
    ASSERT_TRUE(!unprojects || ray.z() <= 0.0)
        << "the test's pixel has a forward ray " << ray.transpose();
    pixels[17] = bad;
    double rms = -1.0;
    EXPECT_FALSE(SolvePnP(camera, points, pixels, &rms).has_value());
  }
}

// One more point, behind the camera at the true pose, with the pixel of its
// ray's line (for the perspective models the projection of the mirrored
// point, for the fisheye its own projection): the rays fit the true pose
// exactly, but the point projects behind the camera, so the header promises
// std::nullopt.
TEST(SolvePnP, APointBehindTheCameraGivesNothing) {
  const Rigid3 truth = TruePose();
  for (const CameraSpec& camera : AllCameras()) {
    SCOPED_TRACE(CameraModelName(camera.type));
    std::vector<Eigen::Vector3d> points = BoardPoints();
    std::vector<Eigen::Vector2d> pixels = ProjectAll(camera, truth, points);
    const Eigen::Vector3d behind_in_camera(0.05, -0.03, -0.4);
    points.push_back(truth.Inverse() * behind_in_camera);
    const Eigen::Vector3d projected =
        camera.type == CameraModelType::kKannalaBrandt4 ? behind_in_camera
                                                        : -behind_in_camera;
    Eigen::Vector2d pixel;
    ASSERT_TRUE(Project(camera.type, camera.params.data(), projected, &pixel));
    pixels.push_back(pixel);
    double rms = -1.0;
    EXPECT_FALSE(SolvePnP(camera, points, pixels, &rms).has_value());
    // Without that point the same data gives the pose.
    points.pop_back();
    pixels.pop_back();
    EXPECT_TRUE(SolvePnP(camera, points, pixels, &rms).has_value());
  }
}

}  // namespace
}  // namespace calib
