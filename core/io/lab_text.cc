#include "core/io/lab_text.h"

#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace calib {
namespace {

constexpr int kMaxContentMib = 1;
constexpr double kMinQuaternionNorm = 0.9;
constexpr double kMaxQuaternionNorm = 1.1;

constexpr const char* kIntrinsicNames = "fx, fy, cx, cy";
constexpr const char* kDistortionNames = "k1, k2, p1, p2, k3";

bool IsKeyChar(char c, bool first) {
  const bool letter = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
  return letter || c == '_' || (!first && c >= '0' && c <= '9');
}

std::string Where(const std::string& path, int line) {
  return path + ":" + std::to_string(line) + ": ";
}

// A number for a message: finite numbers as written, others spelled out.
std::string ForMessage(double value) {
  return std::isfinite(value) ? FormatDouble(value) : "too large";
}

// Parses one line that is not blank after StripComment. False with *error
// (without "<path>:<line>: ") when it is not `key: [numbers]`.
bool ParseEntryLine(std::string_view raw_line,
                    LabTextEntry* entry,
                    std::string* error) {
  const std::string_view line = TrimSpaces(StripComment(raw_line));
  const auto malformed = [&](const char* reason) {
    *error = std::string("expected 'key: [numbers]' (") + reason +
             "), found '" + PrintableText(TrimSpaces(raw_line)) + "'";
    return false;
  };
  size_t i = 0;
  while (i < line.size() && IsKeyChar(line[i], i == 0)) ++i;
  if (i == 0) return malformed("no key");
  entry->key = std::string(line.substr(0, i));
  std::string_view rest = TrimSpaces(line.substr(i));
  if (rest.empty() || rest.front() != ':')
    return malformed("no ':' after the key");
  rest = TrimSpaces(rest.substr(1));
  if (rest.empty() || rest.front() != '[') return malformed("no '[' after ':'");
  const size_t close = rest.find(']');
  if (close == std::string_view::npos) return malformed("no closing ']'");
  if (close + 1 != rest.size()) return malformed("text after ']'");
  const std::string_view inner = TrimSpaces(rest.substr(1, close - 1));
  entry->values.clear();
  if (inner.empty()) return true;  // "[]"
  size_t begin = 0;
  while (true) {
    const size_t comma = inner.find(',', begin);
    const std::string_view token = TrimSpaces(
        inner.substr(begin,
                     comma == std::string_view::npos ? std::string_view::npos
                                                     : comma - begin));
    const std::string where = "'" + entry->key + "' value " +
                              std::to_string(entry->values.size() + 1);
    if (token.empty()) {
      *error = where + " is empty";
      return false;
    }
    double value = 0.0;
    if (!ParseFiniteDouble(token, &value)) {
      *error = where + " '" + PrintableText(token) + "' is not a finite number";
      return false;
    }
    entry->values.push_back(value);
    if (comma == std::string_view::npos) return true;
    begin = comma + 1;
  }
}

const LabTextEntry* Find(const std::vector<LabTextEntry>& entries,
                         std::string_view key) {
  for (const LabTextEntry& entry : entries) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

// "'<key>' has N values, expected <count> (<names>)" unless the count is right.
bool CheckCount(const LabTextEntry& entry,
                size_t count,
                const char* names,
                const std::string& path,
                std::string* error) {
  if (entry.values.size() == count) return true;
  const size_t n = entry.values.size();
  *error = Where(path, entry.line) + "'" + entry.key + "' has " +
           std::to_string(n) + (n == 1 ? " value" : " values") + ", expected " +
           std::to_string(count) + " (" + names + ")";
  return false;
}

// 4 values, fx and fy positive (cx, cy are finite already).
bool ReadIntrinsic(const LabTextEntry& entry,
                   const std::string& path,
                   std::array<double, 4>* intrinsic,
                   std::string* error) {
  if (!CheckCount(entry, 4, kIntrinsicNames, path, error)) return false;
  const char* names[] = {"fx", "fy"};
  for (int k = 0; k < 2; ++k) {
    if (!(entry.values[k] > 0.0)) {
      *error = Where(path, entry.line) + "'" + names[k] +
               "' must be positive, found " + ForMessage(entry.values[k]);
      return false;
    }
  }
  std::copy(entry.values.begin(), entry.values.end(), intrinsic->begin());
  return true;
}

bool ReadDistortion(const LabTextEntry& entry,
                    const std::string& path,
                    std::array<double, 5>* distortion,
                    std::string* error) {
  if (!CheckCount(entry, 5, kDistortionNames, path, error)) return false;
  std::copy(entry.values.begin(), entry.values.end(), distortion->begin());
  return true;
}

// Unit norm and qw >= 0. Idempotent, so that a written quaternion reads back
// bit for bit: a quaternion already unit to within a few ulps is not divided
// again (a second division could move the last bit).
Eigen::Quaterniond CanonicalQuaternion(Eigen::Quaterniond q) {
  constexpr double kUnitTol = 4.0 * std::numeric_limits<double>::epsilon();
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > kUnitTol) q.coeffs() /= norm;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

void AppendLine(const std::string& key,
                const double* values,
                int count,
                std::string* out) {
  *out += key;
  *out += ": [";
  for (int i = 0; i < count; ++i) {
    // FormatDouble spells non-finite values ".nan"/".inf", which the lab's
    // atof() reads as 0.
    CHECK(std::isfinite(values[i]))
        << "'" << key << "' value " << i + 1 << " is not finite";
    if (i > 0) *out += ", ";
    *out += FormatDouble(values[i]);
  }
  *out += "]\n";
}

}  // namespace

bool ParseLabText(std::string_view content,
                  const std::string& path,
                  std::vector<LabTextEntry>* entries,
                  std::string* error) {
  CHECK(entries != nullptr);
  CHECK(error != nullptr);
  std::string size_error;
  if (!PrepareText(&content, kMaxContentMib, "a lab text file", &size_error)) {
    *error = path + ": " + size_error;
    return false;
  }
  std::vector<LabTextEntry> parsed;
  std::map<std::string, int, std::less<>> first_line;
  const std::vector<std::string_view> lines = SplitLines(content);
  for (size_t index = 0; index < lines.size(); ++index) {
    const int line_number = static_cast<int>(index) + 1;
    if (TrimSpaces(StripComment(lines[index])).empty()) continue;
    LabTextEntry entry;
    std::string line_error;
    if (!ParseEntryLine(lines[index], &entry, &line_error)) {
      *error = Where(path, line_number) + line_error;
      return false;
    }
    entry.line = line_number;
    const auto [it, inserted] = first_line.emplace(entry.key, line_number);
    if (!inserted) {
      *error = Where(path, line_number) + "'" + entry.key +
               "' given again (first on line " + std::to_string(it->second) +
               ")";
      return false;
    }
    parsed.push_back(std::move(entry));
  }
  *entries = std::move(parsed);
  return true;
}

bool ParseLabIntrinsics(std::string_view content,
                        const std::string& path,
                        LabIntrinsics* intrinsics,
                        std::string* error) {
  CHECK(intrinsics != nullptr);
  CHECK(error != nullptr);
  std::vector<LabTextEntry> entries;
  if (!ParseLabText(content, path, &entries, error)) return false;

  // The three layouts: rgb_intrinsic.txt, thermal_intrinsic.txt, and the
  // intrinsics part of camera_model.txt.
  const std::string prefixes[] = {"rgb_", "thermal_", ""};
  const LabTextEntry* intrinsic = nullptr;
  std::string prefix;
  for (const std::string& candidate : prefixes) {
    const LabTextEntry* entry = Find(entries, candidate + "intrinsic");
    if (entry == nullptr) continue;
    if (intrinsic != nullptr) {
      // Report the later of the two lines, naming the earlier one.
      const LabTextEntry* first =
          entry->line < intrinsic->line ? entry : intrinsic;
      const LabTextEntry* second = first == entry ? intrinsic : entry;
      *error = Where(path, second->line) + "'" + second->key +
               "' given with '" + first->key + "' (line " +
               std::to_string(first->line) +
               "): expected only one intrinsic key";
      return false;
    }
    intrinsic = entry;
    prefix = candidate;
  }
  // A distortion key of another camera would be dropped without a word.
  for (const std::string& candidate : prefixes) {
    const LabTextEntry* entry = Find(entries, candidate + "distortion");
    if (entry == nullptr || (intrinsic != nullptr && candidate == prefix))
      continue;
    if (intrinsic == nullptr) {
      *error = path + ": no '" + candidate + "intrinsic' line (for '" +
               entry->key + "' on line " + std::to_string(entry->line) + ")";
    } else {
      *error = Where(path, entry->line) + "'" + entry->key +
               "' does not go with '" + intrinsic->key + "' (line " +
               std::to_string(intrinsic->line) + ")";
    }
    return false;
  }
  if (intrinsic == nullptr) {
    *error =
        path + ": no 'rgb_intrinsic', 'thermal_intrinsic' or 'intrinsic' line";
    return false;
  }

  LabIntrinsics parsed;
  if (!ReadIntrinsic(*intrinsic, path, &parsed.intrinsic, error)) return false;
  if (const LabTextEntry* entry = Find(entries, prefix + "distortion")) {
    std::array<double, 5> distortion{};
    if (!ReadDistortion(*entry, path, &distortion, error)) return false;
    parsed.distortion = distortion;
  }
  *intrinsics = parsed;
  return true;
}

std::string LabIntrinsicsToText(const std::string& prefix,
                                const LabIntrinsics& intrinsics) {
  CHECK(prefix == "rgb" || prefix == "thermal")
      << "prefix must be 'rgb' or 'thermal', got '" << prefix << "'";
  std::string out;
  AppendLine(prefix + "_intrinsic", intrinsics.intrinsic.data(), 4, &out);
  if (intrinsics.distortion.has_value()) {
    AppendLine(prefix + "_distortion", intrinsics.distortion->data(), 5, &out);
  } else if (prefix == "thermal") {
    const double zeros[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    AppendLine("thermal_distortion", zeros, 5, &out);
  }
  return out;
}

std::string LabCameraModelToText(const LabCameraModel& model) {
  const Eigen::Quaterniond& rotation = model.thermal_from_rgb.rotation;
  CHECK(rotation.coeffs().allFinite()) << "quaternion is not finite";
  CHECK_GT(rotation.norm(), 0.0) << "quaternion has zero norm";
  const Eigen::Quaterniond q = CanonicalQuaternion(rotation);
  std::string out;
  AppendLine("intrinsic", model.intrinsic.data(), 4, &out);
  AppendLine("distortion", model.distortion.data(), 5, &out);
  AppendLine("quaternion", q.coeffs().data(), 4, &out);  // x, y, z, w
  AppendLine("origin", model.thermal_from_rgb.translation.data(), 3, &out);
  return out;
}

bool ParseLabCameraModel(std::string_view content,
                         const std::string& path,
                         LabCameraModel* model,
                         std::string* error) {
  CHECK(model != nullptr);
  CHECK(error != nullptr);
  std::vector<LabTextEntry> entries;
  if (!ParseLabText(content, path, &entries, error)) return false;
  const char* keys[] = {"intrinsic", "distortion", "quaternion", "origin"};
  const LabTextEntry* found[4] = {};
  for (int k = 0; k < 4; ++k) {
    found[k] = Find(entries, keys[k]);
    if (found[k] == nullptr) {
      *error = path + ": no '" + keys[k] + "' line";
      return false;
    }
  }
  LabCameraModel parsed;
  if (!ReadIntrinsic(*found[0], path, &parsed.intrinsic, error) ||
      !ReadDistortion(*found[1], path, &parsed.distortion, error) ||
      !CheckCount(*found[2], 4, "qx, qy, qz, qw", path, error) ||
      !CheckCount(*found[3], 3, "x, y, z", path, error)) {
    return false;
  }
  const std::vector<double>& q = found[2]->values;
  const Eigen::Quaterniond quaternion(q[3], q[0], q[1], q[2]);
  // stableNorm: no overflow to inf for huge entries.
  const double norm = quaternion.coeffs().stableNorm();
  if (!(norm >= kMinQuaternionNorm && norm <= kMaxQuaternionNorm)) {
    *error = Where(path, found[2]->line) + "'quaternion' has norm " +
             ForMessage(norm) + ", expected a unit quaternion (within [" +
             FormatDouble(kMinQuaternionNorm) + ", " +
             FormatDouble(kMaxQuaternionNorm) + "])";
    return false;
  }
  // Not through Rigid3's constructor: its normalized() would undo the
  // idempotence CanonicalQuaternion gives the round trip.
  parsed.thermal_from_rgb.rotation = CanonicalQuaternion(quaternion);
  const std::vector<double>& t = found[3]->values;
  const std::string range_error = CoordinateRangeError("'origin'", t.data());
  if (!range_error.empty()) {
    *error = Where(path, found[3]->line) + range_error;
    return false;
  }
  parsed.thermal_from_rgb.translation = Eigen::Vector3d(t[0], t[1], t[2]);
  *model = parsed;
  return true;
}

}  // namespace calib
