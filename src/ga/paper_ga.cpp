#include "cellsched/ga/paper_ga.hpp"

#include "cellsched/ga/chunks.hpp"

namespace cellsched::ga {

namespace {

/// Pairs per task when a generation is bred on several threads.
constexpr std::size_t kBreedingGrain = 8;
/// Chromosomes per task when the initial keys are made on several threads.
constexpr std::size_t kKeyGrain = 8;

}  // namespace

PaperGa::PaperGa(const GaParameters& parameters, int n_tasks)
    : parameters_(parameters),
      inversion_p_(inversion_probability(parameters.mutation_rate, n_tasks)) {
  const auto p = static_cast<std::size_t>(parameters.population);
  children_.resize(p);
  child_evaluations_.resize(p);
  keys_.resize(p);
}

void PaperGa::initialise(Island& island, bool parallel) {
  const std::vector<Chromosome>& members = island.mutable_members();
  for_chunks(members.size(), kKeyGrain, parallel, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) island.make_key(members[i], keys_[i]);
  });
  island.evaluate(members, keys_, island.mutable_evaluations(), parallel);
}

void PaperGa::evolve(Island& island, bool parallel) {
  const std::span<const Chromosome> population = island.members();
  const std::span<const Evaluation> evaluations = island.evaluations();
  const std::size_t p = population.size();
  objectives_.resize(p);
  for (std::size_t i = 0; i < p; ++i) objectives_[i] = evaluations[i].objective;
  wheel_.build(objectives_);

  const std::uint64_t generation_key = island.rng().next();
  const std::size_t pairs = (p + 1) / 2;
  for_chunks(pairs, kBreedingGrain, parallel, [&](std::size_t lo, std::size_t hi) {
    thread_local std::vector<std::uint8_t> scratch;
    for (std::size_t j = lo; j < hi; ++j) {
      Rng rng = Rng::keyed(generation_key, j);
      const std::size_t i = 2 * j;
      const Chromosome& a = population[wheel_.spin(rng)];
      if (i + 1 < p) {
        const Chromosome& b = population[wheel_.spin(rng)];
        breed_pair(a, b, children_[i], children_[i + 1], parameters_.crossover_rate,
                   parameters_.mutation_rate, inversion_p_, rng, scratch, island.split_values());
        island.make_key(children_[i + 1], keys_[i + 1]);
      } else {
        children_[i] = a;
        mutate(children_[i], parameters_.mutation_rate, inversion_p_, rng, island.split_values());
      }
      island.make_key(children_[i], keys_[i]);
    }
  });

  island.evaluate(children_, keys_, child_evaluations_, parallel);
  island.mutable_members().swap(children_);
  island.mutable_evaluations().swap(child_evaluations_);
}

state::Json PaperGa::save_state() const {
  // Format 1 keeps the memetic preset's counters on every island; a paper island's are zero.
  return {{"last_improvement", 0}, {"restarts", 0}, {"screened", 0},
          {"checked", 0},          {"accepted", 0}, {"rejected", 0}};
}

void PaperGa::restore_state(const state::Reader& r, int /*generation*/) {
  const state::Json zeros = save_state();
  for (const auto& item : zeros.items()) r.at(item.key()).integer(0, 0);
}

}  // namespace cellsched::ga
