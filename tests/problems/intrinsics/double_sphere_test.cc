// Calibrate() with the double-sphere model on synthetic corners from
// core/synthetic: the ground truth recovered within the reported sigmas.
#include "core/camera/double_sphere.h"

#include "core/synthetic/board_images.h"
#include "problems/intrinsics/intrinsics.h"
#include "tests/testing/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace calib::intrinsics {
namespace {

const Eigen::Vector2i kImageSize(640, 480);

// The typical double sphere (fx = fy = 250, xi = -0.2, alpha = 0.6: about 150
// degrees across the diagonal).
std::vector<double> Truth() {
  const auto& p = DoubleSphereModel::kTypicalParams640x480;
  return std::vector<double>(p.begin(), p.end());
}

// `num_views` views of a 9x6 board (25 mm) placed by RandomBoardPoses, with
// Gaussian corner noise of noise_px per axis.
std::vector<View> SyntheticViews(const std::vector<double>& truth,
                                 int num_views,
                                 double noise_px) {
  const PlanarBoard board{9, 6, 0.025};
  RandomBoardPoseOptions options;
  options.num_poses = num_views;
  const auto poses = RandomBoardPoses(CameraModelType::kDoubleSphere,
                                      truth,
                                      kImageSize,
                                      board,
                                      options,
                                      &testing::Random());
  CHECK(poses);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<View> views;
  for (size_t v = 0; v < poses->size(); ++v) {
    std::vector<Eigen::Vector2d> pixels;
    CHECK(ProjectBoardCorners(
        CameraModelType::kDoubleSphere, truth, board, (*poses)[v], &pixels));
    View view;
    view.name = "view" + std::to_string(v);
    for (size_t id = 0; id < pixels.size(); ++id) {
      view.ids.push_back(static_cast<int>(id));
      view.pixels.push_back(
          pixels[id] +
          Eigen::Vector2d(noise(testing::Random()), noise(testing::Random())));
    }
    views.push_back(view);
  }
  return views;
}

PlanarBoard NineBySix() { return PlanarBoard{9, 6, 0.025}; }

TEST(CalibrateDoubleSphere, NoiseFreeCornersGiveTheTruth) {
  const std::vector<double> truth = Truth();
  Options options;
  options.model = CameraModelType::kDoubleSphere;
  const Result result = Calibrate(
      NineBySix(), SyntheticViews(truth, 15, 0.0), kImageSize, options);
  ASSERT_TRUE(result.ok) << result.message;
  // Noise-free data: the optimum is the truth, to the solver's tolerances.
  constexpr double kNoiseFreeRmsPx = 1e-6;
  constexpr double kNoiseFreeRelTol = 1e-6;
  EXPECT_LT(result.refined.rms_error_px, kNoiseFreeRmsPx);
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(result.refined.params[i],
                truth[i],
                kNoiseFreeRelTol * std::max(1.0, std::abs(truth[i])))
        << ParamNames(CameraModelType::kDoubleSphere)[i];
  }
  EXPECT_TRUE(result.distortion_monotonic);
  EXPECT_TRUE(result.invertible_over_image);
}

TEST(CalibrateDoubleSphere, RecoversTheTruthWithinFourReportedSigmas) {
  // 25 views, 0.3 px Gaussian noise per axis on every corner.
  constexpr double kNoisePx = 0.3;
  constexpr double kSigmas = 4.0;
  const std::vector<double> truth = Truth();
  Options options;
  options.model = CameraModelType::kDoubleSphere;
  const Result result = Calibrate(
      NineBySix(), SyntheticViews(truth, 25, kNoisePx), kImageSize, options);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.refined.covariance.rows(), 6);
  for (size_t i = 0; i < truth.size(); ++i) {
    const double sigma = std::sqrt(result.refined.covariance(i, i));
    EXPECT_GT(sigma, 0.0);
    std::cout << ParamNames(CameraModelType::kDoubleSphere)[i] << ": error "
              << result.refined.params[i] - truth[i] << " = "
              << (result.refined.params[i] - truth[i]) / sigma
              << " sigma (sigma " << sigma << ")\n";
    EXPECT_NEAR(result.refined.params[i], truth[i], kSigmas * sigma)
        << ParamNames(CameraModelType::kDoubleSphere)[i] << " sigma " << sigma;
  }
  // The residual sigma estimates the noise: ~2700 degrees of freedom give a
  // relative standard error of 1.4 %; 10 % is seven of them.
  EXPECT_NEAR(result.sigma_px, kNoisePx, 0.1 * kNoisePx);
  // The seed (a Kannala-Brandt fit converted to a double sphere) is close
  // enough that its RMS is within a few px.
  EXPECT_LT(result.closed_form.rms_error_px, 5.0);
}

}  // namespace
}  // namespace calib::intrinsics
