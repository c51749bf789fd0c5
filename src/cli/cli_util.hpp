// Helpers shared by the CLI subcommands: JSON of poses and joints (degrees), argument checks and
// config reading that report bad input as InputError.
#pragma once

#include <iostream>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/cell.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/kinematics.hpp"

namespace CLI {
class App;
}

namespace cellsched::cli {

/// JSON that keeps keys in insertion order, so output reads in a sensible order.
using Json = nlohmann::ordered_json;

/// [x, y, z].
Json vec3_json(const Vec3& v);
/// {"xyz": [3], "rotation": [[3] ×3] (row-major), "rpy_deg": [3]}.
Json pose_json(const Pose& p);
/// Joint values converted to degrees, [6].
Json joints_deg_json(const Joints& q);
/// Corke's label ("run", …) of configuration k where the model has labels, else null.
Json config_label_json(const RobotModel& m, int k);
/// Same label as text, or "" where the model has none.
std::string config_label(const RobotModel& m, int k);

/// Joint values in degrees from an option (six finite numbers) to radians.
Joints joints_from_deg(const std::vector<double>& deg, std::string_view option);
/// Three finite numbers from an option.
Vec3 vec3_from(const std::vector<double>& v, std::string_view option);
/// A built-in model by name; InputError listing the known names otherwise.
RobotModel builtin_model_or_throw(const std::string& name, std::string_view option = "--model");

/// Adds `--tool-xyz X Y Z` and `--tool-rpy-deg R P Y` to a subcommand.
struct ToolOptions {
  std::vector<double> xyz;
  std::vector<double> rpy_deg;
  void add_to(CLI::App& sub);
  /// The model's tool replaced where either option was used (an omitted part keeps its default).
  void apply(RobotModel& m) const;
};

/// Loads and validates a cell config (io::load_cell); errors are InputError.
Cell read_cell(const std::string& path);
/// Loads and validates a config with its search settings (io::load_config).
io::Config read_config(const std::string& path);

/// Prints JSON on stdout (two-space indent, final newline, non-UTF-8 bytes as U+FFFD).
void print_json(const Json& j);
/// Same for any other nlohmann JSON type (e.g. nlohmann::json from the io layer).
template <typename BasicJson>
void print_json(const BasicJson& j) {
  std::cout << j.dump(2, ' ', false, BasicJson::error_handler_t::replace) << '\n' << std::flush;
}

/// A command's JSON output: on stdout when `out` is empty, else written atomically to `out`.
void emit_json(const nlohmann::json& j, const std::string& out);

}  // namespace cellsched::cli
