#pragma once

// The thermal image warped into the RGB image through the aligned depth image:
// every RGB pixel with a depth is lifted to 3-D in the RGB frame, carried into
// the thermal frame by thermal_from_rgb, projected with the thermal model, and
// the thermal image is sampled there (bilinear). This is what the lab's
// align_thermal_to_rgb tool does for the combined picture, without its
// mean-filter hole fill (holes stay holes unless a PlaneFill covers them) and
// with bilinear instead of truncated-nearest sampling. Frames and the pixel
// convention are those of docs/conventions.md: pixel (0, 0) is the centre of
// the top-left pixel.

#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace calib::thermal_rgb {

// The calibration board's plane, used to give a depth to the RGB pixels that
// have none (depth 0: the RealSense often loses the dark squares or the
// heated board's specular patches) but lie inside the board's outline.
struct PlaneFill {
  // Unit normal of the plane, in the RGB frame.
  Eigen::Vector3d normal_in_rgb = Eigen::Vector3d::UnitZ();
  // The plane is { p_in_rgb : normal_in_rgb . p_in_rgb + offset_m = 0 }
  // (metres).
  double offset_m = 0.0;
  // The board outline in RGB pixels, a convex polygon (either orientation;
  // at least 3 vertices, otherwise nothing is filled). A pixel is inside when
  // its centre is inside or on the boundary.
  std::vector<Eigen::Vector2d> outline_px;
};

struct WarpOptions {
  // Metres per depth unit (the RealSense D435 default: 1 mm). Every value
  // 1..65535 is a valid depth; 0 means "no depth".
  double depth_scale_m = 0.001;
  // Upper bound on the threads ComputeMaps / Warp use; 0 = cv::getNumThreads()
  // (OpenCV's pool, all cores by default), 1 = the calling thread only. The
  // rows are split into this many stripes handed to cv::parallel_for_, so at
  // most this many run at once (fewer when OpenCV's pool is smaller, see
  // cv::setNumThreads, which is global and left alone here). The result does
  // not depend on the number of threads (every pixel is computed alone).
  int num_threads = 0;
};

// Warps thermal images into the RGB image of a fixed rig. Construction does
// the per-camera work once (the RGB ray of every pixel, already rotated into
// the thermal frame); ComputeMaps / Warp then cost one transform, one
// projection (in float, within 0.01 px of the double-precision Project) and,
// for Warp, one bilinear lookup per pixel. Thread-safe: the const methods
// may be called concurrently.
class ThermalToRgbWarper {
 public:
  // rgb, thermal: the two cameras (any CameraModelType; params of
  // NumParams(type) values; a positive RGB image size, a thermal one of at
  // least 2x2), thermal_from_rgb maps p_in_rgb (metres) to p_in_thermal.
  // CHECK-fails on a parameter vector of the wrong length, smaller image
  // sizes, or options with depth_scale_m <= 0 (or not finite) or
  // num_threads < 0: these are programming errors, the caller validates user
  // input first. RGB pixels whose Unproject fails, or whose kannala_brandt4
  // ray has z <= 0, get no ray and are never valid. Costs one Unproject per
  // RGB pixel (~1 ms for 640x480 pinhole).
  ThermalToRgbWarper(const CameraSpec& rgb,
                     const CameraSpec& thermal,
                     const Rigid3& thermal_from_rgb,
                     const WarpOptions& options);

  // The thermal pixel (u, v) seen by every RGB pixel: map_x, map_y (CV_32FC1,
  // RGB size, reallocated as needed) hold u and v, or -1 in both where the
  // pixel is invalid:
  //   - no depth (0) and not covered by `fill` (nullptr = no fill; a covered
  //     pixel whose ray meets the plane at z <= 0 or not at all stays
  //     invalid; pixels with a depth keep it even when `fill` covers them);
  //   - no RGB ray;
  //   - the 3-D point at z <= 0 in the thermal frame (behind the camera, for
  //     every model including kannala_brandt4), or the projection failing;
  //   - the pixel outside [0, width - 1] x [0, height - 1] of the thermal
  //     image (within 1e-3 px of that border counts as inside and is clamped
  //     onto it, so that float round-off does not lose the border pixels of
  //     an identity rig).
  // Valid (u, v) are within 0.01 px of the double-precision Project of the
  // same point (float round-off amplified by the distortion's slope: ~1e-3
  // px for a 640x512 radtan5). As Project, no check of the lens's monotonic
  // range: a point far outside a strongly distorted field of view can fold
  // back into the image. The maps can be given to cv::remap as they are.
  // depth: CV_16UC1 of the RGB size, value * depth_scale_m = z of the point
  // in the RGB frame (CHECK-fails otherwise, and on null outputs).
  void ComputeMaps(const cv::Mat& depth,
                   const PlaneFill* fill,
                   cv::Mat* map_x,
                   cv::Mat* map_y) const;

  // The thermal image (CV_8UC1 or CV_16UC1 of the thermal size; CHECK-fails
  // otherwise) resampled into the RGB grid: bilinear interpolation of the four
  // thermal pixels around ComputeMaps' (u, v) (exact in float, no fixed-point
  // sub-pixel grid as cv::remap's 1/32 px), rounded to the input's type; 0
  // where invalid. *valid (CV_8UC1, RGB size; may be null) is 255 where the
  // pixel was sampled, 0 elsewhere. depth and fill as in ComputeMaps.
  cv::Mat Warp(const cv::Mat& depth,
               const cv::Mat& thermal,
               const PlaneFill* fill,
               cv::Mat* valid) const;

  const CameraSpec& rgb() const { return rgb_; }
  const CameraSpec& thermal() const { return thermal_; }
  const Rigid3& thermal_from_rgb() const { return thermal_from_rgb_; }
  const WarpOptions& options() const { return options_; }

 private:
  // Runs row_function(first_row, end_row) over the RGB rows, split into
  // stripes as documented for WarpOptions::num_threads.
  template <typename RowFunction>
  void ForEachRowStripe(const RowFunction& row_function) const;
  // The maps of RGB row y into map_x_row / map_y_row (width floats each);
  // z_m: a scratch row of width floats (the row's depths in metres).
  void ComputeMapRow(const cv::Mat& depth,
                     const PlaneFill* fill,
                     int y,
                     float* z_m,
                     float* map_x_row,
                     float* map_y_row) const;

  CameraSpec rgb_;
  CameraSpec thermal_;
  Rigid3 thermal_from_rgb_;
  WarpOptions options_;
  // Per RGB pixel (row-major, width * height): thermal_from_rgb.rotation *
  // (x, y, 1), the RGB z-depth ray rotated into the thermal frame, so that the
  // point of depth z is z * rotated_ray + translation. NaN where the pixel has
  // no ray.
  std::vector<float> rotated_ray_x_;
  std::vector<float> rotated_ray_y_;
  std::vector<float> rotated_ray_z_;
  // The thermal parameters in float, for the projection.
  std::vector<float> thermal_params_f_;
};

// The picture the lab's tool shows: rgb (CV_8UC3, BGR) plus alpha times the
// JET colour map of `warped` where `valid` is non-zero, saturated, i.e.
// cv::addWeighted(rgb, 1.0, jet, alpha, 0.0) restricted to the pixels with
// thermal (the tool's version tints every pixel, JET of 0 is dark blue);
// elsewhere the RGB pixel unchanged. warped: CV_8UC1 (coloured as it is) or
// CV_16UC1 (stretched linearly from its minimum to maximum over the valid
// pixels to 0..255 first), of rgb's size; valid: CV_8UC1 of rgb's size.
// CHECK-fails on other types or sizes, or alpha < 0 or not finite.
cv::Mat CombinedOverlay(const cv::Mat& rgb,
                        const cv::Mat& warped,
                        const cv::Mat& valid,
                        double alpha);

// The alignment picture of the report: rgb (CV_8UC3, BGR) darkened to 40 %,
// the Canny edges of its grey image drawn in green, the Canny edges of
// `warped` (CV_8UC1 or CV_16UC1, stretched as in CombinedOverlay) inside the
// valid region (eroded by 2 px so that the region's own border is no edge)
// drawn in magenta; where both coincide the pixel is white, so a well
// calibrated rig shows the board's edges white. Types and sizes as in
// CombinedOverlay (CHECK-fails otherwise).
cv::Mat EdgeAlignmentImage(const cv::Mat& rgb,
                           const cv::Mat& warped,
                           const cv::Mat& valid);

}  // namespace calib::thermal_rgb
