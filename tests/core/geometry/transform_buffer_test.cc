#include "core/geometry/transform_buffer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// Round-off of a few compositions and one slerp on O(1) quantities.
constexpr double kTol = 1e-9;
constexpr double kT0 = 1700000000.0;  // a bag's epoch stamps

// The known trajectory: link_from_gripper turns about a fixed axis at a
// constant rate and moves at a constant velocity, so slerp + lerp between any
// two samples is exact.
Rigid3 LinkFromGripper(double t_s) {
  const double dt = t_s - kT0;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  return Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + 0.5 * dt, axis)),
                Eigen::Vector3d(0.1, -0.2, 0.4) +
                    dt * Eigen::Vector3d(0.05, 0.02, -0.01));
}
const Rigid3 kBaseFromLink(
    Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())),
    Eigen::Vector3d(0.0, 0.0, 0.3));
const Rigid3 kBaseFromTable(
    Eigen::Quaterniond(Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX())),
    Eigen::Vector3d(0.6, 0.1, 0.0));

void ExpectNear(const Rigid3& expected, const Rigid3& actual) {
  EXPECT_LE(RotationAngleBetween(expected.rotation, actual.rotation), kTol);
  EXPECT_LE((expected.translation - actual.translation).norm(), kTol);
}

// base -> link (static), link -> gripper (100 Hz over 2 s), base -> table
// (static): a tree with two branches under base.
TransformBuffer MakeBuffer(double max_gap_s = 0.5) {
  TransformBuffer tf(max_gap_s);
  std::string error;
  EXPECT_TRUE(tf.Add("base", "link", kT0, kBaseFromLink, true, &error));
  EXPECT_TRUE(tf.Add("base", "table", 0.0, kBaseFromTable, true, &error));
  for (int k = 0; k <= 200; ++k) {
    const double t = kT0 + 0.01 * k;
    EXPECT_TRUE(tf.Add("link", "gripper", t, LinkFromGripper(t), false, &error))
        << error;
  }
  return tf;
}

TEST(TransformBuffer, InterpolatesThroughTheChain) {
  const TransformBuffer tf = MakeBuffer();
  std::string error;
  for (const double dt : {0.0, 0.005, 0.0137, 0.5, 1.2345, 1.999, 2.0}) {
    const double t = kT0 + dt;
    Rigid3 base_from_gripper, gripper_from_base, table_from_gripper;
    ASSERT_TRUE(tf.Lookup("base", "gripper", t, &base_from_gripper, &error))
        << error;
    ExpectNear(kBaseFromLink * LinkFromGripper(t), base_from_gripper);
    ASSERT_TRUE(tf.Lookup("gripper", "base", t, &gripper_from_base, &error));
    ExpectNear((kBaseFromLink * LinkFromGripper(t)).Inverse(),
               gripper_from_base);
    // Across branches: up from the gripper to base, down to the table.
    ASSERT_TRUE(tf.Lookup("table", "gripper", t, &table_from_gripper, &error));
    ExpectNear(kBaseFromTable.Inverse() * kBaseFromLink * LinkFromGripper(t),
               table_from_gripper);
  }
  // Static transforms alone hold at any stamp; a frame from itself is the
  // identity.
  Rigid3 link_from_table, same;
  ASSERT_TRUE(tf.Lookup("link", "table", 5.0, &link_from_table, &error));
  ExpectNear(kBaseFromLink.Inverse() * kBaseFromTable, link_from_table);
  ASSERT_TRUE(tf.Lookup("gripper", "gripper", kT0 + 1, &same, &error));
  ExpectNear(Rigid3(), same);
}

TEST(TransformBuffer, SamplesAddedOutOfOrder) {
  TransformBuffer tf;
  std::string error;
  for (const int k : {3, 0, 2, 1, 2}) {
    const double t = kT0 + 0.1 * k;
    ASSERT_TRUE(
        tf.Add("link", "gripper", t, LinkFromGripper(t), false, &error));
  }
  Rigid3 pose;
  ASSERT_TRUE(tf.Lookup("link", "gripper", kT0 + 0.25, &pose, &error));
  ExpectNear(LinkFromGripper(kT0 + 0.25), pose);
  std::vector<double> stamps;
  ASSERT_TRUE(
      tf.SampleStamps("gripper", "link", kT0, kT0 + 1, &stamps, &error));
  EXPECT_EQ(stamps.size(), 4u);
}

TEST(TransformBuffer, ExtrapolationFailsNamingFramesAndStamp) {
  const TransformBuffer tf = MakeBuffer();
  Rigid3 pose;
  std::string error;
  EXPECT_FALSE(tf.Lookup("base", "gripper", kT0 - 0.25, &pose, &error));
  EXPECT_THAT(error,
              AllOf(HasSubstr("'base' from 'gripper' at 1699999999.750 s"),
                    HasSubstr("'link' -> 'gripper'"),
                    HasSubstr("extrapolation into the past by 0.250 s")));
  EXPECT_FALSE(tf.Lookup("table", "gripper", kT0 + 2.5, &pose, &error));
  EXPECT_THAT(error, HasSubstr("extrapolation into the future by 0.500 s"));
}

TEST(TransformBuffer, GapLongerThanTheBoundFails) {
  TransformBuffer tf(/*max_gap_s=*/0.2);
  std::string error;
  for (const double dt : {0.0, 0.1, 0.4, 0.5}) {
    ASSERT_TRUE(tf.Add(
        "link", "gripper", kT0 + dt, LinkFromGripper(kT0 + dt), false, &error));
  }
  Rigid3 pose;
  EXPECT_TRUE(tf.Lookup("link", "gripper", kT0 + 0.05, &pose, &error));
  EXPECT_TRUE(tf.Lookup("link", "gripper", kT0 + 0.45, &pose, &error));
  EXPECT_FALSE(tf.Lookup("link", "gripper", kT0 + 0.2, &pose, &error));
  EXPECT_THAT(error,
              AllOf(HasSubstr("at 1700000000.200 s"),
                    HasSubstr("no samples between 1700000000.100 s and "
                              "1700000000.400 s (a gap of 0.300 s, more than "
                              "0.200 s)")));
}

TEST(TransformBuffer, UnknownAndUnconnectedFrames) {
  TransformBuffer tf = MakeBuffer();
  std::string error;
  ASSERT_TRUE(tf.Add("world", "camera", kT0, Rigid3(), true, &error));
  Rigid3 pose;
  EXPECT_FALSE(tf.Lookup("base", "tool0", kT0 + 1, &pose, &error));
  EXPECT_EQ(error,
            "frame 'tool0' is not in the tf data (frames: base, camera, "
            "gripper, link, table, world)");
  EXPECT_FALSE(tf.CanConnect("camera", "gripper", &error));
  EXPECT_EQ(error,
            "frames 'camera' and 'gripper' are not connected in the tf tree "
            "(their roots are 'world' and 'base')");
  EXPECT_FALSE(tf.Lookup("camera", "gripper", kT0 + 1, &pose, &error));
  EXPECT_TRUE(tf.CanConnect("table", "gripper", &error));
  EXPECT_TRUE(tf.HasFrame("world"));
  EXPECT_FALSE(tf.HasFrame("tool0"));
}

TEST(TransformBuffer, RefusesWhatIsNotATree) {
  TransformBuffer tf = MakeBuffer();
  std::string error;
  EXPECT_FALSE(tf.Add("table", "gripper", kT0, Rigid3(), false, &error));
  EXPECT_THAT(error,
              HasSubstr("frame 'gripper' has two parents, 'link' and "
                        "'table'"));
  EXPECT_FALSE(tf.Add("gripper", "base", kT0, Rigid3(), true, &error));
  EXPECT_THAT(error, HasSubstr("would close a loop"));
  EXPECT_FALSE(tf.Add("base", "link", kT0, Rigid3(), false, &error));
  EXPECT_THAT(error, HasSubstr("both static (/tf_static) and moving (/tf)"));
  EXPECT_FALSE(tf.Add("base", "base", kT0, Rigid3(), true, &error));
  EXPECT_FALSE(tf.Add("", "x", kT0, Rigid3(), true, &error));
  // Nothing of those was added.
  EXPECT_FALSE(tf.HasFrame("x"));
  Rigid3 pose;
  ASSERT_TRUE(tf.Lookup("base", "gripper", kT0 + 1, &pose, &error));
  ExpectNear(kBaseFromLink * LinkFromGripper(kT0 + 1), pose);
}

TEST(TransformBuffer, SampleStampsOfTheMovingTransformsOnThePath) {
  const TransformBuffer tf = MakeBuffer();
  std::vector<double> stamps;
  std::string error;
  ASSERT_TRUE(tf.SampleStamps(
      "table", "gripper", kT0 + 0.095, kT0 + 0.1301, &stamps, &error));
  ASSERT_EQ(stamps.size(), 4u);  // 0.10, 0.11, 0.12, 0.13
  EXPECT_NEAR(stamps.front(), kT0 + 0.10, 1e-6);
  EXPECT_NEAR(stamps.back(), kT0 + 0.13, 1e-6);
  // Static transforms only: no samples.
  ASSERT_TRUE(tf.SampleStamps("table", "link", kT0, kT0 + 2, &stamps, &error));
  EXPECT_TRUE(stamps.empty());
}

}  // namespace
}  // namespace calib
