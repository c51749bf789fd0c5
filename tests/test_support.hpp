// Helpers shared by the test programs (header-only; each tests/test_*.cpp is its own executable):
// a scratch directory, whole-file reads and writes, shell quoting, a small valid cell config, and
// running the cellsched binary with its exit code, stdout and stderr captured (its path comes from
// the CELLSCHED_CLI definition every test program gets).
#pragma once

#include <gtest/gtest.h>

#include <stdlib.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace cellsched::test {

namespace fs = std::filesystem;

/// What one run of a command gave.
struct CliResult {
  int exit_code = -1;  ///< −1: killed by a signal (or it could not be started)
  std::string out;     ///< stdout
  std::string err;     ///< stderr
};

/// The bytes of a file ("" when it cannot be read).
inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Writes `text` to `p` byte for byte, replacing the file.
inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

/// `s` as one word of a POSIX shell command line (single quotes; a quote inside is closed,
/// escaped and reopened).
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

/// A fresh directory under the system's temporary directory, removed with everything in it when
/// the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "cellsched-test") {
    std::string templ = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed: " + templ);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const noexcept { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  /// Writes `text` to the file `name` here; returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    write_file(p, text);
    return p.string();
  }

 private:
  fs::path path_;
};

/// Runs `program ARGS` through the shell (ARGS is a shell fragment: quote paths with shell_quote),
/// with stdout and stderr captured in files under `scratch` that are removed afterwards.
inline CliResult run_program(const std::string& program, const std::string& args,
                             const fs::path& scratch) {
  const fs::path out = scratch / ".run-stdout", err = scratch / ".run-stderr";
  const std::string command = shell_quote(program) + " " + args + " >" + shell_quote(out.string()) +
                              " 2>" + shell_quote(err.string());
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return r;
}

/// A file of the source tree, e.g. source_path("configs/facing_pumas.json").
inline std::string source_path(const std::string& relative) {
  return (fs::path(CELLSCHED_SOURCE_DIR) / relative).string();
}

/// A shipped example cell, configs/NAME.
inline std::string config_path(const std::string& name) { return source_path("configs/" + name); }

/// A small valid cell config named `name`: two PUMA 560s 1.2 m apart facing each other and three
/// tasks between them that both reach (configs/facing_pumas.json, shortened).
inline nlohmann::json two_pumas_config(const std::string& name) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "robots": [
      {"name": "left",  "model": "puma560"},
      {"name": "right", "model": "puma560", "base": {"xyz": [1.2, 0, 0], "rpy_deg": [0, 0, 180]}}
    ],
    "tasks": [
      {"id": 1, "xyz": [0.6, 0.0, 0.4]},
      {"id": 2, "xyz": [0.5, 0.25, 0.35]},
      {"id": 3, "xyz": [0.7, -0.25, 0.35]}
    ]
  })");
  j["name"] = name;
  return j;
}

}  // namespace cellsched::test

/// Expects `text` (anything a std::string can be made of) to contain `part`.
#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "missing \"" << (part) << "\" in:\n"                \
      << (text)

namespace cellsched::test {
/// Runs `cellsched ARGS` (see run_program). CMakeLists.txt builds the binary before every test
/// program whose source calls run_cli or names CELLSCHED_CLI.
inline CliResult run_cli(const std::string& args, const fs::path& scratch) {
  return run_program(CELLSCHED_CLI, args, scratch);
}
}  // namespace cellsched::test
