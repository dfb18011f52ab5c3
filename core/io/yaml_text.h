#pragma once

#include <exception>
#include <functional>
#include <string>
#include <string_view>

namespace YAML {
class Node;
}  // namespace YAML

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

// Where a YAML reader's messages point. yaml-cpp counts lines and columns from
// 0; these are 1-based, as editors and compilers show them.

// The 1-based line `node` was parsed from, or 0 when it has none (undefined,
// or built in code rather than parsed).
int YamlLine(const YAML::Node& node);

// "<path>:<line>" for a node parsed from the text (YamlLine > 0), else `path`:
// the prefix of a message about `node`, e.g. "cam.yaml:7" for a node on the
// seventh line.
std::string YamlWhere(const std::string& path, const YAML::Node& node);

// The message of a YAML reader about `node`: "<YamlWhere(path, node)>: '<key>'
// <what>", or "<YamlWhere(path, node)>: <what>" when `key` is empty, e.g.
// "ost.yaml:7: 'camera_matrix.rows' must be a positive integer".
std::string YamlNodeMessage(const std::string& path,
                            const YAML::Node& node,
                            const std::string& key,
                            const std::string& what);

// Reads the finite number (ParseFiniteDouble's syntax) of the scalar `node`,
// named `key` in messages. Returns false with *error = YamlNodeMessage(...) of
// "must be a number" (not a scalar) or "'<text>' is not a finite number";
// *value is then unspecified.
bool ReadYamlNumber(const std::string& path,
                    const YAML::Node& node,
                    const std::string& key,
                    double* value,
                    std::string* error);

// What YAML::Load (or a conversion of its nodes) threw, without a position:
// "malformed YAML: <message>" for a YAML::ParserException (its message without
// yaml-cpp's own "yaml-cpp: error at line ..." prefix), "cannot read the YAML:
// <what()>" for any other exception.
std::string YamlErrorText(const std::exception& e);

// The 1-based line of a YAML::ParserException, or 0 for another exception or a
// parser error without a position. At the end of the text yaml-cpp may report
// the line after the last one; callers that show the line's text clamp it.
int YamlErrorLine(const std::exception& e);

// The message of a reader that reports "<path>[:line[:column]]: <what>":
// "<path>:<line>:<column>: malformed YAML: <message>" for a parser error with
// a position, "<path>: " + YamlErrorText(e) otherwise, e.g.
// "ost.yaml:3:9: malformed YAML: end of map not found".
std::string YamlErrorMessage(const std::string& path, const std::exception& e);

// The frame of a YAML reader: parses `yaml_text` and returns read(root), the
// reader of the document (which sets *error itself when it returns false);
// what yaml-cpp throws, parsing or in read, is false with *error =
// YamlErrorMessage(path, e).
bool ReadYamlDocument(const std::string& yaml_text,
                      const std::string& path,
                      const std::function<bool(const YAML::Node&)>& read,
                      std::string* error);

// What the YAML readers of core/io derive from: the file's path and where
// their first error goes, with the two ways they report one.
class YamlNodeReader {
 protected:
  // `path` and `error` must outlive the reader.
  YamlNodeReader(const std::string& path, std::string* error)
      : path_(path), error_(error) {}

  // *error = YamlNodeMessage(path, node, key, what): "<path>:<line>: '<key>'
  // <what>", the line when the node came from the text. Returns false.
  bool Fail(const YAML::Node& node,
            const std::string& key,
            const std::string& what);

  // ReadYamlNumber of `node` into *value, the error into *error.
  bool ReadNumber(const YAML::Node& node,
                  const std::string& key,
                  double* value);

  const std::string& path_;
  std::string* error_;
};

}  // namespace calib
