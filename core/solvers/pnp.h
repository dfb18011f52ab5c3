#pragma once
// A camera's pose from 3-D points and their pixels, for any camera model.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace calib {

// camera_from_points of `camera` (type and params; image_size unused) from at
// least 4 points and their pixels: every pixel is unprojected through the
// model to its normalized ray, then cv::solvePnP (SQPnP) on the rays with an
// identity K and no distortion, refined by cv::solvePnPRefineLM; so every
// model works, fisheye included. *rms_px (may be null) gets the RMS per axis
// of the reprojection error through the model. std::nullopt when a pixel
// cannot be unprojected, a point projects behind the camera, or OpenCV fails.
std::optional<Rigid3> SolvePnP(const CameraSpec& camera,
                               const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector2d>& pixels,
                               double* rms_px);

}  // namespace calib
