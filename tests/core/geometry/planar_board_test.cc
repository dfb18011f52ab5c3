// Tests of core/geometry/planar_board.h: the corner order and board frame on a
// known board, and the refusals of Check.
#include "core/geometry/planar_board.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace calib {
namespace {

// A 4x3 board of 0.5 m squares: exact in binary, so the points compare exactly.
constexpr PlanarBoard kBoard{4, 3, 0.5};

TEST(PlanarBoard, CornersAreRowMajorFromTheFirstInnerCorner) {
  EXPECT_EQ(kBoard.NumCorners(), 12);
  EXPECT_EQ(kBoard.Point(0), Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(kBoard.Point(1), Eigen::Vector2d(0.5, 0.0));
  EXPECT_EQ(kBoard.Point(3), Eigen::Vector2d(1.5, 0.0));
  // Id 6: row 1, column 2.
  EXPECT_EQ(kBoard.Point(6), Eigen::Vector2d(1.0, 0.5));
  EXPECT_EQ(kBoard.Point(11), Eigen::Vector2d(1.5, 1.0));
  EXPECT_EQ(kBoard.Point3(6), Eigen::Vector3d(1.0, 0.5, 0.0));
  EXPECT_EQ(kBoard.Point3(11), Eigen::Vector3d(1.5, 1.0, 0.0));
}

TEST(PlanarBoard, AllCornersInIdOrder) {
  const std::vector<Eigen::Vector2d> points = BoardCornerPoints(kBoard);
  const std::vector<Eigen::Vector3d> points3 = BoardCornerPoints3(kBoard);
  ASSERT_EQ(points.size(), 12u);
  ASSERT_EQ(points3.size(), 12u);
  for (int id = 0; id < 12; ++id) {
    EXPECT_EQ(points[id], kBoard.Point(id)) << id;
    EXPECT_EQ(points3[id], kBoard.Point3(id)) << id;
    EXPECT_EQ(points3[id].head<2>(), points[id]) << id;
  }
}

TEST(PlanarBoard, CheckAcceptsAValidBoard) {
  std::string error = "untouched";
  EXPECT_TRUE(kBoard.Check(&error));
  EXPECT_EQ(error, "untouched");
  EXPECT_TRUE((PlanarBoard{2, 2, 1e-3}.Check(nullptr)));
}

TEST(PlanarBoard, CheckRefusesTooFewCornersAndBadSquares) {
  const double kInf = std::numeric_limits<double>::infinity();
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    PlanarBoard board;
    std::string error;
  };
  const std::vector<Case> cases = {
      {{1, 6, 0.025}, "the board needs at least 2x2 inner corners, got 1x6"},
      {{9, 1, 0.025}, "the board needs at least 2x2 inner corners, got 9x1"},
      {{0, 0, 0.025}, "the board needs at least 2x2 inner corners, got 0x0"},
      {{9, 6, 0.0},
       "the square side must be a finite positive number of metres"},
      {{9, 6, -1.0},
       "the square side must be a finite positive number of metres"},
      {{9, 6, kInf},
       "the square side must be a finite positive number of metres"},
      {{9, 6, kNaN},
       "the square side must be a finite positive number of metres"},
      {PlanarBoard(), "the board needs at least 2x2 inner corners, got 0x0"},
  };
  for (const Case& c : cases) {
    std::string error;
    EXPECT_FALSE(c.board.Check(&error)) << c.error;
    EXPECT_EQ(error, c.error);
    EXPECT_FALSE(c.board.Check(nullptr)) << c.error;
  }
}

}  // namespace
}  // namespace calib
