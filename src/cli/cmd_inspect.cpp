// `cellsched inspect CONFIG`: which robot reaches which task in which configurations (MODEL.md §1,
// V(β, p)), which robots may do it (tasks[].robots) and why the others cannot, a per-robot summary
// and warnings for tasks only one of their allowed robots can reach.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct InspectOptions {
  std::string config;
  bool json = false;
};

/// IK of one task for one robot; a robot the task does not allow has no valid configuration.
struct Reach {
  IkSolutions ik;
  int n_valid = 0;
  bool any_real = false;
  bool allowed = true;
  std::array<int, kConfigs> blocked_by{-1, -1, -1, -1, -1, -1, -1, -1};  ///< obstacle, or −1
  int n_blocked = 0;  ///< IK-valid configurations an obstacle blocks (MODEL.md §3a)
};

/// Per robot: tasks reached and configurations over them.
struct RobotSummary {
  int tasks_reachable = 0;
  int configurations = 0;
  int min_per_task = kConfigs;
  int max_per_task = 0;
};

std::string fmt(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

/// A joint angle in degrees, 2 decimals, 9 wide; no "-0.00".
std::string angle_text(double deg) {
  const double shown = std::round(deg * 100.0) / 100.0;
  return fmt("%9.2f", shown == 0.0 ? 0.0 : shown);
}

/// "[0.6, 0.2, 0.35]" with up to 4 decimals.
std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s << '[';
  for (int i = 0; i < 3; ++i) {
    std::string t = fmt("%.4f", v[i] == 0.0 ? 0.0 : v[i]);
    t.erase(t.find_last_not_of('0') + 1);
    if (t.back() == '.') t.pop_back();
    if (t == "-0") t = "0";
    s << (i ? ", " : "") << t;
  }
  s << ']';
  return s.str();
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

/// Why a robot cannot do a task: "not_allowed", "out_of_reach", "joint_limits" (or "" if it can).
std::string reason_key(const Reach& r) {
  if (!r.allowed) return "not_allowed";
  if (r.n_valid > 0) return "";
  if (r.n_blocked > 0) return "blocked";
  return r.any_real ? "joint_limits" : "out_of_reach";
}

std::string why_unreachable(const Reach& r) {
  if (!r.allowed) return "none (not allowed: tasks[].robots does not name it)";
  if (r.n_blocked > 0) return "none (every valid configuration is blocked by an obstacle)";
  return r.any_real ? "none (every solution violates the joint limits)" : "none (out of reach)";
}

/// The names of the robots task p allows.
std::vector<std::string> allowed_names(const Cell& cell, std::size_t p) {
  std::vector<std::string> out;
  for (std::size_t b = 0; b < cell.robots.size(); ++b)
    if (cell.tasks[p].allows(static_cast<int>(b))) out.push_back(cell.robots[b].name);
  return out;
}

/// Every task's IK per robot, each robot's summary and the warnings.
struct ReachTable {
  std::vector<std::vector<Reach>> reach;  ///< [task][robot]
  std::vector<RobotSummary> summary;      ///< [robot]
  std::vector<std::string> warnings;
};

/// Takes configurations whose pose touches an obstacle out of the valid ones (Problem's rule).
void mark_blocked(const Cell& cell, std::size_t b, Reach& r) {
  const Environment& env = cell.environment;
  if (env.empty() || !r.allowed) return;
  const Robot& robot = cell.robots[b];
  const double clearance = cell.collision.enabled ? cell.collision.clearance : 0.0;
  for (int k = 0; k < kConfigs; ++k) {
    if (!r.ik.valid[k]) continue;
    std::array<Vec3, kLinkPoints> pts = link_points(robot.model, r.ik.joints[k]);
    for (Vec3& x : pts) x = robot.base * x;
    r.blocked_by[k] = env.blocking(pts, robot.model.link_radius, clearance);
    if (r.blocked_by[k] < 0) continue;
    r.ik.valid[k] = false;
    ++r.n_blocked;
  }
}

ReachTable reach_table(const Cell& cell) {
  const std::size_t n_robots = cell.robots.size(), n_tasks = cell.tasks.size();
  ReachTable t{std::vector<std::vector<Reach>>(n_tasks, std::vector<Reach>(n_robots)),
               std::vector<RobotSummary>(n_robots),
               {}};
  for (std::size_t p = 0; p < n_tasks; ++p) {
    std::vector<std::string> reached_by;
    for (std::size_t b = 0; b < n_robots; ++b) {
      Reach& r = t.reach[p][b];
      r.allowed = cell.tasks[p].allows(static_cast<int>(b));
      r.ik = ik(cell.robots[b].model, task_in_base(cell.robots[b], cell.tasks[p]));
      mark_blocked(cell, b, r);
      for (int k = 0; k < kConfigs; ++k) {
        r.n_valid += r.ik.valid[k] && r.allowed ? 1 : 0;
        r.any_real = r.any_real || r.ik.reachable[k];
      }
      if (r.n_valid == 0) continue;
      RobotSummary& s = t.summary[b];
      ++s.tasks_reachable;
      s.configurations += r.n_valid;
      s.min_per_task = std::min(s.min_per_task, r.n_valid);
      s.max_per_task = std::max(s.max_per_task, r.n_valid);
      reached_by.push_back(cell.robots[b].name);
    }
    if (reached_by.size() == 1 && allowed_names(cell, p).size() > 1)
      t.warnings.push_back("task " + std::to_string(cell.tasks[p].id) + " is reachable by robot " +
                           reached_by.front() + " only");
  }
  for (RobotSummary& s : t.summary)
    if (s.tasks_reachable == 0) s.min_per_task = 0;
  return t;
}

Json robots_json(const Cell& cell, const ReachTable& t) {
  Json robots = Json::array();
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    const Robot& r = cell.robots[b];
    robots.push_back({{"name", r.name},
                      {"model", r.model.name},
                      {"base", pose_json(r.base)},
                      {"tool", pose_json(r.model.tool)},
                      {"tasks_reachable", t.summary[b].tasks_reachable},
                      {"configurations", t.summary[b].configurations},
                      {"min_configurations_per_task", t.summary[b].min_per_task},
                      {"max_configurations_per_task", t.summary[b].max_per_task}});
  }
  return robots;
}

Json task_json(const Cell& cell, const ReachTable& t, std::size_t p) {
  Json per_robot = Json::array(), reached_by = Json::array();
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    const Robot& r = cell.robots[b];
    const Reach& re = t.reach[p][b];
    Json configs = Json::array();
    for (int k = 0; k < kConfigs; ++k) {
      if (!re.ik.valid[k] || !re.allowed) continue;
      configs.push_back({{"config", k},
                         {"label", config_label_json(r.model, k)},
                         {"joints_deg", joints_deg_json(re.ik.joints[k])}});
    }
    if (re.n_valid > 0) reached_by.push_back(r.name);
    const std::string reason = reason_key(re);
    Json entry = {{"robot", r.name},
                  {"allowed", re.allowed},
                  {"in_reach", re.any_real},
                  {"valid_configs", configs},
                  {"cannot", reason.empty() ? Json(nullptr) : Json(reason)}};
    if (!cell.environment.empty()) {
      Json blocked = Json::array();
      for (int k = 0; k < kConfigs; ++k)
        if (re.blocked_by[k] >= 0)
          blocked.push_back({{"config", k},
                             {"label", config_label_json(r.model, k)},
                             {"blocked_by", cell.environment.name(re.blocked_by[k])}});
      entry["blocked_configs"] = blocked;
    }
    per_robot.push_back(entry);
  }
  const Task& task = cell.tasks[p];
  return {{"id", task.id},
          {"xyz", vec3_json(task.xyz)},
          {"rpy_deg", vec3_json(task.rpy * kRadToDeg)},
          {"dwell_s", task.dwell},
          {"allowed_robots", allowed_names(cell, p)},
          {"reachable_by", reached_by},
          {"robots", per_robot}};
}

Json inspect_json(const Cell& cell, const ReachTable& t, const std::string& source) {
  Json tasks = Json::array();
  for (std::size_t p = 0; p < cell.tasks.size(); ++p) tasks.push_back(task_json(cell, t, p));
  return {{"cell", cell.name},
          {"source", source},
          {"robots", robots_json(cell, t)},
          {"tasks", tasks},
          {"warnings", t.warnings}};
}

/// The valid configurations of task p per robot, one line each.
void task_text(std::ostream& out, const Cell& cell, const ReachTable& t, std::size_t p,
               std::size_t name_w) {
  const Task& task = cell.tasks[p];
  out << "task " << task.id << "  xyz " << vec_text(task.xyz) << "  rpy_deg "
      << vec_text(task.rpy * kRadToDeg);
  if (task.dwell > 0) out << "  dwell " << fmt("%g", task.dwell) << " s";
  const std::vector<std::string> allowed = allowed_names(cell, p);
  if (allowed.size() < cell.robots.size()) {
    out << "  robots";
    for (std::size_t i = 0; i < allowed.size(); ++i) out << (i ? ", " : " ") << allowed[i];
  }
  out << '\n';
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    const Robot& r = cell.robots[b];
    const Reach& re = t.reach[p][b];
    if (re.n_valid == 0) out << "  " << pad(r.name, name_w) << why_unreachable(re) << '\n';
    bool first = re.n_valid > 0;
    for (int k = 0; k < kConfigs; ++k) {
      const bool blocked = re.blocked_by[k] >= 0;
      if ((!re.ik.valid[k] && !blocked) || !re.allowed) continue;
      out << "  " << pad(first ? r.name : "", name_w) << k << ' '
          << pad(config_label(r.model, k), 4);
      for (double x : re.ik.joints[k]) out << angle_text(x * kRadToDeg);
      if (blocked) out << "  blocked by " << cell.environment.name(re.blocked_by[k]);
      out << '\n';
      first = false;
    }
  }
}

void summary_text(std::ostream& out, const Cell& cell, const ReachTable& t, std::size_t name_w) {
  out << "\nsummary\n";
  out << "  " << pad("robot", name_w) << pad("tasks reached", 16) << pad("configurations", 17)
      << "per task (min-max)\n";
  for (std::size_t b = 0; b < cell.robots.size(); ++b) {
    const RobotSummary& s = t.summary[b];
    out << "  " << pad(cell.robots[b].name, name_w)
        << pad(std::to_string(s.tasks_reachable) + "/" + std::to_string(cell.tasks.size()), 16)
        << pad(std::to_string(s.configurations), 17) << s.min_per_task << '-' << s.max_per_task
        << '\n';
  }
  out << "\nwarnings\n";
  bool everyone = true;
  for (const RobotSummary& s : t.summary)
    everyone = everyone && s.tasks_reachable == static_cast<int>(cell.tasks.size());
  if (t.warnings.empty())
    out << (everyone ? "  none: every task is reachable by every robot\n"
                     : "  none: every task that allows several robots is reachable by more "
                       "than one of them\n");
  for (const std::string& w : t.warnings) out << "  " << w << '\n';
}

std::string inspect_text(const Cell& cell, const ReachTable& t, const std::string& source) {
  std::size_t name_w = 5;
  for (const Robot& r : cell.robots) name_w = std::max(name_w, r.name.size());
  name_w += 2;
  std::ostringstream out;
  out << "cell \"" << cell.name << "\" (" << source << "): " << cell.robots.size() << " robots, "
      << cell.tasks.size() << " tasks\n\n";
  out << "robots\n";
  out << "  " << pad("name", name_w) << pad("model", 16) << pad("base xyz (m)", 22)
      << "base rpy (deg)\n";
  for (const Robot& r : cell.robots) {
    out << "  " << pad(r.name, name_w) << pad(r.model.name, 16)
        << pad(vec_text(r.base.translation()), 22)
        << vec_text(rpy_from_rotation(r.base.linear()) * kRadToDeg) << '\n';
  }
  out << "\ntasks: valid configurations k per robot, joints q1…q6 in degrees\n";
  for (std::size_t p = 0; p < cell.tasks.size(); ++p) task_text(out, cell, t, p, name_w);
  summary_text(out, cell, t, name_w);
  return out.str();
}

void run_inspect(const InspectOptions& o) {
  const Cell cell = read_cell(o.config);
  const ReachTable table = reach_table(cell);
  if (o.json) {
    print_json(inspect_json(cell, table, o.config));
    return;
  }
  std::cout << inspect_text(cell, table, o.config) << std::flush;
}

}  // namespace

void register_inspect(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<InspectOptions>();
  CLI::App* sub = app.add_subcommand(
      "inspect", "Per task and robot the valid IK configurations, a reach summary and warnings");
  sub->add_option("config", opts->config, "Cell config (JSON)")->required();
  sub->add_flag("--json", opts->json, "Write JSON instead of a table");
  sub->callback([opts, &outcome] {
    run_inspect(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
