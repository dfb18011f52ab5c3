#include "problems/registration/registration.h"

#include "core/optim/covariance.h"
#include "core/parameter_blocks.h"
#include "core/solvers/umeyama.h"
#include "problems/registration/cost_functions.h"

#include <ceres/problem.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace calib::registration {
namespace {

// Median of chi^2 with 3 degrees of freedom: median(|r|^2) = kChi2Median3
// sigma^2 for isotropic Gaussian 3-D residuals, so sigma = sqrt(median /
// kChi2Median3) is an estimate that ignores up to half of the pairs being
// outliers.
constexpr double kChi2Median3 = 2.365973884;
// Floor of the estimated sigma (m): noise-free data must still give finite
// whitened residuals.
constexpr double kMinSigmaM = 1e-12;
// Refinement stages: the first from the closed form's sigma estimate (inflated
// by outliers), the second with the sigma re-estimated from the first's
// residuals.
constexpr int kNumStages = 2;
// Outlier flagging passes when sigma is estimated: with the robust (median)
// sigma, then with the sigma of the inliers of the first pass.
constexpr int kFlagPasses = 2;

std::vector<double> Errors(const PointPairs& pairs,
                           const Rigid3& t_from_s,
                           double scale) {
  std::vector<double> errors(pairs.size());
  for (int i = 0; i < pairs.size(); ++i) {
    errors[i] = (scale * (t_from_s.rotation * pairs.source[i]) +
                 t_from_s.translation - pairs.target[i])
                    .norm();
  }
  return errors;
}

double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / values.size());
}

double RobustSigma(const std::vector<double>& errors) {
  std::vector<double> squared(errors.size());
  for (size_t i = 0; i < errors.size(); ++i) squared[i] = errors[i] * errors[i];
  const auto middle = squared.begin() + squared.size() / 2;
  std::nth_element(squared.begin(), middle, squared.end());
  return std::max(kMinSigmaM, std::sqrt(*middle / kChi2Median3));
}

// One least-squares problem over the pose (and scale) of target_from_source,
// every pair a whitened residual block. Owns its parameter blocks, so the
// problem can be kept for the covariance.
struct PairProblem {
  std::array<double, kPoseBlockSize> pose;
  double scale = 1.0;
  ceres::Problem problem;

  PairProblem(const PointPairs& pairs,
              const Rigid3& initial,
              double initial_scale,
              bool with_scale,
              double sigma_m,
              LossType loss,
              double loss_scale_sigmas)
      : pose(PoseBlockFromRigid3(initial)), scale(initial_scale) {
    problem.AddParameterBlock(
        pose.data(), kPoseBlockSize, CreatePoseManifold());
    problem.AddParameterBlock(&scale, 1);
    // Without --with_scale the scale is not an unknown: the transform is rigid.
    if (!with_scale) problem.SetParameterBlockConstant(&scale);
    for (int i = 0; i < pairs.size(); ++i) {
      problem.AddResidualBlock(PointDistanceResidual::Create(
                                   pairs.source[i], pairs.target[i], sigma_m),
                               CreateLoss(loss, loss_scale_sigmas),
                               pose.data(),
                               &scale);
    }
  }

  Rigid3 transform() const { return Rigid3FromPoseBlock(pose.data()); }

  std::vector<const double*> free_blocks(bool with_scale) const {
    std::vector<const double*> blocks = {pose.data()};
    if (with_scale) blocks.push_back(&scale);
    return blocks;
  }
};

// Least squares: Ceres' covariance times `factor` (1 for a known sigma, else
// the residual variance). Robust loss: the sandwich, which needs no factor
// (core/optim/covariance.h).
void FillCovariance(PairProblem* pp,
                    bool with_scale,
                    bool robust,
                    double factor,
                    Estimate* estimate) {
  const CovarianceResult covariance =
      robust
          ? ComputeSandwichCovariance(&pp->problem, pp->free_blocks(with_scale))
          : ComputeTangentCovariance(
                &pp->problem, pp->free_blocks(with_scale), factor);
  if (covariance.ok) {
    estimate->covariance = PoseCovarianceFromTangent(covariance.tangent);
  } else {
    estimate->covariance_message = covariance.message;
  }
}

}  // namespace

Result Register(const PointPairs& pairs, const Options& options) {
  CHECK_EQ(pairs.source.size(), pairs.target.size());
  Result result;
  std::string why;
  if (!options.Check(&why)) {
    result.message = "invalid options: " + why;
    return result;
  }
  if (!CheckPointSet(pairs.source, options.source_name, &why) ||
      !CheckPointSet(pairs.target, options.target_name, &why)) {
    result.message = why;
    return result;
  }

  // 1. Closed form on all pairs.
  double seed_scale = 1.0;
  const std::optional<Rigid3> seed = SeedTargetFromSource(
      pairs.source, pairs.target, options.with_scale, &seed_scale, &why);
  if (!seed) {
    result.message = why;
    return result;
  }
  const int n = pairs.size();
  const int num_parameters = options.with_scale ? 7 : 6;
  result.closed_form.target_from_source = *seed;
  result.closed_form.scale = seed_scale;
  result.closed_form.errors_m = Errors(pairs, *seed, seed_scale);
  result.closed_form.rms_error_m = Rms(result.closed_form.errors_m);

  // The closed form is the least-squares optimum over all pairs, so its
  // covariance is the plain least-squares one, with the residual variance of
  // all pairs (outliers included: it is as uncertain as its residuals say).
  {
    PairProblem ls(pairs,
                   *seed,
                   seed_scale,
                   options.with_scale,
                   1.0,
                   LossType::kNone,
                   1.0);
    const double factor =
        options.sigma_m > 0.0
            ? options.sigma_m * options.sigma_m
            : ResidualVariance(LossFreeCost(&ls.problem), 3 * n, num_parameters)
                  .value_or(0.0);
    if (3 * n > num_parameters)
      FillCovariance(&ls,
                     options.with_scale,
                     /*robust=*/false,
                     factor,
                     &result.closed_form);
    else
      result.closed_form.covariance_message = "no residual degrees of freedom";
  }

  // 2. Robust refinement, re-estimating the point sigma between stages.
  result.sigma_estimated = !(options.sigma_m > 0.0);
  double sigma = result.sigma_estimated
                     ? RobustSigma(result.closed_form.errors_m)
                     : options.sigma_m;
  Rigid3 current = *seed;
  double current_scale = seed_scale;
  std::unique_ptr<PairProblem> final_problem;
  double loss_scale_sigmas = kAutoLossScaleSigmas;
  const int stages = result.sigma_estimated ? kNumStages : 1;
  for (int stage = 0; stage < stages; ++stage) {
    loss_scale_sigmas = options.loss_scale_m > 0.0
                            ? options.loss_scale_m / sigma
                            : kAutoLossScaleSigmas;
    final_problem = std::make_unique<PairProblem>(pairs,
                                                  current,
                                                  current_scale,
                                                  options.with_scale,
                                                  sigma,
                                                  options.loss,
                                                  loss_scale_sigmas);
    SolveOptions solve_options = options.solve;
    solve_options.linear_solver_type =
        ceres::DENSE_NORMAL_CHOLESKY;  // 6-7 unknowns
    if (!Solve(solve_options, &final_problem->problem, &result.summary)) {
      result.message = "the refinement failed: " + result.summary.BriefReport();
      return result;
    }
    ++result.num_refinement_stages;
    current = final_problem->transform();
    current_scale = final_problem->scale;
    if (stage + 1 < stages)
      sigma = RobustSigma(Errors(pairs, current, current_scale));
  }
  result.loss = options.loss;
  result.loss_scale_m =
      options.loss == LossType::kNone ? 0.0 : loss_scale_sigmas * sigma;
  result.refined.target_from_source = current;
  result.refined.scale = current_scale;
  result.refined.errors_m = Errors(pairs, current, current_scale);
  result.refined.rms_error_m = Rms(result.refined.errors_m);

  // 3. Outliers, weights, sigma, covariance. The median-based sigma is inflated
  // by the outliers themselves (about 6 % with 10 % of them), so when sigma is
  // estimated the outliers are flagged again with the sigma of the inliers
  // (kFlagPasses); the flagging rate of clean pairs is then the documented one.
  std::vector<double> whitened_squared(n);
  result.weights.resize(n);
  for (int i = 0; i < n; ++i) {
    const double e = result.refined.errors_m[i];
    whitened_squared[i] = (e / sigma) * (e / sigma);
    result.weights[i] =
        RobustWeight(options.loss, loss_scale_sigmas, whitened_squared[i]);
  }
  result.data_sigma_m = RobustSigma(result.refined.errors_m);
  double flag_sigma = result.sigma_estimated
                          ? RobustSigma(result.refined.errors_m)
                          : options.sigma_m;
  double inlier_sum = 0.0;
  int num_inliers = 0;
  for (int pass = 0; pass < (result.sigma_estimated ? kFlagPasses : 1);
       ++pass) {
    result.outlier_threshold_m = options.outlier_sigma * flag_sigma;
    result.is_outlier.assign(n, false);
    result.num_outliers = 0;
    inlier_sum = 0.0;
    num_inliers = 0;
    for (int i = 0; i < n; ++i) {
      const double e = result.refined.errors_m[i];
      result.is_outlier[i] = e > result.outlier_threshold_m;
      if (result.is_outlier[i]) {
        ++result.num_outliers;
      } else {
        inlier_sum += e * e;
        ++num_inliers;
      }
    }
    const int dof = 3 * num_inliers - num_parameters;
    if (dof > 0) flag_sigma = std::max(kMinSigmaM, std::sqrt(inlier_sum / dof));
  }
  result.inlier_rms_error_m =
      num_inliers > 0 ? std::sqrt(inlier_sum / num_inliers) : 0.0;
  result.sigma_m = result.sigma_estimated ? flag_sigma : options.sigma_m;
  // Least squares with a known sigma: the whitened problem's covariance is the
  // covariance; with an estimated sigma it is scaled by the residual variance.
  // A robust loss: the M-estimator's sandwich covariance, from the data alone.
  const bool robust = options.loss != LossType::kNone;
  const std::optional<double> factor =
      robust || !result.sigma_estimated
          ? std::optional<double>(1.0)
          : ResidualVariance(
                LossFreeCost(&final_problem->problem), 3 * n, num_parameters);
  if (factor) {
    FillCovariance(final_problem.get(),
                   options.with_scale,
                   robust,
                   *factor,
                   &result.refined);
  } else {
    result.refined.covariance_message =
        "no residual degrees of freedom to estimate the noise";
  }

  // 4. Leave-one-out prediction errors over the inliers.
  result.loo_errors_m.assign(n, std::numeric_limits<double>::quiet_NaN());
  if (options.leave_one_out) {
    std::vector<bool> inliers(n);
    for (int i = 0; i < n; ++i) inliers[i] = !result.is_outlier[i];
    result.loo_errors_m = LeaveOneOutErrors(
        pairs.source, pairs.target, inliers, options.with_scale);
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (inliers[i] && std::isfinite(result.loo_errors_m[i])) {
        sum += result.loo_errors_m[i] * result.loo_errors_m[i];
        ++count;
      }
    }
    result.loo_rms_error_m = count > 0 ? std::sqrt(sum / count) : 0.0;
  }
  result.ok = true;
  return result;
}

}  // namespace calib::registration
