#include "core/optim/staged_solve.h"

#include "core/report/number_format.h"

#include <ceres/loss_function.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace calib {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

int CountTrue(const std::vector<bool>& flags) {
  return static_cast<int>(std::count(flags.begin(), flags.end(), true));
}

// The loss every residual block of a stage points to when a later stage may
// keep the blocks: the stage's loss rho (nullptr: plain squares) at c s, with
// c = f^2 the square of StagedProblem::RewhitenKeptBlocks' factor f (1 for
// blocks built at the current sigmas). rho(c s) of a block's squared norm s is
// rho of the squared norm of the residual whitened at the current sigmas, so
// the stage minimizes what the blocks built anew would give, to round-off:
// the same cost, the same steps, the same minimum.
class StageLoss : public ceres::LossFunction {
 public:
  StageLoss(ceres::LossFunction* rho, double c) { Set(rho, c); }
  // Takes rho (nullptr: plain squares).
  void Set(ceres::LossFunction* rho, double c) {
    rho_.reset(rho);
    c_ = c;
  }
  void Evaluate(double s, double rho[3]) const override {
    if (rho_ == nullptr) {
      rho[0] = c_ * s;
      rho[1] = c_;
      rho[2] = 0.0;
      return;
    }
    rho_->Evaluate(c_ * s, rho);
    rho[1] *= c_;
    rho[2] *= c_ * c_;
  }

 private:
  std::unique_ptr<ceres::LossFunction> rho_;
  double c_ = 1.0;
};

// Stops a stage that another fit follows after an accepted step that lowered
// the cost by less than `tolerance` of the cost before it
// (StagedSolveOptions::settle_step_tolerance). Ceres' function tolerance
// looks at the NEXT step instead: it solves and evaluates one more trial step
// only to reject it.
class SettleCallback : public ceres::IterationCallback {
 public:
  explicit SettleCallback(double tolerance) : tolerance_(tolerance) {}
  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override {
    const double before = summary.cost + summary.cost_change;
    if (summary.iteration > 0 && summary.step_is_successful &&
        summary.cost_change < tolerance_ * before) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const double tolerance_;
};

// One stage: a ceres::Problem over the problem's blocks (so every stage starts
// from the values the last one left) with the residual blocks of the
// observations in `in`, all sharing one loss. A warm start: a stage after the
// first also starts with the trust region the last one ended with. With
// `keep_blocks`, a stage on the same observations as the last one keeps its
// ceres::Problem when the problem can re-whiten the blocks
// (StagedProblem::RewhitenKeptBlocks) and only swaps the loss: building and
// freeing the residual blocks of every observation is skipped.
class StageRunner {
 public:
  StageRunner(const StagedSolveOptions& options,
              StagedProblem* problem,
              StagedSolveResult* result,
              bool keep_blocks)
      : options_(options),
        problem_(problem),
        result_(result),
        keep_blocks_(keep_blocks) {}

  // Builds (or keeps) and solves one stage; false (with result->message) when
  // Ceres finds no usable solution or there is nothing to fit. The
  // ceres::Problem is kept (last()) for the covariance.
  bool Run(const std::string& name,
           LossType loss,
           double loss_scale_sigmas,
           const std::vector<bool>& in,
           bool settle_only = false) {
    const double factor = keep_blocks_ && last_ != nullptr && in == in_
                              ? problem_->RewhitenKeptBlocks()
                              : 0.0;
    if (factor > 0.0) {
      stage_loss_->Set(CreateLoss(loss, loss_scale_sigmas), factor * factor);
      whitening_factor_ = factor;
    } else if (!Build(name, loss, loss_scale_sigmas, in)) {
      return false;
    }
    SolveOptions solve = options_.solve;
    solve.linear_solver_type = problem_->LinearSolver();
    // Never smaller than the initial radius of a cold start: a stage that
    // ended on a shrunken region must not damp the next one more than that.
    if (radius_ > 0.0) {
      solve.initial_trust_region_radius =
          std::max(solve.initial_trust_region_radius, radius_);
    }
    SettleCallback settle(options_.settle_step_tolerance);
    if (settle_only) {
      solve.function_tolerance = std::max(solve.function_tolerance,
                                          options_.settle_function_tolerance);
    }
    const bool usable =
        Solve(solve,
              last_.get(),
              &result_->summary,
              settle_only && options_.settle_step_tolerance > 0.0 ? &settle
                                                                  : nullptr);
    if (!result_->summary.iterations.empty()) {
      radius_ = result_->summary.iterations.back().trust_region_radius;
    }
    result_->runs.push_back(SolverRunFromSummary(name, result_->summary));
    result_->summaries.push_back(result_->summary);
    if (!usable) {
      result_->message = "the refinement failed (" + name +
                         "): " + result_->summary.BriefReport();
    }
    return usable;
  }

  ceres::Problem* last() const { return last_.get(); }
  int num_residuals() const { return num_residuals_; }
  // The factor f of the last stage's blocks (1 when they were built for it):
  // its whitened residuals are f times those of its blocks without their loss
  // (what LossFreeCost sees).
  double whitening_factor() const { return whitening_factor_; }

 private:
  // A fresh ceres::Problem with the residual blocks of `in`.
  bool Build(const std::string& name,
             LossType loss,
             double loss_scale_sigmas,
             const std::vector<bool>& in) {
    // The last stage's problem goes before its loss (it points to it).
    last_.reset();
    ceres::LossFunction* shared = nullptr;
    if (keep_blocks_) {
      stage_loss_ =
          std::make_unique<StageLoss>(CreateLoss(loss, loss_scale_sigmas), 1.0);
      shared = stage_loss_.get();
    } else {
      loss_.reset(CreateLoss(loss, loss_scale_sigmas));
      shared = loss_.get();
    }
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    last_ = std::make_unique<ceres::Problem>(problem_options);
    problem_->AddParameterBlocks(last_.get());
    num_residuals_ = 0;
    for (int i = 0; i < problem_->NumObservations(); ++i) {
      if (!in[i]) continue;
      problem_->AddResidualBlock(i, shared, last_.get());
      num_residuals_ += problem_->ResidualSize(i);
    }
    in_ = in;
    whitening_factor_ = 1.0;
    if (num_residuals_ == 0) {
      result_->message = "no observations left to fit (" + name + ")";
      return false;
    }
    return true;
  }

  const StagedSolveOptions& options_;
  StagedProblem* problem_;
  StagedSolveResult* result_;
  const bool keep_blocks_;
  // One loss for every residual block of the stage (nullptr: plain squares),
  // declared before last_ so that it outlives it: loss_ without keep_blocks_,
  // else stage_loss_.
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<StageLoss> stage_loss_;
  std::unique_ptr<ceres::Problem> last_;
  // The observations of last_'s residual blocks.
  std::vector<bool> in_;
  int num_residuals_ = 0;
  double whitening_factor_ = 1.0;
  // The trust-region radius the last stage ended with (0: none yet).
  double radius_ = 0.0;
};

}  // namespace

int BuildLeastSquares(StagedProblem* problem,
                      const std::vector<bool>& use,
                      ceres::Problem* ceres_problem) {
  problem->AddParameterBlocks(ceres_problem);
  int num_residuals = 0;
  for (int i = 0; i < problem->NumObservations(); ++i) {
    if (!use.empty() && !use[i]) continue;
    problem->AddResidualBlock(i, nullptr, ceres_problem);
    num_residuals += problem->ResidualSize(i);
  }
  return num_residuals;
}

std::string CornerStageName(StageKind kind,
                            LossType loss,
                            double loss_scale_px) {
  switch (kind) {
    case StageKind::kRobust:
      return LossTypeName(loss) + " at " + FormatSignificant(loss_scale_px, 3) +
             " px, all corners";
    case StageKind::kLeastSquaresAll:
      return "least squares, all corners";
    case StageKind::kLeastSquaresInliers:
      break;
  }
  return "least squares, inliers";
}

std::string StagedProblem::StageName(StageKind kind,
                                     LossType loss,
                                     int index,
                                     double loss_scale_sigmas) const {
  switch (kind) {
    case StageKind::kRobust:
      return "robust " + LossTypeName(loss) + " " + std::to_string(index) +
             " (" + FormatFixed(loss_scale_sigmas, 2) + " sigma)";
    case StageKind::kLeastSquaresAll:
      return "least squares, all";
    case StageKind::kLeastSquaresInliers:
      break;
  }
  return "least squares on the inliers";
}

StagedSolveResult SolveStaged(const StagedSolveOptions& options,
                              StagedProblem* problem,
                              const std::vector<bool>& use_in) {
  CHECK(problem != nullptr);
  const int n = problem->NumObservations();
  CHECK(use_in.empty() || static_cast<int>(use_in.size()) == n);
  const std::vector<bool> use =
      use_in.empty() ? std::vector<bool>(n, true) : use_in;
  StagedSolveResult result;
  result.is_outlier.assign(n, false);
  result.weights.assign(n, 1.0);
  result.num_free_parameters = problem->NumFreeParameters();

  const bool robust = options.loss != LossType::kNone;
  const bool refit =
      robust && options.final == StagedSolveOptions::Final::kInlierLeastSquares;
  // Blocks are kept from stage to stage only on the way to a least-squares
  // refit: the sandwich covariance wants the robust stage's own loss, and
  // without a loss there is one stage.
  StageRunner runner(options, problem, &result, refit);
  const bool estimate = !options.sigmas_known;
  const bool automatic = !(options.loss_scale > 0.0);
  auto loss_scale_sigmas = [&]() {
    return automatic ? std::max(kAutoLossScaleSigmas,
                                problem->InSigmas(options.min_auto_loss_scale))
                     : problem->InSigmas(options.loss_scale);
  };
  auto threshold_sigmas = [&]() {
    return options.outlier_sigma > 0.0
               ? std::max(options.outlier_sigma,
                          problem->InSigmas(options.min_outlier_threshold))
               : kInfinity;
  };
  // The inliers among `use` at the current values and threshold.
  auto flag = [&]() {
    result.threshold_sigmas = threshold_sigmas();
    std::vector<bool> inliers(n, false);
    for (int i = 0; i < n; ++i) {
      inliers[i] =
          use[i] && problem->WhitenedNorm(i) <= result.threshold_sigmas;
    }
    return inliers;
  };

  // 1. Robust stages (or one least-squares stage without a loss).
  if (estimate) problem->EstimateSigmas(use, SigmaSource::kRobust);
  if (robust) {
    const int stages =
        estimate && (automatic || problem->SigmaPassesPerRefit() > 1)
            ? kRobustStagesAutomatic
            : 1;
    for (int stage = 0; stage < stages; ++stage) {
      result.loss_scale_sigmas = loss_scale_sigmas();
      const std::string name = problem->StageName(StageKind::kRobust,
                                                  options.loss,
                                                  stage + 1,
                                                  result.loss_scale_sigmas);
      const bool last = stage + 1 == stages;
      const bool settle_only =
          !last ||
          options.final == StagedSolveOptions::Final::kInlierLeastSquares;
      if (!runner.Run(
              name, options.loss, result.loss_scale_sigmas, use, settle_only)) {
        return result;
      }
      if (last) {
        // The weights rho'(s) of the last robust stage, with its sigmas and
        // scale (one loss for all: RobustWeight would make one per call).
        const std::unique_ptr<ceres::LossFunction> weight_loss(
            CreateLoss(options.loss, result.loss_scale_sigmas));
        for (int i = 0; i < n; ++i) {
          if (!use[i]) continue;
          const double s = problem->WhitenedNorm(i);
          double rho[3] = {0.0, 0.0, 0.0};
          if (std::isfinite(s)) weight_loss->Evaluate(s * s, rho);
          result.weights[i] = rho[1];
        }
      }
      if (estimate) problem->EstimateSigmas(use, SigmaSource::kRobust);
    }
  } else {
    const std::string name =
        problem->StageName(StageKind::kLeastSquaresAll, options.loss, 0, 0.0);
    if (!runner.Run(name, LossType::kNone, 1.0, use)) return result;
    if (estimate) problem->EstimateSigmas(use, SigmaSource::kRobust);
  }

  // 2. Outlier flags; with estimated sigmas again with the first inliers'.
  std::vector<bool> inliers = flag();
  const int passes = estimate ? std::max(1, options.flag_passes) : 1;
  for (int pass = 1; pass < passes; ++pass) {
    const int count = CountTrue(inliers);
    if (count == CountTrue(use) || count == 0) break;
    problem->EstimateSigmas(inliers, SigmaSource::kInliers);
    inliers = flag();
  }

  // 3. The final fit.
  ceres::Problem* final_problem = runner.last();
  std::vector<bool> in_final = use;
  if (refit) {
    std::string why;
    if (!problem->Veto(&inliers, &why)) {
      result.message = why;
      return result;
    }
    for (int round = 0;; ++round) {
      const int passes_per_refit = std::max(1, problem->SigmaPassesPerRefit());
      for (int pass = 0; pass < passes_per_refit; ++pass) {
        if (estimate) problem->EstimateSigmas(inliers, SigmaSource::kInliers);
        const std::string name = problem->StageName(
            StageKind::kLeastSquaresInliers, options.loss, 0, 0.0);
        if (!runner.Run(name, LossType::kNone, 1.0, inliers)) return result;
      }
      ++result.num_refits;
      if (estimate) problem->EstimateSigmas(inliers, SigmaSource::kInliers);
      if (round + 1 >= options.max_refits) break;
      // The new flags pass the veto too, so that what it excluded (a dropped
      // view) stays excluded and the comparison sees only real changes.
      std::vector<bool> now = flag();
      if (!problem->Veto(&now, &why)) {
        result.message = why;
        return result;
      }
      if (now == inliers) break;
      inliers = std::move(now);
    }
    final_problem = runner.last();
    in_final = inliers;
    // The flags are the observations left out of the final fit.
    for (int i = 0; i < n; ++i) result.is_outlier[i] = use[i] && !inliers[i];
  } else {
    for (int i = 0; i < n; ++i) result.is_outlier[i] = use[i] && !inliers[i];
  }
  result.num_outliers = CountTrue(result.is_outlier);
  result.whitened_norms.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    result.whitened_norms[i] = use[i] ? problem->WhitenedNorm(i) : 0.0;
  }

  // 4. Covariance of the final fit.
  result.num_residuals = runner.num_residuals();
  result.degrees_of_freedom = result.num_residuals - result.num_free_parameters;
  result.ok = true;
  if (!options.covariance) return result;
  if (robust && !refit) {
    // The robust fit is the estimate: the sandwich needs no noise level.
    result.covariance =
        ComputeSandwichCovariance(final_problem, problem->CovarianceBlocks());
    return result;
  }
  if (estimate) {
    // The final fit's cost at its whitening (its blocks may have been built
    // at other sigmas: whitening_factor).
    const double factor = runner.whitening_factor();
    const std::optional<double> variance =
        ResidualVariance(factor * factor * LossFreeCost(final_problem),
                         result.num_residuals,
                         result.num_free_parameters);
    if (!variance) {
      result.covariance.message =
          "no residual degrees of freedom to estimate the noise from (" +
          std::to_string(result.num_residuals) + " residuals, " +
          std::to_string(result.num_free_parameters) + " parameters)";
      return result;
    }
    result.variance_factor = *variance;
  }
  result.covariance =
      problem->Covariance(final_problem, result.variance_factor, in_final);
  return result;
}

}  // namespace calib
