// `cellsched serve`'s jobs (docs/model.md §10): a FIFO queue, K workers each running one `solve`
// on the shared TBB pool, live progress for status requests and event streams, and the files and
// records under --data that let a restarted server finish every job with the result of an
// uninterrupted run.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsched/evaluator.hpp"
#include "cellsched/ga/archipelago.hpp"
#include "cellsched/problem.hpp"
#include "serve_store.hpp"
#include "solve_certify.hpp"

namespace cellsched::cli::serve {

/// The settings of `cellsched serve`.
struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string data = "cellsched-data";
  int jobs = 1;                    ///< jobs running at once
  int threads = 0;                 ///< each job's arena (0 = all cores)
  std::string token_file;          ///< empty: no authentication
  int max_queued = 100;            ///< queued jobs beyond this get 429
  double checkpoint_every_s = 10;  ///< seconds between a running job's checkpoints
};

/// A job's live state, guarded by JobManager's mutex.
struct Job {
  JobRecord record;
  std::atomic<bool> stop{false};  ///< set by DELETE or shutdown; the islands poll it
  bool deleted = false;           ///< stopped by DELETE (not by shutdown)
  int generation = 0;
  int generations = 0;
  double elapsed_s = 0;
  double eta_s = -1;
  double members_per_s = 0;
  nlohmann::json best = nullptr;   ///< {objective, cycle_time_s, collisions, generation}
  std::string best_result;         ///< result JSON of the best so far (status "running")
  std::uint64_t version = 0;       ///< bumped by every progress change
  std::uint64_t best_version = 0;  ///< version of the last new best
};

/// Why a submission was refused: a message and the HTTP status (400 or 429).
struct Refused {
  int http_status;
  std::string message;
};

/// The queue, the workers and the records.
class JobManager {
 public:
  /// Opens DIR (jobs.sqlite, jobs/ID/…), queues again what a killed server left running or queued.
  explicit JobManager(const ServeOptions& options);
  /// Stops the workers; running jobs save their state and stay "running" for the next start.
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  /// A new job of {config, options}: its id; throws Refused.
  std::string submit(const nlohmann::json& body);
  /// Every job's status, in submission order.
  nlohmann::json list() const;
  /// A job's status, or null if there is no such job.
  nlohmann::json status(const std::string& id) const;
  /// The result (or best so far) as JSON text; nullopt when there is none yet.
  std::optional<std::string> result(const std::string& id) const;
  /// Path of the job's HTML report if it exists.
  std::optional<std::string> report_path(const std::string& id) const;
  /// DELETE: a queued job ends at once, a running one within a generation; false if unknown.
  bool stop(const std::string& id);
  bool exists(const std::string& id) const;
  /// Waits up to `timeout_s` for a version after `seen`; the event to send, or null at the end.
  nlohmann::json next_event(const std::string& id, std::uint64_t& seen, std::uint64_t& seen_best,
                            double timeout_s) const;

 private:
  void worker();
  void run(const std::shared_ptr<Job>& job);
  /// Writes the job's result (a GA run's, or certification first's) and marks it finished.
  void finish_run(const std::shared_ptr<Job>& job, const Problem& problem,
                  const BatchEvaluator& evaluator, const ga::SearchSettings& s,
                  const ga::SearchResult& result, const Certification& certification);
  void finish(const std::shared_ptr<Job>& job, const std::string& status, const std::string& error);
  nlohmann::json status_json(const Job& job) const;
  std::string job_dir(const std::string& id) const;

  ServeOptions options_;
  JobStore store_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;  ///< progress, queue or shutdown
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::string> queue_;
  bool shutting_down_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace cellsched::cli::serve
