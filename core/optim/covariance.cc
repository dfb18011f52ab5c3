#include "core/optim/covariance.h"

#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <glog/logging.h>

#include <memory>

namespace calib {
namespace {

// Below this many residuals a dense SVD of the Jacobian is cheap and the most
// robust rank test; above it, sparse QR keeps memory linear in the number of
// residuals.
constexpr int kDenseSvdMaxResiduals = 20000;

}  // namespace

CovarianceResult ComputeTangentCovariance(
    ceres::Problem* problem,
    const std::vector<const double*>& blocks,
    double scale) {
  CHECK(problem != nullptr);
  CovarianceResult result;
  if (blocks.empty()) {
    result.ok = true;
    return result;
  }
  ceres::Covariance::Options options;
  options.algorithm_type = problem->NumResiduals() <= kDenseSvdMaxResiduals
                               ? ceres::DENSE_SVD
                               : ceres::SPARSE_QR;
  options.min_reciprocal_condition_number = 1e-14;
  options.null_space_rank =
      0;  // rank deficiency is reported, not pseudo-inverted
  ceres::Covariance covariance(options);

  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < blocks.size(); ++i) {
    for (size_t j = i; j < blocks.size(); ++j)
      pairs.emplace_back(blocks[i], blocks[j]);
  }
  if (!covariance.Compute(pairs, problem)) {
    result.message =
        "the Jacobian is rank deficient (some direction of the parameters is "
        "not observed by "
        "the data), or the covariance computation failed";
    return result;
  }
  int size = 0;
  for (const double* block : blocks) {
    result.offsets.push_back(size);
    size += problem->ParameterBlockTangentSize(block);
  }
  result.tangent.resize(size, size);
  if (!covariance.GetCovarianceMatrixInTangentSpace(blocks,
                                                    result.tangent.data())) {
    result.message = "GetCovarianceMatrixInTangentSpace() failed";
    result.tangent.resize(0, 0);
    result.offsets.clear();
    return result;
  }
  // Ceres writes row-major; the matrix is symmetric, so the column-major read
  // is the same.
  result.tangent *= scale;
  result.ok = true;
  return result;
}

std::optional<double> ResidualVariance(double loss_free_cost,
                                       int num_residuals,
                                       int num_effective_parameters) {
  const int dof = num_residuals - num_effective_parameters;
  if (dof <= 0) return std::nullopt;
  return 2.0 * loss_free_cost / dof;
}

std::optional<double> RobustCovarianceScale(
    const std::vector<double>& squared_norms,
    int block_dimension,
    LossType loss,
    double loss_scale,
    int num_effective_parameters) {
  CHECK_GT(block_dimension, 0);
  const double m = static_cast<double>(squared_norms.size()) * block_dimension;
  if (!(m > num_effective_parameters)) return std::nullopt;
  std::unique_ptr<ceres::LossFunction> loss_function(
      CreateLoss(loss, loss_scale));
  double sum_weight = 0.0, sum_curvature = 0.0, sum_b = 0.0;
  for (const double s : squared_norms) {
    double rho[3] = {s, 1.0, 0.0};
    if (loss_function) loss_function->Evaluate(s, rho);
    sum_weight += block_dimension * rho[1];
    sum_curvature += block_dimension * rho[1] + 2.0 * rho[2] * s;
    sum_b += rho[1] * rho[1] * s;
  }
  const double a = sum_weight / m;
  const double h = sum_curvature / m;
  const double b = sum_b / (m - num_effective_parameters);
  if (!(h > 0.0)) return std::nullopt;
  return b * a / (h * h);
}

Eigen::Matrix<double, 6, 6> PoseCovarianceFromTangent(
    const Eigen::Matrix<double, 6, 6>& tangent) {
  Eigen::Matrix<double, 6, 6> jacobian =
      Eigen::Matrix<double, 6, 6>::Identity();
  jacobian.topLeftCorner<3, 3>() *= 2.0;  // rotation vector = 2 * delta_q
  return jacobian * tangent * jacobian.transpose();
}

Eigen::Matrix<double, 6, 6> InversePoseCovariance(
    const Rigid3& a_from_b,
    const Eigen::Matrix<double, 6, 6>& a_from_b_covariance) {
  const Eigen::Matrix3d rt = a_from_b.rotation.toRotationMatrix().transpose();
  Eigen::Matrix<double, 6, 6> jacobian = Eigen::Matrix<double, 6, 6>::Zero();
  jacobian.topLeftCorner<3, 3>() = -rt;
  jacobian.bottomLeftCorner<3, 3>() = -rt * SkewSymmetric(a_from_b.translation);
  jacobian.bottomRightCorner<3, 3>() = -rt;
  return jacobian * a_from_b_covariance * jacobian.transpose();
}

}  // namespace calib
