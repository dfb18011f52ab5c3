#include "problems/intrinsics/view_checks.h"

#include "core/optim/robust_scale.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace calib::intrinsics {
namespace {

std::string Fixed(double value, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

}  // namespace

double MinBoardDepthM(const Rigid3& camera_from_board,
                      const std::vector<Eigen::Vector2d>& p_on_board) {
  double z = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : p_on_board)
    z = std::min(z,
                 (camera_from_board * Eigen::Vector3d(p.x(), p.y(), 0.0)).z());
  return z;
}

double ViewingAngleDeg(const Rigid3& camera_from_board,
                       const std::vector<Eigen::Vector2d>& p_on_board) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : p_on_board) centroid += p;
  if (!p_on_board.empty()) centroid /= static_cast<double>(p_on_board.size());
  const Eigen::Vector3d ray =
      camera_from_board * Eigen::Vector3d(centroid.x(), centroid.y(), 0.0);
  const Eigen::Vector3d normal =
      camera_from_board.rotation * Eigen::Vector3d::UnitZ();
  if (!(ray.norm() > 0.0)) return 90.0;
  const double c = std::min(1.0, std::abs(normal.dot(ray)) / ray.norm());
  return std::acos(c) * 180.0 / M_PI;
}

std::optional<UnseenCorner> FirstUnseenCorner(
    CameraModelType model,
    const std::vector<double>& params,
    const Rigid3& camera_from_board,
    const std::vector<Eigen::Vector2d>& p_on_board) {
  // Unproject inverts a seen pixel to ~1e-12 rad; past the fold it returns
  // the other branch's direction, or fails.
  constexpr double kSameDirectionRad = 1e-6;
  // A perspective model sees exactly what it projects (Z > 0): its round trip
  // (a Newton solve per corner, 6 % of a 1000-view least-squares solve) is
  // left out.
  const bool perspective =
      VisitCameraModel(model, [](auto m) { return decltype(m)::kPerspective; });
  for (const Eigen::Vector2d& p : p_on_board) {
    const Eigen::Vector3d q =
        camera_from_board * Eigen::Vector3d(p.x(), p.y(), 0.0);
    UnseenCorner corner;
    corner.z_m = q.z();
    corner.incidence_deg = std::atan2(q.head<2>().norm(), q.z()) * 180.0 / M_PI;
    Eigen::Vector2d pixel;
    if (!Project(model, params.data(), q, &pixel)) return corner;
    if (perspective) continue;
    Eigen::Vector3d ray;
    const bool inverted = Unproject(model, params.data(), pixel, &ray);
    const double angle =
        inverted ? std::atan2(ray.cross(q).norm(), ray.dot(q)) : M_PI;
    if (!(angle <= kSameDirectionRad)) {
      corner.folds_back = true;
      return corner;
    }
  }
  return std::nullopt;
}

std::string BehindCameraMessage(const std::string& view_name,
                                const UnseenCorner& corner,
                                CameraModelType model,
                                const std::string& when) {
  if (corner.z_m <= 0.0 && !corner.folds_back) {
    return view_name + ": the board is behind the camera " + when +
           " (a corner at z = " + Fixed(corner.z_m, 3) +
           " m in the camera frame" +
           (corner.incidence_deg > 90.0
                ? ", " + Fixed(corner.incidence_deg, 1) +
                      " deg from the optical axis, where the " +
                      CameraModelName(model) + " model does not see"
                : std::string()) +
           "): an implausible pose, view dropped";
  }
  return view_name + ": a board corner is " + Fixed(corner.incidence_deg, 1) +
         " deg from the optical axis " + when + ", where the " +
         CameraModelName(model) + " model " +
         (corner.folds_back ? "folds back (two directions share its pixel)"
                            : "does not see") +
         ": an implausible pose, view dropped";
}

std::vector<std::string> ViewWarnings(
    const std::vector<ViewStats>& views,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board) {
  std::vector<std::string> out;
  for (size_t v = 0; v < views.size() && v < p_on_board.size(); ++v) {
    const double angle =
        ViewingAngleDeg(views[v].camera_from_board, p_on_board[v]);
    if (angle > kMaxViewingAngleDeg)
      out.push_back(views[v].name + ": the board is seen edge-on (its normal " +
                    Fixed(angle, 1) + " deg from the viewing ray, more than " +
                    Fixed(kMaxViewingAngleDeg, 0) +
                    " deg): its corners barely constrain the lens; check the "
                    "detection");
  }
  std::vector<double> rms;
  for (const ViewStats& s : views) rms.push_back(s.inlier_rms_error_px);
  if (rms.size() < 3) return out;
  const double median = Median(rms);
  const double bound = std::max(kFarViewRmsRatio * median, kMinFarViewRmsPx);
  for (const ViewStats& s : views) {
    if (!(s.inlier_rms_error_px > bound)) continue;
    out.push_back(s.name +
                  ": its corners fit the model far worse than the other "
                  "views' (inlier RMS " +
                  Fixed(s.inlier_rms_error_px, 3) + " px, " +
                  Fixed(s.inlier_rms_error_px / std::max(median, 1e-300), 1) +
                  " times the median view's " + Fixed(median, 3) +
                  " px): they disagree with the board's geometry (a bent or "
                  "mis-sized board, a misdetection)");
  }
  return out;
}

}  // namespace calib::intrinsics
