#include "problems/handeye/handeye_consistency.h"

#include "core/optim/robust_scale.h"
#include "problems/handeye/handeye_report.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace calib::handeye {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

std::string Fixed(double value, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

// The rotation angle of a motion (deg).
double AngleDeg(const Rigid3& motion) {
  return RotationVectorFromQuaternion(motion.rotation).norm() * kDegPerRad;
}

}  // namespace

Consistency CheckConsistency(HandEyeSetup setup,
                             const std::vector<Rigid3>& a,
                             const std::vector<Rigid3>& b,
                             const ConsistencyOptions& options) {
  CHECK_EQ(a.size(), b.size());
  Consistency check;
  check.options = options;
  const int n = static_cast<int>(a.size());
  check.stations.resize(n);
  if (n < 3) return check;
  std::vector<Rigid3> c(n);
  for (int i = 0; i < n; ++i) c[i] = StationC(setup, b[i]);
  MotionPairOptions pair_options;
  pair_options.min_rotation_deg = 0.0;  // every pair tells its angle
  const std::vector<MotionPair> pairs =
      SelectMotionPairs(a, c, pair_options, nullptr);
  check.num_pairs = static_cast<int>(pairs.size());
  if (pairs.empty()) return check;

  // Per pair: the angle difference and the two motion lengths (|A_ij|'s
  // translation is |t_A_i - t_A_j|, the same for C).
  std::vector<std::vector<double>> diffs(n), robot_m(n), camera_m(n);
  std::vector<double> all;
  all.reserve(pairs.size());
  for (const MotionPair& p : pairs) {
    const double d = AngleDeg(p.a) - AngleDeg(p.b);
    all.push_back(d);
    const double ra = p.a.translation.norm(), rb = p.b.translation.norm();
    for (const int k : {p.i, p.j}) {
      diffs[k].push_back(d);
      robot_m[k].push_back(ra);
      camera_m[k].push_back(rb);
    }
  }
  const double center = Median(all);
  std::vector<double> abs_all(all.size()), deviation(all.size());
  for (size_t k = 0; k < all.size(); ++k) {
    abs_all[k] = std::abs(all[k]);
    deviation[k] = std::abs(all[k] - center);
  }
  check.noise_deg = RobustSigma1d(deviation);
  check.median_abs_angle_diff_deg = Median(abs_all);
  const double station_bound = std::max(
      options.station_sigmas * check.noise_deg, options.station_floor_deg);
  for (int i = 0; i < n; ++i) {
    StationConsistency& s = check.stations[i];
    s.num_pairs = static_cast<int>(diffs[i].size());
    if (s.num_pairs == 0) continue;
    std::vector<double> abs_d(diffs[i].size());
    for (size_t k = 0; k < diffs[i].size(); ++k) {
      abs_d[k] = std::abs(diffs[i][k]);
      s.num_robot_larger += diffs[i][k] > 0.0;
    }
    s.median_abs_angle_diff_deg = Median(abs_d);
    s.median_angle_diff_deg = Median(diffs[i]);
    s.inconsistent =
        s.num_pairs >= 2 && s.median_abs_angle_diff_deg > station_bound;
    check.num_inconsistent += s.inconsistent;
    s.median_robot_motion_m = Median(robot_m[i]);
    s.median_camera_motion_m = Median(camera_m[i]);
    s.robot_motion_implausible = s.median_robot_motion_m > options.max_motion_m;
    s.camera_motion_implausible =
        s.median_camera_motion_m > options.max_motion_m;
    check.num_implausible_motion +=
        s.robot_motion_implausible || s.camera_motion_implausible;
  }
  check.inputs_disagree =
      check.median_abs_angle_diff_deg > options.inputs_disagree_deg ||
      check.num_inconsistent > options.max_inconsistent_fraction * n;
  return check;
}

std::vector<std::string> ConsistencyWarnings(const Consistency& check,
                                             const StationPoses& poses,
                                             int max_listed) {
  std::vector<std::string> out;
  int listed = 0;
  for (size_t i = 0; i < check.stations.size(); ++i) {
    const StationConsistency& s = check.stations[i];
    if (!s.inconsistent) continue;
    if (listed++ >= max_listed) continue;
    // The way the angles differ is named when 3 in 4 of the pairs agree on
    // it.
    const int robot_larger = s.num_robot_larger;
    const int camera_larger = s.num_pairs - s.num_robot_larger;
    const std::string place = StationPlace(poses, static_cast<int>(i));
    const std::string size = Fixed(s.median_abs_angle_diff_deg, 2) + " deg";
    std::string what;
    if (4 * robot_larger >= 3 * s.num_pairs)
      what = "rotate " + size + " more on the robot than in the camera";
    else if (4 * camera_larger >= 3 * s.num_pairs)
      what = "rotate " + size + " more in the camera than on the robot";
    else
      what = "rotate by angles that differ by " + size +
             " between the robot and the camera";
    out.push_back(
        place + ": its motions to the other stations " + what +
        " (median |difference| over " + std::to_string(s.num_pairs) +
        " pairs, the robot's larger in " + std::to_string(robot_larger) +
        "; noise " + Fixed(check.noise_deg, 3) +
        " deg): AX = XB needs equal angles, so this station's robot or "
        "camera pose is wrong (checked before the solve)");
  }
  if (listed > max_listed)
    out.push_back(std::to_string(listed - max_listed) +
                  " more stations whose motions' rotation angles disagree "
                  "between robot and camera (report.json lists the outliers "
                  "of the solve)");
  listed = 0;
  for (size_t i = 0; i < check.stations.size(); ++i) {
    const StationConsistency& s = check.stations[i];
    if (!s.robot_motion_implausible && !s.camera_motion_implausible) continue;
    if (listed++ >= max_listed) continue;
    std::string what;
    if (s.robot_motion_implausible)
      what = "robot " + Fixed(s.median_robot_motion_m, 1) + " m";
    if (s.camera_motion_implausible)
      what += std::string(what.empty() ? "" : ", ") + "camera " +
              Fixed(s.median_camera_motion_m, 1) + " m";
    out.push_back(StationPlace(poses, static_cast<int>(i)) +
                  ": its motions to the other stations are " + what +
                  " long (median over " + std::to_string(s.num_pairs) +
                  " pairs), more than " + Fixed(check.options.max_motion_m, 0) +
                  " m: implausible for a rig (translations in mm given as m?)");
  }
  if (listed > max_listed)
    out.push_back(std::to_string(listed - max_listed) +
                  " more stations with motions longer than " +
                  Fixed(check.options.max_motion_m, 0) + " m");
  return out;
}

std::string ConsistencyFailure(const Consistency& check) {
  if (!check.inputs_disagree) return "";
  const int n = static_cast<int>(check.stations.size());
  const ConsistencyOptions& o = check.options;
  std::string why;
  if (check.median_abs_angle_diff_deg > o.inputs_disagree_deg)
    why = "the angles differ by a median " +
          Fixed(check.median_abs_angle_diff_deg, 2) + " deg over " +
          std::to_string(check.num_pairs) + " motion pairs (bound " +
          Fixed(o.inputs_disagree_deg, 1) + " deg; noise " +
          Fixed(check.noise_deg, 3) + " deg)";
  else
    why = std::to_string(check.num_inconsistent) + " of " + std::to_string(n) +
          " stations have motions whose angles disagree (bound: " +
          Fixed(100.0 * o.max_inconsistent_fraction, 0) +
          " % of the stations; median difference " +
          Fixed(check.median_abs_angle_diff_deg, 2) + " deg over " +
          std::to_string(check.num_pairs) + " pairs)";
  return "the robot and camera poses do not belong together: AX = XB needs "
         "each motion between two stations to rotate by the same angle on "
         "the robot and in the camera, but " +
         why +
         "; check that both are of the same run, in the same order, in the "
         "frames the flags say (base_from_gripper, camera_from_target) and "
         "with rotations in the expected unit";
}

}  // namespace calib::handeye
