#include "cellsched/ga/memetic.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_set>

#include "cellsched/ga/chunks.hpp"
#include "cellsched/ga/local_search.hpp"
#include "cellsched/ga/operators.hpp"

namespace cellsched::ga {

namespace {

/// Below kNeighbourListMinTasks, one child in this many (at least one) is an elite ruined and
/// recreated instead of bred.
constexpr std::size_t kRuinedShare = 4;

/// Per member and task: robot, successor and predecessor task in the robot's part of seq (cyclic).
struct Adjacency {
  std::vector<int> robot, succ, pred;
};

Adjacency adjacency(const Chromosome& c) {
  const int n = static_cast<int>(c.seq.size());
  Adjacency a;
  a.robot.resize(n);
  a.succ.resize(n);
  a.pred.resize(n);
  // Each robot's positions in sequence order: one range for two robots (the paper's split), the
  // positions of its robot gene for more.
  const auto link = [&](const std::vector<int>& tour, int r) {
    const std::size_t m = tour.size();
    for (std::size_t k = 0; k < m; ++k) {
      a.robot[tour[k]] = r;
      a.succ[tour[k]] = tour[(k + 1) % m];
      a.pred[tour[k]] = tour[(k + m - 1) % m];
    }
  };
  std::vector<int> tour;
  if (c.split.size() + 2 == c.seq.size()) {
    const int n1 = c.n1();
    for (int r = 0; r < 2; ++r) {
      tour.assign(c.seq.begin() + (r == 0 ? 0 : n1), c.seq.begin() + (r == 0 ? n1 : n));
      link(tour, r);
    }
    return a;
  }
  const int robots = 1 + *std::max_element(c.split.begin(), c.split.end());
  for (int r = 0; r < robots; ++r) {
    tour.clear();
    for (int i = 0; i < n; ++i)
      if (c.split[i] == r) tour.push_back(c.seq[i]);
    link(tour, r);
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

/// Parents then children, with their evaluations.
struct Pool {
  std::vector<Chromosome> members;
  std::vector<Evaluation> evaluations;
};

/// Pool positions best first (stable: parents before children on ties), one per schedule; too
/// few distinct schedules are topped up with the best duplicates so that μ stay.
std::vector<int> distinct_best_first(const Island& island, const Pool& pool, std::size_t mu) {
  std::vector<int> order(pool.members.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return better(pool.evaluations[a], pool.evaluations[b]); });
  std::vector<int> kept;
  std::unordered_set<std::string> keys;
  std::string key;
  for (int i : order) {
    island.make_key(pool.members[i], key);
    if (keys.insert(key).second) kept.push_back(i);
  }
  for (int i : order) {
    if (kept.size() >= mu) break;
    if (std::find(kept.begin(), kept.end(), i) == kept.end()) kept.push_back(i);
  }
  return kept;
}

/// Broken-pairs distances between the kept members, row-major n × n.
std::vector<double> distance_matrix(const Pool& pool, const std::vector<int>& kept) {
  std::vector<Adjacency> adj;
  adj.reserve(kept.size());
  for (int i : kept) adj.push_back(adjacency(pool.members[i]));
  const std::size_t n = kept.size();
  std::vector<double> dist(n * n, 0.0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      dist[a * n + b] = dist[b * n + a] = broken_pairs(adj[a], adj[b]);
  return dist;
}

/// Survivor selection by biased fitness over positions 0…n−1 (best first) with their distances.
class BiasedFitness {
 public:
  BiasedFitness(std::vector<double> dist, std::size_t n, const MemeticSettings& settings)
      : dist_(std::move(dist)),
        n_(n),
        settings_(settings),
        alive_(n, 1),
        n_alive_(n),
        contribution_(n) {}

  /// Removes members until `mu` are alive; returns which are.
  const std::vector<std::uint8_t>& reduce_to(std::size_t mu) {
    while (n_alive_ > mu) {
      contributions();
      alive_[worst()] = 0;
      --n_alive_;
    }
    return alive_;
  }

 private:
  /// Each alive member's mean distance to its `close` nearest alive members.
  void contributions() {
    for (std::size_t a = 0; a < n_; ++a) {
      if (!alive_[a]) continue;
      near_.clear();
      for (std::size_t b = 0; b < n_; ++b)
        if (alive_[b] && b != a) near_.push_back(dist_[a * n_ + b]);
      const std::size_t c =
          std::min<std::size_t>(near_.size(), static_cast<std::size_t>(settings_.close));
      std::partial_sort(near_.begin(), near_.begin() + static_cast<std::ptrdiff_t>(c), near_.end());
      double sum = 0.0;
      for (std::size_t k = 0; k < c; ++k) sum += near_[k];
      contribution_[a] = c > 0 ? sum / static_cast<double>(c) : 0.0;
    }
  }

  /// The alive member of the largest rank of E plus weighted rank of diversity (not the best).
  int worst() {
    by_diversity_.clear();
    for (std::size_t a = 0; a < n_; ++a)
      if (alive_[a]) by_diversity_.push_back(static_cast<int>(a));
    std::stable_sort(by_diversity_.begin(), by_diversity_.end(),
                     [&](int a, int b) { return contribution_[a] > contribution_[b]; });
    std::vector<double> div_rank(n_, 0.0);
    const double scale = static_cast<double>(n_alive_ - 1);
    for (std::size_t r = 0; r < by_diversity_.size(); ++r)
      div_rank[by_diversity_[r]] = static_cast<double>(r) / scale;
    const double weight =
        1.0 - static_cast<double>(settings_.elite) / static_cast<double>(n_alive_);
    int chosen = -1;
    double worst_value = -1.0;
    std::size_t fit_rank = 0;  // positions are best first, so rank = order among the alive
    for (std::size_t a = 0; a < n_; ++a) {
      if (!alive_[a]) continue;
      const double value =
          static_cast<double>(fit_rank) / scale + std::max(0.0, weight) * div_rank[a];
      // The best member always survives; ties remove the later (worse) member.
      if (fit_rank > 0 && value >= worst_value) {
        worst_value = value;
        chosen = static_cast<int>(a);
      }
      ++fit_rank;
    }
    return chosen;
  }

  std::vector<double> dist_;
  std::size_t n_;
  const MemeticSettings& settings_;
  std::vector<std::uint8_t> alive_;
  std::size_t n_alive_;
  std::vector<double> contribution_, near_;
  std::vector<int> by_diversity_;
};

}  // namespace

double broken_pairs_distance(const Chromosome& a, const Chromosome& b) {
  return broken_pairs(adjacency(a), adjacency(b));
}

Memetic::Memetic(const GaParameters& parameters, int n_tasks, const MemeticSettings& settings)
    : parameters_(parameters),
      settings_(settings),
      n_tasks_(n_tasks),
      inversion_p_(inversion_probability(parameters.mutation_rate, n_tasks)),
      max_checks_(settings.checks_base + settings.checks_per_task * n_tasks) {}

void Memetic::improve(Island& island, std::span<Chromosome> members, std::span<Evaluation> out,
                      std::size_t lo, std::size_t hi, bool parallel) {
  child_stats_.assign(members.size(), LocalSearchStats{});
  for_chunks(hi - lo, 1, parallel, [&](std::size_t a, std::size_t b) {
    LocalSearch search(island.evaluator());
    for (std::size_t i = lo + a; i < lo + b; ++i)
      out[i] = search.improve(members[i], max_checks_, &child_stats_[i]);
  });
  for (std::size_t i = lo; i < hi; ++i) island.count_evaluations(child_stats_[i].checked);
}

void Memetic::initialise(Island& island, bool parallel) {
  const std::size_t p = island.members().size();
  improve(island, island.mutable_members(), island.mutable_evaluations(), 0, p, parallel);
  state_ = MemeticState{};
  for (const LocalSearchStats& st : child_stats_) state_.local_search += st;
}

int Memetic::tournament(std::span<const Evaluation> evaluations, Rng& rng) const {
  const auto p = static_cast<std::uint64_t>(evaluations.size());
  int best = static_cast<int>(rng.below(p));
  for (int k = 1; k < settings_.tournament; ++k) {
    const int other = static_cast<int>(rng.below(p));
    if (better(evaluations[other], evaluations[best])) best = other;
  }
  return best;
}

void Memetic::breed(Island& island, bool parallel) {
  const std::span<const Chromosome> population = island.members();
  const std::span<const Evaluation> evaluations = island.evaluations();
  const std::size_t p = population.size();
  const std::uint64_t generation_key = island.rng().next();
  children_.resize(p);
  const std::size_t elite = std::min(p, static_cast<std::size_t>(std::max(1, settings_.elite)));
  // The last quarter are elites ruined and recreated: always on small cells, on large ones once
  // the island has gone ruin_after generations without a best-ever improvement.
  const bool ruining =
      n_tasks_ < kNeighbourListMinTasks || stagnation(island) >= settings_.ruin_after;
  const std::size_t first_ruined =
      ruining && p >= 2 ? p - std::max<std::size_t>(1, p / kRuinedShare) : p;
  for_chunks(p, 1, parallel, [&](std::size_t lo, std::size_t hi) {
    thread_local std::vector<std::uint8_t> scratch;
    thread_local Chromosome spare;
    for (std::size_t j = lo; j < hi; ++j) {
      Rng rng = Rng::keyed(generation_key, j);
      if (j >= first_ruined) {
        children_[j] = ruined(island.evaluator(), population[(j - first_ruined) % elite], rng);
        continue;
      }
      const Chromosome& a = population[tournament(evaluations, rng)];
      const Chromosome& b = population[tournament(evaluations, rng)];
      children_[j] = a;
      spare = b;
      breed_pair(a, b, children_[j], spare, parameters_.crossover_rate, parameters_.mutation_rate,
                 inversion_p_, rng, scratch, island.split_values());
    }
  });
}

Chromosome Memetic::ruined(const BatchEvaluator& evaluator, const Chromosome& elite,
                           Rng& rng) const {
  const Problem& problem = evaluator.problem();
  Schedule s = decode(problem, elite);
  const int most = std::max(2, n_tasks_ / 4);
  const int k = 2 + static_cast<int>(rng.below(static_cast<std::uint64_t>(most - 1)));
  ruin_recreate(problem, s, k, rng, &evaluator);
  return encode(problem, s);
}

void Memetic::select_survivors(Island& island) {
  std::vector<Chromosome>& population = island.mutable_members();
  std::vector<Evaluation>& evaluations = island.mutable_evaluations();
  const std::size_t mu = population.size();
  Pool pool;
  pool.members.reserve(mu + children_.size());
  for (std::size_t i = 0; i < mu; ++i) pool.members.push_back(std::move(population[i]));
  for (std::size_t i = 0; i < children_.size(); ++i) pool.members.push_back(children_[i]);
  pool.evaluations.insert(pool.evaluations.end(), evaluations.begin(), evaluations.end());
  pool.evaluations.insert(pool.evaluations.end(), child_evaluations_.begin(),
                          child_evaluations_.end());

  const std::vector<int> kept = distinct_best_first(island, pool, mu);
  BiasedFitness selection(distance_matrix(pool, kept), kept.size(), settings_);
  const std::vector<std::uint8_t>& alive = selection.reduce_to(mu);
  std::vector<Chromosome> next;
  std::vector<Evaluation> next_eval;
  next.reserve(mu);
  for (std::size_t a = 0; a < kept.size(); ++a) {
    if (!alive[a]) continue;
    next.push_back(std::move(pool.members[kept[a]]));
    next_eval.push_back(pool.evaluations[kept[a]]);
  }
  population = std::move(next);
  evaluations = std::move(next_eval);
}

void Memetic::restart(Island& island, int generation, bool parallel) {
  const std::size_t p = island.members().size();
  const std::uint64_t restart_key = island.rng().next();
  const std::size_t elite = std::min(p, static_cast<std::size_t>(std::max(1, settings_.elite)));
  std::vector<Chromosome>& members = island.mutable_members();
  for (std::size_t i = elite; i < p; ++i) {
    Rng rng = Rng::keyed(restart_key, i);
    randomise(members[i], n_tasks_, rng, island.n_robots(),
              priority_length(island.evaluator().problem()));
  }
  improve(island, members, island.mutable_evaluations(), elite, p, parallel);
  for (std::size_t i = elite; i < p; ++i) state_.local_search += child_stats_[i];
  state_.last_improvement = generation;
  ++state_.restarts;
}

void Memetic::deepen_promising(Island& island, bool parallel) {
  if (n_tasks_ < kNeighbourListMinTasks) return;
  std::vector<double> parents;
  for (const Evaluation& e : island.evaluations()) parents.push_back(e.objective);
  const std::size_t k =
      std::min(parents.size(), static_cast<std::size_t>(std::max(1, settings_.elite))) - 1;
  std::nth_element(parents.begin(), parents.begin() + static_cast<std::ptrdiff_t>(k),
                   parents.end());
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < children_.size(); ++i)
    if (child_evaluations_[i].objective < parents[k]) chosen.push_back(i);
  std::vector<LocalSearchStats> stats(chosen.size());
  for_chunks(chosen.size(), 1, parallel, [&](std::size_t a, std::size_t b) {
    LocalSearch search(island.evaluator());
    for (std::size_t j = a; j < b; ++j) {
      const std::size_t i = chosen[j];
      child_evaluations_[i] = search.improve(children_[i], max_checks_, &stats[j], true);
    }
  });
  for (const LocalSearchStats& st : stats) {
    island.count_evaluations(st.checked);
    state_.local_search += st;
  }
}

int Memetic::stagnation(const Island& island) const {
  // The island's best-ever is still that of the generation before.
  return island.generation() + 1 - std::max(state_.last_improvement, island.best().generation);
}

void Memetic::evolve(Island& island, bool parallel) {
  breed(island, parallel);
  child_evaluations_.resize(children_.size());
  improve(island, children_, child_evaluations_, 0, children_.size(), parallel);
  for (const LocalSearchStats& st : child_stats_) state_.local_search += st;
  deepen_promising(island, parallel);
  select_survivors(island);
  if (stagnation(island) >= settings_.restart_after)
    restart(island, island.generation() + 1, parallel);
}

StrategyStats Memetic::stats() const noexcept { return {state_.local_search, state_.restarts}; }

state::Json Memetic::save_state() const {
  return {
      {"last_improvement", state_.last_improvement}, {"restarts", state_.restarts},
      {"screened", state_.local_search.screened},    {"checked", state_.local_search.checked},
      {"accepted", state_.local_search.accepted},    {"rejected", state_.local_search.rejected}};
}

void Memetic::restore_state(const state::Reader& r, int generation) {
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  MemeticState s;
  s.last_improvement = r.at("last_improvement").int_in(0, generation);
  s.restarts = r.at("restarts").int_in(0, std::numeric_limits<int>::max());
  s.local_search.screened = r.at("screened").integer(0, kMaxCount);
  s.local_search.checked = r.at("checked").integer(0, kMaxCount);
  s.local_search.accepted = r.at("accepted").integer(0, kMaxCount);
  s.local_search.rejected = r.at("rejected").integer(0, kMaxCount);
  state_ = s;
}

}  // namespace cellsched::ga
