#include "store/sqlite.hpp"

#include <cmath>
#include <cstring>
#include <utility>

namespace granular::store::sqlite {

namespace {

bool is_bad_file(int rc) {
  const int primary = rc & 0xff;
  return primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT || primary == SQLITE_CANTOPEN;
}

}  // namespace

Database::Database(const std::string& path, Mode mode, std::chrono::milliseconds busy_timeout)
    : path_(path) {
  const int flags = mode == Mode::read_only ? SQLITE_OPEN_READONLY
                                            : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  const int rc = sqlite3_open_v2(path.c_str(), &handle_, flags | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    // sqlite3_open_v2 gives a handle even on failure (for the message); fail() closes it below.
    std::string message = handle_ ? sqlite3_errmsg(handle_) : sqlite3_errstr(rc);
    close();
    throw BadFileError(path + ": cannot open the database (" + message + ")");
  }
  sqlite3_extended_result_codes(handle_, 1);
  sqlite3_busy_timeout(handle_, static_cast<int>(busy_timeout.count()));
  try {
    // The first statement that reads the file is where "file is not a database" shows up.
    exec("PRAGMA foreign_keys = ON");
    if (mode == Mode::read_write_create) {
      Statement journal(*this, "PRAGMA journal_mode = WAL");
      if (!journal.step() || journal.text(0) != "wal")
        throw StoreError(path + ": cannot switch to WAL journal mode (is it on a network file "
                                "system?); readers would block the writer");
      // WAL + NORMAL survives a killed process (only a power cut may lose the last commits).
      exec("PRAGMA synchronous = NORMAL");
    } else {
      Statement probe(*this, "SELECT count(*) FROM sqlite_master");
      probe.step();
    }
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
    throw StoreError(path_ + ": " + message + " (in: " + std::string(sql).substr(0, 80) + ")");
  }
}

std::int64_t Database::changes() const { return sqlite3_changes64(handle_); }

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(handle_); }

void Database::fail(int rc, std::string_view doing) const {
  const std::string message = std::string(sqlite3_errmsg(handle_)) + " (" + sqlite3_errstr(rc) +
                              ")";
  if (is_bad_file(rc))
    throw BadFileError(path_ + ": not a usable SQLite database: " + message);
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
