// Monte-Carlo check of Calibrate's covariance: the predicted sigma of every
// component of X and Y against the spread of the errors over noisy data sets.
#include "core/geometry/rigid3.h"
#include "core/optim/covariance.h"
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

// Sums over the trials of the squared errors, the predicted variances and the
// predicted sigmas of some components.
struct Spread {
  explicit Spread(int n)
      : sum_sq(Eigen::VectorXd::Zero(n)),
        sum_var(Eigen::VectorXd::Zero(n)),
        sum_sigma(Eigen::VectorXd::Zero(n)) {}
  void Add(const Eigen::VectorXd& error, const Eigen::VectorXd& variance) {
    sum_sq += error.cwiseAbs2();
    sum_var += variance;
    sum_sigma += variance.cwiseSqrt();
    ++trials;
  }
  Eigen::VectorXd sum_sq, sum_var, sum_sigma;
  int trials = 0;
};

// Prints, for each component named, the predicted sigma (the root of the mean
// predicted variance), the empirical one (root mean square error), their
// ratio and how much one data set's predicted sigma scatters about the mean
// (relative standard deviation: the sigma a user gets from one run, which
// moves with the stations drawn as well), and expects the ratio within c's
// bounds. Returns the ratios.
Eigen::VectorXd CheckSpread(const MonteCarloCase& c,
                            const std::string& what,
                            const std::vector<std::string>& names,
                            const Spread& spread) {
  const double t = spread.trials;
  const Eigen::VectorXd empirical = (spread.sum_sq / t).cwiseSqrt();
  const Eigen::VectorXd predicted = (spread.sum_var / t).cwiseSqrt();
  const Eigen::VectorXd mean_sigma = spread.sum_sigma / t;
  const Eigen::VectorXd scatter =
      ((spread.sum_var / t - mean_sigma.cwiseAbs2()).cwiseMax(0.0))
          .cwiseSqrt()
          .cwiseQuotient(mean_sigma);
  const Eigen::VectorXd ratio = predicted.cwiseQuotient(empirical);
  std::printf("%s: %s, predicted/empirical sigma over %d trials:\n",
              CaseName(c).c_str(),
              what.c_str(),
              spread.trials);
  for (size_t k = 0; k < names.size(); ++k) {
    std::printf(
        "  %s predicted %.4g empirical %.4g ratio %.3f (one run's scatter "
        "%.0f %%)\n",
        names[k].c_str(),
        predicted(k),
        empirical(k),
        ratio(k),
        100.0 * scatter(k));
    EXPECT_GT(ratio(k), c.min_ratio)
        << CaseName(c) << ": " << what << ": " << names[k] << ": predicted "
        << predicted(k) << " empirical " << empirical(k);
    EXPECT_LT(ratio(k), c.max_ratio)
        << CaseName(c) << ": " << what << ": " << names[k] << ": predicted "
        << predicted(k) << " empirical " << empirical(k);
  }
  return ratio;
}

// The rotation vector of an unknown is checked when its rotation is below
// this angle (deg); nearer a half turn the vector wraps (its sign flips).
constexpr double kMaxRotationVectorCheckDeg = 150.0;

// c.trials noisy data sets (0.1 deg / 1 mm camera noise) drawn from `rng`:
// the covariance's components of X and Y (tangent: a small rotation on the
// left, then translation) against the errors, then the report's rotation-
// vector sigmas (RotationVectorSigma, the left Jacobian's inverse at the
// estimate) against the rotation vectors' errors for the unknowns rotated by
// less than kMaxRotationVectorCheckDeg.
void CheckMonteCarloCase(const MonteCarloCase& c, std::mt19937_64* rng) {
  constexpr double kPi = 3.14159265358979323846;
  Spread tangent(12);
  Spread rotation_vector(6);
  bool check_vector[2] = {false, false};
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
    ASSERT_TRUE(m) << error;
    Options options;
    options.setup = c.setup;
    options.folds = 0;
    const std::vector<Rigid3>& b = m->measured.camera_from_target;
    const Result r = Calibrate(m->measured.base_from_gripper, b, options);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_TRUE(r.sigma_estimated);
    ASSERT_EQ(r.refined.covariance.rows(), 12) << r.refined.covariance_message;
    const Eigen::MatrixXd& cov = r.refined.covariance;
    tangent.Add(Error(r, *m), cov.diagonal());
    Eigen::VectorXd vector_error(6), vector_variance(6);
    const Rigid3* truth[2] = {&m->x, &m->y};
    const Rigid3* estimate[2] = {&r.refined.x, &r.refined.y};
    for (int u = 0; u < 2; ++u) {
      check_vector[u] = truth[u]->RotationVector().norm() <
                        kMaxRotationVectorCheckDeg * kPi / 180.0;
      vector_error.segment<3>(3 * u) =
          estimate[u]->RotationVector() - truth[u]->RotationVector();
      vector_variance.segment<3>(3 * u) =
          RotationVectorSigma(*estimate[u], cov.block<3, 3>(6 * u, 6 * u))
              .cwiseAbs2();
    }
    rotation_vector.Add(vector_error, vector_variance);
  }
  CheckSpread(c,
              "covariance",
              {"X rx",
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
               "Y tz"},
              tangent);
  // Only the unknowns whose rotation vector is checked.
  std::vector<std::string> names;
  std::vector<int> rows;
  for (int u = 0; u < 2; ++u) {
    if (!check_vector[u]) continue;
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      names.push_back(std::string(u == 0 ? "X" : "Y") + " rotation vector " +
                      axes[k]);
      rows.push_back(3 * u + k);
    }
  }
  Spread picked(static_cast<int>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    picked.sum_sq(k) = rotation_vector.sum_sq(rows[k]);
    picked.sum_var(k) = rotation_vector.sum_var(rows[k]);
    picked.sum_sigma(k) = rotation_vector.sum_sigma(rows[k]);
  }
  picked.trials = rotation_vector.trials;
  if (!rows.empty()) CheckSpread(c, "report's rotation vector", names, picked);
}

// With T trials an empirical sigma has a relative sampling error of about
// 1/sqrt(2T) = 5 % at T = 200: [0.8, 1.2] is 4 of those. Measured with
// kDefaultSeed: ratios 0.94-1.07 for all 24 components, 0.95-1.09 for the
// rotation vectors (0.91-1.04 before the 6 x 6 noise model of the covariance,
// which this noise, about the target only, does not need). (With the residual
// before commit 3326031, t_pred - t_meas, the camera's lateral translation was
// over-predicted by 1.26-1.54: rotation noise leaked into it through the
// target distance.)
void CheckMonteCarlo(HandEyeSetup setup) {
  MonteCarloCase c;
  c.setup = setup;
  c.trials = MonteCarloTrials();
  CheckMonteCarloCase(c, &Random());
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
// [0.85, 1.15]: at T = 400 trials the sampling error is 1/sqrt(2T) = 3.5 %,
// so the bounds are 4.2 of those. Measured with kDefaultSeed: 0.90-1.10 (with
// the scaled (J^T J)^-1 of the two scalar sigmas, before the 6 x 6 noise
// model: 0.86-1.62, X's lateral translation far too large; docs/handeye.md
// "Covariance"). The lowest, X's rotation with the camera noise about the
// camera, is about 0.94 at 1500 trials: the noise model is pooled over the
// stations and the lateral noise grows with the target's distance.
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
  CheckMonteCarloCase(c, &Random());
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
