#pragma once
// A tf buffer without ROS: timed transforms parent_from_child of a frame tree
// (what /tf and /tf_static carry), looked up as target_from_source at a stamp
// through the tree, as tf2's BufferCore::lookupTransform does.

#include "core/geometry/rigid3.h"

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace calib {

// Each frame has at most one parent; a transform is static (valid at every
// stamp, the latest one added wins) or moving (samples at stamps, linearly
// interpolated: slerp of the rotation, lerp of the translation). Stamps are
// seconds (since the epoch for a bag). Not thread-safe for Add; const lookups
// may run concurrently.
class TransformBuffer {
 public:
  // A lookup interpolates between two samples of a moving transform at most
  // max_gap_s apart (tf2 has no such bound; a bag whose tf stops for a while
  // should not give a pose from across the gap).
  explicit TransformBuffer(double max_gap_s = 0.5) : max_gap_s_(max_gap_s) {}

  // Adds parent_from_child at stamp_s. False with *error, and nothing added,
  // when parent == child, child already has another parent, the edge would
  // close a loop, or the same edge comes both static and moving (tf2 warns of
  // these and takes the latest; a calibration should not).
  bool Add(const std::string& parent,
           const std::string& child,
           double stamp_s,
           const Rigid3& parent_from_child,
           bool is_static,
           std::string* error);

  bool HasFrame(const std::string& frame) const;
  // Every frame, sorted.
  std::vector<std::string> Frames() const;

  // target_from_source at stamp_s: up the tree from both frames to their
  // nearest common ancestor, each moving transform on the way interpolated at
  // stamp_s. False with *error naming the frames and the stamp when a frame is
  // unknown ("frame 'x' is not in the tf data (frames: a, b)"), the two are
  // not connected, or a moving transform on the way has no samples around
  // stamp_s: before its first or after its last sample (tf2's
  // ExtrapolationException), or its two samples around stamp_s are more than
  // max_gap_s apart.
  bool Lookup(const std::string& target,
              const std::string& source,
              double stamp_s,
              Rigid3* target_from_source,
              std::string* error) const;

  // Whether target and source are known and connected (the message of Lookup
  // otherwise), whatever the stamps.
  bool CanConnect(const std::string& target,
                  const std::string& source,
                  std::string* error) const;

  // The sorted, distinct stamps in [begin_s, end_s] of the samples of the
  // moving transforms between target and source: where the interpolated
  // target_from_source can turn. False with *error as CanConnect.
  bool SampleStamps(const std::string& target,
                    const std::string& source,
                    double begin_s,
                    double end_s,
                    std::vector<double>* stamps_s,
                    std::string* error) const;

 private:
  struct Edge {
    std::string parent;
    bool is_static = false;
    Rigid3 static_parent_from_child;
    // Sorted by stamp, distinct stamps (a sample at an existing stamp
    // replaces it).
    std::vector<std::pair<double, Rigid3>> samples;
  };

  // The frames from `frame` up to its root, `frame` first.
  std::vector<std::string> PathToRoot(const std::string& frame) const;
  // The frames of the tree path target -> ... -> ancestor <- ... <- source:
  // the chains from each frame up to (not including) their common ancestor.
  // False with *error when a frame is unknown or they are not connected.
  bool Chains(const std::string& target,
              const std::string& source,
              std::vector<std::string>* target_chain,
              std::vector<std::string>* source_chain,
              std::string* error) const;
  // parent_from_child of `child`'s edge at stamp_s; the reason with *error
  // when its samples do not cover stamp_s.
  bool EdgeAt(const std::string& child,
              double stamp_s,
              Rigid3* parent_from_child,
              std::string* error) const;

  double max_gap_s_;
  std::map<std::string, Edge> edges_;  // by child frame
  std::set<std::string> frames_;       // every frame named by an edge
};

// "1700000012.345 s": a stamp for messages, to the millisecond.
std::string StampText(double stamp_s);

}  // namespace calib
