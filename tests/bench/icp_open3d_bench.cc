// Open3D (Debian's libopen3d-dev 0.16) on the clouds of icp_bench_clouds.h,
// the counterparts of icp_bench.cc's benchmarks with the same names after
// "BM_O3d":
//   BM_O3dKdTreeBuild:       geometry::KDTreeFlann::SetGeometry (nanoflann
//                            inside; copies the points, as ours does);
//   BM_O3dSearch:            KDTreeFlann::SearchKNN(k = 1) of every query,
//                            split over 1 and 2 OpenMP threads the way
//                            Open3D's own ICP does (omp for over the points),
//                            wall time;
//   BM_O3dVoxelDownSample:   PointCloud::VoxelDownSample, 5 mm;
//   BM_O3dEstimateNormals:   PointCloud::EstimateNormals(KNN 12) over 1 and 2
//                            OpenMP threads (builds its own tree), wall time;
//   BM_O3dIcpFixed:          pipelines::registration::RegistrationICP with
//                            TransformationEstimationPointToPoint (no scaling)
//                            or PointToPlane (L2 loss), max_correspondence
//                            distance 5 cm, target normals by Open3D
//                            (k = 12), one OpenMP thread, and
//                            ICPConvergenceCriteria(0, 0, iterations): no early
//                            stop, 31 (1M: 5) and 1 iterations from the truth;
//   BM_O3dIcpConverge:       the same from the perturbed init with at most 30
//                            iterations, relative fitness 1e-6 (Open3D's
//                            default) and relative RMSE 1e-5 x the RMSE at the
//                            true transform (Open3D compares absolute changes:
//                            |rmse_prev - rmse| < relative_rmse; ours relative
//                            ones); 10k and 100k.
// The number of iterations Open3D ran is counted from its debug log ("ICP
// Iteration #"), which is captured, not printed, during the runs.
//
// Built only when CMake finds Open3D (tests/bench/CMakeLists.txt); run by
// scripts/bench icp, which prints the ratios to ours.
#include "core/geometry/rigid3.h"
#include "tests/bench/icp_bench_clouds.h"

#include <Eigen/Core>
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <omp.h>
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <open3d/utility/Logging.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace {

namespace o3d_geometry = open3d::geometry;
namespace o3d_registration = open3d::pipelines::registration;
using icp_bench::BenchClouds;
using icp_bench::GetClouds;

// Open3D's copies of the clouds; the target with Open3D's normals (k = 12);
// the target's tree; the RMSE at the true transform (for the convergence
// threshold). Made once per N.
struct O3dData {
  o3d_geometry::PointCloud source;
  o3d_geometry::PointCloud target;
  o3d_geometry::PointCloud target_with_normals;
  std::unique_ptr<o3d_geometry::KDTreeFlann> tree;
  double rmse_at_truth_m = 0.0;
};

const O3dData& Data(int num_points) {
  static std::map<int, O3dData> cache;
  auto it = cache.find(num_points);
  if (it != cache.end()) return it->second;
  const BenchClouds& data = GetClouds(num_points);
  O3dData o3d;
  o3d.source.points_ = data.clouds.source.points;
  o3d.target.points_ = data.clouds.target.points;
  o3d.target_with_normals = o3d.target;
  o3d.target_with_normals.EstimateNormals(
      o3d_geometry::KDTreeSearchParamKNN(icp_bench::kNormalNeighbors));
  o3d.rmse_at_truth_m = o3d_registration::EvaluateRegistration(
                            o3d.source,
                            o3d.target,
                            icp_bench::kMaxDistanceM,
                            data.clouds.target_from_source.ToMatrix4())
                            .inlier_rmse_;
  // The tree only after the data are in the map: Open3D 0.16's KDTreeFlann
  // copies the points but keeps searching the caller's buffer
  // (KDTreeFlann::SetRawData maps `data`, not its copy data_), so it must be
  // built over a cloud that stays where it is. (PointCloud has no move
  // constructor: emplacing a local "moves" it by copy and the local's buffer
  // is freed; a tree built over it found wrong neighbours 15-300 mm away once
  // that memory was reused.)
  O3dData& stored = cache.emplace(num_points, std::move(o3d)).first->second;
  stored.tree = std::make_unique<o3d_geometry::KDTreeFlann>(stored.target);
  return stored;
}

void BM_O3dKdTreeBuild(benchmark::State& state) {
  const O3dData& o3d = Data(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    o3d_geometry::KDTreeFlann tree;
    tree.SetGeometry(o3d.target);
    benchmark::DoNotOptimize(&tree);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_O3dSearch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int num_threads = static_cast<int>(state.range(1));
  const BenchClouds& data = GetClouds(n);
  const o3d_geometry::KDTreeFlann& tree = *Data(n).tree;
  const int num_queries = static_cast<int>(data.queries.size());
  std::vector<int> nearest(num_queries);
  std::vector<double> squared_distances(num_queries);
  for (auto _ : state) {
#pragma omp parallel num_threads(num_threads)
    {
      std::vector<int> indices(1);
      std::vector<double> distances(1);
#pragma omp for schedule(static)
      for (int i = 0; i < num_queries; ++i) {
        tree.SearchKNN(data.queries[i], 1, indices, distances);
        nearest[i] = indices[0];
        squared_distances[i] = distances[0];
      }
    }
    benchmark::DoNotOptimize(nearest.data());
  }
  state.SetItemsProcessed(state.iterations() * num_queries);
  double sum = 0.0;
  for (double d2 : squared_distances) sum += d2;
  state.counters["rms_distance_mm"] = 1e3 * std::sqrt(sum / num_queries);
}

void BM_O3dVoxelDownSample(benchmark::State& state) {
  const O3dData& o3d = Data(static_cast<int>(state.range(0)));
  std::shared_ptr<o3d_geometry::PointCloud> down;
  for (auto _ : state) {
    down = o3d.target.VoxelDownSample(icp_bench::kVoxelSizeM);
    benchmark::DoNotOptimize(down->points_.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["output_points"] = static_cast<double>(down->points_.size());
}

void BM_O3dEstimateNormals(benchmark::State& state) {
  const int num_threads = static_cast<int>(state.range(1));
  const BenchClouds& data = GetClouds(static_cast<int>(state.range(0)));
  o3d_geometry::PointCloud cloud =
      Data(static_cast<int>(state.range(0))).target;
  omp_set_num_threads(num_threads);
  for (auto _ : state) {
    // Without normals, as each call starts (with normals, Open3D would also
    // orient the new ones along the old).
    cloud.normals_.clear();
    cloud.EstimateNormals(
        o3d_geometry::KDTreeSearchParamKNN(icp_bench::kNormalNeighbors));
    benchmark::DoNotOptimize(cloud.normals_.data());
  }
  omp_set_num_threads(1);
  state.SetItemsProcessed(state.iterations() * state.range(0));
  double sum_deg = 0.0;
  int count = 0;
  for (size_t i = 0; i < cloud.normals_.size(); ++i) {
    const Eigen::Vector3d& truth = data.clouds.target_true_normals[i];
    if (cloud.normals_[i].squaredNorm() == 0.0 || truth.squaredNorm() == 0.0) {
      continue;
    }
    const double c = std::min(1.0, std::abs(cloud.normals_[i].dot(truth)));
    sum_deg += std::acos(c) * 180.0 / M_PI;
    ++count;
  }
  state.counters["mean_error_deg"] = count > 0 ? sum_deg / count : -1.0;
}

// Counts Open3D's "ICP Iteration #" debug lines while alive (and swallows
// every other log line, so nothing is printed during the timing).
class IterationCounter {
 public:
  IterationCounter() {
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Debug);
    open3d::utility::Logger::GetInstance().SetPrintFunction(
        [this](const std::string& line) {
          if (line.find("ICP Iteration #") != std::string::npos) ++count_;
        });
  }
  ~IterationCounter() {
    open3d::utility::Logger::GetInstance().ResetPrintFunction();
    open3d::utility::SetVerbosityLevel(
        open3d::utility::VerbosityLevel::Warning);
  }
  void Reset() { count_ = 0; }
  int count() const { return count_; }

 private:
  int count_ = 0;
};

void RunIcp(benchmark::State& state,
            const Rigid3& start,
            int max_iterations,
            double relative_fitness,
            double relative_rmse) {
  const int n = static_cast<int>(state.range(0));
  const BenchClouds& data = GetClouds(n);
  const O3dData& o3d = Data(n);
  const Eigen::Matrix4d init = start.ToMatrix4();
  const o3d_registration::TransformationEstimationPointToPoint point_to_point(
      false);
  const o3d_registration::TransformationEstimationPointToPlane point_to_plane;
  const o3d_registration::TransformationEstimation& estimation =
      state.range(1) == icp_bench::kPointToPoint
          ? static_cast<const o3d_registration::TransformationEstimation&>(
                point_to_point)
          : point_to_plane;
  const o3d_registration::ICPConvergenceCriteria criteria(
      relative_fitness, relative_rmse, max_iterations);
  omp_set_num_threads(1);
  o3d_registration::RegistrationResult result;
  int iterations = 0;
  {
    IterationCounter counter;
    for (auto _ : state) {
      counter.Reset();
      result = o3d_registration::RegistrationICP(o3d.source,
                                                 o3d.target_with_normals,
                                                 icp_bench::kMaxDistanceM,
                                                 init,
                                                 estimation,
                                                 criteria);
      benchmark::DoNotOptimize(result.fitness_);
    }
    iterations = counter.count();
  }
  Rigid3 estimate;
  if (!Rigid3FromMatrix4(result.transformation_, &estimate)) {
    state.SkipWithError("RegistrationICP: the result is not a rigid transform");
    return;
  }
  state.SetItemsProcessed(state.iterations() * n);
  const auto [rotation_error, translation_error] =
      icp_bench::TransformDifference(estimate, data.clouds.target_from_source);
  state.counters["iterations"] = iterations;
  state.counters["steps"] = iterations;
  state.counters["searches"] = iterations + 1;  // one before the first step
  state.counters["fitness"] = result.fitness_;
  state.counters["rmse_mm"] = 1e3 * result.inlier_rmse_;
  state.counters["rmse_at_truth_mm"] = 1e3 * o3d.rmse_at_truth_m;
  state.counters["rotation_error_deg"] = rotation_error * 180.0 / M_PI;
  state.counters["translation_error_mm"] = 1e3 * translation_error;
  const Eigen::Vector3d r = estimate.RotationVector();
  state.counters["rx"] = r.x();
  state.counters["ry"] = r.y();
  state.counters["rz"] = r.z();
  state.counters["tx"] = estimate.translation.x();
  state.counters["ty"] = estimate.translation.y();
  state.counters["tz"] = estimate.translation.z();
}

void BM_O3dIcpFixed(benchmark::State& state) {
  // Differences are never < 0: no early stop.
  RunIcp(state,
         GetClouds(static_cast<int>(state.range(0))).clouds.target_from_source,
         static_cast<int>(state.range(2)),
         0.0,
         0.0);
}

void BM_O3dIcpConverge(benchmark::State& state) {
  const O3dData& o3d = Data(static_cast<int>(state.range(0)));
  RunIcp(state,
         GetClouds(static_cast<int>(state.range(0))).init,
         icp_bench::kMaxIterations,
         1e-6,
         icp_bench::kRelativeRmseTolerance * o3d.rmse_at_truth_m);
}

using icp_bench::kFewIterations;
using icp_bench::kLarge;
using icp_bench::kManyIterations;
using icp_bench::kMedium;
using icp_bench::kSmall;

// The same repetition settings as icp_bench.cc.
BENCHMARK(BM_O3dKdTreeBuild)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_O3dSearch)
    ->ArgsProduct({{kSmall, kMedium, kLarge}, {1, 2}})
    ->MinTime(0.3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_O3dVoxelDownSample)
    ->Arg(kSmall)
    ->Arg(kMedium)
    ->Arg(kLarge)
    ->MinTime(0.3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_O3dEstimateNormals)
    ->ArgsProduct({{kSmall, kMedium, kLarge}, {1, 2}})
    ->MinTime(0.3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_O3dIcpFixed)
    ->ArgsProduct({{kSmall, kMedium},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane},
                   {kManyIterations, kFewIterations}})
    ->MinTime(0.5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_O3dIcpFixed)
    ->ArgsProduct({{kLarge},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane},
                   {icp_bench::kManyIterationsLarge, kFewIterations}})
    ->Iterations(1)
    ->Repetitions(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_O3dIcpConverge)
    ->ArgsProduct({{kSmall, kMedium},
                   {icp_bench::kPointToPoint, icp_bench::kPointToPlane}})
    ->MinTime(0.5)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  // The heap settings of icp_bench.cc, so both programs see a warm heap.
  if (mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) != 1 ||
      mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) != 1) {
    std::fprintf(stderr,
                 "warning: mallopt failed; large-N times may include "
                 "page faults\n");
  }
  // One OpenMP thread unless a benchmark asks for two.
  omp_set_num_threads(1);
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Warning);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
