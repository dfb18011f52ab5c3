#pragma once
// Hand-eye stations from a recording (calib_handeye --bag): which images were
// taken while the arm stood still, one per stop.
//
// An image is still when base_from_gripper, looked up in the tf data, stays
// within tolerance_m (translation) and tolerance_deg (rotation) of its pose at
// the image's stamp over the whole window [stamp - window_s / 2, stamp +
// window_s / 2]: at both ends and at every tf sample inside. So a clock offset
// between camera and robot smaller than window_s / 2 cannot pair an image with
// the pose of another place, and a blurred image of a moving arm is never a
// station. Consecutive still images (by stamp) with no other image between
// them and poses within the tolerance of the first one are one stop; its
// station is the image nearest the stop's middle (the mean of its first and
// last stamps), the one farthest from the arm's start and end of motion.

#include "core/geometry/rigid3.h"
#include "core/geometry/transform_buffer.h"

#include <string>
#include <vector>

namespace calib::handeye {

struct StillOptions {
  double tolerance_m = 0.001;
  double tolerance_deg = 0.1;
  double window_s = 0.5;

  // False with *error naming the field when a value is not positive and
  // finite.
  bool Check(std::string* error) const;
};

enum class ImageMotion {
  kStill,
  kMoving,
  // The window around the stamp is not covered by the tf data (before its
  // first sample, after its last, or across a gap): neither still nor moving.
  kNoTf,
};

struct StillStations {
  // Per image, in the order of the stamps given.
  std::vector<ImageMotion> motion;
  // Per image: how far base_from_gripper moved in the window (the largest
  // translation (m) and rotation (deg) from the pose at the stamp); 0 for
  // kNoTf.
  std::vector<double> moved_m;
  std::vector<double> moved_deg;
  // Per kNoTf image, the lookup's message; empty for the others.
  std::vector<std::string> no_tf_reason;
  int num_still = 0;
  int num_moving = 0;
  int num_no_tf = 0;

  // Per stop, in time order: the images of the stop (indices into the stamps
  // given) and the one chosen as its station.
  struct Stop {
    std::vector<int> images;
    int station = -1;
  };
  std::vector<Stop> stops;
  // The stations (stops[i].station), in time order, with base_from_gripper at
  // each station's stamp.
  std::vector<int> stations;
  std::vector<Rigid3> base_from_gripper;
};

// Classifies the images at `stamps_s` (any order) against tf's
// base_frame_from_gripper_frame and groups the still ones into stops (above).
// False with *error when a frame is not in `tf` or the two are not connected
// (TransformBuffer's messages); an image outside the tf data is kNoTf, not a
// failure.
bool FindStillStations(const TransformBuffer& tf,
                       const std::string& base_frame,
                       const std::string& gripper_frame,
                       const std::vector<double>& stamps_s,
                       const StillOptions& options,
                       StillStations* out,
                       std::string* error);

}  // namespace calib::handeye
