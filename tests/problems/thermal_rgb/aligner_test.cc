// thermal_rgb::Aligner against a known truth warp (a tilted plane seen by a
// pinhole RGB camera, a distorted thermal camera, a thermal image linear in
// its pixel coordinates), its files (FromFiles), and its refusals.
#include "problems/thermal_rgb/aligner.h"

#include "core/camera/camera_model.h"
#include "core/detect/thermal.h"
#include "core/geometry/rigid3.h"
#include "core/io/lab_text.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace calib::thermal_rgb {
namespace {

using calib::testing::WriteAll;
using ::testing::HasSubstr;

// As warp_test.cc: the warp projects in float (within 5e-3 px of the double
// projection, the warper's contract is 0.01 px); the thermal image
// f(u, v) = kF0 + kFu u + kFv v is exact under bilinear interpolation, so a
// warped value differs from f at the true projection by the rounding to
// uint16 (0.5), float round-off (< 0.01) and the map error times the
// gradient.
constexpr double kMapTolPx = 5e-3;
constexpr double kF0 = 1000.0;
constexpr double kFu = 40.0;
constexpr double kFv = 25.0;
constexpr double kValueTol = 0.5 + 0.01 + (kFu + kFv) * kMapTolPx;
// Pixels whose true projection is this close to the thermal border may fall
// on either side in float: their validity is not compared.
constexpr double kBorderMarginPx = 2e-3;
constexpr double kDepthScaleM = 0.001;

CameraSpec RgbPinhole() {
  return {CameraModelType::kPinhole, {615.0, 612.0, 320.5, 239.5}, {640, 480}};
}

CameraSpec ThermalRadtan5() {
  return {CameraModelType::kRadtan5,
          {480.0, 482.0, 318.0, 258.0, -0.2, 0.08, 1e-3, -5e-4, -0.01},
          {640, 512}};
}

Rigid3 ThermalFromRgb() {
  return Rigid3(QuaternionFromRotationVector({0.02, -0.03, 0.01}),
                {0.05, -0.01, 0.005});
}

// The depth (mm) of the plane n . p + 1.5 = 0 along every RGB pixel's z ray,
// with a hole (0) in a 40x30 block.
cv::Mat PlaneDepth(const CameraSpec& rgb) {
  const Eigen::Vector3d normal = Eigen::Vector3d(0.15, -0.1, -1.0).normalized();
  cv::Mat depth(rgb.image_size.y(), rgb.image_size.x(), CV_16UC1);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      Eigen::Vector3d ray;
      Unproject(rgb.type, rgb.params.data(), Eigen::Vector2d(x, y), &ray);
      ray /= ray.z();
      const double z_m = -1.5 / normal.dot(ray);
      const bool hole = x >= 300 && x < 340 && y >= 200 && y < 230;
      depth.at<uint16_t>(y, x) =
          hole ? 0 : static_cast<uint16_t>(std::lround(z_m / kDepthScaleM));
    }
  }
  return depth;
}

cv::Mat LinearThermal(const CameraSpec& thermal) {
  cv::Mat image(thermal.image_size.y(), thermal.image_size.x(), CV_16UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      image.at<uint16_t>(v, u) = static_cast<uint16_t>(kF0 + kFu * u + kFv * v);
    }
  }
  return image;
}

// A grey-level ramp as the RGB image.
cv::Mat RampRgb(const CameraSpec& rgb) {
  cv::Mat image(rgb.image_size.y(), rgb.image_size.x(), CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
    }
  }
  return image;
}

// Checks `aligned` against the truth: every pixel with a depth whose point
// projects inside the thermal image holds f there (within kValueTol) and is
// valid; the others are invalid and 0; combined is the RGB image where
// invalid. Returns the number of valid pixels.
int ExpectTruth(const AlignedFrame& aligned,
                const CameraSpec& rgb,
                const CameraSpec& thermal,
                const Rigid3& thermal_from_rgb,
                const cv::Mat& depth,
                const cv::Mat& rgb_image) {
  EXPECT_EQ(aligned.thermal_to_rgb.type(), CV_16UC1);
  EXPECT_EQ(aligned.valid.type(), CV_8UC1);
  EXPECT_EQ(aligned.combined.type(), CV_8UC3);
  int num_valid = 0, num_bad = 0;
  const double u_max = thermal.image_size.x() - 1.0;
  const double v_max = thermal.image_size.y() - 1.0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const uint16_t d = depth.at<uint16_t>(y, x);
      const bool valid = aligned.valid.at<uint8_t>(y, x) != 0;
      const uint16_t value = aligned.thermal_to_rgb.at<uint16_t>(y, x);
      std::optional<Eigen::Vector2d> truth;
      bool near_border = false;
      if (d != 0) {
        Eigen::Vector3d ray;
        Unproject(rgb.type, rgb.params.data(), Eigen::Vector2d(x, y), &ray);
        const Eigen::Vector3d p =
            thermal_from_rgb * (ray / ray.z() * (d * kDepthScaleM));
        Eigen::Vector2d uv;
        if (p.z() > 0 && Project(thermal.type, thermal.params.data(), p, &uv)) {
          const bool inside =
              uv.x() >= 0 && uv.x() <= u_max && uv.y() >= 0 && uv.y() <= v_max;
          near_border = std::abs(uv.x()) < kBorderMarginPx ||
                        std::abs(uv.x() - u_max) < kBorderMarginPx ||
                        std::abs(uv.y()) < kBorderMarginPx ||
                        std::abs(uv.y() - v_max) < kBorderMarginPx;
          if (inside) truth = uv;
        }
      }
      if (near_border) continue;
      if (truth) {
        ++num_valid;
        const double expected = kF0 + kFu * truth->x() + kFv * truth->y();
        if (!valid || std::abs(value - expected) > kValueTol) ++num_bad;
      } else {
        if (valid || value != 0 ||
            aligned.combined.at<cv::Vec3b>(y, x) !=
                rgb_image.at<cv::Vec3b>(y, x)) {
          ++num_bad;
        }
      }
    }
  }
  EXPECT_EQ(num_bad, 0);
  return num_valid;
}

TEST(Aligner, WarpsAsTheTruthAndOverlaysAsCalibThermal) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const Rigid3 thermal_from_rgb = ThermalFromRgb();
  const Aligner aligner(rgb, thermal, thermal_from_rgb);
  const cv::Mat depth = PlaneDepth(rgb);
  const cv::Mat thermal_image = LinearThermal(thermal);
  const cv::Mat rgb_image = RampRgb(rgb);
  AlignedFrame aligned;
  std::string error;
  ASSERT_TRUE(aligner.Align(rgb_image, depth, thermal_image, &aligned, &error))
      << error;
  const int num_valid =
      ExpectTruth(aligned, rgb, thermal, thermal_from_rgb, depth, rgb_image);
  // Most of the RGB view sees the thermal image (not a vacuous check).
  EXPECT_GT(num_valid, 640 * 480 / 2);

  // The overlay is calib_thermal's: the JET of the 8-bit thermal image
  // warped, over the RGB image, alpha 0.3.
  cv::Mat thermal8, valid8;
  ASSERT_TRUE(ThermalTo8Bit(thermal_image, &thermal8, &error)) << error;
  const ThermalToRgbWarper warper(rgb, thermal, thermal_from_rgb, {});
  const cv::Mat warped8 = warper.Warp(depth, thermal8, nullptr, &valid8);
  const cv::Mat expected = CombinedOverlay(rgb_image, warped8, valid8, 0.3);
  EXPECT_EQ(cv::norm(aligned.combined, expected, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(aligned.valid, valid8, cv::NORM_INF), 0.0);

  // Many frames through one Aligner: the same result every time, also with
  // a PlaneFill, which then gives the hole its plane's values.
  AlignedFrame again;
  ASSERT_TRUE(aligner.Align(rgb_image, depth, thermal_image, &again, &error));
  EXPECT_EQ(
      cv::norm(again.thermal_to_rgb, aligned.thermal_to_rgb, cv::NORM_INF),
      0.0);
  PlaneFill fill;
  fill.normal_in_rgb = Eigen::Vector3d(0.15, -0.1, -1.0).normalized();
  fill.offset_m = 1.5;
  fill.outline_px = {{290, 190}, {350, 190}, {350, 240}, {290, 240}};
  ASSERT_TRUE(
      aligner.Align(rgb_image, depth, thermal_image, &again, &error, &fill));
  EXPECT_EQ(again.valid.at<uint8_t>(215, 320), 255);
  EXPECT_EQ(aligned.valid.at<uint8_t>(215, 320), 0);
}

TEST(Aligner, EightBitThermalIsWarpedOnceAndKeepsItsLevels) {
  const CameraSpec rgb = RgbPinhole();
  const CameraSpec thermal = ThermalRadtan5();
  const Aligner aligner(rgb, thermal, ThermalFromRgb());
  cv::Mat thermal8(512, 640, CV_8UC1);
  cv::randu(thermal8, 0, 256);
  AlignedFrame aligned;
  std::string error;
  ASSERT_TRUE(
      aligner.Align(RampRgb(rgb), PlaneDepth(rgb), thermal8, &aligned, &error));
  const ThermalToRgbWarper warper(rgb, thermal, ThermalFromRgb(), {});
  cv::Mat valid;
  const cv::Mat warped =
      warper.Warp(PlaneDepth(rgb), thermal8, nullptr, &valid);
  EXPECT_EQ(aligned.thermal_to_rgb.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(aligned.thermal_to_rgb, warped, cv::NORM_INF), 0.0);
}

class AlignerFiles : public calib::testing::TempDirTest {
 protected:
  // camera_model.txt of the truth and rgb_intrinsic.txt of RgbPinhole.
  void WriteCalibration() {
    LabCameraModel model;
    const CameraSpec thermal = ThermalRadtan5();
    std::copy(thermal.params.begin(),
              thermal.params.begin() + 4,
              model.intrinsic.begin());
    std::copy(thermal.params.begin() + 4,
              thermal.params.end(),
              model.distortion.begin());
    model.thermal_from_rgb = ThermalFromRgb();
    WriteAll(camera_model_, LabCameraModelToText(model));
    LabIntrinsics rgb;
    const CameraSpec pinhole = RgbPinhole();
    std::copy(
        pinhole.params.begin(), pinhole.params.end(), rgb.intrinsic.begin());
    WriteAll(rgb_intrinsics_, LabIntrinsicsToText("rgb", rgb));
  }
  std::optional<Aligner> FromFiles(std::string* error,
                                   Eigen::Vector2i rgb_size = {640, 480}) {
    return Aligner::FromFiles(camera_model_.string(),
                              rgb_intrinsics_.string(),
                              rgb_size,
                              {640, 512},
                              AlignerOptions(),
                              error);
  }
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    camera_model_ = folder_ / "camera_model.txt";
    rgb_intrinsics_ = folder_ / "rgb_intrinsic.txt";
  }
  std::filesystem::path camera_model_, rgb_intrinsics_;
};

TEST_F(AlignerFiles, FromFilesAlignsAsTheTruth) {
  WriteCalibration();
  std::string error;
  const std::optional<Aligner> aligner = FromFiles(&error);
  ASSERT_TRUE(aligner) << error;
  const cv::Mat depth = PlaneDepth(RgbPinhole());
  const cv::Mat rgb_image = RampRgb(RgbPinhole());
  AlignedFrame aligned;
  ASSERT_TRUE(aligner->Align(
      rgb_image, depth, LinearThermal(ThermalRadtan5()), &aligned, &error));
  EXPECT_GT(ExpectTruth(aligned,
                        RgbPinhole(),
                        ThermalRadtan5(),
                        ThermalFromRgb(),
                        depth,
                        rgb_image),
            640 * 480 / 2);
}

TEST_F(AlignerFiles, BadFilesAreRefusedWithTheFileAndLine) {
  WriteCalibration();
  std::string error;
  // A camera model without its quaternion's last value.
  WriteAll(camera_model_,
           "intrinsic: [480, 482, 318, 258]\n"
           "distortion: [0, 0, 0, 0, 0]\n"
           "quaternion: [0, 0, 0]\n"
           "origin: [0.05, 0, 0]\n");
  EXPECT_FALSE(FromFiles(&error));
  EXPECT_THAT(error, HasSubstr(camera_model_.string() + ":3:"));
  WriteCalibration();
  // RGB images of another size than a pinhole's principal point allows.
  EXPECT_FALSE(FromFiles(&error, {320, 240}));
  EXPECT_THAT(error, HasSubstr("principal point (320.5, 239.5) is outside"));
  std::filesystem::remove(rgb_intrinsics_);
  EXPECT_FALSE(FromFiles(&error));
  EXPECT_THAT(error, HasSubstr(rgb_intrinsics_.string()));
}

TEST(Aligner, FramesThatDoNotFitAreRefusedUntouched) {
  const CameraSpec rgb = RgbPinhole();
  const Aligner aligner(rgb, ThermalRadtan5(), ThermalFromRgb());
  const cv::Mat rgb_image = RampRgb(rgb);
  const cv::Mat depth = PlaneDepth(rgb);
  const cv::Mat thermal = LinearThermal(ThermalRadtan5());
  AlignedFrame aligned;
  std::string error;
  cv::Mat depth8;
  depth.convertTo(depth8, CV_8UC1);
  EXPECT_FALSE(aligner.Align(rgb_image, depth8, thermal, &aligned, &error));
  EXPECT_THAT(error, HasSubstr("the depth image is 8-bit with 1 channel(s)"));
  EXPECT_FALSE(aligner.Align(rgb_image,
                             depth,
                             cv::Mat(256, 320, CV_16UC1, cv::Scalar(0)),
                             &aligned,
                             &error));
  EXPECT_THAT(error,
              HasSubstr("the thermal image is 320x256, the camera model's "
                        "640x512"));
  EXPECT_FALSE(aligner.Align(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)),
                             depth,
                             thermal,
                             &aligned,
                             &error));
  EXPECT_THAT(error,
              HasSubstr("the RGB image is 320x240, the RGB camera's "
                        "640x480"));
  EXPECT_TRUE(aligned.thermal_to_rgb.empty());
  EXPECT_TRUE(aligned.combined.empty());
  AlignerOptions options;
  options.alpha = 1.5;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THAT(error, HasSubstr("alpha"));
}

}  // namespace
}  // namespace calib::thermal_rgb
