// `cellsched generate`: a reproducible random cell config (include/cellsched/generate.hpp).
#include <charconv>
#include <cstdint>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cellsched/error.hpp"
#include "cellsched/generate.hpp"
#include "cellsched/io/cell_json.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace cellsched::cli {

namespace {

struct GenerateOptions {
  int points = 0;
  std::string seed;
  GenerateSpec spec;
  std::string out;
};

/// The seed as a 64-bit unsigned integer; InputError for anything else (CLI11 would wrap "-1").
std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, seed);
  if (text.empty() || ec != std::errc() || ptr != end)
    throw InputError("--seed: expected an integer in [0, 2^64 - 1], got \"" + text + "\"");
  return seed;
}

void run_generate(const GenerateOptions& o) {
  const std::uint64_t seed = parse_seed(o.seed);
  if (!o.out.empty()) io::check_output_path(o.out);
  const nlohmann::json config =
      io::config_to_json(generate_cell(o.points, seed, o.spec), ga::SearchSettings{});
  emit_json(config, o.out);
}

}  // namespace

void register_generate(CLI::App& app, Outcome& outcome) {
  auto opts = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand(
      "generate", "Write a reproducible random cell config whose tasks its robots can reach");
  sub->add_option("--points", opts->points,
                  "Number of task points N (" + std::to_string(kGenerateMinPoints) + "…" +
                      std::to_string(kGenerateMaxPoints) + ")")
      ->required();
  sub->add_option("--seed", opts->seed, "Random seed; the same seed gives the same cell")
      ->required();
  sub->add_option("--layout", opts->spec.layout,
                  "facing (two PUMA 560s facing each other), side-by-side (two PUMA 560s, both "
                  "facing +x), mixed (ABB IRB 2400 and KUKA KR 6 R700), line (M PUMA 560s in a "
                  "row, tasks shared by neighbours) or ring (M PUMA 560s around a centre facing "
                  "in, tasks in front of each and in the middle)")
      ->capture_default_str();
  sub->add_option("--robots", opts->spec.robots,
                  "Number of robots M (" + std::to_string(kMinRobots) + "…" +
                      std::to_string(kMaxRobots) + "; more than 2 with line and ring only)")
      ->capture_default_str();
  sub->add_option("--eligibility", opts->spec.eligibility,
                  "Share of the tasks (0…1) made robot-specific: each allowed to one robot that "
                  "reaches it (tasks[].robots)")
      ->capture_default_str();
  sub->add_option("--obstacles", opts->spec.obstacles,
                  "Static obstacles K: a table under the tasks and K - 1 posts on it, placed so "
                  "that every task stays reachable (0: none)")
      ->capture_default_str();
  sub->add_option("--out", opts->out, "Write the config to this file instead of stdout");
  sub->callback([opts, &outcome] {
    run_generate(*opts);
    outcome = Outcome::done;
  });
}

}  // namespace cellsched::cli
