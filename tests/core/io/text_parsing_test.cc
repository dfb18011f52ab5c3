#include "core/io/text_parsing.h"

#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Decimal text parsed by from_chars is the nearest double: equality is exact.
constexpr double kExact = 0.0;

NumericTable ParseOk(std::string_view content,
                     const std::vector<int>& columns = {6}) {
  NumericTable table;
  ParseError error;
  EXPECT_TRUE(ParseNumericTable(content, "in.txt", columns, &table, &error))
      << error.ToString();
  return table;
}

ParseError ParseFails(std::string_view content,
                      const std::vector<int>& columns = {6}) {
  NumericTable table;
  ParseError error;
  EXPECT_FALSE(ParseNumericTable(content, "in.txt", columns, &table, &error));
  EXPECT_TRUE(table.rows.empty()) << "the table must be untouched on failure";
  return error;
}

TEST(ParseError, ToStringWithLine) {
  const ParseError error{
      "calibration.txt", 7, "1 2 x", "field 3 'x' is not a number"};
  EXPECT_EQ(error.ToString(),
            "calibration.txt:7: field 3 'x' is not a number: '1 2 x'");
}

TEST(ParseError, ToStringForTheWholeFile) {
  const ParseError error{"calibration.txt", 0, "", "no point pairs"};
  EXPECT_EQ(error.ToString(), "calibration.txt: no point pairs");
}

TEST(SplitLines, SplitsAtNewlines) {
  EXPECT_THAT(SplitLines("a\nb\nc\n"), ElementsAre("a", "b", "c"));
}

TEST(SplitLines, KeepsLastLineWithoutNewline) {
  EXPECT_THAT(SplitLines("a\nb"), ElementsAre("a", "b"));
}

TEST(SplitLines, DropsCarriageReturnOfCrlf) {
  EXPECT_THAT(SplitLines("a\r\nb\r\n\r\nc"), ElementsAre("a", "b", "", "c"));
}

TEST(SplitLines, KeepsBlankLines) {
  EXPECT_THAT(SplitLines("\n\na\n"), ElementsAre("", "", "a"));
}

TEST(SplitLines, EmptyContentHasNoLines) {
  EXPECT_TRUE(SplitLines("").empty());
}

TEST(StripComment, CutsAtFirstHash) {
  EXPECT_EQ(StripComment("1 2 3 # a # b"), "1 2 3 ");
  EXPECT_EQ(StripComment("# all comment"), "");
  EXPECT_EQ(StripComment("no comment"), "no comment");
}

TEST(TokenizeNumericLine, SeparatesBySpacesTabsAndCommas) {
  EXPECT_THAT(TokenizeNumericLine("1 2\t3,4 ,\t 5,,6"),
              ElementsAre("1", "2", "3", "4", "5", "6"));
}

TEST(TokenizeNumericLine, IgnoresBrackets) {
  EXPECT_THAT(TokenizeNumericLine("[1, 2, 3] (4,5,6)"),
              ElementsAre("1", "2", "3", "4", "5", "6"));
  EXPECT_THAT(TokenizeNumericLine("[[1][2]]"), ElementsAre("1", "2"));
}

TEST(TokenizeNumericLine, StopsAtComment) {
  EXPECT_THAT(TokenizeNumericLine("1 2 # 3 4"), ElementsAre("1", "2"));
}

TEST(TokenizeNumericLine, EmptyForSeparatorsOnly) {
  EXPECT_TRUE(TokenizeNumericLine("").empty());
  EXPECT_TRUE(TokenizeNumericLine(" \t, [ ] ( ) ").empty());
}

TEST(LineReader, GivesSplitLinesOneAtATime) {
  const std::string content = "a\r\n\nb";
  LineReader reader(content);
  std::string_view line;
  EXPECT_EQ(reader.line_number(), 0);
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "a");
  EXPECT_EQ(reader.rest(), "\nb");
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "b");
  EXPECT_EQ(reader.line_number(), 3);
  EXPECT_FALSE(reader.Next(&line));
  EXPECT_EQ(reader.line_number(), 3);
}

TEST(ReadNumericLine, ValuesFirstBadFieldAndHeaderRule) {
  std::vector<double> values = {9.0};
  std::string bad_field = "stale";
  bool header_like = true;
  EXPECT_EQ(ReadNumericLine("[1, 2.5] # 3", &values, &bad_field, &header_like),
            2);
  EXPECT_THAT(values, ElementsAre(1.0, 2.5));
  EXPECT_EQ(bad_field, "");
  EXPECT_FALSE(header_like);

  EXPECT_EQ(ReadNumericLine("1 abc nan x", &values, &bad_field, &header_like),
            4);
  EXPECT_THAT(values, ElementsAre(1.0));
  EXPECT_EQ(bad_field, "field 2 'abc' is not a number");
  EXPECT_FALSE(header_like);

  EXPECT_EQ(ReadNumericLine("x, y, z # 1", &values, &bad_field, &header_like),
            3);
  EXPECT_TRUE(values.empty());
  EXPECT_EQ(bad_field, "field 1 'x' is not a number");
  EXPECT_TRUE(header_like);

  // nan counts as a number for the header rule.
  EXPECT_EQ(ReadNumericLine("x nan", &values, &bad_field, &header_like), 2);
  EXPECT_FALSE(header_like);
  EXPECT_EQ(ReadNumericLine("  # only", &values, &bad_field, &header_like), 0);
  EXPECT_FALSE(header_like);
}

TEST(BadNumberMessage, EachKind) {
  EXPECT_EQ(BadNumberMessage("value 2", "abc", NumberKind::kNotANumber),
            "value 2 'abc' is not a number");
  EXPECT_EQ(BadNumberMessage("field 1", "nan", NumberKind::kNonFinite),
            "field 1 is NaN or infinite");
  EXPECT_EQ(BadNumberMessage("field 3", "1e999", NumberKind::kOverflow),
            "field 3 '1e999' is too large for a double");
  double value = 0.0;
  EXPECT_EQ(ClassifyNumber("-Inf", &value), NumberKind::kNonFinite);
  EXPECT_EQ(ClassifyNumber("1e-999", &value), NumberKind::kFinite);
  EXPECT_EQ(ClassifyNumber("+2.5", &value), NumberKind::kFinite);
  EXPECT_EQ(value, 2.5);
}

TEST(CoordinateRangeError, EmptyUpToOneMillionMetres) {
  const double inside[3] = {1e6, -1e6, 0.0};
  EXPECT_EQ(CoordinateRangeError("point", inside), "");
  const double tiny[2] = {-1e-300, 5e-324};
  EXPECT_EQ(CoordinateRangeError("v", tiny, 2), "");
}

TEST(CoordinateRangeError, NamesTheFirstComponentBeyond) {
  const double huge[3] = {0.0, 1e308, -2e6};
  EXPECT_EQ(CoordinateRangeError("translation", huge),
            "translation y 1e+308 m is beyond the 1e6 m a coordinate may have");
  const double just_over[3] = {0.0, 0.0, -1000000.5};
  EXPECT_EQ(CoordinateRangeError("point", just_over),
            "point z -1e+06 m is beyond the 1e6 m a coordinate may have");
  const double other[4] = {0.0, 0.0, 0.0, 3e7};
  EXPECT_EQ(CoordinateRangeError("v", other, 4),
            "v[3] 3e+07 m is beyond the 1e6 m a coordinate may have");
  const double not_finite[3] = {std::nan(""), 1e300, 0.0};
  EXPECT_EQ(CoordinateRangeError("point", not_finite),
            "point x is NaN or infinite");
  const double infinite[3] = {0.0, 0.0, -HUGE_VAL};
  EXPECT_EQ(CoordinateRangeError("point", infinite),
            "point z is NaN or infinite");
}

TEST(TextSizeErrorForBytes, SameMessageAsForContent) {
  EXPECT_EQ(TextSizeErrorForBytes(1 << 20, 1, "a list"), "");
  EXPECT_EQ(TextSizeErrorForBytes((1 << 20) + 1, 1, "a list"),
            "1048577 bytes, more than the 1 MiB a list may have");
  EXPECT_EQ(TextSizeError(std::string((1 << 20) + 1, ' '), 1, "a list"),
            TextSizeErrorForBytes((1 << 20) + 1, 1, "a list"));
}

TEST(ParseFiniteDouble, AcceptsStrtodSyntax) {
  const std::vector<std::pair<std::string, double>> cases = {
      {"1", 1.0},
      {"-2.5e-3", -2.5e-3},
      {"+.5", 0.5},
      {"1.", 1.0},
      {"-0", -0.0},
      {"1E3", 1000.0},
      {"6.02214076e+23", 6.02214076e23},
      {"0.000001", 1e-6},
  };
  for (const auto& [text, expected] : cases) {
    double value = 42.0;
    EXPECT_TRUE(ParseFiniteDouble(text, &value)) << text;
    EXPECT_NEAR(value, expected, kExact) << text;
  }
}

TEST(ParseFiniteDouble, UnderflowReadsAsZero) {
  double value = 42.0;
  EXPECT_TRUE(ParseFiniteDouble("1e-400", &value));
  EXPECT_EQ(value, 0.0);
  EXPECT_TRUE(ParseFiniteDouble("-1e-400", &value));
  EXPECT_EQ(value, 0.0);
  EXPECT_TRUE(std::signbit(value));
}

TEST(ParseFiniteDouble, RejectsEverythingElse) {
  for (const char* text :
       {"",         "nan",   "NaN",    "-nan", "inf",   "-inf", "+inf",
        "infinity", "1e999", "-1e999", "1.0x", "1.0.0", "abc",  "1e",
        "1e+",      "+",     "-",      ".",    "++1",   "+-1",  " 1",
        "1 ",       "0x10",  "1_0",    "1,5",  "nan(1)"}) {
    double value = 42.0;
    EXPECT_FALSE(ParseFiniteDouble(text, &value)) << "'" << text << "'";
    EXPECT_EQ(value, 42.0) << "value must be untouched for '" << text << "'";
  }
}

TEST(ParseNumericTable, SpaceSeparated) {
  const NumericTable table = ParseOk("1 2 3 4 5 6\n7 8 9 10 11 12\n");
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_THAT(table.rows[0], ElementsAre(1, 2, 3, 4, 5, 6));
  EXPECT_THAT(table.rows[1], ElementsAre(7, 8, 9, 10, 11, 12));
  EXPECT_THAT(table.line_numbers, ElementsAre(1, 2));
  EXPECT_FALSE(table.header.has_value());
}

TEST(ParseNumericTable, TabsCommasAndMixedSeparators) {
  const NumericTable table = ParseOk(
      "1\t2\t3\t4\t5\t6\n"
      "1,2,3,4,5,6\n"
      "1, 2, 3, 4, 5, 6\n"
      "1 ,\t2,3  4\t,5 , 6\n");
  ASSERT_EQ(table.rows.size(), 4u);
  for (const std::vector<double>& row : table.rows)
    EXPECT_THAT(row, ElementsAre(1, 2, 3, 4, 5, 6));
}

TEST(ParseNumericTable, SquareAndRoundBrackets) {
  const NumericTable table = ParseOk(
      "[0.1, 0.2, 0.3] [0.4, 0.5, 0.6]\n"
      "(0.1, 0.2, 0.3) (0.4, 0.5, 0.6)\n"
      "[[0.1 0.2 0.3 0.4 0.5 0.6]]\n");
  ASSERT_EQ(table.rows.size(), 3u);
  for (const std::vector<double>& row : table.rows) {
    EXPECT_THAT(row, ElementsAre(0.1, 0.2, 0.3, 0.4, 0.5, 0.6));
  }
}

TEST(ParseNumericTable, NumpyPrintedArrayAcrossLines) {
  // print(np.array(...)) puts the closing bracket on the last row; a lone "]"
  // has no fields.
  const NumericTable table = ParseOk(
      "[[0.1 0.2 0.3 0.4 0.5 0.6]\n"
      " [1.1 1.2 1.3 1.4 1.5 1.6]\n"
      "]\n");
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_THAT(table.rows[1], ElementsAre(1.1, 1.2, 1.3, 1.4, 1.5, 1.6));
}

TEST(ParseNumericTable, CommentsFullLineAndTrailing) {
  const NumericTable table = ParseOk(
      "# recorded 2024-05-01\n"
      "1 2 3 4 5 6  # first point\n"
      "   # indented comment\n"
      "7 8 9 10 11 12#no space\n");
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_THAT(table.line_numbers, ElementsAre(2, 4));
  EXPECT_THAT(table.rows[1], ElementsAre(7, 8, 9, 10, 11, 12));
  EXPECT_FALSE(table.header.has_value());
}

TEST(ParseNumericTable, BlankLinesAreSkipped) {
  const NumericTable table =
      ParseOk("\n\n1 2 3 4 5 6\n   \n\t\n7 8 9 10 11 12\n\n");
  EXPECT_THAT(table.line_numbers, ElementsAre(3, 6));
}

TEST(ParseNumericTable, HeaderLineOfWords) {
  const NumericTable table = ParseOk(
      "# comment first\n"
      "x_cam y_cam z_cam x_robot y_robot z_robot  # metres\n"
      "1 2 3 4 5 6\n");
  ASSERT_TRUE(table.header.has_value());
  EXPECT_EQ(*table.header, "x_cam y_cam z_cam x_robot y_robot z_robot");
  EXPECT_THAT(table.line_numbers, ElementsAre(3));
}

TEST(ParseNumericTable, HeaderWithCommasAndBrackets) {
  const NumericTable table = ParseOk("[x, y, z], [X, Y, Z]\n1,2,3,4,5,6\n");
  EXPECT_TRUE(table.header.has_value());
  EXPECT_EQ(table.rows.size(), 1u);
}

TEST(ParseNumericTable, CrlfLineEndings) {
  const NumericTable table =
      ParseOk("x y z a b c\r\n1 2 3 4 5 6\r\n\r\n7 8 9 10 11 12\r\n");
  EXPECT_EQ(*table.header, "x y z a b c");
  EXPECT_THAT(table.line_numbers, ElementsAre(2, 4));
  EXPECT_THAT(table.rows[1], ElementsAre(7, 8, 9, 10, 11, 12));
}

TEST(ParseNumericTable, ScientificNotation) {
  const NumericTable table = ParseOk("1e-3 -2.5E+2 +3.0e0 4E1 .5e1 6.e-1\n");
  ASSERT_EQ(table.rows.size(), 1u);
  EXPECT_THAT(table.rows[0], ElementsAre(1e-3, -250.0, 3.0, 40.0, 5.0, 0.6));
}

TEST(ParseNumericTable, NoTrailingNewline) {
  const NumericTable table = ParseOk("1 2 3 4 5 6\n7 8 9 10 11 12");
  EXPECT_THAT(table.line_numbers, ElementsAre(1, 2));
}

TEST(ParseNumericTable, Utf8ByteOrderMarkIsIgnored) {
  const NumericTable table = ParseOk("\xEF\xBB\xBFx y z a b c\n1 2 3 4 5 6\n");
  EXPECT_EQ(*table.header, "x y z a b c");
  EXPECT_EQ(table.rows.size(), 1u);
}

TEST(ParseNumericTable, SeveralAllowedColumnCounts) {
  const NumericTable table = ParseOk("1 2 3\n1 2 3 4 5 6\n", {3, 6});
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[0].size(), 3u);
  EXPECT_EQ(table.rows[1].size(), 6u);
}

TEST(ParseNumericTable, EmptyContentIsAnEmptyTable) {
  EXPECT_TRUE(ParseOk("").rows.empty());
  EXPECT_TRUE(ParseOk("\n\n# only comments\n\n").rows.empty());
  const NumericTable header_only = ParseOk("x y z a b c\n");
  EXPECT_TRUE(header_only.rows.empty());
  EXPECT_TRUE(header_only.header.has_value());
}

TEST(ParseNumericTable, FiveNumbersNamesLineAndText) {
  const ParseError error =
      ParseFails("# header comment\n1 2 3 4 5 6\n\n1 2 3 4 5\n1 2 3 4 5 6\n");
  EXPECT_EQ(error.path, "in.txt");
  EXPECT_EQ(error.line, 4);
  EXPECT_EQ(error.text, "1 2 3 4 5");
  EXPECT_EQ(error.message, "expected 6 numbers, found 5");
  EXPECT_EQ(error.ToString(),
            "in.txt:4: expected 6 numbers, found 5: '1 2 3 4 5'");
}

TEST(ParseNumericTable, SevenNumbers) {
  const ParseError error = ParseFails("1 2 3 4 5 6\n1 2 3 4 5 6 7\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.text, "1 2 3 4 5 6 7");
  EXPECT_EQ(error.message, "expected 6 numbers, found 7");
}

TEST(ParseNumericTable, CountMessageListsAllowedCounts) {
  EXPECT_EQ(ParseFails("1 2 3 4 5\n", {14, 32}).message,
            "expected 14 or 32 numbers, found 5");
  EXPECT_EQ(ParseFails("1 2\n", {3, 6, 9}).message,
            "expected 3, 6 or 9 numbers, found 2");
}

TEST(ParseNumericTable, WordInTheMiddle) {
  const ParseError error = ParseFails("1 2 3 4 5 6\n1 2 abc 4 5 6\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.text, "1 2 abc 4 5 6");
  EXPECT_EQ(error.message, "field 3 'abc' is not a number");
}

TEST(ParseNumericTable, NanAndInf) {
  ParseError error = ParseFails("1 2 3 4 5 6\n1 nan 3 4 5 6\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.text, "1 nan 3 4 5 6");
  EXPECT_EQ(error.message, "field 2 is NaN or infinite");

  error = ParseFails("1 2 3 4 5 6\n\n1 2 3 4 5 -inf\n");
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.message, "field 6 is NaN or infinite");
}

TEST(ParseNumericTable, FirstLineOfNanIsDataNotHeader) {
  // "nan 1 2" contains letters but also numbers: it is data, and an error.
  ParseError error = ParseFails("nan 1 2 3 4 5\n1 2 3 4 5 6\n");
  EXPECT_EQ(error.line, 1);
  EXPECT_EQ(error.message, "field 1 is NaN or infinite");
  // Even a line of nothing but NaNs is data, so NaNs are never silently
  // skipped.
  error = ParseFails("nan nan nan nan nan nan\n1 2 3 4 5 6\n");
  EXPECT_EQ(error.line, 1);
}

TEST(ParseNumericTable, Overflow) {
  const ParseError error = ParseFails("1 2 3 4 5 6\n1 1e999 3 4 5 6\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.text, "1 1e999 3 4 5 6");
  EXPECT_EQ(error.message, "field 2 '1e999' is too large for a double");
}

TEST(ParseNumericTable, TwoDecimalPoints) {
  const ParseError error = ParseFails("1 2 3 4 5 6\n1 2 3 1.0.0 5 6\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.message, "field 4 '1.0.0' is not a number");
}

TEST(ParseNumericTable, SecondHeaderAfterDataIsAnError) {
  const ParseError error = ParseFails(
      "x y z a b c\n1 2 3 4 5 6\nx_cam y_cam z_cam x_robot y_robot z_robot\n");
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.text, "x_cam y_cam z_cam x_robot y_robot z_robot");
  EXPECT_EQ(error.message, "field 1 'x_cam' is not a number");
}

TEST(ParseNumericTable, HeaderLikeLineAfterDataWithoutFirstHeader) {
  const ParseError error = ParseFails("1 2 3 4 5 6\nx y z a b c\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.message, "field 1 'x' is not a number");
}

TEST(ParseNumericTable, BadFieldIsReportedBeforeCount) {
  EXPECT_EQ(ParseFails("1 2 3 4 5 6 m\n").message,
            "field 7 'm' is not a number");
}

TEST(ParseNumericTable, ErrorTextIsTheLineWithoutCarriageReturn) {
  const ParseError error = ParseFails("1 2 3 4 5 6\r\n1 2 3 4 5\r\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.text, "1 2 3 4 5");
}

TEST(ParseNumericTable, ErrorTextKeepsTheComment) {
  const ParseError error = ParseFails("1 2 3 4 5  # five\n");
  EXPECT_EQ(error.text, "1 2 3 4 5  # five");
}

TEST(ParseNumericTable, LineNumbersCountBlankAndCommentLines) {
  const ParseError error =
      ParseFails("\n# c\n\nx y\n\n1 2 3 4 5 6\n# c\n1 2 3 4 5 six\n");
  EXPECT_EQ(error.line, 8);
}

class ReadTextFileTest : public calib::testing::TempDirTest {
 protected:
};

TEST_F(ReadTextFileTest, ReadsWholeFileIncludingNulBytes) {
  const std::string path = (folder_ / "a.txt").string();
  const std::string written("line 1\r\nline\0 2", 15);
  std::ofstream(path, std::ios::binary) << written;
  std::string content;
  std::string error;
  ASSERT_TRUE(ReadTextFile(path, &content, &error)) << error;
  EXPECT_EQ(content, written);
}

TEST_F(ReadTextFileTest, MissingFile) {
  const std::string path = (folder_ / "missing.txt").string();
  std::string content = "untouched";
  std::string error;
  EXPECT_FALSE(ReadTextFile(path, &content, &error));
  EXPECT_EQ(error, path + ": No such file or directory");
  EXPECT_EQ(content, "untouched");
}

TEST_F(ReadTextFileTest, Folder) {
  std::string content;
  std::string error;
  EXPECT_FALSE(ReadTextFile(folder_.string(), &content, &error));
  EXPECT_EQ(error, folder_.string() + ": Is a directory");
}

TEST_F(ReadTextFileTest, ParseErrorWithoutThePathTwice) {
  const std::string path = (folder_ / "missing.txt").string();
  std::string content = "untouched";
  ParseError error;
  EXPECT_FALSE(ReadTextFile(path, &content, &error));
  EXPECT_EQ(error.path, path);
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.message, "No such file or directory");
  EXPECT_EQ(error.ToString(), path + ": No such file or directory");
  EXPECT_EQ(content, "untouched");
}

TEST(PrepareText, DropsTheByteOrderMark) {
  std::string_view content =
      "\xEF\xBB\xBF"
      "a b\n";
  std::string size_error = "stale";
  EXPECT_TRUE(PrepareText(&content, 1, "a test file", &size_error));
  EXPECT_EQ(content, "a b\n");
  EXPECT_EQ(size_error, "");
}

TEST(PrepareText, RefusesTooLargeText) {
  const std::string big((1 << 20) + 1, 'x');
  std::string_view content = big;
  std::string size_error;
  EXPECT_FALSE(PrepareText(&content, 1, "a test file", &size_error));
  EXPECT_EQ(size_error, TextSizeError(big, 1, "a test file"));
  EXPECT_EQ(content.size(), big.size());
}

TEST(AppendCommentLines, OneHashLinePerLine) {
  std::string out = "x\n";
  AppendCommentLines("first\n\nthird\r\n", /*drop_cr=*/true, &out);
  EXPECT_EQ(out, "x\n# first\n#\n# third\n");
  std::string kept;
  AppendCommentLines("a\r\nb", /*drop_cr=*/false, &kept);
  EXPECT_EQ(kept, "# a\r\n# b\n");
}

TEST(TrimSpaces, DropsEdgeSpacesOnly) {
  EXPECT_EQ(TrimSpaces(" \t\ra b\v\f"), "a b");
  EXPECT_EQ(TrimSpaces("   "), "");
  EXPECT_TRUE(IsSpaceChar('\r'));
  EXPECT_FALSE(IsSpaceChar('\n'));
  EXPECT_FALSE(IsSpaceChar('x'));
}

}  // namespace
}  // namespace calib
