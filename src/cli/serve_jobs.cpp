#include "serve_jobs.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <spdlog/spdlog.h>

#include "cellsched/error.hpp"
#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/io/checkpoint.hpp"
#include "cellsched/io/config.hpp"
#include "cellsched/io/files.hpp"
#include "cellsched/io/result.hpp"
#include "cellsched/problem.hpp"
#include "report.hpp"
#include "solve_certify.hpp"
#include "solve_output.hpp"

namespace cellsched::cli::serve {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// 128 random bits as 32 hex digits.
std::string new_id() {
  std::random_device device;
  std::ostringstream id;
  id << std::hex;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t word = device();
    for (int shift = 28; shift >= 0; shift -= 4) id << ((word >> shift) & 0xF);
  }
  return id.str();
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

bool is_final(const std::string& status) { return status != "queued" && status != "running"; }

/// The config with the options folded into its `search` block (keys from the settings table).
json merged_config(const json& body) {
  if (!body.is_object())
    throw Refused{400, "request body: expected an object {\"config\": …, \"options\": …}"};
  for (const auto& [key, value] : body.items())
    if (key != "config" && key != "options")
      throw Refused{400, "request body: /" + key + ": unknown key (expected config, options)"};
  if (!body.contains("config") || !body["config"].is_object())
    throw Refused{400, "request body: /config: expected the cell config (an object)"};
  json config = body["config"];
  const json options = body.value("options", json::object());
  if (!options.is_object()) throw Refused{400, "request body: /options: expected an object"};
  for (const auto& [key, value] : options.items()) {
    if (!ga::find_setting(key))
      throw Refused{400, "options: /" + key + ": unknown search setting (see the settings table)"};
    if (key == "threads") continue;  // the server's --threads; never changes the result
    if (!config.contains("search")) config["search"] = json::object();
    if (config["search"].is_object()) config["search"][key] = value;
  }
  return config;
}

/// The config of a job, checked as `solve` checks it; InputError naming "config".
io::Config checked_config(const json& config) {
  io::Config c = io::parse_config(config, "config");
  if (const auto bad = ga::validate(c.search, static_cast<int>(c.cell.tasks.size())))
    throw InputError(at("config", "/search/" + bad->field), bad->message);
  return c;
}

json best_json(const Evaluation& e, int generation) {
  return {{"objective", e.objective},
          {"cycle_time_s", e.cycle_time},
          {"collisions", e.collisions},
          {"generation", generation}};
}

}  // namespace

JobManager::JobManager(const ServeOptions& options)
    : options_(options),
      store_((fs::create_directories(fs::path(options.data) / "jobs"),
              (fs::path(options.data) / "jobs.sqlite").string())) {
  std::vector<JobRecord> records = store_.all();
  // What a killed server was running goes first, then what it had queued, each in order.
  for (const bool running : {true, false}) {
    for (const JobRecord& r : records) {
      if (r.status != (running ? "running" : "queued")) continue;
      queue_.push_back(r.id);
    }
  }
  for (JobRecord& r : records) {
    auto job = std::make_shared<Job>();
    job->record = std::move(r);
    if (is_final(job->record.status)) {
      const fs::path result = fs::path(job_dir(job->record.id)) / "result.json";
      try {
        const json j = io::read_json_file(result.string());
        job->generation = j["search"].value("generations", 0);
        job->generations = j["search"].value("generation_limit", 0);
        job->best = {{"objective", j["objective"]},
                     {"cycle_time_s", j["cycle_time_s"]},
                     {"collisions", j["collisions"]},
                     {"generation", j["search"].value("best_generation", 0)}};
      } catch (const std::exception&) {  // no result (stopped while queued, failed)
      }
    }
    jobs_[job->record.id] = std::move(job);
  }
  for (int i = 0; i < std::max(1, options_.jobs); ++i) workers_.emplace_back([this] { worker(); });
}

JobManager::~JobManager() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    shutting_down_ = true;
    for (auto& [id, job] : jobs_)
      if (job->record.status == "running") job->stop.store(true);
  }
  changed_.notify_all();
  for (std::thread& t : workers_) t.join();
}

std::string JobManager::job_dir(const std::string& id) const {
  return (fs::path(options_.data) / "jobs" / id).string();
}

std::string JobManager::submit(const json& body) {
  const json config = merged_config(body);
  try {
    checked_config(config);
  } catch (const InputError& e) {
    throw Refused{400, e.what()};
  }
  JobRecord record;
  record.id = new_id();
  record.status = "queued";
  record.name = config.value("name", std::string());
  record.options = body.value("options", json::object()).dump();
  record.created_s = now_s();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (static_cast<int>(queue_.size()) >= options_.max_queued)
      throw Refused{429, "the queue is full (" + std::to_string(options_.max_queued) +
                             " jobs wait; --max-queued)"};
  }
  fs::create_directories(job_dir(record.id));
  io::write_json_atomically(job_dir(record.id) + "/config.json", config);
  auto job = std::make_shared<Job>();
  job->record = store_.insert(record);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    jobs_[record.id] = job;
    queue_.push_back(record.id);
  }
  changed_.notify_all();
  return record.id;
}

void JobManager::worker() {
  while (true) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return shutting_down_ || !queue_.empty(); });
      if (shutting_down_) return;
      job = jobs_.at(queue_.front());
      queue_.pop_front();
      job->record.status = "running";
      ++job->version;
    }
    store_.update(job->record);
    changed_.notify_all();
    try {
      run(job);
    } catch (const std::exception& e) {
      spdlog::error("job {} failed: {}", job->record.id, e.what());
      finish(job, "failed", e.what());
    }
  }
}

void JobManager::run(const std::shared_ptr<Job>& job) {
  const std::string dir = job_dir(job->record.id);
  const io::Config config = checked_config(io::read_json_file(dir + "/config.json"));
  ga::SearchSettings s = config.search;
  s.threads = options_.threads;
  const Problem problem(config.cell);
  const BatchEvaluator evaluator(problem);
  ga::Archipelago archipelago(evaluator, s);
  const std::string checkpoint = dir + "/checkpoint.json";
  const bool resumed = fs::exists(checkpoint);
  if (resumed) {
    const io::Checkpoint saved =
        io::load_checkpoint(checkpoint, config.cell, archipelago.settings());
    archipelago.restore(saved.state);
    spdlog::info("job {}: resumed from its checkpoint", job->record.id);
  }
  // Exact first where the settings ask (a fresh job only): a certified optimum needs no GA.
  const Certification certification =
      certify(problem, s, resumed ? "a resumed run" : "", std::nullopt, *spdlog::default_logger());
  if (certification.certified())
    return finish_run(job, problem, evaluator, s, certified_result(evaluator, certification),
                      certification);
  double last_checkpoint_s = 0;
  ga::RunControl control;
  control.interrupt = &job->stop;
  control.elapsed_before_s = certification.time_s;
  control.on_epoch = [&](const ga::EpochReport& e) {
    const std::lock_guard<std::mutex> lock(mutex_);
    job->generation = e.generation;
    job->generations = e.generations;
    job->elapsed_s = e.elapsed_s;
    job->eta_s = remaining_s(e, s.stopping.time_limit_s);
    job->members_per_s = e.elapsed_s > 0 ? (e.evaluations + e.cache_hits) / e.elapsed_s : 0;
    if (job->best.is_null()) job->best = best_json(*e.best, e.generation);
    ++job->version;
    changed_.notify_all();
  };
  control.on_improvement = [&](const ga::Improvement& i) {
    io::ResultInfo info;
    info.status = "running";
    info.search = running_search_json(s, i.generation, "");
    std::string text =
        io::result_to_json(problem, decode(problem, i.chromosome), i.evaluation, info).dump(2);
    const std::lock_guard<std::mutex> lock(mutex_);
    job->best_result = std::move(text);
    job->best = best_json(i.evaluation, i.generation);
    job->best_version = ++job->version;
    changed_.notify_all();
  };
  control.checkpoint_due = [&](double elapsed_s) {
    if (elapsed_s - last_checkpoint_s < options_.checkpoint_every_s) return false;
    last_checkpoint_s = elapsed_s;
    return true;
  };
  control.on_checkpoint = [&](const json& state) {
    try {
      const json doc = io::checkpoint_to_json(config.cell, archipelago.settings(), "", state);
      io::write_text_atomically(checkpoint, doc.dump() + "\n");
    } catch (const InputError& e) {
      spdlog::warn("job {}: checkpoint not saved: {}", job->record.id, e.what());
    }
  };
  const ga::SearchResult result = archipelago.run(control);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (shutting_down_ && !job->deleted) return;  // stays "running": the next start resumes it
  }
  finish_run(job, problem, evaluator, s, result, certification);
}

void JobManager::finish_run(const std::shared_ptr<Job>& job, const Problem& problem,
                            const BatchEvaluator& evaluator, const ga::SearchSettings& s,
                            const ga::SearchResult& result, const Certification& certification) {
  const std::string dir = job_dir(job->record.id);
  const Schedule schedule = decode(problem, result.best);
  io::ResultInfo info;
  info.status = std::string(ga::to_string(result.status));
  info.search = search_json(s, result, "");
  add_certification(info.search, certification);
  info.history = history_json(result);
  const json out = io::result_to_json(problem, schedule, evaluator.evaluate(schedule), info);
  io::write_json_atomically(dir + "/result.json", out);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job->generation = result.generations;
    job->best = best_json(result.best_evaluation, result.best_generation);
    job->elapsed_s = result.wall_time_s;
    job->eta_s = 0;
  }
  finish(job, info.status, "");
}

void JobManager::finish(const std::shared_ptr<Job>& job, const std::string& status,
                        const std::string& error) {
  JobRecord record;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job->record.status = status;
    job->record.error = error;
    job->record.finished_s = now_s();
    ++job->version;
    record = job->record;
  }
  store_.update(record);
  changed_.notify_all();
  spdlog::info("job {}: {}", record.id, status);
}

json JobManager::status_json(const Job& job) const {
  const std::string self = "/jobs/" + job.record.id;
  json j = {{"id", job.record.id},
            {"name", job.record.name},
            {"status", job.record.status},
            {"seq", job.record.seq},
            {"created_s", job.record.created_s},
            {"options", json::parse(job.record.options, nullptr, false)},
            {"generation", job.generation},
            {"generations", job.generations},
            {"best", job.best},
            {"members_per_s", job.members_per_s},
            {"elapsed_s", job.elapsed_s},
            {"eta_s", job.eta_s < 0 ? json(nullptr) : json(job.eta_s)},
            {"links",
             {{"self", self},
              {"result", self + "/result"},
              {"events", self + "/events"},
              {"report", self + "/report"}}}};
  if (job.record.finished_s > 0) j["finished_s"] = job.record.finished_s;
  if (!job.record.error.empty()) j["error"] = job.record.error;
  return j;
}

json JobManager::list() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<const Job*> ordered;
  for (const auto& [id, job] : jobs_) ordered.push_back(job.get());
  std::sort(ordered.begin(), ordered.end(),
            [](const Job* a, const Job* b) { return a->record.seq < b->record.seq; });
  json out = json::array();
  for (const Job* job : ordered) out.push_back(status_json(*job));
  return {{"jobs", std::move(out)}};
}

bool JobManager::exists(const std::string& id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return jobs_.count(id) > 0;
}

json JobManager::status(const std::string& id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  return it == jobs_.end() ? json(nullptr) : status_json(*it->second);
}

std::optional<std::string> JobManager::result(const std::string& id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  const Job& job = *it->second;
  if (!is_final(job.record.status))
    return job.best_result.empty() ? std::nullopt : std::optional<std::string>(job.best_result);
  std::ifstream in(job_dir(id) + "/result.json", std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::optional<std::string> JobManager::report_path(const std::string& id) const {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end() || !is_final(it->second->record.status)) return std::nullopt;
  }
  // Made on the first request, from the job's config and result (one at a time).
  static std::mutex making;
  const std::lock_guard<std::mutex> lock(making);
  const std::string dir = job_dir(id), path = dir + "/report.html";
  if (fs::exists(path)) return path;
  if (!fs::exists(dir + "/result.json")) return std::nullopt;
  try {
    write_report(dir + "/config.json", io::read_json_file(dir + "/result.json"), path);
  } catch (const std::exception& e) {
    spdlog::warn("job {}: no report: {}", id, e.what());
    return std::nullopt;
  }
  return path;
}

bool JobManager::stop(const std::string& id) {
  std::shared_ptr<Job> job;
  bool was_queued = false;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return false;
    job = it->second;
    if (is_final(job->record.status)) return true;
    job->deleted = true;
    const auto queued = std::find(queue_.begin(), queue_.end(), id);
    was_queued = queued != queue_.end();
    if (was_queued) queue_.erase(queued);
    job->stop.store(true);
    if (!was_queued)
      changed_.wait_for(lock, std::chrono::seconds(5),
                        [&] { return is_final(job->record.status); });
  }
  if (was_queued) finish(job, "interrupted", "stopped before it started");
  return true;
}

json JobManager::next_event(const std::string& id, std::uint64_t& seen, std::uint64_t& seen_best,
                            double timeout_s) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return nullptr;
  const std::shared_ptr<Job> job = it->second;
  changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                    [&] { return job->version != seen || shutting_down_; });
  std::string event = "progress";
  if (job->best_version > seen_best) {
    event = "best";
    seen_best = job->best_version;
  }
  if (is_final(job->record.status)) event = "end";
  if (shutting_down_ && !is_final(job->record.status)) return nullptr;
  seen = job->version;
  return {{"event", event}, {"data", status_json(*job)}};
}

}  // namespace cellsched::cli::serve
