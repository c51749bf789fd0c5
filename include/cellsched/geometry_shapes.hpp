// Exact distances from a segment to the obstacle primitives of MODEL.md §3a (box, cylinder,
// triangle) and a bounding-volume hierarchy over triangle meshes. Capsule distances are these
// minus the capsule's radius.
#pragma once

#include <cstdint>
#include <vector>

#include "cellsched/geometry.hpp"

namespace cellsched {

/// A triangle by its three corners.
struct Triangle {
  Vec3 a, b, c;
};

/// Distance from point x to segment [a, b].
double point_segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) noexcept;
/// Distance from point x to the solid triangle t (0 on it).
double point_triangle_distance(const Vec3& x, const Triangle& t) noexcept;
/// Distance from point x to the solid box [−half, half] (0 inside).
double point_box_distance(const Vec3& x, const Vec3& half) noexcept;
/// Distance from segment [p0, p1] to the solid box [−half, half] (0 where they meet).
double segment_box_distance(const Vec3& p0, const Vec3& p1, const Vec3& half) noexcept;
/// Distance from segment [p0, p1] to the solid cylinder about z, radius r, z in [−h, h].
double segment_cylinder_distance(const Vec3& p0, const Vec3& p1, double r, double h) noexcept;
/// Distance from segment [p0, p1] to the solid triangle t (0 where they meet).
double segment_triangle_distance(const Vec3& p0, const Vec3& p1, const Triangle& t) noexcept;

/// Triangles in a hierarchy of axis-aligned boxes, for exact segment distance queries.
class TriangleMesh {
 public:
  /// Builds the hierarchy (median split on the longest axis, up to 4 triangles per leaf).
  explicit TriangleMesh(std::vector<Triangle> triangles);

  /// Distance from segment [p0, p1] to the nearest triangle; stops early once below `enough`.
  double segment_distance(const Vec3& p0, const Vec3& p1, double enough = 0.0) const noexcept;
  /// Whether x is inside a closed shell (MODEL.md §3a): a ray parity test in three directions,
  /// the majority counts.
  bool contains(const Vec3& x) const noexcept;
  /// Shells (triangles connected through shared edges) and how many of them are closed: every
  /// edge shared by exactly two triangles, corners merged where their coordinates are equal.
  int shells() const noexcept { return n_shells_; }
  int closed_shells() const noexcept { return static_cast<int>(closed_.size()); }
  const std::vector<Triangle>& triangles() const noexcept { return triangles_; }
  /// Corners of the box that holds every triangle.
  Vec3 min_corner() const noexcept { return lo_; }
  Vec3 max_corner() const noexcept { return hi_; }

 private:
  struct Node {
    Vec3 centre, half;
    std::int32_t first = 0, count = 0;  ///< leaf: triangles [first, first + count); inner: count 0
    std::int32_t left = -1, right = -1;
  };
  std::int32_t build(std::int32_t first, std::int32_t count);

  /// A closed shell: its triangles and the box that holds them.
  struct Shell {
    std::vector<Triangle> triangles;
    Vec3 lo, hi;
  };
  /// The shells of triangles_ (before the hierarchy reorders them); keeps the closed ones.
  void find_closed_shells();

  std::vector<Triangle> triangles_;
  std::vector<Node> nodes_;
  std::vector<Shell> closed_;
  int n_shells_ = 0;
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
};

}  // namespace cellsched
