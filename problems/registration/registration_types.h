#pragma once

#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"
#include "core/optim/solve.h"
#include "core/optim/staged_solve.h"

#include <Eigen/Core>
#include <ceres/solver.h>

#include <optional>
#include <string>
#include <vector>

namespace calib::registration {

// Options of Register(). Defaults are chosen so that the plain call works on
// good data and survives 10-20 % gross outliers.
struct Options {
  // Estimate a similarity p_t = s R p_s + t instead of a rigid transform
  // (Umeyama 1991).
  bool with_scale = false;

  // Robust loss of each pair's whitened 3-D residual. Cauchy: its influence
  // falls as 1/r for gross outliers, so 20 % of them move the result by a
  // fraction of its sigma.
  LossType loss = LossType::kCauchy;
  // Where the loss stops being quadratic, in metres of 3-D distance. 0 =
  // automatic: kAutoLossScaleSigmas times the estimated point sigma.
  double loss_scale_m = 0.0;

  // Known 1-sigma of each coordinate of a pair's residual R p_s + t - p_t (m).
  // 0 = unknown: estimated robustly from the residuals, and the covariance is
  // scaled by the residual variance (core/optim/covariance.h).
  double sigma_m = 0.0;

  // A pair is an outlier when its residual norm exceeds outlier_sigma times the
  // point sigma. For Gaussian noise, |r|/sigma follows a chi distribution with
  // 3 degrees of freedom: P(|r|/sigma > 4) = 0.11 %, so about one clean pair in
  // 900 is flagged.
  double outlier_sigma = 4.0;

  // Compute the leave-one-out prediction error of every pair (O(N), closed form
  // on the inliers with that pair removed).
  bool leave_one_out = true;

  // Names of the two frames in messages ("camera points are collinear").
  std::string source_name = "source";
  std::string target_name = "target";

  SolveOptions solve;

  // False, with the reason, when an option is out of range.
  bool Check(std::string* error) const;
};

// One estimate of target_from_source with its uncertainty.
struct Estimate {
  Rigid3 target_from_source;
  double scale = 1.0;
  // Covariance of [rotation vector of a small left correction (rad,
  // target-frame axes), translation (m)]; empty when it could not be computed
  // (see covariance_message).
  Eigen::MatrixXd
      covariance;  // 6x6, or 7x7 with the scale last when with_scale
  std::string covariance_message;
  // Per-pair residual norm |s R p_s + t - p_t| (m).
  std::vector<double> errors_m;
  double rms_error_m = 0.0;  // over all pairs
};

struct Result {
  // False when the data cannot be calibrated; `message` then says why
  // (degenerate data: fewer than 3 pairs, coincident or collinear points,
  // failed solve).
  bool ok = false;
  std::string message;

  // The closed form (Arun / Umeyama: least squares over all pairs, no
  // robustness); its covariance uses the plain least-squares residual variance
  // of all pairs.
  Estimate closed_form;
  // The robust Ceres refinement; its covariance uses the robust residual
  // variance.
  Estimate refined;

  // Estimated (or given) 1-sigma per coordinate of the pair residual (m), from
  // the inliers.
  double sigma_m = 0.0;
  bool sigma_estimated = true;
  // The robust (median-based) sigma of the refined residuals, computed even
  // when sigma was given, to check a given sigma against the data (m).
  double data_sigma_m = 0.0;
  // Loss used and its scale (m).
  LossType loss = LossType::kCauchy;
  double loss_scale_m = 0.0;
  // Pairs with an error above this are outliers (m): outlier_sigma times the
  // robust sigma.
  double outlier_threshold_m = 0.0;

  // Per pair (input order): robust weight rho'(s) at the refined solution (1 =
  // full weight), outlier flag, and leave-one-out prediction error (m; NaN when
  // not computed).
  std::vector<double> weights;
  std::vector<bool> is_outlier;
  std::vector<double> loo_errors_m;
  int num_outliers = 0;
  // RMS over the inliers of the refined residual, and of the leave-one-out
  // error (m).
  double inlier_rms_error_m = 0.0;
  double loo_rms_error_m = 0.0;

  // Ceres summary of the final refinement stage.
  ceres::Solver::Summary summary;
  int num_refinement_stages = 0;
};

// Below this ratio of its second to its first principal spread
// (PrincipalSpreads, core/solvers/umeyama.h) a point set is called nearly
// collinear when a rotation cannot be fixed: rounding or noise across a line
// is what keeps it off the exact line.
inline constexpr double kNearlyCollinearRatio = 1e-2;

// PrincipalSpreads as a message: "principal spreads 0.152, 4.1e-05, 2.3e-05 m"
// (3 significant digits, largest first).
std::string DescribeSpreads(const Eigen::Vector3d& spreads_m);

}  // namespace calib::registration
