#pragma once
// The report of a hand-eye calibration from poses (docs/handeye.md).
#include "core/geometry/station_poses.h"
#include "core/io/transform_yaml.h"
#include "core/report/report.h"
#include "problems/handeye/handeye_types.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib::handeye {

struct ReportOptions {
  // Ground truth of X and Y, when known (synthetic data).
  std::optional<Rigid3> truth_x;
  std::optional<Rigid3> truth_y;
  // Extra closed forms shown next to ours (e.g. OpenCV's, --compare_opencv).
  std::vector<Estimate> others;
  std::string title;
  std::string command_line;
  std::vector<std::pair<std::string, std::string>> inputs;
};

// One unknown as presented: its name ("gripper_from_camera"), its meaning in
// words, the refined 4x4 and the record for handeye.yaml (covariance in deg/mm
// convention of core/io/transform_yaml.h: rotation vector of a left
// correction (rad), translation (m)).
struct PresentedPose {
  std::string name;
  std::string
      direction;  // "p_in_gripper = gripper_from_camera * p_in_camera: ..."
  Eigen::Matrix4d matrix;
  TransformRecord record;
};

// The camera's transform first (gripper_from_camera for eye_in_hand,
// base_from_camera for eye_to_hand), then the other unknown.
std::vector<PresentedPose> PresentPoses(const Result& result,
                                        const Estimate& estimate);

// Names of X and Y for a setup: {"gripper_from_camera", "base_from_target"} or
// {"gripper_from_target", "base_from_camera"}.
std::pair<std::string, std::string> UnknownNames(HandEyeSetup setup);

// Where a user finds station i (0-based) of `poses`: "path:12" for a text
// file's "line 12" label, "path:12 (station 3)" or "path:40 (T1_5/T2_5)"
// otherwise, the label alone for poses made in memory. The outliers and the
// consistency warnings name stations so.
std::string StationPlace(const StationPoses& poses, int i);

// The report: both unknowns (kept closed form vs refined, 1-sigma, truth),
// every closed form in a table, metrics, per-station residuals labelled as in
// the file, outliers, warnings (diversity, direction, closed form far from the
// refined result), solver runs, and the pictures (residual per station, 3-D
// sketch of the stations and the estimated frames).
Report MakeReport(const StationPoses& poses,
                  const Result& result,
                  const ReportOptions& options);

}  // namespace calib::handeye
