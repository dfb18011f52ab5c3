// Thermal-to-RGB calibration against synthetic ground truth: board corners in
// the RGB frame (as the depth lifting would give them) projected into a known
// thermal camera through a known thermal_from_rgb, with pixel noise.
#include "problems/thermal_rgb/thermal_rgb.h"

#include "core/camera/camera_model.h"
#include "tests/testing/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

namespace calib::thermal_rgb {
namespace {

using testing::Random;

constexpr int kCols = 6;
constexpr int kRows = 5;
constexpr double kSquareM = 0.0205;

std::vector<double> TrueThermal() {
  return {768.0, 767.0, 317.0, 232.0, -0.35, 0.12, 0.001, -0.0005, 0.0};
}
const Eigen::Vector2i kThermalSize(640, 512);

CameraSpec RgbCamera() {
  return {CameraModelType::kPinhole,
          {612.7, 612.7, 323.8, 238.4},
          Eigen::Vector2i(640, 480)};
}

Rigid3 TrueThermalFromRgb() {
  return Rigid3(
      QuaternionFromRotationVector(Eigen::Vector3d(0.02, -0.03, 0.01)),
      Eigen::Vector3d(0.045, -0.010, 0.005));
}

struct Scene {
  std::vector<Rigid3> rgb_from_board;
  std::vector<FrameObservations> frames;
};

// `num_frames` board poses 0.35-0.6 m in front of the RGB camera, tilted up
// to 35 deg, every corner inside both images; exact observations.
Scene MakeScene(int num_frames) {
  Scene scene;
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const std::vector<double> thermal = TrueThermal();
  const CameraSpec rgb = RgbCamera();
  while (static_cast<int>(scene.frames.size()) < num_frames) {
    const Eigen::Vector3d tilt(0.6 * uniform(Random()),
                               0.6 * uniform(Random()),
                               0.3 * uniform(Random()));
    const double z = 0.475 + 0.125 * uniform(Random());
    const Eigen::Vector3d centre(
        0.08 * uniform(Random()), 0.06 * uniform(Random()), z);
    const Eigen::Quaterniond rotation = QuaternionFromRotationVector(tilt);
    const Eigen::Vector3d board_centre(
        0.5 * (kCols - 1) * kSquareM, 0.5 * (kRows - 1) * kSquareM, 0.0);
    const Rigid3 rgb_from_board(rotation, centre - rotation * board_centre);
    FrameObservations frame;
    frame.name = "frame " + std::to_string(scene.frames.size());
    bool inside = true;
    for (int i = 0; i < kCols * kRows; ++i) {
      const Eigen::Vector3d p_on_board(
          (i % kCols) * kSquareM, (i / kCols) * kSquareM, 0.0);
      const Eigen::Vector3d p_in_rgb = rgb_from_board * p_on_board;
      Eigen::Vector2d rgb_px, thermal_px;
      inside &= Project(rgb.type, rgb.params.data(), p_in_rgb, &rgb_px) &&
                Project(kThermalModel,
                        thermal.data(),
                        TrueThermalFromRgb() * p_in_rgb,
                        &thermal_px);
      inside &= rgb_px.x() > 10 && rgb_px.y() > 10 && rgb_px.x() < 630 &&
                rgb_px.y() < 470 && thermal_px.x() > 10 &&
                thermal_px.y() > 10 && thermal_px.x() < 630 &&
                thermal_px.y() < 502;
      frame.rgb_px.push_back(rgb_px);
      frame.p_in_rgb.push_back(p_in_rgb);
      frame.thermal_px.push_back(thermal_px);
    }
    if (!inside) continue;
    scene.rgb_from_board.push_back(rgb_from_board);
    scene.frames.push_back(frame);
  }
  return scene;
}

void AddThermalNoise(double sigma_px, std::vector<FrameObservations>* frames) {
  std::normal_distribution<double> normal(0.0, sigma_px);
  for (FrameObservations& frame : *frames) {
    for (Eigen::Vector2d& px : frame.thermal_px) {
      px += Eigen::Vector2d(normal(Random()), normal(Random()));
    }
  }
}

Options DefaultOptions() {
  Options options;
  options.board = PlanarBoard{kCols, kRows, kSquareM};
  options.thermal_image_size = kThermalSize;
  options.rgb = RgbCamera();
  return options;
}

std::vector<double> PerturbedGuess() {
  std::vector<double> guess = TrueThermal();
  guess[0] *= 1.03;
  guess[1] *= 0.98;
  guess[2] += 8.0;
  guess[3] -= 6.0;
  guess[4] = -0.30;
  guess[5] = 0.05;
  guess[6] = guess[7] = 0.0;
  return guess;
}

// Left-correction error [rotation vector (rad), translation (m)] of `estimate`
// relative to `truth`, the convention of Result::pose_covariance.
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3& estimate,
                                      const Rigid3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                             truth.rotation.inverse());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

TEST(Calibrate, NoiseFreeRecoversTheTruthWithFreeIntrinsics) {
  Scene scene = MakeScene(6);
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  const Result result = Calibrate(scene.frames, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_TRUE(result.intrinsics_refined);
  EXPECT_LT(PoseError(result.thermal_from_rgb, TrueThermalFromRgb()).norm(),
            1e-7);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(result.params[i],
                TrueThermal()[i],
                1e-6 * std::max(1.0, std::abs(TrueThermal()[i])))
        << ParamNames(kThermalModel)[i];
  }
  EXPECT_LT(result.rms_px, 1e-6);
  EXPECT_EQ(result.num_outliers, 0);
  EXPECT_EQ(result.num_reversed_frames, 0);
}

TEST(Calibrate, ZhangSeedWithoutAGuess) {
  Scene scene = MakeScene(6);
  AddThermalNoise(0.2, &scene.frames);
  Options options = DefaultOptions();
  const Result result = Calibrate(scene.frames, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_NE(result.seed_method.find("Zhang"), std::string::npos);
  const Eigen::Matrix<double, 6, 1> e =
      PoseError(result.thermal_from_rgb, TrueThermalFromRgb());
  EXPECT_LT(e.head<3>().norm(), 0.2 * M_PI / 180.0);
  EXPECT_LT(e.tail<3>().norm(), 0.005);
  EXPECT_NEAR(result.params[0], TrueThermal()[0], 10.0);
}

TEST(Calibrate, FewerThanThreeFramesWithoutAGuessIsAnError) {
  Scene scene = MakeScene(2);
  const Result result = Calibrate(scene.frames, DefaultOptions());
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("at least 3"), std::string::npos)
      << result.message;
  EXPECT_NE(result.message.find("--thermal_intrinsics"), std::string::npos);
}

TEST(Calibrate, NoisyTruthWithinThreeSigma) {
  Scene scene = MakeScene(8);
  const double sigma = 0.3;
  AddThermalNoise(sigma, &scene.frames);
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  const Result result = Calibrate(scene.frames, options);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_TRUE(result.has_covariance) << result.covariance_message;
  const Eigen::Matrix<double, 6, 1> e =
      PoseError(result.thermal_from_rgb, TrueThermalFromRgb());
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(e[i]), 3.0 * std::sqrt(result.pose_covariance(i, i)))
        << "pose component " << i;
  }
  for (size_t k = 0; k < result.free_params.size(); ++k) {
    const int i = result.free_params[k];
    EXPECT_LT(std::abs(result.params[i] - TrueThermal()[i]),
              3.0 * std::sqrt(result.intrinsics_covariance(k, k)))
        << ParamNames(kThermalModel)[i];
  }
  EXPECT_NEAR(result.sigma_px, sigma, 0.2 * sigma);
}

TEST(Calibrate, ReversedThermalOrderIsResolved) {
  Scene scene = MakeScene(4);
  AddThermalNoise(0.2, &scene.frames);
  std::vector<FrameObservations> reversed = scene.frames;
  for (size_t f = 0; f < reversed.size(); f += 2) {
    std::reverse(reversed[f].thermal_px.begin(), reversed[f].thermal_px.end());
  }
  Options options = DefaultOptions();
  options.thermal_guess = TrueThermal();
  const Result plain = Calibrate(scene.frames, options);
  const Result result = Calibrate(reversed, options);
  ASSERT_TRUE(plain.ok && result.ok) << result.message;
  EXPECT_EQ(result.num_reversed_frames, 2);
  for (size_t f = 0; f < reversed.size(); ++f) {
    EXPECT_EQ(result.frames[f].reversed, f % 2 == 0) << f;
    // The trap: the reversed order also fits (small PnP error) but rotates by
    // ~180 degrees.
    const double wrong = f % 2 == 0 ? result.frames[f].angle_as_detected_deg
                                    : result.frames[f].angle_reversed_deg;
    EXPECT_GT(wrong, 150.0) << f;
  }
  EXPECT_LT(PoseError(result.thermal_from_rgb, plain.thermal_from_rgb).norm(),
            1e-9);
  // Forcing the wrong order gives a rotation far beyond 90 degrees (each
  // frame's is ~180 about its own board normal; their joint fit lands
  // elsewhere), and a warning.
  options.order = CornerOrder::kReversed;
  const Result forced = Calibrate(scene.frames, options);
  ASSERT_TRUE(forced.ok) << forced.message;
  EXPECT_GT(forced.thermal_from_rgb.RotationVector().norm() * 180.0 / M_PI,
            90.0);
  EXPECT_FALSE(forced.warnings.empty());
}

TEST(Calibrate, OneFrameHoldsTheIntrinsics) {
  Scene scene = MakeScene(1);
  AddThermalNoise(0.2, &scene.frames);
  Options options = DefaultOptions();
  options.thermal_guess = TrueThermal();
  const Result result = Calibrate(scene.frames, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_FALSE(result.intrinsics_refined);
  EXPECT_NE(result.intrinsics_note.find("one frame"), std::string::npos);
  EXPECT_EQ(result.params, TrueThermal());
  ASSERT_TRUE(result.has_covariance);
  const Eigen::Matrix<double, 6, 1> e =
      PoseError(result.thermal_from_rgb, TrueThermalFromRgb());
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(e[i]), 3.5 * std::sqrt(result.pose_covariance(i, i)))
        << i;
  }
}

TEST(Calibrate, TheSameViewRecordedAgainHoldsTheIntrinsics) {
  // A static rig recorded three times: three frames, one board orientation,
  // which cannot determine the intrinsics (refitting them moved fx by 40 % on
  // the lab's example given three times).
  const Scene one = MakeScene(1);
  std::vector<FrameObservations> frames(3, one.frames[0]);
  AddThermalNoise(0.3, &frames);
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  const Result result = Calibrate(frames, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_FALSE(result.intrinsics_refined);
  EXPECT_NE(result.intrinsics_note.find("parallel"), std::string::npos)
      << result.intrinsics_note;
  EXPECT_EQ(result.params, PerturbedGuess());
  EXPECT_FALSE(result.warnings.empty());
  // Different tilts do free them.
  const Result varied = Calibrate(MakeScene(3).frames, options);
  ASSERT_TRUE(varied.ok);
  EXPECT_TRUE(varied.intrinsics_refined) << varied.intrinsics_note;
}

TEST(Calibrate, CornersWithoutDepthAreDroppedAndCounted) {
  Scene scene = MakeScene(3);
  scene.frames[0].p_in_rgb[3].reset();
  scene.frames[0].p_in_rgb[17].reset();
  Options options = DefaultOptions();
  options.thermal_guess = TrueThermal();
  const Result result = Calibrate(scene.frames, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.frames[0].num_without_depth, 2);
  EXPECT_EQ(result.num_used, 3 * kCols * kRows - 2);
  EXPECT_TRUE(std::isnan(result.frames[0].residuals_px[3].x()));
  EXPECT_LT(PoseError(result.thermal_from_rgb, TrueThermalFromRgb()).norm(),
            1e-7);
}

TEST(Calibrate, DisplacedCornersAreFlaggedAndDoNotMoveTheResult) {
  Scene scene = MakeScene(6);
  AddThermalNoise(0.2, &scene.frames);
  Scene dirty = scene;
  std::uniform_real_distribution<double> uniform(5.0, 15.0);
  std::vector<std::pair<int, int>> displaced;
  for (int f = 0; f < 6; ++f) {
    for (int i : {f * 3 % 30, (f * 7 + 11) % 30}) {
      dirty.frames[f].thermal_px[i] +=
          Eigen::Vector2d(uniform(Random()), -uniform(Random()));
      displaced.emplace_back(f, i);
    }
  }
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  const Result clean = Calibrate(scene.frames, options);
  const Result result = Calibrate(dirty.frames, options);
  ASSERT_TRUE(clean.ok && result.ok) << result.message;
  EXPECT_EQ(result.num_outliers, static_cast<int>(displaced.size()));
  for (const auto& [f, i] : displaced) EXPECT_TRUE(result.frames[f].outlier[i]);
  // With the outliers removed the fit is the clean one's but for the removed
  // corners' information: within 1 sigma.
  const Eigen::Matrix<double, 6, 1> e =
      PoseError(result.thermal_from_rgb, clean.thermal_from_rgb);
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(e[i]), std::sqrt(clean.pose_covariance(i, i))) << i;
  }
  // Plain least squares is pulled away by the same corners.
  options.loss = LossType::kNone;
  const Result ls = Calibrate(dirty.frames, options);
  ASSERT_TRUE(ls.ok);
  EXPECT_GT(PoseError(ls.thermal_from_rgb, clean.thermal_from_rgb).norm(),
            5.0 * e.norm());
}

TEST(RobustMeanPose, IgnoresAnOutlierPose) {
  std::vector<Rigid3> poses;
  const Rigid3 truth = TrueThermalFromRgb();
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 7; ++i) {
    const Eigen::Vector3d r(
        normal(Random()), normal(Random()), normal(Random()));
    const Eigen::Vector3d t(
        normal(Random()), normal(Random()), normal(Random()));
    poses.emplace_back(QuaternionFromRotationVector(1e-3 * r) * truth.rotation,
                       truth.translation + 1e-3 * t);
  }
  poses.emplace_back(
      QuaternionFromRotationVector(Eigen::Vector3d(0, 0, 3.0)) * truth.rotation,
      truth.translation + Eigen::Vector3d(0.1, 0, 0));
  const Rigid3 mean = RobustMeanPose(poses);
  EXPECT_LT(RotationAngleBetween(mean.rotation, truth.rotation), 2e-3);
  EXPECT_LT((mean.translation - truth.translation).norm(), 2e-3);
}

// 200 trials by default; CALIB_MONTE_CARLO_TRIALS sets more.
int MonteCarloTrials() {
  const char* value = std::getenv("CALIB_MONTE_CARLO_TRIALS");
  const int trials = value != nullptr ? std::atoi(value) : 0;
  return trials > 0 ? trials : 200;
}

// Predicted vs empirical sigma of the six pose components over trials of the
// same scene with fresh noise. With T trials the empirical sigma has a
// relative standard error of ~1 / sqrt(2 T) (5 % at 200), so 20 % is a 4-sigma
// band.
void ExpectHonestPoseSigma(const Scene& scene,
                           const Options& options,
                           double thermal_sigma_px,
                           double depth_sigma_m,
                           double low,
                           double high) {
  const int trials = MonteCarloTrials();
  std::vector<Eigen::Matrix<double, 6, 1>> errors;
  Eigen::Matrix<double, 6, 1> predicted = Eigen::Matrix<double, 6, 1>::Zero();
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int t = 0; t < trials; ++t) {
    std::vector<FrameObservations> frames = scene.frames;
    AddThermalNoise(thermal_sigma_px, &frames);
    if (depth_sigma_m > 0.0) {
      // Depth noise moves the lifted point along its RGB ray.
      for (FrameObservations& frame : frames) {
        for (auto& p : frame.p_in_rgb) {
          *p *= 1.0 + depth_sigma_m * normal(Random()) / p->z();
        }
      }
    }
    const Result result = Calibrate(frames, options);
    ASSERT_TRUE(result.ok && result.has_covariance) << result.message;
    errors.push_back(PoseError(result.thermal_from_rgb, TrueThermalFromRgb()));
    predicted += result.pose_covariance.diagonal();
  }
  predicted /= trials;
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& e : errors) mean += e;
  mean /= trials;
  Eigen::Matrix<double, 6, 1> empirical = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& e : errors) empirical += (e - mean).cwiseAbs2();
  empirical /= trials - 1;
  for (int i = 0; i < 6; ++i) {
    const double ratio = std::sqrt(predicted[i] / empirical[i]);
    EXPECT_GT(ratio, low) << "component " << i;
    EXPECT_LT(ratio, high) << "component " << i;
    std::printf(
        "pose component %d: predicted / empirical sigma %.3f\n", i, ratio);
  }
}

TEST(CalibrateMonteCarlo, ExtrinsicSigmaIsHonestWithHeldIntrinsics) {
  const Scene scene = MakeScene(3);
  Options options = DefaultOptions();
  options.thermal_guess = TrueThermal();
  options.fix_intrinsics = true;
  ExpectHonestPoseSigma(scene, options, 0.3, 0.0, 0.8, 1.2);
}

TEST(CalibrateMonteCarlo, ExtrinsicSigmaIsHonestWithFreeIntrinsics) {
  const Scene scene = MakeScene(6);
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  ExpectHonestPoseSigma(scene, options, 0.3, 0.0, 0.8, 1.2);
}

TEST(CalibrateMonteCarlo, DepthNoiseIsModelledByTheDepthPrior) {
  const Scene scene = MakeScene(3);
  Options options = DefaultOptions();
  options.thermal_guess = TrueThermal();
  options.fix_intrinsics = true;
  options.depth_sigma_m = 0.002;
  options.rgb_sigma_px = 0.01;  // the RGB pixels are exact here
  ExpectHonestPoseSigma(scene, options, 0.3, 0.002, 0.8, 1.2);
}

}  // namespace
}  // namespace calib::thermal_rgb
