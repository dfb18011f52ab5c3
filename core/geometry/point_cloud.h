#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace calib {

class KdTree3;

// A point cloud: positions in metres, optional unit normals (one per point).
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  // Empty, or one unit normal per point (read from the file, or estimated).
  std::vector<Eigen::Vector3d> normals;
  // The file the cloud was read from ("" when made in memory), for messages.
  std::string path;

  int size() const { return static_cast<int>(points.size()); }
  bool has_normals() const {
    return !normals.empty() && normals.size() == points.size();
  }
};

// Centroid and principal axes of a point set (PCA of the covariance).
struct PrincipalAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // Columns: unit axes, largest variance first; a right-handed frame (det +1).
  // Sign rule (eigenvectors have none): the first two columns have their
  // largest-magnitude component positive; the third is their cross product.
  // Axes of equal variances are any orthonormal basis of their span.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  // Variances along the axes (m^2), descending: eigenvalues of the covariance
  // normalised by N (not N - 1), clamped to >= 0.
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();
};

// PCA of `points` (all of them, equal weights; two passes, so clouds far from
// the origin keep their precision). Empty input: the defaults. Non-finite
// coordinates: the default axes and variances, a non-finite centroid.
PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points);

// The diagonal of the axis-aligned bounding box (m); 0 for fewer than 2 points.
double BoundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points);

// One point per occupied cube of side `voxel_size_m` (cubes aligned with the
// origin of the frame): the mean of its points; normals (when the cloud has
// them) are summed and renormalised (a zero sum keeps the first point's
// normal). The output order is the order in which the voxels are first met in
// the input, so the result is deterministic. voxel_size_m <= 0 or not finite:
// the cloud unchanged. `path` is kept.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m);

// Unit normals by PCA of each point's `k` nearest neighbours in `tree` (the
// point itself included when it is in the tree): the eigenvector of the
// smallest eigenvalue of their covariance. Sign: pointing away from the
// centroid of all `points` (n . (p - centroid) >= 0), so the result does not
// depend on the neighbour order. Fewer than 3 neighbours, or neighbours on a
// line: the normal is (0, 0, 0) (callers skip such points). Runs over
// `num_threads` threads (<= 0: std::thread::hardware_concurrency()); the result
// does not depend on the thread count. k is clamped to [3, tree size].
std::vector<Eigen::Vector3d> EstimateNormals(
    const std::vector<Eigen::Vector3d>& points,
    const KdTree3& tree,
    int k,
    int num_threads);

}  // namespace calib
