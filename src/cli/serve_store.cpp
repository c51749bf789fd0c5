#include "serve_store.hpp"

#include <sqlite3.h>

#include <stdexcept>

namespace cellsched::cli::serve {

namespace {

/// A prepared statement, finalised on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
  void bind(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  /// True while a row is there.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db_));
    return false;
  }
  std::string text(int i) const {
    const auto* p = sqlite3_column_text(stmt_, i);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  }
  double real(int i) const { return sqlite3_column_double(stmt_, i); }
  std::int64_t integer(int i) const { return sqlite3_column_int64(stmt_, i); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kColumns = "id, seq, status, name, options, error, created_s, finished_s";

JobRecord record_of(const Statement& s) {
  JobRecord r;
  r.id = s.text(0);
  r.seq = s.integer(1);
  r.status = s.text(2);
  r.name = s.text(3);
  r.options = s.text(4);
  r.error = s.text(5);
  r.created_s = s.real(6);
  r.finished_s = s.real(7);
  return r;
}

}  // namespace

JobStore::JobStore(const std::string& path) {
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error("cannot open " + path + ": " + message);
  }
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec(
      "CREATE TABLE IF NOT EXISTS jobs (id TEXT PRIMARY KEY, seq INTEGER UNIQUE NOT NULL, "
      "status TEXT NOT NULL, name TEXT, options TEXT, error TEXT, created_s REAL, "
      "finished_s REAL)");
}

JobStore::~JobStore() { sqlite3_close(db_); }

void JobStore::exec(const std::string& sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string what = message ? message : "unknown error";
    sqlite3_free(message);
    throw std::runtime_error("sqlite: " + what);
  }
}

JobRecord JobStore::insert(JobRecord record) {
  const std::lock_guard<std::mutex> lock(mutex_);
  {
    Statement next(db_, "SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs");
    next.step();
    record.seq = next.integer(0);
  }
  Statement s(db_, "INSERT INTO jobs VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  s.bind(1, record.id);
  s.bind(2, record.seq);
  s.bind(3, record.status);
  s.bind(4, record.name);
  s.bind(5, record.options);
  s.bind(6, record.error);
  s.bind(7, record.created_s);
  s.bind(8, record.finished_s);
  s.step();
  return record;
}

void JobStore::update(const JobRecord& record) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "UPDATE jobs SET status = ?2, error = ?3, finished_s = ?4 WHERE id = ?1");
  s.bind(1, record.id);
  s.bind(2, record.status);
  s.bind(3, record.error);
  s.bind(4, record.finished_s);
  s.step();
}

std::vector<JobRecord> JobStore::all() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kColumns + " FROM jobs ORDER BY seq").c_str());
  std::vector<JobRecord> out;
  while (s.step()) out.push_back(record_of(s));
  return out;
}

std::optional<JobRecord> JobStore::find(const std::string& id) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?1").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return record_of(s);
}

}  // namespace cellsched::cli::serve
