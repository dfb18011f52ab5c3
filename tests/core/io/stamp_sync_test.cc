#include "core/io/stamp_sync.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace calib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// "rgb depth thermal" per triplet, for readable comparisons.
std::vector<std::string> Describe(const StampSyncResult& result) {
  std::vector<std::string> lines;
  for (const StampTriplet& t : result.triplets) {
    lines.push_back(std::to_string(t.rgb) + " " + std::to_string(t.depth) +
                    " " + std::to_string(t.thermal));
  }
  return lines;
}

// Every triplet within max_dt_s, its gaps as stated, no message used twice,
// ordered by RGB stamp, and the unused counts consistent.
void ExpectConsistent(const StampSyncResult& result,
                      const std::vector<double>& rgb,
                      const std::vector<double>& depth,
                      const std::vector<double>& thermal,
                      double max_dt_s) {
  std::set<std::size_t> rgb_used, depth_used, thermal_used;
  double previous = -kInf;
  for (const StampTriplet& t : result.triplets) {
    EXPECT_TRUE(rgb_used.insert(t.rgb).second) << "RGB " << t.rgb << " twice";
    EXPECT_TRUE(depth_used.insert(t.depth).second)
        << "depth " << t.depth << " twice";
    EXPECT_TRUE(thermal_used.insert(t.thermal).second)
        << "thermal " << t.thermal << " twice";
    EXPECT_LE(std::abs(depth[t.depth] - rgb[t.rgb]), max_dt_s);
    EXPECT_LE(std::abs(thermal[t.thermal] - rgb[t.rgb]), max_dt_s);
    EXPECT_DOUBLE_EQ(t.depth_gap_s, depth[t.depth] - rgb[t.rgb]);
    EXPECT_DOUBLE_EQ(t.thermal_gap_s, thermal[t.thermal] - rgb[t.rgb]);
    EXPECT_LE(previous, rgb[t.rgb]);
    previous = rgb[t.rgb];
  }
  EXPECT_EQ(result.num_unused_rgb, rgb.size() - result.triplets.size());
  EXPECT_EQ(result.num_unused_depth, depth.size() - result.triplets.size());
  EXPECT_EQ(result.num_unused_thermal, thermal.size() - result.triplets.size());
}

TEST(SyncTriplets, ThirtyHertzColourAndDepthWithNineHertzThermal) {
  // RGB and aligned depth at 30 Hz (same stamps), thermal at 9 Hz, 3 s: every
  // thermal message finds the RGB frame nearest to it.
  std::vector<double> rgb, depth, thermal;
  for (int i = 0; i < 90; ++i) {
    rgb.push_back(100.0 + i / 30.0);
    depth.push_back(100.0 + i / 30.0);
  }
  for (int i = 0; i < 27; ++i) thermal.push_back(100.01 + i / 9.0);
  const StampSyncResult result = SyncTriplets(rgb, depth, thermal, 0.2);
  ExpectConsistent(result, rgb, depth, thermal, 0.2);
  ASSERT_EQ(result.triplets.size(), thermal.size());
  for (const StampTriplet& t : result.triplets) {
    EXPECT_EQ(t.depth, t.rgb);  // the depth of the same stamp
    EXPECT_LE(std::abs(t.thermal_gap_s), 0.5 / 30.0 + 1e-9);
  }
  EXPECT_EQ(result.num_unused_thermal, 0u);
  EXPECT_NEAR(result.nearest_depth_gap_s, 0.0, 1e-12);
}

TEST(SyncTriplets, TheOrderOfTheMessagesDoesNotMatter) {
  // Stamps jittered by up to 50 ms (the thermal bag test's), then shuffled:
  // the same triplets, by stamp.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  std::vector<double> rgb, depth, thermal;
  for (int i = 0; i < 40; ++i) {
    rgb.push_back(10.0 + 0.5 * i + jitter(rng));
    depth.push_back(10.0 + 0.5 * i + jitter(rng));
    thermal.push_back(10.0 + 0.5 * i + jitter(rng));
  }
  const StampSyncResult sorted = SyncTriplets(rgb, depth, thermal, 0.2);
  ExpectConsistent(sorted, rgb, depth, thermal, 0.2);
  EXPECT_EQ(sorted.triplets.size(), 40u);
  std::vector<std::size_t> permutation(40);
  for (std::size_t i = 0; i < 40; ++i) permutation[i] = i;
  std::shuffle(permutation.begin(), permutation.end(), rng);
  std::vector<double> rgb2(40), depth2(40), thermal2(40);
  for (std::size_t i = 0; i < 40; ++i) {
    rgb2[permutation[i]] = rgb[i];
    depth2[permutation[(i + 7) % 40]] = depth[i];
    thermal2[permutation[(i + 13) % 40]] = thermal[i];
  }
  const StampSyncResult shuffled = SyncTriplets(rgb2, depth2, thermal2, 0.2);
  ExpectConsistent(shuffled, rgb2, depth2, thermal2, 0.2);
  ASSERT_EQ(shuffled.triplets.size(), sorted.triplets.size());
  for (std::size_t k = 0; k < sorted.triplets.size(); ++k) {
    const StampTriplet& a = sorted.triplets[k];
    const StampTriplet& b = shuffled.triplets[k];
    EXPECT_EQ(rgb[a.rgb], rgb2[b.rgb]);
    EXPECT_EQ(depth[a.depth], depth2[b.depth]);
    EXPECT_EQ(thermal[a.thermal], thermal2[b.thermal]);
  }
}

TEST(SyncTriplets, EachPartnerIsUsedOnceByTheNearestFrame) {
  // Two RGB frames near one thermal message: the nearer takes it, the other
  // is left without a triplet (not paired with the same message again).
  const std::vector<double> rgb = {1.0, 1.125};
  const std::vector<double> depth = {1.0, 1.125};
  const std::vector<double> thermal = {1.1};
  const StampSyncResult result = SyncTriplets(rgb, depth, thermal, 0.2);
  ExpectConsistent(result, rgb, depth, thermal, 0.2);
  EXPECT_EQ(Describe(result), std::vector<std::string>{"1 1 0"});
  EXPECT_EQ(result.num_unused_rgb, 1u);
}

TEST(SyncTriplets, NearestGapsAreClaimedFirst) {
  // Gaps: RGB 1 to thermal 0.75 is 0.25, the nearest pair, so it is taken
  // first; RGB 0 then has no free thermal message within 1 s (1.5 is 1.5 s
  // away), though matching RGB 0 with 0.75 and RGB 1 with 1.5 would pair
  // both: the rule is nearest first, not the most pairs.
  const std::vector<double> rgb = {0.0, 1.0};
  const std::vector<double> depth = {0.0, 1.0};
  const std::vector<double> thermal = {0.75, 1.5};
  const StampSyncResult result = SyncTriplets(rgb, depth, thermal, 1.0);
  ExpectConsistent(result, rgb, depth, thermal, 1.0);
  EXPECT_EQ(Describe(result), std::vector<std::string>{"1 1 0"});
  EXPECT_EQ(result.num_unused_thermal, 1u);
}

TEST(SyncTriplets, DepthGoesOnlyToFramesWithAThermalPartner) {
  // RGB 0 (stamp 0.0) has no thermal message within 0.2 s; the one depth
  // message is nearer to it than to RGB 1, yet RGB 1 gets it.
  const std::vector<double> rgb = {0.0, 0.25};
  const std::vector<double> depth = {0.1};
  const std::vector<double> thermal = {0.3};
  const StampSyncResult result = SyncTriplets(rgb, depth, thermal, 0.2);
  ExpectConsistent(result, rgb, depth, thermal, 0.2);
  EXPECT_EQ(Describe(result), std::vector<std::string>{"1 0 0"});
}

TEST(SyncTriplets, PartnersBeyondMaxDtAreNotPairedAndTheNearestGapIsSaid) {
  const std::vector<double> rgb = {10.0, 11.0};
  const std::vector<double> depth = {10.0, 11.0};
  const std::vector<double> thermal = {10.5};
  const StampSyncResult none = SyncTriplets(rgb, depth, thermal, 0.2);
  EXPECT_TRUE(none.triplets.empty());
  EXPECT_NEAR(none.nearest_thermal_gap_s, 0.5, 1e-12);
  EXPECT_NEAR(none.nearest_depth_gap_s, 0.0, 1e-12);
  EXPECT_EQ(none.num_unused_rgb, 2u);
  EXPECT_EQ(none.num_unused_thermal, 1u);
  // A gap of exactly max_dt_s pairs.
  const StampSyncResult edge = SyncTriplets(rgb, depth, thermal, 0.5);
  ExpectConsistent(edge, rgb, depth, thermal, 0.5);
  EXPECT_EQ(Describe(edge), std::vector<std::string>{"0 0 0"});  // tie: earlier
}

TEST(SyncTriplets, ZeroMaxDtPairsEqualStampsOnly) {
  const std::vector<double> rgb = {1.0, 2.0, 3.0};
  const std::vector<double> depth = {1.0, 2.0, 3.0};
  const std::vector<double> thermal = {1.0, 2.001, 3.0};
  const StampSyncResult result = SyncTriplets(rgb, depth, thermal, 0.0);
  ExpectConsistent(result, rgb, depth, thermal, 0.0);
  EXPECT_EQ(Describe(result), (std::vector<std::string>{"0 0 0", "2 2 2"}));
}

TEST(SyncTriplets, EmptyListsAndNonFiniteStamps) {
  const StampSyncResult empty = SyncTriplets({1.0, 2.0}, {1.0}, {}, 0.2);
  EXPECT_TRUE(empty.triplets.empty());
  EXPECT_EQ(empty.nearest_thermal_gap_s, kInf);
  EXPECT_NEAR(empty.nearest_depth_gap_s, 0.0, 1e-12);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rgb = {nan, 5.0, kInf};
  const std::vector<double> depth = {5.0, nan};
  const std::vector<double> thermal = {kInf, 5.05};
  const StampSyncResult result = SyncTriplets(rgb, depth, thermal, 0.2);
  EXPECT_EQ(Describe(result), std::vector<std::string>{"1 0 1"});
  EXPECT_NEAR(result.nearest_thermal_gap_s, 0.05, 1e-12);
  const StampSyncResult all_nan = SyncTriplets({nan}, {nan}, {nan}, 0.2);
  EXPECT_TRUE(all_nan.triplets.empty());
  EXPECT_EQ(all_nan.nearest_depth_gap_s, kInf);
}

}  // namespace
}  // namespace calib
