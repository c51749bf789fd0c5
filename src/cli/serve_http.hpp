// `cellsched serve`: the HTTP server over JobManager (docs/model.md §10) and its dashboard page.
#pragma once

#include <atomic>
#include <string_view>

#include "serve_jobs.hpp"

namespace cellsched::cli::serve {

/// Serves until `stop` turns true; InputError where --listen or --token-file cannot be used.
int run_server(const ServeOptions& options, const std::atomic<bool>& stop);

/// The dashboard at `/`: one self-contained page (no external assets).
std::string_view dashboard_html() noexcept;

}  // namespace cellsched::cli::serve
