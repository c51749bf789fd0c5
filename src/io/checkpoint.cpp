#include "cellsched/io/checkpoint.hpp"

#include "cellsched/ga/state.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/files.hpp"

namespace cellsched::io {

namespace {

using nlohmann::json;
namespace state = ga::state;

constexpr std::string_view kFormatPrefix = "cellsched.checkpoint/";

/// A short rendering of a settings value for a message.
std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

/// The settings a checkpoint must hold: this run's, but a larger generation budget extends the
/// stored one (the run goes on to the new budget; docs/model.md §9).
json extended_settings(const json& stored, const json& settings) {
  json expected = settings;
  const auto s = stored.find("generations");
  const auto given = settings.find("generations");
  if (s != stored.end() && given != settings.end() && s->is_number_integer() &&
      given->is_number_integer() && s->get<std::int64_t>() <= given->get<std::int64_t>())
    expected["generations"] = *s;
  return expected;
}

}  // namespace

std::string cell_hash(const Cell& cell) {
  json j = cell_to_json(cell);
  j.erase("search");  // the effective search settings are hashed on their own
  return state::hash_text(j.dump());
}

std::string config_hash(const Cell& cell, const json& settings) {
  return state::hash_text(cell_hash(cell) + "\n" + settings.dump());
}

std::string checkpoint_checksum(const json& document) {
  json rest = document;
  if (rest.is_object()) rest.erase("checksum");
  return state::hash_text(rest.dump());
}

json checkpoint_to_json(const Cell& cell, const json& settings, const std::string& seeded_from,
                        json search_state) {
  json doc = {{"format", kCheckpointFormat},
              {"cellsched_version", CELLSCHED_VERSION},
              {"cell_hash", cell_hash(cell)},
              {"config_hash", config_hash(cell, settings)},
              {"settings", settings},
              {"seeded_from", seeded_from.empty() ? json(nullptr) : json(seeded_from)},
              {"state", std::move(search_state)}};
  doc["checksum"] = checkpoint_checksum(doc);
  return doc;
}

Checkpoint load_checkpoint(const std::string& path, const Cell& cell, const json& settings) {
  const json doc = read_json_file(path);
  const auto bad = [&](const std::string& what) { return InputError(at(path), what); };
  try {
    const state::Reader r(doc);
    if (!doc.is_object()) r.fail("expected a checkpoint object");
    const std::string format = r.at("format").string();
    if (format.rfind(kFormatPrefix, 0) != 0)
      throw bad("not a cellsched checkpoint (format \"" + format + "\", expected \"" +
                kCheckpointFormat + "\")");
    const std::string version =
        doc.contains("cellsched_version") && doc["cellsched_version"].is_string()
            ? doc["cellsched_version"].get<std::string>()
            : std::string("an unknown version");
    if (format != kCheckpointFormat)
      throw bad("checkpoint format \"" + format + "\" (written by cellsched " + version +
                ") is not the one this cellsched " + CELLSCHED_VERSION + " reads (\"" +
                kCheckpointFormat + "\"); finish the run with the cellsched that started it");
    const std::string checksum = r.at("checksum").string();
    if (checksum != checkpoint_checksum(doc))
      throw bad("the checkpoint is corrupted: its checksum " + checksum +
                " does not match its content (" + checkpoint_checksum(doc) + ")");
    const std::string stored_cell = r.at("cell_hash").string();
    if (stored_cell != cell_hash(cell))
      throw bad("the checkpoint belongs to another cell (cell hash " + stored_cell +
                ", this config's is " + cell_hash(cell) + ")");
    const state::Reader stored = r.at("settings");
    if (!stored.json().is_object()) stored.fail("expected an object");
    const json expected = extended_settings(stored.json(), settings);
    for (const auto& [key, value] : expected.items()) {
      if (!stored.has(key) || stored.json()[key] != value)
        throw bad("the checkpoint was made with other search settings: search." + key + " was " +
                  (stored.has(key) ? shown(stored.json()[key]) : std::string("not given")) +
                  ", this run has " + shown(value) +
                  " (resume with the options of the interrupted run)");
    }
    if (stored.json().size() != expected.size())
      stored.fail("expected the " + std::to_string(expected.size()) +
                  " settings this cellsched writes, got " + std::to_string(stored.json().size()));
    if (r.at("config_hash").string() != config_hash(cell, expected))
      r.at("config_hash").fail("does not match the cell and settings");
    Checkpoint c;
    const state::Reader seeded = r.at("seeded_from");
    if (!seeded.json().is_null()) c.seeded_from = seeded.string();
    const state::Reader st = r.at("state");
    if (!st.json().is_object()) st.fail("expected an object");
    c.state = st.json();
    return c;
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    throw e.in_file(path);
  }
}

}  // namespace cellsched::io
