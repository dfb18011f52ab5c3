#include "problems/intrinsics/intrinsics.h"

#include "tests/testing/random.h"

#include <Eigen/Eigenvalues>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace calib::intrinsics {
namespace {

using ::testing::HasSubstr;

const Eigen::Vector2i kImageSize(640, 480);
// A laptop-like camera with barrel distortion (radtan5).
const std::vector<double> kTruth = {
    520.0, 515.0, 322.0, 241.0, -0.25, 0.08, 0.001, -0.0005, 0.0};

PlanarBoard NineBySix() { return PlanarBoard{9, 6, 0.025}; }

// camera_from_board of a board held in front of the camera: its centre on a
// random ray through the image at 0.3-0.55 m, tilted up to 40 deg about a
// random in-plane axis and rolled up to 30 deg; redrawn until every corner
// projects at least 15 px inside the image.
std::vector<Rigid3> RandomPoses(CameraModelType type,
                                const std::vector<double>& params,
                                const PlanarBoard& board,
                                int count) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d centre((board.cols - 1) * board.square_m / 2,
                               (board.rows - 1) * board.square_m / 2,
                               0.0);
  std::vector<Rigid3> poses;
  while (static_cast<int>(poses.size()) < count) {
    const double u = 60 + unit(testing::Random()) * (kImageSize.x() - 120);
    const double v = 60 + unit(testing::Random()) * (kImageSize.y() - 120);
    Eigen::Vector3d ray;
    if (!Unproject(type, params.data(), Eigen::Vector2d(u, v), &ray)) continue;
    const double depth = 0.3 + 0.25 * unit(testing::Random());
    const double axis_angle = 2 * M_PI * unit(testing::Random());
    const double tilt = (40.0 * unit(testing::Random())) * M_PI / 180;
    const double roll = (60.0 * unit(testing::Random()) - 30.0) * M_PI / 180;
    const Eigen::Quaterniond rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(
            tilt,
            Eigen::Vector3d(std::cos(axis_angle), std::sin(axis_angle), 0))) *
        Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d translation =
        depth * ray / ray.z() - rotation * centre;
    const Rigid3 pose(rotation, translation);
    bool inside = true;
    for (int id = 0; id < board.cols * board.rows && inside; ++id) {
      const Eigen::Vector2d p = board.Point(id);
      Eigen::Vector2d pixel;
      inside = Project(type,
                       params.data(),
                       pose * Eigen::Vector3d(p.x(), p.y(), 0),
                       &pixel) &&
               pixel.x() > 15 && pixel.y() > 15 &&
               pixel.x() < kImageSize.x() - 16 &&
               pixel.y() < kImageSize.y() - 16;
    }
    if (inside) poses.push_back(pose);
  }
  return poses;
}

std::vector<View> ViewsOf(CameraModelType type,
                          const std::vector<double>& params,
                          const PlanarBoard& board,
                          const std::vector<Rigid3>& poses,
                          double noise_px) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<View> views;
  for (size_t v = 0; v < poses.size(); ++v) {
    View view;
    view.name = "view" + std::to_string(v);
    for (int id = 0; id < board.cols * board.rows; ++id) {
      const Eigen::Vector2d p = board.Point(id);
      Eigen::Vector2d pixel;
      CHECK(Project(type,
                    params.data(),
                    poses[v] * Eigen::Vector3d(p.x(), p.y(), 0),
                    &pixel));
      pixel += noise_px * Eigen::Vector2d(noise(testing::Random()),
                                          noise(testing::Random()));
      view.ids.push_back(id);
      view.pixels.push_back(pixel);
    }
    views.push_back(view);
  }
  return views;
}

double Sigma(const Result& result, int i) {
  return std::sqrt(result.refined.covariance(i, i));
}

TEST(Calibrate, NoiseFreeDataGivesTheTruthForEveryModel) {
  struct Case {
    CameraModelType type;
    std::vector<double> params;
  };
  const std::vector<Case> cases = {
      {CameraModelType::kPinhole, {520, 515, 322, 241}},
      {CameraModelType::kRadtan5, kTruth},
      {CameraModelType::kRational8,
       {520,
        515,
        322,
        241,
        -0.25,
        0.08,
        0.001,
        -0.0005,
        0.01,
        0.02,
        -0.01,
        0.005}},
      {CameraModelType::kKannalaBrandt4,
       {300, 300, 322, 241, 0.05, -0.02, 0.01, -0.002}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(CameraModelName(c.type));
    const PlanarBoard board = NineBySix();
    const auto poses = RandomPoses(c.type, c.params, board, 15);
    Options options;
    options.model = c.type;
    const Result result =
        Calibrate(board,
                  ViewsOf(c.type, c.params, board, poses, 0.0),
                  kImageSize,
                  options);
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_LT(result.refined.rms_error_px, 1e-6);
    for (size_t i = 0; i < c.params.size(); ++i) {
      // Rational8's six radial coefficients are nearly degenerate with
      // each other; what matters is the projection, checked by the RMS.
      if (c.type == CameraModelType::kRational8 && i >= 4) continue;
      EXPECT_NEAR(result.refined.params[i],
                  c.params[i],
                  1e-6 * std::max(1.0, std::abs(c.params[i])))
          << ParamNames(c.type)[i];
    }
    EXPECT_EQ(result.num_outliers, 0);
    EXPECT_LT(result.inliers.linearity_px, 1e-6);
  }
}

TEST(Calibrate, RecoversTheTruthWithinThreeSigma) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 25);
  const Result result =
      Calibrate(board,
                ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.5),
                kImageSize,
                Options());
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.refined.covariance.rows(), 9);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(result.refined.params[i], kTruth[i], 3 * Sigma(result, i))
        << ParamNames(CameraModelType::kRadtan5)[i];
  }
  // The residual sigma estimates the noise: 2 * 25 * 54 - (9 + 150) = 2541
  // degrees of freedom give a relative standard error of 1 / sqrt(2 dof) = 1.4
  // %.
  EXPECT_NEAR(result.sigma_px, 0.5, 0.5 * 0.05);
  EXPECT_EQ(result.degrees_of_freedom, 2 * 25 * 54 - 9 - 150);
  EXPECT_TRUE(result.distortion_monotonic);
  EXPECT_TRUE(result.invertible_over_image);
  // Uncertainty is smallest where the corners are, and finite everywhere.
  ASSERT_GT(result.maps.projection_sigma_px.size(), 0);
  EXPECT_TRUE(result.maps.projection_sigma_px.allFinite());
  // The ray of the principal point projects to (cx, cy) whatever the
  // distortion: its sigma is the larger axis of cov(cx, cy).
  const Eigen::Matrix2d c = result.refined.covariance.block<2, 2>(2, 2);
  EXPECT_NEAR(ProjectionSigmaPx(CameraModelType::kRadtan5,
                                result.refined.params,
                                result.refined.covariance,
                                Eigen::Vector3d::UnitZ()),
              std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c)
                            .eigenvalues()
                            .maxCoeff()),
              1e-9);
}

TEST(Calibrate, LossNoneEqualsOpenCvCalibrateCamera) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 15);
  const auto views =
      ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.5);
  Options options;
  options.loss = LossType::kNone;
  const Result result = Calibrate(board, views, kImageSize, options);
  ASSERT_TRUE(result.ok) << result.message;

  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const View& view : views) {
    std::vector<cv::Point3f> object;
    std::vector<cv::Point2f> image;
    for (size_t c = 0; c < view.ids.size(); ++c) {
      const Eigen::Vector2d p = board.Point(view.ids[c]);
      object.emplace_back(p.x(), p.y(), 0.0f);
      image.emplace_back(view.pixels[c].x(), view.pixels[c].y());
    }
    object_points.push_back(object);
    image_points.push_back(image);
  }
  // OpenCV takes float points: feed ours the same rounded values.
  std::vector<View> rounded = views;
  for (size_t v = 0; v < views.size(); ++v) {
    for (size_t c = 0; c < views[v].ids.size(); ++c) {
      rounded[v].pixels[c] =
          Eigen::Vector2d(image_points[v][c].x, image_points[v][c].y);
    }
  }
  PlanarBoard float_board = board;
  float_board.square_m = static_cast<float>(board.square_m);
  const Result ours = Calibrate(float_board, rounded, kImageSize, options);
  ASSERT_TRUE(ours.ok);
  cv::Mat camera_matrix, distortion, std_intrinsics, std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(
      object_points,
      image_points,
      cv::Size(kImageSize.x(), kImageSize.y()),
      camera_matrix,
      distortion,
      rvecs,
      tvecs,
      std_intrinsics,
      std_extrinsics,
      per_view,
      0,
      cv::TermCriteria(
          cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  // OpenCV 4.6 scales (J^T J)^-1 by sum r^2 / (m - n) with m the number of
  // corners instead of residuals (2 per corner): its sigmas are too large by
  // sqrt((2 N - n) / (N - n)), here sqrt((1620 - 99) / (810 - 99)) = 1.46.
  {
    const int corners = 15 * 54;
    const int params = 9 + 6 * 15;
    const double expected =
        std::sqrt(double(2 * corners - params) / (corners - params));
    for (int i : {0, 2, 4}) {
      EXPECT_NEAR(std_intrinsics.at<double>(i) / Sigma(ours, i),
                  expected,
                  0.01 * expected)
          << ParamNames(CameraModelType::kRadtan5)[i];
    }
  }
  EXPECT_NEAR(ours.refined.rms_error_px * std::sqrt(2.0), rms, 1e-6 * rms);
  const std::vector<double> opencv = {camera_matrix.at<double>(0, 0),
                                      camera_matrix.at<double>(1, 1),
                                      camera_matrix.at<double>(0, 2),
                                      camera_matrix.at<double>(1, 2),
                                      distortion.at<double>(0),
                                      distortion.at<double>(1),
                                      distortion.at<double>(2),
                                      distortion.at<double>(3),
                                      distortion.at<double>(4)};
  // The same minimum: equal cost (each camera's poses re-fitted by PnP,
  // Verify), equal focal lengths, principal point and k1 to 1e-6 relative.
  // k2, k3, p1, p2 agree to 1e-4 of their sigma only: along k2-k3 the cost
  // is flat (a change of 1e-5 sigma moves the RMS by < 1e-12 relative), so
  // neither solver's stopping rule pins them closer.
  const VerifyResult theirs_check = Verify(
      CameraModelType::kRadtan5, opencv, float_board, rounded, SolveOptions());
  const VerifyResult ours_check = Verify(CameraModelType::kRadtan5,
                                         ours.refined.params,
                                         float_board,
                                         rounded,
                                         SolveOptions());
  EXPECT_NEAR(ours_check.all.rms_px,
              theirs_check.all.rms_px,
              1e-9 * theirs_check.all.rms_px);
  for (int i = 0; i < 9; ++i) {
    const double tolerance =
        i <= 4 ? 1e-6 * std::abs(opencv[i]) : 1e-4 * Sigma(ours, i);
    EXPECT_NEAR(ours.refined.params[i], opencv[i], tolerance)
        << ParamNames(CameraModelType::kRadtan5)[i];
  }
}

// Error of fx, cx, k1 relative to the truth, over trials.
struct Errors {
  double fx = 0, cx = 0, k1 = 0;
};

TEST(Calibrate, DisplacedCornersAreFlaggedAndDoNotMoveTheResult) {
  // 5 % of the corners displaced by 5-20 px in a random direction.
  const PlanarBoard board = NineBySix();
  const int trials = 20;
  Errors clean, dirty, opencv_like;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int t = 0; t < trials; ++t) {
    const auto poses =
        RandomPoses(CameraModelType::kRadtan5, kTruth, board, 30);
    const auto views =
        ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.5);
    auto displaced = views;
    int num_displaced = 0;
    for (View& view : displaced) {
      for (Eigen::Vector2d& pixel : view.pixels) {
        if (unit(testing::Random()) >= 0.05) continue;
        const double angle = 2 * M_PI * unit(testing::Random());
        pixel += (5 + 15 * unit(testing::Random())) *
                 Eigen::Vector2d(std::cos(angle), std::sin(angle));
        ++num_displaced;
      }
    }
    const Result a = Calibrate(board, views, kImageSize, Options());
    const Result b = Calibrate(board, displaced, kImageSize, Options());
    Options plain;
    plain.loss = LossType::kNone;
    const Result c = Calibrate(board, displaced, kImageSize, plain);
    ASSERT_TRUE(a.ok && b.ok && c.ok);
    // Every displaced corner is 10-40 sigma off: all are flagged, and
    // hardly any clean one (5 sigma).
    EXPECT_GE(b.num_outliers, num_displaced);
    EXPECT_LE(b.num_outliers, num_displaced + 2);
    auto add = [](const Result& r, Errors* e) {
      e->fx += std::pow(r.refined.params[0] - kTruth[0], 2);
      e->cx += std::pow(r.refined.params[2] - kTruth[2], 2);
      e->k1 += std::pow(r.refined.params[4] - kTruth[4], 2);
    };
    add(a, &clean);
    add(b, &dirty);
    add(c, &opencv_like);
  }
  // RMS errors over the trials: dirty / clean at most 1.3 (the issue's
  // figure); least squares on the same data is far worse.
  EXPECT_LT(std::sqrt(dirty.fx / clean.fx), 1.3);
  EXPECT_LT(std::sqrt(dirty.cx / clean.cx), 1.3);
  EXPECT_LT(std::sqrt(dirty.k1 / clean.k1), 1.3);
  EXPECT_GT(std::sqrt(opencv_like.fx / clean.fx), 2.0);
  std::cout << "RMS error ratio dirty/clean: fx "
            << std::sqrt(dirty.fx / clean.fx) << " cx "
            << std::sqrt(dirty.cx / clean.cx) << " k1 "
            << std::sqrt(dirty.k1 / clean.k1) << "; least squares: fx "
            << std::sqrt(opencv_like.fx / clean.fx) << " cx "
            << std::sqrt(opencv_like.cx / clean.cx) << " k1 "
            << std::sqrt(opencv_like.k1 / clean.k1) << "\n";
}

// 300 trials by default (at least 100); CALIB_MONTE_CARLO_TRIALS overrides.
// With N trials an empirical sigma has a relative standard error of
// 1 / sqrt(2 N): 4.1 % at 300, so the 15 % bound is 3.7 standard errors (at
// 100 trials it would be 2.1, failing one run in 30 per parameter).
int MonteCarloTrials() {
  const char* value = std::getenv("CALIB_MONTE_CARLO_TRIALS");
  return value ? std::max(100, std::atoi(value)) : 300;
}

TEST(CalibrateMonteCarlo, ReportedSigmaMatchesTheSpread) {
  // 30 views, 0.5 px noise, the same poses every trial (the covariance is
  // conditional on the poses); only the noise changes.
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 30);
  const int trials = MonteCarloTrials();
  const std::vector<int> checked = {0, 2, 4};  // fx, cx, k1
  std::vector<double> sum(9, 0.0), sum2(9, 0.0), reported(9, 0.0);
  // A fixed ray towards the top-left image corner: the spread of its pixel
  // against the map's sigma there (ProjectionSigmaPx).
  Eigen::Vector3d corner_ray;
  ASSERT_TRUE(Unproject(CameraModelType::kRadtan5,
                        kTruth.data(),
                        Eigen::Vector2d(20, 20),
                        &corner_ray));
  std::vector<Eigen::Vector2d> corner_pixels;
  double corner_reported = 0.0;
  for (int t = 0; t < trials; ++t) {
    const Result r =
        Calibrate(board,
                  ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.5),
                  kImageSize,
                  Options());
    ASSERT_TRUE(r.ok);
    ASSERT_GT(r.refined.covariance.size(), 0);
    for (int i : checked) {
      const double e = r.refined.params[i] - kTruth[i];
      sum[i] += e;
      sum2[i] += e * e;
      reported[i] += r.refined.covariance(i, i);
    }
    Eigen::Vector2d pixel;
    ASSERT_TRUE(Project(CameraModelType::kRadtan5,
                        r.refined.params.data(),
                        corner_ray,
                        &pixel));
    corner_pixels.push_back(pixel);
    const double s = ProjectionSigmaPx(CameraModelType::kRadtan5,
                                       r.refined.params,
                                       r.refined.covariance,
                                       corner_ray);
    corner_reported += s * s;
  }
  {
    // The larger axis of the empirical 2x2 covariance of the pixel.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : corner_pixels) mean += p / trials;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : corner_pixels)
      cov += (p - mean) * (p - mean).transpose() / trials;
    const double spread =
        std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov)
                      .eigenvalues()
                      .maxCoeff());
    const double sigma = std::sqrt(corner_reported / trials);
    std::cout << "projection at (20, 20): reported " << sigma << " empirical "
              << spread << " ratio " << sigma / spread << "\n";
    EXPECT_NEAR(sigma / spread, 1.0, 0.15);
  }
  for (int i : checked) {
    const double mean = sum[i] / trials;
    const double spread = std::sqrt(sum2[i] / trials - mean * mean);
    const double sigma = std::sqrt(reported[i] / trials);
    std::cout << ParamNames(CameraModelType::kRadtan5)[i] << ": reported "
              << sigma << " empirical " << spread << " ratio " << sigma / spread
              << "\n";
    EXPECT_NEAR(sigma / spread, 1.0, 0.15)
        << ParamNames(CameraModelType::kRadtan5)[i];
  }
}

TEST(Calibrate, SkipsViewsItCannotUseAndSaysWhy) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 6);
  auto views = ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.1);
  views[1].ids.resize(3);
  views[1].pixels.resize(3);
  views[2].ids[5] = 99;
  const Result result = Calibrate(board, views, kImageSize, Options());
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.skipped_views.size(), 2u);
  EXPECT_THAT(result.skipped_views[0],
              HasSubstr("view1: 3 corners, at least 4 needed"));
  EXPECT_THAT(result.skipped_views[1],
              HasSubstr("view2: corner id 99 is not on the 9x6 board"));
  EXPECT_EQ(result.views.size(), 4u);
}

TEST(Calibrate, FailsClearlyWithTooFewViews) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 1);
  const Result result =
      Calibrate(board,
                ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.1),
                kImageSize,
                Options());
  EXPECT_FALSE(result.ok);
  EXPECT_THAT(result.message,
              HasSubstr("need at least 2 usable views, have 1"));
}

TEST(Calibrate, FixedParametersStayAtTheSeed) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 12);
  Options options;
  options.fixed = {"k3", "p1", "p2"};
  const Result result =
      Calibrate(board,
                ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.3),
                kImageSize,
                options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.refined.params[6], 0.0);
  EXPECT_EQ(result.refined.params[7], 0.0);
  EXPECT_EQ(result.refined.params[8], 0.0);
  EXPECT_EQ(result.refined.covariance(8, 8), 0.0);
  EXPECT_GT(result.refined.covariance(4, 4), 0.0);
  // Dof counts only the free parameters: 2 * 12 * 54 - (6 + 72).
  EXPECT_EQ(result.degrees_of_freedom, 2 * 12 * 54 - 6 - 72);
  Options bad;
  bad.fixed = {"k4"};
  std::string error;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_THAT(error, HasSubstr("'k4' is not a parameter of radtan5"));
}

TEST(RadialDistortionMonotonic, FlagsALensThatFoldsInsideTheImage) {
  std::string message;
  EXPECT_TRUE(RadialDistortionMonotonic(
      CameraModelType::kRadtan5, kTruth, kImageSize, &message));
  // k1 = -0.6 alone: r_d = r - 0.6 r^3 turns at r = 1 / sqrt(1.8) = 0.745,
  // radius 0.497; the corner of the image is at radius 0.77.
  std::vector<double> folding = {520, 515, 322, 241, -0.6, 0, 0, 0, 0};
  EXPECT_FALSE(RadialDistortionMonotonic(
      CameraModelType::kRadtan5, folding, kImageSize, &message));
  EXPECT_THAT(message, HasSubstr("turns back at 36."));
}

TEST(LinearityError, IsTheDistanceOfTheMiddleCornerToItsRow) {
  // Pinhole identity-like camera: undistorted pixels are the pixels.
  const std::vector<double> params = {1, 1, 0, 0};
  PlanarBoard board{3, 1, 1.0};
  View view;
  view.ids = {0, 1, 2};
  view.pixels = {{0, 0}, {1, 0.3}, {2, 0}};
  EXPECT_NEAR(
      LinearityError(CameraModelType::kPinhole, params, board, view, {}),
      0.3,
      1e-12);
  EXPECT_TRUE(std::isnan(LinearityError(
      CameraModelType::kPinhole, params, board, view, {true, false, true})));
}

TEST(Verify, ReportsThePoseAndErrorOfEachView) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 5);
  const VerifyResult result =
      Verify(CameraModelType::kRadtan5,
             kTruth,
             board,
             ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.0),
             SolveOptions());
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.views.size(), 5u);
  for (size_t v = 0; v < 5; ++v) {
    EXPECT_LT(result.views[v].rms_error_px, 1e-8);
    EXPECT_LT(
        (result.views[v].camera_from_board.translation - poses[v].translation)
            .norm(),
        1e-9);
    EXPECT_LT(result.views[v].linearity_px, 1e-8);
  }
}

}  // namespace
}  // namespace calib::intrinsics

namespace calib::intrinsics {
namespace {

TEST(Calibrate, EveryParameterFixedStillGivesPosesAndNoCrash) {
  const PlanarBoard board = NineBySix();
  const std::vector<double> pinhole = {520, 515, 322, 241};
  const auto poses = RandomPoses(CameraModelType::kPinhole, pinhole, board, 5);
  Options options;
  options.model = CameraModelType::kPinhole;
  options.fixed = {"fx", "fy", "cx", "cy"};
  const Result result =
      Calibrate(board,
                ViewsOf(CameraModelType::kPinhole, pinhole, board, poses, 0.2),
                kImageSize,
                options);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.refined.covariance.rows(), 4);
  EXPECT_EQ(result.refined.covariance.norm(), 0.0);
  // The poses still get their sigmas.
  EXPECT_GT(result.views[0].translation_sigma_m.norm(), 0.0);
}

TEST(Calibrate, AViewWhoseCornersAreAllWrongIsDroppedAndListed) {
  const PlanarBoard board = NineBySix();
  const auto poses = RandomPoses(CameraModelType::kRadtan5, kTruth, board, 8);
  auto views = ViewsOf(CameraModelType::kRadtan5, kTruth, board, poses, 0.3);
  // View 3's corners each moved 20-40 px in a random direction.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (Eigen::Vector2d& pixel : views[3].pixels) {
    const double angle = 2 * M_PI * unit(testing::Random());
    pixel += (20 + 20 * unit(testing::Random())) *
             Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  const Result result = Calibrate(board, views, kImageSize, Options());
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_FALSE(result.skipped_views.empty())
      << result.num_outliers << " outliers, threshold "
      << result.outlier_threshold_px << ", view3 rms "
      << result.views[3].rms_error_px << " outliers "
      << result.views[3].num_outliers;
  EXPECT_THAT(result.skipped_views.back(), HasSubstr("view3: "));
  EXPECT_THAT(result.skipped_views.back(),
              HasSubstr("after outlier rejection"));
  EXPECT_EQ(result.views.size(), 7u);
  ASSERT_GT(result.refined.covariance.size(), 0);
  EXPECT_NEAR(result.refined.params[0], kTruth[0], 4 * Sigma(result, 0));
}

}  // namespace
}  // namespace calib::intrinsics
