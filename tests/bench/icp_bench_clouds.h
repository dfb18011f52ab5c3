#pragma once

// The clouds and the settings shared by the two ICP benchmark programs
// (icp_bench.cc: ours and cv::flann; icp_open3d_bench.cc: Open3D), so that
// both time the same points with the same options: a different program cannot
// drift to other clouds or another cut-off. scripts/bench icp prints their
// ratios.
#include "core/geometry/nearest_neighbors.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/rigid3.h"
#include "core/optim/loss.h"
#include "core/synthetic/clouds.h"
#include "problems/registration/icp.h"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace calib::icp_bench {

constexpr uint64_t kSeed = 20261215;

// Cloud sizes: points of each cloud (overlap 1, so every sample survives).
constexpr int kSmall = 10000;
constexpr int kMedium = 100000;
constexpr int kLarge = 1000000;

// Neighbours of the normal estimation (ours and Open3D's KNN search).
constexpr int kNormalNeighbors = 12;
// The fixed correspondence cut-off of the like-for-like runs (m): the initial
// guess moves no point of the 1 m x 0.6 m shape (centred on the origin) by
// more than ~3.6 cm (2 deg at 0.6 m, then 15 mm), so every true neighbour is
// inside it from the first iteration.
constexpr double kMaxDistanceM = 0.05;
// Per-iteration time = (t(many) - t(few)) / (their difference in
// nearest-neighbour passes). Open3D: both runs from the truth (its set-up, the
// tree, does not depend on the state). Ours ends with a Ceres refinement,
// re-matched for 1 to 5 rounds, whose cost depends on where the iterations
// stopped: its `few` run starts where its `many` run ended, so that both
// refinements start from nearly the same state, and `many` is large where a
// refinement costs many iterations (at 10k and 100k one round more or less is
// worth 5-20 iterations: with 5 iterations instead of 31 the difference was
// sometimes negative).
constexpr int kFewIterations = 1;
constexpr int kManyIterations = 31;      // 10k and 100k
constexpr int kManyIterationsLarge = 5;  // 1M: each iteration takes seconds
inline int ManyIterations(int num_points) {
  return num_points >= kLarge ? kManyIterationsLarge : kManyIterations;
}
// The to-convergence runs (from `init`; 10k and 100k: at 1M neither library
// converged within 30 iterations, which took 1.5-2 min per call): at most this
// many iterations (Open3D's default), stop at a relative RMSE change of
// kRelativeRmseTolerance (Open3D's criterion is an absolute change:
// kRelativeRmseTolerance times the RMSE at the true transform). Not 1e-6, our
// default: at 1e-6 point-to-plane falls, in both libraries, into a 2-cycle
// (one correspondence flipping between two target points changes the RMSE by
// 1.8e-6 of itself on the 10k clouds) and runs to the maximum.
constexpr int kMaxIterations = 30;
constexpr double kRelativeRmseTolerance = 1e-5;
// The voxel of the down-sampling benchmark (m).
constexpr double kVoxelSizeM = 0.005;

// Metric argument of the ICP benchmarks.
constexpr int kPointToPoint = 0;
constexpr int kPointToPlane = 1;

struct BenchClouds {
  // kStructured shape, N points per cloud, full overlap, 1 mm noise per
  // coordinate, no outliers (Open3D's ICP has no trimming nor robust loss in
  // the like-for-like runs), the default 20 deg / 11 cm truth.
  SyntheticClouds clouds;
  // The initial guess of every ICP run: the truth moved by 2 deg about
  // (1, -1, 2)/|.| and (12, -8, 5) mm.
  Rigid3 init;
  // The source points mapped by the truth: the queries of the search
  // benchmarks, each within the noise of the target surface, as in an ICP
  // iteration near convergence.
  std::vector<Eigen::Vector3d> queries;
};

inline const BenchClouds& GetClouds(int num_points) {
  static std::map<int, BenchClouds> cache;
  auto it = cache.find(num_points);
  if (it != cache.end()) return it->second;
  std::mt19937_64 rng(kSeed + static_cast<uint64_t>(num_points));
  SyntheticCloudsOptions options;
  options.shape = CloudShape::kStructured;
  options.num_points = num_points;
  options.overlap = 1.0;
  options.noise_m = 0.001;
  options.outlier_fraction = 0.0;
  BenchClouds data;
  data.clouds = MakeSyntheticClouds(options, &rng);
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -1.0, 2.0).normalized();
  const Rigid3 perturbation(
      QuaternionFromRotationVector(axis * (2.0 * M_PI / 180.0)),
      Eigen::Vector3d(0.012, -0.008, 0.005));
  data.init = perturbation * data.clouds.target_from_source;
  data.queries.reserve(data.clouds.source.points.size());
  for (const Eigen::Vector3d& p_in_source : data.clouds.source.points) {
    data.queries.push_back(data.clouds.target_from_source * p_in_source);
  }
  return cache.emplace(num_points, std::move(data)).first->second;
}

// Rotation (rad) and translation (m) between two estimates of
// target_from_source.
inline std::pair<double, double> TransformDifference(const Rigid3& a,
                                                     const Rigid3& b) {
  const Rigid3 delta = a * b.Inverse();
  return {delta.RotationVector().norm(),
          (a.translation - b.translation).norm()};
}

// The target with our normals (k = 12; the same whatever the thread count),
// the input of every like-for-like RegisterIcp run; made once per N.
inline const PointCloud& TargetWithOurNormals(int num_points) {
  static std::map<int, PointCloud> cache;
  auto it = cache.find(num_points);
  if (it != cache.end()) return it->second;
  PointCloud target = GetClouds(num_points).clouds.target;
  const KdTree3 tree(target.points);
  target.normals = EstimateNormals(target.points, tree, kNormalNeighbors, 0);
  return cache.emplace(num_points, std::move(target)).first->second;
}

// RegisterIcp's options of the like-for-like runs: a fixed cut-off, no
// trimming, no down-sampling, no robust loss, closed-form steps, one thread,
// only the relative RMSE test (0: only an exactly repeated RMSE stops it).
inline registration::IcpOptions LikeForLike(const Rigid3& init,
                                            int metric,
                                            int max_iterations,
                                            double relative_rmse_tolerance) {
  registration::IcpOptions options;
  options.metric = metric == kPointToPoint
                       ? registration::IcpMetric::kPointToPoint
                       : registration::IcpMetric::kPointToPlane;
  options.step = registration::IcpStep::kClosedForm;
  options.init = init;
  options.max_iterations = max_iterations;
  options.max_distance_m = kMaxDistanceM;
  options.final_max_distance_m = kMaxDistanceM;
  options.shrink_sigmas = 0.0;  // a fixed cut-off
  options.overlap = 1.0;
  options.voxel_size_m = -1.0;  // never down-sample
  options.normal_neighbors = kNormalNeighbors;
  options.num_threads = 1;
  options.relative_rmse_tolerance = relative_rmse_tolerance;
  options.rotation_tolerance_rad = 0.0;
  options.translation_tolerance_m = 0.0;
  options.loss = LossType::kNone;
  return options;
}

}  // namespace calib::icp_bench
