// libFuzzer harness for the calib_thermal frame lists (core/io/frame_list.h):
// arbitrary bytes must not crash ParseFrameList or ParseFrameTriplet; whatever
// they accept is well-formed (three non-empty trimmed paths, lines increasing)
// and, when every path is writable, survives FrameListToText + ParseFrameList
// exactly; a refusal is one non-empty line naming the file (or the value).
#include "core/io/frame_list.h"
#include "core/io/text_parsing.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace {

constexpr char kPath[] = "fuzz.txt";
constexpr char kBaseDir[] = "base";

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

void CheckError(const std::string& error, const std::string& prefix) {
  Require(!error.empty(), "a refusal says why");
  Require(error.find('\n') == std::string::npos, "the reason is one line");
  Require(error.find('\0') == std::string::npos, "the reason has no NUL");
  Require(error.rfind(prefix, 0) == 0, "the reason names the file");
}

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// What every accepted path is (with base_dir ""): non-empty, trimmed, and
// without ',' (which always separates), newline or NUL.
void CheckPath(const std::string& path) {
  Require(!path.empty(), "paths are not empty");
  Require(!IsSpace(path.front()) && !IsSpace(path.back()), "paths are trimmed");
  Require(path.find(',') == std::string::npos, "paths have no ','");
  Require(path.find('\n') == std::string::npos, "paths have no newline");
  Require(path.find('\0') == std::string::npos, "paths have no NUL");
}

bool Writable(const calib::FrameTriplet& frame) {
  return calib::CanWriteFramePath(frame.rgb) &&
         calib::CanWriteFramePath(frame.depth) &&
         calib::CanWriteFramePath(frame.thermal);
}

bool SamePaths(const calib::FrameTriplet& a, const calib::FrameTriplet& b) {
  return a.rgb == b.rgb && a.depth == b.depth && a.thermal == b.thermal;
}

// Writes `frames` and reads them back with base_dir "": the same paths, frame
// i on line i + 2 (after the "# rgb,depth,thermal" line).
void CheckRoundTrip(const std::vector<calib::FrameTriplet>& frames) {
  const std::string text = calib::FrameListToText(frames);
  std::vector<calib::FrameTriplet> again;
  std::string error;
  Require(calib::ParseFrameList(text, kPath, "", &again, &error),
          "written frames parse");
  Require(again.size() == frames.size(), "round trip keeps the frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    Require(SamePaths(again[i], frames[i]), "round trip keeps the paths");
    Require(again[i].line == static_cast<int>(i) + 2, "one frame per line");
  }
  Require(calib::FrameListToText(again) == text,
          "written text is a fixed point");
}

void FuzzList(std::string_view content) {
  const int num_lines = static_cast<int>(calib::SplitLines(content).size());
  std::vector<calib::FrameTriplet> frames;
  std::string error;
  if (!calib::ParseFrameList(content, kPath, "", &frames, &error)) {
    CheckError(error, std::string(kPath) + ":");
    // The base folder changes paths, never whether the list is accepted.
    std::vector<calib::FrameTriplet> based;
    std::string based_error;
    Require(!calib::ParseFrameList(
                content, kPath, kBaseDir, &based, &based_error) &&
                based_error == error,
            "base_dir does not change a refusal");
    return;
  }
  Require(!frames.empty() && frames.size() <= 10000, "1 to 10000 frames");
  int previous_line = 0;
  bool writable = true;
  for (const calib::FrameTriplet& frame : frames) {
    CheckPath(frame.rgb);
    CheckPath(frame.depth);
    CheckPath(frame.thermal);
    Require(frame.line > previous_line && frame.line <= num_lines,
            "lines increase within the file");
    previous_line = frame.line;
    writable = writable && Writable(frame);
  }
  if (writable) CheckRoundTrip(frames);

  // The same list against a base folder: relative paths get "base/" in front,
  // absolute ones stay.
  std::vector<calib::FrameTriplet> based;
  Require(calib::ParseFrameList(content, kPath, kBaseDir, &based, &error),
          "base_dir does not change acceptance");
  Require(based.size() == frames.size(), "base_dir keeps the frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string* plain[] = {
        &frames[i].rgb, &frames[i].depth, &frames[i].thermal};
    const std::string* resolved[] = {
        &based[i].rgb, &based[i].depth, &based[i].thermal};
    for (int k = 0; k < 3; ++k) {
      const std::string expected =
          plain[k]->front() == '/' ? *plain[k]
                                   : std::string(kBaseDir) + "/" + *plain[k];
      Require(*resolved[k] == expected, "relative paths resolved on base_dir");
    }
    Require(based[i].line == frames[i].line, "base_dir keeps the lines");
  }
}

void FuzzTriplet(std::string_view value) {
  calib::FrameTriplet frame;
  std::string error;
  if (!calib::ParseFrameTriplet(value, &frame, &error)) {
    CheckError(error, "'");
    return;
  }
  CheckPath(frame.rgb);
  CheckPath(frame.depth);
  CheckPath(frame.thermal);
  Require(frame.line == 0, "a --frames value has line 0");
  if (Writable(frame)) CheckRoundTrip({frame});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  FuzzList(content);
  FuzzTriplet(content);
  return 0;
}
