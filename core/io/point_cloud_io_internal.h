#pragma once

// Internals shared by the point cloud readers and writers (point_cloud_io.cc,
// ply_io.cc, text_cloud_io.cc): the normal rules every reader applies
// (CloudBuilder), the column names, and the two format parsers that
// ParsePointCloud dispatches to. Internal to core/io: not part of
// point_cloud_io.h's contract.

#include "core/geometry/point_cloud.h"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

namespace calib {
namespace point_cloud_internal {

// A normal's norm outside these bounds is not a normal that lost precision but
// some other column (colours, curvature) read as one.
inline constexpr double kMinNormalNorm = 0.5;
inline constexpr double kMaxNormalNorm = 2.0;
// A normal this close to unit length is kept as it is: dividing a unit vector
// by its computed norm can change its last bits, and a written cloud must read
// back exactly.
inline constexpr double kUnitNormTol = 1e-12;

// A number for a message: 6 significant digits, '.' as decimal point, and ".0"
// on an integer so that it reads as a real number ("det -1.0").
std::string Short(double value);

// "(x, y, z)" with Short numbers.
std::string ShortVector(const Eigen::Vector3d& v);

// `text` with ASCII capitals made lower case.
std::string ToLower(std::string_view text);

// Spaces and tabs (and \r, \v, \f), not newlines.
inline bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// The names of the x, y, z, nx, ny, nz columns (and PLY properties).
inline constexpr const char* kColumnNames[6] = {
    "x", "y", "z", "nx", "ny", "nz"};

// Points and normals as a reader finds them, with the normal rules applied.

enum class NormalCheck {
  kOk,
  kFirstZero,  // the first (0, 0, 0) normal: the caller notes where it is
  kBadNorm,    // *what says why
};

class CloudBuilder {
 public:
  explicit CloudBuilder(bool with_normals) : with_normals_(with_normals) {}

  void Reserve(size_t count) {
    cloud_.points.reserve(count);
    if (with_normals_) cloud_.normals.reserve(count);
  }

  void Add(const Eigen::Vector3d& point) { cloud_.points.push_back(point); }

  NormalCheck Add(const Eigen::Vector3d& point,
                  const Eigen::Vector3d& normal,
                  std::string* what) {
    NormalCheck check = NormalCheck::kOk;
    const double norm = normal.norm();
    if (normal.isZero(0.0)) {
      if (!seen_zero_) check = NormalCheck::kFirstZero;
      seen_zero_ = true;
      cloud_.normals.push_back(normal);
    } else if (!(norm >= kMinNormalNorm && norm <= kMaxNormalNorm)) {
      *what = "normal " + ShortVector(normal) + " has norm " + Short(norm) +
              ", not within [0.5, 2]";
      return NormalCheck::kBadNorm;
    } else {
      seen_nonzero_ = true;
      cloud_.normals.push_back(std::abs(norm - 1.0) <= kUnitNormTol
                                   ? normal
                                   : Eigen::Vector3d(normal / norm));
    }
    cloud_.points.push_back(point);
    return check;
  }

  // A cloud whose normals are all (0, 0, 0) has none; some zero among others
  // is an error the caller reports where it noted the first zero.
  bool ZeroAmongNormals() const { return seen_zero_ && seen_nonzero_; }
  static constexpr char kZeroNormalMessage[] =
      "normal is (0, 0, 0) but other points have normals";

  size_t size() const { return cloud_.points.size(); }

  PointCloud Finish() {
    if (!seen_nonzero_) cloud_.normals.clear();
    return std::move(cloud_);
  }

 private:
  bool with_normals_;
  bool seen_zero_ = false;
  bool seen_nonzero_ = false;
  PointCloud cloud_;
};

// The XYZ (csv false) or CSV (csv true) cloud in `content`; `path` names it in
// messages (point_cloud_io.h). *cloud is only written on success, *error only
// on failure.
bool ParseTextCloud(std::string_view content,
                    const std::string& path,
                    bool csv,
                    PointCloud* cloud,
                    std::string* error);

// The PLY cloud in `content` (ASCII or binary little-endian); as ParseTextCloud.
bool ParsePly(std::string_view content,
              const std::string& path,
              PointCloud* cloud,
              std::string* error);

}  // namespace point_cloud_internal
}  // namespace calib
