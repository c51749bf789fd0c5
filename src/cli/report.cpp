// The HTML report's page: the template of src/report/ with its CSS, three.js, the page's scripts
// and the data JSON put in place of its markers; all of them embedded at build time
// (cmake/report.cmake), so the page needs no file and no network when it opens.
#include "report.hpp"

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "report_assets.hpp"

namespace cellsched::cli {

namespace {

/// An embedded file from its pieces (cmake/embed_files.cmake ends the list with an empty one).
std::string join_asset(std::span<const std::string_view> pieces) {
  std::string out;
  for (std::string_view p : pieces) out += p;
  return out;
}

/// Replaces the first `marker` at or after `from` in `page` by `text`; returns the position after
/// it, so that the next marker is looked for after the text put in (the markers come in order).
std::size_t put(std::string& page, std::size_t from, std::string_view marker,
                const std::string& text) {
  const std::size_t at = page.find(marker, from);
  if (at == std::string::npos)
    throw std::logic_error("report template lacks the marker " + std::string(marker));
  page.replace(at, marker.size(), text);
  return at + text.size();
}

/// JSON safe inside a <script> element: "</" written as "<\/" (the same string in JSON).
std::string script_safe_json(const nlohmann::json& j) {
  const std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') out += '\\';
  }
  return out;
}

/// Text safe inside an HTML element.
std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string report_html(const Problem& problem, const nlohmann::json& result,
                        const std::string& source) {
  const Schedule schedule = io::read_schedule(problem, result, source);
  const nlohmann::json data = report_data(problem, schedule, result);
  std::string page = join_asset(kReportTemplate);
  std::size_t at = put(page, 0, "@TITLE@", html_escape("cellsched report: " + problem.cell().name));
  at = put(page, at, "/*@CSS@*/", join_asset(kReportCss));
  at = put(page, at, "@DATA@", script_safe_json(data));
  at = put(page, at, "/*@THREE@*/", join_asset(kThreeJs) + "\n" + join_asset(kThreeOrbitControls));
  put(page, at, "/*@SCRIPT@*/", join_asset(kReportJs));
  return page;
}

void write_report(const Problem& problem, const nlohmann::json& result,
                  const std::string& out_path) {
  io::write_text_atomically(out_path, report_html(problem, result));
}

void write_report(const std::string& config_path, const nlohmann::json& result,
                  const std::string& out_path) {
  const Problem problem(io::load_cell(config_path));
  write_report(problem, result, out_path);
}

}  // namespace cellsched::cli
