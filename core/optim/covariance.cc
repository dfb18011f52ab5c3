#include "core/optim/covariance.h"

#include <Eigen/Eigenvalues>
#include <ceres/cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <glog/logging.h>

#include <memory>
#include <unordered_map>

namespace calib {
namespace {

// Below this many residuals a dense SVD of the Jacobian is cheap and the most
// robust rank test; above it, sparse QR keeps memory linear in the number of
// residuals.
constexpr int kDenseSvdMaxResiduals = 20000;
// Up to this many free tangent parameters in the whole problem, the covariance
// comes from the normal equations J^T J accumulated block by block: O(m n^2)
// time and O(n^2) memory, where Ceres' algorithms store the m x n Jacobian
// (1e6 point pairs: 0.5 s instead of 25 s).
constexpr int kNormalEquationsMaxParameters = 64;
// Rank test of the normal equations after Jacobi scaling: smallest over largest
// eigenvalue, i.e. a reciprocal condition number of 1e-7 of the scaled
// Jacobian (squaring the condition number loses the rest of the precision).
constexpr double kMinScaledEigenvalueRatio = 1e-14;

constexpr char kRankDeficientMessage[] =
    "the Jacobian is rank deficient (some direction of the parameters is not "
    "observed by the data)";

// The covariance from the normal equations, when the problem has few enough
// free parameters (returns false, touching nothing, otherwise).
bool NormalEquationsCovariance(ceres::Problem* problem,
                               const std::vector<const double*>& blocks,
                               double scale,
                               CovarianceResult* result) {
  std::vector<double*> all_blocks;
  problem->GetParameterBlocks(&all_blocks);
  std::unordered_map<const double*, int> column;
  int n = 0;
  for (double* block : all_blocks) {
    if (problem->IsParameterBlockConstant(block)) continue;
    column[block] = n;
    n += problem->ParameterBlockTangentSize(block);
    if (n > kNormalEquationsMaxParameters) return false;
  }
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(n, n);
  std::vector<ceres::ResidualBlockId> residual_blocks;
  problem->GetResidualBlocks(&residual_blocks);
  std::vector<double*> parameters;
  std::vector<std::vector<double>> jacobians;
  std::vector<double*> jacobian_pointers;
  std::vector<double> residuals;
  using RowMajor =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (const ceres::ResidualBlockId id : residual_blocks) {
    problem->GetParameterBlocksForResidualBlock(id, &parameters);
    const int m = problem->GetCostFunctionForResidualBlock(id)->num_residuals();
    jacobians.resize(parameters.size());
    jacobian_pointers.assign(parameters.size(), nullptr);
    residuals.resize(m);
    for (size_t k = 0; k < parameters.size(); ++k) {
      if (column.count(parameters[k]) == 0) continue;  // constant
      jacobians[k].resize(m *
                          problem->ParameterBlockTangentSize(parameters[k]));
      jacobian_pointers[k] = jacobians[k].data();
    }
    double cost = 0.0;
    if (!problem->EvaluateResidualBlock(id,
                                        /*apply_loss_function=*/true,
                                        &cost,
                                        residuals.data(),
                                        jacobian_pointers.data())) {
      result->message = "a residual block could not be evaluated";
      return true;
    }
    for (size_t a = 0; a < parameters.size(); ++a) {
      if (jacobian_pointers[a] == nullptr) continue;
      const int size_a = problem->ParameterBlockTangentSize(parameters[a]);
      const Eigen::Map<const RowMajor> j_a(jacobian_pointers[a], m, size_a);
      for (size_t b = 0; b < parameters.size(); ++b) {
        if (jacobian_pointers[b] == nullptr) continue;
        const int size_b = problem->ParameterBlockTangentSize(parameters[b]);
        const Eigen::Map<const RowMajor> j_b(jacobian_pointers[b], m, size_b);
        jtj.block(column[parameters[a]], column[parameters[b]], size_a, size_b)
            .noalias() += j_a.transpose() * j_b;
      }
    }
  }
  // Jacobi scaling makes the rank test independent of the parameters' units.
  const Eigen::VectorXd diagonal = jtj.diagonal();
  if (n > 0 && !(diagonal.minCoeff() > 0.0)) {
    result->message = kRankDeficientMessage;
    return true;
  }
  const Eigen::VectorXd inv_sqrt = diagonal.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled =
      inv_sqrt.asDiagonal() * jtj * inv_sqrt.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  const Eigen::VectorXd eigenvalues = eigen.eigenvalues();  // ascending
  if (n > 0 &&
      !(eigenvalues(0) > kMinScaledEigenvalueRatio * eigenvalues(n - 1))) {
    result->message = kRankDeficientMessage;
    return true;
  }
  const Eigen::MatrixXd full =
      inv_sqrt.asDiagonal() *
      (eigen.eigenvectors() * eigenvalues.cwiseInverse().asDiagonal() *
       eigen.eigenvectors().transpose()) *
      inv_sqrt.asDiagonal();
  // The requested blocks' rows and columns (zero for a constant block, as
  // Ceres).
  int size = 0;
  for (const double* block : blocks) {
    result->offsets.push_back(size);
    size += problem->ParameterBlockTangentSize(block);
  }
  result->tangent = Eigen::MatrixXd::Zero(size, size);
  for (size_t a = 0; a < blocks.size(); ++a) {
    const auto ca = column.find(blocks[a]);
    if (ca == column.end()) continue;
    const int size_a = problem->ParameterBlockTangentSize(blocks[a]);
    for (size_t b = 0; b < blocks.size(); ++b) {
      const auto cb = column.find(blocks[b]);
      if (cb == column.end()) continue;
      const int size_b = problem->ParameterBlockTangentSize(blocks[b]);
      result->tangent.block(
          result->offsets[a], result->offsets[b], size_a, size_b) =
          scale * full.block(ca->second, cb->second, size_a, size_b);
    }
  }
  result->ok = true;
  return true;
}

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
  if (NormalEquationsCovariance(problem, blocks, scale, &result)) return result;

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
    result.message = std::string(kRankDeficientMessage) +
                     ", or the covariance computation failed";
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
