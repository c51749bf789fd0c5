// Chromosome decoding (MODEL.md §5), gene resolution, cycle times (Eq. 2–5) and encode/decode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "cellsched/schedule.hpp"

namespace cellsched {
namespace {

/// Two PUMA 560s facing each other 1.2 m apart, with a few tasks in between.
Cell facing_cell(int n_tasks, double dwell) {
  Cell cell;
  cell.name = "test";
  Robot left{"left", *builtin_model("puma560"), Pose::Identity(), {}};
  Robot right{
      "right", *builtin_model("puma560"), make_pose({1.2, 0, 0}, {0, 0, std::numbers::pi}), {}};
  cell.robots = {left, right};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.45, 0.75), y(-0.3, 0.3), z(0.3, 0.6);
  for (int i = 0; i < n_tasks; ++i) {
    Task t;
    t.id = 10 + i;
    t.xyz = {x(rng), y(rng), z(rng)};
    t.rpy = {std::numbers::pi, 0, 0};
    t.dwell = dwell * i;
    cell.tasks.push_back(t);
  }
  return cell;
}

TEST(Problem, ResolvesGenesToFirstValidConfiguration) {
  const Problem problem(facing_cell(6, 0.0));
  for (int b = 0; b < 2; ++b) {
    const RobotTables& t = problem.robot(b);
    for (int p = 0; p < problem.n_tasks(); ++p) {
      ASSERT_TRUE(t.reachable(p));
      for (int g = 0; g < kConfigs; ++g) {
        int expected = -1;
        for (int step = 0; step < kConfigs && expected < 0; ++step)
          if (t.valid[t.node(p, (g + step) % kConfigs)]) expected = (g + step) % kConfigs;
        EXPECT_EQ(t.resolve[t.node(p, g)], expected);
      }
    }
  }
}

TEST(Problem, MoveTimeIsSlowestJoint) {
  const Problem problem(facing_cell(4, 0.0));
  const RobotTables& t = problem.robot(0);
  const RobotModel& m = problem.cell().robots[0].model;
  const int a = t.node(0, t.resolve[t.node(0, 0)]);
  const int b = t.node(3, t.resolve[t.node(3, 5)]);
  double expected = 0.0;
  for (int j = 0; j < kJoints; ++j)
    expected = std::max(expected, std::abs(t.joints[b][j] - t.joints[a][j]) / m.joint_speed[j]);
  EXPECT_DOUBLE_EQ(t.tau(a, b), expected);
  EXPECT_DOUBLE_EQ(t.tau(a, b), t.tau(b, a));
  EXPECT_DOUBLE_EQ(t.tau(a, a), 0.0);
}

TEST(Decode, SplitsSequenceAndComputesCycleTimes) {
  const Problem problem(facing_cell(6, 0.25));
  Chromosome c;
  c.seq = {4, 1, 5, 0, 2, 3};
  c.cfg = {0, 3, 7, 2, 6, 1};
  c.split = {1, 0, 1, 0};  // two ones: N1 = 3
  ASSERT_EQ(c.n1(), 3);
  const Schedule s = decode(problem, c);
  ASSERT_EQ(s.tours.size(), 2u);
  ASSERT_EQ(s.tours[0].visits.size(), 3u);
  ASSERT_EQ(s.tours[1].visits.size(), 3u);
  for (int b = 0; b < 2; ++b) {
    const RobotTables& t = problem.robot(b);
    const RobotTour& tour = s.tours[b];
    double time = 0.0;
    for (std::size_t i = 0; i < tour.visits.size(); ++i) {
      const std::size_t pos = (b == 0 ? 0 : 3) + i;
      EXPECT_EQ(tour.visits[i].task, c.seq[pos]);
      EXPECT_EQ(tour.visits[i].config, t.resolve[t.node(c.seq[pos], c.cfg[pos])]);
      if (i > 0) {
        const Visit& prev = tour.visits[i - 1];
        time += t.tau(t.node(prev.task, prev.config),
                      t.node(tour.visits[i].task, tour.visits[i].config));
      }
      EXPECT_DOUBLE_EQ(tour.visits[i].arrive, time);
      time += problem.dwell(tour.visits[i].task);
    }
    const Visit& first = tour.visits.front();
    const Visit& last = tour.visits.back();
    time += t.tau(t.node(last.task, last.config), t.node(first.task, first.config));
    EXPECT_DOUBLE_EQ(tour.cycle_time, time);
  }
  EXPECT_DOUBLE_EQ(s.cycle_time(), std::max(s.tours[0].cycle_time, s.tours[1].cycle_time));
}

TEST(Decode, SingleTaskTourHasNoMove) {
  const Problem problem(facing_cell(3, 0.5));
  Chromosome c{{2, 0, 1}, {0, 0, 0}, {0}, {}};
  ASSERT_EQ(c.n1(), 1);
  const Schedule s = decode(problem, c);
  EXPECT_DOUBLE_EQ(s.tours[0].cycle_time, problem.dwell(2));
}

TEST(Decode, UnreachableTasksAreLeftOutOfTheTour) {
  Cell cell = facing_cell(4, 0.0);
  Task far;
  far.id = 99;
  far.xyz = {-0.6, 0.0, 0.4};  // behind the left robot: out of the right robot's reach
  far.rpy = {std::numbers::pi, 0, 0};
  cell.tasks.push_back(far);
  const Problem problem(cell);
  ASSERT_TRUE(problem.robot(0).reachable(4));
  ASSERT_FALSE(problem.robot(1).reachable(4));
  Chromosome c{{0, 1, 4, 2, 3}, {0, 0, 0, 0, 0}, {0, 0, 0}, {}};  // N1 = 1: task 4 goes to robot 2
  const Schedule s = decode(problem, c);
  ASSERT_EQ(s.tours[1].unreachable_tasks, std::vector<int>{4});
  EXPECT_EQ(s.tours[1].visits.size(), 3u);
}

TEST(Encode, RoundTripsRandomChromosomes) {
  const Problem problem(facing_cell(9, 0.1));
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    Chromosome c;
    c.seq.resize(9);
    for (int i = 0; i < 9; ++i) c.seq[i] = i;
    std::shuffle(c.seq.begin(), c.seq.end(), rng);
    for (int i = 0; i < 9; ++i) c.cfg.push_back(static_cast<std::uint8_t>(rng() % 8));
    for (int i = 0; i < 7; ++i) c.split.push_back(static_cast<std::uint8_t>(rng() % 2));
    const Schedule s = decode(problem, c);
    const Chromosome e = encode(problem, s);
    EXPECT_EQ(e.n1(), c.n1());
    EXPECT_EQ(e.seq, c.seq);
    const Schedule s2 = decode(problem, e);
    for (int b = 0; b < 2; ++b) {
      ASSERT_EQ(s2.tours[b].visits.size(), s.tours[b].visits.size());
      for (std::size_t i = 0; i < s.tours[b].visits.size(); ++i)
        EXPECT_EQ(s2.tours[b].visits[i].config, s.tours[b].visits[i].config);
      EXPECT_DOUBLE_EQ(s2.tours[b].cycle_time, s.tours[b].cycle_time);
    }
  }
}

}  // namespace
}  // namespace cellsched
