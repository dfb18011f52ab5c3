#pragma once

// The RGB + depth + thermal triplets calib_thermal reads, shared by its
// calibration and its --align mode (docs/calib_thermal.md): the frames flags,
// the checks of their files, and the reading of one triplet's images.

#include "apps/app_util.h"
#include "core/io/frame_list.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace calib {

// "640x480".
std::string ImageSizeText(int width, int height);

// All --frames=... values of the command line (gflags keeps only the last).
std::vector<std::string> AllFramesFlags(int argc, char** argv);

// Checks the flags that say where the triplets are and how to read their
// depth: exactly one of --frames (its values `frames_flags`), --frames_list
// and --bag, and a positive, finite --depth_scale. kExitSuccess, or the
// usage error, printed.
int CheckTripletFlags(const std::vector<std::string>& frames_flags,
                      const std::string& frames_list,
                      const std::string& bag,
                      double depth_scale);

// The triplets of the --frames values `frames_flags` or, when they are empty,
// of the --frames_list file `frames_list` (paths relative to its folder).
// Each image path is checked: one given by --frames that is not a regular
// file is bad usage (exit 2), one named in the list that does not exist is
// the list's data (exit 1, "<list>:<line>: '<path>' does not exist"). Each
// image is appended to *inputs (for OutputClash). kExitSuccess, or the
// failure's status with its message printed.
int ParseTriplets(const std::vector<std::string>& frames_flags,
                  const std::string& frames_list,
                  std::vector<FrameTriplet>* triplets,
                  std::vector<NamedPath>* inputs);

// Reads the three images of `paths`: the RGB image as colour (CV_8UC3, BGR),
// the depth and thermal images unchanged; the depth must be 16-bit with one
// channel and of the RGB image's size. False with *error naming the file and
// what is wrong ("<depth>: the depth image must be 16-bit, ...").
bool ReadTripletImages(const FrameTriplet& paths,
                       cv::Mat* rgb,
                       cv::Mat* depth,
                       cv::Mat* thermal,
                       std::string* error);

}  // namespace calib
