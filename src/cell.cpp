#include "cellsched/cell.hpp"

namespace cellsched {

int Cell::task_index(int id) const noexcept {
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].id == id) return static_cast<int>(i);
  return -1;
}

Pose task_in_base(const Robot& r, const Task& t) noexcept { return r.base.inverse() * t.pose(); }

}  // namespace cellsched
