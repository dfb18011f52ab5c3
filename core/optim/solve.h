#pragma once

#include "core/report/report.h"

#include <ceres/iteration_callback.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <string>

namespace calib {

// Solver settings shared by every refinement. Defaults suit the small and
// medium problems of calib (a few to a few thousand parameters); each problem
// picks its linear solver.
struct SolveOptions {
  // Levenberg-Marquardt iterations at most.
  int max_iterations = 100;
  // Ceres' convergence tolerances (solver.h): relative cost change, max-norm of
  // the projected gradient, relative step size.
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  // Levenberg-Marquardt's initial trust-region radius (Ceres' default 1e4:
  // damping 1e-4 of the diagonal of J^T J). A fit that starts where another
  // one ended (the staged solve's later stages) starts from that fit's last
  // radius instead, so that it does not first re-grow it over several
  // iterations that crawl along the weakly determined directions.
  double initial_trust_region_radius = 1e4;
  // Threads for Jacobian evaluation and the linear solver.
  int num_threads = 1;
  ceres::LinearSolverType linear_solver_type = ceres::DENSE_QR;
  // Print Ceres' per-iteration log to stderr.
  bool verbose = false;

  // False, with the reason in *error, when a field is out of range (as Ceres'
  // Solver::Options::IsValid).
  bool Check(std::string* error) const;
};

// Runs Ceres on *problem with `options`, keeping the whole summary in *summary.
// Returns summary->IsSolutionUsable(); a false return is a result (the summary
// says why), not an error. `callback` (not owned; nullptr: none) is called at
// the end of every iteration and may stop the solve.
bool Solve(const SolveOptions& options,
           ceres::Problem* problem,
           ceres::Solver::Summary* summary,
           ceres::IterationCallback* callback = nullptr);

// The cost 1/2 sum |r_i|^2 of the listed residual blocks (all blocks when
// `blocks` is empty) WITHOUT their robust losses: the quantity the
// residual-variance estimate needs.
double LossFreeCost(ceres::Problem* problem,
                    const std::vector<ceres::ResidualBlockId>& blocks = {});

// The report's digest of one Ceres run (core/report/report.h).
ReportSolverRun SolverRunFromSummary(const std::string& stage,
                                     const ceres::Solver::Summary& summary);

}  // namespace calib
