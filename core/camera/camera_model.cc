#include "core/camera/camera_model.h"

#include <glog/logging.h>

#include <algorithm>
#include <cstddef>

namespace calib {
namespace {

// Every model's first four parameters.
static_assert(PinholeModel::kFx == 0 && PinholeModel::kFy == 1 &&
              PinholeModel::kCx == 2 && PinholeModel::kCy == 3);
static_assert(Radtan5Model::kK1 == 4 && Rational8Model::kK1 == 4 &&
              KannalaBrandt4Model::kK1 == 4);

bool AllZero(const std::vector<double>& values, size_t begin) {
  return std::all_of(values.begin() + std::min(begin, values.size()),
                     values.end(),
                     [](double v) { return v == 0.0; });
}

}  // namespace

std::string CameraModelName(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
      return "pinhole";
    case CameraModelType::kRadtan5:
      return "radtan5";
    case CameraModelType::kRational8:
      return "rational8";
    case CameraModelType::kKannalaBrandt4:
      return "kannala_brandt4";
  }
  LOG(FATAL) << "unknown CameraModelType " << static_cast<int>(type);
  return "";
}

std::optional<CameraModelType> CameraModelTypeFromName(std::string_view name) {
  for (const CameraModelType type : kAllCameraModelTypes) {
    if (name == CameraModelName(type)) return type;
  }
  return std::nullopt;
}

std::string RosDistortionModelName(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
    case CameraModelType::kRadtan5:
      return "plumb_bob";
    case CameraModelType::kRational8:
      return "rational_polynomial";
    case CameraModelType::kKannalaBrandt4:
      return "equidistant";
  }
  LOG(FATAL) << "unknown CameraModelType " << static_cast<int>(type);
  return "";
}

std::optional<CameraModelType> CameraModelTypeFromRosName(
    std::string_view ros_name) {
  if (ros_name == "plumb_bob") return CameraModelType::kRadtan5;
  if (ros_name == "rational_polynomial") return CameraModelType::kRational8;
  if (ros_name == "equidistant") return CameraModelType::kKannalaBrandt4;
  return std::nullopt;
}

int NumParams(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
      return PinholeModel::kNumParams;
    case CameraModelType::kRadtan5:
      return Radtan5Model::kNumParams;
    case CameraModelType::kRational8:
      return Rational8Model::kNumParams;
    case CameraModelType::kKannalaBrandt4:
      return KannalaBrandt4Model::kNumParams;
  }
  LOG(FATAL) << "unknown CameraModelType " << static_cast<int>(type);
  return 0;
}

std::vector<std::string> ParamNames(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
      return {"fx", "fy", "cx", "cy"};
    case CameraModelType::kRadtan5:
      return {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
    case CameraModelType::kRational8:
      return {"fx",
              "fy",
              "cx",
              "cy",
              "k1",
              "k2",
              "p1",
              "p2",
              "k3",
              "k4",
              "k5",
              "k6"};
    case CameraModelType::kKannalaBrandt4:
      return {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
  }
  LOG(FATAL) << "unknown CameraModelType " << static_cast<int>(type);
  return {};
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
  switch (type) {
    case CameraModelType::kPinhole:
      return std::vector<double>(5, 0.0);
    case CameraModelType::kRadtan5:
    case CameraModelType::kRational8:
    case CameraModelType::kKannalaBrandt4:
      // The distortion coefficients follow fx, fy, cx, cy in OpenCV's order.
      return std::vector<double>(params + 4, params + NumParams(type));
  }
  LOG(FATAL) << "unknown CameraModelType " << static_cast<int>(type);
  return {};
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
  const size_t n = distortion.size();
  std::vector<double> params = {camera_matrix(0, 0),
                                camera_matrix(1, 1),
                                camera_matrix(0, 2),
                                camera_matrix(1, 2)};
  // How many of OpenCV's coefficients the model keeps, and which lengths it
  // takes (the rest must be zero).
  size_t kept = 0;
  switch (type) {
    case CameraModelType::kPinhole:
      if (!AllZero(distortion, 0)) return std::nullopt;
      return params;
    case CameraModelType::kRadtan5:
      if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
        return std::nullopt;
      }
      kept = 5;
      break;
    case CameraModelType::kRational8:
      if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
        return std::nullopt;
      }
      kept = 8;
      break;
    case CameraModelType::kKannalaBrandt4:
      if (n != 4) return std::nullopt;
      kept = 4;
      break;
  }
  if (!AllZero(distortion, kept)) return std::nullopt;
  for (size_t i = 0; i < kept; ++i) {
    params.push_back(i < n ? distortion[i] : 0.0);
  }
  CHECK_EQ(static_cast<int>(params.size()), NumParams(type));
  return params;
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
  bool ok = false;
  switch (type) {
    case CameraModelType::kPinhole:
      ok = PinholeModel::Project(params, p_in_camera.data(), result);
      break;
    case CameraModelType::kRadtan5:
      ok = Radtan5Model::Project(params, p_in_camera.data(), result);
      break;
    case CameraModelType::kRational8:
      ok = Rational8Model::Project(params, p_in_camera.data(), result);
      break;
    case CameraModelType::kKannalaBrandt4:
      ok = KannalaBrandt4Model::Project(params, p_in_camera.data(), result);
      break;
  }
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
  bool ok = false;
  switch (type) {
    case CameraModelType::kPinhole:
      ok = PinholeModel::Unproject(params, pixel.data(), result);
      break;
    case CameraModelType::kRadtan5:
      ok = Radtan5Model::Unproject(params, pixel.data(), result);
      break;
    case CameraModelType::kRational8:
      ok = Rational8Model::Unproject(params, pixel.data(), result);
      break;
    case CameraModelType::kKannalaBrandt4:
      ok = KannalaBrandt4Model::Unproject(params, pixel.data(), result);
      break;
  }
  if (!ok) return false;
  *ray = Eigen::Vector3d(result[0], result[1], result[2]);
  return true;
}

}  // namespace calib
