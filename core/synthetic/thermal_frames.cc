#include "core/synthetic/thermal_frames.h"

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>

namespace calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

// Unproject(Project(p)) must give p's direction to this angle (rad), as in
// board_images.cc: far below a pixel, far above Newton's round-off.
constexpr double kRoundTripAngleTol = 1e-6;

// Half-width (deg) of the jitter of each frame's tilt axis around its turn.
constexpr double kTiltAxisJitterDeg = 15.0;

bool CheckCamera(const CameraSpec& camera, std::string* reason) {
  if (static_cast<int>(camera.params.size()) != NumParams(camera.type)) {
    *reason = CameraModelName(camera.type) + " needs " +
              std::to_string(NumParams(camera.type)) + " parameters, got " +
              std::to_string(camera.params.size());
    return false;
  }
  for (const double p : camera.params) {
    if (!std::isfinite(p)) {
      *reason = "parameters must be finite";
      return false;
    }
  }
  if (!(camera.params[0] > 0.0 && camera.params[1] > 0.0)) {
    *reason = "fx and fy must be positive";
    return false;
  }
  if (camera.image_size.x() < 16 || camera.image_size.x() > 8192 ||
      camera.image_size.y() < 16 || camera.image_size.y() > 8192) {
    *reason = "image size must be in [16, 8192] px on each side";
    return false;
  }
  return true;
}

// The board's extent on its plane (m): squares plus margin.
struct BoardExtent {
  Eigen::Vector2d lo;
  Eigen::Vector2d hi;
};

BoardExtent Extent(const ThermalFrameOptions& options) {
  const PlanarBoard& board = options.board;
  const double s = board.square_m;
  const double m = options.margin_squares * s;
  return {Eigen::Vector2d(-s - m, -s - m),
          Eigen::Vector2d(board.cols * s + m, board.rows * s + m)};
}

// Whether the board at camera_from_board is fully in view of `camera`: the
// outline of the board (squares and margin, sampled densely, as distortion
// bends it) in front of the camera and inside the image, the camera on the
// board's front side (board z < 0 in the board frame), and every inner corner
// at least options.border_margin_px inside the image and round-tripping
// through the model.
bool BoardInView(const CameraSpec& camera,
                 const ThermalFrameOptions& options,
                 const Rigid3& camera_from_board) {
  const double margin_px = options.border_margin_px;
  const double max_x = camera.image_size.x() - 1.0;
  const double max_y = camera.image_size.y() - 1.0;
  if (!(camera_from_board.Inverse().translation.z() < 0.0)) return false;
  // Whether p_in_camera is in front of the camera and projects at least
  // `margin` px inside the image, at *pixel.
  const auto in_view = [&](const Eigen::Vector3d& p_in_camera,
                           double margin,
                           Eigen::Vector2d* pixel) {
    return p_in_camera.z() > 0.0 &&
           Project(camera.type, camera.params.data(), p_in_camera, pixel) &&
           pixel->x() >= margin && pixel->x() <= max_x - margin &&
           pixel->y() >= margin && pixel->y() <= max_y - margin;
  };
  for (const Eigen::Vector3d& p_on_board : BoardCornerPoints3(options.board)) {
    const Eigen::Vector3d p_in_camera = camera_from_board * p_on_board;
    Eigen::Vector2d pixel;
    if (!in_view(p_in_camera, margin_px, &pixel)) return false;
    Eigen::Vector3d ray;
    if (!Unproject(camera.type, camera.params.data(), pixel, &ray)) {
      return false;
    }
    if (!(ray.normalized().dot(p_in_camera.normalized()) >
          std::cos(kRoundTripAngleTol))) {
      return false;
    }
  }
  const BoardExtent extent = Extent(options);
  constexpr int kSamplesPerEdge = 24;
  for (int k = 0; k <= kSamplesPerEdge; ++k) {
    const double f = static_cast<double>(k) / kSamplesPerEdge;
    const double x = extent.lo.x() + f * (extent.hi.x() - extent.lo.x());
    const double y = extent.lo.y() + f * (extent.hi.y() - extent.lo.y());
    for (const Eigen::Vector3d& p_on_board :
         {Eigen::Vector3d(x, extent.lo.y(), 0),
          Eigen::Vector3d(x, extent.hi.y(), 0),
          Eigen::Vector3d(extent.lo.x(), y, 0),
          Eigen::Vector3d(extent.hi.x(), y, 0)}) {
      Eigen::Vector2d pixel;
      if (!in_view(camera_from_board * p_on_board, 0.0, &pixel)) return false;
    }
  }
  return true;
}

// A zero-depth disc on the board plane (m).
struct Disc {
  Eigen::Vector2d center;
  double radius = 0.0;
};

// The rays (x, y, 1) of the RGB pixel centres, row-major; NaN x where the
// model cannot unproject the pixel or the ray does not point forward.
std::vector<Eigen::Vector2d> PixelRays(const CameraSpec& rgb) {
  std::vector<Eigen::Vector2d> rays(static_cast<size_t>(rgb.image_size.x()) *
                                    rgb.image_size.y());
  size_t index = 0;
  for (int v = 0; v < rgb.image_size.y(); ++v) {
    for (int u = 0; u < rgb.image_size.x(); ++u, ++index) {
      Eigen::Vector3d ray;
      if (Unproject(rgb.type, rgb.params.data(), Eigen::Vector2d(u, v), &ray) &&
          ray.z() > 0.0) {
        rays[index] = ray.head<2>() / ray.z();
      } else {
        rays[index].setConstant(std::numeric_limits<double>::quiet_NaN());
      }
    }
  }
  return rays;
}

// The depth image (see RenderDepth) with the pixels whose ray hits the board
// inside one of `holes` set to 0. Noise is drawn (row-major) only for pixels
// with a surface, before the holes are applied.
cv::Mat DepthImage(const CameraSpec& rgb,
                   const std::vector<Eigen::Vector2d>& rays,
                   const Rigid3& rgb_from_board,
                   const ThermalFrameOptions& options,
                   const std::vector<Disc>& holes,
                   std::mt19937_64* rng) {
  CHECK(options.depth_noise_m == 0.0 || rng != nullptr);
  const Eigen::Matrix3d r = rgb_from_board.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = rgb_from_board.translation;
  const Eigen::Vector3d normal = r.col(2);
  const double normal_dot_t = normal.dot(t);
  const BoardExtent extent = Extent(options);
  std::normal_distribution<double> noise(0.0, options.depth_noise_m);

  cv::Mat depth(rgb.image_size.y(), rgb.image_size.x(), CV_16UC1);
  size_t index = 0;
  for (int v = 0; v < depth.rows; ++v) {
    uint16_t* row = depth.ptr<uint16_t>(v);
    for (int u = 0; u < depth.cols; ++u, ++index) {
      row[u] = 0;
      const Eigen::Vector2d& xy = rays[index];
      if (std::isnan(xy.x())) continue;
      const Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
      // The ray s * (x, y, 1) meets the board plane n . (p - t) = 0 at
      // s = n . t / n . ray; as the ray's z is 1, s is the depth z.
      double z = 0.0;
      bool on_board = false;
      Eigen::Vector2d q = Eigen::Vector2d::Zero();
      const double denominator = normal.dot(ray);
      const double s = normal_dot_t / denominator;
      if (std::isfinite(s) && s > 0.0) {
        q = (r.transpose() * (s * ray - t)).head<2>();
        on_board = q.x() >= extent.lo.x() && q.x() < extent.hi.x() &&
                   q.y() >= extent.lo.y() && q.y() < extent.hi.y();
      }
      if (on_board) {
        z = s;
      } else if (options.background_depth_m > 0.0) {
        z = options.background_depth_m;
      } else {
        continue;
      }
      if (options.depth_noise_m > 0.0) z += noise(*rng);
      if (on_board) {
        bool in_hole = false;
        for (const Disc& hole : holes) {
          if ((q - hole.center).squaredNorm() < hole.radius * hole.radius) {
            in_hole = true;
            break;
          }
        }
        if (in_hole) continue;
      }
      const double units = std::round(z / options.depth_unit_m);
      // 0 is "no depth"; a surface nearer than half a unit still reads 1.
      if (units <= 65535.0) {
        row[u] = static_cast<uint16_t>(std::max(units, 1.0));
      }
    }
  }
  return depth;
}

}  // namespace

bool CheckThermalRig(const ThermalRig& rig, std::string* error) {
  std::string reason;
  if (!CheckCamera(rig.rgb, &reason)) {
    reason = "rgb: " + reason;
  } else if (!CheckCamera(rig.thermal, &reason)) {
    reason = "thermal: " + reason;
  } else if (!rig.thermal_from_rgb.rotation.coeffs().allFinite() ||
             !rig.thermal_from_rgb.translation.allFinite() ||
             !(std::abs(rig.thermal_from_rgb.rotation.norm() - 1.0) < 1e-6)) {
    reason = "thermal_from_rgb must be finite with a unit quaternion";
  }
  if (reason.empty()) return true;
  if (error != nullptr) *error = reason;
  return false;
}

ThermalRig DefaultThermalRig() {
  ThermalRig rig;
  rig.rgb.type = CameraModelType::kPinhole;
  rig.rgb.params = {612.71576, 612.72723, 323.80862, 238.39876};
  rig.rgb.image_size = Eigen::Vector2i(640, 480);
  rig.thermal.type = CameraModelType::kRadtan5;
  rig.thermal.params = {
      768.0, 767.5, 321.3, 250.7, -0.35, 0.12, 0.001, -0.0005, 0.0};
  rig.thermal.image_size = Eigen::Vector2i(640, 512);
  // The thermal camera's centre in the RGB frame: 4.5 cm right (+x), 1 cm up
  // (-y), 0.3 cm back. Toe-in: turned 4 deg about y towards the RGB camera's
  // axis (points in front of the RGB camera move to +x in the thermal
  // image's frame, i.e. towards its centre), 1 deg about x, 0.5 deg about z.
  const Eigen::Quaterniond thermal_from_rgb_rotation =
      QuaternionFromRotationVector(Eigen::Vector3d(1.0, 4.0, 0.5) * kDegToRad);
  const Eigen::Vector3d thermal_center_in_rgb(0.045, -0.010, -0.003);
  rig.thermal_from_rgb =
      Rigid3(thermal_from_rgb_rotation,
             -(thermal_from_rgb_rotation * thermal_center_in_rgb));
  return rig;
}

bool ThermalFrameOptions::Check(std::string* error) const {
  std::string reason;
  const auto in = [](double value, double lo, double hi) {
    return value >= lo && value <= hi;
  };
  if (board.cols < 2 || board.rows < 2 || board.cols > 1000 ||
      board.rows > 1000) {
    reason = "board: cols and rows must be in [2, 1000]";
  } else if (!(board.square_m > 0.0 && board.square_m <= 10.0)) {
    reason = "board: square_m must be in (0, 10]";
  } else if (!in(margin_squares, 0.0, 100.0)) {
    reason = "margin_squares must be in [0, 100]";
  } else if (num_frames < 1 || num_frames > 10000) {
    reason = "num_frames must be in [1, 10000]";
  } else if (!(min_distance_m > 0.0 && max_distance_m >= min_distance_m &&
               max_distance_m <= 50.0)) {
    reason =
        "min_distance_m and max_distance_m must satisfy 0 < min <= max "
        "<= 50";
  } else if (!(min_tilt_deg >= 0.0 && max_tilt_deg >= min_tilt_deg &&
               max_tilt_deg < 80.0)) {
    reason = "min_tilt_deg and max_tilt_deg must satisfy 0 <= min <= max < 80";
  } else if (!in(max_roll_deg, 0.0, 40.0)) {
    reason = "max_roll_deg must be in [0, 40]";
  } else if (!in(border_margin_px, 0.0, 1000.0)) {
    reason = "border_margin_px must be in [0, 1000]";
  } else if (max_attempts_per_frame < 1) {
    reason = "max_attempts_per_frame must be at least 1";
  } else if (supersampling < 1 || supersampling > 16) {
    reason = "supersampling must be in [1, 16]";
  } else if (!in(rgb_blur_sigma_px, 0.0, 100.0) ||
             !in(thermal_blur_sigma_px, 0.0, 100.0)) {
    reason = "rgb_blur_sigma_px and thermal_blur_sigma_px must be in [0, 100]";
  } else if (!in(rgb_noise_sigma, 0.0, 255.0) ||
             !in(thermal_noise_sigma, 0.0, 255.0)) {
    reason = "rgb_noise_sigma and thermal_noise_sigma must be in [0, 255]";
  } else if (!in(thermal_rim_width_squares, 0.0, margin_squares)) {
    reason = "thermal_rim_width_squares must be in [0, margin_squares]";
  } else if (!in(depth_noise_m, 0.0, 0.1)) {
    reason = "depth_noise_m must be in [0, 0.1]";
  } else if (!in(depth_unit_m, 1e-5, 0.1)) {
    reason = "depth_unit_m must be in [1e-5, 0.1]";
  } else if (!(background_depth_m == 0.0 ||
               in(background_depth_m, max_distance_m + 0.2, 60.0))) {
    reason = "background_depth_m must be 0 or in [max_distance_m + 0.2, 60]";
  } else if (!in(depth_blob_fraction, 0.0, 1.0)) {
    reason = "depth_blob_fraction must be in [0, 1]";
  } else if (!(depth_blob_radius_squares > 0.0 &&
               depth_blob_radius_squares <= 5.0)) {
    reason = "depth_blob_radius_squares must be in (0, 5]";
  } else if (num_corner_holes < 0 ||
             num_corner_holes > board.cols * board.rows) {
    reason = "num_corner_holes must be in [0, cols * rows]";
  } else if (!(corner_hole_radius_squares > 0.0 &&
               corner_hole_radius_squares <= 0.5)) {
    reason = "corner_hole_radius_squares must be in (0, 0.5]";
  } else {
    for (const double level : {rgb_black_level,
                               rgb_white_level,
                               rgb_background_level,
                               thermal_black_square_level,
                               thermal_white_square_level,
                               thermal_margin_level,
                               thermal_rim_level,
                               thermal_background_level}) {
      if (!in(level, 0.0, 255.0)) reason = "grey levels must be in [0, 255]";
    }
  }
  if (reason.empty()) return true;
  if (error != nullptr) *error = reason;
  return false;
}

BoardImageOptions ThermalFrameOptions::RgbImageOptions() const {
  BoardImageOptions image;
  image.board = board;
  image.margin_squares = margin_squares;
  image.supersampling = supersampling;
  image.blur_sigma_px = rgb_blur_sigma_px;
  image.noise_sigma = rgb_noise_sigma;
  image.black_level = rgb_black_level;
  image.white_level = rgb_white_level;
  image.background_level = rgb_background_level;
  return image;
}

BoardImageOptions ThermalFrameOptions::ThermalImageOptions() const {
  BoardImageOptions image;
  image.board = board;
  image.margin_squares = margin_squares;
  image.supersampling = supersampling;
  image.blur_sigma_px = thermal_blur_sigma_px;
  image.noise_sigma = thermal_noise_sigma;
  image.black_level = thermal_black_square_level;
  image.white_level = thermal_white_square_level;
  image.background_level = thermal_background_level;
  image.margin_level = thermal_margin_level;
  image.rim_width_squares = thermal_rim_width_squares;
  image.rim_level = thermal_rim_level;
  return image;
}

std::optional<std::vector<Rigid3>> RandomThermalBoardPoses(
    const ThermalRig& rig,
    const ThermalFrameOptions& options,
    std::mt19937_64* rng) {
  CHECK(rng != nullptr);
  std::string error;
  CHECK(CheckThermalRig(rig, &error)) << error;
  CHECK(options.Check(&error)) << error;

  const PlanarBoard& board = options.board;
  const double s = board.square_m;
  const Eigen::Vector3d center_on_board(
      (board.cols - 1) * s / 2.0, (board.rows - 1) * s / 2.0, 0.0);
  // The thermal camera's centre and optical axis in the RGB frame.
  const Rigid3 rgb_from_thermal = rig.thermal_from_rgb.Inverse();
  const Eigen::Vector3d thermal_center = rgb_from_thermal.translation;
  const Eigen::Vector3d thermal_axis =
      rgb_from_thermal.rotation * Eigen::Vector3d::UnitZ();

  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Rigid3> poses;
  for (int k = 0; k < options.num_frames; ++k) {
    bool placed = false;
    for (int attempt = 0; attempt < options.max_attempts_per_frame; ++attempt) {
      const double depth =
          options.min_distance_m +
          uniform(*rng) * (options.max_distance_m - options.min_distance_m);
      // Aim between the two optical axes at this depth, so the board sits in
      // both views; jitter by up to +-20 % (x) and +-15 % (y) of the depth,
      // less as the attempts fail.
      Eigen::Vector3d aim(0.0, 0.0, depth);
      if (thermal_axis.z() > 0.1) {
        const Eigen::Vector3d on_thermal_axis =
            thermal_center +
            (depth - thermal_center.z()) / thermal_axis.z() * thermal_axis;
        aim = 0.5 * (aim + on_thermal_axis);
      }
      const double spread =
          1.0 - static_cast<double>(attempt) / options.max_attempts_per_frame;
      aim.x() += spread * 0.4 * depth * (uniform(*rng) - 0.5);
      aim.y() += spread * 0.3 * depth * (uniform(*rng) - 0.5);

      const double tilt =
          (options.min_tilt_deg +
           uniform(*rng) * (options.max_tilt_deg - options.min_tilt_deg)) *
          kDegToRad;
      const double tilt_axis_angle =
          2.0 * kPi * k / options.num_frames +
          kTiltAxisJitterDeg * kDegToRad * (2.0 * uniform(*rng) - 1.0);
      const double roll =
          options.max_roll_deg * kDegToRad * (2.0 * uniform(*rng) - 1.0);
      const Eigen::Quaterniond rotation =
          TiltedBoardRotation(roll, tilt, tilt_axis_angle);
      const Rigid3 rgb_from_board(rotation, aim - rotation * center_on_board);
      if (BoardInView(rig.rgb, options, rgb_from_board) &&
          BoardInView(
              rig.thermal, options, rig.thermal_from_rgb * rgb_from_board)) {
        poses.push_back(rgb_from_board);
        placed = true;
        break;
      }
    }
    if (!placed) {
      LOG(WARNING) << "RandomThermalBoardPoses: could not place frame " << k
                   << " with the whole " << board.cols << "x" << board.rows
                   << " board in view of both cameras within "
                   << options.max_attempts_per_frame << " attempts";
      return std::nullopt;
    }
  }
  return poses;
}

cv::Mat RenderDepth(const CameraSpec& rgb,
                    const Rigid3& rgb_from_board,
                    const ThermalFrameOptions& options,
                    std::mt19937_64* rng) {
  std::string error;
  CHECK(CheckCamera(rgb, &error)) << error;
  CHECK(options.Check(&error)) << error;
  return DepthImage(rgb, PixelRays(rgb), rgb_from_board, options, {}, rng);
}

std::optional<std::vector<ThermalFrame>> RenderThermalFrames(
    const ThermalRig& rig,
    const ThermalFrameOptions& options,
    std::mt19937_64* rng) {
  const std::optional<std::vector<Rigid3>> poses =
      RandomThermalBoardPoses(rig, options, rng);
  if (!poses) return std::nullopt;

  const PlanarBoard& board = options.board;
  const double s = board.square_m;
  const BoardRenderer rgb_renderer(rig.rgb.type,
                                   rig.rgb.params,
                                   rig.rgb.image_size,
                                   options.RgbImageOptions());
  const BoardRenderer thermal_renderer(rig.thermal.type,
                                       rig.thermal.params,
                                       rig.thermal.image_size,
                                       options.ThermalImageOptions());
  const std::vector<Eigen::Vector2d> rays = PixelRays(rig.rgb);
  const std::vector<Eigen::Vector3d> corner_points = BoardCornerPoints3(board);
  const int num_corners = static_cast<int>(corner_points.size());
  const BoardExtent extent = Extent(options);
  const double blob_radius = options.depth_blob_radius_squares * s;
  const int num_blobs = static_cast<int>(
      std::round(options.depth_blob_fraction * (extent.hi - extent.lo).prod() /
                 (kPi * blob_radius * blob_radius)));

  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<ThermalFrame> frames;
  for (const Rigid3& rgb_from_board : *poses) {
    ThermalFrame frame;
    frame.rgb_from_board = rgb_from_board;
    const Rigid3 thermal_from_board = rig.thermal_from_rgb * rgb_from_board;
    CHECK(ProjectBoardCorners(rig.rgb.type,
                              rig.rgb.params,
                              board,
                              rgb_from_board,
                              &frame.rgb_corners));
    CHECK(ProjectBoardCorners(rig.thermal.type,
                              rig.thermal.params,
                              board,
                              thermal_from_board,
                              &frame.thermal_corners));
    cv::cvtColor(rgb_renderer.Render(rgb_from_board, rng),
                 frame.rgb,
                 cv::COLOR_GRAY2BGR);
    frame.thermal = thermal_renderer.Render(thermal_from_board, rng);

    // Holes: discs on distinct random corners (a partial Fisher-Yates
    // shuffle), then the random blobs.
    std::vector<Disc> holes;
    std::vector<int> order(num_corners);
    std::iota(order.begin(), order.end(), 0);
    for (int h = 0; h < options.num_corner_holes; ++h) {
      const int pick =
          h + std::min(num_corners - h - 1,
                       static_cast<int>(uniform(*rng) * (num_corners - h)));
      std::swap(order[h], order[pick]);
      holes.push_back({corner_points[order[h]].head<2>(),
                       options.corner_hole_radius_squares * s});
    }
    for (int b = 0; b < num_blobs; ++b) {
      const Eigen::Vector2d center(
          extent.lo.x() + uniform(*rng) * (extent.hi.x() - extent.lo.x()),
          extent.lo.y() + uniform(*rng) * (extent.hi.y() - extent.lo.y()));
      holes.push_back({center, blob_radius});
    }
    frame.depth =
        DepthImage(rig.rgb, rays, rgb_from_board, options, holes, rng);
    for (int i = 0; i < num_corners; ++i) {
      const int u = static_cast<int>(std::lround(frame.rgb_corners[i].x()));
      const int v = static_cast<int>(std::lround(frame.rgb_corners[i].y()));
      if (u >= 0 && u < frame.depth.cols && v >= 0 && v < frame.depth.rows &&
          frame.depth.at<uint16_t>(v, u) == 0) {
        frame.corners_in_holes.push_back(i);
      }
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace calib
