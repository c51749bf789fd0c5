// Tests of poses and the segment/capsule distance (MODEL.md §1, §3): hand-computed cases,
// symmetries, and two independent oracles for the segment distance (dense sampling, and a
// golden-section search over the convex distance function).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "cellsched/geometry.hpp"

using namespace cellsched;

namespace {

constexpr double kPi = std::numbers::pi;
/// Agreement for closed-form cases (metres or matrix entries).
constexpr double kExact = 1e-12;
/// Agreement with the golden-section oracle, which converges to ~1e-10 relative.
constexpr double kOracleTol = 1e-9;

Vec3 random_point(std::mt19937_64& rng, double half_width) {
  std::uniform_real_distribution<double> u(-half_width, half_width);
  return {u(rng), u(rng), u(rng)};
}

/// Closest point of segment [a, b] to x (exact projection, clamped).
Vec3 closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& x) {
  const Vec3 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return a;
  return a + std::clamp((x - a).dot(d) / len2, 0.0, 1.0) * d;
}

/// Oracle 1: minimum over an n × n grid of points on both segments (an upper bound on the true
/// distance, within half a grid step on each segment).
double brute_force_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, int n) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = p0 + (p1 - p0) * (static_cast<double>(i) / n);
    for (int j = 0; j <= n; ++j) {
      const Vec3 q = q0 + (q1 - q0) * (static_cast<double>(j) / n);
      best = std::min(best, (p - q).squaredNorm());
    }
  }
  return std::sqrt(best);
}

/// Oracle 2: g(s) = dist(p(s), segment Q) is convex in s; minimise it by golden-section search.
double golden_section_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  auto g = [&](double s) {
    const Vec3 p = p0 + s * (p1 - p0);
    return (p - closest_on_segment(q0, q1, p)).norm();
  };
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double lo = 0.0, hi = 1.0;
  double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  double g1 = g(x1), g2 = g(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    if (g1 <= g2) {
      hi = x2;
      x2 = x1;
      g2 = g1;
      x1 = hi - phi * (hi - lo);
      g1 = g(x1);
    } else {
      lo = x1;
      x1 = x2;
      g1 = g2;
      x2 = lo + phi * (hi - lo);
      g2 = g(x2);
    }
  }
  return std::min({g(0.0), g(1.0), g1, g2, g(0.5 * (lo + hi))});
}

/// All four symmetric forms of a segment pair (swap the segments, reverse each).
void expect_symmetric(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, double tol) {
  const double d = segment_distance(p0, p1, q0, q1);
  EXPECT_NEAR(segment_distance(q0, q1, p0, p1), d, tol);
  EXPECT_NEAR(segment_distance(p1, p0, q0, q1), d, tol);
  EXPECT_NEAR(segment_distance(p0, p1, q1, q0), d, tol);
  EXPECT_NEAR(segment_distance(q1, q0, p1, p0), d, tol);
}

Mat3 rx(double a) {
  Mat3 r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Mat3 ry(double a) {
  Mat3 r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Mat3 rz(double a) {
  Mat3 r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Segment distance: hand-computed cases.

TEST(SegmentDistance, CrossingAndSkew) {
  // Crossing in a plane: distance 0.
  EXPECT_NEAR(segment_distance({-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}), 0.0, kExact);
  // Skew, interiors closest: the common perpendicular has length 2.
  EXPECT_NEAR(segment_distance({-1, 0, 0}, {1, 0, 0}, {0, -1, 2}, {0, 1, 2}), 2.0, kExact);
  // Skew, lines' closest points outside one segment: clamp to an endpoint.
  // Q runs along y at x = 3, z = 1; closest to P = [(−1,0,0), (1,0,0)] is (1,0,0) ↔ (3,0,1).
  EXPECT_NEAR(segment_distance({-1, 0, 0}, {1, 0, 0}, {3, -1, 1}, {3, 1, 1}), std::sqrt(5.0),
              kExact);
  // Both clamped: endpoint to endpoint.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {2, 3, 0}), std::sqrt(2.0), kExact);
  // T-junction: an endpoint touching the other segment's interior.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {1, 5, 0}), 0.0, kExact);
  expect_symmetric({-1, 0, 0}, {1, 0, 0}, {3, -1, 1}, {3, 1, 1}, kExact);
  expect_symmetric({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {2, 3, 0}, kExact);
}

TEST(SegmentDistance, ParallelCases) {
  // Parallel, overlapping in projection: the line distance.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {4, 0, 0}, {1, 3, 0}, {2, 3, 0}), 3.0, kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {4, 0, 0}, {2, 3, 4}, {-1, 3, 4}), 5.0,
              kExact);  // antiparallel
  // Parallel, disjoint in projection: the gap between the near endpoints.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {3, 1, 0}, {5, 1, 0}), std::sqrt(5.0), kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {-5, 1, 0}, {-3, 1, 0}), std::sqrt(10.0),
              kExact);
  expect_symmetric({0, 0, 0}, {4, 0, 0}, {1, 3, 0}, {2, 3, 0}, kExact);
  expect_symmetric({0, 0, 0}, {1, 0, 0}, {3, 1, 0}, {5, 1, 0}, kExact);
}

TEST(SegmentDistance, CollinearCases) {
  // Overlapping: 0. Touching at one endpoint: 0. Disjoint: the gap.
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {3, 0, 0}), 0.0, kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {3, 0, 0}, {1, 0, 0}), 0.0, kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {0.5, 0, 0}, {1.5, 0, 0}), 0.0,
              kExact);  // contained
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {2, 0, 0}, {4, 0, 0}), 0.0, kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}), std::sqrt(3.0), kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {-3, 0, 0}, {-2, 0, 0}), 2.0, kExact);
  expect_symmetric({0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}, kExact);
  expect_symmetric({0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {3, 0, 0}, kExact);
}

TEST(SegmentDistance, ZeroLengthSegments) {
  // Point–point.
  EXPECT_NEAR(segment_distance({1, 2, 3}, {1, 2, 3}, {4, 6, 3}, {4, 6, 3}), 5.0, kExact);
  EXPECT_NEAR(segment_distance({1, 2, 3}, {1, 2, 3}, {1, 2, 3}, {1, 2, 3}), 0.0, kExact);
  // Point–segment: interior projection, and beyond each end.
  EXPECT_NEAR(segment_distance({1, 1, 0}, {1, 1, 0}, {0, 0, 0}, {2, 0, 0}), 1.0, kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, 1, 0}), 1.0, kExact);
  EXPECT_NEAR(segment_distance({-3, 4, 0}, {-3, 4, 0}, {0, 0, 0}, {2, 0, 0}), 5.0, kExact);
  EXPECT_NEAR(segment_distance({0, 0, 0}, {2, 0, 0}, {5, 4, 0}, {5, 4, 0}), 5.0, kExact);
  // A point on the segment.
  EXPECT_NEAR(segment_distance({0.5, 0, 0}, {0.5, 0, 0}, {0, 0, 0}, {2, 0, 0}), 0.0, kExact);
  expect_symmetric({1, 1, 0}, {1, 1, 0}, {0, 0, 0}, {2, 0, 0}, kExact);
  expect_symmetric({-3, 4, 0}, {-3, 4, 0}, {0, 0, 0}, {2, 0, 0}, kExact);
  // Tiny but non-zero segment behaves as its point.
  EXPECT_NEAR(segment_distance({1, 1, 0}, {1, 1, 1e-14}, {0, 0, 0}, {2, 0, 0}), 1.0, 1e-12);
}

TEST(SegmentDistance, NearlyParallel) {
  // Q tilted by ε against P; the exact answer is known in closed form for each case.
  for (double eps : {1e-3, 1e-6, 1e-8, 1e-10, 1e-13, 1e-16, 0.0}) {
    // P along x from 0 to 1; Q from (0.25, 1, 0) to (0.75, 1 + ε, 0): the nearest pair is Q's
    // start and P's interior, distance 1.
    EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {0.25, 1, 0}, {0.75, 1 + eps, 0}), 1.0,
                1e-12)
        << eps;
    // Same with a z offset and Q pointing the other way.
    EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {0.75, 1 + eps, 2}, {0.25, 1, 2}),
                std::sqrt(5.0), 1e-12)
        << eps;
    // Disjoint in projection: endpoint gap (1 − 0) along x... P = [0, 1], Q starts at x = 2.
    const double gap = std::hypot(1.0, 1.0);
    EXPECT_NEAR(segment_distance({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1 + eps, 0}), gap, 1e-12)
        << eps;
    // Long segments, large coordinates.
    EXPECT_NEAR(segment_distance({100, 0, 0}, {200, 0, 0}, {120, 0.5, 0}, {180, 0.5 + eps, 0}), 0.5,
                1e-9)
        << eps;
  }
}

// ---------------------------------------------------------------------------------------------
// Segment distance: random cases against the oracles.

TEST(SegmentDistance, RandomSegmentsMatchBruteForceSampling) {
  constexpr int kGrid = 300;
  std::mt19937_64 rng(271828);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p0 = random_point(rng, 1.0), p1 = random_point(rng, 1.0);
    const Vec3 q0 = random_point(rng, 1.0), q1 = random_point(rng, 1.0);
    const double fast = segment_distance(p0, p1, q0, q1);
    const double brute = brute_force_distance(p0, p1, q0, q1, kGrid);
    // Half a grid step on each segment bounds how far the best sample can be from the optimum.
    const double sampling_error = 0.5 * ((p1 - p0).norm() + (q1 - q0).norm()) / kGrid;
    EXPECT_LE(fast, brute + kExact) << "case " << i;
    EXPECT_LE(brute - fast, sampling_error) << "case " << i;
  }
}

TEST(SegmentDistance, RandomSegmentsMatchGoldenSectionOracle) {
  std::mt19937_64 rng(314159);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < 30000; ++i) {
    Vec3 p0 = random_point(rng, 2.0), p1 = random_point(rng, 2.0);
    Vec3 q0 = random_point(rng, 2.0), q1 = random_point(rng, 2.0);
    // Angles from 1e-2 down to 1e-14 rad for the nearly parallel cases.
    const double tilt = std::pow(10.0, -2.0 - 12.0 * u01(rng));
    switch (i % 6) {
      case 1:  // nearly parallel
        q1 = q0 + (p1 - p0) * (0.2 + u01(rng)) + random_point(rng, tilt);
        break;
      case 5:  // nearly parallel and nearly touching, overlapping in projection
        q0 = p0 + (p1 - p0) * (0.5 * u01(rng)) + random_point(rng, 1e-9);
        q1 = q0 + (p1 - p0) * (0.3 + u01(rng)) + random_point(rng, tilt);
        break;
      case 2:  // exactly parallel, possibly antiparallel
        q1 = q0 + (p1 - p0) * (u01(rng) - 0.5) * 3.0;
        break;
      case 3:  // zero-length first segment
        p1 = p0;
        break;
      case 4:  // short segments
        p1 = p0 + random_point(rng, 1e-3);
        q1 = q0 + random_point(rng, 1e-3);
        break;
      default: break;
    }
    const double fast = segment_distance(p0, p1, q0, q1);
    const double oracle = golden_section_distance(p0, p1, q0, q1);
    ASSERT_TRUE(std::isfinite(fast));
    EXPECT_NEAR(fast, oracle, kOracleTol) << "case " << i;
    EXPECT_NEAR(segment_distance(q1, q0, p1, p0), fast, 1e-12) << "case " << i;
  }
}

TEST(SegmentDistance, TranslationAndRotationInvariance) {
  std::mt19937_64 rng(99);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p0 = random_point(rng, 1.0), p1 = random_point(rng, 1.0);
    const Vec3 q0 = random_point(rng, 1.0), q1 = random_point(rng, 1.0);
    const Vec3 shift = random_point(rng, 3.0);
    const Mat3 r = rotation_from_rpy(shift.x(), shift.y() / 2.0, shift.z());
    const double d = segment_distance(p0, p1, q0, q1);
    EXPECT_NEAR(segment_distance(r * p0 + shift, r * p1 + shift, r * q0 + shift, r * q1 + shift), d,
                1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Capsules.

TEST(CapsuleDistance, SurfaceDistanceSubtractsBothRadii) {
  const Capsule a{{0, 0, 0}, {1, 0, 0}, 0.1};
  const Capsule b{{0.5, 1, 0}, {0.5, 1, 1}, 0.2};
  EXPECT_NEAR(capsule_distance(a, b), 1.0 - 0.3, kExact);
  EXPECT_NEAR(capsule_distance(b, a), 1.0 - 0.3, kExact);
  // Overlap is negative.
  const Capsule c{{0.5, 0.25, -1}, {0.5, 0.25, 1}, 0.2};
  EXPECT_NEAR(capsule_distance(a, c), 0.25 - 0.3, kExact);
  EXPECT_LT(capsule_distance(a, c), 0.0);
  // Just touching.
  const Capsule d{{0, 0.3, 0}, {1, 0.3, 0}, 0.2};
  EXPECT_NEAR(capsule_distance(a, d), 0.0, kExact);
  // Zero-length capsules are spheres.
  const Capsule s1{{0, 0, 0}, {0, 0, 0}, 0.5}, s2{{3, 4, 0}, {3, 4, 0}, 1.5};
  EXPECT_NEAR(capsule_distance(s1, s2), 3.0, kExact);
  EXPECT_NEAR(capsule_distance(s1, a), -0.6, kExact);  // sphere centre on a's axis
}

// ---------------------------------------------------------------------------------------------
// Roll / pitch / yaw.

TEST(Rpy, ConventionIsRzRyRx) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 1000; ++i) {
    const double r = u(rng), p = u(rng), y = u(rng);
    const Mat3 expect = rz(y) * ry(p) * rx(r);
    EXPECT_LT((rotation_from_rpy(r, p, y) - expect).cwiseAbs().maxCoeff(), kExact);
  }
  // Fixed-axis reading: roll about world x first. rpy (90°, 0, 0) maps y to z.
  EXPECT_LT((rotation_from_rpy(kPi / 2, 0, 0) * Vec3::UnitY() - Vec3::UnitZ()).norm(), kExact);
  // Yaw 90° maps x to y; pitch 90° maps z to x.
  EXPECT_LT((rotation_from_rpy(0, 0, kPi / 2) * Vec3::UnitX() - Vec3::UnitY()).norm(), kExact);
  EXPECT_LT((rotation_from_rpy(0, kPi / 2, 0) * Vec3::UnitZ() - Vec3::UnitX()).norm(), kExact);
  // MODEL.md's default task orientation rpy (180°, 0, 0): the tool z axis points straight down.
  EXPECT_LT((rotation_from_rpy(kPi, 0, 0) * Vec3::UnitZ() + Vec3::UnitZ()).norm(), kExact);
  // make_pose carries translation and rotation.
  const Pose pose = make_pose(Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3));
  EXPECT_LT((pose.translation() - Vec3(1, 2, 3)).norm(), 0.0 + kExact);
  EXPECT_LT((pose.linear() - rotation_from_rpy(0.1, 0.2, 0.3)).cwiseAbs().maxCoeff(), kExact);
}

TEST(Rpy, RoundTripAwayFromGimbalLock) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi), up(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 20000; ++i) {
    const double r = u(rng), p = up(rng), y = u(rng);
    const Vec3 back = rpy_from_rotation(rotation_from_rpy(r, p, y));
    EXPECT_NEAR(std::remainder(back.x() - r, 2 * kPi), 0.0, 1e-9);
    EXPECT_NEAR(back.y() - p, 0.0, 1e-9);
    EXPECT_NEAR(std::remainder(back.z() - y, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(Rpy, RotationRoundTripEverywhereIncludingGimbalLock) {
  // rpy_from_rotation need not return the same angles at pitch ±90°, but it must return angles
  // that rebuild the same rotation, with pitch in [−π/2, π/2].
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  const double pitches[] = {kPi / 2,        -kPi / 2,       kPi / 2 - 1e-13, -kPi / 2 + 1e-11,
                            kPi / 2 - 1e-9, kPi / 2 - 1e-7, -kPi / 2 + 1e-5, 0.0};
  for (int i = 0; i < 4000; ++i) {
    const double p = i % 2 ? pitches[(i / 2) % std::size(pitches)] : u(rng) / 2.0;
    const Mat3 rot = rotation_from_rpy(u(rng), p, u(rng));
    const Vec3 rpy = rpy_from_rotation(rot);
    ASSERT_TRUE(rpy.allFinite());
    EXPECT_LE(std::abs(rpy.y()), kPi / 2);
    EXPECT_LT((rotation_from_rpy(rpy.x(), rpy.y(), rpy.z()) - rot).cwiseAbs().maxCoeff(), 1e-9)
        << "pitch " << p;
  }
  // Random rotation matrices (not built from rpy) too.
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Quaterniond qn = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Mat3 rot = qn.toRotationMatrix();
    const Vec3 rpy = rpy_from_rotation(rot);
    EXPECT_LT((rotation_from_rpy(rpy.x(), rpy.y(), rpy.z()) - rot).cwiseAbs().maxCoeff(), 1e-12);
  }
}
