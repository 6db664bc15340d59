#include "studies/store/results_store.hpp"

#include <sqlite3.h>

#include <stdexcept>
#include <utility>

namespace lotus::studies {

namespace {
/// A prepared statement, finalised on every path.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql, const std::string& path) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error("results store " + path + ": " + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  sqlite3_stmt* get() const { return s_; }

 private:
  sqlite3_stmt* s_ = nullptr;
};

std::string column_text(sqlite3_stmt* s, int i) {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_blob(s, i));
  const int n = sqlite3_column_bytes(s, i);
  return p ? std::string(p, static_cast<std::size_t>(n)) : std::string();
}
}  // namespace

ResultsStore::ResultsStore(const std::string& path, bool read_only) : path_(path) {
  const int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error("results store " + path + ": cannot open (" + msg + ")");
  }
  // A concurrent reader (a test, `lotus merge` on a running shard) waits instead of failing.
  sqlite3_busy_timeout(db_, 10000);
  try {
    if (!read_only) {
      // WAL is a property of the file: set once by the run that creates the store.
      bool wal = false;
      {
        Stmt mode(db_, "PRAGMA journal_mode", path_);
        wal = sqlite3_step(mode.get()) == SQLITE_ROW &&
              std::string(reinterpret_cast<const char*>(sqlite3_column_text(mode.get(), 0))) == "wal";
      }
      if (!wal) exec("PRAGMA journal_mode=WAL");
      exec("PRAGMA synchronous=NORMAL");
      exec("CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL)");
      exec(
          "CREATE TABLE IF NOT EXISTS cases (key TEXT PRIMARY KEY, case_index INTEGER NOT NULL, payload BLOB NOT "
          "NULL)");
    }
    // Fails with "no such table" on a file that is not a lotus store.
    Stmt check(db_, "SELECT count(*) FROM cases", path_);
    sqlite3_step(check.get());
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

ResultsStore::~ResultsStore() {
  if (db_) sqlite3_close(db_);
}

ResultsStore::ResultsStore(ResultsStore&& o) noexcept : path_(std::move(o.path_)), db_(std::exchange(o.db_, nullptr)) {}
ResultsStore& ResultsStore::operator=(ResultsStore&& o) noexcept {
  if (this != &o) {
    if (db_) sqlite3_close(db_);
    path_ = std::move(o.path_);
    db_ = std::exchange(o.db_, nullptr);
  }
  return *this;
}

void ResultsStore::exec(const char* sql) const {
  // SQLITE_BUSY despite the busy timeout: some lock paths do not call the busy handler (a
  // journal-mode change, a read lock that cannot be upgraded while another process writes;
  // found by the test that polls a running store). Retried for up to 30 s, then an error.
  for (int attempt = 0;; ++attempt) {
    char* msg = nullptr;
    const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &msg);
    if (rc == SQLITE_OK) return;
    const std::string m = msg ? msg : sqlite3_errmsg(db_);
    sqlite3_free(msg);
    if ((rc & 0xff) == SQLITE_BUSY && attempt < 3000) {
      sqlite3_sleep(10);  // (a busy COMMIT keeps its transaction: retried as it is)
      continue;
    }
    throw std::runtime_error("results store " + path_ + ": " + m);
  }
}

std::map<std::string, std::string> ResultsStore::meta() const {
  std::map<std::string, std::string> m;
  Stmt s(db_, "SELECT name, value FROM meta", path_);
  while (sqlite3_step(s.get()) == SQLITE_ROW) m[column_text(s.get(), 0)] = column_text(s.get(), 1);
  return m;
}

void ResultsStore::set_meta(const std::map<std::string, std::string>& m) {
  exec("BEGIN IMMEDIATE");
  try {
    exec("DELETE FROM meta");
    Stmt s(db_, "INSERT INTO meta (name, value) VALUES (?1, ?2)", path_);
    for (const auto& [k, v] : m) {
      sqlite3_bind_text(s.get(), 1, k.data(), static_cast<int>(k.size()), SQLITE_TRANSIENT);
      sqlite3_bind_text(s.get(), 2, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
      if (sqlite3_step(s.get()) != SQLITE_DONE)
        throw std::runtime_error("results store " + path_ + ": " + sqlite3_errmsg(db_));
      sqlite3_reset(s.get());
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultsStore::put(const std::vector<StoredCase>& cases) {
  if (cases.empty()) return;
  exec("BEGIN IMMEDIATE");
  try {
    Stmt s(db_, "INSERT INTO cases (key, case_index, payload) VALUES (?1, ?2, ?3)", path_);
    for (const StoredCase& c : cases) {
      sqlite3_bind_text(s.get(), 1, c.key.data(), static_cast<int>(c.key.size()), SQLITE_TRANSIENT);
      sqlite3_bind_int64(s.get(), 2, static_cast<sqlite3_int64>(c.index));
      sqlite3_bind_blob(s.get(), 3, c.payload.data(), static_cast<int>(c.payload.size()), SQLITE_TRANSIENT);
      if (sqlite3_step(s.get()) != SQLITE_DONE)
        throw std::runtime_error("results store " + path_ + ": case " + std::to_string(c.index) + ": " +
                                 sqlite3_errmsg(db_));
      sqlite3_reset(s.get());
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<StoredCase> ResultsStore::all() const {
  std::vector<StoredCase> out;
  Stmt s(db_, "SELECT key, case_index, payload FROM cases ORDER BY case_index", path_);
  int rc = 0;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW)
    out.push_back(
        {column_text(s.get(), 0), static_cast<std::size_t>(sqlite3_column_int64(s.get(), 1)), column_text(s.get(), 2)});
  if (rc != SQLITE_DONE) throw std::runtime_error("results store " + path_ + ": " + sqlite3_errmsg(db_));
  return out;
}

ResultsStore::Cursor::Cursor(const ResultsStore& store, Order order, bool with_payload)
    : store_(&store), with_payload_(with_payload) {
  const std::string sql = std::string("SELECT key, case_index") + (with_payload ? ", payload" : "") +
                          " FROM cases ORDER BY " + (order == Order::index ? "case_index" : "key");
  if (sqlite3_prepare_v2(store.db_, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
    const std::string msg = sqlite3_errmsg(store.db_);
    sqlite3_finalize(stmt_);
    throw std::runtime_error("results store " + store.path_ + ": " + msg);
  }
}

ResultsStore::Cursor::Cursor(Cursor&& o) noexcept
    : store_(o.store_), stmt_(std::exchange(o.stmt_, nullptr)), with_payload_(o.with_payload_) {}

ResultsStore::Cursor::~Cursor() { sqlite3_finalize(stmt_); }

bool ResultsStore::Cursor::next(StoredCase& c) {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_DONE) return false;
  if (rc != SQLITE_ROW) throw std::runtime_error("results store " + store_->path_ + ": " + sqlite3_errmsg(store_->db_));
  c.key = column_text(stmt_, 0);
  c.index = static_cast<std::size_t>(sqlite3_column_int64(stmt_, 1));
  if (with_payload_)
    c.payload = column_text(stmt_, 2);
  else
    c.payload.clear();
  return true;
}

ResultsStore::Cursor ResultsStore::cursor(Order order, bool with_payload) const {
  return Cursor(*this, order, with_payload);
}

std::size_t ResultsStore::count() const {
  Stmt s(db_, "SELECT count(*) FROM cases", path_);
  if (sqlite3_step(s.get()) != SQLITE_ROW)
    throw std::runtime_error("results store " + path_ + ": " + sqlite3_errmsg(db_));
  return static_cast<std::size_t>(sqlite3_column_int64(s.get(), 0));
}

void ResultsStore::checkpoint() { exec("PRAGMA wal_checkpoint(TRUNCATE)"); }

}  // namespace lotus::studies
