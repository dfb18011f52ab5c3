// End-to-end tests of calib_synth --kind=board_images: the binary is run as a
// user would run it, and exit status, messages and the written files (views,
// ground_truth.yaml, corners_truth.vnl, the video) are checked.
// The binary is CALIB_SYNTH_BIN, set by tests/apps/CMakeLists.txt.
#include "core/camera/camera_model.h"
#include "core/detect/chessboard.h"
#include "core/geometry/rigid3.h"
#include "core/io/camera_yaml.h"
#include "core/io/corners_io.h"
#include "core/io/text_parsing.h"
#include "core/synthetic/board_images.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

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

using calib::testing::RunResult;

class SynthBoardImages : public calib::testing::TempDirTest {
 protected:
  // args is shell text (quoted by the caller).
  RunResult Synth(const std::string& args) {
    return calib::testing::RunApp(calib::testing::ShellQuote(CALIB_SYNTH_BIN) +
                                  " " + args);
  }
  std::string OutDir(const std::string& name = "out") const {
    return "--out_dir='" + (folder_ / name).string() + "'";
  }
};

// The poses of ground_truth.yaml.
std::vector<Rigid3> ReadPoses(const YAML::Node& root) {
  std::vector<Rigid3> poses;
  for (const YAML::Node& view : root["views"]) {
    const YAML::Node pose = view["camera_from_board"];
    const std::vector<double> q = pose["quaternion"].as<std::vector<double>>();
    const std::vector<double> t = pose["translation"].as<std::vector<double>>();
    poses.emplace_back(Eigen::Quaterniond(q[3], q[0], q[1], q[2]),
                       Eigen::Vector3d(t[0], t[1], t[2]));
  }
  return poses;
}

// The writer prints the shortest decimal that reads back exactly, so the
// pose read from the YAML reproduces the written corners to round-off.
constexpr double kReadBackTolPx = 1e-9;
// Detected vs true corners with noise 2 grey levels and blur 0.5 px:
// core/synthetic measures RMS ~0.05 px without noise; the noise adds
// ~0.03 px RMS per corner. A wrong pixel convention or corner order would be
// >= 0.5 px.
constexpr double kDetectedRmsPx = 0.15;

TEST_F(SynthBoardImages, WritesViewsTruthAndCornersThatAgree) {
  const RunResult r =
      Synth("--kind=board_images --num_views=3 --seed=5 " + OutDir());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote 3 views"));
  const fs::path dir = folder_ / "out";
  for (const char* name : {"view_000.png",
                           "view_001.png",
                           "view_002.png",
                           "ground_truth.yaml",
                           "corners_truth.vnl"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "view_003.png"));

  // ground_truth.yaml is an ost.yaml as it stands.
  const std::string yaml_text = ReadAll(dir / "ground_truth.yaml");
  CameraInfo info;
  std::string error;
  ASSERT_TRUE(
      CameraInfoFromRosYaml(yaml_text, "ground_truth.yaml", &info, &error))
      << error;
  EXPECT_EQ(info.image_width, 640);
  EXPECT_EQ(info.image_height, 480);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_EQ(info.camera_matrix(0, 0), 520.0);
  EXPECT_EQ(info.camera_matrix(1, 2), 239.5);
  EXPECT_EQ(info.distortion_coefficients,
            (std::vector<double>{-0.25, 0.08, 0.0, 0.0, 0.0}));

  const YAML::Node root = YAML::Load(yaml_text);
  EXPECT_EQ(root["calib_model"].as<std::string>(), "radtan5");
  const std::vector<double> params =
      root["calib_params"].as<std::vector<double>>();
  EXPECT_EQ(params,
            (std::vector<double>{
                520.0, 520.0, 319.5, 239.5, -0.25, 0.08, 0.0, 0.0, 0.0}));
  EXPECT_EQ(root["board"].as<std::string>(), "chessboard:9x6:0.025");
  EXPECT_EQ(root["board_cols"].as<int>(), 9);
  EXPECT_EQ(root["board_rows"].as<int>(), 6);
  EXPECT_EQ(root["square_size_m"].as<double>(), 0.025);
  EXPECT_EQ(root["seed"].as<int>(), 5);
  const std::vector<Rigid3> poses = ReadPoses(root);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(root["views"][2]["image"].as<std::string>(), "view_002.png");

  BoardDetections truth;
  ParseError parse_error;
  ASSERT_TRUE(ParseCorners(ReadAll(dir / "corners_truth.vnl"),
                           "corners_truth.vnl",
                           9,
                           6,
                           &truth,
                           &parse_error))
      << parse_error.ToString();
  ASSERT_EQ(truth.images.size(), 3u);

  const PlanarBoard board{9, 6, 0.025};
  ChessboardOptions detect;
  detect.cols = 9;
  detect.rows = 6;
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(truth.images[k].filename, "view_00" + std::to_string(k) + ".png");
    std::vector<Eigen::Vector2d> projected;
    ASSERT_TRUE(ProjectBoardCorners(
        CameraModelType::kRadtan5, params, board, poses[k], &projected));
    ASSERT_EQ(truth.images[k].corners.size(), projected.size());
    for (size_t i = 0; i < projected.size(); ++i) {
      ASSERT_TRUE(truth.images[k].corners[i].has_value());
      EXPECT_LT((*truth.images[k].corners[i] - projected[i]).norm(),
                kReadBackTolPx);
    }
    const cv::Mat image = cv::imread((dir / truth.images[k].filename).string(),
                                     cv::IMREAD_UNCHANGED);
    ASSERT_EQ(image.type(), CV_8UC1);
    ASSERT_EQ(image.cols, 640);
    ASSERT_EQ(image.rows, 480);
    const ChessboardDetection detection = DetectChessboard(image, detect);
    ASSERT_TRUE(detection.found) << detection.reason;
    double sum_squared = 0.0;
    for (size_t i = 0; i < projected.size(); ++i) {
      sum_squared += (detection.corners[i] - projected[i]).squaredNorm();
    }
    EXPECT_LT(std::sqrt(sum_squared / projected.size()), kDetectedRmsPx);
  }
}

TEST_F(SynthBoardImages, SameSeedSameBytesOtherSeedOtherViews) {
  const std::string args =
      "--kind=board_images --num_views=2 --supersampling=2 ";
  ASSERT_EQ(Synth(args + "--seed=9 " + OutDir("a")).status, 0);
  ASSERT_EQ(Synth(args + "--seed=9 " + OutDir("b")).status, 0);
  ASSERT_EQ(Synth(args + "--seed=10 " + OutDir("c")).status, 0);
  for (const char* name : {"view_000.png",
                           "view_001.png",
                           "ground_truth.yaml",
                           "corners_truth.vnl"}) {
    EXPECT_EQ(ReadAll(folder_ / "a" / name), ReadAll(folder_ / "b" / name))
        << name;
    EXPECT_NE(ReadAll(folder_ / "a" / name), ReadAll(folder_ / "c" / name))
        << name;
  }
}

TEST_F(SynthBoardImages, VideoReadsBackWithOpenCv) {
  const fs::path video = folder_ / "board.avi";
  const RunResult r =
      Synth("--kind=board_images --num_views=3 --supersampling=2 --video='" +
            video.string() + "' " + OutDir());
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node root =
      YAML::Load(ReadAll(folder_ / "out" / "ground_truth.yaml"));
  const int frames = root["video"]["frames"].as<int>();
  EXPECT_EQ(root["video"]["fps"].as<int>(), 15);
  EXPECT_EQ(root["video"]["file"].as<std::string>(), "board.avi");
  const auto still =
      root["video"]["still_frames"].as<std::vector<std::vector<int>>>();
  ASSERT_EQ(still.size(), 3u);
  const auto moves = root["video"]["move_frames"].as<std::vector<int>>();
  ASSERT_EQ(moves.size(), 2u);
  // 3 still frames per view plus the moves.
  EXPECT_EQ(frames, 3 * 3 + moves[0] + moves[1]);
  EXPECT_EQ(still[1][0], 3 + moves[0]);

  cv::VideoCapture capture(video.string());
  ASSERT_TRUE(capture.isOpened());
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), frames);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FPS), 15.0);
  const cv::Mat view1 = cv::imread((folder_ / "out" / "view_001.png").string(),
                                   cv::IMREAD_GRAYSCALE);
  int read = 0;
  cv::Mat frame, gray;
  while (capture.read(frame)) {
    ASSERT_EQ(frame.cols, 640);
    ASSERT_EQ(frame.rows, 480);
    if (read == still[1][0]) {
      // The still frames of a view show the view's pose (other noise, JPEG):
      // the mean absolute difference is about the noise level.
      cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      cv::Mat difference;
      cv::absdiff(gray, view1, difference);
      EXPECT_LT(cv::mean(difference)[0], 4.0);
    }
    ++read;
  }
  EXPECT_EQ(read, frames);
  // OpenCV's built-in MJPEG reader, too (used when FFmpeg is absent).
  cv::VideoCapture builtin(video.string(), cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(builtin.isOpened());
  int builtin_read = 0;
  while (builtin.read(frame)) ++builtin_read;
  EXPECT_EQ(builtin_read, frames);
}

TEST_F(SynthBoardImages, EveryModelRenders) {
  for (const auto& [model, ros_name] :
       std::vector<std::pair<std::string, std::string>>{
           {"pinhole", "plumb_bob"},
           {"rational8", "rational_polynomial"},
           {"kannala_brandt4", "equidistant"}}) {
    SCOPED_TRACE(model);
    const RunResult r = Synth(
        "--kind=board_images --num_views=2 "
        "--supersampling=2 --model=" +
        model + " " + OutDir(model));
    ASSERT_EQ(r.status, 0) << r.err;
    CameraInfo info;
    std::string error;
    ASSERT_TRUE(CameraInfoFromRosYaml(
        ReadAll(folder_ / model / "ground_truth.yaml"), "gt", &info, &error))
        << error;
    EXPECT_EQ(info.distortion_model, ros_name);
    EXPECT_TRUE(fs::is_regular_file(folder_ / model / "view_001.png"));
  }
  // Own intrinsics and image size.
  const RunResult r = Synth(
      "--kind=board_images --num_views=1 --supersampling=1 --model=pinhole "
      "--intrinsics=400,410,200,150 --image_size=400x300 " +
      OutDir("own"));
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat image = cv::imread((folder_ / "own" / "view_000.png").string(),
                                   cv::IMREAD_UNCHANGED);
  EXPECT_EQ(image.cols, 400);
  EXPECT_EQ(image.rows, 300);
  const YAML::Node root =
      YAML::Load(ReadAll(folder_ / "own" / "ground_truth.yaml"));
  EXPECT_EQ(root["calib_params"].as<std::vector<double>>(),
            (std::vector<double>{400, 410, 200, 150}));
}

struct BadCase {
  const char* name;
  const char* args;
  const char* message;
};

class SynthBoardImagesBadFlags : public SynthBoardImages,
                                 public ::testing::WithParamInterface<BadCase> {
};

TEST_P(SynthBoardImagesBadFlags, ExitTwoNamingTheFlagAndWriteNothing) {
  // A case of --kind itself gives it instead (a flag given twice is an error
  // of its own).
  const std::string args = GetParam().args;
  const RunResult r =
      Synth((args.rfind("--kind=", 0) == 0 ? "" : "--kind=board_images ") +
            args + " " + OutDir());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(GetParam().message));
  EXPECT_FALSE(fs::exists(folder_ / "out"));
}

INSTANTIATE_TEST_SUITE_P(
    Flags,
    SynthBoardImagesBadFlags,
    ::testing::Values(
        BadCase{"kind", "--kind=boards", "--kind must be"},
        BadCase{"model", "--model=fisheye", "--model must be"},
        BadCase{
            "intrinsics_count", "--intrinsics=1,2,3", "--intrinsics needs 9"},
        BadCase{
            "intrinsics_number", "--intrinsics=520,abc", "--intrinsics: 'abc'"},
        BadCase{"intrinsics_focal",
                "--model=pinhole --intrinsics=0,520,319.5,239.5",
                "--intrinsics: fx and fy"},
        BadCase{"image_size", "--image_size=640", "--image_size must be"},
        BadCase{"image_size_small", "--image_size=8x8", "--image_size must be"},
        BadCase{"board", "--board=chessboard:9x6", "--board:"},
        BadCase{"board_charuco",
                "--board=charuco:5x7:0.04:0.03:DICT_4X4_50",
                "--board: only chessboard"},
        BadCase{"noise", "--noise=-1", "--noise must be"},
        BadCase{"blur", "--blur_px=-0.5", "--blur_px must be"},
        BadCase{"num_views", "--num_views=0", "--num_views must be"},
        BadCase{
            "supersampling", "--supersampling=0", "--supersampling must be"},
        BadCase{"video", "--video=board.mp4", "--video must name an .avi"},
        BadCase{
            "video_fps", "--video=b.avi --video_fps=0", "--video_fps must be"},
        BadCase{"unplaceable",
                // 15 px margins leave no room in a 24x24 image.
                "--image_size=24x24",
                "cannot place the whole board"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

TEST_F(SynthBoardImages, MissingOutDirIsAUsageError) {
  const RunResult r = Synth("--kind=board_images");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir is required"));
}

TEST_F(SynthBoardImages, UnwritableOutDirWritesNothing) {
  std::ofstream(folder_ / "a_file") << "x";
  const fs::path video = folder_ / "board.avi";
  const RunResult r =
      Synth("--kind=board_images --num_views=1 --supersampling=1 --video='" +
            video.string() + "' --out_dir='" +
            (folder_ / "a_file" / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir"));
  // All or nothing: the video, which could have been written, is not.
  EXPECT_FALSE(fs::exists(video));
}

TEST_F(SynthBoardImages, HelpListsTheNewFlagsWithDefaults) {
  const RunResult r = Synth("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--num_views (int32) [20]",
                           "--model (string) [radtan5]",
                           "--intrinsics (string) []",
                           "--image_size (string) [640x480]",
                           "--board (string) [chessboard:9x6:0.025]",
                           "--noise (double) [2]",
                           "--blur_px (double) [0.5]",
                           "--supersampling (int32) [4]",
                           "--video (string) []",
                           "--video_fps (int32) [15]",
                           "--seed (uint64) [1]"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
}

}  // namespace
}  // namespace calib
