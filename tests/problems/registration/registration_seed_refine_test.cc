// registration::Seed and registration::Refine called apart (issue 13, item
// 2): their composition is Register, Refine converges from a start that is
// not the seed, Seed alone reports degenerate data and returns only the
// closed form, and Refine flags planted outliers.
#include "core/geometry/rigid3.h"
#include "core/synthetic/point_pairs.h"
#include "problems/registration/registration.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib::registration {
namespace {

using calib::testing::Random;

constexpr double kDeg = M_PI / 180.0;
// Point noise of the noisy cases, per coordinate (m): registration_test.cc's.
constexpr double kNoiseM = 0.001;
// Bound on the pose error in reported sigmas (the brief's 4): the rotation
// angle against the 3-D sigma sqrt(trace) of the rotation block, the
// translation distance likewise (for a Gaussian error, E[angle^2] = trace).
constexpr double kSigmas = 4.0;
// Noise-free data: the closed form is exact up to the round-off of
// metre-sized sums.
constexpr double kNoiseFreeTol = 1e-9;

struct Dataset {
  PointPairs pairs;
  std::vector<bool> is_outlier;
  Rigid3 truth;
};

// core/synthetic's pairs (source points in a 0.5 x 0.4 x 0.3 m box 0.8 m in
// front of the camera, the lab's robot_from_camera), noise on the source
// points, exactly round(outlier_fraction * n) of them moved by outlier_m.
Dataset MakeDataset(int num_pairs,
                    double noise_m,
                    double outlier_fraction = 0.0,
                    double outlier_m = 0.0) {
  SyntheticPointPairsOptions options;
  options.num_pairs = num_pairs;
  Dataset data;
  data.truth = options.target_from_source;
  data.pairs = SynthesizePointPairs(options, &Random());
  PointPairNoiseOptions noise;
  noise.noise_sigma_m = noise_m;
  noise.outlier_fraction = outlier_fraction;
  noise.outlier_min_m = outlier_m;
  noise.outlier_max_m = outlier_m;
  SynthesizePointPairNoise(noise, &Random(), &data.pairs, &data.is_outlier);
  for (int i = 0; i < data.pairs.size(); ++i)
    data.pairs.line_numbers[i] = i + 1;
  return data;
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

bool SameMatrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.array() == b.array()).all();
}

void ExpectWithinSigmas(const Estimate& estimate, const Rigid3& truth) {
  ASSERT_EQ(estimate.covariance.rows(), 6) << estimate.covariance_message;
  const double sigma_rad =
      std::sqrt(estimate.covariance.block<3, 3>(0, 0).trace());
  const double sigma_m =
      std::sqrt(estimate.covariance.block<3, 3>(3, 3).trace());
  const Rigid3& pose = estimate.target_from_source;
  const double angle_rad = RotationAngleBetween(pose.rotation, truth.rotation);
  const double distance_m = (pose.translation - truth.translation).norm();
  EXPECT_LT(angle_rad, kSigmas * sigma_rad)
      << angle_rad / kDeg << " deg off, sigma " << sigma_rad / kDeg << " deg";
  EXPECT_LT(distance_m, kSigmas * sigma_m)
      << distance_m * 1e3 << " mm off, sigma " << sigma_m * 1e3 << " mm";
}

// 1. Register is Seed then Refine: the same doubles, not merely close.
TEST(SeedRefine, RefineOfSeedIsRegister) {
  // 10 % gross errors, so that the outlier flags run too.
  const Dataset data = MakeDataset(40, kNoiseM, 0.1, 0.05);
  const Options options;
  const Result registered = Register(data.pairs, options);
  std::string why;
  const std::optional<Estimate> seed = Seed(data.pairs, options, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  const Result refined = Refine(data.pairs, *seed, options);
  ASSERT_TRUE(registered.ok) << registered.message;
  ASSERT_TRUE(refined.ok) << refined.message;
  EXPECT_GE(refined.num_outliers, 4);

  EXPECT_TRUE(SamePose(refined.closed_form.target_from_source,
                       registered.closed_form.target_from_source));
  EXPECT_TRUE(SameMatrix(refined.closed_form.covariance,
                         registered.closed_form.covariance));
  EXPECT_TRUE(SamePose(refined.refined.target_from_source,
                       registered.refined.target_from_source));
  EXPECT_EQ(refined.refined.scale, registered.refined.scale);
  EXPECT_TRUE(
      SameMatrix(refined.refined.covariance, registered.refined.covariance));
  EXPECT_EQ(refined.refined.errors_m, registered.refined.errors_m);
  EXPECT_EQ(refined.sigma_m, registered.sigma_m);
  EXPECT_EQ(refined.loss_scale_m, registered.loss_scale_m);
  EXPECT_EQ(refined.outlier_threshold_m, registered.outlier_threshold_m);
  EXPECT_EQ(refined.weights, registered.weights);
  EXPECT_EQ(refined.is_outlier, registered.is_outlier);
  EXPECT_EQ(refined.num_outliers, registered.num_outliers);
  ASSERT_EQ(refined.loo_errors_m.size(), registered.loo_errors_m.size());
  for (size_t i = 0; i < refined.loo_errors_m.size(); ++i) {
    // NaN (not computed) equals NaN here.
    EXPECT_TRUE(refined.loo_errors_m[i] == registered.loo_errors_m[i] ||
                (std::isnan(refined.loo_errors_m[i]) &&
                 std::isnan(registered.loo_errors_m[i])))
        << i;
  }
  EXPECT_EQ(refined.loo_rms_error_m, registered.loo_rms_error_m);
  EXPECT_EQ(refined.num_refinement_stages, registered.num_refinement_stages);
}

// 2. Refine from a start that is not the seed: the seed turned by 3 deg
// about a random axis (on the left, in the target frame) and moved by 5 cm in
// a random direction converges to the truth, and to the minimum it reaches
// from the seed.
TEST(SeedRefine, RefineFromAPerturbedStartConvergesToTheTruth) {
  // Both starts end within a small fraction of a sigma of each other, though
  // not at one minimum: the robust fit is kept (kRobustSandwich), and its
  // Cauchy scale is re-estimated from the first robust stage's residuals,
  // which depend on the start (measured: up to 1.3e-2 sigma over 21 data
  // sets, against 1.5e-4 for hand-eye and 4e-6 for intrinsics, whose final
  // fit is least squares on the inliers).
  constexpr double kSameMinimumSigmas = 0.05;
  const Dataset data = MakeDataset(40, kNoiseM);
  const Options options;
  std::string why;
  const std::optional<Estimate> seed = Seed(data.pairs, options, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  Estimate start = *seed;
  Rigid3& pose = start.target_from_source;
  pose = Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * kDeg, RandomDirection())) *
          pose.rotation,
      pose.translation + 0.05 * RandomDirection());
  const Result from_start = Refine(data.pairs, start, options);
  ASSERT_TRUE(from_start.ok) << from_start.message;
  EXPECT_TRUE(SamePose(from_start.closed_form.target_from_source, pose));
  ExpectWithinSigmas(from_start.refined, data.truth);
  EXPECT_GT(RotationAngleBetween(pose.rotation, data.truth.rotation),
            2.5 * kDeg);

  const Result from_seed = Refine(data.pairs, *seed, options);
  ASSERT_TRUE(from_seed.ok) << from_seed.message;
  EXPECT_EQ(from_start.is_outlier, from_seed.is_outlier);
  const Eigen::MatrixXd& c = from_seed.refined.covariance;
  ASSERT_EQ(c.rows(), 6);
  const Rigid3& p1 = from_start.refined.target_from_source;
  const Rigid3& p2 = from_seed.refined.target_from_source;
  EXPECT_LT(RotationAngleBetween(p1.rotation, p2.rotation),
            kSameMinimumSigmas * std::sqrt(c.block<3, 3>(0, 0).trace()));
  EXPECT_LT((p1.translation - p2.translation).norm(),
            kSameMinimumSigmas * std::sqrt(c.block<3, 3>(3, 3).trace()));
}

// 3. Seed alone: std::nullopt with the reason on collinear points; otherwise
// the closed form, which is all Seed returns (an Estimate: there is no
// refined part to leave empty), and which Refine reports unchanged as
// Result::closed_form.
TEST(SeedRefine, SeedAloneFailsOnCollinearPoints) {
  PointPairs pairs;
  for (int i = 0; i < 10; ++i) {
    pairs.source.push_back(Eigen::Vector3d(0.05 * i, 0.02 * i, 1.0 - 0.01 * i));
    pairs.target.push_back(Eigen::Vector3d(0.3 + 0.01 * (i % 3), 0.1 * i, 0.2));
  }
  pairs.line_numbers.assign(10, 0);
  Options options;
  options.source_name = "camera";
  options.target_name = "robot";
  std::string why;
  const std::optional<Estimate> seed = Seed(pairs, options, &why);
  EXPECT_FALSE(seed.has_value());
  EXPECT_NE(why.find("camera points are collinear"), std::string::npos) << why;
}

TEST(SeedRefine, SeedReturnsTheClosedForm) {
  const Dataset exact = MakeDataset(40, 0.0);
  std::string why;
  const std::optional<Estimate> seed = Seed(exact.pairs, Options(), &why);
  ASSERT_TRUE(seed.has_value()) << why;
  EXPECT_LT(RotationAngleBetween(seed->target_from_source.rotation,
                                 exact.truth.rotation),
            kNoiseFreeTol);
  EXPECT_LT(
      (seed->target_from_source.translation - exact.truth.translation).norm(),
      kNoiseFreeTol);
  EXPECT_EQ(seed->scale, 1.0);
  ASSERT_EQ(seed->errors_m.size(), 40u);
  EXPECT_LT(seed->rms_error_m, kNoiseFreeTol);

  // On noisy data it carries its least-squares covariance, and Refine keeps
  // it bit for bit as the closed form.
  const Dataset noisy = MakeDataset(40, kNoiseM);
  const std::optional<Estimate> noisy_seed = Seed(noisy.pairs, Options(), &why);
  ASSERT_TRUE(noisy_seed.has_value()) << why;
  ASSERT_EQ(noisy_seed->covariance.rows(), 6) << noisy_seed->covariance_message;
  ExpectWithinSigmas(*noisy_seed, noisy.truth);
  const Result refined = Refine(noisy.pairs, *noisy_seed, Options());
  ASSERT_TRUE(refined.ok) << refined.message;
  EXPECT_TRUE(SamePose(refined.closed_form.target_from_source,
                       noisy_seed->target_from_source));
  EXPECT_TRUE(
      SameMatrix(refined.closed_form.covariance, noisy_seed->covariance));
  EXPECT_EQ(refined.closed_form.errors_m, noisy_seed->errors_m);
}

// 4. 10 % of the pairs moved by 0.5 m (500 sigma): Refine from the seed flags
// every one, at most 1 % of the clean pairs, and stays within 4 sigma of the
// truth. 1000 pairs, so that 1 % of the clean ones is 9 pairs (P(chi_3 > 4) =
// 1.1e-3 each at the true sigma: 1 expected). Measured over 21 data sets
// (the default seed and 1-20): every planted pair flagged, 0-3 clean ones,
// the worst error 1.6 sigma (2.8 over all the cases of this file).
TEST(SeedRefine, RefineFlagsPlantedOutliersAndStaysOnTheTruth) {
  constexpr double kMaxCleanFlaggedFraction = 0.01;  // the brief's bound
  constexpr int kPairs = 1000;
  const Dataset data = MakeDataset(kPairs, kNoiseM, 0.1, 0.5);
  const Options options;
  std::string why;
  const std::optional<Estimate> seed = Seed(data.pairs, options, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  const Result result = Refine(data.pairs, *seed, options);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.is_outlier.size(), static_cast<size_t>(kPairs));
  int num_planted = 0, num_clean = 0, clean_flagged = 0;
  for (int i = 0; i < data.pairs.size(); ++i) {
    if (data.is_outlier[i]) {
      ++num_planted;
      EXPECT_TRUE(result.is_outlier[i])
          << "line " << data.pairs.line_numbers[i] << " error "
          << result.refined.errors_m[i];
    } else {
      ++num_clean;
      clean_flagged += result.is_outlier[i];
    }
  }
  EXPECT_EQ(num_planted, kPairs / 10);
  EXPECT_LE(clean_flagged, kMaxCleanFlaggedFraction * num_clean)
      << clean_flagged << " of " << num_clean << " clean pairs flagged";
  ExpectWithinSigmas(result.refined, data.truth);
}

}  // namespace
}  // namespace calib::registration
