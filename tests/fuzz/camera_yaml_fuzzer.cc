// libFuzzer harness for both camera readers (ROS ost.yaml with yaml-cpp, OpenCV
// camera.yaml with cv::FileStorage): arbitrary text must not crash them, a
// failure has a message, and whatever they accept is valid (CheckCameraInfo)
// and survives a write/read round trip through both writers unchanged.
#include "core/io/camera_yaml.h"

#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

bool SameInfo(const calib::CameraInfo& a, const calib::CameraInfo& b) {
  return a.camera_name == b.camera_name && a.image_width == b.image_width &&
         a.image_height == b.image_height &&
         a.distortion_model == b.distortion_model &&
         a.camera_matrix == b.camera_matrix &&
         a.distortion_coefficients == b.distortion_coefficients &&
         a.rectification_matrix == b.rectification_matrix &&
         a.projection_matrix == b.projection_matrix;
}

void CheckValid(const calib::CameraInfo& info) {
  std::string error;
  if (!calib::CheckCameraInfo(info, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    Require(false, "accepted info is valid");
  }
}

// ROS writer -> ROS reader gives the same info; so does the OpenCV writer ->
// OpenCV reader, for everything camera.yaml stores.
void CheckRoundTrips(const calib::CameraInfo& info,
                     const calib::CalibrationQuality& quality) {
  const std::string ros = calib::CameraInfoToRosYaml(info);
  calib::CameraInfo again;
  std::string error;
  if (!calib::CameraInfoFromRosYaml(ros, "fuzz.yaml", &again, &error)) {
    std::fprintf(stderr, "%s\n--- written:\n%s\n", error.c_str(), ros.c_str());
    Require(false, "written ROS YAML reads back");
  }
  Require(SameInfo(info, again), "ROS round trip keeps everything");

  std::string opencv;
  Require(calib::CameraInfoToOpenCvYaml(info, quality, &opencv, &error),
          "OpenCV writer succeeds");
  calib::CameraInfo from_opencv;
  calib::CalibrationQuality quality_again;
  if (!calib::CameraInfoFromOpenCvYaml(
          opencv, "fuzz.yaml", &from_opencv, &quality_again, &error)) {
    std::fprintf(
        stderr, "%s\n--- written:\n%s\n", error.c_str(), opencv.c_str());
    Require(false, "written OpenCV YAML reads back");
  }
  calib::CameraInfo expected = info;
  expected.rectification_matrix.setIdentity();
  expected.projection_matrix =
      calib::ProjectionFromCameraMatrix(info.camera_matrix);
  if (!SameInfo(expected, from_opencv)) {
    std::fprintf(stderr, "--- written:\n%s\n", opencv.c_str());
    Require(false, "OpenCV round trip keeps everything");
  }
  Require(
      quality_again.avg_reprojection_error == quality.avg_reprojection_error,
      "OpenCV round trip keeps the average error");
  Require(quality_again.per_view_reprojection_errors ==
              quality.per_view_reprojection_errors,
          "OpenCV round trip keeps the per-view errors");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // OpenCV logs nothing we need, and its threads only slow the fuzzer down.
  static const bool once = [] {
    cv::setNumThreads(0);
    return true;
  }();
  (void)once;
  const std::string text(reinterpret_cast<const char*>(data), size);

  calib::CameraInfo info;
  std::string error;
  if (calib::CameraInfoFromRosYaml(text, "fuzz.yaml", &info, &error)) {
    CheckValid(info);
    CheckRoundTrips(info, calib::CalibrationQuality());
  } else {
    Require(!error.empty(), "a ROS failure has a message");
  }

  calib::CameraInfo from_opencv;
  calib::CalibrationQuality quality;
  error.clear();
  if (calib::CameraInfoFromOpenCvYaml(
          text, "fuzz.yaml", &from_opencv, &quality, &error)) {
    CheckValid(from_opencv);
    Require(!quality.avg_reprojection_error ||
                (std::isfinite(*quality.avg_reprojection_error) &&
                 *quality.avg_reprojection_error >= 0.0),
            "average error finite and not negative");
    for (double value : quality.per_view_reprojection_errors) {
      Require(std::isfinite(value) && value >= 0.0,
              "per-view errors finite and not negative");
    }
    CheckRoundTrips(from_opencv, quality);
  } else {
    Require(!error.empty(), "an OpenCV failure has a message");
  }
  return 0;
}
