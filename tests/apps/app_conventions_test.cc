// The conventions every app follows (docs/conventions.md, "Exit status of
// every app" and "Flags of every app"), app by app: a malformed file given by
// a flag is exit 1, a path that is not the file or folder it should be exit 2;
// an --out_dir that cannot take files and an output that would replace an
// input are exit 2 before any work; progress goes to stderr, results to
// stdout, and a failure prints one line on stderr and nothing on stdout.
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ReadAll;
using calib::testing::RunResult;
using calib::testing::WriteAll;
using ::testing::HasSubstr;
using ::testing::Not;

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

// Lines of `text` (the last one without its newline).
int NumLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// A failure: `status`, one line on stderr that is the app's error containing
// `message`, nothing on stdout.
void ExpectFailure(const RunResult& r,
                   int status,
                   const std::string& app,
                   const std::string& message) {
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(NumLines(r.err), 1) << r.err;
  EXPECT_THAT(r.err, ::testing::StartsWith(app + ": error: "));
  EXPECT_THAT(r.err, HasSubstr(message));
}

class AppConventions : public calib::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    WriteAll(folder_ / "bad.yaml", "camera_matrix: [1, 2\n  : :\n");
    WriteAll(folder_ / "bad.txt", "garbage here\n1 2\n");
    fs::create_directory(folder_ / "folder");
    WriteAll(folder_ / "afile", "x\n");
  }

  RunResult Run(const std::string& binary, std::vector<std::string> args) {
    args.insert(args.begin(), binary);
    return calib::testing::RunApp(args, CALIB_SOURCE_DIR);
  }

  static void TearDownTestSuite() {
    if (!suite_folder().empty()) fs::remove_all(suite_folder());
  }

  // Three rendered board views and three thermal frames, made once for the
  // suite (calib_synth) and only read by the tests.
  static const fs::path& Views() {
    static const fs::path dir = Synth("board_images", "views");
    return dir;
  }
  static const fs::path& Frames() {
    static const fs::path dir = Synth("thermal_frames", "frames");
    return dir;
  }

 private:
  static fs::path& suite_folder() {
    static fs::path folder;
    return folder;
  }

  // calib_synth --kind=<kind> --num_views=3 into the suite's folder/<name>;
  // fails the test when it does not succeed.
  static fs::path Synth(const std::string& kind, const std::string& name) {
    if (suite_folder().empty()) {
      std::string pattern =
          (fs::temp_directory_path() / "calib_conventions_XXXXXX").string();
      EXPECT_NE(::mkdtemp(pattern.data()), nullptr);
      suite_folder() = pattern;
    }
    const fs::path dir = suite_folder() / name;
    const RunResult r = calib::testing::RunApp({CALIB_SYNTH_BIN,
                                                "--kind=" + kind,
                                                "--num_views=3",
                                                Flag("out_dir", dir)});
    EXPECT_EQ(r.status, 0) << r.err;
    return dir;
  }
};

// --- calib_camera -----------------------------------------------------------

TEST_F(AppConventions, CameraFolderGivenForAFileIsUsage) {
  ExpectFailure(Run(CALIB_CAMERA_BIN,
                    {Flag("corners", folder_ / "folder"),
                     "--board=chessboard:9x6:0.025",
                     Flag("out_dir", folder_ / "out")}),
                2,
                "calib_camera",
                "--corners: '" + (folder_ / "folder").string() +
                    "' is a folder, not a file");
  ExpectFailure(Run(CALIB_CAMERA_BIN,
                    {Flag("corners", folder_ / "bad.txt"),
                     Flag("verify", folder_ / "folder"),
                     "--board=chessboard:9x6:0.025",
                     Flag("out_dir", folder_ / "out")}),
                2,
                "calib_camera",
                "--verify: '" + (folder_ / "folder").string() +
                    "' is a folder, not a file");
}

TEST_F(AppConventions, CameraMalformedFilesAreData) {
  const fs::path& views = Views();
  ExpectFailure(Run(CALIB_CAMERA_BIN,
                    {Flag("corners", views / "corners_truth.vnl"),
                     Flag("ground_truth", folder_ / "bad.yaml"),
                     "--board=chessboard:9x6:0.025",
                     "--image_size=640x480",
                     Flag("out_dir", folder_ / "out")}),
                1,
                "calib_camera",
                "--ground_truth: " + (folder_ / "bad.yaml").string());
}

TEST_F(AppConventions, CameraOutDirThatIsAFileFailsBeforeDetection) {
  const fs::path& views = Views();
  const RunResult r = Run(CALIB_CAMERA_BIN,
                          {Flag("images", views),
                           "--board=chessboard:9x6:0.025",
                           Flag("out_dir", folder_ / "afile")});
  // No detection ran: its progress lines ("view_000.png: 54 corners") would
  // come first.
  ExpectFailure(r,
                2,
                "calib_camera",
                "--out_dir: '" + (folder_ / "afile").string() +
                    "' is a file, not a folder");
}

// --- calib_thermal ----------------------------------------------------------

TEST_F(AppConventions, ThermalFolderGivenForAFileIsUsage) {
  const fs::path& frames = Frames();
  ExpectFailure(Run(CALIB_THERMAL_BIN,
                    {Flag("rgb_intrinsics", folder_ / "folder"),
                     Flag("frames_list", frames / "frames.txt"),
                     "--board=chessboard:6x5:0.0205",
                     Flag("out_dir", folder_ / "out")}),
                2,
                "calib_thermal",
                "--rgb_intrinsics: '" + (folder_ / "folder").string() +
                    "' is a folder, not a file");
  ExpectFailure(Run(CALIB_THERMAL_BIN,
                    {Flag("rgb_intrinsics", frames / "rgb_intrinsic.txt"),
                     "--frames=" + (folder_ / "folder").string() + "," +
                         (frames / "depth_0000.png").string() + "," +
                         (frames / "thermal_0000.png").string(),
                     "--board=chessboard:6x5:0.0205",
                     Flag("out_dir", folder_ / "out")}),
                2,
                "calib_thermal",
                "--frames: '" + (folder_ / "folder").string() +
                    "' is a folder, not a file");
}

TEST_F(AppConventions, ThermalProgressOnStderrResultsOnStdout) {
  const fs::path& frames = Frames();
  const RunResult r =
      Run(CALIB_THERMAL_BIN,
          {Flag("rgb_intrinsics", frames / "rgb_intrinsic.txt"),
           Flag("thermal_intrinsics", frames / "thermal_intrinsic.txt"),
           Flag("frames_list", frames / "frames.txt"),
           "--board=chessboard:6x5:0.0205",
           Flag("out_dir", folder_ / "out")});
  ASSERT_EQ(r.status, 0) << r.err;
  // Progress: the detections, the lifts and the depth checks.
  for (const char* progress :
       {"rgb_0000.png: 30 corners",
        "thermal_0000.png: 30 corners",
        "frame 0 (rgb_0000.png): lifted 30 of 30 corners",
        "frame 0 (rgb_0000.png): depth agrees with the RGB pose"}) {
    EXPECT_THAT(r.err, HasSubstr(progress));
    EXPECT_THAT(r.out, Not(HasSubstr(progress)));
  }
  // The result first on stdout.
  EXPECT_THAT(r.out, ::testing::StartsWith("thermal_from_rgb (p_in_thermal"));
  EXPECT_THAT(r.out, HasSubstr("thermal RMS"));
}

TEST_F(AppConventions, ThermalOutputOverAnInputAndUnwritableOutDirFailFirst) {
  const fs::path& frames = Frames();
  const std::vector<std::string> common = {
      Flag("rgb_intrinsics", frames / "rgb_intrinsic.txt"),
      Flag("frames_list", frames / "frames.txt"),
      "--board=chessboard:6x5:0.0205"};
  // --ground_truth is the camera_model.txt the run would write.
  const fs::path out = folder_ / "out";
  fs::create_directory(out);
  fs::copy_file(frames / "camera_model_truth.txt", out / "camera_model.txt");
  std::vector<std::string> args = common;
  args.push_back(Flag("ground_truth", out / "camera_model.txt"));
  args.push_back(Flag("out_dir", out));
  ExpectFailure(Run(CALIB_THERMAL_BIN, args),
                2,
                "calib_thermal",
                "--out_dir's camera_model.txt '" +
                    (out / "camera_model.txt").string() +
                    "' is the input --ground_truth");
  EXPECT_EQ(ReadAll(out / "camera_model.txt"),
            ReadAll(frames / "camera_model_truth.txt"));
  // /proc takes no new files, even as root (the tests may run as root, who
  // may write any folder of a normal file system).
  args = common;
  args.push_back("--out_dir=/proc/self/calib_out");
  ExpectFailure(Run(CALIB_THERMAL_BIN, args),
                2,
                "calib_thermal",
                "--out_dir: '/proc/self/calib_out' cannot be created in "
                "'/proc/self'");
}

// --- calib_handeye ----------------------------------------------------------

TEST_F(AppConventions, HandeyeMalformedIntrinsicsIsData) {
  const fs::path& views = Views();
  WriteAll(folder_ / "robot.txt", "");
  ExpectFailure(Run(CALIB_HANDEYE_BIN,
                    {"--mode=axxb",
                     Flag("images", views),
                     Flag("intrinsics", folder_ / "bad.yaml"),
                     "--board=chessboard:9x6:0.025",
                     Flag("robot_poses", folder_ / "robot.txt")}),
                1,
                "calib_handeye",
                "--intrinsics: " + (folder_ / "bad.yaml").string());
  ExpectFailure(Run(CALIB_HANDEYE_BIN,
                    {"--mode=axxb",
                     Flag("images", views),
                     Flag("intrinsics", folder_ / "folder"),
                     "--board=chessboard:9x6:0.025",
                     Flag("robot_poses", folder_ / "robot.txt")}),
                2,
                "calib_handeye",
                "--intrinsics: '" + (folder_ / "folder").string() +
                    "' is a folder, not a file");
}

// --images as in calib_camera: a folder that is not there is usage, one
// without images data.
TEST_F(AppConventions, HandeyeImagesFolderMissingIsUsageEmptyIsData) {
  WriteAll(folder_ / "robot.txt", "");
  const std::vector<std::string> rest = {
      Flag("intrinsics", folder_ / "bad.yaml"),
      "--board=chessboard:9x6:0.025",
      Flag("robot_poses", folder_ / "robot.txt")};
  std::vector<std::string> args = {"--mode=axxb",
                                   Flag("images", folder_ / "none")};
  args.insert(args.end(), rest.begin(), rest.end());
  ExpectFailure(
      Run(CALIB_HANDEYE_BIN, args),
      2,
      "calib_handeye",
      "--images: '" + (folder_ / "none").string() + "' does not exist");
  args = {"--mode=axxb", Flag("images", folder_ / "folder")};
  args.insert(args.end(), rest.begin(), rest.end());
  ExpectFailure(Run(CALIB_HANDEYE_BIN, args),
                1,
                "calib_handeye",
                "--images: no image files in folder");
}

TEST_F(AppConventions, HandeyeOutputOverAnInputFailsBeforeWork) {
  fs::create_directory(folder_ / "out");
  fs::copy_file(fs::path(CALIB_SOURCE_DIR) / "data/calibration.txt",
                folder_ / "out/report.json");
  ExpectFailure(Run(CALIB_HANDEYE_BIN,
                    {"--mode=points",
                     Flag("input", folder_ / "out/report.json"),
                     Flag("out_dir", folder_ / "out")}),
                2,
                "calib_handeye",
                "--out_dir's report.json '" +
                    (folder_ / "out/report.json").string() +
                    "' is the input --input");
  EXPECT_EQ(ReadAll(folder_ / "out/report.json"),
            ReadAll(fs::path(CALIB_SOURCE_DIR) / "data/calibration.txt"));
  ExpectFailure(Run(CALIB_HANDEYE_BIN,
                    {"--mode=points",
                     "--input=data/calibration.txt",
                     Flag("out_dir", folder_ / "afile/sub")}),
                2,
                "calib_handeye",
                "--out_dir: '" + (folder_ / "afile/sub").string() +
                    "' cannot be created: '" + (folder_ / "afile").string() +
                    "' is a file, not a folder");
}

// --- calib_register ---------------------------------------------------------

TEST_F(AppConventions, RegisterMalformedInitFileIsData) {
  ExpectFailure(Run(CALIB_REGISTER_BIN,
                    {"--source=data/clouds/source.ply",
                     "--target=data/clouds/target.ply",
                     Flag("init", folder_ / "bad.txt")}),
                1,
                "calib_register",
                "--init: " + (folder_ / "bad.txt").string());
  // Text that is not a transform (and no file) is a bad flag value.
  ExpectFailure(Run(CALIB_REGISTER_BIN,
                    {"--source=data/clouds/source.ply",
                     "--target=data/clouds/target.ply",
                     "--init=1 2 3"}),
                2,
                "calib_register",
                "--init");
}

TEST_F(AppConventions, RegisterOutDirThatIsAFileFailsBeforeWork) {
  ExpectFailure(Run(CALIB_REGISTER_BIN,
                    {"--source=data/clouds/source.ply",
                     "--target=data/clouds/target.ply",
                     Flag("out_dir", folder_ / "afile")}),
                2,
                "calib_register",
                "--out_dir: '" + (folder_ / "afile").string() +
                    "' is a file, not a folder");
}

// --- calib_synth ------------------------------------------------------------

TEST_F(AppConventions, SynthOutDirUnderAFileFailsBeforeRendering) {
  ExpectFailure(Run(CALIB_SYNTH_BIN,
                    {"--kind=board_images",
                     "--num_views=2",
                     Flag("out_dir", folder_ / "afile/views")}),
                2,
                "calib_synth",
                "--out_dir: '" + (folder_ / "afile/views").string() +
                    "' cannot be created: '" + (folder_ / "afile").string() +
                    "' is a file, not a folder");
  ExpectFailure(Run(CALIB_SYNTH_BIN,
                    {"--kind=point_pairs", "--out_dir=/proc/self/calib_out"}),
                2,
                "calib_synth",
                "--out_dir: '/proc/self/calib_out' cannot be created in "
                "'/proc/self'");
}

// --- every app ----------------------------------------------------------------

TEST_F(AppConventions, ThreadsHelpIsTheSameInEveryApp) {
  for (const char* binary :
       {CALIB_CAMERA_BIN, CALIB_HANDEYE_BIN, CALIB_REGISTER_BIN}) {
    const RunResult r = Run(binary, {"--help"});
    ASSERT_EQ(r.status, 0) << binary;
    EXPECT_THAT(r.out, HasSubstr("  --threads (int32)")) << binary;
    EXPECT_THAT(r.out, HasSubstr("; 0 = all cores, at most 1024.\n")) << binary;
    EXPECT_EQ(Run(binary, {"--threads=1025"}).status, 2) << binary;
  }
}

}  // namespace
}  // namespace calib
