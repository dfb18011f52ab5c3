#pragma once

// The staged robust solve every calibration runs after its closed-form seed
// (DESIGN.md, steps 2 and 3; docs/architecture.md "The staged solve"):
//
//   1. robust stages: the problem's residuals, whitened by its sigmas, each
//      wrapped in the robust loss. With estimated sigmas and an automatic loss
//      scale (or two kinds of residual weighted by their sigmas) two stages:
//      the first with the sigmas of the seed's residuals (inflated by the
//      outliers), the second with the sigmas re-estimated from the first
//      stage's residuals; else one (a second would have the same minimum).
//      A stage that another fit follows stops once the cost settles
//      (settle_function_tolerance, kSettleFunctionTolerance, or a step that
//      lowered it by less than settle_step_tolerance, kSettleStepTolerance);
//   2. outlier flags: an observation is an outlier when its whitened residual
//      norm exceeds the threshold (options.outlier_sigma sigmas, floored by the
//      problem's minimum threshold). With estimated sigmas the flags are
//      computed twice before any refit, the second time with the sigmas
//      re-estimated from the first flags' inliers;
//   3. the final fit, one of:
//      - kInlierLeastSquares (the default): least squares on the inliers, the
//        flags re-checked at the result (with the sigmas re-estimated from the
//        inliers) and the fit repeated while they change, at most
//        options.max_refits times, so that the flags reported agree with the
//        residuals reported. The problem may veto (drop more observations, or
//        stop) before each refit, and the new flags pass the veto before they
//        are compared, so what it dropped stays dropped;
//      - kRobustSandwich: the robust fit is kept; its covariance is the
//        M-estimator's sandwich (core/optim/covariance.h), from the data alone;
//   4. covariance of the final fit: (J^T J)^-1 of the whitened residuals,
//      times the residual variance 2 cost / (m - n) when the sigmas are
//      estimated (1 when they are known), or the problem's own (e.g. the
//      intrinsics' Schur complement).
//
// With options.loss == kNone: one least-squares stage on every observation;
// the flags are computed and reported but nothing is refitted (the covariance
// uses every observation, as the fit did).
//
// A problem supplies only what is its own (StagedProblem): its parameter
// blocks, the residual block of each observation, the whitened norm of an
// observation at the current values, how its sigmas are estimated, an
// optional veto and, optionally, its covariance. The parameter values live in
// the problem (it owns the blocks), so every stage starts from where the last
// one ended (a stage on the same observations as the last one keeps its
// residual blocks when the problem can re-whiten them, RewhitenKeptBlocks:
// building and freeing a block per observation costs about a third of a
// Levenberg-Marquardt iteration); it also starts with the Levenberg-Marquardt trust region the last
// one ended with (a warm start: otherwise each stage would spend its first
// iterations re-growing the region from Ceres' default, crawling along the
// weakly determined directions). The constants below are the one place their
// values are set.

#include "core/optim/covariance.h"
#include "core/optim/loss.h"
#include "core/optim/solve.h"
#include "core/report/report.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <string>
#include <vector>

namespace calib {

// The automatic robust-loss scale, in sigmas of the whitened residual norm:
// the Cauchy loss at 3 sigma keeps 96 % statistical efficiency on clean
// Gaussian data while a gross outlier's influence falls as 1 / r.
inline constexpr double kAutoLossScaleSigmas = 3.0;
// Robust stages when the loss scale is automatic or the sigmas are estimated:
// the seed's sigmas (inflated by outliers), then re-estimated once.
inline constexpr int kRobustStagesAutomatic = 2;
// Least-squares refits on the inliers while the flags change.
inline constexpr int kDefaultMaxRefits = 3;
// Ceres' function tolerance (relative cost change of an iteration) of a stage
// that another fit follows: it only has to settle the weights and the flags.
// The cost is half the sum of the observations' (robustified) squared
// whitened norms, so a relative change of 1e-4 moves their mean by 1e-4 of
// itself (about 2e-4 sigma^2 for a corner), against an outlier threshold of
// 16 sigma^2 (4 sigma): only a flag right on the threshold can move, and the
// next fit converges from there. (1e-6 before: one or two more iterations
// per stage, about 1/8 of a least-squares solve each, that moved no flag.)
inline constexpr double kSettleFunctionTolerance = 1e-4;
// The relative cost decrease of an accepted step below which a stage that
// another fit follows stops at once (an iteration callback): the steps of the
// robust stages shrink the cost change by 20-30x each near the minimum
// (1000 views: 5.8e4, 3.0e3, 99, 4.4), so a step of 1e-2 leaves the next one
// at about 5e-4 of the cost, the settle precision above. It saves the trial
// step (a linear solve and a residual evaluation, about 1/3 of an iteration)
// that Ceres' function tolerance solves and evaluates only to reject it.
inline constexpr double kSettleStepTolerance = 1e-2;
// The floors of the problems whose residuals are pixels (corners), in px:
// the automatic loss scale never goes below kMinAutoLossScalePx (sub-pixel
// noise must not make the loss discount good corners), and the outlier
// threshold never below kMinOutlierThresholdPx (noise-free synthetic data,
// whose sigma is rounding error, flags nothing).
inline constexpr double kMinAutoLossScalePx = 0.5;
inline constexpr double kMinOutlierThresholdPx = 0.01;

// What the sigmas are re-estimated from (StagedProblem::EstimateSigmas).
enum class SigmaSource {
  // Every used observation, robustly (a median): the robust stages and the
  // first flags, when up to half of the observations may be gross errors.
  kRobust,
  // The inliers only, after flagging: the problem's choice of the inliers'
  // RMS with its degrees of freedom, or their robust sigma.
  kInliers,
};

// The kinds of stage, for StagedProblem::StageName.
enum class StageKind { kRobust, kLeastSquaresAll, kLeastSquaresInliers };

// One calibration problem as the staged solve sees it. Observations are
// numbered 0 .. NumObservations() - 1; each one is one residual block.
class StagedProblem {
 public:
  virtual ~StagedProblem() = default;

  virtual int NumObservations() const = 0;
  // Scalar residuals of observation i (2 for a corner, 3 for a point pair, 6
  // for a hand-eye station), for the degrees of freedom.
  virtual int ResidualSize(int i) const = 0;
  // Tangent-space dimension of the free parameters (what the fit estimates),
  // for the degrees of freedom m - n.
  virtual int NumFreeParameters() const = 0;

  // Adds the parameter blocks the problem owns to *problem, with their
  // manifolds and what is held constant. Called once per stage, before the
  // residual blocks.
  virtual void AddParameterBlocks(ceres::Problem* problem) = 0;
  // Adds the residual block of observation i to *problem, whitened by the
  // current sigmas, wrapped in `loss` (nullptr: plain squares). The stage's
  // residual blocks share one loss, which outlives *problem: *problem does
  // not take it (Problem::Options::loss_function_ownership).
  virtual void AddResidualBlock(int i,
                                ceres::LossFunction* loss,
                                ceres::Problem* problem) = 0;
  // Called instead of AddParameterBlocks and AddResidualBlock when a stage
  // fits the same observations as the last one, on the way to the
  // least-squares refit: the stage may keep the last one's ceres::Problem,
  // whose blocks were built at the sigmas of the last AddParameterBlocks
  // call, if the problem returns the factor f > 0 by which every
  // observation's whitened residual at the current sigmas exceeds its
  // block's (sigma then / sigma now for one sigma); the stage's loss then
  // acts on f^2 |r|^2 (the same cost as with new blocks), and the problem
  // takes the current sigmas as the stage's (for its Covariance). 0 (the
  // default): the blocks cannot follow the sigmas (two kinds of residual
  // weighted by two sigmas, or the parameter blocks changed); the stage
  // builds its own.
  virtual double RewhitenKeptBlocks() { return 0.0; }

  // The norm of observation i's whitened residual at the current parameter
  // values and sigmas; +infinity when it cannot be evaluated (a point behind
  // the camera).
  virtual double WhitenedNorm(int i) const = 0;
  // Re-estimates the sigmas from the observations with use[i] at the current
  // values. Called only when options.sigmas_known is false.
  virtual void EstimateSigmas(const std::vector<bool>& use,
                              SigmaSource source) = 0;
  // How many times to re-estimate the sigmas and re-solve in one refit (1 for
  // one kind of residual, whose solution does not depend on the sigma; 2 when
  // the ratio of two sigmas weights the kinds against each other).
  virtual int SigmaPassesPerRefit() const { return 1; }
  // A loss scale given in the problem's residual units (px, m) in sigmas of
  // the whitened residual at the current sigmas. The default is the identity
  // (residuals already in sigmas).
  virtual double InSigmas(double value_in_units) const {
    return value_in_units;
  }

  // Called before each least-squares refit with the inlier flags: may clear
  // more of them (a view left with too few inliers); returns false with a
  // message to stop the solve (too few left). The default accepts.
  virtual bool Veto(std::vector<bool>* inliers, std::string* message) {
    (void)inliers;
    (void)message;
    return true;
  }

  // The parameter blocks whose covariance is wanted (each must have been
  // added by AddParameterBlocks).
  virtual std::vector<const double*> CovarianceBlocks() const = 0;
  // The covariance of the final fit: *problem holds it (its residual blocks
  // those of the inliers, or every observation), `scale` is the residual
  // variance (or 1 for known sigmas), `use` the observations in it. The
  // default is ComputeTangentCovariance(problem, CovarianceBlocks(), scale).
  virtual CovarianceResult Covariance(ceres::Problem* problem,
                                      double scale,
                                      const std::vector<bool>& use) {
    (void)use;
    return ComputeTangentCovariance(problem, CovarianceBlocks(), scale);
  }

  // The linear solver of the stages (DENSE_SCHUR for a bundle of views).
  virtual ceres::LinearSolverType LinearSolver() const {
    return ceres::DENSE_NORMAL_CHOLESKY;
  }
  // The name of a stage in the report. `index` counts the robust stages from
  // 1; `loss_scale_sigmas` is the robust stage's scale. The default:
  // "robust cauchy 1 (3.00 sigma)", "least squares, all",
  // "least squares on the inliers".
  virtual std::string StageName(StageKind kind,
                                LossType loss,
                                int index,
                                double loss_scale_sigmas) const;
};

// Options of SolveStaged. Defaults are chosen so that the plain call works on
// good data and survives 10-20 % gross outliers.
struct StagedSolveOptions {
  LossType loss = LossType::kCauchy;
  // The robust loss scale in the problem's residual units (StagedProblem::
  // InSigmas converts it); 0 = automatic: kAutoLossScaleSigmas sigmas, at
  // least min_auto_loss_scale.
  double loss_scale = 0.0;
  // Floor of the automatic loss scale, in the problem's units (0.5 px for
  // corners: sub-pixel noise must not make the loss reject good corners).
  double min_auto_loss_scale = 0.0;
  // An observation is an outlier when its whitened norm exceeds
  // outlier_sigma, or min_outlier_threshold (problem units) when that is
  // larger. outlier_sigma <= 0: nothing is flagged.
  double outlier_sigma = 4.0;
  double min_outlier_threshold = 0.0;
  // Whether the sigmas are known (given by the user: one robust stage unless
  // the loss scale is automatic, covariance scale 1) or estimated.
  bool sigmas_known = false;

  enum class Final { kInlierLeastSquares, kRobustSandwich };
  Final final = Final::kInlierLeastSquares;
  // Least-squares refits on the inliers while the flags change.
  int max_refits = kDefaultMaxRefits;
  // Flag passes before the first refit when the sigmas are estimated (the
  // second with the sigmas of the first pass's inliers).
  int flag_passes = 2;
  // Skip the covariance (callers that only need the values).
  bool covariance = true;
  // Ceres' function tolerance (relative cost change) of a robust stage whose
  // result is not the estimate (a least-squares refit or another robust
  // stage follows): such a stage only has to settle the weights and the
  // flags, and the fit that follows starts from it (a warm start) and
  // converges with options.solve's tolerances. The larger of this and
  // solve.function_tolerance is used.
  double settle_function_tolerance = kSettleFunctionTolerance;
  // Such a stage also stops after an accepted step that lowered the cost by
  // less than this fraction of it (0: only the function tolerance stops it).
  double settle_step_tolerance = kSettleStepTolerance;

  // Ceres settings; the linear solver is the problem's.
  SolveOptions solve;
};

// What SolveStaged did and found; the parameter values are in the problem.
struct StagedSolveResult {
  // False when a stage failed or the veto stopped the solve; `message` says
  // why. The problem's values are then those of the last successful stage.
  bool ok = false;
  std::string message;

  // One record per Ceres run, in order.
  std::vector<ReportSolverRun> runs;
  // The summary of the last run, and of every run in order.
  ceres::Solver::Summary summary;
  std::vector<ceres::Solver::Summary> summaries;

  // Per observation (input order), at the final solution: outlier flag, the
  // robust weight rho'(s) at the end of the robust stages (1 without a loss),
  // the whitened residual norm.
  std::vector<bool> is_outlier;
  std::vector<double> weights;
  std::vector<double> whitened_norms;
  int num_outliers = 0;

  // The robust loss's scale and the outlier threshold, in sigmas of the
  // whitened residual (the problem's sigmas at the end of the robust stages /
  // at the final fit).
  double loss_scale_sigmas = 0.0;
  double threshold_sigmas = 0.0;
  // Scalar residuals and free parameters of the final fit, m - n, and the
  // residual variance it gives (1 when the sigmas are known).
  int num_residuals = 0;
  int num_free_parameters = 0;
  int degrees_of_freedom = 0;
  double variance_factor = 1.0;
  // Least-squares refits run (0 with kRobustSandwich or kNone).
  int num_refits = 0;

  // The covariance of the final fit (CovarianceBlocks(), tangent space), or
  // ok == false with the reason.
  CovarianceResult covariance;
};

// Runs the stages above on `problem`, starting from its current values (the
// seed). `use` (empty = every observation) excludes observations from every
// stage; they are never outliers. Never throws; a failed stage is a result
// (ok == false), as is a rank-deficient covariance (covariance.ok == false).
StagedSolveResult SolveStaged(const StagedSolveOptions& options,
                              StagedProblem* problem,
                              const std::vector<bool>& use = {});

// The stage names of the problems whose residuals are corner pixels
// (intrinsics, thermal): "cauchy at 1.23 px, all corners" (the loss scale in
// px, 3 significant digits), "least squares, all corners", "least squares,
// inliers".
std::string CornerStageName(StageKind kind,
                            LossType loss,
                            double loss_scale_px);

// Adds `problem`'s parameter blocks and the plain (loss-free) residual blocks
// of the observations with use[i] (empty = all), whitened by its current
// sigmas, to *ceres_problem; returns their number of scalar residuals. For
// the fits outside the stages: a closed form's covariance, held-out folds.
int BuildLeastSquares(StagedProblem* problem,
                      const std::vector<bool>& use,
                      ceres::Problem* ceres_problem);

}  // namespace calib
