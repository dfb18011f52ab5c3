#include "core/solvers/zhang.h"

#include "core/geometry/rigid3.h"
#include "core/solvers/homography.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <functional>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// Noise-free data: K from SVDs of well-conditioned systems, exact to ~1e-10
// relative; the asked-for bound.
constexpr double kNoiseFreeRelTol = 1e-6;
// Poses from exact K and H: rotation angle (rad) and translation (m).
constexpr double kNoiseFreePoseTol = 1e-6;
// Distortion coefficients by linear least squares on exact data.
constexpr double kNoiseFreeDistortionTol = 1e-6;
// Corner noise of the noisy test (px, per axis), and the bound on the relative
// error of fx, fy (and of cx, cy relative to fx) with 20 views: the closed
// form's spread at this noise is ~0.5% (measured), a few percent leaves room
// for the bias of the algebraic error.
constexpr double kNoiseSigmaPx = 0.5;
constexpr double kNoisyRelTol = 0.03;

constexpr int kBoardCols = 9;
constexpr int kBoardRows = 6;
constexpr double kSquareM = 0.025;
const Eigen::Vector2i kImageSize(640, 480);

// The truth: principal point off the image centre (319.5, 239.5) on purpose.
Eigen::Matrix3d TrueK(double cx = 327.3, double cy = 242.8) {
  Eigen::Matrix3d k;
  k << 610.0, 0.0, cx, 0.0, 605.0, cy, 0.0, 0.0, 1.0;
  return k;
}

std::vector<Eigen::Vector2d> BoardPoints() {
  std::vector<Eigen::Vector2d> points;
  for (int r = 0; r < kBoardRows; ++r) {
    for (int c = 0; c < kBoardCols; ++c) {
      points.emplace_back(c * kSquareM, r * kSquareM);
    }
  }
  return points;
}

// The tiny camera models of the tests: p_in_camera -> pixel.
using ProjectFn = std::function<Eigen::Vector2d(const Eigen::Vector3d&)>;

ProjectFn Pinhole(const Eigen::Matrix3d& k) {
  return [k](const Eigen::Vector3d& p) -> Eigen::Vector2d {
    return (k * p).hnormalized();
  };
}

// Brown / OpenCV radial: x_d = x (1 + k1 r^2 + k2 r^4).
ProjectFn Radial(const Eigen::Matrix3d& k, double k1, double k2) {
  return [=](const Eigen::Vector3d& p) -> Eigen::Vector2d {
    const Eigen::Vector2d xy = p.hnormalized();
    const double r2 = xy.squaredNorm();
    const Eigen::Vector2d xd = xy * (1.0 + k1 * r2 + k2 * r2 * r2);
    return Eigen::Vector2d(k(0, 0) * xd.x() + k(0, 2),
                           k(1, 1) * xd.y() + k(1, 2));
  };
}

// Kannala-Brandt: theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8).
ProjectFn KannalaBrandt(const Eigen::Matrix3d& k, const Eigen::Vector4d& kb) {
  return [=](const Eigen::Vector3d& p) -> Eigen::Vector2d {
    const double r = p.head<2>().norm();
    const double theta = std::atan2(r, p.z());
    const double t2 = theta * theta;
    const double theta_d =
        theta * (1 + t2 * (kb(0) + t2 * (kb(1) + t2 * (kb(2) + t2 * kb(3)))));
    const Eigen::Vector2d xd = p.head<2>() * (theta_d / r);
    return Eigen::Vector2d(k(0, 0) * xd.x() + k(0, 2),
                           k(1, 1) * xd.y() + k(1, 2));
  };
}

enum class Tilt { kRandom, kNone, kSame };

struct Views {
  std::vector<Rigid3> camera_from_board;
  std::vector<std::vector<Eigen::Vector2d>> p_on_board;
  std::vector<std::vector<Eigen::Vector2d>> pixels;
};

// num_views board poses with every corner inside the image: tilt 10-40 deg
// about a random axis in the board plane (or none, or the same for all), spin
// +/-30 deg, depth 0.35-0.6 m.
Views MakeViews(int num_views, const ProjectFn& project, Tilt tilt_kind) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d centre(0.5 * (kBoardCols - 1) * kSquareM,
                               0.5 * (kBoardRows - 1) * kSquareM,
                               0.0);
  Views views;
  const Eigen::Quaterniond same_tilt(
      Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.6, 0.8, 0.0)));
  while (static_cast<int>(views.pixels.size()) < num_views) {
    const double phi = 2.0 * M_PI * uniform(Random());
    const double tilt = (10.0 + 30.0 * uniform(Random())) * M_PI / 180.0;
    const double spin = (-30.0 + 60.0 * uniform(Random())) * M_PI / 180.0;
    Eigen::Quaterniond rotation(
        Eigen::AngleAxisd(tilt,
                          Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0)) *
        Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()));
    if (tilt_kind == Tilt::kNone) {
      rotation = Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ());
    } else if (tilt_kind == Tilt::kSame) {
      rotation = same_tilt;
    }
    const double z = 0.35 + 0.25 * uniform(Random());
    const Eigen::Vector3d p(0.15 * z * (2.0 * uniform(Random()) - 1.0),
                            0.1 * z * (2.0 * uniform(Random()) - 1.0),
                            z);
    const Rigid3 camera_from_board(rotation, p - rotation * centre);
    std::vector<Eigen::Vector2d> pixels;
    bool inside = true;
    for (const Eigen::Vector2d& b : BoardPoints()) {
      const Eigen::Vector2d uv =
          project(camera_from_board * Eigen::Vector3d(b.x(), b.y(), 0.0));
      inside = inside && uv.x() >= 0 && uv.y() >= 0 &&
               uv.x() <= kImageSize.x() - 1 && uv.y() <= kImageSize.y() - 1;
      pixels.push_back(uv);
    }
    if (!inside) continue;
    views.camera_from_board.push_back(camera_from_board);
    views.p_on_board.push_back(BoardPoints());
    views.pixels.push_back(pixels);
  }
  return views;
}

void AddNoise(double sigma_px, Views* views) {
  std::normal_distribution<double> noise(0.0, sigma_px);
  for (auto& view : views->pixels) {
    for (Eigen::Vector2d& uv : view) {
      uv += Eigen::Vector2d(noise(Random()), noise(Random()));
    }
  }
}

std::vector<Eigen::Matrix3d> Homographies(const Views& views) {
  std::vector<Eigen::Matrix3d> result;
  for (size_t v = 0; v < views.pixels.size(); ++v) {
    std::string why;
    const std::optional<Eigen::Matrix3d> h =
        EstimateHomography(views.p_on_board[v], views.pixels[v], &why);
    EXPECT_TRUE(h.has_value()) << why;
    result.push_back(h.value_or(Eigen::Matrix3d::Identity()));
  }
  return result;
}

// Largest relative error of fx, fy, cx, cy, all relative to the focal lengths.
double KError(const Eigen::Matrix3d& expected, const Eigen::Matrix3d& actual) {
  return std::max({std::abs(actual(0, 0) / expected(0, 0) - 1.0),
                   std::abs(actual(1, 1) / expected(1, 1) - 1.0),
                   std::abs(actual(0, 2) - expected(0, 2)) / expected(0, 0),
                   std::abs(actual(1, 2) - expected(1, 2)) / expected(1, 1),
                   std::abs(actual(0, 1)) / expected(0, 0)});
}

void ExpectPosesNear(const std::vector<Rigid3>& expected,
                     const std::vector<Rigid3>& actual,
                     double tolerance) {
  ASSERT_EQ(expected.size(), actual.size());
  for (size_t v = 0; v < expected.size(); ++v) {
    EXPECT_LE(RotationAngleBetween(expected[v].rotation, actual[v].rotation),
              tolerance)
        << "view " << v;
    EXPECT_LE((expected[v].translation - actual[v].translation).norm(),
              tolerance)
        << "view " << v;
  }
}

TEST(IntrinsicsFromHomographies, ExactOnNoiseFreeViews) {
  for (const int num_views : {3, 10, 20}) {
    const Views views = MakeViews(num_views, Pinhole(TrueK()), Tilt::kRandom);
    std::string why;
    const std::optional<Eigen::Matrix3d> k =
        IntrinsicsFromHomographies(Homographies(views), kImageSize, &why);
    ASSERT_TRUE(k.has_value()) << why;
    EXPECT_LE(KError(TrueK(), *k), kNoiseFreeRelTol) << num_views << " views\n"
                                                     << *k;
    RecordProperty("k_error_" + std::to_string(num_views),
                   std::to_string(KError(TrueK(), *k)));
  }
}

TEST(IntrinsicsFromHomographies, WithinAFewPercentAtHalfAPixelNoise) {
  Views views = MakeViews(20, Pinhole(TrueK()), Tilt::kRandom);
  AddNoise(kNoiseSigmaPx, &views);
  std::string why;
  const std::optional<Eigen::Matrix3d> k =
      IntrinsicsFromHomographies(Homographies(views), kImageSize, &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_LE(KError(TrueK(), *k), kNoisyRelTol) << *k;
  std::cout << "K error at 0.5 px, 20 views: " << KError(TrueK(), *k) << "\n";
  RecordProperty("k_error_noisy", std::to_string(KError(TrueK(), *k)));
}

TEST(IntrinsicsFromHomographies, FixedPrincipalPointExactWithTwoViews) {
  // The truth at the image centre, so that fixing it there is right.
  const Eigen::Matrix3d truth = TrueK(319.5, 239.5);
  const Views views = MakeViews(2, Pinhole(truth), Tilt::kRandom);
  std::string why;
  const std::optional<Eigen::Matrix3d> k =
      IntrinsicsFromHomographiesFixedPrincipalPoint(
          Homographies(views), Eigen::Vector2d(319.5, 239.5), kImageSize, &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_LE(KError(truth, *k), kNoiseFreeRelTol) << *k;
  // SeedIntrinsics takes this path by itself for 2 views.
  const std::optional<IntrinsicsSeed> seed =
      SeedIntrinsics(views.p_on_board, views.pixels, kImageSize, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  EXPECT_TRUE(seed->principal_point_fixed);
  EXPECT_LE(KError(truth, seed->camera_matrix), kNoiseFreeRelTol);
}

std::vector<std::vector<cv::Point3f>> CvBoards(const Views& views) {
  std::vector<std::vector<cv::Point3f>> result;
  for (const auto& view : views.p_on_board) {
    result.emplace_back();
    for (const Eigen::Vector2d& b : view)
      result.back().emplace_back(b.x(), b.y(), 0.0f);
  }
  return result;
}

std::vector<std::vector<cv::Point2f>> CvPixels(const Views& views) {
  std::vector<std::vector<cv::Point2f>> result;
  for (const auto& view : views.pixels) {
    result.emplace_back();
    for (const Eigen::Vector2d& uv : view)
      result.back().emplace_back(uv.x(), uv.y());
  }
  return result;
}

Eigen::Matrix3d ToEigen(const cv::Mat& m) {
  Eigen::Matrix3d result;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) result(r, c) = m.at<double>(r, c);
  }
  return result;
}

// cv::initCameraMatrix2D always fixes the principal point at the image centre
// ((w - 1) / 2, (h - 1) / 2) and estimates only fx, fy: from LM-polished
// homographies, translated to the centre, it solves the orthogonality of h1, h2
// and of the diagonals h1 +/- h2 on unit-normed columns for 1/fx^2, 1/fy^2 with
// B33 = 1 (no positivity check: it takes sqrt(|.|)). Zhang's 5-unknown form
// estimates cx, cy too. So: with the truth at the centre both are exact (and
// equal to our fixed-principal-point variant); with the truth off centre ours
// stays exact and OpenCV's cx, cy are off by the offset and fx, fy biased. It
// also works in float (cv::Point2f inputs), so "exact" means ~1e-5 for it. Mind
// its default aspectRatio = 1, which forces fx = fy (605 vs 610 here gives
// 607.5 for both); 0 estimates them separately, as here.
TEST(IntrinsicsFromHomographies, ComparedWithOpenCvInitCameraMatrix2D) {
  // OpenCV's float corners: ~1e-5 px round-off.
  constexpr double kFloatRelTol = 1e-5;
  {
    const Eigen::Matrix3d truth = TrueK(319.5, 239.5);
    const Views views = MakeViews(10, Pinhole(truth), Tilt::kRandom);
    const Eigen::Matrix3d cv_k = ToEigen(cv::initCameraMatrix2D(
        CvBoards(views), CvPixels(views), cv::Size(640, 480), 0.0));
    std::string why;
    const std::optional<Eigen::Matrix3d> ours =
        IntrinsicsFromHomographiesFixedPrincipalPoint(
            Homographies(views),
            Eigen::Vector2d(319.5, 239.5),
            kImageSize,
            &why);
    ASSERT_TRUE(ours.has_value()) << why;
    EXPECT_LE(KError(*ours, cv_k), kFloatRelTol) << cv_k << "\n" << *ours;
  }
  {
    const Views views = MakeViews(10, Pinhole(TrueK()), Tilt::kRandom);
    const Eigen::Matrix3d cv_k = ToEigen(cv::initCameraMatrix2D(
        CvBoards(views), CvPixels(views), cv::Size(640, 480), 0.0));
    std::string why;
    const std::optional<Eigen::Matrix3d> ours =
        IntrinsicsFromHomographies(Homographies(views), kImageSize, &why);
    ASSERT_TRUE(ours.has_value()) << why;
    EXPECT_LE(KError(TrueK(), *ours), kNoiseFreeRelTol);
    EXPECT_DOUBLE_EQ(cv_k(0, 2), 319.5);
    EXPECT_DOUBLE_EQ(cv_k(1, 2), 239.5);
    // Biased, but a usable seed: within 10% of the truth.
    EXPECT_LE(std::abs(cv_k(0, 0) / TrueK()(0, 0) - 1.0), 0.1) << cv_k;
    std::cout << "initCameraMatrix2D with the truth off centre: fx error "
              << cv_k(0, 0) / TrueK()(0, 0) - 1.0 << ", fy error "
              << cv_k(1, 1) / TrueK()(1, 1) - 1.0 << "\n";
    RecordProperty("opencv_fx_error",
                   std::to_string(cv_k(0, 0) / TrueK()(0, 0) - 1.0));
  }
}

TEST(PoseFromHomography, ExactOnNoiseFreeViews) {
  const Views views = MakeViews(20, Pinhole(TrueK()), Tilt::kRandom);
  const std::vector<Eigen::Matrix3d> hs = Homographies(views);
  std::vector<Rigid3> poses;
  for (const Eigen::Matrix3d& h : hs) {
    std::string why;
    const std::optional<Rigid3> pose = PoseFromHomography(TrueK(), h, &why);
    ASSERT_TRUE(pose.has_value()) << why;
    poses.push_back(*pose);
  }
  ExpectPosesNear(views.camera_from_board, poses, kNoiseFreePoseTol);
  // The sign of H does not matter: the board stays in front.
  std::string why;
  const std::optional<Rigid3> flipped =
      PoseFromHomography(TrueK(), -hs[0], &why);
  ASSERT_TRUE(flipped.has_value()) << why;
  ExpectPosesNear({views.camera_from_board[0]}, {*flipped}, kNoiseFreePoseTol);
}

TEST(PoseFromHomography, DegenerateInputsGiveReasons) {
  std::string why;
  EXPECT_FALSE(
      PoseFromHomography(TrueK(), Eigen::Matrix3d::Zero(), &why).has_value());
  EXPECT_NE(why.find("vanishes"), std::string::npos) << why;
  Eigen::Matrix3d nan_h = Eigen::Matrix3d::Identity();
  nan_h(0, 0) = std::nan("");
  EXPECT_FALSE(PoseFromHomography(TrueK(), nan_h, &why).has_value());
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
  // Board origin in the camera's z = 0 plane: h3 = K (tx, ty, 0).
  Eigen::Matrix3d in_plane = TrueK();
  in_plane.col(2) = TrueK() * Eigen::Vector3d(0.1, 0.0, 0.0);
  EXPECT_FALSE(PoseFromHomography(TrueK(), in_plane, &why).has_value());
  EXPECT_NE(why.find("z = 0"), std::string::npos) << why;
}

TEST(RadialDistortionFromPoses, ExactOnNoiseFreeDistortedViews) {
  constexpr double kK1 = -0.28, kK2 = 0.09;
  const Views views = MakeViews(15, Radial(TrueK(), kK1, kK2), Tilt::kRandom);
  std::string why;
  const std::optional<Eigen::Vector2d> k = RadialDistortionFromPoses(
      TrueK(), views.camera_from_board, views.p_on_board, views.pixels, &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_NEAR((*k)(0), kK1, kNoiseFreeDistortionTol);
  EXPECT_NEAR((*k)(1), kK2, kNoiseFreeDistortionTol);
  // The one-call seed on the same pixels: the first pass treats distorted
  // pixels as pinhole ones (measured k1 = +0.04, wrong sign); Zhang's
  // alternation brings it close to the truth.
  constexpr double kAlternatedRelTol = 0.05;
  const std::optional<IntrinsicsSeed> seed =
      SeedIntrinsics(views.p_on_board, views.pixels, kImageSize, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  EXPECT_NEAR(seed->distortion(0), kK1, kAlternatedRelTol * std::abs(kK1));
  EXPECT_LE(KError(TrueK(), seed->camera_matrix), kAlternatedRelTol)
      << seed->camera_matrix;
  std::cout << "seed on distorted data: k = " << seed->distortion.transpose()
            << " after " << seed->alternations << " alternations, K error "
            << KError(TrueK(), seed->camera_matrix) << ", rms "
            << seed->rms_error_px << " px\n";
  RecordProperty("alternations", std::to_string(seed->alternations));
  RecordProperty("seed_k1", std::to_string(seed->distortion(0)));
  RecordProperty("seed_k2", std::to_string(seed->distortion(1)));
  RecordProperty("seed_rms_px", std::to_string(seed->rms_error_px));
}

TEST(RadialDistortionFromPoses, CornersNearTheCentreDoNotFixIt) {
  const Views views = MakeViews(3, Pinhole(TrueK()), Tilt::kRandom);
  // A single corner per view at the principal point: r = 0 everywhere.
  std::vector<std::vector<Eigen::Vector2d>> board(3), pixels(3);
  std::vector<Rigid3> poses(3);
  for (int v = 0; v < 3; ++v) {
    poses[v] = Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1));
    board[v] = {Eigen::Vector2d::Zero()};
    pixels[v] = {Eigen::Vector2d(TrueK()(0, 2), TrueK()(1, 2))};
  }
  std::string why;
  EXPECT_FALSE(RadialDistortionFromPoses(TrueK(), poses, board, pixels, &why)
                   .has_value());
  EXPECT_NE(why.find("do not fix"), std::string::npos) << why;
  poses.pop_back();
  EXPECT_FALSE(RadialDistortionFromPoses(TrueK(), poses, board, pixels, &why)
                   .has_value());
  EXPECT_NE(why.find("differ"), std::string::npos) << why;
}

TEST(SeedIntrinsics, ExactOnNoiseFreeViews) {
  const Views views = MakeViews(15, Pinhole(TrueK()), Tilt::kRandom);
  std::string why;
  const std::optional<IntrinsicsSeed> seed =
      SeedIntrinsics(views.p_on_board, views.pixels, kImageSize, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  EXPECT_FALSE(seed->principal_point_fixed);
  EXPECT_LE(KError(TrueK(), seed->camera_matrix), kNoiseFreeRelTol);
  ASSERT_EQ(seed->distortion.size(), 2);
  EXPECT_LE(seed->distortion.cwiseAbs().maxCoeff(), kNoiseFreeDistortionTol);
  ExpectPosesNear(
      views.camera_from_board, seed->camera_from_board, kNoiseFreePoseTol);
  EXPECT_LE(seed->rms_error_px, 1e-6);
  RecordProperty("rms_px", std::to_string(seed->rms_error_px));
}

TEST(SeedKannalaBrandt, ExactDistortionGivenThePoses) {
  const Eigen::Vector4d truth(0.05, -0.02, 0.01, -0.003);
  const Views views =
      MakeViews(15, KannalaBrandt(TrueK(), truth), Tilt::kRandom);
  std::string why;
  const std::optional<Eigen::Vector4d> k = KannalaBrandtFromPoses(
      TrueK(), views.camera_from_board, views.p_on_board, views.pixels, &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_LE((*k - truth).cwiseAbs().maxCoeff(), kNoiseFreeDistortionTol) << *k;
}

TEST(SeedKannalaBrandt, PinholeCameraGivesTheTangentSeries) {
  // A pinhole camera seen as Kannala-Brandt: tan(theta) = theta + theta^3 / 3 +
  // 2 theta^5 / 15 + ..., so K is Zhang's (exact) and k1 ~ 1/3; the seed
  // reprojects within the truncation of the series (field angles up to ~30
  // deg here).
  constexpr double kSeriesTolPx = 0.01;
  const Views views = MakeViews(15, Pinhole(TrueK()), Tilt::kRandom);
  std::string why;
  const std::optional<IntrinsicsSeed> seed =
      SeedKannalaBrandt(views.p_on_board, views.pixels, kImageSize, &why);
  ASSERT_TRUE(seed.has_value()) << why;
  EXPECT_LE(KError(TrueK(), seed->camera_matrix), kNoiseFreeRelTol);
  ASSERT_EQ(seed->distortion.size(), 4);
  EXPECT_NEAR(seed->distortion(0), 1.0 / 3.0, 0.02) << seed->distortion;
  EXPECT_LE(seed->rms_error_px, kSeriesTolPx);
  RecordProperty("rms_px", std::to_string(seed->rms_error_px));
}

void ExpectKFails(const std::optional<Eigen::Matrix3d>& k,
                  const std::string& why,
                  const std::string& reason_part) {
  EXPECT_FALSE(k.has_value());
  EXPECT_NE(why.find(reason_part), std::string::npos)
      << "reason '" << why << "' lacks '" << reason_part << "'";
}

TEST(IntrinsicsFromHomographies, DegenerateViewsGiveReasons) {
  const Eigen::Vector2d centre(319.5, 239.5);
  const Views views = MakeViews(3, Pinhole(TrueK()), Tilt::kRandom);
  const std::vector<Eigen::Matrix3d> hs = Homographies(views);
  std::string why;
  // Fewer than 3 views without a fixed principal point; fewer than 2 with one.
  ExpectKFails(IntrinsicsFromHomographies({hs[0], hs[1]}, kImageSize, &why),
               why,
               "at least 3");
  ExpectKFails(
      IntrinsicsFromHomographies({}, kImageSize, &why), why, "at least 3");
  ExpectKFails(IntrinsicsFromHomographiesFixedPrincipalPoint(
                   {hs[0]}, centre, kImageSize, &why),
               why,
               "at least 2");
  EXPECT_TRUE(IntrinsicsFromHomographiesFixedPrincipalPoint(
                  {hs[0], hs[1]}, centre, kImageSize, &why)
                  .has_value())
      << why;

  // All boards parallel to the image plane (only spun about the optical axis).
  const std::vector<Eigen::Matrix3d> fronto =
      Homographies(MakeViews(10, Pinhole(TrueK()), Tilt::kNone));
  ExpectKFails(
      IntrinsicsFromHomographies(fronto, kImageSize, &why), why, "parallel");
  ExpectKFails(IntrinsicsFromHomographiesFixedPrincipalPoint(
                   fronto, centre, kImageSize, &why),
               why,
               "parallel");
  // All boards parallel to each other, tilted, at different places.
  const std::vector<Eigen::Matrix3d> same =
      Homographies(MakeViews(10, Pinhole(TrueK()), Tilt::kSame));
  ExpectKFails(
      IntrinsicsFromHomographies(same, kImageSize, &why), why, "parallel");
  ExpectKFails(IntrinsicsFromHomographiesFixedPrincipalPoint(
                   same, centre, kImageSize, &why),
               why,
               "parallel");
  // The same with noise: the rank test passes, the normal-spread test does not
  // (or B is not positive definite).
  Views noisy_same = MakeViews(10, Pinhole(TrueK()), Tilt::kSame);
  AddNoise(kNoiseSigmaPx, &noisy_same);
  EXPECT_FALSE(
      IntrinsicsFromHomographies(Homographies(noisy_same), kImageSize, &why)
          .has_value());
  EXPECT_TRUE(why.find("parallel") != std::string::npos ||
              why.find("positive definite") != std::string::npos)
      << why;

  // Homographies consistent with the indefinite B = diag(1, -1, 1) (columns h1,
  // h2 with h1^T B h2 = 0 and h1^T B h1 = h2^T B h2 = 1): no camera has that B.
  const auto h = [](const Eigen::Vector3d& h1, const Eigen::Vector3d& h2) {
    Eigen::Matrix3d m;
    m << h1, h2, Eigen::Vector3d(0.1, 0.2, 1.0);
    return m;
  };
  const double c = std::cos(0.5), s = std::sin(0.5);
  const std::vector<Eigen::Matrix3d> indefinite = {
      h({1, 0, 0}, {0, 0, 1}),
      h({0, 1, std::sqrt(2.0)}, {1, 0, 0}),
      h({c, 0, s}, {-s, 0, c}),
      h({0, std::sinh(1.0), std::cosh(1.0)}, {1, 0, 0})};
  ExpectKFails(IntrinsicsFromHomographies(indefinite, kImageSize, &why),
               why,
               "positive definite");

  std::vector<Eigen::Matrix3d> not_finite = hs;
  not_finite[1](0, 0) = std::nan("");
  ExpectKFails(IntrinsicsFromHomographies(not_finite, kImageSize, &why),
               why,
               "not finite");
}

TEST(SeedIntrinsics, DegenerateInputsGiveReasons) {
  Views views = MakeViews(4, Pinhole(TrueK()), Tilt::kRandom);
  std::string why;
  EXPECT_FALSE(
      SeedIntrinsics({views.p_on_board[0]}, {views.pixels[0]}, kImageSize, &why)
          .has_value());
  EXPECT_NE(why.find("at least 2 views"), std::string::npos) << why;
  // A view whose corners are one board row: the reason names the view.
  views.p_on_board[2].resize(kBoardCols);
  views.pixels[2].resize(kBoardCols);
  EXPECT_FALSE(SeedIntrinsics(views.p_on_board, views.pixels, kImageSize, &why)
                   .has_value());
  EXPECT_NE(why.find("view 2"), std::string::npos) << why;
  EXPECT_NE(why.find("collinear"), std::string::npos) << why;
  const Views fronto = MakeViews(5, Pinhole(TrueK()), Tilt::kNone);
  EXPECT_FALSE(
      SeedIntrinsics(fronto.p_on_board, fronto.pixels, kImageSize, &why)
          .has_value());
  EXPECT_NE(why.find("parallel"), std::string::npos) << why;
  EXPECT_FALSE(
      SeedKannalaBrandt(fronto.p_on_board, fronto.pixels, kImageSize, nullptr)
          .has_value());
}

}  // namespace
}  // namespace calib
