// libFuzzer harness for the point-cloud readers: ParsePointCloud over every
// format and ParseRigidTransformText must never crash, errors must be one
// printable line naming the source, and an accepted cloud must survive the
// three writers exactly.
//
// The first input byte picks the format (byte % 4: auto, PLY, XYZ, CSV) and
// the path (byte / 4 % 4: no extension, .ply, .xyz, .csv, which kAuto goes
// by); the rest is the content. ParseRigidTransformText reads the same
// content.
#include "core/geometry/rigid3.h"
#include "core/io/point_cloud_io.h"
#include "core/io/text_parsing.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

// Normals are stored normalised to within 1e-12 (CloudBuilder in
// core/io/point_cloud_io_internal.h).
constexpr double kUnitNormTol = 1e-9;

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

// One line of printable ASCII starting with "<source>: " or "<source>:<n>: ".
void CheckMessage(const std::string& message, const std::string& source) {
  Require(message.size() > source.size() + 2, "error has a message");
  Require(message.compare(0, source.size() + 1, source + ":") == 0,
          "error starts with the source");
  for (const char c : message) {
    Require(c >= 0x20 && c < 0x7f, "error is printable ASCII on one line");
  }
}

void CheckSameCloud(const calib::PointCloud& a, const calib::PointCloud& b) {
  Require(a.size() == b.size(), "round trip keeps the count");
  Require(a.has_normals() == b.has_normals(), "round trip keeps normals");
  for (int i = 0; i < a.size(); ++i) {
    Require(a.points[i] == b.points[i], "round trip keeps the points");
    if (a.has_normals())
      Require(a.normals[i] == b.normals[i], "round trip keeps the normals");
  }
}

void RoundTrip(const calib::PointCloud& cloud,
               const std::string& text,
               calib::PointCloudFormat format) {
  calib::PointCloud again;
  std::string error;
  Require(calib::ParsePointCloud(text, "again", format, &again, &error),
          "written cloud parses");
  CheckSameCloud(cloud, again);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  constexpr calib::PointCloudFormat kFormats[] = {
      calib::PointCloudFormat::kAuto,
      calib::PointCloudFormat::kPly,
      calib::PointCloudFormat::kXyz,
      calib::PointCloudFormat::kCsv};
  static const char* const kPaths[] = {
      "fuzz", "fuzz.ply", "fuzz.xyz", "fuzz.csv"};
  const calib::PointCloudFormat format = kFormats[data[0] % 4];
  const std::string path = kPaths[data[0] / 4 % 4];
  const std::string_view content(reinterpret_cast<const char*>(data + 1),
                                 size - 1);

  const calib::PointCloudFormat guessed =
      calib::GuessPointCloudFormat(path, content);
  Require(guessed != calib::PointCloudFormat::kAuto, "a guess is a format");

  calib::PointCloud cloud;
  std::string error;
  if (calib::ParsePointCloud(content, path, format, &cloud, &error)) {
    Require(error.empty(), "no error on success");
    Require(cloud.size() > 0, "an accepted cloud has points");
    Require(cloud.path == path, "path is kept");
    Require(cloud.normals.empty() || cloud.has_normals(),
            "no normals or one per point");
    for (int i = 0; i < cloud.size(); ++i) {
      Require(cloud.points[i].allFinite(), "points are finite");
      Require(cloud.points[i].cwiseAbs().maxCoeff() <= calib::kMaxCoordinate_m,
              "coordinates within 1e6 m");
      if (cloud.has_normals()) {
        Require(std::abs(cloud.normals[i].norm() - 1.0) <= kUnitNormTol,
                "normals are unit vectors");
      }
    }
    RoundTrip(cloud,
              calib::PointCloudToPly(cloud, false, "fuzz\nround trip"),
              calib::PointCloudFormat::kPly);
    RoundTrip(cloud,
              calib::PointCloudToPly(cloud, true),
              calib::PointCloudFormat::kPly);
    RoundTrip(
        cloud, calib::PointCloudToXyz(cloud), calib::PointCloudFormat::kXyz);
  } else {
    Require(cloud.size() == 0 && cloud.path.empty(), "cloud untouched");
    CheckMessage(error, path);
  }

  calib::Rigid3 transform;
  std::string transform_error;
  if (calib::ParseRigidTransformText(
          content, "--init", &transform, &transform_error)) {
    Require(std::abs(transform.rotation.norm() - 1.0) <= 1e-12,
            "the rotation is a unit quaternion");
    Require(transform.translation.allFinite(), "the translation is finite");
  } else {
    Require(transform.translation.isZero(0.0), "transform untouched");
    CheckMessage(transform_error, "--init");
  }
  return 0;
}
