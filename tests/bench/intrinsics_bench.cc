// Camera intrinsics timings (issue 3 "Speed"):
//   - calibration from corners: calib::intrinsics::Calibrate (default options:
//     Cauchy loss, outlier rejection, least squares on the inliers; and with
//     loss = kNone, one least-squares stage) next to cv::calibrateCamera
//     (flags 0, its default criteria) on the same corners, at N = 10 ... 1000
//     views of a 9x6 board (0.025 m squares) seen by a 640x480 radtan5 camera
//     with 0.5 px corner noise. OpenCV only up to N = 100 (minutes at 300);
//   - the whole calib_camera process at N = 100 (issue 13): the executable
//     run on a corners.vnl of the same corners (reading, Calibrate, the
//     report, every picture, every file written), with its default threads
//     and with --threads=1, to set against cv::calibrateCamera above;
//   - MakeReportPictures at 100 views on 1 and 2 threads, and the PNG
//     encoding of those pictures at every compression level (bytes, ms);
//   - chessboard detection (calib::DetectChessboard) over the OpenCV sample
//     images left01..left14.jpg, one worker thread vs two.
//
// Run by scripts/bench (Release): it prints the tables, the ratio
// OpenCV / calib and calib's growth of the time per view from 100 to 1000
// views. Every time is wall-clock (UseRealTime); cv::setNumThreads(1) in main
// so that OpenCV's own parallel_for_ does not change the comparison.
#include "core/camera/camera_model.h"
#include "core/detect/chessboard.h"
#include "core/io/atomic_file.h"
#include "core/io/corners_io.h"
#include "core/report/parallel_images.h"
#include "core/report/report.h"
#include "core/solvers/homography.h"
#include "core/solvers/zhang.h"
#include "core/synthetic/board_images.h"
#include "problems/intrinsics/intrinsics.h"
#include "problems/intrinsics/intrinsics_report.h"

#include <Eigen/Core>
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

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
#include <set>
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
  PlanarBoard board{9, 6, 0.025};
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
  const PlanarBoard geometry = data.board;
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
  const std::vector<Eigen::Vector3d> points = BoardCornerPoints3(geometry);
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
  // One untimed solve per size, the first time a size is run in the process:
  // the first solve pays the page faults of fresh memory for Ceres' Jacobian
  // (about 13,000 at 1000 views, ~0.1 s), and whichever benchmark ran first
  // would carry them alone (BM_Calib, before BM_CalibLossNone).
  static std::set<int> warmed_up;
  if (warmed_up.insert(static_cast<int>(state.range(0))).second)
    benchmark::DoNotOptimize(
        intrinsics::Calibrate(data.board, data.views, kImageSize, options));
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

// ---- The whole calib_camera process -----------------------------------------

// A folder of this process under the system's temporary folder, removed by
// main() at the end.
std::filesystem::path BenchFolder() {
  return std::filesystem::temp_directory_path() /
         ("calib_bench_intrinsics_" + std::to_string(::getpid()));
}

// The folder of the whole-process benchmarks: corners.vnl of Data(n) (written
// once per n with FormatCorners, so calib_camera reads back exactly the
// corners Calibrate and OpenCV get above) and the out_dir of the runs. Empty
// (with *error) when it cannot be made.
std::string CornersFile(int num_views, std::string* error) {
  static std::map<int, std::string> cache;
  auto it = cache.find(num_views);
  if (it != cache.end()) return it->second;
  const CornerData& data = Data(num_views);
  if (!data.error.empty()) {
    *error = data.error;
    return "";
  }
  BoardDetections detections;
  for (const intrinsics::View& view : data.views) {
    ImageCorners image;
    image.filename = view.name + ".png";
    image.corners.assign(data.board.cols * data.board.rows, std::nullopt);
    image.weights.assign(image.corners.size(), 1.0);
    for (size_t k = 0; k < view.ids.size(); ++k) {
      image.corners[view.ids[k]] = view.pixels[k];
    }
    detections.images.push_back(std::move(image));
  }
  std::string text;
  if (!FormatCorners(
          detections, data.board.cols, data.board.rows, &text, error)) {
    return "";
  }
  const std::filesystem::path folder = BenchFolder();
  std::error_code code;
  std::filesystem::create_directories(folder, code);
  const std::string path =
      (folder / ("corners_" + std::to_string(num_views) + ".vnl")).string();
  if (code || !WriteFileAtomically(path, text, error)) {
    if (error->empty()) *error = "cannot create " + folder.string();
    return "";
  }
  return cache.emplace(num_views, path).first->second;
}

// Runs `argv` (argv[0] the executable) with stdout and stderr to /dev/null;
// its exit status, or -1 when it could not be started. *cpu_s is the child's
// user + system CPU time.
int RunProcess(const std::vector<std::string>& argv, double* cpu_s) {
  std::vector<char*> args;
  for (const std::string& arg : argv)
    args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned =
      posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  struct rusage usage;
  if (wait4(pid, &status, 0, &usage) != pid) return -1;
  *cpu_s = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
           1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The calib_camera executable (built with this benchmark) run on
// corners.vnl of the same N views as above, --image_size=640x480, its
// default options (threads = every core unless `threads` is given): reading
// the corners, Calibrate, the report, every picture rendered and encoded,
// ost.yaml, camera.yaml, report.json, report.html, the files written, and the
// process start and exit. Wall time; cpu_s is the child's CPU time (both
// cores count), pictures the number of PNGs written.
void RunCalibCamera(benchmark::State& state, int threads) {
  const int num_views = static_cast<int>(state.range(0));
  std::string error;
  const std::string corners = CornersFile(num_views, &error);
  if (corners.empty()) {
    state.SkipWithError(error.c_str());
    return;
  }
  const std::string out_dir =
      (std::filesystem::path(corners).parent_path() /
       ("out_" + std::to_string(num_views) + "_" + std::to_string(threads)))
          .string();
  const std::vector<std::string> argv = {CALIB_CAMERA_PATH,
                                         "--corners=" + corners,
                                         "--image_size=640x480",
                                         "--board=chessboard:9x6:0.025",
                                         "--threads=" + std::to_string(threads),
                                         "--out_dir=" + out_dir};
  double cpu_s = 0.0;
  for (auto _ : state) {
    const int status = RunProcess(argv, &cpu_s);
    if (status != 0) {
      error = std::string(CALIB_CAMERA_PATH) + " exited with status " +
              std::to_string(status);
      state.SkipWithError(error.c_str());
      return;
    }
  }
  int pictures = 0;
  std::error_code code;
  for (const auto& entry : std::filesystem::directory_iterator(out_dir, code)) {
    pictures += entry.path().extension() == ".png";
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["cpu_s"] = cpu_s;
  state.counters["pictures"] = pictures;
}

void BM_CalibCameraProcess(benchmark::State& state) {
  RunCalibCamera(state, 0);
}

void BM_CalibCameraProcessOneThread(benchmark::State& state) {
  RunCalibCamera(state, 1);
}

BENCHMARK(BM_CalibCameraProcess)->Apply(CalibSizes)->Arg(100)->Iterations(3);
BENCHMARK(BM_CalibCameraProcessOneThread)
    ->Apply(CalibSizes)
    ->Arg(100)
    ->Iterations(3);

// The pictures of the 100-view calibration (default options), from
// MakeReportPictures: the PNGs, and the images decoded from them (lossless)
// for the encoding benchmark. Computed once.
struct ReportPictureData {
  intrinsics::Result result;
  std::vector<cv::Mat> images;
  std::string error;
};

const ReportPictureData& Pictures() {
  static const ReportPictureData pictures = [] {
    ReportPictureData out;
    const CornerData& data = Data(100);
    if (!data.error.empty()) {
      out.error = data.error;
      return out;
    }
    out.result = intrinsics::Calibrate(
        data.board, data.views, kImageSize, intrinsics::Options());
    if (!out.result.ok) {
      out.error = out.result.message;
      return out;
    }
    Report report;
    for (const auto& [name, png] : intrinsics::MakeReportPictures(
             out.result, [](int) { return cv::Mat(); }, 24, 1, &report)) {
      out.images.push_back(cv::imdecode(
          std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_UNCHANGED));
    }
    return out;
  }();
  return pictures;
}

// MakeReportPictures as calib_camera --corners runs it at 100 views (24 view
// pictures on white canvases and the 5 charts, drawn and encoded) on
// state.range(0) threads. Wall time; bytes = the PNGs' total size.
void BM_ReportPictures(benchmark::State& state) {
  const ReportPictureData& pictures = Pictures();
  if (!pictures.error.empty()) {
    state.SkipWithError(pictures.error.c_str());
    return;
  }
  size_t bytes = 0;
  size_t count = 0;
  for (auto _ : state) {
    Report report;
    const auto files = intrinsics::MakeReportPictures(
        pictures.result,
        [](int) { return cv::Mat(); },
        24,
        static_cast<int>(state.range(0)),
        &report);
    bytes = 0;
    for (const auto& file : files) bytes += file.second.size();
    count = files.size();
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["pictures"] = static_cast<double>(count);
}

BENCHMARK(BM_ReportPictures)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Encoding the same 29 pictures (800x500 and larger, BGR) once each on one
// thread with EncodePngAtLevel(image, state.range(0)): -1 is OpenCV's fastest
// setting (EncodePng's), 0-9 the zlib levels. CPU time; bytes = total size.
void BM_EncodePng(benchmark::State& state) {
  const ReportPictureData& pictures = Pictures();
  if (!pictures.error.empty()) {
    state.SkipWithError(pictures.error.c_str());
    return;
  }
  const int level = static_cast<int>(state.range(0));
  size_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    for (const cv::Mat& image : pictures.images) {
      bytes += EncodePngAtLevel(image, level).size();
    }
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["pictures"] = static_cast<double>(pictures.images.size());
}

BENCHMARK(BM_EncodePng)
    ->DenseRange(-1, 9)
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);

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
  std::error_code ignored;
  std::filesystem::remove_all(calib::BenchFolder(), ignored);
  return 0;
}
