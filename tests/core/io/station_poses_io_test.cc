#include "core/io/station_poses_io.h"

#include "tests/testing/random.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

namespace calib {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// FormatStationPoses writes the shortest round-trip text: the read-back only
// adds the renormalization of the quaternion (a few ulp); 1e-9 is the contract.
constexpr double kRoundTripTol = 1e-9;
// The sample file prints 17 significant digits; NearestRotation moves its
// rotation entries by about the file's own rounding.
constexpr double kSampleTol = 1e-12;

StationPoses ParseOk(std::string_view content) {
  StationPoses poses;
  ParseError error;
  EXPECT_TRUE(ParseStationPoses(content, "poses.txt", &poses, &error))
      << error.ToString();
  return poses;
}

ParseError ParseFails(std::string_view content) {
  StationPoses poses;
  ParseError error;
  EXPECT_FALSE(ParseStationPoses(content, "poses.txt", &poses, &error));
  EXPECT_EQ(poses.size(), 0);
  EXPECT_FALSE(error.message.empty());
  return error;
}

ParseError RobotFails(std::string_view content) {
  StationPoses poses;
  ParseError error;
  EXPECT_FALSE(ParseRobotPoses(content, "robot.txt", &poses, &error));
  EXPECT_EQ(poses.size(), 0);
  return error;
}

void ExpectNear(const Rigid3& actual, const Rigid3& expected, double tol) {
  EXPECT_LE(RotationAngleBetween(actual.rotation, expected.rotation), tol);
  EXPECT_LE((actual.translation - expected.translation).norm(), tol);
}

// A row-major 4x4 of `pose` as text.
std::string MatrixText(const Rigid3& pose) {
  const Eigen::Matrix4d m = pose.ToMatrix4();
  std::string out;
  for (int i = 0; i < 16; ++i) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.17g", m(i / 4, i % 4));
    out += (i == 0 ? "" : " ") + std::string(buffer);
  }
  return out;
}

Rigid3 RandomPose() {
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  return Rigid3(testing::RandomRotation(),
                Eigen::Vector3d(uniform(testing::Random()),
                                uniform(testing::Random()),
                                uniform(testing::Random())));
}

TEST(ParseStationPoses, QuaternionLayout) {
  const StationPoses poses = ParseOk(
      "# robot then camera\n"
      "x y z qx qy qz qw cx cy cz cqx cqy cqz cqw\n"
      "0.1 0.2 0.3 0 0 0 1  1 2 3 0 0 1 0\n"
      "\n"
      "0.4 0.5 0.6 1 0 0 0  4 5 6 0 0.6 0 0.8\n");
  ASSERT_EQ(poses.size(), 2);
  ASSERT_EQ(poses.camera_from_target.size(), 2u);
  EXPECT_EQ(poses.base_from_gripper[0].translation,
            Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(poses.camera_from_target[0].translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(poses.camera_from_target[0].rotation.z(), 1.0, 1e-15);
  EXPECT_NEAR(poses.base_from_gripper[1].rotation.x(), 1.0, 1e-15);
  EXPECT_NEAR(poses.camera_from_target[1].rotation.y(), 0.6, 1e-15);
  EXPECT_NEAR(poses.camera_from_target[1].rotation.w(), 0.8, 1e-15);
  EXPECT_THAT(poses.line_numbers, ElementsAre(3, 5));
  EXPECT_THAT(poses.labels, ElementsAre("line 3", "line 5"));
  EXPECT_EQ(poses.path, "poses.txt");
}

TEST(ParseStationPoses, MatrixLayoutAndMixedLines) {
  testing::ReseedRandom(11);
  const Rigid3 a = RandomPose(), b = RandomPose(), c = RandomPose(),
               d = RandomPose();
  const StationPoses poses =
      ParseOk(MatrixText(a) + " " + MatrixText(b) + "\n" +
              "1 2 3 0 0 0 1 4 5 6 0 0 0 1\n" + MatrixText(c) + "  " +
              MatrixText(d) + "\n");
  ASSERT_EQ(poses.size(), 3);
  ExpectNear(poses.base_from_gripper[0], a, 1e-12);
  ExpectNear(poses.camera_from_target[0], b, 1e-12);
  ExpectNear(poses.base_from_gripper[2], c, 1e-12);
  ExpectNear(poses.camera_from_target[2], d, 1e-12);
  EXPECT_EQ(poses.camera_from_target[1].translation, Eigen::Vector3d(4, 5, 6));
  EXPECT_THAT(poses.line_numbers, ElementsAre(1, 2, 3));
}

TEST(ParseStationPoses, TextRulesCrlfCommasBracketsBom) {
  const StationPoses poses = ParseOk(
      "\xEF\xBB\xBF# exported\r\n"
      "robot camera\r\n"
      "[0.1, 0.2, 0.3, 0, 0, 0, 1], (1, 2, 3, 0, 0, 0, 1)  # first\r\n"
      "[0.4, 0.5, 0.6, 0, 0, 0, 1], (4, 5, 6, 0, 0, 0, 1)\r\n");
  ASSERT_EQ(poses.size(), 2);
  EXPECT_EQ(poses.base_from_gripper[1].translation,
            Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(poses.camera_from_target[1].translation, Eigen::Vector3d(4, 5, 6));
  EXPECT_THAT(poses.line_numbers, ElementsAre(3, 4));
}

TEST(ParseStationPoses, QuaternionWithinToleranceIsNormalized) {
  const StationPoses poses = ParseOk("0 0 0 0 0 0 1.0005 0 0 0 0 0 0 1\n");
  ASSERT_EQ(poses.size(), 1);
  EXPECT_NEAR(poses.base_from_gripper[0].rotation.norm(), 1.0, 1e-15);
}

TEST(FormatStationPoses, RoundTripWithCameraPoses) {
  testing::ReseedRandom(3);
  StationPoses poses;
  for (int i = 0; i < 20; ++i) {
    poses.base_from_gripper.push_back(RandomPose());
    poses.camera_from_target.push_back(RandomPose());
  }
  const std::string text = FormatStationPoses(poses, "hand-eye\nstations");
  EXPECT_EQ(text.rfind("# hand-eye\n# stations\n", 0), 0u) << text;
  const StationPoses again = ParseOk(text);
  ASSERT_EQ(again.size(), 20);
  ASSERT_EQ(again.camera_from_target.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    ExpectNear(
        again.base_from_gripper[i], poses.base_from_gripper[i], kRoundTripTol);
    ExpectNear(again.camera_from_target[i],
               poses.camera_from_target[i],
               kRoundTripTol);
  }
  EXPECT_EQ(again.line_numbers.front(), 4);
}

TEST(FormatStationPoses, RoundTripRobotOnly) {
  testing::ReseedRandom(4);
  StationPoses poses;
  for (int i = 0; i < 10; ++i) poses.base_from_gripper.push_back(RandomPose());
  const std::string text = FormatStationPoses(poses, "");
  EXPECT_EQ(text.rfind("x y z qx qy qz qw\n", 0), 0u) << text;
  StationPoses again;
  ParseError error;
  ASSERT_TRUE(ParseRobotPoses(text, "robot.txt", &again, &error))
      << error.ToString();
  ASSERT_EQ(again.size(), 10);
  EXPECT_TRUE(again.camera_from_target.empty());
  for (int i = 0; i < 10; ++i) {
    ExpectNear(
        again.base_from_gripper[i], poses.base_from_gripper[i], kRoundTripTol);
  }
  EXPECT_THAT(again.line_numbers.front(), 2);
}

TEST(ParseRobotPoses, SevenAndSixteenNumbers) {
  testing::ReseedRandom(5);
  const Rigid3 a = RandomPose();
  StationPoses poses;
  ParseError error;
  ASSERT_TRUE(ParseRobotPoses(
      "1 2 3 0 0 0 1\n" + MatrixText(a) + "\n", "robot.txt", &poses, &error))
      << error.ToString();
  ASSERT_EQ(poses.size(), 2);
  EXPECT_TRUE(poses.camera_from_target.empty());
  ExpectNear(poses.base_from_gripper[1], a, 1e-12);
  EXPECT_THAT(RobotFails("1 2 3 0 0 0 1 4 5 6 0 0 0 1\n").message,
              HasSubstr("expected 7 or 16 numbers, found 14"));
  const ParseError bad = RobotFails("1 2 3 0 0 0 1\n1 2 3 0 0 0 0.5\n");
  EXPECT_EQ(bad.line, 2);
  EXPECT_THAT(bad.message, HasSubstr("quaternion norm 0.5 is not 1"));
}

TEST(ParseStationPoses, BadTextInputs) {
  ParseError error = ParseFails("1 2 3 0 0 0 1 4 5 6 0 0 0 1\n1 2 3\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_THAT(error.message, HasSubstr("expected 14 or 32 numbers, found 3"));

  error = ParseFails(
      "1 2 3 0 0 0 1 4 5 6 0 0 0 1\n"
      "\n"
      "# x\n"
      "1 2 3 0 0 0 1 4 5 6 0 0 0 1\n"
      "1 2 3 0 0 0 1 4 5 6 0 0.5 0 0\n");
  EXPECT_EQ(error.line, 5);
  EXPECT_THAT(error.message, HasSubstr("camera_from_target"));
  EXPECT_THAT(error.message, HasSubstr("quaternion norm 0.5 is not 1"));
  EXPECT_THAT(error.ToString(), HasSubstr("poses.txt:5:"));

  // A rotation off by 0.01 in one entry: |R^T R - I| about 0.02.
  Rigid3 pose;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 1.01;
  std::string line;
  for (int i = 0; i < 16; ++i) line += std::to_string(m(i / 4, i % 4)) + " ";
  error = ParseFails(MatrixText(pose) + " " + MatrixText(pose) + "\n" +
                     MatrixText(pose) + " " + MatrixText(pose) + "\n" + line +
                     line + "\n");
  EXPECT_EQ(error.line, 3);
  EXPECT_THAT(error.message,
              HasSubstr("base_from_gripper: rotation is not orthonormal "
                        "(|R^T R - I| = 0.0201"));

  // A reflection.
  m.setIdentity();
  m(2, 2) = -1.0;
  line.clear();
  for (int i = 0; i < 16; ++i) line += std::to_string(m(i / 4, i % 4)) + " ";
  error = ParseFails(MatrixText(pose) + " " + line + "\n");
  EXPECT_EQ(error.line, 1);
  EXPECT_THAT(error.message,
              HasSubstr("camera_from_target: rotation is a "
                        "reflection"));

  // A bottom row that is not 0 0 0 1.
  error = ParseFails(MatrixText(pose).substr(0, MatrixText(pose).size() - 1) +
                     "2 " + MatrixText(pose) + "\n");
  EXPECT_THAT(error.message, HasSubstr("not 0 0 0 1"));

  error = ParseFails("1 2 3 0 0 0 1 4 5 6 0 0 0 abc\n");
  EXPECT_EQ(error.line, 1);
  EXPECT_THAT(error.message, HasSubstr("'abc' is not a number"));

  error = ParseFails("# nothing\nx y z\n");
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.message, "no stations");
  EXPECT_EQ(ParseFails("").message, "no stations");
}

TEST(ParseStationPoses, TooLargeIsRefused) {
  const std::string big(size_t{5} << 20, ' ');
  const ParseError error = ParseFails(big);
  EXPECT_EQ(error.line, 0);
  EXPECT_THAT(error.message, HasSubstr("more than the 4 MiB"));
}

// An OpenCV FileStorage matrix entry.
std::string YamlMatrix(const std::string& key,
                       const Rigid3& pose,
                       int rows = 4) {
  const Eigen::Matrix4d m = pose.ToMatrix4();
  std::string out = key +
                    ": !!opencv-matrix\n   rows: " + std::to_string(rows) +
                    "\n   cols: 4\n   dt: d\n   data: [ ";
  for (int i = 0; i < rows * 4; ++i) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.17g", m(i / 4, i % 4));
    out += (i == 0 ? "" : ", ") + std::string(buffer);
    if (i % 4 == 3 && i + 1 < rows * 4) out += "\n       ";
  }
  return out + " ]\n";
}

TEST(ParseStationPoses, OpenCvYamlFromString) {
  testing::ReseedRandom(7);
  const Rigid3 a = RandomPose(), b = RandomPose(), c = RandomPose(),
               d = RandomPose();
  const std::string yaml = "%YAML:1.0\nframeCount: 2\n" +
                           YamlMatrix("T1_0", a) + YamlMatrix("T2_0", b) +
                           YamlMatrix("T2_1", d) + YamlMatrix("T1_1", c);
  const StationPoses poses = ParseOk(yaml);
  ASSERT_EQ(poses.size(), 2);
  ExpectNear(poses.base_from_gripper[0], a, 1e-12);
  ExpectNear(poses.camera_from_target[0], b, 1e-12);
  ExpectNear(poses.base_from_gripper[1], c, 1e-12);
  ExpectNear(poses.camera_from_target[1], d, 1e-12);
  // Each YamlMatrix entry is 8 lines.
  EXPECT_THAT(poses.line_numbers, ElementsAre(3, 27));
  EXPECT_THAT(poses.labels, ElementsAre("T1_0/T2_0", "T1_1/T2_1"));

  // Without "%YAML" the T1_0 key says which layout it is.
  EXPECT_EQ(ParseOk(YamlMatrix("T1_0", a) + YamlMatrix("T2_0", b)).size(), 1);
}

TEST(ParseStationPoses, TranslationsBeyondOneMillionMetresNameTheLine) {
  // A 1e308 used to pass the parser and end in "all motion pairs rotate about
  // one axis", naming no line.
  const std::string good = "1 2 3 0 0 0 1 4 5 6 0 0 0 1\n";
  ParseError error =
      ParseFails(good + good + "1 2 1e308 0 0 0 1 4 5 6 0 0 0 1\n");
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.message,
            "base_from_gripper: translation z 1e+308 m is beyond the 1e6 m a "
            "coordinate may have");
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(1, 3) = -5e6;
  std::string matrix_line;
  for (int i = 0; i < 16; ++i)
    matrix_line += std::to_string(m(i / 4, i % 4)) + " ";
  error = ParseFails(good + MatrixText(Rigid3()) + " " + matrix_line + "\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.message,
            "camera_from_target: translation y -5e+06 m is beyond the 1e6 m a "
            "coordinate may have");
  error = RobotFails("0 0 0 0 0 0 1\n3e6 0 0 0 0 0 1\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_THAT(error.message, HasSubstr("translation x 3e+06 m is beyond"));
  // At the limit: accepted.
  EXPECT_EQ(ParseOk(good + "1e6 2 3 0 0 0 1 4 -1e6 6 0 0 0 1\n").size(), 2);
  // OpenCV YAML: the same check, naming the key's line.
  Rigid3 far;
  far.translation = Eigen::Vector3d(0, 0, 2e9);
  error = ParseFails("%YAML:1.0\n" + YamlMatrix("T1_0", Rigid3()) +
                     YamlMatrix("T2_0", far));
  EXPECT_EQ(error.line, 10);
  EXPECT_EQ(error.message,
            "T2_0: translation z 2e+09 m is beyond the 1e6 m a coordinate "
            "may have");
}

TEST(ParseStationPoses, BadOpenCvYaml) {
  const Rigid3 identity;
  const std::string head = "%YAML:1.0\n";
  const std::string station0 =
      YamlMatrix("T1_0", identity) + YamlMatrix("T2_0", identity);

  ParseError error = ParseFails(head + station0 + YamlMatrix("T1_1", identity));
  EXPECT_EQ(error.line, 18);
  EXPECT_THAT(error.message, HasSubstr("T2_1: missing"));

  error = ParseFails(head + station0 + YamlMatrix("T1_1", identity, 3) +
                     YamlMatrix("T2_1", identity));
  EXPECT_EQ(error.line, 18);
  EXPECT_THAT(error.message,
              HasSubstr("T1_1: expected a 4x4 matrix, found 3x4"));
  EXPECT_THAT(error.ToString(), HasSubstr("poses.txt:18: T1_1:"));

  error = ParseFails(head + "frameCount: 42\n" + station0);
  EXPECT_EQ(error.line, 2);
  EXPECT_THAT(error.message, HasSubstr("frameCount 42 but 1 T1_i/T2_i pairs"));

  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 1.01;
  error = ParseFails(head + station0 +
                     "T1_1: !!opencv-matrix\n  rows: 4\n  cols: 4\n  dt: d\n"
                     "  data: [1.01,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n" +
                     YamlMatrix("T2_1", identity));
  EXPECT_EQ(error.line, 18);
  EXPECT_THAT(error.message,
              HasSubstr("T1_1: rotation is not orthonormal (|R^T R - I| = "
                        "0.0201"));

  error = ParseFails(head + station0 +
                     "T1_1: !!opencv-matrix\n  rows: 4\n  cols: 4\n  dt: d\n"
                     "  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0]\n" +
                     YamlMatrix("T2_1", identity));
  EXPECT_THAT(error.message, HasSubstr("T1_1: data has 15 numbers"));

  error = ParseFails(head + station0 +
                     "T1_1: !!opencv-matrix\n  rows: 4\n  cols: 4\n  dt: d\n"
                     "  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,x]\n" +
                     YamlMatrix("T2_1", identity));
  EXPECT_THAT(error.message,
              HasSubstr("T1_1: data entry 16 is not a finite number"));

  error = ParseFails(head + station0 + "T1_1: [1, 2]\n" +
                     YamlMatrix("T2_1", identity));
  EXPECT_EQ(error.line, 18);
  EXPECT_THAT(error.message, HasSubstr("T1_1: expected an opencv-matrix"));

  error = ParseFails(head + station0 + YamlMatrix("T1_2", identity) +
                     YamlMatrix("T2_2", identity));
  EXPECT_EQ(error.line, 18);
  EXPECT_THAT(error.message, HasSubstr("T1_2: given, but T1_1 is missing"));

  error = ParseFails(head + station0 + YamlMatrix("T2_1", identity));
  EXPECT_EQ(error.line, 18);
  EXPECT_THAT(error.message, HasSubstr("T1_1: missing (T2_1 is given)"));

  error = ParseFails(head + "T1_0: [unclosed\n");
  EXPECT_EQ(error.line, 2) << error.ToString();
  EXPECT_THAT(error.message, HasSubstr("malformed YAML"));

  error = ParseFails(head);
  EXPECT_EQ(error.line, 0);
  EXPECT_THAT(error.message, HasSubstr("no stations"));

  error = ParseFails(head + "frameCount: 0\n");
  EXPECT_THAT(error.message, HasSubstr("no stations"));
}

class StationPosesFileTest : public testing::TempDirTest {};

TEST_F(StationPosesFileTest, ReadsFilesAndNamesMissingOnes) {
  const std::string path = (folder_ / "poses.txt").string();
  testing::WriteAll(path, "1 2 3 0 0 0 1 4 5 6 0 0 0 1\n");
  StationPoses poses;
  ParseError error;
  ASSERT_TRUE(ReadStationPoses(path, &poses, &error)) << error.ToString();
  EXPECT_EQ(poses.size(), 1);
  EXPECT_EQ(poses.path, path);

  const std::string robot = (folder_ / "robot.txt").string();
  testing::WriteAll(robot, "1 2 3 0 0 0 1\n");
  ASSERT_TRUE(ReadRobotPoses(robot, &poses, &error)) << error.ToString();
  EXPECT_EQ(poses.size(), 1);
  EXPECT_TRUE(poses.camera_from_target.empty());

  const std::string missing = (folder_ / "missing.txt").string();
  EXPECT_FALSE(ReadStationPoses(missing, &poses, &error));
  EXPECT_EQ(error.path, missing);
  EXPECT_EQ(error.line, 0);
  EXPECT_THAT(error.ToString(), HasSubstr(missing + ": No such file"));
  EXPECT_FALSE(ReadRobotPoses(missing, &poses, &error));
}

TEST(ReadStationPoses, CamodocalSample) {
  const std::filesystem::path path =
      std::filesystem::path(CALIB_SOURCE_DIR) /
      "../shared/data/handeye_camodocal_pairs/TransformPairsInput.yml";
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << path
                 << " is absent (the camodocal hand-eye sample, not "
                    "part of the repository)";
  }
  StationPoses poses;
  ParseError error;
  ASSERT_TRUE(ReadStationPoses(path.string(), &poses, &error))
      << error.ToString();
  ASSERT_EQ(poses.size(), 42);
  ASSERT_EQ(poses.camera_from_target.size(), 42u);
  EXPECT_EQ(poses.labels[41], "T1_41/T2_41");
  EXPECT_EQ(poses.line_numbers[0], 3);
  // T1_0 as printed in the file (17 significant digits).
  Eigen::Matrix4d t1;
  t1 << 6.3848318753984534e-01, 7.6753379672568189e-01, 5.6842678621069898e-02,
      6.1211838349307879e-01, 8.5022879393997774e-03, 6.6817928900269719e-02,
      -9.9772895892485458e-01, -3.9910451893784837e-02, -7.6958880600535906e-01,
      6.3751645881603558e-01, 3.6136330886072487e-02, 2.6138077789285857e-01,
      0., 0., 0., 1.;
  const Eigen::Matrix4d read = poses.base_from_gripper[0].ToMatrix4();
  EXPECT_LE((read - t1).cwiseAbs().maxCoeff(), kSampleTol) << read << "\nvs\n"
                                                           << t1;
}

}  // namespace
}  // namespace calib
