#pragma once

// The camera models calib knows, by name, for code that chooses one at run
// time: the enum that selects one, its names in calib, ROS and files, its
// parameter names, the OpenCV conversions, and Project / Unproject. All of it
// is generated from the model list (camera_model_list.h, which says how to add
// a model) and the traits of the model structs (model_traits.h): nothing here
// names a model. The structs themselves (pinhole.h, radtan5.h, rational8.h,
// kannala_brandt4.h, double_sphere.h) are stateless and templated on the
// scalar; code that needs ceres::Jet (cost functions) gets them through
// VisitCameraModel. docs/camera_models.md documents every model.
//
// Every parameter vector starts with [fx, fy, cx, cy] (pixels) followed by the
// model's own coefficients (OpenCV's order where OpenCV has the model); pixels
// have (0, 0) at the centre of the top-left pixel (docs/conventions.md).

#include "core/camera/camera_model_list.h"

#include <Eigen/Core>
#include <glog/logging.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// One value per line of CALIB_CAMERA_MODELS, in its order: kPinhole,
// kRadtan5, kRational8, kKannalaBrandt4, kDoubleSphere.
enum class CameraModelType {
#define CALIB_CAMERA_MODEL_ENUM(kEnum, Model) kEnum,
  CALIB_CAMERA_MODELS(CALIB_CAMERA_MODEL_ENUM)
#undef CALIB_CAMERA_MODEL_ENUM
};

// All model types, in enum order (for loops in tests and --help texts).
inline constexpr CameraModelType kAllCameraModelTypes[] = {
#define CALIB_CAMERA_MODEL_VALUE(kEnum, Model) CameraModelType::kEnum,
    CALIB_CAMERA_MODELS(CALIB_CAMERA_MODEL_VALUE)
#undef CALIB_CAMERA_MODEL_VALUE
};

// calib's name of a model (Model::kName): "pinhole", "radtan5", "rational8",
// "kannala_brandt4", "double_sphere" (the values of --model).
std::string CameraModelName(CameraModelType type);
// The model of a calib name (exact, lower case); std::nullopt for any other
// string.
std::optional<CameraModelType> CameraModelTypeFromName(std::string_view name);

// Every model's calib name, as text for messages and --help:
// "pinhole, radtan5, rational8, kannala_brandt4 or double_sphere"; with
// `with_ros_names`, each followed by its file name, e.g. "radtan5 (ROS
// plumb_bob)", "double_sphere (no ROS model)".
std::string CameraModelNamesText(bool with_ros_names = false);

// Whether ROS sensor_msgs/CameraInfo has a `distortion_model` for the model
// (Model::kRosName is not nullptr): false for kDoubleSphere, whose parameters
// no ROS tool (image_geometry, image_proc) can use.
bool HasRosDistortionModel(CameraModelType type);
// The `distortion_model` written to camera files (ost.yaml, camera.yaml):
// ROS's name, "plumb_bob" for kPinhole (written with D = 0) and kRadtan5,
// "rational_polynomial" for kRational8, "equidistant" for kKannalaBrandt4;
// calib's name for a model ROS has none for ("double_sphere").
std::string RosDistortionModelName(CameraModelType type);
// The model of a file's `distortion_model`, the inverse of
// RosDistortionModelName: "plumb_bob" -> kRadtan5 (when several models write
// one name, the one with the most parameters: ROS cannot say "pinhole", and a
// plumb_bob file with D = 0 is a radtan5 with zero distortion),
// "rational_polynomial" -> kRational8, "equidistant" -> kKannalaBrandt4,
// "double_sphere" -> kDoubleSphere; std::nullopt for anything else (including
// calib's names of models that ROS has a name for).
std::optional<CameraModelType> CameraModelTypeFromRosName(
    std::string_view ros_name);

// The number of parameters of a model: 4, 9, 12, 8 or 6.
int NumParams(CameraModelType type);

// The names of a model's parameters in parameter order, e.g. {"fx", "fy",
// "cx", "cy", "k1", "k2", "p1", "p2", "k3"} for kRadtan5; used by reports and
// by --fix=k3,p1.
std::vector<std::string> ParamNames(CameraModelType type);
// The index of parameter `name` in the model's parameter vector; std::nullopt
// when the model has no such parameter (e.g. "k4" for kRadtan5).
std::optional<int> ParamIndex(CameraModelType type, std::string_view name);

// OpenCV's distortion-coefficient vector of a parameter vector (NumParams(type)
// doubles), what files store after K: [k1, k2, p1, p2, k3] for kRadtan5
// (cv::calibrateCamera's distCoeffs), [k1, k2, p1, p2, k3, k4, k5, k6] for
// kRational8 (CALIB_RATIONAL_MODEL), [k1, k2, k3, k4] for kKannalaBrandt4
// (cv::fisheye's D), five zeros for kPinhole (what ROS plumb_bob writes), and
// [xi, alpha] for kDoubleSphere (no OpenCV function reads those). In general:
// the parameters after fx..cy, padded with zeros to Model::kOpenCvMinLength.
std::vector<double> OpenCVDistortion(CameraModelType type,
                                     const double* params);
// The parameter vector of a camera matrix (K) and OpenCV distortion
// coefficients, the inverse of K() and OpenCVDistortion(). Accepted lengths,
// as OpenCV accepts them: kPinhole: any length with all coefficients zero
// (including none); kRadtan5: 4 (k3 = 0) or 5, or 8, 12, 14 with everything
// after k3 zero; kRational8: 4, 5 (k4..k6 = 0) or 8, or 12, 14 with the thin
// prism and tilt terms zero; kKannalaBrandt4: exactly 4; kDoubleSphere:
// exactly 2 (Model::kOpenCvLengths). Returns std::nullopt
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
// models; the negative optical axis for kKannalaBrandt4; outside the valid
// cone for kDoubleSphere).
bool Project(CameraModelType type,
             const double* params,
             const Eigen::Vector3d& p_in_camera,
             Eigen::Vector2d* pixel);

// The ray of a pixel under model `type`: (x, y, 1) for the perspective models
// (Model::kPerspective), a unit vector for the others; Project(ray) == pixel.
// Returns false, leaving *ray untouched, when the model cannot invert the
// pixel (outside the invertible part of the lens).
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
// Radtan5Model, Rational8Model, KannalaBrandt4Model, DoubleSphereModel) and
// returns its result: the one switch that turns the run-time enum into the
// compile-time struct that templated code (cost functions) needs, generated
// from CALIB_CAMERA_MODELS. Every model's branch is compiled, so the visitor
// must compile for each (use the traits, e.g. `if constexpr
// (Model::kPerspective)`, never the struct's name). Use as
//   VisitCameraModel(type, [&](auto model) {
//     using Model = decltype(model);
//     ... Model::kNumParams, Model::Project(...) ...
//   });
template <typename Visitor>
decltype(auto) VisitCameraModel(CameraModelType type, Visitor&& visitor) {
  switch (type) {
#define CALIB_CAMERA_MODEL_CASE(kEnum, Model) \
  case CameraModelType::kEnum:                \
    return visitor(Model{});
    CALIB_CAMERA_MODELS(CALIB_CAMERA_MODEL_CASE)
#undef CALIB_CAMERA_MODEL_CASE
  }
  LOG(FATAL) << "unknown CameraModelType " << static_cast<int>(type);
  return visitor(PinholeModel{});  // not reached
}

}  // namespace calib
