#include "core/io/point_pairs_io.h"

#include "tests/testing/random.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace calib {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// FormatPointPairs writes 9 decimals: the rounding is at most 5e-10, plus the
// read-back ulp.
constexpr double kNineDecimalsTol = 1e-9;

PointPairs ParseOk(std::string_view content,
                   PairColumns columns = PairColumns::kSourceFirst) {
  PointPairs pairs;
  ParseError error;
  EXPECT_TRUE(
      ParsePointPairs(content, "calibration.txt", columns, &pairs, &error))
      << error.ToString();
  return pairs;
}

ParseError ParseFails(std::string_view content) {
  PointPairs pairs;
  ParseError error;
  EXPECT_FALSE(ParsePointPairs(
      content, "calibration.txt", PairColumns::kSourceFirst, &pairs, &error));
  EXPECT_EQ(pairs.size(), 0);
  return error;
}

TEST(ParsePointPairs, SourceIsCameraTargetIsRobot) {
  const PointPairs pairs = ParseOk(
      "x_cam y_cam z_cam x_robot y_robot z_robot\n"
      "0.1 0.2 0.3 1.1 1.2 1.3\n"
      "# second point\n"
      "0.4 0.5 0.6 1.4 1.5 1.6\n"
      "0.7 0.8 0.9 1.7 1.8 1.9\n");
  ASSERT_EQ(pairs.size(), 3);
  EXPECT_EQ(pairs.source[1], Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(pairs.target[1], Eigen::Vector3d(1.4, 1.5, 1.6));
  EXPECT_THAT(pairs.line_numbers, ElementsAre(2, 4, 5));
  EXPECT_EQ(pairs.path, "calibration.txt");
}

TEST(ParsePointPairs, RobotFirstSwapsHalves) {
  const PointPairs pairs =
      ParseOk("1 2 3 4 5 6\n7 8 9 10 11 12\n", PairColumns::kTargetFirst);
  ASSERT_EQ(pairs.size(), 2);
  EXPECT_EQ(pairs.source[0], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(pairs.target[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(pairs.source[1], Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(pairs.target[1], Eigen::Vector3d(7, 8, 9));
}

TEST(ParsePointPairs, NumpyStyleBrackets) {
  const PointPairs pairs = ParseOk("[0.1, 0.2, 0.3] [0.4, 0.5, 0.6]\n");
  ASSERT_EQ(pairs.size(), 1);
  EXPECT_EQ(pairs.source[0], Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(pairs.target[0], Eigen::Vector3d(0.4, 0.5, 0.6));
}

TEST(ParsePointPairs, OneOrTwoPairsAreAccepted) {
  EXPECT_EQ(ParseOk("1 2 3 4 5 6").size(), 1);
  EXPECT_EQ(ParseOk("1 2 3 4 5 6\r\n1 2 3 4 5 6\r\n").size(), 2);
}

TEST(ParsePointPairs, EmptyFileHasNoPointPairs) {
  const ParseError error = ParseFails("");
  EXPECT_EQ(error.line, 0);
  EXPECT_THAT(error.message, StartsWith("no point pairs"));
  EXPECT_THAT(error.ToString(), StartsWith("calibration.txt: no point pairs"));
}

TEST(ParsePointPairs, CommentsAndHeaderOnlyHaveNoPointPairs) {
  EXPECT_THAT(ParseFails("# nothing\n\n   \n# here\n").message,
              StartsWith("no point pairs"));
  EXPECT_THAT(ParseFails("x_cam y_cam z_cam x_robot y_robot z_robot\n").message,
              StartsWith("no point pairs"));
}

TEST(ParsePointPairs, MalformedLineIsNamed) {
  const ParseError error = ParseFails("1 2 3 4 5 6\n1 2 3 4 5 6\n1 2 3 4 5\n");
  EXPECT_EQ(error.line, 3);
  EXPECT_EQ(error.ToString(),
            "calibration.txt:3: expected 6 numbers, found 5: '1 2 3 4 5'");
}

TEST(ParsePointPairs, CoordinatesBeyondOneMillionMetresAreNamed) {
  // 1e6 m is the limit (kMaxCoordinate_m); past it a line is refused with the
  // half and the axis, before any solver sees it.
  PointPairs pairs;
  ParseError error;
  EXPECT_TRUE(ParsePointPairs("1e6 -1e6 0 1 2 3\n",
                              "calibration.txt",
                              PairColumns::kSourceFirst,
                              &pairs,
                              &error))
      << error.ToString();
  error = ParseFails(
      "\xEF\xBB\xBF"
      "1 2 3 4 5 6\n1 2 3 4 1e308 6\n");
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.ToString(),
            "calibration.txt:2: target point y 1e+308 m is beyond the 1e6 m a "
            "coordinate may have: '1 2 3 4 1e308 6'");
  error = ParseFails("-2e6 2 3 4 5 6\n");
  EXPECT_EQ(error.ToString(),
            "calibration.txt:1: source point x -2e+06 m is beyond the 1e6 m a "
            "coordinate may have: '-2e6 2 3 4 5 6'");
}

TEST(ParsePointPairs, ThreeOrTwelveNumbersAreErrors) {
  EXPECT_EQ(ParseFails("1 2 3\n").message, "expected 6 numbers, found 3");
  EXPECT_EQ(ParseFails("1 2 3 4 5 6 7 8 9 10 11 12\n").message,
            "expected 6 numbers, found 12");
}

class PointPairsFileTest : public calib::testing::TempDirTest {
 protected:
};

TEST_F(PointPairsFileTest, ReadsFileAndSetsPath) {
  const std::string path = (folder_ / "calibration.txt").string();
  std::ofstream(path) << "# eye-to-hand\n1 2 3 4 5 6\n7 8 9 10 11 12\n";
  PointPairs pairs;
  ParseError error;
  ASSERT_TRUE(ReadPointPairs(path, PairColumns::kSourceFirst, &pairs, &error))
      << error.ToString();
  EXPECT_EQ(pairs.size(), 2);
  EXPECT_EQ(pairs.path, path);
  EXPECT_THAT(pairs.line_numbers, ElementsAre(2, 3));
}

TEST_F(PointPairsFileTest, MissingFileNamesPathOnce) {
  const std::string path = (folder_ / "missing.txt").string();
  PointPairs pairs;
  ParseError error;
  EXPECT_FALSE(ReadPointPairs(path, PairColumns::kSourceFirst, &pairs, &error));
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.ToString(), path + ": No such file or directory");
}

TEST_F(PointPairsFileTest, ErrorNamesTheFile) {
  const std::string path = (folder_ / "calibration.txt").string();
  std::ofstream(path) << "1 2 3 4 5 6\n1 2 x 4 5 6\n";
  PointPairs pairs;
  ParseError error;
  EXPECT_FALSE(ReadPointPairs(path, PairColumns::kSourceFirst, &pairs, &error));
  EXPECT_EQ(error.ToString(),
            path + ":2: field 3 'x' is not a number: '1 2 x 4 5 6'");
}

TEST(FormatPointPairs, LayoutWithCommentAndHeader) {
  PointPairs pairs;
  pairs.source.emplace_back(0.1, -0.2, 0.3);
  pairs.target.emplace_back(1.0, 2.0, -3.0);
  EXPECT_EQ(FormatPointPairs(pairs, "synthetic\n\nseed 7"),
            "# synthetic\n"
            "#\n"
            "# seed 7\n"
            "x_cam y_cam z_cam x_robot y_robot z_robot\n"
            "0.100000000 -0.200000000 0.300000000 1.000000000 2.000000000 "
            "-3.000000000\n");
}

TEST(FormatPointPairs, NoCommentWhenEmpty) {
  EXPECT_EQ(FormatPointPairs(PointPairs(), ""),
            "x_cam y_cam z_cam x_robot y_robot z_robot\n");
}

TEST(FormatPointPairs, RoundTripWithinNineDecimals) {
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0);
  PointPairs pairs;
  for (int i = 0; i < 50; ++i) {
    Eigen::Vector3d source;
    Eigen::Vector3d target;
    for (int k = 0; k < 3; ++k) {
      source[k] = coordinate(testing::Random());
      target[k] = coordinate(testing::Random());
    }
    pairs.source.push_back(source);
    pairs.target.push_back(target);
  }
  pairs.source[0] =
      Eigen::Vector3d(1e-12, -1e-12, 0.0);  // below the last decimal
  pairs.target[0] = Eigen::Vector3d(1234.5678901234, -0.0, 1e6);

  const std::string text = FormatPointPairs(pairs, "round trip\nsecond line");
  const PointPairs read = ParseOk(text);
  ASSERT_EQ(read.size(), pairs.size());
  for (int i = 0; i < pairs.size(); ++i) {
    EXPECT_LE((read.source[i] - pairs.source[i]).cwiseAbs().maxCoeff(),
              kNineDecimalsTol)
        << i;
    EXPECT_LE((read.target[i] - pairs.target[i]).cwiseAbs().maxCoeff(),
              kNineDecimalsTol)
        << i;
    EXPECT_EQ(read.line_numbers[i], i + 4)
        << "two comment lines and the header come first";
  }
}

}  // namespace
}  // namespace calib
