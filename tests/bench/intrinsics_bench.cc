// Camera intrinsics timings (issue 3 "Speed"):
//   - calibration from corners: calib::intrinsics::Calibrate (default options:
//     Cauchy loss, outlier rejection, least squares on the inliers; and with
//     loss = kNone, one least-squares stage) next to cv::calibrateCamera
//     (flags 0, its default criteria) on the same corners, at N = 10 ... 1000
//     views of a 9x6 board (0.025 m squares) seen by a 640x480 radtan5 camera
//     with 0.5 px corner noise. OpenCV only up to N = 100 (minutes at 300);
//   - chessboard detection (calib::DetectChessboard) over the OpenCV sample
//     images left01..left14.jpg, one worker thread vs two.
//
// Run by scripts/bench (Release): it prints the tables, the ratio
// OpenCV / calib and calib's growth of the time per view from 100 to 1000
// views. Every time is wall-clock (UseRealTime); cv::setNumThreads(1) in main
// so that OpenCV's own parallel_for_ does not change the comparison.
#include "core/camera/camera_model.h"
#include "core/detect/chessboard.h"
#include "core/solvers/homography.h"
#include "core/solvers/zhang.h"
#include "core/synthetic/board_images.h"
#include "problems/intrinsics/intrinsics.h"

#include <Eigen/Core>
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace calib {
namespace {

constexpr uint64_t kSeed = 20261214;
constexpr double kNoisePx = 0.5;
const Eigen::Vector2i kImageSize(640, 480);
// fx, fy, cx, cy, k1, k2, p1, p2, k3: a laptop-like camera with barrel
// distortion.
const std::vector<double> kTruth = {
    520.0, 518.0, 322.0, 241.0, -0.25, 0.08, 0.001, -0.0005, 0.0};
const char* kSampleDir = "/usr/share/doc/opencv-doc/examples/data";

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// One set of corners per N, made once and shared by every benchmark, so calib
// and OpenCV time the same corners: the board waved in front of the camera by
// RandomBoardPoses, every corner projected and given N(0, 0.5^2) noise per
// axis. OpenCV gets the same pixels as floats.
struct CornerData {
  intrinsics::Board board{9, 6, 0.025};
  std::vector<intrinsics::View> views;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  // Why the data could not be made; empty when it was.
  std::string error;
};

const CornerData& Data(int num_views) {
  static std::map<int, CornerData> cache;
  auto it = cache.find(num_views);
  if (it != cache.end()) return it->second;
  CornerData data;
  std::mt19937_64 rng(kSeed + num_views);
  BoardGeometry geometry;
  geometry.cols = data.board.cols;
  geometry.rows = data.board.rows;
  geometry.square_size_m = data.board.square_m;
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = num_views;
  const auto poses = RandomBoardPoses(CameraModelType::kRadtan5,
                                      kTruth,
                                      kImageSize,
                                      geometry,
                                      pose_options,
                                      &rng);
  if (!poses) {
    data.error = "RandomBoardPoses failed";
    return cache.emplace(num_views, std::move(data)).first->second;
  }
  const std::vector<Eigen::Vector3d> points = BoardCornerPoints(geometry);
  std::vector<cv::Point3f> object;
  for (const Eigen::Vector3d& p : points) {
    object.emplace_back(static_cast<float>(p.x()),
                        static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
  }
  std::normal_distribution<double> noise(0.0, kNoisePx);
  for (size_t v = 0; v < poses->size(); ++v) {
    std::vector<Eigen::Vector2d> pixels;
    if (!ProjectBoardCorners(CameraModelType::kRadtan5,
                             kTruth,
                             geometry,
                             (*poses)[v],
                             &pixels)) {
      data.error = "ProjectBoardCorners failed";
      break;
    }
    intrinsics::View view;
    view.name = "view" + std::to_string(v);
    std::vector<cv::Point2f> image;
    for (size_t id = 0; id < pixels.size(); ++id) {
      // Rounded to float first, so both calibrations see the same numbers.
      const float u = static_cast<float>(pixels[id].x() + noise(rng));
      const float w = static_cast<float>(pixels[id].y() + noise(rng));
      view.ids.push_back(static_cast<int>(id));
      view.pixels.emplace_back(u, w);
      image.emplace_back(u, w);
    }
    data.views.push_back(std::move(view));
    data.object_points.push_back(object);
    data.image_points.push_back(std::move(image));
  }
  return cache.emplace(num_views, std::move(data)).first->second;
}

// calib's Calibrate with the given loss. Besides the time, the counters say
// where it goes (seconds per call, from the last iteration): seed_s (Zhang's
// closed form, timed by a separate SeedIntrinsics call on the same corners),
// ceres_s (the sum of every stage's Solver::Summary::total_time_in_seconds),
// maps_s (ComputeImageMaps, timed separately), linearity_s (the per-view
// LinearityError calls, timed separately) and other_s = total - seed - ceres -
// maps - linearity: building and freeing the Ceres problems, the residual
// passes between stages, the Schur covariance, the result vectors. Also
// seed_alternations (rounds of Zhang's alternation, at most 50) and
// homographies_s (one EstimateHomography per view: each round redoes them).
void RunCalibrate(benchmark::State& state, LossType loss) {
  const CornerData& data = Data(static_cast<int>(state.range(0)));
  if (!data.error.empty()) {
    state.SkipWithError(data.error.c_str());
    return;
  }
  intrinsics::Options options;
  options.loss = loss;
  intrinsics::Result result;
  double total_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    result = intrinsics::Calibrate(data.board, data.views, kImageSize, options);
    total_s = Seconds(start);
    benchmark::DoNotOptimize(result);
  }
  if (!result.ok) {
    state.SkipWithError(result.message.c_str());
    return;
  }
  // The seed as Calibrate runs it: Zhang on at most kMaxSeedViews views,
  // evenly spaced (the per-view closed-form poses of the others are in
  // "other").
  std::vector<std::vector<Eigen::Vector2d>> points, pixels;
  const int n = static_cast<int>(data.views.size());
  for (int k = 0; k < std::min(n, intrinsics::kMaxSeedViews); ++k) {
    const int v =
        n <= intrinsics::kMaxSeedViews
            ? k
            : static_cast<int>(int64_t{k} * n / intrinsics::kMaxSeedViews);
    const intrinsics::View& view = data.views[v];
    std::vector<Eigen::Vector2d> p;
    for (int id : view.ids) p.push_back(data.board.Point(id));
    points.push_back(std::move(p));
    pixels.push_back(view.pixels);
  }
  auto start = std::chrono::steady_clock::now();
  const std::optional<IntrinsicsSeed> seed =
      SeedIntrinsics(points, pixels, kImageSize, nullptr);
  const double seed_s = Seconds(start);
  // One homography per view, as Calibrate's check of the views computes them
  // (and each round of the seed's alternation, on its views).
  start = std::chrono::steady_clock::now();
  for (const intrinsics::View& view : data.views) {
    std::vector<Eigen::Vector2d> p;
    for (int id : view.ids) p.push_back(data.board.Point(id));
    benchmark::DoNotOptimize(EstimateHomography(p, view.pixels, nullptr));
  }
  const double homographies_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(
      intrinsics::ComputeImageMaps(result.model,
                                   result.refined.params,
                                   result.refined.covariance,
                                   kImageSize,
                                   options.map_columns));
  const double maps_s = Seconds(start);
  // The per-view linearity metrics, as Calibrate computes them (all corners,
  // then the inliers).
  start = std::chrono::steady_clock::now();
  for (const intrinsics::View& view : data.views) {
    benchmark::DoNotOptimize(intrinsics::LinearityError(
        result.model, result.refined.params, data.board, view, {}));
    benchmark::DoNotOptimize(intrinsics::LinearityError(
        result.model,
        result.refined.params,
        data.board,
        view,
        std::vector<bool>(view.pixels.size(), true)));
  }
  const double linearity_s = Seconds(start);
  double ceres_s = 0.0;
  int ceres_iterations = 0;
  for (const ceres::Solver::Summary& summary : result.summaries) {
    ceres_s += summary.total_time_in_seconds;
    ceres_iterations += static_cast<int>(summary.iterations.size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["seed_s"] = seed_s;
  state.counters["seed_alternations"] = seed ? seed->alternations : -1;
  state.counters["homographies_s"] = homographies_s;
  state.counters["ceres_s"] = ceres_s;
  state.counters["maps_s"] = maps_s;
  state.counters["linearity_s"] = linearity_s;
  state.counters["other_s"] = total_s - seed_s - ceres_s - maps_s - linearity_s;
  state.counters["stages"] = static_cast<double>(result.summaries.size());
  state.counters["ceres_iterations"] = ceres_iterations;
  state.counters["rms_px"] = result.refined.rms_error_px;
  state.counters["fx_error_px"] = result.refined.params[0] - kTruth[0];
  state.counters["outliers"] = result.num_outliers;
}

void BM_Calib(benchmark::State& state) {
  RunCalibrate(state, LossType::kCauchy);
}

void BM_CalibLossNone(benchmark::State& state) {
  RunCalibrate(state, LossType::kNone);
}

void BM_OpenCV(benchmark::State& state) {
  const CornerData& data = Data(static_cast<int>(state.range(0)));
  if (!data.error.empty()) {
    state.SkipWithError(data.error.c_str());
    return;
  }
  cv::Mat camera_matrix, dist_coeffs;
  double rms = 0.0;
  for (auto _ : state) {
    std::vector<cv::Mat> rvecs, tvecs;
    rms = cv::calibrateCamera(data.object_points,
                              data.image_points,
                              cv::Size(kImageSize.x(), kImageSize.y()),
                              camera_matrix,
                              dist_coeffs,
                              rvecs,
                              tvecs,
                              0);
    benchmark::DoNotOptimize(rms);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["rms_px"] = rms;
  state.counters["fx_error_px"] = camera_matrix.at<double>(0, 0) - kTruth[0];
}

// Calibration: 3 iterations per repetition up to N = 100, 1 above (seconds
// per call there).
void CalibSizes(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_Calib)->Apply(CalibSizes)->Arg(10)->Iterations(3);
BENCHMARK(BM_Calib)->Apply(CalibSizes)->Arg(30)->Iterations(3);
BENCHMARK(BM_Calib)->Apply(CalibSizes)->Arg(100)->Iterations(3);
BENCHMARK(BM_Calib)->Apply(CalibSizes)->Arg(300)->Iterations(1);
BENCHMARK(BM_Calib)->Apply(CalibSizes)->Arg(1000)->Iterations(1);
BENCHMARK(BM_CalibLossNone)->Apply(CalibSizes)->Arg(10)->Iterations(3);
BENCHMARK(BM_CalibLossNone)->Apply(CalibSizes)->Arg(30)->Iterations(3);
BENCHMARK(BM_CalibLossNone)->Apply(CalibSizes)->Arg(100)->Iterations(3);
BENCHMARK(BM_CalibLossNone)->Apply(CalibSizes)->Arg(300)->Iterations(1);
BENCHMARK(BM_CalibLossNone)->Apply(CalibSizes)->Arg(1000)->Iterations(1);
// OpenCV needs minutes above 100 views: not run there.
BENCHMARK(BM_OpenCV)->Apply(CalibSizes)->Arg(10)->Iterations(3);
BENCHMARK(BM_OpenCV)->Apply(CalibSizes)->Arg(30)->Iterations(1);
BENCHMARK(BM_OpenCV)->Apply(CalibSizes)->Arg(100)->Iterations(1);

// ---- Detection -------------------------------------------------------------

// The 9x6 sample images left01.jpg ... left14.jpg (not left.jpg, another
// picture), as loaded 8-bit grey images; empty when the directory is absent.
const std::vector<cv::Mat>& SampleImages() {
  static const std::vector<cv::Mat> images = [] {
    std::vector<std::string> paths;
    std::error_code error;
    const std::regex name("left[0-9]+\\.jpg");
    for (const auto& entry :
         std::filesystem::directory_iterator(kSampleDir, error)) {
      if (std::regex_match(entry.path().filename().string(), name)) {
        paths.push_back(entry.path().string());
      }
    }
    std::sort(paths.begin(), paths.end());
    std::vector<cv::Mat> out;
    for (const std::string& path : paths) {
      cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
      if (!image.empty()) out.push_back(image);
    }
    return out;
  }();
  return images;
}

// One iteration detects every sample image once; state.range(0) worker
// std::threads take the next image from a shared counter (a pool over the
// images; cv::setNumThreads(1) keeps OpenCV itself on the calling thread).
void BM_DetectChessboard(benchmark::State& state) {
  const std::vector<cv::Mat>& images = SampleImages();
  if (images.empty()) {
    const std::string message = std::string("no left<NN>.jpg in ") +
                                kSampleDir + " (apt-get install opencv-doc)";
    state.SkipWithError(message.c_str());
    return;
  }
  const int num_threads = static_cast<int>(state.range(0));
  ChessboardOptions options;
  options.cols = 9;
  options.rows = 6;
  std::vector<char> found(images.size(), 0);
  for (auto _ : state) {
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t i = next++; i < images.size(); i = next++) {
        found[i] = DetectChessboard(images[i], options).found;
      }
    };
    std::vector<std::thread> workers;
    for (int t = 1; t < num_threads; ++t) workers.emplace_back(work);
    work();
    for (std::thread& worker : workers) worker.join();
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<int64_t>(images.size()));
  state.counters["images"] = static_cast<double>(images.size());
  state.counters["found"] =
      static_cast<double>(std::count(found.begin(), found.end(), 1));
}

BENCHMARK(BM_DetectChessboard)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  // OpenCV's own threading (cv::parallel_for_ inside calibrateCamera and the
  // detectors) off: calib and OpenCV run single-threaded, and the detection
  // benchmark's 1 vs 2 threads are its own workers only.
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
