#pragma once

// The calibration as the camera files carry it: ROS camera_info (ost.yaml) and
// OpenCV's quality numbers (camera.yaml), from an intrinsics::Result. Shared
// by calib_camera and any other front end that writes those files.

#include "core/io/camera_yaml.h"
#include "problems/intrinsics/intrinsics_types.h"

#include <string>

namespace calib::intrinsics {

// The camera_info of `result`'s refined intrinsics: image size (px) and model
// from `result`, K (px) and the OpenCV-ordered distortion coefficients of the
// refined parameters, identity rectification, P = [K | 0]; distortion_model
// is RosDistortionModelName(result.model) (calib's own name for a model ROS
// has none for, e.g. "double_sphere"). `result` must be ok (CHECK: refined
// parameters of result.model's size). The name is not checked: pass the info
// to CheckCameraInfo before writing it.
CameraInfo CameraInfoFromResult(const Result& result,
                                const std::string& camera_name);

// OpenCV's reprojection errors of `result` (px), as cv::calibrateCamera
// defines them: sqrt(mean |r|^2) over corners, the 2-D norm, i.e. our
// per-axis RMS times sqrt(2); overall (result.all) and per used view
// (result.views order).
CalibrationQuality QualityFromResult(const Result& result);

}  // namespace calib::intrinsics
