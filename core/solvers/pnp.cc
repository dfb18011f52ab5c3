#include "core/solvers/pnp.h"

#include <glog/logging.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <limits>

namespace calib {

std::optional<Rigid3> SolvePnP(const CameraSpec& camera,
                               const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector2d>& pixels,
                               double* rms_px) {
  CHECK_EQ(points.size(), pixels.size());
  if (points.size() < 4) return std::nullopt;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> normalized;
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d ray;
    if (!Unproject(camera.type, camera.params.data(), pixels[i], &ray) ||
        !(ray.z() > 1e-9)) {
      return std::nullopt;  // outside the lens' invertible part, or >= 90 deg
    }
    object.emplace_back(points[i].x(), points[i].y(), points[i].z());
    normalized.emplace_back(ray.x() / ray.z(), ray.y() / ray.z());
  }
  // SQPnP alone can land in a wrong minimum on a planar board (measured: a
  // noise-free frame 12.6 deg off at 2.7 px RMS while the truth fits to
  // 1e-11 px), so IPPE (planar points) and OpenCV's iterative solve start too;
  // each is refined by LM on the rays and the one with the lowest pixel RMS
  // is kept (ties to the earlier method, so results are deterministic).
  const cv::Matx33d identity = cv::Matx33d::eye();
  std::optional<Rigid3> best;
  double best_ss = std::numeric_limits<double>::infinity();
  for (const int method :
       {cv::SOLVEPNP_SQPNP, cv::SOLVEPNP_IPPE, cv::SOLVEPNP_ITERATIVE}) {
    cv::Mat rvec, tvec;
    try {
      if (!cv::solvePnP(object,
                        normalized,
                        identity,
                        cv::noArray(),
                        rvec,
                        tvec,
                        false,
                        method)) {
        continue;
      }
      cv::solvePnPRefineLM(
          object, normalized, identity, cv::noArray(), rvec, tvec);
    } catch (const cv::Exception&) {
      continue;  // IPPE refuses points that are not planar
    }
    const Eigen::Vector3d r(
        rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
    const Eigen::Vector3d t(
        tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    if (!r.allFinite() || !t.allFinite()) continue;
    const Rigid3 pose(QuaternionFromRotationVector(r), t);
    double ss = 0.0;
    for (size_t i = 0; i < points.size() && std::isfinite(ss); ++i) {
      Eigen::Vector2d pixel;
      if (!Project(camera.type, camera.params.data(), pose * points[i], &pixel))
        ss = std::numeric_limits<double>::infinity();
      else
        ss += (pixel - pixels[i]).squaredNorm();
    }
    if (ss < best_ss) {
      best_ss = ss;
      best = pose;
    }
  }
  if (!best) return std::nullopt;
  if (rms_px) *rms_px = std::sqrt(best_ss / (2.0 * points.size()));
  return best;
}

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

CornerOrderPnP SolveOneOrder(
    const CameraSpec& camera,
    const std::vector<std::optional<Eigen::Vector3d>>& points,
    const std::vector<std::optional<Eigen::Vector2d>>& pixels,
    bool reversed) {
  const int n = static_cast<int>(points.size());
  CornerOrderPnP out;
  std::vector<Eigen::Vector3d> used_points;
  for (int i = 0; i < n; ++i) {
    const std::optional<Eigen::Vector2d>& pixel =
        pixels[reversed ? n - 1 - i : i];
    if (!points[i] || !pixel) continue;
    out.corners.push_back(i);
    used_points.push_back(*points[i]);
    out.pixels.push_back(*pixel);
  }
  double rms_px = 0.0;
  out.camera_from_points = SolvePnP(camera, used_points, out.pixels, &rms_px);
  if (out.camera_from_points) {
    out.rms_px = rms_px;
    out.angle_deg = out.camera_from_points->RotationVector().norm() * kRadToDeg;
  }
  return out;
}

}  // namespace

CornerOrdersPnP SolvePnPBothCornerOrders(
    const CameraSpec& camera,
    const std::vector<std::optional<Eigen::Vector3d>>& points,
    const std::vector<std::optional<Eigen::Vector2d>>& pixels) {
  CHECK_EQ(points.size(), pixels.size());
  CornerOrdersPnP out;
  out.as_detected = SolveOneOrder(camera, points, pixels, false);
  out.reversed = SolveOneOrder(camera, points, pixels, true);
  return out;
}

}  // namespace calib
