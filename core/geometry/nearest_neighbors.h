#pragma once

#include <Eigen/Core>

#include <memory>
#include <utility>
#include <vector>

namespace calib {

// A k-d tree over 3-D points for exact nearest-neighbour queries (nanoflann's
// KDTreeSingleIndexAdaptor with the L2 metric; nanoflann is included only in
// nearest_neighbors.cc). The points are copied into the tree. Queries are
// const and thread-safe. Distances are squared Euclidean distances (m^2),
// computed as dx*dx + dy*dy + dz*dz. Results are exact: "ties" are equal
// computed distances, and they always go to the lower index (nanoflann alone
// leaves them to its traversal order; our result sets fix that). Points with
// a non-finite coordinate are kept in points() but never returned; a query
// with a non-finite coordinate finds nothing. A moved-from tree is empty.
class KdTree3 {
 public:
  // Builds the tree (O(N log N)); `leaf_size` is nanoflann's leaf_max_size.
  explicit KdTree3(std::vector<Eigen::Vector3d> points, int leaf_size = 10);
  ~KdTree3();
  KdTree3(KdTree3&&) noexcept;
  KdTree3& operator=(KdTree3&&) noexcept;
  KdTree3(const KdTree3&) = delete;
  KdTree3& operator=(const KdTree3&) = delete;

  int size() const;
  const std::vector<Eigen::Vector3d>& points() const;

  // The nearest point: (index, squared distance); (-1, +inf) when the tree is
  // empty. Ties go to the lower index.
  std::pair<int, double> Nearest(const Eigen::Vector3d& query) const;

  // The k nearest points (fewer when the tree has fewer), nearest first, ties
  // by lower index. k <= 0 or a non-finite query: both outputs cleared. The
  // outputs are resized, never shrunk in capacity: callers reusing them in a
  // loop allocate only once.
  void KNearest(const Eigen::Vector3d& query,
                int k,
                std::vector<int>* indices,
                std::vector<double>* squared_distances) const;

  // The nearest point of every query, split over `num_threads` threads (<= 0:
  // std::thread::hardware_concurrency(); 1: in the calling thread; each thread
  // gets a contiguous chunk of at least 2048 queries, so small inputs use
  // fewer threads). The result is the same whatever the thread count. Outputs
  // are resized to queries.size(); an empty tree gives -1 / +inf everywhere.
  void NearestAll(const std::vector<Eigen::Vector3d>& queries,
                  int num_threads,
                  std::vector<int>* indices,
                  std::vector<double>* squared_distances) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The number of threads a `num_threads` argument means (<= 0: the hardware
// concurrency, at least 1).
int ResolveThreadCount(int num_threads);

}  // namespace calib
