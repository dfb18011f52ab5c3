// End-to-end tests of calib_thermal: the binary is run as a user would run it
// on RGB + depth + thermal triplets rendered by calib_synth
// --kind=thermal_frames (known thermal intrinsics and thermal_from_rgb), on
// the lab's real example when /work/shared/data/cali_thermal is present, and
// on bad input. Exit status, messages and the written files (camera_model.txt,
// thermal.yaml, thermal_to_rgb.png, combined.png, report.json, report.html)
// are checked; estimates are compared with the truth within a multiple of the
// sigmas the app reports.
//
// Two synthetic sets (6 frames each, 3-9 s to render each) and one calibration
// of the first are made once for the whole binary (Shared()).
#include "core/io/camera_yaml.h"
#include "core/io/lab_text.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <ostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ReadAll;
using calib::testing::RunApp;
using calib::testing::RunResult;
using calib::testing::WriteAll;
using ::testing::HasSubstr;

// Estimates must be within this many of the app's reported 1-sigma of the
// truth: a wrong convention (pose direction, corner order, pixel centre) is
// many sigmas off, while an honest fit is within 4 sigma with probability
// 0.99994 per parameter.
constexpr double kSigmas = 4.0;

constexpr char kBoard[] = "--board=chessboard:6x5:0.0205";
constexpr int kCorners = 30;  // 6 x 5 inner corners

RunResult RunThermal(std::vector<std::string> args,
                     const std::string& working_dir = "") {
  args.insert(args.begin(), CALIB_THERMAL_BIN);
  return RunApp(args, working_dir);
}

RunResult RunSynth(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_SYNTH_BIN);
  return RunApp(args);
}

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

// --frames=DIR/rgb_000k.png,DIR/depth_000k.png,DIR/thermal_000k.png.
std::string FramesFlag(const fs::path& dir, int k) {
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), "_%04d.png", k);
  return "--frames=" + (dir / ("rgb" + std::string(suffix))).string() + "," +
         (dir / ("depth" + std::string(suffix))).string() + "," +
         (dir / ("thermal" + std::string(suffix))).string();
}

// True when `folder` holds no file (or does not exist).
bool NoFilesIn(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

LabIntrinsics ReadIntrinsics(const fs::path& path) {
  LabIntrinsics intrinsics;
  std::string error;
  EXPECT_TRUE(
      ParseLabIntrinsics(ReadAll(path), path.string(), &intrinsics, &error))
      << error;
  return intrinsics;
}

// The values report.json has for a camera model, by the names of its
// "values": fx, fy, cx, cy, k1..k3, p1, p2 (px / none), rx, ry, rz (rotation
// vector of thermal_from_rgb, deg), tx, ty, tz (mm).
std::map<std::string, double> ModelValues(const LabCameraModel& model) {
  std::map<std::string, double> v;
  const char* intrinsic_names[] = {"fx", "fy", "cx", "cy"};
  const char* distortion_names[] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 4; ++i) v[intrinsic_names[i]] = model.intrinsic[i];
  for (int i = 0; i < 5; ++i) v[distortion_names[i]] = model.distortion[i];
  const Eigen::AngleAxisd angle_axis(model.thermal_from_rgb.rotation);
  const Eigen::Vector3d rotation_deg =
      angle_axis.axis() * angle_axis.angle() * 180.0 / M_PI;
  const Eigen::Vector3d translation_mm =
      model.thermal_from_rgb.translation * 1e3;
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    v[std::string("r") + axes[a]] = rotation_deg[a];
    v[std::string("t") + axes[a]] = translation_mm[a];
  }
  return v;
}

const std::vector<std::string> kPoseNames = {
    "rx", "ry", "rz", "tx", "ty", "tz"};
const std::vector<std::string> kIntrinsicsChecked = {
    "fx", "fy", "cx", "cy", "k1"};

// What one calibration run wrote.
struct Fit {
  bool ok = false;
  nlohmann::json report;
  LabCameraModel model;  // camera_model.txt
  // report.json "values" by name.
  std::map<std::string, double> refined, sigma, truth;
  double Metric(const std::string& name) const {
    for (const auto& metric : report["metrics"]) {
      if (metric["name"] == name && metric["value"].is_number())
        return metric["value"].get<double>();
    }
    ADD_FAILURE() << "report.json has no metric " << name;
    return NAN;
  }
  bool NotesContain(const std::string& text) const {
    for (const auto& note : report["notes"]) {
      if (note.get<std::string>().find(text) != std::string::npos) return true;
    }
    return false;
  }
};

Fit ReadFit(const fs::path& out_dir) {
  Fit fit;
  std::string error;
  if (!ParseLabCameraModel(ReadAll(out_dir / "camera_model.txt"),
                           (out_dir / "camera_model.txt").string(),
                           &fit.model,
                           &error)) {
    ADD_FAILURE() << error;
    return fit;
  }
  try {
    fit.report = nlohmann::json::parse(ReadAll(out_dir / "report.json"));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "report.json: " << e.what();
    return fit;
  }
  for (const char* key : {"values", "metrics", "tables", "warnings", "notes"}) {
    if (!fit.report.contains(key)) {
      ADD_FAILURE() << "report.json has no '" << key << "'";
      return fit;
    }
  }
  for (const auto& value : fit.report["values"]) {
    const std::string name = value["name"].get<std::string>();
    if (value["refined"].is_number())
      fit.refined[name] = value["refined"].get<double>();
    if (value["refined_sigma"].is_number())
      fit.sigma[name] = value["refined_sigma"].get<double>();
    if (value["truth"].is_number())
      fit.truth[name] = value["truth"].get<double>();
  }
  fit.ok = true;
  return fit;
}

// camera_model.txt holds the values report.json calls refined (to the
// precision of the text formats).
void ExpectModelMatchesReport(const Fit& fit) {
  const std::map<std::string, double> model = ModelValues(fit.model);
  for (const auto& [name, value] : model) {
    SCOPED_TRACE(name);
    ASSERT_EQ(fit.refined.count(name), 1u);
    EXPECT_NEAR(value, fit.refined.at(name), 1e-6 * (1.0 + std::abs(value)));
  }
}

// Each of `names` of camera_model.txt within kSigmas reported sigmas (each
// sigma > 0) of `truth`.
void ExpectWithinSigmas(const Fit& fit,
                        const LabCameraModel& truth_model,
                        const std::vector<std::string>& names) {
  const std::map<std::string, double> estimate = ModelValues(fit.model);
  const std::map<std::string, double> truth = ModelValues(truth_model);
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    ASSERT_EQ(fit.sigma.count(name), 1u) << "no refined_sigma";
    const double sigma = fit.sigma.at(name);
    EXPECT_GT(sigma, 0.0);
    EXPECT_LT(std::abs(estimate.at(name) - truth.at(name)), kSigmas * sigma)
        << "estimate " << estimate.at(name) << " truth " << truth.at(name)
        << " sigma " << sigma;
  }
}

// corners_in_holes of every frame of calib_synth's ground_truth.yaml, summed.
int CornersInHoles(const fs::path& ground_truth) {
  const YAML::Node root = YAML::LoadFile(ground_truth.string());
  int n = 0;
  for (const auto& frame : root["frames"]) {
    n += static_cast<int>(frame["corners_in_holes"].size());
  }
  return n;
}

// ---- Data shared by the whole binary ---------------------------------------

struct SharedData {
  fs::path root;
  fs::path frames;  // root/frames: calib_synth --kind=thermal_frames, 6 frames
  fs::path holes;   // root/holes: 6 frames, 3 corner holes each, no blobs
  fs::path out;     // root/out: calib_thermal --frames_list=frames/frames.txt
  RunResult synth, synth_holes, run;
  LabCameraModel truth;  // frames/camera_model_truth.txt (also of holes/)
  std::string error;     // why the data could not be made; empty = fine
  ~SharedData() {
    std::error_code ec;
    if (!root.empty()) fs::remove_all(root, ec);
  }
};

const SharedData& Shared() {
  static const std::unique_ptr<SharedData> data = [] {
    auto d = std::make_unique<SharedData>();
    std::string pattern =
        (fs::temp_directory_path() / "calib_thermal_test_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      d->error = "mkdtemp failed";
      return d;
    }
    d->root = pattern;
    d->frames = d->root / "frames";
    d->holes = d->root / "holes";
    d->out = d->root / "out";
    d->synth = RunSynth({"--kind=thermal_frames",
                         "--num_views=6",
                         "--seed=7",
                         Flag("out_dir", d->frames)});
    if (d->synth.status != 0) {
      d->error = "calib_synth failed: " + d->synth.err;
      return d;
    }
    d->synth_holes = RunSynth({"--kind=thermal_frames",
                               "--num_views=6",
                               "--seed=8",
                               "--depth_holes_at_corners=3",
                               "--depth_hole_fraction=0",
                               Flag("out_dir", d->holes)});
    if (d->synth_holes.status != 0) {
      d->error = "calib_synth (holes) failed: " + d->synth_holes.err;
      return d;
    }
    std::string error;
    if (!ParseLabCameraModel(ReadAll(d->frames / "camera_model_truth.txt"),
                             "camera_model_truth.txt",
                             &d->truth,
                             &error)) {
      d->error = error;
      return d;
    }
    d->run =
        RunThermal({Flag("rgb_intrinsics", d->frames / "rgb_intrinsic.txt"),
                    Flag("frames_list", d->frames / "frames.txt"),
                    kBoard,
                    Flag("ground_truth", d->frames / "camera_model_truth.txt"),
                    Flag("out_dir", d->out)});
    if (d->run.status != 0) {
      d->error = "calib_thermal --frames_list failed (" +
                 std::to_string(d->run.status) + "): " + d->run.err;
    }
    return d;
  }();
  return *data;
}

// A fixture whose suite makes the shared data first (SetUpTestSuite), and a
// fresh temporary folder per test.
class CalibThermal : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() { Shared(); }
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    ASSERT_EQ(Shared().error, "");
  }
  const SharedData& shared() const { return Shared(); }
};

// ---- 1. Several synthetic frames -------------------------------------------

TEST_F(CalibThermal, FramesWithoutGuessRecoverTheTruthAndWriteEveryFile) {
  const RunResult& r = shared().run;
  const fs::path out = shared().out;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  ExpectModelMatchesReport(fit);
  ExpectWithinSigmas(fit, shared().truth, kIntrinsicsChecked);
  ExpectWithinSigmas(fit, shared().truth, kPoseNames);
  // The sigmas are those of a well-constrained fit (6 frames of 30 corners
  // at ~0.1 px): "within 4 sigma" means something.
  EXPECT_LT(fit.sigma.at("fx"), 5.0);
  EXPECT_LT(fit.sigma.at("tx"), 2.0);
  EXPECT_LT(fit.sigma.at("rx"), 0.2);
  EXPECT_DOUBLE_EQ(
      fit.Metric("corners_used") + fit.Metric("corners_without_depth"),
      6.0 * kCorners);
  EXPECT_LT(fit.Metric("rms_px"), 0.5);
  EXPECT_LT(fit.Metric("rotation_angle_deg"), 20.0);
  EXPECT_TRUE(fit.NotesContain("thermal intrinsics refined from 6 frames"));
  // --ground_truth was read as written.
  const std::map<std::string, double> truth = ModelValues(shared().truth);
  for (const auto& [name, value] : truth) {
    SCOPED_TRACE(name);
    ASSERT_EQ(fit.truth.count(name), 1u);
    EXPECT_NEAR(fit.truth.at(name), value, 1e-9 * (1.0 + std::abs(value)));
  }

  // thermal.yaml: the thermal camera as a ROS camera_info, the same numbers.
  CameraInfo info;
  std::string error;
  ASSERT_TRUE(CameraInfoFromRosYaml(ReadAll(out / "thermal.yaml"),
                                    (out / "thermal.yaml").string(),
                                    &info,
                                    &error))
      << error;
  EXPECT_EQ(info.image_width, 640);
  EXPECT_EQ(info.image_height, 512);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_NEAR(info.camera_matrix(0, 0), fit.model.intrinsic[0], 1e-9);
  EXPECT_NEAR(info.camera_matrix(1, 1), fit.model.intrinsic[1], 1e-9);
  EXPECT_NEAR(info.camera_matrix(0, 2), fit.model.intrinsic[2], 1e-9);
  EXPECT_NEAR(info.camera_matrix(1, 2), fit.model.intrinsic[3], 1e-9);
  ASSERT_EQ(info.distortion_coefficients.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(
        info.distortion_coefficients[i], fit.model.distortion[i], 1e-12);
  }

  // The warp and the overlay are in the RGB pixel grid.
  const cv::Mat warped =
      cv::imread((out / "thermal_to_rgb.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(warped.empty());
  EXPECT_EQ(warped.size(), cv::Size(640, 480));
  EXPECT_GT(cv::countNonZero(warped.reshape(1)), 0);
  const cv::Mat combined =
      cv::imread((out / "combined.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(combined.empty());
  EXPECT_EQ(combined.size(), cv::Size(640, 480));
  EXPECT_EQ(combined.channels(), 3);
  const std::string html = ReadAll(out / "report.html");
  EXPECT_THAT(html, HasSubstr("thermal_from_rgb"));
  for (const auto& image : fit.report["images"]) {
    const fs::path path = out / image["path"].get<std::string>();
    EXPECT_FALSE(cv::imread(path.string()).empty()) << path;
  }

  // The terminal: the 4x4, the corner order, the RMS.
  EXPECT_THAT(r.out, HasSubstr("thermal_from_rgb (p_in_thermal"));
  EXPECT_THAT(r.out,
              HasSubstr("[ 0.00000000,  0.00000000,  0.00000000,  "
                        "1.00000000]]"));
  EXPECT_THAT(r.out, HasSubstr("corner order"));
  EXPECT_THAT(r.out, HasSubstr("thermal RMS"));
  EXPECT_THAT(r.out, HasSubstr("against the ground truth"));
}

TEST_F(CalibThermal, FramesWithGuessRecoverTheTruth) {
  const fs::path out = folder_ / "out";
  const RunResult r = RunThermal(
      {Flag("rgb_intrinsics", shared().frames / "rgb_intrinsic.txt"),
       Flag("thermal_intrinsics", shared().frames / "thermal_intrinsic.txt"),
       Flag("frames_list", shared().frames / "frames.txt"),
       kBoard,
       Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  ExpectModelMatchesReport(fit);
  ExpectWithinSigmas(fit, shared().truth, kIntrinsicsChecked);
  ExpectWithinSigmas(fit, shared().truth, kPoseNames);
  EXPECT_TRUE(fit.NotesContain("thermal intrinsics refined from 6 frames"));
}

TEST_F(CalibThermal, RepeatedFramesFlagsEqualTheFramesList) {
  const fs::path out = folder_ / "out";
  std::vector<std::string> args = {
      Flag("rgb_intrinsics", shared().frames / "rgb_intrinsic.txt"),
      kBoard,
      Flag("out_dir", out)};
  for (int k = 0; k < 6; ++k) args.push_back(FramesFlag(shared().frames, k));
  const RunResult r = RunThermal(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadAll(out / "camera_model.txt"),
            ReadAll(shared().out / "camera_model.txt"));
  EXPECT_EQ(ReadAll(out / "thermal.yaml"),
            ReadAll(shared().out / "thermal.yaml"));
}

// The depth of two frames replaced by a flat wall at the board's distance (the
// wrong depth topic): their squares keep about the board's size, so only the
// comparison with the RGB-only board pose finds them. They are left out with
// the numbers; the four others still calibrate. With every depth a wall,
// nothing is left: exit 1.
TEST_F(CalibThermal, DepthOfAWallInsteadOfTheBoardIsFoundAndLeftOut) {
  const fs::path dir = folder_ / "walls";
  fs::create_directories(dir);
  for (const fs::directory_entry& entry :
       fs::directory_iterator(shared().frames)) {
    fs::copy_file(entry.path(), dir / entry.path().filename());
  }
  const auto make_wall = [&](int k) {
    char name[32];
    std::snprintf(name, sizeof(name), "depth_%04d.png", k);
    cv::Mat depth = cv::imread((dir / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.type(), CV_16UC1);
    // The board is nearer than the 0.8 m background: its median depth.
    std::vector<uint16_t> board;
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const uint16_t z = depth.at<uint16_t>(v, u);
        if (z > 0 && z < 780) board.push_back(z);
      }
    }
    ASSERT_FALSE(board.empty());
    std::nth_element(
        board.begin(), board.begin() + board.size() / 2, board.end());
    depth.setTo(board[board.size() / 2]);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), depth));
  };
  const auto run = [&](const fs::path& out) {
    std::vector<std::string> args = {
        Flag("rgb_intrinsics", dir / "rgb_intrinsic.txt"),
        kBoard,
        Flag("out_dir", out)};
    for (int k = 0; k < 6; ++k) args.push_back(FramesFlag(dir, k));
    return RunThermal(args);
  };
  make_wall(1);
  make_wall(4);
  const RunResult two = run(folder_ / "out_two");
  ASSERT_EQ(two.status, 0) << two.err;
  for (const char* frame :
       {"frame 1 (rgb_0001.png)", "frame 4 (rgb_0004.png)"}) {
    EXPECT_THAT(two.err,
                HasSubstr(std::string("skipped ") + frame +
                          ": the depth does not show the board the "
                          "RGB image shows: the lifted board is "));
  }
  EXPECT_THAT(two.err, Not(HasSubstr("frame 0 (rgb_0000.png): the depth")));
  EXPECT_THAT(two.err,
              HasSubstr("frame 0 (rgb_0000.png): depth agrees with "
                        "the RGB pose to "));
  for (int k : {0, 2, 3, 5}) make_wall(k);
  const RunResult all = run(folder_ / "out_all");
  EXPECT_EQ(all.status, 1) << all.err;
  EXPECT_THAT(all.err, HasSubstr("no usable frame: 6 given, 6 skipped"));
  EXPECT_TRUE(NoFilesIn(folder_ / "out_all"));
}

// ---- 2. One frame with the guess -------------------------------------------

TEST_F(CalibThermal, OneFrameHoldsTheGuessAndRecoversThePose) {
  const fs::path out = folder_ / "out";
  const RunResult r = RunThermal(
      {Flag("rgb_intrinsics", shared().frames / "rgb_intrinsic.txt"),
       Flag("thermal_intrinsics", shared().frames / "thermal_intrinsic.txt"),
       FramesFlag(shared().frames, 2),
       kBoard,
       Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const char kHeld[] = "thermal intrinsics held at the guess: one frame";
  EXPECT_THAT(r.out, HasSubstr(kHeld));
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  EXPECT_TRUE(fit.NotesContain(kHeld));
  ExpectModelMatchesReport(fit);
  ExpectWithinSigmas(fit, shared().truth, kPoseNames);
  // Held: exactly the guess, and no sigma reported for it.
  const LabIntrinsics guess =
      ReadIntrinsics(shared().frames / "thermal_intrinsic.txt");
  ASSERT_TRUE(guess.distortion.has_value());
  EXPECT_EQ(fit.model.intrinsic, guess.intrinsic);
  EXPECT_EQ(fit.model.distortion, *guess.distortion);
  EXPECT_EQ(fit.sigma.count("fx"), 0u);
}

// ---- 3. Window lifting and depth holes at corners --------------------------

TEST_F(CalibThermal, WindowLiftDropsCornersInHolesLargerThanTheWindow) {
  const fs::path holes = shared().holes;
  const int in_holes = CornersInHoles(holes / "ground_truth.yaml");
  // 3 distinct corners per frame (no random blobs).
  ASSERT_EQ(in_holes, 18);
  auto run = [&](const std::string& name,
                 const std::vector<std::string>& extra) {
    std::vector<std::string> args = {
        Flag("rgb_intrinsics", holes / "rgb_intrinsic.txt"),
        Flag("frames_list", holes / "frames.txt"),
        kBoard,
        Flag("out_dir", folder_ / name)};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunThermal(args);
  };

  // The holes' radius (0.3 squares, 9-13 px) is larger than a 7 px window's
  // half side: those corners have no depth and are dropped.
  const RunResult window = run("window", {"--lift=window", "--kernel_size=7"});
  ASSERT_EQ(window.status, 0) << window.err;
  EXPECT_THAT(window.err, HasSubstr("lifted 27 of 30 corners (window"));
  EXPECT_THAT(
      window.out,
      HasSubstr(std::to_string(in_holes) + " corner(s) dropped without depth"));
  const Fit window_fit = ReadFit(folder_ / "window");
  ASSERT_TRUE(window_fit.ok);
  EXPECT_EQ(window_fit.Metric("corners_without_depth"), in_holes);
  EXPECT_EQ(window_fit.Metric("corners_used"), 6 * kCorners - in_holes);
  ExpectWithinSigmas(window_fit, shared().truth, kIntrinsicsChecked);
  ExpectWithinSigmas(window_fit, shared().truth, kPoseNames);

  // A 51 px window reaches the depth around every hole: nothing dropped.
  const RunResult wide = run("wide", {"--lift=window", "--kernel_size=51"});
  ASSERT_EQ(wide.status, 0) << wide.err;
  EXPECT_THAT(wide.err, HasSubstr("3 filled from the window"));
  EXPECT_THAT(wide.out, HasSubstr("0 corner(s) dropped without depth"));
  const Fit wide_fit = ReadFit(folder_ / "wide");
  ASSERT_TRUE(wide_fit.ok);
  EXPECT_EQ(wide_fit.Metric("corners_without_depth"), 0);

  // The plane intersects every corner's ray: nothing dropped either.
  const RunResult plane = run("plane", {});
  ASSERT_EQ(plane.status, 0) << plane.err;
  EXPECT_THAT(plane.err, HasSubstr("lifted 30 of 30 corners (plane"));
  const Fit plane_fit = ReadFit(folder_ / "plane");
  ASSERT_TRUE(plane_fit.ok);
  EXPECT_EQ(plane_fit.Metric("corners_without_depth"), 0);
  ExpectWithinSigmas(plane_fit, shared().truth, kIntrinsicsChecked);
  ExpectWithinSigmas(plane_fit, shared().truth, kPoseNames);
}

// ---- 4. The lab's real example ---------------------------------------------

TEST(CalibThermalRealData, LabExample) {
  const fs::path data =
      fs::path(CALIB_SOURCE_DIR "/../shared/data/cali_thermal") /
      "example_input";
  if (!fs::exists(data / "thermal0000.jpg")) {
    GTEST_SKIP() << data << " is absent (the lab's example, not part of the "
                 << "repository): real-data test skipped";
  }
  std::string pattern =
      (fs::temp_directory_path() / "calib_thermal_real_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path out = fs::path(pattern) / "out";
  // Relative paths, run from the example's folder, as the lab does.
  const RunResult r =
      RunThermal({"--rgb_intrinsics=rgb_intrinsic.txt",
                  "--thermal_intrinsics=thermal_intrinsic.txt",
                  "--frames=rgb0000.jpg,depth0000.png,thermal0000.jpg",
                  kBoard,
                  Flag("out_dir", out)},
                 data.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = ReadAll(out / "camera_model.txt");
  const Fit fit = ReadFit(out);
  fs::remove_all(pattern);
  ASSERT_TRUE(fit.ok);
  // Found in both images, the whole grid.
  EXPECT_THAT(r.err, HasSubstr("rgb0000.jpg: 30 corners ("));
  EXPECT_THAT(r.err, HasSubstr("thermal0000.jpg: 30 corners ("));
  EXPECT_EQ(fit.Metric("corners_used") + fit.Metric("corners_without_depth"),
            kCorners);
  const double rms_px = fit.Metric("rms_px");
  const double angle_deg = fit.Metric("rotation_angle_deg");
  EXPECT_LT(rms_px, 1.0);
  EXPECT_LT(angle_deg, 20.0);  // a reversed corner order gives ~178
  const Eigen::Vector3d& origin = fit.model.thermal_from_rgb.translation;
  std::cout << "real example: thermal RMS " << rms_px << " px, rotation "
            << angle_deg << " deg, origin [" << origin.x() << ", " << origin.y()
            << ", " << origin.z() << "] m, " << fit.Metric("corners_used")
            << " corners used\n";

  // Exactly the lab's layout, and a round trip through the reader.
  const std::string number = R"(-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?)";
  auto list = [&](int n) {
    std::string s = "\\[" + number;
    for (int i = 1; i < n; ++i) s += ", " + number;
    return s + "\\]\n";
  };
  const std::regex layout("intrinsic: " + list(4) + "distortion: " + list(5) +
                          "quaternion: " + list(4) + "origin: " + list(3));
  EXPECT_TRUE(std::regex_match(text, layout)) << text;
  EXPECT_EQ(LabCameraModelToText(fit.model), text);
  // One frame: the intrinsics are the guess.
  const LabIntrinsics guess = ReadIntrinsics(data / "thermal_intrinsic.txt");
  ASSERT_TRUE(guess.distortion.has_value());
  EXPECT_EQ(fit.model.intrinsic, guess.intrinsic);
  EXPECT_EQ(fit.model.distortion, *guess.distortion);
  std::istringstream lines(text);
  std::string first_line;
  std::getline(lines, first_line);
  EXPECT_EQ(first_line,
            "intrinsic: [767.94273, 767.06879, 317.24475, 231.64493]");
}

// ---- 5. Bad input ----------------------------------------------------------

enum class Prepare {
  kNothing,
  kDepth8Bit,         // {dir}/depth8.png: depth_0000.png as 8 bits
  kZeroDepth,         // {dir}/zero_depth.png: 640x480 16-bit, all 0
  kGreyThermal,       // {dir}/grey_thermal.png: 640x512, flat 128
  kOtherSizeOst,      // {dir}/ost.yaml: the RGB camera at 1280x720
  kOtherSizeThermal,  // {dir}/thermal.yaml: the thermal camera at 320x256
  kSmallDepth,        // {dir}/small_depth.png: depth_0000.png at 320x240
  kPrincipalOutside,  // {dir}/rgb_intrinsic.txt: cx = 900 in a 640 image
  kTextPng,           // {dir}/not_an_image.png: text
  kBadList            // {dir}/frames.txt: a 2-path third line
};

struct BadCase {
  const char* name;
  Prepare prepare;
  // "{dir}" is the test's input folder, "{synth}" the shared frames.
  std::vector<std::string> args;
  int status;
  std::vector<std::string> messages;  // each expected in stderr
};

// The case's name in gtest's messages (instead of its bytes).
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class CalibThermalBadInput : public CalibThermal,
                             public ::testing::WithParamInterface<BadCase> {};

std::string Substitute(std::string text,
                       const fs::path& dir,
                       const fs::path& synth) {
  for (const auto& [key, value] :
       {std::make_pair(std::string("{dir}"), dir.string()),
        std::make_pair(std::string("{synth}"), synth.string())}) {
    for (size_t pos = text.find(key); pos != std::string::npos;
         pos = text.find(key)) {
      text.replace(pos, key.size(), value);
    }
  }
  return text;
}

TEST_P(CalibThermalBadInput, ExitStatusMessageAndNoOutput) {
  const BadCase& c = GetParam();
  const fs::path dir = folder_ / "in";
  const fs::path synth = shared().frames;
  fs::create_directories(dir);
  switch (c.prepare) {
    case Prepare::kNothing:
      break;
    case Prepare::kDepth8Bit: {
      const cv::Mat depth =
          cv::imread((synth / "depth_0000.png").string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(depth.type(), CV_16UC1);
      cv::Mat depth8;
      depth.convertTo(depth8, CV_8U, 255.0 / 1000.0);
      ASSERT_TRUE(cv::imwrite((dir / "depth8.png").string(), depth8));
      break;
    }
    case Prepare::kZeroDepth:
      ASSERT_TRUE(cv::imwrite((dir / "zero_depth.png").string(),
                              cv::Mat(480, 640, CV_16UC1, cv::Scalar(0))));
      break;
    case Prepare::kGreyThermal:
      ASSERT_TRUE(cv::imwrite((dir / "grey_thermal.png").string(),
                              cv::Mat(512, 640, CV_8UC1, cv::Scalar(128))));
      break;
    case Prepare::kOtherSizeOst: {
      const LabIntrinsics rgb = ReadIntrinsics(synth / "rgb_intrinsic.txt");
      CameraInfo info;
      info.camera_name = "rgb";
      info.image_width = 1280;
      info.image_height = 720;
      info.distortion_model = "plumb_bob";
      info.camera_matrix << 2 * rgb.intrinsic[0], 0, 2 * rgb.intrinsic[2], 0,
          2 * rgb.intrinsic[1], 1.5 * rgb.intrinsic[3], 0, 0, 1;
      info.distortion_coefficients = {0, 0, 0, 0, 0};
      info.rectification_matrix = Eigen::Matrix3d::Identity();
      info.projection_matrix.setZero();
      info.projection_matrix.leftCols<3>() = info.camera_matrix;
      WriteAll(dir / "ost.yaml", CameraInfoToRosYaml(info));
      break;
    }
    case Prepare::kOtherSizeThermal: {
      const LabIntrinsics thermal =
          ReadIntrinsics(synth / "thermal_intrinsic.txt");
      ASSERT_TRUE(thermal.distortion.has_value());
      CameraInfo info;
      info.camera_name = "thermal";
      info.image_width = 320;
      info.image_height = 256;
      info.distortion_model = "plumb_bob";
      info.camera_matrix << thermal.intrinsic[0] / 2, 0,
          thermal.intrinsic[2] / 2, 0, thermal.intrinsic[1] / 2,
          thermal.intrinsic[3] / 2, 0, 0, 1;
      info.distortion_coefficients.assign(thermal.distortion->begin(),
                                          thermal.distortion->end());
      info.projection_matrix.setZero();
      info.projection_matrix.leftCols<3>() = info.camera_matrix;
      WriteAll(dir / "thermal.yaml", CameraInfoToRosYaml(info));
      break;
    }
    case Prepare::kSmallDepth: {
      const cv::Mat depth =
          cv::imread((synth / "depth_0000.png").string(), cv::IMREAD_UNCHANGED);
      cv::Mat small;
      cv::resize(depth, small, cv::Size(320, 240), 0, 0, cv::INTER_NEAREST);
      ASSERT_EQ(small.type(), CV_16UC1);
      ASSERT_TRUE(cv::imwrite((dir / "small_depth.png").string(), small));
      break;
    }
    case Prepare::kPrincipalOutside:
      WriteAll(dir / "rgb_intrinsic.txt",
               "rgb_intrinsic: [612.71576, 612.72723, 900.0, 238.39876]\n");
      break;
    case Prepare::kTextPng:
      WriteAll(dir / "not_an_image.png", "this is text, not a PNG\n");
      break;
    case Prepare::kBadList:
      WriteAll(dir / "frames.txt",
               Substitute("# rgb,depth,thermal\n"
                          "{synth}/rgb_0000.png,{synth}/depth_0000.png,"
                          "{synth}/thermal_0000.png\n"
                          "{synth}/rgb_0001.png,{synth}/depth_0001.png\n",
                          dir,
                          synth));
      break;
  }
  std::vector<std::string> args;
  for (const std::string& arg : c.args) {
    args.push_back(Substitute(arg, dir, synth));
  }
  const fs::path out = folder_ / "out";
  args.push_back(Flag("out_dir", out));
  const RunResult r = RunThermal(args);
  EXPECT_EQ(r.status, c.status) << r.err;
  for (const std::string& message : c.messages) {
    EXPECT_THAT(r.err, HasSubstr(Substitute(message, dir, synth)));
  }
  EXPECT_FALSE(fs::exists(out / "camera_model.txt"));
  EXPECT_TRUE(NoFilesIn(out)) << "output written on failure";
}

const char kRgb[] = "--rgb_intrinsics={synth}/rgb_intrinsic.txt";
const char kGuess[] = "--thermal_intrinsics={synth}/thermal_intrinsic.txt";
const char kFrame0[] =
    "--frames={synth}/rgb_0000.png,{synth}/depth_0000.png,"
    "{synth}/thermal_0000.png";

INSTANTIATE_TEST_SUITE_P(
    Cases,
    CalibThermalBadInput,
    ::testing::Values(
        BadCase{"depth_8_bit",
                Prepare::kDepth8Bit,
                {kRgb,
                 kGuess,
                 "--frames={synth}/rgb_0000.png,{dir}/depth8.png,"
                 "{synth}/thermal_0000.png",
                 kBoard},
                1,
                {"{dir}/depth8.png", "16-bit"}},
        BadCase{"depth_all_zero",
                Prepare::kZeroDepth,
                {kRgb,
                 kGuess,
                 "--frames={synth}/rgb_0000.png,{dir}/zero_depth.png,"
                 "{synth}/thermal_0000.png",
                 kBoard},
                1,
                {"{dir}/zero_depth.png", "no usable frame"}},
        BadCase{"thermal_without_board",
                Prepare::kGreyThermal,
                {kRgb,
                 kGuess,
                 "--frames={synth}/rgb_0000.png,{synth}/depth_0000.png,"
                 "{dir}/grey_thermal.png",
                 kBoard},
                1,
                {"{dir}/grey_thermal.png",
                 "no board in the thermal image",
                 "no usable frame"}},
        BadCase{"rgb_intrinsics_for_another_size",
                Prepare::kOtherSizeOst,
                {"--rgb_intrinsics={dir}/ost.yaml", kGuess, kFrame0, kBoard},
                1,
                {"--rgb_intrinsics: {dir}/ost.yaml is for 1280x720 images",
                 "640x480"}},
        BadCase{
            "thermal_intrinsics_for_another_size",
            Prepare::kOtherSizeThermal,
            {kRgb, "--thermal_intrinsics={dir}/thermal.yaml", kFrame0, kBoard},
            1,
            {"--thermal_intrinsics: {dir}/thermal.yaml is for 320x256 "
             "images",
             "640x512"}},
        BadCase{
            "depth_of_another_size",
            Prepare::kSmallDepth,
            {kRgb,
             kGuess,
             "--frames={synth}/rgb_0000.png,{dir}/small_depth.png,"
             "{synth}/thermal_0000.png",
             kBoard},
            1,
            {"{dir}/small_depth.png: the depth image is 320x240", "640x480"}},
        BadCase{"principal_point_outside",
                Prepare::kPrincipalOutside,
                {"--rgb_intrinsics={dir}/rgb_intrinsic.txt",
                 kGuess,
                 kFrame0,
                 kBoard},
                1,
                {"--rgb_intrinsics: {dir}/rgb_intrinsic.txt",
                 "principal point (900.0, 238.4) is outside"}},
        BadCase{"unreadable_thermal_image",
                Prepare::kTextPng,
                {kRgb,
                 kGuess,
                 "--frames={synth}/rgb_0000.png,{synth}/depth_0000.png,"
                 "{dir}/not_an_image.png",
                 kBoard},
                1,
                {"{dir}/not_an_image.png: cannot read the thermal image"}},
        BadCase{"missing_depth_file",
                Prepare::kNothing,
                {kRgb,
                 kGuess,
                 "--frames={synth}/rgb_0000.png,{dir}/missing.png,"
                 "{synth}/thermal_0000.png",
                 kBoard},
                2,
                {"--frames: '{dir}/missing.png' does not exist"}},
        BadCase{"missing_rgb_intrinsics",
                Prepare::kNothing,
                {"--rgb_intrinsics={dir}/none.txt", kGuess, kFrame0, kBoard},
                2,
                {"--rgb_intrinsics: '{dir}/none.txt' does not exist"}},
        BadCase{"frames_with_two_paths",
                Prepare::kNothing,
                {kRgb,
                 "--frames={synth}/rgb_0000.png,{synth}/depth_0000.png",
                 kBoard},
                2,
                {"--frames:"}},
        BadCase{"unknown_lift",
                Prepare::kNothing,
                {kRgb, kFrame0, kBoard, "--lift=median"},
                2,
                {"--lift must be plane or window, got 'median'"}},
        BadCase{"unknown_polarity",
                Prepare::kNothing,
                {kRgb, kFrame0, kBoard, "--thermal_polarity=hot"},
                2,
                {"--thermal_polarity must be", "'hot'"}},
        BadCase{"charuco_board",
                Prepare::kNothing,
                {kRgb, kFrame0, "--board=charuco:5x7:0.04:0.03:DICT_4X4_50"},
                2,
                {"--board: calib_thermal needs a chessboard"}},
        BadCase{"frames_and_frames_list",
                Prepare::kNothing,
                {kRgb, kFrame0, "--frames_list={synth}/frames.txt", kBoard},
                2,
                {"--frames", "--frames_list", "not both"}},
        BadCase{"frames_list_bad_line",
                Prepare::kBadList,
                {kRgb, "--frames_list={dir}/frames.txt", kBoard},
                1,
                {"--frames_list: {dir}/frames.txt:3:"}},
        BadCase{"board_of_the_wrong_size",
                Prepare::kNothing,
                {kRgb, kGuess, kFrame0, "--board=chessboard:5x4:0.0205"},
                1,
                {"no board in the RGB image", "no usable frame"}},
        // A wrong depth scale lifts a board 1000x too large: refused, not a
        // thermal_from_rgb 1000x too long.
        BadCase{"wrong_depth_scale",
                Prepare::kNothing,
                {kRgb, kGuess, kFrame0, kBoard, "--depth_scale=1"},
                1,
                {"mm squares, --board says 20.50 mm", "--depth_scale"}},
        BadCase{"unknown_fixed_parameter",
                Prepare::kNothing,
                {kRgb, kFrame0, kBoard, "--fix=K3"},
                2,
                {"--fix: unknown thermal parameter 'K3'"}},
        BadCase{"negative_depth_sigma",
                Prepare::kNothing,
                {kRgb, kFrame0, kBoard, "--depth_sigma_m=-1"},
                2,
                {"--depth_sigma_m must be >= 0"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace calib
