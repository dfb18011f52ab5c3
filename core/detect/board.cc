#include "core/detect/board.h"

#include "core/detect/charuco.h"
#include "core/io/text_parsing.h"

#include <glog/logging.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace calib {
namespace {

constexpr char kGrammar[] =
    "expected chessboard:COLSxROWS:SQUARE_M or "
    "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICT";

// The predefined dictionaries of OpenCV 4.6's aruco module, in the order of
// cv::aruco::PREDEFINED_DICTIONARY_NAME, with the number of markers each
// holds (dictionary.hpp). Kept here rather than asked from OpenCV so that
// parsing a spec does not build the dictionaries.
struct DictionaryInfo {
  const char* name;
  int size;
};
constexpr std::array<DictionaryInfo, 21> kDictionaries = {{
    {"DICT_4X4_50", 50},           {"DICT_4X4_100", 100},
    {"DICT_4X4_250", 250},         {"DICT_4X4_1000", 1000},
    {"DICT_5X5_50", 50},           {"DICT_5X5_100", 100},
    {"DICT_5X5_250", 250},         {"DICT_5X5_1000", 1000},
    {"DICT_6X6_50", 50},           {"DICT_6X6_100", 100},
    {"DICT_6X6_250", 250},         {"DICT_6X6_1000", 1000},
    {"DICT_7X7_50", 50},           {"DICT_7X7_100", 100},
    {"DICT_7X7_250", 250},         {"DICT_7X7_1000", 1000},
    {"DICT_ARUCO_ORIGINAL", 1024}, {"DICT_APRILTAG_16h5", 30},
    {"DICT_APRILTAG_25h9", 35},    {"DICT_APRILTAG_36h10", 2320},
    {"DICT_APRILTAG_36h11", 587},
}};

std::string KnownDictionaries() {
  std::string out;
  for (const DictionaryInfo& info : kDictionaries) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

std::string Quote(std::string_view text) {
  return "'" + PrintableText(text, 80) + "'";
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text[0]))) {
    text.remove_prefix(1);
  }
  while (!text.empty() &&
         std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  return text;
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    if (end == std::string_view::npos) {
      parts.push_back(text.substr(start));
      return parts;
    }
    parts.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

// A decimal integer made of digits only (no sign, no spaces), at most 9
// digits so it cannot overflow int.
// At most this many corners (or squares) on a side: printable boards have
// tens; the bound keeps every per-corner array small (the fuzzer asked for a
// 57x9222222 board, 8 GB of corner points).
constexpr int kMaxBoardSide = 1000;

bool ParseCount(std::string_view text, int* value) {
  if (text.empty() || text.size() > 9) return false;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
  }
  *value = std::atoi(std::string(text).c_str());
  return true;
}

// "AxB" with two counts.
bool ParseSize(std::string_view text, int* a, int* b) {
  const size_t x = text.find('x');
  if (x == std::string_view::npos) return false;
  return ParseCount(text.substr(0, x), a) && ParseCount(text.substr(x + 1), b);
}

// A finite positive length in metres; strtod accepts "inf" and "nan", which
// are refused by the finiteness test, and hex floats, which are harmless. It
// also skips leading spaces, which are refused here so that the text form
// stays canonical.
bool ParseLength(std::string_view text, double* value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) {
    return false;
  }
  const std::string copy(text);
  char* end = nullptr;
  const double v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size()) return false;
  if (!std::isfinite(v) || !(v > 0.0)) return false;
  *value = v;
  return true;
}

// The shortest %.*g form of `value` that reads back to the same double.
std::string FormatLength(double value) {
  char buffer[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

bool Fail(const std::string& why, std::string* error) {
  if (error != nullptr) *error = why;
  return false;
}

bool ParseChessboard(const std::vector<std::string_view>& parts,
                     BoardSpec* spec,
                     std::string* error) {
  if (parts.size() != 3) {
    return Fail(std::string("expected chessboard:COLSxROWS:SQUARE_M, got ") +
                    std::to_string(parts.size() - 1) + " field(s) after " +
                    "'chessboard'",
                error);
  }
  BoardSpec out;
  out.kind = BoardKind::kChessboard;
  if (!ParseSize(parts[1], &out.board.cols, &out.board.rows)) {
    return Fail("board size " + Quote(parts[1]) +
                    " must be COLSxROWS inner corners, e.g. 9x6",
                error);
  }
  if (out.board.cols < 3 || out.board.rows < 3) {
    return Fail("board size " + Quote(parts[1]) +
                    " needs at least 3x3 inner corners (OpenCV's chessboard "
                    "detectors need 3 per side)",
                error);
  }
  if (out.board.cols > kMaxBoardSide || out.board.rows > kMaxBoardSide) {
    return Fail("board size " + Quote(parts[1]) + " has more than " +
                    std::to_string(kMaxBoardSide) + " corners on a side",
                error);
  }
  if (!ParseLength(parts[2], &out.board.square_m)) {
    return Fail("square size " + Quote(parts[2]) +
                    " must be a positive number of metres",
                error);
  }
  *spec = out;
  return true;
}

bool ParseCharuco(const std::vector<std::string_view>& parts,
                  BoardSpec* spec,
                  std::string* error) {
  if (parts.size() != 5) {
    return Fail(
        std::string("expected charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:"
                    "DICT, got ") +
            std::to_string(parts.size() - 1) + " field(s) after 'charuco'",
        error);
  }
  BoardSpec out;
  out.kind = BoardKind::kCharuco;
  if (!ParseSize(parts[1], &out.squares_x, &out.squares_y)) {
    return Fail("board size " + Quote(parts[1]) +
                    " must be SQUARES_XxSQUARES_Y squares, e.g. 5x7",
                error);
  }
  if (out.squares_x < 3 || out.squares_y < 3) {
    // Two squares on a side leave one row of inner corners, all on a line:
    // no homography, no calibration.
    return Fail("board size " + Quote(parts[1]) +
                    " needs at least 3x3 squares (2x2 inner corners)",
                error);
  }
  if (out.squares_x > kMaxBoardSide || out.squares_y > kMaxBoardSide) {
    return Fail("board size " + Quote(parts[1]) + " has more than " +
                    std::to_string(kMaxBoardSide) + " squares on a side",
                error);
  }
  out.board.cols = out.squares_x - 1;
  out.board.rows = out.squares_y - 1;
  if (!ParseLength(parts[2], &out.board.square_m)) {
    return Fail("square size " + Quote(parts[2]) +
                    " must be a positive number of metres",
                error);
  }
  if (!ParseLength(parts[3], &out.marker_m)) {
    return Fail("marker size " + Quote(parts[3]) +
                    " must be a positive number of metres",
                error);
  }
  if (!(out.marker_m < out.board.square_m)) {
    return Fail("marker size " + Quote(parts[3]) +
                    " must be smaller than the square size " + Quote(parts[2]),
                error);
  }
  const int dictionary_size = ArucoDictionarySize(parts[4]);
  if (dictionary_size == 0) {
    return Fail("unknown ArUco dictionary " + Quote(parts[4]) +
                    " (known: " + KnownDictionaries() + ")",
                error);
  }
  out.dictionary = std::string(parts[4]);
  // CharucoBoard::create puts a marker in every other square, starting with
  // the second square of the first row (the first is black).
  const long long needed =
      static_cast<long long>(out.squares_x) * out.squares_y / 2;
  if (needed > dictionary_size) {
    return Fail("a " + std::string(parts[1]) + " ChArUco board needs " +
                    std::to_string(needed) + " markers but " + out.dictionary +
                    " holds only " + std::to_string(dictionary_size),
                error);
  }
  *spec = out;
  return true;
}

}  // namespace

int ArucoDictionaryId(std::string_view name) {
  for (size_t i = 0; i < kDictionaries.size(); ++i) {
    if (name == kDictionaries[i].name) return static_cast<int>(i);
  }
  return -1;
}

int ArucoDictionarySize(std::string_view name) {
  for (const DictionaryInfo& info : kDictionaries) {
    if (name == info.name) return info.size;
  }
  return 0;
}

bool ParseBoardSpec(std::string_view text,
                    BoardSpec* spec,
                    std::string* error) {
  CHECK(spec != nullptr);
  const std::string_view trimmed = Trim(text);
  const std::vector<std::string_view> parts = Split(trimmed, ':');
  if (parts[0] == "chessboard") return ParseChessboard(parts, spec, error);
  if (parts[0] == "charuco") return ParseCharuco(parts, spec, error);
  return Fail(std::string(kGrammar) + ", got " + Quote(trimmed), error);
}

std::string BoardSpecToString(const BoardSpec& spec) {
  switch (spec.kind) {
    case BoardKind::kChessboard:
      return "chessboard:" + std::to_string(spec.board.cols) + "x" +
             std::to_string(spec.board.rows) + ":" +
             FormatLength(spec.board.square_m);
    case BoardKind::kCharuco:
      return "charuco:" + std::to_string(spec.squares_x) + "x" +
             std::to_string(spec.squares_y) + ":" +
             FormatLength(spec.board.square_m) + ":" +
             FormatLength(spec.marker_m) + ":" + spec.dictionary;
  }
  LOG(FATAL) << "unknown BoardKind " << static_cast<int>(spec.kind);
  return "";
}

BoardDetection DetectBoard(const cv::Mat& image,
                           const BoardSpec& spec,
                           const ChessboardOptions& chessboard_options,
                           const std::string& image_name) {
  BoardDetection detection;
  if (spec.kind == BoardKind::kCharuco) {
    const CharucoDetection charuco = DetectCharuco(image, spec);
    detection.found = charuco.found;
    detection.reason = charuco.reason;
    std::ostringstream description;
    description << image_name << ": ";
    if (charuco.found) {
      detection.corners = charuco.corners;
      detection.detector = "charuco";
      description << charuco.num_corners << "/"
                  << spec.board.cols * spec.board.rows << " corners (charuco, "
                  << charuco.num_markers << " markers)";
    } else {
      description << "skipped: " << charuco.reason;
    }
    detection.description = description.str();
    return detection;
  }
  CHECK(spec.kind == BoardKind::kChessboard);
  ChessboardOptions options = chessboard_options;
  options.cols = spec.board.cols;
  options.rows = spec.board.rows;
  const ChessboardDetection chessboard = DetectChessboard(image, options);
  detection.found = chessboard.found;
  detection.reason = chessboard.reason;
  detection.detector = chessboard.detector;
  detection.corners.reserve(chessboard.corners.size());
  for (const Eigen::Vector2d& corner : chessboard.corners) {
    detection.corners.emplace_back(corner);
  }
  detection.description = DescribeDetection(image_name, chessboard);
  return detection;
}

}  // namespace calib
