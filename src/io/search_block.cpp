#include "search_block.hpp"

#include <limits>
#include <vector>

namespace cellsched::io {

namespace {

/// A string setting (preset, topology) parsed as the command line parses it.
void read_name(const Node& n, const ga::Setting& row, ga::SearchSettings& s) {
  if (const auto bad = ga::parse_setting_text(row, n.string(), s)) n.fail(*bad);
}

void read_preset_list(const Node& n, std::vector<ga::Preset>& out) {
  n.expect_array(-1, "preset names");
  if (n.size() == 0) n.fail("expected at least one preset name");
  std::vector<ga::Preset> list;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const Node entry = n[i];
    const auto p = ga::parse_preset(entry.string());
    if (!p)
      entry.fail("unknown preset \"" + entry.value().get<std::string>() +
                 "\" (known: " + ga::preset_names() + ")");
    list.push_back(*p);
  }
  out = std::move(list);
}

void read_setting(const Node& n, const ga::Setting& row, ga::SearchSettings& s) {
  const ga::SettingRef field = row.field(s);
  constexpr long long kLongMax = std::numeric_limits<long long>::max();
  switch (row.type) {
    case ga::SettingType::integer: {
      const long long v = n.integer(-kLongMax, kLongMax);
      if (const auto bad = ga::check_integer(row, v)) n.fail(*bad);
      *std::get<int*>(field) = static_cast<int>(v);
      return;
    }
    case ga::SettingType::seed: *std::get<std::uint64_t*>(field) = n.unsigned_integer(); return;
    case ga::SettingType::number: *std::get<double*>(field) = n.number(); return;
    case ga::SettingType::preset_list:
      read_preset_list(n, *std::get<std::vector<ga::Preset>*>(field));
      return;
    case ga::SettingType::preset:
    case ga::SettingType::topology: read_name(n, row, s); return;
  }
}

}  // namespace

ga::SearchSettings read_search(const Node& n, int n_tasks) {
  std::vector<std::string_view> keys;
  for (const ga::Setting& row : ga::settings_table()) keys.push_back(row.key);
  n.expect_object(keys);
  ga::SearchSettings s;
  const ga::Setting& preset = *ga::find_setting("preset");
  if (n.has("preset")) {
    read_setting(n["preset"], preset, s);
    ga::apply_preset(s, s.preset);
  }
  for (const ga::Setting& row : ga::settings_table()) {
    const std::string key(row.key);
    if (&row != &preset && n.has(key.c_str())) read_setting(n[key.c_str()], row, s);
  }
  if (const auto bad = ga::validate(s, n_tasks)) n.fail_at(bad->field, bad->message);
  return s;
}

}  // namespace cellsched::io
