#pragma once
// The robot-station type of AX=XB hand-eye (readers and writers are in
// core/io/station_poses_io.h).

#include "core/geometry/rigid3.h"

#include <string>
#include <vector>

namespace calib {

// One pose per station from the robot, and (optionally) one from the camera.
struct StationPoses {
  std::vector<Rigid3> base_from_gripper;
  std::vector<Rigid3>
      camera_from_target;  // same size as base_from_gripper, or empty (robot-only file)
  // 1-based line of each station in a text file; for OpenCV YAML the 1-based line of its T1_i key.
  std::vector<int> line_numbers;
  // How a user finds each station in its file: "line 12", or "T1_5/T2_5" for OpenCV YAML.
  std::vector<std::string> labels;
  std::string path;  // the file they were read from ("" when made in memory)
  int size() const { return static_cast<int>(base_from_gripper.size()); }
};

}  // namespace calib
