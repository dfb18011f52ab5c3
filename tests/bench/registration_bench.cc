// Point registration timings: our closed form (calib::SeedTargetFromSource,
// Arun/Umeyama) vs Eigen::umeyama, and the robust Ceres refinement
// (calib::registration::Register), on the same synthetic pairs (1 mm noise,
// 10 % gross outliers) at N = 10 ... 1e6.
//
// Run by scripts/bench (Release): it prints the table and checks that the
// closed form stays within 1.5x of Eigen::umeyama at every N.
#include "core/geometry/point_pairs.h"
#include "core/solvers/umeyama.h"
#include "core/synthetic/point_pairs.h"
#include "problems/registration/registration.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <benchmark/benchmark.h>
#include <malloc.h>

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

constexpr uint64_t kSeed = 20261213;

// One data set per N, made once and shared by every benchmark, so all three
// time the same pairs: the default ground truth and source box, 1 mm noise, 10
// % outliers of 2-10 cm.
struct BenchData {
  PointPairs pairs;
  // The same points as 3xN matrices for Eigen::umeyama (converted outside the
  // timed loop).
  Eigen::Matrix3Xd source;
  Eigen::Matrix3Xd target;
};

const BenchData& Data(int num_pairs) {
  static std::map<int, BenchData> cache;
  auto it = cache.find(num_pairs);
  if (it != cache.end()) return it->second;
  std::mt19937_64 rng(kSeed + num_pairs);
  SyntheticPointPairsOptions options;
  options.num_pairs = num_pairs;
  BenchData data;
  data.pairs = SynthesizePointPairs(options, &rng);
  PointPairNoiseOptions noise;
  noise.noise_sigma_m = 0.001;
  noise.outlier_fraction = 0.1;
  SynthesizePointPairNoise(noise, &rng, &data.pairs, nullptr);
  data.source.resize(3, num_pairs);
  data.target.resize(3, num_pairs);
  for (int i = 0; i < num_pairs; ++i) {
    data.source.col(i) = data.pairs.source[i];
    data.target.col(i) = data.pairs.target[i];
  }
  return cache.emplace(num_pairs, std::move(data)).first->second;
}

void BM_ClosedForm(benchmark::State& state) {
  const BenchData& data = Data(static_cast<int>(state.range(0)));
  std::string why;
  if (!SeedTargetFromSource(
          data.pairs.source, data.pairs.target, false, nullptr, &why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  for (auto _ : state) {
    std::optional<Rigid3> target_from_source = SeedTargetFromSource(
        data.pairs.source, data.pairs.target, false, nullptr, nullptr);
    benchmark::DoNotOptimize(target_from_source);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_EigenUmeyama(benchmark::State& state) {
  const BenchData& data = Data(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Eigen::Matrix4d target_from_source =
        Eigen::umeyama(data.source, data.target, false);
    benchmark::DoNotOptimize(target_from_source);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_Refinement(benchmark::State& state) {
  const BenchData& data = Data(static_cast<int>(state.range(0)));
  registration::Options options;
  options.leave_one_out = false;
  const registration::Result check =
      registration::Register(data.pairs, options);
  if (!check.ok) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  for (auto _ : state) {
    registration::Result result = registration::Register(data.pairs, options);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["outliers"] = check.num_outliers;
  state.counters["iterations"] =
      static_cast<double>(check.summary.iterations.size());
}

BENCHMARK(BM_ClosedForm)
    ->Arg(10)
    ->Arg(1000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EigenUmeyama)
    ->Arg(10)
    ->Arg(1000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Refinement)
    ->Arg(10)
    ->Arg(1000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  // Keep freed memory in the process (glibc): Eigen::umeyama allocates two 3xN
  // temporaries per call, and with glibc's defaults large blocks are mmap'ed or
  // trimmed and page-faulted in again on every call. On this kind of virtual
  // machine a page fault costs ~10 us, which made Eigen::umeyama 10-20x slower
  // at N = 1e5 and 1e6, depending on the allocator's state (perf: a third of
  // the time in the kernel). With these settings every benchmark sees a warm
  // heap, the steady state of a long-running program. M_MMAP_THRESHOLD's
  // maximum is 32 MiB, above the 24 MB temporaries of N = 1e6.
  if (mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) != 1 ||
      mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) != 1) {
    std::fprintf(stderr,
                 "warning: mallopt failed; large-N times may include "
                 "page faults\n");
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
