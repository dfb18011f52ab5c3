#include "problems/thermal_rgb/warp.h"

#include <glog/logging.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace calib::thermal_rgb {
namespace {

constexpr float kInvalid = -1.0f;
// Projections within this of the thermal image's border count as inside and
// are clamped onto it: the float projection of a point the double one puts
// exactly on the border (the identity rig's last column) may land 1e-4 px
// outside.
constexpr float kBorderTolPx = 1e-3f;

// The columns [*first, *end) of row y whose pixel centre (x, y) is inside the
// convex polygon `outline` or on its boundary; empty when it misses the row.
// A horizontal line meets a convex polygon in one segment: its ends are the
// extreme crossings of the edges with the line.
void OutlineRowSpan(const std::vector<Eigen::Vector2d>& outline,
                    int y,
                    int width,
                    int* first,
                    int* end) {
  *first = 0;
  *end = 0;
  if (outline.size() < 3) return;
  double x_min = std::numeric_limits<double>::infinity();
  double x_max = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d& a = outline[i];
    const Eigen::Vector2d& b = outline[(i + 1) % outline.size()];
    if (y < std::min(a.y(), b.y()) || y > std::max(a.y(), b.y())) continue;
    if (a.y() == b.y()) {
      x_min = std::min({x_min, a.x(), b.x()});
      x_max = std::max({x_max, a.x(), b.x()});
    } else {
      const double x = a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      x_min = std::min(x_min, x);
      x_max = std::max(x_max, x);
    }
  }
  if (!(x_min <= x_max)) return;
  // Clamp in double before converting: the outline may be far outside.
  *first = static_cast<int>(std::clamp(std::ceil(x_min), 0.0, double(width)));
  *end =
      static_cast<int>(std::clamp(std::floor(x_max) + 1.0, 0.0, double(width)));
}

// One row of the maps: the depth z_m (metres, <= 0 = none) of every pixel
// of the row, the rotated rays and the translation -> thermal (u, v) or -1.
// Written without branches so that the compiler vectorizes it: invalid lanes
// compute garbage (NaN, inf) that the final select discards.
template <typename Model>
void ProjectRow(const float* params,
                const float* __restrict z_m,
                const float* __restrict ray_x,
                const float* __restrict ray_y,
                const float* __restrict ray_z,
                const float t[3],
                float u_max,
                float v_max,
                int width,
                float* __restrict map_x,
                float* __restrict map_y) {
  if constexpr (!Model::kPerspective) {
    // A model without Distort (kannala_brandt4, double_sphere): atan2, square
    // roots and branches do not vectorize; the model's own Project,
    // restricted to z > 0 as the perspective models.
    for (int x = 0; x < width; ++x) {
      const float p[3] = {z_m[x] * ray_x[x] + t[0],
                          z_m[x] * ray_y[x] + t[1],
                          z_m[x] * ray_z[x] + t[2]};
      float pixel[2];
      const bool valid =
          z_m[x] > 0.0f && p[2] > 0.0f && Model::Project(params, p, pixel) &&
          pixel[0] >= -kBorderTolPx && pixel[0] <= u_max + kBorderTolPx &&
          pixel[1] >= -kBorderTolPx && pixel[1] <= v_max + kBorderTolPx;
      map_x[x] = valid ? std::clamp(pixel[0], 0.0f, u_max) : kInvalid;
      map_y[x] = valid ? std::clamp(pixel[1], 0.0f, v_max) : kInvalid;
    }
  } else {
    // Local parameters and restrict rows: without them GCC cannot prove that
    // the map stores leave the inputs alone, and runs its scalar loop.
    float local_params[Model::kNumParams];
    std::copy(params, params + Model::kNumParams, local_params);
    const float fx = local_params[0], fy = local_params[1];
    const float cx = local_params[2], cy = local_params[3];
    const float tx = t[0], ty = t[1], tz = t[2];
    for (int x = 0; x < width; ++x) {
      const float z = z_m[x];
      const float px = z * ray_x[x] + tx;
      const float py = z * ray_y[x] + ty;
      const float pz = z * ray_z[x] + tz;
      const float inverse_z = 1.0f / pz;
      const float undistorted[2] = {px * inverse_z, py * inverse_z};
      float distorted[2];
      Model::Distort(local_params, undistorted, distorted);
      const float u = fx * distorted[0] + cx;
      const float v = fy * distorted[1] + cy;
      // NaN rays (no RGB ray) fail pz > 0.
      const bool valid = (z > 0.0f) & (pz > 0.0f) & (u >= -kBorderTolPx) &
                         (u <= u_max + kBorderTolPx) & (v >= -kBorderTolPx) &
                         (v <= v_max + kBorderTolPx);
      map_x[x] = valid ? std::min(std::max(u, 0.0f), u_max) : kInvalid;
      map_y[x] = valid ? std::min(std::max(v, 0.0f), v_max) : kInvalid;
    }
  }
}

// Bilinear lookup of one row: out[x] = image at (map_x[x], map_y[x]) where
// map_x >= 0 (ComputeMaps keeps valid coordinates inside [0, w - 1] x
// [0, h - 1]), 0 elsewhere; valid_row (may be null) 255 / 0. image: w, h
// >= 2.
template <typename Pixel>
void SampleRow(const cv::Mat& image,
               const float* map_x,
               const float* map_y,
               int width,
               Pixel* out,
               uint8_t* valid_row) {
  // The top-left pixel of the 2x2 neighbourhood is at most (w - 2, h - 2)
  // (the constructor CHECKs w, h >= 2): at u == w - 1 it is w - 2 with
  // weight 1 on the right one.
  const int max_x0 = image.cols - 2;
  const int max_y0 = image.rows - 2;
  const size_t step = image.step1();
  for (int x = 0; x < width; ++x) {
    const float u = map_x[x];
    const float v = map_y[x];
    if (u < 0.0f) {
      out[x] = 0;
      if (valid_row != nullptr) valid_row[x] = 0;
      continue;
    }
    // u, v >= 0: truncation is floor.
    const int x0 = std::min(static_cast<int>(u), max_x0);
    const int y0 = std::min(static_cast<int>(v), max_y0);
    const float a = u - x0;
    const float b = v - y0;
    const Pixel* p = image.ptr<Pixel>(y0) + x0;
    const float p00 = p[0], p01 = p[1], p10 = p[step], p11 = p[step + 1];
    const float top = p00 + a * (p01 - p00);
    const float bottom = p10 + a * (p11 - p10);
    out[x] = cv::saturate_cast<Pixel>(top + b * (bottom - top));
    if (valid_row != nullptr) valid_row[x] = 255;
  }
}

// warped as 8 bits for the colour map and Canny: CV_8UC1 as it is, CV_16UC1
// stretched from its minimum to maximum over the valid pixels.
cv::Mat To8Bit(const cv::Mat& warped, const cv::Mat& valid) {
  if (warped.type() == CV_8UC1) return warped;
  double min_value = 0.0, max_value = 0.0;
  cv::minMaxLoc(warped, &min_value, &max_value, nullptr, nullptr, valid);
  cv::Mat out;
  const double range = max_value - min_value;
  const double scale = range > 0.0 ? 255.0 / range : 0.0;
  warped.convertTo(out, CV_8UC1, scale, -min_value * scale);
  return out;
}

void CheckOverlayInputs(const cv::Mat& rgb,
                        const cv::Mat& warped,
                        const cv::Mat& valid) {
  CHECK_EQ(rgb.type(), CV_8UC3) << "rgb must be CV_8UC3 (BGR)";
  CHECK(warped.type() == CV_8UC1 || warped.type() == CV_16UC1)
      << "warped must be CV_8UC1 or CV_16UC1, not type " << warped.type();
  CHECK_EQ(valid.type(), CV_8UC1) << "valid must be CV_8UC1";
  CHECK(warped.size() == rgb.size() && valid.size() == rgb.size())
      << "rgb, warped and valid must have the same size";
}

}  // namespace

ThermalToRgbWarper::ThermalToRgbWarper(const CameraSpec& rgb,
                                       const CameraSpec& thermal,
                                       const Rigid3& thermal_from_rgb,
                                       const WarpOptions& options)
    : rgb_(rgb),
      thermal_(thermal),
      thermal_from_rgb_(thermal_from_rgb),
      options_(options) {
  CHECK_EQ(static_cast<int>(rgb.params.size()), NumParams(rgb.type))
      << "RGB parameters for " << CameraModelName(rgb.type);
  CHECK_EQ(static_cast<int>(thermal.params.size()), NumParams(thermal.type))
      << "thermal parameters for " << CameraModelName(thermal.type);
  CHECK(rgb.image_size.x() > 0 && rgb.image_size.y() > 0)
      << "RGB image size " << rgb.image_size.transpose();
  CHECK(thermal.image_size.x() >= 2 && thermal.image_size.y() >= 2)
      << "thermal image size " << thermal.image_size.transpose();
  CHECK(std::isfinite(options.depth_scale_m) && options.depth_scale_m > 0.0)
      << "depth_scale_m " << options.depth_scale_m;
  CHECK_GE(options.num_threads, 0);

  const int width = rgb.image_size.x();
  const int height = rgb.image_size.y();
  const size_t num_pixels = static_cast<size_t>(width) * height;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  rotated_ray_x_.assign(num_pixels, kNaN);
  rotated_ray_y_.assign(num_pixels, kNaN);
  rotated_ray_z_.assign(num_pixels, kNaN);
  const Eigen::Matrix3d rotation = thermal_from_rgb.rotation.toRotationMatrix();
  VisitCameraModel(rgb.type, [&](auto model) {
    using Model = decltype(model);
    constexpr bool kUnitRay = !Model::kPerspective;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const double pixel[2] = {double(x), double(y)};
        Eigen::Vector3d ray;
        if (!Model::Unproject(rgb.params.data(), pixel, ray.data())) continue;
        if (kUnitRay) {
          // z-depth ray: the depth image holds z, not the range.
          if (!(ray.z() > 0.0)) continue;
          ray /= ray.z();
        }
        const Eigen::Vector3d rotated = rotation * ray;
        const size_t i = static_cast<size_t>(y) * width + x;
        rotated_ray_x_[i] = static_cast<float>(rotated.x());
        rotated_ray_y_[i] = static_cast<float>(rotated.y());
        rotated_ray_z_[i] = static_cast<float>(rotated.z());
      }
    }
  });
  thermal_params_f_.assign(thermal.params.begin(), thermal.params.end());
}

template <typename RowFunction>
void ThermalToRgbWarper::ForEachRowStripe(
    const RowFunction& row_function) const {
  const int rows = rgb_.image_size.y();
  int stripes = options_.num_threads > 0 ? options_.num_threads
                                         : std::max(1, cv::getNumThreads());
  stripes = std::min(stripes, rows);
  if (stripes <= 1) {
    row_function(0, rows);
    return;
  }
  // One stripe per thread: cv::parallel_for_ runs at most `stripes` of them
  // at once, whatever the size of OpenCV's pool.
  cv::parallel_for_(
      cv::Range(0, stripes),
      [&](const cv::Range& range) {
        for (int s = range.start; s < range.end; ++s) {
          row_function(static_cast<int>(int64_t(rows) * s / stripes),
                       static_cast<int>(int64_t(rows) * (s + 1) / stripes));
        }
      },
      stripes);
}

void ThermalToRgbWarper::ComputeMapRow(const cv::Mat& depth,
                                       const PlaneFill* fill,
                                       int y,
                                       float* z_m,
                                       float* map_x_row,
                                       float* map_y_row) const {
  const int width = rgb_.image_size.x();
  const float scale = static_cast<float>(options_.depth_scale_m);
  const float t[3] = {static_cast<float>(thermal_from_rgb_.translation.x()),
                      static_cast<float>(thermal_from_rgb_.translation.y()),
                      static_cast<float>(thermal_from_rgb_.translation.z())};
  const float u_max = static_cast<float>(thermal_.image_size.x() - 1);
  const float v_max = static_cast<float>(thermal_.image_size.y() - 1);

  const uint16_t* depth_row = depth.ptr<uint16_t>(y);
  for (int x = 0; x < width; ++x) z_m[x] = depth_row[x] * scale;
  const size_t row_start = static_cast<size_t>(y) * width;
  const float* ray_x = rotated_ray_x_.data() + row_start;
  const float* ray_y = rotated_ray_y_.data() + row_start;
  const float* ray_z = rotated_ray_z_.data() + row_start;
  if (fill != nullptr) {
    int first = 0, end = 0;
    OutlineRowSpan(fill->outline_px, y, width, &first, &end);
    if (first < end) {
      // n_rgb . ray_rgb = (R n_rgb) . (R ray_rgb).
      const Eigen::Vector3f normal =
          (thermal_from_rgb_.rotation * fill->normal_in_rgb).cast<float>();
      const float offset_m = static_cast<float>(fill->offset_m);
      for (int x = first; x < end; ++x) {
        if (depth_row[x] != 0) continue;
        // normal . (z ray) + offset = 0; NaN rays and rays parallel to the
        // plane give a z that is not > 0 or not finite.
        const float dot = normal.x() * ray_x[x] + normal.y() * ray_y[x] +
                          normal.z() * ray_z[x];
        const float z = -offset_m / dot;
        z_m[x] = (z > 0.0f && std::isfinite(z)) ? z : 0.0f;
      }
    }
  }
  VisitCameraModel(thermal_.type, [&](auto model) {
    ProjectRow<decltype(model)>(thermal_params_f_.data(),
                                z_m,
                                ray_x,
                                ray_y,
                                ray_z,
                                t,
                                u_max,
                                v_max,
                                width,
                                map_x_row,
                                map_y_row);
  });
}

void ThermalToRgbWarper::ComputeMaps(const cv::Mat& depth,
                                     const PlaneFill* fill,
                                     cv::Mat* map_x,
                                     cv::Mat* map_y) const {
  CHECK(map_x != nullptr && map_y != nullptr);
  CHECK_EQ(depth.type(), CV_16UC1) << "depth must be CV_16UC1";
  const cv::Size size(rgb_.image_size.x(), rgb_.image_size.y());
  CHECK(depth.size() == size)
      << "depth is " << depth.cols << "x" << depth.rows << ", the RGB image "
      << size.width << "x" << size.height;
  map_x->create(size, CV_32FC1);
  map_y->create(size, CV_32FC1);
  ForEachRowStripe([&](int first_row, int end_row) {
    std::vector<float> z_m(size.width);
    for (int y = first_row; y < end_row; ++y) {
      ComputeMapRow(depth,
                    fill,
                    y,
                    z_m.data(),
                    map_x->ptr<float>(y),
                    map_y->ptr<float>(y));
    }
  });
}

cv::Mat ThermalToRgbWarper::Warp(const cv::Mat& depth,
                                 const cv::Mat& thermal,
                                 const PlaneFill* fill,
                                 cv::Mat* valid) const {
  CHECK_EQ(depth.type(), CV_16UC1) << "depth must be CV_16UC1";
  CHECK(thermal.type() == CV_8UC1 || thermal.type() == CV_16UC1)
      << "thermal must be CV_8UC1 or CV_16UC1, not type " << thermal.type();
  CHECK(thermal.cols == thermal_.image_size.x() &&
        thermal.rows == thermal_.image_size.y())
      << "thermal image is " << thermal.cols << "x" << thermal.rows
      << ", the thermal camera " << thermal_.image_size.transpose();
  const cv::Size size(rgb_.image_size.x(), rgb_.image_size.y());
  CHECK(depth.size() == size)
      << "depth is " << depth.cols << "x" << depth.rows << ", the RGB image "
      << size.width << "x" << size.height;
  cv::Mat warped(size, thermal.type());
  if (valid != nullptr) valid->create(size, CV_8UC1);
  const int width = size.width;
  ForEachRowStripe([&](int first_row, int end_row) {
    // The maps of one row at a time, in stripe-local buffers (no full-size
    // maps are written and read back).
    std::vector<float> z_m(width), map_x(width), map_y(width);
    for (int y = first_row; y < end_row; ++y) {
      ComputeMapRow(depth, fill, y, z_m.data(), map_x.data(), map_y.data());
      uint8_t* valid_row = valid != nullptr ? valid->ptr<uint8_t>(y) : nullptr;
      if (thermal.type() == CV_8UC1) {
        SampleRow<uint8_t>(thermal,
                           map_x.data(),
                           map_y.data(),
                           width,
                           warped.ptr<uint8_t>(y),
                           valid_row);
      } else {
        SampleRow<uint16_t>(thermal,
                            map_x.data(),
                            map_y.data(),
                            width,
                            warped.ptr<uint16_t>(y),
                            valid_row);
      }
    }
  });
  return warped;
}

cv::Mat CombinedOverlay(const cv::Mat& rgb,
                        const cv::Mat& warped,
                        const cv::Mat& valid,
                        double alpha) {
  CheckOverlayInputs(rgb, warped, valid);
  CHECK(std::isfinite(alpha) && alpha >= 0.0) << "alpha " << alpha;
  cv::Mat jet;
  cv::applyColorMap(To8Bit(warped, valid), jet, cv::COLORMAP_JET);
  cv::Mat out = rgb.clone();
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* valid_row = valid.ptr<uint8_t>(y);
    const cv::Vec3b* jet_row = jet.ptr<cv::Vec3b>(y);
    cv::Vec3b* out_row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      if (valid_row[x] == 0) continue;
      for (int c = 0; c < 3; ++c) {
        out_row[x][c] =
            cv::saturate_cast<uint8_t>(out_row[x][c] + alpha * jet_row[x][c]);
      }
    }
  }
  return out;
}

cv::Mat EdgeAlignmentImage(const cv::Mat& rgb,
                           const cv::Mat& warped,
                           const cv::Mat& valid) {
  CheckOverlayInputs(rgb, warped, valid);
  // Canny thresholds for 8-bit images with a Sobel aperture of 3 (OpenCV's
  // tutorial ratio 1:3).
  constexpr double kLowThreshold = 50.0;
  constexpr double kHighThreshold = 150.0;
  cv::Mat grey, rgb_edges, thermal_edges, interior;
  cv::cvtColor(rgb, grey, cv::COLOR_BGR2GRAY);
  cv::Canny(grey, rgb_edges, kLowThreshold, kHighThreshold);
  cv::Canny(
      To8Bit(warped, valid), thermal_edges, kLowThreshold, kHighThreshold);
  cv::erode(valid, interior, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  cv::Mat out;
  rgb.convertTo(out, CV_8UC3, 0.4);
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* a = rgb_edges.ptr<uint8_t>(y);
    const uint8_t* b = thermal_edges.ptr<uint8_t>(y);
    const uint8_t* inside = interior.ptr<uint8_t>(y);
    cv::Vec3b* out_row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      const bool rgb_edge = a[x] != 0;
      const bool thermal_edge = b[x] != 0 && inside[x] != 0;
      if (rgb_edge && thermal_edge) {
        out_row[x] = cv::Vec3b(255, 255, 255);
      } else if (rgb_edge) {
        out_row[x] = cv::Vec3b(0, 255, 0);  // green (BGR)
      } else if (thermal_edge) {
        out_row[x] = cv::Vec3b(255, 0, 255);  // magenta
      }
    }
  }
  return out;
}

}  // namespace calib::thermal_rgb
