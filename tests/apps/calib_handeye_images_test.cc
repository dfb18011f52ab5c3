// End-to-end tests of calib_handeye --images: board images rendered by
// calib_synth --kind=robot_motions --board_images are detected, PnP'd and
// calibrated by the built binary; exit status, printed matrices and the
// report are checked against calib_synth's ground truth.
#include "core/geometry/rigid3.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "tests/testing/printed_matrix.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ReadAll;
using calib::testing::RunResult;
using calib::testing::ShellQuote;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kDeg = M_PI / 180.0;
// The camera's unknown from 10 rendered stations (supersampling 1, corner
// sigma ~0.12-0.15 px): its reported sigmas are ~0.005-0.02 deg and ~0.04 mm,
// the errors seen 0.015-0.017 deg and 0.03-0.08 mm; the asked-for bound is 5x
// that and still catches a wrong corner order (180 deg) or a chain that fell
// back to the PnP poses (~1 mm).
constexpr double kRotationTolRad = 0.1 * kDeg;
constexpr double kTranslationTolM = 0.0005;
constexpr char kBoard[] = "chessboard:9x6:0.025";
constexpr double kSquareM = 0.025;

class HandeyeImages : public calib::testing::TempDirTest {
 protected:
  RunResult Run(const std::string& binary, const std::string& args) {
    return calib::testing::RunApp(ShellQuote(binary) + " " + args,
                                  folder_.string());
  }
  // calib_synth --kind=robot_motions --board_images into folder_/dir.
  fs::path Synth(const std::string& dir, const std::string& setup, int seed) {
    const fs::path out = folder_ / dir;
    const RunResult r = Run(
        CALIB_SYNTH_BIN,
        "--kind=robot_motions --setup=" + setup +
            " --num_stations=10 --board_images --supersampling=1 --seed=" +
            std::to_string(seed) + " --out_dir=" + ShellQuote(out.string()));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::is_regular_file(out / "images" / "station_009.png"));
    return out;
  }
  // calib_handeye --mode=axxb --images=data/images with its ost.yaml and
  // robot_poses.txt, plus `args`.
  RunResult Handeye(const fs::path& data,
                    const std::string& images,
                    const std::string& args) {
    return Run(
        CALIB_HANDEYE_BIN,
        "--mode=axxb --images=" + ShellQuote(images) + " --robot_poses=" +
            ShellQuote((data / "robot_poses.txt").string()) + " " + args);
  }
  std::string Intrinsics(const fs::path& data) {
    return "--intrinsics=" + ShellQuote((data / "ost.yaml").string());
  }
};

using calib::testing::ParsePrintedMatrix;

std::map<std::string, Rigid3> ReadTruth(const fs::path& path) {
  std::string yaml, error;
  std::vector<TransformRecord> records;
  EXPECT_TRUE(ReadTextFile(path.string(), &yaml, &error)) << error;
  EXPECT_TRUE(TransformRecordsFromYaml(yaml, path.string(), &records, &error))
      << error;
  std::map<std::string, Rigid3> by_name;
  for (const TransformRecord& r : records) by_name[r.name] = r.transform;
  return by_name;
}

double MetricValue(const nlohmann::json& report, const std::string& name) {
  if (report.contains("metrics"))
    for (const nlohmann::json& m : report["metrics"])
      if (m.value("name", "") == name) return m.value("value", NAN);
  return NAN;
}

// target_from_flipped of the 9x6 board: the half turn about the board centre's
// z that reverses the corner order, (c, r) -> (8 - c, 5 - r).
Rigid3 HalfTurn() {
  return Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(8 * kSquareM, 5 * kSquareM, 0.0));
}

struct SetupCase {
  const char* setup;
  const char* camera;  // the camera's unknown, printed first
  const char* other;   // the target's unknown, printed second
  int seed;
};

class Setups : public HandeyeImages,
               public ::testing::WithParamInterface<SetupCase> {};

// The camera's unknown within 0.1 deg / 0.5 mm of the truth; the target's
// unknown too, in the truth's target frame or the one with the corner order
// reversed (a 9x6 chessboard's corner order is ambiguous by a half turn and
// the app keeps the frame most detections give, handeye_corners.h).
TEST_P(Setups, RenderedStationsGiveTheTruth) {
  const SetupCase& c = GetParam();
  const fs::path data = Synth("data", c.setup, c.seed);
  const fs::path out_dir = folder_ / "out";
  const RunResult r =
      Handeye(data,
              (data / "images").string(),
              Intrinsics(data) + " --board=" + kBoard + " --setup=" + c.setup +
                  " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  EXPECT_EQ(r.err, "");
  EXPECT_THAT(r.out, StartsWith("[["));
  const size_t blank = r.out.find("\n\n");
  ASSERT_NE(blank, std::string::npos);
  Eigen::Matrix4d camera_printed, other_printed;
  ASSERT_TRUE(ParsePrintedMatrix(r.out, 0, &camera_printed)) << r.out;
  ASSERT_TRUE(ParsePrintedMatrix(r.out, blank + 2, &other_printed)) << r.out;
  Rigid3 camera_estimate, other_estimate;
  ASSERT_TRUE(Rigid3FromMatrix4(camera_printed, &camera_estimate, 1e-6));
  ASSERT_TRUE(Rigid3FromMatrix4(other_printed, &other_estimate, 1e-6));
  EXPECT_THAT(r.out.substr(0, blank), HasSubstr(std::string("= ") + c.camera));

  const auto truth = ReadTruth(data / "ground_truth.yaml");
  ASSERT_EQ(truth.count(c.camera), 1u);
  ASSERT_EQ(truth.count(c.other), 1u);
  const Rigid3& camera_truth = truth.at(c.camera);
  EXPECT_LT(
      RotationAngleBetween(camera_estimate.rotation, camera_truth.rotation),
      kRotationTolRad);
  EXPECT_LT((camera_estimate.translation - camera_truth.translation).norm(),
            kTranslationTolM);

  // The target's unknown: eye_in_hand base_from_target (the target frame on
  // the right), eye_to_hand gripper_from_target (also on the right).
  const Rigid3& other_truth = truth.at(c.other);
  const Rigid3 flipped_truth = other_truth * HalfTurn();
  const bool as_truth =
      RotationAngleBetween(other_estimate.rotation, other_truth.rotation) <
      RotationAngleBetween(other_estimate.rotation, flipped_truth.rotation);
  const Rigid3& gauge = as_truth ? other_truth : flipped_truth;
  EXPECT_LT(RotationAngleBetween(other_estimate.rotation, gauge.rotation),
            kRotationTolRad)
      << (as_truth ? "in the truth's frame" : "in the reversed frame");
  EXPECT_LT((other_estimate.translation - gauge.translation).norm(),
            kTranslationTolM)
      << (as_truth ? "in the truth's frame" : "in the reversed frame");

  // The report: the corner sigma, in the notes and as a metric.
  EXPECT_THAT(r.out, HasSubstr("corner sigma"));
  const nlohmann::json report = nlohmann::json::parse(
      ReadAll(out_dir / "report.json"), nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(report.is_discarded());
  const double sigma_px = MetricValue(report, "corner_sigma_px");
  EXPECT_GT(sigma_px, 0.02);  // rendered corners are not exact
  EXPECT_LT(sigma_px, 0.5);   // but sub-pixel
  EXPECT_TRUE(fs::is_regular_file(out_dir / "handeye.yaml"));
}

INSTANTIATE_TEST_SUITE_P(
    BothSetups,
    Setups,
    ::testing::Values(
        SetupCase{"eye_in_hand", "gripper_from_camera", "base_from_target", 3},
        SetupCase{"eye_to_hand", "base_from_camera", "gripper_from_target", 4}),
    [](const ::testing::TestParamInfo<SetupCase>& info) {
      return std::string(info.param.setup);
    });

// One data set for the bad inputs.
TEST_F(HandeyeImages, BadInputsAreRefusedWithAMessage) {
  const fs::path data = Synth("data", "eye_in_hand", 5);
  const std::string images = (data / "images").string();
  const std::string board = std::string(" --board=") + kBoard;

  {
    SCOPED_TRACE("an image missing");
    const fs::path nine = folder_ / "nine";
    fs::copy(data / "images", nine);
    ASSERT_TRUE(fs::remove(nine / "station_004.png"));
    const RunResult r = Handeye(data, nine.string(), Intrinsics(data) + board);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("robot_poses.txt"));
    EXPECT_THAT(r.err, HasSubstr("10 robot poses for 9 images"));
  }
  {
    SCOPED_TRACE("no --intrinsics");
    const RunResult r = Handeye(data, images, board);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--intrinsics"));
  }
  {
    SCOPED_TRACE("--images and --input");
    const RunResult r = Handeye(data,
                                images,
                                Intrinsics(data) + board + " --input=" +
                                    ShellQuote((data / "poses.txt").string()));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--input"));
  }
  {
    SCOPED_TRACE("the wrong board");
    const RunResult r = Handeye(
        data, images, Intrinsics(data) + " --board=chessboard:7x5:0.025");
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr(images));
    EXPECT_THAT(r.err, HasSubstr("was found in none of the first 3"));
    EXPECT_THAT(r.err, HasSubstr("7x5"));
  }
}

}  // namespace
}  // namespace calib
