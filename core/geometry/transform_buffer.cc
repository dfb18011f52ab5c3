#include "core/geometry/transform_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace calib {
namespace {

std::string Quoted(const std::string& frame) { return "'" + frame + "'"; }

std::string SecondsText(double s) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.3f s", s);
  return text;
}

}  // namespace

std::string StampText(double stamp_s) { return SecondsText(stamp_s); }

bool TransformBuffer::Add(const std::string& parent,
                          const std::string& child,
                          double stamp_s,
                          const Rigid3& parent_from_child,
                          bool is_static,
                          std::string* error) {
  const std::string edge_name = Quoted(parent) + " -> " + Quoted(child);
  if (parent.empty() || child.empty()) {
    *error = "a transform " + edge_name + " with an empty frame name";
    return false;
  }
  if (parent == child) {
    *error = "a transform from frame " + Quoted(child) + " to itself";
    return false;
  }
  if (!std::isfinite(stamp_s)) {
    *error = "the transform " + edge_name + " has a stamp that is not finite";
    return false;
  }
  auto it = edges_.find(child);
  if (it != edges_.end()) {
    if (it->second.parent != parent) {
      *error = "frame " + Quoted(child) + " has two parents, " +
               Quoted(it->second.parent) + " and " + Quoted(parent) + " (at " +
               StampText(stamp_s) + ")";
      return false;
    }
    if (it->second.is_static != is_static) {
      *error = "the transform " + edge_name +
               " is both static (/tf_static) and moving (/tf)";
      return false;
    }
  } else {
    // A new edge closes a loop when the parent's path to its root passes
    // through the child.
    for (const std::string& frame : PathToRoot(parent)) {
      if (frame == child) {
        *error =
            "the transform " + edge_name + " would close a loop in the tf tree";
        return false;
      }
    }
    Edge edge;
    edge.parent = parent;
    edge.is_static = is_static;
    it = edges_.emplace(child, std::move(edge)).first;
    frames_.insert(parent);
    frames_.insert(child);
  }
  Edge& edge = it->second;
  if (is_static) {
    edge.static_parent_from_child = parent_from_child;
    return true;
  }
  // Mostly in order: append, else insert in place (replacing an equal stamp).
  auto& samples = edge.samples;
  if (samples.empty() || samples.back().first < stamp_s) {
    samples.emplace_back(stamp_s, parent_from_child);
    return true;
  }
  auto at = std::lower_bound(
      samples.begin(),
      samples.end(),
      stamp_s,
      [](const std::pair<double, Rigid3>& s, double t) { return s.first < t; });
  if (at != samples.end() && at->first == stamp_s) {
    at->second = parent_from_child;
  } else {
    samples.insert(at, {stamp_s, parent_from_child});
  }
  return true;
}

bool TransformBuffer::HasFrame(const std::string& frame) const {
  return frames_.count(frame) > 0;
}

std::vector<std::string> TransformBuffer::Frames() const {
  return std::vector<std::string>(frames_.begin(), frames_.end());
}

std::vector<std::string> TransformBuffer::PathToRoot(
    const std::string& frame) const {
  std::vector<std::string> path = {frame};
  // Add keeps the tree free of loops, so this ends.
  for (auto it = edges_.find(frame); it != edges_.end();
       it = edges_.find(it->second.parent)) {
    path.push_back(it->second.parent);
  }
  return path;
}

bool TransformBuffer::Chains(const std::string& target,
                             const std::string& source,
                             std::vector<std::string>* target_chain,
                             std::vector<std::string>* source_chain,
                             std::string* error) const {
  for (const std::string* frame : {&target, &source}) {
    if (HasFrame(*frame)) continue;
    std::string known;
    for (const std::string& f : frames_)
      known += (known.empty() ? "" : ", ") + f;
    *error = "frame " + Quoted(*frame) + " is not in the tf data (frames: " +
             (known.empty() ? "none" : known) + ")";
    return false;
  }
  const std::vector<std::string> up_target = PathToRoot(target);
  const std::vector<std::string> up_source = PathToRoot(source);
  // The nearest common ancestor: the first frame of the source's path that is
  // on the target's.
  for (size_t i = 0; i < up_source.size(); ++i) {
    const auto j = std::find(up_target.begin(), up_target.end(), up_source[i]);
    if (j == up_target.end()) continue;
    source_chain->assign(up_source.begin(), up_source.begin() + i);
    target_chain->assign(up_target.begin(), j);
    return true;
  }
  *error = "frames " + Quoted(target) + " and " + Quoted(source) +
           " are not connected in the tf tree (their roots are " +
           Quoted(up_target.back()) + " and " + Quoted(up_source.back()) + ")";
  return false;
}

bool TransformBuffer::CanConnect(const std::string& target,
                                 const std::string& source,
                                 std::string* error) const {
  std::vector<std::string> target_chain, source_chain;
  return Chains(target, source, &target_chain, &source_chain, error);
}

bool TransformBuffer::EdgeAt(const std::string& child,
                             double stamp_s,
                             Rigid3* parent_from_child,
                             std::string* error) const {
  const Edge& edge = edges_.at(child);
  if (edge.is_static) {
    *parent_from_child = edge.static_parent_from_child;
    return true;
  }
  const auto& samples = edge.samples;
  const std::string name = Quoted(edge.parent) + " -> " + Quoted(child);
  const double first_s = samples.front().first;
  const double last_s = samples.back().first;
  if (stamp_s < first_s || stamp_s > last_s) {
    const bool past = stamp_s < first_s;
    *error = "the transform " + name + " has samples from " +
             StampText(first_s) + " to " + StampText(last_s) +
             ": extrapolation into the " + (past ? "past" : "future") + " by " +
             SecondsText(past ? first_s - stamp_s : stamp_s - last_s);
    return false;
  }
  // The first sample at or after stamp_s, and the one before it.
  const auto after = std::lower_bound(
      samples.begin(),
      samples.end(),
      stamp_s,
      [](const std::pair<double, Rigid3>& s, double t) { return s.first < t; });
  if (after->first == stamp_s) {
    *parent_from_child = after->second;
    return true;
  }
  const auto before = after - 1;
  const double gap_s = after->first - before->first;
  if (gap_s > max_gap_s_) {
    *error = "the transform " + name + " has no samples between " +
             StampText(before->first) + " and " + StampText(after->first) +
             " (a gap of " + SecondsText(gap_s) + ", more than " +
             SecondsText(max_gap_s_) + ")";
    return false;
  }
  const double w = (stamp_s - before->first) / gap_s;
  *parent_from_child = Rigid3(
      before->second.rotation.slerp(w, after->second.rotation),
      (1.0 - w) * before->second.translation + w * after->second.translation);
  return true;
}

bool TransformBuffer::Lookup(const std::string& target,
                             const std::string& source,
                             double stamp_s,
                             Rigid3* target_from_source,
                             std::string* error) const {
  std::vector<std::string> target_chain, source_chain;
  if (!Chains(target, source, &target_chain, &source_chain, error))
    return false;
  // ancestor_from_frame for each chain, composed from the ancestor down.
  const auto ancestor_from = [&](const std::vector<std::string>& chain,
                                 Rigid3* ancestor_from_frame) {
    *ancestor_from_frame = Rigid3();
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      Rigid3 parent_from_child;
      std::string why;
      if (!EdgeAt(*it, stamp_s, &parent_from_child, &why)) {
        *error = "cannot look up " + Quoted(target) + " from " +
                 Quoted(source) + " at " + StampText(stamp_s) + ": " + why;
        return false;
      }
      *ancestor_from_frame = *ancestor_from_frame * parent_from_child;
    }
    return true;
  };
  Rigid3 ancestor_from_target, ancestor_from_source;
  if (!ancestor_from(target_chain, &ancestor_from_target) ||
      !ancestor_from(source_chain, &ancestor_from_source))
    return false;
  *target_from_source = ancestor_from_target.Inverse() * ancestor_from_source;
  return true;
}

bool TransformBuffer::SampleStamps(const std::string& target,
                                   const std::string& source,
                                   double begin_s,
                                   double end_s,
                                   std::vector<double>* stamps_s,
                                   std::string* error) const {
  std::vector<std::string> target_chain, source_chain;
  if (!Chains(target, source, &target_chain, &source_chain, error))
    return false;
  stamps_s->clear();
  for (const auto* chain : {&target_chain, &source_chain}) {
    for (const std::string& child : *chain) {
      const auto& samples = edges_.at(child).samples;
      for (auto it = std::lower_bound(samples.begin(),
                                      samples.end(),
                                      begin_s,
                                      [](const std::pair<double, Rigid3>&s,
                                         double t) { return s.first < t; });
           it != samples.end() && it->first <= end_s;
           ++it) {
        stamps_s->push_back(it->first);
      }
    }
  }
  std::sort(stamps_s->begin(), stamps_s->end());
  stamps_s->erase(std::unique(stamps_s->begin(), stamps_s->end()),
                  stamps_s->end());
  return true;
}

}  // namespace calib
