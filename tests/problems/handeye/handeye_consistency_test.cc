// handeye::CheckConsistency (issue 14, item 1): stations whose motions rotate
// by other angles on the robot than in the camera, inputs that do not belong
// together, motions too long for a rig; each with a case that trips the check
// and one that does not, on calib's synthetic stations (known answers).
#include "problems/handeye/handeye_consistency.h"

#include "core/geometry/rigid3.h"
#include "core/synthetic/robot_motions.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

using calib::testing::Random;
using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

const HandEyeSetup kSetups[] = {HandEyeSetup::kEyeInHand,
                                HandEyeSetup::kEyeToHand};

RobotMotions Synthesize(HandEyeSetup setup,
                        int num_stations,
                        double noise_deg,
                        double noise_m,
                        double corrupted_fraction = 0.0) {
  RobotMotionOptions o;
  o.setup = setup;
  o.num_stations = num_stations;
  o.camera_rotation_sigma_deg = noise_deg;
  o.camera_translation_sigma_m = noise_m;
  o.corrupted_fraction = corrupted_fraction;
  std::string error;
  const auto motions = SynthesizeRobotMotions(o, &Random(), &error);
  EXPECT_TRUE(motions.has_value()) << error;
  return motions ? *motions : RobotMotions();
}

Consistency Check(const RobotMotions& m) {
  return CheckConsistency(
      m.setup, m.measured.base_from_gripper, m.measured.camera_from_target);
}

std::string Describe(const Consistency& c) {
  std::string s = "noise " + std::to_string(c.noise_deg) + " deg, median |d| " +
                  std::to_string(c.median_abs_angle_diff_deg) + " deg;";
  for (size_t i = 0; i < c.stations.size(); ++i)
    s += " " + std::to_string(i + 1) + ":" +
         std::to_string(c.stations[i].median_abs_angle_diff_deg);
  return s;
}

TEST(HandeyeConsistency, NoisyStationsPassInBothSetups) {
  for (const HandEyeSetup setup : kSetups) {
    for (int trial = 0; trial < 10; ++trial) {
      const RobotMotions m = Synthesize(setup, 20, 0.1, 0.001);
      const Consistency c = Check(m);
      EXPECT_EQ(c.num_pairs, 190);
      EXPECT_EQ(c.num_inconsistent, 0) << Describe(c);
      EXPECT_EQ(c.num_implausible_motion, 0);
      EXPECT_FALSE(c.inputs_disagree) << Describe(c);
      // A pair's angle difference has the noise of two camera poses' angles
      // (robot exact): about 0.1 deg x sqrt(2) x (1 .. sqrt(2)) per pair.
      EXPECT_GT(c.noise_deg, 0.02) << Describe(c);
      EXPECT_LT(c.noise_deg, 0.3) << Describe(c);
      EXPECT_TRUE(ConsistencyWarnings(c, m.measured).empty());
      EXPECT_EQ(ConsistencyFailure(c), "");
    }
  }
}

TEST(HandeyeConsistency, NoiseFreeStationsPass) {
  const RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 10, 0.0, 0.0);
  const Consistency c = Check(m);
  EXPECT_LT(c.noise_deg, 1e-9);
  EXPECT_EQ(c.num_inconsistent, 0) << Describe(c);
  EXPECT_FALSE(c.inputs_disagree);
}

TEST(HandeyeConsistency, FewerThanThreeStationsAreNotChecked) {
  const RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 3, 0.1, 0.001);
  std::vector<Rigid3> a(m.measured.base_from_gripper.begin(),
                        m.measured.base_from_gripper.begin() + 2);
  std::vector<Rigid3> b(m.measured.camera_from_target.begin(),
                        m.measured.camera_from_target.begin() + 2);
  const Consistency c = CheckConsistency(m.setup, a, b);
  EXPECT_EQ(c.num_pairs, 0);
  EXPECT_EQ(c.stations.size(), 2u);
  EXPECT_FALSE(c.inputs_disagree);
}

// A camera pose turned by 10 deg: the station is named, with its numbers;
// the others are not.
TEST(HandeyeConsistency, ATurnedCameraPoseIsNamedWithItsLine) {
  for (const HandEyeSetup setup : kSetups) {
    RobotMotions m = Synthesize(setup, 20, 0.1, 0.001);
    const int bad = 6;
    Rigid3& pose = m.measured.camera_from_target[bad];
    pose = Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(
                      10.0 * kDeg, Eigen::Vector3d(1, 2, 3).normalized())),
                  Eigen::Vector3d::Zero()) *
           pose;
    m.measured.path = "poses.txt";
    const Consistency c = Check(m);
    EXPECT_EQ(c.num_inconsistent, 1) << Describe(c);
    EXPECT_TRUE(c.stations[bad].inconsistent) << Describe(c);
    EXPECT_GT(c.stations[bad].median_abs_angle_diff_deg, 1.0);
    EXPECT_LE(c.stations[bad].median_abs_angle_diff_deg, 10.0 + 0.5);
    EXPECT_EQ(c.stations[bad].num_pairs, 19);
    EXPECT_FALSE(c.inputs_disagree) << Describe(c);
    const std::vector<std::string> w = ConsistencyWarnings(c, m.measured);
    ASSERT_EQ(w.size(), 1u);
    // FormatStationPoses' lines: station k on line k + 1.
    EXPECT_THAT(w[0], HasSubstr("poses.txt:8 (station 7): its motions"));
    EXPECT_THAT(w[0], HasSubstr("median |difference| over 19 pairs"));
    EXPECT_THAT(w[0], HasSubstr("noise 0."));
  }
}

// calib_synth's corrupted stations (5-20 deg, 30-100 mm) are flagged, and
// only they, while 10 % of them leave the inputs as a whole consistent.
TEST(HandeyeConsistency, CorruptedStationsAreFlagged) {
  for (const HandEyeSetup setup : kSetups) {
    for (int trial = 0; trial < 5; ++trial) {
      const RobotMotions m = Synthesize(setup, 20, 0.1, 0.001, 0.1);
      const Consistency c = Check(m);
      for (int i = 0; i < 20; ++i)
        EXPECT_EQ(c.stations[i].inconsistent, m.corrupted[i])
            << "station " << i + 1 << ": " << Describe(c);
      EXPECT_FALSE(c.inputs_disagree) << Describe(c);
    }
  }
}

// The camera poses of one run with the robot poses of another: exit-1
// evidence, whichever setup.
TEST(HandeyeConsistency, PosesOfTwoRunsDoNotBelongTogether) {
  for (const HandEyeSetup setup : kSetups) {
    const RobotMotions one = Synthesize(setup, 20, 0.1, 0.001);
    const RobotMotions two = Synthesize(setup, 20, 0.1, 0.001);
    const Consistency c = CheckConsistency(
        setup, one.measured.base_from_gripper, two.measured.camera_from_target);
    EXPECT_TRUE(c.inputs_disagree) << Describe(c);
    EXPECT_GT(c.median_abs_angle_diff_deg, 5.0);
    EXPECT_THAT(ConsistencyFailure(c), HasSubstr("do not belong together"));
  }
}

// Rotation vectors read as degrees where radians were meant (each camera
// rotation angle scaled by 180/pi, wrapped): the inputs disagree.
TEST(HandeyeConsistency, RotationsInTheWrongUnitDoNotBelongTogether) {
  RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 20, 0.1, 0.001);
  for (Rigid3& p : m.measured.camera_from_target) {
    const Eigen::AngleAxisd aa(p.rotation);
    p.rotation = Eigen::Quaterniond(
        Eigen::AngleAxisd(aa.angle() * 180.0 / M_PI, aa.axis()));
  }
  const Consistency c = Check(m);
  EXPECT_TRUE(c.inputs_disagree) << Describe(c);
}

// One station's robot translation in mm where m was meant: named, with its
// motion length; the other stations' motions stay below the bound.
TEST(HandeyeConsistency, AStationInMillimetresIsImplausible) {
  RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 12, 0.1, 0.001);
  m.measured.base_from_gripper[3].translation *= 1000.0;
  m.measured.path = "poses.txt";
  const Consistency c = Check(m);
  EXPECT_EQ(c.num_implausible_motion, 1);
  EXPECT_TRUE(c.stations[3].robot_motion_implausible);
  EXPECT_FALSE(c.stations[3].camera_motion_implausible);
  EXPECT_GT(c.stations[3].median_robot_motion_m, 100.0);
  EXPECT_EQ(c.num_inconsistent, 0) << "rotations untouched: " << Describe(c);
  const std::vector<std::string> w = ConsistencyWarnings(c, m.measured);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_THAT(w[0], HasSubstr("poses.txt:5 (station 4): its motions"));
  EXPECT_THAT(w[0], HasSubstr("mm given as m"));
}

TEST(HandeyeConsistency, LongListsEndWithACount) {
  RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 12, 0.1, 0.001);
  for (Rigid3& p : m.measured.camera_from_target) p.translation *= 1000.0;
  const Consistency c = Check(m);
  EXPECT_EQ(c.num_implausible_motion, 12);
  const std::vector<std::string> w = ConsistencyWarnings(c, m.measured, 3);
  ASSERT_EQ(w.size(), 4u);
  EXPECT_THAT(w[3], HasSubstr("9 more stations"));
}

}  // namespace
}  // namespace calib::handeye
