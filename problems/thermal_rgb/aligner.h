#pragma once

// Alignment of new RGB + depth + thermal frames with a saved calibration: the
// lab's align_thermal_to_rgb, as a library. An Aligner holds the rig (the RGB
// camera, the thermal camera and thermal_from_rgb) and a ThermalToRgbWarper
// built once for it (the RGB rays of every pixel, already rotated into the
// thermal frame), so each frame costs only the warp and the overlay:
//
//   std::string error;
//   std::optional<calib::thermal_rgb::Aligner> aligner =
//       calib::thermal_rgb::Aligner::FromFiles(
//           "camera_model.txt", "rgb_intrinsic.txt",
//           /*rgb_image_size=*/{640, 480}, /*thermal_image_size=*/{640, 512},
//           calib::thermal_rgb::AlignerOptions(), &error);
//   if (!aligner) { std::cerr << error << "\n"; return 1; }
//   for (each frame) {
//     calib::thermal_rgb::AlignedFrame aligned;
//     if (!aligner->Align(rgb, depth, thermal, &aligned, &error)) ...;
//     // aligned.thermal_to_rgb, aligned.combined
//   }
//
// The outputs are those calib_thermal writes as thermal_to_rgb.png and
// combined.png after a calibration (docs/calib_thermal.md), pixel for pixel
// when given the same PlaneFill (the calibration fills the depth holes inside
// its first frame's board; a new frame has no board, so by default holes
// stay holes).

#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "problems/thermal_rgb/warp.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>

namespace calib::thermal_rgb {

struct AlignerOptions {
  // Metres per depth unit (the RealSense D435 default: 1 mm).
  double depth_scale_m = 0.001;
  // Weight of the colour-mapped thermal image in AlignedFrame::combined
  // (CombinedOverlay), in [0, 1].
  double alpha = 0.3;
  // Threads of the warp (WarpOptions::num_threads): 0 = OpenCV's pool.
  int num_threads = 0;

  // True when the options are usable; else false with *error naming the
  // field ("depth_scale_m must be a positive number, got 0").
  bool Check(std::string* error) const;
};

// One aligned frame, in the RGB image's pixel grid.
struct AlignedFrame {
  // The thermal image warped into the RGB image (calib_thermal's
  // thermal_to_rgb.png): the thermal image's own levels and type for a
  // CV_8UC1 or CV_16UC1 thermal image, its 8-bit grey (ThermalTo8Bit of
  // core/detect/thermal.h) for any other; 0 where there is no thermal value.
  cv::Mat thermal_to_rgb;
  // CV_8UC1: 255 where a thermal value was sampled, 0 elsewhere.
  cv::Mat valid;
  // CV_8UC3 (BGR): the RGB image plus alpha x JET of the 8-bit thermal
  // (ThermalTo8Bit: a 16-bit image stretched by its 1 and 99 % percentiles)
  // where valid (calib_thermal's combined.png, CombinedOverlay of warp.h).
  cv::Mat combined;
};

class Aligner {
 public:
  // rgb: the RGB camera (any model, with its image size); thermal: the
  // thermal camera (camera_model.txt's intrinsic + distortion: radtan5, with
  // the thermal images' size); thermal_from_rgb: p_in_thermal =
  // thermal_from_rgb * p_in_rgb (metres). CHECK-fails where the
  // ThermalToRgbWarper does (parameter counts, sizes) and on options that
  // fail Check(): programming errors; FromFiles validates user input.
  // Costs one Unproject per RGB pixel (~1 ms for 640x480 pinhole).
  Aligner(const CameraSpec& rgb,
          const CameraSpec& thermal,
          const Rigid3& thermal_from_rgb,
          const AlignerOptions& options = AlignerOptions());

  // The files of a saved calibration, read and checked before any frame is
  // (the image sizes come with the first frame):
  //   camera_model_path: the lab's camera_model.txt (the thermal camera and
  //     thermal_from_rgb; ParseLabCameraModel of core/io/lab_text.h);
  //   rgb_intrinsics_path: what calib_thermal's --rgb_intrinsics accepts
  //     (the lab's rgb_intrinsic.txt, or an ost.yaml / camera.yaml of any
  //     model: ReadCameraSpecFile of core/io/camera_file.h).
  struct Calibration {
    std::string camera_model_path, rgb_intrinsics_path;  // for messages
    CameraSpec rgb;      // image_size 0x0 when the file names none
    CameraSpec thermal;  // radtan5; image_size 0x0 (camera_model.txt has none)
    Rigid3 thermal_from_rgb;
  };
  // False with *error ("<path>:<line>: <what>", ReadTextFile's or the
  // parsers' message) when a file cannot be read or parsed.
  static bool ReadCalibration(const std::string& camera_model_path,
                              const std::string& rgb_intrinsics_path,
                              Calibration* calibration,
                              std::string* error);

  // The Aligner of `calibration` for images of these sizes (the thermal one
  // at least 2x2). std::nullopt with *error on an RGB file that names another
  // size, a principal point outside its image (intrinsics of another camera
  // or resolution), or options that fail Check().
  static std::optional<Aligner> FromCalibration(
      const Calibration& calibration,
      const Eigen::Vector2i& rgb_image_size,
      const Eigen::Vector2i& thermal_image_size,
      const AlignerOptions& options,
      std::string* error);

  // ReadCalibration, then FromCalibration.
  static std::optional<Aligner> FromFiles(
      const std::string& camera_model_path,
      const std::string& rgb_intrinsics_path,
      const Eigen::Vector2i& rgb_image_size,
      const Eigen::Vector2i& thermal_image_size,
      const AlignerOptions& options,
      std::string* error);

  // Aligns one frame: rgb (CV_8UC3 BGR, or CV_8UC1 grey, taken as BGR) of
  // the RGB camera's size, depth (CV_16UC1, aligned to the RGB image, of its
  // size; value * depth_scale_m = z in the RGB frame, 0 = none), thermal (any
  // type ThermalTo8Bit takes, of the thermal camera's size). fill: optional,
  // the depth of the pixels without one inside a known plane's outline
  // (ThermalToRgbWarper::ComputeMaps). False with *error ("the depth image is
  // 8-bit with 3 channel(s), expected 16-bit with one", "the thermal image is
  // 320x256, the camera model's 640x512") and *aligned untouched on input
  // that does not fit. Thread-safe (const); a 16-bit thermal image is warped
  // twice (its own levels, and the 8-bit version for the overlay).
  bool Align(const cv::Mat& rgb,
             const cv::Mat& depth,
             const cv::Mat& thermal,
             AlignedFrame* aligned,
             std::string* error,
             const PlaneFill* fill = nullptr) const;

  const ThermalToRgbWarper& warper() const { return warper_; }
  const AlignerOptions& options() const { return options_; }

 private:
  AlignerOptions options_;
  ThermalToRgbWarper warper_;
};

}  // namespace calib::thermal_rgb
