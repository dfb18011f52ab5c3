// libFuzzer harness for the hand-eye poses readers: ParseStationPoses (text
// and OpenCV YAML) and ParseRobotPoses must never crash, and whatever they
// accept must be consistent and survive FormatStationPoses.
#include "core/io/station_poses_io.h"
#include "core/io/text_parsing.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

// FormatStationPoses writes shortest round-trip numbers; the read-back only
// renormalizes the quaternion.
constexpr double kRoundTripTol = 1e-9;
constexpr double kUnitTol = 1e-12;

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

void CheckError(const calib::ParseError& error, int num_lines) {
  Require(error.line >= 0 && error.line <= num_lines,
          "error line within the file");
  Require(!error.message.empty(), "error has a message");
  Require(error.text.find('\n') == std::string::npos, "error text is one line");
  Require(!error.ToString().empty(), "error formats");
}

void CheckPoses(const calib::StationPoses& poses,
                bool robot_only,
                int num_lines) {
  const size_t n = poses.base_from_gripper.size();
  Require(n > 0, "accepted poses are not empty");
  Require(robot_only ? poses.camera_from_target.empty()
                     : poses.camera_from_target.size() == n,
          "camera poses: one per station, none for robot-only files");
  Require(poses.line_numbers.size() == n && poses.labels.size() == n,
          "one line number and label per station");
  Require(poses.path == "fuzz.txt", "path is kept");
  for (size_t i = 0; i < n; ++i) {
    Require(poses.line_numbers[i] >= 1 && poses.line_numbers[i] <= num_lines,
            "line number within the file");
    Require(!poses.labels[i].empty(), "label is not empty");
    const calib::Rigid3& pose = poses.base_from_gripper[i];
    Require(pose.translation.allFinite() && pose.rotation.coeffs().allFinite(),
            "pose is finite");
    Require(pose.translation.cwiseAbs().maxCoeff() <= calib::kMaxCoordinate_m,
            "translation within 1e6 m");
    Require(std::abs(pose.rotation.norm() - 1.0) <= kUnitTol,
            "rotation is a unit quaternion");
    if (!robot_only) {
      const calib::Rigid3& camera = poses.camera_from_target[i];
      Require(camera.translation.allFinite() &&
                  std::abs(camera.rotation.norm() - 1.0) <= kUnitTol,
              "camera pose is finite and unit");
      Require(
          camera.translation.cwiseAbs().maxCoeff() <= calib::kMaxCoordinate_m,
          "camera translation within 1e6 m");
    }
  }
}

bool Near(const calib::Rigid3& a, const calib::Rigid3& b) {
  const double scale = 1.0 + a.translation.cwiseAbs().maxCoeff();
  return (a.translation - b.translation).norm() <= kRoundTripTol * scale &&
         calib::RotationAngleBetween(a.rotation, b.rotation) <= kRoundTripTol;
}

void CheckRoundTrip(const calib::StationPoses& poses, bool robot_only) {
  const std::string text = calib::FormatStationPoses(poses, "fuzz\nround trip");
  calib::StationPoses again;
  calib::ParseError error;
  const bool ok =
      robot_only ? calib::ParseRobotPoses(text, "fuzz.txt", &again, &error)
                 : calib::ParseStationPoses(text, "fuzz.txt", &again, &error);
  if (!ok) std::fprintf(stderr, "%s\n", error.ToString().c_str());
  Require(ok, "formatted poses parse");
  Require(again.size() == poses.size(), "round trip keeps the count");
  for (int i = 0; i < poses.size(); ++i) {
    Require(Near(poses.base_from_gripper[i], again.base_from_gripper[i]),
            "round trip keeps base_from_gripper");
    if (!robot_only) {
      Require(Near(poses.camera_from_target[i], again.camera_from_target[i]),
              "round trip keeps camera_from_target");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  // Lines as the readers count them (after a byte order mark, which is on
  // line 1 anyway).
  const int num_lines = static_cast<int>(calib::SplitLines(content).size());

  calib::StationPoses stations;
  calib::ParseError station_error;
  if (calib::ParseStationPoses(
          content, "fuzz.txt", &stations, &station_error)) {
    CheckPoses(stations, false, num_lines);
    CheckRoundTrip(stations, false);
  } else {
    CheckError(station_error, num_lines);
  }

  calib::StationPoses robot;
  calib::ParseError robot_error;
  if (calib::ParseRobotPoses(content, "fuzz.txt", &robot, &robot_error)) {
    CheckPoses(robot, true, num_lines);
    CheckRoundTrip(robot, true);
  } else {
    CheckError(robot_error, num_lines);
  }
  return 0;
}
