// libFuzzer harness for the --board parser: arbitrary text must not crash
// ParseBoardSpec; whatever it accepts satisfies the documented limits and
// survives BoardSpecToString + ParseBoardSpec exactly; a refusal says why.
#include "core/detect/board.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  calib::BoardSpec spec;
  std::string error;
  if (!calib::ParseBoardSpec(text, &spec, &error)) {
    Require(!error.empty(), "a refusal says why");
    Require(error.find('\n') == std::string::npos, "the reason is one line");
    return 0;
  }
  // Chessboards need 3x3 inner corners (OpenCV's detectors), ChArUco boards
  // 3x3 squares (2x2 inner corners).
  const int min_inner = spec.kind == calib::BoardKind::kCharuco ? 2 : 3;
  Require(spec.board.cols >= min_inner && spec.board.rows >= min_inner,
          "enough inner corners");
  Require(spec.board.cols <= 1000 && spec.board.rows <= 1000,
          "at most 1000 per side");
  Require(std::isfinite(spec.board.square_m) && spec.board.square_m > 0.0,
          "square size finite and positive");
  if (spec.kind == calib::BoardKind::kCharuco) {
    Require(spec.board.cols == spec.squares_x - 1 &&
                spec.board.rows == spec.squares_y - 1,
            "charuco inner corners = squares - 1");
    Require(spec.marker_m > 0.0 && spec.marker_m < spec.board.square_m,
            "marker inside the square");
    Require(calib::ArucoDictionarySize(spec.dictionary) >=
                spec.squares_x * spec.squares_y / 2,
            "dictionary holds the board's markers");
  }
  calib::BoardSpec again;
  Require(calib::ParseBoardSpec(calib::BoardSpecToString(spec), &again, &error),
          "BoardSpecToString reads back");
  Require(again.kind == spec.kind && again.board.cols == spec.board.cols &&
              again.board.rows == spec.board.rows &&
              again.squares_x == spec.squares_x &&
              again.squares_y == spec.squares_y &&
              again.board.square_m == spec.board.square_m &&
              again.marker_m == spec.marker_m &&
              again.dictionary == spec.dictionary,
          "round trip is exact");
  Require(static_cast<int>(calib::BoardCornerPoints(spec.board).size()) ==
              spec.board.cols * spec.board.rows,
          "one point per inner corner");
  return 0;
}
