#include "cellsched/geometry_shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace cellsched {

namespace {

/// Golden-section steps for the convex segment–cylinder distance: the bracket shrinks to 10⁻¹⁶.
constexpr int kGoldenSteps = 80;
/// Triangles per leaf of a mesh hierarchy.
constexpr int kLeafTriangles = 4;

/// Ends of the pieces of [0, 1] on which p0 + t·d stays on one side of each slab face.
int slab_breaks(const Vec3& p0, const Vec3& d, const Vec3& half, std::array<double, 8>& t) {
  int n = 0;
  t[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (double face : {-half[i], half[i]}) {
      const double s = (face - p0[i]) / d[i];
      if (s > 0.0 && s < 1.0) t[n++] = s;
    }
  }
  t[n++] = 1.0;
  for (int i = 1; i < n; ++i)  // insertion sort of at most 8 values
    for (int j = i; j > 0 && t[j] < t[j - 1]; --j) std::swap(t[j], t[j - 1]);
  return n;
}

/// Whether segment [p0, p1] crosses the plane of t inside t (not counting coplanar segments).
bool segment_crosses_triangle(const Vec3& p0, const Vec3& p1, const Triangle& t) noexcept {
  const Vec3 n = (t.b - t.a).cross(t.c - t.a);
  const double s0 = n.dot(p0 - t.a), s1 = n.dot(p1 - t.a);
  if ((s0 > 0 && s1 > 0) || (s0 < 0 && s1 < 0) || s0 == s1) return false;
  const Vec3 x = p0 + (s0 / (s0 - s1)) * (p1 - p0);
  // Inside where x is on the inner side of all three edges (the triangle's own orientation n).
  return (t.b - t.a).cross(x - t.a).dot(n) >= 0 && (t.c - t.b).cross(x - t.b).dot(n) >= 0 &&
         (t.a - t.c).cross(x - t.c).dot(n) >= 0;
}

}  // namespace

double point_segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) noexcept {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((x - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (a + t * d - x).norm();
}

// Closest point on a triangle by Voronoi regions (Ericson, Real-Time Collision Detection, §5.1.5).
double point_triangle_distance(const Vec3& x, const Triangle& t) noexcept {
  const Vec3 ab = t.b - t.a, ac = t.c - t.a, ap = x - t.a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = x - t.b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (t.a + (d1 / (d1 - d3)) * ab - x).norm();
  const Vec3 cp = x - t.c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (t.a + (d2 / (d2 - d6)) * ac - x).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (t.b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (t.c - t.b) - x).norm();
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate triangle: its edges
    return std::min({point_segment_distance(x, t.a, t.b), point_segment_distance(x, t.b, t.c),
                     point_segment_distance(x, t.c, t.a)});
  }
  const Vec3 n = ab.cross(ac);
  return std::abs(n.dot(ap)) / n.norm();
}

double point_box_distance(const Vec3& x, const Vec3& half) noexcept {
  const Vec3 e = (x.cwiseAbs() - half).cwiseMax(0.0);
  return e.norm();
}

// The squared distance to a box along the segment is piecewise quadratic, with pieces bounded by
// the crossings of the six face planes; the minimum of each piece is exact in closed form.
double segment_box_distance(const Vec3& p0, const Vec3& p1, const Vec3& half) noexcept {
  const Vec3 d = p1 - p0;
  std::array<double, 8> t{};
  const int n = slab_breaks(p0, d, half, t);
  double best = std::min(point_box_distance(p0, half), point_box_distance(p1, half));
  for (int k = 0; k + 1 < n; ++k) {
    if (!(t[k + 1] > t[k])) continue;
    const Vec3 mid = p0 + (0.5 * (t[k] + t[k + 1])) * d;
    double num = 0.0, den = 0.0;  // Σ α·β and Σ β² over the axes outside their slab
    for (int i = 0; i < 3; ++i) {
      if (mid[i] > half[i]) {
        num += (p0[i] - half[i]) * d[i], den += d[i] * d[i];
      } else if (mid[i] < -half[i]) {
        num += (p0[i] + half[i]) * d[i], den += d[i] * d[i];
      }
    }
    const double s = den > 0 ? std::clamp(-num / den, t[k], t[k + 1]) : t[k];
    best = std::min(best, point_box_distance(p0 + s * d, half));
  }
  return best;
}

// The distance to a convex solid is convex along a segment: golden-section search finds its least
// value to rounding.
double segment_cylinder_distance(const Vec3& p0, const Vec3& p1, double r, double h) noexcept {
  const Vec3 d = p1 - p0;
  const auto f = [&](double s) {
    const Vec3 x = p0 + s * d;
    const double radial = std::max(0.0, std::sqrt(x.x() * x.x() + x.y() * x.y()) - r);
    const double axial = std::max(0.0, std::abs(x.z()) - h);
    return std::sqrt(radial * radial + axial * axial);
  };
  constexpr double kInvPhi = 0.6180339887498949;
  double a = 0.0, b = 1.0;
  double c = b - kInvPhi * (b - a), e = a + kInvPhi * (b - a);
  double fc = f(c), fe = f(e);
  // f changes by at most |d| per unit of s: stop once the bracket moves it by under 10⁻¹³ m.
  const double stop = 1e-13 / std::max(d.norm(), 1e-300);
  for (int step = 0; step < kGoldenSteps && b - a > stop; ++step) {
    if (fc <= fe) {
      b = e, e = c, fe = fc;
      c = b - kInvPhi * (b - a), fc = f(c);
    } else {
      a = c, c = e, fc = fe;
      e = a + kInvPhi * (b - a), fe = f(e);
    }
  }
  return std::min({f(0.0), f(1.0), fc, fe, f(0.5 * (a + b))});
}

// Without an intersection, the closest points lie at an end of the segment or on an edge.
double segment_triangle_distance(const Vec3& p0, const Vec3& p1, const Triangle& t) noexcept {
  if (segment_crosses_triangle(p0, p1, t)) return 0.0;
  return std::min({point_triangle_distance(p0, t), point_triangle_distance(p1, t),
                   cellsched::segment_distance(p0, p1, t.a, t.b),
                   cellsched::segment_distance(p0, p1, t.b, t.c),
                   cellsched::segment_distance(p0, p1, t.c, t.a)});
}

TriangleMesh::TriangleMesh(std::vector<Triangle> triangles) : triangles_(std::move(triangles)) {
  if (triangles_.empty()) return;
  find_closed_shells();
  nodes_.reserve(2 * triangles_.size() / kLeafTriangles + 2);
  build(0, static_cast<std::int32_t>(triangles_.size()));
  lo_ = nodes_[0].centre - nodes_[0].half;
  hi_ = nodes_[0].centre + nodes_[0].half;
}

std::int32_t TriangleMesh::build(std::int32_t first, std::int32_t count) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::int32_t i = first; i < first + count; ++i) {
    const Triangle& t = triangles_[i];
    lo = lo.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
    hi = hi.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
  }
  const auto index = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({0.5 * (lo + hi), 0.5 * (hi - lo), first, count, -1, -1});
  if (count <= kLeafTriangles) return index;
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const auto centroid = [axis](const Triangle& t) { return t.a[axis] + t.b[axis] + t.c[axis]; };
  const auto begin = triangles_.begin() + first;
  std::nth_element(begin, begin + count / 2, begin + count,
                   [&](const Triangle& x, const Triangle& y) { return centroid(x) < centroid(y); });
  const std::int32_t left = build(first, count / 2);
  const std::int32_t right = build(first + count / 2, count - count / 2);
  nodes_[index].count = 0;
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

// Branch and bound: a box's distance bounds every triangle in it from below; nearer child first.
double TriangleMesh::segment_distance(const Vec3& p0, const Vec3& p1,
                                      double enough) const noexcept {
  double best = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  std::int32_t stack[128];
  double bound[128];
  int top = 0;
  stack[top] = 0, bound[top++] = 0.0;
  while (top > 0) {
    --top;
    if (bound[top] >= best) continue;
    const Node& node = nodes_[stack[top]];
    if (node.count > 0) {
      for (std::int32_t i = node.first; i < node.first + node.count; ++i)
        best = std::min(best, segment_triangle_distance(p0, p1, triangles_[i]));
      if (best <= enough) return best;
      continue;
    }
    const Node& l = nodes_[node.left];
    const Node& r = nodes_[node.right];
    const double dl = segment_box_distance(p0 - l.centre, p1 - l.centre, l.half);
    const double dr = segment_box_distance(p0 - r.centre, p1 - r.centre, r.half);
    const bool left_first = dl <= dr;
    if (top + 2 > 128) continue;  // unreachable: the median split keeps the depth below 40
    stack[top] = left_first ? node.right : node.left, bound[top++] = left_first ? dr : dl;
    stack[top] = left_first ? node.left : node.right, bound[top++] = left_first ? dl : dr;
  }
  return best;
}

namespace {

/// Union–find root with path halving.
int root(std::vector<int>& parent, int i) noexcept {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

void TriangleMesh::find_closed_shells() {
  // Corners merged by exact coordinates; each undirected edge with the triangles that use it.
  std::map<std::array<double, 3>, int> corner_ids;
  const auto id = [&](const Vec3& v) {
    return corner_ids.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, corner_ids.size())
        .first->second;
  };
  const int n = static_cast<int>(triangles_.size());
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (int i = 0; i < n; ++i) {
    const std::array<int, 3> c{id(triangles_[i].a), id(triangles_[i].b), id(triangles_[i].c)};
    for (int e = 0; e < 3; ++e) {
      const int u = c[e], v = c[(e + 1) % 3];
      if (u != v) edges[{std::min(u, v), std::max(u, v)}].push_back(i);
    }
  }
  std::vector<int> parent(n);
  for (int i = 0; i < n; ++i) parent[i] = i;
  for (const auto& edge : edges)
    for (int t : edge.second) parent[root(parent, t)] = root(parent, edge.second.front());
  std::vector<char> open(n, 0);
  for (const auto& edge : edges)
    if (edge.second.size() != 2) open[root(parent, edge.second.front())] = 1;
  std::map<int, Shell> shells;
  for (int i = 0; i < n; ++i) {
    const int r = root(parent, i);
    // A triangle with two equal corners has no area and leaves the shell open too.
    const Triangle& t = triangles_[i];
    if (id(t.a) == id(t.b) || id(t.b) == id(t.c) || id(t.c) == id(t.a)) open[r] = 1;
    shells[r].triangles.push_back(t);
  }
  n_shells_ = static_cast<int>(shells.size());
  for (auto& entry : shells) {
    if (open[entry.first]) continue;
    Shell& shell = entry.second;
    shell.lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    shell.hi = -shell.lo;
    for (const Triangle& t : shell.triangles) {
      shell.lo = shell.lo.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
      shell.hi = shell.hi.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
    }
    closed_.push_back(std::move(shell));
  }
}

bool TriangleMesh::contains(const Vec3& x) const noexcept {
  // Directions of no particular symmetry, so that a ray rarely meets an edge or a corner; where
  // one does (and is counted twice or not at all), the other two outvote it.
  static const std::array<Vec3, 3> kRays{Vec3(0.5390, 0.6397, 0.5480).normalized(),
                                         Vec3(-0.7071, 0.3122, 0.6344).normalized(),
                                         Vec3(0.2113, -0.8877, -0.4090).normalized()};
  for (const Shell& shell : closed_) {
    if ((x.array() < shell.lo.array()).any() || (x.array() > shell.hi.array()).any()) continue;
    const double reach = 2.0 * (shell.hi - shell.lo).norm() + 1.0;
    int inside = 0;
    for (const Vec3& d : kRays) {
      const Vec3 far = x + reach * d;
      int crossings = 0;
      for (const Triangle& t : shell.triangles) crossings += segment_crosses_triangle(x, far, t);
      inside += crossings % 2;
    }
    if (inside >= 2) return true;
  }
  return false;
}

}  // namespace cellsched
