#pragma once

#include "core/geometry/rigid3.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// One estimated transform as written to a result YAML (handeye.yaml and later
// thermal.yaml).
struct TransformRecord {
  // Frame name, `target_from_source` ("robot_from_camera").
  std::string name;
  // One line of prose, e.g. "p_in_robot = robot_from_camera * p_in_camera".
  std::string description;
  Rigid3 transform;
  // Scale s of a similarity (p_t = s R p_s + t); 1 for a rigid transform.
  double scale = 1.0;
  // 6x6 covariance of [rotation vector (rad, small rotation applied on the
  // left, in the target frame), translation (m)], when known.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  // Variance of the scale, when the scale was estimated.
  std::optional<double> scale_variance;
};

// YAML text (yaml-cpp) for `records`, one top-level map per record under its
// name:
//   robot_from_camera:
//     description: "p_in_robot = robot_from_camera * p_in_camera"
//     matrix: [[r00, r01, r02, t0], [...], [...], [0, 0, 0, 1]]   (row-major,
//     scale included) quaternion: [qx, qy, qz, qw] translation: [x, y, z]
//     (metres) scale: 1                        (only when != 1 or
//     scale_variance is set) scale_variance: v               (only when set)
//     covariance: [[...6...], ...]    (only when known; units as
//     TransformRecord) sigma_rotation_deg: [sx, sy, sz]      (only with
//     covariance: sqrt(diag[0..2]) in degrees) sigma_translation_mm: [sx, sy,
//     sz]    (only with covariance: sqrt(diag[3..5]) in mm)
// preceded by `schema_version: 1`. Numbers are written in the shortest form
// that reads back exactly (at most 17 significant digits, "0.1" rather than
// "0.10000000000000001"), with a '.' in every mantissa ("1.0e-05") so that
// YAML 1.1 readers (PyYAML) see floats too; locale independent. Record names
// must be non-empty, unique and not "schema_version" (CHECK).
std::string TransformRecordsToYaml(const std::vector<TransformRecord>& records);

// Reads what TransformRecordsToYaml wrote (the fields `matrix` or `quaternion`
// + `translation`, and `description`, `scale`, `scale_variance`, `covariance`
// when present). False with *error naming the file, the line and the key
// ("handeye.yaml:4: 'robot_from_camera.quaternion' is not a unit quaternion
// [qx, qy, qz, qw]") when the YAML is malformed or a value is missing, not
// finite or not a rotation. Checked: `schema_version` (optional) is 1; names
// are unique; the matrix is [s*R t; 0 0 0 1] with R a rotation (1e-5), the
// quaternion has unit norm (1e-5); when both `matrix` and `quaternion` +
// `translation` are given they agree (1e-6) and the latter are used (kept bit
// for bit when already unit, so a round trip is exact); scale in [1e-100,
// 1e100] (the matrix holds s*R); variances >= 0; the covariance is symmetric.
// The sigma fields and unknown keys are not read. A document with
// `schema_version` only gives zero records; an empty document is an error.
// *records is only written on success. `path` is used in messages.
bool TransformRecordsFromYaml(const std::string& yaml_text,
                              const std::string& path,
                              std::vector<TransformRecord>* records,
                              std::string* error);

}  // namespace calib
