#pragma once
// The results store of a study (studies/store/README.md): one SQLite database in WAL mode per
// output folder (or per shard), one row per finished case (its content key, its index in the
// study and the serialised result), committed in one transaction as each case (sweep) or block
// of cases (batch) finishes. A process killed at any instant (kill -9 included) leaves every
// committed row readable: SQLite's write-ahead log makes a commit atomic and the next opener
// rolls the log forward or back (https://www.sqlite.org/wal.html, "atomic commit").
// synchronous = NORMAL: a commit is durable against the process dying (the WAL frames are in
// the OS's page cache); a power cut can lose the last commits but never corrupts the database.
//
// The `meta` table holds the study's description (command, input hash, version, data hashes,
// case count, shard): what --resume compares before it trusts the rows.
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace lotus::studies {

struct StoredCase {
  std::string key;        ///< the case's content key (studies/store/case_key.hpp)
  std::size_t index = 0;  ///< its index in the study
  std::string payload;    ///< the serialised result (the command's own format)
};

class ResultsStore {
 public:
  /// Opens (creating when absent) the store at `path`. Throws std::runtime_error naming the
  /// file and SQLite's message when it cannot be opened or is not a lotus store.
  explicit ResultsStore(const std::string& path, bool read_only = false);
  ~ResultsStore();
  ResultsStore(const ResultsStore&) = delete;
  ResultsStore& operator=(const ResultsStore&) = delete;
  ResultsStore(ResultsStore&&) noexcept;
  ResultsStore& operator=(ResultsStore&&) noexcept;

  const std::string& path() const { return path_; }

  /// The study description (empty when the store is new).
  std::map<std::string, std::string> meta() const;
  /// Replaces the study description (one transaction).
  void set_meta(const std::map<std::string, std::string>& m);

  /// Appends finished cases in one transaction (all or none). A key already stored is an error
  /// (std::runtime_error): a case is computed once.
  void put(const std::vector<StoredCase>& cases);

  /// Every stored case, by index.
  std::vector<StoredCase> all() const;

  /// The order of a Cursor: by case index (SQLite sorts with its own bounded sorter, spilling to
  /// temporary files), or by key (the primary key's index: no sort).
  enum class Order { index, key };
  /// The stored cases one at a time, in bounded memory whatever their count (lotus merge).
  /// Without payloads it reads keys and indices only. The store must outlive the cursor.
  class Cursor {
   public:
    ~Cursor();
    Cursor(Cursor&&) noexcept;
    Cursor& operator=(Cursor&&) = delete;
    Cursor(const Cursor&) = delete;
    Cursor& operator=(const Cursor&) = delete;
    /// The next case into `c`; false after the last. Throws std::runtime_error on a read error.
    bool next(StoredCase& c);

   private:
    friend class ResultsStore;
    Cursor(const ResultsStore& store, Order order, bool with_payload);
    const ResultsStore* store_;
    sqlite3_stmt* stmt_ = nullptr;
    bool with_payload_;
  };
  Cursor cursor(Order order, bool with_payload) const;
  std::size_t count() const;

  /// Folds the write-ahead log into the database file and truncates it (at the end of a run),
  /// so that a finished store is one file.
  void checkpoint();

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  void exec(const char* sql) const;
};

}  // namespace lotus::studies
