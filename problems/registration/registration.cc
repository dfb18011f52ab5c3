#include "problems/registration/registration.h"

#include "core/optim/covariance.h"
#include "core/optim/robust_scale.h"
#include "core/optim/staged_solve.h"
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

// Floor of the estimated sigma (m): noise-free data must still give finite
// whitened residuals.
constexpr double kMinSigmaM = 1e-12;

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

// The point pairs as a staged problem: the pose (and scale) of
// target_from_source, one whitened 3-D residual block per pair. Owns the
// parameter blocks, so their values carry from stage to stage.
class PairsProblem : public StagedProblem {
 public:
  PairsProblem(const PointPairs& pairs,
               const Rigid3& initial,
               double initial_scale,
               bool with_scale,
               double sigma_m)
      : pairs_(pairs),
        pose_(PoseBlockFromRigid3(initial)),
        scale_(initial_scale),
        with_scale_(with_scale),
        sigma_m_(sigma_m) {}

  int NumObservations() const override { return pairs_.size(); }
  int ResidualSize(int) const override { return 3; }
  int NumFreeParameters() const override { return with_scale_ ? 7 : 6; }
  void AddParameterBlocks(ceres::Problem* problem) override {
    stage_sigma_m_ = sigma_m_;
    problem->AddParameterBlock(
        pose_.data(), kPoseBlockSize, CreatePoseManifold());
    problem->AddParameterBlock(&scale_, 1);
    // Without --with_scale the scale is not an unknown: the transform is
    // rigid.
    if (!with_scale_) problem->SetParameterBlockConstant(&scale_);
  }
  void AddResidualBlock(int i,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    problem->AddResidualBlock(PointDistanceResidual::Create(
                                  pairs_.source[i], pairs_.target[i], sigma_m_),
                              loss,
                              pose_.data(),
                              &scale_);
  }
  double WhitenedNorm(int i) const override { return Error(i) / sigma_m_; }
  // Robust: the median's chi-3 sigma of the used pairs. Inliers: their RMS
  // per coordinate with 3 n - p degrees of freedom.
  void EstimateSigmas(const std::vector<bool>& use,
                      SigmaSource source) override {
    std::vector<double> errors;
    double sum = 0.0;
    for (int i = 0; i < pairs_.size(); ++i) {
      if (!use[i]) continue;
      errors.push_back(Error(i));
      sum += errors.back() * errors.back();
    }
    const int dof = 3 * static_cast<int>(errors.size()) - NumFreeParameters();
    if (source == SigmaSource::kRobust) {
      sigma_m_ = std::max(kMinSigmaM, RobustSigma3d(std::move(errors)));
    } else if (dof > 0) {
      sigma_m_ = std::max(kMinSigmaM, std::sqrt(sum / dof));
    }
  }
  double InSigmas(double metres) const override { return metres / sigma_m_; }
  std::vector<const double*> CovarianceBlocks() const override {
    std::vector<const double*> blocks = {pose_.data()};
    if (with_scale_) blocks.push_back(&scale_);
    return blocks;
  }

  Rigid3 transform() const { return Rigid3FromPoseBlock(pose_.data()); }
  double scale() const { return scale_; }
  double sigma_m() const { return sigma_m_; }
  // The sigma the last stage's residuals were whitened with.
  double stage_sigma_m() const { return stage_sigma_m_; }

 private:
  double Error(int i) const {
    return (scale_ * (transform().rotation * pairs_.source[i]) +
            transform().translation - pairs_.target[i])
        .norm();
  }

  const PointPairs& pairs_;
  std::array<double, kPoseBlockSize> pose_;
  double scale_ = 1.0;
  const bool with_scale_;
  double sigma_m_;
  double stage_sigma_m_;
};

// The covariance of a result, 6x6 (7x7 with the scale) in the pose
// convention of core/optim/covariance.h, or the message.
void SetCovariance(const CovarianceResult& covariance, Estimate* estimate) {
  if (covariance.ok) {
    estimate->covariance = PoseCovarianceFromTangent(covariance.tangent);
  } else {
    estimate->covariance_message = covariance.message;
  }
}

}  // namespace

std::optional<Estimate> Seed(const PointPairs& pairs,
                             const Options& options,
                             std::string* why) {
  CHECK_EQ(pairs.source.size(), pairs.target.size());
  for (const bool source : {true, false}) {
    const std::vector<Eigen::Vector3d>& points =
        source ? pairs.source : pairs.target;
    std::string reason;
    if (!CheckPointSet(points,
                       source ? options.source_name : options.target_name,
                       &reason)) {
      // A line: say how thin it is (the coincident message has its spread).
      if (reason.find("collinear") != std::string::npos)
        reason += " (" + DescribeSpreads(PrincipalSpreads(points)) + ")";
      if (why != nullptr) *why = reason;
      return std::nullopt;
    }
  }
  double seed_scale = 1.0;
  const std::optional<Rigid3> seed = SeedTargetFromSource(
      pairs.source, pairs.target, options.with_scale, &seed_scale, why);
  if (!seed) {
    // Sets off an exact line by rounding or noise pass CheckPointSet, but
    // their cross-covariance still has rank < 2: name the set that is nearly
    // a line rather than blaming the correspondences.
    const Eigen::Vector3d source_spreads = PrincipalSpreads(pairs.source);
    const Eigen::Vector3d target_spreads = PrincipalSpreads(pairs.target);
    const double source_ratio = source_spreads[1] / source_spreads[0];
    const double target_ratio = target_spreads[1] / target_spreads[0];
    const bool source_worse = source_ratio <= target_ratio;
    if (why != nullptr &&
        std::min(source_ratio, target_ratio) < kNearlyCollinearRatio) {
      *why = "the " +
             (source_worse ? options.source_name : options.target_name) +
             " points are nearly collinear (" +
             DescribeSpreads(source_worse ? source_spreads : target_spreads) +
             "): a rotation about their line is not determined; add points "
             "off that line";
    }
    return std::nullopt;
  }
  Estimate estimate;
  estimate.target_from_source = *seed;
  estimate.scale = seed_scale;
  estimate.errors_m = Errors(pairs, *seed, seed_scale);
  estimate.rms_error_m = Rms(estimate.errors_m);

  // The closed form is the least-squares optimum over all pairs, so its
  // covariance is the plain least-squares one, with the residual variance of
  // all pairs (outliers included: it is as uncertain as its residuals say).
  PairsProblem ls(pairs, *seed, seed_scale, options.with_scale, 1.0);
  ceres::Problem problem;
  const int m = BuildLeastSquares(&ls, {}, &problem);
  const double factor =
      options.sigma_m > 0.0
          ? options.sigma_m * options.sigma_m
          : ResidualVariance(LossFreeCost(&problem), m, ls.NumFreeParameters())
                .value_or(0.0);
  if (m > ls.NumFreeParameters()) {
    SetCovariance(
        ComputeTangentCovariance(&problem, ls.CovarianceBlocks(), factor),
        &estimate);
  } else {
    estimate.covariance_message = "no residual degrees of freedom";
  }
  return estimate;
}

Result Refine(const PointPairs& pairs,
              const Estimate& seed,
              const Options& options) {
  CHECK_EQ(pairs.source.size(), pairs.target.size());
  Result result;
  result.closed_form = seed;
  const int n = pairs.size();

  // Robust stages, outlier flags (twice when sigma is estimated: the median
  // sigma is inflated by the outliers themselves, about 6 % with 10 % of
  // them, so they are flagged again with the inliers' sigma and the flagging
  // rate of clean pairs is the documented one), the robust fit kept with its
  // sandwich covariance (core/optim/staged_solve.h).
  result.sigma_estimated = !(options.sigma_m > 0.0);
  PairsProblem problem(pairs,
                       seed.target_from_source,
                       seed.scale,
                       options.with_scale,
                       result.sigma_estimated ? 1.0 : options.sigma_m);
  StagedSolveOptions staged;
  staged.loss = options.loss;
  staged.loss_scale = options.loss_scale_m;
  staged.outlier_sigma = options.outlier_sigma;
  staged.sigmas_known = !result.sigma_estimated;
  staged.final = StagedSolveOptions::Final::kRobustSandwich;
  staged.solve = options.solve;
  const StagedSolveResult solved = SolveStaged(staged, &problem);
  result.summary = solved.summary;
  result.num_refinement_stages = static_cast<int>(solved.runs.size());
  if (!solved.ok) {
    result.message = "the refinement failed: " + solved.summary.BriefReport();
    return result;
  }
  result.loss = options.loss;
  result.loss_scale_m =
      options.loss == LossType::kNone
          ? 0.0
          : solved.loss_scale_sigmas * problem.stage_sigma_m();
  result.refined.target_from_source = problem.transform();
  result.refined.scale = problem.scale();
  result.refined.errors_m =
      Errors(pairs, result.refined.target_from_source, result.refined.scale);
  result.refined.rms_error_m = Rms(result.refined.errors_m);
  result.weights = solved.weights;
  result.is_outlier = solved.is_outlier;
  result.num_outliers = solved.num_outliers;
  result.outlier_threshold_m = solved.threshold_sigmas * problem.sigma_m();
  result.data_sigma_m =
      std::max(kMinSigmaM, RobustSigma3d(result.refined.errors_m));
  // The sigma of the final inliers (RMS, 3 n - p degrees of freedom).
  std::vector<bool> inliers(n);
  double inlier_sum = 0.0;
  int num_inliers = 0;
  for (int i = 0; i < n; ++i) {
    inliers[i] = !result.is_outlier[i];
    if (!inliers[i]) continue;
    inlier_sum += result.refined.errors_m[i] * result.refined.errors_m[i];
    ++num_inliers;
  }
  if (result.sigma_estimated) {
    problem.EstimateSigmas(inliers, SigmaSource::kInliers);
    result.sigma_m = problem.sigma_m();
  } else {
    result.sigma_m = options.sigma_m;
  }
  result.inlier_rms_error_m =
      num_inliers > 0 ? std::sqrt(inlier_sum / num_inliers) : 0.0;
  SetCovariance(solved.covariance, &result.refined);

  // Leave-one-out prediction errors over the inliers.
  result.loo_errors_m.assign(n, std::numeric_limits<double>::quiet_NaN());
  if (options.leave_one_out) {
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

Result Register(const PointPairs& pairs, const Options& options) {
  CHECK_EQ(pairs.source.size(), pairs.target.size());
  std::string why;
  if (!options.Check(&why)) {
    Result result;
    result.message = "invalid options: " + why;
    return result;
  }
  const std::optional<Estimate> seed = Seed(pairs, options, &why);
  if (!seed) {
    Result result;
    result.message = why;
    return result;
  }
  return Refine(pairs, *seed, options);
}

}  // namespace calib::registration
