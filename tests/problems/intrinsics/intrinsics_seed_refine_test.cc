// intrinsics::Seed and intrinsics::Refine called apart (issue 13, item 2):
// their composition is Calibrate, Refine converges from a start that is not
// the seed, Seed alone reports degenerate data and fills only the closed form,
// and Refine flags planted outliers.
#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"
#include "problems/intrinsics/intrinsics.h"
#include "tests/testing/random.h"

#include <glog/logging.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib::intrinsics {
namespace {

using calib::testing::Random;

const Eigen::Vector2i kImageSize(640, 480);
// The camera of intrinsics_test.cc: a laptop-like lens with barrel distortion.
const std::vector<double> kTruth = {
    520.0, 515.0, 322.0, 241.0, -0.25, 0.08, 0.001, -0.0005, 0.0};
constexpr CameraModelType kModel = CameraModelType::kRadtan5;
// Corner noise (px per axis) of the noisy cases: a good detector's.
constexpr double kNoisePx = 0.5;
// Bound on |estimate - truth| in reported sigmas (the brief's 4; Gaussian:
// P(|z| > 4) = 6e-5 per parameter).
constexpr double kSigmas = 4.0;

PlanarBoard NineBySix() { return PlanarBoard{9, 6, 0.025}; }

// Views of the whole board at poses from core/synthetic's RandomBoardPoses
// (the image covered, up to 45 deg tilt), every corner with N(0, noise_px)
// per axis; *poses (may be null) gets the true camera_from_board.
std::vector<View> MakeViews(int num_views,
                            double noise_px,
                            std::vector<Rigid3>* poses = nullptr,
                            CameraModelType model = kModel,
                            const std::vector<double>& params = kTruth) {
  const PlanarBoard board = NineBySix();
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = num_views;
  const std::optional<std::vector<Rigid3>> truth = RandomBoardPoses(
      model, params, kImageSize, board, pose_options, &Random());
  CHECK(truth.has_value());
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<View> views;
  for (int v = 0; v < num_views; ++v) {
    std::vector<Eigen::Vector2d> pixels;
    CHECK(ProjectBoardCorners(model, params, board, (*truth)[v], &pixels));
    View view;
    view.name = "view" + std::to_string(v);
    for (int id = 0; id < static_cast<int>(pixels.size()); ++id) {
      view.ids.push_back(id);
      view.pixels.push_back(
          pixels[id] +
          noise_px * Eigen::Vector2d(noise(Random()), noise(Random())));
    }
    views.push_back(view);
  }
  if (poses) *poses = *truth;
  return views;
}

// Displaces exactly round(fraction * corners) corners, chosen at random, by
// distance_px in a random direction; returns the flags [view][corner].
std::vector<std::vector<bool>> Displace(double fraction,
                                        double distance_px,
                                        std::vector<View>* views) {
  std::vector<std::pair<int, int>> all;
  std::vector<std::vector<bool>> planted(views->size());
  for (size_t v = 0; v < views->size(); ++v) {
    planted[v].assign((*views)[v].pixels.size(), false);
    for (size_t c = 0; c < (*views)[v].pixels.size(); ++c)
      all.push_back({static_cast<int>(v), static_cast<int>(c)});
  }
  std::shuffle(all.begin(), all.end(), Random());
  const int count = static_cast<int>(std::lround(fraction * all.size()));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < count; ++k) {
    const auto [v, c] = all[k];
    const double angle = 2 * M_PI * unit(Random());
    (*views)[v].pixels[c] +=
        distance_px * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    planted[v][c] = true;
  }
  return planted;
}

double Sigma(const Result& result, int i) {
  return std::sqrt(result.refined.covariance(i, i));
}

void ExpectWithinSigmasOfTheTruth(const Result& result) {
  ASSERT_EQ(result.refined.covariance.rows(), NumParams(kModel))
      << result.refined.covariance_message;
  for (int i = 0; i < NumParams(kModel); ++i) {
    EXPECT_LT(std::abs(result.refined.params[i] - kTruth[i]),
              kSigmas * Sigma(result, i))
        << ParamNames(kModel)[i] << " = " << result.refined.params[i]
        << ", truth " << kTruth[i] << ", sigma " << Sigma(result, i);
  }
}

bool SamePose(const Rigid3& a, const Rigid3& b) {
  return a.rotation.coeffs() == b.rotation.coeffs() &&
         a.translation == b.translation;
}

// 1. Calibrate is Seed then Refine: the same doubles, not merely close.
TEST(SeedRefine, RefineOfSeedIsCalibrate) {
  std::vector<View> views = MakeViews(15, kNoisePx);
  // A few displaced corners, so that the outlier rounds run too.
  Displace(0.03, 20.0, &views);
  const PlanarBoard board = NineBySix();
  const Options options;
  const Result calibrated = Calibrate(board, views, kImageSize, options);
  const Result seeded = Seed(board, views, kImageSize, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  const Result refined = Refine(board, views, kImageSize, seeded, options);
  ASSERT_TRUE(calibrated.ok) << calibrated.message;
  ASSERT_TRUE(refined.ok) << refined.message;
  EXPECT_GT(refined.num_outliers, 0);

  EXPECT_EQ(refined.closed_form.params, calibrated.closed_form.params);
  EXPECT_EQ(refined.refined.params, calibrated.refined.params);
  ASSERT_EQ(refined.refined.covariance.rows(),
            calibrated.refined.covariance.rows());
  EXPECT_TRUE((refined.refined.covariance.array() ==
               calibrated.refined.covariance.array())
                  .all());
  ASSERT_EQ(refined.refined.camera_from_board.size(),
            calibrated.refined.camera_from_board.size());
  for (size_t v = 0; v < refined.refined.camera_from_board.size(); ++v) {
    EXPECT_TRUE(SamePose(refined.refined.camera_from_board[v],
                         calibrated.refined.camera_from_board[v]))
        << "view " << v;
  }
  EXPECT_EQ(refined.view_indices, calibrated.view_indices);
  EXPECT_EQ(refined.skipped_views, calibrated.skipped_views);
  EXPECT_EQ(refined.sigma_px, calibrated.sigma_px);
  EXPECT_EQ(refined.refined.rms_error_px, calibrated.refined.rms_error_px);
  EXPECT_EQ(refined.num_outliers, calibrated.num_outliers);
  ASSERT_EQ(refined.corners.size(), calibrated.corners.size());
  for (size_t k = 0; k < refined.corners.size(); ++k) {
    EXPECT_EQ(refined.corners[k].outlier, calibrated.corners[k].outlier) << k;
    EXPECT_EQ(refined.corners[k].residual, calibrated.corners[k].residual) << k;
  }
  EXPECT_EQ(refined.stage_names, calibrated.stage_names);
}

// 2. Refine from a start that is not the seed: fx, fy 3 % off, cx 10 px off,
// no distortion (the poses stay the seed's) converges to the truth, and to
// the minimum it reaches from the seed.
TEST(SeedRefine, RefineFromAPerturbedStartConvergesToTheTruth) {
  // The minimum reached from either start agrees to a small fraction of its
  // sigma: Ceres' convergence tolerances, not the noise, set the difference
  // (measured: at most 4e-6 sigma over 9 data sets).
  constexpr double kSameMinimumSigmas = 1e-3;
  const std::vector<View> views = MakeViews(20, kNoisePx);
  const PlanarBoard board = NineBySix();
  const Options options;
  const Result seeded = Seed(board, views, kImageSize, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  Result start = seeded;
  std::vector<double>& params = start.closed_form.params;
  params[0] *= 1.03;
  params[1] *= 1.03;
  params[2] += 10.0;
  std::fill(params.begin() + 4, params.end(), 0.0);
  const Result from_start = Refine(board, views, kImageSize, start, options);
  ASSERT_TRUE(from_start.ok) << from_start.message;
  EXPECT_EQ(from_start.closed_form.params, params);
  ExpectWithinSigmasOfTheTruth(from_start);

  const Result from_seed = Refine(board, views, kImageSize, seeded, options);
  ASSERT_TRUE(from_seed.ok) << from_seed.message;
  ASSERT_EQ(from_start.corners.size(), from_seed.corners.size());
  for (size_t k = 0; k < from_seed.corners.size(); ++k) {
    EXPECT_EQ(from_start.corners[k].outlier, from_seed.corners[k].outlier) << k;
  }
  for (int i = 0; i < NumParams(kModel); ++i) {
    EXPECT_LT(
        std::abs(from_start.refined.params[i] - from_seed.refined.params[i]),
        kSameMinimumSigmas * Sigma(from_seed, i))
        << ParamNames(kModel)[i];
  }
}

// 3. Seed alone: fails with the reason on one view; otherwise fills the
// closed form (one pose per usable view, view_indices naming its input view)
// and leaves the refined part empty.
TEST(SeedRefine, SeedAloneFailsOnOneView) {
  const std::vector<View> views = MakeViews(1, kNoisePx);
  const Result seeded = Seed(NineBySix(), views, kImageSize, Options());
  EXPECT_FALSE(seeded.ok);
  EXPECT_NE(seeded.message.find("need at least 2 usable views, have 1"),
            std::string::npos)
      << seeded.message;
  EXPECT_TRUE(seeded.closed_form.params.empty());
  EXPECT_TRUE(seeded.refined.params.empty());
}

TEST(SeedRefine, SeedFillsTheClosedFormAndLeavesTheRefinedPartEmpty) {
  // A pinhole camera and noise-free corners: Zhang's closed form is then
  // exact up to the round-off of its SVDs (measured: poses within 1e-13 deg
  // and 1e-15 m), so every pose must be that of its own input view.
  constexpr double kExactDeg = 1e-6;
  constexpr double kExactM = 1e-8;
  constexpr double kExactPx = 1e-6;
  const std::vector<double> pinhole(kTruth.begin(), kTruth.begin() + 4);
  std::vector<Rigid3> truth;
  std::vector<View> views =
      MakeViews(10, 0.0, &truth, CameraModelType::kPinhole, pinhole);
  // A view of 3 corners is skipped: view_indices must step over it.
  View few = views[0];
  few.name = "three corners";
  few.ids.resize(3);
  few.pixels.resize(3);
  views.insert(views.begin() + 4, few);
  truth.insert(truth.begin() + 4, Rigid3());

  Options options;
  options.model = CameraModelType::kPinhole;
  const Result seeded = Seed(NineBySix(), views, kImageSize, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  const std::vector<int> expected_indices = {0, 1, 2, 3, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(seeded.view_indices, expected_indices);
  ASSERT_EQ(seeded.skipped_views.size(), 1u);
  EXPECT_NE(seeded.skipped_views[0].find("three corners"), std::string::npos)
      << seeded.skipped_views[0];

  ASSERT_EQ(seeded.closed_form.params.size(), pinhole.size());
  for (size_t i = 0; i < pinhole.size(); ++i) {
    EXPECT_NEAR(seeded.closed_form.params[i], pinhole[i], kExactPx)
        << ParamNames(CameraModelType::kPinhole)[i];
  }
  EXPECT_LT(seeded.closed_form.rms_error_px, kExactPx);
  ASSERT_EQ(seeded.closed_form.camera_from_board.size(),
            seeded.view_indices.size());
  for (size_t k = 0; k < seeded.view_indices.size(); ++k) {
    const Rigid3& pose = seeded.closed_form.camera_from_board[k];
    const Rigid3& true_pose = truth[seeded.view_indices[k]];
    EXPECT_LT(
        RotationAngleBetween(pose.rotation, true_pose.rotation) * 180 / M_PI,
        kExactDeg)
        << "pose " << k;
    EXPECT_LT((pose.translation - true_pose.translation).norm(), kExactM)
        << "pose " << k;
  }

  EXPECT_TRUE(seeded.refined.params.empty());
  EXPECT_EQ(seeded.refined.covariance.size(), 0);
  EXPECT_TRUE(seeded.refined.camera_from_board.empty());
  EXPECT_TRUE(seeded.corners.empty());
  EXPECT_TRUE(seeded.views.empty());
  EXPECT_TRUE(seeded.summaries.empty());
  EXPECT_EQ(seeded.num_outliers, 0);
}

// 4. 10 % of the corners displaced by 20 px (40 sigma): Refine from the seed
// flags every one, at most 1 % of the clean corners, and stays within 4
// sigma of the truth (measured over 9 data sets, the default seed and 1-8:
// every planted corner flagged, no clean one; the worst parameter 2.9 sigma).
TEST(SeedRefine, RefineFlagsPlantedOutliersAndStaysOnTheTruth) {
  constexpr double kMaxCleanFlaggedFraction = 0.01;  // the brief's bound
  std::vector<View> views = MakeViews(25, kNoisePx);
  const std::vector<std::vector<bool>> planted = Displace(0.1, 20.0, &views);
  const PlanarBoard board = NineBySix();
  const Options options;
  const Result seeded = Seed(board, views, kImageSize, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  const Result result = Refine(board, views, kImageSize, seeded, options);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.view_indices.size(), views.size());
  int num_planted = 0, num_clean = 0, clean_flagged = 0;
  for (const CornerResidual& corner : result.corners) {
    const int v = result.view_indices[corner.view];
    const View& view = views[v];
    const int c = static_cast<int>(
        std::find(view.ids.begin(), view.ids.end(), corner.id) -
        view.ids.begin());
    ASSERT_LT(c, static_cast<int>(view.ids.size()));
    if (planted[v][c]) {
      ++num_planted;
      EXPECT_TRUE(corner.outlier) << view.name << " corner " << corner.id
                                  << " residual " << corner.residual.norm();
    } else {
      ++num_clean;
      clean_flagged += corner.outlier;
    }
  }
  EXPECT_EQ(num_planted, static_cast<int>(std::lround(0.1 * 25 * 54)));
  EXPECT_LE(clean_flagged, kMaxCleanFlaggedFraction * num_clean)
      << clean_flagged << " of " << num_clean << " clean corners flagged";
  ExpectWithinSigmasOfTheTruth(result);
}

}  // namespace
}  // namespace calib::intrinsics
