// Thermal-to-RGB warp timings (issue 4 "Speed"): one synthetic 640x480 frame
// (a tilted plane 1.3..1.8 m away, a 40x30 hole and 3 % random pixels without
// depth; an 8-bit thermal image seen by a 640x512 radtan5 camera with
// k1 = -0.2), warped by
//   - BM_ReferenceLoop: our re-implementation, for timing, of the lab's
//     align_thermal_to_rgb per-pixel loop (columns outer, rows inner; depth
//     lookup, a 7x7 mean of the non-zero depths for a hole, pinhole lift,
//     transform, radtan5 projection in double, truncation to a pixel, nearest
//     lookup; the cv::Mat arguments passed by value as the tool passes them).
//     It keeps the window inside the image and skips a hole whose window has no
//     depth, where the tool reads one row/column past the image and divides by
//     zero;
//   - BM_OpenCV: the OpenCV way: lift every pixel with depth, cv::projectPoints
//     with the thermal K, distortion, rvec and tvec, scatter into maps,
//     cv::remap (INTER_LINEAR, BORDER_CONSTANT);
//   - BM_Ours/threads:N: ThermalToRgbWarper::Warp (maps + bilinear, fused per
//     row) with WarpOptions::num_threads = N and cv::setNumThreads(N);
//   - BM_OursMapsRemap/threads:1: ComputeMaps + cv::remap, and
//     BM_OursMaps/threads:1: ComputeMaps alone;
//   - BM_OursPrecompute: the constructor (one Unproject per RGB pixel), paid
//     once per camera pair.
// Everything else runs with cv::setNumThreads(1). Wall-clock times
// (UseRealTime). Run by scripts/bench thermal_warp, which prints the table
// and the 3x target.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "problems/thermal_rgb/warp.h"

#include <Eigen/Core>
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace calib {
namespace {

constexpr uint64_t kSeed = 20261214;
constexpr int kKernelSize = 7;  // the tool's --kernel_size in the lab's runs

struct Frame {
  CameraSpec rgb{
      CameraModelType::kPinhole, {615.0, 615.0, 320.0, 240.0}, {640, 480}};
  CameraSpec thermal{
      CameraModelType::kRadtan5,
      {480.0, 482.0, 318.0, 258.0, -0.2, 0.08, 1e-3, -5e-4, -0.01},
      {640, 512}};
  Rigid3 thermal_from_rgb{QuaternionFromRotationVector({0.02, -0.03, 0.01}),
                          {0.05, -0.01, 0.005}};
  cv::Mat depth;  // CV_16UC1, mm
  cv::Mat image;  // CV_8UC1, thermal size
};

const Frame& TheFrame() {
  static const Frame frame = [] {
    Frame f;
    std::mt19937_64 rng(kSeed);
    f.depth.create(480, 640, CV_16UC1);
    const Eigen::Vector3d normal =
        Eigen::Vector3d(0.15, -0.1, -1.0).normalized();
    const double offset_m = 1.5;
    const cv::Rect hole(100, 80, 40, 30);
    std::bernoulli_distribution drop(0.03);
    for (int y = 0; y < 480; ++y) {
      for (int x = 0; x < 640; ++x) {
        const Eigen::Vector3d ray(
            (x - 320.0) / 615.0, (y - 240.0) / 615.0, 1.0);
        const double z = -offset_m / normal.dot(ray);
        const bool missing = hole.contains({x, y}) || drop(rng);
        f.depth.at<uint16_t>(y, x) =
            missing ? 0 : static_cast<uint16_t>(std::lround(z * 1e3));
      }
    }
    f.image.create(512, 640, CV_8UC1);
    cv::randu(f.image, cv::Scalar(0), cv::Scalar(256));
    cv::GaussianBlur(f.image, f.image, cv::Size(9, 9), 3.0);
    return f;
  }();
  return frame;
}

// ---- The reference tool's algorithm, re-implemented for timing. ----

struct RefIntrinsic {
  double fx, fy, cx, cy;
};

double RefMeanFilter(int u, int v, cv::Mat depth, int kernel_size) {
  double sum = 0.0;
  int count = 0;
  for (int dv = -kernel_size / 2; dv <= kernel_size / 2; ++dv) {
    for (int du = -kernel_size / 2; du <= kernel_size / 2; ++du) {
      const int r = v + dv, c = u + du;
      if (r < 0 || r >= depth.rows || c < 0 || c >= depth.cols) continue;
      const uint16_t d = depth.at<uint16_t>(r, c);
      if (d != 0) {
        sum += d;
        ++count;
      }
    }
  }
  return count > 0 ? sum / count : 0.0;
}

Eigen::Vector3d RefLift(
    int u, int v, const RefIntrinsic& k, cv::Mat depth, int kernel_size) {
  double z = depth.at<uint16_t>(v, u);
  if (z == 0.0) z = RefMeanFilter(u, v, depth, kernel_size);
  z /= 1000.0;
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}

void RefProject(
    const Eigen::Vector3d& p, cv::Mat k, cv::Mat d, int* u, int* v) {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const double k1 = d.at<double>(0), k2 = d.at<double>(1), p1 = d.at<double>(2),
               p2 = d.at<double>(3), k3 = d.at<double>(4);
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  *u = static_cast<int>(k.at<double>(0, 0) * xd + k.at<double>(0, 2));
  *v = static_cast<int>(k.at<double>(1, 1) * yd + k.at<double>(1, 2));
}

void ReferenceAlign(const Frame& f,
                    const cv::Mat& k,
                    const cv::Mat& d,
                    cv::Mat* dst) {
  const RefIntrinsic rgb_k{
      f.rgb.params[0], f.rgb.params[1], f.rgb.params[2], f.rgb.params[3]};
  const Eigen::Matrix3d rotation =
      f.thermal_from_rgb.rotation.toRotationMatrix();
  const Eigen::Vector3d translation = f.thermal_from_rgb.translation;
  *dst = cv::Mat::zeros(f.depth.size(), f.image.type());
  for (int i = 0; i < f.depth.cols; ++i) {
    for (int j = 0; j < f.depth.rows; ++j) {
      const Eigen::Vector3d p_in_rgb =
          RefLift(i, j, rgb_k, f.depth, kKernelSize);
      if (p_in_rgb.z() == 0.0) continue;
      const Eigen::Vector3d p_in_thermal = rotation * p_in_rgb + translation;
      int u, v;
      RefProject(p_in_thermal, k, d, &u, &v);
      if (u >= 0 && u < f.image.cols && v >= 0 && v < f.image.rows) {
        dst->at<uint8_t>(j, i) = f.image.at<uint8_t>(v, u);
      }
    }
  }
}

cv::Mat ThermalK(const Frame& f) {
  const Eigen::Matrix3d k = K(f.thermal.params.data());
  cv::Mat out;
  cv::eigen2cv(k, out);
  return out;
}

cv::Mat ThermalD(const Frame& f) {
  return cv::Mat(OpenCVDistortion(f.thermal.type, f.thermal.params.data()),
                 true)
      .reshape(1, 1);
}

void BM_ReferenceLoop(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frame& f = TheFrame();
  const cv::Mat k = ThermalK(f), d = ThermalD(f);
  cv::Mat dst;
  for (auto _ : state) {
    ReferenceAlign(f, k, d, &dst);
    benchmark::DoNotOptimize(dst.data);
  }
  state.counters["sampled"] = cv::countNonZero(dst);
}

void BM_OpenCV(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frame& f = TheFrame();
  const cv::Mat k = ThermalK(f), d = ThermalD(f);
  const Eigen::Vector3d rvec_e = f.thermal_from_rgb.RotationVector();
  const cv::Vec3d rvec(rvec_e.x(), rvec_e.y(), rvec_e.z());
  const cv::Vec3d tvec(f.thermal_from_rgb.translation.x(),
                       f.thermal_from_rgb.translation.y(),
                       f.thermal_from_rgb.translation.z());
  const double fx = f.rgb.params[0], fy = f.rgb.params[1], cx = f.rgb.params[2],
               cy = f.rgb.params[3];
  std::vector<cv::Point3f> points;
  std::vector<cv::Point2f> pixels;
  std::vector<int> index;
  cv::Mat map_x(f.depth.size(), CV_32FC1), map_y(f.depth.size(), CV_32FC1),
      warped;
  for (auto _ : state) {
    points.clear();
    index.clear();
    for (int y = 0; y < f.depth.rows; ++y) {
      const uint16_t* row = f.depth.ptr<uint16_t>(y);
      for (int x = 0; x < f.depth.cols; ++x) {
        if (row[x] == 0) continue;
        const float z = row[x] * 1e-3f;
        points.emplace_back((x - cx) / fx * z, (y - cy) / fy * z, z);
        index.push_back(y * f.depth.cols + x);
      }
    }
    cv::projectPoints(points, rvec, tvec, k, d, pixels);
    map_x.setTo(-1.0f);
    map_y.setTo(-1.0f);
    float* mx = map_x.ptr<float>();
    float* my = map_y.ptr<float>();
    for (size_t i = 0; i < pixels.size(); ++i) {
      mx[index[i]] = pixels[i].x;
      my[index[i]] = pixels[i].y;
    }
    cv::remap(
        f.image, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    benchmark::DoNotOptimize(warped.data);
  }
}

thermal_rgb::WarpOptions Options(int threads) {
  thermal_rgb::WarpOptions options;
  options.num_threads = threads;
  return options;
}

void BM_Ours(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  cv::setNumThreads(threads);
  const Frame& f = TheFrame();
  const thermal_rgb::ThermalToRgbWarper warper(
      f.rgb, f.thermal, f.thermal_from_rgb, Options(threads));
  cv::Mat valid, warped;
  for (auto _ : state) {
    warped = warper.Warp(f.depth, f.image, nullptr, &valid);
    benchmark::DoNotOptimize(warped.data);
  }
  state.counters["sampled"] = cv::countNonZero(valid);
  cv::setNumThreads(1);
}

void BM_OursMapsRemap(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  cv::setNumThreads(threads);
  const Frame& f = TheFrame();
  const thermal_rgb::ThermalToRgbWarper warper(
      f.rgb, f.thermal, f.thermal_from_rgb, Options(threads));
  cv::Mat map_x, map_y, warped;
  for (auto _ : state) {
    warper.ComputeMaps(f.depth, nullptr, &map_x, &map_y);
    cv::remap(
        f.image, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    benchmark::DoNotOptimize(warped.data);
  }
  cv::setNumThreads(1);
}

void BM_OursMaps(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  cv::setNumThreads(threads);
  const Frame& f = TheFrame();
  const thermal_rgb::ThermalToRgbWarper warper(
      f.rgb, f.thermal, f.thermal_from_rgb, Options(threads));
  cv::Mat map_x, map_y;
  for (auto _ : state) {
    warper.ComputeMaps(f.depth, nullptr, &map_x, &map_y);
    benchmark::DoNotOptimize(map_x.data);
  }
  cv::setNumThreads(1);
}

void BM_OursPrecompute(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frame& f = TheFrame();
  for (auto _ : state) {
    const thermal_rgb::ThermalToRgbWarper warper(
        f.rgb, f.thermal, f.thermal_from_rgb, Options(1));
    benchmark::DoNotOptimize(&warper);
  }
}

BENCHMARK(BM_ReferenceLoop)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCV)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Ours)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_OursMapsRemap)
    ->ArgName("threads")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_OursMaps)
    ->ArgName("threads")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_OursPrecompute)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
