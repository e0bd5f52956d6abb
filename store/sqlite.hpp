#pragma once
// Thin RAII wrappers over the SQLite C API in the SQLiteCpp style: a Database owns a connection,
// a Statement a prepared statement (values only ever bound, never spliced into SQL), a
// Transaction commits explicitly or rolls back in its destructor. Private to store/.
#include <sqlite3.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "store/errors.hpp"

namespace granular::store::sqlite {

class Database {
 public:
  enum class Mode { read_write_create, read_only };

  // Opens the connection with busy_timeout and foreign keys on; read-write connections switch
  // the file to WAL. BadFileError if the file is not a SQLite database. A read-only connection
  // that cannot create the -shm (a read-only file system) opens the file as immutable when no
  // commit can be waiting in a -wal and nobody can be writing it (see readable_as_immutable).
  Database(const std::string& path, Mode mode, std::chrono::milliseconds busy_timeout);
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // Runs fixed SQL text (schema, BEGIN/COMMIT); never text that contains values.
  void exec(const char* sql);

  sqlite3* handle() const { return handle_; }
  const std::string& path() const { return path_; }
  std::int64_t changes() const;
  std::int64_t last_insert_rowid() const;

  // Throws the error for `rc` with SQLite's message, naming the file and what was being done.
  [[noreturn]] void fail(int rc, std::string_view doing) const;

  // PRAGMA quick_check: the problems it finds (at most `limit`), empty for a sound file.
  std::vector<std::string> quick_check(int limit = 5);

 private:
  void open(const std::string& filename, int flags, Mode mode, std::chrono::milliseconds busy_timeout);
  void close() noexcept;
  sqlite3* handle_ = nullptr;
  std::string path_;
};

class Statement {
 public:
  Statement(const Database& database, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;
  ~Statement();

  // Parameters are numbered from 1, as in SQL's ?1, ?2, ...
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  // Bit-exact: a NaN (which SQLite would turn into NULL) is stored as its 8 bytes.
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, const std::string& text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, std::span<const std::byte> blob);
  Statement& bind(int index, std::nullopt_t);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, std::nullopt);
  }
  // Binds ?1, ?2, ... in order.
  template <class... Values>
  Statement& bind_all(const Values&... values) {
    int index = 0;
    (bind(++index, values), ...);
    return *this;
  }

  // True while there is a row to read; false when done.
  bool step();
  // Steps a statement that returns no rows (INSERT/UPDATE/DELETE).
  void run();
  // Ready to run again with new bindings.
  void reset();

  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  // Bit-exact inverse of bind(double); NULL reads as NaN.
  double real(int column) const;
  std::string text(int column) const;
  std::vector<std::byte> blob(int column) const;
  std::optional<std::int64_t> optional_integer(int column) const;

 private:
  const Database* database_;
  sqlite3_stmt* statement_ = nullptr;
};

// BEGIN IMMEDIATE for writes (takes the write lock up front, so two writers never deadlock on
// an upgrade), BEGIN DEFERRED for a consistent read snapshot.
class Transaction {
 public:
  enum class Kind { write, read };
  explicit Transaction(Database& database, Kind kind = Kind::write);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();  // rolls back unless committed
  void commit();

 private:
  Database& database_;
  bool open_ = true;
};

}  // namespace granular::store::sqlite
