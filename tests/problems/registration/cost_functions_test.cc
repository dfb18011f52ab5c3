#include "problems/registration/cost_functions.h"

#include "core/geometry/rigid3.h"
#include "core/parameter_blocks.h"
#include "core/synthetic/point_pairs.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <memory>

namespace calib::registration {
namespace {

// Rounding of a handful of double operations on metre-sized values.
constexpr double kExactTol = 1e-12;

TEST(PointDistanceResidual, ZeroAtGroundTruth) {
  const Rigid3 truth = DefaultRobotFromCamera();
  const Eigen::Vector3d p_in_camera(0.1, -0.2, 0.8);
  const Eigen::Vector3d p_in_robot = truth * p_in_camera;
  const auto pose = PoseBlockFromRigid3(truth);
  const double scale = 1.0;
  double residuals[3];
  PointDistanceResidual functor(p_in_camera, p_in_robot, 0.001);
  ASSERT_TRUE(functor(pose.data(), &scale, residuals));
  for (const double r : residuals) EXPECT_NEAR(r, 0.0, kExactTol / 0.001);
}

TEST(PointDistanceResidual, HandComputedValue) {
  // Rotation by 90 degrees about z, translation (1, 2, 3), scale 2, sigma 0.5:
  // 2 * Rz(90) * (1, 0, 0) + (1, 2, 3) = (1, 4, 3); minus target (0, 0, 0) is
  // (1, 4, 3); whitened: (2, 8, 6).
  const Rigid3 t_from_s(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(1, 2, 3));
  const auto pose = PoseBlockFromRigid3(t_from_s);
  const double scale = 2.0;
  double residuals[3];
  PointDistanceResidual functor(
      Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero(), 0.5);
  ASSERT_TRUE(functor(pose.data(), &scale, residuals));
  EXPECT_NEAR(residuals[0], 2.0, kExactTol);
  EXPECT_NEAR(residuals[1], 8.0, kExactTol);
  EXPECT_NEAR(residuals[2], 6.0, kExactTol);
}

TEST(PointDistanceResidual, AutodiffJacobianMatchesNumeric) {
  std::unique_ptr<ceres::CostFunction> cost(PointDistanceResidual::Create(
      Eigen::Vector3d(0.3, -0.1, 0.9), Eigen::Vector3d(0.2, 0.4, 0.5), 0.01));
  const auto pose = PoseBlockFromRigid3(DefaultRobotFromCamera());
  const double scale = 1.3;
  PoseManifold pose_manifold;
  std::vector<const ceres::Manifold*> manifolds = {&pose_manifold, nullptr};
  ceres::NumericDiffOptions numeric_options;
  ceres::GradientChecker checker(cost.get(), &manifolds, numeric_options);
  ceres::GradientChecker::ProbeResults results;
  const double* parameters[] = {pose.data(), &scale};
  // Probe() judges each entry by its relative error, which is meaningless for
  // the entries that are zero by structure (the diagonal of -[R p]x); compare
  // against the Jacobian's size instead. Central differences on unit-sized
  // inputs are good to ~1e-8 relative.
  constexpr double kGradientRelTol = 1e-7;
  checker.Probe(parameters, kGradientRelTol, &results);
  ASSERT_EQ(results.local_jacobians.size(), 2u);
  for (int block = 0; block < 2; ++block) {
    const ceres::Matrix& analytic = results.local_jacobians[block];
    const ceres::Matrix& numeric = results.local_numeric_jacobians[block];
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(),
              kGradientRelTol * analytic.cwiseAbs().maxCoeff())
        << "block " << block << "\nanalytic\n"
        << analytic << "\nnumeric\n"
        << numeric;
  }
}

}  // namespace
}  // namespace calib::registration
