// calib_thermal --bag end to end (issue 15, item 3): a bag written by
// calib_test_write_bag (librosbag) from calib_synth --kind=thermal_frames
// renders with known truth, the binary run on it as a user would, and the
// result compared with the truth within the sigmas it reports; then the bad
// inputs: exit status, message, nothing written. Built where calib has ROS
// (tests/apps/CMakeLists.txt registers a skip elsewhere).
//
// The bag: 5 rendered triplets at 2 Hz, their RGB (bgr8), depth (16UC1) and
// thermal (mono8 and mono16 alternately) stamps jittered by up to 50 ms, the
// RGB camera_info (an ost.yaml made from rgb_intrinsic.txt) with every
// triplet, a sixth triplet repeating the first one's images (the same board
// pose: not kept twice), a thermal message with no partner, and one thermal
// camera_info with a nominal guess (the truth's focal lengths 3 % long, its
// principal point 5 px off, no distortion), as a driver's factory calibration.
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

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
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

// As tests/apps/calib_thermal_test.cc: within 4 reported sigmas of the truth.
constexpr double kSigmas = 4.0;
constexpr char kBoard[] = "--board=chessboard:6x5:0.0205";
constexpr char kRgbTopic[] = "/camera/color/image_raw";
constexpr char kDepthTopic[] = "/camera/aligned_depth_to_color/image_raw";
constexpr char kThermalTopic[] = "/thermal/image_raw";
constexpr char kInfoTopic[] = "/camera/color/camera_info";
constexpr char kThermalInfoTopic[] = "/thermal/camera_info";
constexpr int kFrames = 5;

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

std::string Png(const char* kind, int k) {
  char name[32];
  std::snprintf(name, sizeof(name), "%s_%04d.png", kind, k);
  return name;
}

// The bag's spec lines (write_bag.cc's format) for the frames in `dir`.
std::string BagSpec(const fs::path& dir) {
  // Offsets (s) from the RGB stamp, up to 50 ms either way.
  const double depth_jitter[] = {0.03, -0.05, 0.01, 0.04, -0.02, 0.05};
  const double thermal_jitter[] = {-0.01, -0.04, 0.02, -0.05, -0.03, 0.05};
  std::ostringstream spec;
  spec.setf(std::ios::fixed);
  spec.precision(3);
  for (int k = 0; k <= kFrames; ++k) {
    const int f = k < kFrames ? k : 0;  // the sixth repeats the first
    const double t = 1000.0 + 0.5 * k;
    spec << "camera_info " << kInfoTopic << " " << t << " color "
         << (dir / "ost.yaml").string() << "\n"
         << "image " << kRgbTopic << " " << t << " color bgr8 "
         << (dir / Png("rgb", f)).string() << "\n"
         << "image " << kDepthTopic << " " << t + depth_jitter[k]
         << " color 16UC1 " << (dir / Png("depth", f)).string() << "\n"
         << "image " << kThermalTopic << " " << t + thermal_jitter[k]
         << " thermal " << (k % 2 ? "mono16 " : "mono8 ")
         << (dir / Png("thermal", f)).string() << "\n";
  }
  // A thermal message 0.7 s from every RGB frame: no partner.
  spec << "image " << kThermalTopic << " 1003.700 thermal mono8 "
       << (dir / Png("thermal", 1)).string() << "\n"
       << "camera_info " << kThermalInfoTopic << " 999.000 thermal "
       << (dir / "thermal_ost.yaml").string() << "\n";
  return spec.str();
}

// An ost.yaml of a rendered camera: rgb_intrinsic.txt (pinhole, 640x480) as
// it is, or thermal_intrinsic.txt (640x512) as the nominal guess above.
std::string OstYaml(const fs::path& dir, bool thermal, std::string* error) {
  const std::string name =
      thermal ? "thermal_intrinsic.txt" : "rgb_intrinsic.txt";
  LabIntrinsics lab;
  if (!ParseLabIntrinsics(ReadAll(dir / name), name, &lab, error)) return "";
  if (thermal) {
    lab.intrinsic[0] *= 1.03;
    lab.intrinsic[1] *= 1.03;
    lab.intrinsic[2] += 4.0;
    lab.intrinsic[3] -= 3.0;
  }
  CameraInfo info;
  info.camera_name = thermal ? "thermal" : "color";
  info.image_width = 640;
  info.image_height = thermal ? 512 : 480;
  info.camera_matrix << lab.intrinsic[0], 0, lab.intrinsic[2], 0,
      lab.intrinsic[1], lab.intrinsic[3], 0, 0, 1;
  info.distortion_coefficients = {0, 0, 0, 0, 0};
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  return CameraInfoToRosYaml(info);
}

// Writes `spec` to dir/name.txt and the bag dir/name.bag; "" or the error.
std::string WriteBag(const fs::path& dir,
                     const std::string& name,
                     const std::string& spec) {
  WriteAll(dir / (name + ".txt"), spec);
  const RunResult r = RunApp({CALIB_TEST_WRITE_BAG_BIN,
                              (dir / (name + ".txt")).string(),
                              (dir / (name + ".bag")).string()});
  return r.status == 0 ? "" : "write_bag failed: " + r.err;
}

struct SharedData {
  fs::path root, frames, bag, out;
  RunResult run;
  LabCameraModel truth;
  std::string error;  // why the data could not be made; empty = fine
  ~SharedData() {
    std::error_code ec;
    if (!root.empty()) fs::remove_all(root, ec);
  }
};

std::vector<std::string> BagFlags(const fs::path& bag) {
  return {Flag("bag", bag),
          std::string("--rgb_topic=") + kRgbTopic,
          std::string("--depth_topic=") + kDepthTopic,
          std::string("--thermal_topic=") + kThermalTopic,
          std::string("--rgb_info_topic=") + kInfoTopic,
          kBoard};
}

RunResult RunThermal(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_THERMAL_BIN);
  return RunApp(args);
}

const SharedData& Shared() {
  static const std::unique_ptr<SharedData> data = [] {
    auto d = std::make_unique<SharedData>();
    std::string pattern =
        (fs::temp_directory_path() / "calib_thermal_bag_test_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      d->error = "mkdtemp failed";
      return d;
    }
    d->root = pattern;
    d->frames = d->root / "frames";
    d->bag = d->frames / "thermal.bag";
    d->out = d->root / "out";
    const RunResult synth = RunApp({CALIB_SYNTH_BIN,
                                    "--kind=thermal_frames",
                                    "--num_views=" + std::to_string(kFrames),
                                    "--seed=7",
                                    "--supersampling=2",
                                    Flag("out_dir", d->frames)});
    if (synth.status != 0) {
      d->error = "calib_synth failed: " + synth.err;
      return d;
    }
    for (const bool thermal : {false, true}) {
      const std::string ost = OstYaml(d->frames, thermal, &d->error);
      if (!d->error.empty()) return d;
      WriteAll(d->frames / (thermal ? "thermal_ost.yaml" : "ost.yaml"), ost);
    }
    d->error = WriteBag(d->frames, "thermal", BagSpec(d->frames));
    if (!d->error.empty()) return d;
    if (!ParseLabCameraModel(ReadAll(d->frames / "camera_model_truth.txt"),
                             "camera_model_truth.txt",
                             &d->truth,
                             &d->error)) {
      return d;
    }
    std::vector<std::string> args = BagFlags(d->bag);
    args.push_back(std::string("--thermal_info_topic=") + kThermalInfoTopic);
    args.push_back(Flag("ground_truth", d->frames / "camera_model_truth.txt"));
    args.push_back(Flag("out_dir", d->out));
    d->run = RunThermal(args);
    return d;
  }();
  return *data;
}

class CalibThermalBag : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() { Shared(); }
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    ASSERT_EQ(Shared().error, "");
  }
};

// report.json's "values" (refined, refined_sigma) by name: fx.. k3 (px /
// none), rx, ry, rz (deg), tx, ty, tz (mm).
struct Values {
  std::map<std::string, double> refined, sigma;
};

Values ReadValues(const nlohmann::json& report) {
  Values v;
  for (const auto& value : report["values"]) {
    const std::string name = value["name"].get<std::string>();
    if (value["refined"].is_number())
      v.refined[name] = value["refined"].get<double>();
    if (value["refined_sigma"].is_number())
      v.sigma[name] = value["refined_sigma"].get<double>();
  }
  return v;
}

// The truth under the same names.
std::map<std::string, double> TruthValues(const LabCameraModel& model) {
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

TEST_F(CalibThermalBag, TripletsFromTheBagRecoverTheTruth) {
  const SharedData& d = Shared();
  ASSERT_EQ(d.run.status, 0) << d.run.err;
  for (const char* name : {"camera_model.txt",
                           "thermal.yaml",
                           "thermal_to_rgb.png",
                           "combined.png",
                           "report.json",
                           "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(d.out / name)) << name;
  }
  // The pairing: 6 triplets, the lone thermal message left over; the repeated
  // view not kept.
  EXPECT_THAT(d.run.err,
              HasSubstr("6 triplets within --max_sync_dt=0.2 s (largest gap "
                        "50.0 ms); not paired: 0 RGB, 0 depth, 1 thermal"));
  EXPECT_THAT(
      d.run.err,
      HasSubstr(d.bag.string() + ": " + kRgbTopic +
                " at 1002.500000 s: not kept: similar to kept frame 0"));
  const nlohmann::json report =
      nlohmann::json::parse(ReadAll(d.out / "report.json"));
  double corners = 0;
  for (const auto& metric : report["metrics"]) {
    if (metric["name"] == "corners_used" ||
        metric["name"] == "corners_without_depth")
      corners += metric["value"].get<double>();
  }
  EXPECT_EQ(corners, kFrames * 30.0);  // 5 frames, each once
  bool bag_input = false, camera_info_input = false, thermal_info_input = false;
  for (const auto& input : report["inputs"]) {
    bag_input |= input["key"] == "bag" && input["value"] == d.bag.string();
    camera_info_input |=
        input["key"] == "rgb_intrinsics" &&
        input["value"].get<std::string>().find(kInfoTopic) != std::string::npos;
    thermal_info_input |= input["key"] == "thermal_intrinsics" &&
                          input["value"].get<std::string>().find(
                              kThermalInfoTopic) != std::string::npos;
  }
  EXPECT_TRUE(bag_input);
  EXPECT_TRUE(camera_info_input);
  EXPECT_TRUE(thermal_info_input);
  // Within the reported sigmas of the truth (the intrinsics refined from 5
  // frames, the pose).
  const Values v = ReadValues(report);
  const std::map<std::string, double> truth = TruthValues(d.truth);
  for (const char* name :
       {"fx", "fy", "cx", "cy", "k1", "rx", "ry", "rz", "tx", "ty", "tz"}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(v.sigma.count(name), 1u) << "no refined_sigma";
    EXPECT_GT(v.sigma.at(name), 0.0);
    EXPECT_LT(std::abs(v.refined.at(name) - truth.at(name)),
              kSigmas * v.sigma.at(name))
        << "estimate " << v.refined.at(name) << " truth " << truth.at(name)
        << " sigma " << v.sigma.at(name);
  }
  // A well-constrained fit, so that "within 4 sigma" means something.
  EXPECT_LT(v.sigma.at("fx"), 10.0);
  EXPECT_LT(v.sigma.at("tx"), 3.0);
}

// Runs calib_thermal with `args` and --out_dir=<folder>/out; checks the
// status, that stderr has every one of `messages`, and that nothing was
// written.
void ExpectFails(const fs::path& folder,
                 std::vector<std::string> args,
                 int status,
                 const std::vector<std::string>& messages) {
  const fs::path out = folder / "out";
  args.push_back(Flag("out_dir", out));
  const RunResult r = RunThermal(args);
  EXPECT_EQ(r.status, status) << r.err;
  for (const std::string& m : messages) EXPECT_THAT(r.err, HasSubstr(m));
  EXPECT_FALSE(fs::exists(out)) << "wrote " << out;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// The shared bag's flags with `flag`'s value replaced (or added).
std::vector<std::string> With(const std::string& flag) {
  std::vector<std::string> args = BagFlags(Shared().bag);
  const std::string key = flag.substr(0, flag.find('=') + 1);
  bool replaced = false;
  for (std::string& a : args) {
    if (a.rfind(key, 0) == 0) {
      a = flag;
      replaced = true;
    }
  }
  if (!replaced) args.push_back(flag);
  return args;
}

TEST_F(CalibThermalBag, BadBagsAndTopicsAreDataErrors) {
  const std::string bag = Shared().bag.string();
  ExpectFails(
      folder_,
      With("--thermal_topic=/flir/image_raw"),
      1,
      {bag + ": no topic /flir/image_raw",
       std::string(kThermalTopic) + " (sensor_msgs/Image, 7 messages)"});
  ExpectFails(folder_,
              With(std::string("--depth_topic=") + kInfoTopic),
              1,
              {bag + ": topic " + kInfoTopic +
               " is sensor_msgs/CameraInfo, not an image topic"});
  ExpectFails(folder_,
              With("--max_sync_dt=0.005"),
              1,
              {bag + ": 6 RGB",
               "no RGB frame has both a depth and a thermal",
               "--max_sync_dt=0.005 s",
               "the nearest thermal message 0.010 s"});
  const fs::path not_a_bag = folder_ / "notes.bag";
  WriteAll(not_a_bag, "not a bag\n");
  ExpectFails(folder_,
              With(Flag("bag", not_a_bag)),
              1,
              {not_a_bag.string() + ": not a bag file"});
}

TEST_F(CalibThermalBag, ImagesOfAnotherSizeAreNamedByBagTopicAndStamp) {
  // Frame 1's RGB image at 800x600: the message names its stamp.
  const fs::path frames = Shared().frames;
  cv::Mat rgb = cv::imread((frames / Png("rgb", 1)).string());
  ASSERT_FALSE(rgb.empty());
  cv::resize(rgb, rgb, cv::Size(800, 600));
  ASSERT_TRUE(cv::imwrite((folder_ / "big.png").string(), rgb));
  std::string spec;
  for (int k = 0; k < 2; ++k) {
    const std::string t = k ? "1000.500" : "1000.000";
    spec += std::string("image ") + kRgbTopic + " " + t + " color bgr8 " +
            (k ? (folder_ / "big.png") : (frames / Png("rgb", 0))).string() +
            "\n" + "image " + kDepthTopic + " " + t + " color 16UC1 " +
            (frames / Png("depth", k)).string() + "\n" + "image " +
            kThermalTopic + " " + t + " thermal mono8 " +
            (frames / Png("thermal", k)).string() + "\n";
  }
  ASSERT_EQ(WriteBag(folder_, "sizes", spec), "");
  std::vector<std::string> args = With(Flag("bag", folder_ / "sizes.bag"));
  args.erase(args.begin() + 4);  // no --rgb_info_topic: --rgb_intrinsics
  args.push_back(Flag("rgb_intrinsics", frames / "rgb_intrinsic.txt"));
  ExpectFails(folder_,
              args,
              1,
              {(folder_ / "sizes.bag").string() + ": " + kRgbTopic +
               " at 1000.500000 s: the RGB image is 800x600, the RGB images "
               "before it 640x480"});
}

TEST_F(CalibThermalBag, FlagMisuseIsAUsageError) {
  const std::string frames_flag = "--frames=a.png,b.png,c.png";
  ExpectFails(folder_,
              With(frames_flag),
              2,
              {"give the frames with --bag or with --frames / --frames_list, "
               "not both"});
  std::vector<std::string> no_thermal = BagFlags(Shared().bag);
  no_thermal.erase(no_thermal.begin() + 3);
  ExpectFails(folder_, no_thermal, 2, {"--bag needs --thermal_topic"});
  ExpectFails(folder_,
              {std::string("--rgb_topic=") + kRgbTopic,
               frames_flag,
               kBoard,
               "--rgb_intrinsics=x.txt"},
              2,
              {"--rgb_topic needs --bag"});
  ExpectFails(
      folder_,
      With(Flag("bag", folder_ / "missing.bag")),
      2,
      {"--bag: '" + (folder_ / "missing.bag").string() + "' does not exist"});
  ExpectFails(
      folder_, With("--max_sync_dt=-1"), 2, {"--max_sync_dt must be >= 0"});
  std::vector<std::string> no_rgb = BagFlags(Shared().bag);
  no_rgb.erase(no_rgb.begin() + 4);  // --rgb_info_topic
  ExpectFails(folder_, no_rgb, 2, {"--rgb_intrinsics is required"});
}

}  // namespace
}  // namespace calib
