#include "cellsched/ga/island.hpp"
#include "cellsched/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <unordered_set>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace cellsched::ga {

namespace {

/// Memory one island's evaluation cache may use; it is emptied when full (deterministically).
constexpr std::size_t kCacheBytes = std::size_t{32} << 20;
/// Rough per-entry overhead of the cache beyond the key bytes (node, hash, Evaluation).
constexpr std::size_t kCacheEntryOverhead = 96;
/// Chromosomes per task when a batch is evaluated on several threads.
constexpr std::size_t kEvaluationGrain = 8;
/// Pairs per task when a generation is bred on several threads.
constexpr std::size_t kBreedingGrain = 8;

void require(bool ok, std::string_view what) {
  if (!ok) throw std::invalid_argument(std::string(what));
}

}  // namespace

Island::Island(const BatchEvaluator& evaluator, const GaParameters& parameters, Rng rng,
               IslandPreset preset)
    : evaluator_(evaluator), parameters_(parameters), rng_(rng), preset_(preset) {
  const Problem& problem = evaluator.problem();
  require(problem.n_robots() == 2, "the paper's chromosome needs exactly two robots");
  require(problem.n_tasks() >= 2, "the paper's chromosome needs at least two tasks");
  require(parameters.population >= 2,
          "search.population: must be at least 2, got " + std::to_string(parameters.population));
  require(parameters.crossover_rate >= 0 && parameters.crossover_rate <= 1,
          "search.crossover_rate: must lie in [0, 1]");
  require(parameters.mutation_rate >= 0 && parameters.mutation_rate <= 1,
          "search.mutation_rate: must lie in [0, 1]");
  require(parameters.seeding_fraction >= 0 && parameters.seeding_fraction <= 1,
          "search.seeding_fraction: must lie in [0, 1]");
  n_tasks_ = problem.n_tasks();
  inversion_p_ = inversion_probability(parameters.mutation_rate, n_tasks_);
  const std::size_t key_bytes = 2 + 3 * static_cast<std::size_t>(n_tasks_);
  cache_capacity_ = std::max<std::size_t>(4 * static_cast<std::size_t>(parameters.population),
                                          kCacheBytes / (key_bytes + kCacheEntryOverhead));
  const auto p = static_cast<std::size_t>(parameters.population);
  population_.resize(p);
  children_.resize(p);
  evaluations_.resize(p);
  child_evaluations_.resize(p);
  keys_.resize(p);
  slots_.resize(p);
}

template <class Body>
void Island::for_chunks(std::size_t n, std::size_t grain, bool parallel, const Body& body) const {
  if (!parallel || n <= grain) {
    if (n > 0) body(std::size_t{0}, n);
    return;
  }
  // Isolated: while this island waits for its chunks, its thread takes no other island's work
  // (which would hold this island up); idle threads still steal these chunks.
  tbb::this_task_arena::isolate([&] {
    parallel_for_range(
        tbb::blocked_range<std::size_t>(0, n, grain),
        [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); },
        tbb::simple_partitioner());
  });
}

void Island::make_key(const Chromosome& c, std::string& key) const {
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

void Island::make_key(const Chromosome& c, CacheKey& key) const {
  make_key(c, key.bytes);
  key.hash = std::hash<std::string_view>{}(key.bytes);
}

void Island::evaluate_children(bool parallel) {
  // Keys are made where the children were (in parallel); the cache is consulted in index order.
  const std::size_t p = children_.size();
  if (cache_.size() + p > cache_capacity_) cache_.clear();
  pending_.clear();
  for (std::size_t i = 0; i < p; ++i) {
    auto it = cache_.find(keys_[i]);
    if (it == cache_.end()) {
      it = cache_.emplace(keys_[i], Evaluation{}).first;
      pending_.push_back(static_cast<int>(i));
    } else {
      ++cache_hits_;
    }
    slots_[i] = &it->second;
  }
  const std::size_t m = pending_.size();
  batch_.resize(m);
  batch_results_.resize(m);
  for (std::size_t j = 0; j < m; ++j) batch_[j] = children_[pending_[j]];
  const std::span<const Chromosome> batch(batch_);
  const std::span<Evaluation> results(batch_results_);
  for_chunks(m, kEvaluationGrain, parallel, [&](std::size_t lo, std::size_t hi) {
    evaluator_.evaluate(batch.subspan(lo, hi - lo), results.subspan(lo, hi - lo));
  });
  evaluations_done_ += static_cast<std::int64_t>(m);
  for (std::size_t j = 0; j < m; ++j) *slots_[pending_[j]] = batch_results_[j];
  for (std::size_t i = 0; i < p; ++i) child_evaluations_[i] = *slots_[i];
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
  if (seed && !is_valid(*seed, n_tasks_))
    throw std::invalid_argument("the seed chromosome does not fit this cell's " +
                                std::to_string(n_tasks_) + " tasks");
  const std::size_t p = children_.size();
  const std::size_t seeded =
      seed ? std::min(p, static_cast<std::size_t>(
                             std::lround(parameters_.seeding_fraction * static_cast<double>(p))))
           : 0;
  for (std::size_t i = 0; i < p; ++i) {
    if (i < seeded) {
      children_[i] = *seed;
    } else {
      randomise(children_[i], n_tasks_, rng_);
    }
  }
  if (preset_ == IslandPreset::memetic) {
    improve_children(0, p, parallel);
    memetic_ = MemeticState{};
    for (const LocalSearchStats& st : child_stats_) memetic_.local_search += st;
  } else {
    for_chunks(p, kEvaluationGrain, parallel, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) make_key(children_[i], keys_[i]);
    });
    evaluate_children(parallel);
  }
  population_.swap(children_);
  evaluations_.swap(child_evaluations_);
  generation_ = 0;
  improvements_.clear();
  log_.clear();
  record();
}

void Island::evolve(bool parallel) {
  if (preset_ == IslandPreset::memetic) {
    evolve_memetic(parallel);
    return;
  }
  const std::size_t p = population_.size();
  objectives_.resize(p);
  for (std::size_t i = 0; i < p; ++i) objectives_[i] = evaluations_[i].objective;
  wheel_.build(objectives_);

  const std::uint64_t generation_key = rng_.next();
  const std::size_t pairs = (p + 1) / 2;
  for_chunks(pairs, kBreedingGrain, parallel, [&](std::size_t lo, std::size_t hi) {
    thread_local std::vector<std::uint8_t> scratch;
    for (std::size_t j = lo; j < hi; ++j) {
      Rng rng = Rng::keyed(generation_key, j);
      const std::size_t i = 2 * j;
      const Chromosome& a = population_[wheel_.spin(rng)];
      if (i + 1 < p) {
        const Chromosome& b = population_[wheel_.spin(rng)];
        breed_pair(a, b, children_[i], children_[i + 1], parameters_.crossover_rate,
                   parameters_.mutation_rate, inversion_p_, rng, scratch);
        make_key(children_[i + 1], keys_[i + 1]);
      } else {
        children_[i] = a;
        mutate(children_[i], parameters_.mutation_rate, inversion_p_, rng);
      }
      make_key(children_[i], keys_[i]);
    }
  });

  evaluate_children(parallel);
  population_.swap(children_);
  evaluations_.swap(child_evaluations_);
  ++generation_;
  record();
}

void Island::improve_children(std::size_t lo, std::size_t hi, bool parallel) {
  const int max_checks =
      memetic_settings_.checks_base + memetic_settings_.checks_per_task * n_tasks_;
  child_stats_.assign(children_.size(), LocalSearchStats{});
  child_evaluations_.resize(children_.size());
  for_chunks(hi - lo, 1, parallel, [&](std::size_t a, std::size_t b) {
    LocalSearch search(evaluator_);
    for (std::size_t i = lo + a; i < lo + b; ++i)
      child_evaluations_[i] = search.improve(children_[i], max_checks, &child_stats_[i]);
  });
  for (std::size_t i = lo; i < hi; ++i) evaluations_done_ += child_stats_[i].checked;
}

int Island::tournament(Rng& rng) const {
  const auto p = static_cast<std::uint64_t>(population_.size());
  int best = static_cast<int>(rng.below(p));
  for (int k = 1; k < memetic_settings_.tournament; ++k) {
    const int other = static_cast<int>(rng.below(p));
    if (better(evaluations_[other], evaluations_[best])) best = other;
  }
  return best;
}

namespace {

/// Per member and task: robot, successor and predecessor task in the robot's part of seq (cyclic).
struct Adjacency {
  std::vector<int> robot, succ, pred;
};

Adjacency adjacency(const Chromosome& c) {
  const int n = static_cast<int>(c.seq.size());
  const int n1 = c.n1();
  Adjacency a;
  a.robot.resize(n);
  a.succ.resize(n);
  a.pred.resize(n);
  for (int r = 0; r < 2; ++r) {
    const int lo = r == 0 ? 0 : n1, hi = r == 0 ? n1 : n;
    for (int i = lo; i < hi; ++i) {
      const int task = c.seq[i];
      a.robot[task] = r;
      a.succ[task] = c.seq[i + 1 < hi ? i + 1 : lo];
      a.pred[task] = c.seq[i > lo ? i - 1 : hi - 1];
    }
  }
  return a;
}

/// Broken-pairs distance: share of tasks whose robot differs or whose successor in x is neither
/// neighbour in y (0 = same tours up to direction, 1 = nothing shared).
double broken_pairs(const Adjacency& x, const Adjacency& y) {
  const std::size_t n = x.robot.size();
  int broken = 0;
  for (std::size_t p = 0; p < n; ++p)
    if (x.robot[p] != y.robot[p] || (x.succ[p] != y.succ[p] && x.succ[p] != y.pred[p])) ++broken;
  return static_cast<double>(broken) / static_cast<double>(n);
}

}  // namespace

double broken_pairs_distance(const Chromosome& a, const Chromosome& b) {
  return broken_pairs(adjacency(a), adjacency(b));
}

void Island::select_survivors() {
  const std::size_t mu = population_.size();
  std::vector<Chromosome> pool;
  std::vector<Evaluation> pool_eval;
  pool.reserve(mu + children_.size());
  for (std::size_t i = 0; i < mu; ++i) pool.push_back(std::move(population_[i]));
  for (std::size_t i = 0; i < children_.size(); ++i) pool.push_back(children_[i]);
  pool_eval.insert(pool_eval.end(), evaluations_.begin(), evaluations_.end());
  pool_eval.insert(pool_eval.end(), child_evaluations_.begin(), child_evaluations_.end());

  // Best first (stable: parents before children on ties), then duplicates of a schedule dropped.
  std::vector<int> order(pool.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return better(pool_eval[a], pool_eval[b]); });
  std::vector<int> kept;
  std::unordered_set<std::string> keys;
  std::string key;
  for (int i : order) {
    make_key(pool[i], key);
    if (keys.insert(key).second) kept.push_back(i);
  }
  // Too few distinct schedules: fill with the best duplicates so the size stays μ.
  for (int i : order) {
    if (kept.size() >= mu) break;
    if (std::find(kept.begin(), kept.end(), i) == kept.end()) kept.push_back(i);
  }

  std::vector<Adjacency> adj;
  adj.reserve(kept.size());
  for (int i : kept) adj.push_back(adjacency(pool[i]));
  const std::size_t n_all = kept.size();
  std::vector<double> dist(n_all * n_all, 0.0);
  for (std::size_t a = 0; a < n_all; ++a)
    for (std::size_t b = a + 1; b < n_all; ++b)
      dist[a * n_all + b] = dist[b * n_all + a] = broken_pairs(adj[a], adj[b]);

  // alive[k]: position k of `kept` (kept is best first, so rank = order among the alive).
  std::vector<std::uint8_t> alive(n_all, 1);
  std::size_t n_alive = n_all;
  std::vector<double> contribution(n_all), near;
  std::vector<int> by_diversity;
  while (n_alive > mu) {
    for (std::size_t a = 0; a < n_all; ++a) {
      if (!alive[a]) continue;
      near.clear();
      for (std::size_t b = 0; b < n_all; ++b)
        if (alive[b] && b != a) near.push_back(dist[a * n_all + b]);
      const std::size_t c = std::min<std::size_t>(near.size(),
                                                  static_cast<std::size_t>(memetic_settings_.close));
      std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(c), near.end());
      double sum = 0.0;
      for (std::size_t k = 0; k < c; ++k) sum += near[k];
      contribution[a] = c > 0 ? sum / static_cast<double>(c) : 0.0;
    }
    by_diversity.clear();
    for (std::size_t a = 0; a < n_all; ++a)
      if (alive[a]) by_diversity.push_back(static_cast<int>(a));
    std::stable_sort(by_diversity.begin(), by_diversity.end(),
                     [&](int a, int b) { return contribution[a] > contribution[b]; });
    std::vector<double> div_rank(n_all, 0.0);
    const double scale = static_cast<double>(n_alive - 1);
    for (std::size_t r = 0; r < by_diversity.size(); ++r)
      div_rank[by_diversity[r]] = static_cast<double>(r) / scale;
    const double weight = 1.0 - static_cast<double>(memetic_settings_.elite) /
                                    static_cast<double>(n_alive);
    int worst = -1;
    double worst_value = -1.0;
    std::size_t fit_rank = 0;
    for (std::size_t a = 0; a < n_all; ++a) {
      if (!alive[a]) continue;
      const double value =
          static_cast<double>(fit_rank) / scale + std::max(0.0, weight) * div_rank[a];
      // The best member always survives; ties remove the later (worse) member.
      if (fit_rank > 0 && value >= worst_value) {
        worst_value = value;
        worst = static_cast<int>(a);
      }
      ++fit_rank;
    }
    alive[worst] = 0;
    --n_alive;
  }
  std::vector<Chromosome> next;
  std::vector<Evaluation> next_eval;
  next.reserve(mu);
  for (std::size_t a = 0; a < n_all; ++a) {
    if (!alive[a]) continue;
    next.push_back(std::move(pool[kept[a]]));
    next_eval.push_back(pool_eval[kept[a]]);
  }
  population_ = std::move(next);
  evaluations_ = std::move(next_eval);
}

void Island::evolve_memetic(bool parallel) {
  const std::size_t p = population_.size();
  const std::uint64_t generation_key = rng_.next();
  children_.resize(p);
  for_chunks(p, 1, parallel, [&](std::size_t lo, std::size_t hi) {
    thread_local std::vector<std::uint8_t> scratch;
    thread_local Chromosome spare;
    for (std::size_t j = lo; j < hi; ++j) {
      Rng rng = Rng::keyed(generation_key, j);
      const Chromosome& a = population_[tournament(rng)];
      const Chromosome& b = population_[tournament(rng)];
      children_[j] = a;
      spare = b;
      breed_pair(a, b, children_[j], spare, parameters_.crossover_rate, parameters_.mutation_rate,
                 inversion_p_, rng, scratch);
    }
  });
  improve_children(0, p, parallel);
  for (const LocalSearchStats& st : child_stats_) memetic_.local_search += st;
  select_survivors();
  ++generation_;

  // Restart on stagnation: the elite stays, the rest is drawn anew and locally searched.
  if (generation_ - std::max(memetic_.last_improvement, improvements_.back().generation) >=
      memetic_settings_.restart_after) {
    const std::uint64_t restart_key = rng_.next();
    const std::size_t elite =
        std::min(p, static_cast<std::size_t>(std::max(1, memetic_settings_.elite)));
    children_.resize(p);
    for (std::size_t i = elite; i < p; ++i) {
      Rng rng = Rng::keyed(restart_key, i);
      randomise(children_[i], n_tasks_, rng);
    }
    improve_children(elite, p, parallel);
    for (std::size_t i = elite; i < p; ++i) {
      memetic_.local_search += child_stats_[i];
      population_[i] = children_[i];
      evaluations_[i] = child_evaluations_[i];
    }
    memetic_.last_improvement = generation_;
    ++memetic_.restarts;
  }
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

state::Json Island::save_state() const {
  state::Json members = state::Json::array(), evaluations = state::Json::array(),
              improvements = state::Json::array(), log = state::Json::array();
  for (const Chromosome& c : population_) members.push_back(state::chromosome(c));
  for (const Evaluation& e : evaluations_) evaluations.push_back(state::evaluation(e));
  for (const Improvement& i : improvements_)
    improvements.push_back({{"generation", i.generation},
                            {"chromosome", state::chromosome(i.chromosome)},
                            {"evaluation", state::evaluation(i.evaluation)}});
  for (const IslandGeneration& g : log_)
    log.push_back({{"generation", g.generation},
                   {"best", state::real(g.best)},
                   {"mean", state::real(g.mean)},
                   {"evaluations", g.evaluations},
                   {"cache_hits", g.cache_hits}});
  return {{"rng", state::rng(rng_)},
          {"generation", generation_},
          {"members", std::move(members)},
          {"evaluations", std::move(evaluations)},
          {"evaluations_done", evaluations_done_},
          {"cache_hits", cache_hits_},
          {"improvements", std::move(improvements)},
          {"log", std::move(log)},
          {"memetic",
           {{"last_improvement", memetic_.last_improvement},
            {"restarts", memetic_.restarts},
            {"screened", memetic_.local_search.screened},
            {"checked", memetic_.local_search.checked},
            {"accepted", memetic_.local_search.accepted},
            {"rejected", memetic_.local_search.rejected}}}};
}

void Island::restore_state(const state::Reader& r) {
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  constexpr int kMaxGeneration = std::numeric_limits<int>::max();
  const Rng rng = r.at("rng").rng();
  const int generation = r.at("generation").int_in(0, kMaxGeneration);
  const auto p = static_cast<std::size_t>(parameters_.population);
  const state::Reader members = r.at("members"), evaluations = r.at("evaluations");
  members.expect_size(p);
  evaluations.expect_size(p);
  std::vector<Chromosome> population(p);
  std::vector<Evaluation> population_evaluations(p);
  for (std::size_t i = 0; i < p; ++i) {
    population[i] = members.at(i).chromosome(n_tasks_);
    population_evaluations[i] = evaluations.at(i).evaluation();
  }
  const std::int64_t done = r.at("evaluations_done").integer(0, kMaxCount);
  const std::int64_t hits = r.at("cache_hits").integer(0, kMaxCount);

  const state::Reader ri = r.at("improvements");
  if (ri.size() == 0) ri.fail("expected at least one improvement (the initial best)");
  std::vector<Improvement> improvements;
  for (std::size_t i = 0; i < ri.size(); ++i) {
    const state::Reader e = ri.at(i);
    Improvement imp;
    imp.generation = e.at("generation").int_in(improvements.empty() ? 0 : improvements.back().generation, generation);
    imp.chromosome = e.at("chromosome").chromosome(n_tasks_);
    imp.evaluation = e.at("evaluation").evaluation();
    if (!improvements.empty() && !(imp.evaluation.objective < improvements.back().evaluation.objective))
      e.at("evaluation").fail("an improvement must have a smaller objective than the one before");
    improvements.push_back(std::move(imp));
  }

  const state::Reader rl = r.at("log");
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

  const state::Reader rm = r.at("memetic");
  MemeticState memetic;
  memetic.last_improvement = rm.at("last_improvement").int_in(0, generation);
  memetic.restarts = rm.at("restarts").int_in(0, kMaxGeneration);
  memetic.local_search.screened = rm.at("screened").integer(0, kMaxCount);
  memetic.local_search.checked = rm.at("checked").integer(0, kMaxCount);
  memetic.local_search.accepted = rm.at("accepted").integer(0, kMaxCount);
  memetic.local_search.rejected = rm.at("rejected").integer(0, kMaxCount);

  rng_ = rng;
  generation_ = generation;
  memetic_ = memetic;
  population_ = std::move(population);
  evaluations_ = std::move(population_evaluations);
  evaluations_done_ = done;
  cache_hits_ = hits;
  improvements_ = std::move(improvements);
  log_ = std::move(log);
  cache_.clear();
}

}  // namespace cellsched::ga
