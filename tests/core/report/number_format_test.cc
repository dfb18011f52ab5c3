#include "core/report/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <locale>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::nan("");

// The stream forms the former copies used (apps' Fixed, thermal.cc's
// FormatFixed; the problems' Num, station_poses_io's Short).
std::string StreamFixed(double value, int decimals) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out.setf(std::ios::fixed);
  out.precision(decimals);
  out << value;
  return out.str();
}

std::string StreamSignificant(double value, int digits) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << std::setprecision(digits) << value;
  return out.str();
}

const std::vector<double>& Samples() {
  static const std::vector<double> samples = {
      0.0,     -0.0,     1.0,       -1.0,     0.5,  2.5,   -0.25,
      3.14159, 1e-5,     -1.234e-7, 123456.0, 1e20, 1e300, -1e300,
      0.1,     1.0 / 3., 999.9996,  -0.0004,  kInf, -kInf};
  return samples;
}

TEST(FormatFixed, KnownValues) {
  EXPECT_EQ(FormatFixed(3.14159, 2), "3.14");
  EXPECT_EQ(FormatFixed(2.5, 0), "2");  // printf rounds half to even
  EXPECT_EQ(FormatFixed(-0.0001, 3), "-0.000");
  EXPECT_EQ(FormatFixed(1e6, 1), "1000000.0");
  EXPECT_EQ(FormatFixed(kInf, 3), "inf");
  EXPECT_EQ(FormatFixed(-kInf, 3), "-inf");
  EXPECT_EQ(FormatFixed(kNaN, 3), "nan");
}

TEST(FormatFixed, LongerThanAnyFixedBuffer) {
  const std::string text = FormatFixed(1e300, 3);
  EXPECT_EQ(text.size(), 301u + 4u);
  EXPECT_EQ(text.substr(text.size() - 4), ".000");
}

TEST(FormatFixed, SameAsAFixedStream) {
  for (const double value : Samples()) {
    for (int decimals = 0; decimals <= 6; ++decimals) {
      EXPECT_EQ(FormatFixed(value, decimals), StreamFixed(value, decimals))
          << value << " " << decimals;
    }
  }
}

TEST(FormatFixedNoNegativeZero, KnownValues) {
  EXPECT_EQ(FormatFixedNoNegativeZero(-0.0001, 3), "0.000");
  EXPECT_EQ(FormatFixedNoNegativeZero(-0.0, 1), "0.0");
  EXPECT_EQ(FormatFixedNoNegativeZero(-0.25, 1), "-0.2");
  EXPECT_EQ(FormatFixedNoNegativeZero(-0.0006, 3), "-0.001");
  EXPECT_EQ(FormatFixedNoNegativeZero(12.5, 2), "12.50");
  EXPECT_EQ(FormatFixedNoNegativeZero(-kNaN, 2), "nan");
  EXPECT_EQ(FormatFixedNoNegativeZero(kNaN, 2), "nan");
  EXPECT_EQ(FormatFixedNoNegativeZero(-kInf, 2), "-inf");
}

TEST(FormatSignificant, KnownValues) {
  EXPECT_EQ(FormatSignificant(3.14159, 3), "3.14");
  EXPECT_EQ(FormatSignificant(2.0, 3), "2");
  EXPECT_EQ(FormatSignificant(0.000123456, 3), "0.000123");
  EXPECT_EQ(FormatSignificant(1234567.0, 3), "1.23e+06");
  EXPECT_EQ(FormatSignificant(0.00001234, 2), "1.2e-05");
  EXPECT_EQ(FormatSignificant(-0.5, 6), "-0.5");
  EXPECT_EQ(FormatSignificant(kNaN, 3), "nan");
  EXPECT_EQ(FormatSignificant(-kInf, 3), "-inf");
}

TEST(FormatSignificant, SameAsADefaultStream) {
  for (const double value : Samples()) {
    for (int digits = 1; digits <= 8; ++digits) {
      EXPECT_EQ(FormatSignificant(value, digits),
                StreamSignificant(value, digits))
          << value << " " << digits;
    }
  }
}

TEST(FormatSignificantReal, IntegersGetPointZero) {
  EXPECT_EQ(FormatSignificantReal(-1.0, 6), "-1.0");
  EXPECT_EQ(FormatSignificantReal(0.0, 6), "0.0");
  EXPECT_EQ(FormatSignificantReal(123456.0, 6), "123456.0");
  EXPECT_EQ(FormatSignificantReal(0.5, 6), "0.5");
  EXPECT_EQ(FormatSignificantReal(1e20, 6), "1e+20");
  EXPECT_EQ(FormatSignificantReal(kNaN, 6), "nan");
  EXPECT_EQ(FormatSignificantReal(kInf, 6), "inf");
}

TEST(FormatSignificantNoNegativeZero, KnownValues) {
  EXPECT_EQ(FormatSignificantNoNegativeZero(-0.0, 6), "0");
  EXPECT_EQ(FormatSignificantNoNegativeZero(-1.5e-7, 6), "-1.5e-07");
  EXPECT_EQ(FormatSignificantNoNegativeZero(2.0 / 3.0, 6), "0.666667");
  EXPECT_EQ(FormatSignificantNoNegativeZero(-kNaN, 6), "nan");
  EXPECT_EQ(FormatSignificantNoNegativeZero(kInf, 6), "inf");
  EXPECT_EQ(FormatSignificantNoNegativeZero(-kInf, 6), "-inf");
}

TEST(FormatScientificNoNegativeZero, KnownValues) {
  EXPECT_EQ(FormatScientificNoNegativeZero(12345.678, 5), "1.23457e+04");
  EXPECT_EQ(FormatScientificNoNegativeZero(-3e-7, 2), "-3.00e-07");
  EXPECT_EQ(FormatScientificNoNegativeZero(-0.0, 2), "0.00e+00");
  EXPECT_EQ(FormatScientificNoNegativeZero(1e300, 1), "1.0e+300");
  EXPECT_EQ(FormatScientificNoNegativeZero(-kNaN, 5), "nan");
  EXPECT_EQ(FormatScientificNoNegativeZero(-kInf, 5), "-inf");
}

}  // namespace
}  // namespace calib
