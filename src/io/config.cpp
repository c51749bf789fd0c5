// Reading and validating cell configs (MODEL.md §1, §2, §8). Every error names the source file, the
// JSON pointer of the offending value and, inside a task, the task id.
#include "cellsched/io/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "cellsched/io/files.hpp"
#include "cellsched/problem.hpp"
#include "json_node.hpp"
#include "obstacles.hpp"
#include "search_block.hpp"

namespace cellsched::io {

namespace {

/// Fewest tasks of a cell (MODEL.md §2).
constexpr int kMinTasks = 2;
/// Why there are at most kMaxTasks tasks, for the message that refuses more.
constexpr std::string_view kTaskLimitReason =
    "the move-time tables of M robots take M·(8N)²·8 bytes, 1 GiB at M = 2 and N = 1024";
/// Slowest joint speed and longest dwell a config may give: they keep every cycle time finite
/// (at most ~10¹² s for 1024 tasks), so no result holds an infinite T (MODEL.md §8).
constexpr double kMinJointSpeedDegS = 1e-6;
constexpr double kMaxDwellS = 1e6;
/// Config files larger than this are refused unread.
constexpr std::uintmax_t kMaxConfigBytes = 16u << 20;
/// Replacement for bytes of a derived name that are not UTF-8 (U+FFFD).
constexpr std::string_view kReplacementCharacter = "\xEF\xBF\xBD";

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}

/// Shortest readable form of a number for messages.
/// Length of the well-formed UTF-8 sequence at s[i], or 0 if the bytes there are not one.
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n;
  unsigned char lo = 0x80, hi = 0xBF;  // range of the second byte (RFC 3629 table)
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  return n;
}

/// `s` with every byte that is not part of well-formed UTF-8 replaced by U+FFFD, so that names
/// taken from file names can be written to JSON.
std::string valid_utf8(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (const std::size_t n = utf8_sequence_length(s, i); n > 0) {
      out.append(s.substr(i, n));
      i += n;
    } else {
      out.append(kReplacementCharacter);
      ++i;
    }
  }
  return out;
}

/// "a string", "an array", … for messages.
Vec3 deg_to_rad(const Vec3& v) { return v * kDegToRad; }

/// `{"xyz": [3], "rpy_deg": [3]}`, both optional (zero).
Pose read_pose(const Node& n) {
  n.expect_object({"xyz", "rpy_deg"});
  const Vec3 xyz = n.has("xyz") ? n["xyz"].vec3() : Vec3::Zero();
  const Vec3 rpy = n.has("rpy_deg") ? deg_to_rad(n["rpy_deg"].vec3()) : Vec3::Zero();
  return make_pose(xyz, rpy);
}

std::string known_models() { return join(builtin_model_names(), ", "); }

OpwParameters read_opw(const Node& n) {
  n.expect_object({"a1", "a2", "b", "c1", "c2", "c3", "c4", "offsets_deg", "sign_corrections"});
  OpwParameters p;
  const auto required = [&](const char* key) {
    if (!n.has(key)) n.fail(std::string("missing \"") + key + "\"");
    return n[key].number();
  };
  p.a1 = required("a1");
  p.a2 = required("a2");
  p.b = required("b");
  p.c1 = required("c1");
  p.c2 = required("c2");
  p.c3 = required("c3");
  p.c4 = required("c4");
  if (!(p.c2 > 0))
    n["c2"].fail("the upper arm length c2 must be positive, got " + number_text(p.c2));
  if (!(p.c3 > 0)) n["c3"].fail("the forearm length c3 must be positive, got " + number_text(p.c3));
  if (n.has("offsets_deg")) {
    const auto off = n["offsets_deg"].numbers<kJoints>();
    for (int j = 0; j < kJoints; ++j) p.offsets[j] = off[j] * kDegToRad;
  }
  if (n.has("sign_corrections")) {
    const Node s = n["sign_corrections"];
    const auto signs = s.numbers<kJoints>();
    for (std::size_t j = 0; j < kJoints; ++j) {
      if (signs[j] != 1.0 && signs[j] != -1.0)
        s[j].fail("a sign correction must be 1 or -1, got " + number_text(signs[j]));
      p.sign_corrections[j] = signs[j];
    }
  }
  return p;
}

/// The arm of a robot entry: a built-in `model` or an own `opw` arm.
RobotModel read_model(const Node& n) {
  if (n.has("model") && n.has("opw")) n.fail("give either \"model\" or \"opw\", not both");
  if (n.has("model")) {
    const Node m = n["model"];
    const std::string name = m.string();
    auto model = builtin_model(name);
    if (!model) m.fail("unknown model \"" + name + "\" (known: " + known_models() + ")");
    return *model;
  }
  if (!n.has("opw")) n.fail("missing \"model\" (one of " + known_models() + ") or \"opw\"");
  if (!n.has("joint_limits_deg")) n.fail("a robot given by \"opw\" needs \"joint_limits_deg\"");
  if (!n.has("joint_speed_deg_s")) n.fail("a robot given by \"opw\" needs \"joint_speed_deg_s\"");
  RobotModel model;
  model.name = "opw";
  model.opw = read_opw(n["opw"]);
  model.tool = default_tool();
  model.has_puma_labels = false;
  return model;
}

void read_joint_limits(const Node& lim, RobotModel& m) {
  lim.expect_array(kJoints, "[min, max] pairs");
  for (std::size_t j = 0; j < kJoints; ++j) {
    const Node pair = lim[j];
    const auto mm = pair.numbers<2>();
    if (mm[0] > mm[1])
      pair.fail("inverted joint limits: min " + number_text(mm[0]) + " > max " +
                number_text(mm[1]));
    m.joint_min[j] = mm[0] * kDegToRad;
    m.joint_max[j] = mm[1] * kDegToRad;
  }
}

void read_joint_speeds(const Node& sp, RobotModel& m) {
  sp.expect_array(kJoints, "numbers");
  for (std::size_t j = 0; j < kJoints; ++j) {
    const Node v = sp[j];
    const double w = v.number();
    if (!(w > 0)) v.fail("joint speeds must be positive, got " + number_text(w));
    if (w < kMinJointSpeedDegS)
      v.fail("joint speed " + number_text(w) + " deg/s is too slow (at least " +
             number_text(kMinJointSpeedDegS) + " deg/s, so that cycle times stay finite)");
    m.joint_speed[j] = w * kDegToRad;
  }
}

void read_link_radii(const Node& lr, RobotModel& m) {
  lr.expect_array(kLinks, "numbers");
  for (std::size_t i = 0; i < kLinks; ++i) {
    const Node v = lr[i];
    const double rad = v.number();
    if (!(rad > 0)) v.fail("link radii must be positive, got " + number_text(rad));
    m.link_radius[i] = rad;
  }
}

/// The home pose, which must lie inside the joint limits.
void read_home(const Node& n, Robot& r) {
  if (n.has("home_deg")) {
    const auto home = n["home_deg"].numbers<kJoints>();
    for (std::size_t j = 0; j < kJoints; ++j) r.home[j] = home[j] * kDegToRad;
  }
  for (std::size_t j = 0; j < kJoints; ++j) {
    if (r.home[j] >= r.model.joint_min[j] && r.home[j] <= r.model.joint_max[j]) continue;
    const std::string what = "home joint " + std::to_string(j + 1) + " at " +
                             number_text(r.home[j] / kDegToRad) + " deg is outside its limits [" +
                             number_text(r.model.joint_min[j] / kDegToRad) + ", " +
                             number_text(r.model.joint_max[j] / kDegToRad) + "]";
    if (n.has("home_deg")) n["home_deg"][j].fail(what);
    n.fail(what);
  }
}

Robot read_robot(const Node& n, int index) {
  n.expect_object({"name", "model", "opw", "joint_limits_deg", "joint_speed_deg_s", "tool",
                   "link_radius_m", "base", "home_deg"});
  Robot r;
  r.name = n.has("name") ? n["name"].string() : "robot" + std::to_string(index + 1);
  r.model = read_model(n);
  if (n.has("joint_limits_deg")) read_joint_limits(n["joint_limits_deg"], r.model);
  if (n.has("joint_speed_deg_s")) read_joint_speeds(n["joint_speed_deg_s"], r.model);
  if (n.has("tool")) r.model.tool = read_pose(n["tool"]);
  if (n.has("link_radius_m")) read_link_radii(n["link_radius_m"], r.model);
  if (n.has("base")) r.base = read_pose(n["base"]);
  read_home(n, r);
  return r;
}

/// tasks[].robots: the names of the robots that may do the task, as a bit mask (MODEL.md §2).
std::uint8_t read_allowed_robots(const Node& n, const std::map<std::string, std::size_t>& robots) {
  if (!n.value().is_array())
    n.fail("expected an array of robot names, got " + describe_type(n.value()));
  if (n.size() == 0)
    n.fail(
        "empty list of robots: name at least one robot that may do the task, or leave "
        "\"robots\" out to allow every robot");
  std::uint8_t mask = 0;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const Node item = n[k];
    const std::string name = item.string();
    const auto it = robots.find(name);
    if (it == robots.end()) {
      std::vector<std::string> names;
      for (const auto& [known, index] : robots) names.push_back("\"" + known + "\"");
      item.fail("unknown robot \"" + name + "\" (the cell has " + join(names, ", ") + ")");
    }
    const auto bit = static_cast<std::uint8_t>(1u << it->second);
    if (mask & bit) item.fail("robot \"" + name + "\" is named twice");
    mask |= bit;
  }
  return mask;
}

Task read_task(const Node& raw, int index, const std::map<std::string, std::size_t>& robots) {
  if (!raw.value().is_object()) raw.fail("expected an object, got " + describe_type(raw.value()));
  Task t;
  t.id = index + 1;
  if (raw.has("id")) {
    t.id = static_cast<int>(
        raw["id"].integer(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  const Node n = raw.about_task(t.id);
  n.expect_object({"id", "xyz", "rpy_deg", "dwell_s", "robots"});
  if (!n.has("xyz")) n.fail("missing \"xyz\"");
  t.xyz = n["xyz"].vec3();
  t.rpy = n.has("rpy_deg") ? deg_to_rad(n["rpy_deg"].vec3()) : Vec3(std::numbers::pi, 0, 0);
  if (n.has("dwell_s")) {
    const Node d = n["dwell_s"];
    t.dwell = d.number();
    if (t.dwell < 0) d.fail("dwell time must be ≥ 0, got " + number_text(t.dwell));
    if (t.dwell > kMaxDwellS)
      d.fail("dwell time " + number_text(t.dwell) + " s is too long (at most " +
             number_text(kMaxDwellS) + " s, so that cycle times stay finite)");
  }
  if (n.has("robots")) t.allowed = read_allowed_robots(n["robots"], robots);
  return t;
}

CollisionOptions read_collision(const Node& n) {
  n.expect_object({"enabled", "penalty", "clearance_m"});
  CollisionOptions c;
  if (n.has("enabled")) c.enabled = n["enabled"].boolean();
  if (n.has("penalty")) c.penalty = n["penalty"].number_at_least(0);
  if (n.has("clearance_m")) c.clearance = n["clearance_m"].number_at_least(0);
  return c;
}

Coordination read_coordination(const Node& n) {
  n.expect_object({"mode"});
  if (!n.has("mode")) return Coordination::penalty;
  const Node m = n["mode"];
  const std::string mode = m.string();
  if (mode == "penalty") return Coordination::penalty;
  if (mode == "wait") return Coordination::wait;
  m.fail("unknown coordination mode \"" + mode + "\" (expected \"penalty\" or \"wait\")");
}

/// The obstacle that robot b touches in joint pose q (Problem's rule, MODEL.md §3a), or −1.
int blocking_obstacle(const Cell& cell, std::size_t b, const Joints& q) {
  const Environment& env = cell.environment;
  if (env.empty()) return -1;
  const Robot& r = cell.robots[b];
  std::array<Vec3, kLinkPoints> p = link_points(r.model, q);
  for (Vec3& x : p) x = r.base * x;
  return env.blocking(p, r.model.link_radius,
                      cell.collision.enabled ? cell.collision.clearance : 0);
}

/// Why robot b cannot reach task t in any configuration, for messages.
std::string unreachable_reason(const Cell& cell, std::size_t b, const Task& t) {
  const Robot& r = cell.robots[b];
  const IkSolutions s = ik(r.model, task_in_base(r, t));
  for (int k = 0; k < kConfigs; ++k)
    if (s.valid[k])
      return "robot " + r.name + ": every configuration is blocked by an obstacle (" +
             cell.environment.name(blocking_obstacle(cell, b, s.joints[k])) + ")";
  for (bool reachable : s.reachable)
    if (reachable) return "robot " + r.name + ": every solution violates the joint limits";
  return "robot " + r.name + ": out of reach";
}

/// The column capsule P0P1 of a robot in world coordinates (MODEL.md §1: it does not move).
Capsule base_column(const Robot& r) {
  const auto p = link_points(r.model, r.home);
  return {r.base * p[0], r.base * p[1], r.model.link_radius[0]};
}

/// MODEL.md §8: two robots whose base columns touch (within the clearance when collisions count)
/// are in contact at every instant, so no schedule of the cell is collision-free: refused.
void check_base_columns(const Node& robots, const Cell& cell) {
  const double clearance = cell.collision.enabled ? cell.collision.clearance : 0.0;
  for (std::size_t a = 0; a < cell.robots.size(); ++a) {
    for (std::size_t b = a + 1; b < cell.robots.size(); ++b) {
      const double gap = capsule_distance(base_column(cell.robots[a]), base_column(cell.robots[b]));
      if (gap > clearance) continue;
      const Node at = robots[b].has("base") ? robots[b]["base"] : robots[b];
      at.fail("robots " + cell.robots[a].name + " and " + cell.robots[b].name +
              " stand too close: their base columns are " +
              (gap < 0 ? "overlapping" : number_text(gap) + " m apart") +
              (clearance > 0 ? " (clearance " + number_text(clearance) + " m)" : std::string()) +
              ", so they would collide at every instant; move the bases apart");
    }
  }
}

/// MODEL.md §8: a task point inside some robot's base column cannot be served: refused.
void check_task_clear_of_columns(const Node& task_node, const Cell& cell, std::size_t i) {
  const Task& t = cell.tasks[i];
  for (const Robot& r : cell.robots) {
    const Capsule column = base_column(r);
    const double d = segment_distance(t.xyz, t.xyz, column.a, column.b);
    if (d >= column.radius) continue;
    task_node.about_task(t.id).fail(
        "the task point lies inside the base column of robot " + r.name + " (" + number_text(d) +
        " m from its axis, column radius " + number_text(column.radius) + " m)");
  }
}

/// `robots`: 2 to 8 of them with distinct names (their indices by name in `names`).
std::vector<Robot> read_robots(const Node& robots, std::map<std::string, std::size_t>& names) {
  if (!robots.value().is_array())
    robots.fail("expected an array of robots, got " + describe_type(robots.value()));
  if (robots.size() < static_cast<std::size_t>(kMinRobots) ||
      robots.size() > static_cast<std::size_t>(kMaxRobots))
    robots.fail("expected " + std::to_string(kMinRobots) + " to " + std::to_string(kMaxRobots) +
                " robots, got " + std::to_string(robots.size()));
  std::vector<Robot> out;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    Robot r = read_robot(robots[i], static_cast<int>(i));
    if (auto [it, fresh] = names.emplace(r.name, i); !fresh) {
      const Node at = robots[i].has("name") ? robots[i]["name"] : robots[i];
      at.fail("duplicate robot name \"" + r.name + "\" (also /robots/" +
              std::to_string(it->second) + ")");
    }
    out.push_back(std::move(r));
  }
  return out;
}

/// `obstacles` and `floor` (MODEL.md §3a).
void read_environment(const Node& root, const std::string& source, Environment& env) {
  if (root.has("obstacles")) env.obstacles = read_obstacles(root["obstacles"], source);
  if (!root.has("floor")) return;
  const Node f = root["floor"];
  f.expect_object({"z"});
  if (!f.has("z")) f.fail("missing \"z\"");
  env.has_floor = true;
  env.floor_z = f["z"].number();
}

/// MODEL.md §2, §4: a task that no robot allowed to do it can reach is rejected on load.
void check_tasks_reachable(const Node& tasks, const Cell& cell) {
  for (std::size_t i = 0; i < cell.tasks.size(); ++i) {
    const Task& t = cell.tasks[i];
    bool reachable = false;
    for (std::size_t b = 0; b < cell.robots.size() && !reachable; ++b) {
      if (!t.allows(static_cast<int>(b))) continue;
      const IkSolutions s = ik(cell.robots[b].model, task_in_base(cell.robots[b], t));
      for (int k = 0; k < kConfigs; ++k)
        reachable = reachable || (s.valid[k] && blocking_obstacle(cell, b, s.joints[k]) < 0);
    }
    if (reachable) continue;
    std::vector<std::string> reasons;
    for (std::size_t b = 0; b < cell.robots.size(); ++b)
      if (t.allows(static_cast<int>(b))) reasons.push_back(unreachable_reason(cell, b, t));
    const bool all =
        (t.allowed & ((1u << cell.robots.size()) - 1)) == ((1u << cell.robots.size()) - 1);
    tasks[i].about_task(t.id).fail(std::string(all ? "no robot" : "no robot allowed to do it") +
                                   " can reach this task in any configuration (" +
                                   join(reasons, "; ") + ")");
  }
}

}  // namespace

Config parse_config(const nlohmann::json& j, const std::string& source) {
  const Node root(j, "", source);
  root.expect_object(
      {"name", "robots", "tasks", "collision", "coordination", "obstacles", "floor", "search"});
  Config config;
  Cell& cell = config.cell;
  // A name from the JSON is UTF-8 (the parser checks); one derived from the file name may not be.
  cell.name = root.has("name") ? root["name"].string(true)
                               : valid_utf8(std::filesystem::path(source).stem().string());

  if (!root.has("robots")) root.fail("missing \"robots\"");
  const Node robots = root["robots"];
  std::map<std::string, std::size_t> robot_names;
  cell.robots = read_robots(robots, robot_names);

  if (!root.has("tasks")) root.fail("missing \"tasks\"");
  const Node tasks = root["tasks"];
  if (!tasks.value().is_array())
    tasks.fail("expected an array of tasks, got " + describe_type(tasks.value()));
  if (tasks.size() < static_cast<std::size_t>(kMinTasks))
    tasks.fail("expected at least " + std::to_string(kMinTasks) + " tasks, got " +
               std::to_string(tasks.size()));
  if (tasks.size() > static_cast<std::size_t>(kMaxTasks))
    tasks.fail("too many tasks: " + std::to_string(tasks.size()) + " (at most " +
               std::to_string(kMaxTasks) + ": " + std::string(kTaskLimitReason) + ")");
  const std::size_t table_bytes = robots.size() * move_table_bytes(static_cast<int>(tasks.size()));
  if (table_bytes > kMaxMoveTablesBytes)
    tasks.fail("too many tasks for " + std::to_string(robots.size()) +
               " robots: " + std::to_string(tasks.size()) + " (the move-time tables would take " +
               std::to_string(table_bytes >> 20) + " MiB, at most " +
               std::to_string(kMaxMoveTablesBytes >> 20) +
               " MiB: " + std::string(kTaskLimitReason) + ")");
  std::map<int, std::size_t> task_ids;
  cell.tasks.reserve(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    Task t = read_task(tasks[i], static_cast<int>(i), robot_names);
    if (auto [it, fresh] = task_ids.emplace(t.id, i); !fresh) {
      const Node at = tasks[i].has("id") ? tasks[i]["id"] : tasks[i];
      at.about_task(t.id).fail("duplicate task id (also /tasks/" + std::to_string(it->second) +
                               ")");
    }
    cell.tasks.push_back(t);
  }

  if (root.has("collision")) cell.collision = read_collision(root["collision"]);
  if (root.has("coordination")) cell.coordination = read_coordination(root["coordination"]);
  read_environment(root, source, cell.environment);
  if (root.has("search"))
    config.search = read_search(root["search"], static_cast<int>(cell.tasks.size()));
  check_base_columns(robots, cell);
  check_obstacles(root, cell);
  for (std::size_t i = 0; i < cell.tasks.size(); ++i)
    check_task_clear_of_columns(tasks[i], cell, i);

  check_tasks_reachable(tasks, cell);
  return config;
}

Config load_config(const std::string& path) {
  // The task count is checked while parsing, so that a config of a million tasks is refused
  // without building its document.
  const JsonFileLimits limits{kMaxConfigBytes, "a cell config",
                              TopLevelArrayLimit{"tasks", kMaxTasks, "tasks", kTaskLimitReason}};
  return parse_config(read_json_file(path, limits), path);
}

Config parse_config_text(const std::string& text, const std::string& source) {
  const json j = parse_json_text(text, source,
                                 TopLevelArrayLimit{"tasks", kMaxTasks, "tasks", kTaskLimitReason});
  return parse_config(j, source);
}

Cell load_cell(const std::string& path) { return load_config(path).cell; }

Cell parse_cell_text(const std::string& text, const std::string& source) {
  return parse_config_text(text, source).cell;
}

Cell parse_cell(const nlohmann::json& j, const std::string& source) {
  return parse_config(j, source).cell;
}

}  // namespace cellsched::io
