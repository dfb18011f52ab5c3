// The helpers of calib_synth that more than one --kind uses
// (apps/calib_synth/synth_kinds.h).

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/geometry/rigid3.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"
#include "core/synthetic/board_images.h"

#include <Eigen/Core>
#include <gflags/gflags.h>
#include <opencv2/imgcodecs.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

DECLARE_double(blur_px);
DECLARE_string(image_size);
DECLARE_string(intrinsics);
DECLARE_string(model);
DECLARE_double(noise);
DECLARE_int32(supersampling);
DECLARE_string(truth);

namespace calib {
namespace synth {
namespace {

// The default intrinsics of --intrinsics for a 640x480 image, in model order.
std::vector<double> DefaultIntrinsics640x480(CameraModelType type) {
  return VisitCameraModel(type, [](auto model) {
    const auto& params = decltype(model)::kTypicalParams640x480;
    return std::vector<double>(params.begin(), params.end());
  });
}

// "WxH" with 16 <= W, H <= 8192.
bool ParseImageSize(const std::string& text, Eigen::Vector2i* size) {
  const size_t x = text.find('x');
  if (x == std::string::npos) return false;
  double w, h;
  if (!ParseFiniteDouble(std::string_view(text).substr(0, x), &w) ||
      !ParseFiniteDouble(std::string_view(text).substr(x + 1), &h)) {
    return false;
  }
  if (w != static_cast<int>(w) || h != static_cast<int>(h)) return false;
  if (!(w >= 16 && w <= 8192 && h >= 16 && h <= 8192)) return false;
  *size = Eigen::Vector2i(static_cast<int>(w), static_cast<int>(h));
  return true;
}

}  // namespace

int TruthFromFlag(Rigid3* truth) {
  std::vector<double> v;
  for (const std::string_view token : TokenizeNumericLine(FLAGS_truth)) {
    double value;
    if (!ParseFiniteDouble(token, &value)) {
      return Fail(kExitUsageError,
                  "--truth: '" + std::string(token) + "' is not a number");
    }
    v.push_back(value);
  }
  if (v.size() == 6) {
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    *truth = Rigid3(QuaternionFromRotationVector(
                        Eigen::Vector3d(v[3], v[4], v[5]) * kDegToRad),
                    Eigen::Vector3d(v[0], v[1], v[2]));
    return kExitSuccess;
  }
  if (v.size() != 7) {
    return Fail(kExitUsageError,
                "--truth needs 7 numbers x,y,z,qx,qy,qz,qw (or 6: x,y,z and a "
                "rotation vector rx,ry,rz in degrees), got " +
                    std::to_string(v.size()));
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 1e-9))
    return Fail(kExitUsageError, "--truth: the quaternion is zero");
  *truth = Rigid3(q, Eigen::Vector3d(v[0], v[1], v[2]));
  return kExitSuccess;
}

std::string FormatList(const double* values, size_t n) {
  std::string text = "[";
  for (size_t i = 0; i < n; ++i) {
    text += (i == 0 ? "" : ", ") + FormatDouble(values[i]);
  }
  return text + "]";
}

int CameraFromFlags(CameraSpec* camera) {
  const std::optional<CameraModelType> type =
      CameraModelTypeFromName(FLAGS_model);
  if (!type) {
    return Fail(kExitUsageError,
                "--model must be " + CameraModelNamesText() + ", got '" +
                    FLAGS_model + "'");
  }
  Eigen::Vector2i image_size;
  if (!ParseImageSize(FLAGS_image_size, &image_size)) {
    return Fail(kExitUsageError,
                "--image_size must be WxH with whole numbers from 16 to 8192, "
                "got '" +
                    FLAGS_image_size + "'");
  }
  std::vector<double> params;
  if (FLAGS_intrinsics.empty()) {
    // The 640x480 default scaled to the image: same field of view, centre in
    // the middle.
    params = DefaultIntrinsics640x480(*type);
    params[0] *= image_size.x() / 640.0;
    params[1] *= image_size.x() / 640.0;
    params[2] = (image_size.x() - 1) / 2.0;
    params[3] = (image_size.y() - 1) / 2.0;
  } else {
    for (const std::string_view token : TokenizeNumericLine(FLAGS_intrinsics)) {
      double value;
      if (!ParseFiniteDouble(token, &value)) {
        return Fail(
            kExitUsageError,
            "--intrinsics: '" + std::string(token) + "' is not a number");
      }
      params.push_back(value);
    }
    if (static_cast<int>(params.size()) != NumParams(*type)) {
      std::string names;
      for (const std::string& name : ParamNames(*type)) {
        names += (names.empty() ? "" : ",") + name;
      }
      return Fail(kExitUsageError,
                  "--intrinsics needs " + std::to_string(NumParams(*type)) +
                      " numbers for --model=" + FLAGS_model + " (" + names +
                      "), got " + std::to_string(params.size()));
    }
    if (!(params[0] > 0.0 && params[1] > 0.0)) {
      return Fail(kExitUsageError, "--intrinsics: fx and fy must be positive");
    }
  }
  camera->type = *type;
  camera->params = params;
  camera->image_size = image_size;
  return kExitSuccess;
}

bool FlagGiven(const char* name) {
  return !gflags::GetCommandLineFlagInfoOrDie(name).is_default;
}

int RefuseGivenFlags(std::initializer_list<const char*> names,
                     const std::string& why) {
  for (const char* name : names) {
    if (FlagGiven(name))
      return Fail(kExitUsageError, std::string("--") + name + why);
  }
  return kExitSuccess;
}

bool AddPng(const cv::Mat& image,
            const std::string& path,
            AtomicFileSet* files) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) return false;
  files->Add(path, std::string(png.begin(), png.end()));
  return true;
}

int ChessboardFromFlag(const std::string& board_text, BoardSpec* spec) {
  std::string error;
  if (!ParseBoardSpec(board_text, spec, &error))
    return Fail(kExitUsageError, "--board: " + error);
  if (spec->kind != BoardKind::kChessboard) {
    return Fail(kExitUsageError,
                "--board: only chessboard boards can be rendered, got '" +
                    board_text + "'");
  }
  return kExitSuccess;
}

int CheckNoiseAndBlurFlags() {
  if (!(FLAGS_noise >= 0.0 && FLAGS_noise <= 100.0))
    return Fail(kExitUsageError, "--noise must be between 0 and 100");
  if (!(FLAGS_blur_px >= 0.0 && FLAGS_blur_px <= 20.0))
    return Fail(kExitUsageError, "--blur_px must be between 0 and 20");
  return kExitSuccess;
}

int CheckBoardRenderingFlags(const std::string& board_text, BoardSpec* spec) {
  if (const int status = ChessboardFromFlag(board_text, spec);
      status != kExitSuccess)
    return status;
  if (const int status = CheckNoiseAndBlurFlags(); status != kExitSuccess)
    return status;
  if (FLAGS_supersampling < 1 || FLAGS_supersampling > 16)
    return Fail(kExitUsageError, "--supersampling must be between 1 and 16");
  return kExitSuccess;
}

BoardImageOptions BoardImageOptionsFromFlags(const BoardSpec& spec) {
  BoardImageOptions options;
  options.board = spec.board;
  options.supersampling = FLAGS_supersampling;
  options.blur_sigma_px = FLAGS_blur_px;
  options.noise_sigma = FLAGS_noise;
  return options;
}

}  // namespace synth
}  // namespace calib
