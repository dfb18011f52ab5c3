#include "problems/registration/icp.h"

#include "core/geometry/nearest_neighbors.h"
#include "core/optim/robust_scale.h"
#include "core/optim/solve.h"
#include "core/optim/staged_solve.h"
#include "core/parameter_blocks.h"
#include "core/report/number_format.h"
#include "core/solvers/umeyama.h"
#include "problems/registration/cost_functions.h"
#include "problems/registration/icp_checks.h"
#include "problems/registration/registration_types.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace calib::registration {
namespace {

// Clouds larger than this (points) are voxel down-sampled by default.
constexpr int kAutoVoxelPoints = 50000;
// Points of the source in the coarse runs that choose among the starting
// guesses.
constexpr int kCoarsePoints = 3000;
constexpr int kCoarseIterations = 30;
constexpr int kMinCorrespondences = kIcpMinCorrespondences;
// The cut-off shrinks only by at least this factor, so it settles and the
// convergence tests can hold.
constexpr double kShrinkHysteresis = 0.9;
// ... and by at most this factor per iteration.
constexpr double kMaxShrinkPerIteration = 0.5;
// The coarse runs of the starting guesses begin with this fraction of the
// target's diagonal as cut-off (unless --max_distance is given): a guess can
// be off by the centroid shift of a partial overlap.
constexpr double kCoarseCutoffFraction = 0.3;
// The robust refinement re-matches at most this many times.
constexpr int kMaxRefinementRounds = 5;
// The floor of estimated sigmas (m): noise-free data still gives finite
// whitened residuals.
constexpr double kMinSigmaM = 1e-12;
// Refinement rounds stop when fewer than this fraction of the
// correspondences change.
constexpr double kStableFraction = 1e-3;
// Targets: the median spacing is measured on at most this many points.
constexpr int kSpacingSamples = 2000;

// Significant digits of the numbers in messages and warnings ("%.2g").
constexpr int kMessageDigits = 2;

// The clouds as the iterations use them: down-sampled, target normals and
// tree.
struct Clouds {
  std::vector<Eigen::Vector3d> source;
  // source[k] is point source_order[k] of the (down-sampled) source: the
  // points are sorted by grid cell, so consecutive queries visit the same
  // tree nodes (2-6x faster searches on clouds in random order).
  std::vector<int> source_order;
  std::vector<Eigen::Vector3d> target;
  std::vector<Eigen::Vector3d> target_normals;  // unit, or zero (skipped)
  std::unique_ptr<KdTree3> tree;
};

// The correspondences of one iteration: source index i -> target index j.
struct Matches {
  std::vector<int> source_index;
  std::vector<int> target_index;
  std::vector<double> distance_m;  // 3-D distance
  // Of all source points: nearest target and distance (m).
  std::vector<int> nearest;
  std::vector<double> nearest_distance_m;
};

// Nearest neighbours of T * source, kept within `cutoff`, then trimmed to the
// best ceil(overlap * N).
Matches Match(const Clouds& clouds,
              const Rigid3& target_from_source,
              double cutoff_m,
              double overlap,
              bool need_normal,
              int num_threads) {
  const int n = static_cast<int>(clouds.source.size());
  std::vector<Eigen::Vector3d> moved(n);
  for (int i = 0; i < n; ++i) moved[i] = target_from_source * clouds.source[i];
  Matches m;
  std::vector<double> squared;
  clouds.tree->NearestAll(moved, num_threads, &m.nearest, &squared);
  m.nearest_distance_m.resize(n);
  const double cutoff_squared = cutoff_m * cutoff_m;
  std::vector<int> kept;
  kept.reserve(n);
  for (int i = 0; i < n; ++i) {
    m.nearest_distance_m[i] = std::sqrt(squared[i]);
    if (m.nearest[i] < 0 || !(squared[i] <= cutoff_squared)) continue;
    if (need_normal && clouds.target_normals[m.nearest[i]].isZero()) continue;
    kept.push_back(i);
  }
  if (overlap < 1.0) {
    const size_t keep = static_cast<size_t>(std::ceil(overlap * n));
    if (kept.size() > keep) {
      std::nth_element(
          kept.begin(), kept.begin() + keep, kept.end(), [&](int a, int b) {
            return squared[a] < squared[b] ||
                   (squared[a] == squared[b] && a < b);
          });
      kept.resize(keep);
      std::sort(kept.begin(), kept.end());
    }
  }
  m.source_index = kept;
  m.target_index.reserve(kept.size());
  m.distance_m.reserve(kept.size());
  for (const int i : kept) {
    m.target_index.push_back(m.nearest[i]);
    m.distance_m.push_back(m.nearest_distance_m[i]);
  }
  return m;
}

// Point-to-plane residuals n_j . (T s_i - t_j) of the matches.
std::vector<double> PlaneResiduals(const Clouds& clouds,
                                   const Rigid3& target_from_source,
                                   const Matches& m) {
  std::vector<double> r(m.source_index.size());
  for (size_t k = 0; k < r.size(); ++k) {
    const int j = m.target_index[k];
    r[k] = clouds.target_normals[j].dot(target_from_source *
                                            clouds.source[m.source_index[k]] -
                                        clouds.target[j]);
  }
  return r;
}

std::vector<double> Abs(std::vector<double> values) {
  for (double& v : values) v = std::abs(v);
  return values;
}

// The robust sigma of the metric's residual (per coordinate for
// point-to-point).
double MetricSigma(const Clouds& clouds,
                   const Rigid3& target_from_source,
                   const Matches& m,
                   IcpMetric metric) {
  const double sigma =
      metric == IcpMetric::kPointToPoint
          ? RobustSigma3d(m.distance_m)
          : RobustSigma1d(Abs(PlaneResiduals(clouds, target_from_source, m)));
  return std::max(kMinSigmaM, sigma);
}

// One closed-form step from the matches: the update applied on the left of
// target_from_source.
std::optional<Rigid3> ClosedFormStep(const Clouds& clouds,
                                     const Rigid3& target_from_source,
                                     const Matches& m,
                                     const IcpOptions& options,
                                     double sigma_m) {
  const size_t count = m.source_index.size();
  std::vector<Eigen::Vector3d> moved(count);
  for (size_t k = 0; k < count; ++k)
    moved[k] = target_from_source * clouds.source[m.source_index[k]];
  if (options.metric == IcpMetric::kPointToPoint) {
    std::vector<Eigen::Vector3d> target(count);
    for (size_t k = 0; k < count; ++k)
      target[k] = clouds.target[m.target_index[k]];
    // Arun/Umeyama on the matches (the robust loss acts through the cut-off
    // here; the Ceres step and the refinement apply it).
    return SeedTargetFromSource(moved, target, false, nullptr, nullptr);
  }
  // Point-to-plane, linearised about the centroid c of the moved points:
  // y' = c + exp(w) (y - c) + v, r ~= n.(y - t) + ((y - c) x n).w + n.v.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& y : moved) c += y;
  c /= static_cast<double>(count);
  const double loss_scale = options.loss_scale_m > 0.0
                                ? options.loss_scale_m
                                : kAutoLossScaleSigmas * sigma_m;
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  // One loss object for all the weights (RobustWeight would make one per
  // call).
  const std::unique_ptr<ceres::LossFunction> robust(
      CreateLoss(options.loss, loss_scale));
  for (size_t k = 0; k < count; ++k) {
    const int j = m.target_index[k];
    const Eigen::Vector3d& n = clouds.target_normals[j];
    const double r = n.dot(moved[k] - clouds.target[j]);
    Eigen::Matrix<double, 6, 1> jac;
    jac << (moved[k] - c).cross(n), n;
    // Iteratively reweighted: the weight rho'(r^2) of the robust loss.
    double rho[3] = {r * r, 1.0, 0.0};
    if (robust) robust->Evaluate(r * r, rho);
    const double w = rho[1];
    h.noalias() += w * jac * jac.transpose();
    g.noalias() += w * r * jac;
  }
  // A tiny damping keeps an unconstrained direction (a plane) from moving.
  h.diagonal().array() += 1e-12 * std::max(1.0, h.diagonal().maxCoeff());
  const Eigen::Matrix<double, 6, 1> delta = -h.ldlt().solve(g);
  if (!delta.allFinite()) return std::nullopt;
  const Eigen::Quaterniond q = QuaternionFromRotationVector(delta.head<3>());
  // x -> c + q (x - c) + v
  return Rigid3(q, c - (q * c) + delta.tail<3>());
}

// The matches of one ICP iteration as a staged problem with a known sigma:
// one whitened point-to-point (3) or point-to-plane (1) residual per match.
class MatchesProblem : public StagedProblem {
 public:
  MatchesProblem(const Clouds& clouds,
                 const Matches& m,
                 bool plane,
                 double sigma_m,
                 const Rigid3& initial)
      : clouds_(clouds),
        m_(m),
        plane_(plane),
        sigma_m_(sigma_m),
        pose_(PoseBlockFromRigid3(initial)) {}

  int NumObservations() const override {
    return static_cast<int>(m_.source_index.size());
  }
  int ResidualSize(int) const override { return plane_ ? 1 : 3; }
  int NumFreeParameters() const override { return 6; }
  void AddParameterBlocks(ceres::Problem* problem) override {
    problem->AddParameterBlock(
        pose_.data(), kPoseBlockSize, CreatePoseManifold());
    if (!plane_) {
      problem->AddParameterBlock(&scale_, 1);
      problem->SetParameterBlockConstant(&scale_);
    }
  }
  void AddResidualBlock(int k,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    const Eigen::Vector3d& p = clouds_.source[m_.source_index[k]];
    const int j = m_.target_index[k];
    if (plane_) {
      problem->AddResidualBlock(
          PointToPlaneResidual::Create(
              p, clouds_.target[j], clouds_.target_normals[j], sigma_m_),
          loss,
          pose_.data());
    } else {
      problem->AddResidualBlock(
          PointDistanceResidual::Create(p, clouds_.target[j], sigma_m_),
          loss,
          pose_.data(),
          &scale_);
    }
  }
  double WhitenedNorm(int k) const override {
    const Eigen::Vector3d d = transform() * clouds_.source[m_.source_index[k]] -
                              clouds_.target[m_.target_index[k]];
    return (plane_ ? std::abs(clouds_.target_normals[m_.target_index[k]].dot(d))
                   : d.norm()) /
           sigma_m_;
  }
  // The sigma is given (the caller's robust sigma of the matches).
  void EstimateSigmas(const std::vector<bool>&, SigmaSource) override {}
  double InSigmas(double metres) const override { return metres / sigma_m_; }
  std::vector<const double*> CovarianceBlocks() const override {
    return {pose_.data()};
  }

  Rigid3 transform() const { return Rigid3FromPoseBlock(pose_.data()); }

 private:
  const Clouds& clouds_;
  const Matches& m_;
  const bool plane_;
  const double sigma_m_;
  std::array<double, kPoseBlockSize> pose_;
  double scale_ = 1.0;
};

// One Ceres step (and the refinement): the whole transform solved with the
// robust loss on the matches, one robust stage of the staged solve at the
// given sigma (the matches' flags and covariance are ICP's own: the cut-off
// and NormalMatrix).
bool CeresSolve(const Clouds& clouds,
                const Matches& m,
                const IcpOptions& options,
                double sigma_m,
                int max_iterations,
                Rigid3* target_from_source,
                ceres::Solver::Summary* summary) {
  MatchesProblem problem(clouds,
                         m,
                         options.metric == IcpMetric::kPointToPlane,
                         sigma_m,
                         *target_from_source);
  StagedSolveOptions staged;
  staged.loss = options.loss;
  staged.loss_scale = options.loss_scale_m;
  staged.sigmas_known = true;
  staged.outlier_sigma = 0.0;
  staged.final = StagedSolveOptions::Final::kRobustSandwich;
  staged.covariance = false;
  staged.solve.max_iterations = max_iterations;
  staged.solve.function_tolerance = 1e-10;
  staged.solve.gradient_tolerance = 1e-12;
  staged.solve.parameter_tolerance = 1e-10;
  staged.solve.num_threads = ResolveThreadCount(options.num_threads);
  staged.solve.verbose = options.verbose;
  const StagedSolveResult solved = SolveStaged(staged, &problem);
  *summary = solved.summary;
  if (!solved.ok) return false;
  *target_from_source = problem.transform();
  return true;
}

// The Gauss-Newton normal matrix of the matches in the [rotation vector of a
// left correction (rad), translation (m)] convention of the covariances
// (core/optim/covariance.h: R' = exp(w) R, t' = t + v): per residual the
// Jacobian rows are [-[R s]x, I] (point-to-point) or [(R s x n)^T, n^T]
// (point-to-plane). Also returns the residual sum of squares.
Eigen::Matrix<double, 6, 6> NormalMatrix(const Clouds& clouds,
                                         const Rigid3& target_from_source,
                                         const Matches& m,
                                         IcpMetric metric,
                                         double* sum_squares,
                                         int* num_residuals) {
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  *sum_squares = 0.0;
  *num_residuals = 0;
  for (size_t k = 0; k < m.source_index.size(); ++k) {
    const Eigen::Vector3d rs =
        target_from_source.rotation * clouds.source[m.source_index[k]];
    const Eigen::Vector3d y = rs + target_from_source.translation;
    const int j = m.target_index[k];
    if (metric == IcpMetric::kPointToPoint) {
      Eigen::Matrix<double, 3, 6> jac;
      jac.leftCols<3>() << 0.0, rs.z(), -rs.y(), -rs.z(), 0.0, rs.x(), rs.y(),
          -rs.x(), 0.0;
      jac.rightCols<3>().setIdentity();
      h.noalias() += jac.transpose() * jac;
      *sum_squares += (y - clouds.target[j]).squaredNorm();
      *num_residuals += 3;
    } else {
      const Eigen::Vector3d& n = clouds.target_normals[j];
      Eigen::Matrix<double, 6, 1> jac;
      jac << rs.cross(n), n;
      h.noalias() += jac * jac.transpose();
      const double r = n.dot(y - clouds.target[j]);
      *sum_squares += r * r;
      *num_residuals += 1;
    }
  }
  return h;
}

// The figures and covariance of an estimate from its matches.
IcpEstimate MakeEstimate(const Clouds& clouds,
                         const Rigid3& target_from_source,
                         const Matches& m,
                         IcpMetric metric,
                         bool with_covariance) {
  IcpEstimate e;
  e.target_from_source = target_from_source;
  e.num_correspondences = static_cast<int>(m.source_index.size());
  e.fitness =
      clouds.source.empty()
          ? 0.0
          : static_cast<double>(e.num_correspondences) / clouds.source.size();
  e.inlier_rmse_m = Rms(m.distance_m);
  // Point-to-plane RMS, over the matches whose target point has a normal.
  Matches with_normals;
  for (size_t k = 0; k < m.source_index.size(); ++k) {
    if (clouds.target_normals[m.target_index[k]].isZero()) continue;
    with_normals.source_index.push_back(m.source_index[k]);
    with_normals.target_index.push_back(m.target_index[k]);
    with_normals.distance_m.push_back(m.distance_m[k]);
  }
  e.plane_rmse_m =
      Rms(PlaneResiduals(clouds, target_from_source, with_normals));
  if (!with_covariance) return e;
  double sum_squares = 0.0;
  int num_residuals = 0;
  const Eigen::Matrix<double, 6, 6> h =
      NormalMatrix(clouds,
                   target_from_source,
                   metric == IcpMetric::kPointToPlane ? with_normals : m,
                   metric,
                   &sum_squares,
                   &num_residuals);
  const int dof = num_residuals - 6;
  if (dof <= 0) {
    e.covariance_message = "fewer residuals than unknowns";
    return e;
  }
  // Gauss-Newton covariance sigma^2 H^-1 with sigma^2 the residual variance of
  // the matches (their noise is not known beforehand).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h);
  const double max_eigenvalue = eig.eigenvalues()(5);
  if (!(eig.eigenvalues()(0) > 1e-12 * max_eigenvalue)) {
    e.covariance_message =
        "the geometry leaves a direction unconstrained (singular normal "
        "matrix)";
    return e;
  }
  e.covariance = (sum_squares / dof) * eig.eigenvectors() *
                 eig.eigenvalues().cwiseInverse().asDiagonal() *
                 eig.eigenvectors().transpose();
  return e;
}

// The median distance of target points to their nearest other target point,
// on a deterministic sample.
double MedianSpacing(const Clouds& clouds) {
  const int n = static_cast<int>(clouds.target.size());
  if (n < 2) return 0.0;
  const int step = std::max(1, n / kSpacingSamples);
  std::vector<double> spacing;
  std::vector<int> indices;
  std::vector<double> squared;
  for (int i = 0; i < n; i += step) {
    clouds.tree->KNearest(clouds.target[i], 2, &indices, &squared);
    if (squared.size() == 2) spacing.push_back(std::sqrt(squared[1]));
  }
  // Median: the upper middle element on an even count, 0 for none.
  return Median(std::move(spacing));
}

// The voxel size that brings `points` to about `wanted` points (a few
// passes, each correcting by the square root of the count ratio, as for a
// surface).
double VoxelForCount(const PointCloud& cloud, int wanted) {
  const double diagonal = BoundingBoxDiagonal(cloud.points);
  double voxel = diagonal / std::sqrt(static_cast<double>(wanted));
  for (int pass = 0; pass < 4; ++pass) {
    const int count = VoxelDownsample(cloud, voxel).size();
    const double ratio = static_cast<double>(count) / wanted;
    if (ratio > 0.8 && ratio < 1.25) break;
    voxel *= std::sqrt(std::max(ratio, 1e-3));
  }
  return voxel;
}

// The indices of `points` sorted by the cell of a grid of about 64 cells along
// the bounding box's diagonal (x, then y, then z; ties by index).
std::vector<int> SpatialOrder(const std::vector<Eigen::Vector3d>& points) {
  std::vector<int> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  const double cell = BoundingBoxDiagonal(points) / 64.0;
  if (!(cell > 0.0) || !std::isfinite(cell)) return order;
  std::vector<std::array<double, 3>> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) keys[i][a] = std::floor(points[i](a) / cell);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return keys[a] < keys[b] || (keys[a] == keys[b] && a < b);
  });
  return order;
}

Clouds PrepareClouds(const PointCloud& source,
                     const PointCloud& target,
                     double voxel_m,
                     const IcpOptions& options,
                     bool* normals_estimated) {
  Clouds c;
  const PointCloud s =
      voxel_m > 0.0 ? VoxelDownsample(source, voxel_m) : source;
  const PointCloud t =
      voxel_m > 0.0 ? VoxelDownsample(target, voxel_m) : target;
  c.source_order = SpatialOrder(s.points);
  c.source.reserve(s.points.size());
  for (const int i : c.source_order) c.source.push_back(s.points[i]);
  const std::vector<int> target_order = SpatialOrder(t.points);
  c.target.reserve(t.points.size());
  for (const int i : target_order) c.target.push_back(t.points[i]);
  c.tree = std::make_unique<KdTree3>(c.target);
  if (t.has_normals()) {
    c.target_normals.reserve(t.points.size());
    for (const int i : target_order) c.target_normals.push_back(t.normals[i]);
    if (normals_estimated != nullptr) *normals_estimated = false;
  } else {
    c.target_normals = EstimateNormals(
        c.target, *c.tree, options.normal_neighbors, options.num_threads);
    if (normals_estimated != nullptr) *normals_estimated = true;
  }
  return c;
}

// Every k-th point of both clouds (normals kept), k chosen so that each
// has at most about `wanted` points.
Clouds StrideSubsample(const Clouds& clouds, int wanted) {
  Clouds c;
  const auto stride = [&](size_t n) {
    return std::max<size_t>(1, (n + wanted - 1) / wanted);
  };
  const size_t source_step = stride(clouds.source.size());
  for (size_t i = 0; i < clouds.source.size(); i += source_step)
    c.source.push_back(clouds.source[i]);
  const size_t target_step = stride(clouds.target.size());
  for (size_t i = 0; i < clouds.target.size(); i += target_step) {
    c.target.push_back(clouds.target[i]);
    c.target_normals.push_back(clouds.target_normals[i]);
  }
  c.tree = std::make_unique<KdTree3>(c.target);
  return c;
}

// The ICP iterations from `init` on `clouds`.
struct RunResult {
  Rigid3 target_from_source;
  std::vector<IcpIteration> iterations;
  IcpStop stop = IcpStop::kMaxIterations;
  std::string stop_reason;
  double cutoff_m = 0.0;
  Matches matches;  // of the last transform
  bool ok = false;
};

RunResult RunIterations(const Clouds& clouds,
                        const Rigid3& init,
                        const IcpOptions& options,
                        int max_iterations,
                        double cutoff_m,
                        double floor_m) {
  RunResult run;
  run.target_from_source = init;
  run.cutoff_m = cutoff_m;
  const bool plane = options.metric == IcpMetric::kPointToPlane;
  double previous_rmse = -1.0;
  double previous_cutoff = -1.0;
  for (int it = 0; it < max_iterations; ++it) {
    Matches m = Match(clouds,
                      run.target_from_source,
                      run.cutoff_m,
                      options.overlap,
                      plane,
                      options.num_threads);
    IcpIteration record;
    record.max_distance_m = run.cutoff_m;
    record.num_correspondences = static_cast<int>(m.source_index.size());
    record.fitness = clouds.source.empty()
                         ? 0.0
                         : static_cast<double>(record.num_correspondences) /
                               clouds.source.size();
    record.rmse_m = Rms(m.distance_m);
    if (record.num_correspondences < kMinCorrespondences) {
      run.stop = IcpStop::kNoCorrespondences;
      run.stop_reason = std::to_string(record.num_correspondences) +
                        " correspondences within " +
                        FormatSignificant(run.cutoff_m, kMessageDigits) +
                        " m (need " + std::to_string(kMinCorrespondences) + ")";
      run.iterations.push_back(record);
      run.matches = std::move(m);
      return run;
    }
    // The relative RMSE change counts only between iterations with the same
    // cut-off (a shrinking cut-off lowers the RMSE by itself).
    if (previous_rmse > 0.0 && previous_cutoff == run.cutoff_m &&
        std::abs(previous_rmse - record.rmse_m) <=
            options.relative_rmse_tolerance * previous_rmse) {
      run.stop = IcpStop::kRelativeRmse;
      run.stop_reason =
          "relative RMSE change " +
          FormatSignificant(
              std::abs(previous_rmse - record.rmse_m) / previous_rmse,
              kMessageDigits) +
          " <= " +
          FormatSignificant(options.relative_rmse_tolerance, kMessageDigits);
      run.iterations.push_back(record);
      run.matches = std::move(m);
      run.ok = true;
      return run;
    }
    const double sigma =
        MetricSigma(clouds, run.target_from_source, m, options.metric);
    Rigid3 next = run.target_from_source;
    if (options.step == IcpStep::kClosedForm) {
      const std::optional<Rigid3> update =
          ClosedFormStep(clouds, run.target_from_source, m, options, sigma);
      if (!update) {
        run.stop = IcpStop::kNoCorrespondences;
        run.stop_reason = "the correspondences are degenerate (collinear)";
        run.iterations.push_back(record);
        run.matches = std::move(m);
        return run;
      }
      next = *update * run.target_from_source;
    } else {
      ceres::Solver::Summary summary;
      if (!CeresSolve(clouds, m, options, sigma, 20, &next, &summary)) {
        run.stop = IcpStop::kNoCorrespondences;
        run.stop_reason = "the Ceres step failed: " + summary.BriefReport();
        run.iterations.push_back(record);
        run.matches = std::move(m);
        return run;
      }
    }
    const Rigid3 change = next * run.target_from_source.Inverse();
    record.rotation_change_rad = change.RotationVector().norm();
    record.translation_change_m =
        (next.translation - run.target_from_source.translation).norm();
    run.iterations.push_back(record);
    run.target_from_source = next;
    previous_rmse = record.rmse_m;
    previous_cutoff = run.cutoff_m;
    if (record.rotation_change_rad <= options.rotation_tolerance_rad &&
        record.translation_change_m <= options.translation_tolerance_m) {
      run.stop = IcpStop::kTransformChange;
      run.stop_reason =
          "transform change " +
          FormatSignificant(record.rotation_change_rad, kMessageDigits) +
          " rad <= " +
          FormatSignificant(options.rotation_tolerance_rad, kMessageDigits) +
          " and " +
          FormatSignificant(record.translation_change_m, kMessageDigits) +
          " m <= " +
          FormatSignificant(options.translation_tolerance_m, kMessageDigits);
      run.ok = true;
      break;
    }
    // Shrink the cut-off towards shrink_sigmas robust sigmas of the 3-D
    // distances, at most by half per iteration (coarse to fine: far matches
    // still pull while the alignment is rough), with hysteresis, never below
    // the floor.
    if (options.shrink_sigmas > 0.0) {
      const double wanted =
          std::max({floor_m,
                    options.shrink_sigmas * RobustSigma3d(m.distance_m),
                    kMaxShrinkPerIteration * run.cutoff_m});
      if (wanted < kShrinkHysteresis * run.cutoff_m) run.cutoff_m = wanted;
    }
  }
  if (run.stop == IcpStop::kMaxIterations) {
    run.ok = true;
    run.stop_reason = "reached the maximum of " +
                      std::to_string(max_iterations) + " iterations";
  }
  run.matches = Match(clouds,
                      run.target_from_source,
                      run.cutoff_m,
                      options.overlap,
                      plane,
                      options.num_threads);
  return run;
}

// The starting guesses: the centroids aligned, and the principal axes aligned
// in each of the four right-handed sign choices. With a partial overlap f < 1
// the centroids of the two clouds differ by up to about (1 - f) / 2 of the
// extent along the longest axis (each cloud sees a different part), so each
// rotation is also tried shifted by that much either way along the target's
// first principal axis.
std::vector<IcpCandidate> Candidates(const std::vector<Eigen::Vector3d>& source,
                                     const std::vector<Eigen::Vector3d>& target,
                                     double overlap) {
  const PrincipalAxes s = ComputePrincipalAxes(source);
  const PrincipalAxes t = ComputePrincipalAxes(target);
  std::vector<std::pair<std::string, Eigen::Matrix3d>> rotations;
  rotations.push_back({"centroids", Eigen::Matrix3d::Identity()});
  const std::array<std::pair<double, double>, 4> signs = {
      {{1, 1}, {-1, -1}, {-1, 1}, {1, -1}}};
  const char* names[] = {"principal axes (+1 +2)",
                         "principal axes (-1 -2)",
                         "principal axes (-1 +2)",
                         "principal axes (+1 -2)"};
  for (size_t k = 0; k < signs.size(); ++k) {
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(0, 0) = signs[k].first;
    flip(1, 1) = signs[k].second;
    flip(2, 2) = signs[k].first * signs[k].second;  // keep det +1
    rotations.push_back({names[k], t.axes * flip * s.axes.transpose()});
  }
  std::vector<std::pair<std::string, Eigen::Vector3d>> shifts = {
      {"", Eigen::Vector3d::Zero()}};
  if (overlap < 1.0) {
    // The extent of a uniform distribution of variance v is sqrt(12 v).
    const double shift =
        0.5 * (1.0 - overlap) * std::sqrt(12.0 * t.variances(0));
    char text[64];
    std::snprintf(
        text, sizeof(text), ", shifted %+.0f mm along pc1", 1e3 * shift);
    shifts.push_back({text, shift * t.axes.col(0)});
    std::snprintf(
        text, sizeof(text), ", shifted %+.0f mm along pc1", -1e3 * shift);
    shifts.push_back({text, -shift * t.axes.col(0)});
  }
  std::vector<IcpCandidate> candidates;
  for (const auto& [shift_name, shift] : shifts) {
    for (const auto& [name, r] : rotations) {
      IcpCandidate c;
      c.name = name + shift_name;
      c.init =
          Rigid3(Eigen::Quaterniond(r), t.centroid + shift - r * s.centroid);
      candidates.push_back(c);
    }
  }
  return candidates;
}

void Describe(const Eigen::Matrix<double, 6, 1>& v,
              const Eigen::Vector3d& centroid,
              std::string* text) {
  const Eigen::Vector3d rotation = v.head<3>();
  const Eigen::Vector3d translation = v.tail<3>();
  char buffer[160];
  if (rotation.norm() >= translation.norm()) {
    const Eigen::Vector3d a = rotation.normalized();
    std::snprintf(buffer,
                  sizeof(buffer),
                  "rotation about the axis (%.2f, %.2f, %.2f) through "
                  "(%.3f, %.3f, %.3f) m",
                  a.x(),
                  a.y(),
                  a.z(),
                  centroid.x(),
                  centroid.y(),
                  centroid.z());
  } else {
    const Eigen::Vector3d a = translation.normalized();
    std::snprintf(buffer,
                  sizeof(buffer),
                  "translation along (%.2f, %.2f, %.2f)",
                  a.x(),
                  a.y(),
                  a.z());
  }
  *text = buffer;
}

// The constraint check: eigen-analysis of the point-to-plane normal matrix
// about the centroid of the matched target points, rotations scaled by their
// RMS radius so both parts are in metres.
void CheckConstraints(const Clouds& clouds,
                      const Matches& m,
                      const IcpOptions& options,
                      IcpResult* result) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int count = 0;
  for (const int j : m.target_index) {
    if (clouds.target_normals[j].isZero()) continue;
    c += clouds.target[j];
    ++count;
  }
  if (count < kMinCorrespondences) return;
  c /= count;
  double radius_squared = 0.0;
  for (const int j : m.target_index) {
    if (clouds.target_normals[j].isZero()) continue;
    radius_squared += (clouds.target[j] - c).squaredNorm();
  }
  const double radius = std::sqrt(radius_squared / count);
  if (!(radius > 0.0)) return;
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  for (const int j : m.target_index) {
    const Eigen::Vector3d& n = clouds.target_normals[j];
    if (n.isZero()) continue;
    Eigen::Matrix<double, 6, 1> jac;
    jac << (clouds.target[j] - c).cross(n) / radius, n;
    h.noalias() += jac * jac.transpose();
  }
  h /= count;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h);
  result->constraint_eigenvalues = eig.eigenvalues();
  result->constraint_eigenvectors = eig.eigenvectors();
  const double largest = eig.eigenvalues()(5);
  std::vector<std::string> weak;
  for (int k = 0; k < 6; ++k) {
    if (eig.eigenvalues()(k) >= options.degenerate_ratio * largest) break;
    std::string text;
    Describe(eig.eigenvectors().col(k), c, &text);
    weak.push_back(
        text + " (eigenvalue " +
        FormatSignificant(eig.eigenvalues()(k) / largest, kMessageDigits) +
        " of the largest)");
  }
  if (weak.empty()) return;
  result->degenerate = true;
  std::string warning = "the geometry leaves " + std::to_string(weak.size()) +
                        (weak.size() == 1 ? " direction" : " directions") +
                        " unconstrained (a plane, a cylinder, a "
                        "corridor?): ";
  for (size_t k = 0; k < weak.size(); ++k)
    warning += (k > 0 ? "; " : "") + weak[k];
  warning +=
      ". The result can slide along them: check it, or give --init and "
      "add structure to the scene";
  result->warnings.push_back(warning);
}

int SameMatches(const Matches& a, const Matches& b) {
  // Both are sorted by source index.
  int same = 0;
  size_t i = 0, k = 0;
  while (i < a.source_index.size() && k < b.source_index.size()) {
    if (a.source_index[i] < b.source_index[k]) {
      ++i;
    } else if (a.source_index[i] > b.source_index[k]) {
      ++k;
    } else {
      same += a.target_index[i] == b.target_index[k];
      ++i;
      ++k;
    }
  }
  return same;
}

}  // namespace

const char* IcpStopName(IcpStop stop) {
  switch (stop) {
    case IcpStop::kMaxIterations:
      return "max_iterations";
    case IcpStop::kRelativeRmse:
      return "relative_rmse";
    case IcpStop::kTransformChange:
      return "transform_change";
    case IcpStop::kNoCorrespondences:
      return "no_correspondences";
  }
  return "unknown";
}

bool IcpOptions::Check(std::string* error) const {
  auto nonnegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (max_iterations < 1) {
    *error = "max_iterations must be at least 1";
  } else if (!nonnegative(max_distance_m)) {
    *error = "max_distance must be 0 (automatic) or a positive distance (m)";
  } else if (!nonnegative(final_max_distance_m)) {
    *error =
        "final_max_distance must be 0 (automatic) or a positive distance (m)";
  } else if (!std::isfinite(shrink_sigmas)) {
    *error = "shrink_sigmas must be a number (<= 0: fixed cut-off)";
  } else if (!(overlap > 0.0 && overlap <= 1.0)) {
    *error = "overlap must be in (0, 1]";
  } else if (!std::isfinite(voxel_size_m)) {
    *error = "voxel_size must be a number (0 automatic, < 0 never)";
  } else if (normal_neighbors < 3) {
    *error = "normal_neighbors must be at least 3";
  } else if (!nonnegative(relative_rmse_tolerance) ||
             !nonnegative(rotation_tolerance_rad) ||
             !nonnegative(translation_tolerance_m)) {
    *error = "the convergence tolerances must be non-negative numbers";
  } else if (!nonnegative(loss_scale_m)) {
    *error = "loss_scale must be 0 (automatic) or a positive distance (m)";
  } else if (!(degenerate_ratio > 0.0 && degenerate_ratio < 1.0)) {
    *error = "degenerate_ratio must be in (0, 1)";
  } else if (init && !(init->rotation.coeffs().allFinite() &&
                       init->translation.allFinite())) {
    *error = "the initial transform is not finite";
  } else {
    return true;
  }
  return false;
}

namespace {

// Step 0: the options and both clouds are usable (enough finite, distinct
// points). false with result->message saying why; also records the input
// sizes.
bool CheckInputs(const PointCloud& source,
                 const PointCloud& target,
                 const IcpOptions& options,
                 IcpResult* result) {
  std::string why;
  if (!options.Check(&why)) {
    result->message = "invalid options: " + why;
    return false;
  }
  result->num_source_points = source.size();
  result->num_target_points = target.size();
  if (source.size() < kMinCorrespondences ||
      target.size() < kMinCorrespondences) {
    result->message =
        "the " +
        std::string(source.size() < kMinCorrespondences ? "source" : "target") +
        " cloud has fewer than " + std::to_string(kMinCorrespondences) +
        " points";
    return false;
  }
  return CheckPointSets(source, target, &result->message);
}

// The match distances of the fine run (m): the starting cut-off and the floor
// it shrinks to.
struct Cutoffs {
  double diagonal_m = 0.0;  // of the (down-sampled) target's bounding box
  double cutoff_m = 0.0;
  double floor_m = 0.0;
};

// Step 1: down-sampling (--voxel_size, or automatic on large clouds) and
// normals; fills result's voxel size, normals flag and used-point counts.
Clouds DownSample(const PointCloud& source,
                  const PointCloud& target,
                  const IcpOptions& options,
                  IcpResult* result) {
  double voxel = options.voxel_size_m;
  if (voxel == 0.0) {
    const PointCloud& larger = source.size() >= target.size() ? source : target;
    voxel = larger.size() > kAutoVoxelPoints
                ? VoxelForCount(larger, kAutoVoxelPoints)
                : -1.0;
  }
  result->voxel_size_m = std::max(0.0, voxel);
  Clouds clouds =
      PrepareClouds(source, target, voxel, options, &result->normals_estimated);
  result->num_source_used = static_cast<int>(clouds.source.size());
  result->num_target_used = static_cast<int>(clouds.target.size());
  return clouds;
}

// The fine run's cut-off (--max_distance, else a tenth of the target's
// diagonal) and its floor (--final_max_distance, else three point spacings or
// voxels), both at most the cut-off.
Cutoffs ChooseCutoffs(const Clouds& clouds,
                      const IcpOptions& options,
                      double voxel_size_m) {
  Cutoffs c;
  c.diagonal_m = BoundingBoxDiagonal(clouds.target);
  c.cutoff_m = options.max_distance_m > 0.0 ? options.max_distance_m
                                            : 0.1 * c.diagonal_m;
  const double spacing = MedianSpacing(clouds);
  c.floor_m = options.final_max_distance_m > 0.0
                  ? std::min(options.final_max_distance_m, c.cutoff_m)
                  : std::min(c.cutoff_m, 3.0 * std::max(spacing, voxel_size_m));
  return c;
}

// Step 2: the initial guess, --init or the best of the candidates. Each
// candidate runs coarsely on down-sampled clouds; the one that ends with the
// most source points near the target (then the lowest RMSE) is kept, and the
// fine run starts from where its coarse run ended. Fills result->init,
// init_name and candidates.
void ChooseInitialGuess(const Clouds& clouds,
                        const Cutoffs& cutoffs,
                        const IcpOptions& options,
                        IcpResult* result) {
  if (options.init) {
    result->init = *options.init;
    result->init_name = "--init";
    return;
  }
  // The coarse clouds take every k-th point (not a voxel grid: sparse
  // outliers each keep a voxel of their own, so a grid would raise their
  // share), with the fine target's normals.
  const Clouds coarse = StrideSubsample(clouds, kCoarsePoints);
  const double coarse_floor =
      std::max(cutoffs.floor_m, 2.0 * MedianSpacing(coarse));
  // The score: the fraction of the coarse source points within 1.5 coarse
  // point spacings of the target, untrimmed (trimmed, every candidate would
  // score the overlap fraction), the same distance for every candidate.
  const double score_distance =
      std::min(cutoffs.cutoff_m,
               1.5 * std::max(MedianSpacing(coarse), cutoffs.floor_m / 3.0));
  const double coarse_cutoff = options.max_distance_m > 0.0
                                   ? options.max_distance_m
                                   : kCoarseCutoffFraction * cutoffs.diagonal_m;
  result->candidates =
      Candidates(clouds.source, clouds.target, options.overlap);
  // The coarse runs are point-to-plane with closed-form steps whatever the
  // metric: it converges from further away, and only ranks the guesses.
  IcpOptions coarse_options = options;
  coarse_options.metric = IcpMetric::kPointToPlane;
  coarse_options.step = IcpStep::kClosedForm;
  int best = -1;
  Rigid3 best_transform;
  for (size_t k = 0; k < result->candidates.size(); ++k) {
    IcpCandidate& c = result->candidates[k];
    RunResult run = RunIterations(coarse,
                                  c.init,
                                  coarse_options,
                                  kCoarseIterations,
                                  coarse_cutoff,
                                  coarse_floor);
    const Matches scored = Match(coarse,
                                 run.target_from_source,
                                 score_distance,
                                 /*overlap=*/1.0,
                                 false,
                                 options.num_threads);
    c.fitness = coarse.source.empty()
                    ? 0.0
                    : static_cast<double>(scored.source_index.size()) /
                          coarse.source.size();
    c.rmse_m = Rms(scored.distance_m);
    if (best < 0 || c.fitness > result->candidates[best].fitness + 1e-9 ||
        (std::abs(c.fitness - result->candidates[best].fitness) <= 1e-9 &&
         c.rmse_m < result->candidates[best].rmse_m)) {
      best = static_cast<int>(k);
      best_transform = run.target_from_source;
    }
  }
  result->candidates[best].chosen = true;
  result->init_name = result->candidates[best].name;
  // The fine run starts from where the chosen candidate's coarse run ended.
  result->init = best_transform;
}

// Step 3: the fine ICP iterations from result->init, and the closed-form
// estimate of their last correspondences. Fills result's iterations, stop,
// final cut-off and closed_form; false with result->message when the run
// failed (the returned run is then still filled).
bool RunFineIcp(const Clouds& clouds,
                const Cutoffs& cutoffs,
                const IcpOptions& options,
                RunResult* run,
                IcpResult* result) {
  *run = RunIterations(clouds,
                       result->init,
                       options,
                       options.max_iterations,
                       cutoffs.cutoff_m,
                       cutoffs.floor_m);
  result->iterations = run->iterations;
  result->stop = run->stop;
  result->stop_reason = run->stop_reason;
  result->final_max_distance_m = run->cutoff_m;
  if (!run->ok) {
    result->message = "ICP failed: " + run->stop_reason +
                      "; give --init closer to the answer or a larger "
                      "--max_distance";
    return false;
  }
  // Point-to-point matches are off along the surface by up to the point
  // spacing, an error that is neither noise nor independent between
  // neighbours: a Gauss-Newton covariance of the point-to-point residuals is
  // about 10 times too small (tests/problems/registration/icp_test.cc), so
  // that estimate gets none.
  result->closed_form = MakeEstimate(
      clouds,
      run->target_from_source,
      run->matches,
      options.metric,
      /*with_covariance=*/options.metric == IcpMetric::kPointToPlane);
  if (options.metric == IcpMetric::kPointToPoint) {
    result->closed_form.covariance_message =
        "point-to-point ICP: the matches' error along the surface (the point "
        "spacing) is not noise, so no honest covariance (the point-to-plane "
        "refinement has one)";
  }
  return true;
}

// Step 4: the robust refinement on the final correspondences, re-matched until
// they settle. Point-to-plane whatever the ICP metric: its residual is the
// one whose noise model holds (the distance across the surface), so its
// estimate is the efficient one and its covariance is honest. Fills result's
// refined, sigma, summary, per-point distances and inlier flags, and
// *matches with the final correspondences; false with result->message when
// too few correspondences remain or Ceres fails.
bool RefineOnCorrespondences(const Clouds& clouds,
                             const RunResult& run,
                             const IcpOptions& options,
                             Matches* matches,
                             IcpResult* result) {
  IcpOptions refine_options = options;
  refine_options.metric = IcpMetric::kPointToPlane;
  const IcpMetric refine_metric = IcpMetric::kPointToPlane;
  Rigid3 refined = run.target_from_source;
  *matches = run.matches;
  if (options.metric == IcpMetric::kPointToPoint) {
    // Point-to-point matches need not have a target normal.
    *matches = Match(clouds,
                     refined,
                     run.cutoff_m,
                     options.overlap,
                     /*need_normal=*/true,
                     options.num_threads);
  }
  if (matches->source_index.size() < kMinCorrespondences) {
    result->message = "too few matched target points have a normal";
    return false;
  }
  for (int round = 0; round < kMaxRefinementRounds; ++round) {
    const double sigma = MetricSigma(clouds, refined, *matches, refine_metric);
    if (!CeresSolve(clouds,
                    *matches,
                    refine_options,
                    sigma,
                    50,
                    &refined,
                    &result->summary)) {
      result->message =
          "the refinement failed: " + result->summary.BriefReport();
      return false;
    }
    Matches next = Match(clouds,
                         refined,
                         run.cutoff_m,
                         options.overlap,
                         /*need_normal=*/true,
                         options.num_threads);
    const int same = SameMatches(*matches, next);
    const size_t larger =
        std::max(matches->source_index.size(), next.source_index.size());
    *matches = std::move(next);
    if (matches->source_index.size() < kMinCorrespondences) {
      result->message = "the refinement lost its correspondences";
      return false;
    }
    if (larger - same <= kStableFraction * larger) break;
  }
  result->refined =
      MakeEstimate(clouds, refined, *matches, refine_metric, true);
  result->sigma_m = MetricSigma(clouds, refined, *matches, refine_metric);
  // Per source point in the (down-sampled) source's own order.
  result->distances_m.assign(clouds.source.size(), 0.0);
  for (size_t k = 0; k < clouds.source.size(); ++k)
    result->distances_m[clouds.source_order[k]] =
        matches->nearest_distance_m[k];
  result->is_inlier.assign(clouds.source.size(), false);
  for (const int k : matches->source_index)
    result->is_inlier[clouds.source_order[k]] = true;
  return true;
}

// Step 5: the checks that become warnings: unconstrained directions, no
// convergence, less overlap than --overlap says.
void AddWarnings(const Clouds& clouds,
                 const Matches& matches,
                 const IcpOptions& options,
                 IcpResult* result) {
  CheckConstraints(clouds, matches, options, result);
  if (result->stop == IcpStop::kMaxIterations) {
    result->warnings.push_back(
        "ICP did not converge in " + std::to_string(options.max_iterations) +
        " iterations (last change " +
        FormatSignificant(result->iterations.back().rotation_change_rad,
                          kMessageDigits) +
        " rad, " +
        FormatSignificant(result->iterations.back().translation_change_m,
                          kMessageDigits) +
        " m): raise --max_iterations or check --init");
  }
  if (result->refined.fitness < 0.5 * options.overlap) {
    result->warnings.push_back(
        "only " +
        std::to_string(
            static_cast<int>(std::round(100.0 * result->refined.fitness))) +
        " % of the source points have a target point within " +
        FormatSignificant(result->final_max_distance_m, kMessageDigits) +
        " m: the clouds overlap less than --overlap says, or the "
        "alignment is wrong");
  }
}

}  // namespace

IcpResult RegisterIcp(const PointCloud& source,
                      const PointCloud& target,
                      const IcpOptions& options) {
  IcpResult result;
  if (!CheckInputs(source, target, options, &result)) return result;
  const Clouds clouds = DownSample(source, target, options, &result);
  if (!CheckCloudsAsUsed(source, target, clouds.source, options, &result))
    return result;
  const Cutoffs cutoffs = ChooseCutoffs(clouds, options, result.voxel_size_m);
  ChooseInitialGuess(clouds, cutoffs, options, &result);
  RunResult run;
  if (!RunFineIcp(clouds, cutoffs, options, &run, &result)) {
    BlameCoarseVoxel(cutoffs.cutoff_m, &result);
    return result;
  }
  Matches matches;
  if (!RefineOnCorrespondences(clouds, run, options, &matches, &result))
    return result;
  AddWarnings(clouds, matches, options, &result);
  result.ok = true;
  return result;
}

}  // namespace calib::registration
