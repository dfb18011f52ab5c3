// End-to-end tests of calib_handeye --mode=axxb|axyb: stations made by
// calib_synth --kind=robot_motions (and the camodocal sample when present) are
// calibrated by the built binary, and exit status, printed output and written
// files are checked against the ground truth.
#include "core/geometry/rigid3.h"
#include "core/io/station_poses_io.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "tests/testing/printed_matrix.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ParsePrintedMatrix;
using calib::testing::ReadAll;
using calib::testing::RunResult;
using calib::testing::ShellQuote;
using calib::testing::WriteAll;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// Noise of the synthetic camera poses (calib_synth's defaults, given
// explicitly so that the tolerances below follow them).
constexpr double kRotationNoiseDeg = 0.1;
constexpr double kTranslationNoiseM = 0.001;

class HandeyePoses : public calib::testing::TempDirTest {
 protected:
  // Runs `binary args` (args: shell text, quoted by the caller) in the
  // source tree.
  RunResult Run(const std::string& binary, const std::string& args) {
    return calib::testing::RunApp(ShellQuote(binary) + " " + args,
                                  CALIB_SOURCE_DIR);
  }
  RunResult Handeye(const std::string& args) {
    return Run(CALIB_HANDEYE_BIN, args);
  }
  // calib_synth --kind=robot_motions into folder_/dir; the path of its
  // poses.txt ("" and a test failure when it failed).
  std::string Synth(const std::string& dir, const std::string& args) {
    const fs::path out = folder_ / dir;
    const RunResult r =
        Run(CALIB_SYNTH_BIN,
            "--kind=robot_motions --rotation_noise_deg=" +
                std::to_string(kRotationNoiseDeg) +
                " --translation_noise_m=" + std::to_string(kTranslationNoiseM) +
                " " + args + " --out_dir=" + ShellQuote(out.string()));
    EXPECT_EQ(r.status, 0) << r.err;
    if (r.status != 0) return "";
    return (out / "poses.txt").string();
  }
};

// The two matrices printed first (the camera's, then the other unknown's),
// each followed by its direction line and a blank line.
bool ParseTwoPrintedMatrices(const std::string& out,
                             Eigen::Matrix4d* first,
                             Eigen::Matrix4d* second) {
  const size_t blank = out.find("\n\n");
  return blank != std::string::npos && ParsePrintedMatrix(out, 0, first) &&
         ParsePrintedMatrix(out, blank + 2, second);
}

std::map<std::string, TransformRecord> ReadRecords(const fs::path& path) {
  std::string yaml, error;
  std::vector<TransformRecord> records;
  EXPECT_TRUE(ReadTextFile(path.string(), &yaml, &error)) << error;
  EXPECT_TRUE(TransformRecordsFromYaml(yaml, path.string(), &records, &error))
      << error;
  std::map<std::string, TransformRecord> by_name;
  for (const TransformRecord& r : records) by_name[r.name] = r;
  return by_name;
}

nlohmann::json ReadJson(const fs::path& path) {
  return nlohmann::json::parse(
      ReadAll(path), nullptr, /*allow_exceptions=*/false);
}

const nlohmann::json* FindTable(const nlohmann::json& report,
                                const std::string& name) {
  if (!report.contains("tables")) return nullptr;
  for (const nlohmann::json& table : report["tables"]) {
    if (table.value("name", "") == name) return &table;
  }
  return nullptr;
}

std::vector<std::string> OutlierPlaces(const nlohmann::json& report) {
  std::vector<std::string> places;
  if (!report.contains("outliers")) return places;
  for (const nlohmann::json& o : report["outliers"])
    places.push_back(o.value("where", ""));
  return places;
}

// The 1-based line numbers of the station lines of a text poses file: the
// lines whose first token is a number (comments start with '#', the header
// line with a word).
std::vector<int> StationLines(const std::string& path) {
  std::vector<int> lines;
  int number = 0;
  const std::string content = ReadAll(path);  // SplitLines views into it
  for (const std::string_view line : SplitLines(content)) {
    ++number;
    const auto tokens = TokenizeNumericLine(StripComment(line));
    double v;
    if (!tokens.empty() && ParseFiniteDouble(tokens[0], &v))
      lines.push_back(number);
  }
  return lines;
}

// Rotation (rad) and translation (m) error of `estimate` against `truth`, in
// the convention of handeye.yaml's covariance (a left correction).
Eigen::Matrix<double, 6, 1> ErrorVector(const Rigid3& estimate,
                                        const Rigid3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                             truth.rotation.conjugate());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

struct SetupCase {
  const char* setup;
  const char* camera;     // the camera's unknown, printed first
  const char* other;      // the other unknown
  const char* direction;  // the camera's direction line
};

class Setups : public HandeyePoses,
               public ::testing::WithParamInterface<SetupCase> {};

TEST_P(Setups, SyntheticStationsGiveTheTruthWithinTheNoise) {
  const SetupCase& c = GetParam();
  const std::string poses =
      Synth("synth",
            std::string("--setup=") + c.setup + " --num_stations=12 --seed=3");
  ASSERT_FALSE(poses.empty());
  const fs::path out_dir = folder_ / "out";
  const RunResult r = Handeye(std::string("--mode=axxb --setup=") + c.setup +
                              " --input=" + ShellQuote(poses) +
                              " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");

  // The camera's 4x4 first (8 decimals, numpy), then its direction line.
  EXPECT_THAT(r.out, StartsWith("[["));
  const size_t first_blank = r.out.find("\n\n");
  ASSERT_NE(first_blank, std::string::npos);
  const std::string first_block = r.out.substr(0, first_blank);
  EXPECT_THAT(first_block,
              HasSubstr(std::string("1.00000000]]\n") + c.direction));
  Eigen::Matrix4d camera_printed, other_printed;
  ASSERT_TRUE(ParseTwoPrintedMatrices(r.out, &camera_printed, &other_printed))
      << r.out;
  Rigid3 camera_estimate;  // a rigid transform to the printed decimals
  EXPECT_TRUE(Rigid3FromMatrix4(camera_printed, &camera_estimate, 1e-6));

  // handeye.yaml: both unknowns and the kept closed form's, with covariance.
  const auto records = ReadRecords(out_dir / "handeye.yaml");
  for (const std::string& name : {std::string(c.camera),
                                  std::string(c.other),
                                  std::string(c.camera) + "_closed_form",
                                  std::string(c.other) + "_closed_form"}) {
    ASSERT_EQ(records.count(name), 1u) << name;
    EXPECT_TRUE(records.at(name).covariance.has_value()) << name;
  }
  EXPECT_EQ(records.size(), 4u);
  // The printed matrices are the ones in handeye.yaml, to the 8 printed
  // decimals.
  EXPECT_LT((records.at(c.camera).transform.ToMatrix4() - camera_printed)
                .cwiseAbs()
                .maxCoeff(),
            5.1e-9);
  EXPECT_LT((records.at(c.other).transform.ToMatrix4() - other_printed)
                .cwiseAbs()
                .maxCoeff(),
            5.1e-9);

  // Against the ground truth: within 4 of the reported sigmas per axis, and
  // those sigmas are of the order of the noise of one station's camera pose
  // (0.1 deg and 1 mm per axis; 12 stations average it down, except about
  // poorly excited axes: 1.5x and 2x bounds).
  const auto truth = ReadRecords(folder_ / "synth" / "ground_truth.yaml");
  for (const char* name : {c.camera, c.other}) {
    ASSERT_EQ(truth.count(name), 1u) << name;
    const TransformRecord& estimate = records.at(name);
    ASSERT_TRUE(estimate.covariance.has_value());
    const Eigen::Matrix<double, 6, 1> sigma =
        estimate.covariance->diagonal().cwiseSqrt();
    const Eigen::Matrix<double, 6, 1> error =
        ErrorVector(estimate.transform, truth.at(name).transform);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(sigma(k), 0.0);
      EXPECT_LT(sigma(k), 1.5 * kRotationNoiseDeg * M_PI / 180)
          << name << " r" << k;
      EXPECT_LT(std::abs(error(k)), 4 * sigma(k)) << name << " rotation " << k;
      EXPECT_GT(sigma(3 + k), 0.0);
      EXPECT_LT(sigma(3 + k), 2 * kTranslationNoiseM) << name << " t" << k;
      EXPECT_LT(std::abs(error(3 + k)), 4 * sigma(3 + k))
          << name << " translation " << k;
    }
  }

  // report.json parses and has a row per station; the residual plot decodes.
  const nlohmann::json report = ReadJson(out_dir / "report.json");
  ASSERT_FALSE(report.is_discarded());
  EXPECT_EQ(report["schema_version"], 1);
  const nlohmann::json* stations = FindTable(report, "stations");
  ASSERT_NE(stations, nullptr);
  EXPECT_EQ((*stations)["rows"].size(), 12u);
  EXPECT_NE(FindTable(report, "closed_forms"), nullptr);
  EXPECT_TRUE(OutlierPlaces(report).empty());
  const cv::Mat plot = cv::imread((out_dir / "station_residuals.png").string(),
                                  cv::IMREAD_COLOR);
  EXPECT_FALSE(plot.empty());
  EXPECT_GT(plot.cols, 100);
  EXPECT_GT(plot.rows, 100);
  EXPECT_THAT(ReadAll(out_dir / "report.html"),
              HasSubstr("station_residuals.png"));
}

INSTANTIATE_TEST_SUITE_P(
    Both,
    Setups,
    ::testing::Values(
        SetupCase{"eye_in_hand",
                  "gripper_from_camera",
                  "base_from_target",
                  "p_in_gripper = gripper_from_camera * p_in_camera"},
        SetupCase{"eye_to_hand",
                  "base_from_camera",
                  "gripper_from_target",
                  "p_in_base = base_from_camera * p_in_camera"}),
    [](const ::testing::TestParamInfo<SetupCase>& info) {
      return std::string(info.param.setup);
    });

TEST_F(HandeyePoses, AxybGivesTheSameRefinedResultAsAxxb) {
  const std::string poses = Synth("synth", "--num_stations=12 --seed=5");
  ASSERT_FALSE(poses.empty());
  for (const char* mode : {"axxb", "axyb"}) {
    const RunResult r = Handeye(
        std::string("--mode=") + mode + " --input=" + ShellQuote(poses) +
        " --out_dir=" + ShellQuote((folder_ / mode).string()));
    ASSERT_EQ(r.status, 0) << mode << ": " << r.err;
  }
  const auto axxb = ReadRecords(folder_ / "axxb" / "handeye.yaml");
  const auto axyb = ReadRecords(folder_ / "axyb" / "handeye.yaml");
  for (const char* name : {"gripper_from_camera", "base_from_target"}) {
    ASSERT_EQ(axxb.count(name), 1u) << name;
    ASSERT_EQ(axyb.count(name), 1u) << name;
    EXPECT_LT((axxb.at(name).transform.ToMatrix4() -
               axyb.at(name).transform.ToMatrix4())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-6)
        << name;
  }
  // The seeds differ: Shah's closed form for axyb.
  const nlohmann::json report = ReadJson(folder_ / "axyb" / "report.json");
  const nlohmann::json* closed = FindTable(report, "closed_forms");
  ASSERT_NE(closed, nullptr);
  EXPECT_THAT(closed->dump(), HasSubstr("shah"));
}

TEST_F(HandeyePoses, CorruptedStationsAreTheOutliersByFileAndLine) {
  const std::string poses =
      Synth("synth", "--num_stations=20 --corrupted_fraction=0.1 --seed=12");
  ASSERT_FALSE(poses.empty());
  std::set<std::string> expected;
  const std::vector<int> lines = StationLines(poses);
  ASSERT_EQ(lines.size(), 20u);
  const std::string corrupted = ReadAll(folder_ / "synth" / "corrupted.txt");
  for (const std::string_view k : SplitLines(corrupted)) {  // views into it
    if (k.empty()) continue;
    const int station = std::stoi(std::string(k));
    ASSERT_GE(station, 1);
    ASSERT_LE(station, 20);
    expected.insert(poses + ":" + std::to_string(lines[station - 1]));
  }
  ASSERT_EQ(expected.size(), 2u);
  const fs::path out_dir = folder_ / "out";
  const RunResult r = Handeye("--mode=axxb --input=" + ShellQuote(poses) +
                              " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = ReadJson(out_dir / "report.json");
  ASSERT_FALSE(report.is_discarded());
  const std::vector<std::string> places = OutlierPlaces(report);
  EXPECT_EQ(std::set<std::string>(places.begin(), places.end()), expected);
  for (const std::string& where : expected) {
    EXPECT_THAT(r.out, HasSubstr(where)) << "the text report names it too";
  }
  // The refined result is still near the truth (the closed forms may not
  // be): within 4 sigma per axis.
  const auto records = ReadRecords(out_dir / "handeye.yaml");
  const auto truth = ReadRecords(folder_ / "synth" / "ground_truth.yaml");
  ASSERT_EQ(records.count("gripper_from_camera"), 1u);
  ASSERT_EQ(truth.count("gripper_from_camera"), 1u);
  const TransformRecord& x = records.at("gripper_from_camera");
  ASSERT_TRUE(x.covariance.has_value());
  const Eigen::Matrix<double, 6, 1> normalized =
      ErrorVector(x.transform, truth.at("gripper_from_camera").transform)
          .cwiseQuotient(x.covariance->diagonal().cwiseSqrt());
  EXPECT_LT(normalized.cwiseAbs().maxCoeff(), 4.0) << normalized.transpose();
}

// The consistency check before the solve (docs/handeye.md): the corrupted
// stations' motions rotate by other angles on the robot than in the camera,
// so each is named by its line in a warning with the numbers; the clean
// stations of the same run are not.
TEST_F(HandeyePoses, CorruptedStationsAreNamedBeforeTheSolve) {
  const std::string poses =
      Synth("synth", "--num_stations=20 --corrupted_fraction=0.1 --seed=12");
  ASSERT_FALSE(poses.empty());
  const std::vector<int> lines = StationLines(poses);
  ASSERT_EQ(lines.size(), 20u);
  std::set<std::string> expected;
  const std::string corrupted = ReadAll(folder_ / "synth" / "corrupted.txt");
  for (const std::string_view k : SplitLines(corrupted)) {  // views into it
    if (k.empty()) continue;
    expected.insert(poses + ":" +
                    std::to_string(lines[std::stoi(std::string(k)) - 1]));
  }
  ASSERT_EQ(expected.size(), 2u);
  const fs::path out_dir = folder_ / "out";
  const RunResult r = Handeye("--mode=axxb --input=" + ShellQuote(poses) +
                              " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = ReadJson(out_dir / "report.json");
  ASSERT_FALSE(report.is_discarded());
  std::set<std::string> named;
  for (const nlohmann::json& w : report["warnings"]) {
    const std::string text = w.get<std::string>();
    const size_t at = text.find(": its motions to the other stations rotate");
    if (at == std::string::npos) continue;
    named.insert(text.substr(0, at));
    EXPECT_THAT(text, HasSubstr("over 19 pairs")) << text;
    EXPECT_THAT(text, HasSubstr("noise 0.")) << text;
  }
  EXPECT_EQ(named, expected) << report["warnings"].dump(2);
  EXPECT_THAT(r.out, HasSubstr(*expected.begin() + ": its motions"));

  const std::string clean = Synth("clean", "--num_stations=20 --seed=12");
  ASSERT_FALSE(clean.empty());
  const RunResult c = Handeye("--mode=axxb --input=" + ShellQuote(clean));
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_THAT(c.out, Not(HasSubstr("its motions")));
}

// The robot poses of one run with the camera poses of another: the motions'
// angles disagree throughout, so the run stops before the solve with exit 1
// and a message that says so, and writes nothing.
TEST_F(HandeyePoses, PosesOfTwoRunsDoNotBelongTogether) {
  const std::string one = Synth("one", "--num_stations=20 --seed=12");
  const std::string two = Synth("two", "--num_stations=20 --seed=13");
  ASSERT_FALSE(one.empty());
  ASSERT_FALSE(two.empty());
  const std::vector<int> lines_one = StationLines(one);
  const std::vector<int> lines_two = StationLines(two);
  ASSERT_EQ(lines_one, lines_two);
  const std::string text_one = ReadAll(one), text_two = ReadAll(two);
  const std::vector<std::string_view> a = SplitLines(text_one);
  const std::vector<std::string_view> b = SplitLines(text_two);
  std::string mixed;
  int next = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    if (next < static_cast<int>(lines_one.size()) &&
        lines_one[next] == static_cast<int>(k) + 1) {
      ++next;
      const auto robot = TokenizeNumericLine(StripComment(a[k]));
      const auto camera = TokenizeNumericLine(StripComment(b[k]));
      ASSERT_EQ(robot.size(), 14u);
      ASSERT_EQ(camera.size(), 14u);
      for (int t = 0; t < 14; ++t) {
        mixed += std::string(t < 7 ? robot[t] : camera[t]);
        mixed += t < 13 ? " " : "\n";
      }
    } else {
      mixed += std::string(a[k]) + "\n";
    }
  }
  const fs::path input = folder_ / "mixed.txt";
  WriteAll(input, mixed);
  const fs::path out_dir = folder_ / "out";
  const RunResult r =
      Handeye("--mode=axxb --input=" + ShellQuote(input.string()) +
              " --out_dir=" + ShellQuote(out_dir.string()));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_THAT(
      r.err,
      HasSubstr(input.string() + ": the robot and camera poses do not belong "
                                 "together"));
  EXPECT_THAT(r.err, HasSubstr("motion pairs (bound 5.0 deg"));
  EXPECT_FALSE(fs::exists(out_dir / "report.json"));
}

TEST_F(HandeyePoses, CompareOpencvAddsItsRowsToTheClosedForms) {
  const std::string poses = Synth("synth", "--num_stations=10 --seed=2");
  ASSERT_FALSE(poses.empty());
  const fs::path out_dir = folder_ / "out";
  const RunResult r =
      Handeye("--mode=axxb --compare_opencv --input=" + ShellQuote(poses) +
              " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = ReadJson(out_dir / "report.json");
  const nlohmann::json* closed = FindTable(report, "closed_forms");
  ASSERT_NE(closed, nullptr);
  std::set<std::string> labels;
  for (const nlohmann::json& row : (*closed)["rows"])
    labels.insert(row.value("label", ""));
  for (const char* name : {"opencv_tsai",
                           "opencv_park",
                           "opencv_horaud",
                           "opencv_andreff",
                           "opencv_daniilidis"}) {
    EXPECT_EQ(labels.count(name), 1u) << name << " in " << closed->dump();
  }
  // Without the flag: none of them.
  const RunResult plain =
      Handeye("--mode=axxb --input=" + ShellQuote(poses) +
              " --out_dir=" + ShellQuote((folder_ / "plain").string()));
  ASSERT_EQ(plain.status, 0) << plain.err;
  const nlohmann::json plain_report =
      ReadJson(folder_ / "plain" / "report.json");
  const nlohmann::json* plain_closed = FindTable(plain_report, "closed_forms");
  ASSERT_NE(plain_closed, nullptr);
  EXPECT_THAT(plain_closed->dump(), Not(HasSubstr("opencv_")));
}

TEST_F(HandeyePoses, InvertRobotUndoesInvertedRobotPoses) {
  const std::string poses = Synth("synth", "--num_stations=12 --seed=4");
  ASSERT_FALSE(poses.empty());
  StationPoses stations;
  ParseError parse_error;
  ASSERT_TRUE(ReadStationPoses(poses, &stations, &parse_error))
      << parse_error.ToString();
  for (Rigid3& p : stations.base_from_gripper) p = p.Inverse();
  const fs::path inverted = folder_ / "inverted.txt";
  WriteAll(inverted,
           FormatStationPoses(stations, "robot poses are gripper_from_base"));

  const RunResult original =
      Handeye("--mode=axxb --input=" + ShellQuote(poses));
  const RunResult fixed = Handeye("--mode=axxb --invert_robot --input=" +
                                  ShellQuote(inverted.string()));
  ASSERT_EQ(original.status, 0) << original.err;
  ASSERT_EQ(fixed.status, 0) << fixed.err;
  Eigen::Matrix4d a1, a2, b1, b2;
  ASSERT_TRUE(ParseTwoPrintedMatrices(original.out, &a1, &a2));
  ASSERT_TRUE(ParseTwoPrintedMatrices(fixed.out, &b1, &b2));
  // The file holds 12 significant digits: the same to the printed decimals
  // but for rounding.
  EXPECT_LT((a1 - b1).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((a2 - b2).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_THAT(original.out, Not(HasSubstr("--invert_robot")));

  // Without the flag the report says what to do.
  const RunResult wrong =
      Handeye("--mode=axxb --input=" + ShellQuote(inverted.string()));
  EXPECT_EQ(wrong.status, 0) << wrong.err;
  EXPECT_THAT(wrong.out, HasSubstr("--invert_robot"));
}

TEST_F(HandeyePoses, CamodocalSampleFlagsStation36) {
  const std::string path =
      std::string(CALIB_SOURCE_DIR) +
      "/../shared/data/handeye_camodocal_pairs/TransformPairsInput.yml";
  if (!fs::exists(path)) {
    GTEST_SKIP() << path << " is not there (the shared data folder is absent)";
  }
  const fs::path out_dir = folder_ / "out";
  const RunResult r =
      Handeye("--mode=axxb --setup=eye_to_hand --input=" + ShellQuote(path) +
              " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = ReadJson(out_dir / "report.json");
  ASSERT_FALSE(report.is_discarded());
  bool found = false;
  for (const std::string& where : OutlierPlaces(report))
    found = found || where.find("T1_36/T2_36") != std::string::npos;
  EXPECT_TRUE(found) << report["outliers"].dump(2);
  EXPECT_THAT(r.out, HasSubstr("T1_36/T2_36"));
}

TEST_F(HandeyePoses, TheInputIsNeverModified) {
  const std::string poses = Synth("synth", "--num_stations=8 --seed=6");
  ASSERT_FALSE(poses.empty());
  const std::string before = ReadAll(poses);
  ASSERT_FALSE(before.empty());
  for (const char* flags : {"--mode=axxb", "--mode=axyb --invert_robot"}) {
    Handeye(std::string(flags) + " --input=" + ShellQuote(poses) +
            " --out_dir=" + ShellQuote((folder_ / "out").string()));
    EXPECT_EQ(ReadAll(poses), before) << flags;
  }
}

TEST_F(HandeyePoses, HelpListsThePoseFlagsWithTheirDefaults) {
  const RunResult r = Handeye("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--mode (string) [points]",
                           "--setup (string) [eye_in_hand]",
                           "--seed (string) [auto]",
                           "--sigma_rotation_deg (double) [0]",
                           "--sigma_translation_m (double) [0]",
                           "--min_pair_rotation_deg (double) [5]",
                           "--folds (int32) [5]",
                           "--invert_robot (bool) [false]",
                           "--invert_camera (bool) [false]",
                           "--compare_opencv (bool) [false]",
                           "--ground_truth (string) []"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
  EXPECT_THAT(r.out, HasSubstr("--mode=axxb|axyb"));
}

// Bad input: a message naming the flag or the file and line, the documented
// exit status (2 usage, 1 data), nothing on stdout and nothing written.
struct BadCase {
  const char* name;
  const char* file_content;  // written to bad.txt when not null
  const char* synth;  // calib_synth --kind=robot_motions flags, when not null
  const char* args;   // "{in}": bad.txt, or calib_synth's poses.txt
  int status;
  const char* message;  // expected in stderr
};

class BadInput : public HandeyePoses,
                 public ::testing::WithParamInterface<BadCase> {};

TEST_P(BadInput, ClearMessageExitStatusAndNoOutput) {
  const BadCase& c = GetParam();
  std::string in = (folder_ / "bad.txt").string();
  if (c.file_content != nullptr) WriteAll(in, c.file_content);
  if (c.synth != nullptr) {
    in = Synth("synth", c.synth);
    ASSERT_FALSE(in.empty());
  }
  const std::string before = ReadAll(in);
  std::string args = c.args;
  const size_t pos = args.find("{in}");
  if (pos != std::string::npos) args.replace(pos, 4, ShellQuote(in));
  const fs::path out_dir = folder_ / "never";
  const RunResult r =
      Handeye(args + " --out_dir=" + ShellQuote(out_dir.string()));
  EXPECT_EQ(r.status, c.status) << r.err;
  EXPECT_THAT(r.err, StartsWith("calib_handeye: error: "));
  EXPECT_THAT(r.err, HasSubstr(c.message));
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out_dir)) << "output written on failure";
  EXPECT_EQ(ReadAll(in), before) << "the input was modified";
}

// Three well-formed stations, for the usage errors (found before the file is
// read).
constexpr char kStations[] =
    "0 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
    "0.1 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
    "0 0.1 0 0 0 0 1  0 0 1 0 0 0 1\n";

INSTANTIATE_TEST_SUITE_P(
    Cases,
    BadInput,
    ::testing::Values(
        BadCase{"no_input",
                nullptr,
                nullptr,
                "--mode=axxb",
                2,
                "--input is required"},
        BadCase{"missing_file",
                nullptr,
                nullptr,
                "--mode=axxb --input=/nonexistent/poses.txt",
                2,
                "--input: '/nonexistent/poses.txt' does not exist"},
        BadCase{"bad_setup",
                kStations,
                nullptr,
                "--mode=axxb --setup=bogus --input={in}",
                2,
                "--setup must be eye_in_hand or eye_to_hand, got 'bogus'"},
        BadCase{"shah_seed_for_axxb",
                kStations,
                nullptr,
                "--mode=axxb --seed=shah --input={in}",
                2,
                "seed 'shah' is not auto|park|tsai|daniilidis for this mode "
                "(check --seed for --mode=axxb)"},
        BadCase{"park_seed_for_axyb",
                kStations,
                nullptr,
                "--mode=axyb --seed=park --input={in}",
                2,
                "seed 'park' is not auto|shah for this mode (check --seed for "
                "--mode=axyb)"},
        BadCase{"columns_is_for_points",
                kStations,
                nullptr,
                "--mode=axxb --columns=robot_first --input={in}",
                2,
                "--columns applies to --mode=points only"},
        BadCase{"setup_is_for_poses",
                "0 0 1 0 0 1\n1 0 1 1 0 1\n0 1 1 0 1 1\n",
                nullptr,
                "--mode=points --setup=eye_to_hand --input={in}",
                2,
                "--setup applies to --mode=axxb|axyb only"},
        BadCase{"rotation_sigma_alone",
                kStations,
                nullptr,
                "--mode=axxb --sigma_rotation_deg=0.1 --input={in}",
                2,
                "--sigma_rotation_deg and --sigma_translation_m go together"},
        BadCase{"one_fold",
                kStations,
                nullptr,
                "--mode=axxb --folds=1 --input={in}",
                2,
                "--folds must be"},
        BadCase{"bad_loss",
                kStations,
                nullptr,
                "--mode=axyb --loss=bogus --input={in}",
                2,
                "--loss must be one of"},
        BadCase{"word_in_line",
                "0 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
                "0 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
                "0 0 0 0 0 0 1  0 0 1 0 oops 0 1\n",
                nullptr,
                "--mode=axxb --input={in}",
                1,
                "bad.txt:3:"},
        // Once "all motion pairs rotate about one axis", naming no line.
        BadCase{"translation_1e308",
                "0 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
                "0.1 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
                "0 1e308 0 0 0 0 1  0 0 1 0 0 0 1\n",
                nullptr,
                "--mode=axxb --input={in}",
                1,
                "bad.txt:3: base_from_gripper: translation y 1e+308 m is "
                "beyond the 1e6 m a coordinate may have"},
        BadCase{"thirteen_numbers",
                "0 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
                "0 0 0 0 0 0 1  0 0 1 0 0 0\n",
                nullptr,
                "--mode=axxb --input={in}",
                1,
                "bad.txt:2:"},
        BadCase{"robot_only",
                "0 0 0 0 0 0 1\n0.1 0 0 0 0 0 1\n0 0.1 0 0 0 0 1\n",
                nullptr,
                "--mode=axxb --input={in}",
                1,
                "bad.txt:1: expected 14 or 32 numbers, found 7"},
        BadCase{"two_stations",
                "0 0 0 0 0 0 1  0 0 1 0 0 0 1\n"
                "0.1 0 0 0 0 0 1  0 0 1 0 0 0 1\n",
                nullptr,
                "--mode=axxb --input={in}",
                1,
                "bad.txt: cannot calibrate: need at least 3 stations, got 2"},
        BadCase{
            "pure_translation",
            nullptr,
            "--num_stations=8 --motion=pure_translation --seed=1",
            "--mode=axxb --input={in}",
            1,
            "poses.txt: cannot calibrate: no closed form could be computed"},
        BadCase{"pure_translation_axyb",
                nullptr,
                "--num_stations=8 --motion=pure_translation --seed=1",
                "--mode=axyb --input={in}",
                1,
                "no two stations differ in rotation by the minimum: rotate the "
                "gripper between stations"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace calib
