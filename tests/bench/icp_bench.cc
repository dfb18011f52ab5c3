// ICP timings (issue 6) on the synthetic structured clouds of
// icp_bench_clouds.h (10k, 100k, 1M points per cloud, 1 mm noise):
//   BM_KdTreeBuild:      KdTree3 over the target (the copy of the points
//                        included, as Open3D's and FLANN's builds copy too);
//   BM_NearestAll:       KdTree3::NearestAll of every source point (mapped by
//                        the truth) over 1 and 2 threads, wall time;
//   BM_CvFlannBuild, BM_CvFlannExact, BM_CvFlannChecks32: cv::flann::Index
//                        with KDTreeIndexParams(1) on float copies, searched
//                        exactly (FLANN_CHECKS_UNLIMITED: FLANN's exact
//                        single-tree search) and with cv::flann's default 32
//                        checks (approximate); one thread;
//   BM_VoxelDownsample:  VoxelDownsample of the target, 5 mm voxels;
//   BM_EstimateNormals:  KdTree3 + EstimateNormals (k = 12) of the target over
//                        1 and 2 threads, wall time (Open3D's EstimateNormals
//                        builds its tree too);
//   BM_IcpFixed:         RegisterIcp like-for-like with Open3D's
//                        RegistrationICP (icp_open3d_bench.cc): a fixed 5 cm
//                        cut-off, no trimming, no down-sampling, no robust
//                        loss, closed-form steps, target normals given
//                        (k = 12), one thread, and no convergence test
//                        (tolerances 0): 31 iterations (1M: 5) from the truth,
//                        then 1 from where those ended; the difference is the
//                        time per iteration (icp_bench_clouds.h);
//   BM_IcpConverge:      the same from the perturbed init with at most 30
//                        iterations and a relative RMSE tolerance of 1e-5
//                        (10k and 100k only: icp_bench_clouds.h);
//   BM_IcpDefaults:      RegisterIcp with the default options but the init
//                        and one thread (automatic voxel to ~50k points,
//                        shrinking cut-off, Cauchy loss, normals estimated),
//                        what calib_register does with --init.
// Metric argument: 0 point-to-point, 1 point-to-plane. RegisterIcp always ends
// with its Ceres refinement, covariance and constraint check, which Open3D does
// not do: they are in the set-up that the per-iteration difference removes,
// and in the to-convergence times.
//
// Run by scripts/bench icp (Release): it prints the tables, with the ratios to
// cv::flann and (when built) to Open3D from the same run.
#include "core/geometry/nearest_neighbors.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/rigid3.h"
#include "problems/registration/icp.h"
#include "tests/bench/icp_bench_clouds.h"

#include <Eigen/Core>
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace {

using icp_bench::BenchClouds;
using icp_bench::GetClouds;

// The target's k-d tree, made once per N.
const KdTree3& Tree(int num_points) {
  static std::map<int, std::unique_ptr<KdTree3>> cache;
  auto it = cache.find(num_points);
  if (it != cache.end()) return *it->second;
  auto tree =
      std::make_unique<KdTree3>(GetClouds(num_points).clouds.target.points);
  return *cache.emplace(num_points, std::move(tree)).first->second;
}

// The float copies cv::flann needs, and its index; made once per N.
struct FlannData {
  cv::Mat target;   // N x 3 CV_32F
  cv::Mat queries;  // N x 3 CV_32F
  std::unique_ptr<cv::flann::Index> index;
};

cv::Mat ToCvFloat(const std::vector<Eigen::Vector3d>& points) {
  cv::Mat mat(static_cast<int>(points.size()), 3, CV_32F);
  for (int i = 0; i < mat.rows; ++i) {
    float* row = mat.ptr<float>(i);
    for (int j = 0; j < 3; ++j) row[j] = static_cast<float>(points[i](j));
  }
  return mat;
}

const FlannData& Flann(int num_points) {
  static std::map<int, FlannData> cache;
  auto it = cache.find(num_points);
  if (it != cache.end()) return it->second;
  const BenchClouds& data = GetClouds(num_points);
  FlannData flann;
  flann.target = ToCvFloat(data.clouds.target.points);
  flann.queries = ToCvFloat(data.queries);
  flann.index = std::make_unique<cv::flann::Index>(
      flann.target, cv::flann::KDTreeIndexParams(1));
  return cache.emplace(num_points, std::move(flann)).first->second;
}

void BM_KdTreeBuild(benchmark::State& state) {
  const BenchClouds& data = GetClouds(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    KdTree3 tree(data.clouds.target.points);
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_NearestAll(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int num_threads = static_cast<int>(state.range(1));
  const BenchClouds& data = GetClouds(n);
  const KdTree3& tree = Tree(n);
  std::vector<int> indices;
  std::vector<double> squared_distances;
  for (auto _ : state) {
    tree.NearestAll(data.queries, num_threads, &indices, &squared_distances);
    benchmark::DoNotOptimize(indices.data());
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<int64_t>(data.queries.size()));
  double sum = 0.0;
  for (double d2 : squared_distances) sum += d2;
  state.counters["rms_distance_mm"] =
      1e3 * std::sqrt(sum / static_cast<double>(squared_distances.size()));
}

void BM_CvFlannBuild(benchmark::State& state) {
  const FlannData& flann = Flann(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    cv::flann::Index index(flann.target, cv::flann::KDTreeIndexParams(1));
    benchmark::DoNotOptimize(&index);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Our nearest neighbour of every query, for the agreement counter of the
// cv::flann searches; made once per N.
const std::vector<int>& OursNearest(int num_points) {
  static std::map<int, std::vector<int>> cache;
  auto it = cache.find(num_points);
  if (it != cache.end()) return it->second;
  std::vector<int> indices;
  std::vector<double> squared_distances;
  Tree(num_points)
      .NearestAll(
          GetClouds(num_points).queries, 0, &indices, &squared_distances);
  return cache.emplace(num_points, std::move(indices)).first->second;
}

// cv::flann's knnSearch of every query with `checks`; counter: the fraction of
// queries whose neighbour is as near as ours (the same point, or one at the
// same distance within 1 um, the float rounding of metre coordinates).
void RunCvFlannSearch(benchmark::State& state, int checks) {
  const int n = static_cast<int>(state.range(0));
  const FlannData& flann = Flann(n);
  cv::Mat indices, distances;
  const cv::flann::SearchParams params(checks);
  for (auto _ : state) {
    flann.index->knnSearch(flann.queries, indices, distances, 1, params);
    benchmark::DoNotOptimize(indices.data);
  }
  state.SetItemsProcessed(state.iterations() * flann.queries.rows);
  const BenchClouds& data = GetClouds(n);
  const std::vector<int>& ours = OursNearest(n);
  int same = 0;
  for (int i = 0; i < flann.queries.rows; ++i) {
    const int theirs = indices.at<int>(i, 0);
    if (theirs == ours[i]) {
      ++same;
      continue;
    }
    if (theirs < 0 || theirs >= n) continue;
    const Eigen::Vector3d& q = data.queries[i];
    const double d_theirs = (q - data.clouds.target.points[theirs]).norm();
    const double d_ours = (q - data.clouds.target.points[ours[i]]).norm();
    if (d_theirs <= d_ours + 1e-6) ++same;
  }
  state.counters["exact_fraction"] =
      static_cast<double>(same) / static_cast<double>(flann.queries.rows);
}

void BM_CvFlannExact(benchmark::State& state) {
  RunCvFlannSearch(state, cvflann::FLANN_CHECKS_UNLIMITED);
}

void BM_CvFlannChecks32(benchmark::State& state) {
  RunCvFlannSearch(state, 32);
}

void BM_VoxelDownsample(benchmark::State& state) {
  const BenchClouds& data = GetClouds(static_cast<int>(state.range(0)));
  PointCloud down;
  for (auto _ : state) {
    down = VoxelDownsample(data.clouds.target, icp_bench::kVoxelSizeM);
    benchmark::DoNotOptimize(down.points.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["output_points"] = down.size();
}

void BM_EstimateNormals(benchmark::State& state) {
  const int num_threads = static_cast<int>(state.range(1));
  const BenchClouds& data = GetClouds(static_cast<int>(state.range(0)));
  const std::vector<Eigen::Vector3d>& points = data.clouds.target.points;
  std::vector<Eigen::Vector3d> normals;
  for (auto _ : state) {
    const KdTree3 tree(points);
    normals =
        EstimateNormals(points, tree, icp_bench::kNormalNeighbors, num_threads);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  // The mean angle to the true normals (sign-blind), for the table.
  double sum_deg = 0.0;
  int count = 0;
  for (size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3d& truth = data.clouds.target_true_normals[i];
    if (normals[i].squaredNorm() == 0.0 || truth.squaredNorm() == 0.0) {
      continue;
    }
    const double c = std::min(1.0, std::abs(normals[i].dot(truth)));
    sum_deg += std::acos(c) * 180.0 / M_PI;
    ++count;
  }
  state.counters["mean_error_deg"] = count > 0 ? sum_deg / count : -1.0;
}

registration::IcpMetric Metric(int64_t arg) {
  return arg == icp_bench::kPointToPoint
             ? registration::IcpMetric::kPointToPoint
             : registration::IcpMetric::kPointToPlane;
}

// Counters of one result: iterations, the stop, the fit and the errors
// against the truth of the ICP iterations' estimate (closed_form) and of the
// refinement, and the closed form's transform (rotation vector, translation)
// for the comparison with Open3D's.
void SetIcpCounters(benchmark::State& state,
                    const BenchClouds& data,
                    const registration::IcpResult& result) {
  const Rigid3& truth = data.clouds.target_from_source;
  const Rigid3& estimate = result.closed_form.target_from_source;
  const auto [rotation_error, translation_error] =
      icp_bench::TransformDifference(estimate, truth);
  const auto [refined_rotation_error, refined_translation_error] =
      icp_bench::TransformDifference(result.refined.target_from_source, truth);
  state.counters["iterations"] = static_cast<double>(result.iterations.size());
  // Iterations that made a step: a run stopped by the RMSE test ends with an
  // iteration that only matched (Open3D counts steps).
  const bool last_without_step =
      result.stop == registration::IcpStop::kRelativeRmse ||
      result.stop == registration::IcpStop::kNoCorrespondences;
  state.counters["steps"] = static_cast<double>(result.iterations.size()) -
                            (last_without_step ? 1.0 : 0.0);
  // Nearest-neighbour passes: one per iteration, and one more after the last
  // step when the iterations ran to the maximum or stopped on the transform
  // change.
  state.counters["searches"] = static_cast<double>(result.iterations.size()) +
                               (last_without_step ? 0.0 : 1.0);
  state.counters["stop"] = static_cast<double>(result.stop);
  state.counters["fitness"] = result.closed_form.fitness;
  state.counters["rmse_mm"] = 1e3 * result.closed_form.inlier_rmse_m;
  state.counters["rotation_error_deg"] = rotation_error * 180.0 / M_PI;
  state.counters["translation_error_mm"] = 1e3 * translation_error;
  state.counters["refined_rmse_mm"] = 1e3 * result.refined.inlier_rmse_m;
  state.counters["refined_rotation_error_deg"] =
      refined_rotation_error * 180.0 / M_PI;
  state.counters["refined_translation_error_mm"] =
      1e3 * refined_translation_error;
  state.counters["refine_s"] = result.summary.total_time_in_seconds;
  state.counters["source_used"] = result.num_source_used;
  state.counters["target_used"] = result.num_target_used;
  state.counters["voxel_mm"] = 1e3 * result.voxel_size_m;
  const Eigen::Vector3d r = estimate.RotationVector();
  state.counters["rx"] = r.x();
  state.counters["ry"] = r.y();
  state.counters["rz"] = r.z();
  state.counters["tx"] = estimate.translation.x();
  state.counters["ty"] = estimate.translation.y();
  state.counters["tz"] = estimate.translation.z();
}

// Times RegisterIcp(source, target, options); returns the last result.
registration::IcpResult RunIcp(benchmark::State& state,
                               const PointCloud& target,
                               const registration::IcpOptions& options) {
  const BenchClouds& data = GetClouds(static_cast<int>(state.range(0)));
  registration::IcpResult result;
  std::string error;
  if (!options.Check(&error)) {
    state.SkipWithError(("IcpOptions: " + error).c_str());
    return result;
  }
  for (auto _ : state) {
    result = registration::RegisterIcp(data.clouds.source, target, options);
    benchmark::DoNotOptimize(result.ok);
  }
  if (!result.ok) {
    state.SkipWithError(("RegisterIcp: " + result.message).c_str());
    return result;
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  SetIcpCounters(state, data, result);
  return result;
}

// Ours' ICP estimate after ManyIterations(N) from the truth, per (N, metric):
// where its kFewIterations run starts (icp_bench_clouds.h says why). Stored by
// the ManyIterations(N) benchmark, which runs first (the same estimate every
// time: the runs are deterministic); computed here, untimed, when a filter
// left that benchmark out.
std::map<std::pair<int, int>, Rigid3>& ManyIterationsEstimates() {
  static std::map<std::pair<int, int>, Rigid3> cache;
  return cache;
}

const Rigid3& ManyIterationsEstimate(int num_points, int metric) {
  std::map<std::pair<int, int>, Rigid3>& cache = ManyIterationsEstimates();
  const std::pair<int, int> key(num_points, metric);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const BenchClouds& data = GetClouds(num_points);
  const registration::IcpResult result = registration::RegisterIcp(
      data.clouds.source,
      icp_bench::TargetWithOurNormals(num_points),
      icp_bench::LikeForLike(data.clouds.target_from_source,
                             metric,
                             icp_bench::ManyIterations(num_points),
                             0.0));
  return cache
      .emplace(key,
               result.ok ? result.closed_form.target_from_source
                         : data.clouds.target_from_source)
      .first->second;
}

void BM_IcpFixed(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int metric = static_cast<int>(state.range(1));
  const int iterations = static_cast<int>(state.range(2));
  if (iterations == icp_bench::ManyIterations(n)) {
    const registration::IcpResult result = RunIcp(
        state,
        icp_bench::TargetWithOurNormals(n),
        icp_bench::LikeForLike(
            GetClouds(n).clouds.target_from_source, metric, iterations, 0.0));
    if (result.ok) {
      ManyIterationsEstimates()[{n, metric}] =
          result.closed_form.target_from_source;
    }
    return;
  }
  RunIcp(state,
         icp_bench::TargetWithOurNormals(n),
         icp_bench::LikeForLike(
             ManyIterationsEstimate(n, metric), metric, iterations, 0.0));
}

void BM_IcpConverge(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  RunIcp(state,
         icp_bench::TargetWithOurNormals(n),
         icp_bench::LikeForLike(GetClouds(n).init,
                                static_cast<int>(state.range(1)),
                                icp_bench::kMaxIterations,
                                icp_bench::kRelativeRmseTolerance));
}

void BM_IcpDefaults(benchmark::State& state) {
  const BenchClouds& data = GetClouds(static_cast<int>(state.range(0)));
  registration::IcpOptions options;
  options.metric = Metric(state.range(1));
  options.init = data.init;
  options.num_threads = 1;
  RunIcp(state, data.clouds.target, options);
}

using icp_bench::kFewIterations;
using icp_bench::kLarge;
using icp_bench::kManyIterations;
using icp_bench::kMedium;
using icp_bench::kSmall;

// 10k and 100k repeat for at least 0.3-0.5 s; a 1M call takes seconds, so it
// runs once per repetition.
BENCHMARK(BM_KdTreeBuild)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NearestAll)
    ->ArgsProduct({{kSmall, kMedium, kLarge}, {1, 2}})
    ->MinTime(0.3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvFlannBuild)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvFlannExact)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvFlannChecks32)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EstimateNormals)
    ->ArgsProduct({{kSmall, kMedium, kLarge}, {1, 2}})
    ->MinTime(0.3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
// 1M: one call, one repetition (tens of seconds each).
BENCHMARK(BM_IcpFixed)
    ->ArgsProduct({{kSmall, kMedium},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane},
                   {kManyIterations, kFewIterations}})
    ->MinTime(0.5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IcpFixed)
    ->ArgsProduct({{kLarge},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane},
                   {icp_bench::kManyIterationsLarge, kFewIterations}})
    ->Iterations(1)
    ->Repetitions(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IcpConverge)
    ->ArgsProduct({{kSmall, kMedium},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane}})
    ->MinTime(0.5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IcpDefaults)
    ->ArgsProduct({{kSmall, kMedium, kLarge},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane}})
    ->MinTime(0.5)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  // Keep freed memory in the process (glibc), as registration_bench.cc does:
  // every RegisterIcp call allocates per-point vectors of up to 1M entries,
  // and without this each call page-faults them in again (icp_open3d_bench.cc
  // does the same, so both libraries see a warm heap).
  if (mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) != 1 ||
      mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) != 1) {
    std::fprintf(stderr,
                 "warning: mallopt failed; large-N times may include "
                 "page faults\n");
  }
  // cv::flann's search is single-threaded; keep OpenCV's pool out anyway.
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
