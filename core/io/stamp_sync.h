#pragma once

#include <cstddef>
#include <vector>

namespace calib {

// Pairing the messages of three recorded topics into RGB + depth + thermal
// triplets by their stamps, as the lab's collection node does with
// message_filters' ApproximateTime (calib_thermal --bag; docs/calib_thermal.md,
// "Bags"). Knows no ROS: the stamps are seconds.
//
// The rule. The RGB frames are the pivot: each triplet is one RGB frame with a
// depth and a thermal message each within max_dt_s of the RGB stamp (so the
// three stamps span at most 2 max_dt_s), and each message is used at most
// once. Thermal partners are chosen first (the thermal camera is the slowest
// stream, so it decides which RGB frames can be triplets at all), then depth
// partners among the RGB frames that got a thermal one (so an RGB frame
// without a thermal partner takes no depth message another frame needs).
// Within each step the candidate pairs (RGB frame, partner) within max_dt_s
// are taken in order of increasing |gap|, each accepted when neither message
// is taken yet: every RGB frame gets the nearest partner that no nearer pair
// claimed, and the result does not depend on the order of the messages in the
// bag. Ties (equal gaps) go to the earlier RGB stamp, then the earlier
// partner stamp, then the lower index. Non-finite stamps never pair.

// One triplet: indices into the three stamp lists given to SyncTriplets, and
// the partners' stamps minus the RGB stamp (s).
struct StampTriplet {
  std::size_t rgb = 0;
  std::size_t depth = 0;
  std::size_t thermal = 0;
  double depth_gap_s = 0;
  double thermal_gap_s = 0;
};

struct StampSyncResult {
  // Ordered by RGB stamp (then RGB index).
  std::vector<StampTriplet> triplets;
  // The smallest |depth stamp - RGB stamp| and |thermal stamp - RGB stamp|
  // over all messages, whatever max_dt_s (infinity when a list has no finite
  // stamp): what a message says when no triplet is found.
  double nearest_depth_gap_s = 0;
  double nearest_thermal_gap_s = 0;
  // Messages of each topic in no triplet.
  std::size_t num_unused_rgb = 0;
  std::size_t num_unused_depth = 0;
  std::size_t num_unused_thermal = 0;
};

// The triplets of the three topics' stamps (seconds, in any order) under the
// rule above; max_dt_s >= 0 (CHECKed).
StampSyncResult SyncTriplets(const std::vector<double>& rgb_stamps_s,
                             const std::vector<double>& depth_stamps_s,
                             const std::vector<double>& thermal_stamps_s,
                             double max_dt_s);

}  // namespace calib
