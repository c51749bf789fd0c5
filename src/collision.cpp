#include "cellsched/collision.hpp"

namespace cellsched {

CollisionChecker::CollisionChecker(const Problem& problem) : problem_(problem) {}

// TODO(evaluator): continuous check. Until it lands, no collisions are reported.
int CollisionChecker::count(const Schedule&) const { return 0; }

}  // namespace cellsched
