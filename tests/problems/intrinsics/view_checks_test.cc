// The view checks of a camera calibration (issue 14, item 1;
// problems/intrinsics/view_checks.h): a board behind the camera is dropped
// with a message, a board seen edge-on and a view whose corners fit far
// worse than the others' are warnings; each with a case that trips it and
// one that does not, on synthetic views with known answers.
#include "problems/intrinsics/view_checks.h"

#include "core/geometry/rigid3.h"
#include "core/synthetic/board_images.h"
#include "problems/intrinsics/intrinsics.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <glog/logging.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib::intrinsics {
namespace {

using calib::testing::Random;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

const Eigen::Vector2i kImageSize(640, 480);
const std::vector<double> kTruth = {
    520.0, 515.0, 322.0, 241.0, -0.25, 0.08, 0.001, -0.0005, 0.0};
constexpr CameraModelType kModel = CameraModelType::kRadtan5;

PlanarBoard NineBySix() { return PlanarBoard{9, 6, 0.025}; }

// Views of the whole board at RandomBoardPoses, N(0, noise_px) per axis.
std::vector<View> MakeViews(int num_views, double noise_px) {
  const PlanarBoard board = NineBySix();
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = num_views;
  const std::optional<std::vector<Rigid3>> truth = RandomBoardPoses(
      kModel, kTruth, kImageSize, board, pose_options, &Random());
  CHECK(truth.has_value());
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<View> views;
  for (int v = 0; v < num_views; ++v) {
    std::vector<Eigen::Vector2d> pixels;
    CHECK(ProjectBoardCorners(kModel, kTruth, board, (*truth)[v], &pixels));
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
  return views;
}

Options OptionsFor() {
  Options options;
  options.model = kModel;
  return options;
}

std::vector<Eigen::Vector2d> BoardPoints() {
  const PlanarBoard board = NineBySix();
  std::vector<Eigen::Vector2d> points;
  for (int id = 0; id < 54; ++id) points.push_back(board.Point(id));
  return points;
}

TEST(ViewChecks, DepthAndViewingAngleHaveTheirKnownValues) {
  const std::vector<Eigen::Vector2d> points = BoardPoints();
  // The board 0.5 m ahead, facing the camera: 0 deg; its nearest corner at
  // z = 0.5 m.
  Rigid3 facing(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.5));
  EXPECT_DOUBLE_EQ(MinBoardDepthM(facing, points), 0.5);
  const Eigen::Vector2d centre(0.1, 0.0625);  // (8 x 0.025 / 2, 5 x 0.025 / 2)
  facing.translation = Eigen::Vector3d(-centre.x(), -centre.y(), 0.5);
  EXPECT_NEAR(ViewingAngleDeg(facing, points), 0.0, 1e-9);
  // Turned by 87 deg about the board's x axis through its centre: 87 deg.
  const Eigen::Quaterniond turn(
      Eigen::AngleAxisd(87.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d c3(centre.x(), centre.y(), 0.0);
  const Rigid3 edge_on(turn, Eigen::Vector3d(0, 0, 0.5) - (turn * c3));
  EXPECT_NEAR(ViewingAngleDeg(edge_on, points), 87.0, 1e-9);
  // Behind: translated to z = -0.5 m.
  const Rigid3 behind(Eigen::Quaterniond::Identity(),
                      Eigen::Vector3d(0, 0, -0.5));
  EXPECT_LT(MinBoardDepthM(behind, points), 0.0);
}

// "Behind the camera" depends on the model. The board 0.5 m away, its
// origin 100 deg from the optical axis (its corners 85-117 deg): a
// perspective camera cannot see it (Z < 0); an equidistant fisheye (Kannala-
// Brandt with k = 0, theta_d = theta up to 180 deg) sees every corner; with
// k1 = -0.2, theta_d(theta) = theta (1 - 0.2 theta^2) stops increasing at
// theta = 1/sqrt(0.6) = 74 deg, and the corners beyond fold back.
TEST(ViewChecks, WhatTheCameraCannotSeeDependsOnTheModel) {
  const std::vector<Eigen::Vector2d> points = BoardPoints();
  const double a = 100.0 * M_PI / 180.0;
  const Rigid3 side(Eigen::Quaterniond::Identity(),
                    0.5 * Eigen::Vector3d(std::sin(a), 0.0, std::cos(a)));
  const Rigid3 facing(Eigen::Quaterniond::Identity(),
                      Eigen::Vector3d(-0.1, -0.0625, 0.5));

  EXPECT_FALSE(FirstUnseenCorner(kModel, kTruth, facing, points));
  const std::optional<UnseenCorner> perspective =
      FirstUnseenCorner(kModel, kTruth, side, points);
  ASSERT_TRUE(perspective);
  EXPECT_LE(perspective->z_m, 0.0);
  EXPECT_FALSE(perspective->folds_back);
  EXPECT_THAT(BehindCameraMessage("v1", *perspective, kModel, "in the test"),
              HasSubstr("v1: the board is behind the camera in the test (a "
                        "corner at z = "));

  const CameraModelType fisheye = CameraModelType::kKannalaBrandt4;
  const std::vector<double> equidistant = {
      200.0, 200.0, 320.0, 240.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(FirstUnseenCorner(fisheye, equidistant, side, points));
  EXPECT_FALSE(FirstUnseenCorner(fisheye, equidistant, facing, points));

  std::vector<double> folding = equidistant;
  folding[4] = -0.2;
  EXPECT_FALSE(FirstUnseenCorner(fisheye, folding, facing, points));
  const std::optional<UnseenCorner> folded =
      FirstUnseenCorner(fisheye, folding, side, points);
  ASSERT_TRUE(folded);
  EXPECT_TRUE(folded->folds_back);
  EXPECT_GT(folded->incidence_deg, 74.0);
  EXPECT_THAT(BehindCameraMessage("v2", *folded, fisheye, "in the test"),
              HasSubstr("v2: a board corner is "));
  EXPECT_THAT(BehindCameraMessage("v2", *folded, fisheye, "in the test"),
              HasSubstr(" deg from the optical axis in the test, where the "
                        "kannala_brandt4 model folds back"));
}

TEST(ViewChecks, EdgeOnBoardsAreWarnedAboutAndFacingOnesAreNot) {
  const std::vector<Eigen::Vector2d> points = BoardPoints();
  const Eigen::Vector3d c3(0.1, 0.0625, 0.0);
  std::vector<ViewStats> views(4);
  for (int v = 0; v < 4; ++v) {
    const double angle_deg = v == 2 ? 86.0 : 20.0 * v;
    const Eigen::Quaterniond turn(
        Eigen::AngleAxisd(angle_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()));
    views[v].name = "view" + std::to_string(v);
    views[v].camera_from_board =
        Rigid3(turn, Eigen::Vector3d(0, 0, 0.5) - (turn * c3));
    views[v].inlier_rms_error_px = 0.2;
  }
  const std::vector<std::string> w =
      ViewWarnings(views, std::vector<std::vector<Eigen::Vector2d>>(4, points));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_THAT(w[0],
              HasSubstr("view2: the board is seen edge-on (its normal "
                        "86.0 deg from the viewing ray"));
}

// A seed that puts one board behind the camera: that view is dropped before
// the solve, named with its depth; the others calibrate as usual. Without
// the flip nothing is dropped.
TEST(ViewChecks, ABoardBehindTheCameraIsDropped) {
  const std::vector<View> views = MakeViews(12, 0.3);
  const Options options = OptionsFor();
  Result seeded = Seed(NineBySix(), views, kImageSize, options);
  ASSERT_TRUE(seeded.ok) << seeded.message;
  const Result clean = Refine(NineBySix(), views, kImageSize, seeded, options);
  ASSERT_TRUE(clean.ok) << clean.message;
  EXPECT_EQ(clean.views.size(), 12u);
  for (const std::string& s : clean.skipped_views)
    EXPECT_THAT(s, Not(HasSubstr("behind the camera")));

  Rigid3& pose = seeded.closed_form.camera_from_board[4];
  pose.translation.z() = -pose.translation.z();
  const Result result = Refine(NineBySix(), views, kImageSize, seeded, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.views.size(), 11u);
  ASSERT_EQ(result.skipped_views.size(), 1u);
  EXPECT_THAT(result.skipped_views[0],
              HasSubstr("view4: the board is behind the camera at the "
                        "closed-form seed (a corner at z = -"));
  for (const ViewStats& v : result.views) EXPECT_NE(v.name, "view4");
  EXPECT_EQ(result.refined.camera_from_board.size(), 11u);
  EXPECT_EQ(result.closed_form.camera_from_board.size(), 11u);
}

// Every corner of one view moved by 0.85 px in a random direction (0.2 px
// noise): the refinement flags about 23 of its 54 corners, fewer than half,
// so the veto keeps the view, and its inlier RMS is still 2.3 times the
// median view's (0.46 px against 0.20 px): a warning naming it.
TEST(ViewChecks, AViewThatFitsFarWorseIsNamed) {
  std::vector<View> views = MakeViews(12, 0.2);
  const Options options = OptionsFor();
  const Result clean = Calibrate(NineBySix(), views, kImageSize, options);
  ASSERT_TRUE(clean.ok) << clean.message;
  for (const std::string& w : clean.warnings)
    EXPECT_THAT(w, Not(HasSubstr("far worse"))) << w;

  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (Eigen::Vector2d& p : views[7].pixels) {
    const double angle = 2 * M_PI * unit(Random());
    p += 0.85 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  const Result result = Calibrate(NineBySix(), views, kImageSize, options);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.views.size(), 12u);
  int named = 0;
  for (const std::string& w : result.warnings) {
    if (w.find("far worse") == std::string::npos) continue;
    ++named;
    EXPECT_THAT(w, HasSubstr("view7: its corners fit the model far worse"));
  }
  std::string rms;
  for (const ViewStats& v : result.views)
    rms += " " + v.name + " " + std::to_string(v.inlier_rms_error_px) + " (" +
           std::to_string(v.num_outliers) + ")";
  EXPECT_EQ(named, 1) << rms;
}

}  // namespace
}  // namespace calib::intrinsics
