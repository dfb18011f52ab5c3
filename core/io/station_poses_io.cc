#include "core/io/station_poses_io.h"

#include "core/io/yaml_text.h"
#include "core/report/number_format.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace calib {
namespace {

constexpr int kMaxContentMib = 4;
constexpr double kQuaternionNormTol = 1e-3;
constexpr double kOrthonormalTol = 1e-4;
constexpr double kBottomRowTol = 1e-6;

constexpr char kStationHeader[] =
    "robot_x robot_y robot_z robot_qx robot_qy robot_qz robot_qw "
    "camera_x camera_y camera_z camera_qx camera_qy camera_qz camera_qw";
constexpr char kRobotHeader[] = "x y z qx qy qz qw";

std::string_view TrimLeft(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t'))
    text.remove_prefix(1);
  return text;
}

// "x y z qx qy qz qw" -> Rigid3; false with *what on a translation beyond
// kMaxCoordinate_m or a quaternion whose norm is not 1 within
// kQuaternionNormTol.
bool PoseFromSeven(const double* v, Rigid3* pose, std::string* what) {
  *what = CoordinateRangeError("translation", v);
  if (!what->empty()) return false;
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // w, x, y, z
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTol)) {
    *what = "quaternion norm " + FormatSignificant(norm, 6) +
            " is not 1 (within 1e-3)";
    return false;
  }
  *pose = Rigid3(q, Eigen::Vector3d(v[0], v[1], v[2]));
  return true;
}

// A 4x4 matrix -> Rigid3; false with *what when its bottom row is not
// 0 0 0 1, its translation beyond kMaxCoordinate_m, its rotation not
// orthonormal or a reflection.
bool PoseFromMatrix(const Eigen::Matrix4d& m, Rigid3* pose, std::string* what) {
  const Eigen::Vector3d translation = m.topRightCorner<3, 1>();
  *what = CoordinateRangeError("translation", translation.data());
  if (!what->empty()) return false;
  const Eigen::RowVector4d bottom = m.row(3);
  if (!((bottom - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <=
        kBottomRowTol)) {
    *what = "last row is " + FormatSignificant(bottom[0], 6) + " " +
            FormatSignificant(bottom[1], 6) + " " +
            FormatSignificant(bottom[2], 6) + " " +
            FormatSignificant(bottom[3], 6) + ", not 0 0 0 1 (within 1e-6)";
    return false;
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double deviation =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (!(deviation <= kOrthonormalTol)) {
    *what = "rotation is not orthonormal (|R^T R - I| = " +
            FormatSignificant(deviation, 3) + ", more than 1e-4)";
    return false;
  }
  if (!(r.determinant() > 0.0)) {
    *what = "rotation is a reflection (det R = " +
            FormatSignificant(r.determinant(), 6) + ")";
    return false;
  }
  *pose = Rigid3(Eigen::Quaterniond(NearestRotation(r)),
                 Eigen::Vector3d(m.topRightCorner<3, 1>()));
  return true;
}

// One pose from 7 or 16 numbers starting at `v`.
bool PoseFromNumbers(const double* v,
                     int count,
                     Rigid3* pose,
                     std::string* what) {
  if (count == 7) return PoseFromSeven(v, pose, what);
  CHECK_EQ(count, 16);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[i];
  return PoseFromMatrix(m, pose, what);
}

// Size limit and byte order mark; false with *error when too large.
bool PrepareContent(std::string_view* content,
                    const std::string& path,
                    ParseError* error) {
  std::string size_error;
  if (!PrepareText(content, kMaxContentMib, "a poses file", &size_error)) {
    *error = ParseError{path, 0, "", std::move(size_error)};
    return false;
  }
  return true;
}

// The text layouts: `halves` poses per line (2 for stations, 1 for the robot).
bool ParseText(std::string_view content,
               const std::string& path,
               int halves,
               StationPoses* poses,
               ParseError* error) {
  const std::vector<int> allowed =
      halves == 2 ? std::vector<int>{14, 32} : std::vector<int>{7, 16};
  NumericTable table;
  if (!ParseNumericTable(content, path, allowed, &table, error)) return false;
  if (table.rows.empty()) {
    *error = ParseError{path, 0, "", "no stations"};
    return false;
  }
  const std::vector<std::string_view> lines = SplitLines(content);
  StationPoses parsed;
  parsed.path = path;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& row = table.rows[i];
    const int line = table.line_numbers[i];
    const int count = static_cast<int>(row.size()) / halves;
    for (int half = 0; half < halves; ++half) {
      Rigid3 pose;
      std::string what;
      if (!PoseFromNumbers(row.data() + half * count, count, &pose, &what)) {
        const char* name =
            half == 0 ? "base_from_gripper" : "camera_from_target";
        *error = ParseError{path,
                            line,
                            std::string(lines[static_cast<size_t>(line - 1)]),
                            std::string(name) + ": " + what};
        return false;
      }
      (half == 0 ? parsed.base_from_gripper : parsed.camera_from_target)
          .push_back(pose);
    }
    parsed.line_numbers.push_back(line);
    parsed.labels.push_back("line " + std::to_string(line));
  }
  *poses = std::move(parsed);
  return true;
}

// Whether the content is OpenCV FileStorage YAML: it starts with "%YAML", or a
// line starts with the key "T1_0:".
bool LooksLikeOpenCvYaml(std::string_view content) {
  if (content.substr(0, 5) == "%YAML") return true;
  for (const std::string_view line : SplitLines(content)) {
    if (TrimLeft(line).substr(0, 5) == "T1_0:") return true;
  }
  return false;
}

// The index i of a key "T1_i" / "T2_i" (1 or 2 in *which), without leading
// zeros; false for any other key.
bool StationKeyIndex(const std::string& key, int* which, int* index) {
  if (key.size() < 4 || key[0] != 'T' || (key[1] != '1' && key[1] != '2') ||
      key[2] != '_')
    return false;
  const std::string digits = key.substr(3);
  if (digits.size() > 9 || (digits.size() > 1 && digits[0] == '0'))
    return false;
  int value = 0;
  for (const char c : digits) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + (c - '0');
  }
  *which = key[1] - '0';
  *index = value;
  return true;
}

class OpenCvYamlReader {
 public:
  OpenCvYamlReader(std::string_view content,
                   const std::string& path,
                   ParseError* error)
      : lines_(SplitLines(content)), path_(path), error_(error) {}

  // Throws YAML::Exception; the caller catches.
  bool Read(const YAML::Node& root, StationPoses* poses) {
    if (!root.IsDefined() || root.IsNull()) {
      return Fail(0, "no stations");
    }
    if (!root.IsMap()) {
      return Fail(LineOf(root), "the document must be a map of T1_i/T2_i keys");
    }
    // The line of each key, and the station keys' indices.
    std::map<std::string, std::pair<int, YAML::Node>> keys;
    int max_index = -1;
    for (YAML::const_iterator it = root.begin(); it != root.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) continue;
      const std::string name = key.Scalar();
      const int line = LineOf(key);
      if (keys.count(name) != 0) return Fail(line, name + ": given twice");
      keys.emplace(name, std::make_pair(line, YAML::Node(it->second)));
      int which = 0, index = 0;
      if (StationKeyIndex(name, &which, &index) && index > max_index)
        max_index = index;
    }

    StationPoses parsed;
    parsed.path = path_;
    int count = 0;
    for (;; ++count) {
      const std::string t1 = "T1_" + std::to_string(count);
      const std::string t2 = "T2_" + std::to_string(count);
      const auto found1 = keys.find(t1);
      const auto found2 = keys.find(t2);
      if (found1 == keys.end()) {
        if (found2 != keys.end())
          return Fail(found2->second.first,
                      t1 + ": missing (" + t2 + " is given)");
        break;
      }
      const int line = found1->second.first;
      if (found2 == keys.end()) return Fail(line, t2 + ": missing");
      Rigid3 base_from_gripper, camera_from_target;
      if (!ReadPose(t1, found1->second, &base_from_gripper) ||
          !ReadPose(t2, found2->second, &camera_from_target)) {
        return false;
      }
      parsed.base_from_gripper.push_back(base_from_gripper);
      parsed.camera_from_target.push_back(camera_from_target);
      parsed.line_numbers.push_back(line);
      parsed.labels.push_back(t1 + "/" + t2);
    }
    if (max_index >= count) {
      // A station after a gap: T1_count is missing, but a later one is given.
      for (const auto& [name, entry] : keys) {
        int which = 0, index = 0;
        if (StationKeyIndex(name, &which, &index) && index >= count) {
          return Fail(entry.first,
                      name + ": given, but T1_" + std::to_string(count) +
                          " is missing (stations are numbered 0, 1, 2, ... "
                          "without gaps)");
        }
      }
    }
    const auto frame_count = keys.find("frameCount");
    if (frame_count != keys.end()) {
      const YAML::Node& node = frame_count->second.second;
      double value = 0.0;
      if (!node.IsScalar() || !ParseFiniteDouble(node.Scalar(), &value) ||
          value != std::floor(value) || value < 0.0) {
        return Fail(frame_count->second.first,
                    "frameCount: must be a non-negative integer");
      }
      if (value != count) {
        return Fail(frame_count->second.first,
                    "frameCount " + FormatInteger(value) + " but " +
                        std::to_string(count) + " T1_i/T2_i pairs");
      }
    }
    if (count == 0) return Fail(0, "no stations (no T1_0 key)");
    *poses = std::move(parsed);
    return true;
  }

 private:
  static std::string FormatInteger(double value) {
    if (std::abs(value) < 1e15)
      return std::to_string(static_cast<long long>(value));
    return FormatDouble(value);
  }

  // A 4x4 !!opencv-matrix {rows, cols, dt, data} of one channel.
  bool ReadPose(const std::string& name,
                const std::pair<int, YAML::Node>& entry,
                Rigid3* pose) {
    const int line = entry.first;
    const YAML::Node& node = entry.second;
    if (!node.IsMap() || !node["rows"].IsScalar() || !node["cols"].IsScalar() ||
        !node["dt"].IsScalar() || !node["data"].IsSequence()) {
      return Fail(line,
                  name + ": expected an opencv-matrix {rows, cols, dt, data}");
    }
    double rows = 0.0, cols = 0.0;
    if (!ParseFiniteDouble(node["rows"].Scalar(), &rows) ||
        !ParseFiniteDouble(node["cols"].Scalar(), &cols) ||
        rows != std::floor(rows) || cols != std::floor(cols)) {
      return Fail(line, name + ": rows and cols must be integers");
    }
    if (rows != 4 || cols != 4) {
      return Fail(line,
                  name + ": expected a 4x4 matrix, found " +
                      FormatInteger(rows) + "x" + FormatInteger(cols));
    }
    const std::string dt = node["dt"].Scalar();
    if (dt.size() != 1 ||
        std::string("ucwsifd").find(dt[0]) == std::string::npos) {
      return Fail(line,
                  name + ": dt '" + PrintableText(dt, 20) +
                      "' is not a one-channel type (u, c, w, s, i, f, d)");
    }
    const YAML::Node data = node["data"];
    if (data.size() != 16) {
      return Fail(line,
                  name + ": data has " + std::to_string(data.size()) +
                      " numbers; rows * cols = 16");
    }
    Eigen::Matrix4d m;
    for (size_t i = 0; i < 16; ++i) {
      const YAML::Node value = data[i];
      double parsed = 0.0;
      if (!value.IsScalar() || !ParseFiniteDouble(value.Scalar(), &parsed)) {
        return Fail(line,
                    name + ": data entry " + std::to_string(i + 1) +
                        " is not a finite number");
      }
      m(static_cast<int>(i / 4), static_cast<int>(i % 4)) = parsed;
    }
    std::string what;
    if (!PoseFromMatrix(m, pose, &what)) return Fail(line, name + ": " + what);
    return true;
  }

  int LineOf(const YAML::Node& node) const {
    const int line = YamlLine(node);
    return line <= static_cast<int>(lines_.size()) ? line : 0;
  }

  bool Fail(int line, std::string message) {
    std::string text;
    if (line > 0) text = std::string(lines_[static_cast<size_t>(line - 1)]);
    *error_ = ParseError{path_, line, std::move(text), std::move(message)};
    return false;
  }

  std::vector<std::string_view> lines_;
  const std::string& path_;
  ParseError* error_;
};

bool ParseOpenCvYaml(std::string_view content,
                     const std::string& path,
                     StationPoses* poses,
                     ParseError* error) {
  const std::vector<std::string_view> lines = SplitLines(content);
  const auto line_text = [&](int line) {
    return line >= 1 && line <= static_cast<int>(lines.size())
               ? std::string(lines[static_cast<size_t>(line - 1)])
               : std::string();
  };
  try {
    const YAML::Node root = YAML::Load(std::string(content));
    return OpenCvYamlReader(content, path, error).Read(root, poses);
  } catch (const std::exception& e) {
    // At the end of the file yaml-cpp's mark may be one line past the last.
    const int line = std::min(YamlErrorLine(e), static_cast<int>(lines.size()));
    *error = ParseError{path, line, line_text(line), YamlErrorText(e)};
  }
  return false;
}

void AppendPose(const Rigid3& pose, std::string* out) {
  const Eigen::Quaterniond q = pose.rotation.normalized();
  const double values[7] = {pose.translation.x(),
                            pose.translation.y(),
                            pose.translation.z(),
                            q.x(),
                            q.y(),
                            q.z(),
                            q.w()};
  for (int i = 0; i < 7; ++i) {
    if (i > 0) *out += ' ';
    *out += FormatDouble(values[i]);
  }
}

// Read*Poses: the file at `path` parsed by `parse` (Parse*Poses).
bool ReadAndParse(const std::string& path,
                  bool (*parse)(std::string_view,
                                const std::string&,
                                StationPoses*,
                                ParseError*),
                  StationPoses* poses,
                  ParseError* error) {
  CHECK(poses != nullptr);
  CHECK(error != nullptr);
  std::string content;
  if (!ReadTextFile(path, &content, error)) return false;
  return parse(content, path, poses, error);
}

}  // namespace

bool ParseStationPoses(std::string_view content,
                       const std::string& path,
                       StationPoses* poses,
                       ParseError* error) {
  CHECK(poses != nullptr);
  CHECK(error != nullptr);
  if (!PrepareContent(&content, path, error)) return false;
  if (LooksLikeOpenCvYaml(content))
    return ParseOpenCvYaml(content, path, poses, error);
  return ParseText(content, path, 2, poses, error);
}

bool ReadStationPoses(const std::string& path,
                      StationPoses* poses,
                      ParseError* error) {
  return ReadAndParse(path, ParseStationPoses, poses, error);
}

bool ParseRobotPoses(std::string_view content,
                     const std::string& path,
                     StationPoses* poses,
                     ParseError* error) {
  CHECK(poses != nullptr);
  CHECK(error != nullptr);
  if (!PrepareContent(&content, path, error)) return false;
  return ParseText(content, path, 1, poses, error);
}

bool ReadRobotPoses(const std::string& path,
                    StationPoses* poses,
                    ParseError* error) {
  return ReadAndParse(path, ParseRobotPoses, poses, error);
}

std::string FormatStationPoses(const StationPoses& poses,
                               const std::string& header_comment) {
  const bool with_camera = !poses.camera_from_target.empty();
  if (with_camera) {
    CHECK_EQ(poses.camera_from_target.size(), poses.base_from_gripper.size());
  }
  std::string out;
  if (!header_comment.empty()) {
    AppendCommentLines(header_comment, /*drop_cr=*/true, &out);
  }
  out += with_camera ? kStationHeader : kRobotHeader;
  out += '\n';
  for (size_t i = 0; i < poses.base_from_gripper.size(); ++i) {
    AppendPose(poses.base_from_gripper[i], &out);
    if (with_camera) {
      out += ' ';
      AppendPose(poses.camera_from_target[i], &out);
    }
    out += '\n';
  }
  return out;
}

}  // namespace calib
