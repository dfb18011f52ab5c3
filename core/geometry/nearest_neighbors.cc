#include "core/geometry/nearest_neighbors.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <system_error>
#include <thread>

namespace calib {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// nanoflann's pruning bound (the distance from the query to a cell) is
// accumulated incrementally and can exceed the exact value by a few ulps, and
// its leaves only take points strictly nearer than the current worst. Both
// would let the traversal order decide between points at equal (or
// round-off-equal) distances. The result sets below therefore report a worst
// distance widened by a relative slack far above that round-off (a tree is at
// most ~64 levels deep) and keep the exact (distance, index) order themselves.
// The widening only visits a few more cells; it never changes the answer.
constexpr double kRelativeSlack = 1e-12;

double Widen(double squared_distance) {
  // The absolute term lets points at distance 0 (duplicates) through.
  return squared_distance + (squared_distance * kRelativeSlack +
                             std::numeric_limits<double>::min());
}

bool Precedes(double dist_a, int index_a, double dist_b, int index_b) {
  return dist_a < dist_b || (dist_a == dist_b && index_a < index_b);
}

// The single nearest point, ties to the lower index (nanoflann's ResultSet
// interface). On the stack, so NearestAll allocates nothing per query.
class NearestResultSet {
 public:
  using DistanceType = double;

  size_t size() const { return index_ < 0 ? 0 : 1; }
  bool full() const { return index_ >= 0; }
  bool addPoint(double dist, uint32_t index) {
    const int i = static_cast<int>(index);
    if (index_ < 0 || Precedes(dist, i, dist_, index_)) {
      dist_ = dist;
      index_ = i;
      bound_ = Widen(dist);
    }
    return true;  // Keep searching.
  }
  double worstDist() const { return bound_; }

  int index() const { return index_; }
  double dist() const { return index_ < 0 ? kInfinity : dist_; }

 private:
  int index_ = -1;
  double dist_ = kInfinity;
  double bound_ = kInfinity;
};

// The k nearest points sorted by (distance, index), written into caller-owned
// arrays of `capacity` entries.
class KNearestResultSet {
 public:
  using DistanceType = double;

  KNearestResultSet(size_t capacity, int* indices, double* dists)
      : capacity_(capacity), indices_(indices), dists_(dists) {}

  size_t size() const { return count_; }
  bool full() const { return count_ == capacity_; }
  bool addPoint(double dist, uint32_t index) {
    const int id = static_cast<int>(index);
    if (full() && !Precedes(dist, id, dists_[count_ - 1], indices_[count_ - 1]))
      return true;
    size_t i = full() ? count_ - 1 : count_++;
    // Insertion: k is small (ICP and normals use k <= ~50).
    while (i > 0 && Precedes(dist, id, dists_[i - 1], indices_[i - 1])) {
      dists_[i] = dists_[i - 1];
      indices_[i] = indices_[i - 1];
      --i;
    }
    dists_[i] = dist;
    indices_[i] = id;
    if (full()) bound_ = Widen(dists_[capacity_ - 1]);
    return true;
  }
  double worstDist() const { return bound_; }

 private:
  size_t capacity_;
  int* indices_;
  double* dists_;
  size_t count_ = 0;
  double bound_ = kInfinity;
};

// nanoflann's dataset interface over the finite points.
struct CloudAdaptor {
  const std::vector<Eigen::Vector3d>* points = nullptr;

  size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(uint32_t index, size_t dim) const {
    return (*points)[index][static_cast<Eigen::Index>(dim)];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox& /*bbox*/) const {
    return false;  // Let nanoflann compute it.
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, CloudAdaptor, double, uint32_t>,
    CloudAdaptor,
    3,
    uint32_t>;

const std::vector<Eigen::Vector3d>& EmptyPoints() {
  static const std::vector<Eigen::Vector3d> empty;
  return empty;
}

}  // namespace

struct KdTree3::Impl {
  // The points as given (what points() returns and indices refer to).
  std::vector<Eigen::Vector3d> points;
  // A non-finite coordinate would make nanoflann's cells NaN (and its
  // recursion unbounded), so such points stay out of the tree: `finite` holds
  // the others in input order and `input_index` maps back. Both are empty when
  // every point is finite (the common case: the tree then reads `points`).
  std::vector<Eigen::Vector3d> finite;
  std::vector<int> input_index;
  CloudAdaptor adaptor;
  std::unique_ptr<Tree> tree;

  int tree_size() const {
    return static_cast<int>(adaptor.kdtree_get_point_count());
  }
  // The mapping is increasing, so ties to the lower index survive it.
  int ToInput(int tree_index) const {
    return input_index.empty() ? tree_index : input_index[tree_index];
  }
};

KdTree3::KdTree3(std::vector<Eigen::Vector3d> points, int leaf_size)
    : impl_(std::make_unique<Impl>()) {
  impl_->points = std::move(points);
  const std::vector<Eigen::Vector3d>& all = impl_->points;
  const bool all_finite =
      std::all_of(all.begin(), all.end(), [](const Eigen::Vector3d& p) {
        return p.allFinite();
      });
  if (all_finite) {
    impl_->adaptor.points = &impl_->points;
  } else {
    for (int i = 0; i < static_cast<int>(all.size()); ++i) {
      if (!all[i].allFinite()) continue;
      impl_->finite.push_back(all[i]);
      impl_->input_index.push_back(i);
    }
    impl_->adaptor.points = &impl_->finite;
  }
  // The Impl never moves (it is behind unique_ptr), so the adaptor's pointer
  // and the tree's reference to the adaptor stay valid across moves of
  // KdTree3.
  impl_->tree =
      std::make_unique<Tree>(3,
                             impl_->adaptor,
                             nanoflann::KDTreeSingleIndexAdaptorParams(
                                 static_cast<size_t>(std::max(1, leaf_size))));
}

KdTree3::~KdTree3() = default;
KdTree3::KdTree3(KdTree3&&) noexcept = default;
KdTree3& KdTree3::operator=(KdTree3&&) noexcept = default;

int KdTree3::size() const {
  return impl_ ? static_cast<int>(impl_->points.size()) : 0;
}

const std::vector<Eigen::Vector3d>& KdTree3::points() const {
  return impl_ ? impl_->points : EmptyPoints();
}

std::pair<int, double> KdTree3::Nearest(const Eigen::Vector3d& query) const {
  if (!impl_ || impl_->tree_size() == 0 || !query.allFinite()) {
    return {-1, kInfinity};
  }
  NearestResultSet result;
  impl_->tree->findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (result.index() < 0) return {-1, kInfinity};
  return {impl_->ToInput(result.index()), result.dist()};
}

void KdTree3::KNearest(const Eigen::Vector3d& query,
                       int k,
                       std::vector<int>* indices,
                       std::vector<double>* squared_distances) const {
  if (indices == nullptr || squared_distances == nullptr) return;
  const int capacity = impl_ ? std::min(k, impl_->tree_size()) : 0;
  if (capacity <= 0 || !query.allFinite()) {
    indices->clear();
    squared_distances->clear();
    return;
  }
  // resize() keeps the capacity, so a caller reusing its vectors allocates
  // only on the first query.
  indices->resize(capacity);
  squared_distances->resize(capacity);
  KNearestResultSet result(static_cast<size_t>(capacity),
                           indices->data(),
                           squared_distances->data());
  impl_->tree->findNeighbors(result, query.data(), nanoflann::SearchParams());
  // The tree holds at least `capacity` points, so the set is full.
  indices->resize(result.size());
  squared_distances->resize(result.size());
  if (!impl_->input_index.empty()) {
    for (int& index : *indices) index = impl_->input_index[index];
  }
}

void KdTree3::NearestAll(const std::vector<Eigen::Vector3d>& queries,
                         int num_threads,
                         std::vector<int>* indices,
                         std::vector<double>* squared_distances) const {
  if (indices == nullptr || squared_distances == nullptr) return;
  const size_t n = queries.size();
  indices->assign(n, -1);
  squared_distances->assign(n, kInfinity);
  if (n == 0 || !impl_ || impl_->tree_size() == 0) return;

  int* out_index = indices->data();
  double* out_dist = squared_distances->data();
  const Impl& impl = *impl_;
  const auto run = [&](size_t begin, size_t end) {
    const nanoflann::SearchParams params;
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d& q = queries[i];
      if (!q.allFinite()) continue;
      NearestResultSet result;
      impl.tree->findNeighbors(result, q.data(), params);
      if (result.index() < 0) continue;
      out_index[i] = impl.ToInput(result.index());
      out_dist[i] = result.dist();
    }
  };

  // Each thread gets at least this many queries (a query costs ~0.3-1 us).
  constexpr size_t kMinQueriesPerThread = 2048;
  ParallelChunks(n, num_threads, kMinQueriesPerThread, run);
}

int ResolveThreadCount(int num_threads) {
  if (num_threads > 0) return num_threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace calib
