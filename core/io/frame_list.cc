#include "core/io/frame_list.h"

#include "core/io/text_parsing.h"

#include <glog/logging.h>

#include <array>
#include <utility>

namespace calib {
namespace {

constexpr int kMaxContentMib = 1;
constexpr size_t kMaxFrames = 10000;
constexpr const char* kFieldNames[3] = {"rgb", "depth", "thermal"};

// `line` up to the '#' that starts its comment: the first '#' at the start of
// the line or right after a space (IsSpace). Not StripComment of
// text_parsing.h: its "any '#'" would cut file names such as "a#1.png".
std::string_view StripFrameComment(std::string_view line) {
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '#' && (i == 0 || IsSpaceChar(line[i - 1]))) {
      return line.substr(0, i);
    }
  }
  return line;
}

// The outcome of splitting one line (or --frames value) into fields.
enum class SplitResult { kOk, kWrongCount, kEmptyField };

// Splits `text` (comment already removed) under the field rules of
// frame_list.h. On kOk, *fields holds the three trimmed paths; on
// kWrongCount, *num_fields the count found; on kEmptyField, *empty_field the
// 0-based index of the first empty field.
SplitResult SplitFields(std::string_view text,
                        std::array<std::string_view, 3>* fields,
                        size_t* num_fields,
                        size_t* empty_field) {
  std::vector<std::string_view> parts;
  if (text.find(',') != std::string_view::npos) {
    size_t begin = 0;
    while (true) {
      const size_t comma = text.find(',', begin);
      parts.push_back(TrimSpaces(text.substr(begin,
                                             comma == std::string_view::npos
                                                 ? std::string_view::npos
                                                 : comma - begin)));
      if (comma == std::string_view::npos) break;
      begin = comma + 1;
    }
  } else {
    parts = SplitSpaceFields(text);
  }
  if (parts.size() != 3) {
    *num_fields = parts.size();
    return SplitResult::kWrongCount;
  }
  for (size_t k = 0; k < 3; ++k) {
    if (parts[k].empty()) {
      *empty_field = k;
      return SplitResult::kEmptyField;
    }
    (*fields)[k] = parts[k];
  }
  return SplitResult::kOk;
}

std::string EmptyFieldMessage(size_t field) {
  return std::string("the ") + kFieldNames[field] + " path (field " +
         std::to_string(field + 1) + ") is empty";
}

std::string Resolve(const std::string& base_dir, std::string_view path) {
  if (base_dir.empty() || path.front() == '/') return std::string(path);
  if (base_dir.back() == '/') return base_dir + std::string(path);
  return base_dir + "/" + std::string(path);
}

}  // namespace

bool ParseFrameList(std::string_view content,
                    const std::string& path,
                    const std::string& base_dir,
                    std::vector<FrameTriplet>* frames,
                    std::string* error) {
  CHECK(frames != nullptr);
  CHECK(error != nullptr);
  std::string size_error;
  if (!PrepareText(&content, kMaxContentMib, "a frame list", &size_error)) {
    *error = path + ": " + size_error;
    return false;
  }

  const auto fail =
      [&](int line_number, std::string_view text, std::string message) {
        *error =
            ParseError{path, line_number, std::string(text), std::move(message)}
                .ToString();
        return false;
      };

  std::vector<FrameTriplet> parsed;
  const std::vector<std::string_view> lines = SplitLines(content);
  for (size_t index = 0; index < lines.size(); ++index) {
    const int line_number = static_cast<int>(index) + 1;
    const std::string_view line = lines[index];
    if (line.find('\0') != std::string_view::npos)
      return fail(line_number, line, "NUL byte in the line");
    const std::string_view text = StripFrameComment(line);
    if (TrimSpaces(text).empty()) continue;  // blank or comment-only

    std::array<std::string_view, 3> fields;
    size_t num_fields = 0;
    size_t empty_field = 0;
    switch (SplitFields(text, &fields, &num_fields, &empty_field)) {
      case SplitResult::kOk:
        break;
      case SplitResult::kWrongCount:
        return fail(line_number,
                    line,
                    "expected 3 paths rgb,depth,thermal, found " +
                        std::to_string(num_fields));
      case SplitResult::kEmptyField:
        return fail(line_number, line, EmptyFieldMessage(empty_field));
    }
    if (parsed.size() == kMaxFrames) {
      return fail(line_number,
                  line,
                  "more than " + std::to_string(kMaxFrames) + " frames");
    }
    FrameTriplet frame;
    frame.rgb = Resolve(base_dir, fields[0]);
    frame.depth = Resolve(base_dir, fields[1]);
    frame.thermal = Resolve(base_dir, fields[2]);
    frame.line = line_number;
    parsed.push_back(std::move(frame));
  }
  if (parsed.empty()) {
    *error = path + ": no frames (one rgb,depth,thermal line per frame)";
    return false;
  }
  *frames = std::move(parsed);
  return true;
}

bool ParseFrameTriplet(std::string_view value,
                       FrameTriplet* frame,
                       std::string* error) {
  CHECK(frame != nullptr);
  CHECK(error != nullptr);
  const std::string quoted = "'" + PrintableText(value) + "': ";
  if (value.find_first_of(std::string_view("\0\n", 2)) !=
      std::string_view::npos) {
    *error = quoted + "NUL byte or newline in the value";
    return false;
  }
  std::array<std::string_view, 3> fields;
  size_t num_fields = 0;
  size_t empty_field = 0;
  switch (SplitFields(value, &fields, &num_fields, &empty_field)) {
    case SplitResult::kOk:
      break;
    case SplitResult::kWrongCount:
      *error =
          quoted + "expected 3 paths rgb,depth,thermal separated by commas";
      return false;
    case SplitResult::kEmptyField:
      *error = quoted + EmptyFieldMessage(empty_field);
      return false;
  }
  FrameTriplet parsed;
  parsed.rgb = std::string(fields[0]);
  parsed.depth = std::string(fields[1]);
  parsed.thermal = std::string(fields[2]);
  parsed.line = 0;
  *frame = std::move(parsed);
  return true;
}

bool CanWriteFramePath(std::string_view path) {
  if (path.empty() || path.front() == '#') return false;
  if (IsSpaceChar(path.front()) || IsSpaceChar(path.back())) return false;
  for (size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == ',' || c == '\n' || c == '\0') return false;
    if (c == '#' && i > 0 && IsSpaceChar(path[i - 1])) return false;
  }
  return true;
}

std::string FrameListToText(const std::vector<FrameTriplet>& frames) {
  std::string text = "# rgb,depth,thermal\n";
  for (const FrameTriplet& frame : frames) {
    for (const std::string* field :
         {&frame.rgb, &frame.depth, &frame.thermal}) {
      CHECK(CanWriteFramePath(*field))
          << "frame list path cannot be written readably: '"
          << PrintableText(*field) << "'";
    }
    text += frame.rgb + "," + frame.depth + "," + frame.thermal + "\n";
  }
  return text;
}

}  // namespace calib
