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

#include "cellsched/ga/archipelago.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/problem.hpp"

namespace cellsched::io {

namespace {

using nlohmann::json;

constexpr double kDegToRad = std::numbers::pi / 180.0;
/// Robots the paper's chromosome is defined for (MODEL.md §5).
constexpr int kRobotCount = 2;
/// Fewest tasks of a cell (MODEL.md §2).
constexpr int kMinTasks = 2;
/// Why there are at most kMaxTasks tasks, for the message that refuses more.
constexpr std::string_view kTaskLimitReason =
    "the move-time tables of the two robots take 2·(8N)²·8 bytes, 1 GiB at N = 1024";
/// Slowest joint speed and longest dwell a config may give: they keep every cycle time finite
/// (at most ~10¹² s for 1024 tasks), so no result holds an infinite T (MODEL.md §8).
constexpr double kMinJointSpeedDegS = 1e-6;
constexpr double kMaxDwellS = 1e6;
/// Config files larger than this are refused unread.
constexpr std::uintmax_t kMaxConfigBytes = 16u << 20;
/// Sanity caps on search sizes, so that a typo does not ask for terabytes.
constexpr int kMaxPopulation = 1'000'000;
constexpr int kMaxIslands = 4096;
constexpr int kMaxThreads = 4096;
/// Most genes the search may hold at once (population × islands × N): about a gigabyte of
/// chromosomes counting parents and offspring, far above any useful run.
constexpr long long kMaxSearchGenes = 1LL << 27;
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
std::string num(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}

/// Length of the well-formed UTF-8 sequence at s[i], or 0 if the bytes there are not one.
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n;
  unsigned char lo = 0x80, hi = 0xBF;  // range of the second byte (RFC 3629 table)
  if (c >= 0xC2 && c <= 0xDF) n = 2;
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
std::string describe_type(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

/// A value in the document with its JSON pointer and, inside a task, the task it belongs to.
class Node {
 public:
  Node(const json& value, std::string pointer, const std::string& source, std::string subject = {})
      : value_(value), pointer_(std::move(pointer)), source_(source), subject_(std::move(subject)) {}

  const json& value() const noexcept { return value_; }
  const std::string& pointer() const noexcept { return pointer_; }

  [[noreturn]] void fail(const std::string& what) const {
    std::string msg = source_ + ": " + (pointer_.empty() ? std::string("/") : pointer_) + ": ";
    if (!subject_.empty()) msg += subject_ + ": ";
    throw InputError(msg + what);
  }

  /// Same node, with a subject ("task id 4") named in every message below it.
  Node about(std::string subject) const { return Node(value_, pointer_, source_, std::move(subject)); }

  bool has(const char* key) const { return value_.contains(key); }
  Node operator[](const char* key) const {
    return Node(value_.at(key), pointer_ + "/" + escape_pointer_token(key), source_, subject_);
  }
  Node operator[](std::size_t i) const {
    return Node(value_.at(i), pointer_ + "/" + std::to_string(i), source_, subject_);
  }
  std::size_t size() const noexcept { return value_.size(); }

  /// Requires an object whose keys are all in `allowed`.
  void expect_object(std::initializer_list<std::string_view> allowed) const {
    if (!value_.is_object()) fail("expected an object, got " + describe_type(value_));
    for (const auto& [key, _] : value_.items()) {
      bool known = false;
      for (std::string_view a : allowed) known = known || key == a;
      if (!known) {
        std::vector<std::string> names(allowed.begin(), allowed.end());
        Node(value_[key], pointer_ + "/" + escape_pointer_token(key), source_, subject_)
            .fail("unknown key \"" + key + "\" (allowed: " + join(names, ", ") + ")");
      }
    }
  }

  /// Requires an array of exactly n elements (any n when n < 0).
  void expect_array(std::ptrdiff_t n, std::string_view what) const {
    if (!value_.is_array())
      fail("expected an array of " + (n >= 0 ? std::to_string(n) + " " : std::string()) +
           std::string(what) + ", got " + describe_type(value_));
    if (n >= 0 && static_cast<std::ptrdiff_t>(value_.size()) != n)
      fail("expected " + std::to_string(n) + " " + std::string(what) + ", got " +
           std::to_string(value_.size()));
  }

  double number() const {
    if (!value_.is_number()) fail("expected a number, got " + describe_type(value_));
    const double x = value_.get<double>();
    if (!std::isfinite(x)) fail("expected a finite number, got " + num(x));
    return x;
  }

  double number_at_least(double lo) const {
    const double x = number();
    if (x < lo) fail("expected a number ≥ " + num(lo) + ", got " + num(x));
    return x;
  }

  double positive() const {
    const double x = number();
    if (!(x > 0)) fail("expected a positive number, got " + num(x));
    return x;
  }

  double fraction() const {
    const double x = number();
    if (x < 0 || x > 1) fail("expected a number in [0, 1], got " + num(x));
    return x;
  }

  /// An integer in [lo, hi]; 3.0 is accepted, 3.5 is not.
  long long integer(long long lo, long long hi) const {
    if (!value_.is_number()) fail("expected an integer, got " + describe_type(value_));
    long long v;
    if (value_.is_number_unsigned()) {
      const auto u = value_.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
        fail("integer " + std::to_string(u) + " is too large");
      v = static_cast<long long>(u);
    } else if (value_.is_number_integer()) {
      v = value_.get<long long>();
    } else {
      const double x = value_.get<double>();
      if (!std::isfinite(x) || x != std::floor(x) || std::fabs(x) > 9.0e15)
        fail("expected an integer, got " + num(x));
      v = static_cast<long long>(x);
    }
    if (v < lo || v > hi)
      fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           std::to_string(v));
    return v;
  }

  std::uint64_t unsigned_integer() const {
    if (value_.is_number_unsigned()) return value_.get<std::uint64_t>();
    return static_cast<std::uint64_t>(integer(0, std::numeric_limits<long long>::max()));
  }

  bool boolean() const {
    if (!value_.is_boolean()) fail("expected true or false, got " + describe_type(value_));
    return value_.get<bool>();
  }

  std::string string(bool allow_empty = false) const {
    if (!value_.is_string()) fail("expected a string, got " + describe_type(value_));
    std::string s = value_.get<std::string>();
    if (!allow_empty && s.empty()) fail("expected a non-empty string");
    return s;
  }

  template <std::size_t N>
  std::array<double, N> numbers() const {
    expect_array(static_cast<std::ptrdiff_t>(N), "numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = (*this)[i].number();
    return out;
  }

  Vec3 vec3() const {
    const auto a = numbers<3>();
    return {a[0], a[1], a[2]};
  }

 private:
  const json& value_;
  std::string pointer_;
  const std::string& source_;
  std::string subject_;
};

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
  if (!(p.c2 > 0)) n["c2"].fail("the upper arm length c2 must be positive, got " + num(p.c2));
  if (!(p.c3 > 0)) n["c3"].fail("the forearm length c3 must be positive, got " + num(p.c3));
  if (n.has("offsets_deg")) {
    const auto off = n["offsets_deg"].numbers<kJoints>();
    for (int j = 0; j < kJoints; ++j) p.offsets[j] = off[j] * kDegToRad;
  }
  if (n.has("sign_corrections")) {
    const Node s = n["sign_corrections"];
    const auto signs = s.numbers<kJoints>();
    for (std::size_t j = 0; j < kJoints; ++j) {
      if (signs[j] != 1.0 && signs[j] != -1.0)
        s[j].fail("a sign correction must be 1 or -1, got " + num(signs[j]));
      p.sign_corrections[j] = signs[j];
    }
  }
  return p;
}

Robot read_robot(const Node& n, int index) {
  n.expect_object({"name", "model", "opw", "joint_limits_deg", "joint_speed_deg_s", "tool",
                   "link_radius_m", "base", "home_deg"});
  Robot r;
  r.name = n.has("name") ? n["name"].string() : "robot" + std::to_string(index + 1);

  if (n.has("model") && n.has("opw")) n.fail("give either \"model\" or \"opw\", not both");
  if (n.has("model")) {
    const Node m = n["model"];
    const std::string name = m.string();
    auto model = builtin_model(name);
    if (!model) m.fail("unknown model \"" + name + "\" (known: " + known_models() + ")");
    r.model = *model;
  } else if (n.has("opw")) {
    if (!n.has("joint_limits_deg"))
      n.fail("a robot given by \"opw\" needs \"joint_limits_deg\"");
    if (!n.has("joint_speed_deg_s"))
      n.fail("a robot given by \"opw\" needs \"joint_speed_deg_s\"");
    r.model = RobotModel{};
    r.model.name = "opw";
    r.model.opw = read_opw(n["opw"]);
    r.model.tool = default_tool();
    r.model.has_puma_labels = false;
  } else {
    n.fail("missing \"model\" (one of " + known_models() + ") or \"opw\"");
  }

  if (n.has("joint_limits_deg")) {
    const Node lim = n["joint_limits_deg"];
    lim.expect_array(kJoints, "[min, max] pairs");
    for (std::size_t j = 0; j < kJoints; ++j) {
      const Node pair = lim[j];
      const auto mm = pair.numbers<2>();
      if (mm[0] > mm[1])
        pair.fail("inverted joint limits: min " + num(mm[0]) + " > max " + num(mm[1]));
      r.model.joint_min[j] = mm[0] * kDegToRad;
      r.model.joint_max[j] = mm[1] * kDegToRad;
    }
  }
  if (n.has("joint_speed_deg_s")) {
    const Node sp = n["joint_speed_deg_s"];
    sp.expect_array(kJoints, "numbers");
    for (std::size_t j = 0; j < kJoints; ++j) {
      const Node v = sp[j];
      const double w = v.number();
      if (!(w > 0)) v.fail("joint speeds must be positive, got " + num(w));
      if (w < kMinJointSpeedDegS)
        v.fail("joint speed " + num(w) + " deg/s is too slow (at least " + num(kMinJointSpeedDegS) +
               " deg/s, so that cycle times stay finite)");
      r.model.joint_speed[j] = w * kDegToRad;
    }
  }
  if (n.has("tool")) r.model.tool = read_pose(n["tool"]);
  if (n.has("link_radius_m")) {
    const Node lr = n["link_radius_m"];
    lr.expect_array(kLinks, "numbers");
    for (std::size_t i = 0; i < kLinks; ++i) {
      const Node v = lr[i];
      const double rad = v.number();
      if (!(rad > 0)) v.fail("link radii must be positive, got " + num(rad));
      r.model.link_radius[i] = rad;
    }
  }
  if (n.has("base")) r.base = read_pose(n["base"]);
  if (n.has("home_deg")) {
    const Node h = n["home_deg"];
    const auto home = h.numbers<kJoints>();
    for (std::size_t j = 0; j < kJoints; ++j) r.home[j] = home[j] * kDegToRad;
  }
  for (std::size_t j = 0; j < kJoints; ++j) {
    if (r.home[j] < r.model.joint_min[j] || r.home[j] > r.model.joint_max[j]) {
      const std::string what = "home joint " + std::to_string(j + 1) + " at " +
                               num(r.home[j] / kDegToRad) + " deg is outside its limits [" +
                               num(r.model.joint_min[j] / kDegToRad) + ", " +
                               num(r.model.joint_max[j] / kDegToRad) + "]";
      if (n.has("home_deg")) n["home_deg"][j].fail(what);
      n.fail(what);
    }
  }
  return r;
}

Task read_task(const Node& raw, int index) {
  if (!raw.value().is_object()) raw.fail("expected an object, got " + describe_type(raw.value()));
  Task t;
  t.id = index + 1;
  if (raw.has("id")) {
    t.id = static_cast<int>(
        raw["id"].integer(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  const Node n = raw.about("task id " + std::to_string(t.id));
  n.expect_object({"id", "xyz", "rpy_deg", "dwell_s"});
  if (!n.has("xyz")) n.fail("missing \"xyz\"");
  t.xyz = n["xyz"].vec3();
  t.rpy = n.has("rpy_deg") ? deg_to_rad(n["rpy_deg"].vec3()) : Vec3(std::numbers::pi, 0, 0);
  if (n.has("dwell_s")) {
    const Node d = n["dwell_s"];
    t.dwell = d.number();
    if (t.dwell < 0) d.fail("dwell time must be ≥ 0, got " + num(t.dwell));
    if (t.dwell > kMaxDwellS)
      d.fail("dwell time " + num(t.dwell) + " s is too long (at most " + num(kMaxDwellS) +
             " s, so that cycle times stay finite)");
  }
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

SearchOptions read_search(const Node& n) {
  n.expect_object({"seed", "preset", "island_presets", "population", "generations", "crossover_rate", "mutation_rate",
                   "seeding_fraction", "islands", "migration_interval", "migrants", "topology",
                   "threads", "time_limit_s", "target", "stall_generations"});
  constexpr long long kIntMax = std::numeric_limits<int>::max();
  SearchOptions s;
  if (n.has("seed")) s.seed = n["seed"].unsigned_integer();
  if (n.has("preset")) {
    // A known preset sets the defaults of the fields that follow (fields given here still win);
    // `solve` refuses an unknown one, naming /search/preset.
    s.preset = n["preset"].string();
    const auto names = ga::preset_names();
    if (std::find(names.begin(), names.end(), s.preset) != names.end()) ga::apply_preset(s);
  }
  if (n.has("island_presets")) {
    const Node list = n["island_presets"];
    list.expect_array(-1, "preset names");
    if (list.size() == 0) list.fail("expected at least one preset name");
    for (std::size_t i = 0; i < list.size(); ++i) s.island_presets.push_back(list[i].string());
  }
  if (n.has("population")) s.population = static_cast<int>(n["population"].integer(2, kMaxPopulation));
  if (n.has("generations")) s.generations = static_cast<int>(n["generations"].integer(0, kIntMax));
  if (n.has("crossover_rate")) s.crossover_rate = n["crossover_rate"].fraction();
  if (n.has("mutation_rate")) s.mutation_rate = n["mutation_rate"].fraction();
  if (n.has("seeding_fraction")) s.seeding_fraction = n["seeding_fraction"].fraction();
  if (n.has("islands")) s.islands = static_cast<int>(n["islands"].integer(1, kMaxIslands));
  if (n.has("migration_interval"))
    s.migration_interval = static_cast<int>(n["migration_interval"].integer(1, kIntMax));
  if (n.has("migrants")) {
    const Node m = n["migrants"];
    s.migrants = static_cast<int>(m.integer(0, kIntMax));
    if (s.migrants > s.population)
      m.fail("migrants (" + std::to_string(s.migrants) + ") exceed the population (" +
             std::to_string(s.population) + ")");
  }
  if (n.has("topology")) {
    const Node t = n["topology"];
    s.topology = t.string();
    if (s.topology != "ring" && s.topology != "fully_connected" && s.topology != "none")
      t.fail("unknown topology \"" + s.topology + "\" (known: ring, fully_connected, none)");
  }
  if (n.has("threads")) s.threads = static_cast<int>(n["threads"].integer(0, kMaxThreads));
  if (n.has("time_limit_s")) s.time_limit_s = n["time_limit_s"].number_at_least(0);
  if (n.has("target")) s.target = n["target"].number_at_least(0);
  if (n.has("stall_generations"))
    s.stall_generations = static_cast<int>(n["stall_generations"].integer(0, kIntMax));
  return s;
}

/// Why robot r cannot reach task t in any configuration, for messages.
std::string unreachable_reason(const Robot& r, const Task& t) {
  const IkSolutions s = ik(r.model, task_in_base(r, t));
  for (bool reachable : s.reachable)
    if (reachable) return "robot " + r.name + ": every solution violates the joint limits";
  return "robot " + r.name + ": out of reach";
}

/// Refuses a search that would hold more than kMaxSearchGenes genes, before anything is allocated.
void check_search_size(const Node& n, const SearchOptions& s, long long n_tasks) {
  const long long genes = static_cast<long long>(s.population) * s.islands * n_tasks;
  if (genes > kMaxSearchGenes)
    n.fail("the search is too large: population " + std::to_string(s.population) + " × islands " +
           std::to_string(s.islands) + " × " + std::to_string(n_tasks) + " tasks = " +
           std::to_string(genes) + " genes (at most " + std::to_string(kMaxSearchGenes) + ")");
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
              (gap < 0 ? "overlapping" : num(gap) + " m apart") +
              (clearance > 0 ? " (clearance " + num(clearance) + " m)" : std::string()) +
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
    task_node.about("task id " + std::to_string(t.id))
        .fail("the task point lies inside the base column of robot " + r.name + " (" + num(d) +
              " m from its axis, column radius " + num(column.radius) + " m)");
  }
}

}  // namespace

Cell parse_cell(const nlohmann::json& j, const std::string& source) {
  const Node root(j, "", source);
  root.expect_object({"name", "robots", "tasks", "collision", "search"});
  Cell cell;
  // A name from the JSON is UTF-8 (the parser checks); one derived from the file name may not be.
  cell.name = root.has("name") ? root["name"].string(true)
                               : valid_utf8(std::filesystem::path(source).stem().string());

  if (!root.has("robots")) root.fail("missing \"robots\"");
  const Node robots = root["robots"];
  if (!robots.value().is_array())
    robots.fail("expected an array of robots, got " + describe_type(robots.value()));
  if (robots.size() != kRobotCount)
    robots.fail("expected exactly " + std::to_string(kRobotCount) + " robots, got " +
                std::to_string(robots.size()));
  std::map<std::string, std::size_t> robot_names;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    Robot r = read_robot(robots[i], static_cast<int>(i));
    if (auto [it, fresh] = robot_names.emplace(r.name, i); !fresh) {
      const Node at = robots[i].has("name") ? robots[i]["name"] : robots[i];
      at.fail("duplicate robot name \"" + r.name + "\" (also /robots/" + std::to_string(it->second) +
              ")");
    }
    cell.robots.push_back(std::move(r));
  }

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
  std::map<int, std::size_t> task_ids;
  cell.tasks.reserve(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    Task t = read_task(tasks[i], static_cast<int>(i));
    if (auto [it, fresh] = task_ids.emplace(t.id, i); !fresh) {
      const Node at = tasks[i].has("id") ? tasks[i]["id"] : tasks[i];
      at.about("task id " + std::to_string(t.id))
          .fail("duplicate task id (also /tasks/" + std::to_string(it->second) + ")");
    }
    cell.tasks.push_back(t);
  }

  if (root.has("collision")) cell.collision = read_collision(root["collision"]);
  if (root.has("search")) {
    const Node search = root["search"];
    cell.search = read_search(search);
    check_search_size(search, cell.search, static_cast<long long>(cell.tasks.size()));
  }
  check_base_columns(robots, cell);
  for (std::size_t i = 0; i < cell.tasks.size(); ++i) check_task_clear_of_columns(tasks[i], cell, i);

  // MODEL.md §4: a task no robot can reach in any configuration is rejected on load.
  for (std::size_t i = 0; i < cell.tasks.size(); ++i) {
    const Task& t = cell.tasks[i];
    bool reachable = false;
    for (const Robot& r : cell.robots) {
      const IkSolutions s = ik(r.model, task_in_base(r, t));
      for (bool v : s.valid) reachable = reachable || v;
      if (reachable) break;
    }
    if (!reachable) {
      std::vector<std::string> reasons;
      for (const Robot& r : cell.robots) reasons.push_back(unreachable_reason(r, t));
      tasks[i].about("task id " + std::to_string(t.id))
          .fail("no robot can reach this task in any configuration (" + join(reasons, "; ") + ")");
    }
  }
  return cell;
}

Cell load_cell(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw InputError(path + ": cannot read the file: " +
                     (ec ? ec.message() : std::string("no such file")));
  if (fs::is_directory(st)) throw InputError(path + ": cannot read the file: it is a directory");
  if (!fs::is_regular_file(st)) throw InputError(path + ": cannot read the file: not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxConfigBytes)
    throw InputError(path + ": the file is too large for a cell config (" + std::to_string(size) +
                     " bytes, at most " + std::to_string(kMaxConfigBytes) + ")");

  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the file: permission denied or unreadable");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the file: read error");
  return parse_cell_text(buffer.str(), path);
}

Cell parse_cell_text(const std::string& text, const std::string& source) {
  // The task count is checked while parsing, so that a config of a million tasks is refused
  // without building its document.
  const json j = parse_json_text(text, source,
                                 TopLevelArrayLimit{"tasks", kMaxTasks, "tasks", kTaskLimitReason});
  return parse_cell(j, source);
}

}  // namespace cellsched::io
