// Tests of SolveStaged (core/optim/staged_solve.h) on the smallest problem
// that has every part: the location mu of 2-D points x_i = mu + noise (sigma
// per axis), with gross outliers. Ground truth: the estimate, the flags, the
// sigma and the covariance sigma^2 / n are known in closed form.
#include "core/optim/staged_solve.h"

#include "core/optim/robust_scale.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// Floor of the estimated sigma: noise-free data still whitens finitely.
constexpr double kMinSigma = 1e-12;

struct LocationResidual {
  LocationResidual(const Eigen::Vector2d& x, double sigma)
      : x_(x), sigma_(sigma) {}
  template <typename T>
  bool operator()(const T* mu, T* residual) const {
    residual[0] = (T(x_.x()) - mu[0]) / T(sigma_);
    residual[1] = (T(x_.y()) - mu[1]) / T(sigma_);
    return true;
  }
  Eigen::Vector2d x_;
  double sigma_;
};

// The location problem: one 2-D residual per point, sigma estimated robustly
// (median) or from the inliers' RMS with n - 2 degrees of freedom.
class LocationProblem : public StagedProblem {
 public:
  LocationProblem(std::vector<Eigen::Vector2d> points,
                  const Eigen::Vector2d& seed,
                  double sigma)
      : points_(std::move(points)), mu_(seed), sigma_(sigma) {}

  int NumObservations() const override {
    return static_cast<int>(points_.size());
  }
  int ResidualSize(int) const override { return 2; }
  int NumFreeParameters() const override { return 2; }
  void AddParameterBlocks(ceres::Problem* problem) override {
    problem->AddParameterBlock(mu_.data(), 2);
  }
  void AddResidualBlock(int i,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<LocationResidual, 2, 2>(
            new LocationResidual(points_[i], sigma_)),
        loss,
        mu_.data());
  }
  double WhitenedNorm(int i) const override {
    return (points_[i] - mu_).norm() / sigma_;
  }
  void EstimateSigmas(const std::vector<bool>& use,
                      SigmaSource source) override {
    std::vector<double> norms;
    double ss = 0.0;
    for (size_t i = 0; i < points_.size(); ++i) {
      if (!use[i]) continue;
      norms.push_back((points_[i] - mu_).norm());
      ss += (points_[i] - mu_).squaredNorm();
    }
    const int dof = 2 * static_cast<int>(norms.size()) - 2;
    sigma_ = std::max(kMinSigma,
                      source == SigmaSource::kRobust || dof <= 0
                          ? RobustSigma2d(norms)
                          : std::sqrt(ss / dof));
    ++num_estimates;
  }
  double InSigmas(double value) const override { return value / sigma_; }
  bool Veto(std::vector<bool>* inliers, std::string* message) override {
    ++num_vetoes;
    if (veto_all) {
      *message = "vetoed";
      return false;
    }
    for (int i = 0; i < num_dropped; ++i) (*inliers)[i] = false;
    return true;
  }
  std::vector<const double*> CovarianceBlocks() const override {
    return {mu_.data()};
  }

  Eigen::Vector2d mu() const { return mu_; }
  double sigma() const { return sigma_; }

  bool veto_all = false;
  // The veto drops observations 0 .. num_dropped - 1 (as intrinsics drops a
  // view with too few inliers).
  int num_dropped = 0;
  int num_vetoes = 0;
  int num_estimates = 0;

 private:
  std::vector<Eigen::Vector2d> points_;
  Eigen::Vector2d mu_;
  double sigma_;
};

struct Sample {
  std::vector<Eigen::Vector2d> points;
  std::vector<bool> is_outlier;
};

// n points around mu_true with sigma per axis; the first `num_outliers` moved
// by 20-40 sigma in a random direction.
Sample MakeSample(int n,
                  const Eigen::Vector2d& mu_true,
                  double sigma,
                  int num_outliers) {
  std::normal_distribution<double> normal(0.0, sigma);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> distance(20.0 * sigma, 40.0 * sigma);
  Sample s;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d p =
        mu_true + Eigen::Vector2d(normal(Random()), normal(Random()));
    const bool outlier = i < num_outliers;
    if (outlier) {
      const double a = angle(Random());
      p += distance(Random()) * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    s.points.push_back(p);
    s.is_outlier.push_back(outlier);
  }
  return s;
}

const Eigen::Vector2d kTruth(1.5, -0.5);
constexpr double kSigma = 0.1;
constexpr int kN = 400;
// 4.5 sigmas of the estimate: a 2-D Gaussian's coordinate exceeds it with
// probability 7e-6.
constexpr double kEstimateSigmas = 4.5;

TEST(SolveStaged, CleanDataRecoversLocationSigmaAndCovariance) {
  const Sample s = MakeSample(kN, kTruth, kSigma, 0);
  // The seed is off by 30 sigma: the stages must get there.
  LocationProblem problem(s.points, kTruth + Eigen::Vector2d(3.0, 0.0), 1.0);
  const StagedSolveResult r = SolveStaged(StagedSolveOptions(), &problem);
  ASSERT_TRUE(r.ok) << r.message;
  const double sigma_mu = kSigma / std::sqrt(kN);
  EXPECT_LT((problem.mu() - kTruth).cwiseAbs().maxCoeff(),
            kEstimateSigmas * sigma_mu);
  // The sigma from 2 n - 2 squared residuals: relative sd 1 / sqrt(2 (2n)).
  EXPECT_NEAR(problem.sigma() / kSigma, 1.0, 4.0 / std::sqrt(4.0 * kN));
  // 4-sigma rule in 2-D: P = exp(-8) = 3.4e-4 per clean point.
  EXPECT_LE(r.num_outliers, 2);
  ASSERT_TRUE(r.covariance.ok) << r.covariance.message;
  // sigma_hat^2 / n per axis, within the sigma estimate's error.
  EXPECT_NEAR(std::sqrt(r.covariance.tangent(0, 0)) / sigma_mu, 1.0, 0.15);
  EXPECT_NEAR(std::sqrt(r.covariance.tangent(1, 1)) / sigma_mu, 1.0, 0.15);
  EXPECT_EQ(r.num_residuals, 2 * (kN - r.num_outliers));
  EXPECT_EQ(r.degrees_of_freedom, r.num_residuals - 2);
  // Two robust stages, then at least one refit.
  ASSERT_GE(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].stage, "robust cauchy 1 (3.00 sigma)");
  EXPECT_EQ(r.runs.back().stage, "least squares on the inliers");
  EXPECT_GE(r.num_refits, 1);
  EXPECT_DOUBLE_EQ(r.loss_scale_sigmas, kAutoLossScaleSigmas);
  EXPECT_DOUBLE_EQ(r.threshold_sigmas, 4.0);
}

TEST(SolveStaged, FlagsEveryGrossOutlierAndNoCleanPoint) {
  const int num_outliers = kN / 5;  // 20 %
  const Sample s = MakeSample(kN, kTruth, kSigma, num_outliers);
  LocationProblem problem(s.points, kTruth + Eigen::Vector2d(1.0, 1.0), 1.0);
  const StagedSolveResult r = SolveStaged(StagedSolveOptions(), &problem);
  ASSERT_TRUE(r.ok) << r.message;
  int missed = 0, false_flags = 0;
  for (int i = 0; i < kN; ++i) {
    missed += s.is_outlier[i] && !r.is_outlier[i];
    false_flags += !s.is_outlier[i] && r.is_outlier[i];
  }
  EXPECT_EQ(missed, 0);
  EXPECT_LE(false_flags, 2);
  const double sigma_mu = kSigma / std::sqrt(kN - num_outliers);
  EXPECT_LT((problem.mu() - kTruth).cwiseAbs().maxCoeff(),
            kEstimateSigmas * sigma_mu);
  EXPECT_NEAR(problem.sigma() / kSigma, 1.0, 0.15);
  // The weights of the outliers are small: Cauchy at 3 sigma, and an outlier
  // is at least 20 - 4.5 sigma from the estimate (its offset less the noise):
  // 1 / (1 + (15.5 / 3)^2) = 0.036.
  for (int i = 0; i < kN; ++i) {
    if (s.is_outlier[i]) {
      EXPECT_LT(r.weights[i], 0.036);
    }
  }
}

TEST(SolveStaged, KnownSigmaGivesTheCovarianceItself) {
  const Sample s = MakeSample(kN, kTruth, kSigma, 10);
  LocationProblem problem(s.points, kTruth, kSigma);
  StagedSolveOptions options;
  options.sigmas_known = true;
  const StagedSolveResult r = SolveStaged(options, &problem);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(problem.num_estimates, 0);
  EXPECT_DOUBLE_EQ(r.variance_factor, 1.0);
  ASSERT_TRUE(r.covariance.ok);
  // (J^T J)^-1 = sigma^2 / n_inliers exactly.
  const double expected = kSigma * kSigma / (kN - r.num_outliers);
  EXPECT_NEAR(r.covariance.tangent(0, 0), expected, 1e-9 * expected);
  EXPECT_NEAR(r.covariance.tangent(0, 1), 0.0, 1e-9 * expected);
  // The 10 planted ones, and at most 2 clean points (4-sigma rule: 3.4e-4 each).
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(r.is_outlier[i]);
  EXPECT_LE(r.num_outliers, 12);
  // One robust stage: the sigma does not change.
  EXPECT_EQ(r.runs[0].stage, "robust cauchy 1 (3.00 sigma)");
  EXPECT_NE(r.runs[1].stage.find("least squares"), std::string::npos);
}

TEST(SolveStaged, NoLossFitsEverythingAndOnlyReportsFlags) {
  const Sample s = MakeSample(kN, kTruth, kSigma, 4);
  LocationProblem problem(s.points, kTruth, 1.0);
  StagedSolveOptions options;
  options.loss = LossType::kNone;
  const StagedSolveResult r = SolveStaged(options, &problem);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.runs.size(), 1u);
  EXPECT_EQ(r.runs[0].stage, "least squares, all");
  EXPECT_EQ(r.num_refits, 0);
  EXPECT_EQ(r.num_residuals, 2 * kN);
  // The mean of all points, outliers included.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : s.points) mean += p / kN;
  EXPECT_LT((problem.mu() - mean).norm(), 1e-9);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.is_outlier[i]);
}

TEST(SolveStaged, SandwichKeepsTheRobustFit) {
  const Sample s = MakeSample(kN, kTruth, kSigma, 40);
  LocationProblem problem(s.points, kTruth, 1.0);
  StagedSolveOptions options;
  options.final = StagedSolveOptions::Final::kRobustSandwich;
  const StagedSolveResult r = SolveStaged(options, &problem);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.num_refits, 0);
  EXPECT_EQ(r.runs.back().stage.rfind("robust", 0), 0u);
  for (int i = 0; i < 40; ++i) EXPECT_TRUE(r.is_outlier[i]);
  EXPECT_LE(r.num_outliers, 42);
  ASSERT_TRUE(r.covariance.ok) << r.covariance.message;
  // Cauchy at 3 sigma is 96 % efficient: the sandwich variance is about
  // sigma^2 / n_inliers / 0.96, within the sigma estimate's error.
  const double sigma_mu = kSigma / std::sqrt(kN - 40);
  EXPECT_NEAR(std::sqrt(r.covariance.tangent(0, 0)) / sigma_mu, 1.0, 0.2);
}

TEST(SolveStaged, VetoStopsTheSolveWithItsMessage) {
  const Sample s = MakeSample(50, kTruth, kSigma, 5);
  LocationProblem problem(s.points, kTruth, 1.0);
  problem.veto_all = true;
  const StagedSolveResult r = SolveStaged(StagedSolveOptions(), &problem);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.message, "vetoed");
  EXPECT_EQ(problem.num_vetoes, 1);
}

TEST(SolveStaged, WhatTheVetoDroppedStaysDroppedWithoutExtraRefits) {
  const Sample s = MakeSample(kN, kTruth, kSigma, 0);
  LocationProblem problem(s.points, kTruth, 1.0);
  problem.num_dropped = 5;
  const StagedSolveResult r = SolveStaged(StagedSolveOptions(), &problem);
  ASSERT_TRUE(r.ok) << r.message;
  // Clean data: the flags do not change after the first refit, so it is the
  // only one (the dropped observations, inliers by their norms, must not
  // count as a change of the flags).
  EXPECT_EQ(r.num_refits, 1);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(r.is_outlier[i]) << i;
  EXPECT_EQ(r.num_residuals, 2 * (kN - r.num_outliers));
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 5; i < kN; ++i) {
    if (!r.is_outlier[i]) mean += s.points[i];
  }
  mean /= static_cast<double>(kN - r.num_outliers);
  // The least-squares optimum of the kept points, to the solver's
  // convergence from the robust start: 1e-4 of the estimate's sigma.
  EXPECT_LT((problem.mu() - mean).norm(), 1e-4 * kSigma / std::sqrt(kN));
}

TEST(SolveStaged, UnusedObservationsAreLeftOutAndNeverOutliers) {
  Sample s = MakeSample(100, kTruth, kSigma, 10);
  std::vector<bool> use(100, true);
  for (int i = 0; i < 10; ++i) use[i] = false;  // exactly the outliers
  LocationProblem problem(s.points, kTruth, 1.0);
  StagedSolveOptions options;
  options.loss = LossType::kNone;  // least squares: any outlier would show
  const StagedSolveResult r = SolveStaged(options, &problem, use);
  ASSERT_TRUE(r.ok) << r.message;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 10; i < 100; ++i) mean += s.points[i] / 90.0;
  EXPECT_LT((problem.mu() - mean).norm(), 1e-9);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(r.is_outlier[i]);
  EXPECT_EQ(r.num_residuals, 180);
}

TEST(SolveStaged, NoiseFreeDataIsExactWithoutFlags) {
  std::vector<Eigen::Vector2d> points(20, kTruth);
  LocationProblem problem(points, kTruth + Eigen::Vector2d(0.5, 0.5), 1.0);
  const StagedSolveResult r = SolveStaged(StagedSolveOptions(), &problem);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT((problem.mu() - kTruth).norm(), 1e-9);
  EXPECT_EQ(r.num_outliers, 0);
}

TEST(SolveStaged, GivenLossScaleAndMinimaAreInTheProblemsUnits) {
  const Sample s = MakeSample(kN, kTruth, kSigma, 0);
  LocationProblem problem(s.points, kTruth, 1.0);
  StagedSolveOptions options;
  options.loss_scale = 0.5;             // units of the points: 5 sigma
  options.min_outlier_threshold = 1.0;  // 10 sigma
  const StagedSolveResult r = SolveStaged(options, &problem);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.loss_scale_sigmas, 0.5 / problem.sigma(), 0.1);
  EXPECT_NEAR(r.threshold_sigmas, 1.0 / problem.sigma(), 0.5);
  EXPECT_EQ(r.num_outliers, 0);
}

// The covariance is honest: over many noisy trials the spread of the
// estimate matches the predicted sigma (mrcal's validation).
TEST(SolveStaged, MonteCarloSpreadMatchesPredictedSigma) {
  constexpr int kTrials = 200;
  constexpr int kPoints = 60;
  double sum_sq = 0.0, sum_predicted = 0.0;
  for (int t = 0; t < kTrials; ++t) {
    const Sample s = MakeSample(kPoints, kTruth, kSigma, 6);
    LocationProblem problem(s.points, kTruth, 1.0);
    const StagedSolveResult r = SolveStaged(StagedSolveOptions(), &problem);
    ASSERT_TRUE(r.ok);
    ASSERT_TRUE(r.covariance.ok);
    sum_sq += (problem.mu() - kTruth).squaredNorm() / 2.0;
    sum_predicted += 0.5 * r.covariance.tangent.trace();
  }
  // 2 x 200 squared errors: the ratio's relative sd is sqrt(2 / 400) = 0.07;
  // the bounds are 4 of them.
  const double ratio = std::sqrt(sum_sq / sum_predicted);
  EXPECT_GT(ratio, 0.85);
  EXPECT_LT(ratio, 1.15);
}

}  // namespace
}  // namespace calib
