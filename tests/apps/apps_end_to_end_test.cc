// End-to-end tests of calib_handeye and calib_synth: the binaries are run as a
// user would run them, and exit status, printed output and written files are
// checked.
#include "core/geometry/rigid3.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "tests/testing/printed_matrix.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::WriteAll;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using calib::testing::RunResult;

class EndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern =
        (fs::temp_directory_path() / "calib_e2e_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    folder_ = pattern;
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Runs `binary args` in the source tree (so data/ paths work), capturing both
  // streams; args is shell text (quoted by the caller).
  RunResult Run(const std::string& binary, const std::string& args) {
    return calib::testing::RunApp(
        calib::testing::ShellQuote(binary) + " " + args, CALIB_SOURCE_DIR);
  }
  RunResult Handeye(const std::string& args) {
    return Run(CALIB_HANDEYE_BIN, args);
  }
  RunResult Synth(const std::string& args) {
    return Run(CALIB_SYNTH_BIN, args);
  }

  fs::path folder_;
};

// The 4x4 matrix printed first, numpy style.
bool ParsePrintedMatrix(const std::string& out, Eigen::Matrix4d* m) {
  return calib::testing::ParsePrintedMatrix(out, 0, m);
}

Rigid3 TruthOfSample() {
  std::string yaml, error;
  std::vector<TransformRecord> records;
  const std::string path =
      std::string(CALIB_SOURCE_DIR) + "/data/calibration_ground_truth.yaml";
  EXPECT_TRUE(ReadTextFile(path, &yaml, &error)) << error;
  EXPECT_TRUE(TransformRecordsFromYaml(yaml, path, &records, &error)) << error;
  return records.empty() ? Rigid3() : records[0].transform;
}

TEST_F(EndToEnd, SampleDataPrintsTheMatrixWithinItsNoiseAndWritesTheFiles) {
  const fs::path out_dir = folder_ / "out";
  const RunResult r =
      Handeye("--mode=points --input=data/calibration.txt --out_dir='" +
              out_dir.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // The matrix first, 8 decimals, then its direction in words.
  EXPECT_THAT(r.out, ::testing::StartsWith("[[ "));
  EXPECT_THAT(
      r.out,
      HasSubstr(
          "1.00000000]]\np_in_robot = robot_from_camera * p_in_camera\n"));
  Eigen::Matrix4d printed;
  ASSERT_TRUE(ParsePrintedMatrix(r.out, &printed));
  Rigid3 estimate;
  ASSERT_TRUE(Rigid3FromMatrix4(printed, &estimate, 1e-6));

  // Within 3 of the reported sigmas of the truth (report.json has them).
  const nlohmann::json report =
      nlohmann::json::parse(ReadAll(out_dir / "report.json"));
  EXPECT_EQ(report["schema_version"], 1);
  const Rigid3 truth = TruthOfSample();
  const Eigen::Vector3d rot_error = RotationVectorFromQuaternion(
      estimate.rotation * truth.rotation.conjugate());
  const Eigen::Vector3d t_error = estimate.translation - truth.translation;
  std::string yaml, error;
  ASSERT_TRUE(ReadTextFile((out_dir / "handeye.yaml").string(), &yaml, &error))
      << error;
  std::vector<TransformRecord> records;
  ASSERT_TRUE(TransformRecordsFromYaml(yaml, "handeye.yaml", &records, &error))
      << error;
  ASSERT_GE(records.size(), 1u);
  EXPECT_EQ(records[0].name, "robot_from_camera");
  ASSERT_TRUE(records[0].covariance.has_value());
  const Eigen::Matrix<double, 6, 1> sigma =
      records[0].covariance->diagonal().cwiseSqrt();
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(rot_error(k)), 3 * sigma(k)) << "rotation axis " << k;
    EXPECT_LT(std::abs(t_error(k)), 3 * sigma(3 + k))
        << "translation axis " << k;
  }
  // The printed matrix is the one in handeye.yaml, to the 8 printed decimals.
  EXPECT_LT((records[0].transform.ToMatrix4() - printed).cwiseAbs().maxCoeff(),
            5.1e-9);

  // The outliers named in the sample's header are listed by file and line.
  for (const char* line : {"17", "31", "38", "44"}) {
    EXPECT_THAT(r.out,
                HasSubstr(std::string("data/calibration.txt:") + line + " "));
  }
  EXPECT_THAT(r.out, HasSubstr("Closed form vs refined"));
  EXPECT_THAT(ReadAll(out_dir / "report.html"), HasSubstr("<svg"));
  // No temporary file left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(out_dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos)
        << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 3);
}

// Noise-free pairs are valid input: robot = camera + (1, 2, 3) exactly. With 3
// pairs no leave-one-out error can be computed (2 pairs left); the table
// leaves the column out and says why rather than printing nan. No pair is an
// outlier at 3, 4 or 10 pairs.
TEST_F(EndToEnd, ExactPairsAreValidInputWithoutNanOrOutliers) {
  const char* const lines[] = {"0 0 0",
                               "1 0 0",
                               "0 1 0",
                               "0 0 1",
                               "0.3 -0.2 0.7",
                               "-0.5 0.4 0.1",
                               "0.9 0.8 -0.3",
                               "0.2 0.6 0.5",
                               "-0.7 -0.1 0.4",
                               "0.4 0.3 -0.8"};
  for (const int n : {3, 4, 10}) {
    SCOPED_TRACE(n);
    std::string content;
    for (int i = 0; i < n; ++i) {
      std::istringstream in(lines[i]);
      double x = 0, y = 0, z = 0;
      in >> x >> y >> z;
      std::ostringstream line;
      line << lines[i] << "  " << x + 1 << " " << y + 2 << " " << z + 3 << "\n";
      content += line.str();
    }
    const fs::path input = folder_ / ("exact" + std::to_string(n) + ".txt");
    WriteAll(input, content);
    const RunResult r =
        Handeye("--mode=points --input='" + input.string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_THAT(r.out, Not(HasSubstr("nan")));
    EXPECT_THAT(
        r.out,
        HasSubstr("0 of " + std::to_string(n) + " pairs flagged as outliers"));
    EXPECT_THAT(r.out, Not(HasSubstr("> threshold")));
    if (n == 3) {
      EXPECT_THAT(r.out,
                  HasSubstr("(no leave-one-out error: with 3 pairs, the "
                            "others cannot fix a transform when one is left "
                            "out)"));
    } else {
      EXPECT_THAT(r.out, HasSubstr("leave_one_out_error_mm"));
    }
  }
}

TEST_F(EndToEnd, InvertPrintsCameraFromRobot) {
  const RunResult forward = Handeye("--input=data/calibration.txt");
  const RunResult inverse = Handeye("--input=data/calibration.txt --invert");
  ASSERT_EQ(forward.status, 0);
  ASSERT_EQ(inverse.status, 0);
  EXPECT_THAT(inverse.out,
              HasSubstr("p_in_camera = camera_from_robot * p_in_robot"));
  Eigen::Matrix4d a, b;
  ASSERT_TRUE(ParsePrintedMatrix(forward.out, &a));
  ASSERT_TRUE(ParsePrintedMatrix(inverse.out, &b));
  // Products of 8-decimal numbers: identity to ~1e-7.
  EXPECT_LT((a * b - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-7);
}

TEST_F(EndToEnd, RobotFirstColumnsGiveTheSameResult) {
  // Swap the halves of every data line of the sample.
  std::string text, error;
  ASSERT_TRUE(ReadTextFile(
      std::string(CALIB_SOURCE_DIR) + "/data/calibration.txt", &text, &error));
  std::ostringstream swapped;
  for (const std::string_view line : SplitLines(text)) {
    const auto tokens = TokenizeNumericLine(StripComment(line));
    double v;
    if (tokens.size() == 6 && ParseFiniteDouble(tokens[0], &v)) {
      swapped << tokens[3] << "," << tokens[4] << "," << tokens[5] << "\t"
              << tokens[0] << " " << tokens[1] << " " << tokens[2] << "\n";
    } else {
      swapped << line << "\n";
    }
  }
  WriteAll(folder_ / "swapped.txt", swapped.str());
  const RunResult a = Handeye("--input=data/calibration.txt");
  const RunResult b = Handeye("--input='" + (folder_ / "swapped.txt").string() +
                              "' --columns=robot_first");
  ASSERT_EQ(a.status, 0);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(a.out.substr(0, a.out.find("\n\n")),
            b.out.substr(0, b.out.find("\n\n")));
}

TEST_F(EndToEnd, TheInputIsNeverModified) {
  const std::string before =
      ReadAll(std::string(CALIB_SOURCE_DIR) + "/data/calibration.txt");
  ASSERT_EQ(Handeye("--input=data/calibration.txt --out_dir='" +
                    (folder_ / "o").string() + "'")
                .status,
            0);
  EXPECT_EQ(ReadAll(std::string(CALIB_SOURCE_DIR) + "/data/calibration.txt"),
            before);
}

// An --input inside --out_dir named like an output (report.json) is not
// replaced: the run ends with a usage error before any work (the up-front
// check; AtomicFileSet would refuse it too when it comes to write), and writes
// none of its files.
TEST_F(EndToEnd, AnInputNamedLikeAnOutputIsNotOverwritten) {
  const fs::path out = folder_ / "o";
  fs::create_directories(out);
  const std::string pairs =
      ReadAll(std::string(CALIB_SOURCE_DIR) + "/data/calibration.txt");
  WriteAll(out / "report.json", pairs);
  const RunResult r = Handeye("--input='" + (out / "report.json").string() +
                              "' --out_dir='" + out.string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(
      r.err,
      HasSubstr("--out_dir's report.json '" + (out / "report.json").string() +
                "' is the input --input"));
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(ReadAll(out / "report.json"), pairs);
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(out))
    names.push_back(entry.path().filename().string());
  EXPECT_THAT(names, ::testing::ElementsAre("report.json"));
}

// Bad input: a message naming the problem, the documented exit status, and
// nothing written.
struct BadCase {
  const char* name;
  const char* file_content;  // written to bad.txt when not null
  const char* args;          // "{in}" is replaced by the path of bad.txt
  int status;
  const char* message;  // expected in stderr
};

class BadInput : public EndToEnd,
                 public ::testing::WithParamInterface<BadCase> {};

TEST_P(BadInput, ClearMessageExitStatusAndNoOutput) {
  const BadCase& c = GetParam();
  const fs::path in = folder_ / "bad.txt";
  if (c.file_content != nullptr) WriteAll(in, c.file_content);
  std::string args = c.args;
  const size_t pos = args.find("{in}");
  if (pos != std::string::npos) args.replace(pos, 4, "'" + in.string() + "'");
  const fs::path out_dir = folder_ / "never";
  const RunResult r = Handeye(args + " --out_dir='" + out_dir.string() + "'");
  EXPECT_EQ(r.status, c.status) << r.err;
  EXPECT_THAT(r.err, HasSubstr(c.message));
  EXPECT_THAT(r.err, HasSubstr("calib_handeye: error: "));
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out_dir)) << "output written on failure";
}

constexpr char kGoodLines[] =
    "0 0 1  0 0 1\n1 0 1  1 0 1\n0 1 1  0 1 1\n1 1 2  1 1 2\n";

INSTANTIATE_TEST_SUITE_P(
    Cases,
    BadInput,
    ::testing::Values(
        BadCase{"missing_file",
                nullptr,
                "--input=/nonexistent/calibration.txt",
                2,
                "'/nonexistent/calibration.txt' does not exist"},
        BadCase{"no_input", nullptr, "--mode=points", 2, "--input is required"},
        BadCase{"unknown_flag",
                kGoodLines,
                "--input={in} --bogus=1",
                2,
                "unknown flag --bogus"},
        BadCase{"bad_number_flag",
                kGoodLines,
                "--input={in} --threads=abc",
                2,
                "--threads takes a whole number"},
        BadCase{"threads_over_the_limit",
                kGoodLines,
                "--input={in} --threads=1025",
                2,
                "--threads must be 0 (all cores) to 1024, got 1025"},
        BadCase{"negative_threads",
                kGoodLines,
                "--input={in} --threads=-1",
                2,
                "--threads must be 0 (all cores) to 1024, got -1"},
        BadCase{"flag_given_twice",
                kGoodLines,
                "--input={in} --loss=cauchy --loss=huber",
                2,
                "--loss is given twice; give it once"},
        BadCase{"bool_flag_given_twice",
                kGoodLines,
                "--input={in} --invert --noinvert",
                2,
                "--invert is given twice"},
        BadCase{"gflags_flagfile",
                kGoodLines,
                "--flagfile={in}",
                2,
                "--flagfile is not a flag of calib_handeye"},
        BadCase{"gflags_fromenv",
                kGoodLines,
                "--input={in} --fromenv=loss",
                2,
                "--fromenv is not a flag of calib_handeye"},
        BadCase{"gflags_helpxml",
                kGoodLines,
                "--helpxml",
                2,
                "--helpxml is not a flag of calib_handeye"},
        BadCase{"glog_flag",
                kGoodLines,
                "--input={in} --log_dir=/tmp",
                2,
                "--log_dir is not a flag of calib_handeye"},
        BadCase{"bad_loss",
                kGoodLines,
                "--input={in} --loss=l2",
                2,
                "--loss must be one of"},
        BadCase{"bad_columns",
                kGoodLines,
                "--input={in} --columns=left",
                2,
                "--columns must be"},
        BadCase{"bad_mode",
                kGoodLines,
                "--input={in} --mode=foo",
                2,
                "--mode must be points"},
        BadCase{"negative_sigma",
                kGoodLines,
                "--input={in} --sigma_m=-1",
                2,
                "sigma"},
        BadCase{"positional",
                kGoodLines,
                "--input={in} extra",
                2,
                "unexpected argument 'extra'"},
        BadCase{"five_numbers",
                "0 0 1 0 0 1\n1 0 1 1 0\n",
                "--input={in}",
                1,
                "bad.txt:2:"},
        BadCase{"word_in_line",
                "x y z a b c\n0 0 1 0 0 1\n1 0 1 oops 0 1\n",
                "--input={in}",
                1,
                "bad.txt:3:"},
        BadCase{"nan",
                "0 0 1 0 0 1\n1 0 1 1 0 1\nnan 1 1 0 1 1\n",
                "--input={in}",
                1,
                "bad.txt:3:"},
        BadCase{"inf",
                "0 0 1 0 0 1\n1 0 1 1 0 inf\n",
                "--input={in}",
                1,
                "bad.txt:2:"},
        BadCase{"empty_file", "", "--input={in}", 1, "no point pairs"},
        BadCase{"only_comments",
                "# nothing\n\n",
                "--input={in}",
                1,
                "no point pairs"},
        BadCase{"two_pairs",
                "0 0 1 0 0 1\n1 0 1 1 0 1\n",
                "--input={in}",
                1,
                "at least 3"},
        BadCase{"collinear",
                "0 0 1 0 0 1\n1 0 1 1 0 1\n2 0 1 2 0 1\n3 0 1 3 0 1\n",
                "--input={in}",
                1,
                "camera points are collinear"},
        BadCase{"a_directory",
                nullptr,
                "--input=/tmp",
                2,
                "--input: '/tmp' is a folder, not a file"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

TEST_F(EndToEnd, UnwritableOutDirFailsWithoutPartialFiles) {
  // A folder below a regular file cannot be made, whoever runs the test (root
  // included).
  WriteAll(folder_ / "a_file", "x");
  const RunResult r = Handeye("--input=data/calibration.txt --out_dir='" +
                              (folder_ / "a_file" / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir"));
  EXPECT_EQ(r.out, "");
}

// A run stopped by SIGTERM while it writes its outputs leaves no temporary
// behind and ends by the signal. calib_synth writes ~22 MB of point pairs;
// the output folder is watched until a temporary appears, and the run is
// stopped then.
TEST_F(EndToEnd, StoppedWhileWritingLeavesNoTemporary) {
  const fs::path out = folder_ / "out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string out_dir = "--out_dir=" + out.string();
    ::execl(CALIB_SYNTH_BIN,
            CALIB_SYNTH_BIN,
            "--kind=point_pairs",
            "--num_pairs=300000",
            out_dir.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto temporaries = [&out] {
    std::vector<std::string> names;
    std::error_code code;
    for (fs::directory_iterator it(out, code), end; !code && it != end;
         it.increment(code)) {
      const std::string name = it->path().filename().string();
      if (name.find(".tmp.") != std::string::npos) names.push_back(name);
    }
    return names;
  };
  bool seen = false;
  int status = 0;
  while (true) {
    if (!temporaries().empty()) {
      seen = true;
      ::kill(pid, SIGTERM);
      break;
    }
    if (::waitpid(pid, &status, WNOHANG) == pid) break;  // ended first
    ::usleep(200);
  }
  if (seen) {
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  }
  ASSERT_TRUE(seen) << "calib_synth ended (status " << status
                    << ") before a temporary was seen";
  ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_THAT(temporaries(), ::testing::IsEmpty());
}

// 2000 pairs with 10 % outliers: the terminal line names the first 20
// outlier lines and says how many more; the file's header lists all 200.
TEST_F(EndToEnd, SynthPrintsABoundedLineForManyOutliers) {
  const RunResult r = Synth("--kind=point_pairs --num_pairs=2000 --out_dir='" +
                            folder_.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_LT(r.out.size(), 400u) << r.out;
  EXPECT_THAT(r.out, HasSubstr("200 gross outliers at lines "));
  EXPECT_THAT(r.out, HasSubstr(" ... (180 more, all in the file's header)"));
  const std::string text = ReadAll(folder_ / "calibration.txt");
  const size_t at = text.find("# Gross outliers at lines: ");
  ASSERT_NE(at, std::string::npos);
  const std::string header_line = text.substr(at, text.find('\n', at) - at);
  std::istringstream numbers(header_line.substr(27));
  int count = 0;
  for (int line; numbers >> line;) ++count;
  EXPECT_EQ(count, 200);
}

TEST_F(EndToEnd, HelpListsEveryFlagWithItsDefault) {
  const RunResult r = Handeye("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--mode (string) [points]",
                           "--loss (string) [cauchy]",
                           "--input",
                           "--columns",
                           "--with_scale",
                           "--loss_scale",
                           "--sigma_m",
                           "--outlier_sigma",
                           "--invert",
                           "--out_dir"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
  EXPECT_THAT(r.out,
              Not(HasSubstr("logtostderr")));  // glog's own flags are not ours
}

TEST_F(EndToEnd, SynthReproducesTheBundledSample) {
  // data/README.md says how data/calibration.txt was made; the same command
  // must make it again.
  const RunResult r = Synth(
      "--kind=point_pairs --num_pairs=40 --noise_m=0.001 "
      "--outlier_fraction=0.1 --seed=2026 --out_dir='" +
      folder_.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadAll(folder_ / "calibration.txt"),
            ReadAll(std::string(CALIB_SOURCE_DIR) + "/data/calibration.txt"));
  EXPECT_EQ(ReadAll(folder_ / "calibration_ground_truth.yaml"),
            ReadAll(std::string(CALIB_SOURCE_DIR) +
                    "/data/calibration_ground_truth.yaml"));
}

TEST_F(EndToEnd, SynthReproducesTheBundledHandEyeStations) {
  // data/README.md says how data/handeye_poses/ was made.
  const RunResult r = Synth(
      "--kind=robot_motions --num_stations=20 --corrupted_fraction=0.1 "
      "--seed=2026 --out_dir='" +
      folder_.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"poses.txt", "ground_truth.yaml", "corrupted.txt"}) {
    EXPECT_EQ(
        ReadAll(folder_ / name),
        ReadAll(std::string(CALIB_SOURCE_DIR) + "/data/handeye_poses/" + name))
        << name;
  }
}

TEST_F(EndToEnd, SynthReproducesTheBundledClouds) {
  // data/README.md says how data/clouds/ was made.
  const RunResult r = Synth(
      "--kind=clouds --num_points=6000 --overlap=0.7 --outlier_fraction=0.05 "
      "--truth=0.12,-0.08,0.05,5,-10,25 --seed=2026 --binary --out_dir='" +
      folder_.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"source.ply",
                           "target.ply",
                           "ground_truth.yaml",
                           "source_outliers.txt",
                           "target_outliers.txt"}) {
    EXPECT_EQ(ReadAll(folder_ / name),
              ReadAll(std::string(CALIB_SOURCE_DIR) + "/data/clouds/" + name))
        << name;
  }
}

TEST_F(EndToEnd, TwentyPercentOutliersKeepTheRefinedResultWithinItsSigma) {
  // 200 pairs with 20 % gross outliers: the refined result is within 3 of its
  // reported sigmas of the truth on every axis, the closed form is not. (The
  // statistical claim "within 1.5x of the clean error" needs many trials:
  // tests/problems/registration checks it.)
  ASSERT_EQ(
      Synth("--num_pairs=200 --seed=7 --outlier_fraction=0.2 --out_dir='" +
            folder_.string() + "'")
          .status,
      0);
  const RunResult r =
      Handeye("--input='" + (folder_ / "calibration.txt").string() +
              "' --out_dir='" + folder_.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("40 of 200 pairs flagged as outliers"));
  std::string yaml, error;
  std::vector<TransformRecord> records;
  ASSERT_TRUE(ReadTextFile((folder_ / "handeye.yaml").string(), &yaml, &error));
  ASSERT_TRUE(TransformRecordsFromYaml(yaml, "handeye.yaml", &records, &error))
      << error;
  ASSERT_EQ(records.size(), 2u);
  ASSERT_TRUE(records[0].covariance.has_value());
  const Eigen::Matrix<double, 6, 1> sigma =
      records[0].covariance->diagonal().cwiseSqrt();
  const Rigid3 truth = TruthOfSample();  // calib_synth's default truth
  const auto normalized_error = [&](const Rigid3& e) {
    Eigen::Matrix<double, 6, 1> v;
    v.head<3>() =
        RotationVectorFromQuaternion(e.rotation * truth.rotation.conjugate());
    v.tail<3>() = e.translation - truth.translation;
    return v.cwiseQuotient(sigma).cwiseAbs().maxCoeff();
  };
  EXPECT_LT(normalized_error(records[0].transform), 3.0);
  EXPECT_GT(normalized_error(records[1].transform), 5.0);
}

}  // namespace
}  // namespace calib
