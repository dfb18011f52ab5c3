// Monte-Carlo check of Calibrate's covariance: the predicted sigma of every
// component of X and Y against the spread of the errors over noisy data sets.
#include "core/geometry/rigid3.h"
#include "core/synthetic/robot_motions.h"
#include "problems/handeye/handeye.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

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

// With T trials an empirical sigma has a relative sampling error of about
// 1/sqrt(2T) = 5 % at T = 200: [0.8, 1.2] is 4 of those. Measured with
// kDefaultSeed: ratios 0.91-1.04 for all 24 components. (With the residual
// before commit 3326031, t_pred - t_meas, the camera's lateral translation was
// over-predicted by 1.26-1.54: rotation noise leaked into it through the
// target distance.)
void CheckMonteCarlo(HandEyeSetup setup) {
  const int trials = MonteCarloTrials();
  Vector12 sum_sq = Vector12::Zero();
  Vector12 sum_var = Vector12::Zero();
  for (int trial = 0; trial < trials; ++trial) {
    RobotMotionOptions o;
    o.setup = setup;
    o.num_stations = 20;
    o.camera_rotation_sigma_deg = 0.1;
    o.camera_translation_sigma_m = 0.001;
    std::string error;
    const auto m = SynthesizeRobotMotions(o, &Random(), &error);
    ASSERT_TRUE(m) << error;
    Options options;
    options.setup = setup;
    options.folds = 0;
    const std::vector<Rigid3>& b = m->measured.camera_from_target;
    const Result r = Calibrate(m->measured.base_from_gripper, b, options);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_TRUE(r.sigma_estimated);
    ASSERT_EQ(r.refined.covariance.rows(), 12) << r.refined.covariance_message;
    sum_sq += Error(r, *m).cwiseAbs2();
    sum_var += r.refined.covariance.diagonal();
  }
  const Vector12 empirical = (sum_sq / trials).cwiseSqrt();
  const Vector12 predicted = (sum_var / trials).cwiseSqrt();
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
  std::printf("%s predicted/empirical sigma over %d trials:\n",
              HandEyeSetupName(setup).c_str(),
              trials);
  for (int k = 0; k < 12; ++k)
    std::printf("  %s predicted %.4g empirical %.4g ratio %.3f\n",
                names[k],
                predicted(k),
                empirical(k),
                predicted(k) / empirical(k));
  for (int k = 0; k < 12; ++k) {
    EXPECT_GT(predicted(k) / empirical(k), 0.8)
        << names[k] << ": predicted " << predicted(k) << " empirical "
        << empirical(k);
    EXPECT_LT(predicted(k) / empirical(k), 1.2)
        << names[k] << ": predicted " << predicted(k) << " empirical "
        << empirical(k);
  }
}

TEST(CalibrateMonteCarlo, PredictedSigmaMatchesSpreadEyeInHand) {
  CheckMonteCarlo(HandEyeSetup::kEyeInHand);
}

TEST(CalibrateMonteCarlo, PredictedSigmaMatchesSpreadEyeToHand) {
  CheckMonteCarlo(HandEyeSetup::kEyeToHand);
}

}  // namespace
}  // namespace calib::handeye
