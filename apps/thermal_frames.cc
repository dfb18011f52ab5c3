#include "apps/thermal_frames.h"

#include "core/io/image_file.h"
#include "core/io/text_parsing.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <system_error>

namespace calib {
namespace {

// Reads one image; the message names the file and what is wrong.
bool ReadImage(const std::string& what,
               const std::string& path,
               int flags,
               cv::Mat* image,
               std::string* error) {
  std::string problem;
  if (!ReadImageFile(path, flags, image, &problem)) {
    *error = path + ": cannot read the " + what + " image: " + problem;
    return false;
  }
  return true;
}

}  // namespace

std::string ImageSizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::vector<std::string> AllFramesFlags(int argc, char** argv) {
  std::vector<std::string> values;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    for (const std::string prefix : {"--frames=", "-frames="}) {
      if (arg.rfind(prefix, 0) == 0)
        values.push_back(arg.substr(prefix.size()));
    }
    if ((arg == "--frames" || arg == "-frames") && i + 1 < argc) {
      values.push_back(argv[i + 1]);
    }
  }
  return values;
}

int CheckTripletFlags(const std::vector<std::string>& frames_flags,
                      const std::string& frames_list,
                      const std::string& bag,
                      double depth_scale) {
  if (!frames_flags.empty() + !frames_list.empty() + !bag.empty() != 1) {
    return Fail(kExitUsageError,
                "give the frames with --frames=rgb,depth,thermal (repeated), "
                "with --frames_list=FILE or with --bag=FILE: one of them, not "
                "both and not neither");
  }
  if (!(depth_scale > 0.0 && std::isfinite(depth_scale))) {
    return Fail(kExitUsageError,
                "--depth_scale must be a positive number of "
                "metres per depth unit");
  }
  return kExitSuccess;
}

int ParseTriplets(const std::vector<std::string>& frames_flags,
                  const std::string& frames_list,
                  std::vector<FrameTriplet>* triplets_out,
                  std::vector<NamedPath>* inputs) {
  std::string error;
  std::vector<FrameTriplet>& triplets = *triplets_out;
  if (frames_flags.empty()) {
    std::string text;
    if (!ReadTextFile(frames_list, &text, &error)) {
      return FailOnFile(frames_list, "--frames_list: " + error);
    }
    const std::string base =
        std::filesystem::path(frames_list).parent_path().string();
    if (!ParseFrameList(text, frames_list, base, &triplets, &error)) {
      return Fail(kExitDataError, "--frames_list: " + error);
    }
  } else {
    for (const std::string& value : frames_flags) {
      FrameTriplet triplet;
      if (!ParseFrameTriplet(value, &triplet, &error)) {
        return Fail(kExitUsageError, "--frames: " + error);
      }
      triplets.push_back(triplet);
    }
  }
  // A path on the command line (--frames) that is not a file is bad usage; one
  // named in --frames_list is that file's data (exit 1, with its line).
  for (const FrameTriplet& t : triplets) {
    for (const std::string& path : {t.rgb, t.depth, t.thermal}) {
      if (t.line == 0) {
        if (const int status = CheckRegularFile("--frames", path))
          return status;
      } else if (std::error_code ec; !std::filesystem::exists(path, ec)) {
        return Fail(kExitDataError,
                    frames_list + ":" + std::to_string(t.line) + ": '" + path +
                        "' does not exist");
      }
      inputs->push_back({t.line > 0 ? frames_list + ":" + std::to_string(t.line)
                                    : std::string("--frames"),
                         path});
    }
  }
  return kExitSuccess;
}

bool ReadTripletImages(const FrameTriplet& paths,
                       cv::Mat* rgb,
                       cv::Mat* depth,
                       cv::Mat* thermal,
                       std::string* error) {
  if (!ReadImage("RGB", paths.rgb, cv::IMREAD_COLOR, rgb, error) ||
      !ReadImage("depth", paths.depth, cv::IMREAD_UNCHANGED, depth, error) ||
      !ReadImage(
          "thermal", paths.thermal, cv::IMREAD_UNCHANGED, thermal, error)) {
    return false;
  }
  if (depth->type() != CV_16UC1) {
    *error = paths.depth +
             ": the depth image must be 16-bit, one "
             "channel (a RealSense depth PNG); this one is " +
             std::to_string(8 * depth->elemSize1()) + "-bit with " +
             std::to_string(depth->channels()) +
             " channel(s) (an 8-bit depth has lost its metric values)";
    return false;
  }
  if (depth->size() != rgb->size()) {
    *error = paths.depth + ": the depth image is " +
             ImageSizeText(depth->cols, depth->rows) + ", its RGB image " +
             paths.rgb + " is " + ImageSizeText(rgb->cols, rgb->rows) +
             ": the depth must be aligned to the colour image";
    return false;
  }
  return true;
}

}  // namespace calib
