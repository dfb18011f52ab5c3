#include "core/geometry/planar_board.h"

#include <glog/logging.h>

#include <cmath>
#include <cstddef>

namespace calib {

bool PlanarBoard::Check(std::string* error) const {
  std::string reason;
  if (cols < 2 || rows < 2) {
    reason = "the board needs at least 2x2 inner corners, got " +
             std::to_string(cols) + "x" + std::to_string(rows);
  } else if (!(square_m > 0.0) || !std::isfinite(square_m)) {
    reason = "the square side must be a finite positive number of metres";
  }
  if (reason.empty()) return true;
  if (error != nullptr) *error = reason;
  return false;
}

std::vector<Eigen::Vector2d> BoardCornerPoints(const PlanarBoard& board) {
  CHECK_GE(board.cols, 1);
  CHECK_GE(board.rows, 1);
  std::vector<Eigen::Vector2d> points;
  points.reserve(static_cast<size_t>(board.cols) * board.rows);
  for (int id = 0; id < board.NumCorners(); ++id) {
    points.push_back(board.Point(id));
  }
  return points;
}

std::vector<Eigen::Vector3d> BoardCornerPoints3(const PlanarBoard& board) {
  CHECK_GE(board.cols, 1);
  CHECK_GE(board.rows, 1);
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<size_t>(board.cols) * board.rows);
  for (int id = 0; id < board.NumCorners(); ++id) {
    points.push_back(board.Point3(id));
  }
  return points;
}

}  // namespace calib
