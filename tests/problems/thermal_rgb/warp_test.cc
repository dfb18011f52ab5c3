#include "problems/thermal_rgb/warp.h"

#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "tests/testing/random.h"

#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <random>
#include <vector>

namespace calib::thermal_rgb {
namespace {

using calib::testing::Random;

// The warper projects in float: ~1e-7 relative round-off of the normalized
// coordinates, times the focal length and the distortion's slope, is ~1e-4 px
// in the image and up to ~3e-3 px where a wide fisheye RGB view reaches far
// into the thermal lens's steep rim (measured 2.6e-3 px); the header's
// contract is 0.01 px.
constexpr double kMapTolPx = 5e-3;
// Pixels this close to the thermal border may fall on either side in float
// (the warper clamps within 1e-3 px): their validity is not compared.
constexpr double kBorderMarginPx = 2e-3;
// The thermal test image f(u, v) = kF0 + kFu u + kFv v is integer at integer
// pixels, so bilinear interpolation reproduces it exactly; the warped value
// differs from f at the double-precision projection by the rounding to
// uint16 (0.5), float interpolation round-off (< 0.01 at 4e4) and the map
// error times the gradient.
constexpr double kF0 = 1000.0;
constexpr double kFu = 40.0;
constexpr double kFv = 25.0;
constexpr double kValueTol = 0.5 + 0.01 + (kFu + kFv) * kMapTolPx;

double F(double u, double v) { return kF0 + kFu * u + kFv * v; }

CameraSpec RgbPinhole() {
  return {CameraModelType::kPinhole, {615.0, 612.0, 320.5, 239.5}, {640, 480}};
}

// A thermal camera with visible distortion (k1 = -0.2: ~6 px at the corners)
// whose view covers most of the RGB view.
CameraSpec ThermalRadtan5() {
  return {CameraModelType::kRadtan5,
          {480.0, 482.0, 318.0, 258.0, -0.2, 0.08, 1e-3, -5e-4, -0.01},
          {640, 512}};
}

Rigid3 ThermalFromRgb() {
  return Rigid3(QuaternionFromRotationVector({0.02, -0.03, 0.01}),
                {0.05, -0.01, 0.005});
}

// The plane n . p + d = 0 (RGB frame), tilted, 1.3..1.8 m in front.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d(0.15, -0.1, -1.0).normalized();
  double offset_m = 1.5;
};

// z of the plane along the z-depth ray of pixel (x, y); nullopt when none.
std::optional<Eigen::Vector3d> ZDepthRay(const CameraSpec& camera,
                                         int x,
                                         int y) {
  Eigen::Vector3d ray;
  if (!Unproject(
          camera.type, camera.params.data(), Eigen::Vector2d(x, y), &ray) ||
      !(ray.z() > 0.0)) {
    return std::nullopt;
  }
  return ray / ray.z();
}

// The depth image (mm) of `plane` seen by `rgb`, with holes (depth 0): a
// rectangle at `hole` and 3 % of the pixels at random.
cv::Mat PlaneDepth(const CameraSpec& rgb,
                   const Plane& plane,
                   const cv::Rect& hole) {
  cv::Mat depth(
      rgb.image_size.y(), rgb.image_size.x(), CV_16UC1, cv::Scalar(0));
  std::bernoulli_distribution drop(0.03);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const std::optional<Eigen::Vector3d> ray = ZDepthRay(rgb, x, y);
      if (!ray) continue;
      const double z = -plane.offset_m / plane.normal.dot(*ray);
      if (z > 0.0 && !hole.contains({x, y}) && !drop(Random())) {
        depth.at<uint16_t>(y, x) = static_cast<uint16_t>(std::lround(z * 1e3));
      }
    }
  }
  return depth;
}

cv::Mat AffineThermal(const CameraSpec& thermal) {
  cv::Mat image(thermal.image_size.y(), thermal.image_size.x(), CV_16UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      image.at<uint16_t>(v, u) = static_cast<uint16_t>(F(u, v));
    }
  }
  return image;
}

// The double-precision answer for one RGB pixel at depth z_m: the thermal
// pixel, nullopt when invalid. *near_border is set when the pixel is within
// kBorderMarginPx of the thermal border (validity there is not compared).
std::optional<Eigen::Vector2d> ExpectedPixel(const CameraSpec& rgb,
                                             const CameraSpec& thermal,
                                             const Rigid3& thermal_from_rgb,
                                             int x,
                                             int y,
                                             double z_m,
                                             bool* near_border) {
  *near_border = false;
  if (!(z_m > 0.0)) return std::nullopt;
  const std::optional<Eigen::Vector3d> ray = ZDepthRay(rgb, x, y);
  if (!ray) return std::nullopt;
  const Eigen::Vector3d p_in_thermal = thermal_from_rgb * (z_m * *ray);
  if (!(p_in_thermal.z() > 0.0)) return std::nullopt;
  Eigen::Vector2d pixel;
  if (!Project(thermal.type, thermal.params.data(), p_in_thermal, &pixel)) {
    return std::nullopt;
  }
  const double u_max = thermal.image_size.x() - 1;
  const double v_max = thermal.image_size.y() - 1;
  *near_border = std::abs(pixel.x()) < kBorderMarginPx ||
                 std::abs(pixel.x() - u_max) < kBorderMarginPx ||
                 std::abs(pixel.y()) < kBorderMarginPx ||
                 std::abs(pixel.y() - v_max) < kBorderMarginPx;
  if (pixel.x() < 0.0 || pixel.x() > u_max || pixel.y() < 0.0 ||
      pixel.y() > v_max) {
    return std::nullopt;
  }
  return pixel;
}

struct MapComparison {
  int num_valid = 0;
  int num_invalid = 0;
  int num_validity_mismatches = 0;
  double max_error_px = 0.0;
};

// ComputeMaps against ExpectedPixel at every pixel, with the depth of each
// pixel given by z_of(x, y) (metres, 0 = invalid).
template <typename DepthOf>
MapComparison CompareMaps(const CameraSpec& rgb,
                          const CameraSpec& thermal,
                          const Rigid3& thermal_from_rgb,
                          const cv::Mat& map_x,
                          const cv::Mat& map_y,
                          const DepthOf& z_of) {
  MapComparison result;
  for (int y = 0; y < map_x.rows; ++y) {
    for (int x = 0; x < map_x.cols; ++x) {
      bool near_border = false;
      const std::optional<Eigen::Vector2d> expected = ExpectedPixel(
          rgb, thermal, thermal_from_rgb, x, y, z_of(x, y), &near_border);
      const float u = map_x.at<float>(y, x);
      const float v = map_y.at<float>(y, x);
      const bool valid = u >= 0.0f;
      EXPECT_EQ(valid, v >= 0.0f) << "at " << x << ", " << y;
      if (!valid) {
        EXPECT_EQ(u, -1.0f);
        EXPECT_EQ(v, -1.0f);
      }

      if (near_border) continue;
      if (valid != expected.has_value()) {
        ++result.num_validity_mismatches;
        continue;
      }
      if (!valid) {
        ++result.num_invalid;
        continue;
      }
      ++result.num_valid;
      result.max_error_px = std::max(
          result.max_error_px, (Eigen::Vector2d(u, v) - *expected).norm());
    }
  }
  return result;
}

TEST(ThermalToRgbWarper, MapsAgreeWithTheDoubleProjection) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const Rigid3 thermal_from_rgb = ThermalFromRgb();
  const cv::Mat depth = PlaneDepth(rgb, Plane(), cv::Rect(100, 80, 40, 30));
  const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  ASSERT_EQ(map_x.type(), CV_32FC1);
  ASSERT_EQ(map_x.size(), depth.size());
  const MapComparison c = CompareMaps(
      rgb, thermal, thermal_from_rgb, map_x, map_y, [&](int x, int y) {
        return depth.at<uint16_t>(y, x) * 1e-3;
      });
  EXPECT_EQ(c.num_validity_mismatches, 0);
  EXPECT_LT(c.max_error_px, kMapTolPx);
  // Most of the view is valid, and the holes and the part of the RGB view
  // the thermal camera does not see are invalid: both branches were run.
  EXPECT_GT(c.num_valid, 200000);
  EXPECT_GT(c.num_invalid, 1200 + 5000);
}

// A fisheye RGB camera: its unit rays are turned into z-depth rays (the depth
// image holds z, not the range).
TEST(ThermalToRgbWarper, KannalaBrandtRgbUsesZDepthRays) {
  const CameraSpec rgb = {CameraModelType::kKannalaBrandt4,
                          {300.0, 300.0, 320.0, 240.0, 0.05, -0.01, 0.002, 0.0},
                          {640, 480}};
  const CameraSpec thermal = ThermalRadtan5();
  const Rigid3 thermal_from_rgb = ThermalFromRgb();
  const cv::Mat depth = PlaneDepth(rgb, Plane(), cv::Rect(0, 0, 0, 0));
  const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  const MapComparison c = CompareMaps(
      rgb, thermal, thermal_from_rgb, map_x, map_y, [&](int x, int y) {
        return depth.at<uint16_t>(y, x) * 1e-3;
      });
  EXPECT_EQ(c.num_validity_mismatches, 0);
  EXPECT_LT(c.max_error_px, kMapTolPx);
  EXPECT_GT(c.num_valid, 50000);
}

// The other thermal models: rational8 through the vectorized row loop,
// kannala_brandt4 through its own Project (the scalar loop).
TEST(ThermalToRgbWarper, OtherThermalModelsAgreeWithTheDoubleProjection) {
  const CameraSpec rgb = RgbPinhole();
  const Rigid3 thermal_from_rgb = ThermalFromRgb();
  const cv::Mat depth = PlaneDepth(rgb, Plane(), cv::Rect(100, 80, 40, 30));
  const CameraSpec thermals[] = {
      {CameraModelType::kRational8,
       {480.0,
        482.0,
        318.0,
        258.0,
        -0.2,
        0.08,
        1e-3,
        -5e-4,
        -0.01,
        0.05,
        0.01,
        0.0},
       {640, 512}},
      {CameraModelType::kKannalaBrandt4,
       {400.0, 401.0, 320.0, 256.0, 0.05, -0.01, 0.002, 0.0},
       {640, 512}}};
  for (const CameraSpec& thermal : thermals) {
    SCOPED_TRACE(CameraModelName(thermal.type));
    const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
    cv::Mat map_x, map_y;
    warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
    const MapComparison c = CompareMaps(
        rgb, thermal, thermal_from_rgb, map_x, map_y, [&](int x, int y) {
          return depth.at<uint16_t>(y, x) * 1e-3;
        });
    EXPECT_EQ(c.num_validity_mismatches, 0);
    EXPECT_LT(c.max_error_px, kMapTolPx);
    EXPECT_GT(c.num_valid, 200000);
  }
}

TEST(ThermalToRgbWarper, WarpedValueIsTheThermalFunctionAtTheProjection) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const Rigid3 thermal_from_rgb = ThermalFromRgb();
  const cv::Mat depth = PlaneDepth(rgb, Plane(), cv::Rect(100, 80, 40, 30));
  const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
  cv::Mat valid;
  const cv::Mat warped =
      warper.Warp(depth, AffineThermal(thermal), nullptr, &valid);
  ASSERT_EQ(warped.type(), CV_16UC1);
  ASSERT_EQ(valid.type(), CV_8UC1);
  int num_valid = 0, num_mismatches = 0;
  double max_error = 0.0, max_relative_error = 0.0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      bool near_border = false;
      const std::optional<Eigen::Vector2d> expected =
          ExpectedPixel(rgb,
                        thermal,
                        thermal_from_rgb,
                        x,
                        y,
                        depth.at<uint16_t>(y, x) * 1e-3,
                        &near_border);
      const uint8_t is_valid = valid.at<uint8_t>(y, x);
      ASSERT_TRUE(is_valid == 0 || is_valid == 255);
      if (is_valid == 0) {
        EXPECT_EQ(warped.at<uint16_t>(y, x), 0);
      }
      if (near_border) continue;
      if ((is_valid != 0) != expected.has_value()) {
        ++num_mismatches;
        continue;
      }
      if (!expected) continue;
      ++num_valid;
      const double truth = F(expected->x(), expected->y());
      const double error = std::abs(warped.at<uint16_t>(y, x) - truth);
      max_error = std::max(max_error, error);
      max_relative_error = std::max(max_relative_error, error / truth);
    }
  }
  EXPECT_EQ(num_mismatches, 0);
  EXPECT_GT(num_valid, 200000);
  EXPECT_LT(max_error, kValueTol);
  EXPECT_LT(max_relative_error, 1e-3);  // the brief's contract
}

TEST(ThermalToRgbWarper, EightBitImagesKeepTheirType) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const cv::Mat depth = PlaneDepth(rgb, Plane(), cv::Rect(100, 80, 40, 30));
  const ThermalToRgbWarper warper(rgb, thermal, ThermalFromRgb(), {});
  // A constant image: bilinear gives the constant wherever it samples.
  const cv::Mat image(512, 640, CV_8UC1, cv::Scalar(77));
  cv::Mat valid;
  const cv::Mat warped = warper.Warp(depth, image, nullptr, &valid);
  ASSERT_EQ(warped.type(), CV_8UC1);
  cv::Mat expected(warped.size(), CV_8UC1, cv::Scalar(0));
  expected.setTo(77, valid);
  EXPECT_EQ(cv::norm(warped, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(valid), 200000);
  // valid is where the maps are valid.
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  cv::Mat from_maps = map_x >= 0.0f;
  EXPECT_EQ(cv::norm(valid, from_maps, cv::NORM_INF), 0.0);
}

TEST(ThermalToRgbWarper, PlaneFillCoversHolesInsideTheOutlineOnly) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const Rigid3 thermal_from_rgb = ThermalFromRgb();
  const Plane plane;
  const cv::Rect hole(200, 150, 120, 80);
  const cv::Mat depth = PlaneDepth(rgb, plane, hole);
  // The fill plane is 20 cm nearer than the depth's plane, so that a pixel
  // that wrongly took the plane instead of its depth is seen.
  PlaneFill fill;
  fill.normal_in_rgb = plane.normal;
  fill.offset_m = plane.offset_m - 0.2;
  // A convex quadrilateral over the left part of the hole (and beyond it).
  fill.outline_px = {
      {150.0, 120.0}, {260.5, 130.0}, {270.0, 260.0}, {160.0, 250.0}};
  const auto inside_outline = [&](int x, int y) {
    std::vector<cv::Point2f> outline;
    for (const Eigen::Vector2d& p : fill.outline_px)
      outline.emplace_back(p.x(), p.y());
    return cv::pointPolygonTest(outline, cv::Point2f(x, y), false) >= 0.0;
  };
  const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, &fill, &map_x, &map_y);
  int num_filled = 0;
  const MapComparison c = CompareMaps(
      rgb, thermal, thermal_from_rgb, map_x, map_y, [&](int x, int y) {
        const uint16_t d = depth.at<uint16_t>(y, x);
        if (d != 0) return d * 1e-3;
        if (!inside_outline(x, y)) return 0.0;
        ++num_filled;
        const Eigen::Vector3d ray = *ZDepthRay(rgb, x, y);
        return -fill.offset_m / fill.normal_in_rgb.dot(ray);
      });
  EXPECT_EQ(c.num_validity_mismatches, 0);
  EXPECT_LT(c.max_error_px, kMapTolPx);
  // The part of the hole inside the outline (~60 x 80) and the random holes
  // there were filled; the rest of the hole stayed invalid.
  EXPECT_GT(num_filled, 4000);
  for (int y = hole.y; y < hole.br().y; ++y) {
    for (int x = 290; x < hole.br().x; ++x) {
      EXPECT_EQ(map_x.at<float>(y, x), -1.0f);
    }
  }
  // Without the fill the same pixels are invalid.
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  EXPECT_EQ(map_x.at<float>(190, 230), -1.0f);
}

TEST(ThermalToRgbWarper, PlaneFillBehindTheCameraFillsNothing) {
  const CameraSpec rgb = RgbPinhole();
  const cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(0));
  PlaneFill fill;
  fill.normal_in_rgb = Eigen::Vector3d::UnitZ();
  fill.offset_m = 1.0;  // z = -1: behind the RGB camera
  fill.outline_px = {{0.0, 0.0}, {639.0, 0.0}, {639.0, 479.0}, {0.0, 479.0}};
  const ThermalToRgbWarper warper(rgb, rgb, Rigid3(), {});
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, &fill, &map_x, &map_y);
  EXPECT_EQ(cv::countNonZero(map_x >= 0.0f), 0);
  // The same plane in front fills everything (the identity map).
  fill.offset_m = -1.0;
  warper.ComputeMaps(depth, &fill, &map_x, &map_y);
  EXPECT_EQ(cv::countNonZero(map_x >= 0.0f), 640 * 480);
}

TEST(ThermalToRgbWarper, PointsBehindTheThermalCameraAreInvalid) {
  const CameraSpec rgb = RgbPinhole();
  // A pinhole thermal camera 2 m in front of the RGB camera, looking the
  // same way, and a steep plane 1.0..2.8 m away: the points nearer than 2 m
  // are behind the thermal camera, and for those nearer than ~1.3 m the mirror
  // image -p projects into the thermal image, so only the z check rejects
  // them.
  const CameraSpec thermal = {
      CameraModelType::kPinhole, {300.0, 300.0, 320.0, 256.0}, {640, 512}};
  const Rigid3 thermal_from_rgb(Eigen::Quaterniond::Identity(),
                                {0.0, 0.0, -2.0});
  Plane plane;
  plane.normal = Eigen::Vector3d(0.9, 0.0, -1.0).normalized();
  plane.offset_m = 1.5 / Eigen::Vector3d(0.9, 0.0, -1.0).norm();
  const cv::Mat depth = PlaneDepth(rgb, plane, cv::Rect(0, 0, 0, 0));
  const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  int num_behind = 0, num_behind_mirror_in_image = 0, num_in_front = 0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const uint16_t d = depth.at<uint16_t>(y, x);
      if (d == 0) continue;
      const Eigen::Vector3d p =
          thermal_from_rgb * (d * 1e-3 * *ZDepthRay(rgb, x, y));
      if (p.z() > 0.0) {
        ++num_in_front;
        continue;
      }
      ++num_behind;
      EXPECT_EQ(map_x.at<float>(y, x), -1.0f) << "at " << x << ", " << y;
      Eigen::Vector2d mirror;
      if (p.z() < 0.0 &&
          Project(thermal.type, thermal.params.data(), -p, &mirror) &&
          mirror.x() >= 0 && mirror.x() <= 639 && mirror.y() >= 0 &&
          mirror.y() <= 511) {
        ++num_behind_mirror_in_image;
      }
    }
  }
  EXPECT_GT(num_behind, 10000);
  EXPECT_GT(num_behind_mirror_in_image, 10000);
  EXPECT_GT(num_in_front, 10000);
}

TEST(ThermalToRgbWarper, IdentityRigWithEqualCamerasIsTheIdentityMap) {
  // Equal radtan5 cameras: the RGB rays come from Newton's inversion, the
  // thermal pixels from the float projection; they must meet again. Every
  // depth value is valid, the largest one included.
  const CameraSpec camera = {
      CameraModelType::kRadtan5,
      {600.0, 601.0, 319.5, 239.5, -0.1, 0.02, 2e-4, -1e-4, 0.0},
      {640, 480}};
  cv::Mat depth(480, 640, CV_16UC1);
  cv::randu(depth, cv::Scalar(1), cv::Scalar(65536));
  depth(cv::Rect(0, 0, 640, 10)).setTo(65535);
  const ThermalToRgbWarper warper(camera, camera, Rigid3(), {});
  cv::Mat map_x, map_y;
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  double max_error_px = 0.0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      ASSERT_GE(map_x.at<float>(y, x), 0.0f) << "at " << x << ", " << y;
      max_error_px = std::max(max_error_px,
                              std::hypot(double(map_x.at<float>(y, x)) - x,
                                         double(map_y.at<float>(y, x)) - y));
    }
  }
  EXPECT_LT(max_error_px, kMapTolPx);
  // Warping an image through it gives the image back (up to rounding).
  cv::Mat image(480, 640, CV_8UC1);
  cv::randu(image, cv::Scalar(0), cv::Scalar(256));
  cv::Mat valid;
  const cv::Mat warped = warper.Warp(depth, image, nullptr, &valid);
  EXPECT_EQ(cv::countNonZero(valid), 640 * 480);
  EXPECT_LE(cv::norm(warped, image, cv::NORM_INF), 1.0);
}

TEST(ThermalToRgbWarper, ResultDoesNotDependOnTheNumberOfThreads) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const Plane plane;
  const cv::Mat depth = PlaneDepth(rgb, plane, cv::Rect(200, 150, 120, 80));
  PlaneFill fill;
  fill.normal_in_rgb = plane.normal;
  fill.offset_m = plane.offset_m;
  fill.outline_px = {
      {150.0, 120.0}, {400.0, 130.0}, {390.0, 300.0}, {160.0, 250.0}};
  const cv::Mat image = AffineThermal(thermal);
  cv::Mat reference_x, reference_y, reference_valid;
  WarpOptions options;
  options.num_threads = 1;
  const ThermalToRgbWarper single(rgb, thermal, ThermalFromRgb(), options);
  single.ComputeMaps(depth, &fill, &reference_x, &reference_y);
  const cv::Mat reference = single.Warp(depth, image, &fill, &reference_valid);
  for (int threads : {0, 2, 3, 7}) {
    options.num_threads = threads;
    const ThermalToRgbWarper multi(rgb, thermal, ThermalFromRgb(), options);
    cv::Mat map_x, map_y, valid;
    multi.ComputeMaps(depth, &fill, &map_x, &map_y);
    const cv::Mat warped = multi.Warp(depth, image, &fill, &valid);
    // Bit for bit (the maps hold no NaN: invalid is -1).
    const size_t map_bytes = map_x.total() * map_x.elemSize();
    EXPECT_EQ(std::memcmp(map_x.data, reference_x.data, map_bytes), 0)
        << threads;
    EXPECT_EQ(std::memcmp(map_y.data, reference_y.data, map_bytes), 0)
        << threads;
    EXPECT_EQ(cv::norm(warped, reference, cv::NORM_INF), 0.0) << threads;
    EXPECT_EQ(cv::norm(valid, reference_valid, cv::NORM_INF), 0.0) << threads;
  }
}

TEST(ThermalToRgbWarper, MapsWorkWithRemap) {
  // The maps are cv::remap's: its fixed-point bilinear (1/32 px) agrees with
  // ours to the gradient times 1/64 px.
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const cv::Mat depth = PlaneDepth(rgb, Plane(), cv::Rect(100, 80, 40, 30));
  const ThermalToRgbWarper warper(rgb, thermal, ThermalFromRgb(), {});
  const cv::Mat image = AffineThermal(thermal);
  cv::Mat map_x, map_y, valid, remapped;
  warper.ComputeMaps(depth, nullptr, &map_x, &map_y);
  const cv::Mat warped = warper.Warp(depth, image, nullptr, &valid);
  cv::remap(image,
            remapped,
            map_x,
            map_y,
            cv::INTER_LINEAR,
            cv::BORDER_CONSTANT,
            cv::Scalar(0));
  cv::Mat difference;
  cv::absdiff(warped, remapped, difference);
  EXPECT_LE(cv::norm(difference, cv::NORM_INF, valid),
            (kFu + kFv) / 64.0 + 1.0);
}

TEST(CombinedOverlay, BlendsValidPixelsAndLeavesTheOthers) {
  cv::Mat rgb(60, 80, CV_8UC3), warped(60, 80, CV_8UC1), valid(60, 80, CV_8UC1);
  cv::randu(rgb, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::randu(warped, cv::Scalar(0), cv::Scalar(256));
  cv::randu(valid, cv::Scalar(0), cv::Scalar(2));
  valid *= 255;
  constexpr double kAlpha = 0.3;
  const cv::Mat out = CombinedOverlay(rgb, warped, valid, kAlpha);
  ASSERT_EQ(out.type(), CV_8UC3);
  cv::Mat jet, blended;
  cv::applyColorMap(warped, jet, cv::COLORMAP_JET);
  cv::addWeighted(rgb, 1.0, jet, kAlpha, 0.0, blended);  // the lab's tool
  int num_valid = 0;
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 80; ++x) {
      const cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      const cv::Vec3b& expected = valid.at<uint8_t>(y, x) != 0
                                      ? blended.at<cv::Vec3b>(y, x)
                                      : rgb.at<cv::Vec3b>(y, x);
      num_valid += valid.at<uint8_t>(y, x) != 0;
      for (int c = 0; c < 3; ++c) {
        // Both round rgb + alpha jet to the nearest integer.
        EXPECT_NEAR(o[c], expected[c], valid.at<uint8_t>(y, x) != 0 ? 1 : 0);
      }
    }
  }
  EXPECT_GT(num_valid, 1000);
  // 16-bit images are stretched over the valid pixels: the smallest valid
  // value is JET's 0, the largest JET's 255.
  cv::Mat warped16(60, 80, CV_16UC1, cv::Scalar(5000));
  warped16.at<uint16_t>(0, 0) = 1000;
  warped16.at<uint16_t>(0, 1) = 9000;
  cv::Mat valid_all(60, 80, CV_8UC1, cv::Scalar(255));
  const cv::Mat black = cv::Mat::zeros(60, 80, CV_8UC3);
  const cv::Mat out16 = CombinedOverlay(black, warped16, valid_all, 1.0);
  cv::Mat ends(1, 2, CV_8UC1), ends_jet;
  ends.at<uint8_t>(0, 0) = 0;
  ends.at<uint8_t>(0, 1) = 255;
  cv::applyColorMap(ends, ends_jet, cv::COLORMAP_JET);
  EXPECT_EQ(out16.at<cv::Vec3b>(0, 0), ends_jet.at<cv::Vec3b>(0, 0));
  EXPECT_EQ(out16.at<cv::Vec3b>(0, 1), ends_jet.at<cv::Vec3b>(0, 1));
}

TEST(EdgeAlignmentImage, AlignedEdgesAreWhiteAndShiftedOnesAreNot) {
  cv::Mat rgb(120, 160, CV_8UC3, cv::Scalar::all(0));
  cv::rectangle(
      rgb, cv::Rect(40, 30, 60, 50), cv::Scalar::all(255), cv::FILLED);
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_BGR2GRAY);
  const cv::Mat valid(120, 160, CV_8UC1, cv::Scalar(255));
  const auto count = [](const cv::Mat& image, const cv::Vec3b& colour) {
    int n = 0;
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x)
        n += image.at<cv::Vec3b>(y, x) == colour;
    }
    return n;
  };
  const cv::Vec3b white(255, 255, 255), green(0, 255, 0), magenta(255, 0, 255);
  const cv::Mat aligned = EdgeAlignmentImage(rgb, grey, valid);
  ASSERT_EQ(aligned.type(), CV_8UC3);
  EXPECT_GT(count(aligned, white), 150);
  EXPECT_EQ(count(aligned, green), 0);
  EXPECT_EQ(count(aligned, magenta), 0);
  // The darkened interior: 40 % of 255.
  EXPECT_EQ(aligned.at<cv::Vec3b>(55, 70), cv::Vec3b(102, 102, 102));
  cv::Mat shifted = cv::Mat::zeros(grey.size(), CV_8UC1);
  grey(cv::Rect(0, 0, 150, 120)).copyTo(shifted(cv::Rect(10, 0, 150, 120)));
  const cv::Mat misaligned = EdgeAlignmentImage(rgb, shifted, valid);
  EXPECT_GT(count(misaligned, green), 50);
  EXPECT_GT(count(misaligned, magenta), 50);
}

TEST(ThermalToRgbWarperDeathTest, WrongInputsAreContractViolations) {
  const CameraSpec rgb = RgbPinhole();
  const ThermalToRgbWarper warper(rgb, ThermalRadtan5(), ThermalFromRgb(), {});
  cv::Mat map_x, map_y;
  EXPECT_DEATH(
      warper.ComputeMaps(cv::Mat(480, 640, CV_32FC1), nullptr, &map_x, &map_y),
      "CV_16UC1");
  EXPECT_DEATH(
      warper.ComputeMaps(cv::Mat(240, 320, CV_16UC1), nullptr, &map_x, &map_y),
      "depth is 320x240");
  EXPECT_DEATH(warper.Warp(cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000)),
                           cv::Mat(480, 640, CV_8UC1),
                           nullptr,
                           nullptr),
               "thermal image is 640x480");
  CameraSpec bad = rgb;
  bad.params.pop_back();
  EXPECT_DEATH(ThermalToRgbWarper(bad, ThermalRadtan5(), Rigid3(), {}),
               "RGB parameters");
}

}  // namespace
}  // namespace calib::thermal_rgb
