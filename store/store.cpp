// Opening a store: the file checked, migrated or its version checked; the Impl's clock and cost.
#include <chrono>

#include "store/schema.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

std::int64_t Store::Impl::now() const {
  if (options.clock) return options.clock();
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double Store::Impl::cost_of(const engine::RunParameters& parameters) const {
  return options.run_cost ? options.run_cost(parameters) : 0;
}

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

namespace {

// A writer resumes runs from the file and adds to it: a damaged file is refused before either.
// PRAGMA quick_check reads every page and checks every b-tree (not that the indexes agree with
// their tables, which integrity_check adds at several times the cost); see the README's
// Reliability section for what it costs on a large store.
void refuse_damaged(sqlite::Database& database) {
  std::vector<std::string> problems;
  try {
    problems = database.quick_check();
  } catch (const BadFileError& e) {
    // So damaged that the check itself stops; its message names the file, said once below.
    std::string message = e.what();
    if (message.rfind(database.path() + ": ", 0) == 0) message.erase(0, database.path().size() + 2);
    problems.push_back("stopped: " + message);
  }
  if (problems.empty()) return;
  std::string found;
  for (const auto& problem : problems) found.append(found.empty() ? "" : "; ").append(problem);
  const std::string& path = database.path();
  throw BadFileError(path + ": the database file is damaged (PRAGMA quick_check: " + found +
                     "). Refused, so that nothing is resumed from it or added to it: restore it from a backup, or "
                     "save what is readable with `sqlite3 " + path + " .recover | sqlite3 recovered.db`");
}

}  // namespace

Store Store::open(const std::string& path, StoreOptions options) {
  sqlite::Database database(path, sqlite::Database::Mode::read_write_create, options.busy_timeout);
  refuse_damaged(database);
  schema::migrate(database);
  const int version = schema::read_version(database);
  return Store(std::make_unique<Impl>(Impl{std::move(database), std::move(options), version}));
}

Store Store::open_read_only(const std::string& path, StoreOptions options) {
  sqlite::Database database(path, sqlite::Database::Mode::read_only, options.busy_timeout);
  const int version = schema::read_version(database);
  if (version != latest_schema_version())
    throw BadFileError(path + ": schema version " + std::to_string(version) + ", this build reads " +
                       std::to_string(latest_schema_version()) +
                       (version < latest_schema_version()
                            ? "; open it once read-write (granular serve/run) to migrate it"
                            : "; use a newer granular"));
  schema::shadow_missing_columns(database);
  return Store(std::make_unique<Impl>(Impl{std::move(database), std::move(options), version}));
}

const std::string& Store::path() const { return impl_->database.path(); }

int Store::schema_version() const { return impl_->schema_version; }

}  // namespace granular::store
