// XYZ and CSV clouds: the reader (ParseTextCloud) and PointCloudToXyz.

#include "core/io/point_cloud_io.h"
#include "core/io/point_cloud_io_internal.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"

#include <Eigen/Core>

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace calib {
namespace point_cloud_internal {
namespace {

// The columns named by a CSV header: *width = its number of fields, column[k]
// the index of kColumnNames[k]. False without touching anything when it names
// none of x, y, z (then the header is only a header); false with *what when it
// names some of a group but not all, or a name twice.
bool ColumnsFromHeader(std::string_view line,
                       int column[6],
                       bool* normals,
                       int* width,
                       std::string* what) {
  const std::vector<std::string_view> names = TokenizeNumericLine(line);
  int found[6] = {-1, -1, -1, -1, -1, -1};
  for (size_t i = 0; i < names.size(); ++i) {
    std::string_view name = names[i];
    if (name.size() >= 2 && (name.front() == '"' || name.front() == '\'') &&
        name.back() == name.front()) {
      name = name.substr(1, name.size() - 2);
    }
    const std::string lower = ToLower(name);
    for (int k = 0; k < 6; ++k) {
      if (lower != kColumnNames[k]) continue;
      if (found[k] >= 0) {
        *what = std::string("column '") + kColumnNames[k] +
                "' appears twice in the header";
        return false;
      }
      found[k] = static_cast<int>(i);
    }
  }
  // "the header names x, y but not z".
  const auto check_group = [&](int first, const char* why) {
    std::string named, missing;
    for (int k = first; k < first + 3; ++k) {
      std::string& list = found[k] >= 0 ? named : missing;
      if (!list.empty()) list += ", ";
      list += kColumnNames[k];
    }
    if (named.empty() || missing.empty()) return true;
    *what = "the header names " + named + " but not " + missing + why;
    return false;
  };
  if (!check_group(0, "") || !check_group(3, " (normals need all three)"))
    return false;
  if (found[0] < 0) {
    if (found[3] >= 0) {
      *what = "the header names nx, ny, nz but not x, y, z";
      return false;
    }
    what->clear();
    return false;
  }
  for (int k = 0; k < 6; ++k) column[k] = found[k];
  *normals = found[3] >= 0;
  *width = static_cast<int>(names.size());
  return true;
}

}  // namespace

bool ParseTextCloud(std::string_view content,
                    const std::string& path,
                    bool csv,
                    PointCloud* cloud,
                    std::string* error) {
  const auto fail =
      [&](int line_number, std::string_view text, std::string message) {
        *error =
            ParseError{path, line_number, std::string(text), std::move(message)}
                .ToString();
        return false;
      };

  int column[6] = {0, 1, 2, 3, 4, 5};
  bool normals = false;
  int width = 0;       // fields per line; 0 until the header or first line
  int width_line = 0;  // the line that set it; 0 for a header
  bool seen_first_line = false;
  std::optional<CloudBuilder> builder;  // from the header or first line
  int zero_normal_line = 0;
  std::string_view zero_normal_text;

  std::vector<double> values;
  std::string bad_field;
  std::string what;
  LineReader reader(StripUtf8Bom(content));
  std::string_view line;
  while (reader.Next(&line)) {
    bool header_like = false;
    const int num_fields =
        ReadNumericLine(line, &values, &bad_field, &header_like);
    if (num_fields == 0) continue;
    const int line_number = reader.line_number();
    if (!seen_first_line) {
      seen_first_line = true;
      if (header_like) {
        if (csv) {
          if (ColumnsFromHeader(line, column, &normals, &width, &what)) {
            builder.emplace(normals);
          } else if (!what.empty()) {
            return fail(line_number, line, what);
          }
        }
        continue;
      }
    }
    // As in calibration.txt, a bad field is a better message than the count.
    if (!bad_field.empty()) return fail(line_number, line, bad_field);
    if (width == 0) {
      if (num_fields != 3 && num_fields != 6) {
        return fail(
            line_number,
            line,
            "expected 3 or 6 numbers, found " + std::to_string(num_fields));
      }
      width = num_fields;
      width_line = line_number;
      normals = num_fields == 6;
      builder.emplace(normals);
    } else if (num_fields != width) {
      const std::string source =
          width_line > 0 ? "as on line " + std::to_string(width_line)
                         : std::string("the header's columns");
      return fail(line_number,
                  line,
                  "expected " + std::to_string(width) + " numbers (" + source +
                      "), found " + std::to_string(num_fields));
    }
    if (builder->size() == 0) {
      // Reserving saves the copies and page faults of growing the vectors (a
      // third of the time for 10^6 points). The estimate comes from the lines
      // of the next MiB, capped by what a file of this size with the shortest
      // lines would hold ("1 2 3\n": two bytes a number).
      const std::string_view rest = reader.rest();
      const std::string_view sample = rest.substr(0, 1 << 20);
      const double lines_per_byte =
          (1.0 + std::count(sample.begin(), sample.end(), '\n')) /
          std::max<size_t>(sample.size(), 1);
      // A margin of 1/16: an estimate a few lines short would double the
      // vectors at the very end.
      const size_t estimate =
          static_cast<size_t>(lines_per_byte * rest.size() * (17.0 / 16.0));
      builder->Reserve(1 + std::min(estimate, rest.size() / (2 * width)));
    }
    const Eigen::Vector3d point(
        values[column[0]], values[column[1]], values[column[2]]);
    what = CoordinateRangeError("point", point.data());
    if (!what.empty()) return fail(line_number, line, what);
    if (!normals) {
      builder->Add(point);
      continue;
    }
    const Eigen::Vector3d normal(
        values[column[3]], values[column[4]], values[column[5]]);
    switch (builder->Add(point, normal, &what)) {
      case NormalCheck::kOk:
        break;
      case NormalCheck::kFirstZero:
        zero_normal_line = line_number;
        zero_normal_text = line;
        break;
      case NormalCheck::kBadNorm:
        return fail(line_number, line, what);
    }
  }
  if (!builder.has_value() || builder->size() == 0) {
    *error = path + ": no points";
    return false;
  }
  if (builder->ZeroAmongNormals()) {
    return fail(
        zero_normal_line, zero_normal_text, CloudBuilder::kZeroNormalMessage);
  }
  *cloud = builder->Finish();
  return true;
}

}  // namespace point_cloud_internal

std::string PointCloudToXyz(const PointCloud& cloud) {
  const bool normals = cloud.has_normals();
  std::string out;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      out += FormatDouble(cloud.points[i][k]);
      out += k < 2 || normals ? ' ' : '\n';
    }
    if (!normals) continue;
    for (int k = 0; k < 3; ++k) {
      out += FormatDouble(cloud.normals[i][k]);
      out += k < 2 ? ' ' : '\n';
    }
  }
  return out;
}

}  // namespace calib
