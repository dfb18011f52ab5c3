#pragma once

#include <string>
#include <string_view>

namespace calib {

// Text helpers shared by the YAML readers and writers of core/io.

// The shortest text that reads back as exactly `value` (at most 17 significant
// digits), independent of the C locale. A mantissa without '.' gets ".0"
// ("1.0e-05"), which YAML 1.1 readers (PyYAML) need to see a float. Non-finite
// values use YAML's spelling (.nan, .inf, -.inf), which our readers reject.
std::string FormatDouble(double value);

// Whether `text` is valid UTF-8. YAML text is Unicode: yaml-cpp reads invalid
// bytes through but its emitter replaces them, so such a string would not
// survive a write/read round trip; the readers refuse it.
bool IsValidUtf8(std::string_view text);

}  // namespace calib
