#include "core/io/yaml_text.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

namespace calib {
namespace {

// The exception YAML::Load throws on `text`; fails the test when none.
YAML::ParserException ParserErrorOf(const std::string& text) {
  try {
    YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return e;
  }
  ADD_FAILURE() << "no parser error on: " << text;
  return YAML::ParserException(YAML::Mark::null_mark(), "none");
}

TEST(YamlLine, OneBasedLineOfAParsedNode) {
  const YAML::Node root = YAML::Load("a: 1\nb:\n  c: 2\n");
  EXPECT_EQ(YamlLine(root["a"]), 1);
  EXPECT_EQ(YamlLine(root["b"]["c"]), 3);
}

TEST(YamlLine, ZeroWithoutAPosition) {
  const YAML::Node root = YAML::Load("a: 1\n");
  EXPECT_EQ(YamlLine(root["missing"]), 0);
  YAML::Node built;
  built["x"] = 1.0;
  EXPECT_EQ(YamlLine(built["x"]), 0);
}

TEST(YamlWhere, PathAndLineOrPathAlone) {
  const YAML::Node root = YAML::Load("a: 1\nb: 2\n");
  EXPECT_EQ(YamlWhere("cam.yaml", root["b"]), "cam.yaml:2");
  EXPECT_EQ(YamlWhere("cam.yaml", root["missing"]), "cam.yaml");
}

TEST(YamlErrorMessage, ParserErrorWithLineAndColumn) {
  const YAML::ParserException e = ParserErrorOf("a: [1, 2\nb: 3\n");
  ASSERT_FALSE(e.mark.is_null());
  const std::string where = "ost.yaml:" + std::to_string(e.mark.line + 1) +
                            ":" + std::to_string(e.mark.column + 1);
  EXPECT_EQ(YamlErrorMessage("ost.yaml", e),
            where + ": malformed YAML: " + e.msg);
  EXPECT_EQ(YamlErrorText(e), "malformed YAML: " + e.msg);
  EXPECT_EQ(YamlErrorLine(e), e.mark.line + 1);
  // The message without yaml-cpp's own "yaml-cpp: error at line" prefix.
  EXPECT_EQ(e.msg.find("yaml-cpp"), std::string::npos);
}

TEST(YamlErrorMessage, ParserErrorWithoutAPosition) {
  const YAML::ParserException e(YAML::Mark::null_mark(), "bad");
  EXPECT_EQ(YamlErrorMessage("a.yaml", e), "a.yaml: malformed YAML: bad");
  EXPECT_EQ(YamlErrorLine(e), 0);
}

TEST(YamlErrorMessage, OtherExceptionsCannotBeRead) {
  const YAML::Node root = YAML::Load("a: text\n");
  try {
    root["a"].as<double>();
    FAIL() << "no conversion error";
  } catch (const YAML::Exception& e) {
    EXPECT_EQ(YamlErrorMessage("t.yaml", e),
              std::string("t.yaml: cannot read the YAML: ") + e.what());
    EXPECT_EQ(YamlErrorLine(e), 0);
  }
  const std::runtime_error other("out of memory");
  EXPECT_EQ(YamlErrorMessage("t.yaml", other),
            "t.yaml: cannot read the YAML: out of memory");
  EXPECT_EQ(YamlErrorText(other), "cannot read the YAML: out of memory");
}

TEST(YamlNodeMessage, KeyQuotedWhenGiven) {
  const YAML::Node root = YAML::Load("a: 1\nb: x\n");
  EXPECT_EQ(YamlNodeMessage("f.yaml", root["b"], "b", "is wrong"),
            "f.yaml:2: 'b' is wrong");
  EXPECT_EQ(YamlNodeMessage("f.yaml", root["b"], "", "is wrong"),
            "f.yaml:2: is wrong");
}

TEST(ReadYamlNumber, FiniteNumbersOnly) {
  const YAML::Node root = YAML::Load("a: 2.5\nb: x\nc: [1]\nd: .nan\n");
  double value = 0.0;
  std::string error;
  EXPECT_TRUE(ReadYamlNumber("f.yaml", root["a"], "a", &value, &error));
  EXPECT_EQ(value, 2.5);
  EXPECT_FALSE(ReadYamlNumber("f.yaml", root["b"], "b", &value, &error));
  EXPECT_EQ(error, "f.yaml:2: 'b' 'x' is not a finite number");
  EXPECT_FALSE(ReadYamlNumber("f.yaml", root["c"], "c", &value, &error));
  EXPECT_EQ(error, "f.yaml:3: 'c' must be a number");
  EXPECT_FALSE(ReadYamlNumber("f.yaml", root["d"], "d", &value, &error));
  EXPECT_EQ(error, "f.yaml:4: 'd' '.nan' is not a finite number");
}

}  // namespace
}  // namespace calib
