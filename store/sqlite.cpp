#include "store/sqlite.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace granular::store::sqlite {

namespace {

bool is_bad_file(int rc) {
  const int primary = rc & 0xff;
  return primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT || primary == SQLITE_CANTOPEN;
}

// Faults of the disk or of the engine's locks: the statement was fine (UnavailableError).
bool is_fault(int rc) {
  switch (rc & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_READONLY:
    case SQLITE_NOMEM:
    case SQLITE_PROTOCOL:
    case SQLITE_NOLFS: return true;
    default: return false;
  }
}

// A URI that opens `path` as immutable: no locks, no -shm, no -wal (https://sqlite.org/uri.html).
std::string immutable_uri(const std::string& path) {
  std::string uri = "file://";
  for (const char c : std::filesystem::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", static_cast<unsigned char>(c));
      uri += escaped;
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

// A reader of a WAL database needs its -shm, which it creates if missing; in a folder it cannot
// write (a read-only file system, a read-only mount of the results) it cannot. Reading the file
// as immutable is then exact if nobody can be writing it and no commit waits in a -wal: on a
// read-only file system, with no -wal or an empty one (readers leave an empty one behind); in
// a folder only this user cannot write, with no -wal at all (a writer elsewhere would have one).
// A -wal with commits (a writer killed there before the medium was made read-only) would be
// ignored: refused instead (the caller's message says what to do).
bool readable_as_immutable(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const std::uintmax_t wal_bytes = fs::file_size(path + "-wal", error);
  const bool has_wal = !error;
  const fs::path folder = fs::absolute(path).parent_path();
  struct statvfs file_system {};
  if (::statvfs(folder.c_str(), &file_system) == 0 && (file_system.f_flag & ST_RDONLY))
    return !has_wal || wal_bytes == 0;
  return !has_wal && ::access(folder.c_str(), W_OK) != 0;
}

}  // namespace

void Database::open(const std::string& filename, int flags, Mode mode, std::chrono::milliseconds busy_timeout) {
  const int rc = sqlite3_open_v2(filename.c_str(), &handle_, flags | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    // sqlite3_open_v2 gives a handle even on failure (for the message); fail() closes it below.
    std::string message = handle_ ? sqlite3_errmsg(handle_) : sqlite3_errstr(rc);
    close();
    throw BadFileError(path_ + ": cannot open the database (" + message + ")");
  }
  sqlite3_extended_result_codes(handle_, 1);
  sqlite3_busy_timeout(handle_, static_cast<int>(busy_timeout.count()));
  // The first statement that reads the file is where "file is not a database" shows up.
  exec("PRAGMA foreign_keys = ON");
  if (mode == Mode::read_write_create) {
    Statement journal(*this, "PRAGMA journal_mode = WAL");
    if (!journal.step() || journal.text(0) != "wal")
      throw StoreError(path_ + ": cannot switch to WAL journal mode (is it on a network file "
                               "system?); readers would block the writer");
    // WAL + NORMAL survives a killed process (only a power cut may lose the last commits).
    exec("PRAGMA synchronous = NORMAL");
  } else {
    Statement probe(*this, "SELECT count(*) FROM sqlite_master");
    probe.step();
  }
}

Database::Database(const std::string& path, Mode mode, std::chrono::milliseconds busy_timeout)
    : path_(path) {
  const int flags = mode == Mode::read_only ? SQLITE_OPEN_READONLY
                                            : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  try {
    open(path, flags, mode, busy_timeout);
    return;
  } catch (const StoreError&) {
    const bool cannot_open = handle_ && (sqlite3_errcode(handle_) & 0xff) == SQLITE_CANTOPEN;
    close();
    if (mode != Mode::read_only || !cannot_open || !std::filesystem::exists(path)) throw;
    if (!readable_as_immutable(path)) {
      std::error_code error;
      if (std::filesystem::file_size(path + "-wal", error) > 0 && !error && !std::filesystem::exists(path + "-shm"))
        throw BadFileError(path + ": cannot be read here: " + path + "-wal holds commits not yet in the file, and " +
                           path + "-shm, which a reader needs for them, is missing and cannot be created (is the "
                           "folder read-only?); open the database once where its folder is writable (any granular "
                           "command does), then it reads anywhere");
      throw;
    }
  }
  try {
    open(immutable_uri(path), flags | SQLITE_OPEN_URI, mode, busy_timeout);
  } catch (...) {
    close();
    throw;
  }
}

Database::Database(Database&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)), path_(std::move(other.path_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    close();
    handle_ = std::exchange(other.handle_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

Database::~Database() { close(); }

void Database::close() noexcept {
  if (handle_) sqlite3_close_v2(handle_);
  handle_ = nullptr;
}

void Database::exec(const char* sql) {
  char* error = nullptr;
  const int rc = sqlite3_exec(handle_, sql, nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    std::string message = error ? error : sqlite3_errstr(rc);
    sqlite3_free(error);
    if (is_bad_file(rc))
      throw BadFileError(path_ + ": not a usable SQLite database (" + message + ")");
    if (is_fault(rc)) throw UnavailableError(path_ + ": " + message + " (in: " + std::string(sql).substr(0, 80) + ")");
    throw StoreError(path_ + ": " + message + " (in: " + std::string(sql).substr(0, 80) + ")");
  }
}

std::vector<std::string> Database::quick_check(int limit) {
  Statement check(*this, "PRAGMA quick_check(" + std::to_string(limit) + ")");
  std::vector<std::string> problems;
  while (check.step())
    if (const std::string line = check.text(0); line != "ok") problems.push_back(line);
  return problems;
}

std::int64_t Database::changes() const { return sqlite3_changes64(handle_); }

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(handle_); }

void Database::fail(int rc, std::string_view doing) const {
  const std::string message = std::string(sqlite3_errmsg(handle_)) + " (" + sqlite3_errstr(rc) +
                              ")";
  if (is_bad_file(rc))
    throw BadFileError(path_ + ": not a usable SQLite database: " + message);
  if (is_fault(rc)) throw UnavailableError(path_ + ": " + message + " while " + std::string(doing));
  throw StoreError(path_ + ": " + message + " while " + std::string(doing));
}

Statement::Statement(const Database& database, std::string_view sql) : database_(&database) {
  const int rc = sqlite3_prepare_v2(database.handle(), sql.data(), static_cast<int>(sql.size()),
                                    &statement_, nullptr);
  if (rc != SQLITE_OK)
    database.fail(rc, "preparing: " + std::string(sql.substr(0, 120)));
}

Statement::Statement(Statement&& other) noexcept
    : database_(other.database_), statement_(std::exchange(other.statement_, nullptr)) {}

Statement::~Statement() { sqlite3_finalize(statement_); }

Statement& Statement::bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(statement_, index, value);
  if (rc != SQLITE_OK) database_->fail(rc, "binding an integer");
  return *this;
}

Statement& Statement::bind(int index, double value) {
  if (std::isnan(value)) {
    unsigned char bytes[sizeof value];
    std::memcpy(bytes, &value, sizeof value);
    const int rc = sqlite3_bind_blob(statement_, index, bytes, sizeof bytes, SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) database_->fail(rc, "binding a NaN");
    return *this;
  }
  const int rc = sqlite3_bind_double(statement_, index, value);
  if (rc != SQLITE_OK) database_->fail(rc, "binding a number");
  return *this;
}

Statement& Statement::bind(int index, std::string_view text) {
  const int rc = sqlite3_bind_text64(statement_, index, text.data(), text.size(), SQLITE_TRANSIENT,
                                     SQLITE_UTF8);
  if (rc != SQLITE_OK) database_->fail(rc, "binding a text");
  return *this;
}

Statement& Statement::bind(int index, std::span<const std::byte> blob) {
  // A zero-length blob, not NULL, for an empty span.
  const int rc = blob.empty()
                     ? sqlite3_bind_zeroblob(statement_, index, 0)
                     : sqlite3_bind_blob64(statement_, index, blob.data(), blob.size(),
                                           SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) database_->fail(rc, "binding a blob");
  return *this;
}

Statement& Statement::bind(int index, std::nullopt_t) {
  const int rc = sqlite3_bind_null(statement_, index);
  if (rc != SQLITE_OK) database_->fail(rc, "binding NULL");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(statement_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const char* sql = sqlite3_sql(statement_);
  database_->fail(rc, "running: " + std::string(sql ? sql : "").substr(0, 120));
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(statement_);
  sqlite3_clear_bindings(statement_);
}

bool Statement::is_null(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}

std::int64_t Statement::integer(int column) const {
  return sqlite3_column_int64(statement_, column);
}

double Statement::real(int column) const {
  switch (sqlite3_column_type(statement_, column)) {
    case SQLITE_NULL:
      return std::nan("");
    case SQLITE_BLOB: {
      double value = std::nan("");
      if (sqlite3_column_bytes(statement_, column) == sizeof value)
        std::memcpy(&value, sqlite3_column_blob(statement_, column), sizeof value);
      return value;
    }
    default:
      return sqlite3_column_double(statement_, column);
  }
}

std::string Statement::text(int column) const {
  const auto* text = sqlite3_column_text(statement_, column);
  const int bytes = sqlite3_column_bytes(statement_, column);
  return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes))
              : std::string();
}

std::vector<std::byte> Statement::blob(int column) const {
  const auto* data = static_cast<const std::byte*>(sqlite3_column_blob(statement_, column));
  const int bytes = sqlite3_column_bytes(statement_, column);
  return data ? std::vector<std::byte>(data, data + bytes) : std::vector<std::byte>();
}

std::optional<std::int64_t> Statement::optional_integer(int column) const {
  if (is_null(column)) return std::nullopt;
  return integer(column);
}

Transaction::Transaction(Database& database, Kind kind) : database_(database) {
  database_.exec(kind == Kind::write ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED");
}

Transaction::~Transaction() {
  if (open_) sqlite3_exec(database_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  database_.exec("COMMIT");
  open_ = false;
}

}  // namespace granular::store::sqlite
