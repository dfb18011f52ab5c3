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

using RowMajorMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Column offsets of the free (non-constant) parameter blocks in the stacked
// tangent space; n = 0 and ok = false when there are more than
// kNormalEquationsMaxParameters.
struct FreeColumns {
  std::unordered_map<const double*, int> column;
  int n = 0;
  bool ok = false;
};

FreeColumns MapFreeColumns(const ceres::Problem& problem) {
  FreeColumns free;
  std::vector<double*> all_blocks;
  problem.GetParameterBlocks(&all_blocks);
  for (double* block : all_blocks) {
    if (problem.IsParameterBlockConstant(block)) continue;
    free.column[block] = free.n;
    free.n += problem.ParameterBlockTangentSize(block);
    if (free.n > kNormalEquationsMaxParameters) return FreeColumns();
  }
  free.ok = true;
  return free;
}

// One residual block evaluated: its residuals r (m) and the tangent Jacobians
// of its free parameter blocks (row-major m x size, nullptr for a constant
// block), with the columns they occupy.
struct BlockEvaluation {
  int m = 0;
  std::vector<double> residuals;
  std::vector<double*> parameters;
  std::vector<std::vector<double>> jacobians;
  std::vector<double*> jacobian_pointers;
  std::vector<int> columns, sizes;
};

// Evaluates every residual block (with or without its loss) and calls
// visit(id, evaluation). False when a block could not be evaluated.
template <typename Visit>
bool VisitResidualBlocks(ceres::Problem* problem,
                         const FreeColumns& free,
                         bool apply_loss_function,
                         Visit visit) {
  std::vector<ceres::ResidualBlockId> residual_blocks;
  problem->GetResidualBlocks(&residual_blocks);
  BlockEvaluation e;
  for (const ceres::ResidualBlockId id : residual_blocks) {
    problem->GetParameterBlocksForResidualBlock(id, &e.parameters);
    e.m = problem->GetCostFunctionForResidualBlock(id)->num_residuals();
    const size_t k_max = e.parameters.size();
    e.jacobians.resize(k_max);
    e.jacobian_pointers.assign(k_max, nullptr);
    e.columns.assign(k_max, -1);
    e.sizes.assign(k_max, 0);
    e.residuals.resize(e.m);
    for (size_t k = 0; k < k_max; ++k) {
      const auto it = free.column.find(e.parameters[k]);
      if (it == free.column.end()) continue;  // constant
      e.columns[k] = it->second;
      e.sizes[k] = problem->ParameterBlockTangentSize(e.parameters[k]);
      e.jacobians[k].resize(e.m * e.sizes[k]);
      e.jacobian_pointers[k] = e.jacobians[k].data();
    }
    double cost = 0.0;
    if (!problem->EvaluateResidualBlock(id,
                                        apply_loss_function,
                                        &cost,
                                        e.residuals.data(),
                                        e.jacobian_pointers.data())) {
      return false;
    }
    visit(id, e);
  }
  return true;
}

// The block's Jacobian as one m x n row-major matrix over all free columns.
RowMajorMatrix StackedJacobian(const BlockEvaluation& e, int n) {
  RowMajorMatrix j = RowMajorMatrix::Zero(e.m, n);
  for (size_t k = 0; k < e.parameters.size(); ++k) {
    if (e.jacobian_pointers[k] == nullptr) continue;
    j.middleCols(e.columns[k], e.sizes[k]) += Eigen::Map<const RowMajorMatrix>(
        e.jacobian_pointers[k], e.m, e.sizes[k]);
  }
  return j;
}

// The inverse of a symmetric positive definite n x n matrix; false (with the
// rank-deficiency message) when it is not positive definite within
// kMinScaledEigenvalueRatio after Jacobi scaling, which makes the test
// independent of the parameters' units.
bool InvertSymmetric(const Eigen::MatrixXd& a,
                     Eigen::MatrixXd* inverse,
                     std::string* message) {
  const int n = static_cast<int>(a.rows());
  if (n == 0) {
    *inverse = a;
    return true;
  }
  const Eigen::VectorXd diagonal = a.diagonal();
  if (!(diagonal.minCoeff() > 0.0)) {
    *message = kRankDeficientMessage;
    return false;
  }
  const Eigen::VectorXd inv_sqrt = diagonal.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled =
      inv_sqrt.asDiagonal() * a * inv_sqrt.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  const Eigen::VectorXd eigenvalues = eigen.eigenvalues();  // ascending
  if (!(eigenvalues(0) > kMinScaledEigenvalueRatio * eigenvalues(n - 1))) {
    *message = kRankDeficientMessage;
    return false;
  }
  *inverse = inv_sqrt.asDiagonal() *
             (eigen.eigenvectors() * eigenvalues.cwiseInverse().asDiagonal() *
              eigen.eigenvectors().transpose()) *
             inv_sqrt.asDiagonal();
  return true;
}

// The requested blocks' rows and columns of `full` (zero for a constant block,
// as Ceres), times `scale`.
void ExtractBlocks(const ceres::Problem& problem,
                   const FreeColumns& free,
                   const Eigen::MatrixXd& full,
                   const std::vector<const double*>& blocks,
                   double scale,
                   CovarianceResult* result) {
  int size = 0;
  for (const double* block : blocks) {
    result->offsets.push_back(size);
    size += problem.ParameterBlockTangentSize(block);
  }
  result->tangent = Eigen::MatrixXd::Zero(size, size);
  for (size_t a = 0; a < blocks.size(); ++a) {
    const auto ca = free.column.find(blocks[a]);
    if (ca == free.column.end()) continue;
    const int size_a = problem.ParameterBlockTangentSize(blocks[a]);
    for (size_t b = 0; b < blocks.size(); ++b) {
      const auto cb = free.column.find(blocks[b]);
      if (cb == free.column.end()) continue;
      const int size_b = problem.ParameterBlockTangentSize(blocks[b]);
      result->tangent.block(
          result->offsets[a], result->offsets[b], size_a, size_b) =
          scale * full.block(ca->second, cb->second, size_a, size_b);
    }
  }
  result->ok = true;
}

// The covariance from the normal equations, when the problem has few enough
// free parameters (returns false, touching nothing, otherwise).
bool NormalEquationsCovariance(ceres::Problem* problem,
                               const std::vector<const double*>& blocks,
                               double scale,
                               CovarianceResult* result) {
  const FreeColumns free = MapFreeColumns(*problem);
  if (!free.ok) return false;
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(free.n, free.n);
  const bool evaluated = VisitResidualBlocks(
      problem,
      free,
      /*apply_loss_function=*/true,
      [&](ceres::ResidualBlockId, const BlockEvaluation& e) {
        const RowMajorMatrix j = StackedJacobian(e, free.n);
        jtj.noalias() += j.transpose() * j;
      });
  if (!evaluated) {
    result->message = "a residual block could not be evaluated";
    return true;
  }
  Eigen::MatrixXd inverse;
  if (!InvertSymmetric(jtj, &inverse, &result->message)) return true;
  ExtractBlocks(*problem, free, inverse, blocks, scale, result);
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

CovarianceResult ComputeSandwichCovariance(
    ceres::Problem* problem, const std::vector<const double*>& blocks) {
  CHECK(problem != nullptr);
  CovarianceResult result;
  const FreeColumns free = MapFreeColumns(*problem);
  if (!free.ok) {
    result.message = "the sandwich covariance needs at most " +
                     std::to_string(kNormalEquationsMaxParameters) +
                     " free parameters";
    return result;
  }
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(free.n, free.n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(free.n, free.n);
  int m = 0;
  const bool evaluated = VisitResidualBlocks(
      problem,
      free,
      /*apply_loss_function=*/false,
      [&](ceres::ResidualBlockId id, const BlockEvaluation& e) {
        const RowMajorMatrix j = StackedJacobian(e, free.n);
        const Eigen::Map<const Eigen::VectorXd> r(e.residuals.data(), e.m);
        double rho[3] = {r.squaredNorm(), 1.0, 0.0};
        if (const ceres::LossFunction* loss =
                problem->GetLossFunctionForResidualBlock(id)) {
          loss->Evaluate(r.squaredNorm(), rho);
        }
        const Eigen::VectorXd jtr = j.transpose() * r;
        // Hessian of rho(|r|^2) / 2 in the Gauss-Newton sense:
        // J^T (rho' I + 2 rho'' r r^T) J.
        h.noalias() +=
            rho[1] * (j.transpose() * j) + 2.0 * rho[2] * jtr * jtr.transpose();
        // Outer product of the block's gradient rho' J^T r.
        b.noalias() += (rho[1] * rho[1]) * jtr * jtr.transpose();
        m += e.m;
      });
  if (!evaluated) {
    result.message = "a residual block could not be evaluated";
    return result;
  }
  if (m <= free.n) {
    result.message = "no residual degrees of freedom";
    return result;
  }
  Eigen::MatrixXd h_inverse;
  if (!InvertSymmetric(h, &h_inverse, &result.message)) {
    result.message +=
        " (or the robust loss is so tight that the cost is not convex at the "
        "solution: raise the loss scale)";
    return result;
  }
  const Eigen::MatrixXd sandwich = h_inverse * b * h_inverse;
  ExtractBlocks(*problem,
                free,
                0.5 * (sandwich + sandwich.transpose()),
                blocks,
                static_cast<double>(m) / (m - free.n),
                &result);
  return result;
}

std::optional<double> ResidualVariance(double loss_free_cost,
                                       int num_residuals,
                                       int num_effective_parameters) {
  const int dof = num_residuals - num_effective_parameters;
  if (dof <= 0) return std::nullopt;
  return 2.0 * loss_free_cost / dof;
}

Eigen::MatrixXd PoseCovarianceFromTangent(const Eigen::MatrixXd& tangent) {
  CHECK_GE(tangent.rows(), 3);
  CHECK_EQ(tangent.rows(), tangent.cols());
  Eigen::MatrixXd jacobian =
      Eigen::MatrixXd::Identity(tangent.rows(), tangent.cols());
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

Eigen::Vector3d RotationVectorSigma(const Rigid3& t,
                                    const Eigen::Matrix3d& left_covariance) {
  const Eigen::Matrix3d j = SO3LeftJacobianInverse(t.RotationVector());
  return (j * left_covariance * j.transpose())
      .diagonal()
      .cwiseMax(0.0)
      .cwiseSqrt();
}

}  // namespace calib
