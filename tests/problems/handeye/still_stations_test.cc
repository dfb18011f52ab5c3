#include "problems/handeye/still_stations.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

using ::testing::HasSubstr;

constexpr double kT0 = 1700000000.0;
constexpr double kStopS = 1.5;  // the arm stands still this long
constexpr double kMoveS = 1.0;  // then moves to the next stop this long
constexpr int kNumStops = 5;
constexpr double kClockOffsetS = 0.03;  // camera stamp - robot time

Rigid3 StopPose(int i) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, i, 2).normalized();
  return Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * i + 0.1, axis)),
                Eigen::Vector3d(0.4 + 0.05 * i, -0.1 * i, 0.3));
}

// Stop i from kT0 + i (kStopS + kMoveS) for kStopS, then a move along the
// interpolated path to stop i + 1.
Rigid3 BaseFromGripper(double t) {
  const double period = kStopS + kMoveS;
  const int i = std::min(kNumStops - 1,
                         std::max(0, static_cast<int>((t - kT0) / period)));
  const double into = t - kT0 - i * period;
  if (into <= kStopS || i == kNumStops - 1) return StopPose(i);
  const double w = (into - kStopS) / kMoveS;
  const double s = 0.5 - 0.5 * std::cos(M_PI * std::min(1.0, w));
  const Rigid3 a = StopPose(i), b = StopPose(i + 1);
  return Rigid3(a.rotation.slerp(s, b.rotation),
                (1 - s) * a.translation + s * b.translation);
}

double EndS() { return kT0 + kNumStops * (kStopS + kMoveS) - kMoveS; }

TransformBuffer MakeTf() {
  TransformBuffer tf;
  std::string error;
  const Rigid3 world_from_base(Eigen::Quaterniond::Identity(),
                               Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(tf.Add("world", "base", 0.0, world_from_base, true, &error));
  for (double t = kT0; t <= EndS() + 1e-9; t += 0.01)
    EXPECT_TRUE(
        tf.Add("base", "gripper", t, BaseFromGripper(t), false, &error));
  return tf;
}

// Whether robot time t is inside stop i.
int StopAt(double t) {
  for (int i = 0; i < kNumStops; ++i) {
    const double begin = kT0 + i * (kStopS + kMoveS);
    if (t >= begin && t <= begin + kStopS) return i;
  }
  return -1;
}

TEST(StillStations, OneStationPerStopNeverAMovingImage) {
  const TransformBuffer tf = MakeTf();
  // Images at 10 Hz from before the tf data starts to after it ends, stamped
  // by a camera clock kClockOffsetS ahead of the robot's.
  std::vector<double> stamps;
  for (double t = kT0 - 0.5; t < EndS() + 0.5; t += 0.1)
    stamps.push_back(t + kClockOffsetS);
  StillStations still;
  std::string error;
  ASSERT_TRUE(FindStillStations(
      tf, "base", "gripper", stamps, StillOptions(), &still, &error))
      << error;
  ASSERT_EQ(still.stops.size(), static_cast<size_t>(kNumStops));
  ASSERT_EQ(still.stations.size(), static_cast<size_t>(kNumStops));
  EXPECT_GT(still.num_moving, 0);
  EXPECT_GT(still.num_no_tf, 0);
  EXPECT_EQ(still.num_still + still.num_moving + still.num_no_tf,
            static_cast<int>(stamps.size()));
  for (size_t k = 0; k < stamps.size(); ++k) {
    if (still.motion[k] != ImageMotion::kStill) continue;
    // A still image shows the arm (at its robot time) at a stop's pose, to
    // within the tolerance (the eased motion arrives within it a little
    // before the stop begins).
    const Rigid3 pose = BaseFromGripper(stamps[k] - kClockOffsetS);
    bool at_a_stop = false;
    for (int i = 0; i < kNumStops; ++i) {
      at_a_stop |=
          (pose.translation - StopPose(i).translation).norm() < 0.001 &&
          RotationAngleBetween(pose.rotation, StopPose(i).rotation) <
              0.1 * M_PI / 180;
    }
    EXPECT_TRUE(at_a_stop) << k;
  }
  for (int i = 0; i < kNumStops; ++i) {
    const int k = still.stations[i];
    EXPECT_EQ(StopAt(stamps[k] - kClockOffsetS), i);
    EXPECT_EQ(still.stops[i].station, k);
    EXPECT_GE(still.stops[i].images.size(), 8u);  // 1.5 s - 0.5 s at 10 Hz
    const Rigid3 truth = StopPose(i);
    EXPECT_LT(
        (still.base_from_gripper[i].translation - truth.translation).norm(),
        1e-9);
    // Nearest the stop's middle.
    const auto& images = still.stops[i].images;
    const double middle =
        0.5 * (stamps[images.front()] + stamps[images.back()]);
    EXPECT_LE(std::abs(stamps[k] - middle), 0.05 + 1e-9);
  }
  // An image before the tf data says why it was not judged.
  EXPECT_EQ(still.motion[0], ImageMotion::kNoTf);
  EXPECT_THAT(still.no_tf_reason[0], HasSubstr("extrapolation into the past"));
}

TEST(StillStations, ToleranceAndWindowDecide) {
  const TransformBuffer tf = MakeTf();
  // Just after the arm left stop 0: the window reaches into the motion.
  const double leaving = kT0 + kStopS + 0.1;
  const std::vector<double> stamps = {kT0 + 0.75, leaving};
  StillStations still;
  std::string error;
  StillOptions options;
  ASSERT_TRUE(FindStillStations(
      tf, "base", "gripper", stamps, options, &still, &error));
  EXPECT_EQ(still.motion[0], ImageMotion::kStill);
  EXPECT_EQ(still.motion[1], ImageMotion::kMoving);
  EXPECT_GT(still.moved_deg[1], options.tolerance_deg);
  // A window too short to reach the motion: both still, and two stops (the
  // poses differ).
  options.window_s = 0.02;
  const std::vector<double> early = {kT0 + 0.75, kT0 + kStopS - 0.05};
  ASSERT_TRUE(
      FindStillStations(tf, "base", "gripper", early, options, &still, &error));
  EXPECT_EQ(still.num_still, 2);
  EXPECT_EQ(still.stops.size(), 1u);  // same pose: one stop
}

TEST(StillStations, UnknownFramesFail) {
  const TransformBuffer tf = MakeTf();
  StillStations still;
  std::string error;
  EXPECT_FALSE(FindStillStations(
      tf, "base", "tool0", {kT0 + 1}, StillOptions(), &still, &error));
  EXPECT_THAT(error, HasSubstr("frame 'tool0' is not in the tf data"));
  // Through a static parent: world -> base -> gripper.
  EXPECT_TRUE(FindStillStations(
      tf, "world", "gripper", {kT0 + 0.75}, StillOptions(), &still, &error));
  EXPECT_EQ(still.stations.size(), 1u);
}

TEST(StillStations, OptionsCheck) {
  std::string error;
  EXPECT_TRUE(StillOptions().Check(&error));
  StillOptions options;
  options.window_s = 0;
  EXPECT_FALSE(options.Check(&error));
  options = StillOptions();
  options.tolerance_m = NAN;
  EXPECT_FALSE(options.Check(&error));
}

}  // namespace
}  // namespace calib::handeye
