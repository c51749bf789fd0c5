// The O(1) move deltas of the memetic preset's local search (MODEL.md §6a) on closed tours of
// task nodes p·8 + k.
#include <vector>

#include "cellsched/ga/local_search.hpp"

namespace cellsched::ga {

namespace {


}  // namespace

double tour_move_time(const RobotTables& t, std::span<const int> nodes) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m < 2) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < m; ++i) sum += t.tau(nodes[i], nodes[(i + 1) % m]);
  return sum;
}

double two_opt_delta(const RobotTables& t, std::span<const int> nodes, int i, int j) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (i == 0 && j == m - 1) return 0.0;  // the whole tour reversed: the same closed tour
  const int prev = nodes[cyclic_index(i - 1, m)], next = nodes[cyclic_index(j + 1, m)];
  return t.tau(prev, nodes[j]) + t.tau(nodes[i], next) - t.tau(prev, nodes[i]) -
         t.tau(nodes[j], next);
}

// The segment nodes[i…i+len−1] (i + len ≤ m, len < m − 1) is cut out and put back between r_q and
// r_{q+1} of the remaining tour r = nodes[i+len], nodes[i+len+1], … (cyclic), 0 ≤ q < m − len − 1.
double or_opt_delta(const RobotTables& t, std::span<const int> nodes, int i, int len, int q,
                    bool reversed) noexcept {
  const int m = static_cast<int>(nodes.size());
  const int first = nodes[i], last = nodes[i + len - 1];
  const int prev = nodes[cyclic_index(i - 1, m)], next = nodes[cyclic_index(i + len, m)];
  const double removal = t.tau(prev, next) - t.tau(prev, first) - t.tau(last, next);
  const int u = nodes[cyclic_index(i + len + q, m)], v = nodes[cyclic_index(i + len + q + 1, m)];
  const double insertion = reversed ? t.tau(u, last) + t.tau(first, v) - t.tau(u, v)
                                    : t.tau(u, first) + t.tau(last, v) - t.tau(u, v);
  return removal + insertion;
}

std::vector<int> apply_or_opt(std::span<const int> nodes, int i, int len, int q, bool reversed) {
  const int m = static_cast<int>(nodes.size());
  std::vector<int> out;
  out.reserve(nodes.size());
  // The remaining tour from r_0 to r_q, the segment, then r_{q+1} onwards.
  for (int r = 0; r <= q; ++r) out.push_back(nodes[cyclic_index(i + len + r, m)]);
  for (int s = 0; s < len; ++s) out.push_back(nodes[reversed ? i + len - 1 - s : i + s]);
  for (int r = q + 1; r < m - len; ++r) out.push_back(nodes[cyclic_index(i + len + r, m)]);
  return out;
}

double removal_delta(const RobotTables& t, std::span<const int> nodes, int i) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m < 2) return 0.0;
  const int prev = nodes[cyclic_index(i - 1, m)], next = nodes[cyclic_index(i + 1, m)];
  return t.tau(prev, next) - t.tau(prev, nodes[i]) - t.tau(nodes[i], next);
}

double insertion_delta(const RobotTables& t, std::span<const int> nodes, int j, int node) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m == 0) return 0.0;
  const int u = nodes[j], v = nodes[(j + 1) % m];
  return t.tau(u, node) + t.tau(node, v) - t.tau(u, v);
}

double replacement_delta(const RobotTables& t, std::span<const int> nodes, int i,
                         int node) noexcept {
  const int m = static_cast<int>(nodes.size());
  if (m < 2) return 0.0;
  const int prev = nodes[cyclic_index(i - 1, m)], next = nodes[cyclic_index(i + 1, m)];
  return t.tau(prev, node) + t.tau(node, next) - t.tau(prev, nodes[i]) - t.tau(nodes[i], next);
}

}  // namespace cellsched::ga
