// calib_thermal --align --bag end to end (issue 15, item 5): four triplets
// rendered by calib_synth --kind=thermal_frames written into a bag by
// calib_test_write_bag (librosbag), aligned with the renders' true
// camera_model.txt (no calibration run: the alignment is under test, not the
// calibration); the two MP4s must have one frame per synchronised triplet and
// match the PNGs --align --frames writes for the same triplets. Then the bad
// inputs: exit status, message, nothing written. A few seconds. Built where
// calib has ROS (tests/apps/CMakeLists.txt registers a skip elsewhere).
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::RunApp;
using calib::testing::RunResult;
using calib::testing::WriteAll;
using ::testing::HasSubstr;

constexpr int kFrames = 4;
constexpr char kRgbTopic[] = "/camera/color/image_raw";
constexpr char kDepthTopic[] = "/camera/aligned_depth_to_color/image_raw";
constexpr char kThermalTopic[] = "/thermal/image_raw";

// MPEG-4 part 2 is lossy: a decoded frame is compared with its PNG by the
// mean absolute difference over all pixels and channels (levels 0..255).
// Measured here (Debian's OpenCV 4.6 and its FFmpeg, the writer's default
// quality; 640x480): 3.0-3.3 for combined.mp4 (the JET overlay's colour
// edges suffer most from the 4:2:0 chroma), 1.0-1.3 for thermal_to_rgb.mp4.
// The bound, 5, leaves room for an encoder of another version spending its
// bits differently; the next triplet's PNG differs from a frame by 13.5-29
// here, so a frame out of order or of another triplet fails (the test checks
// that the next one is more than twice the bound away).
constexpr double kMaxMeanAbsDifference = 5.0;

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

std::string Png(const char* kind, int k) {
  char name[32];
  std::snprintf(name, sizeof(name), "%s_%04d.png", kind, k);
  return name;
}

// "OUT/aligned/0001_combined.png".
fs::path AlignedPng(const fs::path& out_dir, int k, const std::string& what) {
  char prefix[16];
  std::snprintf(prefix, sizeof(prefix), "%04d_", k);
  return out_dir / "aligned" / (prefix + what + ".png");
}

// The bag's spec lines (write_bag.cc's format): the RGB frames at 10 Hz, the
// depth 10 ms and the thermal 20 ms off theirs (mono8, as the PNGs), and one
// RGB frame 2 s after the last with no partner: 5 RGB messages, 4 triplets.
std::string BagSpec(const fs::path& dir) {
  std::ostringstream spec;
  spec.setf(std::ios::fixed);
  spec.precision(3);
  for (int k = 0; k < kFrames; ++k) {
    const double t = 1000.0 + 0.1 * k;
    spec << "image " << kRgbTopic << " " << t << " color bgr8 "
         << (dir / Png("rgb", k)).string() << "\n"
         << "image " << kDepthTopic << " " << t + 0.01 << " color 16UC1 "
         << (dir / Png("depth", k)).string() << "\n"
         << "image " << kThermalTopic << " " << t - 0.02 << " thermal mono8 "
         << (dir / Png("thermal", k)).string() << "\n";
  }
  spec << "image " << kRgbTopic << " 1002.300 color bgr8 "
       << (dir / Png("rgb", 0)).string() << "\n";
  return spec.str();
}

RunResult RunThermal(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_THERMAL_BIN);
  return RunApp(args);
}

bool NoFilesIn(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

struct SharedData {
  fs::path root, frames, bag, pngs;
  std::string error;  // why the data could not be made; empty = fine
  ~SharedData() {
    std::error_code ec;
    if (!root.empty()) fs::remove_all(root, ec);
  }
};

// --align with the renders' true camera model, into out_dir.
std::vector<std::string> AlignArgs(const fs::path& frames,
                                   const fs::path& out_dir) {
  return {"--align",
          Flag("camera_model", frames / "camera_model_truth.txt"),
          Flag("rgb_intrinsics", frames / "rgb_intrinsic.txt"),
          Flag("out_dir", out_dir)};
}

// The renders, their bag, and --align --frames_list's PNGs, made once.
const SharedData& Shared() {
  static const std::unique_ptr<SharedData> data = [] {
    auto d = std::make_unique<SharedData>();
    std::string pattern =
        (fs::temp_directory_path() / "calib_thermal_align_bag_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      d->error = "mkdtemp failed";
      return d;
    }
    d->root = pattern;
    d->frames = d->root / "frames";
    d->bag = d->frames / "thermal.bag";
    d->pngs = d->root / "pngs";
    const RunResult synth = RunApp({CALIB_SYNTH_BIN,
                                    "--kind=thermal_frames",
                                    "--num_views=" + std::to_string(kFrames),
                                    "--seed=7",
                                    Flag("out_dir", d->frames)});
    if (synth.status != 0) {
      d->error = "calib_synth failed: " + synth.err;
      return d;
    }
    WriteAll(d->frames / "thermal.txt", BagSpec(d->frames));
    const RunResult bag = RunApp({CALIB_TEST_WRITE_BAG_BIN,
                                  (d->frames / "thermal.txt").string(),
                                  d->bag.string()});
    if (bag.status != 0) {
      d->error = "write_bag failed: " + bag.err;
      return d;
    }
    std::vector<std::string> args = AlignArgs(d->frames, d->pngs);
    args.push_back(Flag("frames_list", d->frames / "frames.txt"));
    const RunResult pngs = RunThermal(args);
    if (pngs.status != 0)
      d->error = "--align --frames_list failed: " + pngs.err;
    return d;
  }();
  return *data;
}

class CalibThermalAlignBag : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() { Shared(); }
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    out_ = folder_ / "out";
    ASSERT_EQ(Shared().error, "");
  }
  const SharedData& shared() const { return Shared(); }
  std::vector<std::string> BagArgs(
      const std::string& thermal_topic = kThermalTopic) const {
    std::vector<std::string> args = AlignArgs(shared().frames, out_);
    args.push_back(Flag("bag", shared().bag));
    args.push_back(std::string("--rgb_topic=") + kRgbTopic);
    args.push_back(std::string("--depth_topic=") + kDepthTopic);
    args.push_back("--thermal_topic=" + thermal_topic);
    return args;
  }
  fs::path out_;  // folder_/out
};

// Every frame of a video, decoded (BGR).
std::vector<cv::Mat> ReadVideo(const fs::path& path) {
  std::vector<cv::Mat> frames;
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  cv::Mat frame;
  while (capture.isOpened() && capture.read(frame))
    frames.push_back(frame.clone());
  return frames;
}

double MeanAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  const cv::Scalar mean = cv::mean(difference);
  double sum = 0;
  for (int c = 0; c < a.channels(); ++c) sum += mean[c];
  return sum / a.channels();
}

TEST_F(CalibThermalAlignBag, WritesOneVideoFramePerTripletMatchingThePngs) {
  const RunResult r = RunThermal(BagArgs());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("aligned 4 frame(s)"));
  // 0.1 s between the triplets' RGB stamps; the unpaired frame counts not.
  EXPECT_THAT(r.out, HasSubstr("4 frames at 10.000 fps"));
  EXPECT_THAT(r.err, HasSubstr("4 triplets within --max_sync_dt=0.2 s"));
  EXPECT_THAT(r.err, HasSubstr("not paired: 1 RGB, 0 depth, 0 thermal"));
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_THAT(
        r.err,
        HasSubstr("frame " + std::to_string(k) + " (" + kRgbTopic + " at "));
  }
  // Only the two videos: no temporary is left.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(out_ / "aligned"))
    names.push_back(entry.path().filename().string());
  EXPECT_THAT(
      names,
      ::testing::UnorderedElementsAre("combined.mp4", "thermal_to_rgb.mp4"));

  for (const std::string what : {"combined", "thermal_to_rgb"}) {
    SCOPED_TRACE(what);
    const std::vector<cv::Mat> video =
        ReadVideo(out_ / "aligned" / (what + ".mp4"));
    ASSERT_EQ(video.size(), static_cast<size_t>(kFrames));
    for (int k = 0; k < kFrames; ++k) {
      SCOPED_TRACE("frame " + std::to_string(k));
      const cv::Mat png = cv::imread(
          AlignedPng(shared().pngs, k, what).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(png.empty());
      ASSERT_EQ(png.depth(), CV_8U);  // mono8 thermal: 8-bit warped thermal
      cv::Mat frame = video[k];
      if (png.channels() == 1) cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
      ASSERT_EQ(frame.size(), png.size());
      const double mad = MeanAbsDifference(frame, png);
      std::printf(
          "%s frame %d: mean absolute difference %.3f\n", what.c_str(), k, mad);
      EXPECT_LE(mad, kMaxMeanAbsDifference);
      // And not the next triplet's picture: the frames are in order.
      if (k + 1 < kFrames) {
        const cv::Mat next =
            cv::imread(AlignedPng(shared().pngs, k + 1, what).string(),
                       cv::IMREAD_UNCHANGED);
        const double next_mad = MeanAbsDifference(frame, next);
        std::printf("%s frame %d: %.3f from the next triplet's PNG\n",
                    what.c_str(),
                    k,
                    next_mad);
        EXPECT_GT(next_mad, 2 * kMaxMeanAbsDifference);
      }
    }
  }
}

TEST_F(CalibThermalAlignBag, MissingTopicIsADataErrorAndWritesNothing) {
  const RunResult r = RunThermal(BagArgs("/no/such/topic"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("/no/such/topic"));
  EXPECT_THAT(r.err, HasSubstr(kThermalTopic));  // the bag's topics listed
  EXPECT_TRUE(NoFilesIn(out_)) << r.err;
}

// A triplet that fails after two frames went into the videos: neither video
// nor their temporaries, nor the folders the run would have made, remain.
TEST_F(CalibThermalAlignBag, FailureMidwayLeavesNoVideoNorFolder) {
  std::string spec = BagSpec(shared().frames);
  const std::string depth = (shared().frames / Png("depth", 2)).string();
  const size_t at = spec.find(depth);
  ASSERT_NE(at, std::string::npos);
  // Triplet 2's depth a 640x512 image: not its RGB image's size.
  spec.replace(
      at, depth.size(), (shared().frames / Png("thermal", 2)).string());
  WriteAll(folder_ / "bad.txt", spec);
  const RunResult bag = RunApp({CALIB_TEST_WRITE_BAG_BIN,
                                (folder_ / "bad.txt").string(),
                                (folder_ / "bad.bag").string()});
  ASSERT_EQ(bag.status, 0) << bag.err;
  std::vector<std::string> args = BagArgs();
  args.push_back(Flag("bag", folder_ / "bad.bag"));
  args.push_back(Flag("out_dir", out_ / "deeper"));
  // The later --bag and --out_dir would be "given twice": replace them.
  args.erase(std::remove_if(args.begin(),
                            args.end(),
                            [&](const std::string& a) {
                              return a == Flag("bag", shared().bag) ||
                                     a == Flag("out_dir", out_);
                            }),
             args.end());
  const RunResult r = RunThermal(args);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("frame 1 ("));  // two frames were written
  EXPECT_THAT(r.err,
              HasSubstr("the depth image is 640x512, the depth images "
                        "before it 640x480"));
  EXPECT_FALSE(fs::exists(out_)) << r.err;
}

TEST_F(CalibThermalAlignBag, NoTripletIsADataErrorAndWritesNothing) {
  std::vector<std::string> args = BagArgs();
  args.push_back("--max_sync_dt=0.001");  // the thermal is 20 ms off
  const RunResult r = RunThermal(args);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no RGB frame has both a depth and a thermal"));
  EXPECT_TRUE(NoFilesIn(out_)) << r.err;
}

TEST_F(CalibThermalAlignBag, RgbInfoTopicIsAUsageError) {
  std::vector<std::string> args = BagArgs();
  args.push_back("--rgb_info_topic=/camera/color/camera_info");
  const RunResult r = RunThermal(args);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("takes the RGB camera from --rgb_intrinsics"));
  EXPECT_TRUE(NoFilesIn(out_)) << r.err;
}

}  // namespace
}  // namespace calib
