#include "core/io/corners_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;

BoardDetections ParseOk(std::string_view content, int cols, int rows) {
  BoardDetections detections;
  ParseError error;
  EXPECT_TRUE(
      ParseCorners(content, "corners.vnl", cols, rows, &detections, &error))
      << error.ToString();
  return detections;
}

ParseError ParseFails(std::string_view content, int cols, int rows) {
  BoardDetections detections;
  detections.images.resize(7);
  ParseError error;
  EXPECT_FALSE(
      ParseCorners(content, "corners.vnl", cols, rows, &detections, &error))
      << content;
  EXPECT_EQ(detections.images.size(), 7u);
  return error;
}

std::string FormatOk(const BoardDetections& detections, int cols, int rows) {
  std::string text, error;
  EXPECT_TRUE(FormatCorners(detections, cols, rows, &text, &error)) << error;
  return text;
}

// A 3x2 board: one full image with levels, one without a detection, one with
// a missing corner.
constexpr char kThreeImages[] =
    "# filename x y level\n"
    "a.jpg 10 20 0\n"
    "a.jpg 11.5 20 1\n"
    "a.jpg 13 20.25 2\n"
    "a.jpg 10 22 0\n"
    "a.jpg 11.5 22 0\n"
    "a.jpg 13 22 3\n"
    "b.jpg - -\n"
    "c.jpg 1 2 0\n"
    "c.jpg - - -\n"
    "c.jpg 3 4 -\n"
    "c.jpg 5 6 -2\n"
    "c.jpg 7 8\n"
    "c.jpg 9 10 0\n";

TEST(ParseCorners, MrginghamOutput) {
  const BoardDetections detections = ParseOk(kThreeImages, 3, 2);
  ASSERT_EQ(detections.images.size(), 3u);

  const ImageCorners& a = detections.images[0];
  EXPECT_EQ(a.filename, "a.jpg");
  EXPECT_EQ(a.line_number, 2);
  ASSERT_EQ(a.corners.size(), 6u);
  EXPECT_EQ(*a.corners[2], Eigen::Vector2d(13, 20.25));
  EXPECT_EQ(a.weights, (std::vector<double>{1, 0.5, 0.25, 1, 1, 0.125}));

  const ImageCorners& b = detections.images[1];
  EXPECT_EQ(b.filename, "b.jpg");
  EXPECT_EQ(b.line_number, 8);
  EXPECT_TRUE(b.corners.empty());
  EXPECT_TRUE(b.weights.empty());

  // mrcal: '- -' is a missing corner; a '-' or negative level marks the corner
  // as ignored (read as missing); no level is weight 1.
  const ImageCorners& c = detections.images[2];
  ASSERT_EQ(c.corners.size(), 6u);
  EXPECT_EQ(*c.corners[0], Eigen::Vector2d(1, 2));
  EXPECT_FALSE(c.corners[1].has_value());
  EXPECT_FALSE(c.corners[2].has_value());
  EXPECT_FALSE(c.corners[3].has_value());
  EXPECT_EQ(*c.corners[4], Eigen::Vector2d(7, 8));
  EXPECT_EQ(c.weights, (std::vector<double>{1, 0, 0, 0, 1, 1}));
}

TEST(ParseCorners, CommentsBlankLinesCrlfTabsAndNoLegend) {
  const BoardDetections detections = ParseOk(
      "\xEF\xBB\xBF## made by hand\r\n"
      "# filename x y\r\n"
      "\r\n"
      "  # a comment\r\n"
      "x.png\t1\t2   # trailing comment\r\n"
      "x.png 3 4\r\n",
      2,
      1);
  ASSERT_EQ(detections.images.size(), 1u);
  EXPECT_EQ(*detections.images[0].corners[1], Eigen::Vector2d(3, 4));
  EXPECT_EQ(ParseOk("x.png 1 2 0\nx.png 3 4 0\n", 2, 1).images.size(), 1u);
  EXPECT_TRUE(ParseOk("", 9, 6).images.empty());
  EXPECT_TRUE(ParseOk("# filename x y level\n", 9, 6).images.empty());
}

TEST(ParseCorners, NegativeCoordinateIsMissingAsInMrcal) {
  const BoardDetections detections =
      ParseOk("x.png -0.5 2 0\nx.png 3 4 0\n", 2, 1);
  EXPECT_FALSE(detections.images[0].corners[0].has_value());
  EXPECT_EQ(detections.images[0].weights[0], 0.0);
}

// mrcal skips an image with one line: a single line without a usable corner
// is "no detection" whatever the board size.
TEST(ParseCorners, OneLineWithoutACornerIsNoDetection) {
  for (const char* line : {"a.jpg - -\n",
                           "a.jpg - - 0\n",
                           "a.jpg 1 2 -\n",
                           "a.jpg -1 2 0\n",
                           "a.jpg 1 2 -3\n"}) {
    SCOPED_TRACE(line);
    for (const int cols : {1, 3}) {
      const BoardDetections detections = ParseOk(line, cols, 1);
      ASSERT_EQ(detections.images.size(), 1u);
      EXPECT_TRUE(detections.images[0].corners.empty());
      EXPECT_TRUE(detections.images[0].weights.empty());
    }
  }
}

TEST(ParseCorners, WrongCornerCount) {
  ParseError error = ParseFails(
      "# filename x y level\n"
      "a.jpg 1 2 0\n"
      "a.jpg 1 2 0\n"
      "b.jpg 1 2 0\n",
      3,
      1);
  EXPECT_EQ(error.line, 2);
  EXPECT_EQ(error.ToString(),
            "corners.vnl:2: image 'a.jpg' has 2 corner lines (lines 2-3); a "
            "3x1 board needs 3: 'a.jpg 1 2 0'");
  // The last image is checked too, and a single line with a corner is not a
  // "no detection" line.
  error =
      ParseFails("a.jpg 1 2 0\na.jpg 1 2 0\na.jpg 1 2 0\nb.jpg 1 2 0\n", 3, 1);
  EXPECT_EQ(error.line, 4);
  EXPECT_THAT(error.message, HasSubstr("image 'b.jpg' has 1 corner lines"));
  error =
      ParseFails("a.jpg 1 2 0\na.jpg 1 2 0\na.jpg 1 2 0\na.jpg 1 2 0\n", 3, 1);
  EXPECT_THAT(error.message, HasSubstr("has 4 corner lines (lines 1-4)"));
  // Two lines of '- -' are two missing corners, not "no detection".
  error = ParseFails("a.jpg - -\na.jpg - -\n", 3, 1);
  EXPECT_THAT(error.message, HasSubstr("has 2 corner lines"));
}

TEST(ParseCorners, ImageLinesMustBeContiguous) {
  const ParseError error = ParseFails(
      "a.jpg 1 2 0\n"
      "a.jpg 1 2 0\n"
      "b.jpg - -\n"
      "a.jpg 1 2 0\n",
      3,
      1);
  // The count of the first block is checked first.
  EXPECT_EQ(error.line, 1);
  const ParseError second = ParseFails(
      "a.jpg 1 2 0\n"
      "b.jpg - -\n"
      "a.jpg 1 2 0\n",
      1,
      1);
  EXPECT_EQ(second.line, 3);
  EXPECT_EQ(second.message,
            "the lines of image 'a.jpg' are not contiguous (its first block "
            "starts at line 1)");
}

TEST(ParseCorners, BadFields) {
  EXPECT_EQ(ParseFails("a.jpg 1\n", 1, 1).message,
            "wrong number of fields: expected 'filename x y [level]', found 2");
  EXPECT_EQ(ParseFails("a.jpg 1 2 0 5\n", 1, 1).line, 1);
  EXPECT_EQ(ParseFails("# filename x y\na.jpg 1 2 0\n", 1, 1).message,
            "wrong number of fields: expected 'filename x y', found 4");
  EXPECT_EQ(ParseFails("a.jpg 1 abc 0\n", 1, 1).message,
            "y 'abc' is not a finite number");
  EXPECT_EQ(ParseFails("a.jpg nan 2 0\n", 1, 1).message,
            "x 'nan' is not a finite number");
  EXPECT_EQ(ParseFails("a.jpg 1e999 2 0\n", 1, 1).message,
            "x '1e999' is not a finite number");
  EXPECT_EQ(ParseFails("a.jpg - 2 0\n", 1, 1).message,
            "x and y must both be numbers or both '-'");
  EXPECT_EQ(ParseFails("a.jpg 1 2 1.5\n", 1, 1).message,
            "level '1.5' is not an integer or '-'");
  EXPECT_EQ(ParseFails("a.jpg 1 2 53\n", 1, 1).message, "level 53 is above 52");
  EXPECT_EQ(ParseFails("a.jpg 1 2 99999999999999\n", 1, 1).message,
            "level 99999999999999 is above 52");
  const ParseError error = ParseFails("\n\na.jpg 1 x 0\n", 1, 1);
  EXPECT_EQ(error.ToString(),
            "corners.vnl:3: y 'x' is not a finite number: 'a.jpg 1 x 0'");
}

TEST(ParseCorners, BadLegend) {
  EXPECT_EQ(ParseFails("# filename x y weight\na.jpg 1 2 0.5\n", 1, 1).message,
            "the vnlog legend must be '# filename x y level' or '# filename x "
            "y'");
  EXPECT_EQ(ParseFails("# made by hand\na.jpg 1 2 0\n", 1, 1).line, 1);
}

TEST(FormatCorners, RoundTripIsExact) {
  BoardDetections detections = ParseOk(kThreeImages, 3, 2);
  detections.images[0].corners[1] = Eigen::Vector2d(1.0 / 3.0, 1e-300);
  detections.images[0].weights[4] = std::ldexp(1.0, -52);
  const std::string text = FormatOk(detections, 3, 2);
  const BoardDetections again = ParseOk(text, 3, 2);
  ASSERT_EQ(again.images.size(), detections.images.size());
  for (size_t i = 0; i < again.images.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(again.images[i].filename, detections.images[i].filename);
    EXPECT_EQ(again.images[i].corners, detections.images[i].corners);
    EXPECT_EQ(again.images[i].weights, detections.images[i].weights);
  }
  EXPECT_EQ(FormatOk(again, 3, 2), text);
}

TEST(FormatCorners, Layout) {
  BoardDetections detections;
  ImageCorners image;
  image.filename = "left01.jpg";
  image.corners = {Eigen::Vector2d(244.5, 94.25), std::nullopt};
  image.weights = {0.5, 0.0};
  detections.images.push_back(image);
  ImageCorners none;
  none.filename = "left02.jpg";
  detections.images.push_back(none);
  EXPECT_EQ(FormatOk(detections, 2, 1),
            "# filename x y level\n"
            "left01.jpg 244.5 94.25 1\n"
            "left01.jpg - - -\n"
            "left02.jpg - -\n");
  EXPECT_EQ(FormatOk(BoardDetections(), 9, 6), "# filename x y level\n");
}

TEST(FormatCorners, RefusesWhatCannotBeReadBack) {
  std::string text = "untouched", error;
  BoardDetections detections;
  detections.images.resize(1);
  detections.images[0].filename = "with space.jpg";
  EXPECT_FALSE(FormatCorners(detections, 1, 1, &text, &error));
  EXPECT_THAT(error, HasSubstr("image 0 'with space.jpg'"));
  detections.images[0].filename = "";
  EXPECT_FALSE(FormatCorners(detections, 1, 1, &text, &error));
  detections.images[0].filename = "#a";
  EXPECT_FALSE(FormatCorners(detections, 1, 1, &text, &error));

  detections.images[0].filename = "a.jpg";
  detections.images.push_back(detections.images[0]);
  EXPECT_FALSE(FormatCorners(detections, 1, 1, &text, &error));
  EXPECT_THAT(error, HasSubstr("image 1 'a.jpg': the filename appears twice"));

  detections.images.resize(1);
  detections.images[0].corners = {Eigen::Vector2d(1, 2)};
  EXPECT_FALSE(FormatCorners(detections, 1, 1, &text, &error));
  EXPECT_THAT(error, HasSubstr("has 1 corners and 0 weights"));
  detections.images[0].weights = {1.0};
  detections.images[0].corners = {Eigen::Vector2d(-1, 2)};
  EXPECT_FALSE(FormatCorners(detections, 1, 1, &text, &error));
  EXPECT_THAT(error, HasSubstr("corner 0 is not finite or negative"));
  EXPECT_EQ(text, "untouched");
}

}  // namespace
}  // namespace calib
