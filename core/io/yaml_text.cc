#include "core/io/yaml_text.h"

#include "core/io/text_parsing.h"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>

namespace calib {

std::string FormatDouble(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value);
  CHECK(result.ec == std::errc());
  std::string text(buffer, result.ptr);
  const size_t e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos)
    text.insert(e, ".0");
  return text;
}

bool IsValidUtf8(std::string_view text) {
  size_t i = 0;
  while (i < text.size()) {
    const unsigned char lead = static_cast<unsigned char>(text[i]);
    int length = 0;
    uint32_t code_point = 0;
    if (lead < 0x80) {
      ++i;
      continue;
    } else if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
      code_point = lead & 0x1F;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      code_point = lead & 0x0F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      code_point = lead & 0x07;
    } else {
      return false;  // a continuation byte, an overlong lead (C0, C1) or past
                     // U+10FFFF
    }
    if (i + length > text.size()) return false;
    for (int k = 1; k < length; ++k) {
      const unsigned char next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) return false;
      code_point = (code_point << 6) | (next & 0x3F);
    }
    const uint32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code_point < smallest[length] || code_point > 0x10FFFF ||
        (code_point >= 0xD800 && code_point <= 0xDFFF)) {
      return false;  // overlong, too large, or a UTF-16 surrogate
    }
    i += length;
  }
  return true;
}

int YamlLine(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() || mark.line < 0 ? 0 : mark.line + 1;
}

std::string YamlWhere(const std::string& path, const YAML::Node& node) {
  const int line = YamlLine(node);
  return line > 0 ? path + ":" + std::to_string(line) : path;
}

std::string YamlNodeMessage(const std::string& path,
                            const YAML::Node& node,
                            const std::string& key,
                            const std::string& what) {
  return YamlWhere(path, node) + ": " + (key.empty() ? "" : "'" + key + "' ") +
         what;
}

bool ReadYamlNumber(const std::string& path,
                    const YAML::Node& node,
                    const std::string& key,
                    double* value,
                    std::string* error) {
  if (!node.IsScalar()) {
    *error = YamlNodeMessage(path, node, key, "must be a number");
    return false;
  }
  if (!ParseFiniteDouble(node.Scalar(), value)) {
    *error = YamlNodeMessage(
        path, node, key, "'" + node.Scalar() + "' is not a finite number");
    return false;
  }
  return true;
}

std::string YamlErrorText(const std::exception& e) {
  const auto* parser = dynamic_cast<const YAML::ParserException*>(&e);
  if (parser != nullptr) return "malformed YAML: " + parser->msg;
  return std::string("cannot read the YAML: ") + e.what();
}

int YamlErrorLine(const std::exception& e) {
  const auto* parser = dynamic_cast<const YAML::ParserException*>(&e);
  if (parser == nullptr || parser->mark.is_null() || parser->mark.line < 0)
    return 0;
  return parser->mark.line + 1;
}

std::string YamlErrorMessage(const std::string& path, const std::exception& e) {
  const auto* parser = dynamic_cast<const YAML::ParserException*>(&e);
  if (parser != nullptr && !parser->mark.is_null()) {
    return path + ":" + std::to_string(parser->mark.line + 1) + ":" +
           std::to_string(parser->mark.column + 1) + ": " + YamlErrorText(e);
  }
  return path + ": " + YamlErrorText(e);
}

bool ReadYamlDocument(const std::string& yaml_text,
                      const std::string& path,
                      const std::function<bool(const YAML::Node&)>& read,
                      std::string* error) {
  try {
    return read(YAML::Load(yaml_text));
  } catch (const std::exception& e) {
    *error = YamlErrorMessage(path, e);
  }
  return false;
}

bool YamlNodeReader::Fail(const YAML::Node& node,
                          const std::string& key,
                          const std::string& what) {
  *error_ = YamlNodeMessage(path_, node, key, what);
  return false;
}

bool YamlNodeReader::ReadNumber(const YAML::Node& node,
                                const std::string& key,
                                double* value) {
  return ReadYamlNumber(path_, node, key, value, error_);
}

}  // namespace calib
