#include "core/optim/solve.h"

#include <glog/logging.h>

namespace calib {

bool SolveOptions::Check(std::string* error) const {
  if (max_iterations < 1) {
    *error = "max_iterations must be at least 1, got " +
             std::to_string(max_iterations);
    return false;
  }
  if (num_threads < 1) {
    *error =
        "num_threads must be at least 1, got " + std::to_string(num_threads);
    return false;
  }
  if (!(initial_trust_region_radius > 0.0)) {
    *error = "initial_trust_region_radius must be positive";
    return false;
  }
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) ||
      !(parameter_tolerance >= 0.0)) {
    *error = "solver tolerances must be non-negative";
    return false;
  }
  return true;
}

bool Solve(const SolveOptions& options,
           ceres::Problem* problem,
           ceres::Solver::Summary* summary,
           ceres::IterationCallback* callback) {
  CHECK(problem != nullptr);
  CHECK(summary != nullptr);
  ceres::Solver::Options solver_options;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.initial_trust_region_radius =
      options.initial_trust_region_radius;
  solver_options.num_threads = options.num_threads;
  solver_options.linear_solver_type = options.linear_solver_type;
  solver_options.minimizer_progress_to_stdout = options.verbose;
  solver_options.logging_type =
      options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  if (callback != nullptr) solver_options.callbacks.push_back(callback);
  ceres::Solve(solver_options, problem, summary);
  return summary->IsSolutionUsable();
}

double LossFreeCost(ceres::Problem* problem,
                    const std::vector<ceres::ResidualBlockId>& blocks) {
  CHECK(problem != nullptr);
  ceres::Problem::EvaluateOptions evaluate_options;
  evaluate_options.apply_loss_function = false;
  evaluate_options.residual_blocks = blocks;
  double cost = 0.0;
  CHECK(problem->Evaluate(evaluate_options, &cost, nullptr, nullptr, nullptr));
  return cost;
}

ReportSolverRun SolverRunFromSummary(const std::string& stage,
                                     const ceres::Solver::Summary& summary) {
  ReportSolverRun run;
  run.stage = stage;
  run.brief_report = summary.BriefReport();
  run.iterations = static_cast<int>(summary.iterations.size());
  run.initial_cost = summary.initial_cost;
  run.final_cost = summary.final_cost;
  run.termination = ceres::TerminationTypeToString(summary.termination_type);
  run.usable = summary.IsSolutionUsable();
  run.time_s = summary.total_time_in_seconds;
  return run;
}

}  // namespace calib
