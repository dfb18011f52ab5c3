#include "problems/thermal_rgb/lifting.h"

#include "core/optim/robust_scale.h"
#include "core/report/number_format.h"
#include "core/solvers/homography.h"
#include "core/solvers/pnp.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

namespace calib::thermal_rgb {
namespace {

// The ray of an RGB pixel scaled to z = 1 (so that depth * ray is the point),
// or std::nullopt where the model cannot unproject it or it points backwards.
std::optional<Eigen::Vector3d> RayAtUnitDepth(const CameraSpec& camera,
                                              const Eigen::Vector2d& pixel) {
  Eigen::Vector3d ray;
  if (!Unproject(camera.type, camera.params.data(), pixel, &ray) ||
      !(ray.z() > 1e-9)) {
    return std::nullopt;
  }
  return Eigen::Vector3d(ray / ray.z());
}

// The board outline in RGB pixels: the inner-corner grid grown by `margin`
// squares, through a homography from grid coordinates (column, row) to
// normalized image coordinates, so the lens model is respected at the four
// outline corners. Empty when the corners cannot be unprojected.
std::vector<Eigen::Vector2d> BoardOutline(
    const CameraSpec& camera,
    int cols,
    int rows,
    const std::vector<Eigen::Vector2d>& corners,
    double margin) {
  std::vector<Eigen::Vector2d> grid, normalized;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto ray = RayAtUnitDepth(camera, corners[r * cols + c]);
      if (!ray) return {};
      grid.emplace_back(c, r);
      normalized.push_back(ray->head<2>());
    }
  }
  std::string why;
  const auto h = EstimateHomography(grid, normalized, &why);
  if (!h) return {};
  const double lo = -margin;
  const double hi_c = cols - 1 + margin;
  const double hi_r = rows - 1 + margin;
  std::vector<Eigen::Vector2d> outline;
  for (const Eigen::Vector2d& g : {Eigen::Vector2d(lo, lo),
                                   Eigen::Vector2d(hi_c, lo),
                                   Eigen::Vector2d(hi_c, hi_r),
                                   Eigen::Vector2d(lo, hi_r)}) {
    const Eigen::Vector3d x = *h * g.homogeneous();
    if (!(x.z() != 0.0)) return {};
    Eigen::Vector2d pixel;
    const Eigen::Vector3d p(x.x() / x.z(), x.y() / x.z(), 1.0);
    if (!Project(camera.type, camera.params.data(), p, &pixel)) return {};
    outline.push_back(pixel);
  }
  return outline;
}

struct Plane {
  Eigen::Vector3d normal;
  double offset = 0.0;
  double Distance(const Eigen::Vector3d& p) const {
    return std::abs(normal.dot(p) + offset);
  }
};

// Least-squares plane through points (the centroid and the direction of
// least spread), normal towards the camera (offset > 0).
Plane FitPlane(const std::vector<Eigen::Vector3d>& points,
               const std::vector<int>& indices) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : indices) mean += points[i];
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int i : indices) {
    const Eigen::Vector3d d = points[i] - mean;
    scatter += d * d.transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter, Eigen::ComputeFullU);
  Plane plane;
  plane.normal = svd.matrixU().col(2);
  plane.offset = -plane.normal.dot(mean);
  if (plane.offset < 0.0) {
    plane.normal = -plane.normal;
    plane.offset = -plane.offset;
  }
  return plane;
}

double InlierDistance(const LiftOptions& options, const Eigen::Vector3d& p) {
  return std::max(options.plane_inlier_min_m,
                  options.plane_inlier_fraction * p.z());
}

// Points within max(InlierDistance, floor_m) of the plane.
std::vector<int> Inliers(const LiftOptions& options,
                         const std::vector<Eigen::Vector3d>& points,
                         const Plane& plane,
                         double floor_m = 0.0) {
  std::vector<int> inliers;
  for (size_t i = 0; i < points.size(); ++i) {
    if (plane.Distance(points[i]) <=
        std::max(floor_m, InlierDistance(options, points[i]))) {
      inliers.push_back(static_cast<int>(i));
    }
  }
  return inliers;
}

// RANSAC over 3-point planes (fixed seed, 300 draws), then three
// least-squares refits on the inliers; *noise_floor_m gets the final inlier
// distance floor (3 robust sigmas). Fails (std::nullopt) with fewer than 3 points or no
// plane with 3 inliers.
std::optional<Plane> RobustPlane(const LiftOptions& options,
                                 const std::vector<Eigen::Vector3d>& points,
                                 double* noise_floor_m) {
  *noise_floor_m = 0.0;
  if (points.size() < 3) return std::nullopt;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> pick(0,
                                          static_cast<int>(points.size()) - 1);
  std::optional<Plane> best;
  size_t best_count = 0;
  for (int draw = 0; draw < 300; ++draw) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d& b = points[pick(rng)];
    const Eigen::Vector3d& c = points[pick(rng)];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-12)) continue;
    Plane plane{n.normalized(), 0.0};
    plane.offset = -plane.normal.dot(a);
    const size_t count = Inliers(options, points, plane).size();
    if (count > best_count) {
      best_count = count;
      best = plane;
    }
  }
  if (!best || best_count < 3) return std::nullopt;
  // Least-squares refits; the inlier distance grows to 3 robust sigmas of the
  // depth noise (1.4826 MAD of the inliers' signed distances) when the noise is larger
  // than the option's distance, so that the fit is not a truncated one.
  for (int round = 0; round < 3; ++round) {
    const std::vector<int> inliers =
        Inliers(options, points, *best, *noise_floor_m);
    if (inliers.size() < 3) return std::nullopt;
    best = FitPlane(points, inliers);
    // The MAD over the current inliers (over all points, glare or background
    // inside the outline would inflate it and let themselves back in).
    std::vector<double> signed_distances;
    for (int i : inliers) {
      signed_distances.push_back(best->normal.dot(points[i]) + best->offset);
    }
    const double median = Median(signed_distances);
    for (double& d : signed_distances) d = std::abs(d - median);
    *noise_floor_m = 3.0 * 1.4826 * Median(std::move(signed_distances));
  }
  return best;
}

}  // namespace

std::string LiftMethodName(LiftMethod method) {
  return method == LiftMethod::kPlane ? "plane" : "window";
}

std::optional<LiftMethod> LiftMethodFromName(std::string_view name) {
  if (name == "plane") return LiftMethod::kPlane;
  if (name == "window") return LiftMethod::kWindow;
  return std::nullopt;
}

bool LiftOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(depth_scale_m > 0.0 && std::isfinite(depth_scale_m))) {
    return fail("depth_scale_m must be a positive number");
  }
  if (kernel_size < 1 || kernel_size > 51 || kernel_size % 2 == 0) {
    return fail("kernel_size must be odd, 1 to 51");
  }
  if (!(outline_margin_squares >= 0.0 && outline_margin_squares <= 1.0)) {
    return fail("outline_margin_squares must be in [0, 1]");
  }
  if (!(plane_inlier_min_m > 0.0 && std::isfinite(plane_inlier_min_m)) ||
      !(plane_inlier_fraction >= 0.0 && plane_inlier_fraction < 1.0)) {
    return fail("plane inlier distances must be positive");
  }
  if (min_plane_pixels < 3) return fail("min_plane_pixels must be >= 3");
  return true;
}

LiftResult LiftCorners(const CameraSpec& rgb,
                       const cv::Mat& depth,
                       int cols,
                       int rows,
                       const std::vector<Eigen::Vector2d>& rgb_corners,
                       const LiftOptions& options) {
  std::string error;
  CHECK(options.Check(&error)) << error;
  CHECK_EQ(static_cast<size_t>(cols) * rows, rgb_corners.size());
  CHECK_EQ(depth.type(), CV_16UC1);
  CHECK_EQ(depth.cols, rgb.image_size.x());
  CHECK_EQ(depth.rows, rgb.image_size.y());

  LiftResult result;
  const size_t n = rgb_corners.size();
  result.p_in_rgb.assign(n, std::nullopt);

  // The plane, for kPlane and (when it can be had) for kWindow too.
  const std::vector<Eigen::Vector2d> outline = BoardOutline(
      rgb, cols, rows, rgb_corners, options.outline_margin_squares);
  std::string plane_failure;
  if (outline.size() == 4) {
    cv::Mat mask = cv::Mat::zeros(depth.size(), CV_8UC1);
    std::vector<cv::Point> polygon;
    for (const Eigen::Vector2d& p : outline) {
      polygon.emplace_back(static_cast<int>(std::lround(p.x())),
                           static_cast<int>(std::lround(p.y())));
    }
    cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
    const int inside = cv::countNonZero(mask);
    // At most ~20000 points: every stride-th row and column.
    const int stride =
        std::max(1, static_cast<int>(std::ceil(std::sqrt(inside / 20000.0))));
    std::vector<Eigen::Vector3d> points;
    int valid = 0;
    for (int v = 0; v < depth.rows; v += 1) {
      const uint16_t* d = depth.ptr<uint16_t>(v);
      const uint8_t* m = mask.ptr<uint8_t>(v);
      for (int u = 0; u < depth.cols; ++u) {
        if (!m[u] || d[u] == 0) continue;
        ++valid;
        if (v % stride != 0 || u % stride != 0) continue;
        const auto ray = RayAtUnitDepth(rgb, Eigen::Vector2d(u, v));
        if (ray) points.push_back(*ray * (d[u] * options.depth_scale_m));
      }
    }
    if (valid < options.min_plane_pixels) {
      plane_failure = "no usable depth inside the board outline (" +
                      std::to_string(valid) + " of " + std::to_string(inside) +
                      " pixels have depth, at least " +
                      std::to_string(options.min_plane_pixels) + " needed)";
    } else if (double floor_m = 0.0;
               const auto plane = RobustPlane(options, points, &floor_m)) {
      BoardPlane board;
      board.normal = plane->normal;
      board.offset_m = plane->offset;
      board.num_pixels = valid;
      board.outline_px = outline;
      const std::vector<int> inliers =
          Inliers(options, points, *plane, floor_m);
      double ss = 0.0;
      for (int i : inliers) ss += std::pow(plane->Distance(points[i]), 2);
      board.rms_m = inliers.empty() ? 0.0 : std::sqrt(ss / inliers.size());
      // Inliers were counted on the subsample: scale back to all pixels.
      board.num_inliers = static_cast<int>(
          std::lround(static_cast<double>(inliers.size()) * valid /
                      std::max<size_t>(points.size(), 1)));
      result.plane = board;
    } else {
      plane_failure = "no plane fits the depth inside the board outline (" +
                      std::to_string(valid) + " pixels with depth)";
    }
  } else {
    plane_failure = "the board outline could not be computed from the corners";
  }

  for (size_t i = 0; i < n; ++i) {
    const auto ray = RayAtUnitDepth(rgb, rgb_corners[i]);
    if (!ray) continue;
    if (options.method == LiftMethod::kPlane) {
      if (!result.plane) continue;
      const double along = result.plane->normal.dot(*ray);
      // z of the intersection: normal . (z ray) + offset = 0.
      const double z = along != 0.0 ? -result.plane->offset_m / along : -1.0;
      if (z > 0.0 && std::isfinite(z)) result.p_in_rgb[i] = *ray * z;
      continue;
    }
    // kWindow.
    const int u = static_cast<int>(std::lround(rgb_corners[i].x()));
    const int v = static_cast<int>(std::lround(rgb_corners[i].y()));
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
    double z = depth.at<uint16_t>(v, u);
    if (z == 0.0) {
      const int half = options.kernel_size / 2;
      double sum = 0.0;
      int count = 0;
      for (int y = std::max(0, v - half);
           y <= std::min(depth.rows - 1, v + half);
           ++y) {
        for (int x = std::max(0, u - half);
             x <= std::min(depth.cols - 1, u + half);
             ++x) {
          const uint16_t d = depth.at<uint16_t>(y, x);
          if (d != 0) {
            sum += d;
            ++count;
          }
        }
      }
      if (count == 0) continue;
      z = sum / count;
      ++result.num_filled;
    }
    result.p_in_rgb[i] = *ray * (z * options.depth_scale_m);
  }
  for (const auto& p : result.p_in_rgb) result.num_dropped += !p.has_value();
  if (result.num_dropped == static_cast<int>(n)) {
    result.failure =
        options.method == LiftMethod::kPlane && !plane_failure.empty()
            ? plane_failure
            : "no corner has depth (window " +
                  std::to_string(options.kernel_size) + " px)";
  }
  return result;
}

LiftAgreement CompareLiftWithRgbPose(
    const CameraSpec& rgb,
    const PlanarBoard& board,
    const std::vector<Eigen::Vector2d>& rgb_px,
    const std::vector<std::optional<Eigen::Vector3d>>& p_in_rgb) {
  CHECK_EQ(rgb_px.size(), p_in_rgb.size());
  CHECK_EQ(static_cast<int>(rgb_px.size()), board.NumCorners());
  LiftAgreement agreement;
  std::vector<Eigen::Vector3d> board_points;
  for (int i = 0; i < board.NumCorners(); ++i)
    board_points.push_back(board.Point3(i));
  const std::optional<Rigid3> rgb_from_board =
      SolvePnP(rgb, board_points, rgb_px, nullptr);
  if (!rgb_from_board) return agreement;
  std::vector<Eigen::Vector3d> lifted, predicted;
  for (size_t i = 0; i < p_in_rgb.size(); ++i) {
    if (!p_in_rgb[i]) continue;
    lifted.push_back(*p_in_rgb[i]);
    predicted.push_back(*rgb_from_board * board_points[i]);
  }
  agreement.num_points = static_cast<int>(lifted.size());
  if (lifted.size() < 4) return agreement;
  double sum_squares = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < lifted.size(); ++i) {
    sum_squares += (lifted[i] - predicted[i]).squaredNorm();
    centroid += lifted[i];
  }
  centroid /= static_cast<double>(lifted.size());
  agreement.rms_distance_m = std::sqrt(sum_squares / lifted.size());
  Eigen::Vector3d board_centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : board_points) board_centre += p;
  board_centre /= static_cast<double>(board_points.size());
  agreement.board_distance_m = (*rgb_from_board * board_centre).norm();
  // The lifted points' plane: the direction of least spread.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : lifted)
    scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const Eigen::Vector3d lifted_normal = eigen.eigenvectors().col(0);
  const Eigen::Vector3d pnp_normal =
      rgb_from_board->rotation.toRotationMatrix().col(2);
  agreement.normal_angle_deg =
      std::acos(std::min(1.0, std::abs(lifted_normal.dot(pnp_normal)))) *
      180.0 / M_PI;
  agreement.ok = true;
  return agreement;
}

void DropFramesWhoseDepthDisagrees(const CameraSpec& rgb,
                                   const PlanarBoard& board,
                                   std::vector<FrameObservations>* frames,
                                   std::vector<int>* indices,
                                   std::vector<std::string>* dropped,
                                   std::vector<std::string>* agreements) {
  CHECK_EQ(frames->size(), indices->size());
  std::vector<FrameObservations> kept;
  std::vector<int> kept_indices;
  for (size_t k = 0; k < frames->size(); ++k) {
    FrameObservations& o = (*frames)[k];
    const LiftAgreement agreement =
        CompareLiftWithRgbPose(rgb, board, o.rgb_px, o.p_in_rgb);
    const double max_rms_m =
        kMaxLiftRmsFractionOfDistance * agreement.board_distance_m;
    if (agreement.ok && (agreement.normal_angle_deg > kMaxLiftAngleDeg ||
                         agreement.rms_distance_m > max_rms_m)) {
      dropped->push_back(
          o.name +
          ": the depth does not show the board the RGB image shows: "
          "the lifted board is " +
          FormatFixed(agreement.normal_angle_deg, 1) + " deg from and " +
          FormatFixed(agreement.rms_distance_m * 1e3, 1) +
          " mm (RMS) off the board its RGB corners give (at most " +
          FormatFixed(kMaxLiftAngleDeg, 0) + " deg and " +
          FormatFixed(max_rms_m * 1e3, 1) + " mm, 3 % of its " +
          FormatFixed(agreement.board_distance_m, 2) +
          " m): is the depth image aligned to the colour image, of the same "
          "moment, and --rgb_intrinsics the colour camera's?");
      continue;
    }
    if (agreement.ok) {
      agreements->push_back(
          o.name + ": depth agrees with the RGB pose to " +
          FormatFixed(agreement.normal_angle_deg, 2) + " deg, " +
          FormatFixed(agreement.rms_distance_m * 1e3, 2) + " mm RMS");
    }
    kept.push_back(std::move(o));
    kept_indices.push_back((*indices)[k]);
  }
  *frames = std::move(kept);
  *indices = std::move(kept_indices);
}

}  // namespace calib::thermal_rgb
