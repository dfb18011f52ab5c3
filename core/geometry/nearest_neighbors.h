#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <system_error>
#include <thread>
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

// Runs fn(begin, end) over contiguous chunks of [0, n) on up to `num_threads`
// threads (ResolveThreadCount; the calling thread takes the last chunk), each
// chunk at least `min_per_thread` long (threads cost tens of microseconds to
// start). When no thread can be started, the chunk runs in the calling thread.
// fn must write only its own chunk's outputs, so the split cannot change the
// result.
template <typename Fn>
void ParallelChunks(size_t n, int num_threads, size_t min_per_thread, Fn fn) {
  const size_t chunks = std::max<size_t>(
      1,
      std::min<size_t>(ResolveThreadCount(num_threads),
                       n / std::max<size_t>(1, min_per_thread)));
  std::vector<std::thread> workers;
  workers.reserve(chunks - 1);
  for (size_t c = 0; c + 1 < chunks; ++c) {
    const size_t begin = n * c / chunks;
    const size_t end = n * (c + 1) / chunks;
    try {
      workers.emplace_back(fn, begin, end);
    } catch (const std::system_error&) {
      fn(begin, end);  // No thread available: do the chunk here.
    }
  }
  fn(n * (chunks - 1) / chunks, n);
  for (std::thread& worker : workers) worker.join();
}

}  // namespace calib
