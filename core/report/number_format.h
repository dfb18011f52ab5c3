#pragma once

// Numbers as text for reports and messages, shared by every library (header
// only, target calib::core_number_format, so that core/io, core/detect and the
// report writers can all use it without linking one another).
//
// Every function formats as C's printf does ('.' as decimal point, no digit
// grouping in the "C" locale, which no app changes: none calls setlocale),
// independent of any stream state and of the C++ locale. Where
// callers differ in what they print (negative zero, a ".0" on integers), the
// variants below have their own names: tests compare reports and messages
// byte for byte. Round-trip (shortest exact) forms for files are not here but
// in core/io/yaml_text.h (FormatDouble).

#include <cmath>
#include <cstdio>
#include <string>

namespace calib {
namespace number_format_internal {

// snprintf of one double into a std::string, any length (a "%.3f" of 1e300 has
// 305 characters): measured first, then written in place.
inline std::string PrintDouble(const char* format,
                               int precision,
                               double value) {
  const int size = std::snprintf(nullptr, 0, format, precision, value);
  if (size < 0) return "";
  std::string text(static_cast<size_t>(size), '\0');
  // Writes the terminator onto text[size], which std::string keeps as '\0'.
  std::snprintf(text.data(), text.size() + 1, format, precision, value);
  return text;
}

// `text` (a printed number) without the sign of a negative zero: "-0.000" ->
// "0.000", "-0" -> "0", "-0.00e+00" -> "0.00e+00"; any text with a non-zero
// digit is returned as it is.
inline std::string WithoutNegativeZero(std::string text) {
  if (!text.empty() && text[0] == '-' &&
      text.find_first_of("123456789") == std::string::npos) {
    text.erase(0, 1);
  }
  return text;
}

// "nan" for a NaN of either sign, "inf" / "-inf" for the infinities.
inline std::string FormatNonFinite(double value) {
  if (std::isnan(value)) return "nan";
  return value > 0 ? "inf" : "-inf";
}

// PrintDouble as the report writers show numbers: never a signed zero, and
// the non-finite values always spelt by FormatNonFinite.
inline std::string PrintDoubleForReport(const char* format,
                                        int precision,
                                        double value) {
  if (!std::isfinite(value)) return FormatNonFinite(value);
  return WithoutNegativeZero(PrintDouble(format, precision, value));
}

}  // namespace number_format_internal

// `value` with `decimals` fixed decimals, exactly printf's "%.*f":
//   FormatFixed(3.14159, 2) -> "3.14", FormatFixed(2.5, 0) -> "2",
//   FormatFixed(-0.0001, 3) -> "-0.000", FormatFixed(1e6, 1) -> "1000000.0",
//   NaN -> "nan" (or "-nan"), infinity -> "inf" / "-inf".
// Same text as an ostringstream with std::fixed and precision `decimals` in
// the classic locale. `decimals` < 0 means 6 (printf's rule).
inline std::string FormatFixed(double value, int decimals) {
  return number_format_internal::PrintDouble("%.*f", decimals, value);
}

// Like FormatFixed, but never a signed zero and always the same spelling of
// the non-finite values, as the report writers show numbers:
//   FormatFixedNoNegativeZero(-0.0001, 3) -> "0.000" (FormatFixed: "-0.000"),
//   FormatFixedNoNegativeZero(-0.25, 1) -> "-0.2" (printf rounds half to even),
//   NaN of either sign -> "nan", infinity -> "inf" / "-inf".
inline std::string FormatFixedNoNegativeZero(double value, int decimals) {
  return number_format_internal::PrintDoubleForReport("%.*f", decimals, value);
}

// `value` with `digits` significant digits, exactly printf's "%.*g" (trailing
// zeros dropped, exponent form below 1e-4 or from 10^digits on):
//   FormatSignificant(3.14159, 3) -> "3.14", FormatSignificant(2.0, 3) -> "2",
//   FormatSignificant(0.000123456, 3) -> "0.000123",
//   FormatSignificant(1234567.0, 3) -> "1.23e+06",
//   FormatSignificant(0.00001234, 2) -> "1.2e-05", NaN -> "nan" (or "-nan").
// Same text as an ostringstream with precision `digits` (and neither fixed nor
// scientific) in the classic locale. `digits` 0 means 1.
inline std::string FormatSignificant(double value, int digits) {
  return number_format_internal::PrintDouble("%.*g", digits, value);
}

// Like FormatSignificant, but a result that reads as an integer gets ".0", so
// that it reads as a real number in a message about reals:
//   FormatSignificantReal(-1.0, 6) -> "-1.0" (FormatSignificant: "-1"),
//   FormatSignificantReal(0.5, 6) -> "0.5", FormatSignificantReal(1e20, 6) ->
//   "1e+20" (an exponent already reads as real), NaN -> "nan", inf -> "inf".
inline std::string FormatSignificantReal(double value, int digits) {
  std::string text = FormatSignificant(value, digits);
  if (text.find_first_of(".eni") == std::string::npos) text += ".0";
  return text;
}

// Like FormatSignificant, but never a signed zero and always the same spelling
// of the non-finite values (the report writers' figures of any magnitude):
//   FormatSignificantNoNegativeZero(-0.0, 6) -> "0" (FormatSignificant: "-0"),
//   FormatSignificantNoNegativeZero(-1.5e-7, 6) -> "-1.5e-07",
//   FormatSignificantNoNegativeZero(2.0 / 3.0, 6) -> "0.666667",
//   NaN of either sign -> "nan", infinity -> "inf" / "-inf".
inline std::string FormatSignificantNoNegativeZero(double value, int digits) {
  return number_format_internal::PrintDoubleForReport("%.*g", digits, value);
}

// `value` in printf's "%.*e" with `decimals` decimals of the mantissa, never
// a signed zero, non-finite values as FormatFixedNoNegativeZero spells them:
//   FormatScientificNoNegativeZero(12345.678, 5) -> "1.23457e+04",
//   FormatScientificNoNegativeZero(-3e-7, 2) -> "-3.00e-07",
//   FormatScientificNoNegativeZero(-0.0, 2) -> "0.00e+00", NaN -> "nan".
inline std::string FormatScientificNoNegativeZero(double value, int decimals) {
  return number_format_internal::PrintDoubleForReport("%.*e", decimals, value);
}

}  // namespace calib
