#pragma once
// The versioned schema: an ordered list of migration steps, each taking the file from version
// N-1 to N. A new file runs them all; an older file runs the missing ones; a file newer than
// the last step is refused. Steps are history: never edit one, append a new one.
#include <span>

#include "store/sqlite.hpp"

namespace granular::store::schema {

struct Migration {
  int version;          // the version the file has after this step
  const char* summary;  // what it adds, for the error messages and the log
  const char* sql;      // fixed SQL text (may be empty when `rebuild` does the work)
  // A step that must read the file's own schema first (a table rebuilt with the columns it has,
  // which complete_columns may have added): run after `sql`, in the same transaction, with
  // foreign-key enforcement off (a DROP TABLE would otherwise cascade to the dependent rows).
  void (*rebuild)(sqlite::Database&) = nullptr;
};

// All steps, by version 1, 2, ... in order.
std::span<const Migration> migrations();

// 0 for an empty file. BadFileError for a SQLite file with tables but no schema_version (not a
// granular database).
int read_version(sqlite::Database& database);

// For a read-only connection to a file of the latest version written before a parameter,
// statistic or sample column was added to the tables, or a recorded column to `runs`
// (cpu_seconds), which a writer's open adds to the file:
// TEMP views of `runs`, `run_statistics` and `run_series` with each missing column as its
// default (a parameter) or NULL (not measured), so that every read works unchanged.
void shadow_missing_columns(sqlite::Database& database);
// Drops the TEMP views shadow_missing_columns made (VACUUM INTO resolves an index's table by its
// name, and a view of that name in front of it stops the copy).
void drop_shadows(sqlite::Database& database);

// Applies the steps up to `target` (default: the last), each in its own write transaction.
// BadFileError if the file is newer than the last known step.
void migrate(sqlite::Database& database, int target = -1);

}  // namespace granular::store::schema
