// `cellsched serve`'s job records: one SQLite table under --data (docs/model.md §10). The records
// hold what a restart needs (order, status, options); configs, checkpoints and results are files
// in the job's own directory.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace cellsched::cli::serve {

/// One job's record.
struct JobRecord {
  std::string id;         ///< 32 hex digits (128 random bits)
  std::int64_t seq = 0;   ///< submission order (the FIFO queue's)
  std::string status;     ///< queued, running, or a result status; failed
  std::string name;       ///< the config's name
  std::string options;    ///< the options given, as JSON text
  std::string error;      ///< why a failed job failed
  double created_s = 0;   ///< seconds since the epoch
  double finished_s = 0;  ///< 0 until it ends
};

/// The jobs table of DIR/jobs.sqlite; every call is serialised and durable when it returns.
class JobStore {
 public:
  explicit JobStore(const std::string& path);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  /// Adds a new record (its seq is the next one); returns it.
  JobRecord insert(JobRecord record);
  /// Updates status, error and finished_s of a record.
  void update(const JobRecord& record);
  /// All records in submission order.
  std::vector<JobRecord> all() const;
  std::optional<JobRecord> find(const std::string& id) const;

 private:
  void exec(const std::string& sql) const;
  sqlite3* db_ = nullptr;
  mutable std::mutex mutex_;
};

}  // namespace cellsched::cli::serve
