#include "core/io/point_cloud_io.h"

#include "core/io/point_cloud_io_internal.h"
#include "core/io/text_parsing.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <glog/logging.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace calib {
namespace point_cloud_internal {

std::string Short(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(
      buffer, buffer + sizeof(buffer), value, std::chars_format::general, 6);
  CHECK(result.ec == std::errc());
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".eni") == std::string::npos) text += ".0";
  return text;
}

std::string ShortVector(const Eigen::Vector3d& v) {
  return "(" + Short(v.x()) + ", " + Short(v.y()) + ", " + Short(v.z()) + ")";
}

namespace {

char ToLowerAscii(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

}  // namespace

std::string ToLower(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(), ToLowerAscii);
  return lower;
}

}  // namespace point_cloud_internal

namespace {

using point_cloud_internal::IsSpace;
using point_cloud_internal::ParsePly;
using point_cloud_internal::ParseTextCloud;
using point_cloud_internal::Short;
using point_cloud_internal::ToLower;

constexpr int kMaxContentMib = 1024;
constexpr char kWhat[] = "a point cloud";

// ParseRigidTransformText's tolerances (the header's contract).
constexpr double kRotationTol = 1e-4;
constexpr double kMinQuaternionNorm = 0.9;
constexpr double kMaxQuaternionNorm = 1.1;

std::string_view Extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return "";
  return std::string_view(path).substr(dot);
}

}  // namespace

bool ParsePointCloudFormat(std::string_view name, PointCloudFormat* format) {
  CHECK(format != nullptr);
  if (name == "ply") {
    *format = PointCloudFormat::kPly;
  } else if (name == "xyz") {
    *format = PointCloudFormat::kXyz;
  } else if (name == "csv") {
    *format = PointCloudFormat::kCsv;
  } else {
    return false;
  }
  return true;
}

PointCloudFormat GuessPointCloudFormat(const std::string& path,
                                       std::string_view content) {
  const std::string extension = ToLower(Extension(path));
  if (extension == ".ply") return PointCloudFormat::kPly;
  if (extension == ".xyz" || extension == ".txt" || extension == ".pts")
    return PointCloudFormat::kXyz;
  if (extension == ".csv") return PointCloudFormat::kCsv;
  LineReader reader(StripUtf8Bom(content));
  std::string_view line;
  if (!reader.Next(&line)) return PointCloudFormat::kXyz;
  if (TrimSpaces(line) == "ply") return PointCloudFormat::kPly;
  do {
    if (TokenizeNumericLine(line).empty()) continue;
    return StripComment(line).find(',') != std::string_view::npos
               ? PointCloudFormat::kCsv
               : PointCloudFormat::kXyz;
  } while (reader.Next(&line));
  return PointCloudFormat::kXyz;
}

bool ParsePointCloud(std::string_view content,
                     const std::string& path,
                     PointCloudFormat format,
                     PointCloud* cloud,
                     std::string* error) {
  CHECK(cloud != nullptr);
  CHECK(error != nullptr);
  const std::string size_error = TextSizeError(content, kMaxContentMib, kWhat);
  if (!size_error.empty()) {
    *error = path + ": " + size_error;
    return false;
  }
  if (format == PointCloudFormat::kAuto)
    format = GuessPointCloudFormat(path, content);
  PointCloud parsed;
  bool ok = false;
  switch (format) {
    case PointCloudFormat::kPly:
      ok = ParsePly(content, path, &parsed, error);
      break;
    case PointCloudFormat::kXyz:
    case PointCloudFormat::kCsv:
      ok = ParseTextCloud(
          content, path, format == PointCloudFormat::kCsv, &parsed, error);
      break;
    case PointCloudFormat::kAuto:
      LOG(FATAL) << "unreachable";
  }
  if (!ok) return false;
  parsed.path = path;
  *cloud = std::move(parsed);
  return true;
}

bool ReadPointCloud(const std::string& path,
                    PointCloudFormat format,
                    PointCloud* cloud,
                    std::string* error) {
  CHECK(cloud != nullptr);
  CHECK(error != nullptr);
  // Refuse a huge file before reading it into memory; a path whose size cannot
  // be known (missing, a folder) gets ReadTextFile's message.
  std::error_code code;
  const std::uintmax_t size = std::filesystem::file_size(path, code);
  if (!code) {
    const std::string size_error =
        TextSizeErrorForBytes(static_cast<size_t>(size), kMaxContentMib, kWhat);
    if (!size_error.empty()) {
      *error = path + ": " + size_error;
      return false;
    }
  }
  std::string content;
  if (!ReadTextFile(path, &content, error)) return false;
  return ParsePointCloud(content, path, format, cloud, error);
}

bool ParseRigidTransformText(std::string_view text,
                             const std::string& what,
                             Rigid3* transform,
                             std::string* error) {
  CHECK(transform != nullptr);
  CHECK(error != nullptr);
  std::vector<double> values;
  int num_values = 0;
  LineReader reader(StripUtf8Bom(text));
  std::string_view line;
  while (reader.Next(&line)) {
    for (const std::string_view token : TokenizeNumericLine(line)) {
      ++num_values;
      double value = 0.0;
      const NumberKind kind = ClassifyNumber(token, &value);
      if (kind != NumberKind::kFinite) {
        *error = what + ": " +
                 BadNumberMessage(
                     "value " + std::to_string(num_values), token, kind);
        return false;
      }
      if (values.size() < 16) values.push_back(value);
    }
  }
  if (num_values != 16 && num_values != 7) {
    *error = what +
             ": expected 16 numbers (a 4x4 matrix) or 7 "
             "(x,y,z,qx,qy,qz,qw), found " +
             std::to_string(num_values);
    return false;
  }
  // The translation: values 1-3 of the 7, or the 4x4 matrix's last column.
  const double translation[3] = {num_values == 7 ? values[0] : values[3],
                                 num_values == 7 ? values[1] : values[7],
                                 num_values == 7 ? values[2] : values[11]};
  const std::string range_error =
      CoordinateRangeError("translation", translation);
  if (!range_error.empty()) {
    *error = what + ": " + range_error;
    return false;
  }
  if (num_values == 7) {
    const Eigen::Quaterniond q(values[6], values[3], values[4], values[5]);
    const double norm = q.norm();
    if (!(norm >= kMinQuaternionNorm && norm <= kMaxQuaternionNorm)) {
      *error = what + ": quaternion norm " + Short(norm) +
               " is not within [0.9, 1.1]";
      return false;
    }
    *transform = Rigid3(q, Eigen::Vector3d(values[0], values[1], values[2]));
    return true;
  }
  Eigen::Matrix4d matrix;
  for (int i = 0; i < 16; ++i) matrix(i / 4, i % 4) = values[i];
  Rigid3 parsed;
  if (Rigid3FromMatrix4(matrix, &parsed, kRotationTol)) {
    *transform = parsed;
    return true;
  }
  // Rigid3FromMatrix4 says no reason: find it, in its order of checks.
  const Eigen::RowVector4d bottom = matrix.row(3);
  if ((bottom - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff() >
      kRotationTol) {
    *error = what + ": the bottom row is " + Short(bottom[0]) + " " +
             Short(bottom[1]) + " " + Short(bottom[2]) + " " +
             Short(bottom[3]) + ", not 0 0 0 1";
    return false;
  }
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  const double det = r.determinant();
  if (!(det > 0.0)) {
    *error =
        what + ": the 3x3 block is not a rotation (det " + Short(det) + ")";
    return false;
  }
  const double deviation =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  *error = what + ": the 3x3 block is not a rotation (|R^T R - I| = " +
           Short(deviation) + ", more than 1e-4)";
  return false;
}

}  // namespace calib
