// libFuzzer harness for the completeness checks of image files
// (core/io/image_file.h): arbitrary bytes must not crash
// ImageBytesIncomplete, which reads chunk lengths and markers from them; a
// refusal is one non-empty line of printable text; a PNG found complete stays
// complete with bytes appended after it (the walk stops at IEND), and an
// empty file is never complete.
#include "core/io/image_file.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

void CheckReason(const std::string& reason) {
  for (const char c : reason) {
    Require(c >= 0x20 && c < 0x7f, "the reason is one printable line");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string reason = calib::ImageBytesIncomplete(bytes);
  CheckReason(reason);
  if (bytes.empty()) Require(!reason.empty(), "an empty file is incomplete");
  const bool is_png = bytes.rfind("\x89PNG\r\n\x1A\n", 0) == 0;
  if (is_png && reason.empty()) {
    Require(calib::ImageBytesIncomplete(bytes + "trailing").empty(),
            "bytes after a complete PNG keep it complete");
  }
  return 0;
}
