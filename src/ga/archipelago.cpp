#include "cellsched/ga/archipelago.hpp"

#include <algorithm>
#include <stdexcept>

#include <tbb/info.h>

#include "cellsched/ga/operators.hpp"

namespace cellsched::ga {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

std::vector<std::string> preset_names() { return {"paper", "memetic"}; }

namespace {

IslandPreset parse_preset(const std::string& name) {
  return name == "memetic" ? IslandPreset::memetic : IslandPreset::paper;
}

}  // namespace

IslandPreset island_preset(const ArchipelagoOptions& o, int island) {
  if (o.island_presets.empty()) return parse_preset(o.preset);
  return parse_preset(o.island_presets[static_cast<std::size_t>(island) % o.island_presets.size()]);
}

int resolve_threads(int requested) noexcept {
  return requested > 0 ? requested : std::max(1, tbb::info::default_concurrency());
}

void validate(const ArchipelagoOptions& o) {
  const auto presets = preset_names();
  std::string known;
  for (const std::string& p : presets) known += (known.empty() ? "" : ", ") + p;
  if (std::find(presets.begin(), presets.end(), o.preset) == presets.end())
    throw std::invalid_argument("search.preset: unknown preset \"" + o.preset +
                                "\" (known: " + known + ")");
  for (std::size_t i = 0; i < o.island_presets.size(); ++i)
    if (std::find(presets.begin(), presets.end(), o.island_presets[i]) == presets.end())
      throw std::invalid_argument("search.island_presets: entry " + std::to_string(i) +
                                  ": unknown preset \"" + o.island_presets[i] + "\" (known: " +
                                  known + ")");
  require(o.ga.population >= 2,
          "search.population: must be at least 2, got " + std::to_string(o.ga.population));
  require(o.ga.crossover_rate >= 0 && o.ga.crossover_rate <= 1,
          "search.crossover_rate: must lie in [0, 1]");
  require(o.ga.mutation_rate >= 0 && o.ga.mutation_rate <= 1,
          "search.mutation_rate: must lie in [0, 1]");
  require(o.ga.seeding_fraction >= 0 && o.ga.seeding_fraction <= 1,
          "search.seeding_fraction: must lie in [0, 1]");
  require(o.islands >= 1, "search.islands: must be at least 1, got " + std::to_string(o.islands));
  require(o.migration_interval >= 1, "search.migration_interval: must be at least 1, got " +
                                         std::to_string(o.migration_interval));
  require(o.migrants >= 0,
          "search.migrants: must not be negative, got " + std::to_string(o.migrants));
  // Migrants matter only where islands exchange them.
  const bool migrating = o.islands > 1 && o.topology != Topology::none;
  require(!migrating || o.migrants <= o.ga.population,
          "search.migrants: " + std::to_string(o.migrants) +
              " exceed the population of an island (" + std::to_string(o.ga.population) + ")");
  require(o.threads >= 0,
          "search.threads: must be 0 (all cores) or more, got " + std::to_string(o.threads));
  require(o.stopping.generations >= 0, "search.generations: must not be negative, got " +
                                           std::to_string(o.stopping.generations));
  require(o.stopping.time_limit_s >= 0, "search.time_limit_s: must not be negative");
  require(o.stopping.target >= 0, "search.target: must not be negative");
  require(o.stopping.stall_generations >= 0, "search.stall_generations: must not be negative");
}

void apply_preset(SearchOptions& s) {
  if (s.preset == "paper") {
    const GaParameters paper;
    s.population = paper.population;
    s.generations = StoppingRules{}.generations;
    s.crossover_rate = paper.crossover_rate;
    s.mutation_rate = paper.mutation_rate;
    s.seeding_fraction = paper.seeding_fraction;
    return;
  }
  if (s.preset == "memetic") {
    s.population = 25;
    s.generations = 150;
    s.crossover_rate = 1.0;
    s.mutation_rate = 0.02;
    s.seeding_fraction = 0.1;
    return;
  }
  ArchipelagoOptions o;
  o.preset = s.preset;
  validate(o);  // names the unknown preset
}

ArchipelagoOptions archipelago_options(const SearchOptions& s) {
  ArchipelagoOptions o;
  o.preset = s.preset;
  o.island_presets = s.island_presets;
  o.seed = s.seed;
  o.ga.population = s.population;
  o.ga.crossover_rate = s.crossover_rate;
  o.ga.mutation_rate = s.mutation_rate;
  o.ga.seeding_fraction = s.seeding_fraction;
  o.islands = s.islands;
  o.migration_interval = s.migration_interval;
  o.migrants = s.migrants;
  const auto topology = parse_topology(s.topology);
  if (!topology)
    throw std::invalid_argument("search.topology: unknown topology \"" + s.topology +
                                "\" (known: " + topology_names() + ")");
  o.topology = *topology;
  o.threads = s.threads;
  o.stopping.generations = s.generations;
  o.stopping.time_limit_s = s.time_limit_s;
  o.stopping.target = s.target;
  o.stopping.stall_generations = s.stall_generations;
  validate(o);
  return o;
}

Archipelago::Archipelago(const BatchEvaluator& evaluator, const ArchipelagoOptions& options,
                         std::optional<Chromosome> seed)
    : evaluator_(evaluator), options_(options), seed_(std::move(seed)) {
  validate(options_);
  const Problem& problem = evaluator.problem();
  require(problem.n_robots() == 2, "the paper's chromosome needs exactly two robots");
  require(problem.n_tasks() >= 2, "the paper's chromosome needs at least two tasks");
  if (seed_ && !is_valid(*seed_, problem.n_tasks()))
    throw std::invalid_argument("the seed schedule does not fit this cell's " +
                                std::to_string(problem.n_tasks()) + " tasks");
}

state::Json Archipelago::settings() const {
  const ArchipelagoOptions& o = options_;
  state::Json presets = state::Json::array();
  for (int i = 0; i < o.islands; ++i)
    presets.push_back(island_preset(o, i) == IslandPreset::memetic ? "memetic" : "paper");
  return {{"preset", o.preset},
          {"island_presets", std::move(presets)},
          {"seed", state::word(o.seed)},
          {"population", o.ga.population},
          {"crossover_rate", state::real(o.ga.crossover_rate)},
          {"mutation_rate", state::real(o.ga.mutation_rate)},
          {"seeding_fraction", state::real(o.ga.seeding_fraction)},
          {"islands", o.islands},
          {"migration_interval", o.migration_interval},
          {"migrants", o.migrants},
          {"topology", std::string(to_string(o.topology))},
          {"generations", o.stopping.generations},
          {"time_limit_s", state::real(o.stopping.time_limit_s)},
          {"target", state::real(o.stopping.target)},
          {"stall_generations", o.stopping.stall_generations},
          {"seed_chromosome", seed_ ? state::chromosome(*seed_) : state::Json(nullptr)}};
}

}  // namespace cellsched::ga
