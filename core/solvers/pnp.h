#pragma once
// A camera's pose from 3-D points and their pixels, for any camera model.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <vector>

namespace calib {

// camera_from_points of `camera` (type and params; image_size unused) from at
// least 4 points and their pixels: every pixel is unprojected through the
// model to its normalized ray, then cv::solvePnP on the rays with an identity
// K and no distortion, started three ways (SQPnP, IPPE for planar points,
// OpenCV's iterative solve), each refined by cv::solvePnPRefineLM; the pose
// with the lowest pixel RMS is kept (SQPnP alone can end in a wrong minimum on
// a planar board). Every model works, fisheye included. *rms_px (may be null)
// gets the RMS per axis of the reprojection error through the model.
// std::nullopt when a pixel cannot be unprojected, or no start gives a pose
// with every point in front of the camera.
std::optional<Rigid3> SolvePnP(const CameraSpec& camera,
                               const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector2d>& pixels,
                               double* rms_px);

// One corner order's PnP (SolvePnPBothCornerOrders).
struct CornerOrderPnP {
  // camera_from_points; std::nullopt when SolvePnP failed (fewer than 4
  // pairs, a pixel that cannot be unprojected, OpenCV failed).
  std::optional<Rigid3> camera_from_points;
  // RMS per axis of the reprojection error (px); NaN without a pose.
  double rms_px = std::numeric_limits<double>::quiet_NaN();
  // The rotation angle of camera_from_points (deg, in [0, 180]); NaN without
  // a pose. For points in a frame that looks the camera's way (thermal_from_rgb)
  // the true order is the one near 0, its half turn near 180.
  double angle_deg = std::numeric_limits<double>::quiet_NaN();
  // The pairs PnP used, in increasing corner index: corners[k] indexes
  // `points`, pixels[k] is its pixel in this order.
  std::vector<int> corners;
  std::vector<Eigen::Vector2d> pixels;
};

// PnP of a chessboard seen with both corner orders, as detected and reversed.
struct CornerOrdersPnP {
  CornerOrderPnP as_detected;  // point i with pixels[i]
  CornerOrderPnP reversed;     // point i with pixels[n - 1 - i]
};

// A chessboard's corner order is ambiguous by a half turn: the board turned by
// 180 degrees about its normal through its centre looks the same, and maps
// corner (r, c) of a row-major cols x rows grid (index r * cols + c, the order
// of BoardCornerPoints) to (rows-1-r, cols-1-c), index n - 1 - i for n corners.
// This solves SolvePnP (above) for both orders: points[i] (any frame: the
// board's, or the points lifted into another camera) with pixels[i] as
// detected, and with pixels[n - 1 - i] reversed; each over the indices i where
// both entries exist. Which order is right is the caller's decision (the
// smaller rotation, or agreement with a robot's motion); for a board whose
// order is unique (ChArUco) only as_detected means anything. For a planar
// board in its own frame the reversed pose is camera_from_board * half_turn,
// half_turn(x, y, z) = (2 cx - x, 2 cy - y, z) about the centre (cx, cy).
// CHECKs that points and pixels have the same size; every data failure is a
// CornerOrderPnP without a pose.
CornerOrdersPnP SolvePnPBothCornerOrders(
    const CameraSpec& camera,
    const std::vector<std::optional<Eigen::Vector3d>>& points,
    const std::vector<std::optional<Eigen::Vector2d>>& pixels);

}  // namespace calib
