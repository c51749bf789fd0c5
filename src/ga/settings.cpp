#include "cellsched/ga/settings.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace cellsched::ga {

namespace {

constexpr double kIntMax = std::numeric_limits<int>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Sanity caps, so that a typo does not ask for terabytes.
constexpr double kMaxPopulation = 1'000'000;
constexpr double kMaxIslands = 4096;
constexpr double kMaxThreads = 4096;
/// Most genes a search may hold at once (population × islands × N): about a gigabyte of
/// chromosomes, caches and scratch.
constexpr long long kMaxSearchGenes = 1LL << 27;

template <class T>
SettingRef field_ref(T& field) {
  return SettingRef{&field};
}

// The table. `min`/`max` bound integers and numbers; help is one line.
constexpr Setting kTable[] = {
    {"seed", "--seed", "seed", SettingType::seed, 0, 0, true, "Random seed",
     [](SearchSettings& s) { return field_ref(s.seed); }},
    {"preset", "--preset", "preset", SettingType::preset, 0, 0, true,
     "Search preset; sets population, generations and rates (given values still win)",
     [](SearchSettings& s) { return field_ref(s.preset); }},
    {"island_presets", "--island-presets", "island_presets", SettingType::preset_list, 0, 0, true,
     "Presets of the islands, island i running entry i mod count",
     [](SearchSettings& s) { return field_ref(s.island_presets); }},
    {"population", "--population", "population", SettingType::integer, 2, kMaxPopulation, true,
     "Members per island", [](SearchSettings& s) { return field_ref(s.ga.population); }},
    {"generations", "--generations", "generation_limit", SettingType::integer, 0, kIntMax, true,
     "Generation budget", [](SearchSettings& s) { return field_ref(s.stopping.generations); }},
    {"crossover_rate", "--crossover-rate", "crossover_rate", SettingType::number, 0, 1, true,
     "Probability that a selected pair is crossed",
     [](SearchSettings& s) { return field_ref(s.ga.crossover_rate); }},
    {"mutation_rate", "--mutation-rate", "mutation_rate", SettingType::number, 0, 1, true,
     "Mutation probability per gene",
     [](SearchSettings& s) { return field_ref(s.ga.mutation_rate); }},
    {"seeding_fraction", "--seeding-fraction", "seeding_fraction", SettingType::number, 0, 1, true,
     "Share of each initial population copied from --seed-from",
     [](SearchSettings& s) { return field_ref(s.ga.seeding_fraction); }},
    {"islands", "--islands", "islands", SettingType::integer, 1, kMaxIslands, true,
     "Number of islands K", [](SearchSettings& s) { return field_ref(s.islands); }},
    {"migration_interval", "--migration-interval", "migration_interval", SettingType::integer, 1,
     kIntMax, true, "Generations between migrations (one epoch)",
     [](SearchSettings& s) { return field_ref(s.migration_interval); }},
    {"migrants", "--migrants", "migrants", SettingType::integer, 0, kIntMax, true,
     "Best distinct members each island sends to its neighbours (at most the population)",
     [](SearchSettings& s) { return field_ref(s.migrants); }},
    {"topology", "--topology", "topology", SettingType::topology, 0, 0, true,
     "Who sends migrants to whom", [](SearchSettings& s) { return field_ref(s.topology); }},
    {"threads", "--threads", "threads", SettingType::integer, 0, kMaxThreads, false,
     "Worker threads (0 = all cores); never changes the result",
     [](SearchSettings& s) { return field_ref(s.threads); }},
    {"time_limit_s", "--time-limit", "time_limit_s", SettingType::number, 0, kInf, true,
     "Stop after this many seconds of wall time (0 = none)",
     [](SearchSettings& s) { return field_ref(s.stopping.time_limit_s); }},
    {"target", "--target", "target", SettingType::number, 0, kInf, true,
     "Stop once the best E ≤ this (0 = none)",
     [](SearchSettings& s) { return field_ref(s.stopping.target); }},
    {"stall_generations", "--stall", "stall_generations", SettingType::integer, 0, kIntMax, true,
     "Stop after this many generations without improvement (0 = none)",
     [](SearchSettings& s) { return field_ref(s.stopping.stall_generations); }},
    {"certify_share", "--certify-share", "certify_share", SettingType::number, 0, 1, true,
     "Share of the time limit exact may spend first to certify a small cell's optimum (0 = never)",
     [](SearchSettings& s) { return field_ref(s.certify_share); }},
};

/// "12", "0.75", "1e+06": the shortest text that reads back as the same double.
std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "∞" : "−∞";
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), r.ptr);
}

std::string integer_text(double x) { return std::to_string(static_cast<long long>(x)); }

/// "[lo, hi]" (built by appending: GCC 12 warns falsely on a chain of + here, -Wrestrict).
std::string interval_text(const std::string& lo, const std::string& hi) {
  std::string text = "[";
  text += lo;
  text += ", ";
  text += hi;
  text += "]";
  return text;
}

std::string list_text(const std::vector<Preset>& list, std::string_view sep) {
  std::string text;
  for (Preset p : list) {
    if (!text.empty()) text += sep;
    text += to_string(p);
  }
  return text;
}

/// The range check of one row, or the message of what is wrong.
std::optional<std::string> check_range(const Setting& row, const SearchSettings& s) {
  const SettingRef field = setting_field(row, s);
  if (row.type == SettingType::integer) {
    return check_integer(row, *std::get<int*>(field));
  } else if (row.type == SettingType::number) {
    const double v = *std::get<double*>(field);
    if (!(v >= row.min && v <= row.max)) {
      std::string message = "expected a number ";
      if (!std::isinf(row.max)) message += "in ";
      message += setting_range_text(row);
      message += ", got ";
      message += number_text(v);
      return message;
    }
  }
  return std::nullopt;
}

/// The rules across settings.
std::optional<SettingError> check_together(const SearchSettings& s, int n_tasks) {
  if (s.migrating() && s.migrants > s.ga.population)
    return SettingError{"migrants", std::to_string(s.migrants) +
                                        " exceed the population of an island (" +
                                        std::to_string(s.ga.population) + ")"};
  const long long genes = static_cast<long long>(s.ga.population) * s.islands * n_tasks;
  if (genes > kMaxSearchGenes)
    return SettingError{"population",
                        "the search is too large: population " + std::to_string(s.ga.population) +
                            " × islands " + std::to_string(s.islands) + " × " +
                            std::to_string(n_tasks) + " tasks = " + std::to_string(genes) +
                            " genes (at most " + std::to_string(kMaxSearchGenes) + ")"};
  return std::nullopt;
}

template <class T>
std::optional<std::string> parse_number_text(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  if (r.ec != std::errc() || r.ptr != end || text.empty())
    return std::string(std::is_integral_v<T> ? "expected an integer" : "expected a number") +
           ", got \"" + std::string(text) + "\"";
  return std::nullopt;
}

std::optional<std::string> parse_preset_text(std::string_view text, Preset& out) {
  const auto p = parse_preset(text);
  if (!p) return "unknown preset \"" + std::string(text) + "\" (known: " + preset_names() + ")";
  out = *p;
  return std::nullopt;
}

std::optional<std::string> parse_list_text(std::string_view text, std::vector<Preset>& out) {
  std::vector<Preset> list;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    Preset p{};
    if (auto bad = parse_preset_text(text.substr(start, comma - start), p))
      return "entry " + std::to_string(list.size()) + ": " + *bad;
    list.push_back(p);
    start = comma + 1;
  }
  out = std::move(list);
  return std::nullopt;
}

}  // namespace

std::string_view to_string(Preset p) noexcept { return p == Preset::memetic ? "memetic" : "paper"; }

std::optional<Preset> parse_preset(std::string_view name) noexcept {
  if (name == "paper") return Preset::paper;
  if (name == "memetic") return Preset::memetic;
  return std::nullopt;
}

std::string preset_names() { return "paper, memetic"; }

Preset island_preset(const SearchSettings& s, int island) noexcept {
  if (s.island_presets.empty()) return s.preset;
  return s.island_presets[static_cast<std::size_t>(island) % s.island_presets.size()];
}

void apply_preset(SearchSettings& s, Preset p) {
  s.preset = p;
  if (p == Preset::paper) {
    s.ga = GaParameters{};
    s.stopping.generations = StoppingRules{}.generations;
    s.certify_share = 0.0;
    return;
  }
  s.ga.population = 25;
  s.stopping.generations = 150;
  s.ga.crossover_rate = 1.0;
  s.ga.mutation_rate = 0.02;
  s.ga.seeding_fraction = 0.1;
  s.certify_share = 0.5;
}

std::span<const Setting> settings_table() noexcept { return kTable; }

const Setting* find_setting(std::string_view key) noexcept {
  for (const Setting& row : kTable)
    if (row.key == key) return &row;
  return nullptr;
}

SettingRef setting_field(const Setting& row, const SearchSettings& s) noexcept {
  // The table's accessors only take addresses; nothing is written through this reference.
  return row.field(const_cast<SearchSettings&>(s));
}

std::optional<SettingError> validate(const SearchSettings& s, int n_tasks) {
  for (const Setting& row : kTable)
    if (auto bad = check_range(row, s)) return SettingError{std::string(row.key), *bad};
  return check_together(s, n_tasks);
}

std::optional<std::string> check_integer(const Setting& row, long long v) {
  if (v < row.min || v > row.max)
    return "expected an integer in " + interval_text(integer_text(row.min), integer_text(row.max)) +
           ", got " + std::to_string(v);
  return std::nullopt;
}

std::string setting_text(const Setting& row, const SearchSettings& s) {
  const SettingRef field = setting_field(row, s);
  switch (row.type) {
    case SettingType::integer: return std::to_string(*std::get<int*>(field));
    case SettingType::seed: return std::to_string(*std::get<std::uint64_t*>(field));
    case SettingType::number: return number_text(*std::get<double*>(field));
    case SettingType::preset: return std::string(to_string(*std::get<Preset*>(field)));
    case SettingType::preset_list: return list_text(*std::get<std::vector<Preset>*>(field), ",");
    case SettingType::topology: return std::string(to_string(*std::get<Topology*>(field)));
  }
  return {};
}

std::optional<std::string> parse_setting_text(const Setting& row, std::string_view text,
                                              SearchSettings& s) {
  const SettingRef field = row.field(s);
  switch (row.type) {
    case SettingType::integer: {
      long long v = 0;
      if (auto bad = parse_number_text(text, v)) return bad;
      if (auto bad = check_integer(row, v)) return bad;
      *std::get<int*>(field) = static_cast<int>(v);
      return std::nullopt;
    }
    case SettingType::seed: return parse_number_text(text, *std::get<std::uint64_t*>(field));
    case SettingType::number: {
      double v = 0;
      if (auto bad = parse_number_text(text, v)) return bad;
      if (!std::isfinite(v)) return "expected a finite number, got \"" + std::string(text) + "\"";
      *std::get<double*>(field) = v;
      return std::nullopt;
    }
    case SettingType::preset: return parse_preset_text(text, *std::get<Preset*>(field));
    case SettingType::preset_list:
      return parse_list_text(text, *std::get<std::vector<Preset>*>(field));
    case SettingType::topology: {
      const auto t = parse_topology(text);
      if (!t)
        return "unknown topology \"" + std::string(text) + "\" (known: " + topology_names() + ")";
      *std::get<Topology*>(field) = *t;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::string setting_range_text(const Setting& row) {
  switch (row.type) {
    case SettingType::integer: return interval_text(integer_text(row.min), integer_text(row.max));
    case SettingType::seed: return "[0, 2^64 − 1]";
    case SettingType::number:
      if (std::isinf(row.max)) return "≥ " + number_text(row.min);
      return interval_text(number_text(row.min), number_text(row.max));
    case SettingType::preset: return preset_names();
    case SettingType::preset_list: return "non-empty list of " + preset_names();
    case SettingType::topology: return topology_names();
  }
  return {};
}

std::string setting_default_text(const Setting& row) {
  const SearchSettings paper;
  SearchSettings memetic;
  apply_preset(memetic, Preset::memetic);
  if (row.type == SettingType::preset_list) return "`preset` on every island";
  const std::string a = setting_text(row, paper);
  const std::string b = setting_text(row, memetic);
  if (a == b || row.type == SettingType::preset) return a;
  return a + " (memetic: " + b + ")";
}

std::string settings_markdown_table() {
  std::ostringstream md;
  md << "| key | option | type | range | default | meaning |\n"
     << "| --- | --- | --- | --- | --- | --- |\n";
  static constexpr std::array<std::string_view, 6> kTypeNames = {
      "integer", "integer", "number", "string", "array of strings", "string"};
  for (const Setting& row : kTable)
    md << "| `" << row.key << "` | `" << row.flag << "` | "
       << kTypeNames[static_cast<std::size_t>(row.type)] << " | " << setting_range_text(row)
       << " | " << setting_default_text(row) << " | " << row.help << " |\n";
  return md.str();
}

state::Json setting_json(const Setting& row, const SearchSettings& s) {
  const SettingRef field = setting_field(row, s);
  switch (row.type) {
    case SettingType::integer: return *std::get<int*>(field);
    case SettingType::seed: return *std::get<std::uint64_t*>(field);
    case SettingType::number: return *std::get<double*>(field);
    case SettingType::preset: return std::string(to_string(*std::get<Preset*>(field)));
    case SettingType::preset_list: {
      state::Json list = state::Json::array();
      for (Preset p : *std::get<std::vector<Preset>*>(field))
        list.push_back(std::string(to_string(p)));
      return list;
    }
    case SettingType::topology: return std::string(to_string(*std::get<Topology*>(field)));
  }
  return nullptr;
}

state::Json settings_json(const SearchSettings& s, SettingsView view) {
  state::Json j = state::Json::object();
  for (const Setting& row : kTable) {
    if (view == SettingsView::result) {
      if (row.decides_result && row.type != SettingType::preset_list)
        j[std::string(row.result_key)] = setting_json(row, s);
    } else if (row.type != SettingType::preset_list || !s.island_presets.empty()) {
      j[std::string(row.key)] = setting_json(row, s);
    }
  }
  return j;
}

state::Json settings_state(const SearchSettings& s) {
  state::Json j = state::Json::object();
  for (const Setting& row : kTable) {
    if (!row.decides_result) continue;
    const SettingRef field = setting_field(row, s);
    if (row.type == SettingType::seed)
      j[std::string(row.key)] = state::word(*std::get<std::uint64_t*>(field));
    else if (row.type == SettingType::number)
      j[std::string(row.key)] = state::real(*std::get<double*>(field));
    else
      j[std::string(row.key)] = setting_json(row, s);
  }
  state::Json presets = state::Json::array();
  for (int i = 0; i < s.islands; ++i)
    presets.push_back(std::string(to_string(island_preset(s, i))));
  j["island_presets"] = std::move(presets);
  return j;
}

}  // namespace cellsched::ga
