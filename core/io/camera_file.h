#pragma once

#include "core/camera/camera_model.h"

#include <string>

namespace calib {

// Reads a camera file: a ROS camera_info YAML (ost.yaml) or an OpenCV
// FileStorage camera.yaml (what calib_camera writes), or the lab's intrinsics
// text (rgb_intrinsic.txt: pinhole; thermal_intrinsic.txt or camera_model.txt:
// radtan5), which has no image size (image_size is then 0x0). The lab's
// reader is used when the text parses as `key: [numbers]` lines or the file
// name ends in .txt; the YAML readers otherwise. False with
// *error = "<path>[:line]: <what>" otherwise (the apps' ReadCameraFile puts
// the flag in front). *camera is only written on success.
bool ReadCameraSpecFile(const std::string& path,
                        CameraSpec* camera,
                        std::string* error);

}  // namespace calib
