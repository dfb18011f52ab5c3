#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace calib {

// A planar calibration board of cols x rows inner corners, square_m apart: the
// one board geometry of every problem. Detection (core/detect/board.h,
// BoardSpec) and rendering (core/synthetic/board_images.h, BoardImageOptions)
// keep their extras beside it.
//
// Corner order and board frame: the cols * rows inner corners are row-major,
// corner (r, c) (board row r, column c) has id r * cols + c and lies at
// (c * square_m, r * square_m, 0), so corner id i is at
// ((i % cols) * square_m, (i / cols) * square_m, 0) and the first inner corner
// is the origin; the board is the plane z = 0. For ChArUco the ids are
// OpenCV's; its CharucoBoard::chessboardCorners are the same points shifted by
// one square, (+square_m, +square_m), because OpenCV puts the origin at the
// board's outer corner. The shift is a constant change of the board frame,
// invisible to intrinsics, but it matters when comparing poses with OpenCV's.
struct PlanarBoard {
  // Inner corners per row (cols) and per column (rows): OpenCV's patternSize
  // (the OpenCV samples left*.jpg are 9x6).
  int cols = 0;
  int rows = 0;
  // Side of one square (m).
  double square_m = 0.0;

  int NumCorners() const { return cols * rows; }

  // Corner `id` in the board frame (m); no check of id.
  Eigen::Vector2d Point(int id) const {
    return Eigen::Vector2d((id % cols) * square_m, (id / cols) * square_m);
  }
  Eigen::Vector3d Point3(int id) const {
    return Eigen::Vector3d((id % cols) * square_m, (id / cols) * square_m, 0.0);
  }

  // Whether the board is usable: cols and rows >= 2, square_m finite and > 0.
  // If not, false with one line in *error (when not null) that says what is
  // wrong, without a flag or field prefix ("square side -1 m must be a finite
  // positive number"); the caller adds its own.
  bool Check(std::string* error) const;
};

// Every corner of `board` in id order (the Point / Point3 of ids 0 ..
// NumCorners() - 1). CHECKs cols and rows >= 1.
std::vector<Eigen::Vector2d> BoardCornerPoints(const PlanarBoard& board);
std::vector<Eigen::Vector3d> BoardCornerPoints3(const PlanarBoard& board);

}  // namespace calib
