#pragma once

// calib_thermal --align: new RGB + depth + thermal triplets aligned with a
// saved calibration (camera_model.txt + the RGB intrinsics), each written as
// <out_dir>/aligned/NNNN_thermal_to_rgb.png and NNNN_combined.png
// (docs/calib_thermal.md, "Aligning new frames"). The flags are calib_thermal's
// (calib_thermal_main.cc defines them; this file adds --align and
// --camera_model).

#include "core/io/frame_list.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace calib {

// One triplet to align, loaded: its images and what names it in messages.
struct AlignInput {
  int index = 0;     // 0-based position in the sequence: NNNN of the outputs
  std::string name;  // "frame 3 (rgb_0003.png)"
  // The file (or source) each image came from, for messages.
  std::string rgb_source, depth_source, thermal_source;
  cv::Mat rgb, depth, thermal;  // as ReadTripletImages gives them
};

// A sequence of triplets to align, one at a time (files now; a bag later).
class AlignSource {
 public:
  virtual ~AlignSource() = default;
  // The next triplet into *input: true; false at the end (*error empty) or
  // when it cannot be loaded (*error names the file and what is wrong).
  virtual bool Next(AlignInput* input, std::string* error) = 0;
};

// The triplets of --frames / --frames_list, read one at a time.
class TripletFileSource : public AlignSource {
 public:
  explicit TripletFileSource(std::vector<FrameTriplet> triplets)
      : triplets_(std::move(triplets)) {}
  bool Next(AlignInput* input, std::string* error) override;

 private:
  std::vector<FrameTriplet> triplets_;
  size_t next_ = 0;
};

// True when --align was given.
bool AlignRequested();

// Without --align: the usage error (printed) when an --align-only flag
// (--camera_model) is given, else kExitSuccess.
int CheckNoAlignOnlyFlags();

// The --align run: checks the flags (a calibration-only flag is exit 2), the
// inputs and outputs before any work, then aligns every triplet (frames_flags:
// every --frames value, AllFramesFlags). Returns the exit status.
int RunAlign(const std::vector<std::string>& frames_flags);

}  // namespace calib
