#pragma once

#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"

#include <Eigen/Core>
#include <ceres/problem.h>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// The covariance of some parameter blocks of a solved problem.
//
// Ceres' covariance (covariance.h) is (J^T J)^-1 in the joint tangent space of
// the blocks, with J the Jacobian of the whitened (and robustified, at the
// solution) residuals. When the residuals were whitened by a KNOWN sigma it is
// the covariance itself (scale = 1); when the sigma was only a guess, multiply
// by the residual variance (ResidualVariance()). A rank- deficient Jacobian (an
// unobservable direction) is a result, `ok == false` with a message, never a
// crash.
struct CovarianceResult {
  bool ok = false;
  // Why `ok` is false ("rank deficient: ...", "Compute() failed"), empty
  // otherwise.
  std::string message;
  // Joint covariance in the stacked tangent spaces of the requested blocks, in
  // their order, already multiplied by `scale`. Empty when !ok.
  Eigen::MatrixXd tangent;
  // Offset of each requested block's rows in `tangent`.
  std::vector<int> offsets;
};

// Joint tangent-space covariance of `blocks` (each must be in *problem), times
// `scale`. Three algorithms, by problem size, each reporting rank deficiency:
//  - at most 64 free tangent parameters in the whole problem: the normal
//    equations J^T J accumulated block by block (linear in the number of
//    residuals, no Jacobian stored), rank deficient when the smallest
//    eigenvalue of the Jacobi-scaled J^T J is below 1e-14 of the largest;
//  - else, up to 20000 residuals: Ceres' DENSE_SVD, rank deficient below a
//    reciprocal condition number of 1e-14;
//  - else Ceres' SPARSE_QR, with SuiteSparseQR's own rank test.
CovarianceResult ComputeTangentCovariance(
    ceres::Problem* problem,
    const std::vector<const double*>& blocks,
    double scale);

// The covariance of an M-estimator (a problem with robust losses) from the data
// alone, to first order and without assuming the noise level or that blocks
// behave alike: the sandwich (Huber, "Robust Statistics", 1981, sec. 7.6;
// White 1980 for the m / (m - n) correction)
//   C = m / (m - n)  H^-1 B H^-1,
//   H = sum_i J_i^T (rho'_i I + 2 rho''_i r_i r_i^T) J_i,
//   B = sum_i rho'_i^2 J_i^T r_i r_i^T J_i,
// with r_i, J_i the whitened residuals and tangent Jacobians of block i without
// its loss, rho' and rho'' the loss derivatives at |r_i|^2 (1 and 0 without a
// loss), m residuals and n free tangent parameters in the whole problem. For
// problems with at most 64 free parameters; ok == false with a message when H
// is singular or not positive definite (a loss so tight that the cost is not
// convex at the solution).
CovarianceResult ComputeSandwichCovariance(
    ceres::Problem* problem, const std::vector<const double*>& blocks);

// The residual variance sigma^2 = 2 cost / (m - n) (cost = 1/2 sum of squared
// residuals without robust losses, m residuals, n effective parameters).
// std::nullopt when m <= n: nothing is left over to estimate the noise from.
std::optional<double> ResidualVariance(double loss_free_cost,
                                       int num_residuals,
                                       int num_effective_parameters);

// A tangent covariance whose first 6 rows are a pose block
// (core/parameter_blocks.h: [delta_q, delta_t], possibly followed by more
// parameters) turned into the covariance of [rotation vector (rad),
// translation (m), ...] of a small correction applied on the left (in the
// target frame): the rotation rows and columns are multiplied by 2. At least
// 3 x 3 (CHECK).
Eigen::MatrixXd PoseCovarianceFromTangent(const Eigen::MatrixXd& tangent);

// The covariance of the inverse b_from_a, given the covariance
// `a_from_b_covariance` of a_from_b in the [rotation vector of a left
// correction (rad), translation (m)] convention above. With R' = exp(dtheta) R
// and t' = t + dt, the inverse's corrections are
//   dtheta_inv = -R^T dtheta,   dt_inv = -R^T [t]x dtheta - R^T dt   (first
//   order).
Eigen::Matrix<double, 6, 6> InversePoseCovariance(
    const Rigid3& a_from_b,
    const Eigen::Matrix<double, 6, 6>& a_from_b_covariance);

// The 1-sigma of the rotation-vector components (rad) of `t`, from the
// covariance `left_covariance` of a small rotation applied on the left (the
// rotation block of the convention above), carried over by
// SO3LeftJacobianInverse. Negative variances (round-off) count as 0.
Eigen::Vector3d RotationVectorSigma(const Rigid3& t,
                                    const Eigen::Matrix3d& left_covariance);

}  // namespace calib
