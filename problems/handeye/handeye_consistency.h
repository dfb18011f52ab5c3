#pragma once
// Up-front consistency checks of hand-eye stations, before any solve
// (docs/handeye.md, "Consistency checks"). A X = X B conjugates the robot
// motion A_ij and the camera motion B_ij of two stations, so both rotate by
// the same angle whatever X is: a station whose motions rotate by other angles
// on the robot than in the camera is wrong, and when most motions disagree the
// two inputs do not belong together. The lengths of the motions tell
// translations in the wrong unit.
#include "core/geometry/rigid3.h"
#include "core/geometry/station_poses.h"
#include "core/solvers/hand_eye.h"

#include <string>
#include <vector>

namespace calib::handeye {

struct ConsistencyOptions {
  // A station is inconsistent when the median over its motion pairs of
  // |angle(A_ij) - angle(B_ij)| exceeds both station_sigmas x the robust
  // sigma of the angle differences of all pairs and station_floor_deg (which
  // keeps noise-free data from flagging rounding).
  double station_sigmas = 5.0;
  double station_floor_deg = 1.0;
  // The inputs do not belong together (exit 1 in calib_handeye) when the
  // median |angle difference| over all pairs exceeds inputs_disagree_deg, or
  // when more than max_inconsistent_fraction of the stations are inconsistent.
  double inputs_disagree_deg = 5.0;
  double max_inconsistent_fraction = 0.5;
  // A station whose median motion length to the other stations (robot, or
  // camera) exceeds this is implausible for a rig (m): mm given as m?
  double max_motion_m = 100.0;
};

struct StationConsistency {
  int num_pairs = 0;  // motion pairs this station is in
  // Over those pairs, of angle(A_ij) - angle(B_ij) (deg): the median of its
  // absolute value, the signed median, and how many are positive (the robot
  // rotating more).
  double median_abs_angle_diff_deg = 0.0;
  double median_angle_diff_deg = 0.0;
  int num_robot_larger = 0;
  bool inconsistent = false;
  // Median length of its motions to the other stations (m).
  double median_robot_motion_m = 0.0;
  double median_camera_motion_m = 0.0;
  bool robot_motion_implausible = false;
  bool camera_motion_implausible = false;
};

struct Consistency {
  int num_pairs = 0;
  // Robust sigma (deg) of angle(A_ij) - angle(B_ij) over all pairs (the
  // median absolute deviation / 0.6745), and the median of its absolute value.
  double noise_deg = 0.0;
  double median_abs_angle_diff_deg = 0.0;
  std::vector<StationConsistency> stations;  // input order
  int num_inconsistent = 0;
  int num_implausible_motion = 0;
  bool inputs_disagree = false;  // past the bounds above
  ConsistencyOptions options;    // the bounds used
};

// The checks over the motion pairs of SelectMotionPairs (all pairs up to 200
// stations, a fixed number per station above), none skipped for small
// rotation. Angles and motion lengths do not depend on which way either
// input is inverted (the direction check tells those apart). Nothing is
// flagged with fewer than 3 stations.
Consistency CheckConsistency(HandEyeSetup setup,
                             const std::vector<Rigid3>& base_from_gripper,
                             const std::vector<Rigid3>& camera_from_target,
                             const ConsistencyOptions& options = {});

// One warning per inconsistent station and per implausible motion length
// (naming the station by its place in `poses`, handeye_report.h's
// StationPlace), at most max_listed of each kind and then a count of the rest.
std::vector<std::string> ConsistencyWarnings(const Consistency& check,
                                             const StationPoses& poses,
                                             int max_listed = 10);

// Why the inputs do not belong together; "" when check.inputs_disagree is
// false.
std::string ConsistencyFailure(const Consistency& check);

}  // namespace calib::handeye
