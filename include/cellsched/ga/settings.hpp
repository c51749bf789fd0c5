// The search settings (docs/model.md §8, `search`): one typed struct and one table that lists each
// setting once. The config reader, the CLI options, validation, the result's `search` block, the
// checkpoint's `settings`, `--help` and the docs' key table are all made from the table.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "cellsched/ga/stopping.hpp"
#include "cellsched/ga/topology.hpp"

namespace cellsched::ga {

/// Which search an island runs.
enum class Preset {
  paper,    ///< the paper's GA (docs/model.md §6), unchanged
  memetic,  ///< local search on every child, exact configurations, diversity-aware survivors
};

/// The JSON name of a preset ("paper", "memetic").
std::string_view to_string(Preset p) noexcept;
/// The preset of that name, if any.
std::optional<Preset> parse_preset(std::string_view name) noexcept;
/// "paper, memetic", for messages.
std::string preset_names();

/// The GA's own parameters (the paper's values by default, §5).
struct GaParameters {
  int population = 150;           ///< members per island
  double crossover_rate = 0.75;   ///< probability that a selected pair is crossed
  double mutation_rate = 0.004;   ///< per gene; seq inverted with 1 − (1 − rate)^N
  double seeding_fraction = 0.1;  ///< share of the initial population copied from a seed
};

/// Every setting of a search (the config's `search` block with the command line applied).
struct SearchSettings {
  std::uint64_t seed = 1;
  Preset preset = Preset::paper;       ///< sets the defaults of the GA parameters and budget
  std::vector<Preset> island_presets;  ///< island i runs [i mod size]; empty: `preset`
  GaParameters ga;
  int islands = 1;
  int migration_interval = 10;  ///< generations between migrations (one epoch)
  int migrants = 15;            ///< best distinct members each island sends; also the most it takes
  Topology topology = Topology::ring;
  int threads = 0;  ///< task arena size (at most the cores); 0 = all cores
  StoppingRules stopping;
  /// `solve`: share of time_limit_s (without one: a work budget) that exact's enumeration may
  /// spend, before the GA, to certify the optimum of a cell within its limits (docs/model.md §6a,
  /// "Certification first"); 0 = never. The memetic preset sets 0.5.
  double certify_share = 0.0;

  /// Whether islands exchange migrants at all (K > 1 and a topology other than none).
  bool migrating() const noexcept { return islands > 1 && topology != Topology::none; }
};

/// The preset island i runs.
Preset island_preset(const SearchSettings& s, int island) noexcept;

/// Sets p and the values it fixes (population, generations, rates, seeding fraction) only.
void apply_preset(SearchSettings& s, Preset p);

/// How a setting is written in JSON and on the command line.
enum class SettingType {
  integer,      ///< a JSON integer in [min, max]
  seed,         ///< an unsigned 64-bit integer
  number,       ///< a finite JSON number in [min, max]
  preset,       ///< a preset name
  preset_list,  ///< a non-empty list of preset names (comma-separated on the command line)
  topology,     ///< a topology name
};

/// A reference to the field a setting describes.
using SettingRef =
    std::variant<int*, double*, std::uint64_t*, Preset*, std::vector<Preset>*, Topology*>;

/// One row of the settings table.
struct Setting {
  std::string_view key;         ///< JSON key in the config's `search` block
  std::string_view flag;        ///< `solve` option
  std::string_view result_key;  ///< key in the result's `search` block
  SettingType type;
  double min = 0;                        ///< least value (integer, number)
  double max = 0;                        ///< greatest value (integer, number)
  bool decides_result = true;            ///< part of a checkpoint's settings (all but threads)
  std::string_view help;                 ///< one line, for --help and the docs
  SettingRef (*field)(SearchSettings&);  ///< the field this row describes
};

/// The table, in the order the docs list it.
std::span<const Setting> settings_table() noexcept;
/// The row of a JSON key, or null.
const Setting* find_setting(std::string_view key) noexcept;
/// A const view of the field of `row` in `s`.
SettingRef setting_field(const Setting& row, const SearchSettings& s) noexcept;

/// A setting that is out of range or does not fit the others: its JSON key and what is wrong.
struct SettingError {
  std::string field;    ///< JSON key (`migrants`)
  std::string message;  ///< "must be at least 1, got 0"
};

/// The one validation of a search (docs/model.md §8); `n_tasks` = 0 leaves the size rule out.
std::optional<SettingError> validate(const SearchSettings& s, int n_tasks = 0);

/// The range check of an integer row for any value (the reader calls it before narrowing to int).
std::optional<std::string> check_integer(const Setting& row, long long v);

/// The value of a setting as text ("150", "0.75", "ring", "paper,memetic").
std::string setting_text(const Setting& row, const SearchSettings& s);
/// Parses command-line text into the field of `row`; the message of what is wrong otherwise.
std::optional<std::string> parse_setting_text(const Setting& row, std::string_view text,
                                              SearchSettings& s);
/// The range of a row as the docs show it ("[2, 1000000]", "paper, memetic").
std::string setting_range_text(const Setting& row);
/// The default of a row as the docs show it ("150 (memetic: 25)").
std::string setting_default_text(const Setting& row);
/// The docs' key table (Markdown) made from the settings table.
std::string settings_markdown_table();

/// The value of a setting as plain JSON (numbers, names, a list of names).
state::Json setting_json(const Setting& row, const SearchSettings& s);
/// Which keys a plain JSON of the settings uses.
enum class SettingsView {
  config,  ///< the config's `search` block: every row by key (island_presets only when set)
  result,  ///< a result's `search` block: every row that decides the result, by result key
};
/// The settings as plain JSON in that view.
state::Json settings_json(const SearchSettings& s, SettingsView view);
/// The settings that decide the result, exactly (a checkpoint's `settings`, docs/model.md §9).
state::Json settings_state(const SearchSettings& s);

}  // namespace cellsched::ga
