// calib_camera --bag end to end: a camera bag made from calib_synth's video of
// a moving board (15 fps, 213 frames of 320x240, the first frame of every
// other still pose out of focus: write_bag's defocus=), written by
// calib_test_write_bag with
// the frames as sensor_msgs/Image (mono8) on one topic and as
// CompressedImage (PNG: the same pixels) on another. The calibration must be
// within its reported sigmas of the truth, the blurred frames must not be
// kept, and both topics must keep the same frames. Bad bags exit 1 naming the
// bag, topic and stamp, and write nothing.
//
// The video and the bag are made once for the binary (SharedBag()).
#include "core/io/camera_yaml.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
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

constexpr double kSigmas = 4.0;  // as tests/apps/calib_camera_test.cc
constexpr double kFps = 15.0;
constexpr double kFirstStamp_s = 1600000000.0;
constexpr char kTopic[] = "/camera/image_raw";
constexpr char kCompressedTopic[] = "/camera/image_raw/compressed";
constexpr char kBoard[] = "--board=chessboard:9x6:0.025";

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

RunResult RunCamera(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_CAMERA_BIN);
  return RunApp(args);
}

// "1600000000.066667": the stamp of frame i as calib_camera names it.
std::string StampText(int frame) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6f", kFirstStamp_s + frame / kFps);
  return text;
}

bool NoFilesIn(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

// The video, its frames as PNGs, the truth and the bag, made once.
struct Shared {
  fs::path dir;
  fs::path bag;
  std::map<std::string, double> truth;  // calib_params by name
  int num_frames = 0;
  std::set<int> blurred;  // frame indices
  std::string error;      // why making them failed
};

const Shared& SharedBag() {
  static Shared* shared = [] {
    auto* s = new Shared;
    std::string pattern =
        (fs::temp_directory_path() / "calib_camera_bag_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      s->error = "mkdtemp failed";
      return s;
    }
    s->dir = pattern;
    // 22 still poses of 3 frames with moves between them: 213 frames. At
    // 320x240 detection costs ~20 ms a frame (~60 ms at 640x480), and every
    // frame is detected (the speed test needs the corners of each).
    const RunResult synth = RunApp({CALIB_SYNTH_BIN,
                                    "--kind=board_images",
                                    "--num_views=22",
                                    "--seed=21",
                                    "--image_size=320x240",
                                    Flag("video", s->dir / "board.avi"),
                                    Flag("out_dir", s->dir / "views")});
    if (synth.status != 0) {
      s->error = "calib_synth: " + synth.err;
      return s;
    }
    const YAML::Node truth =
        YAML::LoadFile((s->dir / "views" / "ground_truth.yaml").string());
    const auto names =
        truth["calib_param_names"].as<std::vector<std::string>>();
    const auto values = truth["calib_params"].as<std::vector<double>>();
    for (size_t i = 0; i < names.size() && i < values.size(); ++i) {
      s->truth[names[i]] = values[i];
    }
    // The first frame of every other still pose is out of focus (a Gaussian
    // of sigma 2.5 px; the blur test skips from ~1.75 px of edge blur on):
    // sharp, it is the one the selection keeps (the next ones are similar to
    // it). write_bag's blur= (a horizontal smear) would not do: it leaves the
    // horizontal edges sharp, and a still board's smeared frame is kept.
    const YAML::Node stills = truth["video"]["still_frames"];
    for (size_t k = 0; k < stills.size(); k += 2) {
      s->blurred.insert(stills[k][0].as<int>());
    }
    cv::VideoCapture video((s->dir / "board.avi").string());
    cv::Mat frame;
    std::string spec;
    while (video.read(frame)) {
      const int i = s->num_frames++;
      const fs::path png = s->dir / ("frame_" + std::to_string(i) + ".png");
      cv::imwrite(png.string(), frame);
      const std::string stamp = StampText(i);
      spec += std::string("image ") + kTopic + " " + stamp + " camera mono8 " +
              png.string() + (s->blurred.count(i) ? " defocus=2.5" : "") + "\n";
      if (!s->blurred.count(i)) {
        spec += std::string("compressed ") + kCompressedTopic + " " + stamp +
                " camera png " + png.string() + "\n";
      } else {
        // The compressed topic carries the same blurred pixels.
        // The same pixels as write_bag's defocus=2.5 then mono8.
        cv::Mat blurred;
        cv::GaussianBlur(frame, blurred, cv::Size(), 2.5);
        cv::cvtColor(blurred, blurred, cv::COLOR_BGR2GRAY);
        const fs::path blurred_png =
            s->dir / ("blurred_" + std::to_string(i) + ".png");
        cv::imwrite(blurred_png.string(), blurred);
        spec += std::string("compressed ") + kCompressedTopic + " " + stamp +
                " camera png " + blurred_png.string() + "\n";
      }
    }
    spec += "string /chatter 1600000000 hello\n";
    WriteAll(s->dir / "camera.spec", spec);
    s->bag = s->dir / "camera.bag";
    const RunResult write = RunApp({CALIB_TEST_WRITE_BAG_BIN,
                                    (s->dir / "camera.spec").string(),
                                    s->bag.string()});
    if (write.status != 0) s->error = "write_bag: " + write.err;
    for (int i = 0; i < s->num_frames; ++i) {
      fs::remove(s->dir / ("frame_" + std::to_string(i) + ".png"));
    }
    return s;
  }();
  return *shared;
}

class Environment : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!SharedBag().dir.empty()) fs::remove_all(SharedBag().dir);
  }
};
const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new Environment);

// report.json's refined values and sigmas by name, and its view names.
struct Fit {
  std::map<std::string, double> refined;
  std::map<std::string, double> sigma;
  std::vector<std::string> views;
};

Fit ReadFit(const fs::path& out) {
  Fit fit;
  const nlohmann::json report =
      nlohmann::json::parse(ReadAll(out / "report.json"));
  for (const auto& value : report["values"]) {
    std::string name = value["name"].get<std::string>();
    name = name.substr(0, name.find(' '));
    if (value["refined"].is_number())
      fit.refined[name] = value["refined"].get<double>();
    if (value["refined_sigma"].is_number())
      fit.sigma[name] = value["refined_sigma"].get<double>();
  }
  for (const auto& table : report["tables"]) {
    if (table["name"] != "views") continue;
    for (const auto& row : table["rows"]) {
      fit.views.push_back(row["label"].get<std::string>());
    }
  }
  return fit;
}

class CalibCameraBag : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_EQ(SharedBag().error, "");
  }
};

TEST_F(CalibCameraBag, KeepsSharpFramesAndRecoversTheTruth) {
  const Shared& shared = SharedBag();
  ASSERT_GT(shared.num_frames, 200);
  std::map<std::string, Fit> fits;
  for (const char* topic : {kTopic, kCompressedTopic}) {
    SCOPED_TRACE(topic);
    const fs::path out = folder_ / fs::path(topic).filename();
    const RunResult r = RunCamera({Flag("bag", shared.bag),
                                   std::string("--image_topic=") + topic,
                                   kBoard,
                                   Flag("out_dir", out)});
    ASSERT_EQ(r.status, 0) << r.err;
    const Fit fit = ReadFit(out);
    for (const char* name : {"fx", "fy", "cx", "cy", "k1", "k2"}) {
      SCOPED_TRACE(name);
      ASSERT_EQ(fit.sigma.count(name), 1u);
      EXPECT_LT(std::abs(fit.refined.at(name) - shared.truth.at(name)),
                kSigmas * fit.sigma.at(name))
          << "refined " << fit.refined.at(name) << " truth "
          << shared.truth.at(name) << " sigma " << fit.sigma.at(name);
    }
    // The views are "<topic>@<stamp>"; none of them is a blurred frame, and
    // the log says the blurred ones were skipped.
    EXPECT_GE(fit.views.size(), 10u) << r.err;
    std::set<std::string> blurred_names;
    for (const int i : shared.blurred) {
      blurred_names.insert(std::string(topic) + "@" + StampText(i));
    }
    for (const std::string& view : fit.views) {
      EXPECT_EQ(view.rfind(std::string(topic) + "@", 0), 0u) << view;
      EXPECT_EQ(blurred_names.count(view), 0u) << view << " is blurred";
    }
    // Each blurred frame is skipped: by the blur test, or by the speed test
    // (which runs first) when the frame before it was the last of a move.
    int skipped_as_blurred = 0;
    for (const std::string& name : blurred_names) {
      EXPECT_THAT(r.err, HasSubstr(name + ": skipped: "));
      skipped_as_blurred +=
          r.err.find(name + ": skipped: blurred") != std::string::npos;
    }
    EXPECT_GE(skipped_as_blurred, 3) << r.err;
    EXPECT_THAT(r.err,
                HasSubstr("bag " + std::string(topic) + ": " +
                          std::to_string(shared.num_frames) + " frames read"));
    fits[topic] = fit;
  }
  // The PNG topic holds the same pixels: the same frames are kept.
  std::vector<std::string> raw, compressed;
  for (const std::string& view : fits[kTopic].views) {
    raw.push_back(view.substr(view.find('@')));
  }
  for (const std::string& view : fits[kCompressedTopic].views) {
    compressed.push_back(view.substr(view.find('@')));
  }
  EXPECT_EQ(raw, compressed);
}

TEST_F(CalibCameraBag, MaxFramesAndTheOnlyImageTopic) {
  // A bag with one image topic needs no --image_topic, and says which it
  // read; --max_frames stops the reading.
  std::string spec;
  cv::VideoCapture video((SharedBag().dir / "board.avi").string());
  cv::Mat frame;
  for (int i = 0; i < 12 && video.read(frame); ++i) {
    const fs::path png = folder_ / (std::to_string(i) + ".png");
    cv::imwrite(png.string(), frame);
    spec += "image /cam " + StampText(i) + " cam bgr8 " + png.string() + "\n";
  }
  spec += "string /chatter 1600000000 hello\n";
  WriteAll(folder_ / "spec", spec);
  const fs::path bag = folder_ / "one.bag";
  ASSERT_EQ(
      RunApp(
          {CALIB_TEST_WRITE_BAG_BIN, (folder_ / "spec").string(), bag.string()})
          .status,
      0);
  const RunResult r = RunCamera({Flag("bag", bag),
                                 "--max_frames=5",
                                 kBoard,
                                 Flag("out_dir", folder_ / "out")});
  EXPECT_THAT(r.err,
              HasSubstr("--bag: reading /cam, the bag's only image "
                        "topic"));
  EXPECT_THAT(r.err, HasSubstr("bag /cam: 5 frames read"));
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("/cam@" + StampText(5))));
}

// ---- Bad bags: exit 1 (2 for a usage error), the message names the bag, the
// topic and the stamp, and --out_dir gets nothing.

struct BadBag {
  const char* name;
  const char*
      spec;  // {png}: a 320x240 frame of the video; empty: the shared bag
  std::vector<std::string> flags;
  int status;
  std::vector<std::string> messages;  // {bag}: the bag's path
};

class CalibCameraBadBag : public testing::TempDirTest,
                          public ::testing::WithParamInterface<BadBag> {};

std::string Replace(std::string text,
                    const std::string& from,
                    const std::string& to) {
  for (size_t pos = text.find(from); pos != std::string::npos;
       pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
  }
  return text;
}

TEST_P(CalibCameraBadBag, ExitsAndWritesNothing) {
  const BadBag& bad = GetParam();
  ASSERT_EQ(SharedBag().error, "");
  fs::path bag = SharedBag().bag;
  if (std::string(bad.spec) != "") {
    cv::VideoCapture video((SharedBag().dir / "board.avi").string());
    cv::Mat frame;
    ASSERT_TRUE(video.read(frame));
    const fs::path png = folder_ / "frame.png";
    cv::imwrite(png.string(), frame);
    WriteAll(folder_ / "spec", Replace(bad.spec, "{png}", png.string()));
    bag = folder_ / "bad.bag";
    const RunResult write = RunApp(
        {CALIB_TEST_WRITE_BAG_BIN, (folder_ / "spec").string(), bag.string()});
    ASSERT_EQ(write.status, 0) << write.err;
  }
  if (std::string(bad.name) == "truncated") {
    const std::string bytes = ReadAll(bag);
    WriteAll(bag, bytes.substr(0, bytes.size() / 2));
  }
  std::vector<std::string> args = {Flag("bag", bag), kBoard};
  for (const std::string& flag : bad.flags) args.push_back(flag);
  const fs::path out = folder_ / "out";
  args.push_back(Flag("out_dir", out));
  const RunResult r = RunCamera(args);
  EXPECT_EQ(r.status, bad.status) << r.err;
  for (const std::string& message : bad.messages) {
    EXPECT_THAT(r.err, HasSubstr(Replace(message, "{bag}", bag.string())));
  }
  EXPECT_TRUE(NoFilesIn(out));
}

const char kTwoFrames[] =
    "image /cam 1600000000 cam mono8 {png}\n"
    "image /cam 1600000000.5 cam mono8 {png} label=yuv422\n";

INSTANTIATE_TEST_SUITE_P(
    Cases,
    CalibCameraBadBag,
    ::testing::Values(
        BadBag{"missing_topic",
               "",
               {"--image_topic=/camera/image"},
               1,
               {"--bag: {bag}: no topic /camera/image; the bag's topics: "
                "/camera/image_raw (sensor_msgs/Image, ",
                "/chatter (std_msgs/String, 1 message)"}},
        BadBag{"wrong_type",
               "",
               {"--image_topic=/chatter"},
               1,
               {"--bag: {bag}: topic /chatter is std_msgs/String, not an "
                "image topic"}},
        BadBag{"two_image_topics",
               "",
               {},
               2,
               {"--bag: {bag} has 2 image topics; choose one with "
                "--image_topic: /camera/image_raw, "
                "/camera/image_raw/compressed"}},
        BadBag{"unknown_encoding",
               kTwoFrames,
               {},
               1,
               {"--bag: {bag}: topic /cam, message 1 (stamp "
                "1600000000.500000): unknown encoding 'yuv422'"}},
        BadBag{"data_size",
               "image /cam 1600000000.25 cam mono8 {png} drop_bytes=640\n",
               {},
               1,
               {"--bag: {bag}: topic /cam, message 0 (stamp "
                "1600000000.250000): the data does not match the image's "
                "size"}},
        BadBag{"no_image_topic",
               "string /chatter 1 hello\n",
               {},
               1,
               {"--bag: {bag}: no image topic", "/chatter (std_msgs/String"}},
        BadBag{"truncated", kTwoFrames, {}, 1, {"--bag: {bag}: truncated"}},
        BadBag{"two_sources",
               kTwoFrames,
               {"--images=/tmp"},
               2,
               {"give exactly one of"}}),
    [](const ::testing::TestParamInfo<BadBag>& info) {
      return std::string(info.param.name);
    });

TEST(CalibCameraBagFlags, UsageErrors) {
  const RunResult missing =
      RunCamera({"--bag=/nonexistent/run.bag", kBoard, "--out_dir=/tmp/x"});
  EXPECT_EQ(missing.status, 2);
  EXPECT_THAT(missing.err,
              HasSubstr("--bag: '/nonexistent/run.bag' does not exist"));
  const RunResult folder = RunCamera({"--bag=/tmp", kBoard});
  EXPECT_EQ(folder.status, 2);
  EXPECT_THAT(folder.err, HasSubstr("--bag: '/tmp' is a folder, not a file"));
  const RunResult topic_alone =
      RunCamera({"--images=/tmp", "--image_topic=/cam", kBoard});
  EXPECT_EQ(topic_alone.status, 2);
  EXPECT_THAT(topic_alone.err, HasSubstr("--image_topic goes with --bag"));
}

}  // namespace
}  // namespace calib
