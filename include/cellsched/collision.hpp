// Continuous collision checking between the two robots' timelines (MODEL.md §3).
// Owned by the evaluator work; this first version declares the interface only.
#pragma once

#include "cellsched/schedule.hpp"

namespace cellsched {

/// Counts collisions n_coll between the robots of a decoded schedule (MODEL.md §3).
class CollisionChecker {
 public:
  explicit CollisionChecker(const Problem& problem);
  /// Number of (interval of robot 0, interval of robot 1) pairs in contact over [0, T].
  int count(const Schedule& s) const;

 private:
  const Problem& problem_;
};

}  // namespace cellsched
