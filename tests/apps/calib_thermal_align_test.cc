// calib_thermal --align end to end: three triplets rendered by calib_synth
// --kind=thermal_frames are calibrated once (the run writes camera_model.txt,
// thermal_to_rgb.png and combined.png of its first frame), then aligned with
// that camera_model.txt as new frames; the aligned pictures must be the
// calibration's own where the depth has a value (the only difference allowed:
// the calibration fills the depth holes inside its board with the board's
// plane, --align has no board). Then the bad inputs: exit status, message,
// and nothing written. A few seconds (one render, one calibration).
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <regex>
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

constexpr int kFrames = 3;

RunResult RunThermal(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_THERMAL_BIN);
  return RunApp(args);
}

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

// "DIR/rgb_0001.png" for what "rgb" and k 1.
fs::path FramePath(const fs::path& dir, const std::string& what, int k) {
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), "_%04d.png", k);
  return dir / (what + suffix);
}

std::string FramesFlag(const fs::path& dir, int k) {
  return "--frames=" + FramePath(dir, "rgb", k).string() + "," +
         FramePath(dir, "depth", k).string() + "," +
         FramePath(dir, "thermal", k).string();
}

// "OUT/aligned/0001_combined.png".
fs::path Aligned(const fs::path& out_dir, int k, const std::string& what) {
  char prefix[16];
  std::snprintf(prefix, sizeof(prefix), "%04d_", k);
  return out_dir / "aligned" / (prefix + what + ".png");
}

bool NoFilesIn(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

struct SharedData {
  fs::path root, frames, calibration;
  std::string error;
  ~SharedData() {
    std::error_code ec;
    if (!root.empty()) fs::remove_all(root, ec);
  }
};

// The rendered triplets and their calibration, made once for the binary.
const SharedData& Shared() {
  static const std::unique_ptr<SharedData> data = [] {
    auto d = std::make_unique<SharedData>();
    std::string pattern =
        (fs::temp_directory_path() / "calib_thermal_align_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      d->error = "mkdtemp failed";
      return d;
    }
    d->root = pattern;
    d->frames = d->root / "frames";
    d->calibration = d->root / "calibration";
    const RunResult synth = RunApp({CALIB_SYNTH_BIN,
                                    "--kind=thermal_frames",
                                    "--num_views=" + std::to_string(kFrames),
                                    "--seed=7",
                                    Flag("out_dir", d->frames)});
    if (synth.status != 0) {
      d->error = "calib_synth failed: " + synth.err;
      return d;
    }
    const RunResult run =
        RunThermal({Flag("rgb_intrinsics", d->frames / "rgb_intrinsic.txt"),
                    Flag("frames_list", d->frames / "frames.txt"),
                    "--board=chessboard:6x5:0.0205",
                    Flag("out_dir", d->calibration)});
    if (run.status != 0) {
      d->error = "calib_thermal failed: " + run.err;
    } else if (run.err.find("skipped") != std::string::npos) {
      // thermal_to_rgb.png is of the first used frame: frame 0 only when
      // none is skipped.
      d->error = "calib_thermal skipped a frame: " + run.err;
    }
    return d;
  }();
  return *data;
}

class CalibThermalAlign : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() { Shared(); }
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    out_ = folder_ / "out";
    ASSERT_EQ(Shared().error, "");
  }
  const SharedData& shared() const { return Shared(); }
  // --align with the calibration's camera_model.txt, into folder_/out.
  std::vector<std::string> AlignArgs() const {
    return {"--align",
            Flag("camera_model", shared().calibration / "camera_model.txt"),
            Flag("rgb_intrinsics", shared().frames / "rgb_intrinsic.txt"),
            Flag("out_dir", out_)};
  }
  fs::path out_;  // folder_/out
};

TEST_F(CalibThermalAlign, MatchesTheCalibrationsOwnPicturesWhereThereIsDepth) {
  std::vector<std::string> args = AlignArgs();
  args.push_back(Flag("frames_list", shared().frames / "frames.txt"));
  const RunResult r = RunThermal(args);
  ASSERT_EQ(r.status, 0) << r.err;
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_TRUE(fs::exists(Aligned(out_, k, "thermal_to_rgb"))) << k;
    EXPECT_TRUE(fs::exists(Aligned(out_, k, "combined"))) << k;
  }
  // Per frame its warp time (progress, stderr); then the summary (stdout).
  EXPECT_TRUE(std::regex_search(
      r.err,
      std::regex("frame 1 \\(rgb_0001\\.png\\): [0-9.]+ ms \\(warp \\+ "
                 "overlay\\) -> .*"
                 "0001_thermal_to_rgb\\.png, 0001_combined\\.png")))
      << r.err;
  EXPECT_TRUE(std::regex_search(
      r.out,
      std::regex("aligned 3 frame\\(s\\) \\(640x480 RGB, 640x512 thermal\\): "
                 "warp \\+ overlay mean [0-9.]+ ms, max [0-9.]+ ms per frame")))
      << r.out;

  const cv::Mat depth = cv::imread(
      FramePath(shared().frames, "depth", 0).string(), cv::IMREAD_UNCHANGED);
  const cv::Mat rgb = cv::imread(FramePath(shared().frames, "rgb", 0).string());
  const cv::Mat calib_warped =
      cv::imread((shared().calibration / "thermal_to_rgb.png").string(),
                 cv::IMREAD_UNCHANGED);
  const cv::Mat calib_combined =
      cv::imread((shared().calibration / "combined.png").string());
  const cv::Mat warped = cv::imread(Aligned(out_, 0, "thermal_to_rgb").string(),
                                    cv::IMREAD_UNCHANGED);
  const cv::Mat combined = cv::imread(Aligned(out_, 0, "combined").string());
  ASSERT_EQ(depth.type(), CV_16UC1);
  ASSERT_EQ(warped.type(), calib_warped.type());
  ASSERT_EQ(warped.size(), calib_warped.size());
  ASSERT_EQ(combined.size(), calib_combined.size());
  // Pixel-identical where the depth has a value (same rig read back exactly
  // from camera_model.txt, same warper and overlay). Where it has none, the
  // calibration may have filled the pixel from its board's plane; --align
  // leaves it without thermal: 0, and the RGB pixel unchanged.
  int num_with_depth = 0, num_filled_by_calibration = 0, num_bad = 0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const bool same =
          warped.at<uint8_t>(y, x) == calib_warped.at<uint8_t>(y, x) &&
          combined.at<cv::Vec3b>(y, x) == calib_combined.at<cv::Vec3b>(y, x);
      if (depth.at<uint16_t>(y, x) != 0) {
        ++num_with_depth;
        num_bad += same ? 0 : 1;
      } else {
        num_filled_by_calibration += same ? 0 : 1;
        const bool no_thermal =
            warped.at<uint8_t>(y, x) == 0 &&
            combined.at<cv::Vec3b>(y, x) == rgb.at<cv::Vec3b>(y, x);
        num_bad += no_thermal ? 0 : 1;
      }
    }
  }
  EXPECT_EQ(num_bad, 0);
  EXPECT_GT(num_with_depth, 640 * 480 / 2);
  // The synthetic depth has holes on the board, which the calibration fills
  // (so the comparison above saw both kinds of pixel).
  EXPECT_GT(num_filled_by_calibration, 0);

  // --frames gives the same pictures as --frames_list (frame 1 alone is
  // frame 0 of that run).
  const fs::path out2 = folder_ / "out2";
  std::vector<std::string> args2 = AlignArgs();
  args2[3] = Flag("out_dir", out2);
  args2.push_back(FramesFlag(shared().frames, 1));
  const RunResult r2 = RunThermal(args2);
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(ReadAll(Aligned(out2, 0, "combined")),
            ReadAll(Aligned(out_, 1, "combined")));
  EXPECT_EQ(ReadAll(Aligned(out2, 0, "thermal_to_rgb")),
            ReadAll(Aligned(out_, 1, "thermal_to_rgb")));
}

TEST_F(CalibThermalAlign, BadInputsFailWithTheirStatusAndWriteNothing) {
  const fs::path& frames = shared().frames;
  const std::string list = Flag("frames_list", frames / "frames.txt");
  auto expect_failure = [&](const std::string& what,
                            const std::vector<std::string>& args,
                            int status,
                            const std::string& message) {
    SCOPED_TRACE(what);
    const RunResult r = RunThermal(args);
    EXPECT_EQ(r.status, status) << r.err;
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_EQ(r.out, "");
    EXPECT_TRUE(NoFilesIn(out_ / "aligned"));
  };
  std::vector<std::string> args = AlignArgs();
  args.push_back(list);

  // Calibration-only flags make no sense with --align.
  for (const std::string flag : {"--board=chessboard:6x5:0.0205",
                                 "--thermal_intrinsics=x.txt",
                                 "--ground_truth=x.txt",
                                 "--fix_intrinsics"}) {
    std::vector<std::string> a = args;
    a.push_back(flag);
    const std::string name = flag.substr(0, flag.find('='));
    expect_failure(flag, a, 2, name + " is a calibration flag");
  }
  // --camera_model is required with --align, and only there.
  {
    std::vector<std::string> a = args;
    a.erase(a.begin() + 1);
    expect_failure("no --camera_model", a, 2, "--align needs --camera_model");
    a = args;
    a.erase(a.begin());
    a.push_back("--board=chessboard:6x5:0.0205");
    expect_failure("--camera_model without --align",
                   a,
                   2,
                   "--camera_model is for --align");
  }
  // Files that are not there, or not files.
  {
    std::vector<std::string> a = args;
    a[1] = Flag("camera_model", folder_ / "missing.txt");
    expect_failure("missing camera model", a, 2, "missing.txt");
    a = args;
    a[1] = Flag("camera_model", folder_);
    expect_failure("camera model is a folder", a, 2, "is a folder");
    a = AlignArgs();
    a.push_back(Flag("frames", folder_ / "a.png,b.png,c.png"));
    expect_failure("missing frame", a, 2, "--frames");
  }
  // A camera_model.txt that does not parse: data (exit 1), file and line.
  {
    const fs::path bad = folder_ / "camera_model.txt";
    WriteAll(bad,
             "intrinsic: [768, 768, 320, 256]\n"
             "distortion: [0, 0, 0, 0, 0]\n"
             "quaternion: [0, 0, 0]\n"
             "origin: [0.05, 0, 0]\n");
    std::vector<std::string> a = args;
    a[1] = Flag("camera_model", bad);
    expect_failure(
        "bad camera model",
        a,
        1,
        "--camera_model: " + bad.string() + ":3: 'quaternion' has 3");
  }
  // An output that would replace an input.
  {
    fs::create_directories(folder_ / "clash" / "aligned");
    const fs::path input = folder_ / "clash" / "aligned" / "0000_combined.png";
    fs::copy_file(FramePath(frames, "rgb", 0), input);
    std::vector<std::string> a = AlignArgs();
    a[3] = Flag("out_dir", folder_ / "clash");
    a.push_back("--frames=" + input.string() + "," +
                FramePath(frames, "depth", 0).string() + "," +
                FramePath(frames, "thermal", 0).string());
    const RunResult r = RunThermal(a);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("would be overwritten"));
    EXPECT_EQ(ReadAll(input), ReadAll(FramePath(frames, "rgb", 0)));
    EXPECT_FALSE(
        fs::exists(folder_ / "clash" / "aligned" / "0000_thermal_to_rgb.png"));
  }
  // --out_dir that is a file.
  {
    WriteAll(folder_ / "file", "x");
    std::vector<std::string> a = args;
    a[3] = Flag("out_dir", folder_ / "file");
    expect_failure("out_dir is a file", a, 2, "--out_dir");
  }
  // A thermal image of another size than the first frame's: data (exit 1),
  // naming the file; the frames before it are written, none after.
  {
    const fs::path small = folder_ / "small_thermal.png";
    cv::imwrite(small.string(), cv::Mat(256, 320, CV_8UC1, cv::Scalar(9)));
    std::vector<std::string> a = AlignArgs();
    a.push_back(FramesFlag(frames, 0));
    a.push_back("--frames=" + FramePath(frames, "rgb", 1).string() + "," +
                FramePath(frames, "depth", 1).string() + "," + small.string());
    const RunResult r = RunThermal(a);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_EQ(r.out, "");  // a failure prints no summary
    EXPECT_THAT(r.err,
                HasSubstr(small.string() +
                          ": frame 1 (rgb_0001.png): the thermal image is "
                          "320x256, the camera model's 640x512"));
    EXPECT_TRUE(fs::exists(Aligned(out_, 0, "combined")));
    EXPECT_FALSE(fs::exists(Aligned(out_, 1, "combined")));
    EXPECT_FALSE(fs::exists(Aligned(out_, 1, "thermal_to_rgb")));
  }
}

}  // namespace
}  // namespace calib
