#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/rigid3.h"

namespace calib {

// One estimated transform as written to a result YAML (handeye.yaml and later thermal.yaml).
struct TransformRecord {
  // Frame name, `target_from_source` ("robot_from_camera").
  std::string name;
  // One line of prose, e.g. "p_in_robot = robot_from_camera * p_in_camera".
  std::string description;
  Rigid3 transform;
  // Scale s of a similarity (p_t = s R p_s + t); 1 for a rigid transform.
  double scale = 1.0;
  // 6x6 covariance of [rotation vector (rad, small rotation applied on the left, in the
  // target frame), translation (m)], when known.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  // Variance of the scale, when the scale was estimated.
  std::optional<double> scale_variance;
};

// YAML text (yaml-cpp) for `records`, one top-level map per record under its name:
//   robot_from_camera:
//     description: "p_in_robot = robot_from_camera * p_in_camera"
//     matrix: [[r00, r01, r02, t0], [...], [...], [0, 0, 0, 1]]   (row-major, scale included)
//     quaternion: [qx, qy, qz, qw]
//     translation: [x, y, z]          (metres)
//     scale: 1                        (only when != 1 or scale_variance is set)
//     covariance: [[...6...], ...]    (only when known; units as TransformRecord)
//     sigma_rotation_deg: [sx, sy, sz]
//     sigma_translation_mm: [sx, sy, sz]
// preceded by `schema_version: 1`. Numbers are written with 17 significant digits, so they read
// back exactly.
std::string TransformRecordsToYaml(const std::vector<TransformRecord>& records);

// Reads what TransformRecordsToYaml wrote (the fields `matrix` or `quaternion` + `translation`,
// and `covariance` when present). False with *error naming the file and key when the YAML is
// malformed or a value is missing, not finite or not a rotation. `path` is used in messages.
bool TransformRecordsFromYaml(const std::string& yaml_text,
                              const std::string& path,
                              std::vector<TransformRecord>* records,
                              std::string* error);

}  // namespace calib
