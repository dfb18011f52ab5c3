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

// The residual variance sigma^2 = 2 cost / (m - n) (cost = 1/2 sum of squared
// residuals without robust losses, m residuals, n effective parameters).
// std::nullopt when m <= n: nothing is left over to estimate the noise from.
std::optional<double> ResidualVariance(double loss_free_cost,
                                       int num_residuals,
                                       int num_effective_parameters);

// The factor that turns Ceres' covariance of a problem with robust losses into
// the covariance of the M-estimator, with the noise level estimated from the
// residuals.
//
// With robust losses Ceres' Jacobian is J~ = sqrt(rho') J (corrector.cc drops
// the second-order term since rho'' <= 0), so Covariance gives (J^T W J)^-1, W
// = diag(rho'). The M-estimator's asymptotic covariance is the sandwich H^-1 B
// H^-1 (Huber, "Robust Statistics", 1981, sec. 7.6). Assuming every block
// contributes alike, it is (J^T W J)^-1 times
//   f = B_c * A / H_c^2,   with, over the m = N d residual components of the N
//   blocks, A   = 1/m sum_i d rho'_i                      (mean robust weight),
//   H_c = 1/m sum_i (d rho'_i + 2 rho''_i s_i)    (mean curvature of the robust
//   cost), B_c = 1/(m - n) sum_i rho'_i^2 s_i            (robust residual
//   variance),
// s_i the squared norm of whitened block i and n the number of effective
// parameters. For loss none f = 2 cost / (m - n), the plain residual variance.
// Validated by Monte-Carlo in tests/core/optim and tests/problems/registration.
// std::nullopt when m <= n or the curvature is not positive (the loss gives no
// information).
std::optional<double> RobustCovarianceScale(
    const std::vector<double>& squared_norms,
    int block_dimension,
    LossType loss,
    double loss_scale,
    int num_effective_parameters);

// A 6x6 pose tangent covariance (core/parameter_blocks.h: [delta_q, delta_t])
// turned into the covariance of [rotation vector (rad), translation (m)] of a
// small correction applied on the left (in the target frame): the rotation rows
// and columns are multiplied by 2.
Eigen::Matrix<double, 6, 6> PoseCovarianceFromTangent(
    const Eigen::Matrix<double, 6, 6>& tangent);

// The covariance of the inverse b_from_a, given the covariance
// `a_from_b_covariance` of a_from_b in the [rotation vector of a left
// correction (rad), translation (m)] convention above. With R' = exp(dtheta) R
// and t' = t + dt, the inverse's corrections are
//   dtheta_inv = -R^T dtheta,   dt_inv = -R^T [t]x dtheta - R^T dt   (first
//   order).
Eigen::Matrix<double, 6, 6> InversePoseCovariance(
    const Rigid3& a_from_b,
    const Eigen::Matrix<double, 6, 6>& a_from_b_covariance);

}  // namespace calib
