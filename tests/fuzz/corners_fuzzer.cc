// libFuzzer harness for the corners.vnl reader: arbitrary text must not crash
// ParseCorners for a few board sizes, a failure names a line of the file, and
// whatever it accepts is consistent and survives FormatCorners + ParseCorners
// exactly.
#include "core/io/corners_io.h"
#include "core/io/text_parsing.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <string_view>
#include <utility>

namespace {

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

void CheckDetections(const calib::BoardDetections& detections,
                     int cols,
                     int rows,
                     int num_lines) {
  std::set<std::string> filenames;
  int previous_line = 0;
  for (const calib::ImageCorners& image : detections.images) {
    Require(!image.filename.empty(), "filename not empty");
    Require(filenames.insert(image.filename).second, "filenames unique");
    Require(image.line_number > previous_line && image.line_number <= num_lines,
            "line numbers increase within the file");
    previous_line = image.line_number;
    Require(image.corners.size() == image.weights.size(),
            "one weight per corner");
    Require(image.corners.empty() ||
                image.corners.size() == static_cast<size_t>(cols * rows),
            "no corners or cols * rows of them");
    for (size_t k = 0; k < image.corners.size(); ++k) {
      if (image.corners[k]) {
        Require(image.corners[k]->allFinite(), "corners finite");
        Require(image.corners[k]->minCoeff() >= 0.0, "corners not negative");
        Require(image.weights[k] > 0.0 && image.weights[k] <= 1.0,
                "weight in (0, 1]");
      } else {
        Require(image.weights[k] == 0.0, "missing corner has weight 0");
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  const int num_lines = static_cast<int>(calib::SplitLines(content).size());
  for (const auto& [cols, rows] :
       {std::pair<int, int>{1, 1}, {2, 1}, {3, 2}, {9, 6}}) {
    calib::BoardDetections detections;
    calib::ParseError error;
    if (!calib::ParseCorners(
            content, "fuzz.vnl", cols, rows, &detections, &error)) {
      Require(!error.message.empty(), "a failure has a message");
      Require(error.line >= 1 && error.line <= num_lines,
              "a failure names a line of the file");
      Require(error.text.find('\n') == std::string::npos,
              "error text is one line");
      Require(detections.images.empty(), "detections untouched on failure");
      continue;
    }
    CheckDetections(detections, cols, rows, num_lines);

    std::string text, format_error;
    if (!calib::FormatCorners(detections, cols, rows, &text, &format_error)) {
      std::fprintf(stderr, "%s\n", format_error.c_str());
      Require(false, "accepted detections format");
    }
    calib::BoardDetections again;
    if (!calib::ParseCorners(text, "fuzz.vnl", cols, rows, &again, &error)) {
      std::fprintf(stderr,
                   "%s\n--- written:\n%s\n",
                   error.ToString().c_str(),
                   text.c_str());
      Require(false, "formatted detections parse");
    }
    Require(again.images.size() == detections.images.size(),
            "round trip keeps the image count");
    for (size_t i = 0; i < again.images.size(); ++i) {
      Require(again.images[i].filename == detections.images[i].filename,
              "round trip keeps the filename");
      Require(again.images[i].corners == detections.images[i].corners,
              "round trip keeps the corners exactly");
      Require(again.images[i].weights == detections.images[i].weights,
              "round trip keeps the weights exactly");
    }
  }
  return 0;
}
