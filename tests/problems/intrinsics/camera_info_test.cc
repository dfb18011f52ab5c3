#include "problems/intrinsics/camera_info.h"

#include <gtest/gtest.h>

#include <cmath>

namespace calib::intrinsics {
namespace {

// The fields are copies or products with sqrt(2): exact up to one rounding.
constexpr double kExactTol = 1e-12;

Result Radtan5Result() {
  Result result;
  result.ok = true;
  result.model = CameraModelType::kRadtan5;
  result.image_size = Eigen::Vector2i(640, 480);
  // [fx, fy, cx, cy, k1, k2, p1, p2, k3]
  result.refined.params = {
      520.0, 521.0, 319.5, 239.5, -0.25, 0.08, 1e-4, -2e-4, 0.003};
  result.all.rms_px = 0.5;
  result.views.resize(2);
  result.views[0].rms_error_px = 0.25;
  result.views[1].rms_error_px = 1.0;
  return result;
}

TEST(CameraInfoFromResult, CopiesTheRefinedRadtan5Intrinsics) {
  const CameraInfo info = CameraInfoFromResult(Radtan5Result(), "left");
  EXPECT_EQ(info.camera_name, "left");
  EXPECT_EQ(info.image_width, 640);
  EXPECT_EQ(info.image_height, 480);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  Eigen::Matrix3d k;
  k << 520.0, 0.0, 319.5, 0.0, 521.0, 239.5, 0.0, 0.0, 1.0;
  EXPECT_EQ(info.camera_matrix, k);
  // OpenCV's order is the model's: k1, k2, p1, p2, k3.
  const std::vector<double> expected = {-0.25, 0.08, 1e-4, -2e-4, 0.003};
  EXPECT_EQ(info.distortion_coefficients, expected);
  EXPECT_EQ(info.rectification_matrix, Eigen::Matrix3d::Identity());
  Eigen::Matrix<double, 3, 4> p = Eigen::Matrix<double, 3, 4>::Zero();
  p.leftCols<3>() = k;
  EXPECT_EQ(info.projection_matrix, p);
}

TEST(CameraInfoFromResult, NamesAModelRosHasNoNameFor) {
  Result result;
  result.ok = true;
  result.model = CameraModelType::kDoubleSphere;
  result.image_size = Eigen::Vector2i(800, 600);
  result.refined.params.assign(NumParams(result.model), 0.0);
  result.refined.params[0] = result.refined.params[1] = 300.0;
  const CameraInfo info = CameraInfoFromResult(result, "fisheye");
  EXPECT_EQ(info.distortion_model, "double_sphere");
  EXPECT_EQ(info.distortion_coefficients.size(), 2u);
}

TEST(QualityFromResult, IsTheTwoDimensionalRms) {
  const CalibrationQuality quality = QualityFromResult(Radtan5Result());
  ASSERT_TRUE(quality.avg_reprojection_error.has_value());
  EXPECT_NEAR(*quality.avg_reprojection_error, 0.5 * std::sqrt(2.0), kExactTol);
  ASSERT_EQ(quality.per_view_reprojection_errors.size(), 2u);
  EXPECT_NEAR(quality.per_view_reprojection_errors[0],
              0.25 * std::sqrt(2.0),
              kExactTol);
  EXPECT_NEAR(
      quality.per_view_reprojection_errors[1], std::sqrt(2.0), kExactTol);
}

}  // namespace
}  // namespace calib::intrinsics
