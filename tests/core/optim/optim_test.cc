// Tests of core/optim: the robust-loss factory, Solve(), and the covariance
// helpers, with a Monte-Carlo validation of ComputeSandwichCovariance().
#include "core/optim/covariance.h"
#include "core/optim/loss.h"
#include "core/optim/solve.h"
#include "tests/testing/random.h"

#include <Eigen/Dense>
#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// A handful of double operations on O(1) quantities.
constexpr double kRoundOffTol = 1e-12;

const LossType kAllLosses[] = {LossType::kNone,
                               LossType::kHuber,
                               LossType::kCauchy,
                               LossType::kSoftL1,
                               LossType::kTukey,
                               LossType::kArctan};

TEST(Loss, NamesRoundTrip) {
  for (const LossType type : kAllLosses) {
    const std::optional<LossType> parsed = LossTypeFromName(LossTypeName(type));
    ASSERT_TRUE(parsed.has_value()) << LossTypeName(type);
    EXPECT_EQ(*parsed, type);
  }
  EXPECT_EQ(LossTypeNames(), "none|huber|cauchy|soft_l1|tukey|arctan");
  EXPECT_EQ(LossTypeName(LossType::kSoftL1), "soft_l1");
}

TEST(Loss, UnknownNamesAreNullopt) {
  for (const std::string name : {"",
                                 "Huber",
                                 "CAUCHY",
                                 "cauchy ",
                                 " none",
                                 "l2",
                                 "softl1",
                                 "soft-l1",
                                 "trivial",
                                 "huber\n"}) {
    EXPECT_FALSE(LossTypeFromName(name).has_value()) << "'" << name << "'";
  }
}

TEST(Loss, CreateLoss) {
  EXPECT_EQ(CreateLoss(LossType::kNone, 1.0), nullptr);
  for (const LossType type : kAllLosses) {
    if (type == LossType::kNone) continue;
    std::unique_ptr<ceres::LossFunction> loss(CreateLoss(type, 2.0));
    ASSERT_NE(loss, nullptr) << LossTypeName(type);
    // Every robust loss is quadratic at the origin: rho(0) = 0, rho'(0) = 1.
    double rho[3];
    loss->Evaluate(0.0, rho);
    EXPECT_NEAR(rho[0], 0.0, kRoundOffTol) << LossTypeName(type);
    EXPECT_NEAR(rho[1], 1.0, kRoundOffTol) << LossTypeName(type);
  }
}

TEST(RobustWeight, OneAtZeroForEveryLoss) {
  for (const LossType type : kAllLosses) {
    for (const double scale : {0.1, 1.0, 3.0}) {
      EXPECT_NEAR(RobustWeight(type, scale, 0.0), 1.0, kRoundOffTol)
          << LossTypeName(type);
    }
  }
}

TEST(RobustWeight, KnownValues) {
  constexpr double a = 2.0;
  // Huber: rho = 2 a sqrt(s) - a^2 beyond a, so rho' = a / sqrt(s); 1 inside.
  EXPECT_NEAR(RobustWeight(LossType::kHuber, a, 16.0), a / 4.0, kRoundOffTol);
  EXPECT_NEAR(RobustWeight(LossType::kHuber, a, 100.0), a / 10.0, kRoundOffTol);
  EXPECT_NEAR(RobustWeight(LossType::kHuber, a, 3.9), 1.0, kRoundOffTol);
  // Tukey: (1 - s/a^2)^2 inside, exactly 0 beyond the scale.
  EXPECT_NEAR(RobustWeight(LossType::kTukey, a, 2.0), 0.25, kRoundOffTol);
  EXPECT_EQ(RobustWeight(LossType::kTukey, a, 4.0 + 1e-9), 0.0);
  EXPECT_EQ(RobustWeight(LossType::kTukey, a, 1e6), 0.0);
  // Cauchy 1 / (1 + s/a^2), soft_l1 1 / sqrt(1 + s/a^2), arctan 1 / (1 +
  // (s/a)^2).
  EXPECT_NEAR(RobustWeight(LossType::kCauchy, a, 12.0), 0.25, kRoundOffTol);
  EXPECT_NEAR(RobustWeight(LossType::kSoftL1, a, 12.0), 0.5, kRoundOffTol);
  EXPECT_NEAR(RobustWeight(LossType::kArctan, a, 2.0), 0.5, kRoundOffTol);
  // No loss: always 1.
  EXPECT_EQ(RobustWeight(LossType::kNone, a, 1e6), 1.0);
}

// r = a . x + c y - b: one scalar residual, linear in a 2-block x and a 1-block
// y.
struct LinearResidual {
  LinearResidual(const Eigen::Vector2d& a, double c, double b)
      : a_(a), c_(c), b_(b) {}
  template <typename T>
  bool operator()(const T* const x, const T* const y, T* residual) const {
    residual[0] = T(a_(0)) * x[0] + T(a_(1)) * x[1] + T(c_) * y[0] - T(b_);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& a,
                                     double c,
                                     double b) {
    return new ceres::AutoDiffCostFunction<LinearResidual, 1, 2, 1>(
        new LinearResidual(a, c, b));
  }
  const Eigen::Vector2d a_;
  const double c_;
  const double b_;
};

// A fixed, well-conditioned 5x3 design [a_k^T c_k] with right-hand side b.
struct LinearProblem {
  Eigen::Matrix<double, 5, 3> design;
  Eigen::Matrix<double, 5, 1> rhs;
  double x[2] = {0.0, 0.0};
  double y[1] = {0.0};
  ceres::Problem problem;

  // `copies` times the 5 residuals (more than 20000 residuals: the sparse QR
  // path of ComputeTangentCovariance when the problem also has many
  // parameters).
  explicit LinearProblem(int copies = 1) {
    design << 1.0, 0.0, 0.5,  //
        0.0, 2.0, -1.0,       //
        1.0, 1.0, 0.0,        //
        -1.0, 0.5, 2.0,       //
        0.3, -0.7, 1.0;
    rhs << 1.0, -2.0, 0.5, 3.0, 0.25;
    for (int copy = 0; copy < copies; ++copy) {
      for (int k = 0; k < 5; ++k) {
        problem.AddResidualBlock(
            LinearResidual::Create(
                design.block<1, 2>(k, 0).transpose(), design(k, 2), rhs(k)),
            nullptr,
            x,
            y);
      }
    }
  }
};

TEST(ComputeTangentCovariance, LinearLeastSquaresByHand) {
  LinearProblem linear;
  constexpr double kScale = 0.7;
  // The Jacobian is constant: (J^T J)^-1 at any point.
  const Eigen::Matrix3d expected =
      kScale * (linear.design.transpose() * linear.design).inverse();
  const CovarianceResult result =
      ComputeTangentCovariance(&linear.problem, {linear.x, linear.y}, kScale);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_TRUE(result.message.empty());
  ASSERT_EQ(result.tangent.rows(), 3);
  ASSERT_EQ(result.tangent.cols(), 3);
  EXPECT_EQ(result.offsets, (std::vector<int>{0, 2}));
  EXPECT_LE((result.tangent - expected).cwiseAbs().maxCoeff(),
            kRoundOffTol * expected.cwiseAbs().maxCoeff())
      << "actual\n"
      << result.tangent << "\nexpected\n"
      << expected;

  // One block alone: its marginal, the corresponding block of the joint
  // inverse.
  const CovarianceResult y_only =
      ComputeTangentCovariance(&linear.problem, {linear.y}, kScale);
  ASSERT_TRUE(y_only.ok) << y_only.message;
  ASSERT_EQ(y_only.tangent.rows(), 1);
  EXPECT_NEAR(
      y_only.tangent(0, 0), expected(2, 2), kRoundOffTol * expected(2, 2));
  // Order of the blocks is the order asked for.
  const CovarianceResult swapped =
      ComputeTangentCovariance(&linear.problem, {linear.y, linear.x}, kScale);
  ASSERT_TRUE(swapped.ok) << swapped.message;
  EXPECT_EQ(swapped.offsets, (std::vector<int>{0, 1}));
  EXPECT_NEAR(
      swapped.tangent(0, 1), expected(2, 0), kRoundOffTol * expected.norm());

  EXPECT_TRUE(ComputeTangentCovariance(&linear.problem, {}, kScale).ok);
}

TEST(ComputeTangentCovariance, ManyResidualsFewParameters) {
  constexpr int kCopies = 4001;  // 20005 residuals
  LinearProblem linear(kCopies);
  const Eigen::Matrix3d expected =
      (kCopies * linear.design.transpose() * linear.design).inverse();
  const CovarianceResult result =
      ComputeTangentCovariance(&linear.problem, {linear.x, linear.y}, 1.0);
  ASSERT_TRUE(result.ok) << result.message;
  // A 20005 x 3 Jacobian: round-off grows with the number of rows.
  constexpr double kSparseTol = 1e-9;
  EXPECT_LE((result.tangent - expected).cwiseAbs().maxCoeff(),
            kSparseTol * expected.cwiseAbs().maxCoeff());
}

// r_k = (x + y) - b_k: x and y are only seen through their sum.
struct SumResidual {
  explicit SumResidual(double b) : b_(b) {}
  template <typename T>
  bool operator()(const T* const x, const T* const y, T* residual) const {
    residual[0] = x[0] + y[0] - T(b_);
    return true;
  }
  static ceres::CostFunction* Create(double b) {
    return new ceres::AutoDiffCostFunction<SumResidual, 1, 1, 1>(
        new SumResidual(b));
  }
  const double b_;
};

TEST(ComputeTangentCovariance, RankDeficientIsAResultNotACrash) {
  double x = 0.3;
  double y = -0.1;
  ceres::Problem problem;
  for (const double b : {1.0, 1.1, 0.9, 1.05}) {
    problem.AddResidualBlock(SumResidual::Create(b), nullptr, &x, &y);
  }
  const CovarianceResult result =
      ComputeTangentCovariance(&problem, {&x, &y}, 1.0);
  EXPECT_FALSE(result.ok);
  EXPECT_FALSE(result.message.empty());
  EXPECT_NE(result.message.find("rank deficient"), std::string::npos)
      << result.message;
  EXPECT_EQ(result.tangent.size(), 0);
  EXPECT_TRUE(result.offsets.empty());

  // The same with more than 20000 residuals.
  for (int k = 0; k < 20001; ++k) {
    problem.AddResidualBlock(
        SumResidual::Create(1.0 + 1e-3 * (k % 7)), nullptr, &x, &y);
  }
  const CovarianceResult sparse =
      ComputeTangentCovariance(&problem, {&x, &y}, 1.0);
  EXPECT_FALSE(sparse.ok);
  EXPECT_NE(sparse.message.find("rank deficient"), std::string::npos)
      << sparse.message;
  EXPECT_EQ(sparse.tangent.size(), 0);
}

// r = p - 1 on one scalar block: an independent, well-determined parameter.
struct PaddingResidual {
  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    residual[0] = p[0] - T(1.0);
    return true;
  }
};

// Adds 65 independent scalar parameters so that the problem has more free
// parameters than the normal-equations path of ComputeTangentCovariance takes
// (64): the covariance then comes from Ceres' DENSE_SVD or SPARSE_QR.
void AddPadding(ceres::Problem* problem, std::vector<double>* storage) {
  storage->assign(65, 0.5);
  for (double& p : *storage) {
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<PaddingResidual, 1, 1>(
            new PaddingResidual),
        nullptr,
        &p);
  }
}

TEST(ComputeTangentCovariance, AllThreeAlgorithmsAgree) {
  // normal equations (few parameters), DENSE_SVD (many parameters, few
  // residuals), SPARSE_QR (many of both): the same marginal covariance of
  // (x, y), since the padding parameters are independent of them.
  for (const int copies : {1, 4001}) {
    for (const bool padded : {false, true}) {
      LinearProblem linear(copies);
      std::vector<double> padding;
      if (padded) AddPadding(&linear.problem, &padding);
      const Eigen::Matrix3d expected =
          (copies * linear.design.transpose() * linear.design).inverse();
      const CovarianceResult result =
          ComputeTangentCovariance(&linear.problem, {linear.x, linear.y}, 1.0);
      ASSERT_TRUE(result.ok) << result.message;
      // Round-off grows with the number of rows (20005 for 4001 copies).
      constexpr double kTol = 1e-9;
      EXPECT_LE((result.tangent - expected).cwiseAbs().maxCoeff(),
                kTol * expected.cwiseAbs().maxCoeff())
          << "copies " << copies << " padded " << padded;
    }
  }
}

TEST(ComputeTangentCovariance, RankDeficientOnTheDenseSvdPath) {
  double x = 0.3;
  double y = -0.1;
  ceres::Problem problem;
  for (const double b : {1.0, 1.1, 0.9, 1.05}) {
    problem.AddResidualBlock(SumResidual::Create(b), nullptr, &x, &y);
  }
  std::vector<double> padding;
  AddPadding(&problem, &padding);
  const CovarianceResult result =
      ComputeTangentCovariance(&problem, {&x, &y}, 1.0);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("rank deficient"), std::string::npos)
      << result.message;
}

TEST(ComputeTangentCovariance, ConstantBlockHasZeroCovariance) {
  LinearProblem linear;
  linear.problem.SetParameterBlockConstant(linear.y);
  const CovarianceResult result =
      ComputeTangentCovariance(&linear.problem, {linear.x, linear.y}, 1.0);
  ASSERT_TRUE(result.ok) << result.message;
  const Eigen::Matrix2d expected =
      (linear.design.leftCols<2>().transpose() * linear.design.leftCols<2>())
          .inverse();
  EXPECT_LE(
      (result.tangent.topLeftCorner<2, 2>() - expected).cwiseAbs().maxCoeff(),
      kRoundOffTol * expected.cwiseAbs().maxCoeff());
  EXPECT_EQ(result.tangent.row(2).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ResidualVariance, NulloptWithoutDegreesOfFreedom) {
  EXPECT_FALSE(ResidualVariance(1.0, 6, 6).has_value());
  EXPECT_FALSE(ResidualVariance(1.0, 3, 6).has_value());
  EXPECT_FALSE(ResidualVariance(0.0, 0, 0).has_value());
  const std::optional<double> variance = ResidualVariance(3.0, 10, 4);
  ASSERT_TRUE(variance.has_value());
  EXPECT_NEAR(*variance, 1.0, kRoundOffTol);  // 2 * 3 / (10 - 4)
}

TEST(ComputeSandwichCovariance, LinearProblemByHand) {
  // Without a loss: H = J^T J, B = sum_k r_k^2 j_k j_k^T (one scalar residual
  // per block), C = m / (m - n) H^-1 B H^-1, evaluated at the current point.
  LinearProblem linear;
  linear.x[0] = 0.2;
  linear.x[1] = -0.3;
  linear.y[0] = 0.7;
  const Eigen::Vector3d point(linear.x[0], linear.x[1], linear.y[0]);
  const Eigen::Matrix3d h = linear.design.transpose() * linear.design;
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d j = linear.design.row(k).transpose();
    const double r = j.dot(point) - linear.rhs(k);
    b += r * r * j * j.transpose();
  }
  const Eigen::Matrix3d expected =
      5.0 / (5.0 - 3.0) * h.inverse() * b * h.inverse();
  const CovarianceResult result =
      ComputeSandwichCovariance(&linear.problem, {linear.x, linear.y});
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_LE((result.tangent - expected).cwiseAbs().maxCoeff(),
            kRoundOffTol * expected.cwiseAbs().maxCoeff());
}

TEST(ComputeSandwichCovariance, FailsWithoutDegreesOfFreedomOrCurvature) {
  double x = 0.3;
  ceres::Problem problem;
  // One residual, one parameter: nothing left to estimate the spread from.
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<PaddingResidual, 1, 1>(
          new PaddingResidual),
      nullptr,
      &x);
  EXPECT_FALSE(ComputeSandwichCovariance(&problem, {&x}).ok);
  // Every residual beyond Tukey's scale: no curvature, no information.
  double y = 50.0;
  ceres::Problem tukey;
  for (int k = 0; k < 4; ++k) {
    tukey.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PaddingResidual, 1, 1>(
            new PaddingResidual),
        new ceres::TukeyLoss(1.0),
        &y);
  }
  const CovarianceResult result = ComputeSandwichCovariance(&tukey, {&y});
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("rank deficient"), std::string::npos)
      << result.message;
}

TEST(PoseCovarianceFromTangent, ScalesRotationByTwo) {
  Eigen::Matrix<double, 6, 6> factor;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 36; ++k) factor(k) = normal(Random());
  const Eigen::Matrix<double, 6, 6> tangent = factor * factor.transpose();
  const Eigen::Matrix<double, 6, 6> pose = PoseCovarianceFromTangent(tangent);
  // rotation vector = 2 delta_q: rotation variances x4, rotation-translation
  // covariances x2.
  EXPECT_LE(
      (pose.topLeftCorner<3, 3>() - 4.0 * tangent.topLeftCorner<3, 3>()).norm(),
      kRoundOffTol * tangent.norm());
  EXPECT_LE((pose.topRightCorner<3, 3>() - 2.0 * tangent.topRightCorner<3, 3>())
                .norm(),
            kRoundOffTol * tangent.norm());
  EXPECT_LE(
      (pose.bottomLeftCorner<3, 3>() - 2.0 * tangent.bottomLeftCorner<3, 3>())
          .norm(),
      kRoundOffTol * tangent.norm());
  EXPECT_LE((pose.bottomRightCorner<3, 3>() - tangent.bottomRightCorner<3, 3>())
                .norm(),
            kRoundOffTol * tangent.norm());
}

TEST(SolveOptions, CheckErrors) {
  std::string error;
  EXPECT_TRUE(SolveOptions().Check(&error)) << error;

  SolveOptions options;
  options.max_iterations = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos) << error;

  options = SolveOptions();
  options.num_threads = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("num_threads"), std::string::npos) << error;

  for (double SolveOptions::*tolerance : {&SolveOptions::function_tolerance,
                                          &SolveOptions::gradient_tolerance,
                                          &SolveOptions::parameter_tolerance}) {
    for (const double bad :
         {-1e-12, std::numeric_limits<double>::quiet_NaN()}) {
      options = SolveOptions();
      options.*tolerance = bad;
      error.clear();
      EXPECT_FALSE(options.Check(&error)) << bad;
      EXPECT_NE(error.find("tolerance"), std::string::npos) << error;
    }
  }
  options = SolveOptions();
  options.function_tolerance = 0.0;
  EXPECT_TRUE(options.Check(&error)) << error;
}

TEST(Solve, LinearProblemReachesTheNormalEquations) {
  // LM stops once the relative cost decrease falls below function_tolerance =
  // 1e-12; on this O(1) quadratic that leaves the parameters within ~sqrt(2e-12
  // cost / lambda_min) ~ 1e-6.
  constexpr double kSolutionTol = 1e-6;
  LinearProblem linear;
  const Eigen::Vector3d expected =
      (linear.design.transpose() * linear.design)
          .ldlt()
          .solve(linear.design.transpose() * linear.rhs);
  ceres::Solver::Summary summary;
  EXPECT_TRUE(Solve(SolveOptions(), &linear.problem, &summary))
      << summary.FullReport();
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LE((Eigen::Vector3d(linear.x[0], linear.x[1], linear.y[0]) - expected)
                .norm(),
            kSolutionTol);
  const double expected_cost =
      0.5 * (linear.design * expected - linear.rhs).squaredNorm();
  // The cost is stationary at the solution: its error is second order.
  EXPECT_NEAR(summary.final_cost, expected_cost, kSolutionTol * kSolutionTol);
  EXPECT_NEAR(LossFreeCost(&linear.problem),
              expected_cost,
              kSolutionTol * kSolutionTol);
}

// Rosenbrock as two residuals: (10 (y - x^2), 1 - x), minimum at (1, 1).
struct Rosenbrock {
  template <typename T>
  bool operator()(const T* const p, T* residuals) const {
    residuals[0] = T(10.0) * (p[1] - p[0] * p[0]);
    residuals[1] = T(1.0) - p[0];
    return true;
  }
};

TEST(Solve, NonlinearProblemIsUsable) {
  constexpr double kSolutionTol = 1e-8;
  double p[2] = {-1.2, 1.0};
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<Rosenbrock, 2, 2>(new Rosenbrock),
      nullptr,
      p);
  ceres::Solver::Summary summary;
  ASSERT_TRUE(Solve(SolveOptions(), &problem, &summary))
      << summary.FullReport();
  EXPECT_NEAR(p[0], 1.0, kSolutionTol);
  EXPECT_NEAR(p[1], 1.0, kSolutionTol);
  EXPECT_LE(summary.iterations.size(), 101u);
}

TEST(LossFreeCost, IgnoresTheRobustLoss) {
  double x[1] = {0.0};
  double y[1] = {0.0};
  ceres::Problem problem;
  // Residuals -5 and +1 at x = y = 0 (SumResidual: x + y - b).
  const ceres::ResidualBlockId big = problem.AddResidualBlock(
      SumResidual::Create(5.0), new ceres::CauchyLoss(1.0), x, y);
  const ceres::ResidualBlockId small = problem.AddResidualBlock(
      SumResidual::Create(-1.0), new ceres::CauchyLoss(1.0), x, y);
  EXPECT_NEAR(LossFreeCost(&problem), 0.5 * (25.0 + 1.0), kRoundOffTol);
  EXPECT_NEAR(LossFreeCost(&problem, {big}), 12.5, kRoundOffTol);
  EXPECT_NEAR(LossFreeCost(&problem, {small}), 0.5, kRoundOffTol);
}

// ---------------------------------------------------------------------------------------------
// Monte-Carlo: does the sandwich covariance predict the
// spread of a robust estimate whose residuals are whitened by a WRONG sigma?
//
// The estimate is a 3-D location x from N points p_i = mu + e_i,
// e_i ~ N(0, sigma^2 I) (plus optional gross outliers), residual (x - p_i) /
// sigma_guess with sigma_guess != sigma, in a Cauchy loss of a given scale in
// those whitened units. Per trial we predict Var(x_k) from the trial's own
// residuals and compare the mean prediction with the empirical variance of x
// over the trials.

// (x - p) / sigma_guess for a 3-D location x. Analytic (the Jacobian is I /
// sigma_guess), so that 600 Debug-built solves stay well under a second.
class LocationResidual : public ceres::SizedCostFunction<3, 3> {
 public:
  LocationResidual(const Eigen::Vector3d& p, double sigma_guess)
      : p_(p), sigma_guess_(sigma_guess) {}
  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    for (int k = 0; k < 3; ++k)
      residuals[k] = (parameters[0][k] - p_(k)) / sigma_guess_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> d_residual_d_x(
          jacobians[0]);
      d_residual_d_x = Eigen::Matrix3d::Identity() / sigma_guess_;
    }
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& p,
                                     double sigma_guess) {
    return new LocationResidual(p, sigma_guess);
  }

 private:
  const Eigen::Vector3d p_;
  const double sigma_guess_;
};

struct MonteCarloSetup {
  int num_points = 50;
  int num_trials = 300;
  double sigma = 1.0;
  double sigma_guess = 2.0;
  // Cauchy scale in whitened units (sigma_guess).
  double loss_scale = 3.0;
  // Fraction of points replaced by gross errors of sigma outlier_sigma
  // (symmetric, so the location stays unbiased).
  double outlier_fraction = 0.0;
  double outlier_sigma = 10.0;
};

struct MonteCarloOutcome {
  // Pooled over the 3 (independent, identically distributed) coordinates.
  double empirical_variance = 0.0;
  double predicted_variance = 0.0;  // mean over trials of the sandwich
  double unscaled_predicted_variance =
      0.0;  // mean over trials of Ceres cov alone
  int failed_trials = 0;
};

MonteCarloOutcome RunLocationMonteCarlo(const MonteCarloSetup& setup) {
  const Eigen::Vector3d mu(0.4, -1.2, 2.5);
  std::normal_distribution<double> noise(0.0, setup.sigma);
  std::normal_distribution<double> gross(0.0, setup.outlier_sigma);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  MonteCarloOutcome outcome;
  double sum_squared_error = 0.0;
  int num_good = 0;
  for (int trial = 0; trial < setup.num_trials; ++trial) {
    std::vector<Eigen::Vector3d> points;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < setup.num_points; ++i) {
      std::normal_distribution<double>& e =
          unit(Random()) < setup.outlier_fraction ? gross : noise;
      points.push_back(mu +
                       Eigen::Vector3d(e(Random()), e(Random()), e(Random())));
      mean += points.back() / setup.num_points;
    }
    double x[3] = {mean.x(), mean.y(), mean.z()};
    ceres::Problem problem;
    for (const Eigen::Vector3d& p : points) {
      problem.AddResidualBlock(LocationResidual::Create(p, setup.sigma_guess),
                               new ceres::CauchyLoss(setup.loss_scale),
                               x);
    }
    ceres::Solver::Summary summary;
    const CovarianceResult unscaled =
        Solve(SolveOptions(), &problem, &summary)
            ? ComputeTangentCovariance(&problem, {x}, 1.0)
            : CovarianceResult();
    const Eigen::Map<const Eigen::Vector3d> estimate(x);
    const CovarianceResult sandwich =
        unscaled.ok ? ComputeSandwichCovariance(&problem, {x})
                    : CovarianceResult();
    if (!unscaled.ok || !sandwich.ok) {
      ++outcome.failed_trials;
      continue;
    }
    ++num_good;
    sum_squared_error += (estimate - mu).squaredNorm();
    outcome.predicted_variance += sandwich.tangent.trace() / 3.0;
    outcome.unscaled_predicted_variance += unscaled.tangent.trace() / 3.0;
  }
  // mu is known: the empirical variance about it has 3 * num_good degrees of
  // freedom.
  outcome.empirical_variance = sum_squared_error / (3.0 * num_good);
  outcome.predicted_variance /= num_good;
  outcome.unscaled_predicted_variance /= num_good;
  return outcome;
}

// The empirical variance of one coordinate over T = 300 trials has a relative
// standard error of sqrt(2 / T) = 8.2 %; the three coordinates are independent
// and identically distributed here (isotropic noise, identity Jacobian), so
// pooling them gives sqrt(2 / 900) = 4.7 %. The mean prediction varies much
// less (it averages a smooth function of 50 residuals over 300 trials), and the
// asymptotic sandwich formula is off by O(1/N) ~ 2 % at N = 50. 15 % is then
// about 3 standard errors: a correct scale fails this with probability ~0.3 %,
// a scale wrong by 30 % passes it with probability ~1 %. (With outliers the
// coordinates of one point share its outlier flag, so they are uncorrelated but
// not independent and the pooled error is a little larger; still well inside
// 15 %.)
constexpr double kMonteCarloRelTol = 0.15;

TEST(SandwichCovarianceMonteCarlo, CauchyWithWrongSigmaGuess) {
  const MonteCarloSetup
      setup;  // N = 50, sigma 1, sigma_guess 2, Cauchy at 3 whitened units
  const MonteCarloOutcome outcome = RunLocationMonteCarlo(setup);
  EXPECT_EQ(outcome.failed_trials, 0);
  // The Cramer-Rao value sigma^2 / N, for scale: the estimate is nearly
  // efficient here.
  EXPECT_NEAR(outcome.empirical_variance,
              setup.sigma * setup.sigma / setup.num_points,
              0.3 * setup.sigma * setup.sigma / setup.num_points);
  EXPECT_NEAR(outcome.predicted_variance / outcome.empirical_variance,
              1.0,
              kMonteCarloRelTol)
      << "predicted " << outcome.predicted_variance << " empirical "
      << outcome.empirical_variance;
  // Without the scale, Ceres' covariance is off by about (sigma_guess /
  // sigma)^2 = 4: the check above can tell.
  EXPECT_GT(std::abs(outcome.unscaled_predicted_variance /
                         outcome.empirical_variance -
                     1.0),
            3.0 * kMonteCarloRelTol);
}

TEST(SandwichCovarianceMonteCarlo, CauchyThatBitesWithOutliers) {
  MonteCarloSetup setup;
  // Cauchy at 1 whitened unit = 2 true sigmas, 10 % symmetric gross errors of
  // 10 sigma: the robust weights and curvature now matter.
  setup.loss_scale = 1.0;
  setup.outlier_fraction = 0.1;
  const MonteCarloOutcome outcome = RunLocationMonteCarlo(setup);
  EXPECT_EQ(outcome.failed_trials, 0);
  EXPECT_NEAR(outcome.predicted_variance / outcome.empirical_variance,
              1.0,
              kMonteCarloRelTol)
      << "predicted " << outcome.predicted_variance << " empirical "
      << outcome.empirical_variance;
  EXPECT_GT(std::abs(outcome.unscaled_predicted_variance /
                         outcome.empirical_variance -
                     1.0),
            3.0 * kMonteCarloRelTol);
}

}  // namespace
}  // namespace calib
