#include "problems/intrinsics/camera_info.h"

#include "core/camera/camera_model.h"

#include <glog/logging.h>

#include <cmath>

namespace calib::intrinsics {

CameraInfo CameraInfoFromResult(const Result& result,
                                const std::string& camera_name) {
  CHECK_EQ(result.refined.params.size(),
           static_cast<size_t>(NumParams(result.model)));
  CameraInfo info;
  info.camera_name = camera_name;
  info.image_width = result.image_size.x();
  info.image_height = result.image_size.y();
  info.distortion_model = RosDistortionModelName(result.model);
  info.camera_matrix = K(result.refined.params.data());
  info.distortion_coefficients =
      OpenCVDistortion(result.model, result.refined.params.data());
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  return info;
}

CalibrationQuality QualityFromResult(const Result& result) {
  CalibrationQuality quality;
  quality.avg_reprojection_error = result.all.rms_px * std::sqrt(2.0);
  for (const ViewStats& view : result.views) {
    quality.per_view_reprojection_errors.push_back(view.rms_error_px *
                                                   std::sqrt(2.0));
  }
  return quality;
}

}  // namespace calib::intrinsics
