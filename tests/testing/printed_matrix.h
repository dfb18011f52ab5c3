#pragma once

// Reads back the 4x4 matrices the apps print (FormatMatrixNumpy: numpy layout,
// 4 lines "[[a, b, c, d]," ... " [0, 0, 0, 1]]"), for the end-to-end tests of
// tests/apps.

#include "core/io/text_parsing.h"

#include <Eigen/Core>

#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace calib::testing {

// The 4x4 matrix printed at `offset` of `out` (its 4 lines, brackets and commas
// ignored). False when those lines do not hold exactly 16 finite numbers; *m is
// then partly written or unchanged.
inline bool ParsePrintedMatrix(const std::string& out,
                               size_t offset,
                               Eigen::Matrix4d* m) {
  if (offset > out.size()) return false;
  std::istringstream in(out.substr(offset));
  std::string line;
  std::vector<double> values;
  for (int row = 0; row < 4 && std::getline(in, line); ++row) {
    for (const std::string_view token : TokenizeNumericLine(line)) {
      double v;
      if (!ParseFiniteDouble(token, &v)) return false;
      values.push_back(v);
    }
  }
  if (values.size() != 16) return false;
  for (int i = 0; i < 16; ++i) (*m)(i / 4, i % 4) = values[i];
  return true;
}

}  // namespace calib::testing
