#include "core/geometry/point_cloud.h"

#include "core/geometry/nearest_neighbors.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <system_error>
#include <thread>

namespace calib {
namespace {

// Flips `axis` so its largest-magnitude component is positive: eigenvectors
// have no sign of their own, and a fixed rule keeps the frame reproducible.
Eigen::Vector3d CanonicalSign(const Eigen::Vector3d& axis) {
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  return axis[largest] < 0.0 ? Eigen::Vector3d(-axis) : axis;
}

// A voxel: floor(p / size) per axis, kept as doubles. The floor of a double is
// an exact integer-valued double, so no cast to int64 can overflow, and two
// points share a voxel exactly when their floors agree; beyond 2^53 adjacent
// doubles are more than a voxel apart anyway.
struct VoxelKey {
  double x, y, z;
  bool operator==(const VoxelKey& o) const {
    return x == o.x && y == o.y && z == o.z;
  }
};

uint64_t Bits(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  return bits;
}

// The bit patterns of integer-valued doubles differ mostly in their high bits:
// multiply by odd constants, then splitmix64's finaliser spreads them.
uint64_t HashVoxel(const VoxelKey& k) {
  uint64_t h = Bits(k.x) * 0x9E3779B97F4A7C15ull ^
               Bits(k.y) * 0xC2B2AE3D27D4EB4Full ^
               Bits(k.z) * 0x165667B19E3779F9ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return h;
}

// floor(v / size), with -0 made +0 so both zeros are one voxel.
double VoxelCoordinate(double v, double voxel_size_m) {
  return std::floor(v / voxel_size_m) + 0.0;
}

// Below this ratio of the middle to the largest eigenvalue, neighbours are
// taken to lie on a line (a spread across it under 1e-5 of the spread along
// it): far above the round-off of exactly collinear points (~1e-16), far below
// any real surface patch.
constexpr double kCollinearEigenvalueRatio = 1e-10;

}  // namespace

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points) {
  PrincipalAxes result;
  if (points.empty()) return result;
  const double n = static_cast<double>(points.size());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  result.centroid = sum / n;
  // Two passes (centroid, then the scatter about it): one pass with
  // E[pp^T] - c c^T loses every digit on clouds far from the origin.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d d = p - result.centroid;
    // Fixed-size outer product: inlined, unlike rankUpdate's generic path.
    covariance.noalias() += d * d.transpose();
  }
  covariance /= n;
  // The iterative (QR) solver, not computeDirect: the closed-form cubic loses
  // the small eigenvalues' vectors on thin (near-planar, near-linear) sets.
  if (!covariance.allFinite()) return result;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return result;
  // Eigen sorts ascending; we want descending.
  const Eigen::Vector3d first = CanonicalSign(solver.eigenvectors().col(2));
  const Eigen::Vector3d second = CanonicalSign(solver.eigenvectors().col(1));
  result.axes.col(0) = first;
  result.axes.col(1) = second;
  result.axes.col(2) = first.cross(second).normalized();
  for (int i = 0; i < 3; ++i) {
    // Round-off can make a zero variance slightly negative.
    result.variances[i] = std::max(0.0, solver.eigenvalues()[2 - i]);
  }
  return result;
}

double BoundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 0.0;
  Eigen::Vector3d lo = points.front();
  Eigen::Vector3d hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m) {
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m)) return cloud;
  const bool with_normals = cloud.has_normals();
  const size_t n = cloud.points.size();

  // Open addressing with linear probing over at least 2n slots (load <= 1/2):
  // no allocation per voxel, unlike std::unordered_map (3-5x slower here).
  size_t slot_count = 16;
  while (slot_count < 2 * n) slot_count *= 2;
  const size_t mask = slot_count - 1;
  std::vector<int> slots(slot_count, -1);  // Voxel index, or -1.
  // Per voxel, in order of first occurrence: its key, the first point (offsets
  // from it keep the mean precise far from the origin), the sum of offsets,
  // the count and the normals' sum.
  std::vector<VoxelKey> keys;
  std::vector<Eigen::Vector3d> first;
  std::vector<Eigen::Vector3d> offset_sum;
  std::vector<int> count;
  std::vector<Eigen::Vector3d> normal_sum;
  std::vector<int> first_member;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) continue;  // In no voxel.
    const VoxelKey key{VoxelCoordinate(p.x(), voxel_size_m),
                       VoxelCoordinate(p.y(), voxel_size_m),
                       VoxelCoordinate(p.z(), voxel_size_m)};
    size_t slot = HashVoxel(key) & mask;
    while (slots[slot] >= 0 && !(keys[slots[slot]] == key)) {
      slot = (slot + 1) & mask;
    }
    if (slots[slot] < 0) {
      slots[slot] = static_cast<int>(keys.size());
      keys.push_back(key);
      first.push_back(p);
      offset_sum.push_back(Eigen::Vector3d::Zero());
      count.push_back(0);
      first_member.push_back(static_cast<int>(i));
      if (with_normals) normal_sum.push_back(Eigen::Vector3d::Zero());
    }
    const int v = slots[slot];
    offset_sum[v] += p - first[v];
    ++count[v];
    if (with_normals) normal_sum[v] += cloud.normals[i];
  }

  PointCloud out;
  out.path = cloud.path;
  const size_t voxels = first.size();
  out.points.reserve(voxels);
  if (with_normals) out.normals.reserve(voxels);
  for (size_t v = 0; v < voxels; ++v) {
    out.points.push_back(first[v] + offset_sum[v] / count[v]);
    if (!with_normals) continue;
    const double norm = normal_sum[v].norm();
    // Normals that (nearly) cancel have no direction of their own.
    if (norm > 1e-9 * count[v] && std::isfinite(norm)) {
      out.normals.push_back(normal_sum[v] / norm);
    } else {
      out.normals.push_back(cloud.normals[first_member[v]]);
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> EstimateNormals(
    const std::vector<Eigen::Vector3d>& points,
    const KdTree3& tree,
    int k,
    int num_threads) {
  const size_t n = points.size();
  std::vector<Eigen::Vector3d> normals(n, Eigen::Vector3d::Zero());
  if (n == 0 || tree.size() < 3) return normals;
  k = std::clamp(k, 3, tree.size());

  // The orientation reference, over the finite points only.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  size_t finite = 0;
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    centroid += p;
    ++finite;
  }
  if (finite > 0) centroid /= static_cast<double>(finite);

  const std::vector<Eigen::Vector3d>& tree_points = tree.points();
  const auto run = [&](size_t begin, size_t end) {
    // Per-thread buffers: KNearest only resizes them.
    std::vector<int> indices;
    std::vector<double> squared_distances;
    indices.reserve(k);
    squared_distances.reserve(k);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d& p = points[i];
      tree.KNearest(p, k, &indices, &squared_distances);
      if (indices.size() < 3) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int j : indices) mean += tree_points[j];
      mean /= static_cast<double>(indices.size());
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      for (int j : indices) {
        const Eigen::Vector3d d = tree_points[j] - mean;
        scatter.noalias() += d * d.transpose();
      }
      // The iterative solver: computeDirect's closed-form cubic loses the
      // smallest eigenvalue's vector on thin (planar) neighbourhoods, the very
      // ones whose normal matters.
      solver.compute(scatter);
      if (solver.info() != Eigen::Success) continue;
      const Eigen::Vector3d& lambda = solver.eigenvalues();
      if (!(lambda[2] > 0.0) ||
          lambda[1] <= kCollinearEigenvalueRatio * lambda[2]) {
        continue;  // Coincident or collinear neighbours: no plane.
      }
      Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
      const double side = normal.dot(p - centroid);
      if (side < 0.0 || (side == 0.0 && normal != CanonicalSign(normal))) {
        normal = -normal;
      }
      normals[i] = normal;
    }
  };
  // A query (k-NN search and a 3x3 eigen-solve) costs a few microseconds.
  constexpr size_t kMinPointsPerThread = 512;
  ParallelChunks(n, num_threads, kMinPointsPerThread, run);
  return normals;
}

}  // namespace calib
