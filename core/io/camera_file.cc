#include "core/io/camera_file.h"

#include "core/io/camera_yaml.h"
#include "core/io/lab_text.h"
#include "core/io/text_parsing.h"

#include <filesystem>
#include <optional>
#include <vector>

namespace calib {

bool ReadCameraSpecFile(const std::string& path,
                        CameraSpec* camera,
                        std::string* error) {
  std::string text;
  if (!ReadTextFile(path, &text, error)) return false;
  // The lab's text when the file reads as `key: [numbers]` lines, or is a
  // .txt (then the lab reader's error is the one to show); YAML otherwise.
  std::vector<LabTextEntry> entries;
  std::string lab_error;
  const bool lab_text = ParseLabText(text, path, &entries, &lab_error);
  const bool txt = std::filesystem::path(path).extension() == ".txt";
  if (lab_text || txt) {
    LabIntrinsics lab;
    if (!ParseLabIntrinsics(text, path, &lab, error)) return false;
    camera->type =
        lab.distortion ? CameraModelType::kRadtan5 : CameraModelType::kPinhole;
    camera->params.assign(lab.intrinsic.begin(), lab.intrinsic.end());
    if (lab.distortion) {
      camera->params.insert(
          camera->params.end(), lab.distortion->begin(), lab.distortion->end());
    }
    camera->image_size = Eigen::Vector2i::Zero();
    return true;
  }
  CameraInfo info;
  std::string ros_error, cv_error;
  if (!CameraInfoFromRosYaml(text, path, &info, &ros_error) &&
      !CameraInfoFromOpenCvYaml(text, path, &info, nullptr, &cv_error)) {
    *error = ros_error;
    return false;
  }
  const auto model = CameraModelTypeFromRosName(info.distortion_model);
  std::optional<std::vector<double>> p;
  if (model) {
    p = ParamsFromOpenCV(
        *model, info.camera_matrix, info.distortion_coefficients);
  }
  if (!p) {
    *error = path + ": the camera matrix or distortion of model '" +
             info.distortion_model + "' cannot be used";
    return false;
  }
  camera->type = *model;
  camera->params = *p;
  camera->image_size = Eigen::Vector2i(info.image_width, info.image_height);
  return true;
}

}  // namespace calib
