#include "apps/thermal_align.h"

#include "apps/app_util.h"
#include "apps/thermal_bag_input.h"
#include "apps/thermal_frames.h"
#include "core/io/atomic_file.h"
#include "core/report/number_format.h"
#include "core/report/plots.h"
#include "problems/thermal_rgb/aligner.h"

#include <gflags/gflags.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <utility>

DEFINE_bool(align,
            false,
            "Align new frames with a saved calibration instead of "
            "calibrating: each --frames / --frames_list triplet's thermal "
            "image is warped into its RGB image with --camera_model and "
            "--rgb_intrinsics, written to <out_dir>/aligned/ as "
            "NNNN_thermal_to_rgb.png and NNNN_combined.png (NNNN: the "
            "triplet's 0-based position). No board is needed.");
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
  if (!FLAGS_bag.empty()) {
    return Fail(kExitUsageError,
                "--align reads --frames or --frames_list; --bag is not "
                "supported with --align yet");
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

// Aligns every triplet of *source (the first one's sizes make the Aligner)
// and writes each one's two PNGs as one AtomicFileSet; prints a line per
// frame and the summary.
int AlignAll(const thermal_rgb::Aligner::Calibration& calibration,
             AlignSource* source) {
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
    AtomicFileSet files;
    const std::string warped_name = OutputName(input.index, "thermal_to_rgb");
    const std::string combined_name = OutputName(input.index, "combined");
    files.Add((AlignedDir() / warped_name).string(),
              EncodePng(aligned.thermal_to_rgb));
    files.Add((AlignedDir() / combined_name).string(),
              EncodePng(aligned.combined));
    if (!files.Commit(&error)) {
      return Fail(kExitUsageError, "--out_dir: " + error);
    }
    // Progress, on stderr (docs/conventions.md); the summary is the result.
    std::cerr << input.name << ": " << FormatFixed(ms, 2)
              << " ms (warp + overlay) -> "
              << (AlignedDir() / warped_name).string() << ", " << combined_name
              << "\n";
  }
  if (!error.empty()) return Fail(kExitDataError, error);
  if (num_frames == 0) return Fail(kExitUsageError, "no frames given");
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
                                   {"--frames_list", FLAGS_frames_list}};
  if (const int status = CheckInputsExist(inputs)) return status;
  if (const int status =
          CheckOutDirWritable("--out_dir", AlignedDir().string()))
    return status;
  thermal_rgb::Aligner::Calibration calibration;
  if (const int status = ReadCalibration(&calibration)) return status;
  std::vector<FrameTriplet> triplets;
  if (const int status =
          ParseTriplets(frames_flags, FLAGS_frames_list, &triplets, &inputs))
    return status;
  const std::string clash = OutputClash(AlignOutputs(triplets.size()), inputs);
  if (!clash.empty()) return Fail(kExitUsageError, clash);
  TripletFileSource source(std::move(triplets));
  return AlignAll(calibration, &source);
}

}  // namespace calib
