#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// The calibration of one camera as ROS' sensor_msgs/CameraInfo holds it, and as
// the two camera files of calib_camera store it (docs/formats.md): ost.yaml
// (the ROS camera_info layout of camera_calibration_parsers) and camera.yaml
// (OpenCV cv::FileStorage). A plain struct, with no dependency on the camera
// models of core/camera: the caller converts.
struct CameraInfo {
  std::string camera_name;
  int image_width = 0;   // pixels
  int image_height = 0;  // pixels
  // ROS name of the distortion model: "plumb_bob" (OpenCV k1 k2 p1 p2 k3),
  // "rational_polynomial" (k1 k2 p1 p2 k3 k4 k5 k6) or "equidistant" (OpenCV
  // fisheye k1 k2 k3 k4); calib's name of a model ROS has none for:
  // "double_sphere" (xi alpha), which only camera.yaml should carry.
  std::string distortion_model = "plumb_bob";
  // K = [fx 0 cx; 0 fy cy; 0 0 1], pixels; pixel (0,0) is the centre of the
  // top-left pixel (docs/conventions.md).
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();
  // In the model's order; 5, 8, 4 or 2 values (NumDistortionCoefficients).
  std::vector<double> distortion_coefficients;
  // R of ROS' stereo rectification; identity for a single camera.
  Eigen::Matrix3d rectification_matrix = Eigen::Matrix3d::Identity();
  // P = [K' | K' t] of ROS; [K | 0] for a single camera.
  Eigen::Matrix<double, 3, 4> projection_matrix =
      Eigen::Matrix<double, 3, 4>::Zero();
};

// Calibration quality written next to the intrinsics in camera.yaml (the keys
// of OpenCV's calibration sample).
struct CalibrationQuality {
  std::optional<double> avg_reprojection_error;      // RMS over all corners, px
  std::vector<double> per_view_reprojection_errors;  // RMS per view, px
};

// The number of distortion coefficients of a file's distortion model
// (core/camera's RosDistortionModelName): plumb_bob 5, rational_polynomial 8,
// equidistant 4, and for the models ROS has no name for their calib name
// (double_sphere 2: [xi, alpha]); std::nullopt for any other name.
std::optional<int> NumDistortionCoefficients(const std::string& model);
// The distortion models NumDistortionCoefficients knows, as text for messages:
// "plumb_bob, rational_polynomial, equidistant or double_sphere".
std::string KnownDistortionModels();

// [K | 0]: the projection matrix of a single, unrectified camera.
Eigen::Matrix<double, 3, 4> ProjectionFromCameraMatrix(
    const Eigen::Matrix3d& camera_matrix);

// True when `info` is what the readers accept: positive image size, a known
// distortion model with its number of coefficients, every number finite, a
// camera name of UTF-8 text without control characters (tab, newline, NUL:
// cv::FileStorage does not keep them) and at most 1024 bytes. Otherwise false
// with *error saying what is wrong (without a path).
bool CheckCameraInfo(const CameraInfo& info, std::string* error);

// ---- ost.yaml: ROS camera_info YAML --------------------------------------

// The ROS camera_info YAML of `info`, in the layout of ROS'
// camera_calibration_parsers (writeCalibrationYml), key for key:
//   image_width: 640
//   image_height: 480
//   camera_name: narrow_stereo
//   camera_matrix:
//     rows: 3
//     cols: 3
//     data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]
//   distortion_model: plumb_bob
//   distortion_coefficients:
//     rows: 1
//     cols: 5
//     data: [k1, k2, p1, p2, k3]
//   rectification_matrix: {rows: 3, cols: 3, data} (block style as above)
//   projection_matrix: {rows: 3, cols: 4, data} (block style as above)
// Matrices are row-major. Numbers are the shortest text that reads back as
// the same double (so a round trip is exact); non-finite numbers are written
// as .nan / .inf, which the reader rejects. Ends with a newline. The caller
// writes the text (AtomicFileSet).
std::string CameraInfoToRosYaml(const CameraInfo& info);

// Reads a ROS camera_info YAML document (ost.yaml, or what
// camera_calibration_parsers and camera_info_manager write). Required keys:
// image_width, image_height (positive integers), camera_matrix,
// distortion_coefficients, rectification_matrix, projection_matrix (each a map
// {rows, cols, data} with rows * cols == the length of data, 3x3, 1xN (or
// Nx1), 3x3, 3x4), every number finite. distortion_model must be plumb_bob,
// rational_polynomial or equidistant with 5, 8 or 4 coefficients, or
// double_sphere with 2 (a calib file in the ROS layout, as calib_synth's
// ground truth: ROS tools cannot use it); when the key is absent the model is
// plumb_bob, as in ROS. camera_name is optional (then
// "unknown", as in ROS). Other keys are ignored; a key given twice is an error.
// `path` is used only in messages. False, with *error =
// "<path>:<line>: '<key>' <what>" (the line when known), on any problem;
// *info is only written on success. Never throws.
bool CameraInfoFromRosYaml(const std::string& yaml_text,
                           const std::string& path,
                           CameraInfo* info,
                           std::string* error);

// ---- camera.yaml: OpenCV FileStorage ---------------------------------------

// The OpenCV FileStorage YAML ("%YAML:1.0") of `info` and `quality`, written by
// cv::FileStorage (WRITE | MEMORY), so cv::FileStorage in C++ and Python
// (cv2.FileStorage) reads it: camera_name, image_width, image_height,
// distortion_model (strings and integers), camera_matrix (3x3 opencv-matrix,
// dt d), distortion_coefficients (1xN opencv-matrix, dt d), and when given
// avg_reprojection_error (a real) and per_view_reprojection_errors (Nx1
// opencv-matrix, dt d). False, with *error, only when OpenCV refuses to write
// (not expected); *text is then unchanged.
bool CameraInfoToOpenCvYaml(const CameraInfo& info,
                            const CalibrationQuality& quality,
                            std::string* text,
                            std::string* error);

// Reads a camera.yaml as written above, or by OpenCV's calibration sample.
// Required: camera_matrix (3x3), distortion_coefficients (1xN or Nx1),
// image_width, image_height (positive integers). Optional: camera_name
// (default ""), distortion_model (default: from the coefficient count, 5
// plumb_bob, 8 rational_polynomial, 4 equidistant), avg_reprojection_error
// (finite, >= 0), per_view_reprojection_errors (1xN or Nx1, finite, >= 0).
// rectification_matrix is set to the identity and projection_matrix to
// [K | 0]. The same checks as CameraInfoFromRosYaml; errors are
// "<path>: '<key>' <what>" (FileStorage does not report lines of nodes) or
// "<path>: malformed OpenCV YAML: <OpenCV's message>". `quality` may be null.
// *info and *quality are only written on success. Never throws.
bool CameraInfoFromOpenCvYaml(const std::string& yaml_text,
                              const std::string& path,
                              CameraInfo* info,
                              CalibrationQuality* quality,
                              std::string* error);

}  // namespace calib
