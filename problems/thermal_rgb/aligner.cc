#include "problems/thermal_rgb/aligner.h"

#include "core/detect/thermal.h"
#include "core/io/camera_file.h"
#include "core/io/lab_text.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"
#include "core/report/number_format.h"

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

namespace calib::thermal_rgb {
namespace {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string SizeText(const Eigen::Vector2i& size) {
  return SizeText(size.x(), size.y());
}

// "8-bit with 3 channel(s)": an image's type in words.
std::string TypeText(const cv::Mat& image) {
  return std::to_string(8 * image.elemSize1()) + "-bit with " +
         std::to_string(image.channels()) + " channel(s)";
}

// The principal point (params[2], params[3]) strictly inside the image.
bool PrincipalPointInside(const std::vector<double>& params,
                          const Eigen::Vector2i& size) {
  return params[2] > 0 && params[3] > 0 && params[2] < size.x() &&
         params[3] < size.y();
}

WarpOptions ToWarpOptions(const AlignerOptions& options) {
  WarpOptions warp;
  warp.depth_scale_m = options.depth_scale_m;
  warp.num_threads = options.num_threads;
  return warp;
}

const AlignerOptions& Checked(const AlignerOptions& options) {
  std::string error;
  CHECK(options.Check(&error)) << error;
  return options;
}

}  // namespace

bool AlignerOptions::Check(std::string* error) const {
  if (!(std::isfinite(depth_scale_m) && depth_scale_m > 0.0)) {
    *error = "depth_scale_m must be a positive number, got " +
             FormatDouble(depth_scale_m);
    return false;
  }
  if (!(alpha >= 0.0 && alpha <= 1.0)) {
    *error = "alpha must be in [0, 1], got " + FormatDouble(alpha);
    return false;
  }
  if (num_threads < 0) {
    *error = "num_threads must be >= 0, got " + std::to_string(num_threads);
    return false;
  }
  return true;
}

Aligner::Aligner(const CameraSpec& rgb,
                 const CameraSpec& thermal,
                 const Rigid3& thermal_from_rgb,
                 const AlignerOptions& options)
    : options_(Checked(options)),
      warper_(rgb, thermal, thermal_from_rgb, ToWarpOptions(options)) {}

bool Aligner::ReadCalibration(const std::string& camera_model_path,
                              const std::string& rgb_intrinsics_path,
                              Calibration* calibration,
                              std::string* error) {
  std::string text;
  LabCameraModel model;
  if (!ReadTextFile(camera_model_path, &text, error) ||
      !ParseLabCameraModel(text, camera_model_path, &model, error)) {
    return false;
  }
  CameraSpec rgb;
  if (!ReadCameraSpecFile(rgb_intrinsics_path, &rgb, error)) return false;
  calibration->camera_model_path = camera_model_path;
  calibration->rgb_intrinsics_path = rgb_intrinsics_path;
  calibration->rgb = rgb;
  calibration->thermal.type = CameraModelType::kRadtan5;
  calibration->thermal.params.assign(model.intrinsic.begin(),
                                     model.intrinsic.end());
  calibration->thermal.params.insert(calibration->thermal.params.end(),
                                     model.distortion.begin(),
                                     model.distortion.end());
  calibration->thermal.image_size = Eigen::Vector2i::Zero();
  calibration->thermal_from_rgb = model.thermal_from_rgb;
  return true;
}

std::optional<Aligner> Aligner::FromCalibration(
    const Calibration& calibration,
    const Eigen::Vector2i& rgb_image_size,
    const Eigen::Vector2i& thermal_image_size,
    const AlignerOptions& options,
    std::string* error) {
  if (!options.Check(error)) return std::nullopt;
  if (!(rgb_image_size.x() > 0 && rgb_image_size.y() > 0)) {
    *error =
        "the RGB image size " + SizeText(rgb_image_size) + " is not positive";
    return std::nullopt;
  }
  if (!(thermal_image_size.x() >= 2 && thermal_image_size.y() >= 2)) {
    *error = "the thermal image size " + SizeText(thermal_image_size) +
             " is less than 2x2";
    return std::nullopt;
  }
  CameraSpec rgb = calibration.rgb;
  if (rgb.image_size.x() == 0) {
    rgb.image_size = rgb_image_size;
  } else if (rgb.image_size != rgb_image_size) {
    *error = calibration.rgb_intrinsics_path + " is for " +
             SizeText(rgb.image_size) + " images, the RGB images are " +
             SizeText(rgb_image_size);
    return std::nullopt;
  }
  CameraSpec thermal = calibration.thermal;
  thermal.image_size = thermal_image_size;
  // A principal point outside the image: intrinsics of another camera or
  // resolution.
  for (const auto& [path, camera, what] :
       {std::make_tuple(calibration.rgb_intrinsics_path, &rgb, "RGB"),
        std::make_tuple(calibration.camera_model_path, &thermal, "thermal")}) {
    if (!PrincipalPointInside(camera->params, camera->image_size)) {
      *error = path + ": the principal point (" +
               FormatFixed(camera->params[2], 1) + ", " +
               FormatFixed(camera->params[3], 1) + ") is outside the " +
               SizeText(camera->image_size) + " " + what +
               " image: intrinsics of another camera or resolution?";
      return std::nullopt;
    }
  }
  return Aligner(rgb, thermal, calibration.thermal_from_rgb, options);
}

std::optional<Aligner> Aligner::FromFiles(
    const std::string& camera_model_path,
    const std::string& rgb_intrinsics_path,
    const Eigen::Vector2i& rgb_image_size,
    const Eigen::Vector2i& thermal_image_size,
    const AlignerOptions& options,
    std::string* error) {
  Calibration calibration;
  if (!ReadCalibration(
          camera_model_path, rgb_intrinsics_path, &calibration, error)) {
    return std::nullopt;
  }
  return FromCalibration(
      calibration, rgb_image_size, thermal_image_size, options, error);
}

bool Aligner::Align(const cv::Mat& rgb,
                    const cv::Mat& depth,
                    const cv::Mat& thermal,
                    AlignedFrame* aligned,
                    std::string* error,
                    const PlaneFill* fill) const {
  CHECK(aligned != nullptr && error != nullptr);
  const Eigen::Vector2i& rgb_size = warper_.rgb().image_size;
  const Eigen::Vector2i& thermal_size = warper_.thermal().image_size;
  if (rgb.type() != CV_8UC3 && rgb.type() != CV_8UC1) {
    *error = "the RGB image is " + TypeText(rgb) +
             ", expected 8-bit with 3 (BGR) or 1 channel(s)";
    return false;
  }
  if (rgb.cols != rgb_size.x() || rgb.rows != rgb_size.y()) {
    *error = "the RGB image is " + SizeText(rgb.cols, rgb.rows) +
             ", the RGB camera's " + SizeText(rgb_size);
    return false;
  }
  if (depth.type() != CV_16UC1) {
    *error = "the depth image is " + TypeText(depth) +
             ", expected 16-bit with one (a RealSense depth PNG; an 8-bit "
             "depth has lost its metric values)";
    return false;
  }
  if (depth.size() != rgb.size()) {
    *error = "the depth image is " + SizeText(depth.cols, depth.rows) +
             ", the RGB image " + SizeText(rgb.cols, rgb.rows) +
             ": the depth must be aligned to the colour image";
    return false;
  }
  if (thermal.cols != thermal_size.x() || thermal.rows != thermal_size.y()) {
    *error = "the thermal image is " + SizeText(thermal.cols, thermal.rows) +
             ", the camera model's " + SizeText(thermal_size);
    return false;
  }
  cv::Mat thermal8;
  std::string why;
  if (!ThermalTo8Bit(thermal, &thermal8, &why)) {
    *error = "the thermal image: " + why;
    return false;
  }
  // As calib_thermal after a calibration: the overlay colours the 8-bit
  // thermal image; thermal_to_rgb keeps the levels of a one-channel 8- or
  // 16-bit image, and is the 8-bit grey of any other.
  cv::Mat valid;
  cv::Mat warped8 = warper_.Warp(depth, thermal8, fill, &valid);
  cv::Mat warped;
  if (thermal.type() == CV_16UC1) {
    warped = warper_.Warp(depth, thermal, fill, nullptr);
  } else {
    warped = warped8;  // the same image: 8-bit grey, or its grey version
  }
  cv::Mat rgb_bgr;
  if (rgb.type() == CV_8UC1) {
    cv::cvtColor(rgb, rgb_bgr, cv::COLOR_GRAY2BGR);
  } else {
    rgb_bgr = rgb;
  }
  aligned->combined = CombinedOverlay(rgb_bgr, warped8, valid, options_.alpha);
  aligned->thermal_to_rgb = std::move(warped);
  aligned->valid = std::move(valid);
  return true;
}

}  // namespace calib::thermal_rgb
