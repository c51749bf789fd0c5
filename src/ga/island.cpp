#include "cellsched/ga/island.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <unordered_set>

#include "cellsched/ga/chunks.hpp"
#include "cellsched/ga/operators.hpp"
#include "cellsched/ga/strategy.hpp"

namespace cellsched::ga {

namespace {

/// Memory one island's evaluation cache may use; it is emptied when full (deterministically).
constexpr std::size_t kCacheBytes = std::size_t{32} << 20;
/// Rough per-entry overhead of the cache beyond the key bytes (node, hash, Evaluation).
constexpr std::size_t kCacheEntryOverhead = 96;
/// Chromosomes per task when a batch is evaluated on several threads.
constexpr std::size_t kEvaluationGrain = 8;

}  // namespace

Island::Island(const BatchEvaluator& evaluator, const GaParameters& parameters, Rng rng,
               Preset preset)
    : evaluator_(evaluator),
      parameters_(parameters),
      rng_(rng),
      n_tasks_(evaluator.problem().n_tasks()),
      n_robots_(evaluator.problem().n_robots()),
      strategy_(make_strategy(preset, evaluator, parameters)) {
  assert(n_robots_ >= kMinRobots && n_robots_ <= kMaxRobots && n_tasks_ >= 2 &&
         parameters.population >= 2);
  const std::size_t key_bytes =
      2 * static_cast<std::size_t>(n_robots_ - 1) + 3 * static_cast<std::size_t>(n_tasks_);
  cache_capacity_ = std::max<std::size_t>(4 * static_cast<std::size_t>(parameters.population),
                                          kCacheBytes / (key_bytes + kCacheEntryOverhead));
  const auto p = static_cast<std::size_t>(parameters.population);
  population_.resize(p);
  evaluations_.resize(p);
  slots_.resize(p);
}

Island::~Island() = default;

void Island::make_key(const Chromosome& c, std::string& key) const {
  if (n_robots_ != 2) {
    make_robot_key(c, key);
  } else {
    make_pair_key(c, key);
  }
  if (!c.priority.empty()) {  // `wait` mode: the priority order decides the waits too
    int order[kMaxRobots];
    priority_order(c.priority, std::span<int>(order, static_cast<std::size_t>(n_robots_)));
    for (int r = 0; r < n_robots_; ++r) key.push_back(static_cast<char>(order[r]));
  }
}

void Island::make_pair_key(const Chromosome& c, std::string& key) const {
  const Problem& problem = evaluator_.problem();
  const int n1 = c.n1();
  key.resize(2 + 3 * static_cast<std::size_t>(n_tasks_));
  key[0] = static_cast<char>(n1 & 0xFF);
  key[1] = static_cast<char>(n1 >> 8);
  for (int i = 0; i < n_tasks_; ++i) {
    const RobotTables& tables = problem.robot(i < n1 ? 0 : 1);
    const int task = c.seq[i];
    const std::size_t at = 2 + 3 * static_cast<std::size_t>(i);
    key[at] = static_cast<char>(task & 0xFF);
    key[at + 1] = static_cast<char>(task >> 8);
    key[at + 2] = static_cast<char>(tables.resolve[tables.node(task, c.cfg[i])]);
  }
}

void Island::make_robot_key(const Chromosome& c, std::string& key) const {
  // M > 2: per robot its number of positions (2 bytes), then its (task, configuration) visits in
  // order, so chromosomes that decode to the same tours share the key.
  const Problem& problem = evaluator_.problem();
  key.clear();
  for (int b = 0; b < n_robots_; ++b) {
    const RobotTables& tables = problem.robot(b);
    const std::size_t count_at = key.size();
    key.append(2, '\0');
    int count = 0;
    for (int i = 0; i < n_tasks_; ++i) {
      const int task = c.seq[i];
      if (problem.resolve_robot(task, c.split[i]) != b) continue;
      key.push_back(static_cast<char>(task & 0xFF));
      key.push_back(static_cast<char>(task >> 8));
      key.push_back(static_cast<char>(tables.resolve[tables.node(task, c.cfg[i])]));
      ++count;
    }
    key[count_at] = static_cast<char>(count & 0xFF);
    key[count_at + 1] = static_cast<char>(count >> 8);
  }
}

void Island::make_key(const Chromosome& c, CacheKey& key) const {
  make_key(c, key.bytes);
  key.hash = std::hash<std::string_view>{}(key.bytes);
}

void Island::evaluate(std::span<const Chromosome> members, std::span<const CacheKey> keys,
                      std::span<Evaluation> out, bool parallel) {
  // Keys are made where the members were (in parallel); the cache is consulted in index order.
  const std::size_t p = members.size();
  if (cache_.size() + p > cache_capacity_) cache_.clear();
  pending_.clear();
  slots_.resize(p);
  for (std::size_t i = 0; i < p; ++i) {
    auto it = cache_.find(keys[i]);
    if (it == cache_.end()) {
      it = cache_.emplace(keys[i], Evaluation{}).first;
      pending_.push_back(static_cast<int>(i));
    } else {
      ++cache_hits_;
    }
    slots_[i] = &it->second;
  }
  const std::size_t m = pending_.size();
  batch_.resize(m);
  batch_results_.resize(m);
  for (std::size_t j = 0; j < m; ++j) batch_[j] = members[pending_[j]];
  const std::span<const Chromosome> batch(batch_);
  const std::span<Evaluation> results(batch_results_);
  for_chunks(m, kEvaluationGrain, parallel, [&](std::size_t lo, std::size_t hi) {
    evaluator_.evaluate(batch.subspan(lo, hi - lo), results.subspan(lo, hi - lo));
  });
  evaluations_done_ += static_cast<std::int64_t>(m);
  for (std::size_t j = 0; j < m; ++j) *slots_[pending_[j]] = batch_results_[j];
  for (std::size_t i = 0; i < p; ++i) out[i] = *slots_[i];
}

void Island::record() {
  const std::size_t p = population_.size();
  double best = evaluations_[0].objective;
  std::size_t best_i = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < p; ++i) {
    const double e = evaluations_[i].objective;
    sum += e;
    if (e < best) {
      best = e;
      best_i = i;
    }
  }
  if (improvements_.empty() || best < improvements_.back().evaluation.objective)
    improvements_.push_back({generation_, population_[best_i], evaluations_[best_i]});
  log_.push_back({generation_, best, sum / static_cast<double>(p), evaluations_done_, cache_hits_});
}

void Island::initialise(const Chromosome* seed, bool parallel) {
  if (seed && !is_valid(*seed, n_tasks_, n_robots_))
    throw std::invalid_argument("the seed chromosome does not fit this cell's " +
                                std::to_string(n_tasks_) + " tasks");
  const std::size_t p = population_.size();
  const std::size_t seeded =
      seed ? std::min(p, static_cast<std::size_t>(
                             std::lround(parameters_.seeding_fraction * static_cast<double>(p))))
           : 0;
  for (std::size_t i = 0; i < p; ++i) {
    if (i < seeded) {
      population_[i] = *seed;
    } else {
      randomise(population_[i], n_tasks_, rng_, n_robots_, priority_length(evaluator_.problem()));
    }
  }
  strategy_->initialise(*this, parallel);
  generation_ = 0;
  improvements_.clear();
  log_.clear();
  record();
}

void Island::evolve(bool parallel) {
  strategy_->evolve(*this, parallel);
  ++generation_;
  record();
}

const Improvement& Island::best_at(int g) const noexcept {
  for (std::size_t i = improvements_.size(); i-- > 1;)
    if (improvements_[i].generation <= g) return improvements_[i];
  return improvements_.front();
}

void Island::forget_improvements_before(int g) {
  std::size_t keep = 0;
  for (std::size_t i = improvements_.size(); i-- > 0;) {
    if (improvements_[i].generation <= g) {
      keep = i;
      break;
    }
  }
  improvements_.erase(improvements_.begin(),
                      improvements_.begin() + static_cast<std::ptrdiff_t>(keep));
}

void Island::follow(int generation, std::span<const IslandGeneration> log,
                    std::span<const Improvement> improvements) {
  // Only the records move: population, stream and strategy stay as they were until the whole
  // state comes (restore_state); nothing between epochs reads them on a rank that does not own it.
  if (generation < generation_ ||
      (!log.empty() && !log_.empty() && log.front().generation <= log_.back().generation) ||
      (!improvements.empty() && !improvements_.empty() &&
       improvements.front().generation <= improvements_.back().generation))
    throw std::logic_error("an island's records from another rank overlap its own");
  generation_ = generation;
  log_.insert(log_.end(), log.begin(), log.end());
  improvements_.insert(improvements_.end(), improvements.begin(), improvements.end());
}

std::vector<IslandGeneration> Island::take_log(int through) {
  const auto end = std::find_if(log_.begin(), log_.end(),
                                [&](const IslandGeneration& g) { return g.generation > through; });
  std::vector<IslandGeneration> out(log_.begin(), end);
  log_.erase(log_.begin(), end);
  return out;
}

std::vector<int> Island::best_distinct(int count) const {
  std::vector<int> order(population_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return evaluations_[a].objective < evaluations_[b].objective;
  });
  std::vector<int> chosen;
  std::unordered_set<std::string> keys;
  std::string key;
  for (int i : order) {
    if (static_cast<int>(chosen.size()) >= count) break;
    make_key(population_[i], key);
    if (keys.insert(key).second) chosen.push_back(i);
  }
  return chosen;
}

int Island::receive(std::span<const Chromosome> immigrants, std::span<const Evaluation> evaluations,
                    int limit) {
  // Only immigrants whose schedules this population lacks, best first, each taking the place of
  // the worst member left where it is strictly better.
  std::unordered_set<std::string> present;
  std::string key;
  for (const Chromosome& c : population_) {
    make_key(c, key);
    present.insert(key);
  }
  std::vector<int> order(immigrants.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return evaluations[a].objective < evaluations[b].objective;
  });
  std::vector<int> accepted;
  for (int j : order) {
    if (static_cast<int>(accepted.size()) >= limit) break;
    make_key(immigrants[j], key);
    if (present.insert(key).second) accepted.push_back(j);
  }
  // Worst first; of equal objectives the later member goes first.
  std::vector<int> worst(population_.size());
  std::iota(worst.begin(), worst.end(), 0);
  std::stable_sort(worst.begin(), worst.end(), [&](int a, int b) {
    const double ea = evaluations_[a].objective, eb = evaluations_[b].objective;
    return ea > eb || (ea == eb && a > b);
  });
  int taken = 0;
  for (std::size_t k = 0; k < accepted.size() && k < worst.size(); ++k) {
    const int j = accepted[k];
    const int w = worst[k];
    if (!(evaluations[j].objective < evaluations_[w].objective)) break;
    population_[w] = immigrants[j];
    evaluations_[w] = evaluations[j];
    CacheKey cache_key;
    make_key(immigrants[j], cache_key);
    if (cache_.size() < cache_capacity_) cache_.try_emplace(std::move(cache_key), evaluations[j]);
    ++taken;
  }
  return taken;
}

namespace {

constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
constexpr int kMaxGeneration = std::numeric_limits<int>::max();

/// The improvements of a saved island at `generation`: at least one, strictly decreasing.
std::vector<Improvement> read_improvements(const state::Reader& ri, int generation, int n_tasks,
                                           int n_robots, int priority_genes) {
  if (ri.size() == 0) ri.fail("expected at least one improvement (the initial best)");
  std::vector<Improvement> improvements;
  for (std::size_t i = 0; i < ri.size(); ++i) {
    const state::Reader e = ri.at(i);
    Improvement imp;
    const int after = improvements.empty() ? 0 : improvements.back().generation;
    imp.generation = e.at("generation").int_in(after, generation);
    imp.chromosome = e.at("chromosome").chromosome(n_tasks, n_robots, priority_genes);
    imp.evaluation = e.at("evaluation").evaluation(n_robots);
    if (!improvements.empty() &&
        !(imp.evaluation.objective < improvements.back().evaluation.objective))
      e.at("evaluation").fail("an improvement must have a smaller objective than the one before");
    improvements.push_back(std::move(imp));
  }
  return improvements;
}

/// The log of a saved island: the generations up to `generation`, with counters up to these.
std::vector<IslandGeneration> read_log(const state::Reader& rl, int generation, std::int64_t done,
                                       std::int64_t hits) {
  std::vector<IslandGeneration> log;
  for (std::size_t i = 0; i < rl.size(); ++i) {
    const state::Reader e = rl.at(i);
    IslandGeneration g;
    const int expected = generation - static_cast<int>(rl.size() - 1 - i);
    g.generation = e.at("generation").int_in(expected, expected);
    g.best = e.at("best").real();
    g.mean = e.at("mean").real();
    g.evaluations = e.at("evaluations").integer(0, done);
    g.cache_hits = e.at("cache_hits").integer(0, hits);
    log.push_back(g);
  }
  return log;
}

}  // namespace

state::Json Island::save_state() const {
  state::Json members = state::Json::array(), evaluations = state::Json::array(),
              improvements = state::Json::array(), log = state::Json::array();
  for (const Chromosome& c : population_) members.push_back(state::chromosome(c));
  for (const Evaluation& e : evaluations_) evaluations.push_back(state::evaluation(e, n_robots_));
  for (const Improvement& i : improvements_)
    improvements.push_back({{"generation", i.generation},
                            {"chromosome", state::chromosome(i.chromosome)},
                            {"evaluation", state::evaluation(i.evaluation, n_robots_)}});
  for (const IslandGeneration& g : log_)
    log.push_back({{"generation", g.generation},
                   {"best", state::real(g.best)},
                   {"mean", state::real(g.mean)},
                   {"evaluations", g.evaluations},
                   {"cache_hits", g.cache_hits}});
  // "memetic" is the key of format 1 for every strategy's own state.
  return {{"rng", state::rng(rng_)},
          {"generation", generation_},
          {"members", std::move(members)},
          {"evaluations", std::move(evaluations)},
          {"evaluations_done", evaluations_done_},
          {"cache_hits", cache_hits_},
          {"improvements", std::move(improvements)},
          {"log", std::move(log)},
          {"memetic", strategy_->save_state()}};
}

void Island::restore_state(const state::Reader& r) {
  const Rng rng = r.at("rng").rng();
  const int generation = r.at("generation").int_in(0, kMaxGeneration);
  const auto p = static_cast<std::size_t>(parameters_.population);
  const state::Reader members = r.at("members"), evaluations = r.at("evaluations");
  const int priority_genes = priority_length(evaluator_.problem());
  members.expect_size(p);
  evaluations.expect_size(p);
  std::vector<Chromosome> population(p);
  std::vector<Evaluation> population_evaluations(p);
  for (std::size_t i = 0; i < p; ++i) {
    population[i] = members.at(i).chromosome(n_tasks_, n_robots_, priority_genes);
    population_evaluations[i] = evaluations.at(i).evaluation(n_robots_);
  }
  const std::int64_t done = r.at("evaluations_done").integer(0, kMaxCount);
  const std::int64_t hits = r.at("cache_hits").integer(0, kMaxCount);
  std::vector<Improvement> improvements =
      read_improvements(r.at("improvements"), generation, n_tasks_, n_robots_, priority_genes);
  std::vector<IslandGeneration> log = read_log(r.at("log"), generation, done, hits);
  strategy_->restore_state(r.at("memetic"), generation);  // the last check: it commits

  rng_ = rng;
  generation_ = generation;
  population_ = std::move(population);
  evaluations_ = std::move(population_evaluations);
  evaluations_done_ = done;
  cache_hits_ = hits;
  improvements_ = std::move(improvements);
  log_ = std::move(log);
  cache_.clear();
}

}  // namespace cellsched::ga
