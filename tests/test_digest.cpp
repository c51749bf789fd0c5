// The island digests cellsched-mpi's ranks exchange after each epoch (src/ga/digest.hpp,
// docs/model.md §6b): a copy that follows an island by its digests holds exactly the island's
// generation, log and improvements, and the migrants come through bit for bit.
#include <cstring>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "../src/ga/digest.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/ga/island.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/problem.hpp"

namespace cellsched::ga {
namespace {

bool same_bits(const Evaluation& a, const Evaluation& b) {
  return std::memcmp(&a.objective, &b.objective, sizeof(double)) == 0 &&
         std::memcmp(&a.cycle_time, &b.cycle_time, sizeof(double)) == 0 &&
         a.robot_cycle_time == b.robot_cycle_time && a.collisions == b.collisions &&
         a.obstacle_collisions == b.obstacle_collisions && a.unreachable == b.unreachable;
}

void expect_followed(const Island& island, const Island& copy) {
  ASSERT_EQ(copy.generation(), island.generation());
  ASSERT_EQ(copy.log().size(), island.log().size());
  for (std::size_t g = 0; g < island.log().size(); ++g) {
    EXPECT_EQ(copy.log()[g].generation, island.log()[g].generation);
    EXPECT_EQ(copy.log()[g].best, island.log()[g].best);
    EXPECT_EQ(copy.log()[g].mean, island.log()[g].mean);
    EXPECT_EQ(copy.log()[g].evaluations, island.log()[g].evaluations);
    EXPECT_EQ(copy.log()[g].cache_hits, island.log()[g].cache_hits);
  }
  ASSERT_EQ(copy.improvements().size(), island.improvements().size());
  for (std::size_t i = 0; i < island.improvements().size(); ++i) {
    EXPECT_EQ(copy.improvements()[i].generation, island.improvements()[i].generation);
    EXPECT_EQ(copy.improvements()[i].chromosome, island.improvements()[i].chromosome);
    EXPECT_TRUE(same_bits(copy.improvements()[i].evaluation, island.improvements()[i].evaluation));
  }
}

void expect_migrants(const Migrants& got, const Migrants& sent) {
  ASSERT_EQ(got.members.size(), sent.members.size());
  for (std::size_t m = 0; m < sent.members.size(); ++m) {
    EXPECT_EQ(got.members[m], sent.members[m]);
    EXPECT_TRUE(same_bits(got.evaluations[m], sent.evaluations[m]));
  }
}

/// An island of `robots` robots evolved by its owner, and a copy that follows it by digests over
/// two epochs, the first merged (log taken, old improvements dropped) as the archipelago does.
void follow_two_epochs(int robots, Preset preset,
                       Coordination coordination = Coordination::penalty) {
  GenerateSpec spec;
  spec.layout = robots == 2 ? "facing" : "line";
  spec.robots = robots;
  Cell cell = generate_cell(16, 7, spec);
  cell.coordination = coordination;
  const Problem problem(cell);
  const BatchEvaluator evaluator(problem);
  GaParameters parameters;
  parameters.population = 20;
  Island island(evaluator, parameters, Rng::stream(3, 1), preset);
  Island copy(evaluator, parameters, Rng::stream(3, 1), preset);
  island.initialise(nullptr, false);
  for (int g = 0; g < 4; ++g) island.evolve(false);
  std::string bytes;
  const Migrants sent = migrants_of(island, 6);
  for (const Chromosome& c : sent.members)  // `wait` mode: the priority genes travel too
    EXPECT_EQ(static_cast<int>(c.priority.size()), priority_length(problem));
  write_digest(island, -1, bytes);
  write_migrants(sent, island.n_robots(), bytes);
  std::size_t at = 0;
  read_digest(bytes, at, copy);
  expect_migrants(read_migrants(bytes, at, copy.n_robots()), sent);
  EXPECT_EQ(at, bytes.size());
  expect_followed(island, copy);

  for (Island* i : {&island, &copy}) {
    i->take_log(4);
    i->forget_improvements_before(4);
  }
  for (int g = 0; g < 5; ++g) island.evolve(false);
  bytes.clear();
  write_digest(island, 4, bytes);
  write_migrants(Migrants{}, island.n_robots(), bytes);
  at = 0;
  read_digest(bytes, at, copy);
  EXPECT_TRUE(read_migrants(bytes, at, copy.n_robots()).members.empty());
  EXPECT_EQ(at, bytes.size());
  expect_followed(island, copy);

  // A digest cut short is a bug, not bad input.
  at = 0;
  Island other(evaluator, parameters, Rng::stream(3, 1), preset);
  const std::size_t migrants_at = bytes.size() - 4;  // the empty migrants' count
  EXPECT_THROW(read_digest(std::string_view(bytes).substr(0, migrants_at - 1), at, other),
               std::length_error);
  at = migrants_at;
  EXPECT_THROW(read_migrants(std::string_view(bytes).substr(0, bytes.size() - 1), at, 2),
               std::length_error);
}

TEST(IslandDigest, ACopyFollowsAPaperIslandOfTwoRobots) { follow_two_epochs(2, Preset::paper); }

TEST(IslandDigest, ACopyFollowsAMemeticIslandOfThreeRobots) {
  follow_two_epochs(3, Preset::memetic);
}

TEST(IslandDigest, ACopyFollowsAWaitModeIslandWithItsPriorityGenes) {
  follow_two_epochs(3, Preset::paper, Coordination::wait);
}

}  // namespace
}  // namespace cellsched::ga
