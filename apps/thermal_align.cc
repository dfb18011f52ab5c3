#include "apps/thermal_align.h"

#include "apps/app_util.h"
#include "apps/thermal_bag_input.h"
#include "apps/thermal_frames.h"
#include "core/detect/thermal.h"
#include "core/io/atomic_file.h"
#include "core/io/temporary_files.h"
#include "core/report/number_format.h"
#include "core/report/plots.h"
#include "problems/thermal_rgb/aligner.h"

#include <gflags/gflags.h>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

DEFINE_bool(align,
            false,
            "Align new frames with a saved calibration instead of "
            "calibrating: each --frames / --frames_list triplet's thermal "
            "image is warped into its RGB image with --camera_model and "
            "--rgb_intrinsics, written to <out_dir>/aligned/ as "
            "NNNN_thermal_to_rgb.png and NNNN_combined.png (NNNN: the "
            "triplet's 0-based position); from a --bag, every synchronised "
            "triplet into <out_dir>/aligned/combined.mp4 and "
            "thermal_to_rgb.mp4. No board is needed.");
DEFINE_string(camera_model,
              "",
              "--align: the camera_model.txt of a calibration run (thermal "
              "intrinsic, distortion, thermal_from_rgb). Required with "
              "--align.");

DECLARE_string(rgb_intrinsics);
DECLARE_string(frames_list);
DECLARE_string(out_dir);
DECLARE_double(depth_scale);
DECLARE_double(alpha);

namespace calib {
namespace {

// The flags of the calibration that mean nothing when aligning with a saved
// camera_model.txt: giving one with --align is bad usage.
constexpr const char* kCalibrationOnlyFlags[] = {"board",
                                                 "thermal_intrinsics",
                                                 "lift",
                                                 "kernel_size",
                                                 "thermal_polarity",
                                                 "fix_intrinsics",
                                                 "fix",
                                                 "loss",
                                                 "loss_scale",
                                                 "outlier_sigma",
                                                 "depth_sigma_m",
                                                 "rgb_sigma_px",
                                                 "ground_truth",
                                                 "max_frame_pictures",
                                                 "max_iterations",
                                                 "verbose",
                                                 "max_rows",
                                                 "max_report_rows"};

// True when flag `name` was set on the command line (even to its default).
bool FlagGiven(const char* name) {
  gflags::CommandLineFlagInfo info;
  return gflags::GetCommandLineFlagInfo(name, &info) && !info.is_default;
}

// The folder the aligned frames go to.
std::filesystem::path AlignedDir() {
  return std::filesystem::path(FLAGS_out_dir) / "aligned";
}

// "0003_combined.png" for index 3 and what "combined".
std::string OutputName(int index, const char* what) {
  char prefix[32];
  std::snprintf(prefix, sizeof(prefix), "%04d_", index);
  return prefix + std::string(what) + ".png";
}

// Checks the --align flags (before any file is read).
int CheckAlignFlags(const std::vector<std::string>& frames_flags) {
  for (const char* name : kCalibrationOnlyFlags) {
    if (FlagGiven(name)) {
      return Fail(kExitUsageError,
                  std::string("--") + name +
                      " is a calibration flag; --align aligns with the saved "
                      "--camera_model and needs no board: drop --" +
                      name);
    }
  }
  if (FLAGS_camera_model.empty()) {
    return Fail(kExitUsageError,
                "--align needs --camera_model=camera_model.txt (written by a "
                "calibration run)");
  }
  if (FLAGS_rgb_intrinsics.empty()) {
    return Fail(kExitUsageError,
                "--rgb_intrinsics is required (rgb_intrinsic.txt or an "
                "ost.yaml from calib_camera)");
  }
  if (const int status = CheckTripletFlags(
          frames_flags, FLAGS_frames_list, FLAGS_bag, FLAGS_depth_scale))
    return status;
  if (!FLAGS_bag.empty() && FlagGiven("rgb_info_topic")) {
    return Fail(kExitUsageError,
                "--align --bag takes the RGB camera from --rgb_intrinsics; "
                "drop --rgb_info_topic");
  }
  if (FlagGiven("thermal_info_topic")) {
    return Fail(kExitUsageError,
                "--thermal_info_topic is a calibration flag; --align takes "
                "the thermal camera from --camera_model: drop it");
  }
  if (!(FLAGS_alpha >= 0.0 && FLAGS_alpha <= 1.0)) {
    return Fail(kExitUsageError, "--alpha must be in [0, 1]");
  }
  if (FLAGS_out_dir.empty()) {
    return Fail(kExitUsageError, "--out_dir must not be empty");
  }
  return kExitSuccess;
}

// Reads the saved calibration; a failure names the flag and the file (exit 1
// for its content, 2 when it cannot be read).
int ReadCalibration(thermal_rgb::Aligner::Calibration* calibration) {
  std::string error;
  if (thermal_rgb::Aligner::ReadCalibration(
          FLAGS_camera_model, FLAGS_rgb_intrinsics, calibration, &error)) {
    return kExitSuccess;
  }
  // The message starts with the path of the file that failed.
  const bool camera_model = error.rfind(FLAGS_camera_model + ":", 0) == 0;
  const std::string& path =
      camera_model ? FLAGS_camera_model : FLAGS_rgb_intrinsics;
  return FailOnFile(
      path, (camera_model ? "--camera_model: " : "--rgb_intrinsics: ") + error);
}

// Every output of the triplets 0..num_triplets-1, for OutputClash.
std::vector<NamedPath> AlignOutputs(size_t num_triplets) {
  std::vector<NamedPath> outputs;
  for (size_t i = 0; i < num_triplets; ++i) {
    for (const char* what : {"thermal_to_rgb", "combined"}) {
      const std::string name = OutputName(static_cast<int>(i), what);
      outputs.push_back(
          {"--out_dir's aligned/" + name, (AlignedDir() / name).string()});
    }
  }
  return outputs;
}

// The file an Align error is about, by the image its message names.
const std::string& SourceOfError(const AlignInput& input,
                                 const std::string& error) {
  if (error.rfind("the RGB", 0) == 0) return input.rgb_source;
  if (error.rfind("the depth", 0) == 0) return input.depth_source;
  return input.thermal_source;
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now() - start)
      .count();
}

// Where the aligned triplets go: a PNG pair each (files) or two videos (bag).
class AlignSink {
 public:
  virtual ~AlignSink() = default;
  // Writes one aligned triplet; *written says where, for the progress line.
  // False with *error and the exit status in *status.
  virtual bool Write(const AlignInput& input,
                     const thermal_rgb::AlignedFrame& aligned,
                     std::string* written,
                     int* status,
                     std::string* error) = 0;
  // After the last triplet: false as Write.
  virtual bool Finish(int* status, std::string* error) = 0;
};

// NNNN_thermal_to_rgb.png and NNNN_combined.png per triplet, the two as one
// AtomicFileSet.
class PngSink : public AlignSink {
 public:
  bool Write(const AlignInput& input,
             const thermal_rgb::AlignedFrame& aligned,
             std::string* written,
             int* status,
             std::string* error) override {
    AtomicFileSet files;
    const std::string warped_name = OutputName(input.index, "thermal_to_rgb");
    const std::string combined_name = OutputName(input.index, "combined");
    files.Add((AlignedDir() / warped_name).string(),
              EncodePng(aligned.thermal_to_rgb));
    files.Add((AlignedDir() / combined_name).string(),
              EncodePng(aligned.combined));
    if (!files.Commit(error)) {
      *status = kExitUsageError;
      *error = "--out_dir: " + *error;
      return false;
    }
    *written = (AlignedDir() / warped_name).string() + ", " + combined_name;
    return true;
  }
  bool Finish(int*, std::string*) override { return true; }
};

// <out_dir>/aligned/combined.mp4 (the overlay) and thermal_to_rgb.mp4 (the
// warped thermal as 8-bit grey; a 16-bit one through ThermalTo8Bit, frame by
// frame), MPEG-4 part 2 ('mp4v') through OpenCV's FFmpeg back-end. Each is
// written to a temporary "aligned/.NAME.tmp.XXXXXX.mp4" (a TemporaryFile: a
// stopped process or a failure leaves none; the extension picks FFmpeg's
// container) and, after the last frame, both go into place as one
// AtomicFileSet: a failure leaves nothing.
class VideoSink : public AlignSink {
 public:
  explicit VideoSink(double fps) : fps_(fps) {}
  // Unless committed: the temporaries go, then the folders Open created (as
  // AtomicFileSet, a failed run leaves no empty folder behind).
  ~VideoSink() override {
    videos_.clear();
    if (committed_) return;
    std::error_code ec;
    for (const std::filesystem::path& folder : created_folders_)
      std::filesystem::remove(folder, ec);
  }
  bool Write(const AlignInput& input,
             const thermal_rgb::AlignedFrame& aligned,
             std::string* written,
             int* status,
             std::string* error) override {
    *status = kExitDataError;
    if (videos_.empty() && !Open(aligned.combined.size(), error)) return false;
    cv::Mat grey = aligned.thermal_to_rgb;
    if (grey.type() != CV_8UC1) {
      std::string reason;
      if (!ThermalTo8Bit(aligned.thermal_to_rgb, &grey, &reason)) {
        *error = input.thermal_source + ": " + input.name + ": " + reason;
        return false;
      }
    }
    videos_[0].writer.write(aligned.combined);
    videos_[1].writer.write(grey);
    *written = "frame " + std::to_string(input.index) + " of " +
               (AlignedDir() / "combined.mp4").string() +
               ", thermal_to_rgb.mp4";
    return true;
  }

  bool Finish(int* status, std::string* error) override {
    *status = kExitDataError;
    AtomicFileSet files;
    for (Video& video : videos_) {
      video.writer.release();
      std::ifstream in(video.temporary->path(), std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      if (bytes.str().empty()) {
        *error = video.temporary->path() + ": OpenCV wrote no video";
        return false;
      }
      files.Add((AlignedDir() / video.name).string(), bytes.str());
    }
    if (!files.Commit(error)) {
      *status = kExitUsageError;
      *error = "--out_dir: " + *error;
      return false;
    }
    committed_ = true;
    return true;  // the temporaries go with the Videos
  }

 private:
  struct Video {
    std::string name;
    std::unique_ptr<TemporaryFile> temporary;
    cv::VideoWriter writer;
  };

  bool Open(const cv::Size& size, std::string* error) {
    std::error_code ec;
    for (std::filesystem::path folder = AlignedDir();
         !folder.empty() && !std::filesystem::exists(folder, ec);
         folder = folder.parent_path()) {
      created_folders_.push_back(folder);  // the deepest first
    }
    std::filesystem::create_directories(AlignedDir(), ec);
    videos_.resize(2);
    videos_[0].name = "combined.mp4";
    videos_[1].name = "thermal_to_rgb.mp4";
    for (Video& video : videos_) {
      const std::string stem = video.name.substr(0, video.name.size() - 4);
      video.temporary = std::make_unique<TemporaryFile>(
          (AlignedDir() / ("." + stem + ".tmp.XXXXXX.mp4")).string(), 4);
      if (!video.temporary->ok()) {
        *error = "--out_dir: cannot create a temporary in '" +
                 AlignedDir().string() + "': " + std::strerror(errno);
        return false;
      }
      ::close(video.temporary->fd());
      const bool colour = &video == &videos_[0];
      try {
        video.writer.open(video.temporary->path(),
                          cv::CAP_FFMPEG,
                          cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                          fps_,
                          size,
                          colour);
      } catch (const cv::Exception&) {
      }
      if (!video.writer.isOpened()) {
        *error =
            "--align --bag: OpenCV's FFmpeg writer cannot write an "
            "MPEG-4 ('mp4v') video to '" +
            video.temporary->path() + "' (an OpenCV built without FFmpeg?)";
        return false;
      }
    }
    return true;
  }

  double fps_;
  std::vector<Video> videos_;  // combined, thermal_to_rgb
  std::vector<std::filesystem::path> created_folders_;
  bool committed_ = false;
};

// Aligns every triplet of *source (the first one's sizes make the Aligner)
// and writes each through *sink; prints a line per frame and the summary.
int AlignAll(const thermal_rgb::Aligner::Calibration& calibration,
             AlignSource* source,
             AlignSink* sink) {
  thermal_rgb::AlignerOptions options;
  options.depth_scale_m = FLAGS_depth_scale;
  options.alpha = FLAGS_alpha;
  std::optional<thermal_rgb::Aligner> aligner;
  double setup_ms = 0.0, total_ms = 0.0, max_ms = 0.0;
  int num_frames = 0;
  std::string error;
  AlignInput input;
  while (source->Next(&input, &error)) {
    if (!aligner) {
      const auto start = std::chrono::steady_clock::now();
      aligner = thermal_rgb::Aligner::FromCalibration(
          calibration,
          Eigen::Vector2i(input.rgb.cols, input.rgb.rows),
          Eigen::Vector2i(input.thermal.cols, input.thermal.rows),
          options,
          &error);
      if (!aligner) {
        return Fail(kExitDataError,
                    input.name + " sets the image sizes: " + error);
      }
      setup_ms = MillisecondsSince(start);
    }
    thermal_rgb::AlignedFrame aligned;
    const auto start = std::chrono::steady_clock::now();
    if (!aligner->Align(
            input.rgb, input.depth, input.thermal, &aligned, &error)) {
      return Fail(
          kExitDataError,
          SourceOfError(input, error) + ": " + input.name + ": " + error);
    }
    const double ms = MillisecondsSince(start);
    total_ms += ms;
    max_ms = std::max(max_ms, ms);
    ++num_frames;
    std::string written;
    int status = kExitSuccess;
    if (!sink->Write(input, aligned, &written, &status, &error)) {
      return Fail(status, error);
    }
    // Progress, on stderr (docs/conventions.md); the summary is the result.
    std::cerr << input.name << ": " << FormatFixed(ms, 2)
              << " ms (warp + overlay) -> " << written << "\n";
  }
  if (!error.empty()) return Fail(kExitDataError, error);
  if (num_frames == 0) return Fail(kExitUsageError, "no frames given");
  int status = kExitSuccess;
  if (!sink->Finish(&status, &error)) return Fail(status, error);
  const Eigen::Vector2i& rgb_size = aligner->warper().rgb().image_size;
  const Eigen::Vector2i& thermal_size = aligner->warper().thermal().image_size;
  std::cout << "aligned " << num_frames << " frame(s) ("
            << ImageSizeText(rgb_size.x(), rgb_size.y()) << " RGB, "
            << ImageSizeText(thermal_size.x(), thermal_size.y())
            << " thermal): warp + overlay mean "
            << FormatFixed(total_ms / num_frames, 2) << " ms, max "
            << FormatFixed(max_ms, 2)
            << " ms per frame (the RGB rays precomputed once in "
            << FormatFixed(setup_ms, 2) << " ms); wrote "
            << AlignedDir().string() << "/\n";
  return kExitSuccess;
}

// The synchronised triplets of a bag, decoded one at a time.
class BagAlignSource : public AlignSource {
 public:
  explicit BagAlignSource(ThermalBagTriplets* triplets) : triplets_(triplets) {}
  bool Next(AlignInput* input, std::string* error) override {
    error->clear();
    if (next_ >= triplets_->size()) return false;
    ThermalBagFrame frame;
    const std::size_t k = next_++;
    if (!triplets_->Read(k, &frame, error)) return false;
    AlignInput loaded;
    loaded.index = static_cast<int>(k);
    loaded.name = frame.name;
    loaded.rgb_source = frame.rgb_label;
    loaded.depth_source = frame.depth_label;
    loaded.thermal_source = frame.thermal_label;
    loaded.rgb = std::move(frame.rgb);
    loaded.depth = std::move(frame.depth);
    loaded.thermal = std::move(frame.thermal);
    *input = std::move(loaded);
    return true;
  }

 private:
  ThermalBagTriplets* triplets_;
  std::size_t next_ = 0;
};

// The videos' frame rate: 1 / the median spacing of the triplets' RGB stamps
// (a recording's rate, whatever frames no triplet took), within [1, 120]
// fps; 1 fps for a single triplet.
double VideoFrameRate(const ThermalBagTriplets& triplets) {
  std::vector<double> spacings_s;
  for (std::size_t k = 1; k < triplets.size(); ++k) {
    spacings_s.push_back(triplets.rgb_stamp_s(k) - triplets.rgb_stamp_s(k - 1));
  }
  if (spacings_s.empty()) return 1.0;
  std::nth_element(spacings_s.begin(),
                   spacings_s.begin() + spacings_s.size() / 2,
                   spacings_s.end());
  const double median_s = spacings_s[spacings_s.size() / 2];
  if (!(median_s > 0)) return 120.0;
  return std::clamp(1.0 / median_s, 1.0, 120.0);
}

// --align --bag after the flags and the calibration: every synchronised
// triplet of the bag into the two videos.
int AlignBag(const thermal_rgb::Aligner::Calibration& calibration,
             const std::vector<NamedPath>& inputs) {
  std::vector<NamedPath> outputs;
  for (const char* name : {"combined.mp4", "thermal_to_rgb.mp4"}) {
    outputs.push_back({std::string("--out_dir's aligned/") + name,
                       (AlignedDir() / name).string()});
  }
  const std::string clash = OutputClash(outputs, inputs);
  if (!clash.empty()) return Fail(kExitUsageError, clash);
  if (!cv::videoio_registry::hasBackend(cv::CAP_FFMPEG)) {
    return Fail(kExitDataError,
                "--align --bag writes MP4 videos through OpenCV's FFmpeg "
                "back-end, and this OpenCV has none (see "
                "cv::getBuildInformation()); align --frames instead");
  }
  std::string error;
  std::unique_ptr<Bag> bag = OpenBag(FLAGS_bag, &error);
  if (!bag) {
    return Fail(BagSupportBuiltIn() ? kExitDataError : kExitUsageError,
                "--bag: " + error);
  }
  ThermalBagOptions options;
  options.rgb_topic = FLAGS_rgb_topic;
  options.depth_topic = FLAGS_depth_topic;
  options.thermal_topic = FLAGS_thermal_topic;
  options.max_sync_dt_s = FLAGS_max_sync_dt;
  options.depth_unit_m = FLAGS_depth_scale;
  ThermalBagTriplets triplets;
  std::vector<std::string> log;
  const bool paired = triplets.Open(bag.get(), options, &log, &error);
  for (const std::string& line : log) std::cerr << line << "\n";
  if (!paired) return Fail(kExitDataError, error);
  const double fps = VideoFrameRate(triplets);
  BagAlignSource source(&triplets);
  VideoSink sink(fps);
  const int status = AlignAll(calibration, &source, &sink);
  if (status == kExitSuccess) {
    std::cout << "videos combined.mp4 and thermal_to_rgb.mp4: "
              << triplets.size() << " frames at " << FormatFixed(fps, 3)
              << " fps (the median spacing of the triplets' RGB stamps)\n";
  }
  return status;
}

}  // namespace

bool TripletFileSource::Next(AlignInput* input, std::string* error) {
  error->clear();
  if (next_ >= triplets_.size()) return false;
  const FrameTriplet& paths = triplets_[next_];
  AlignInput loaded;
  loaded.index = static_cast<int>(next_);
  loaded.name = "frame " + std::to_string(next_) + " (" +
                std::filesystem::path(paths.rgb).filename().string() + ")";
  loaded.rgb_source = paths.rgb;
  loaded.depth_source = paths.depth;
  loaded.thermal_source = paths.thermal;
  ++next_;
  if (!ReadTripletImages(
          paths, &loaded.rgb, &loaded.depth, &loaded.thermal, error)) {
    return false;
  }
  *input = std::move(loaded);
  return true;
}

bool AlignRequested() { return FLAGS_align; }

int CheckNoAlignOnlyFlags() {
  if (FlagGiven("camera_model")) {
    return Fail(kExitUsageError,
                "--camera_model is for --align (aligning new frames with a "
                "saved calibration); a calibration run takes a guess of the "
                "thermal camera with --thermal_intrinsics");
  }
  return kExitSuccess;
}

int RunAlign(const std::vector<std::string>& frames_flags) {
  if (const int status = CheckAlignFlags(frames_flags)) return status;
  std::vector<NamedPath> inputs = {{"--camera_model", FLAGS_camera_model},
                                   {"--rgb_intrinsics", FLAGS_rgb_intrinsics},
                                   {"--frames_list", FLAGS_frames_list},
                                   {"--bag", FLAGS_bag}};
  if (const int status = CheckInputsExist(inputs)) return status;
  if (const int status =
          CheckOutDirWritable("--out_dir", AlignedDir().string()))
    return status;
  thermal_rgb::Aligner::Calibration calibration;
  if (const int status = ReadCalibration(&calibration)) return status;
  if (!FLAGS_bag.empty()) return AlignBag(calibration, inputs);
  std::vector<FrameTriplet> triplets;
  if (const int status =
          ParseTriplets(frames_flags, FLAGS_frames_list, &triplets, &inputs))
    return status;
  const std::string clash = OutputClash(AlignOutputs(triplets.size()), inputs);
  if (!clash.empty()) return Fail(kExitUsageError, clash);
  TripletFileSource source(std::move(triplets));
  PngSink sink;
  return AlignAll(calibration, &source, &sink);
}

}  // namespace calib
