#include "obstacles.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

namespace cellsched::io {

namespace {

/// Keys of an obstacle entry that name its shape (exactly one of them is given).
constexpr std::string_view kShapes[] = {"box", "sphere", "capsule", "cylinder", "mesh"};
constexpr std::size_t kStlHeaderBytes = 84;
constexpr std::size_t kStlTriangleBytes = 50;

std::string stl_where(const std::string& path) { return "STL file " + path + ": "; }

/// A finite vertex, or an error naming the triangle.
Vec3 checked_vertex(const float* v, const std::string& path, std::size_t triangle, const Node& at) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v[i]))
      at.fail(stl_where(path) + "triangle " + std::to_string(triangle) +
              " has a vertex that is not a finite number");
  return {v[0], v[1], v[2]};
}

std::vector<Triangle> read_binary_stl(const std::string& bytes, const std::string& path,
                                      const Node& at) {
  if (bytes.size() < kStlHeaderBytes)
    at.fail(stl_where(path) + "truncated: " + std::to_string(bytes.size()) +
            " bytes, a binary STL has at least 84");
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  if (count > kMaxMeshTriangles)
    at.fail(stl_where(path) + std::to_string(count) + " triangles, at most " +
            std::to_string(kMaxMeshTriangles));
  if (count == 0) at.fail(stl_where(path) + "no triangles");
  const std::size_t need = kStlHeaderBytes + std::size_t{count} * kStlTriangleBytes;
  if (bytes.size() < need)
    at.fail(stl_where(path) + "truncated: " + std::to_string(count) + " triangles need " +
            std::to_string(need) + " bytes, the file has " + std::to_string(bytes.size()) +
            " (triangle " + std::to_string((bytes.size() - kStlHeaderBytes) / kStlTriangleBytes) +
            " is incomplete)");
  std::vector<Triangle> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    float v[12];
    std::memcpy(v, bytes.data() + kStlHeaderBytes + i * kStlTriangleBytes, sizeof v);
    out[i] = {checked_vertex(v + 3, path, i, at), checked_vertex(v + 6, path, i, at),
              checked_vertex(v + 9, path, i, at)};
  }
  return out;
}

std::vector<Triangle> read_ascii_stl(const std::string& text, const std::string& path,
                                     const Node& at) {
  std::istringstream in(text);
  std::vector<Triangle> out;
  std::vector<Vec3> corners;
  std::string word;
  while (in >> word) {
    if (word != "vertex") continue;
    std::string xs[3];
    in >> xs[0] >> xs[1] >> xs[2];
    float v[3];
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      v[k] = std::strtof(xs[k].c_str(), &end);
      if (xs[k].empty() || *end != '\0')
        at.fail(stl_where(path) + "triangle " + std::to_string(out.size()) +
                ": expected three numbers after \"vertex\"");
    }
    corners.push_back(checked_vertex(v, path, out.size(), at));
    if (corners.size() == 3) {
      out.push_back({corners[0], corners[1], corners[2]});
      corners.clear();
      if (out.size() > kMaxMeshTriangles)
        at.fail(stl_where(path) + "more than " + std::to_string(kMaxMeshTriangles) + " triangles");
    }
  }
  if (!corners.empty())
    at.fail(stl_where(path) + "truncated: triangle " + std::to_string(out.size()) + " has " +
            std::to_string(corners.size()) + " of its 3 vertices");
  if (out.empty()) at.fail(stl_where(path) + "no triangles");
  return out;
}

Obstacle read_obstacle(const Node& n, const std::string& source) {
  n.expect_object(
      {"name", "pose", "box", "sphere", "capsule", "cylinder", "mesh", "tool_may_touch"});
  Obstacle o;
  if (!n.has("name")) n.fail("missing \"name\"");
  o.name = n["name"].string();
  if (n.has("pose")) {
    const Node p = n["pose"];
    p.expect_object({"xyz", "rpy_deg"});
    o.pose = make_pose(p.has("xyz") ? p["xyz"].vec3() : Vec3::Zero(),
                       p.has("rpy_deg") ? Vec3(p["rpy_deg"].vec3() * kDegToRad) : Vec3::Zero());
  }
  if (n.has("tool_may_touch")) o.tool_may_touch = n["tool_may_touch"].boolean();
  std::vector<std::string> given;
  for (std::string_view s : kShapes)
    if (n.has(std::string(s).c_str())) given.emplace_back(s);
  if (given.empty())
    n.fail("missing a shape: give exactly one of box, sphere, capsule, cylinder, mesh");
  if (given.size() > 1) n.fail("give exactly one shape, got " + given[0] + " and " + given[1]);
  const Node s = n[given[0].c_str()];
  const std::string& kind = given[0];
  if (kind == "box") {
    s.expect_object({"size"});
    if (!s.has("size")) s.fail("missing \"size\"");
    const Node size = s["size"];
    size.expect_array(3, "edge lengths");
    for (std::size_t i = 0; i < 3; ++i) o.size[i] = size[i].positive();
    o.kind = ShapeKind::box;
  } else if (kind == "sphere") {
    s.expect_object({"radius"});
    if (!s.has("radius")) s.fail("missing \"radius\"");
    o.radius = s["radius"].positive();
    o.kind = ShapeKind::sphere;
  } else if (kind == "capsule" || kind == "cylinder") {
    s.expect_object({"radius", "length"});
    if (!s.has("radius")) s.fail("missing \"radius\"");
    if (!s.has("length")) s.fail("missing \"length\"");
    o.radius = s["radius"].positive();
    o.length = s["length"].positive();
    o.kind = kind == "capsule" ? ShapeKind::capsule : ShapeKind::cylinder;
  } else {
    s.expect_object({"file", "scale"});
    if (!s.has("file")) s.fail("missing \"file\"");
    o.mesh_file = s["file"].string();
    if (s.has("scale")) o.mesh_scale = s["scale"].positive();
    const std::filesystem::path dir = std::filesystem::path(source).parent_path();
    std::vector<Triangle> tris = read_stl((dir / o.mesh_file).string(), s["file"]);
    for (Triangle& t : tris) t = {t.a * o.mesh_scale, t.b * o.mesh_scale, t.c * o.mesh_scale};
    o.mesh = std::make_shared<const TriangleMesh>(std::move(tris));
    o.kind = ShapeKind::mesh;
  }
  return o;
}

/// The column capsule P0P1 of a robot in world coordinates (it never moves).
Capsule column_of(const Robot& r) {
  const auto p = link_points(r.model, r.home);
  return {r.base * p[0], r.base * p[1], r.model.link_radius[0]};
}

}  // namespace

std::vector<Triangle> read_stl(const std::string& path, const Node& at) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) at.fail(stl_where(path) + "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) at.fail(stl_where(path) + "cannot be opened (missing or unreadable)");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) at.fail(stl_where(path) + "read error");
  if (bytes.empty()) at.fail(stl_where(path) + "empty file");
  // A binary STL may start with "solid" too; its size (84 + 50 per triangle) tells them apart.
  bool binary = bytes.compare(0, 5, "solid") != 0;
  if (!binary && bytes.size() >= kStlHeaderBytes) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    binary = bytes.size() == kStlHeaderBytes + std::size_t{count} * kStlTriangleBytes;
  }
  return binary ? read_binary_stl(bytes, path, at) : read_ascii_stl(bytes, path, at);
}

std::vector<Obstacle> read_obstacles(const Node& list, const std::string& source) {
  list.expect_array(-1, "obstacles");
  if (list.size() >= static_cast<std::size_t>(kMaxObstacles))
    list.fail("too many obstacles: " + std::to_string(list.size()) + " (at most " +
              std::to_string(kMaxObstacles - 1) + ", the floor being one more)");
  std::vector<Obstacle> out;
  std::map<std::string, std::size_t> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Obstacle o = read_obstacle(list[i], source);
    if (auto [it, fresh] = names.emplace(o.name, i); !fresh)
      list[i]["name"].fail("duplicate obstacle name \"" + o.name + "\" (also /obstacles/" +
                           std::to_string(it->second) + ")");
    if (o.name == "floor") list[i]["name"].fail("the name \"floor\" is the floor's");
    out.push_back(std::move(o));
  }
  return out;
}

void check_obstacles(const Node& root, const Cell& cell) {
  const Environment& env = cell.environment;
  const double clearance = cell.collision.enabled ? cell.collision.clearance : 0.0;
  const Node robots = root["robots"];
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    const Capsule column = column_of(cell.robots[b]);
    for (int o = 0; o < env.count(); ++o) {
      const double gap = env.link_gap(o, 0, column);
      if (gap >= clearance + kObstacleTolerance) continue;
      const Node at = robots[b].has("base") ? robots[b]["base"] : robots[b];
      at.fail("the base column of robot " + cell.robots[b].name + " is " +
              (gap <= 0 ? "inside or touching" : "within the clearance of") + " obstacle " +
              env.name(o) +
              ", so it would collide at every instant; move the base or the obstacle");
    }
  }
}

}  // namespace cellsched::io
