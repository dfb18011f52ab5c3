#include "core/camera/camera_model.h"
#include "core/camera/kannala_brandt4.h"
#include "core/camera/pinhole.h"
#include "core/camera/radtan5.h"
#include "core/camera/rational8.h"
#include "tests/testing/random.h"

#include <ceres/jet.h>
#include <glog/logging.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// Our projection and OpenCV's evaluate the same formula in a different order:
// round-off of O(1e3) px values, with margin.
constexpr double kOpenCVAgreementTolPx = 1e-9;
// Newton stops at a residual of 1e-13 (normalized) and then round-off: rays to
// 1e-9 and pixels to 1e-9 px leave two orders of magnitude of margin.
constexpr double kRoundTripRayTol = 1e-9;
constexpr double kRoundTripPixelTol = 1e-9;
// The Jet's value is computed by the same operations as the double's.
constexpr double kJetValueTol = 1e-12;
// Central differences with a relative step of 1e-6 are exact to about
// h^2 f''' + eps f / h ~ 1e-9 relative; 1e-6 is the contract of the brief.
constexpr double kDerivativeRelTol = 1e-6;
constexpr double kCentralDifferenceRelStep = 1e-6;
constexpr int kNumRandomPoints = 2000;
constexpr int kNumJetPoints = 100;
constexpr double kPi = 3.14159265358979323846;

// A model with realistic parameters and the size of the image it belongs to.
struct ModelCase {
  CameraModelType type;
  std::vector<double> params;
  int width;
  int height;
};

// A 640x480 webcam with noticeable barrel distortion (values of the order of
// the OpenCV sample images left*.jpg).
ModelCase Radtan5Case() {
  return {CameraModelType::kRadtan5,
          {535.2, 534.8, 322.1, 241.7, -0.28, 0.07, 1e-4, -2e-4, -0.01},
          640,
          480};
}

ModelCase PinholeCase() {
  return {CameraModelType::kPinhole, {535.2, 534.8, 322.1, 241.7}, 640, 480};
}

// A wide-angle lens (about 100 degrees across the diagonal) as
// CALIB_RATIONAL_MODEL fits it.
ModelCase Rational8Case() {
  return {CameraModelType::kRational8,
          {480.3,
           479.8,
           319.2,
           240.6,
           0.35,
           -0.02,
           2e-4,
           -1e-4,
           0.001,
           0.68,
           0.05,
           0.004},
          640,
          480};
}

// A 180-degree fisheye on a 1280x1024 sensor: the image circle at 90 degrees
// (radius ~615 px) slightly exceeds the image width, the image corners are at
// about 120 degrees from the axis (rays with Z < 0); theta_d(theta) is
// monotonic up to 159 degrees.
ModelCase KannalaBrandt4Case() {
  return {CameraModelType::kKannalaBrandt4,
          {381.2, 380.6, 639.5, 511.5, 0.02, -0.005, 0.001, -0.0001},
          1280,
          1024};
}

std::vector<ModelCase> AllCases() {
  return {PinholeCase(), Radtan5Case(), Rational8Case(), KannalaBrandt4Case()};
}

bool IsPerspective(CameraModelType type) {
  return type != CameraModelType::kKannalaBrandt4;
}

// A pixel uniform over the whole image, edges included: x in [-0.5, W - 0.5].
Eigen::Vector2d RandomPixel(const ModelCase& c) {
  std::uniform_real_distribution<double> u(-0.5, c.width - 0.5);
  std::uniform_real_distribution<double> v(-0.5, c.height - 0.5);
  return Eigen::Vector2d(u(Random()), v(Random()));
}

// A point seen somewhere in the image, 0.2 to 20 m away, Z > 0 (OpenCV's
// fisheye cannot project Z <= 0, see KannalaBrandt4Model).
Eigen::Vector3d RandomPointInView(const ModelCase& c) {
  std::uniform_real_distribution<double> distance(0.2, 20.0);
  Eigen::Vector3d ray;
  do {
    CHECK(Unproject(c.type, c.params.data(), RandomPixel(c), &ray));
  } while (!(ray.z() > 1e-3));
  return distance(Random()) * ray.normalized();
}

// The ray the models' Unproject returns for a point: z = 1 (perspective) or
// unit (fisheye).
Eigen::Vector3d RayOf(CameraModelType type, const Eigen::Vector3d& p) {
  return IsPerspective(type) ? Eigen::Vector3d(p / p.z()) : p.normalized();
}

// OpenCV's projection of points given in the camera frame (rvec = tvec = 0).
std::vector<cv::Point2d> OpenCVProject(const ModelCase& c,
                                       const std::vector<cv::Point3d>& points) {
  cv::Mat camera_matrix = cv::Mat::eye(3, 3, CV_64F);
  camera_matrix.at<double>(0, 0) = c.params[0];
  camera_matrix.at<double>(1, 1) = c.params[1];
  camera_matrix.at<double>(0, 2) = c.params[2];
  camera_matrix.at<double>(1, 2) = c.params[3];
  const std::vector<double> distortion =
      OpenCVDistortion(c.type, c.params.data());
  const cv::Vec3d rvec(0.0, 0.0, 0.0);
  const cv::Vec3d tvec(0.0, 0.0, 0.0);
  std::vector<cv::Point2d> pixels;
  if (IsPerspective(c.type)) {
    cv::projectPoints(points, rvec, tvec, camera_matrix, distortion, pixels);
  } else {
    cv::fisheye::projectPoints(
        points, pixels, rvec, tvec, camera_matrix, distortion);
  }
  return pixels;
}

TEST(CameraModels, ProjectAgreesWithOpenCV) {
  for (const ModelCase& c : AllCases()) {
    std::vector<cv::Point3d> points;
    for (int i = 0; i < kNumRandomPoints; ++i) {
      const Eigen::Vector3d p = RandomPointInView(c);
      points.emplace_back(p.x(), p.y(), p.z());
    }
    // The optical axis and a point very close to it (the fisheye's series).
    points.emplace_back(0.0, 0.0, 1.0);
    points.emplace_back(1e-5, -2e-5, 1.0);
    const std::vector<cv::Point2d> expected = OpenCVProject(c, points);
    ASSERT_EQ(expected.size(), points.size());
    double max_error_px = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d pixel;
      ASSERT_TRUE(
          Project(c.type,
                  c.params.data(),
                  Eigen::Vector3d(points[i].x, points[i].y, points[i].z),
                  &pixel));
      max_error_px = std::max(
          max_error_px,
          (pixel - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
    }
    EXPECT_LE(max_error_px, kOpenCVAgreementTolPx) << CameraModelName(c.type);
    std::cout << CameraModelName(c.type) << ": max |ours - OpenCV| over "
              << points.size() << " points = " << max_error_px << " px\n";
  }
}

TEST(CameraModels, UnprojectInvertsProjectOverTheWholeImage) {
  constexpr int kGridX = 65;
  constexpr int kGridY = 49;
  for (const ModelCase& c : AllCases()) {
    double max_pixel_error = 0.0;
    double max_ray_error = 0.0;
    for (int i = 0; i < kGridX; ++i) {
      for (int j = 0; j < kGridY; ++j) {
        // Corners and edges of the image included.
        const Eigen::Vector2d pixel(-0.5 + c.width * i / (kGridX - 1.0),
                                    -0.5 + c.height * j / (kGridY - 1.0));
        Eigen::Vector3d ray;
        ASSERT_TRUE(Unproject(c.type, c.params.data(), pixel, &ray))
            << CameraModelName(c.type) << " " << pixel.transpose();
        if (IsPerspective(c.type)) {
          EXPECT_EQ(ray.z(), 1.0);
        } else {
          EXPECT_NEAR(ray.norm(), 1.0, kRoundTripRayTol);
        }
        Eigen::Vector2d reprojected;
        ASSERT_TRUE(Project(c.type, c.params.data(), ray, &reprojected));
        max_pixel_error =
            std::max(max_pixel_error, (reprojected - pixel).norm());

        // And the other way round: the ray of a point at an arbitrary depth.
        const Eigen::Vector3d p = std::exp(3.0 * (i - j) / kGridX) * ray;
        Eigen::Vector2d projected;
        ASSERT_TRUE(Project(c.type, c.params.data(), p, &projected));
        Eigen::Vector3d ray_of_p;
        ASSERT_TRUE(Unproject(c.type, c.params.data(), projected, &ray_of_p));
        max_ray_error =
            std::max(max_ray_error, (ray_of_p - RayOf(c.type, p)).norm());
      }
    }
    EXPECT_LE(max_pixel_error, kRoundTripPixelTol) << CameraModelName(c.type);
    EXPECT_LE(max_ray_error, kRoundTripRayTol) << CameraModelName(c.type);
    std::cout << CameraModelName(c.type) << ": over a " << kGridX << "x"
              << kGridY << " grid, max |Project(Unproject(pixel)) - pixel| = "
              << max_pixel_error
              << " px, max |Unproject(Project(p)) - ray| = " << max_ray_error
              << "\n";
  }
}

TEST(CameraModels, UnprojectOfProjectIsTheRayOfRandomPoints) {
  for (const ModelCase& c : AllCases()) {
    for (int i = 0; i < kNumRandomPoints; ++i) {
      const Eigen::Vector3d p = RandomPointInView(c);
      Eigen::Vector2d pixel;
      ASSERT_TRUE(Project(c.type, c.params.data(), p, &pixel));
      Eigen::Vector3d ray;
      ASSERT_TRUE(Unproject(c.type, c.params.data(), pixel, &ray));
      EXPECT_LE((ray - RayOf(c.type, p)).norm(), kRoundTripRayTol)
          << CameraModelName(c.type) << " " << p.transpose();
    }
  }
}

TEST(CameraModels, PixelConventionIsOpenCVs) {
  for (const ModelCase& c : AllCases()) {
    // The optical axis goes through (cx, cy).
    Eigen::Vector2d pixel;
    ASSERT_TRUE(
        Project(c.type, c.params.data(), Eigen::Vector3d(0, 0, 2), &pixel));
    EXPECT_EQ(pixel, Eigen::Vector2d(c.params[2], c.params[3]));
  }
  // A pinhole ray through the left edge of the image lands on x = -0.5.
  const ModelCase c = PinholeCase();
  const double x = (-0.5 - c.params[2]) / c.params[0];
  Eigen::Vector2d pixel;
  ASSERT_TRUE(
      Project(c.type, c.params.data(), Eigen::Vector3d(x, 0, 1), &pixel));
  EXPECT_NEAR(pixel.x(), -0.5, kRoundTripPixelTol);
}

// Project of Model with every parameter and point coordinate a Jet variable;
// compares value and derivative with the double version and central
// differences.
template <typename Model>
void ExpectJetMatchesCentralDifferences(const std::vector<double>& params,
                                        const Eigen::Vector3d& p) {
  constexpr int kN = Model::kNumParams + 3;
  using Jet = ceres::Jet<double, kN>;
  ASSERT_EQ(static_cast<int>(params.size()), Model::kNumParams);
  std::vector<double> x(params);
  x.insert(x.end(), p.data(), p.data() + 3);

  std::vector<Jet> jet_x(kN);
  for (int i = 0; i < kN; ++i) jet_x[i] = Jet(x[i], i);
  Jet jet_pixel[2];
  ASSERT_TRUE(Model::Project(
      jet_x.data(), jet_x.data() + Model::kNumParams, jet_pixel));

  double pixel[2];
  ASSERT_TRUE(Model::Project(x.data(), x.data() + Model::kNumParams, pixel));
  for (int r = 0; r < 2; ++r) {
    EXPECT_NEAR(
        jet_pixel[r].a, pixel[r], kJetValueTol * (1 + std::abs(pixel[r])));
  }

  for (int i = 0; i < kN; ++i) {
    const double h = kCentralDifferenceRelStep * std::max(1.0, std::abs(x[i]));
    std::vector<double> plus(x);
    std::vector<double> minus(x);
    plus[i] += h;
    minus[i] -= h;
    double pixel_plus[2];
    double pixel_minus[2];
    ASSERT_TRUE(Model::Project(
        plus.data(), plus.data() + Model::kNumParams, pixel_plus));
    ASSERT_TRUE(Model::Project(
        minus.data(), minus.data() + Model::kNumParams, pixel_minus));
    for (int r = 0; r < 2; ++r) {
      const double numeric = (pixel_plus[r] - pixel_minus[r]) / (2 * h);
      const double analytic = jet_pixel[r].v[i];
      EXPECT_TRUE(std::isfinite(analytic));
      EXPECT_NEAR(analytic,
                  numeric,
                  kDerivativeRelTol * std::max(1.0, std::abs(analytic)))
          << "d pixel[" << r << "] / d x[" << i << "] at " << p.transpose();
    }
  }
}

template <typename Model>
void ExpectJetMatchesCentralDifferencesInView(const ModelCase& c) {
  for (int i = 0; i < kNumJetPoints; ++i) {
    ExpectJetMatchesCentralDifferences<Model>(c.params, RandomPointInView(c));
  }
}

TEST(CameraModels, JetDerivativeMatchesCentralDifferences) {
  ExpectJetMatchesCentralDifferencesInView<PinholeModel>(PinholeCase());
  ExpectJetMatchesCentralDifferencesInView<Radtan5Model>(Radtan5Case());
  ExpectJetMatchesCentralDifferencesInView<Rational8Model>(Rational8Case());
  ExpectJetMatchesCentralDifferencesInView<KannalaBrandt4Model>(
      KannalaBrandt4Case());
}

TEST(KannalaBrandt4, JetIsFiniteAndSmoothOnAndNearTheOpticalAxis) {
  const ModelCase c = KannalaBrandt4Case();
  // On the axis, next to it, on both sides of the series' threshold, and
  // behind the image plane (Z = 0, Z < 0).
  const double edge = std::sqrt(KannalaBrandt4Model::kSeriesTanThetaSquared);
  const std::vector<Eigen::Vector3d> points = {
      {0.0, 0.0, 1.0},
      {0.0, 0.0, 0.3},
      {1e-9, 0.0, 1.0},
      {-3e-7, 2e-7, 2.0},
      {edge * (1 - 1e-9), 0.0, 1.0},
      {edge * (1 + 1e-9), 0.0, 1.0},
      {0.6 * edge, 0.8 * edge * (1 + 1e-9), 1.0},
      {1.0, 0.5, 0.0},
      {0.3, -0.4, -0.5},
  };
  for (const Eigen::Vector3d& p : points) {
    ExpectJetMatchesCentralDifferences<KannalaBrandt4Model>(c.params, p);
  }

  // The value and derivative just inside and just outside the series agree.
  using Jet = ceres::Jet<double, 3>;
  Jet jet_params[KannalaBrandt4Model::kNumParams];
  for (int i = 0; i < KannalaBrandt4Model::kNumParams; ++i) {
    jet_params[i] = Jet(c.params[i]);
  }
  Jet inside[2];
  Jet outside[2];
  const Jet p_inside[3] = {
      Jet(edge * (1 - 1e-15), 0), Jet(0.0, 1), Jet(1.0, 2)};
  const Jet p_outside[3] = {
      Jet(edge * (1 + 1e-15), 0), Jet(0.0, 1), Jet(1.0, 2)};
  ASSERT_TRUE(KannalaBrandt4Model::Project(jet_params, p_inside, inside));
  ASSERT_TRUE(KannalaBrandt4Model::Project(jet_params, p_outside, outside));
  // Two evaluations 2e-17 rad apart, by two formulas each exact to round-off
  // (relative to fx: ~1e-13 px, ~1e-13 px/m).
  constexpr double kSeriesSeamTol = 1e-15;
  for (int r = 0; r < 2; ++r) {
    EXPECT_NEAR(inside[r].a, outside[r].a, kSeriesSeamTol * c.params[0]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(
          inside[r].v[k], outside[r].v[k], kSeriesSeamTol * c.params[0]);
    }
  }
}

TEST(KannalaBrandt4, ProjectsBehindTheImagePlaneButNotTheNegativeAxis) {
  const ModelCase c = KannalaBrandt4Case();
  Eigen::Vector2d pixel;
  // theta = 120 degrees, a ray this lens sees (the image corners are there).
  const double theta = 120.0 * kPi / 180.0;
  const Eigen::Vector3d p(
      std::sin(theta) * 0.6, std::sin(theta) * 0.8, std::cos(theta));
  ASSERT_TRUE(Project(c.type, c.params.data(), p, &pixel));
  Eigen::Vector3d ray;
  ASSERT_TRUE(Unproject(c.type, c.params.data(), pixel, &ray));
  EXPECT_LE((ray - p).norm(), kRoundTripRayTol);
  // Z = 0: theta = 90 degrees.
  ASSERT_TRUE(
      Project(c.type, c.params.data(), Eigen::Vector3d(1, 0, 0), &pixel));
  EXPECT_GT(pixel.x(), c.params[2]);
  // The negative optical axis and the origin have no pixel.
  const Eigen::Vector2d untouched(-7.0, -7.0);
  pixel = untouched;
  EXPECT_FALSE(
      Project(c.type, c.params.data(), Eigen::Vector3d(0, 0, -1), &pixel));
  EXPECT_FALSE(
      Project(c.type, c.params.data(), Eigen::Vector3d(0, 0, 0), &pixel));
  EXPECT_EQ(pixel, untouched);
}

// What cv::fisheye::projectPoints does with Z < 0: it divides by Z first, so
// it returns the pixel of the mirror image -p (theta = pi - the true angle, the
// direction in the image reversed). Documented in kannala_brandt4.h.
TEST(KannalaBrandt4, OpenCVProjectsPointsBehindTheImagePlaneAsTheirMirror) {
  const ModelCase c = KannalaBrandt4Case();
  const Eigen::Vector3d p(0.6, 0.5, -0.4);
  const std::vector<cv::Point2d> opencv =
      OpenCVProject(c, {cv::Point3d(p.x(), p.y(), p.z())});
  ASSERT_EQ(opencv.size(), 1u);
  Eigen::Vector2d ours;
  Eigen::Vector2d ours_of_mirror;
  ASSERT_TRUE(Project(c.type, c.params.data(), p, &ours));
  ASSERT_TRUE(Project(c.type, c.params.data(), -p, &ours_of_mirror));
  const Eigen::Vector2d opencv_pixel(opencv[0].x, opencv[0].y);
  EXPECT_LE((opencv_pixel - ours_of_mirror).norm(), kOpenCVAgreementTolPx);
  EXPECT_GT((opencv_pixel - ours).norm(), 100.0);
}

TEST(CameraModels, PerspectiveProjectFailsBehindTheCamera) {
  for (const ModelCase& c : AllCases()) {
    if (!IsPerspective(c.type)) continue;
    const Eigen::Vector2d untouched(-7.0, -7.0);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.1, 0.2, -1.0),
                                     Eigen::Vector3d(0.0, 0.0, -1e-12),
                                     Eigen::Vector3d(0.3, -0.1, 0.0),
                                     Eigen::Vector3d(0.0, 0.0, 0.0)}) {
      Eigen::Vector2d pixel = untouched;
      EXPECT_FALSE(Project(c.type, c.params.data(), p, &pixel))
          << CameraModelName(c.type) << " " << p.transpose();
      EXPECT_EQ(pixel, untouched);
    }
    // Also with Jets, which compare by value.
    using Jet = ceres::Jet<double, 2>;
    std::vector<Jet> jet_params(c.params.begin(), c.params.end());
    const Jet p[3] = {Jet(0.1, 0), Jet(0.2, 1), Jet(-1.0)};
    Jet pixel[2];
    bool ok = true;
    switch (c.type) {
      case CameraModelType::kPinhole:
        ok = PinholeModel::Project(jet_params.data(), p, pixel);
        break;
      case CameraModelType::kRadtan5:
        ok = Radtan5Model::Project(jet_params.data(), p, pixel);
        break;
      case CameraModelType::kRational8:
        ok = Rational8Model::Project(jet_params.data(), p, pixel);
        break;
      case CameraModelType::kKannalaBrandt4:
      case CameraModelType::kDoubleSphere:
        break;
    }
    EXPECT_FALSE(ok) << CameraModelName(c.type);
  }
}

TEST(CameraModels, UnprojectFailsBeyondTheInvertiblePartOfTheLens) {
  // radtan5: r_d(r) = r (1 - 0.28 r^2 + 0.07 r^4 - 0.01 r^6) peaks near
  // r_d = 0.92; a pixel at r_d = 1.5 has no preimage.
  {
    const ModelCase c = Radtan5Case();
    const Eigen::Vector2d pixel(c.params[2] + 1.5 * c.params[0], c.params[3]);
    const Eigen::Vector3d untouched(-7, -7, -7);
    Eigen::Vector3d ray = untouched;
    EXPECT_FALSE(Unproject(c.type, c.params.data(), pixel, &ray));
    EXPECT_EQ(ray, untouched);
  }
  // kannala_brandt4: theta_d(theta) peaks at 2.67 (159 degrees).
  {
    const ModelCase c = KannalaBrandt4Case();
    const Eigen::Vector2d pixel(c.params[2], c.params[3] + 3.0 * c.params[1]);
    Eigen::Vector3d ray;
    EXPECT_FALSE(Unproject(c.type, c.params.data(), pixel, &ray));
  }
  // A zero focal length.
  for (const ModelCase& c : AllCases()) {
    std::vector<double> params = c.params;
    params[0] = 0.0;
    Eigen::Vector3d ray;
    EXPECT_FALSE(
        Unproject(c.type, params.data(), Eigen::Vector2d(10, 20), &ray))
        << CameraModelName(c.type);
  }
}

TEST(CameraModels, NamesRoundTrip) {
  const std::vector<std::string> names = {
      "pinhole", "radtan5", "rational8", "kannala_brandt4"};
  const std::vector<std::string> ros_names = {
      "plumb_bob", "plumb_bob", "rational_polynomial", "equidistant"};
  const std::vector<int> num_params = {4, 9, 12, 8};
  for (int i = 0; i < 4; ++i) {
    const CameraModelType type = kAllCameraModelTypes[i];
    EXPECT_EQ(CameraModelName(type), names[i]);
    EXPECT_EQ(CameraModelTypeFromName(names[i]), type);
    EXPECT_EQ(RosDistortionModelName(type), ros_names[i]);
    EXPECT_EQ(NumParams(type), num_params[i]);
    const std::vector<std::string> param_names = ParamNames(type);
    ASSERT_EQ(static_cast<int>(param_names.size()), NumParams(type));
    for (int k = 0; k < NumParams(type); ++k) {
      EXPECT_EQ(ParamIndex(type, param_names[k]), k);
    }
  }
  EXPECT_EQ(CameraModelTypeFromRosName("plumb_bob"), CameraModelType::kRadtan5);
  EXPECT_EQ(CameraModelTypeFromRosName("rational_polynomial"),
            CameraModelType::kRational8);
  EXPECT_EQ(CameraModelTypeFromRosName("equidistant"),
            CameraModelType::kKannalaBrandt4);
  EXPECT_EQ(CameraModelTypeFromRosName("fisheye"), std::nullopt);
  EXPECT_EQ(CameraModelTypeFromName("Radtan5"), std::nullopt);
  EXPECT_EQ(CameraModelTypeFromName(""), std::nullopt);
  EXPECT_EQ(CameraModelTypeFromName("plumb_bob"), std::nullopt);

  EXPECT_EQ(ParamNames(CameraModelType::kRadtan5),
            (std::vector<std::string>{
                "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"}));
  EXPECT_EQ(ParamNames(CameraModelType::kKannalaBrandt4),
            (std::vector<std::string>{
                "fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"}));
  EXPECT_EQ(ParamIndex(CameraModelType::kRadtan5, "k3"), Radtan5Model::kK3);
  EXPECT_EQ(ParamIndex(CameraModelType::kRadtan5, "p1"), Radtan5Model::kP1);
  EXPECT_EQ(ParamIndex(CameraModelType::kRational8, "k6"), Rational8Model::kK6);
  EXPECT_EQ(ParamIndex(CameraModelType::kKannalaBrandt4, "k4"),
            KannalaBrandt4Model::kK4);
  EXPECT_EQ(ParamIndex(CameraModelType::kRadtan5, "k4"), std::nullopt);
  EXPECT_EQ(ParamIndex(CameraModelType::kPinhole, "k1"), std::nullopt);
}

TEST(CameraModels, OpenCVCoefficientsRoundTrip) {
  for (const ModelCase& c : AllCases()) {
    const Eigen::Matrix3d camera_matrix = K(c.params.data());
    EXPECT_EQ(camera_matrix(0, 0), c.params[0]);
    EXPECT_EQ(camera_matrix(1, 1), c.params[1]);
    EXPECT_EQ(camera_matrix(0, 2), c.params[2]);
    EXPECT_EQ(camera_matrix(1, 2), c.params[3]);
    EXPECT_EQ(camera_matrix(0, 1), 0.0);
    EXPECT_EQ(camera_matrix.row(2), Eigen::RowVector3d(0, 0, 1));
    const std::vector<double> distortion =
        OpenCVDistortion(c.type, c.params.data());
    EXPECT_EQ(ParamsFromOpenCV(c.type, camera_matrix, distortion), c.params)
        << CameraModelName(c.type);
  }
  const Eigen::Matrix3d camera_matrix = K(Radtan5Case().params.data());
  EXPECT_EQ(
      OpenCVDistortion(CameraModelType::kRadtan5, Radtan5Case().params.data()),
      (std::vector<double>{-0.28, 0.07, 1e-4, -2e-4, -0.01}));
  EXPECT_EQ(
      OpenCVDistortion(CameraModelType::kPinhole, PinholeCase().params.data()),
      std::vector<double>(5, 0.0));
  // OpenCV's shorter and longer vectors, when the model represents them.
  const std::vector<double> four = {-0.28, 0.07, 1e-4, -2e-4};
  auto params =
      ParamsFromOpenCV(CameraModelType::kRadtan5, camera_matrix, four);
  ASSERT_TRUE(params.has_value());
  EXPECT_EQ((*params)[Radtan5Model::kK3], 0.0);
  params = ParamsFromOpenCV(CameraModelType::kRational8, camera_matrix, four);
  ASSERT_TRUE(params.has_value());
  EXPECT_EQ(static_cast<int>(params->size()), Rational8Model::kNumParams);
  std::vector<double> fourteen(14, 0.0);
  fourteen[0] = -0.2;
  EXPECT_TRUE(
      ParamsFromOpenCV(CameraModelType::kRadtan5, camera_matrix, fourteen));
  fourteen[10] = 1e-3;  // a thin-prism term
  EXPECT_FALSE(
      ParamsFromOpenCV(CameraModelType::kRational8, camera_matrix, fourteen));
  EXPECT_FALSE(ParamsFromOpenCV(
      CameraModelType::kRadtan5, camera_matrix, std::vector<double>(3, 0.0)));
  EXPECT_FALSE(ParamsFromOpenCV(CameraModelType::kKannalaBrandt4,
                                camera_matrix,
                                {0.1, 0.0, 0.0, 0.0, 0.0}));
  EXPECT_FALSE(
      ParamsFromOpenCV(CameraModelType::kPinhole, camera_matrix, four));
  EXPECT_TRUE(ParamsFromOpenCV(CameraModelType::kPinhole, camera_matrix, {}));
  Eigen::Matrix3d skewed = camera_matrix;
  skewed(0, 1) = 0.5;
  EXPECT_FALSE(ParamsFromOpenCV(CameraModelType::kRadtan5, skewed, four));
  // A radtan5 is a rational8 with k4 = k5 = k6 = 0.
  const ModelCase r5 = Radtan5Case();
  const auto as_rational =
      ParamsFromOpenCV(CameraModelType::kRational8,
                       camera_matrix,
                       OpenCVDistortion(r5.type, r5.params.data()));
  ASSERT_TRUE(as_rational.has_value());
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p = RandomPointInView(r5);
    Eigen::Vector2d a, b;
    ASSERT_TRUE(Project(r5.type, r5.params.data(), p, &a));
    ASSERT_TRUE(
        Project(CameraModelType::kRational8, as_rational->data(), p, &b));
    EXPECT_NEAR((a - b).norm(), 0.0, kOpenCVAgreementTolPx);
  }
}

}  // namespace
}  // namespace calib
