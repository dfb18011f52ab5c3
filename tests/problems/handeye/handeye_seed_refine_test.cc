// handeye::Seed and handeye::Refine called apart (issue 13, item 2): their
// composition is Calibrate, Refine converges from a start that is not the
// seed, Seed alone reports degenerate data and fills only the closed forms,
// and Refine flags planted outliers.
#include "core/geometry/rigid3.h"
#include "core/synthetic/robot_motions.h"
#include "problems/handeye/handeye.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

using calib::testing::Random;

constexpr double kDeg = M_PI / 180.0;
// Camera-pose noise of the noisy cases, per axis (handeye_test.cc's).
constexpr double kNoiseDeg = 0.1;
constexpr double kNoiseM = 0.001;
// Bound on a pose error in reported sigmas (the brief's 4): the rotation
// angle against the 3-D sigma sqrt(trace) of its rotation block, the
// translation distance likewise (for a Gaussian error, E[angle^2] = trace).
constexpr double kSigmas = 4.0;
// Noise-free data: the closed forms are exact up to round-off.
constexpr double kExactTol = 1e-9;

const HandEyeSetup kSetups[] = {HandEyeSetup::kEyeInHand,
                                HandEyeSetup::kEyeToHand};

RobotMotions Synthesize(HandEyeSetup setup,
                        int num_stations,
                        double noise_deg,
                        double noise_m,
                        RobotMotionKind kind = RobotMotionKind::kGeneral,
                        double corrupted_fraction = 0.0) {
  RobotMotionOptions o;
  o.setup = setup;
  o.kind = kind;
  o.num_stations = num_stations;
  o.camera_rotation_sigma_deg = noise_deg;
  o.camera_translation_sigma_m = noise_m;
  o.corrupted_fraction = corrupted_fraction;
  std::string error;
  const auto motions = SynthesizeRobotMotions(o, &Random(), &error);
  EXPECT_TRUE(motions.has_value()) << error;
  return motions ? *motions : RobotMotions();
}

Options OptionsFor(HandEyeSetup setup) {
  Options options;
  options.setup = setup;
  return options;
}

Eigen::Vector3d RandomDirection() {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()))
      .normalized();
}

bool SamePose(const Rigid3& a, const Rigid3& b) {
  return a.rotation.coeffs() == b.rotation.coeffs() &&
         a.translation == b.translation;
}

// X (block 0) or Y (block 1) of `estimate` within kSigmas of `truth`.
void ExpectWithinSigmas(const Estimate& estimate,
                        int block,
                        const Rigid3& truth,
                        const std::string& what) {
  ASSERT_EQ(estimate.covariance.rows(), 12) << estimate.covariance_message;
  const Rigid3& pose = block == 0 ? estimate.x : estimate.y;
  const int o = 6 * block;
  const double sigma_rad =
      std::sqrt(estimate.covariance.block<3, 3>(o, o).trace());
  const double sigma_m =
      std::sqrt(estimate.covariance.block<3, 3>(o + 3, o + 3).trace());
  const double angle_rad = RotationAngleBetween(pose.rotation, truth.rotation);
  const double distance_m = (pose.translation - truth.translation).norm();
  EXPECT_LT(angle_rad, kSigmas * sigma_rad)
      << what << ": " << angle_rad / kDeg << " deg off, sigma "
      << sigma_rad / kDeg << " deg";
  EXPECT_LT(distance_m, kSigmas * sigma_m)
      << what << ": " << distance_m * 1e3 << " mm off, sigma " << sigma_m * 1e3
      << " mm";
}

// 1. Calibrate is Seed then Refine: the same doubles, not merely close.
TEST(SeedRefine, RefineOfSeedIsCalibrate) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    // 10 % of the stations corrupted, so that the outlier rounds run too.
    const RobotMotions m = Synthesize(
        setup, 30, kNoiseDeg, kNoiseM, RobotMotionKind::kGeneral, 0.1);
    const auto& a = m.measured.base_from_gripper;
    const auto& b = m.measured.camera_from_target;
    const Options options = OptionsFor(setup);
    const Result calibrated = Calibrate(a, b, options);
    const Result seeded = Seed(a, b, options);
    ASSERT_TRUE(seeded.ok) << seeded.message;
    const Result refined = Refine(a, b, seeded, options);
    ASSERT_TRUE(calibrated.ok) << calibrated.message;
    ASSERT_TRUE(refined.ok) << refined.message;
    EXPECT_GE(refined.num_outliers, 3);

    EXPECT_EQ(refined.kept_seed, calibrated.kept_seed);
    EXPECT_TRUE(SamePose(refined.refined.x, calibrated.refined.x));
    EXPECT_TRUE(SamePose(refined.refined.y, calibrated.refined.y));
    ASSERT_EQ(refined.refined.covariance.rows(), 12);
    ASSERT_EQ(calibrated.refined.covariance.rows(), 12);
    EXPECT_TRUE((refined.refined.covariance.array() ==
                 calibrated.refined.covariance.array())
                    .all());
    EXPECT_EQ(refined.sigma_rotation_deg, calibrated.sigma_rotation_deg);
    EXPECT_EQ(refined.sigma_translation_m, calibrated.sigma_translation_m);
    EXPECT_EQ(refined.is_outlier, calibrated.is_outlier);
    EXPECT_EQ(refined.whitened_norms, calibrated.whitened_norms);
    EXPECT_EQ(refined.weights, calibrated.weights);
    EXPECT_EQ(refined.num_outliers, calibrated.num_outliers);
    EXPECT_EQ(refined.outlier_threshold, calibrated.outlier_threshold);
    ASSERT_EQ(refined.holdout_errors.size(), calibrated.holdout_errors.size());
    for (size_t i = 0; i < refined.holdout_errors.size(); ++i) {
      EXPECT_EQ(refined.holdout_errors[i].rotation_deg,
                calibrated.holdout_errors[i].rotation_deg);
      EXPECT_EQ(refined.holdout_errors[i].translation_mm,
                calibrated.holdout_errors[i].translation_mm);
    }
    EXPECT_EQ(refined.refined.rms_rotation_deg,
              calibrated.refined.rms_rotation_deg);
    EXPECT_EQ(refined.refined.rms_translation_mm,
              calibrated.refined.rms_translation_mm);
  }
}

// 2. Refine from a start that is not the seed: the kept seed's X turned by
// 2 deg about a random axis and moved by 10 mm in a random direction (35 and
// 15 of its 3-D sigmas: 0.056 deg, 0.7 mm with 30 stations) converges to the
// truth, and to the minimum it reaches from the seed.
TEST(SeedRefine, RefineFromAPerturbedStartConvergesToTheTruth) {
  // The minima from either start agree to a small fraction of a sigma:
  // Ceres' convergence tolerances, not the noise, set the difference
  // (measured: at most 1.5e-4 sigma over 13 data sets per setup).
  constexpr double kSameMinimumSigmas = 1e-3;
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const RobotMotions m = Synthesize(setup, 30, kNoiseDeg, kNoiseM);
    const auto& a = m.measured.base_from_gripper;
    const auto& b = m.measured.camera_from_target;
    const Options options = OptionsFor(setup);
    const Result seeded = Seed(a, b, options);
    ASSERT_TRUE(seeded.ok) << seeded.message;
    Result start = seeded;
    Rigid3& x = start.seeds[start.kept_seed].x;
    x = Rigid3(
        Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * kDeg, RandomDirection())) *
            x.rotation,
        x.translation + 0.010 * RandomDirection());
    const Rigid3 x_start = x;
    const Result from_start = Refine(a, b, start, options);
    ASSERT_TRUE(from_start.ok) << from_start.message;
    EXPECT_TRUE(SamePose(from_start.seeds[from_start.kept_seed].x, x_start));
    ExpectWithinSigmas(from_start.refined, 0, m.x, "X");
    ExpectWithinSigmas(from_start.refined, 1, m.y, "Y");
    // The start was far outside that: the test is not passed by not moving.
    EXPECT_GT(RotationAngleBetween(x_start.rotation, m.x.rotation), 1.5 * kDeg);

    const Result from_seed = Refine(a, b, seeded, options);
    ASSERT_TRUE(from_seed.ok) << from_seed.message;
    EXPECT_EQ(from_start.is_outlier, from_seed.is_outlier);
    const Eigen::MatrixXd& c = from_seed.refined.covariance;
    ASSERT_EQ(c.rows(), 12);
    const Estimate& e1 = from_start.refined;
    const Estimate& e2 = from_seed.refined;
    for (int block = 0; block < 2; ++block) {
      const Rigid3& p1 = block == 0 ? e1.x : e1.y;
      const Rigid3& p2 = block == 0 ? e2.x : e2.y;
      const int o = 6 * block;
      EXPECT_LT(RotationAngleBetween(p1.rotation, p2.rotation),
                kSameMinimumSigmas * std::sqrt(c.block<3, 3>(o, o).trace()))
          << (block == 0 ? "X" : "Y");
      EXPECT_LT(
          (p1.translation - p2.translation).norm(),
          kSameMinimumSigmas * std::sqrt(c.block<3, 3>(o + 3, o + 3).trace()))
          << (block == 0 ? "X" : "Y");
    }
  }
}

// 3. Seed alone: fails with the reason on pure translation and on 2
// stations; otherwise fills the closed forms and leaves the refined part
// empty.
TEST(SeedRefine, SeedAloneFailsOnPureTranslation) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const RobotMotions m = Synthesize(
        setup, 15, kNoiseDeg, kNoiseM, RobotMotionKind::kPureTranslation);
    const Result seeded = Seed(m.measured.base_from_gripper,
                               m.measured.camera_from_target,
                               OptionsFor(setup));
    EXPECT_FALSE(seeded.ok);
    EXPECT_NE(seeded.message.find("no closed form could be computed"),
              std::string::npos)
        << seeded.message;
    EXPECT_NE(seeded.message.find("rotate the gripper between stations"),
              std::string::npos)
        << seeded.message;
    EXPECT_EQ(seeded.kept_seed, -1);
    EXPECT_FALSE(seeded.refined.ok);
  }
}

TEST(SeedRefine, SeedAloneFailsOnTwoStations) {
  const RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 2, 0.0, 0.0);
  const Result seeded = Seed(
      m.measured.base_from_gripper, m.measured.camera_from_target, Options());
  EXPECT_FALSE(seeded.ok);
  EXPECT_NE(seeded.message.find("need at least 3 stations, got 2"),
            std::string::npos)
      << seeded.message;
  EXPECT_TRUE(seeded.seeds.empty());
  EXPECT_FALSE(seeded.refined.ok);
}

TEST(SeedRefine, SeedFillsTheClosedFormsAndLeavesTheRefinedPartEmpty) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const RobotMotions m = Synthesize(setup, 15, 0.0, 0.0);
    const Result seeded = Seed(m.measured.base_from_gripper,
                               m.measured.camera_from_target,
                               OptionsFor(setup));
    ASSERT_TRUE(seeded.ok) << seeded.message;
    ASSERT_EQ(seeded.seeds.size(), SeedNames(Mode::kAxxb).size());
    ASSERT_GE(seeded.kept_seed, 0);
    ASSERT_LT(seeded.kept_seed, static_cast<int>(seeded.seeds.size()));
    for (const Estimate& e : seeded.seeds) {
      ASSERT_TRUE(e.ok) << e.name << ": " << e.message;
      EXPECT_LT(RotationAngleBetween(e.x.rotation, m.x.rotation), kExactTol)
          << e.name;
      EXPECT_LT((e.x.translation - m.x.translation).norm(), kExactTol)
          << e.name;
      EXPECT_LT(RotationAngleBetween(e.y.rotation, m.y.rotation), kExactTol)
          << e.name;
      EXPECT_LT((e.y.translation - m.y.translation).norm(), kExactTol)
          << e.name;
      EXPECT_EQ(e.errors.size(), 15u) << e.name;
    }
    EXPECT_TRUE(seeded.diversity.ok) << seeded.diversity.warning;
    EXPECT_GT(seeded.diversity.num_pairs, 0);

    EXPECT_FALSE(seeded.refined.ok);
    EXPECT_TRUE(seeded.refined.name.empty());
    EXPECT_EQ(seeded.refined.covariance.size(), 0);
    EXPECT_TRUE(seeded.refined.errors.empty());
    EXPECT_TRUE(seeded.is_outlier.empty());
    EXPECT_TRUE(seeded.whitened_norms.empty());
    EXPECT_TRUE(seeded.weights.empty());
    EXPECT_TRUE(seeded.holdout_errors.empty());
    EXPECT_EQ(seeded.num_outliers, 0);
    EXPECT_TRUE(seeded.solver_runs.empty());
  }
}

// 4. 10 % of the stations with a 20 deg rotation error (200 of the camera
// noise's sigmas) about a random axis, applied on the left of
// camera_from_target: Refine from the seed flags every one, at most 1 % of
// the clean stations, and stays within 4 sigma of the truth. 200 stations, so
// that 1 % of the clean ones is a whole station (P(chi_6 > 5) = 3e-4 each).
// Measured over 9 data sets per setup (the default seed and 1-8): planted
// whitened norms >= 200 against the threshold 5, no clean station flagged,
// the worst error 1.8 sigma (2.0 in the perturbed-start case).
TEST(SeedRefine, RefineFlagsPlantedOutliersAndStaysOnTheTruth) {
  constexpr int kStations = 200;
  constexpr double kMaxCleanFlaggedFraction = 0.01;  // the brief's bound
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(HandEyeSetupName(setup));
    const RobotMotions m = Synthesize(setup, kStations, kNoiseDeg, kNoiseM);
    const auto& a = m.measured.base_from_gripper;
    std::vector<Rigid3> b = m.measured.camera_from_target;
    std::vector<int> order(kStations);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), Random());
    std::vector<bool> planted(kStations, false);
    for (int k = 0; k < kStations / 10; ++k) {
      const int i = order[k];
      planted[i] = true;
      b[i] = Rigid3(Eigen::Quaterniond(
                        Eigen::AngleAxisd(20.0 * kDeg, RandomDirection())),
                    Eigen::Vector3d::Zero()) *
             b[i];
    }
    const Options options = OptionsFor(setup);
    const Result seeded = Seed(a, b, options);
    ASSERT_TRUE(seeded.ok) << seeded.message;
    const Result result = Refine(a, b, seeded, options);
    ASSERT_TRUE(result.ok) << result.message;
    ASSERT_EQ(result.is_outlier.size(), static_cast<size_t>(kStations));
    int num_clean = 0, clean_flagged = 0;
    for (int i = 0; i < kStations; ++i) {
      if (planted[i]) {
        EXPECT_TRUE(result.is_outlier[i])
            << "station " << i << " whitened norm " << result.whitened_norms[i];
      } else {
        ++num_clean;
        clean_flagged += result.is_outlier[i];
      }
    }
    EXPECT_LE(clean_flagged, kMaxCleanFlaggedFraction * num_clean)
        << clean_flagged << " of " << num_clean << " clean stations flagged";
    ExpectWithinSigmas(result.refined, 0, m.x, "X");
    ExpectWithinSigmas(result.refined, 1, m.y, "Y");
  }
}

}  // namespace
}  // namespace calib::handeye
