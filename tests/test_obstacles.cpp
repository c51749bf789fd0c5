// Static obstacles (MODEL.md §3a): exact segment–shape distances against an independent slow
// method over seeded random cases, the mesh hierarchy against brute force, the continuous check
// against a dense-sampling oracle for every shape and the floor, a thin plate a fast move passes
// between samples, blocked configurations, and the evaluator's n_obst.
//
// CELLSCHED_OBSTACLE_CASES overrides the number of random distance cases (default 100,000).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>

#include "cellsched/collision_obstacles.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/geometry_shapes.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/timeline.hpp"

namespace cellsched {
namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

// ---- Independent slow distances --------------------------------------------------------------

/// Point–segment distance by its own formula (projection, clamped).
double slow_point_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double len2 = d.dot(d);
  double t = len2 > 0 ? (x - a).dot(d) / len2 : 0;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return (x - (a + t * d)).norm();
}

/// Point–triangle by barycentric coordinates of the projection, else the nearest edge.
double slow_point_triangle(const Vec3& x, const Triangle& t) {
  const Vec3 u = t.b - t.a, v = t.c - t.a, w = x - t.a;
  const Vec3 n = u.cross(v);
  const double nn = n.dot(n);
  if (nn > 1e-30) {
    const double beta = w.cross(v).dot(n) / nn, gamma = u.cross(w).dot(n) / nn;
    if (beta >= 0 && gamma >= 0 && beta + gamma <= 1) return std::abs(w.dot(n)) / std::sqrt(nn);
  }
  return std::min({slow_point_segment(x, t.a, t.b), slow_point_segment(x, t.b, t.c),
                   slow_point_segment(x, t.c, t.a)});
}

/// Point–box by clamping the point into the box.
double slow_point_box(const Vec3& x, const Vec3& h) {
  Vec3 c;
  for (int i = 0; i < 3; ++i) c[i] = std::max(-h[i], std::min(h[i], x[i]));
  return (x - c).norm();
}

/// Point–solid cylinder by clamping in cylindrical coordinates.
double slow_point_cylinder(const Vec3& x, double r, double h) {
  const double rho = std::sqrt(x.x() * x.x() + x.y() * x.y());
  const double s = rho > r ? r / rho : 1.0;
  const Vec3 c(x.x() * s, x.y() * s, std::max(-h, std::min(h, x.z())));
  return (x - c).norm();
}

/// Least of a convex function of the segment parameter: 65 samples, then up to 200 bisections of
/// the bracket around the best sample by comparing neighbours (no golden ratio, no shared code).
template <typename F>
double slow_segment_min(const F& f) {
  constexpr int kSamples = 64;
  int best = 0;
  double fb = f(0.0);
  for (int i = 1; i <= kSamples; ++i)
    if (const double fi = f(static_cast<double>(i) / kSamples); fi < fb) fb = fi, best = i;
  double lo = std::max(0, best - 1) / double(kSamples),
         hi = std::min(kSamples, best + 1) / double(kSamples);
  for (int k = 0; k < 200 && hi - lo > 1e-17; ++k) {
    const double m = 0.5 * (lo + hi), e = 1e-3 * (hi - lo);
    if (f(m - e) < f(m + e))
      hi = m + e;
    else
      lo = m - e;
  }
  return std::min(fb, f(0.5 * (lo + hi)));
}

Vec3 random_point(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

/// A random segment: sometimes a point, sometimes parallel to an axis.
std::pair<Vec3, Vec3> random_segment(std::mt19937_64& rng) {
  const Vec3 a = random_point(rng, 1.0);
  Vec3 b = random_point(rng, 1.0);
  switch (rng() % 8) {
    case 0: b = a; break;
    case 1:
      b = a;
      b[rng() % 3] += 0.7;
      break;
    case 2: b = a + 0.01 * (b - a); break;
    default: break;
  }
  return {a, b};
}

constexpr double kDistanceAgreement = 1e-9;

TEST(ShapeDistance, KnownAnswers) {
  const Vec3 h(0.5, 0.25, 0.1);
  EXPECT_DOUBLE_EQ(segment_box_distance(Vec3(-2, 0, 0.6), Vec3(2, 0, 0.6), h), 0.5);
  EXPECT_DOUBLE_EQ(segment_box_distance(Vec3(-2, 0, 0), Vec3(2, 0, 0), h), 0.0);
  EXPECT_NEAR(segment_box_distance(Vec3(1.5, 1.25, 0), Vec3(1.5, 1.25, 3), h), std::sqrt(2.0),
              1e-15);
  EXPECT_NEAR(segment_box_distance(Vec3(1, 0.75, 0), Vec3(0.5, 1.25, 0), h), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(segment_box_distance(Vec3(1.5, 0, 0), Vec3(0, 1.5, 0), h), 0.75 / std::sqrt(2.0),
              1e-15);
  EXPECT_DOUBLE_EQ(segment_cylinder_distance(Vec3(0.7, 0, -3), Vec3(0.7, 0, 3), 0.2, 1), 0.5);
  EXPECT_NEAR(segment_cylinder_distance(Vec3(-1, 0.5, 2), Vec3(1, 0.5, 2), 0.2, 1), std::sqrt(1.09),
              1e-12);
  EXPECT_NEAR(segment_cylinder_distance(Vec3(0.5, 0, 1.4), Vec3(0.5, 0, 3), 0.2, 1), 0.5, 1e-12);
  const Triangle t{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_DOUBLE_EQ(segment_triangle_distance(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), t), 0.0);
  EXPECT_DOUBLE_EQ(segment_triangle_distance(Vec3(-1, 0.2, 0.3), Vec3(2, 0.2, 0.3), t), 0.3);
  EXPECT_NEAR(segment_triangle_distance(Vec3(1, 1, -1), Vec3(1, 1, 1), t), std::sqrt(0.5), 1e-15);
}

TEST(ShapeDistance, AgreesWithSlowMethodOnRandomCases) {
  const int cases = env_int("CELLSCHED_OBSTACLE_CASES", 100000);
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> size(0.01, 0.6);
  for (int k = 0; k < cases; ++k) {
    // Named variables, not a structured binding: clang 14 cannot capture those in a lambda.
    const auto segment = random_segment(rng);
    const Vec3 a = segment.first, b = segment.second;
    const auto at = [&](double s) { return Vec3(a + s * (b - a)); };
    const Vec3 h(size(rng), size(rng), size(rng));
    const double box = segment_box_distance(a, b, h);
    ASSERT_NEAR(box, slow_segment_min([&](double s) { return slow_point_box(at(s), h); }),
                kDistanceAgreement)
        << "box case " << k;
    const double r = size(rng), hz = size(rng);
    const double cyl = segment_cylinder_distance(a, b, r, hz);
    ASSERT_NEAR(cyl, slow_segment_min([&](double s) { return slow_point_cylinder(at(s), r, hz); }),
                kDistanceAgreement)
        << "cylinder case " << k;
    const Triangle t{random_point(rng, 0.8), random_point(rng, 0.8), random_point(rng, 0.8)};
    const double tri = segment_triangle_distance(a, b, t);
    ASSERT_NEAR(tri, slow_segment_min([&](double s) { return slow_point_triangle(at(s), t); }),
                kDistanceAgreement)
        << "triangle case " << k;
    const Vec3 c = random_point(rng, 0.5);
    ASSERT_NEAR(point_segment_distance(c, a, b), slow_point_segment(c, a, b), 1e-12);
  }
}

TEST(TriangleMesh, AgreesWithBruteForce) {
  std::mt19937_64 rng(5);
  std::vector<Triangle> tris;
  for (int i = 0; i < 1500; ++i) {
    const Vec3 c = random_point(rng, 0.6);
    tris.push_back({c, c + random_point(rng, 0.05), c + random_point(rng, 0.05)});
  }
  const TriangleMesh mesh(tris);
  for (int k = 0; k < 2000; ++k) {
    const auto [a, b] = random_segment(rng);
    double brute = 1e300;
    for (const Triangle& t : tris) brute = std::min(brute, segment_triangle_distance(a, b, t));
    ASSERT_EQ(mesh.segment_distance(a, b), brute) << "segment " << k;
  }
}

/// The six faces of the box centre ± half, each an n × n grid of triangle pairs, corners shared
/// exactly (every coordinate from the same integer formula): a closed shell of 12·n² triangles.
std::vector<Triangle> closed_box(const Vec3& centre, const Vec3& half, int n) {
  std::vector<Triangle> tris;
  const auto at = [&](int axis, int i) { return centre[axis] + half[axis] * (2.0 * i / n - 1.0); };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, n})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto p = [&](int di, int dj) {
            Vec3 v;
            v[axis] = at(axis, side);
            v[(axis + 1) % 3] = at((axis + 1) % 3, i + di);
            v[(axis + 2) % 3] = at((axis + 2) % 3, j + dj);
            return v;
          };
          tris.push_back({p(0, 0), p(1, 0), p(1, 1)});
          tris.push_back({p(0, 0), p(1, 1), p(0, 1)});
        }
  return tris;
}

bool in_box(const Vec3& x, const Vec3& centre, const Vec3& half) {
  return ((x - centre).cwiseAbs().array() < half.array()).all();
}

TEST(TriangleMesh, ClosedShellsContainTheirInsideByDenseSampling) {
  // Two overlapping closed boxes (their union is solid, the overlap too) and an open patch.
  const Vec3 c1(0.0, 0.0, 0.0), h1(0.2, 0.1, 0.15), c2(0.15, 0.08, 0.05), h2(0.1, 0.12, 0.1);
  std::vector<Triangle> tris = closed_box(c1, h1, 6);
  const std::vector<Triangle> second = closed_box(c2, h2, 5);
  tris.insert(tris.end(), second.begin(), second.end());
  std::vector<Triangle> patch = closed_box(Vec3(0, 0, 0.5), Vec3(0.1, 0.1, 0.1), 2);
  patch.pop_back();  // one triangle short of closed
  tris.insert(tris.end(), patch.begin(), patch.end());
  const TriangleMesh mesh(tris);
  EXPECT_EQ(mesh.shells(), 3);
  EXPECT_EQ(mesh.closed_shells(), 2);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-0.35, 0.35), z(-0.3, 0.65);
  int inside = 0;
  for (int k = 0; k < 200000; ++k) {
    const Vec3 x(u(rng), u(rng), z(rng));
    const bool oracle = in_box(x, c1, h1) || in_box(x, c2, h2);
    ASSERT_EQ(mesh.contains(x), oracle) << x.transpose();
    inside += oracle;
  }
  EXPECT_GT(inside, 10000);
  // Points on the grid lines and corners of the faces (rays from there meet edges often).
  for (int i = 0; i <= 12; ++i)
    for (int j = 0; j <= 12; ++j) {
      const Vec3 x = c1 + Vec3(h1.x() * (i / 6.0 - 1), h1.y() * (j / 6.0 - 1), 0.0) * 0.999;
      EXPECT_EQ(mesh.contains(x), true) << x.transpose();
    }
}

TEST(Obstacle, ACapsuleInsideAClosedMeshTouchesItInsideAnOpenOneNot) {
  Obstacle o;
  o.name = "solid";
  o.kind = ShapeKind::mesh;
  o.pose = make_pose(Vec3(0.5, 0.2, 0.3), Vec3(0.3, -0.2, 0.9));
  std::vector<Triangle> tris = closed_box(Vec3::Zero(), Vec3(0.2, 0.15, 0.1), 4);
  o.mesh = std::make_shared<const TriangleMesh>(tris);
  const Capsule inside{o.pose * Vec3(-0.05, 0, 0), o.pose * Vec3(0.05, 0.02, 0), 0.03};
  const Capsule outside{o.pose * Vec3(-0.05, 0, 0.3), o.pose * Vec3(0.05, 0.02, 0.3), 0.03};
  EXPECT_LE(o.distance(inside), 0.0);
  EXPECT_NEAR(o.distance(outside), 0.3 - 0.1 - 0.03, 1e-12);
  tris.erase(tris.begin() + 7);
  o.mesh = std::make_shared<const TriangleMesh>(tris);
  EXPECT_EQ(o.mesh->closed_shells(), 0);
  EXPECT_GT(o.distance(inside), 0.0);  // an open mesh is a surface
  EXPECT_NEAR(o.distance(outside), 0.3 - 0.1 - 0.03, 1e-12);
  // Dense oracle: capsules at random inside and around the closed box, in the obstacle's frame.
  o.mesh = std::make_shared<const TriangleMesh>(closed_box(Vec3::Zero(), Vec3(0.2, 0.15, 0.1), 4));
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int k = 0; k < 20000; ++k) {
    const Vec3 a(u(rng), u(rng), u(rng)), b = a + 0.05 * Vec3(u(rng), u(rng), u(rng));
    const Capsule c{o.pose * a, o.pose * b, 0.01};
    const double solid = segment_box_distance(a, b, Vec3(0.2, 0.15, 0.1)) - c.radius;
    const double mine = o.distance(c);
    ASSERT_EQ(mine <= 0, solid <= 0) << k;
    if (solid > 0) {
      ASSERT_NEAR(mine, solid, 1e-12) << k;
    }
  }
}

TEST(TriangleMesh, TheFixtureMeshIsSolid) {
  const Cell cell = io::load_cell(std::string(CELLSCHED_SOURCE_DIR) + "/configs/fixture_cell.json");
  const auto it = std::find_if(cell.environment.obstacles.begin(), cell.environment.obstacles.end(),
                               [](const Obstacle& o) { return o.kind == ShapeKind::mesh; });
  ASSERT_NE(it, cell.environment.obstacles.end());
  const TriangleMesh& mesh = *it->mesh;
  std::printf("fixture.stl: %d shells, %d closed\n", mesh.shells(), mesh.closed_shells());
  EXPECT_EQ(mesh.closed_shells(), mesh.shells());
}

// ---- The continuous check against the dense oracle --------------------------------------------

Obstacle make_obstacle(const std::string& name, ShapeKind kind, const Vec3& xyz,
                       const Vec3& rpy = Vec3::Zero()) {
  Obstacle o;
  o.name = name;
  o.kind = kind;
  o.pose = make_pose(xyz, rpy);
  o.size = Vec3(0.3, 0.08, 0.12);
  o.radius = 0.06;
  o.length = 0.25;
  return o;
}

/// A small mesh: a box of 12 triangles made 10 × finer (1200 triangles), 0.2 m wide; closed, so
/// solid (MODEL.md §3a).
std::shared_ptr<const TriangleMesh> grid_box_mesh() {
  std::vector<Triangle> tris;
  constexpr int n = 10;
  const double s = 0.1, step = 2 * s / n;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-s, s})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto p = [&](int di, int dj) {
            Vec3 v;
            v[axis] = side;
            v[(axis + 1) % 3] = -s + (i + di) * step;
            v[(axis + 2) % 3] = -s + (j + dj) * step;
            return v;
          };
          tris.push_back({p(0, 0), p(1, 0), p(1, 1)});
          tris.push_back({p(0, 0), p(1, 1), p(0, 1)});
        }
  return std::make_shared<const TriangleMesh>(std::move(tris));
}

/// A facing-pumas cell with one obstacle of each shape between the robots, and a floor.
Cell obstacle_cell(std::uint64_t seed, double clearance) {
  Cell cell = generate_cell(8, seed, "facing");
  cell.collision.clearance = clearance;
  Environment& env = cell.environment;
  env.obstacles.push_back(make_obstacle("box", ShapeKind::box, {0.6, 0.3, 0.75}, {0.3, 0.2, 0.5}));
  env.obstacles.push_back(make_obstacle("sphere", ShapeKind::sphere, {0.6, -0.3, 0.8}));
  env.obstacles.push_back(make_obstacle("capsule", ShapeKind::capsule, {0.4, 0, 0.95}, {1, 0, 0}));
  env.obstacles.push_back(
      make_obstacle("cylinder", ShapeKind::cylinder, {0.8, 0.1, 0.9}, {0, 1.2, 0}));
  Obstacle mesh = make_obstacle("mesh", ShapeKind::mesh, {0.6, 0.0, 1.05});
  mesh.mesh = grid_box_mesh();
  env.obstacles.push_back(mesh);
  env.has_floor = true;
  env.floor_z = 0.3;
  return cell;
}

Chromosome random_chromosome(int n, std::mt19937_64& rng) {
  Chromosome c;
  for (int i = 0; i < n; ++i) c.seq.push_back(i);
  std::shuffle(c.seq.begin(), c.seq.end(), rng);
  for (int i = 0; i < n; ++i) c.cfg.push_back(static_cast<std::uint8_t>(rng() % 8));
  for (int i = 0; i < n - 2; ++i) c.split.push_back(static_cast<std::uint8_t>(rng() % 2));
  return c;
}

/// Least gap − clearance of interval iv to obstacle o, sampled every dt by kinematics.
double dense_gap(const Problem& problem, int robot, const TimelineInterval& iv, int o, double dt) {
  const Robot& r = problem.cell().robots[robot];
  double least = 1e300;
  const int steps = iv.is_static() ? 0 : static_cast<int>(std::ceil((iv.end - iv.start) / dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(iv.end, iv.start + k * dt);
    const auto p = world_link_points_at(problem, robot, iv, t);
    least = std::min(least, problem.cell().environment.arm_gap(o, p, r.model.link_radius));
  }
  return least - problem.cell().collision.clearance;
}

TEST(ObstacleChecker, NeverMissesOracleContactsNorReportsBeyondTheMargin) {
  int contacts = 0, free_pairs = 0;
  for (std::uint64_t seed : {1u, 2u}) {
    for (double clearance : {0.0, 0.02}) {
      const Problem problem(obstacle_cell(seed, clearance));
      const CollisionChecker checker(problem);
      const ObstacleChecker obstacles(problem, checker);
      const int n_obst = problem.cell().environment.count();
      std::mt19937_64 rng(seed * 31 + 7);
      for (int k = 0; k < 4; ++k) {
        const Schedule s = decode(problem, random_chromosome(problem.n_tasks(), rng));
        const std::vector<Timeline> tl = build_timelines(problem, s);
        for (int b = 0; b < 2; ++b) {
          for (const TimelineInterval& iv : tl[b]) {
            int touched = 0;
            for (int o = 0; o < n_obst; ++o) {
              const double gap = dense_gap(problem, b, iv, o, 2e-4);
              const bool fast = obstacles.touches(b, iv, o);
              touched += fast;
              EXPECT_TRUE(gap >= 0 || fast) << "missed contact with " << o << " seed " << seed;
              EXPECT_TRUE(!fast || gap < 2e-3) << "reported contact beyond the margin, " << o;
              (fast ? contacts : free_pairs) += 1;
            }
            EXPECT_EQ(obstacles.interval_count(b, iv.from, iv.to), touched);
          }
        }
      }
    }
  }
  std::printf("obstacle pairs: %d in contact, %d free\n", contacts, free_pairs);
  EXPECT_GT(contacts, 20);  // the cell is built so that many intervals touch something
  EXPECT_GT(free_pairs, 20);
}

TEST(ObstacleChecker, FindsAThinPlateAFastMovePassesBetweenSamples) {
  Cell cell = generate_cell(8, 4, "facing");
  const Problem plain(cell);
  const RobotTables& tab = plain.robot(0);
  // The first move whose tool, sampled at five instants, misses a 1 mm plate across its path at
  // 0.53 τ: the plate's normal is the tool's direction of motion there.
  for (int a = 0; a < tab.home_node(); ++a) {
    for (int b = 0; b < tab.home_node(); ++b) {
      if (!tab.valid[a] || !tab.valid[b] || a / 8 == b / 8) continue;
      const double tau = tab.tau(a, b);
      const TimelineInterval iv{0.0, tau, a, b};
      const Vec3 p = world_link_points_at(plain, 0, iv, 0.53 * tau)[5];
      const Vec3 v = world_link_points_at(plain, 0, iv, 0.53 * tau + 1e-4)[5] - p;
      if (v.norm() < 1e-5) continue;
      const Vec3 n = v.normalized();
      Obstacle plate;
      plate.name = "plate";
      plate.kind = ShapeKind::box;
      plate.size = Vec3(0.05, 0.05, 0.001);
      plate.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n).toRotationMatrix();
      plate.pose.translation() = p + 0.0 * n;
      Cell with = cell;
      with.environment.obstacles = {plate};
      const Problem problem(with);
      if (!problem.robot(0).valid[a] || !problem.robot(0).valid[b]) continue;
      bool sampled = false;
      for (int k = 0; k <= 4; ++k)
        sampled = sampled || problem.cell().environment.arm_gap(
                                 0, world_link_points_at(problem, 0, iv, k * tau / 4),
                                 with.robots[0].model.link_radius) < 0;
      if (sampled) continue;
      const CollisionChecker checker(problem);
      const ObstacleChecker obstacles(problem, checker);
      double t_contact = -1;
      EXPECT_TRUE(obstacles.touches(0, iv, 0, &t_contact));
      EXPECT_LT(dense_gap(problem, 0, iv, 0, 1e-5), 0.0);
      EXPECT_GT(t_contact, 0.0);
      return;
    }
  }
  FAIL() << "no move found that five samples pass through the plate";
}

TEST(ObstacleChecker, BlockedConfigurationsAreNotValid) {
  Cell cell = generate_cell(6, 2, "facing");
  const Problem plain(cell);
  // A big sphere around task 0's point blocks every configuration there (the tool touches it).
  Obstacle ball = make_obstacle("ball", ShapeKind::sphere, cell.tasks[0].xyz);
  ball.radius = 0.03;  // the forearm (radius 0.05) ends 0.1 m from the TCP: 2 cm clear
  cell.environment.obstacles = {ball};
  const Problem blocked(cell);
  for (int b = 0; b < 2; ++b)
    for (int k = 0; k < 8; ++k) {
      EXPECT_FALSE(blocked.robot(b).valid[k]);
      EXPECT_EQ(blocked.robot(b).blocked_by[k], plain.robot(b).valid[k] ? 0 : -1);
    }
  // The workpiece the tool works on: with tool_may_touch the tool may be in it.
  cell.environment.obstacles[0].tool_may_touch = true;
  const Problem allowed(cell);
  for (int b = 0; b < 2; ++b)
    for (int k = 0; k < 8; ++k) EXPECT_EQ(allowed.robot(b).valid[k], plain.robot(b).valid[k]);
}

TEST(BatchEvaluator, CountsObstacleCollisionsInTheObjective) {
  const Problem problem(obstacle_cell(2, 0.0));
  const BatchEvaluator eval(problem);
  std::mt19937_64 rng(3);
  int with_obstacles = 0;
  std::vector<Chromosome> batch;
  for (int k = 0; k < 200; ++k) batch.push_back(random_chromosome(problem.n_tasks(), rng));
  std::vector<Evaluation> one(batch.size());
  eval.evaluate(batch, one);
  for (std::size_t k = 0; k < batch.size(); ++k) {
    const Evaluation& e = one[k];
    const Evaluation es = eval.evaluate(decode(problem, batch[k]));
    EXPECT_EQ(e.obstacle_collisions, es.obstacle_collisions);
    EXPECT_EQ(e.objective, es.objective);
    EXPECT_EQ(e.objective, eval.objective(e.cycle_time, e.penalties()));
    with_obstacles += e.obstacle_collisions > 0;
  }
  EXPECT_GT(with_obstacles, 10);
  // Two threads on a fresh evaluator (memo filled concurrently) agree with one thread.
  const BatchEvaluator fresh(problem);
  std::vector<std::vector<Evaluation>> got(2, std::vector<Evaluation>(batch.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) threads.emplace_back([&, t] { fresh.evaluate(batch, got[t]); });
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < batch.size(); ++k) {
      EXPECT_EQ(got[t][k].objective, one[k].objective);
      EXPECT_EQ(got[t][k].obstacle_collisions, one[k].obstacle_collisions);
    }
}

}  // namespace
}  // namespace cellsched
