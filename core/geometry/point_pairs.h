#pragma once
// The point-pair type of registration and points-mode hand-eye (readers and writers are in
// core/io/point_pairs_io.h).

#include <Eigen/Core>

#include <string>
#include <vector>

namespace calib {

// Corresponding 3-D points in two frames: target[i] = target_from_source *
// source[i] + noise. For calibration.txt (docs/formats.md) the source is the
// camera and the target the robot, so the solution is robot_from_camera.
struct PointPairs {
  std::vector<Eigen::Vector3d> source;
  std::vector<Eigen::Vector3d> target;
  // 1-based line of each pair in the file it was read from (0 when made in
  // memory), so that reports can point at the line of an outlier.
  std::vector<int> line_numbers;
  // The file the pairs were read from ("" when made in memory).
  std::string path;

  int size() const { return static_cast<int>(source.size()); }
};

}  // namespace calib
