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
// origin of the frame; a point's cube is floor(p / voxel_size_m) per axis):
// the mean of its points; normals (when the cloud has them) are summed and
// renormalised (a sum shorter than 1e-9 x the count, i.e. normals that cancel,
// keeps the first point's normal, so zero "no normal" markers stay zero). The
// output order is the order in which the voxels are first met in the input, so
// the result is deterministic. Cube indices are kept as doubles, never cast to
// integers, so huge coordinates cannot overflow (where p / voxel_size_m itself
// overflows to +-inf, all such points on that axis share the cube at
// infinity). Points with a non-finite coordinate are dropped (with their
// normals). voxel_size_m <= 0 or not finite: the cloud unchanged. `path` is
// kept.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m);

// Unit normals by PCA of each point's `k` nearest neighbours in `tree` (the
// point itself included when it is in the tree): the eigenvector of the
// smallest eigenvalue of their covariance. Sign: pointing away from the
// centroid of all `points` (n . (p - centroid) >= 0), so the result does not
// depend on the neighbour order (exactly 0: the largest-magnitude component
// positive). Mind that on a plane through the centroid this sign follows the
// noise, point by point: compare normals by |n1 . n2| (point-to-plane
// residuals do not care). Fewer than 3 neighbours (a tree of < 3 points, a
// non-finite point), coincident neighbours, or neighbours on a line (middle
// eigenvalue <= 1e-10 x the largest): the normal is (0, 0, 0) (callers skip
// such points). Uses Eigen's iterative eigen-solver, accurate on thin
// neighbourhoods. Runs over `num_threads` threads (<= 0:
// std::thread::hardware_concurrency(); contiguous chunks of at least 512
// points); the result does not depend on the thread count. k is clamped to [3,
// tree size]. The centroid is that of the finite `points`.
std::vector<Eigen::Vector3d> EstimateNormals(
    const std::vector<Eigen::Vector3d>& points,
    const KdTree3& tree,
    int k,
    int num_threads);

}  // namespace calib
