// Hand-eye timings on the same synthetic eye_in_hand stations (M = 10 ... 1000,
// camera poses with 0.1 deg / 1 mm noise per component, robot poses exact):
//   BM_Seed:     SelectMotionPairs + SolveAxxb(kParkMartin) + SolveYGivenX
//                (core/solvers/hand_eye.h), the closed form alone;
//   BM_Full:     calib::handeye::Calibrate with folds = 0 and
//                check_direction = false (the three closed forms, their
//                covariances, the robust Ceres stages, the refined covariance);
//   BM_Defaults: Calibrate with the default options (adds the direction check
//                and the 5-fold held-out errors);
//   BM_OpenCvPark: cv::calibrateHandEye(..., CALIB_HAND_EYE_PARK), the cv::Mat
//                inputs built once outside the timed loop.
//
// Run by scripts/bench (Release): it prints the table and checks that ours
// (BM_Full) is faster than OpenCV's Park at M = 200.
#include "core/solvers/hand_eye.h"
#include "core/synthetic/robot_motions.h"
#include "problems/handeye/handeye.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace {

constexpr uint64_t kSeed = 20261214;

// One data set per M, made once and shared by every benchmark.
struct BenchData {
  bool ok = false;
  std::string error;
  std::vector<Rigid3> base_from_gripper;
  std::vector<Rigid3> camera_from_target;
  std::vector<Rigid3> c;  // StationC of each camera pose (eye_in_hand: inverse)
  // OpenCV's inputs: R_gripper2base = base_from_gripper, R_target2cam =
  // camera_from_target, one fresh cv::Mat per station and quantity.
  std::vector<cv::Mat> r_gripper2base, t_gripper2base;
  std::vector<cv::Mat> r_target2cam, t_target2cam;
};

void AppendCv(const Rigid3& pose,
              std::vector<cv::Mat>* r,
              std::vector<cv::Mat>* t) {
  // Fresh matrices per station: cv::eigen2cv writes into the destination's
  // buffer, so reusing one cv::Mat would alias every station.
  const Eigen::Matrix3d rotation = pose.rotation.toRotationMatrix();
  const Eigen::Vector3d translation = pose.translation;
  cv::Mat r_mat, t_mat;
  cv::eigen2cv(rotation, r_mat);
  cv::eigen2cv(translation, t_mat);
  r->push_back(r_mat);
  t->push_back(t_mat);
}

const BenchData& Data(int num_stations) {
  static std::map<int, BenchData> cache;
  auto it = cache.find(num_stations);
  if (it != cache.end()) return it->second;
  std::mt19937_64 rng(kSeed + num_stations);
  RobotMotionOptions options;
  options.setup = HandEyeSetup::kEyeInHand;
  options.num_stations = num_stations;
  options.camera_rotation_sigma_deg = 0.1;
  options.camera_translation_sigma_m = 0.001;
  BenchData data;
  const std::optional<RobotMotions> motions =
      SynthesizeRobotMotions(options, &rng, &data.error);
  if (motions) {
    data.ok = true;
    data.base_from_gripper = motions->measured.base_from_gripper;
    data.camera_from_target = motions->measured.camera_from_target;
    for (int i = 0; i < num_stations; ++i) {
      data.c.push_back(
          StationC(HandEyeSetup::kEyeInHand, data.camera_from_target[i]));
      AppendCv(data.base_from_gripper[i],
               &data.r_gripper2base,
               &data.t_gripper2base);
      AppendCv(
          data.camera_from_target[i], &data.r_target2cam, &data.t_target2cam);
    }
  }
  return cache.emplace(num_stations, std::move(data)).first->second;
}

// The data of state.range(0), or nullptr after SkipWithError.
const BenchData* DataOrSkip(benchmark::State& state) {
  const BenchData& data = Data(static_cast<int>(state.range(0)));
  if (!data.ok) {
    state.SkipWithError(("SynthesizeRobotMotions: " + data.error).c_str());
    return nullptr;
  }
  return &data;
}

// The closed form alone: pairs, Park-Martin X, Y given X.
std::optional<std::pair<Rigid3, Rigid3>> Seed(const BenchData& data,
                                              const MotionPairOptions& options,
                                              int* num_pairs,
                                              std::string* why) {
  const std::vector<MotionPair> pairs =
      SelectMotionPairs(data.base_from_gripper, data.c, options, nullptr);
  if (num_pairs != nullptr) *num_pairs = static_cast<int>(pairs.size());
  const std::optional<Rigid3> x =
      SolveAxxb(AxxbMethod::kParkMartin, pairs, why);
  if (!x) return std::nullopt;
  return std::make_pair(*x, SolveYGivenX(data.base_from_gripper, data.c, *x));
}

void BM_Seed(benchmark::State& state) {
  const BenchData* data = DataOrSkip(state);
  if (data == nullptr) return;
  const MotionPairOptions options;
  int num_pairs = 0;
  std::string why;
  if (!Seed(*data, options, &num_pairs, &why)) {
    state.SkipWithError(("SolveAxxb: " + why).c_str());
    return;
  }
  for (auto _ : state) {
    auto xy = Seed(*data, options, nullptr, nullptr);
    benchmark::DoNotOptimize(xy);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs"] = num_pairs;
}

// Calibrate with `options`; counters from one untimed call: motion pairs,
// Ceres runs and iterations, their time, the closed forms' time.
void RunCalibrate(benchmark::State& state, const handeye::Options& options) {
  const BenchData* data = DataOrSkip(state);
  if (data == nullptr) return;
  const handeye::Result check = handeye::Calibrate(
      data->base_from_gripper, data->camera_from_target, options);
  if (!check.ok) {
    state.SkipWithError(("Calibrate: " + check.message).c_str());
    return;
  }
  for (auto _ : state) {
    handeye::Result result = handeye::Calibrate(
        data->base_from_gripper, data->camera_from_target, options);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  int iterations = 0;
  double ceres_s = 0.0;
  for (const ReportSolverRun& run : check.solver_runs) {
    iterations += run.iterations;
    ceres_s += run.time_s;
  }
  double seeds_s = 0.0;
  for (const handeye::Estimate& e : check.seeds) seeds_s += e.seconds;
  state.counters["pairs"] = check.diversity.num_pairs;
  state.counters["ceres_runs"] = static_cast<double>(check.solver_runs.size());
  state.counters["ceres_iterations"] = iterations;
  state.counters["ceres_s"] = ceres_s;
  state.counters["seeds_s"] = seeds_s;
  state.counters["refine_s"] = check.refined.seconds;
  state.counters["outliers"] = check.num_outliers;
}

void BM_Full(benchmark::State& state) {
  handeye::Options options;
  options.folds = 0;
  options.check_direction = false;
  RunCalibrate(state, options);
}

void BM_Defaults(benchmark::State& state) {
  RunCalibrate(state, handeye::Options());
}

void BM_OpenCvPark(benchmark::State& state) {
  const BenchData* data = DataOrSkip(state);
  if (data == nullptr) return;
  for (auto _ : state) {
    cv::Mat r, t;
    cv::calibrateHandEye(data->r_gripper2base,
                         data->t_gripper2base,
                         data->r_target2cam,
                         data->t_target2cam,
                         r,
                         t,
                         cv::CALIB_HAND_EYE_PARK);
    benchmark::DoNotOptimize(r.data);
    benchmark::DoNotOptimize(t.data);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Our benchmarks let the library pick the iteration count (they are at most
// a few hundred ms a call); OpenCV's Park forms all M (M - 1) / 2 pairs, so
// M = 1000 is timed once per repetition.
BENCHMARK(BM_Seed)->Arg(10)->Arg(50)->Arg(200)->Arg(1000)->MinTime(0.2)->Unit(
    benchmark::kMillisecond);
BENCHMARK(BM_Full)->Arg(10)->Arg(50)->Arg(200)->Arg(1000)->MinTime(0.2)->Unit(
    benchmark::kMillisecond);
BENCHMARK(BM_Defaults)
    ->Arg(10)
    ->Arg(50)
    ->Arg(200)
    ->Arg(1000)
    ->MinTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvPark)
    ->Arg(10)
    ->Arg(50)
    ->Arg(200)
    ->MinTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvPark)
    ->Arg(1000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  // OpenCV's own threads off: everything here runs on one thread (Ceres runs
  // with its default single thread too).
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
