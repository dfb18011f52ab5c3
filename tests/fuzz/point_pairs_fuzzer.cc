// libFuzzer harness for the calibration.txt reader: ParsePointPairs with both
// column orders and ParseNumericTable must never crash, and whatever they
// accept must be consistent.
#include "core/io/point_pairs_io.h"
#include "core/io/text_parsing.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace {

// FormatPointPairs' 9 decimals, plus the relative rounding of a double for
// large values.
constexpr double kRoundTripAbsTol = 1e-9;
constexpr double kRoundTripRelTol = 1e-15;

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

int NumLines(std::string_view content) {
  return static_cast<int>(calib::SplitLines(content).size());
}

void CheckError(const calib::ParseError& error, int num_lines) {
  Require(error.line >= 0 && error.line <= num_lines,
          "error line within the file");
  Require(!error.message.empty(), "error has a message");
  Require(!error.ToString().empty(), "error formats");
}

void CheckLineNumbers(const std::vector<int>& line_numbers, int num_lines) {
  for (size_t i = 0; i < line_numbers.size(); ++i) {
    Require(line_numbers[i] >= 1 && line_numbers[i] <= num_lines,
            "line number within file");
    Require(i == 0 || line_numbers[i] > line_numbers[i - 1],
            "line numbers increase");
  }
}

void CheckPairs(const calib::PointPairs& pairs, int num_lines) {
  Require(pairs.size() > 0, "accepted pairs are not empty");
  Require(pairs.source.size() == pairs.target.size(),
          "source and target sizes agree");
  Require(pairs.line_numbers.size() == pairs.source.size(),
          "one line number per pair");
  Require(pairs.path == "fuzz.txt", "path is kept");
  CheckLineNumbers(pairs.line_numbers, num_lines);
  for (int i = 0; i < pairs.size(); ++i) {
    Require(pairs.source[i].allFinite() && pairs.target[i].allFinite(),
            "points are finite");
    Require(
        pairs.source[i].cwiseAbs().maxCoeff() <= calib::kMaxCoordinate_m &&
            pairs.target[i].cwiseAbs().maxCoeff() <= calib::kMaxCoordinate_m,
        "coordinates within 1e6 m");
  }
}

bool Near(double a, double b) {
  return std::abs(a - b) <= kRoundTripAbsTol + kRoundTripRelTol * std::abs(a);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  const int num_lines = NumLines(content);

  calib::PointPairs source_first;
  calib::PointPairs target_first;
  calib::ParseError error_source_first;
  calib::ParseError error_target_first;
  const bool ok_source_first =
      calib::ParsePointPairs(content,
                             "fuzz.txt",
                             calib::PairColumns::kSourceFirst,
                             &source_first,
                             &error_source_first);
  const bool ok_target_first =
      calib::ParsePointPairs(content,
                             "fuzz.txt",
                             calib::PairColumns::kTargetFirst,
                             &target_first,
                             &error_target_first);
  Require(ok_source_first == ok_target_first,
          "column order does not change acceptance");
  if (ok_source_first) {
    CheckPairs(source_first, num_lines);
    CheckPairs(target_first, num_lines);
    Require(source_first.size() == target_first.size(), "same number of pairs");
    for (int i = 0; i < source_first.size(); ++i) {
      Require(source_first.source[i] == target_first.target[i] &&
                  source_first.target[i] == target_first.source[i],
              "kTargetFirst swaps the halves");
    }
    // What the writer makes of accepted pairs reads back to 9 decimals.
    const std::string text =
        calib::FormatPointPairs(source_first, "fuzz\nround trip");
    calib::PointPairs again;
    calib::ParseError error;
    Require(
        calib::ParsePointPairs(
            text, "fuzz.txt", calib::PairColumns::kSourceFirst, &again, &error),
        "formatted pairs parse");
    Require(again.size() == source_first.size(), "round trip keeps the count");
    for (int i = 0; i < again.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        Require(Near(source_first.source[i][k], again.source[i][k]) &&
                    Near(source_first.target[i][k], again.target[i][k]),
                "round trip keeps the values");
      }
    }
  } else {
    CheckError(error_source_first, num_lines);
    CheckError(error_target_first, num_lines);
    Require(error_source_first.line == error_target_first.line,
            "same failing line");
  }

  calib::NumericTable table;
  calib::ParseError table_error;
  const std::vector<int> allowed = {3, 6};
  if (calib::ParseNumericTable(
          content, "fuzz.txt", allowed, &table, &table_error)) {
    Require(table.rows.size() == table.line_numbers.size(),
            "one line number per row");
    CheckLineNumbers(table.line_numbers, num_lines);
    for (const std::vector<double>& row : table.rows) {
      Require(row.size() == 3 || row.size() == 6, "row width is allowed");
      for (const double value : row)
        Require(std::isfinite(value), "values are finite");
    }
    if (table.header.has_value()) {
      Require(table.header->find('\n') == std::string::npos,
              "header is one line");
    }
  } else {
    CheckError(table_error, num_lines);
    Require(table_error.line > 0, "a table error names its line");
    Require(table_error.text.find('\n') == std::string::npos,
            "error text is one line");
  }
  return 0;
}
