#include "problems/handeye/handeye_corners.h"

#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/robot_motions.h"
#include "problems/handeye/handeye.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

using calib::testing::Random;

constexpr double kDeg = M_PI / 180.0;
constexpr double kSigmaPx = 0.2;
constexpr int kNumStations = 15;
// P(chi^2_6 > 27.9) = 1e-4: "within a few of its sigmas" for a 6-D pose error.
constexpr double kChi2Six = 27.9;
// Noise-free corners: the chain refinement converges to round-off.
constexpr double kExactTol = 1e-8;

const HandEyeSetup kSetups[] = {HandEyeSetup::kEyeInHand,
                                HandEyeSetup::kEyeToHand};

CameraSpec Camera() {
  // The webcam of tests/core/camera/camera_models_test.cc.
  return {CameraModelType::kRadtan5,
          {535.2, 534.8, 322.1, 241.7, -0.28, 0.07, 1e-4, -2e-4, -0.01},
          {640, 480}};
}

PlanarBoard Board() { return PlanarBoard{9, 6, 0.025}; }

struct Stations {
  RobotMotions motions;
  std::vector<StationCorners> corners;  // noisy pixels
};

// Noise-free robot poses and the board corners projected at the true camera
// poses, with Gaussian pixel noise sigma_px per axis.
Stations MakeStations(HandEyeSetup setup, double sigma_px) {
  RobotMotionOptions o;
  o.setup = setup;
  o.num_stations = kNumStations;
  o.camera_rotation_sigma_deg = 0.1;
  o.camera_translation_sigma_m = 0.001;
  o.camera = Camera();
  o.board = Board();
  std::string error;
  const auto motions = SynthesizeRobotMotions(o, &Random(), &error);
  EXPECT_TRUE(motions.has_value()) << error;
  Stations s;
  if (!motions) return s;
  s.motions = *motions;
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::vector<Eigen::Vector3d> points = BoardCornerPoints3(Board());
  for (int i = 0; i < kNumStations; ++i) {
    StationCorners c;
    c.p_in_target = points;
    EXPECT_TRUE(ProjectBoardCorners(Camera().type,
                                    Camera().params,
                                    Board(),
                                    s.motions.true_camera_from_target[i],
                                    &c.pixels));
    for (Eigen::Vector2d& pixel : c.pixels)
      pixel += sigma_px * Eigen::Vector2d(noise(Random()), noise(Random()));
    s.corners.push_back(c);
  }
  return s;
}

Rigid3 Perturb(const Rigid3& pose, double angle_rad, double distance_m) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  const Eigen::Vector3d direction =
      Eigen::Vector3d(-0.6, 0.2, 0.7).normalized();
  return Rigid3(QuaternionFromRotationVector(angle_rad * axis) * pose.rotation,
                pose.translation + distance_m * direction);
}

// The start: the true X and Y off by 0.5 deg and 5 mm.
Estimate Start(const RobotMotions& m) {
  Estimate start;
  start.ok = true;
  start.x = Perturb(m.x, 0.5 * kDeg, 0.005);
  start.y = Perturb(m.y, 0.5 * kDeg, 0.005);
  return start;
}

// The 6-D error [rotation vector of R_est R_true^T, t_est - t_true], the
// tangent of Estimate::covariance.
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3& estimate,
                                      const Rigid3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                             truth.rotation.inverse());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

double Mahalanobis2(const Eigen::Matrix<double, 6, 1>& e,
                    const Eigen::MatrixXd& covariance) {
  return e.dot(covariance.ldlt().solve(e));
}

CornerRefinement Refine(const Stations& s,
                        const Estimate& start,
                        const std::vector<bool>& use) {
  return RefineWithCorners(s.motions.setup,
                           s.motions.measured.base_from_gripper,
                           s.motions.measured.camera_from_target,
                           s.corners,
                           Camera(),
                           start,
                           use,
                           CornerOptions());
}

TEST(RefineWithCorners, RecoversXAndYWithinTheirSigmasAndTheCornerSigma) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const Stations s = MakeStations(setup, kSigmaPx);
    ASSERT_EQ(s.corners.size(), kNumStations);
    const CornerRefinement r =
        Refine(s, Start(s.motions), std::vector<bool>(kNumStations, true));
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_EQ(r.refined.covariance.rows(), 12) << r.refined.covariance_message;
    const Eigen::MatrixXd cov_x = r.refined.covariance.topLeftCorner(6, 6);
    const Eigen::MatrixXd cov_y = r.refined.covariance.bottomRightCorner(6, 6);
    EXPECT_LT(Mahalanobis2(PoseError(r.refined.x, s.motions.x), cov_x),
              kChi2Six)
        << "X error " << PoseError(r.refined.x, s.motions.x).transpose();
    EXPECT_LT(Mahalanobis2(PoseError(r.refined.y, s.motions.y), cov_y),
              kChi2Six)
        << "Y error " << PoseError(r.refined.y, s.motions.y).transpose();
    // The sigmas are those of corner noise (~0.01 deg, ~0.1 mm), far below
    // the start's 0.5 deg and 5 mm.
    EXPECT_LT(std::sqrt(cov_x.topLeftCorner(3, 3).trace()), 0.05 * kDeg);
    EXPECT_LT(std::sqrt(cov_x.bottomRightCorner(3, 3).trace()), 0.001);
    // 15 x 54 corners: sigma_px has a relative spread of 1/sqrt(2 * 1608) =
    // 1.8%; 10% is 5 of them.
    EXPECT_NEAR(r.sigma_px, kSigmaPx, 0.1 * kSigmaPx);
    EXPECT_NEAR(r.rms_px, kSigmaPx, 0.1 * kSigmaPx);
    EXPECT_EQ(r.num_corners, kNumStations * 54);
    EXPECT_LE(r.num_outlier_corners, 1);  // P(> 5 sigma) = 4e-6 per corner
    ASSERT_EQ(r.station_rms_px.size(), kNumStations);
    for (double rms : r.station_rms_px)
      EXPECT_NEAR(rms, kSigmaPx, 0.5 * kSigmaPx);
    EXPECT_EQ(r.refined.errors.size(), kNumStations);
    EXPECT_FALSE(r.solver_runs.empty());
  }
}

TEST(RefineWithCorners, NoiseFreeCornersGiveTheTrueXAndY) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const Stations s = MakeStations(setup, 0.0);
    const CornerRefinement r =
        Refine(s, Start(s.motions), std::vector<bool>(kNumStations, true));
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_LT(RotationAngleBetween(r.refined.x.rotation, s.motions.x.rotation),
              kExactTol);
    EXPECT_LT((r.refined.x.translation - s.motions.x.translation).norm(),
              kExactTol);
    EXPECT_LT(RotationAngleBetween(r.refined.y.rotation, s.motions.y.rotation),
              kExactTol);
    EXPECT_LT((r.refined.y.translation - s.motions.y.translation).norm(),
              kExactTol);
    EXPECT_LT(r.rms_px, 1e-6);
    EXPECT_EQ(r.num_outlier_corners, 0);
  }
}

// Five corners in three stations moved by 5 px (25 corner sigmas): flagged,
// and X, Y stay within their sigmas.
TEST(RefineWithCorners, DisplacedCornersAreFlaggedAndDoNotMoveTheResult) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    Stations s = MakeStations(setup, kSigmaPx);
    const struct {
      int station, corner;
      double angle;
    } kMoved[] = {
        {1, 0, 0.3}, {1, 30, 2.0}, {4, 17, 4.0}, {9, 53, 1.0}, {9, 22, 5.5}};
    for (const auto& m : kMoved)
      s.corners[m.station].pixels[m.corner] +=
          5.0 * Eigen::Vector2d(std::cos(m.angle), std::sin(m.angle));
    const CornerRefinement r =
        Refine(s, Start(s.motions), std::vector<bool>(kNumStations, true));
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_GE(r.num_outlier_corners, 5);
    EXPECT_LE(r.num_outlier_corners, 6);  // at most one noise corner > 5 sigma
    EXPECT_GE(r.station_outlier_corners[1], 2);
    EXPECT_GE(r.station_outlier_corners[4], 1);
    EXPECT_GE(r.station_outlier_corners[9], 2);
    ASSERT_EQ(r.refined.covariance.rows(), 12) << r.refined.covariance_message;
    EXPECT_LT(Mahalanobis2(PoseError(r.refined.x, s.motions.x),
                           r.refined.covariance.topLeftCorner(6, 6)),
              kChi2Six);
    EXPECT_LT(Mahalanobis2(PoseError(r.refined.y, s.motions.y),
                           r.refined.covariance.bottomRightCorner(6, 6)),
              kChi2Six);
    // The inliers' sigma, not inflated by the moved corners.
    EXPECT_NEAR(r.sigma_px, kSigmaPx, 0.1 * kSigmaPx);
  }
}

// A station with use[i] = false plays no part: corrupting its corners and its
// robot pose changes nothing, and the result equals the one without it.
TEST(RefineWithCorners, UnusedStationsAreIgnored) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const Stations s = MakeStations(setup, kSigmaPx);
    constexpr int kUnused = 6;
    std::vector<bool> use(kNumStations, true);
    use[kUnused] = false;
    const Estimate start = Start(s.motions);
    const CornerRefinement clean = Refine(s, start, use);
    ASSERT_TRUE(clean.ok) << clean.message;

    Stations corrupted = s;
    for (Eigen::Vector2d& pixel : corrupted.corners[kUnused].pixels)
      pixel += Eigen::Vector2d(40.0, -25.0);
    corrupted.corners[kUnused].pixels[3] = Eigen::Vector2d(1e4, -1e4);
    Rigid3& a = corrupted.motions.measured.base_from_gripper[kUnused];
    a = Perturb(a, 20 * kDeg, 0.1);
    const CornerRefinement r = Refine(corrupted, start, use);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_LT(
        RotationAngleBetween(r.refined.x.rotation, clean.refined.x.rotation),
        1e-12);
    EXPECT_LT((r.refined.x.translation - clean.refined.x.translation).norm(),
              1e-12);
    EXPECT_LT((r.refined.y.translation - clean.refined.y.translation).norm(),
              1e-12);
    EXPECT_DOUBLE_EQ(r.sigma_px, clean.sigma_px);
    EXPECT_EQ(r.num_outlier_corners, clean.num_outlier_corners);
    EXPECT_TRUE(std::isnan(r.station_rms_px[kUnused]));
    EXPECT_EQ(r.station_outlier_corners[kUnused], 0);

    // The same as leaving the station out of the input.
    Stations without = s;
    without.motions.measured.base_from_gripper.erase(
        without.motions.measured.base_from_gripper.begin() + kUnused);
    without.motions.measured.camera_from_target.erase(
        without.motions.measured.camera_from_target.begin() + kUnused);
    without.corners.erase(without.corners.begin() + kUnused);
    const CornerRefinement w =
        Refine(without, start, std::vector<bool>(kNumStations - 1, true));
    ASSERT_TRUE(w.ok) << w.message;
    EXPECT_LT(RotationAngleBetween(w.refined.x.rotation, r.refined.x.rotation),
              1e-9);
    EXPECT_LT((w.refined.x.translation - r.refined.x.translation).norm(), 1e-9);
    EXPECT_NEAR(w.sigma_px, r.sigma_px, 1e-9);
    // And X is still right.
    EXPECT_LT(Mahalanobis2(PoseError(r.refined.x, s.motions.x),
                           r.refined.covariance.topLeftCorner(6, 6)),
              kChi2Six);
  }
}

// The half turn that reverses a 9x6 board's corner order: target_from_flipped
// maps corner (c, r) of the flipped frame to corner (8 - c, 5 - r), i.e. a
// rotation of pi about z, then a translation of (8 s, 5 s, 0).
Rigid3 HalfTurn() {
  const double s = Board().square_m;
  return Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(8 * s, 5 * s, 0.0));
}

TEST(ChooseConsistentCandidates, HalfTurnIsTheBoardsCornerOrderReversed) {
  const std::vector<Eigen::Vector3d> points = BoardCornerPoints3(Board());
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c)
      EXPECT_LT((HalfTurn() * points[r * 9 + c] - points[(5 - r) * 9 + (8 - c)])
                    .norm(),
                1e-15);
}

// Per station {true, true * half turn} in random order, with (noisy) camera
// poses: the choice is one gauge for all, and the true one when more than
// half of the stations list it first (else the flipped one, the frame most
// detections give).
TEST(ChooseConsistentCandidates, PicksOneGaugeTheOneMostStationsListFirst) {
  const Rigid3 half_turn = HalfTurn();
  for (const HandEyeSetup setup : kSetups) {
    for (const int num_true_first : {kNumStations, 11, 8, 7, 3, 0}) {
      SCOPED_TRACE(HandEyeSetupName(setup) + ", " +
                   std::to_string(num_true_first) + " true first");
      const Stations s = MakeStations(setup, 0.0);
      std::vector<bool> true_first(kNumStations, false);
      std::fill(true_first.begin(), true_first.begin() + num_true_first, true);
      std::shuffle(true_first.begin(), true_first.end(), Random());
      std::vector<std::vector<Rigid3>> candidates;
      for (int i = 0; i < kNumStations; ++i) {
        const Rigid3& b = s.motions.measured.camera_from_target[i];
        if (true_first[i]) {
          candidates.push_back({b, b * half_turn});
        } else {
          candidates.push_back({b * half_turn, b});
        }
      }
      const std::vector<int> chosen = ChooseConsistentCandidates(
          s.motions.measured.base_from_gripper, candidates);
      ASSERT_EQ(chosen.size(), kNumStations);
      int num_true = 0;
      for (int i = 0; i < kNumStations; ++i)
        num_true += chosen[i] == (true_first[i] ? 0 : 1);
      EXPECT_TRUE(num_true == 0 || num_true == kNumStations)
          << num_true << " of " << kNumStations << " chose the true pose";
      if (2 * num_true_first > kNumStations) {
        EXPECT_EQ(num_true, kNumStations);
      } else {
        EXPECT_EQ(num_true, 0);  // most list the flipped one first
      }
    }
  }
}

TEST(ChooseConsistentCandidates, SingleCandidatesAreKept) {
  const Stations s = MakeStations(HandEyeSetup::kEyeInHand, 0.0);
  std::vector<std::vector<Rigid3>> candidates;
  for (const Rigid3& b : s.motions.measured.camera_from_target)
    candidates.push_back({b});
  const std::vector<int> chosen = ChooseConsistentCandidates(
      s.motions.measured.base_from_gripper, candidates);
  EXPECT_EQ(chosen, std::vector<int>(kNumStations, 0));
}

}  // namespace
}  // namespace calib::handeye
