// The data of the HTML report (docs/model.md §8 "Report"): the library's timeline of every robot
// (build_timelines: joints linear in time between visits, dwells held, the return to the first
// task, the rest until T), the contacts the collision checker finds, sampled densely for their
// instants and link pairs, and link points from the library's forward kinematics that the page
// checks its own against.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cellsched/collision.hpp"
#include "cellsched/evaluator.hpp"
#include "cli_util.hpp"
#include "report.hpp"

namespace cellsched::cli {

namespace {

using nlohmann::json;

/// Robot colours of the page, one per robot (kMaxRobots), none red (red marks contacts).
constexpr const char* kRobotColours[] = {"#1f77b4", "#ff9f1c", "#2ca02c", "#9467bd",
                                         "#17becf", "#8c564b", "#e377c2", "#bcbd22"};

/// A pose as 12 numbers: the rotation's rows, each followed by its translation component.
json pose_rows(const Pose& p) {
  json out = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.push_back(p.linear()(r, c));
    out.push_back(p.translation()(r));
  }
  return out;
}

/// Joint values (radians) as a JSON array.
json joints_array(const Joints& q) { return json(std::vector<double>(q.begin(), q.end())); }

/// The configuration's label: Corke's where the model has them, else "k<index>".
std::string visit_label(const RobotModel& m, int config) {
  std::string label = config_label(m, config);
  // append, not "k" + to_string(): GCC 12 warns -Wrestrict (a false positive) on the latter
  if (label.empty()) label.append("k").append(std::to_string(config));
  return label;
}

/// The interval of a timeline that holds time t (the first one whose end is not before t).
const TimelineInterval& interval_at(const Timeline& tl, double t) {
  for (const TimelineInterval& iv : tl)
    if (t <= iv.end) return iv;
  return tl.back();
}

/// "move", "dwell", "wait" or "rest" for one interval of robot `robot`'s timeline.
std::string interval_kind(const Problem& problem, int robot, const RobotTour& tour,
                          const TimelineInterval& iv) {
  if (!iv.is_static()) return "move";
  const RobotTables& tab = problem.robot(robot);
  if (iv.from == tab.home_node() || tour.visits.empty()) return "rest";
  constexpr double kEps = 1e-9;
  if (iv.start >= tour.cycle_time - kEps && tour.cycle_time > 0) return "rest";
  for (const Visit& v : tour.visits) {
    if (tab.node(v.task, v.config) != iv.from) continue;
    if (std::abs(iv.start - v.arrive) <= kEps && iv.end <= v.arrive + problem.dwell(v.task) + kEps)
      return "dwell";
  }
  return "wait";
}

/// The task id of a node, or null for the home pose.
json node_task_id(const Problem& problem, int robot, int node) {
  if (node == problem.robot(robot).home_node()) return nullptr;
  return problem.cell().tasks[node / kConfigs].id;
}

/// The intervals of one robot: kind, times, joints at both ends, task ids and labels.
json intervals_json(const Problem& problem, int robot, const RobotTour& tour, const Timeline& tl) {
  const RobotTables& tab = problem.robot(robot);
  const RobotModel& m = problem.cell().robots[robot].model;
  json out = json::array();
  for (const TimelineInterval& iv : tl) {
    const bool home = iv.from == tab.home_node();
    out.push_back({{"kind", interval_kind(problem, robot, tour, iv)},
                   {"start", iv.start},
                   {"end", iv.end},
                   {"from_task", node_task_id(problem, robot, iv.from)},
                   {"to_task", node_task_id(problem, robot, iv.to)},
                   {"label", home ? "home" : visit_label(m, iv.to % kConfigs)},
                   {"q0", joints_array(tab.joints[iv.from])},
                   {"q1", joints_array(tab.joints[iv.to])}});
  }
  return out;
}

/// Per visit: task id, config, label, arrive, depart, wait (time held beyond the dwell).
json tour_json(const Problem& problem, int robot, const RobotTour& tour, const json& intervals) {
  const RobotModel& m = problem.cell().robots[robot].model;
  json out = json::array();
  const auto& v = tour.visits;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double next = i + 1 < v.size() ? v[i + 1].arrive : std::numeric_limits<double>::max();
    double wait = 0.0;
    for (const json& iv : intervals)
      if (iv["kind"] == "wait" && iv["start"].get<double>() >= v[i].arrive &&
          iv["start"].get<double>() < next)
        wait += iv["end"].get<double>() - iv["start"].get<double>();
    out.push_back({{"task", problem.cell().tasks[v[i].task].id},
                   {"config", v[i].config},
                   {"label", visit_label(m, v[i].config)},
                   {"arrive", v[i].arrive},
                   {"dwell", problem.dwell(v[i].task)},
                   {"wait", wait},
                   {"depart", v[i].arrive + problem.dwell(v[i].task) + wait}});
  }
  return out;
}

/// The robot's model as the page's forward kinematics needs it.
json robot_json(const Problem& problem, int robot) {
  const Robot& r = problem.cell().robots[robot];
  const OpwParameters& p = r.model.opw;
  constexpr int kColours = static_cast<int>(std::size(kRobotColours));
  static_assert(kColours >= kMaxRobots, "one colour per robot");
  const RobotTables& tab = problem.robot(robot);
  return {{"name", r.name},
          {"model", r.model.name},
          {"colour", kRobotColours[robot % kColours]},
          {"base", pose_rows(r.base)},
          {"tool", pose_rows(r.model.tool)},
          {"radii", std::vector<double>(r.model.link_radius.begin(), r.model.link_radius.end())},
          {"home", joints_array(tab.joints[tab.home_node()])},
          {"opw",
           {{"a1", p.a1},
            {"a2", p.a2},
            {"b", p.b},
            {"c1", p.c1},
            {"c2", p.c2},
            {"c3", p.c3},
            {"c4", p.c4},
            {"offsets", std::vector<double>(p.offsets.begin(), p.offsets.end())},
            {"signs", std::vector<double>(p.sign_corrections.begin(), p.sign_corrections.end())}}}};
}

/// Link points from the library at kReportFkSamples times spread over [0, T] (and the ends).
json fk_samples_json(const Problem& problem, int robot, const Timeline& tl, double T) {
  json out = json::array();
  if (tl.empty()) return out;
  for (int k = 0; k <= kReportFkSamples + 1; ++k) {
    const double t = k == 0 ? 0.0 : k > kReportFkSamples ? T : T * (k - 0.5) / kReportFkSamples;
    json pts = json::array();
    for (const Vec3& p : world_link_points_at(problem, robot, interval_at(tl, t), t))
      pts.push_back({p.x(), p.y(), p.z()});
    out.push_back({{"t", t}, {"points", std::move(pts)}});
  }
  return out;
}

/// Per link pair (5·i + j), the capsule gap minus the clearance of robots a and b at time t.
std::array<double, kLinks * kLinks> link_gaps(const Problem& problem, int a,
                                              const TimelineInterval& ia, int b,
                                              const TimelineInterval& ib, double t) {
  auto d = link_pair_distances(world_link_points_at(problem, a, ia, t),
                               world_link_points_at(problem, b, ib, t));
  const auto& ra = problem.cell().robots[a].model.link_radius;
  const auto& rb = problem.cell().robots[b].model.link_radius;
  for (int i = 0; i < kLinks; ++i)
    for (int j = 0; j < kLinks; ++j)
      d[i * kLinks + j] -= ra[i] + rb[j] + problem.cell().collision.clearance;
  return d;
}

/// One contact span being collected: times, smallest gap and the link pairs in touch.
struct ContactSpan {
  double start = 0, end = 0, min_gap = std::numeric_limits<double>::infinity();
  std::array<bool, kLinks * kLinks> links{};
};

/// The span as JSON ({robots, links [[i, j]…], start, end, min_gap}).
json span_json(int a, int b, const ContactSpan& s) {
  json links = json::array();
  for (int k = 0; k < kLinks * kLinks; ++k)
    if (s.links[k]) links.push_back({k / kLinks, k % kLinks});
  return {{"robots", {a, b}},
          {"links", links},
          {"start", s.start},
          {"end", s.end},
          {"min_gap", s.min_gap}};
}

/// Adds the sample at time t with per-link-pair gaps `gaps` to `span` (opened at t if empty).
void extend_span(ContactSpan& span, bool& open, double t,
                 const std::array<double, kLinks * kLinks>& gaps) {
  if (!open) span = ContactSpan{t, t}, open = true;
  span.end = t;
  for (int l = 0; l < kLinks * kLinks; ++l) {
    span.min_gap = std::min(span.min_gap, gaps[l]);
    span.links[l] = span.links[l] || gaps[l] < kContactTolerance;
  }
}

/// Contact spans of one colliding interval pair: the overlap sampled every kReportContactStep;
/// where no sample is within kContactTolerance (a contact shorter than a step), the closest one.
void pair_contacts(const Problem& problem, int a, const TimelineInterval& ia, int b,
                   const TimelineInterval& ib, json& out) {
  const double lo = std::max(ia.start, ib.start), hi = std::min(ia.end, ib.end);
  const bool still = ia.is_static() && ib.is_static();
  const long steps =
      still ? 0 : std::max(1L, std::lround(std::ceil((hi - lo) / kReportContactStep)));
  ContactSpan span;
  ContactSpan closest;
  bool open = false, found = false;
  for (long k = 0; k <= steps; ++k) {
    const double u = steps == 0 ? 0.0 : static_cast<double>(k) / static_cast<double>(steps);
    const double t = lo + (hi - lo) * u;
    const auto gaps = link_gaps(problem, a, ia, b, ib, t);
    const auto low = std::min_element(gaps.begin(), gaps.end());
    if (*low < closest.min_gap) {
      closest = ContactSpan{t, t, *low};
      closest.links[low - gaps.begin()] = true;
    }
    if (*low < kContactTolerance) extend_span(span, open, t, gaps);
    if (open && (*low >= kContactTolerance || k == steps)) {
      if (still) span.end = hi;  // two arms standing still touch over the whole overlap
      out.push_back(span_json(a, b, span));
      open = false;
      found = true;
    }
  }
  if (!found) out.push_back(span_json(a, b, closest));
}

/// Every contact of the schedule: the checker's colliding interval pairs, each sampled densely.
json contacts_json(const Problem& problem, const std::vector<Timeline>& timelines) {
  json out = json::array();
  if (!problem.cell().collision.enabled) return out;
  const CollisionChecker checker(problem);
  for (int a = 0; a < static_cast<int>(timelines.size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(timelines.size()); ++b) {
      std::vector<IntervalPair> pairs;
      checker.count(a, timelines[a], b, timelines[b], &pairs);
      for (const auto& [i, j] : pairs)
        pair_contacts(problem, a, timelines[a][i], b, timelines[b][j], out);
    }
  }
  return out;
}

/// History rows reduced to what the convergence chart draws.
json history_json(const json& result) {
  if (!result.contains("history") || !result["history"].is_array()) return nullptr;
  json out = json::array();
  for (const json& row : result["history"]) {
    if (!row.is_object()) continue;
    json r = json::object();
    for (const char* key : {"generation", "best", "mean", "island_best", "island_mean"})
      if (row.contains(key)) r[key] = row[key];
    out.push_back(std::move(r));
  }
  return out;
}

/// The summary: the evaluation recomputed by the library, and what the file says.
json summary_json(const Problem& problem, const Schedule& schedule, const json& result) {
  const Evaluation e = BatchEvaluator(problem).evaluate(schedule);
  auto field = [&](const char* key) { return result.contains(key) ? result[key] : json(nullptr); };
  json out = {{"objective", e.objective},
              {"cycle_time_s", e.cycle_time},
              {"collisions", e.collisions},
              {"unreachable", e.unreachable},
              {"status", field("status")},
              {"search", field("search")},
              {"file_objective", field("objective")},
              {"collision",
               {{"enabled", problem.cell().collision.enabled},
                {"penalty", problem.cell().collision.penalty},
                {"clearance_m", problem.cell().collision.clearance}}}};
  if (!problem.cell().environment.empty()) out["obstacle_collisions"] = e.obstacle_collisions;
  return out;
}

/// The tasks with position, dwell and the robot that does them (−1: none).
json tasks_json(const Problem& problem, const Schedule& schedule) {
  std::vector<int> owner(problem.n_tasks(), -1);
  for (int r = 0; r < static_cast<int>(schedule.tours.size()); ++r) {
    for (const Visit& v : schedule.tours[r].visits) owner[v.task] = r;
    for (int t : schedule.tours[r].unreachable_tasks) owner[t] = r;
  }
  json out = json::array();
  for (int p = 0; p < problem.n_tasks(); ++p) {
    const Task& t = problem.cell().tasks[p];
    out.push_back({{"id", t.id},
                   {"xyz", {t.xyz.x(), t.xyz.y(), t.xyz.z()}},
                   {"dwell", t.dwell},
                   {"robot", owner[p]}});
  }
  return out;
}

}  // namespace

/// Most mesh triangles the page draws per obstacle (a larger mesh is drawn as its first ones).
constexpr std::size_t kMaxDrawnTriangles = 50000;

/// The obstacles for the 3D view (MODEL.md §3a): kind, pose rows, dimensions, mesh triangles.
json obstacles_json(const Environment& env) {
  json out = json::array();
  static constexpr const char* kKinds[] = {"box", "sphere", "capsule", "cylinder", "mesh"};
  for (const Obstacle& o : env.obstacles) {
    json j = {{"name", o.name},
              {"kind", kKinds[static_cast<int>(o.kind)]},
              {"pose", pose_rows(o.pose)},
              {"size", {o.size.x(), o.size.y(), o.size.z()}},
              {"radius", o.radius},
              {"length", o.length},
              {"tool_may_touch", o.tool_may_touch}};
    if (o.kind == ShapeKind::mesh) {
      json flat = json::array();
      const auto& tris = o.mesh->triangles();
      for (std::size_t i = 0; i < std::min(tris.size(), kMaxDrawnTriangles); ++i)
        for (const Vec3* v : {&tris[i].a, &tris[i].b, &tris[i].c})
          for (int k = 0; k < 3; ++k) flat.push_back(static_cast<float>((*v)[k]));
      j["triangles"] = std::move(flat);
    }
    out.push_back(std::move(j));
  }
  return out;
}

json report_data(const Problem& problem, const Schedule& schedule, const json& result) {
  const std::vector<Timeline> timelines = build_timelines(problem, schedule);
  const double T = schedule.cycle_time();
  json robots = json::array();
  for (int r = 0; r < static_cast<int>(schedule.tours.size()); ++r) {
    const RobotTour& tour = schedule.tours[r];
    json robot = robot_json(problem, r);
    robot["cycle_time"] = tour.cycle_time;
    robot["sets_T"] = T > 0 && tour.cycle_time == T;
    robot["intervals"] = intervals_json(problem, r, tour, timelines[r]);
    robot["tour"] = tour_json(problem, r, tour, robot["intervals"]);
    json unreachable = json::array();
    for (int t : tour.unreachable_tasks) unreachable.push_back(problem.cell().tasks[t].id);
    robot["unreachable_tasks"] = unreachable;
    robot["fk_samples"] = fk_samples_json(problem, r, timelines[r], T);
    robots.push_back(std::move(robot));
  }
  json out = {{"format", "cellsched.report/1"},
              {"cell", problem.cell().name},
              {"T", T},
              {"robots", std::move(robots)},
              {"tasks", tasks_json(problem, schedule)},
              {"contacts", contacts_json(problem, timelines)},
              {"history", history_json(result)},
              {"summary", summary_json(problem, schedule, result)}};
  // Only cells with obstacles or a floor carry them, so other reports keep their data.
  const Environment& env = problem.cell().environment;
  if (!env.obstacles.empty()) out["obstacles"] = obstacles_json(env);
  if (env.has_floor) out["floor_z"] = env.floor_z;
  return out;
}

}  // namespace cellsched::cli
