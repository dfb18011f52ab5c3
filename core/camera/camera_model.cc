#include "core/camera/camera_model.h"

#include <glog/logging.h>

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <string_view>

namespace calib {
namespace {

// Every model's first four parameters are [fx, fy, cx, cy] (K() and the file
// conversions rely on it), and its traits agree with its size.
#define CALIB_CHECK_MODEL_LAYOUT(kEnum, Model)                           \
  static_assert(Model::kFx == 0 && Model::kFy == 1 && Model::kCx == 2 && \
                Model::kCy == 3);                                        \
  static_assert(Model::kParamNames.size() == Model::kNumParams);         \
  static_assert(Model::kTypicalParams640x480.size() == Model::kNumParams);
CALIB_CAMERA_MODELS(CALIB_CHECK_MODEL_LAYOUT)
#undef CALIB_CHECK_MODEL_LAYOUT

bool AllZero(const std::vector<double>& values, size_t begin) {
  return std::all_of(values.begin() + std::min(begin, values.size()),
                     values.end(),
                     [](double v) { return v == 0.0; });
}

}  // namespace

std::string CameraModelName(CameraModelType type) {
  return VisitCameraModel(
      type, [](auto model) { return std::string(decltype(model)::kName); });
}

std::optional<CameraModelType> CameraModelTypeFromName(std::string_view name) {
  for (const CameraModelType type : kAllCameraModelTypes) {
    if (name == CameraModelName(type)) return type;
  }
  return std::nullopt;
}

std::string CameraModelNamesText(bool with_ros_names) {
  std::string text;
  const size_t n = std::size(kAllCameraModelTypes);
  for (size_t i = 0; i < n; ++i) {
    const CameraModelType type = kAllCameraModelTypes[i];
    text += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + CameraModelName(type);
    if (with_ros_names) {
      text += HasRosDistortionModel(type)
                  ? " (ROS " + RosDistortionModelName(type) + ")"
                  : std::string(" (no ROS model)");
    }
  }
  return text;
}

bool HasRosDistortionModel(CameraModelType type) {
  return VisitCameraModel(
      type, [](auto model) { return decltype(model)::kRosName != nullptr; });
}

std::string RosDistortionModelName(CameraModelType type) {
  return VisitCameraModel(type, [](auto model) {
    using Model = decltype(model);
    return std::string(Model::kRosName != nullptr ? Model::kRosName
                                                  : Model::kName);
  });
}

std::optional<CameraModelType> CameraModelTypeFromRosName(
    std::string_view ros_name) {
  std::optional<CameraModelType> found;
  for (const CameraModelType type : kAllCameraModelTypes) {
    if (ros_name != RosDistortionModelName(type)) continue;
    if (!found || NumParams(type) > NumParams(*found)) found = type;
  }
  return found;
}

int NumParams(CameraModelType type) {
  return VisitCameraModel(
      type, [](auto model) { return decltype(model)::kNumParams; });
}

std::vector<std::string> ParamNames(CameraModelType type) {
  return VisitCameraModel(type, [](auto model) {
    using Model = decltype(model);
    return std::vector<std::string>(Model::kParamNames.begin(),
                                    Model::kParamNames.end());
  });
}

std::optional<int> ParamIndex(CameraModelType type, std::string_view name) {
  const std::vector<std::string> names = ParamNames(type);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::vector<double> OpenCVDistortion(CameraModelType type,
                                     const double* params) {
  CHECK(params != nullptr);
  return VisitCameraModel(type, [&](auto model) {
    using Model = decltype(model);
    // The coefficients follow fx, fy, cx, cy in OpenCV's order.
    std::vector<double> distortion(params + 4, params + Model::kNumParams);
    if (static_cast<int>(distortion.size()) < Model::kOpenCvMinLength) {
      distortion.resize(Model::kOpenCvMinLength, 0.0);
    }
    return distortion;
  });
}

std::optional<std::vector<double>> ParamsFromOpenCV(
    CameraModelType type,
    const Eigen::Matrix3d& camera_matrix,
    const std::vector<double>& distortion) {
  if (camera_matrix(0, 1) != 0.0 || camera_matrix(1, 0) != 0.0 ||
      camera_matrix(2, 0) != 0.0 || camera_matrix(2, 1) != 0.0 ||
      camera_matrix(2, 2) != 1.0) {
    return std::nullopt;
  }
  return VisitCameraModel(
      type, [&](auto model) -> std::optional<std::vector<double>> {
        using Model = decltype(model);
        const size_t n = distortion.size();
        std::vector<double> params = {camera_matrix(0, 0),
                                      camera_matrix(1, 1),
                                      camera_matrix(0, 2),
                                      camera_matrix(1, 2)};
        // How many of OpenCV's coefficients the model keeps, and which
        // lengths it takes (the rest must be zero; no list = any length).
        const size_t kept = Model::kNumParams - 4;
        const auto& lengths = Model::kOpenCvLengths;
        if (!lengths.empty() &&
            std::find(lengths.begin(), lengths.end(), static_cast<int>(n)) ==
                lengths.end()) {
          return std::nullopt;
        }
        if (!AllZero(distortion, kept)) return std::nullopt;
        for (size_t i = 0; i < kept; ++i) {
          params.push_back(i < n ? distortion[i] : 0.0);
        }
        CHECK_EQ(static_cast<int>(params.size()), Model::kNumParams);
        return params;
      });
}

Eigen::Matrix3d K(const double* params) {
  CHECK(params != nullptr);
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = params[PinholeModel::kFx];
  k(1, 1) = params[PinholeModel::kFy];
  k(0, 2) = params[PinholeModel::kCx];
  k(1, 2) = params[PinholeModel::kCy];
  return k;
}

bool Project(CameraModelType type,
             const double* params,
             const Eigen::Vector3d& p_in_camera,
             Eigen::Vector2d* pixel) {
  CHECK(params != nullptr);
  CHECK(pixel != nullptr);
  double result[2];
  const bool ok = VisitCameraModel(type, [&](auto model) {
    return decltype(model)::Project(params, p_in_camera.data(), result);
  });
  if (!ok) return false;
  *pixel = Eigen::Vector2d(result[0], result[1]);
  return true;
}

bool Unproject(CameraModelType type,
               const double* params,
               const Eigen::Vector2d& pixel,
               Eigen::Vector3d* ray) {
  CHECK(params != nullptr);
  CHECK(ray != nullptr);
  double result[3];
  const bool ok = VisitCameraModel(type, [&](auto model) {
    return decltype(model)::Unproject(params, pixel.data(), result);
  });
  if (!ok) return false;
  *ray = Eigen::Vector3d(result[0], result[1], result[2]);
  return true;
}

}  // namespace calib
