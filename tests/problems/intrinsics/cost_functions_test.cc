#include "problems/intrinsics/cost_functions.h"

#include "core/camera/camera_model.h"
#include "core/parameter_blocks.h"
#include "tests/testing/random.h"

#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace calib::intrinsics {
namespace {

// Plausible parameters of every model (640x480).
std::vector<double> ParamsOf(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
      return {520, 515, 322, 241};
    case CameraModelType::kRadtan5:
      return {520, 515, 322, 241, -0.25, 0.08, 0.001, -0.0005, 0.01};
    case CameraModelType::kRational8:
      return {520,
              515,
              322,
              241,
              -0.25,
              0.08,
              0.001,
              -0.0005,
              0.01,
              0.02,
              -0.01,
              0.005};
    case CameraModelType::kDoubleSphere:
      return {250, 249, 322, 241, -0.2, 0.6};
    case CameraModelType::kKannalaBrandt4:
      break;
  }
  return {300, 300, 322, 241, 0.05, -0.02, 0.01, -0.002};
}

TEST(CornerReprojectionResidual, IsZeroAtTheTruthAndItsJacobianIsRight) {
  for (CameraModelType type : kAllCameraModelTypes) {
    SCOPED_TRACE(CameraModelName(type));
    std::vector<double> params = ParamsOf(type);
    const Rigid3 camera_from_board(
        Eigen::Quaterniond(
            Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0.5).normalized())),
        Eigen::Vector3d(-0.1, -0.05, 0.4));
    std::array<double, kPoseBlockSize> pose =
        PoseBlockFromRigid3(camera_from_board);
    for (const Eigen::Vector2d& p :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.2, 0.125)}) {
      Eigen::Vector2d pixel;
      ASSERT_TRUE(Project(type,
                          params.data(),
                          camera_from_board * Eigen::Vector3d(p.x(), p.y(), 0),
                          &pixel));
      VisitCameraModel(type, [&](auto model) {
        using Model = decltype(model);
        std::unique_ptr<ceres::CostFunction> cost(
            CornerReprojectionResidual<Model>::Create(p, pixel, 0.5));
        const double* blocks[2] = {params.data(), pose.data()};
        double residual[2];
        ASSERT_TRUE(cost->Evaluate(blocks, residual, nullptr));
        EXPECT_NEAR(residual[0], 0.0, 1e-9);
        EXPECT_NEAR(residual[1], 0.0, 1e-9);
        // Moved by 1 px in x, the weighted residual is -0.5 (weight 0.5).
        std::unique_ptr<ceres::CostFunction> moved(
            CornerReprojectionResidual<Model>::Create(
                p, pixel + Eigen::Vector2d(1, 0), 0.5));
        ASSERT_TRUE(moved->Evaluate(blocks, residual, nullptr));
        EXPECT_NEAR(residual[0], -0.5, 1e-9);
        // Autodiff against central differences in the tangent spaces: the
        // intrinsics directly, the pose through PoseManifold::Plus.
        Eigen::Matrix<double, 2, Model::kNumParams, Eigen::RowMajor> j_params;
        Eigen::Matrix<double, 2, kPoseBlockSize, Eigen::RowMajor> j_pose;
        double* jacobians[2] = {j_params.data(), j_pose.data()};
        ASSERT_TRUE(cost->Evaluate(blocks, residual, jacobians));
        Eigen::Matrix<double, kPoseBlockSize, 6, Eigen::RowMajor> plus;
        PoseManifold manifold;
        manifold.PlusJacobian(pose.data(), plus.data());
        const Eigen::Matrix<double, 2, 6> j_tangent = j_pose * plus;
        auto residual_at = [&](const std::vector<double>& q,
                               const std::array<double, kPoseBlockSize>& x) {
          const double* b[2] = {q.data(), x.data()};
          double r[2];
          EXPECT_TRUE(cost->Evaluate(b, r, nullptr));
          return Eigen::Vector2d(r[0], r[1]);
        };
        for (int j = 0; j < 6; ++j) {
          const double h = 1e-6;
          double delta[6] = {0, 0, 0, 0, 0, 0};
          std::array<double, kPoseBlockSize> plus_x, minus_x;
          delta[j] = h;
          manifold.Plus(pose.data(), delta, plus_x.data());
          delta[j] = -h;
          manifold.Plus(pose.data(), delta, minus_x.data());
          const Eigen::Vector2d numeric =
              (residual_at(params, plus_x) - residual_at(params, minus_x)) /
              (2 * h);
          EXPECT_LT((numeric - j_tangent.col(j)).norm(),
                    1e-5 * (1 + numeric.norm()))
              << "pose tangent " << j;
        }
        for (int i = 0; i < Model::kNumParams; ++i) {
          const double h = 1e-6 * std::max(1.0, std::abs(params[i]));
          std::vector<double> up = params, down = params;
          up[i] += h;
          down[i] -= h;
          const Eigen::Vector2d numeric =
              (residual_at(up, pose) - residual_at(down, pose)) / (2 * h);
          EXPECT_LT((numeric - j_params.col(i)).norm(),
                    1e-5 * (1 + numeric.norm()))
              << "parameter " << i;
        }
      });
    }
  }
}

TEST(CornerReprojectionResidual, FailsBehindTheCamera) {
  const std::vector<double> params = ParamsOf(CameraModelType::kRadtan5);
  const std::array<double, kPoseBlockSize> pose = PoseBlockFromRigid3(
      Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -1)));
  std::unique_ptr<ceres::CostFunction> cost(
      CornerReprojectionResidual<Radtan5Model>::Create(
          {0, 0}, {320, 240}, 1.0));
  const double* blocks[2] = {params.data(), pose.data()};
  double residual[2];
  EXPECT_FALSE(cost->Evaluate(blocks, residual, nullptr));
}

}  // namespace
}  // namespace calib::intrinsics
