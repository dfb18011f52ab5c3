#pragma once

// The camera models calib knows, by name: the enum that selects one at run
// time, its names in calib, ROS and OpenCV, its parameter names, and Project /
// Unproject dispatched by a switch on the enum. The models themselves are
// stateless structs templated on the scalar (pinhole.h, radtan5.h,
// rational8.h, kannala_brandt4.h); code that needs ceres::Jet (cost functions)
// uses the structs directly. docs/camera_models.md documents every model.
//
// Every parameter vector starts with [fx, fy, cx, cy] (pixels) followed by the
// model's distortion coefficients in OpenCV's order; pixels have (0, 0) at the
// centre of the top-left pixel (docs/conventions.md).

#include "core/camera/kannala_brandt4.h"
#include "core/camera/pinhole.h"
#include "core/camera/radtan5.h"
#include "core/camera/rational8.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

enum class CameraModelType { kPinhole, kRadtan5, kRational8, kKannalaBrandt4 };

// All model types, in enum order (for loops in tests and --help texts).
inline constexpr CameraModelType kAllCameraModelTypes[] = {
    CameraModelType::kPinhole,
    CameraModelType::kRadtan5,
    CameraModelType::kRational8,
    CameraModelType::kKannalaBrandt4};

// calib's name of a model: "pinhole", "radtan5", "rational8",
// "kannala_brandt4" (the values of --model).
std::string CameraModelName(CameraModelType type);
// The model of a calib name (exact, lower case); std::nullopt for any other
// string.
std::optional<CameraModelType> CameraModelTypeFromName(std::string_view name);

// The ROS sensor_msgs/CameraInfo `distortion_model` of a model: "plumb_bob"
// for kPinhole (written with D = 0) and kRadtan5, "rational_polynomial" for
// kRational8, "equidistant" for kKannalaBrandt4.
std::string RosDistortionModelName(CameraModelType type);
// The model of a ROS `distortion_model`: "plumb_bob" -> kRadtan5 (ROS cannot
// say "pinhole"; a plumb_bob file with D = 0 is a radtan5 with zero
// distortion), "rational_polynomial" -> kRational8, "equidistant" ->
// kKannalaBrandt4; std::nullopt for anything else.
std::optional<CameraModelType> CameraModelTypeFromRosName(
    std::string_view ros_name);

// The number of parameters of a model: 4, 9, 12 or 8.
int NumParams(CameraModelType type);

// The names of a model's parameters in parameter order, e.g. {"fx", "fy",
// "cx", "cy", "k1", "k2", "p1", "p2", "k3"} for kRadtan5; used by reports and
// by --fix=k3,p1.
std::vector<std::string> ParamNames(CameraModelType type);
// The index of parameter `name` in the model's parameter vector; std::nullopt
// when the model has no such parameter (e.g. "k4" for kRadtan5).
std::optional<int> ParamIndex(CameraModelType type, std::string_view name);

// OpenCV's distortion-coefficient vector of a parameter vector (NumParams(type)
// doubles): [k1, k2, p1, p2, k3] for kRadtan5 (cv::calibrateCamera's
// distCoeffs), [k1, k2, p1, p2, k3, k4, k5, k6] for kRational8
// (CALIB_RATIONAL_MODEL), [k1, k2, k3, k4] for kKannalaBrandt4 (cv::fisheye's
// D), and five zeros for kPinhole (what ROS plumb_bob writes).
std::vector<double> OpenCVDistortion(CameraModelType type,
                                     const double* params);
// The parameter vector of a camera matrix (K) and OpenCV distortion
// coefficients, the inverse of K() and OpenCVDistortion(). Accepted lengths,
// as OpenCV accepts them: kPinhole: any length with all coefficients zero
// (including none); kRadtan5: 4 (k3 = 0) or 5, or 8, 12, 14 with everything
// after k3 zero; kRational8: 4, 5 (k4..k6 = 0) or 8, or 12, 14 with the thin
// prism and tilt terms zero; kKannalaBrandt4: exactly 4. Returns std::nullopt
// for any other length, for non-zero coefficients the model cannot represent,
// and for a K with skew or whose last row is not [0, 0, 1].
std::optional<std::vector<double>> ParamsFromOpenCV(
    CameraModelType type,
    const Eigen::Matrix3d& camera_matrix,
    const std::vector<double>& distortion);

// The intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1] of any model's parameters.
Eigen::Matrix3d K(const double* params);

// The pixel of p_in_camera under model `type` with parameters `params`
// (NumParams(type) doubles): the model's Project(). Returns false, leaving
// *pixel untouched, where the model is undefined (Z <= 0 for the perspective
// models; the negative optical axis for kKannalaBrandt4).
bool Project(CameraModelType type,
             const double* params,
             const Eigen::Vector3d& p_in_camera,
             Eigen::Vector2d* pixel);

// The ray of a pixel under model `type`: (x, y, 1) for the perspective models,
// a unit vector for kKannalaBrandt4; Project(ray) == pixel. Returns false,
// leaving *ray untouched, when the model's Newton inversion fails (the pixel
// is outside the invertible part of the lens).
bool Unproject(CameraModelType type,
               const double* params,
               const Eigen::Vector2d& pixel,
               Eigen::Vector3d* ray);

// One camera: its model, parameters (NumParams(type) values, see above) and
// image size (width, height) in pixels. Used where two cameras meet (the
// thermal-to-RGB rig, its synthetic frames, the warp).
struct CameraSpec {
  CameraModelType type = CameraModelType::kPinhole;
  std::vector<double> params;
  Eigen::Vector2i image_size = Eigen::Vector2i::Zero();
};

// Calls visitor(Model{}) with the model struct of `type` (PinholeModel,
// Radtan5Model, Rational8Model, KannalaBrandt4Model) and returns its result:
// the one switch that turns the run-time enum into the compile-time struct
// that templated code (cost functions) needs. Use as
//   VisitCameraModel(type, [&](auto model) {
//     using Model = decltype(model);
//     ... Model::kNumParams, Model::Project(...) ...
//   });
template <typename Visitor>
decltype(auto) VisitCameraModel(CameraModelType type, Visitor&& visitor) {
  switch (type) {
    case CameraModelType::kPinhole:
      return visitor(PinholeModel{});
    case CameraModelType::kRadtan5:
      return visitor(Radtan5Model{});
    case CameraModelType::kRational8:
      return visitor(Rational8Model{});
    case CameraModelType::kKannalaBrandt4:
      break;
  }
  return visitor(KannalaBrandt4Model{});
}

}  // namespace calib
