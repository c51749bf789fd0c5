// The settings table (ga/settings.hpp): one row per setting, one validation, the command line and
// the config reader parse the same way, and the docs' key tables are the table's.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "cellsched/ga/settings.hpp"
#include "test_support.hpp"

namespace cellsched::ga {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The text between the settings-table markers of a Markdown file.
std::string docs_table(const std::string& relative) {
  const std::string text = read_text(std::string(CELLSCHED_SOURCE_DIR) + "/" + relative);
  const std::string begin = "<!-- settings-table:begin -->\n", end = "<!-- settings-table:end -->";
  const std::size_t a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) return "(no markers)";
  return text.substr(a + begin.size(), b - a - begin.size());
}

TEST(Settings, TheDocsKeyTablesAreTheTable) {
  const std::string table = settings_markdown_table();
  EXPECT_EQ(docs_table("docs/model.md"), table) << "docs/model.md §8 should read:\n" << table;
  EXPECT_EQ(docs_table("README.md"), table) << "README.md should read:\n" << table;
}

TEST(Settings, EveryRowIsOneDistinctField) {
  std::set<std::string_view> keys, flags;
  std::set<const void*> fields;
  SearchSettings s;
  for (const Setting& row : settings_table()) {
    EXPECT_TRUE(keys.insert(row.key).second) << row.key;
    EXPECT_TRUE(flags.insert(row.flag).second) << row.flag;
    EXPECT_EQ(row.flag.substr(0, 2), "--") << row.key;
    EXPECT_FALSE(row.help.empty()) << row.key;
    const void* address = std::visit([](auto* p) -> const void* { return p; }, row.field(s));
    EXPECT_TRUE(fields.insert(address).second) << row.key;
    EXPECT_EQ(find_setting(row.key), &row);
  }
  EXPECT_EQ(find_setting("populaton"), nullptr);
  // One row per field of SearchSettings: a new field needs its row (and this count).
  EXPECT_EQ(keys.size(), 17u);
}

TEST(Settings, ValidationNamesTheFieldAndItsRange) {
  const auto error_of = [](const SearchSettings& s, int n_tasks = 8) -> std::string {
    const auto bad = validate(s, n_tasks);
    return bad ? bad->field + ": " + bad->message : "";
  };
  EXPECT_EQ(error_of(SearchSettings{}), "");
  SearchSettings s;
  s.ga.population = 1;
  EXPECT_EQ(error_of(s), "population: expected an integer in [2, 1000000], got 1");
  s = {};
  s.ga.crossover_rate = 1.5;
  EXPECT_EQ(error_of(s), "crossover_rate: expected a number in [0, 1], got 1.5");
  s = {};
  s.stopping.time_limit_s = -1;
  EXPECT_EQ(error_of(s), "time_limit_s: expected a number ≥ 0, got -1");
  s = {};
  s.islands = 0;
  EXPECT_EQ(error_of(s), "islands: expected an integer in [1, 4096], got 0");
  // Migrants are bounded by the population only where islands migrate: one rule everywhere.
  s = {};
  s.ga.population = 10;
  EXPECT_EQ(error_of(s), "") << "one island does not migrate";
  s.islands = 2;
  EXPECT_EQ(error_of(s), "migrants: 15 exceed the population of an island (10)");
  s.topology = Topology::none;
  EXPECT_EQ(error_of(s), "");
  s = {};
  s.ga.population = 1'000'000;
  s.islands = 200;
  EXPECT_NE(error_of(s, 1).find("population: the search is too large"), std::string::npos);
  EXPECT_EQ(error_of(s, 0), "") << "n_tasks 0 leaves the size check out";
}

TEST(Settings, CommandLineTextParsesThroughTheTable) {
  SearchSettings s;
  const auto parse = [&](std::string_view key, std::string_view text) {
    const auto bad = parse_setting_text(*find_setting(key), text, s);
    return bad ? *bad : std::string();
  };
  EXPECT_EQ(parse("population", "40"), "");
  EXPECT_EQ(s.ga.population, 40);
  EXPECT_EQ(parse("population", "4x"), "expected an integer, got \"4x\"");
  EXPECT_EQ(parse("population", "99999999999"),
            "expected an integer in [2, 1000000], got 99999999999");
  EXPECT_EQ(parse("seed", "18446744073709551615"), "");
  EXPECT_EQ(s.seed, 18446744073709551615ULL);
  EXPECT_EQ(parse("seed", "-1"), "expected an integer, got \"-1\"");
  EXPECT_EQ(parse("mutation_rate", "0.125"), "");
  EXPECT_EQ(s.ga.mutation_rate, 0.125);
  EXPECT_EQ(parse("target", "inf"), "expected a finite number, got \"inf\"");
  EXPECT_EQ(parse("preset", "memetic"), "");
  EXPECT_EQ(s.preset, Preset::memetic);
  EXPECT_EQ(parse("preset", "fast"), "unknown preset \"fast\" (known: paper, memetic)");
  EXPECT_EQ(parse("island_presets", "paper,memetic"), "");
  EXPECT_EQ(s.island_presets, (std::vector<Preset>{Preset::paper, Preset::memetic}));
  EXPECT_EQ(parse("island_presets", "paper,,memetic"),
            "entry 1: unknown preset \"\" (known: paper, memetic)");
  EXPECT_EQ(parse("topology", "star"),
            "unknown topology \"star\" (known: ring, fully_connected, none)");
  // Text round trip of every row.
  for (const Setting& row : settings_table()) {
    SearchSettings copy;
    EXPECT_EQ(parse_setting_text(row, setting_text(row, s), copy), std::nullopt) << row.key;
    EXPECT_EQ(setting_text(row, copy), setting_text(row, s)) << row.key;
  }
}

TEST(Settings, PresetsSetTheirValuesOnly) {
  SearchSettings s;
  s.islands = 4;
  s.ga.population = 10;
  apply_preset(s, Preset::memetic);
  EXPECT_EQ(s.preset, Preset::memetic);
  EXPECT_EQ(s.ga.population, 25);
  EXPECT_EQ(s.stopping.generations, 150);
  EXPECT_EQ(s.ga.crossover_rate, 1.0);
  EXPECT_EQ(s.ga.mutation_rate, 0.02);
  EXPECT_EQ(s.islands, 4) << "not a preset's value";
  apply_preset(s, Preset::paper);
  EXPECT_EQ(s.ga.population, 150);
  EXPECT_EQ(s.stopping.generations, 400);
  EXPECT_EQ(s.ga.crossover_rate, 0.75);
  EXPECT_EQ(s.ga.mutation_rate, 0.004);
  EXPECT_EQ(s.ga.seeding_fraction, 0.1);
  EXPECT_EQ(parse_preset("paper"), Preset::paper);
  EXPECT_EQ(parse_preset("Paper"), std::nullopt) << "no unknown name becomes paper";
}

TEST(Settings, JsonViews) {
  SearchSettings s;
  s.islands = 3;
  s.island_presets = {Preset::memetic, Preset::paper};
  const state::Json result = settings_json(s, SettingsView::result);
  EXPECT_EQ(result["generation_limit"], 400);
  EXPECT_FALSE(result.contains("generations"));
  EXPECT_FALSE(result.contains("threads")) << "threads never change a result";
  EXPECT_FALSE(result.contains("island_presets"));
  const state::Json config = settings_json(s, SettingsView::config);
  EXPECT_EQ(config["island_presets"], state::Json({"memetic", "paper"}));
  EXPECT_EQ(config["threads"], 0);
  const state::Json exact = settings_state(s);
  EXPECT_EQ(exact["island_presets"], state::Json({"memetic", "paper", "memetic"}));
  EXPECT_EQ(exact["seed"], "0x0000000000000001");
  EXPECT_FALSE(exact.contains("threads"));
}

TEST(Settings, TheSchemaDescribesTheTable) {
  std::ifstream in(std::string(CELLSCHED_SOURCE_DIR) + "/configs/schema/cell.schema.json");
  const state::Json schema = state::Json::parse(in);
  const state::Json& search = schema["properties"]["search"];
  EXPECT_EQ(search["additionalProperties"], false);
  const state::Json& properties = search["properties"];
  EXPECT_EQ(properties.size(), settings_table().size());
  const SearchSettings defaults;
  for (const Setting& row : settings_table()) {
    const std::string key(row.key);
    ASSERT_TRUE(properties.contains(key)) << key;
    const state::Json& p = properties[key];
    switch (row.type) {
      case SettingType::integer:
        EXPECT_EQ(p["type"], "integer") << key;
        EXPECT_EQ(p["minimum"].get<double>(), row.min) << key;
        EXPECT_EQ(p["maximum"].get<double>(), row.max) << key;
        break;
      case SettingType::number:
        if (p.contains("$ref")) {
          EXPECT_EQ(p["$ref"], "#/$defs/fraction") << key;
          EXPECT_EQ(row.max, 1.0) << key;
        } else {
          EXPECT_EQ(p["minimum"].get<double>(), row.min) << key;
        }
        break;
      case SettingType::preset:
        EXPECT_EQ(p["enum"], state::Json({"paper", "memetic"})) << key;
        break;
      case SettingType::preset_list:
        EXPECT_EQ(p["items"]["enum"], state::Json({"paper", "memetic"})) << key;
        break;
      case SettingType::topology:
        EXPECT_EQ(p["enum"], state::Json({"ring", "fully_connected", "none"})) << key;
        break;
      case SettingType::seed: EXPECT_EQ(p["type"], "integer") << key; break;
    }
    if (p.contains("default")) {
      EXPECT_EQ(p["default"], setting_json(row, defaults)) << key;
    }
  }
}

}  // namespace
}  // namespace cellsched::ga
