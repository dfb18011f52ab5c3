#include "core/synthetic/board_images.h"

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace calib {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Unproject(Project(p)) must give p's direction to this angle (rad): far
// below any effect on a pixel, far above the models' Newton round-off.
constexpr double kRoundTripAngleTol = 1e-6;

// Grey level of a point (x, y) of the board plane (m).
double BoardColour(const BoardImageOptions& options, double x, double y) {
  const PlanarBoard& board = options.board;
  // Square coordinates: the squares of the (cols + 1) x (rows + 1) board
  // occupy [0, cols + 1) x [0, rows + 1), so square (0, 0) ends at inner
  // corner (0, 0).
  const double sx = x / board.square_m + 1.0;
  const double sy = y / board.square_m + 1.0;
  const double m = options.margin_squares;
  if (!(sx >= -m && sx < board.cols + 1 + m && sy >= -m &&
        sy < board.rows + 1 + m)) {
    return options.background_level;
  }
  if (sx < 0.0 || sx >= board.cols + 1 || sy < 0.0 || sy >= board.rows + 1) {
    const double w = options.rim_width_squares;
    if (w > 0.0 && sx >= -w && sx < board.cols + 1 + w && sy >= -w &&
        sy < board.rows + 1 + w) {
      return options.rim_level;
    }
    return options.margin_level < 0.0 ? options.white_level
                                      : options.margin_level;
  }
  const int parity = (static_cast<int>(sx) + static_cast<int>(sy)) % 2;
  return parity == 0 ? options.black_level : options.white_level;
}

bool ProjectPoint(CameraModelType type,
                  const std::vector<double>& params,
                  const Eigen::Vector3d& p_in_camera,
                  Eigen::Vector2d* pixel) {
  // Only points in front of the camera: every model here sees the board from
  // its front half-space (a fisheye could see behind, but a board held there
  // is not what a calibration dataset shows).
  if (!(p_in_camera.z() > 0.0)) return false;
  return Project(type, params.data(), p_in_camera, pixel);
}

// Whether the board at camera_from_board is fully in view: every inner
// corner projects at least margin_px inside the image and round-trips
// through the model, and the outer edge of the squares (sampled densely, as
// distortion bends it) projects inside the image.
bool BoardInView(CameraModelType type,
                 const std::vector<double>& params,
                 const Eigen::Vector2i& image_size,
                 const PlanarBoard& board,
                 const Rigid3& camera_from_board,
                 double margin_px) {
  const double max_x = image_size.x() - 1.0;
  const double max_y = image_size.y() - 1.0;
  for (const Eigen::Vector3d& p_on_board : BoardCornerPoints3(board)) {
    const Eigen::Vector3d p_in_camera = camera_from_board * p_on_board;
    Eigen::Vector2d pixel;
    if (!ProjectPoint(type, params, p_in_camera, &pixel)) return false;
    if (!(pixel.x() >= margin_px && pixel.x() <= max_x - margin_px &&
          pixel.y() >= margin_px && pixel.y() <= max_y - margin_px)) {
      return false;
    }
    Eigen::Vector3d ray;
    if (!Unproject(type, params.data(), pixel, &ray)) return false;
    const double cos_angle = ray.normalized().dot(p_in_camera.normalized());
    if (!(cos_angle > std::cos(kRoundTripAngleTol))) return false;
  }
  const double s = board.square_m;
  const Eigen::Vector2d lo(-s, -s);
  const Eigen::Vector2d hi(board.cols * s, board.rows * s);
  constexpr int kSamplesPerEdge = 16;
  for (int k = 0; k <= kSamplesPerEdge; ++k) {
    const double f = static_cast<double>(k) / kSamplesPerEdge;
    const double x = lo.x() + f * (hi.x() - lo.x());
    const double y = lo.y() + f * (hi.y() - lo.y());
    for (const Eigen::Vector3d& p_on_board : {Eigen::Vector3d(x, lo.y(), 0),
                                              Eigen::Vector3d(x, hi.y(), 0),
                                              Eigen::Vector3d(lo.x(), y, 0),
                                              Eigen::Vector3d(hi.x(), y, 0)}) {
      Eigen::Vector2d pixel;
      if (!ProjectPoint(type, params, camera_from_board * p_on_board, &pixel)) {
        return false;
      }
      if (!(pixel.x() >= 0.0 && pixel.x() <= max_x && pixel.y() >= 0.0 &&
            pixel.y() <= max_y)) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

bool BoardImageOptions::Check(std::string* error) const {
  std::string reason;
  if (board.cols < 2 || board.rows < 2) {
    reason = "the board needs at least 2x2 inner corners";
  } else if (board.cols > 1000 || board.rows > 1000) {
    reason = "the board has more than 1000 inner corners per side";
  } else if (!(board.square_m > 0.0) || !std::isfinite(board.square_m)) {
    reason = "board.square_m must be positive";
  } else if (!(margin_squares >= 0.0 && margin_squares <= 100.0)) {
    reason = "margin_squares must be in [0, 100]";
  } else if (supersampling < 1 || supersampling > 16) {
    reason = "supersampling must be in [1, 16]";
  } else if (!(blur_sigma_px >= 0.0 && blur_sigma_px <= 100.0)) {
    reason = "blur_sigma_px must be in [0, 100]";
  } else if (!(noise_sigma >= 0.0 && noise_sigma <= 255.0)) {
    reason = "noise_sigma must be in [0, 255]";
  } else {
    for (const double level :
         {black_level, white_level, background_level, rim_level}) {
      if (!(level >= 0.0 && level <= 255.0)) {
        reason = "grey levels must be in [0, 255]";
      }
    }
    if (!(margin_level < 0.0 || margin_level <= 255.0)) {
      reason = "margin_level must be negative (= white_level) or in [0, 255]";
    } else if (!(rim_width_squares >= 0.0 &&
                 rim_width_squares <= margin_squares)) {
      reason = "rim_width_squares must be in [0, margin_squares]";
    }
  }
  if (reason.empty()) return true;
  if (error != nullptr) *error = reason;
  return false;
}

BoardRenderer::BoardRenderer(CameraModelType type,
                             std::vector<double> params,
                             const Eigen::Vector2i& image_size,
                             const BoardImageOptions& options)
    : type_(type),
      params_(std::move(params)),
      image_size_(image_size),
      options_(options) {
  CHECK_EQ(static_cast<int>(params_.size()), NumParams(type_));
  CHECK_GE(image_size_.x(), 1);
  CHECK_GE(image_size_.y(), 1);
  std::string error;
  CHECK(options_.Check(&error)) << error;

  const int n = options_.supersampling;
  const size_t num_rays = static_cast<size_t>(image_size_.x()) *
                          image_size_.y() * static_cast<size_t>(n * n);
  rays_.resize(3 * num_rays);
  float* out = rays_.data();
  for (int v = 0; v < image_size_.y(); ++v) {
    for (int u = 0; u < image_size_.x(); ++u) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i, out += 3) {
          Eigen::Vector3d ray;
          if (Unproject(type_,
                        params_.data(),
                        SubsamplePosition(u, v, i, j, n),
                        &ray)) {
            out[0] = static_cast<float>(ray.x());
            out[1] = static_cast<float>(ray.y());
            out[2] = static_cast<float>(ray.z());
          } else {
            out[0] = std::numeric_limits<float>::quiet_NaN();
            out[1] = out[2] = 0.0f;
          }
        }
      }
    }
  }
}

Eigen::Vector2d BoardRenderer::SubsamplePosition(
    int u, int v, int i, int j, int supersampling) {
  // A sheared grid (the canonical arrangement of multi-jittered sampling):
  // cell (i, j) of the n x n grid, moved within its cell by (j + 0.5) / n
  // along x and (i + 0.5) / n along y, so that the n^2 subsamples have n^2
  // distinct x and n^2 distinct y positions. A plain grid has only n of each,
  // which quantises a near-horizontal or near-vertical edge, the usual case
  // on a chessboard, to steps of 1/n px (0.2 px corner errors at n = 4); here
  // the steps are 1/n^2 px. The mean offset is still the pixel's centre.
  const double n = supersampling;
  return Eigen::Vector2d(u - 0.5 + (i + (j + 0.5) / n) / n,
                         v - 0.5 + (j + (i + 0.5) / n) / n);
}

std::optional<Eigen::Vector3d> BoardRenderer::SubsampleRay(int u,
                                                           int v,
                                                           int i,
                                                           int j) const {
  const int n = options_.supersampling;
  CHECK(u >= 0 && u < image_size_.x() && v >= 0 && v < image_size_.y());
  CHECK(i >= 0 && i < n && j >= 0 && j < n);
  const size_t index =
      (static_cast<size_t>(v) * image_size_.x() + u) * (n * n) + j * n + i;
  const float* ray = rays_.data() + 3 * index;
  if (std::isnan(ray[0])) return std::nullopt;
  return Eigen::Vector3d(ray[0], ray[1], ray[2]);
}

double BoardRenderer::PixelValue(
    const Eigen::Matrix3d& board_from_camera_rotation,
    const Eigen::Vector3d& camera_center_in_board,
    int u,
    int v) const {
  const int n2 = options_.supersampling * options_.supersampling;
  const float* ray =
      rays_.data() + 3 * (static_cast<size_t>(v) * image_size_.x() + u) * n2;
  const Eigen::Matrix3d& r = board_from_camera_rotation;
  const Eigen::Vector3d& o = camera_center_in_board;
  double sum = 0.0;
  for (int k = 0; k < n2; ++k, ray += 3) {
    if (std::isnan(ray[0])) {
      sum += options_.background_level;
      continue;
    }
    // The ray in the board frame, o + t * d, meets the plane z = 0 at
    // t = -o.z / d.z; only t > 0 is in front of the camera.
    const double dx = r(0, 0) * ray[0] + r(0, 1) * ray[1] + r(0, 2) * ray[2];
    const double dy = r(1, 0) * ray[0] + r(1, 1) * ray[1] + r(1, 2) * ray[2];
    const double dz = r(2, 0) * ray[0] + r(2, 1) * ray[1] + r(2, 2) * ray[2];
    const double t = -o.z() / dz;
    if (!(t > 0.0) || !std::isfinite(t)) {
      sum += options_.background_level;
      continue;
    }
    sum += BoardColour(options_, o.x() + t * dx, o.y() + t * dy);
  }
  return sum / n2;
}

double BoardRenderer::RenderPixel(const Rigid3& camera_from_board,
                                  int u,
                                  int v) const {
  CHECK(u >= 0 && u < image_size_.x() && v >= 0 && v < image_size_.y());
  const Rigid3 board_from_camera = camera_from_board.Inverse();
  return PixelValue(board_from_camera.rotation.toRotationMatrix(),
                    board_from_camera.translation,
                    u,
                    v);
}

cv::Mat BoardRenderer::Render(const Rigid3& camera_from_board,
                              std::mt19937_64* rng) const {
  const Rigid3 board_from_camera = camera_from_board.Inverse();
  const Eigen::Matrix3d rotation =
      board_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d& center = board_from_camera.translation;

  cv::Mat image(image_size_.y(), image_size_.x(), CV_32FC1);
  for (int v = 0; v < image_size_.y(); ++v) {
    float* row = image.ptr<float>(v);
    for (int u = 0; u < image_size_.x(); ++u) {
      row[u] = static_cast<float>(PixelValue(rotation, center, u, v));
    }
  }
  if (options_.blur_sigma_px > 0.0) {
    // Kernel size 0: OpenCV derives it from sigma (about +-4 sigma for float
    // images). Replicated borders, so the image edge does not darken.
    cv::GaussianBlur(image,
                     image,
                     cv::Size(0, 0),
                     options_.blur_sigma_px,
                     options_.blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  if (options_.noise_sigma > 0.0) {
    CHECK(rng != nullptr);
    // std::normal_distribution rather than cv::randn: the caller's generator
    // makes the whole dataset reproducible from one seed.
    std::normal_distribution<double> noise(0.0, options_.noise_sigma);
    for (int v = 0; v < image.rows; ++v) {
      float* row = image.ptr<float>(v);
      for (int u = 0; u < image.cols; ++u) {
        row[u] += static_cast<float>(noise(*rng));
      }
    }
  }
  cv::Mat image8;
  // Rounds to nearest and saturates to 0..255.
  image.convertTo(image8, CV_8UC1);
  return image8;
}

bool ProjectBoardCorners(CameraModelType type,
                         const std::vector<double>& params,
                         const PlanarBoard& board,
                         const Rigid3& camera_from_board,
                         std::vector<Eigen::Vector2d>* pixels) {
  CHECK(pixels != nullptr);
  CHECK_EQ(static_cast<int>(params.size()), NumParams(type));
  std::vector<Eigen::Vector2d> result;
  for (const Eigen::Vector3d& p_on_board : BoardCornerPoints3(board)) {
    Eigen::Vector2d pixel;
    if (!ProjectPoint(type, params, camera_from_board * p_on_board, &pixel)) {
      return false;
    }
    result.push_back(pixel);
  }
  *pixels = std::move(result);
  return true;
}

Eigen::Quaterniond TiltedBoardRotation(double roll,
                                       double tilt,
                                       double tilt_axis_angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ())) *
         Eigen::Quaterniond(Eigen::AngleAxisd(
             tilt,
             Eigen::Vector3d(
                 std::cos(tilt_axis_angle), std::sin(tilt_axis_angle), 0.0)));
}

std::optional<std::vector<Rigid3>> RandomBoardPoses(
    CameraModelType type,
    const std::vector<double>& params,
    const Eigen::Vector2i& image_size,
    const PlanarBoard& board,
    const RandomBoardPoseOptions& options,
    std::mt19937_64* rng) {
  CHECK(rng != nullptr);
  CHECK_EQ(static_cast<int>(params.size()), NumParams(type));
  CHECK_GE(image_size.x(), 1);
  CHECK_GE(image_size.y(), 1);
  CHECK_GE(options.num_poses, 0);
  CHECK_GE(options.max_attempts_per_pose, 1);
  CHECK(options.min_size_fraction > 0.0 &&
        options.max_size_fraction >= options.min_size_fraction);

  // Anchors in units of the free half-range: the centre first, then the four
  // frame corners, then the edge midpoints.
  static const Eigen::Vector2d kAnchors[] = {{0, 0},
                                             {-1, -1},
                                             {1, -1},
                                             {1, 1},
                                             {-1, 1},
                                             {0, -1},
                                             {1, 0},
                                             {0, 1},
                                             {-1, 0}};
  constexpr int kNumAnchors = sizeof(kAnchors) / sizeof(kAnchors[0]);

  const double s = board.square_m;
  // The squares span (cols + 1) x (rows + 1) squares; centre of the board.
  const double board_width_m = (board.cols + 1) * s;
  const double board_height_m = (board.rows + 1) * s;
  const Eigen::Vector3d center_on_board(
      (board.cols - 1) * s / 2.0, (board.rows - 1) * s / 2.0, 0.0);
  const Eigen::Vector2d image_center((image_size.x() - 1) / 2.0,
                                     (image_size.y() - 1) / 2.0);
  const double fx = params[0];
  const double fy = params[1];

  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Rigid3> poses;
  for (int k = 0; k < options.num_poses; ++k) {
    const Eigen::Vector2d& anchor = kAnchors[k % kNumAnchors];
    bool placed = false;
    double shrink = 1.0;
    for (int attempt = 0; attempt < options.max_attempts_per_pose;
         ++attempt, shrink *= 0.98) {
      const double fraction =
          shrink * (options.min_size_fraction +
                    uniform(*rng) * (options.max_size_fraction -
                                     options.min_size_fraction));
      // The distance at which the untilted board spans `fraction` of the
      // tighter image dimension (pinhole approximation; the in-view check
      // below has the last word).
      const double depth = std::max(fx * board_width_m / image_size.x(),
                                    fy * board_height_m / image_size.y()) /
                           fraction;
      // The board's projected half-size (px), and how far its centre may move
      // from the image centre; pushed 85-100 % of that towards the anchor.
      const Eigen::Vector2d half_board(fx * board_width_m / depth / 2.0,
                                       fy * board_height_m / depth / 2.0);
      const Eigen::Vector2d free_half =
          (image_center - half_board -
           Eigen::Vector2d::Constant(options.border_margin_px))
              .cwiseMax(0.0);
      const double push = 0.85 + 0.15 * uniform(*rng);
      const Eigen::Vector2d center_px =
          image_center + push * anchor.cwiseProduct(free_half) +
          0.1 * free_half.cwiseProduct(
                    Eigen::Vector2d(uniform(*rng) - 0.5, uniform(*rng) - 0.5));

      const double tilt = options.max_tilt_deg * kPi / 180.0 * uniform(*rng);
      const double tilt_axis_angle = 2.0 * kPi * uniform(*rng);
      const double roll =
          options.max_roll_deg * kPi / 180.0 * (2.0 * uniform(*rng) - 1.0);
      const Eigen::Quaterniond rotation =
          TiltedBoardRotation(roll, tilt, tilt_axis_angle);

      Eigen::Vector3d ray;
      if (!Unproject(type, params.data(), center_px, &ray) ||
          !(ray.z() > 0.0)) {
        continue;
      }
      const Eigen::Vector3d center_in_camera = depth / ray.z() * ray;
      const Rigid3 camera_from_board(
          rotation, center_in_camera - rotation * center_on_board);
      if (BoardInView(type,
                      params,
                      image_size,
                      board,
                      camera_from_board,
                      options.border_margin_px)) {
        poses.push_back(camera_from_board);
        placed = true;
        break;
      }
    }
    if (!placed) {
      LOG(WARNING) << "RandomBoardPoses: could not place pose " << k
                   << " with the whole " << board.cols << "x" << board.rows
                   << " board in view within " << options.max_attempts_per_pose
                   << " attempts";
      return std::nullopt;
    }
  }
  return poses;
}

Rigid3 InterpolatePose(const Rigid3& a, const Rigid3& b, double fraction) {
  return Rigid3(a.rotation.slerp(fraction, b.rotation),
                (1.0 - fraction) * a.translation + fraction * b.translation);
}

}  // namespace calib
