#pragma once

#include "core/report/number_format.h"  // FormatFixed, which used to be here

#include <cmath>

namespace calib {

// Unit factors of the reports: values are metres and radians inside, reports
// also show millimetres and degrees (DESIGN.md, Conventions).
inline constexpr double kRadToDeg = 180.0 / M_PI;
inline constexpr double kMToMm = 1000.0;

}  // namespace calib
