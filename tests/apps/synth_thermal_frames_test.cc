// End-to-end tests of calib_synth --kind=thermal_frames: the binary is run as
// a user would run it, and exit status, messages and the written files (the
// RGB, depth and thermal PNGs, frames.txt, the lab's text files of the truth,
// ground_truth.yaml, the true corners) are checked.
// The binary is CALIB_SYNTH_BIN, set by tests/apps/CMakeLists.txt.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "core/io/corners_io.h"
#include "core/io/lab_text.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/thermal_frames.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::RunResult;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

class SynthThermalFrames : public calib::testing::TempDirTest {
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

Rigid3 ReadPose(const YAML::Node& pose) {
  const std::vector<double> q = pose["quaternion"].as<std::vector<double>>();
  const std::vector<double> t = pose["translation"].as<std::vector<double>>();
  return Rigid3(Eigen::Quaterniond(q[3], q[0], q[1], q[2]),
                Eigen::Vector3d(t[0], t[1], t[2]));
}

// Numbers are written as the shortest decimal that reads back exactly, so
// poses read back reproduce the written corners to round-off.
constexpr double kReadBackTolPx = 1e-9;
// A depth pixel is the plane's z rounded to 1 mm, plus Gaussian noise of
// 0.5 mm (5.3 sigma: probability 1e-7 per pixel). The corner's own z differs
// from its nearest pixel centre's by at most half a pixel along the board:
// < 0.3 mm at <= 0.42 m and <= 35 deg tilt.
constexpr double kCornerDepthTolM = 0.0005 + 5.3 * 0.0005 + 0.0003;

TEST_F(SynthThermalFrames, WritesFramesAndTheTruthInTheLabsFiles) {
  const RunResult r =
      Synth("--kind=thermal_frames --num_views=3 --seed=4 --supersampling=2 " +
            OutDir());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote 3 frames"));
  const fs::path dir = folder_ / "out";
  for (const char* name : {"rgb_0000.png",
                           "depth_0000.png",
                           "thermal_0000.png",
                           "rgb_0002.png",
                           "depth_0002.png",
                           "thermal_0002.png",
                           "frames.txt",
                           "rgb_intrinsic.txt",
                           "thermal_intrinsic.txt",
                           "camera_model_truth.txt",
                           "ground_truth.yaml",
                           "rgb_corners_truth.vnl",
                           "thermal_corners_truth.vnl"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "rgb_0003.png"));
  // The RGB camera is a pinhole: rgb_intrinsic.txt says it all.
  EXPECT_FALSE(fs::exists(dir / "rgb_ost.yaml"));

  EXPECT_EQ(ReadAll(dir / "frames.txt"),
            "# rgb,depth,thermal\n"
            "rgb_0000.png,depth_0000.png,thermal_0000.png\n"
            "rgb_0001.png,depth_0001.png,thermal_0001.png\n"
            "rgb_0002.png,depth_0002.png,thermal_0002.png\n");

  // The lab's files hold exactly the true rig.
  const ThermalRig rig = DefaultThermalRig();
  std::string error;
  LabIntrinsics rgb;
  ASSERT_TRUE(ParseLabIntrinsics(
      ReadAll(dir / "rgb_intrinsic.txt"), "rgb_intrinsic.txt", &rgb, &error))
      << error;
  EXPECT_EQ(std::vector<double>(rgb.intrinsic.begin(), rgb.intrinsic.end()),
            rig.rgb.params);
  EXPECT_FALSE(rgb.distortion.has_value());
  LabIntrinsics thermal;
  ASSERT_TRUE(ParseLabIntrinsics(ReadAll(dir / "thermal_intrinsic.txt"),
                                 "thermal_intrinsic.txt",
                                 &thermal,
                                 &error))
      << error;
  ASSERT_TRUE(thermal.distortion.has_value());
  std::vector<double> thermal_params(thermal.intrinsic.begin(),
                                     thermal.intrinsic.end());
  thermal_params.insert(thermal_params.end(),
                        thermal.distortion->begin(),
                        thermal.distortion->end());
  EXPECT_EQ(thermal_params, rig.thermal.params);
  LabCameraModel truth;
  ASSERT_TRUE(ParseLabCameraModel(ReadAll(dir / "camera_model_truth.txt"),
                                  "camera_model_truth.txt",
                                  &truth,
                                  &error))
      << error;
  EXPECT_EQ(std::vector<double>(truth.intrinsic.begin(), truth.intrinsic.end()),
            std::vector<double>(rig.thermal.params.begin(),
                                rig.thermal.params.begin() + 4));
  EXPECT_EQ(
      std::vector<double>(truth.distortion.begin(), truth.distortion.end()),
      std::vector<double>(rig.thermal.params.begin() + 4,
                          rig.thermal.params.end()));
  EXPECT_LT(RotationAngleBetween(truth.thermal_from_rgb.rotation,
                                 rig.thermal_from_rgb.rotation),
            1e-12);
  EXPECT_LT(
      (truth.thermal_from_rgb.translation - rig.thermal_from_rgb.translation)
          .norm(),
      1e-15);

  const YAML::Node root = YAML::Load(ReadAll(dir / "ground_truth.yaml"));
  EXPECT_EQ(root["board"].as<std::string>(), "chessboard:6x5:0.0205");
  EXPECT_EQ(root["thermal"]["model"].as<std::string>(), "radtan5");
  EXPECT_EQ(root["thermal"]["params"].as<std::vector<double>>(),
            rig.thermal.params);
  EXPECT_EQ(root["depth_unit_m"].as<double>(), 0.001);
  ASSERT_EQ(root["frames"].size(), 3u);

  BoardDetections rgb_truth, thermal_truth;
  ParseError parse_error;
  ASSERT_TRUE(ParseCorners(ReadAll(dir / "rgb_corners_truth.vnl"),
                           "rgb_corners_truth.vnl",
                           6,
                           5,
                           &rgb_truth,
                           &parse_error))
      << parse_error.ToString();
  ASSERT_TRUE(ParseCorners(ReadAll(dir / "thermal_corners_truth.vnl"),
                           "thermal_corners_truth.vnl",
                           6,
                           5,
                           &thermal_truth,
                           &parse_error))
      << parse_error.ToString();
  ASSERT_EQ(rgb_truth.images.size(), 3u);
  ASSERT_EQ(thermal_truth.images.size(), 3u);

  const PlanarBoard board{6, 5, 0.0205};
  const std::vector<Eigen::Vector3d> points = BoardCornerPoints3(board);
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const YAML::Node frame = root["frames"][k];
    const std::string index = "000" + std::to_string(k);
    EXPECT_EQ(frame["depth"].as<std::string>(), "depth_" + index + ".png");
    EXPECT_EQ(rgb_truth.images[k].filename, "rgb_" + index + ".png");
    EXPECT_EQ(thermal_truth.images[k].filename, "thermal_" + index + ".png");
    const Rigid3 rgb_from_board = ReadPose(frame["rgb_from_board"]);
    const std::vector<int> in_holes =
        frame["corners_in_holes"].as<std::vector<int>>();
    // --depth_holes_at_corners=1 by default.
    EXPECT_GE(in_holes.size(), 1u);

    std::vector<Eigen::Vector2d> rgb_pixels, thermal_pixels;
    ASSERT_TRUE(ProjectBoardCorners(
        rig.rgb.type, rig.rgb.params, board, rgb_from_board, &rgb_pixels));
    ASSERT_TRUE(ProjectBoardCorners(rig.thermal.type,
                                    rig.thermal.params,
                                    board,
                                    rig.thermal_from_rgb * rgb_from_board,
                                    &thermal_pixels));
    for (size_t i = 0; i < points.size(); ++i) {
      ASSERT_TRUE(rgb_truth.images[k].corners[i].has_value());
      ASSERT_TRUE(thermal_truth.images[k].corners[i].has_value());
      EXPECT_LT((*rgb_truth.images[k].corners[i] - rgb_pixels[i]).norm(),
                kReadBackTolPx);
      EXPECT_LT(
          (*thermal_truth.images[k].corners[i] - thermal_pixels[i]).norm(),
          kReadBackTolPx);
    }

    const cv::Mat rgb_image = cv::imread(
        (dir / ("rgb_" + index + ".png")).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(rgb_image.type(), CV_8UC3);
    EXPECT_EQ(rgb_image.size(), cv::Size(640, 480));
    const cv::Mat thermal_image = cv::imread(
        (dir / ("thermal_" + index + ".png")).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(thermal_image.type(), CV_8UC1);
    EXPECT_EQ(thermal_image.size(), cv::Size(640, 512));
    // The depth PNG reads back as 16 bits of millimetres: at each corner's
    // pixel the corner's z in the RGB frame, or 0 exactly for the listed
    // corners.
    const cv::Mat depth = cv::imread(
        (dir / ("depth_" + index + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.type(), CV_16UC1);
    ASSERT_EQ(depth.size(), cv::Size(640, 480));
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      const uint16_t d =
          depth.at<uint16_t>(static_cast<int>(std::lround(rgb_pixels[i].y())),
                             static_cast<int>(std::lround(rgb_pixels[i].x())));
      if (std::find(in_holes.begin(), in_holes.end(), i) != in_holes.end()) {
        EXPECT_EQ(d, 0) << i;
      } else {
        EXPECT_NEAR(
            d * 0.001, (rgb_from_board * points[i]).z(), kCornerDepthTolM)
            << i;
      }
    }
    // The wall behind the board at 0.8 m: the top-left depth pixel (the
    // board never reaches the image's corner, see border_margin_px).
    EXPECT_NEAR(depth.at<uint16_t>(0, 0), 800, 3);
  }
}

TEST_F(SynthThermalFrames, SameSeedSameBytesAndDefaultsOfThisKind) {
  const std::string args = "--kind=thermal_frames --supersampling=1 ";
  ASSERT_EQ(Synth(args + "--seed=9 " + OutDir("a")).status, 0);
  ASSERT_EQ(Synth(args + "--seed=9 " + OutDir("b")).status, 0);
  ASSERT_EQ(Synth(args + "--seed=10 " + OutDir("c")).status, 0);
  for (const char* name : {"rgb_0000.png",
                           "depth_0005.png",
                           "thermal_0003.png",
                           "ground_truth.yaml",
                           "rgb_corners_truth.vnl"}) {
    EXPECT_EQ(ReadAll(folder_ / "a" / name), ReadAll(folder_ / "b" / name))
        << name;
    EXPECT_NE(ReadAll(folder_ / "a" / name), ReadAll(folder_ / "c" / name))
        << name;
  }
  // Without --num_views: 6 frames; the truth does not depend on the seed.
  EXPECT_TRUE(fs::is_regular_file(folder_ / "a" / "thermal_0005.png"));
  EXPECT_FALSE(fs::exists(folder_ / "a" / "rgb_0006.png"));
  EXPECT_EQ(ReadAll(folder_ / "a" / "camera_model_truth.txt"),
            ReadAll(folder_ / "c" / "camera_model_truth.txt"));

  // No holes and no noise when asked: every corner has depth.
  ASSERT_EQ(Synth("--kind=thermal_frames --num_views=2 --supersampling=1 "
                  "--depth_holes_at_corners=0 --depth_hole_fraction=0 "
                  "--depth_noise_m=0 --depth_background_m=0 " +
                  OutDir("clean"))
                .status,
            0);
  const YAML::Node root =
      YAML::Load(ReadAll(folder_ / "clean" / "ground_truth.yaml"));
  for (const YAML::Node& frame : root["frames"]) {
    EXPECT_EQ(frame["corners_in_holes"].size(), 0u);
  }
  const cv::Mat depth = cv::imread(
      (folder_ / "clean" / "depth_0000.png").string(), cv::IMREAD_UNCHANGED);
  // --depth_background_m=0: no depth off the board.
  EXPECT_EQ(depth.at<uint16_t>(0, 0), 0);
}

struct BadCase {
  const char* name;
  const char* args;
  const char* message;
};

class SynthThermalFramesBadFlags
    : public SynthThermalFrames,
      public ::testing::WithParamInterface<BadCase> {};

TEST_P(SynthThermalFramesBadFlags, ExitTwoNamingTheFlagAndWriteNothing) {
  const RunResult r = Synth(std::string("--kind=thermal_frames ") +
                            GetParam().args + " " + OutDir());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(GetParam().message));
  EXPECT_FALSE(fs::exists(folder_ / "out"));
}

INSTANTIATE_TEST_SUITE_P(
    Flags,
    SynthThermalFramesBadFlags,
    ::testing::Values(
        BadCase{"depth_noise", "--depth_noise_m=-0.001", "--depth_noise_m"},
        BadCase{"depth_noise_nan", "--depth_noise_m=nan", "--depth_noise_m"},
        BadCase{"corner_holes",
                "--depth_holes_at_corners=31",
                "--depth_holes_at_corners must be between 0 and 30"},
        BadCase{"corner_holes_negative",
                "--depth_holes_at_corners=-1",
                "--depth_holes_at_corners"},
        BadCase{"hole_fraction",
                "--depth_hole_fraction=1.5",
                "--depth_hole_fraction"},
        BadCase{"background",
                "--depth_background_m=0.5",
                "--depth_background_m must be 0 or between"},
        BadCase{"thermal_blur", "--thermal_blur_px=-1", "--thermal_blur_px"},
        BadCase{"noise", "--noise=-1", "--noise must be"},
        BadCase{"blur", "--blur_px=30", "--blur_px must be"},
        BadCase{"num_views", "--num_views=0", "--num_views must be"},
        BadCase{
            "supersampling", "--supersampling=17", "--supersampling must be"},
        BadCase{"model", "--model=pinhole", "--model is not used"},
        BadCase{"intrinsics", "--intrinsics=1,2,3,4", "--intrinsics is not"},
        BadCase{"image_size", "--image_size=640x512", "--image_size is not"},
        BadCase{"video", "--video=a.avi", "--video is not"},
        BadCase{"board", "--board=chessboard:6x5", "--board:"},
        BadCase{"board_charuco",
                "--board=charuco:5x7:0.04:0.03:DICT_4X4_50",
                "--board: only chessboard"},
        BadCase{"unplaceable",
                // A 35 x 30 cm board cannot fit the thermal image at 0.42 m.
                "--board=chessboard:6x5:0.05",
                "cannot place the whole board"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

TEST_F(SynthThermalFrames, MissingOrUnwritableOutDirIsAUsageError) {
  RunResult r = Synth("--kind=thermal_frames");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir is required"));
  std::ofstream(folder_ / "a_file") << "x";
  r = Synth(
      "--kind=thermal_frames --num_views=1 --supersampling=1 "
      "--out_dir='" +
      (folder_ / "a_file" / "out").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir"));
}

TEST_F(SynthThermalFrames, HelpListsTheNewFlagsWithDefaults) {
  const RunResult r = Synth("--help");
  EXPECT_EQ(r.status, 0);
  // gflags prints 0.0005 and 0.8 with 17 digits ("[0.80000000000000004]").
  for (const char* flag : {"--depth_noise_m (double) [0.0005",
                           "--depth_holes_at_corners (int32) [1]",
                           "--depth_hole_fraction (double) [0.02]",
                           "--depth_background_m (double) [0.8",
                           "--thermal_blur_px (double) [1]",
                           "thermal_frames"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
}

}  // namespace
}  // namespace calib
