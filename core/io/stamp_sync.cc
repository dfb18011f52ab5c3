#include "core/io/stamp_sync.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

namespace calib {
namespace {

// The indices of the finite stamps, sorted by stamp (then index).
std::vector<std::size_t> SortedFinite(const std::vector<double>& stamps_s) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < stamps_s.size(); ++i) {
    if (std::isfinite(stamps_s[i])) order.push_back(i);
  }
  std::stable_sort(
      order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return stamps_s[a] < stamps_s[b];
      });
  return order;
}

// The smallest |partner - rgb| over all finite stamps; infinity when either
// list has none.
double NearestGap(const std::vector<double>& rgb_s,
                  const std::vector<std::size_t>& rgb_order,
                  const std::vector<double>& partner_s,
                  const std::vector<std::size_t>& partner_order) {
  double nearest = std::numeric_limits<double>::infinity();
  std::size_t j = 0;
  // Both lists sorted: one merge-like pass.
  for (std::size_t i : rgb_order) {
    const double t = rgb_s[i];
    while (j + 1 < partner_order.size() && partner_s[partner_order[j + 1]] <= t)
      ++j;
    for (std::size_t k = j; k < std::min(j + 2, partner_order.size()); ++k) {
      nearest = std::min(nearest, std::abs(partner_s[partner_order[k]] - t));
    }
  }
  return nearest;
}

// Pairs the RGB frames whose `eligible` entry is true with partners under the
// greedy nearest-gap rule of stamp_sync.h: the partner index per RGB index
// (nullopt = none).
std::vector<std::optional<std::size_t>> PairNearest(
    const std::vector<double>& rgb_s,
    const std::vector<std::size_t>& rgb_order,
    const std::vector<bool>& eligible,
    const std::vector<double>& partner_s,
    const std::vector<std::size_t>& partner_order,
    double max_dt_s) {
  struct Candidate {
    double gap_s;
    std::size_t rgb_rank;      // place of the RGB frame in rgb_order
    std::size_t partner_rank;  // place of the partner in partner_order
  };
  std::vector<Candidate> candidates;
  for (std::size_t r = 0; r < rgb_order.size(); ++r) {
    if (!eligible[rgb_order[r]]) continue;
    const double t = rgb_s[rgb_order[r]];
    auto first = std::lower_bound(
        partner_order.begin(),
        partner_order.end(),
        t - max_dt_s,
        [&](std::size_t p, double value) { return partner_s[p] < value; });
    for (auto it = first; it != partner_order.end(); ++it) {
      const double gap = std::abs(partner_s[*it] - t);
      if (partner_s[*it] > t + max_dt_s) break;
      if (gap > max_dt_s) continue;  // rounding at the window's lower end
      candidates.push_back(
          {gap, r, static_cast<std::size_t>(it - partner_order.begin())});
    }
  }
  std::sort(candidates.begin(),
            candidates.end(),
            [](const Candidate& a, const Candidate& b) {
              return std::tie(a.gap_s, a.rgb_rank, a.partner_rank) <
                     std::tie(b.gap_s, b.rgb_rank, b.partner_rank);
            });
  std::vector<std::optional<std::size_t>> partner_of(rgb_s.size());
  std::vector<bool> partner_taken(partner_order.size(), false);
  for (const Candidate& c : candidates) {
    const std::size_t rgb = rgb_order[c.rgb_rank];
    if (partner_of[rgb] || partner_taken[c.partner_rank]) continue;
    partner_of[rgb] = partner_order[c.partner_rank];
    partner_taken[c.partner_rank] = true;
  }
  return partner_of;
}

}  // namespace

StampSyncResult SyncTriplets(const std::vector<double>& rgb_stamps_s,
                             const std::vector<double>& depth_stamps_s,
                             const std::vector<double>& thermal_stamps_s,
                             double max_dt_s) {
  CHECK(max_dt_s >= 0.0) << "max_dt_s must be >= 0, not " << max_dt_s;
  const std::vector<std::size_t> rgb_order = SortedFinite(rgb_stamps_s);
  const std::vector<std::size_t> depth_order = SortedFinite(depth_stamps_s);
  const std::vector<std::size_t> thermal_order = SortedFinite(thermal_stamps_s);
  StampSyncResult result;
  result.nearest_depth_gap_s =
      NearestGap(rgb_stamps_s, rgb_order, depth_stamps_s, depth_order);
  result.nearest_thermal_gap_s =
      NearestGap(rgb_stamps_s, rgb_order, thermal_stamps_s, thermal_order);

  const std::vector<std::optional<std::size_t>> thermal_of =
      PairNearest(rgb_stamps_s,
                  rgb_order,
                  std::vector<bool>(rgb_stamps_s.size(), true),
                  thermal_stamps_s,
                  thermal_order,
                  max_dt_s);
  std::vector<bool> has_thermal(rgb_stamps_s.size());
  for (std::size_t i = 0; i < rgb_stamps_s.size(); ++i) {
    has_thermal[i] = thermal_of[i].has_value();
  }
  const std::vector<std::optional<std::size_t>> depth_of =
      PairNearest(rgb_stamps_s,
                  rgb_order,
                  has_thermal,
                  depth_stamps_s,
                  depth_order,
                  max_dt_s);
  for (std::size_t i : rgb_order) {
    if (!thermal_of[i] || !depth_of[i]) continue;
    StampTriplet t;
    t.rgb = i;
    t.depth = *depth_of[i];
    t.thermal = *thermal_of[i];
    t.depth_gap_s = depth_stamps_s[t.depth] - rgb_stamps_s[i];
    t.thermal_gap_s = thermal_stamps_s[t.thermal] - rgb_stamps_s[i];
    result.triplets.push_back(t);
  }
  const std::size_t n = result.triplets.size();
  result.num_unused_rgb = rgb_stamps_s.size() - n;
  result.num_unused_depth = depth_stamps_s.size() - n;
  result.num_unused_thermal = thermal_stamps_s.size() - n;
  return result;
}

}  // namespace calib
