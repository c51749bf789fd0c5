// Capsule–mesh distance: our TriangleMesh (AABB tree, exact) against FCL 0.7's BVHModel<OBBRSS>
// on configs/meshes/fixture.stl (1,344 triangles), 20,000 seeded capsules of radius 3 cm, time per
// query and the largest difference. Not part of the CMake build (FCL is no dependency of cellsched);
// needs libfcl-dev. From the source directory:
//   g++ -std=c++20 -O2 -DNDEBUG -Iinclude -I/usr/include/eigen3 bench/fcl_mesh_compare.cpp \
//       src/geometry_shapes.cpp src/geometry.cpp -lfcl -lccd -o fcl_mesh_compare && ./fcl_mesh_compare
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>
#include <cstring>
#include <fcl/fcl.h>
#include "cellsched/geometry_shapes.hpp"
using namespace cellsched;
int main() {
  std::ifstream in("configs/meshes/fixture.stl", std::ios::binary);
  std::string b((std::istreambuf_iterator<char>(in)), {});
  uint32_t n; std::memcpy(&n, b.data() + 80, 4);
  std::vector<Triangle> tris(n);
  for (uint32_t i = 0; i < n; ++i) { float v[12]; std::memcpy(v, b.data() + 84 + 50 * i, 48);
    tris[i] = {Vec3(v[3], v[4], v[5]) * 1e-3, Vec3(v[6], v[7], v[8]) * 1e-3, Vec3(v[9], v[10], v[11]) * 1e-3}; }
  const TriangleMesh mesh(tris);
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel();
  for (auto& t : tris) model->addTriangle(t.a, t.b, t.c);
  model->endModel();
  fcl::CollisionObjectd mobj(model, fcl::Transform3d::Identity());
  std::mt19937_64 rng(1); std::uniform_real_distribution<double> u(-0.4, 0.4);
  const int K = 20000; const double r = 0.03;
  std::vector<std::pair<Vec3, Vec3>> segs;
  for (int k = 0; k < K; ++k) { Vec3 a(u(rng), u(rng), u(rng) + 0.1), d(u(rng), u(rng), u(rng)); segs.push_back({a, a + 0.5 * d}); }
  double own_sum = 0, fcl_sum = 0, maxdiff = 0;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<double> own(K);
  for (int k = 0; k < K; ++k) own[k] = std::max(0.0, mesh.segment_distance(segs[k].first, segs[k].second) - r);
  auto t1 = std::chrono::steady_clock::now();
  std::vector<double> fc(K);
  for (int k = 0; k < K; ++k) {
    const Vec3 a = segs[k].first, c = segs[k].second, mid = 0.5 * (a + c), ax = c - a;
    auto cap = std::make_shared<fcl::Capsuled>(r, ax.norm());
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), ax.normalized()).toRotationMatrix();
    tf.translation() = mid;
    fcl::CollisionObjectd cobj(cap, tf);
    fcl::DistanceRequestd req; fcl::DistanceResultd res;
    fcl::distance(&cobj, &mobj, req, res);
    fc[k] = std::max(0.0, res.min_distance);
  }
  auto t2 = std::chrono::steady_clock::now();
  int disagree = 0;
  for (int k = 0; k < K; ++k) { double d = std::abs(own[k] - fc[k]); maxdiff = std::max(maxdiff, d); disagree += d > 1e-6; }
  std::printf("%u triangles, %d capsule queries: own %.2f us/query, FCL %.2f us/query; |own - FCL| max %.3g m, %d above 1e-6 m\n",
    n, K, 1e6 * std::chrono::duration<double>(t1 - t0).count() / K, 1e6 * std::chrono::duration<double>(t2 - t1).count() / K, maxdiff, disagree);
}
