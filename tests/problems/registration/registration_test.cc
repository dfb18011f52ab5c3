#include "problems/registration/registration.h"

#include "core/geometry/rigid3.h"
#include "core/synthetic/point_pairs.h"
#include "problems/registration/registration_report.h"
#include "tests/testing/random.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace calib::registration {
namespace {

using calib::testing::Random;
using ::testing::HasSubstr;
using ::testing::Not;

// The 6-vector [rotation vector of R_est R_true^-1 (rad, target frame), t_est -
// t_true (m)]: the error in the parametrisation of Estimate::covariance.
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3& estimate,
                                      const Rigid3& truth) {
  Eigen::Matrix<double, 6, 1> error;
  error.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                                 truth.rotation.conjugate());
  error.tail<3>() = estimate.translation - truth.translation;
  return error;
}

struct Dataset {
  PointPairs pairs;
  std::vector<bool> is_outlier;
  Rigid3 truth;
};

Dataset MakeDataset(int num_pairs, double noise_m, double outlier_fraction) {
  SyntheticPointPairsOptions options;
  options.num_pairs = num_pairs;
  Dataset data;
  data.truth = options.target_from_source;
  data.pairs = SynthesizePointPairs(options, &Random());
  PointPairNoiseOptions noise;
  noise.noise_sigma_m = noise_m;
  noise.outlier_fraction = outlier_fraction;
  SynthesizePointPairNoise(noise, &Random(), &data.pairs, &data.is_outlier);
  for (int i = 0; i < data.pairs.size(); ++i)
    data.pairs.line_numbers[i] = i + 1;
  return data;
}

TEST(Register, ExactOnNoiseFreeData) {
  // Noise-free pairs: both estimates must be the truth to rounding of
  // metre-sized sums.
  constexpr double kNoiseFreeTol = 1e-9;
  const Dataset data = MakeDataset(40, 0.0, 0.0);
  const Result result = Register(data.pairs, Options());
  ASSERT_TRUE(result.ok) << result.message;
  for (const Estimate* e : {&result.closed_form, &result.refined}) {
    EXPECT_LT(RotationAngleBetween(e->target_from_source.rotation,
                                   data.truth.rotation),
              kNoiseFreeTol);
    EXPECT_LT(
        (e->target_from_source.translation - data.truth.translation).norm(),
        kNoiseFreeTol);
  }
  EXPECT_EQ(result.num_outliers, 0);
}

TEST(Register, ExactPairsFlagNoOutlierAndLeaveOutNoNanColumn) {
  // robot = camera + (1, 2, 3), no noise: valid input. With 3 pairs no pair
  // can be left out (2 cannot fix a transform): the report has no
  // leave-one-out column and says why; with 4 or 10 every pair has one.
  const std::vector<Eigen::Vector3d> camera = {{0, 0, 0},
                                               {1, 0, 0},
                                               {0, 1, 0},
                                               {0, 0, 1},
                                               {0.3, -0.2, 0.7},
                                               {-0.5, 0.4, 0.1},
                                               {0.9, 0.8, -0.3},
                                               {0.2, 0.6, 0.5},
                                               {-0.7, -0.1, 0.4},
                                               {0.4, 0.3, -0.8}};
  for (const int n : {3, 4, 10}) {
    SCOPED_TRACE(n);
    PointPairs pairs;
    for (int i = 0; i < n; ++i) {
      pairs.source.push_back(camera[i]);
      pairs.target.push_back(camera[i] + Eigen::Vector3d(1, 2, 3));
      pairs.line_numbers.push_back(i + 1);
    }
    const Result result = Register(pairs, Options());
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_EQ(result.num_outliers, 0);
    const Report report = MakeReport(pairs, result, ReportOptions());
    const auto pairs_table = std::find_if(
        report.tables.begin(), report.tables.end(), [](const ReportTable& t) {
          return t.name == "pairs";
        });
    ASSERT_NE(pairs_table, report.tables.end());
    const ReportTable& table = *pairs_table;
    const bool has_loo =
        std::find(table.columns.begin(),
                  table.columns.end(),
                  "leave_one_out_error_mm") != table.columns.end();
    EXPECT_EQ(has_loo, n > 3);
    if (n == 3) {
      EXPECT_THAT(table.caption,
                  HasSubstr("no leave-one-out error: with 3 pairs, the others "
                            "cannot fix a transform when one is left out"));
    }
    for (const std::vector<double>& row : table.values) {
      EXPECT_EQ(row.size(), table.columns.size());
      for (const double value : row) EXPECT_TRUE(std::isfinite(value));
    }
    EXPECT_TRUE(report.outliers.empty());
  }
}

TEST(Register, DegenerateInputIsReportedNotCrashed) {
  PointPairs pairs;
  pairs.source = {{0, 0, 1}, {0.1, 0, 1}};
  pairs.target = pairs.source;
  Options options;
  options.source_name = "camera";
  options.target_name = "robot";
  Result result = Register(pairs, options);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("at least 3"), std::string::npos)
      << result.message;

  pairs.source = {
      {0, 0, 1}, {0.1, 0, 1}, {0.2, 0, 1}, {0.3, 0, 1}};  // on a line
  pairs.target = {{0, 0, 1}, {0, 0.1, 1}, {0, 0.2, 1}, {0, 0.4, 1}};
  result = Register(pairs, options);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("camera points are collinear"),
            std::string::npos)
      << result.message;

  pairs.source = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  pairs.target = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  result = Register(pairs, options);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("coincide"), std::string::npos)
      << result.message;
}

TEST(Register, NearlyCollinearSetsAreNamedNotCalledNonCorresponding) {
  // Points on a line, rounded to 0.1 mm: off the exact line by rounding, so
  // CheckPointSet passes, but the cross-covariance has rank < 2. The message
  // names the set and its spreads, not the correspondences.
  PointPairs pairs;
  const Eigen::Vector3d direction(0.3, 0.7, 0.2);
  const Rigid3 truth(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(0.1, -0.2, 0.3));
  const auto round = [](const Eigen::Vector3d& p) {
    return Eigen::Vector3d((p * 1e4).array().round() / 1e4);
  };
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p =
        Eigen::Vector3d(0.01, 0, 0.5) + 0.0137 * i * direction;
    pairs.source.push_back(round(p));
    pairs.target.push_back(round(truth * p));
  }
  Options options;
  options.source_name = "camera";
  options.target_name = "robot";
  Result result = Register(pairs, options);
  ASSERT_FALSE(result.ok);
  EXPECT_THAT(result.message,
              HasSubstr("points are nearly collinear (principal spreads "));
  EXPECT_THAT(result.message, Not(HasSubstr("do not correspond")));

  // Exactly collinear: CheckPointSet's message, with the spreads.
  pairs.source = {{0, 0, 1}, {0.1, 0, 1}, {0.2, 0, 1}, {0.3, 0, 1}};
  pairs.target = pairs.source;
  result = Register(pairs, options);
  ASSERT_FALSE(result.ok);
  EXPECT_THAT(
      result.message,
      HasSubstr(
          "camera points are collinear: a rotation about their line is not "
          "determined; add points off that line (principal spreads 0.112, "));

  // A thin but genuinely 3-D set (1 % across) registers.
  pairs.source.clear();
  pairs.target.clear();
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p =
        0.0137 * i * direction +
        Eigen::Vector3d(0.002 * (i % 3), 0.002 * (i % 5), 0.002 * (i % 7));
    pairs.source.push_back(p);
    pairs.target.push_back(truth * p);
  }
  result = Register(pairs, options);
  ASSERT_TRUE(result.ok) << result.message;
}

TEST(Register, OutliersDoNotMoveTheRefinedResult) {
  // 40 pairs, 1 mm noise, 10 % gross errors of 20-100 mm.
  const Dataset data = MakeDataset(40, 0.001, 0.1);
  const Result result = Register(data.pairs, Options());
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.refined.covariance.rows(), 6);
  const Eigen::Matrix<double, 6, 1> sigma =
      result.refined.covariance.diagonal().cwiseSqrt();
  const Eigen::Matrix<double, 6, 1> refined_error =
      PoseError(result.refined.target_from_source, data.truth);
  const Eigen::Matrix<double, 6, 1> closed_error =
      PoseError(result.closed_form.target_from_source, data.truth);
  // Each parameter within 3 of its predicted sigmas (Gaussian: 99.7 % each).
  for (int k = 0; k < 6; ++k) {
    EXPECT_LT(std::abs(refined_error(k)), 3.0 * sigma(k)) << "parameter " << k;
  }
  // The closed form is pulled far away by the outliers: some parameter beyond 3
  // sigma.
  EXPECT_GT((closed_error.cwiseQuotient(sigma)).cwiseAbs().maxCoeff(), 3.0);

  // Every gross error (>= 20 mm = 20 sigma) is flagged, at its line, and few
  // clean pairs are.
  int false_alarms = 0;
  for (int i = 0; i < data.pairs.size(); ++i) {
    if (data.is_outlier[i]) {
      EXPECT_TRUE(result.is_outlier[i])
          << "line " << data.pairs.line_numbers[i];
    } else if (result.is_outlier[i]) {
      ++false_alarms;
    }
  }
  EXPECT_LE(false_alarms, 1);
  // The estimated sigma of the inliers is the noise (1 mm) within its sampling
  // error
  // (~ 1/sqrt(2 * 3 * 36) = 7 %; 4 of those).
  EXPECT_NEAR(result.sigma_m, 0.001, 0.0003);
}

TEST(Register, RobustErrorStaysCloseToTheCleanError) {
  // Same inliers with and without 20 % gross outliers, over many trials: the
  // RMS error of the refined estimate grows by at most 1.5x, while the closed
  // form's grows many times.
  constexpr int kTrials = 40;
  double clean_rot = 0, clean_t = 0, dirty_rot = 0, dirty_t = 0, closed_rot = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    Dataset clean = MakeDataset(40, 0.001, 0.0);
    Dataset dirty = clean;
    PointPairNoiseOptions outliers;
    outliers.noise_sigma_m = 0.0;
    outliers.outlier_fraction = 0.2;
    SynthesizePointPairNoise(
        outliers, &Random(), &dirty.pairs, &dirty.is_outlier);
    const Result a = Register(clean.pairs, Options());
    const Result b = Register(dirty.pairs, Options());
    ASSERT_TRUE(a.ok && b.ok);
    const auto ea = PoseError(a.refined.target_from_source, clean.truth);
    const auto eb = PoseError(b.refined.target_from_source, clean.truth);
    const auto ec = PoseError(b.closed_form.target_from_source, clean.truth);
    clean_rot += ea.head<3>().squaredNorm();
    clean_t += ea.tail<3>().squaredNorm();
    dirty_rot += eb.head<3>().squaredNorm();
    dirty_t += eb.tail<3>().squaredNorm();
    closed_rot += ec.head<3>().squaredNorm();
  }
  std::printf(
      "RMS error with 20%% outliers / clean: refined rotation %.3f, "
      "translation %.3f; "
      "closed form rotation %.1f\n",
      std::sqrt(dirty_rot / clean_rot),
      std::sqrt(dirty_t / clean_t),
      std::sqrt(closed_rot / clean_rot));
  EXPECT_LT(std::sqrt(dirty_rot / clean_rot), 1.5);
  EXPECT_LT(std::sqrt(dirty_t / clean_t), 1.5);
  EXPECT_GT(std::sqrt(closed_rot / clean_rot), 3.0);
}

TEST(Register, WithScaleRecoversASimilarity) {
  constexpr double kNoiseFreeTol = 1e-9;
  Dataset data = MakeDataset(30, 0.0, 0.0);
  for (Eigen::Vector3d& t : data.pairs.target)
    t = 1.7 * (t - data.truth.translation) + data.truth.translation;
  Options options;
  options.with_scale = true;
  const Result result = Register(data.pairs, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_NEAR(result.closed_form.scale, 1.7, kNoiseFreeTol);
  EXPECT_NEAR(result.refined.scale, 1.7, kNoiseFreeTol);
  EXPECT_EQ(result.refined.covariance.rows(), 7);
}

TEST(Register, LeaveOneOutErrorIsAnHonestPredictionError) {
  // For Gaussian noise sigma the expected squared prediction error of a
  // held-out pair is 3 sigma^2 (its own noise) plus the fit's error there,
  // slightly more: check the RMS is within [1, 1.3] sqrt(3) sigma.
  const Dataset data = MakeDataset(200, 0.001, 0.0);
  const Result result = Register(data.pairs, Options());
  ASSERT_TRUE(result.ok);
  EXPECT_GT(result.loo_rms_error_m, 0.92 * std::sqrt(3.0) * 0.001);
  EXPECT_LT(result.loo_rms_error_m, 1.10 * std::sqrt(3.0) * 0.001);
  EXPECT_GT(result.loo_rms_error_m, result.inlier_rms_error_m);
}

// 200 trials by default; the environment variable CALIB_MONTE_CARLO_TRIALS
// sets more (ctest's `slow` label runs 1000).
int MonteCarloTrials() {
  const char* value = std::getenv("CALIB_MONTE_CARLO_TRIALS");
  const int trials = value != nullptr ? std::atoi(value) : 0;
  return trials > 0 ? trials : 200;
}

// Predicted sigma vs the empirical spread of the estimate over noisy trials
// (mrcal's test-projection-uncertainty.py idea). With T trials the sampling
// error of an empirical sigma is about 1/sqrt(2T): 5 % at T = 200, 2.2 % at T =
// 1000; the bound of 15 % leaves room for that plus the first-order
// approximations.
void CheckMonteCarlo(const Options& options,
                     double noise_m,
                     double outlier_fraction,
                     double max_ratio = 1.15) {
  const int trials = MonteCarloTrials();
  constexpr double kSigmaRelTol = 0.15;
  Eigen::Matrix<double, 6, 1> sum_squared_error =
      Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> sum_predicted_variance =
      Eigen::Matrix<double, 6, 1>::Zero();
  for (int trial = 0; trial < trials; ++trial) {
    const Dataset data = MakeDataset(40, noise_m, outlier_fraction);
    const Result result = Register(data.pairs, options);
    ASSERT_TRUE(result.ok) << result.message;
    ASSERT_EQ(result.refined.covariance.rows(), 6)
        << result.refined.covariance_message;
    const auto error = PoseError(result.refined.target_from_source, data.truth);
    sum_squared_error += error.cwiseAbs2();
    sum_predicted_variance += result.refined.covariance.diagonal();
  }
  const Eigen::Matrix<double, 6, 1> empirical =
      (sum_squared_error / trials).cwiseSqrt();
  const Eigen::Matrix<double, 6, 1> predicted =
      (sum_predicted_variance / trials).cwiseSqrt();
  const char* names[] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  std::printf("predicted/empirical sigma over %d trials:", trials);
  for (int k = 0; k < 6; ++k)
    std::printf(" %s %.3f", names[k], predicted(k) / empirical(k));
  std::printf("\n");
  for (int k = 0; k < 6; ++k) {
    EXPECT_GT(predicted(k) / empirical(k), 1.0 - kSigmaRelTol)
        << names[k] << ": predicted " << predicted(k) << " empirical "
        << empirical(k);
    EXPECT_LT(predicted(k) / empirical(k), max_ratio)
        << names[k] << ": predicted " << predicted(k) << " empirical "
        << empirical(k);
  }
}

TEST(RegistrationMonteCarlo, PredictedSigmaMatchesSpreadDefaultOptions) {
  CheckMonteCarlo(Options(), 0.001, 0.0);
}

TEST(RegistrationMonteCarlo, PredictedSigmaMatchesSpreadWithOutliers) {
  CheckMonteCarlo(Options(), 0.001, 0.1);
}

TEST(RegistrationMonteCarlo, PredictedSigmaMatchesSpreadKnownSigmaCauchy) {
  Options options;
  options.sigma_m = 0.001;
  CheckMonteCarlo(options, 0.001, 0.1);
}

TEST(RegistrationMonteCarlo, PredictedSigmaMatchesSpreadTightLossScale) {
  // A loss scale of half the noise: every inlier is on the robust part, where a
  // covariance that assumes all blocks behave alike was 20 % overconfident.
  // The sandwich is never overconfident here, but with 40 pairs its estimate
  // of the curvature H is noisy and E[H^-1] > E[H]^-1 makes it conservative,
  // with a heavy tail (measured 1.17-1.29 over 200 trials, 1.32-1.53 over
  // 1000): the guarantee tested is "not overconfident by more than 15 %", with
  // 2x as a sanity bound above. calib_handeye warns about such loss scales.
  Options options;
  options.loss_scale_m = 0.0005;
  CheckMonteCarlo(options, 0.001, 0.0, /*max_ratio=*/2.0);
}

TEST(RegistrationMonteCarlo, PredictedSigmaMatchesSpreadKnownSigmaNoLoss) {
  Options options;
  options.loss = LossType::kNone;
  options.sigma_m = 0.001;
  CheckMonteCarlo(options, 0.001, 0.0);
}

}  // namespace
}  // namespace calib::registration
