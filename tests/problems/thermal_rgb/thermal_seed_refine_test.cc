// thermal_rgb::Seed and thermal_rgb::Refine called apart (issue 13, item 2):
// their composition is Calibrate to the last bit, Refine converges to the
// truth from a start that is not the seed, and Seed alone marks the frames it
// used, fails with the reason, and fills only the closed form.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/thermal_frames.h"
#include "problems/thermal_rgb/thermal_rgb.h"
#include "tests/testing/random.h"

#include <glog/logging.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib::thermal_rgb {
namespace {

using calib::testing::Random;

constexpr double kRadToDeg = 180.0 / M_PI;
// Thermal corner noise (px per axis) of the noisy cases: a thermal corner
// detector on a soft 640x512 image.
constexpr double kThermalNoisePx = 0.3;
// Depth noise (m) of the depth-prior cases: a D435 at 0.3-0.4 m.
constexpr double kDepthNoiseM = 0.001;
// Bound on |estimate - truth| in reported sigmas (the brief's 4).
constexpr double kSigmas = 4.0;

// The lab-like rig of core/synthetic (radtan5 thermal with a strong barrel,
// the thermal camera 4.5 cm beside the RGB one, toed in by ~4 deg).
const ThermalRig& Rig() {
  static const ThermalRig rig = DefaultThermalRig();
  return rig;
}

// The lab's board: 6 x 5 inner corners of 20.5 mm.
ThermalFrameOptions FrameOptions(int num_frames) {
  ThermalFrameOptions options;
  options.num_frames = num_frames;
  return options;
}

Options DefaultOptions() {
  const ThermalFrameOptions frame_options = FrameOptions(1);
  Options options;
  options.board = frame_options.board;
  options.thermal_image_size = Rig().thermal.image_size;
  options.rgb = Rig().rgb;
  return options;
}

// A thermal guess off the truth as a datasheet's would be: focal lengths a
// few percent, the centre some pixels, the distortion only roughly known.
std::vector<double> PerturbedGuess() {
  std::vector<double> guess = Rig().thermal.params;
  guess[0] *= 1.03;
  guess[1] *= 0.98;
  guess[2] += 8.0;
  guess[3] -= 6.0;
  guess[4] = -0.30;
  guess[5] = 0.05;
  guess[6] = guess[7] = 0.0;
  return guess;
}

// `num_frames` frames of the rig at the board poses of core/synthetic's
// RandomThermalBoardPoses (every corner inside both images, the board tilted
// 10-35 deg in different directions): the exact lifted points (p_in_rgb =
// rgb_from_board * p_on_board), their RGB pixels, and their thermal pixels
// with N(0, thermal_noise_px) per axis; with depth_noise_m > 0 each point is
// moved along its RGB ray by N(0, depth_noise_m) in z (as the depth camera's
// noise moves a lifted point).
std::vector<FrameObservations> MakeFrames(int num_frames,
                                          double thermal_noise_px,
                                          double depth_noise_m = 0.0) {
  const ThermalFrameOptions frame_options = FrameOptions(num_frames);
  const std::optional<std::vector<Rigid3>> poses =
      RandomThermalBoardPoses(Rig(), frame_options, &Random());
  CHECK(poses.has_value());
  const std::vector<Eigen::Vector3d> p_on_board =
      BoardCornerPoints3(frame_options.board);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<FrameObservations> frames;
  for (int f = 0; f < num_frames; ++f) {
    FrameObservations frame;
    frame.name = "frame " + std::to_string(f);
    for (const Eigen::Vector3d& p : p_on_board) {
      const Eigen::Vector3d p_in_rgb = (*poses)[f] * p;
      Eigen::Vector2d rgb_px, thermal_px;
      CHECK(
          Project(Rig().rgb.type, Rig().rgb.params.data(), p_in_rgb, &rgb_px));
      CHECK(Project(Rig().thermal.type,
                    Rig().thermal.params.data(),
                    Rig().thermal_from_rgb * p_in_rgb,
                    &thermal_px));
      thermal_px += thermal_noise_px *
                    Eigen::Vector2d(normal(Random()), normal(Random()));
      const double dz = depth_noise_m * normal(Random());
      frame.rgb_px.push_back(rgb_px);
      frame.p_in_rgb.push_back(p_in_rgb * (1.0 + dz / p_in_rgb.z()));
      frame.thermal_px.push_back(thermal_px);
    }
    frames.push_back(frame);
  }
  return frames;
}

// Makes the frames harder, so that every path of Seed and Refine runs: two
// corners of frame 0 without depth, frame 1's thermal corners in the reversed
// order (the chessboard's 180-degree ambiguity), and three thermal corners
// displaced by 12 px (outliers).
void Complicate(std::vector<FrameObservations>* frames) {
  CHECK_GE(frames->size(), 3u);
  (*frames)[0].p_in_rgb[4].reset();
  (*frames)[0].p_in_rgb[19].reset();
  std::reverse((*frames)[1].thermal_px.begin(), (*frames)[1].thermal_px.end());
  (*frames)[2].thermal_px[7] += Eigen::Vector2d(12.0, 0.0);
  (*frames)[2].thermal_px[22] += Eigen::Vector2d(0.0, -12.0);
  frames->back().thermal_px[13] += Eigen::Vector2d(-8.5, 8.5);
}

// Bit-equal doubles, NaN equal to NaN (the residuals of corners without a
// point, the RMS of an unused frame).
bool Same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

bool SamePose(const Rigid3& a, const Rigid3& b) {
  return a.rotation.coeffs() == b.rotation.coeffs() &&
         a.translation == b.translation;
}

void ExpectSameFrame(const FrameResult& a, const FrameResult& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.used, b.used);
  EXPECT_EQ(a.reversed, b.reversed);
  EXPECT_TRUE(Same(a.angle_as_detected_deg, b.angle_as_detected_deg));
  EXPECT_TRUE(Same(a.angle_reversed_deg, b.angle_reversed_deg));
  EXPECT_TRUE(Same(a.pnp_rms_as_detected_px, b.pnp_rms_as_detected_px));
  EXPECT_TRUE(Same(a.pnp_rms_reversed_px, b.pnp_rms_reversed_px));
  EXPECT_TRUE(SamePose(a.pnp_thermal_from_rgb, b.pnp_thermal_from_rgb));
  EXPECT_EQ(a.num_corners, b.num_corners);
  EXPECT_EQ(a.num_without_depth, b.num_without_depth);
  EXPECT_EQ(a.num_outliers, b.num_outliers);
  EXPECT_TRUE(Same(a.rms_px, b.rms_px)) << a.rms_px << " vs " << b.rms_px;
  ASSERT_EQ(a.residuals_px.size(), b.residuals_px.size());
  for (size_t c = 0; c < a.residuals_px.size(); ++c) {
    EXPECT_TRUE(Same(a.residuals_px[c].x(), b.residuals_px[c].x()) &&
                Same(a.residuals_px[c].y(), b.residuals_px[c].y()))
        << "corner " << c << ": " << a.residuals_px[c].transpose() << " vs "
        << b.residuals_px[c].transpose();
  }
  EXPECT_EQ(a.outlier, b.outlier);
}

// |a - b| <= rel_tol * max |b|, elementwise, same shape; rel_tol 0 = the same
// doubles.
bool SameMatrix(const Eigen::MatrixXd& a,
                const Eigen::MatrixXd& b,
                double rel_tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  if (a.size() == 0) return true;
  return ((a - b).cwiseAbs().array() <= rel_tol * b.cwiseAbs().maxCoeff())
      .all();
}

// Every field of the two results the same doubles, not merely close (the
// solver runs but for their wall time); the refined covariances within
// covariance_rel_tol of each other (0: the same doubles).
void ExpectSameResult(const Result& a,
                      const Result& b,
                      double covariance_rel_tol) {
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.seed_params, b.seed_params);
  EXPECT_EQ(a.params, b.params);
  EXPECT_TRUE(SamePose(a.seed_thermal_from_rgb, b.seed_thermal_from_rgb));
  EXPECT_TRUE(SamePose(a.thermal_from_rgb, b.thermal_from_rgb));
  EXPECT_EQ(a.seed_method, b.seed_method);
  EXPECT_EQ(a.intrinsics_refined, b.intrinsics_refined);
  EXPECT_EQ(a.intrinsics_note, b.intrinsics_note);
  EXPECT_EQ(a.has_covariance, b.has_covariance);
  EXPECT_EQ(a.covariance_message, b.covariance_message);
  EXPECT_TRUE(
      SameMatrix(a.pose_covariance, b.pose_covariance, covariance_rel_tol))
      << a.pose_covariance - b.pose_covariance;
  EXPECT_EQ(a.free_params, b.free_params);
  EXPECT_TRUE(SameMatrix(
      a.intrinsics_covariance, b.intrinsics_covariance, covariance_rel_tol))
      << a.intrinsics_covariance - b.intrinsics_covariance;
  EXPECT_EQ(a.has_seed_covariance, b.has_seed_covariance);
  EXPECT_TRUE(SameMatrix(a.seed_pose_covariance, b.seed_pose_covariance, 0.0));
  EXPECT_TRUE(Same(a.seed_rms_px, b.seed_rms_px));
  EXPECT_TRUE(Same(a.rms_px, b.rms_px));
  EXPECT_TRUE(Same(a.inlier_rms_px, b.inlier_rms_px));
  EXPECT_TRUE(Same(a.sigma_px, b.sigma_px));
  EXPECT_TRUE(Same(a.outlier_threshold_px, b.outlier_threshold_px));
  EXPECT_TRUE(Same(a.loss_scale_px, b.loss_scale_px));
  EXPECT_EQ(a.num_used, b.num_used);
  EXPECT_EQ(a.num_outliers, b.num_outliers);
  EXPECT_EQ(a.num_reversed_frames, b.num_reversed_frames);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t f = 0; f < a.frames.size(); ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    ExpectSameFrame(a.frames[f], b.frames[f]);
  }
  ASSERT_EQ(a.solver_runs.size(), b.solver_runs.size());
  for (size_t k = 0; k < a.solver_runs.size(); ++k) {
    const ReportSolverRun& ra = a.solver_runs[k];
    const ReportSolverRun& rb = b.solver_runs[k];
    EXPECT_EQ(ra.stage, rb.stage) << "run " << k;
    EXPECT_EQ(ra.brief_report, rb.brief_report) << "run " << k;
    EXPECT_EQ(ra.iterations, rb.iterations) << "run " << k;
    EXPECT_EQ(ra.initial_cost, rb.initial_cost) << "run " << k;
    EXPECT_EQ(ra.final_cost, rb.final_cost) << "run " << k;
    EXPECT_EQ(ra.termination, rb.termination) << "run " << k;
    EXPECT_EQ(ra.usable, rb.usable) << "run " << k;
  }
  EXPECT_EQ(a.warnings, b.warnings);
}

// 1. Calibrate is Seed then Refine, with a guess and with Zhang's seed, with
// and without the depth prior.
struct Case {
  const char* name;
  bool guess;
  bool depth_prior;
};

class RefineOfSeed : public ::testing::TestWithParam<Case> {};

TEST_P(RefineOfSeed, IsCalibrate) {
  // With the depth prior the covariance problem has a point block per corner
  // (over core/optim/covariance.cc's 64 free parameters, so Ceres' DENSE_SVD,
  // whose column order likely follows the blocks' heap addresses) and is not
  // bit-reproducible: two Calibrate() calls on the same frames differ by up
  // to 1.2e-11 of the largest entry (measured), so 1e-9. Without it: the same
  // doubles.
  constexpr double kPointCovarianceRelTol = 1e-9;
  const Case& c = GetParam();
  std::vector<FrameObservations> frames =
      MakeFrames(6, kThermalNoisePx, c.depth_prior ? kDepthNoiseM : 0.0);
  Complicate(&frames);
  Options options = DefaultOptions();
  if (c.guess) options.thermal_guess = PerturbedGuess();
  if (c.depth_prior) options.depth_sigma_m = kDepthNoiseM;

  const Result calibrated = Calibrate(frames, options);
  ASSERT_TRUE(calibrated.ok) << calibrated.message;
  const Result seeded = Seed(frames, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  const Result refined = Refine(frames, seeded, options);
  ASSERT_TRUE(refined.ok) << refined.message;

  // The data took the paths Complicate() meant.
  EXPECT_NE(refined.seed_method.find(c.guess ? "given guess" : "Zhang"),
            std::string::npos)
      << refined.seed_method;
  EXPECT_TRUE(refined.intrinsics_refined) << refined.intrinsics_note;
  EXPECT_EQ(refined.num_reversed_frames, 1);
  EXPECT_EQ(refined.frames[0].num_without_depth, 2);
  EXPECT_GE(refined.num_outliers, 3);
  EXPECT_TRUE(refined.has_covariance) << refined.covariance_message;
  EXPECT_FALSE(refined.solver_runs.empty());
  if (c.depth_prior) {
    EXPECT_NE(refined.solver_runs.back().stage.find("points free"),
              std::string::npos)
        << refined.solver_runs.back().stage;
  }

  ExpectSameResult(
      refined, calibrated, c.depth_prior ? kPointCovarianceRelTol : 0.0);
}

INSTANTIATE_TEST_SUITE_P(SeedRefine,
                         RefineOfSeed,
                         ::testing::Values(Case{"Guess", true, false},
                                           Case{"GuessDepthPrior", true, true},
                                           Case{"Zhang", false, false},
                                           Case{
                                               "ZhangDepthPrior", false, true}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.name);
                         });

// The scalar sigma of the norm of a 3-vector error with covariance `block`:
// sqrt(E|e|^2) = sqrt(trace).
double NormSigma(const Eigen::Matrix3d& block) {
  return std::sqrt(block.trace());
}

// 2. Refine from a start that is not the seed: the seed's thermal_from_rgb
// turned by 2 deg and moved by 10 mm, fx and fy 3 % up, converges to the
// truth, and to the minimum it reaches from the seed. 8 frames, thermal noise
// kThermalNoisePx (0.3 px), Zhang's seed; with the depth prior also
// kDepthNoiseM (1 mm) on the lifted points. Measured over the default seed
// and seeds 1-8: the worst error 3.1 sigma (an intrinsic; the pose's at most
// 2.2 sigma), no corner flagged.
void ExpectConvergesFromAPerturbedStart(bool depth_prior) {
  // The minimum reached from either start agrees to a small fraction of its
  // sigma: Ceres' convergence tolerances, not the noise, set the difference
  // (measured: at most 1.4e-6 sigma, 4e-13 with the depth prior).
  constexpr double kSameMinimumSigmas = 1e-3;
  const std::vector<FrameObservations> frames =
      MakeFrames(8, kThermalNoisePx, depth_prior ? kDepthNoiseM : 0.0);
  Options options = DefaultOptions();  // Zhang's seed
  if (depth_prior) options.depth_sigma_m = kDepthNoiseM;
  const Result seeded = Seed(frames, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  ASSERT_TRUE(seeded.intrinsics_refined) << seeded.intrinsics_note;

  Result start = seeded;
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  const Eigen::Vector3d shift = Eigen::Vector3d(-3.0, 1.0, 2.0).normalized();
  start.seed_thermal_from_rgb =
      Rigid3(QuaternionFromRotationVector(2.0 / kRadToDeg * axis) *
                 seeded.seed_thermal_from_rgb.rotation,
             seeded.seed_thermal_from_rgb.translation + 0.010 * shift);
  start.seed_params[0] *= 1.03;
  start.seed_params[1] *= 1.03;
  const Result from_start = Refine(frames, start, options);
  ASSERT_TRUE(from_start.ok) << from_start.message;
  ASSERT_TRUE(from_start.has_covariance) << from_start.covariance_message;
  EXPECT_EQ(from_start.seed_params, start.seed_params);
  EXPECT_TRUE(from_start.seed_thermal_from_rgb.rotation.coeffs() ==
              start.seed_thermal_from_rgb.rotation.coeffs());

  const Rigid3& truth = Rig().thermal_from_rgb;
  const double angle_rad = RotationAngleBetween(
      from_start.thermal_from_rgb.rotation, truth.rotation);
  const double distance_m =
      (from_start.thermal_from_rgb.translation - truth.translation).norm();
  const double angle_sigma_rad =
      NormSigma(from_start.pose_covariance.topLeftCorner<3, 3>());
  const double distance_sigma_m =
      NormSigma(from_start.pose_covariance.bottomRightCorner<3, 3>());
  EXPECT_LT(angle_rad, kSigmas * angle_sigma_rad)
      << angle_rad * kRadToDeg << " deg, sigma " << angle_sigma_rad * kRadToDeg
      << " deg";
  EXPECT_LT(distance_m, kSigmas * distance_sigma_m)
      << distance_m * 1e3 << " mm, sigma " << distance_sigma_m * 1e3 << " mm";
  const std::vector<double>& true_params = Rig().thermal.params;
  ASSERT_EQ(from_start.intrinsics_covariance.rows(),
            static_cast<int>(from_start.free_params.size()));
  ASSERT_FALSE(from_start.free_params.empty());
  for (size_t k = 0; k < from_start.free_params.size(); ++k) {
    const int i = from_start.free_params[k];
    const double sigma = std::sqrt(from_start.intrinsics_covariance(k, k));
    EXPECT_LT(std::abs(from_start.params[i] - true_params[i]), kSigmas * sigma)
        << ParamNames(kThermalModel)[i] << " = " << from_start.params[i]
        << ", truth " << true_params[i] << ", sigma " << sigma;
  }

  const Result from_seed = Refine(frames, seeded, options);
  ASSERT_TRUE(from_seed.ok) << from_seed.message;
  ASSERT_EQ(from_seed.free_params, from_start.free_params);
  for (size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(from_start.frames[f].outlier, from_seed.frames[f].outlier) << f;
  }
  EXPECT_LT(RotationAngleBetween(from_start.thermal_from_rgb.rotation,
                                 from_seed.thermal_from_rgb.rotation),
            kSameMinimumSigmas * angle_sigma_rad);
  EXPECT_LT((from_start.thermal_from_rgb.translation -
             from_seed.thermal_from_rgb.translation)
                .norm(),
            kSameMinimumSigmas * distance_sigma_m);
  for (size_t k = 0; k < from_seed.free_params.size(); ++k) {
    const int i = from_seed.free_params[k];
    EXPECT_LT(
        std::abs(from_start.params[i] - from_seed.params[i]),
        kSameMinimumSigmas * std::sqrt(from_seed.intrinsics_covariance(k, k)))
        << ParamNames(kThermalModel)[i];
  }
}

TEST(SeedRefine, RefineFromAPerturbedStartConvergesToTheTruth) {
  ExpectConvergesFromAPerturbedStart(/*depth_prior=*/false);
}

TEST(SeedRefine, RefineFromAPerturbedStartConvergesWithTheDepthPrior) {
  ExpectConvergesFromAPerturbedStart(/*depth_prior=*/true);
}

// 3. Seed alone.
TEST(SeedRefine, SeedMarksTheFramesItUsed) {
  std::vector<FrameObservations> frames = MakeFrames(5, 0.0);
  // Frame 2 keeps 5 corners with depth: one fewer than a frame needs.
  for (size_t i = 5; i < frames[2].p_in_rgb.size(); ++i) {
    frames[2].p_in_rgb[i].reset();
  }
  // Frame 3 loses two: still enough.
  frames[3].p_in_rgb[0].reset();
  frames[3].p_in_rgb[29].reset();
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  const Result seeded = Seed(frames, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  ASSERT_EQ(seeded.frames.size(), frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(seeded.frames[f].used, f != 2) << f;
    EXPECT_EQ(seeded.frames[f].name, frames[f].name);
  }
  EXPECT_EQ(seeded.frames[2].num_without_depth, 25);
  EXPECT_EQ(seeded.frames[3].num_without_depth, 2);
  const auto skipped = std::find_if(
      seeded.warnings.begin(), seeded.warnings.end(), [](const std::string& w) {
        return w.find("frame 2: skipped: only 5 of 30 corners have depth") !=
               std::string::npos;
      });
  EXPECT_NE(skipped, seeded.warnings.end());
  EXPECT_NE(seeded.seed_method.find("robust mean of the 4 frames"),
            std::string::npos)
      << seeded.seed_method;

  // Refine runs on the used frames only: the skipped frame has no residuals.
  const Result refined = Refine(frames, seeded, options);
  ASSERT_TRUE(refined.ok) << refined.message;
  EXPECT_EQ(refined.num_used, 3 * 30 + 28);
  EXPECT_TRUE(std::isnan(refined.frames[2].rms_px));
  for (const Eigen::Vector2d& r : refined.frames[2].residuals_px) {
    EXPECT_TRUE(r.array().isNaN().all());
  }
  EXPECT_FALSE(refined.frames[3].residuals_px[1].array().isNaN().any());
  EXPECT_TRUE(refined.frames[3].residuals_px[0].array().isNaN().all());
}

TEST(SeedRefine, SeedWithoutAGuessNeedsThreeUsableFrames) {
  std::vector<FrameObservations> frames = MakeFrames(3, kThermalNoisePx);
  // Two frames, no guess: Zhang's closed form needs three.
  const std::vector<FrameObservations> two(frames.begin(), frames.begin() + 2);
  const Result from_two = Seed(two, DefaultOptions());
  EXPECT_FALSE(from_two.ok);
  EXPECT_NE(from_two.message.find("at least 3 usable frames"),
            std::string::npos)
      << from_two.message;
  EXPECT_NE(from_two.message.find("2 given"), std::string::npos)
      << from_two.message;
  EXPECT_NE(from_two.message.find("--thermal_intrinsics"), std::string::npos)
      << from_two.message;

  // Three frames of which one has too few corners with depth: two usable.
  for (size_t i = 3; i < frames[1].p_in_rgb.size(); ++i) {
    frames[1].p_in_rgb[i].reset();
  }
  const Result from_three = Seed(frames, DefaultOptions());
  EXPECT_FALSE(from_three.ok);
  EXPECT_NE(from_three.message.find("2 given"), std::string::npos)
      << from_three.message;
  EXPECT_TRUE(from_three.seed_params.empty());

  // With a guess the two frames seed.
  Options options = DefaultOptions();
  options.thermal_guess = PerturbedGuess();
  EXPECT_TRUE(Seed(two, options).ok);
}

TEST(SeedRefine, SeedFillsTheClosedFormAndLeavesTheRefinedPartEmpty) {
  // Noise-free corners and the true intrinsics as the guess. The robust mean
  // of the frames' PnP poses is a seed, not an estimate: 0.01 deg and 0.1 mm
  // are far inside the refinement's basin (measured: 2.2e-4 deg and 1.3e-6 m,
  // not round-off, because frame 2's PnP lands in a wrong minimum: see
  // DISABLED_SeedPnPIsExactOnNoiseFreeCorners).
  constexpr double kSeedDeg = 0.01;
  constexpr double kSeedM = 1e-4;
  std::vector<FrameObservations> frames = MakeFrames(4, 0.0);
  std::reverse(frames[3].thermal_px.begin(), frames[3].thermal_px.end());
  Options options = DefaultOptions();
  options.thermal_guess = Rig().thermal.params;
  const Result seeded = Seed(frames, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  EXPECT_TRUE(seeded.message.empty()) << seeded.message;

  // The closed form.
  EXPECT_EQ(seeded.seed_params, Rig().thermal.params);
  EXPECT_NE(seeded.seed_method.find("given guess"), std::string::npos)
      << seeded.seed_method;
  const Rigid3& truth = Rig().thermal_from_rgb;
  EXPECT_LT(RotationAngleBetween(seeded.seed_thermal_from_rgb.rotation,
                                 truth.rotation) *
                kRadToDeg,
            kSeedDeg);
  EXPECT_LT(
      (seeded.seed_thermal_from_rgb.translation - truth.translation).norm(),
      kSeedM);
  EXPECT_EQ(seeded.num_reversed_frames, 1);
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameResult& frame = seeded.frames[f];
    EXPECT_TRUE(frame.used) << f;
    EXPECT_EQ(frame.reversed, f == 3) << f;
    EXPECT_EQ(frame.num_corners, 30);
    EXPECT_EQ(frame.num_without_depth, 0);
  }
  EXPECT_TRUE(seeded.intrinsics_refined) << seeded.intrinsics_note;
  const std::vector<int> all_but_k3 = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(seeded.free_params, all_but_k3);

  // The refined part is empty.
  EXPECT_TRUE(seeded.params.empty());
  EXPECT_TRUE(SamePose(seeded.thermal_from_rgb, Rigid3()));
  EXPECT_FALSE(seeded.has_covariance);
  EXPECT_TRUE(seeded.pose_covariance.isZero(0.0));
  EXPECT_EQ(seeded.intrinsics_covariance.size(), 0);
  EXPECT_FALSE(seeded.has_seed_covariance);
  EXPECT_TRUE(seeded.seed_pose_covariance.isZero(0.0));
  EXPECT_TRUE(seeded.solver_runs.empty());
  EXPECT_EQ(seeded.num_used, 0);
  EXPECT_EQ(seeded.num_outliers, 0);
  EXPECT_EQ(seeded.rms_px, 0.0);
  EXPECT_EQ(seeded.sigma_px, 0.0);
  for (const FrameResult& frame : seeded.frames) {
    EXPECT_TRUE(std::isnan(frame.rms_px));
    EXPECT_EQ(frame.num_outliers, 0);
    ASSERT_EQ(frame.residuals_px.size(), 30u);
    for (const Eigen::Vector2d& r : frame.residuals_px) {
      EXPECT_TRUE(r.array().isNaN().all());
    }
    EXPECT_EQ(frame.outlier, std::vector<bool>(30, false));
  }
}

// On these noise-free corners with the true intrinsics every frame's PnP
// (core/solvers/pnp.h) is exact up to round-off, in both corner orders. With
// OpenCV 4.6's SQPnP alone, frame 2 came out 12.6 deg and 73 mm off the truth
// with a PnP RMS of 2.68 px (and frame 3 3e-5 deg off): SolvePnP now also
// starts from IPPE and the iterative solve and keeps the lowest RMS.
TEST(SeedRefine, SeedPnPIsExactOnNoiseFreeCorners) {
  // Round-off of a noise-free PnP (frames 0 and 1: 3e-12 deg, RMS 6e-12 px).
  constexpr double kExactDeg = 1e-6;
  constexpr double kExactM = 1e-9;
  std::vector<FrameObservations> frames = MakeFrames(4, 0.0);
  std::reverse(frames[3].thermal_px.begin(), frames[3].thermal_px.end());
  Options options = DefaultOptions();
  options.thermal_guess = Rig().thermal.params;
  const Result seeded = Seed(frames, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  const Rigid3& truth = Rig().thermal_from_rgb;
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameResult& frame = seeded.frames[f];
    EXPECT_LT(RotationAngleBetween(frame.pnp_thermal_from_rgb.rotation,
                                   truth.rotation) *
                  kRadToDeg,
              kExactDeg)
        << "frame " << f << ", PnP RMS as detected "
        << frame.pnp_rms_as_detected_px << " px, reversed "
        << frame.pnp_rms_reversed_px << " px";
    EXPECT_LT(
        (frame.pnp_thermal_from_rgb.translation - truth.translation).norm(),
        kExactM)
        << "frame " << f;
  }
}

}  // namespace
}  // namespace calib::thermal_rgb
