// Result / schedule JSON (MODEL.md §8).
#include "cellsched/io/result.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "cellsched/coordination.hpp"
#include "cellsched/error.hpp"
#include "cellsched/io/files.hpp"
#include "contacts.hpp"

namespace cellsched::io {

namespace {

using nlohmann::json;

constexpr std::array<std::string_view, 6> kStatuses = {"completed", "time_limit",  "target_reached",
                                                       "stalled",   "interrupted", "running"};
/// Missing tasks named in one message before "…".
constexpr std::size_t kMaxMissingListed = 10;

std::string quoted(const std::string& name) { return "'" + name + "'"; }

json interlocks_json(const Problem& problem, const std::vector<Interlock>& interlocks) {
  json out = json::array();
  const Cell& cell = problem.cell();
  for (const Interlock& l : interlocks)
    out.push_back({{"robot", cell.robots[l.robot].name},
                   {"visit", l.visit},
                   {"wait_s", l.wait},
                   {"until",
                    {{"robot", cell.robots[l.until_robot].name},
                     {"visit", l.until_visit},
                     {"event", l.until_depart ? "depart" : "arrive"}}}});
  return out;
}

/// Interlocks of a schedule whose waits are written out: each wait ends at the first other robot
/// (config order) that departs from or arrives at a visit at that instant (1 ns); none: left out.
std::vector<Interlock> interlocks_as_written(const Problem& problem, const Schedule& s) {
  std::vector<Interlock> out;
  const int m = static_cast<int>(s.tours.size());
  for (int b = 0; b < m; ++b)
    for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i) {
      const Visit& v = s.tours[b].visits[i];
      if (!(v.wait > 0.0)) continue;
      const double d = v.depart(problem);
      bool found = false;
      for (int h = 0; h < m && !found; ++h) {
        if (h == b) continue;
        const auto& hv = s.tours[h].visits;
        for (std::size_t j = 0; j < hv.size() && !found; ++j) {
          // A return to the first visit arrives at t_β; a one-visit tour never departs.
          const double arrive = j == 0 ? s.tours[h].cycle_time : hv[j].arrive;
          if (hv.size() > 1 && std::abs(hv[j].depart(problem) - d) <= 1e-9) {
            out.push_back({b, static_cast<int>(i), v.wait, h, static_cast<int>(j), true});
            found = true;
          } else if (hv.size() > 1 && std::abs(arrive - d) <= 1e-9) {
            out.push_back({b, static_cast<int>(i), v.wait, h, static_cast<int>(j), false});
            found = true;
          }
        }
      }
    }
  return out;
}

/// Where a value sits: the JSON pointer and, inside a visit, "robot 'x', visit i".
struct Where {
  const std::string& source;
  std::string pointer;
  std::string subject;

  Where at(const std::string& key) const { return {source, pointer + "/" + key, subject}; }
  Where at(std::size_t i) const { return {source, pointer + "/" + std::to_string(i), subject}; }
  Where about(std::string s) const { return {source, pointer, std::move(s)}; }

  [[noreturn]] void fail(const std::string& what) const {
    std::string msg = source + ": " + (pointer.empty() ? "/" : pointer) + ": ";
    if (!subject.empty()) msg += subject + ": ";
    throw InputError(msg + what);
  }
};

std::string unknown_key_message(const std::string& key, const std::string& allowed) {
  return "unknown key \"" + key + "\" (allowed: " + allowed + ")";
}

void expect_object(const json& v, const Where& w, std::initializer_list<std::string_view> allowed) {
  if (!v.is_object()) w.fail("expected an object, got " + describe_type(v));
  const auto is_allowed = [&](const std::string& key) {
    for (std::string_view a : allowed)
      if (key == a) return true;
    return false;
  };
  for (const auto& [key, _] : v.items()) {
    if (is_allowed(key)) continue;
    std::string list;
    for (std::string_view a : allowed) {
      if (!list.empty()) list += ", ";
      list += a;
    }
    w.at(key).fail(unknown_key_message(key, list));
  }
}

const json& expect_array(const json& v, const Where& w, std::string_view what) {
  if (!v.is_array())
    w.fail("expected an array of " + std::string(what) + ", got " + describe_type(v));
  return v;
}

/// An integer (3.0 accepted, 3.5 not) in the range of int.
long long integer(const json& v, const Where& w) {
  constexpr long long lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi))
      w.fail("integer " + std::to_string(u) + " is too large");
    return static_cast<long long>(u);
  }
  if (v.is_number_integer()) {
    const auto x = v.get<long long>();
    if (x < lo || x > hi) w.fail("integer " + std::to_string(x) + " is out of range");
    return x;
  }
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (!std::isfinite(x) || x != std::floor(x) || x < lo || x > hi)
      w.fail("expected an integer, got " + number_text(x));
    return static_cast<long long>(x);
  }
  w.fail("expected an integer, got " + describe_type(v));
}

double number(const json& v, const Where& w) {
  if (!v.is_number()) w.fail("expected a number, got " + describe_type(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) w.fail("expected a finite number, got " + number_text(x));
  return x;
}

std::string valid_list(const RobotTables& t, int task) {
  std::string out;
  for (int k = 0; k < kConfigs; ++k)
    if (t.valid[t.node(task, k)]) out += (out.empty() ? "" : ", ") + std::to_string(k);
  return out;
}

/// Where a task was met first, for "visited twice" messages.
struct FirstSeen {
  int robot = -1;         ///< −1: not yet seen
  std::size_t visit = 0;  ///< index in the tour or in unreachable_tasks
  bool unreachable = false;
};

std::string first_seen_text(const FirstSeen& f, const Problem& problem) {
  const std::string name = quoted(problem.cell().robots[f.robot].name);
  if (f.unreachable)
    return "first listed by robot " + name + " in unreachable_tasks[" + std::to_string(f.visit) +
           "]";
  return "first by robot " + name + " at visit " + std::to_string(f.visit);
}

/// Task index of the id at `v`; InputError for a non-integer or an id not in the config.
int task_of(const Problem& problem, const json& v, const Where& w) {
  const long long id = integer(v, w);
  const int index = problem.cell().task_index(static_cast<int>(id));
  if (index < 0) w.fail("unknown task id " + std::to_string(id) + " (not a task of the config)");
  return index;
}

Visit read_visit(const Problem& problem, int robot, const json& v, const Where& w,
                 std::vector<FirstSeen>& seen, std::size_t visit_index, double& depart) {
  const Robot& r = problem.cell().robots[robot];
  const RobotTables& tables = problem.robot(robot);
  expect_object(v, w, {"task", "config", "label", "joints_deg", "arrive_s", "depart_s", "wait_s"});
  if (!v.contains("task")) w.fail("missing \"task\"");
  if (!v.contains("config")) w.fail("missing \"config\"");

  const int task = task_of(problem, v["task"], w.at("task"));
  const int id = problem.cell().tasks[task].id;
  if (seen[task].robot >= 0)
    w.at("task").fail("task " + std::to_string(id) + " is visited twice (" +
                      first_seen_text(seen[task], problem) + ")");
  seen[task] = {robot, visit_index, false};

  const long long config = integer(v["config"], w.at("config"));
  if (config < 0 || config >= kConfigs)
    w.at("config").fail("config " + std::to_string(config) + " is not in 0…7");
  const int k = static_cast<int>(config);
  if (!problem.cell().tasks[task].allows(robot))
    w.fail(
        "robot " + quoted(r.name) + " may not do task " + std::to_string(id) +
        " (its \"robots\" in the config); list it in \"unreachable_tasks\" of this robot instead");
  if (!tables.reachable(task))
    w.fail("robot " + quoted(r.name) + " cannot reach task " + std::to_string(id) +
           " in any configuration; list it in \"unreachable_tasks\" of this robot instead");
  if (!tables.valid[tables.node(task, k)])
    w.at("config").fail("config " + std::to_string(k) +
                        " is not a valid IK configuration of robot " + quoted(r.name) +
                        " at task " + std::to_string(id) + " (valid: " + valid_list(tables, task) +
                        ")");

  if (v.contains("label") && !v["label"].is_null()) {
    const json& label = v["label"];
    if (!label.is_string())
      w.at("label").fail("expected a string or null, got " + describe_type(label));
    if (!r.model.has_puma_labels)
      w.at("label").fail("robot " + quoted(r.name) + " (model " + r.model.name +
                         ") has no configuration labels; give null or leave it out");
    const std::string expected(puma_label(k));
    if (label.get<std::string>() != expected)
      w.at("label").fail("label \"" + label.get<std::string>() + "\" does not match config " +
                         std::to_string(k) + " (\"" + expected + "\")");
  }
  if (v.contains("joints_deg")) {
    const json& q = v["joints_deg"];
    const Where wq = w.at("joints_deg");
    expect_array(q, wq, "6 numbers");
    if (q.size() != kJoints) wq.fail("expected 6 numbers, got " + std::to_string(q.size()));
    const Joints& expected = tables.joints[tables.node(task, k)];
    for (std::size_t j = 0; j < kJoints; ++j) {
      const double given = number(q[j], wq.at(j));
      const double want = expected[j] * kRadToDeg;
      if (!(std::abs(given - want) <= kJointsMatchToleranceDeg))
        wq.at(j).fail("joint " + std::to_string(j + 1) + " is " + number_text(given) +
                      " deg but config " + std::to_string(k) + " of robot " + quoted(r.name) +
                      " at task " + std::to_string(id) + " has " + number_text(want) + " deg");
    }
  }
  if (v.contains("arrive_s")) number(v["arrive_s"], w.at("arrive_s"));
  if (v.contains("wait_s")) number(v["wait_s"], w.at("wait_s"));
  depart = std::numeric_limits<double>::quiet_NaN();
  if (v.contains("depart_s")) {
    depart = number(v["depart_s"], w.at("depart_s"));
    if (!std::isfinite(depart)) w.at("depart_s").fail("expected a finite number");
  }
  return {task, k, 0.0};
}

RobotTour read_tour(const Problem& problem, int robot, const json& v, const Where& w,
                    std::vector<FirstSeen>& seen, std::vector<double>& departs) {
  const Robot& r = problem.cell().robots[robot];
  const RobotTables& tables = problem.robot(robot);
  expect_object(v, w, {"name", "cycle_time_s", "tour", "unreachable_tasks"});
  if (v.contains("name")) {
    const json& name = v["name"];
    if (!name.is_string()) w.at("name").fail("expected a string, got " + describe_type(name));
    if (name.get<std::string>() != r.name)
      w.at("name").fail("robot " + quoted(name.get<std::string>()) + " does not match robot " +
                        std::to_string(robot) + " of the config, " + quoted(r.name) +
                        " (robots are matched by order)");
  }
  if (v.contains("cycle_time_s")) number(v["cycle_time_s"], w.at("cycle_time_s"));
  if (!v.contains("tour")) w.fail("robot " + quoted(r.name) + ": missing \"tour\"");

  RobotTour tour;
  const Where wt = w.at("tour");
  const json& visits = expect_array(v["tour"], wt, "visits");
  tour.visits.reserve(visits.size());
  departs.assign(visits.size(), 0.0);
  for (std::size_t i = 0; i < visits.size(); ++i) {
    const Where wv = wt.at(i).about("robot " + quoted(r.name) + ", visit " + std::to_string(i));
    tour.visits.push_back(read_visit(problem, robot, visits[i], wv, seen, i, departs[i]));
  }

  if (v.contains("unreachable_tasks")) {
    const Where wu = w.at("unreachable_tasks");
    const json& list = expect_array(v["unreachable_tasks"], wu, "task ids");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Where wi = wu.at(i).about("robot " + quoted(r.name));
      const int task = task_of(problem, list[i], wi);
      const int id = problem.cell().tasks[task].id;
      if (seen[task].robot >= 0)
        wi.fail("task " + std::to_string(id) + " appears twice (" +
                first_seen_text(seen[task], problem) + ")");
      seen[task] = {robot, i, true};
      if (tables.reachable(task))
        wi.fail("task " + std::to_string(id) + " is listed as unreachable, but robot " +
                quoted(r.name) + " reaches it in configurations " + valid_list(tables, task));
      tour.unreachable_tasks.push_back(task);
    }
  }
  return tour;
}

/// Explicit depart_s (MODEL.md §3b, §8): the schedule's waits as written, each departure at or
/// after its arrival plus dwell (1 ns of rounding allowed).
void read_departures(const Problem& problem, const std::vector<std::vector<double>>& departs,
                     const Where& wr, Schedule& s) {
  for (const auto& d : departs)
    for (double x : d) s.waits_given = s.waits_given || !std::isnan(x);
  if (!s.waits_given) return;
  for (int b = 0; b < problem.n_robots(); ++b) {
    const RobotTables& tables = problem.robot(b);
    RobotTour& tour = s.tours[b];
    double t = 0.0;
    for (std::size_t i = 0; i < tour.visits.size(); ++i) {
      Visit& v = tour.visits[i];
      if (i > 0) {
        const Visit& prev = tour.visits[i - 1];
        t += tables.tau(tables.node(prev.task, prev.config), tables.node(v.task, v.config));
      }
      const double ready = t + problem.dwell(v.task);
      const double d = departs[b][i];
      if (!std::isnan(d)) {
        if (d < ready - 1e-9)
          wr.at(static_cast<std::size_t>(b))
              .at("tour")
              .at(i)
              .at("depart_s")
              .about("robot " + quoted(problem.cell().robots[b].name) + ", visit " +
                     std::to_string(i))
              .fail("departs at " + number_text(d) + " s, before its arrival " + number_text(t) +
                    " s plus its dwell " + number_text(problem.dwell(v.task)) + " s");
        v.wait = std::max(0.0, d - ready);
      }
      t = ready + v.wait;
    }
  }
}

/// `priority` (MODEL.md §3b, §8): every robot's name once, highest priority first.
std::vector<int> read_priority(const Problem& problem, const json& v, const Where& w) {
  const json& names = expect_array(v, w, "robot names");
  const auto& robots = problem.cell().robots;
  if (names.size() != robots.size())
    w.fail("expected the " + std::to_string(robots.size()) + " robots' names in priority order, got " +
           std::to_string(names.size()));
  std::vector<int> order;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Where wi = w.at(i);
    if (!names[i].is_string()) wi.fail("expected a robot name, got " + describe_type(names[i]));
    const std::string name = names[i].get<std::string>();
    const auto it = std::find_if(robots.begin(), robots.end(),
                                 [&name](const Robot& r) { return r.name == name; });
    if (it == robots.end()) wi.fail("no robot is named " + quoted(name));
    const int b = static_cast<int>(it - robots.begin());
    if (std::find(order.begin(), order.end(), b) != order.end())
      wi.fail("robot " + quoted(name) + " appears twice");
    order.push_back(b);
  }
  return order;
}

}  // namespace

bool is_result_status(const std::string& status) noexcept {
  for (std::string_view s : kStatuses)
    if (status == s) return true;
  return false;
}

nlohmann::json result_to_json(const Problem& problem, const Schedule& schedule,
                              const Evaluation& evaluation, const ResultInfo& info) {
  if (!is_result_status(info.status))
    throw std::invalid_argument("result_to_json: unknown status \"" + info.status + "\"");
  if (static_cast<int>(schedule.tours.size()) != problem.n_robots())
    throw std::invalid_argument("result_to_json: the schedule has " +
                                std::to_string(schedule.tours.size()) + " tours for " +
                                std::to_string(problem.n_robots()) + " robots");
  const Cell& cell = problem.cell();
  // `wait` mode: the waits the evaluator chose for these visits, unless given as written.
  Schedule coordinated;
  std::vector<Interlock> interlocks;
  const bool waiting = cell.coordination == Coordination::wait && cell.collision.enabled;
  if (waiting && !schedule.waits_given) {
    coordinated = schedule;
    interlocks = coordinate(problem, coordinated);
  } else if (schedule.waits_given) {
    interlocks = interlocks_as_written(problem, schedule);
  }
  const Schedule& timed = waiting && !schedule.waits_given ? coordinated : schedule;
  json robots = json::array();
  for (int b = 0; b < problem.n_robots(); ++b) {
    const Robot& r = cell.robots[b];
    const RobotTables& tables = problem.robot(b);
    const RobotTour& tour = timed.tours[b];
    json visits = json::array();
    for (const Visit& v : tour.visits) {
      json joints = json::array();
      for (double q : tables.joints[tables.node(v.task, v.config)]) joints.push_back(q * kRadToDeg);
      visits.push_back({{"task", cell.tasks[v.task].id},
                        {"config", v.config},
                        {"label", r.model.has_puma_labels ? json(std::string(puma_label(v.config)))
                                                          : json(nullptr)},
                        {"joints_deg", joints},
                        {"arrive_s", v.arrive},
                        {"depart_s", v.depart(problem)},
                        {"wait_s", v.wait}});
    }
    json unreachable = json::array();
    for (int task : tour.unreachable_tasks) unreachable.push_back(cell.tasks[task].id);
    robots.push_back({{"name", r.name},
                      {"cycle_time_s", tour.cycle_time},
                      {"tour", visits},
                      {"unreachable_tasks", unreachable}});
  }
  json out = {{"format", kResultFormat},
              {"status", info.status},
              {"objective", evaluation.objective},
              {"cycle_time_s", evaluation.cycle_time},
              {"collisions", evaluation.collisions},
              {"unreachable", evaluation.unreachable},
              {"robots", robots},
              {"coordination", cell.coordination == Coordination::wait ? "wait" : "penalty"},
              {"interlocks", interlocks_json(problem, interlocks)},
              {"search", info.search.is_null() ? json::object() : info.search}};
  // `wait` mode: the priority order the waits were chosen in (only there, so other results keep
  // their bytes).
  if (waiting) {
    json priority = json::array();
    const std::vector<int> order =
        schedule.priority.empty() ? priority_order({}, problem.n_robots()) : schedule.priority;
    for (int b : order) priority.push_back(cell.robots[b].name);
    out["priority"] = priority;
  }
  // Only cells with obstacles or a floor have the count, so other results keep their bytes (§8).
  if (!cell.environment.empty()) {
    out["obstacle_collisions"] = evaluation.obstacle_collisions;
    out["contacts"] = contacts_json(problem, timed, info.evaluator);
  }
  if (!info.history.is_null()) out["history"] = info.history;
  return out;
}

Schedule read_schedule(const Problem& problem, const nlohmann::json& j, const std::string& source) {
  const Where root{source, "", ""};
  expect_object(
      j, root,
      {"format", "status", "objective", "cycle_time_s", "collisions", "obstacle_collisions",
       "contacts", "unreachable", "robots", "coordination", "priority", "interlocks", "search",
       "history"});
  if (j.contains("format")) {
    const json& f = j["format"];
    if (!f.is_string() || f.get<std::string>() != kResultFormat)
      root.at("format").fail(
          std::string("expected \"") + kResultFormat + "\", got " +
          (f.is_string() ? "\"" + f.get<std::string>() + "\"" : describe_type(f)));
  }
  if (!j.contains("robots")) root.fail("missing \"robots\"");
  const Where wr = root.at("robots");
  const json& robots = expect_array(j["robots"], wr, "robots");
  if (static_cast<int>(robots.size()) != problem.n_robots())
    wr.fail("expected " + std::to_string(problem.n_robots()) + " robots (as in the config), got " +
            std::to_string(robots.size()));

  Schedule s;
  std::vector<FirstSeen> seen(static_cast<std::size_t>(problem.n_tasks()));
  std::vector<std::vector<double>> departs(static_cast<std::size_t>(problem.n_robots()));
  for (int b = 0; b < problem.n_robots(); ++b)
    s.tours.push_back(read_tour(problem, b, robots[static_cast<std::size_t>(b)],
                                wr.at(static_cast<std::size_t>(b)), seen, departs[b]));

  std::string missing;
  std::size_t n_missing = 0;
  for (int p = 0; p < problem.n_tasks(); ++p) {
    if (seen[p].robot >= 0) continue;
    if (n_missing++ < kMaxMissingListed)
      missing += (missing.empty() ? "" : ", ") + std::to_string(problem.cell().tasks[p].id);
  }
  if (n_missing > kMaxMissingListed) missing += ", …";
  if (n_missing > 0)
    wr.fail(std::string(n_missing == 1 ? "task " : "tasks ") + missing +
            (n_missing == 1 ? " is" : " are") + " in no robot's tour or unreachable_tasks");

  read_departures(problem, departs, wr, s);
  if (j.contains("priority")) s.priority = read_priority(problem, j["priority"], root.at("priority"));
  compute_times(problem, s);
  return s;
}

Schedule load_schedule(const Problem& problem, const std::string& path) {
  return read_schedule(problem, read_json_file(path), path);
}

}  // namespace cellsched::io
