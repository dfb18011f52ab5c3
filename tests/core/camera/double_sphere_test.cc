// DoubleSphereModel (core/camera/double_sphere.h): the paper's equations, its
// special cases, the valid region, Jets, the registry entry and the seed from a
// Kannala-Brandt fit.
#include "core/camera/double_sphere.h"

#include "core/camera/camera_model.h"
#include "core/camera/kannala_brandt4.h"
#include "core/camera/pinhole.h"
#include "tests/testing/random.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

constexpr double kPi = 3.14159265358979323846;
// The closed forms round-trip to round-off of O(1e3) px values; 1e-9 px and
// 1e-9 rad leave three orders of magnitude of margin.
constexpr double kRoundTripPixelTol = 1e-9;
constexpr double kRoundTripRayTol = 1e-9;
// Two algebraically equal formulas evaluated in a different order.
constexpr double kSameFormulaTolPx = 1e-9;
// Central differences with a relative step of 1e-6: ~1e-9 relative error.
constexpr double kDerivativeRelTol = 1e-6;
constexpr double kCentralDifferenceRelStep = 1e-6;

// A fisheye on a 1280x1024 sensor (Kalibr-like values): the image corners are
// at about 109 degrees from the axis, the valid cone ends at 122 degrees.
std::vector<double> FisheyeParams() {
  return {380.0, 379.0, 641.5, 510.5, -0.2, 0.6};
}
constexpr int kWidth = 1280;
constexpr int kHeight = 1024;

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(DoubleSphere, UnprojectProjectRoundTripOverTheImage) {
  const std::vector<double> params = FisheyeParams();
  int num_beyond_90_deg = 0, num_valid = 0;
  constexpr int kStep = 16;  // px
  for (int v = 0; v < kHeight; v += kStep) {
    for (int u = 0; u < kWidth; u += kStep) {
      const Eigen::Vector2d pixel(u, v);
      Eigen::Vector3d ray;
      ASSERT_TRUE(
          Unproject(CameraModelType::kDoubleSphere, params.data(), pixel, &ray))
          << pixel.transpose();
      ++num_valid;
      EXPECT_NEAR(ray.norm(), 1.0, kRoundTripRayTol);
      if (ray.z() < 0.0) ++num_beyond_90_deg;
      Eigen::Vector2d back;
      ASSERT_TRUE(
          Project(CameraModelType::kDoubleSphere, params.data(), ray, &back));
      EXPECT_LT((back - pixel).norm(), kRoundTripPixelTol) << pixel.transpose();
    }
  }
  // The corners of this image are seen at more than 90 degrees.
  std::cout << num_beyond_90_deg << " of " << num_valid
            << " grid pixels beyond 90 degrees\n";
  EXPECT_GT(num_beyond_90_deg, 100) << "of " << num_valid;
}

TEST(DoubleSphere, ProjectUnprojectRoundTripOverTheValidCone) {
  const std::vector<double> params = FisheyeParams();
  // w1 = (1 - 0.6) / 0.6, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1): the
  // valid cone is theta < acos(-w2).
  const double w1 = 0.4 / 0.6;
  const double w2 = (w1 - 0.2) / std::sqrt(2.0 * w1 * -0.2 + 0.04 + 1.0);
  const double max_theta = std::acos(-w2);
  EXPECT_GT(max_theta, kPi / 2.0);
  std::uniform_real_distribution<double> theta_of(0.0, max_theta - 1e-3);
  std::uniform_real_distribution<double> phi_of(-kPi, kPi);
  std::uniform_real_distribution<double> range_of(0.1, 20.0);
  for (int i = 0; i < 2000; ++i) {
    const double theta = theta_of(Random());
    const double phi = phi_of(Random());
    const Eigen::Vector3d p =
        range_of(Random()) * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                             std::sin(theta) * std::sin(phi),
                                             std::cos(theta));
    Eigen::Vector2d pixel;
    ASSERT_TRUE(
        Project(CameraModelType::kDoubleSphere, params.data(), p, &pixel))
        << p.transpose();
    Eigen::Vector3d ray;
    ASSERT_TRUE(
        Unproject(CameraModelType::kDoubleSphere, params.data(), pixel, &ray))
        << "theta " << theta;
    EXPECT_LT(AngleBetween(ray, p), kRoundTripRayTol) << "theta " << theta;
  }
}

TEST(DoubleSphere, InvalidPointsAndPixelsAreRefused) {
  const std::vector<double> params = FisheyeParams();
  const double w1 = 0.4 / 0.6;
  const double w2 = (w1 - 0.2) / std::sqrt(2.0 * w1 * -0.2 + 0.04 + 1.0);
  const double max_theta = std::acos(-w2);  // 122 degrees
  const Eigen::Vector2d untouched(-7.0, -7.0);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(
            std::sin(max_theta + 0.01), 0.0, std::cos(max_theta + 0.01)),
        Eigen::Vector3d(0.0, 0.0, -1.0),
        Eigen::Vector3d(0.1, 0.0, -1.0),
        Eigen::Vector3d(0.0, 0.0, 0.0)}) {
    Eigen::Vector2d pixel = untouched;
    EXPECT_FALSE(
        Project(CameraModelType::kDoubleSphere, params.data(), p, &pixel))
        << p.transpose();
    EXPECT_EQ(pixel, untouched);
    // With Jets, which compare by value.
    using Jet = ceres::Jet<double, 3>;
    std::vector<Jet> jet_params(params.begin(), params.end());
    const Jet jet_p[3] = {Jet(p.x(), 0), Jet(p.y(), 1), Jet(p.z(), 2)};
    Jet jet_pixel[2];
    EXPECT_FALSE(
        DoubleSphereModel::Project(jet_params.data(), jet_p, jet_pixel));
  }
  // Just inside the cone is valid.
  Eigen::Vector2d pixel;
  EXPECT_TRUE(
      Project(CameraModelType::kDoubleSphere,
              params.data(),
              Eigen::Vector3d(
                  std::sin(max_theta - 0.01), 0.0, std::cos(max_theta - 0.01)),
              &pixel));
  // alpha > 0.5: pixels with r^2 > 1 / (2 alpha - 1) = 5 are outside the
  // lens' image.
  const Eigen::Vector3d untouched_ray(-7, -7, -7);
  Eigen::Vector3d ray = untouched_ray;
  const Eigen::Vector2d outside(params[2] + 2.3 * params[0], params[3]);
  EXPECT_FALSE(
      Unproject(CameraModelType::kDoubleSphere, params.data(), outside, &ray));
  EXPECT_EQ(ray, untouched_ray);
  // A zero focal length.
  std::vector<double> zero_f = params;
  zero_f[0] = 0.0;
  EXPECT_FALSE(Unproject(CameraModelType::kDoubleSphere,
                         zero_f.data(),
                         Eigen::Vector2d(10, 20),
                         &ray));
}

TEST(DoubleSphere, SpecialCasesOfThePaper) {
  std::uniform_real_distribution<double> xy_of(-1.0, 1.0);
  std::uniform_real_distribution<double> z_of(0.2, 3.0);
  const double f = 400.0, cx = 320.0, cy = 240.0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(xy_of(Random()), xy_of(Random()), z_of(Random()));
    const double d = p.norm();
    // xi = 0, alpha = 0: the pinhole.
    {
      const double ds[6] = {f, f, cx, cy, 0.0, 0.0};
      const double pinhole[4] = {f, f, cx, cy};
      double a[2], b[2];
      ASSERT_TRUE(DoubleSphereModel::Project(ds, p.data(), a));
      ASSERT_TRUE(PinholeModel::Project(pinhole, p.data(), b));
      EXPECT_NEAR(a[0], b[0], kSameFormulaTolPx);
      EXPECT_NEAR(a[1], b[1], kSameFormulaTolPx);
    }
    // alpha = 0: Mei's unified model, u = fx X / (xi d + Z) + cx.
    {
      const double xi = 0.8;
      const double ds[6] = {f, f, cx, cy, xi, 0.0};
      double a[2];
      ASSERT_TRUE(DoubleSphereModel::Project(ds, p.data(), a));
      EXPECT_NEAR(a[0], f * p.x() / (xi * d + p.z()) + cx, kSameFormulaTolPx);
      EXPECT_NEAR(a[1], f * p.y() / (xi * d + p.z()) + cy, kSameFormulaTolPx);
    }
    // xi = 0, alpha = 0.5: stereographic, radius 2 f tan(theta / 2).
    {
      const double ds[6] = {f, f, cx, cy, 0.0, 0.5};
      double a[2];
      ASSERT_TRUE(DoubleSphereModel::Project(ds, p.data(), a));
      const double theta = std::atan2(p.head<2>().norm(), p.z());
      const double radius = std::hypot(a[0] - cx, a[1] - cy);
      EXPECT_NEAR(radius, 2.0 * f * std::tan(theta / 2.0), kSameFormulaTolPx);
    }
  }
  // xi = 0, alpha = 0 refuses Z <= 0 as the pinhole does (w2 = 0).
  const double ds[6] = {f, f, cx, cy, 0.0, 0.0};
  const double behind[3] = {0.1, 0.1, -0.01};
  double pixel[2];
  EXPECT_FALSE(DoubleSphereModel::Project(ds, behind, pixel));
}

TEST(DoubleSphere, JetDerivativesMatchCentralDifferences) {
  constexpr int kN = 9;  // 6 parameters and the 3 point coordinates
  using Jet = ceres::Jet<double, kN>;
  const std::vector<double> params = FisheyeParams();
  std::uniform_real_distribution<double> theta_of(0.0, 2.0);  // to 115 deg
  std::uniform_real_distribution<double> phi_of(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const double theta = i == 0 ? 0.0 : theta_of(Random());  // the axis too
    const double phi = phi_of(Random());
    double x[kN];
    std::copy(params.begin(), params.end(), x);
    x[6] = 2.0 * std::sin(theta) * std::cos(phi);
    x[7] = 2.0 * std::sin(theta) * std::sin(phi);
    x[8] = 2.0 * std::cos(theta);
    Jet jet_x[kN];
    for (int k = 0; k < kN; ++k) jet_x[k] = Jet(x[k], k);
    Jet jet_pixel[2];
    ASSERT_TRUE(DoubleSphereModel::Project(jet_x, jet_x + 6, jet_pixel));
    for (int k = 0; k < kN; ++k) {
      const double h = kCentralDifferenceRelStep * (1.0 + std::abs(x[k]));
      double plus[kN], minus[kN];
      std::copy(x, x + kN, plus);
      std::copy(x, x + kN, minus);
      plus[k] += h;
      minus[k] -= h;
      double pixel_plus[2], pixel_minus[2];
      ASSERT_TRUE(DoubleSphereModel::Project(plus, plus + 6, pixel_plus));
      ASSERT_TRUE(DoubleSphereModel::Project(minus, minus + 6, pixel_minus));
      for (int r = 0; r < 2; ++r) {
        const double numeric = (pixel_plus[r] - pixel_minus[r]) / (2.0 * h);
        EXPECT_NEAR(jet_pixel[r].v[k],
                    numeric,
                    kDerivativeRelTol * (1.0 + std::abs(numeric)))
            << "theta " << theta << " variable " << k << " row " << r;
      }
    }
  }
  // float, as the thermal warp instantiates Project.
  const float float_params[6] = {380.0f, 379.0f, 641.5f, 510.5f, -0.2f, 0.6f};
  const float p[3] = {0.3f, -0.2f, 1.0f};
  float pixel[2];
  EXPECT_TRUE(DoubleSphereModel::Project(float_params, p, pixel));
}

TEST(DoubleSphere, RegistryEntry) {
  const CameraModelType type = CameraModelType::kDoubleSphere;
  EXPECT_EQ(CameraModelName(type), "double_sphere");
  EXPECT_EQ(CameraModelTypeFromName("double_sphere"), type);
  EXPECT_EQ(NumParams(type), 6);
  EXPECT_EQ(ParamNames(type),
            (std::vector<std::string>{"fx", "fy", "cx", "cy", "xi", "alpha"}));
  EXPECT_EQ(ParamIndex(type, "alpha"), DoubleSphereModel::kAlpha);
  EXPECT_FALSE(HasRosDistortionModel(type));
  EXPECT_TRUE(HasRosDistortionModel(CameraModelType::kKannalaBrandt4));
  EXPECT_EQ(RosDistortionModelName(type), "double_sphere");
  EXPECT_EQ(CameraModelTypeFromRosName("double_sphere"), type);
  const std::vector<double> params = FisheyeParams();
  EXPECT_EQ(OpenCVDistortion(type, params.data()),
            (std::vector<double>{-0.2, 0.6}));
  EXPECT_EQ(ParamsFromOpenCV(type, K(params.data()), {-0.2, 0.6}), params);
  EXPECT_FALSE(ParamsFromOpenCV(type, K(params.data()), {-0.2, 0.6, 0.0}));
  EXPECT_EQ(CameraModelNamesText(),
            "pinhole, radtan5, rational8, kannala_brandt4 or double_sphere");
}

// The seed's lens fit: a double sphere fitted to a Kannala-Brandt lens that
// is itself a double sphere (the KB coefficients of the typical double sphere,
// by least squares here in the test) reproduces the lens's pixels.
TEST(DoubleSphere, SeedFromKannalaBrandtMatchesTheLens) {
  // The KB lens: the one kannala_brandt4 defaults to in calib_synth.
  const auto& kb = KannalaBrandt4Model::kTypicalParams640x480;
  double ds[6];
  ASSERT_TRUE(DoubleSphereModel::ParamsFromSeed(kb.data(), {640, 480}, ds));
  EXPECT_EQ(ds[2], kb[2]);
  EXPECT_EQ(ds[3], kb[3]);
  // Over the image, the two lenses see every pixel's ray within 0.5 px.
  constexpr double kSeedFitTolPx = 0.5;
  double worst = 0.0;
  for (int v = 0; v < 480; v += 20) {
    for (int u = 0; u < 640; u += 20) {
      double ray[3];
      const double pixel[2] = {double(u), double(v)};
      ASSERT_TRUE(KannalaBrandt4Model::Unproject(kb.data(), pixel, ray));
      double back[2];
      ASSERT_TRUE(DoubleSphereModel::Project(ds, ray, back));
      worst = std::max(worst, std::hypot(back[0] - u, back[1] - v));
    }
  }
  std::cout << "seed fit: xi " << ds[4] << " alpha " << ds[5] << " fx " << ds[0]
            << ", worst pixel " << worst << " px\n";
  EXPECT_LT(worst, kSeedFitTolPx);
  // A seed covering less than a degree is refused.
  const double tiny[8] = {1e6, 1e6, 319.5, 239.5, 0.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(DoubleSphereModel::ParamsFromSeed(tiny, {640, 480}, ds));
}

}  // namespace
}  // namespace calib
