#include "jobs/job_store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace annulus::jobs {

namespace {

constexpr int kSchemaVersion = 1;

// A prepared statement bound to the store's connection (RAII).
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw StoreError(std::string("job store: cannot prepare statement: ") + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  // SQLITE_ROW -> true, SQLITE_DONE -> false, anything else throws.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(std::string("job store: ") + sqlite3_errmsg(db_) +
                     (rc == SQLITE_BUSY ? " (database locked by another process)" : ""));
  }
  std::string text(int c) const {
    const unsigned char* t = sqlite3_column_text(s_, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  double real(int c) const { return sqlite3_column_double(s_, c); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

const char* kColumns =
    "id, request_id, state, spec, result, partial, error, progress, eta, attempts, "
    "cancel_requested, created_ms, updated_ms, started_ms, finished_ms, rowid";

JobRecord readRecord(const Stmt& s) {
  JobRecord r;
  r.id = s.text(0);
  r.requestId = s.text(1);
  r.state = parseJobState(s.text(2)).value_or(JobState::Failed);
  r.specJson = s.text(3);
  r.resultJson = s.text(4);
  r.partialJson = s.text(5);
  r.error = s.text(6);
  r.progress = s.real(7);
  r.eta_s = s.real(8);
  r.attempts = static_cast<int>(s.i64(9));
  r.cancelRequested = s.i64(10) != 0;
  r.createdAt_ms = s.i64(11);
  r.updatedAt_ms = s.i64(12);
  r.startedAt_ms = s.i64(13);
  r.finishedAt_ms = s.i64(14);
  return r;
}

std::string newId(std::int64_t seq) {
  // Unique across restarts and store re-creations: time, sequence and process mixed (FNV-1a).
  const auto now = std::chrono::system_clock::now().time_since_epoch().count();
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint64_t v : {static_cast<std::uint64_t>(now), static_cast<std::uint64_t>(seq),
                          static_cast<std::uint64_t>(::getpid())}) {
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xff;
      h *= 1099511628211ull;
    }
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%012llx", static_cast<unsigned long long>(h & 0xffffffffffffull));
  return buf;
}

}  // namespace

const char* toString(JobState s) {
  switch (s) {
    case JobState::Queued:
      return "QUEUED";
    case JobState::Running:
      return "RUNNING";
    case JobState::Succeeded:
      return "SUCCEEDED";
    case JobState::Failed:
      return "FAILED";
    case JobState::Cancelled:
      return "CANCELLED";
  }
  return "?";
}

std::optional<JobState> parseJobState(const std::string& s) {
  for (JobState st : {JobState::Queued, JobState::Running, JobState::Succeeded, JobState::Failed,
                      JobState::Cancelled})
    if (s == toString(st)) return st;
  return std::nullopt;
}

bool isTerminal(JobState s) {
  return s == JobState::Succeeded || s == JobState::Failed || s == JobState::Cancelled;
}

std::int64_t nowMillis() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

JobStore::JobStore(const std::string& path, int busyTimeout_ms) : path_(path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  // One server per data directory: a second one would run the same jobs twice.
  const std::string lockPath = path + ".lock";
  lockFd_ = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lockFd_ < 0)
    throw StoreError("job store " + path + ": cannot create lock file " + lockPath +
                     " (is the data directory writable?)");
  if (::flock(lockFd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lockFd_);
    lockFd_ = -1;
    throw StoreError("job store " + path +
                     ": locked by another process (is another annulus server using this data "
                     "directory?)");
  }
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError("job store " + path + ": cannot open: " + msg);
  }
  sqlite3_busy_timeout(db_, busyTimeout_ms);
  try {
    {
      Stmt check(db_, "PRAGMA quick_check");
      if (!check.step() || check.text(0) != "ok")
        throw StoreError("integrity check failed: " + check.text(0));
    }
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=NORMAL");
    exec("CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT)");
    exec(
        "CREATE TABLE IF NOT EXISTS jobs(id TEXT UNIQUE NOT NULL, request_id TEXT NOT NULL, "
        "state TEXT NOT NULL, spec TEXT NOT NULL, result TEXT NOT NULL DEFAULT '', "
        "partial TEXT NOT NULL DEFAULT '', error TEXT NOT NULL DEFAULT '', progress REAL NOT NULL "
        "DEFAULT 0, eta REAL NOT NULL DEFAULT -1, attempts INTEGER NOT NULL DEFAULT 0, "
        "cancel_requested INTEGER NOT NULL DEFAULT 0, created_ms INTEGER NOT NULL, updated_ms "
        "INTEGER NOT NULL, started_ms INTEGER NOT NULL DEFAULT 0, finished_ms INTEGER NOT NULL "
        "DEFAULT 0)");
    exec(
        "CREATE UNIQUE INDEX IF NOT EXISTS jobs_request ON jobs(request_id) WHERE request_id != "
        "''");
    exec("CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state)");
    exec(
        "CREATE TABLE IF NOT EXISTS history(seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT "
        "NULL, state TEXT NOT NULL, at_ms INTEGER NOT NULL, message TEXT NOT NULL)");
    Stmt v(db_, "SELECT value FROM meta WHERE key='schema_version'");
    if (v.step()) {
      if (v.text(0) != std::to_string(kSchemaVersion))
        throw StoreError("schema version " + v.text(0) + " is not the supported " +
                         std::to_string(kSchemaVersion));
    } else {
      Stmt ins(db_, "INSERT INTO meta(key, value) VALUES('schema_version', ?)");
      ins.bind(1, std::to_string(kSchemaVersion)).step();
    }
  } catch (const StoreError& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    ::close(lockFd_);
    lockFd_ = -1;
    std::string what = e.what();
    if (what.rfind("job store: ", 0) == 0) what = what.substr(11);
    throw StoreError("job store " + path + ": " + what +
                     (what.find("not a database") != std::string::npos ||
                              what.find("malformed") != std::string::npos ||
                              what.find("integrity") != std::string::npos
                          ? " (the file is corrupt: move it aside to start with an empty store)"
                          : ""));
  }
}

JobStore::~JobStore() {
  if (db_) sqlite3_close(db_);
  if (lockFd_ >= 0) ::close(lockFd_);
}

void JobStore::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StoreError("job store: " + msg);
  }
}

void JobStore::addHistory(const std::string& id, JobState s, const std::string& message) {
  Stmt h(db_, "INSERT INTO history(id, state, at_ms, message) VALUES(?, ?, ?, ?)");
  h.bind(1, id).bind(2, std::string(toString(s))).bind(3, nowMillis()).bind(4, message).step();
}

JobRecord JobStore::create(const std::string& specJson, const std::string& requestId,
                           bool* created) {
  std::lock_guard lock(mu_);
  if (!requestId.empty()) {
    Stmt q(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE request_id = ?").c_str());
    if (q.bind(1, requestId).step()) {
      if (created) *created = false;
      return readRecord(q);
    }
  }
  exec("BEGIN IMMEDIATE");
  try {
    std::int64_t seq = 0;
    {
      Stmt m(db_, "SELECT COALESCE(MAX(rowid), 0) + 1 FROM jobs");
      m.step();
      seq = m.i64(0);
    }
    const std::string id = newId(seq);
    const std::int64_t now = nowMillis();
    Stmt ins(db_,
             "INSERT INTO jobs(id, request_id, state, spec, created_ms, updated_ms) VALUES(?, ?, "
             "?, ?, ?, ?)");
    ins.bind(1, id)
        .bind(2, requestId)
        .bind(3, std::string(toString(JobState::Queued)))
        .bind(4, specJson)
        .bind(5, now)
        .bind(6, now)
        .step();
    addHistory(id, JobState::Queued, "submitted");
    exec("COMMIT");
    if (created) *created = true;
    Stmt q(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?").c_str());
    q.bind(1, id).step();
    return readRecord(q);
  } catch (...) {
    exec("ROLLBACK");
    throw;
  }
}

std::optional<JobRecord> JobStore::get(const std::string& id) const {
  std::lock_guard lock(mu_);
  Stmt q(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?").c_str());
  if (!q.bind(1, id).step()) return std::nullopt;
  return readRecord(q);
}

std::optional<JobRecord> JobStore::findByRequestId(const std::string& requestId) const {
  if (requestId.empty()) return std::nullopt;
  std::lock_guard lock(mu_);
  Stmt q(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE request_id = ?").c_str());
  if (!q.bind(1, requestId).step()) return std::nullopt;
  return readRecord(q);
}

std::vector<JobRecord> JobStore::list(std::optional<JobState> filter, int pageSize,
                                      const std::string& pageToken, std::string* nextToken) const {
  std::lock_guard lock(mu_);
  std::int64_t before = INT64_MAX;
  if (!pageToken.empty()) {
    try {
      before = std::stoll(pageToken);
    } catch (...) {
      throw std::invalid_argument("page_token '" + pageToken +
                                  "' is not a token this server issued");
    }
  }
  pageSize = std::clamp(pageSize <= 0 ? 50 : pageSize, 1, 1000);
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE rowid < ?";
  if (filter) sql += " AND state = ?";
  sql += " ORDER BY rowid DESC LIMIT ?";
  Stmt q(db_, sql.c_str());
  int i = 1;
  q.bind(i++, before);
  if (filter) q.bind(i++, std::string(toString(*filter)));
  q.bind(i++, static_cast<std::int64_t>(pageSize + 1));
  std::vector<JobRecord> out;
  std::int64_t lastRow = 0;
  bool more = false;
  while (q.step()) {
    if (static_cast<int>(out.size()) == pageSize) {
      more = true;
      break;
    }
    out.push_back(readRecord(q));
    lastRow = q.i64(15);
  }
  if (nextToken) *nextToken = more ? std::to_string(lastRow) : "";
  return out;
}

std::vector<StateChange> JobStore::history(const std::string& id) const {
  std::lock_guard lock(mu_);
  Stmt q(db_, "SELECT state, at_ms, message FROM history WHERE id = ? ORDER BY seq");
  q.bind(1, id);
  std::vector<StateChange> out;
  while (q.step())
    out.push_back({parseJobState(q.text(0)).value_or(JobState::Failed), q.i64(1), q.text(2)});
  return out;
}

int JobStore::count(JobState state) const {
  std::lock_guard lock(mu_);
  Stmt q(db_, "SELECT COUNT(*) FROM jobs WHERE state = ?");
  q.bind(1, std::string(toString(state))).step();
  return static_cast<int>(q.i64(0));
}

bool JobStore::markRunning(const std::string& id) {
  std::lock_guard lock(mu_);
  const std::int64_t now = nowMillis();
  Stmt u(db_,
         "UPDATE jobs SET state='RUNNING', attempts=attempts+1, started_ms=?, updated_ms=?, "
         "progress=0, eta=-1 WHERE id=? AND state='QUEUED'");
  u.bind(1, now).bind(2, now).bind(3, id).step();
  if (sqlite3_changes(db_) == 0) return false;
  Stmt a(db_, "SELECT attempts FROM jobs WHERE id=?");
  a.bind(1, id).step();
  addHistory(id, JobState::Running, "attempt " + std::to_string(a.i64(0)));
  return true;
}

void JobStore::updateProgress(const std::string& id, double progress, double eta_s,
                              const std::string& partialJson) {
  std::lock_guard lock(mu_);
  Stmt u(
      db_,
      "UPDATE jobs SET progress=?, eta=?, partial=?, updated_ms=? WHERE id=? AND state='RUNNING'");
  u.bind(1, progress).bind(2, eta_s).bind(3, partialJson).bind(4, nowMillis()).bind(5, id).step();
}

bool JobStore::finish(const std::string& id, JobState terminal, const std::string& resultJson,
                      const std::string& error) {
  std::lock_guard lock(mu_);
  const std::int64_t now = nowMillis();
  Stmt u(db_,
         "UPDATE jobs SET state=?, result=?, error=?, finished_ms=?, updated_ms=?, "
         "progress=CASE WHEN ?='SUCCEEDED' THEN 1 ELSE progress END, eta=0 "
         "WHERE id=? AND state='RUNNING'");
  const std::string st = toString(terminal);
  u.bind(1, st)
      .bind(2, resultJson)
      .bind(3, error)
      .bind(4, now)
      .bind(5, now)
      .bind(6, st)
      .bind(7, id)
      .step();
  if (sqlite3_changes(db_) == 0) return false;
  addHistory(id, terminal, error.empty() ? "finished" : error);
  return true;
}

bool JobStore::requestCancel(const std::string& id, bool* immediate) {
  std::lock_guard lock(mu_);
  const std::int64_t now = nowMillis();
  {
    Stmt u(db_,
           "UPDATE jobs SET state='CANCELLED', cancel_requested=1, finished_ms=?, updated_ms=? "
           "WHERE id=? AND state='QUEUED'");
    u.bind(1, now).bind(2, now).bind(3, id).step();
    if (sqlite3_changes(db_) > 0) {
      addHistory(id, JobState::Cancelled, "cancelled while queued");
      if (immediate) *immediate = true;
      return true;
    }
  }
  Stmt u(db_, "UPDATE jobs SET cancel_requested=1, updated_ms=? WHERE id=? AND state='RUNNING'");
  u.bind(1, now).bind(2, id).step();
  if (immediate) *immediate = false;
  return sqlite3_changes(db_) > 0;
}

std::vector<std::string> JobStore::recover() {
  std::vector<std::string> running;
  {
    std::lock_guard lock(mu_);
    Stmt q(db_, "SELECT id, cancel_requested FROM jobs WHERE state='RUNNING' ORDER BY rowid");
    std::vector<std::pair<std::string, bool>> rows;
    while (q.step()) rows.push_back({q.text(0), q.i64(1) != 0});
    for (const auto& [id, cancel] : rows) {
      const std::int64_t now = nowMillis();
      if (cancel) {
        Stmt u(db_, "UPDATE jobs SET state='CANCELLED', finished_ms=?, updated_ms=? WHERE id=?");
        u.bind(1, now).bind(2, now).bind(3, id).step();
        addHistory(id, JobState::Cancelled, "cancel requested before restart");
      } else {
        Stmt u(db_, "UPDATE jobs SET state='QUEUED', progress=0, eta=-1, updated_ms=? WHERE id=?");
        u.bind(1, now).bind(2, id).step();
        addHistory(id, JobState::Queued, "re-queued after restart (was running)");
      }
    }
  }
  return queuedIds();
}

std::vector<std::string> JobStore::queuedIds() const {
  std::lock_guard lock(mu_);
  Stmt q(db_, "SELECT id FROM jobs WHERE state='QUEUED' ORDER BY rowid");
  std::vector<std::string> out;
  while (q.step()) out.push_back(q.text(0));
  return out;
}

}  // namespace annulus::jobs
