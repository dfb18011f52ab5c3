#include "core/io/text_parsing.h"

#include "core/io/input_files.h"

#include <glog/logging.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

namespace calib {
namespace {

bool IsAsciiLetter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

// '\r', '\v' and '\f' count as spaces too: a stray '\r' (a "\r\r\n" file, or a
// CR-only line inside a CRLF file) must not glue two numbers together. A table:
// the tokenizer looks at every byte of files of 10^6 lines.
struct FieldSeparators {
  bool is_separator[256] = {};
  constexpr FieldSeparators() {
    for (const char c : {' ', '\t', ',', '\r', '\v', '\f', '[', ']', '(', ')'})
      is_separator[static_cast<unsigned char>(c)] = true;
  }
};
constexpr FieldSeparators kFieldSeparators;

bool IsFieldSeparator(char c) {
  return kFieldSeparators.is_separator[static_cast<unsigned char>(c)];
}

// For a token std::from_chars accepted as syntax but rejected as out of range:
// true when the magnitude is too large, false when it is too small. Only the
// sign of the decimal order of magnitude matters: out-of-range values sit near
// 1e+308 or 1e-308, never near 1.
bool IsOverflow(std::string_view token) {
  size_t i = 0;
  if (i < token.size() && token[i] == '-') ++i;
  long order = 0;  // decimal exponent of the first significant digit, before
                   // the 'e' part
  bool seen_nonzero = false;
  bool after_point = false;
  for (; i < token.size() && token[i] != 'e' && token[i] != 'E'; ++i) {
    const char c = token[i];
    if (c == '.') {
      after_point = true;
    } else if (!seen_nonzero) {
      if (c != '0') {
        seen_nonzero = true;
      } else if (after_point) {
        --order;
      }
    } else if (!after_point) {
      ++order;
    }
  }
  long exponent = 0;
  if (i < token.size()) {
    ++i;  // the 'e'
    bool negative = false;
    if (i < token.size() && (token[i] == '+' || token[i] == '-'))
      negative = token[i++] == '-';
    for (; i < token.size(); ++i) {
      // Saturate: anything past a million is out of range either way.
      exponent = std::min(exponent * 10 + (token[i] - '0'), 1000000L);
    }
    if (negative) exponent = -exponent;
  }
  return order + exponent > 0;
}

// Calls visit(field) for each field of a numeric line (TokenizeNumericLine's
// rules), without building a vector.
template <typename Visit>
void ForEachNumericField(std::string_view line, Visit visit) {
  line = StripComment(line);
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsFieldSeparator(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !IsFieldSeparator(line[i])) ++i;
    if (i > begin) visit(line.substr(begin, i - begin));
  }
}

// "6", "14 or 32", "3, 6 or 9".
std::string DescribeAllowedColumns(const std::vector<int>& allowed_columns) {
  std::string text;
  for (size_t i = 0; i < allowed_columns.size(); ++i) {
    if (i > 0) text += i + 1 == allowed_columns.size() ? " or " : ", ";
    text += std::to_string(allowed_columns[i]);
  }
  return text;
}

}  // namespace

bool IsSpaceChar(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

std::string_view TrimSpaces(std::string_view text) {
  while (!text.empty() && IsSpaceChar(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsSpaceChar(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> SplitSpaceFields(std::string_view text) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && IsSpaceChar(text[i])) ++i;
    const size_t begin = i;
    while (i < text.size() && !IsSpaceChar(text[i])) ++i;
    if (i > begin) fields.push_back(text.substr(begin, i - begin));
  }
  return fields;
}

std::string PrintableText(std::string_view text, size_t max_chars) {
  std::string shown;
  for (size_t i = 0; i < text.size() && shown.size() < max_chars; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      shown += static_cast<char>(c);
    } else if (c == '\t') {
      shown += "\\t";
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02X", c);
      shown += hex;
    }
  }
  if (shown.size() >= max_chars) shown += "...";
  return shown;
}

std::string ParseError::ToString() const {
  if (line > 0) {
    const std::string shown = PrintableText(text, 120);
    return path + ":" + std::to_string(line) + ": " + message + ": '" + shown +
           "'";
  }
  return path + ": " + message;
}

bool ReadTextFile(const std::string& path,
                  std::string* content,
                  std::string* error) {
  CHECK(content != nullptr);
  CHECK(error != nullptr);
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  // fopen succeeds on a folder, and reading it then fails with EISDIR; say so
  // up front.
  struct stat status;
  const bool have_status = fstat(fileno(file), &status) == 0;
  if (have_status && S_ISDIR(status.st_mode)) {
    std::fclose(file);
    *error = path + ": " + std::strerror(EISDIR);
    return false;
  }
  if (have_status && S_ISREG(status.st_mode)) NoteInputFile(path);
  std::string text;
  // Growing the string chunk by chunk costs more than the reading itself for
  // a file of 50 MB (copies and page faults); a pipe has no size and grows.
  if (have_status && S_ISREG(status.st_mode) && status.st_size > 0)
    text.reserve(static_cast<size_t>(status.st_size));
  char buffer[65536];
  while (true) {
    const size_t count = std::fread(buffer, 1, sizeof(buffer), file);
    text.append(buffer, count);
    if (count < sizeof(buffer)) break;
  }
  const bool failed = std::ferror(file) != 0;
  const int read_errno = errno;
  std::fclose(file);
  if (failed) {
    *error = path + ": " + std::strerror(read_errno);
    return false;
  }
  *content = std::move(text);
  return true;
}

bool LineReader::Next(std::string_view* line) {
  CHECK(line != nullptr);
  if (rest_.empty()) return false;
  const size_t newline = rest_.find('\n');
  std::string_view found = rest_.substr(0, newline);
  if (!found.empty() && found.back() == '\r') found.remove_suffix(1);
  rest_.remove_prefix(newline == std::string_view::npos ? rest_.size()
                                                        : newline + 1);
  ++line_number_;
  *line = found;
  return true;
}

std::vector<std::string_view> SplitLines(std::string_view content) {
  std::vector<std::string_view> lines;
  LineReader reader(content);
  std::string_view line;
  while (reader.Next(&line)) lines.push_back(line);
  return lines;
}

std::string_view StripComment(std::string_view line) {
  return line.substr(0, line.find('#'));
}

std::vector<std::string_view> TokenizeNumericLine(std::string_view line) {
  std::vector<std::string_view> tokens;
  ForEachNumericField(line,
                      [&](std::string_view field) { tokens.push_back(field); });
  return tokens;
}

NumberKind ClassifyNumber(std::string_view token, double* value) {
  // std::from_chars is locale-independent (strtod reads the decimal point from
  // LC_NUMERIC) and needs no NUL-terminated copy. It rejects a leading '+',
  // which strtod accepts.
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
    if (!token.empty() && (token.front() == '+' || token.front() == '-')) {
      return NumberKind::kNotANumber;
    }
  }
  if (token.empty()) return NumberKind::kNotANumber;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  double parsed = 0.0;
  const std::from_chars_result result =
      std::from_chars(begin, end, parsed, std::chars_format::general);
  if (result.ptr != end) return NumberKind::kNotANumber;
  if (result.ec == std::errc::result_out_of_range) {
    if (IsOverflow(token)) return NumberKind::kOverflow;
    // An underflow is a number, just a very small one: read it as (signed)
    // zero.
    *value = token.front() == '-' ? -0.0 : 0.0;
    return NumberKind::kFinite;
  }
  if (result.ec != std::errc()) return NumberKind::kNotANumber;
  if (!std::isfinite(parsed)) return NumberKind::kNonFinite;
  *value = parsed;
  return NumberKind::kFinite;
}

std::string BadNumberMessage(std::string_view label,
                             std::string_view token,
                             NumberKind kind) {
  std::string message(label);
  // The token goes into a one-line terminal message.
  const std::string shown = PrintableText(token, 60);
  switch (kind) {
    case NumberKind::kFinite:
      LOG(FATAL) << "BadNumberMessage for a finite number";
      break;
    case NumberKind::kNonFinite:
      message += " is NaN or infinite";
      break;
    case NumberKind::kOverflow:
      message += " '" + shown + "' is too large for a double";
      break;
    case NumberKind::kNotANumber:
      message += " '" + shown + "' is not a number";
      break;
  }
  return message;
}

int ReadNumericLine(std::string_view line,
                    std::vector<double>* values,
                    std::string* bad_field,
                    bool* header_like) {
  CHECK(values != nullptr);
  CHECK(bad_field != nullptr);
  CHECK(header_like != nullptr);
  values->clear();
  bad_field->clear();
  int num_fields = 0;
  bool any_number = false;
  bool has_letter = false;
  ForEachNumericField(line, [&](std::string_view field) {
    ++num_fields;
    double value = 0.0;
    const NumberKind kind = ClassifyNumber(field, &value);
    // Letters are never separators, so a letter of the line (before its
    // comment) is in some field; only a line without numbers needs them.
    if (kind == NumberKind::kNotANumber) {
      has_letter =
          has_letter || std::any_of(field.begin(), field.end(), IsAsciiLetter);
    } else {
      any_number = true;
    }
    if (kind == NumberKind::kFinite) {
      values->push_back(value);
    } else if (bad_field->empty()) {
      *bad_field =
          BadNumberMessage("field " + std::to_string(num_fields), field, kind);
    }
  });
  *header_like = has_letter && !any_number;
  return num_fields;
}

bool ParseFiniteDouble(std::string_view token, double* value) {
  CHECK(value != nullptr);
  double parsed = 0.0;
  if (ClassifyNumber(token, &parsed) != NumberKind::kFinite) return false;
  *value = parsed;
  return true;
}

bool PrepareText(std::string_view* content,
                 int max_mib,
                 std::string_view what,
                 std::string* size_error) {
  *size_error = TextSizeError(*content, max_mib, what);
  if (!size_error->empty()) return false;
  *content = StripUtf8Bom(*content);
  return true;
}

bool ReadTextFile(const std::string& path,
                  std::string* content,
                  ParseError* error) {
  std::string read_error;
  if (!ReadTextFile(path, content, &read_error)) {
    // ReadTextFile says "<path>: <reason>"; ParseError adds the path itself.
    const std::string prefix = path + ": ";
    if (read_error.compare(0, prefix.size(), prefix) == 0)
      read_error.erase(0, prefix.size());
    *error = ParseError{path, 0, "", read_error};
    return false;
  }
  return true;
}

void AppendCommentLines(std::string_view comment,
                        bool drop_cr,
                        std::string* out) {
  std::string_view rest = comment;
  if (rest.back() == '\n') rest.remove_suffix(1);
  while (true) {
    const size_t newline = rest.find('\n');
    std::string_view line = rest.substr(0, newline);
    if (drop_cr && !line.empty() && line.back() == '\r') line.remove_suffix(1);
    *out += line.empty() ? "#" : "# ";
    *out += line;
    *out += '\n';
    if (newline == std::string_view::npos) break;
    rest.remove_prefix(newline + 1);
  }
}

std::string_view StripUtf8Bom(std::string_view content) {
  constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  if (content.substr(0, kUtf8Bom.size()) == kUtf8Bom)
    content.remove_prefix(kUtf8Bom.size());
  return content;
}

std::string TextSizeError(std::string_view content,
                          int max_mib,
                          std::string_view what) {
  return TextSizeErrorForBytes(content.size(), max_mib, what);
}

std::string TextSizeErrorForBytes(size_t num_bytes,
                                  int max_mib,
                                  std::string_view what) {
  CHECK_GT(max_mib, 0);
  if (num_bytes <= (static_cast<size_t>(max_mib) << 20)) return "";
  return std::to_string(num_bytes) + " bytes, more than the " +
         std::to_string(max_mib) + " MiB " + std::string(what) + " may have";
}

bool ParseNumericTable(std::string_view content,
                       const std::string& path,
                       const std::vector<int>& allowed_columns,
                       NumericTable* table,
                       ParseError* error) {
  CHECK(!allowed_columns.empty());
  CHECK(table != nullptr);
  CHECK(error != nullptr);
  content = StripUtf8Bom(content);

  const auto fail =
      [&](int line_number, std::string_view text, std::string message) {
        *error = ParseError{
            path, line_number, std::string(text), std::move(message)};
        return false;
      };

  NumericTable parsed;
  bool seen_first_line = false;
  std::vector<double> values;
  std::string bad_field;
  LineReader reader(content);
  std::string_view line;
  while (reader.Next(&line)) {
    const int line_number = reader.line_number();
    bool header_like = false;
    const int num_fields =
        ReadNumericLine(line, &values, &bad_field, &header_like);
    if (num_fields == 0) continue;  // blank, comment-only, or only separators

    if (!seen_first_line) {
      seen_first_line = true;
      if (header_like) {
        parsed.header = std::string(TrimSpaces(StripComment(line)));
        continue;
      }
    }

    // The first bad field is a better message than the count: "1 2 3 4 5 6 m"
    // is a stray word, not a seventh number.
    if (!bad_field.empty()) return fail(line_number, line, bad_field);
    if (std::find(allowed_columns.begin(), allowed_columns.end(), num_fields) ==
        allowed_columns.end()) {
      return fail(line_number,
                  line,
                  "expected " + DescribeAllowedColumns(allowed_columns) +
                      " numbers, found " + std::to_string(num_fields));
    }
    parsed.rows.push_back(values);
    parsed.line_numbers.push_back(line_number);
  }
  *table = std::move(parsed);
  return true;
}

std::string CoordinateRangeError(std::string_view label,
                                 const double* coordinates_m,
                                 int count) {
  static constexpr const char* kAxes[3] = {"x", "y", "z"};
  for (int i = 0; i < count; ++i) {
    const double value = coordinates_m[i];
    if (std::abs(value) <= kMaxCoordinate_m) continue;  // false for NaN
    std::string name(label);
    name += count == 3 ? std::string(" ") + kAxes[i]
                       : "[" + std::to_string(i) + "]";
    if (!std::isfinite(value)) return name + " is NaN or infinite";
    // to_chars, not printf: '.' as the decimal point whatever the C locale.
    char buffer[32];
    const std::to_chars_result result = std::to_chars(
        buffer, buffer + sizeof(buffer), value, std::chars_format::general, 6);
    CHECK(result.ec == std::errc());
    return name + " " + std::string(buffer, result.ptr) +
           " m is beyond the 1e6 m a coordinate may have";
  }
  return "";
}

}  // namespace calib
