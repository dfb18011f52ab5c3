#include "core/io/point_pairs_io.h"

#include <glog/logging.h>

#include <charconv>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace calib {
namespace {

constexpr int kNumbersPerPair = 6;
constexpr char kSourceFirstHeader[] =
    "x_cam y_cam z_cam x_robot y_robot z_robot";
constexpr char kTargetFirstHeader[] =
    "x_robot y_robot z_robot x_cam y_cam z_cam";

// Fixed notation with 9 decimals, independent of the C locale (printf is not).
void AppendFixed9(double value, std::string* out) {
  // The largest double has 309 integer digits; with sign, point and 9 decimals
  // 320 chars.
  char buffer[400];
  const std::to_chars_result result = std::to_chars(
      buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, 9);
  CHECK(result.ec == std::errc()) << "to_chars failed for " << value;
  out->append(buffer, result.ptr);
}

// The text of the 1-based `line` of `content`, for an error message (a leading
// byte order mark is not part of it, as in ParseNumericTable).
std::string LineText(std::string_view content, int line) {
  LineReader reader(StripUtf8Bom(content));
  std::string_view text;
  while (reader.Next(&text)) {
    if (reader.line_number() == line) return std::string(text);
  }
  return "";
}

}  // namespace

bool ParsePointPairs(std::string_view content,
                     const std::string& path,
                     PairColumns columns,
                     PointPairs* pairs,
                     ParseError* error) {
  CHECK(pairs != nullptr);
  CHECK(error != nullptr);
  NumericTable table;
  if (!ParseNumericTable(content, path, {kNumbersPerPair}, &table, error))
    return false;
  if (table.rows.empty()) {
    const char* layout = columns == PairColumns::kSourceFirst
                             ? kSourceFirstHeader
                             : kTargetFirstHeader;
    *error = ParseError{
        path,
        0,
        "",
        std::string("no point pairs (expected lines of 6 numbers: ") + layout +
            ")"};
    return false;
  }
  const int first = columns == PairColumns::kSourceFirst ? 0 : 3;
  const int second = 3 - first;
  PointPairs parsed;
  parsed.path = path;
  parsed.source.reserve(table.rows.size());
  parsed.target.reserve(table.rows.size());
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& row = table.rows[i];
    for (const int start : {first, second}) {
      const std::string what = CoordinateRangeError(
          start == first ? "source point" : "target point", &row[start]);
      if (!what.empty()) {
        const int line = table.line_numbers[i];
        *error = ParseError{path, line, LineText(content, line), what};
        return false;
      }
    }
    parsed.source.emplace_back(row[first], row[first + 1], row[first + 2]);
    parsed.target.emplace_back(row[second], row[second + 1], row[second + 2]);
  }
  parsed.line_numbers = std::move(table.line_numbers);
  *pairs = std::move(parsed);
  return true;
}

bool ReadPointPairs(const std::string& path,
                    PairColumns columns,
                    PointPairs* pairs,
                    ParseError* error) {
  CHECK(pairs != nullptr);
  CHECK(error != nullptr);
  std::string content;
  if (!ReadTextFile(path, &content, error)) return false;
  return ParsePointPairs(content, path, columns, pairs, error);
}

std::string FormatPointPairs(const PointPairs& pairs,
                             const std::string& header_comment) {
  CHECK_EQ(pairs.source.size(), pairs.target.size());
  std::string out;
  if (!header_comment.empty()) {
    AppendCommentLines(header_comment, /*drop_cr=*/false, &out);
  }
  out += kSourceFirstHeader;
  out += '\n';
  for (size_t i = 0; i < pairs.source.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      AppendFixed9(pairs.source[i][k], &out);
      out += ' ';
    }
    for (int k = 0; k < 3; ++k) {
      AppendFixed9(pairs.target[i][k], &out);
      out += k < 2 ? ' ' : '\n';
    }
  }
  return out;
}

}  // namespace calib
