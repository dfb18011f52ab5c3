#pragma once

#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"

#include <Eigen/Core>
#include <ceres/solver.h>

#include <optional>
#include <string>
#include <vector>

namespace calib::registration {

// Iterative closest point: target_from_source between two point clouds whose
// correspondences are not known (docs/register.md has the math).

enum class IcpMetric {
  kPointToPoint,  // r = T s - t_j (3-D)
  kPointToPlane,  // r = n_j . (T s - t_j) (1-D; target normals)
};

// How each iteration solves for the transform given its correspondences.
enum class IcpStep {
  // Point-to-point: Arun/Umeyama (exact least squares). Point-to-plane: the
  // small-angle linearisation (Low 2004), a 6x6 solve, with the robust
  // weights of `loss` (iteratively reweighted).
  kClosedForm,
  // A Ceres problem per iteration: one residual block per correspondence,
  // wrapped in `loss`.
  kCeres,
};

// Why the iterations stopped.
enum class IcpStop {
  kMaxIterations,
  kRelativeRmse,  // |rmse_prev - rmse| <= relative_rmse_tolerance * rmse_prev
  kTransformChange,   // rotation and translation change both below tolerance
  kNoCorrespondences  // fewer than 6 correspondences within the cut-off
};
const char* IcpStopName(IcpStop stop);

struct IcpOptions {
  IcpMetric metric = IcpMetric::kPointToPlane;
  IcpStep step = IcpStep::kClosedForm;

  // Initial target_from_source. Unset: the best of the centroid alignment and
  // the principal-axes alignments over their sign ambiguities (each run
  // coarsely; the one with the highest fitness, then lowest RMSE, is kept).
  std::optional<Rigid3> init;

  int max_iterations = 60;
  // Correspondence cut-off (m): pairs farther apart are not used. 0 = auto:
  // 10 % of the target's bounding-box diagonal.
  double max_distance_m = 0.0;
  // The cut-off shrinks after each iteration towards shrink_sigmas times the
  // robust sigma of the residual distances, never growing and never below
  // final_max_distance_m (0 = auto: 3 times the larger of the target's median
  // point spacing and the voxel size). shrink_sigmas <= 0: a fixed cut-off.
  double final_max_distance_m = 0.0;
  double shrink_sigmas = 4.0;
  // Trimmed ICP for partial overlap: the fraction of the source that overlaps
  // the target, in (0, 1]; each iteration keeps only the best
  // ceil(overlap * N) correspondences.
  double overlap = 1.0;

  // Voxel down-sampling of both clouds before the iterations (m). 0 = auto:
  // none when both clouds have at most 50k points, else the voxel that brings
  // the larger one to about 50k; < 0: never.
  double voxel_size_m = 0.0;
  // Neighbours used to estimate normals when the target has none.
  int normal_neighbors = 12;
  // Threads of the nearest-neighbour search and normal estimation (<= 0: all
  // cores).
  int num_threads = 0;

  // Convergence (each reported; the first that holds stops the run).
  // Loose enough that the matches' flicker between iterations does not keep a
  // converged run going; the refinement polishes the result anyway.
  double relative_rmse_tolerance = 1e-5;
  double rotation_tolerance_rad = 1e-6;
  double translation_tolerance_m = 1e-6;

  // Robust loss of the steps and of the final refinement; scale in metres of
  // the residual (0 = auto: 3 times the robust sigma of the residuals).
  LossType loss = LossType::kCauchy;
  double loss_scale_m = 0.0;

  // The constraint check: a direction is unconstrained when the smallest
  // eigenvalue of the normalised point-to-plane normal matrix is below this
  // fraction of the largest.
  double degenerate_ratio = 0.01;

  // Ceres' iteration log (refinement and kCeres steps).
  bool verbose = false;

  // False, with the reason naming the option, when an option is out of range.
  bool Check(std::string* error) const;
};

// One ICP iteration, for the report.
struct IcpIteration {
  double max_distance_m = 0.0;  // cut-off used
  int num_correspondences = 0;  // within the cut-off, after trimming
  double fitness = 0.0;         // num_correspondences / source points used
  double rmse_m = 0.0;  // RMS of the 3-D distances of the correspondences
  double rotation_change_rad = 0.0;  // of this iteration's update
  double translation_change_m = 0.0;
};

// One starting guess tried when IcpOptions::init is unset.
struct IcpCandidate {
  std::string name;  // "centroid", "principal axes (+x +y)", ...
  Rigid3 init;
  double fitness = 0.0;  // after the coarse run
  double rmse_m = 0.0;
  bool chosen = false;
};

// One estimate of target_from_source with its fit figures.
struct IcpEstimate {
  Rigid3 target_from_source;
  // 6x6 covariance of [rotation vector of a small left correction (rad,
  // target axes), translation (m)] from the correspondences of the estimate
  // (Gauss-Newton, scaled by the residual variance); empty when it could not be
  // computed (covariance_message).
  Eigen::MatrixXd covariance;
  std::string covariance_message;
  double fitness = 0.0;        // inlier fraction of the source points used
  double inlier_rmse_m = 0.0;  // RMS 3-D distance of the inliers
  double plane_rmse_m = 0.0;   // RMS point-to-plane distance of the inliers
  int num_correspondences = 0;
};

struct IcpResult {
  bool ok = false;
  std::string message;  // why not, when !ok

  // Where the fine iterations started: --init, or the chosen candidate after
  // its coarse run.
  Rigid3 init;
  std::string init_name;  // "--init" or the chosen candidate's name
  std::vector<IcpCandidate> candidates;

  // The result of the ICP iterations with `step` (with IcpStep::kClosedForm,
  // every iteration a closed form) ...
  IcpEstimate closed_form;
  // ... and the robust Ceres refinement on the final correspondences, with
  // the correspondences recomputed until they no longer change. It is
  // point-to-plane whatever `metric` (its residual is the one whose noise
  // model holds); with kPointToPoint the closed form has no covariance.
  IcpEstimate refined;

  std::vector<IcpIteration> iterations;
  IcpStop stop = IcpStop::kMaxIterations;
  std::string stop_reason;  // "relative RMSE change 3.1e-7 <= 1e-6"

  // The clouds as used (after down-sampling).
  int num_source_points = 0;
  int num_target_points = 0;
  int num_source_used = 0;
  int num_target_used = 0;
  double voxel_size_m = 0.0;  // 0: not down-sampled
  bool normals_estimated = false;

  double final_max_distance_m = 0.0;  // the cut-off of the last iteration
  double sigma_m = 0.0;  // robust sigma of the final residual (per metric)
  // Per source point used (after down-sampling, in that order): distance to
  // its nearest target point under `refined` (m), and whether it is an
  // inlier (within the final cut-off and not trimmed).
  std::vector<double> distances_m;
  std::vector<bool> is_inlier;

  // The constraint check (on the refined correspondences): eigenvalues
  // (ascending) of the point-to-plane normal matrix with rotations scaled by
  // the RMS radius of the inliers about their centroid, divided by the number
  // of correspondences; the eigenvectors as columns ([rotation; translation]).
  Eigen::Matrix<double, 6, 1> constraint_eigenvalues =
      Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> constraint_eigenvectors =
      Eigen::Matrix<double, 6, 6>::Identity();
  bool degenerate = false;
  // Warnings in words (the unconstrained directions, a closed form far from
  // the refinement, low fitness).
  std::vector<std::string> warnings;

  ceres::Solver::Summary summary;  // of the last refinement solve
};

}  // namespace calib::registration
