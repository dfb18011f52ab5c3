#include "core/io/corners_io.h"

#include <glog/logging.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <utility>

namespace calib {
namespace {

constexpr std::string_view kMissing = "-";
// 2^-52 is still a normal double, and no detector decimates further.
constexpr int kMaxLevel = 52;
constexpr char kLegend[] = "# filename x y level";

// The whitespace-separated fields of `line`, up to the first field that starts
// with '#' (a comment).
std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields = SplitSpaceFields(line);
  const auto comment =
      std::find_if(fields.begin(), fields.end(), [](std::string_view field) {
        return field.front() == '#';
      });
  fields.erase(comment, fields.end());
  return fields;
}

// The fields of a comment line after its leading '#', or std::nullopt when the
// line is not a comment.
std::optional<std::vector<std::string_view>> CommentFields(
    std::string_view line) {
  size_t i = 0;
  while (i < line.size() && IsSpaceChar(line[i])) ++i;
  if (i == line.size() || line[i] != '#') return std::nullopt;
  line.remove_prefix(i);
  // "#filename" and "# filename" both name the first column.
  line.remove_prefix(1);
  return SplitSpaceFields(line);
}

bool ParseLevel(std::string_view token, int* level) {
  std::string_view digits = token;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  if (digits.empty()) return false;
  int parsed = 0;
  const std::from_chars_result result =
      std::from_chars(digits.data(), digits.data() + digits.size(), parsed);
  if (result.ptr != digits.data() + digits.size()) return false;
  if (result.ec == std::errc::result_out_of_range) {
    // Any huge level is out of range either way; a huge negative one marks
    // the corner as ignored, as a small negative one does.
    parsed = digits.front() == '-' ? -1 : kMaxLevel + 1;
  } else if (result.ec != std::errc()) {
    return false;
  }
  *level = parsed;
  return true;
}

std::string FormatNumber(double value) {
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value);
  CHECK(result.ec == std::errc());
  return std::string(buffer, result.ptr);
}

bool IsValidFilename(const std::string& filename) {
  if (filename.empty() || filename.front() == '#') return false;
  return std::none_of(filename.begin(), filename.end(), [](char c) {
    return IsSpaceChar(c) || c == '\n';
  });
}

// One corner line, parsed.
struct CornerLine {
  int line_number = 0;
  std::string_view text;
  std::optional<Eigen::Vector2d> corner;
  double weight = 0.0;
};

}  // namespace

bool ParseCorners(std::string_view content,
                  const std::string& path,
                  int cols,
                  int rows,
                  BoardDetections* detections,
                  ParseError* error) {
  CHECK_GT(cols, 0);
  CHECK_GT(rows, 0);
  CHECK(detections != nullptr);
  CHECK(error != nullptr);
  const int64_t num_corners = static_cast<int64_t>(cols) * rows;
  const std::string board = std::to_string(cols) + "x" + std::to_string(rows);

  constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  if (content.substr(0, kUtf8Bom.size()) == kUtf8Bom)
    content.remove_prefix(kUtf8Bom.size());

  const auto fail =
      [&](int line_number, std::string_view text, std::string message) {
        *error = ParseError{
            path, line_number, std::string(text), std::move(message)};
        return false;
      };

  BoardDetections parsed;
  std::map<std::string, int, std::less<>> first_line_of;  // by filename
  std::string block_filename;
  std::vector<CornerLine> block;

  // Turns the lines of one image into an ImageCorners.
  const auto finish_block = [&]() {
    if (block.empty()) return true;
    ImageCorners image;
    image.filename = block_filename;
    image.line_number = block.front().line_number;
    // One line with no usable corner is mrcal's "no detection" ("- -"); a
    // one-corner board's missing corner reads the same way.
    const bool no_detection = block.size() == 1 && !block.front().corner;
    if (!no_detection) {
      if (static_cast<int64_t>(block.size()) != num_corners) {
        return fail(block.front().line_number,
                    block.front().text,
                    "image '" + block_filename + "' has " +
                        std::to_string(block.size()) + " corner lines (lines " +
                        std::to_string(block.front().line_number) + "-" +
                        std::to_string(block.back().line_number) + "); a " +
                        board + " board needs " + std::to_string(num_corners));
      }
      image.corners.reserve(block.size());
      image.weights.reserve(block.size());
      for (const CornerLine& line : block) {
        image.corners.push_back(line.corner);
        image.weights.push_back(line.weight);
      }
    }
    parsed.images.push_back(std::move(image));
    block.clear();
    return true;
  };

  bool seen_legend_or_data = false;
  bool legend_has_level = true;
  const std::vector<std::string_view> lines = SplitLines(content);
  for (size_t index = 0; index < lines.size(); ++index) {
    const int line_number = static_cast<int>(index) + 1;
    const std::string_view line = lines[index];

    if (const std::optional<std::vector<std::string_view>> comment =
            CommentFields(line)) {
      // vnlog: the first '#' line before the data, unless it is a "##" or
      // "#!" comment, is the legend naming the columns.
      const bool plain_comment =
          !comment->empty() &&
          (comment->front().front() == '#' || comment->front().front() == '!');
      if (!seen_legend_or_data && !plain_comment) {
        seen_legend_or_data = true;
        const bool with_level = comment->size() == 4 &&
                                (*comment)[0] == "filename" &&
                                (*comment)[1] == "x" && (*comment)[2] == "y" &&
                                (*comment)[3] == "level";
        const bool without_level = comment->size() == 3 &&
                                   (*comment)[0] == "filename" &&
                                   (*comment)[1] == "x" && (*comment)[2] == "y";
        if (!with_level && !without_level) {
          return fail(line_number,
                      line,
                      "the vnlog legend must be '# filename x y level' or '# "
                      "filename x y'");
        }
        legend_has_level = with_level;
      }
      continue;
    }

    const std::vector<std::string_view> fields = SplitFields(line);
    if (fields.empty()) continue;  // blank
    seen_legend_or_data = true;
    const size_t max_fields = legend_has_level ? 4 : 3;
    if (fields.size() < 3 || fields.size() > max_fields) {
      return fail(line_number,
                  line,
                  std::string("wrong number of fields: expected 'filename x "
                              "y") +
                      (legend_has_level ? " [level]'" : "'") + ", found " +
                      std::to_string(fields.size()));
    }

    CornerLine corner_line;
    corner_line.line_number = line_number;
    corner_line.text = line;
    const bool x_missing = fields[1] == kMissing;
    const bool y_missing = fields[2] == kMissing;
    if (x_missing != y_missing) {
      return fail(
          line_number, line, "x and y must both be numbers or both '-'");
    }
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
    if (!x_missing) {
      for (int k = 0; k < 2; ++k) {
        if (!ParseFiniteDouble(fields[1 + k], &xy[k])) {
          return fail(line_number,
                      line,
                      std::string(k == 0 ? "x" : "y") + " '" +
                          std::string(fields[1 + k]) +
                          "' is not a finite number");
        }
      }
    }
    bool ignored = x_missing;
    int level = 0;
    if (fields.size() == 4) {
      if (fields[3] == kMissing) {
        ignored = true;
      } else if (!ParseLevel(fields[3], &level)) {
        return fail(
            line_number,
            line,
            "level '" + std::string(fields[3]) + "' is not an integer or '-'");
      } else if (level < 0) {
        ignored = true;  // mrcal: a negative level marks an ignored corner
      } else if (level > kMaxLevel) {
        return fail(line_number,
                    line,
                    "level " + std::string(fields[3]) + " is above " +
                        std::to_string(kMaxLevel));
      }
    }
    // mrcal ignores corners with a negative coordinate.
    if (!ignored && (xy.x() < 0.0 || xy.y() < 0.0)) ignored = true;
    if (!ignored) {
      corner_line.corner = xy;
      corner_line.weight = std::ldexp(1.0, -level);
    }

    const std::string_view filename = fields[0];
    if (block.empty() || filename != block_filename) {
      if (!finish_block()) return false;
      const auto earlier = first_line_of.find(filename);
      if (earlier != first_line_of.end()) {
        return fail(line_number,
                    line,
                    "the lines of image '" + std::string(filename) +
                        "' are not contiguous (its first block starts at "
                        "line " +
                        std::to_string(earlier->second) + ")");
      }
      block_filename = std::string(filename);
      first_line_of.emplace(block_filename, line_number);
    }
    block.push_back(corner_line);
  }
  if (!finish_block()) return false;
  *detections = std::move(parsed);
  return true;
}

bool FormatCorners(const BoardDetections& detections,
                   int cols,
                   int rows,
                   std::string* text,
                   std::string* error) {
  CHECK_GT(cols, 0);
  CHECK_GT(rows, 0);
  CHECK(text != nullptr);
  CHECK(error != nullptr);
  const size_t num_corners = static_cast<size_t>(cols) * rows;
  std::set<std::string> filenames;
  std::string out = std::string(kLegend) + "\n";
  for (size_t i = 0; i < detections.images.size(); ++i) {
    const ImageCorners& image = detections.images[i];
    const std::string which =
        "image " + std::to_string(i) + " '" + image.filename + "'";
    if (!IsValidFilename(image.filename)) {
      *error = which +
               ": a corners.vnl filename must be non-empty, without "
               "whitespace, and not start with '#'";
      return false;
    }
    if (!filenames.insert(image.filename).second) {
      *error = which + ": the filename appears twice";
      return false;
    }
    if (image.corners.empty() && image.weights.empty()) {
      out += image.filename + " - -\n";
      continue;
    }
    if (image.corners.size() != num_corners ||
        image.weights.size() != num_corners) {
      *error = which + ": has " + std::to_string(image.corners.size()) +
               " corners and " + std::to_string(image.weights.size()) +
               " weights; a " + std::to_string(cols) + "x" +
               std::to_string(rows) + " board needs " +
               std::to_string(num_corners) + " of each";
      return false;
    }
    for (size_t k = 0; k < num_corners; ++k) {
      const std::optional<Eigen::Vector2d>& corner = image.corners[k];
      if (!corner) {
        out += image.filename + " - - -\n";
        continue;
      }
      if (!corner->allFinite() || corner->x() < 0.0 || corner->y() < 0.0) {
        *error = which + ": corner " + std::to_string(k) +
                 " is not finite or negative";
        return false;
      }
      const double weight = image.weights[k];
      int level = kMaxLevel;
      if (weight > 0.0 && std::isfinite(weight)) {
        level = static_cast<int>(std::clamp(std::round(-std::log2(weight)),
                                            0.0,
                                            static_cast<double>(kMaxLevel)));
      }
      out += image.filename + " " + FormatNumber(corner->x()) + " " +
             FormatNumber(corner->y()) + " " + std::to_string(level) + "\n";
    }
  }
  *text = std::move(out);
  return true;
}

}  // namespace calib
