// Monte-Carlo check of Calibrate's covariance: the predicted sigma of every
// component of X and Y against the spread of the errors over noisy data sets.
#include "core/geometry/rigid3.h"
#include "core/synthetic/robot_motions.h"
#include "problems/handeye/handeye.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

using calib::testing::Random;

// 200 trials by default; CALIB_MONTE_CARLO_TRIALS sets another number.
int MonteCarloTrials() {
  const char* value = std::getenv("CALIB_MONTE_CARLO_TRIALS");
  const int trials = value != nullptr ? std::atoi(value) : 0;
  return trials > 0 ? trials : 200;
}

using Vector12 = Eigen::Matrix<double, 12, 1>;

// The error of X and Y in the covariance's convention: rotation
// log(R_est R_true^T) (left correction, in the target frame of each), then
// translation est - true.
Vector12 Error(const Result& r, const RobotMotions& m) {
  Vector12 e;
  e.segment<3>(0) = RotationVectorFromQuaternion(r.refined.x.rotation *
                                                 m.x.rotation.conjugate());
  e.segment<3>(3) = r.refined.x.translation - m.x.translation;
  e.segment<3>(6) = RotationVectorFromQuaternion(r.refined.y.rotation *
                                                 m.y.rotation.conjugate());
  e.segment<3>(9) = r.refined.y.translation - m.y.translation;
  return e;
}

// One Monte-Carlo setup: the stations, the noise and how close the predicted
// sigmas must be to the empirical ones.
struct MonteCarloCase {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  int num_stations = 20;
  double robot_rotation_sigma_deg = 0.0;
  double robot_translation_sigma_m = 0.0;
  CameraNoiseFrame camera_noise_frame = CameraNoiseFrame::kTarget;
  int trials = 200;
  double min_ratio = 0.8;
  double max_ratio = 1.2;
};

std::string CaseName(const MonteCarloCase& c) {
  std::string name = HandEyeSetupName(c.setup) + ", " +
                     std::to_string(c.num_stations) + " stations";
  if (c.robot_rotation_sigma_deg > 0.0 || c.robot_translation_sigma_m > 0.0)
    name += ", robot noise";
  name += c.camera_noise_frame == CameraNoiseFrame::kCamera
              ? ", camera noise about the camera"
              : ", camera noise about the target";
  return name;
}

// The predicted sigma of each component (the root of the mean predicted
// variance) over the root mean square error of the estimates, in c.trials
// noisy data sets (0.1 deg / 1 mm camera noise) drawn from `rng`.
Vector12 MonteCarloRatios(const MonteCarloCase& c, std::mt19937_64* rng) {
  Vector12 sum_sq = Vector12::Zero();
  Vector12 sum_var = Vector12::Zero();
  Vector12 sum_sigma = Vector12::Zero();  // of the predicted sigmas
  for (int trial = 0; trial < c.trials; ++trial) {
    RobotMotionOptions o;
    o.setup = c.setup;
    o.num_stations = c.num_stations;
    o.camera_rotation_sigma_deg = 0.1;
    o.camera_translation_sigma_m = 0.001;
    o.camera_noise_frame = c.camera_noise_frame;
    o.robot_rotation_sigma_deg = c.robot_rotation_sigma_deg;
    o.robot_translation_sigma_m = c.robot_translation_sigma_m;
    std::string error;
    const auto m = SynthesizeRobotMotions(o, rng, &error);
    EXPECT_TRUE(m) << error;
    if (!m) return Vector12::Zero();
    Options options;
    options.setup = c.setup;
    options.folds = 0;
    const std::vector<Rigid3>& b = m->measured.camera_from_target;
    const Result r = Calibrate(m->measured.base_from_gripper, b, options);
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_TRUE(r.sigma_estimated);
    EXPECT_EQ(r.refined.covariance.rows(), 12) << r.refined.covariance_message;
    if (!r.ok || r.refined.covariance.rows() != 12) return Vector12::Zero();
    sum_sq += Error(r, *m).cwiseAbs2();
    sum_var += r.refined.covariance.diagonal();
    sum_sigma += r.refined.covariance.diagonal().cwiseSqrt();
  }
  const Vector12 empirical = (sum_sq / c.trials).cwiseSqrt();
  const Vector12 predicted = (sum_var / c.trials).cwiseSqrt();
  // How much one data set's predicted sigma scatters about their mean
  // (relative standard deviation): the sigma a user gets from one run.
  const Vector12 mean_sigma = sum_sigma / c.trials;
  const Vector12 scatter =
      ((sum_var / c.trials - mean_sigma.cwiseAbs2()).cwiseMax(0.0))
          .cwiseSqrt()
          .cwiseQuotient(mean_sigma);
  const char* names[] = {"X rx",
                         "X ry",
                         "X rz",
                         "X tx",
                         "X ty",
                         "X tz",
                         "Y rx",
                         "Y ry",
                         "Y rz",
                         "Y tx",
                         "Y ty",
                         "Y tz"};
  std::printf("%s: predicted/empirical sigma over %d trials:\n",
              CaseName(c).c_str(),
              c.trials);
  for (int k = 0; k < 12; ++k)
    std::printf(
        "  %s predicted %.4g empirical %.4g ratio %.3f (one run's scatter "
        "%.0f %%)\n",
        names[k],
        predicted(k),
        empirical(k),
        predicted(k) / empirical(k),
        100.0 * scatter(k));
  for (int k = 0; k < 12; ++k) {
    EXPECT_GT(predicted(k) / empirical(k), c.min_ratio)
        << CaseName(c) << ": " << names[k] << ": predicted " << predicted(k)
        << " empirical " << empirical(k);
    EXPECT_LT(predicted(k) / empirical(k), c.max_ratio)
        << CaseName(c) << ": " << names[k] << ": predicted " << predicted(k)
        << " empirical " << empirical(k);
  }
  return predicted.cwiseQuotient(empirical);
}

// With T trials an empirical sigma has a relative sampling error of about
// 1/sqrt(2T) = 5 % at T = 200: [0.8, 1.2] is 4 of those. Measured with
// kDefaultSeed: ratios 0.91-1.04 for all 24 components. (With the residual
// before commit 3326031, t_pred - t_meas, the camera's lateral translation was
// over-predicted by 1.26-1.54: rotation noise leaked into it through the
// target distance.)
void CheckMonteCarlo(HandEyeSetup setup) {
  MonteCarloCase c;
  c.setup = setup;
  c.trials = MonteCarloTrials();
  MonteCarloRatios(c, &Random());
}

TEST(CalibrateMonteCarlo, PredictedSigmaMatchesSpreadEyeInHand) {
  CheckMonteCarlo(HandEyeSetup::kEyeInHand);
}

TEST(CalibrateMonteCarlo, PredictedSigmaMatchesSpreadEyeToHand) {
  CheckMonteCarlo(HandEyeSetup::kEyeToHand);
}

// Issue 14 item 8: 30 stations, 0.1 deg / 1 mm of noise on the robot poses AND
// on the camera poses, the camera noise turning the target about its own
// origin or about the camera's centre (which moves the target ~1 mm per 0.1
// deg at 0.6 m, correlated with the rotation error). Every component within
// [0.85, 1.15].
void CheckRobotAndCameraNoise(HandEyeSetup setup, CameraNoiseFrame frame) {
  MonteCarloCase c;
  c.setup = setup;
  c.num_stations = 30;
  c.robot_rotation_sigma_deg = 0.1;
  c.robot_translation_sigma_m = 0.001;
  c.camera_noise_frame = frame;
  c.trials = std::max(400, MonteCarloTrials());
  c.min_ratio = 0.85;
  c.max_ratio = 1.15;
  MonteCarloRatios(c, &Random());
}

TEST(CalibrateMonteCarlo, RobotAndCameraNoiseAboutTargetEyeInHand) {
  CheckRobotAndCameraNoise(HandEyeSetup::kEyeInHand, CameraNoiseFrame::kTarget);
}

TEST(CalibrateMonteCarlo, RobotAndCameraNoiseAboutCameraEyeInHand) {
  CheckRobotAndCameraNoise(HandEyeSetup::kEyeInHand, CameraNoiseFrame::kCamera);
}

TEST(CalibrateMonteCarlo, RobotAndCameraNoiseAboutTargetEyeToHand) {
  CheckRobotAndCameraNoise(HandEyeSetup::kEyeToHand, CameraNoiseFrame::kTarget);
}

TEST(CalibrateMonteCarlo, RobotAndCameraNoiseAboutCameraEyeToHand) {
  CheckRobotAndCameraNoise(HandEyeSetup::kEyeToHand, CameraNoiseFrame::kCamera);
}

}  // namespace
}  // namespace calib::handeye
