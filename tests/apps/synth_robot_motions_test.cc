// End-to-end tests of calib_synth --kind=robot_motions: the binary is run as a
// user would run it, and exit status, messages and the written files
// (poses.txt, ground_truth.yaml, corrupted.txt; with --board_images the
// station images, ost.yaml and robot_poses.txt) are checked.
// The binary is CALIB_SYNTH_BIN, set by tests/apps/CMakeLists.txt.
#include "core/geometry/rigid3.h"
#include "core/io/station_poses_io.h"
#include "core/io/transform_yaml.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::RunResult;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

class SynthRobotMotions : public calib::testing::TempDirTest {
 protected:
  // args is shell text (quoted by the caller).
  RunResult Synth(const std::string& args) {
    return calib::testing::RunApp(calib::testing::ShellQuote(CALIB_SYNTH_BIN) +
                                  " --kind=robot_motions " + args);
  }
  std::string OutDir(const std::string& name = "out") const {
    return "--out_dir='" + (folder_ / name).string() + "'";
  }
};

std::vector<TransformRecord> ReadTruth(const fs::path& path) {
  std::vector<TransformRecord> records;
  std::string error;
  EXPECT_TRUE(
      TransformRecordsFromYaml(ReadAll(path), path.string(), &records, &error))
      << error;
  return records;
}

std::vector<int> ReadCorrupted(const fs::path& path) {
  std::istringstream in(ReadAll(path));
  std::vector<int> stations;
  int k;
  while (in >> k) stations.push_back(k);
  return stations;
}

// The residual of A_i X = Y C_i at measured station i: (A_i X)^-1 Y C_i.
Rigid3 Residual(bool eye_in_hand,
                const Rigid3& x,
                const Rigid3& y,
                const StationPoses& poses,
                int i) {
  const Rigid3 c = eye_in_hand ? poses.camera_from_target[i].Inverse()
                               : poses.camera_from_target[i];
  return (poses.base_from_gripper[i] * x).Inverse() * (y * c);
}

TEST_F(SynthRobotMotions, PosesReadBackAndSatisfyTheRelationWithinTheNoise) {
  for (const char* setup : {"eye_in_hand", "eye_to_hand"}) {
    SCOPED_TRACE(setup);
    const bool in_hand = std::string(setup) == "eye_in_hand";
    const RunResult r =
        Synth(std::string("--setup=") + setup +
              " --num_stations=12 --corrupted_fraction=0.25 --seed=5 "
              "--rotation_noise_deg=0.1 --translation_noise_m=0.001 " +
              OutDir(setup));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("wrote 12 stations"));
    const fs::path dir = folder_ / setup;
    EXPECT_FALSE(fs::exists(dir / "images"));
    EXPECT_FALSE(fs::exists(dir / "ost.yaml"));
    EXPECT_FALSE(fs::exists(dir / "robot_poses.txt"));

    StationPoses poses;
    ParseError parse_error;
    ASSERT_TRUE(
        ReadStationPoses((dir / "poses.txt").string(), &poses, &parse_error))
        << parse_error.ToString();
    ASSERT_EQ(poses.size(), 12);
    ASSERT_EQ(poses.camera_from_target.size(), 12u);

    const std::vector<TransformRecord> truth =
        ReadTruth(dir / "ground_truth.yaml");
    ASSERT_EQ(truth.size(), 2u);
    EXPECT_EQ(truth[0].name,
              in_hand ? "gripper_from_camera" : "gripper_from_target");
    EXPECT_EQ(truth[1].name, in_hand ? "base_from_target" : "base_from_camera");

    // round(0.25 * 12) = 3 corrupted stations, 1-based, ascending.
    const std::vector<int> corrupted = ReadCorrupted(dir / "corrupted.txt");
    ASSERT_EQ(corrupted.size(), 3u);
    std::vector<bool> is_corrupted(12, false);
    for (const int k : corrupted) {
      ASSERT_GE(k, 1);
      ASSERT_LE(k, 12);
      is_corrupted[k - 1] = true;
    }
    EXPECT_THAT(ReadAll(dir / "poses.txt"),
                HasSubstr("Corrupted stations (1-based): " +
                          std::to_string(corrupted[0]) + " " +
                          std::to_string(corrupted[1]) + " " +
                          std::to_string(corrupted[2])));

    // The residual is the camera noise N (rotation vector and translation,
    // each component N(0, sigma)), seen through C_i for eye_to_hand, which
    // adds the lever arm |t_C| * angle. 5 sigma per component, times sqrt(3)
    // for the norm of three.
    const double rotation_bound = 5.0 * std::sqrt(3.0) * 0.1 * kDeg;
    for (int i = 0; i < 12; ++i) {
      const Rigid3 e =
          Residual(in_hand, truth[0].transform, truth[1].transform, poses, i);
      const double angle = e.RotationVector().norm();
      const double lever = poses.camera_from_target[i].translation.norm();
      const double translation_bound =
          5.0 * std::sqrt(3.0) * 0.001 + lever * rotation_bound;
      if (is_corrupted[i]) {
        EXPECT_GT(angle, 5.0 * kDeg - rotation_bound) << i;
      } else {
        EXPECT_LT(angle, rotation_bound) << i;
        EXPECT_LT(e.translation.norm(), translation_bound) << i;
      }
    }
  }
}

TEST_F(SynthRobotMotions, BoardImagesOstYamlAndRobotPoses) {
  const RunResult r = Synth(
      "--setup=eye_to_hand --motion=pure_translation --num_stations=3 "
      "--board_images --image_size=320x240 --supersampling=1 --seed=2 " +
      OutDir());
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path dir = folder_ / "out";
  for (int k = 0; k < 3; ++k) {
    const fs::path image =
        dir / ("images/station_00" + std::to_string(k) + ".png");
    const cv::Mat png = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(png.empty()) << image;
    EXPECT_EQ(png.cols, 320);
    EXPECT_EQ(png.rows, 240);
    EXPECT_EQ(png.type(), CV_8UC1);
    // The board is in view: its black and white squares are there.
    double lo, hi;
    cv::minMaxLoc(png, &lo, &hi);
    EXPECT_LT(lo, 80.0);
    EXPECT_GT(hi, 180.0);
  }
  EXPECT_FALSE(fs::exists(dir / "images/station_003.png"));
  const std::string ost = ReadAll(dir / "ost.yaml");
  EXPECT_THAT(ost, HasSubstr("image_width: 320"));
  EXPECT_THAT(ost, HasSubstr("image_height: 240"));
  EXPECT_THAT(ost, HasSubstr("plumb_bob"));
  EXPECT_EQ(ReadAll(dir / "corrupted.txt"), "");

  StationPoses poses, robot;
  ParseError parse_error;
  ASSERT_TRUE(
      ReadStationPoses((dir / "poses.txt").string(), &poses, &parse_error))
      << parse_error.ToString();
  ASSERT_TRUE(
      ReadRobotPoses((dir / "robot_poses.txt").string(), &robot, &parse_error))
      << parse_error.ToString();
  ASSERT_EQ(robot.size(), 3);
  EXPECT_TRUE(robot.camera_from_target.empty());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((robot.base_from_gripper[i].ToMatrix4() -
               poses.base_from_gripper[i].ToMatrix4())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    // Pure translation: one robot orientation.
    EXPECT_LT(RotationAngleBetween(poses.base_from_gripper[i].rotation,
                                   poses.base_from_gripper[0].rotation),
              1e-9);
  }
  const std::vector<TransformRecord> truth =
      ReadTruth(dir / "ground_truth.yaml");
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_EQ(truth[0].name, "gripper_from_target");
  EXPECT_EQ(truth[1].name, "base_from_camera");
}

TEST_F(SynthRobotMotions, SameSeedSameFiles) {
  ASSERT_EQ(Synth("--seed=9 --num_stations=4 " + OutDir("a")).status, 0);
  ASSERT_EQ(Synth("--seed=9 --num_stations=4 " + OutDir("b")).status, 0);
  ASSERT_EQ(Synth("--seed=10 --num_stations=4 " + OutDir("c")).status, 0);
  EXPECT_EQ(ReadAll(folder_ / "a/poses.txt"), ReadAll(folder_ / "b/poses.txt"));
  EXPECT_NE(ReadAll(folder_ / "a/poses.txt"), ReadAll(folder_ / "c/poses.txt"));
}

TEST_F(SynthRobotMotions, BadFlagsAreNamed) {
  for (const auto& [args, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"--setup=hand", "--setup must be eye_in_hand or eye_to_hand"},
           {"--motion=circle", "--motion must be general"},
           {"--num_stations=0", "--num_stations"},
           {"--rotation_noise_deg=-1", "--rotation_noise_deg"},
           {"--robot_translation_noise_m=5", "--robot_translation_noise_m"},
           {"--corrupted_fraction=1.5", "--corrupted_fraction"},
           {"--num_views=3", "--num_views is not used"},
           {"--model=pinhole", "--model is only used"},
           {"--board_images --board=chessboard:9x6:0.3",
            "cannot place station 1"},
       }) {
    SCOPED_TRACE(args);
    const RunResult r = Synth(args + " " + OutDir("bad"));
    EXPECT_EQ(r.status, 2);
    EXPECT_THAT(r.err, HasSubstr(message));
  }
  EXPECT_FALSE(fs::exists(folder_ / "bad"));
  const RunResult r = Synth("--num_stations=3");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir is required"));
}

}  // namespace
}  // namespace calib
