// The dashboard of `cellsched serve` (docs/model.md §10): the jobs with their live progress, a form
// to submit a config file, stop buttons, links to results and reports. One page, no external
// assets; it polls GET /jobs once a second and sends the token the user gives it.
#include "serve_http.hpp"

namespace cellsched::cli::serve {

namespace {

constexpr std::string_view kPage = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>cellsched serve</title>
<style>
body{font:14px system-ui,sans-serif;margin:1.5em;color:#222}
table{border-collapse:collapse;width:100%;margin-top:1em}
th,td{border-bottom:1px solid #ddd;padding:4px 8px;text-align:left}
th{background:#f4f4f4} td.num{text-align:right;font-variant-numeric:tabular-nums}
form,#auth{margin:.5em 0;padding:.6em;border:1px solid #ddd;border-radius:4px}
#message{color:#a00;margin:.5em 0} .running{color:#06c} .queued{color:#888}
</style></head><body>
<h1>cellsched serve</h1>
<div id="auth">Token (only where the server was started with --token-file):
 <input id="token" type="password" size="30"> <button id="save-token">Use</button></div>
<form id="submit">Config file: <input id="config" type="file" accept=".json,application/json">
 Options (JSON, keys of the settings table): <input id="options" size="40" value="{}">
 <button type="submit">Submit</button></form>
<div id="message"></div>
<table><thead><tr><th>job</th><th>name</th><th>status</th><th>generation</th><th>best E</th>
<th>T (s)</th><th>collisions</th><th>members/s</th><th>elapsed</th><th>eta</th><th></th></tr></thead>
<tbody id="jobs"></tbody></table>
<script>
"use strict";
const $ = (id) => document.getElementById(id);
$("token").value = sessionStorage.getItem("cellsched-token") || "";
$("save-token").onclick = () => { sessionStorage.setItem("cellsched-token", $("token").value); refresh(); };
function headers() {
  const t = $("token").value;
  return t ? {"Authorization": "Bearer " + t} : {};
}
function show(text) { $("message").textContent = text; }
function fmt(v, digits) { return v === null || v === undefined ? "" : Number(v).toFixed(digits); }
function cell(row, text, cls) {
  const td = row.insertCell(); td.textContent = text; if (cls) td.className = cls; return td;
}
function link(td, href, text) {
  const a = document.createElement("a"); a.href = href; a.textContent = text;
  td.appendChild(a); td.appendChild(document.createTextNode(" "));
}
async function stop(id) {
  const r = await fetch("/jobs/" + id, {method: "DELETE", headers: headers()});
  if (!r.ok) show((await r.json()).error); refresh();
}
function render(jobs) {
  const body = $("jobs"); body.textContent = "";
  for (const j of jobs) {
    const row = body.insertRow(); row.dataset.id = j.id; row.className = "job";
    cell(row, j.id.slice(0, 8)); cell(row, j.name);
    cell(row, j.status, j.status).dataset.field = "status";
    cell(row, j.generation + " / " + j.generations, "num").dataset.field = "generation";
    const b = j.best || {};
    cell(row, fmt(b.objective, 4), "num"); cell(row, fmt(b.cycle_time_s, 3), "num");
    cell(row, b.collisions === undefined ? "" : b.collisions, "num");
    cell(row, fmt(j.members_per_s, 0), "num"); cell(row, fmt(j.elapsed_s, 1), "num");
    cell(row, fmt(j.eta_s, 1), "num");
    const actions = row.insertCell();
    link(actions, j.links.result, "result");
    if (j.status !== "queued" && j.status !== "running") link(actions, j.links.report, "report");
    if (j.status === "queued" || j.status === "running") {
      const button = document.createElement("button"); button.textContent = "stop";
      button.className = "stop"; button.onclick = () => stop(j.id); actions.appendChild(button);
    }
  }
}
async function refresh() {
  try {
    const r = await fetch("/jobs", {headers: headers()});
    const body = await r.json();
    if (!r.ok) { show(body.error); return; }
    render(body.jobs);
  } catch (e) { show("cannot reach the server: " + e); }
}
$("submit").onsubmit = async (event) => {
  event.preventDefault();
  const file = $("config").files[0];
  if (!file) { show("choose a config file"); return; }
  let config, options;
  try { config = JSON.parse(await file.text()); } catch (e) { show(file.name + ": " + e); return; }
  try { options = JSON.parse($("options").value || "{}"); } catch (e) { show("options: " + e); return; }
  const r = await fetch("/jobs", {method: "POST", headers: {...headers(), "Content-Type": "application/json"},
                                  body: JSON.stringify({config, options})});
  const body = await r.json();
  show(r.ok ? "submitted " + body.id : body.error);
  refresh();
};
refresh();
setInterval(refresh, 1000);
</script></body></html>
)html";

}  // namespace

std::string_view dashboard_html() noexcept { return kPage; }

}  // namespace cellsched::cli::serve
