#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace calib {

// Unit factors of the reports: values are metres and radians inside, reports
// also show millimetres and degrees (DESIGN.md, Conventions).
inline constexpr double kRadToDeg = 180.0 / M_PI;
inline constexpr double kMToMm = 1000.0;

// `value` with `decimals` fixed decimals ("%.*f", independent of the stream
// state and of the C++ locale; the C locale is "C" in every app).
inline std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

}  // namespace calib
