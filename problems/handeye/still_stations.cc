#include "problems/handeye/still_stations.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace calib::handeye {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0; }

// How far `pose` is from `reference`: translation (m) and rotation (deg).
void Distance(const Rigid3& reference,
              const Rigid3& pose,
              double* moved_m,
              double* moved_deg) {
  *moved_m = (pose.translation - reference.translation).norm();
  *moved_deg =
      RotationAngleBetween(reference.rotation, pose.rotation) * kRadToDeg;
}

}  // namespace

bool StillOptions::Check(std::string* error) const {
  if (!PositiveFinite(tolerance_m)) {
    *error = "the still tolerance in metres must be positive";
    return false;
  }
  if (!PositiveFinite(tolerance_deg)) {
    *error = "the still tolerance in degrees must be positive";
    return false;
  }
  if (!PositiveFinite(window_s)) {
    *error = "the still window must be positive (seconds)";
    return false;
  }
  return true;
}

bool FindStillStations(const TransformBuffer& tf,
                       const std::string& base_frame,
                       const std::string& gripper_frame,
                       const std::vector<double>& stamps_s,
                       const StillOptions& options,
                       StillStations* out,
                       std::string* error) {
  *out = StillStations();
  if (!tf.CanConnect(base_frame, gripper_frame, error)) return false;
  const size_t n = stamps_s.size();
  out->motion.assign(n, ImageMotion::kNoTf);
  out->moved_m.assign(n, 0.0);
  out->moved_deg.assign(n, 0.0);
  out->no_tf_reason.assign(n, "");
  std::vector<Rigid3> poses(n);

  const double half_s = 0.5 * options.window_s;
  for (size_t k = 0; k < n; ++k) {
    const double t = stamps_s[k];
    std::string why;
    if (!tf.Lookup(base_frame, gripper_frame, t, &poses[k], &why)) {
      out->no_tf_reason[k] = why;
      ++out->num_no_tf;
      continue;
    }
    // The window's ends and every sample inside: the interpolated chain is
    // nearly geodesic between samples, so its extremes are at these stamps.
    std::vector<double> probes;
    if (!tf.SampleStamps(
            base_frame, gripper_frame, t - half_s, t + half_s, &probes, error))
      return false;
    probes.push_back(t - half_s);
    probes.push_back(t + half_s);
    bool covered = true;
    for (const double probe : probes) {
      Rigid3 pose;
      if (!tf.Lookup(base_frame, gripper_frame, probe, &pose, &why)) {
        covered = false;
        break;
      }
      double moved_m, moved_deg;
      Distance(poses[k], pose, &moved_m, &moved_deg);
      out->moved_m[k] = std::max(out->moved_m[k], moved_m);
      out->moved_deg[k] = std::max(out->moved_deg[k], moved_deg);
    }
    if (!covered) {
      out->no_tf_reason[k] = "the still window around the stamp: " + why;
      out->moved_m[k] = out->moved_deg[k] = 0.0;
      ++out->num_no_tf;
      continue;
    }
    const bool still = out->moved_m[k] < options.tolerance_m &&
                       out->moved_deg[k] < options.tolerance_deg;
    out->motion[k] = still ? ImageMotion::kStill : ImageMotion::kMoving;
    ++(still ? out->num_still : out->num_moving);
  }

  // Stops: runs of still images in time order.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return stamps_s[a] < stamps_s[b];
  });
  StillStations::Stop stop;
  const auto close_stop = [&]() {
    if (stop.images.empty()) return;
    const double middle_s =
        0.5 * (stamps_s[stop.images.front()] + stamps_s[stop.images.back()]);
    stop.station = stop.images.front();
    for (const int k : stop.images) {
      if (std::abs(stamps_s[k] - middle_s) <
          std::abs(stamps_s[stop.station] - middle_s))
        stop.station = k;
    }
    out->stations.push_back(stop.station);
    out->base_from_gripper.push_back(poses[stop.station]);
    out->stops.push_back(std::move(stop));
    stop = StillStations::Stop();
  };
  for (const int k : order) {
    if (out->motion[k] != ImageMotion::kStill) {
      close_stop();
      continue;
    }
    if (!stop.images.empty()) {
      double moved_m, moved_deg;
      Distance(poses[stop.images.front()], poses[k], &moved_m, &moved_deg);
      if (moved_m >= options.tolerance_m || moved_deg >= options.tolerance_deg)
        close_stop();
    }
    stop.images.push_back(k);
  }
  close_stop();
  return true;
}

}  // namespace calib::handeye
