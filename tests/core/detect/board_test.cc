#include "core/detect/board.h"

#include "core/detect/chessboard.h"

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace calib {
namespace {

BoardSpec Parse(const std::string& text) {
  BoardSpec spec;
  std::string error;
  EXPECT_TRUE(ParseBoardSpec(text, &spec, &error)) << text << ": " << error;
  return spec;
}

std::string ParseError(const std::string& text) {
  BoardSpec spec;
  std::string error;
  EXPECT_FALSE(ParseBoardSpec(text, &spec, &error)) << text;
  return error;
}

TEST(BoardSpec, ParsesChessboard) {
  const BoardSpec spec = Parse("chessboard:9x6:0.025");
  EXPECT_EQ(spec.kind, BoardKind::kChessboard);
  EXPECT_EQ(spec.board.cols, 9);
  EXPECT_EQ(spec.board.rows, 6);
  EXPECT_EQ(spec.board.square_m, 0.025);
  EXPECT_EQ(spec.squares_x, 0);
  EXPECT_EQ(spec.marker_m, 0.0);
  EXPECT_TRUE(spec.dictionary.empty());
  EXPECT_EQ(Parse("  chessboard:3x3:1e-2\n").board.square_m, 0.01);
}

TEST(BoardSpec, ParsesCharuco) {
  const BoardSpec spec = Parse("charuco:5x7:0.04:0.03:DICT_4X4_50");
  EXPECT_EQ(spec.kind, BoardKind::kCharuco);
  EXPECT_EQ(spec.squares_x, 5);
  EXPECT_EQ(spec.squares_y, 7);
  EXPECT_EQ(spec.board.cols, 4);
  EXPECT_EQ(spec.board.rows, 6);
  EXPECT_EQ(spec.board.square_m, 0.04);
  EXPECT_EQ(spec.marker_m, 0.03);
  EXPECT_EQ(spec.dictionary, "DICT_4X4_50");
  EXPECT_EQ(Parse("charuco:3x3:0.04:0.03:DICT_APRILTAG_36h11").dictionary,
            "DICT_APRILTAG_36h11");
}

TEST(BoardSpec, RoundTrips) {
  for (const std::string text : {"chessboard:9x6:0.025",
                                 "chessboard:3x3:1",
                                 "chessboard:11x8:0.1",
                                 "chessboard:7x5:0.0215",
                                 "charuco:5x7:0.04:0.03:DICT_4X4_50",
                                 "charuco:10x10:0.1:0.075:DICT_ARUCO_ORIGINAL",
                                 "charuco:3x3:0.333:0.2:DICT_APRILTAG_16h5"}) {
    EXPECT_EQ(BoardSpecToString(Parse(text)), text);
  }
  // Any double survives, not only short decimals.
  BoardSpec spec = Parse("chessboard:9x6:0.025");
  spec.board.square_m = 1.0 / 3.0;
  const BoardSpec back = Parse(BoardSpecToString(spec));
  EXPECT_EQ(back.board.square_m, spec.board.square_m);
}

TEST(BoardSpec, ErrorsQuoteTheBadPart) {
  EXPECT_EQ(ParseError("foo"),
            "expected chessboard:COLSxROWS:SQUARE_M or "
            "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICT, got 'foo'");
  EXPECT_EQ(ParseError(""),
            "expected chessboard:COLSxROWS:SQUARE_M or "
            "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICT, got ''");
  EXPECT_EQ(ParseError("Chessboard:9x6:0.025").substr(0, 9), "expected ");
  EXPECT_EQ(ParseError("chessboard:9x6"),
            "expected chessboard:COLSxROWS:SQUARE_M, got 1 field(s) after "
            "'chessboard'");
  EXPECT_EQ(ParseError("chessboard:9x6:0.025:1"),
            "expected chessboard:COLSxROWS:SQUARE_M, got 3 field(s) after "
            "'chessboard'");
  EXPECT_EQ(ParseError("chessboard:9*6:0.025"),
            "board size '9*6' must be COLSxROWS inner corners, e.g. 9x6");
  EXPECT_EQ(ParseError("chessboard:-9x6:0.025"),
            "board size '-9x6' must be COLSxROWS inner corners, e.g. 9x6");
  EXPECT_EQ(ParseError("chessboard:9x:0.025"),
            "board size '9x' must be COLSxROWS inner corners, e.g. 9x6");
  EXPECT_EQ(ParseError("chessboard:99999999999x6:0.025"),
            "board size '99999999999x6' must be COLSxROWS inner corners, e.g. "
            "9x6");
  EXPECT_EQ(ParseError("chessboard:2x6:0.025"),
            "board size '2x6' needs at least 3x3 inner corners (OpenCV's "
            "chessboard detectors need 3 per side)");
  EXPECT_EQ(ParseError("chessboard:9x6:-1"),
            "square size '-1' must be a positive number of metres");
  for (const std::string bad :
       {"0", "inf", "nan", "0.02m", "", "1e400", " 0.02"}) {
    EXPECT_EQ(ParseError("chessboard:9x6:" + bad),
              "square size '" + bad + "' must be a positive number of metres");
  }
  EXPECT_EQ(ParseError("charuco:5x7:0.04:0.03"),
            "expected charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICT, got "
            "3 field(s) after 'charuco'");
  EXPECT_EQ(ParseError("charuco:2x7:0.04:0.03:DICT_4X4_50"),
            "board size '2x7' needs at least 3x3 squares (2x2 inner corners)");
  EXPECT_EQ(ParseError("charuco:5x7:0.04:x:DICT_4X4_50"),
            "marker size 'x' must be a positive number of metres");
  EXPECT_EQ(ParseError("charuco:5x7:0.04:0.04:DICT_4X4_50"),
            "marker size '0.04' must be smaller than the square size '0.04'");
  const std::string unknown = ParseError("charuco:5x7:0.04:0.03:DICT_9X9_50");
  EXPECT_EQ(unknown.substr(0, 70),
            "unknown ArUco dictionary 'DICT_9X9_50' (known: DICT_4X4_50, "
            "DICT_4X4_1");
  EXPECT_NE(unknown.find("DICT_APRILTAG_36h11)"), std::string::npos);
  EXPECT_EQ(ParseError("charuco:11x11:0.04:0.03:DICT_4X4_50"),
            "a 11x11 ChArUco board needs 60 markers but DICT_4X4_50 holds "
            "only 50");
  // 10x10 needs exactly 50.
  Parse("charuco:10x10:0.04:0.03:DICT_4X4_50");
}

TEST(BoardSpec, ErrorMayBeNull) {
  BoardSpec spec;
  spec.board.cols = 42;
  EXPECT_FALSE(ParseBoardSpec("nope", &spec, nullptr));
  EXPECT_EQ(spec.board.cols, 42);  // untouched on failure
}

TEST(BoardSpec, DictionaryTables) {
  EXPECT_EQ(ArucoDictionaryId("DICT_4X4_50"), 0);
  EXPECT_EQ(ArucoDictionaryId("DICT_ARUCO_ORIGINAL"), 16);
  EXPECT_EQ(ArucoDictionaryId("DICT_APRILTAG_36h11"), 20);
  EXPECT_EQ(ArucoDictionaryId("dict_4x4_50"), -1);
  EXPECT_EQ(ArucoDictionarySize("DICT_5X5_1000"), 1000);
  EXPECT_EQ(ArucoDictionarySize("DICT_APRILTAG_16h5"), 30);
  EXPECT_EQ(ArucoDictionarySize("DICT_9X9_50"), 0);
}

TEST(BoardCornerPoints, RowMajorFromTheFirstInnerCorner) {
  const BoardSpec spec = Parse("chessboard:4x3:0.5");
  const std::vector<Eigen::Vector2d> points = BoardCornerPoints(spec.board);
  ASSERT_EQ(points.size(), 12u);
  EXPECT_EQ(points[0], Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(points[3], Eigen::Vector2d(1.5, 0.0));
  EXPECT_EQ(points[4], Eigen::Vector2d(0.0, 0.5));
  EXPECT_EQ(points[11], Eigen::Vector2d(1.5, 1.0));
  // ChArUco: id i at ((i % cols) s, (i / cols) s), cols = squares_x - 1.
  const BoardSpec charuco = Parse("charuco:5x7:0.04:0.03:DICT_4X4_50");
  const std::vector<Eigen::Vector2d> ids = BoardCornerPoints(charuco.board);
  ASSERT_EQ(ids.size(), 24u);
  EXPECT_EQ(ids[5], Eigen::Vector2d(0.04, 0.04));
  EXPECT_EQ(ids[23], Eigen::Vector2d(3 * 0.04, 5 * 0.04));
}

TEST(DetectBoard, ChessboardOnOpenCvSample) {
  const std::string path = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not installed";
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  const BoardSpec spec = Parse("chessboard:9x6:0.025");
  const BoardDetection detection =
      DetectBoard(image, spec, ChessboardOptions(), "left01.jpg");
  ASSERT_TRUE(detection.found) << detection.reason;
  EXPECT_EQ(detection.detector, "sb");
  ASSERT_EQ(detection.corners.size(), 54u);
  // The same corners as DetectChessboard's.
  ChessboardOptions options;
  options.cols = 9;
  options.rows = 6;
  const ChessboardDetection direct = DetectChessboard(image, options);
  ASSERT_TRUE(direct.found);
  for (size_t i = 0; i < 54; ++i) {
    ASSERT_TRUE(detection.corners[i].has_value());
    EXPECT_EQ(*detection.corners[i], direct.corners[i]);
  }
  EXPECT_EQ(detection.description, DescribeDetection("left01.jpg", direct));
}

TEST(DetectBoard, ChessboardNotFound) {
  const BoardSpec spec = Parse("chessboard:9x6:0.025");
  const BoardDetection detection =
      DetectBoard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)),
                  spec,
                  ChessboardOptions(),
                  "x.png");
  EXPECT_FALSE(detection.found);
  EXPECT_EQ(detection.reason, "no 9x6 chessboard found");
  EXPECT_TRUE(detection.corners.empty());
  EXPECT_TRUE(detection.detector.empty());
  EXPECT_EQ(detection.description, "x.png: skipped: no 9x6 chessboard found");
}

TEST(BoardSpec, RefusesBoardsTooLargeToHold) {
  // The fuzzer's 57 x 9222222 board would need 8 GB of corner points.
  BoardSpec spec;
  std::string error;
  EXPECT_FALSE(ParseBoardSpec("chessboard:57x9222222:0.02", &spec, &error));
  EXPECT_NE(error.find("more than 1000 corners on a side"), std::string::npos)
      << error;
  EXPECT_FALSE(
      ParseBoardSpec("charuco:1002x5:0.04:0.03:DICT_4X4_1000", &spec, &error));
  EXPECT_TRUE(ParseBoardSpec("chessboard:1000x3:0.02", &spec, &error)) << error;
}

}  // namespace
}  // namespace calib
