// A store's archive: a copy for reading and serving, without what only continuing needs.
#include <chrono>
#include <filesystem>

#include "store/schema.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

ArchiveSummary Store::write_archive(const std::string& path, bool with_series, bool resumable) const {
  if (std::filesystem::exists(path))
    throw StoreError(path + ": exists (an archive is written to a new file)");
  auto& db = impl_->database;
  ArchiveSummary summary;
  {
    sqlite::Statement unfinished(
        db, "SELECT count(*) FROM runs WHERE status IN ('pending', 'running')");
    unfinished.step();
    summary.unfinished_runs = unfinished.integer(0);
  }
  // VACUUM INTO: a consistent snapshot of the whole file, whatever is writing to it meanwhile.
  // A file written before a column existed is read through TEMP views that add it; they stand
  // in the copy's way for the time of the copy, and the archive gains the columns below.
  schema::drop_shadows(db);
  {
    sqlite::Statement copy(db, "VACUUM INTO ?1");
    copy.bind_all(path).run();
  }
  schema::shadow_missing_columns(db);
  // The end states and prepared packings are what extend, warm starts and resume need, and most
  // of a finished store's bytes (28 of 38 MB for 36 runs at N 500).
  sqlite::Database archive(path, sqlite::Database::Mode::read_write_create,
                           std::chrono::seconds(5));
  schema::migrate(archive);  // the columns a file older than this build lacks (no-op otherwise)
  {
    sqlite::Transaction transaction(archive);
    // Resumable: an unfinished run keeps its checkpoint (a warm start's handed-over state too),
    // and a finished run keeps its end state while a pending run is still to warm-start from it
    // (without it that run would start cold on the machine that resumes the copy).
    sqlite::Statement drop_checkpoints(archive, resumable ? R"sql(
DELETE FROM checkpoints
WHERE run_id NOT IN (SELECT run_id FROM runs WHERE status IN ('pending', 'running'))
  AND run_id NOT IN (SELECT r.warm_start_from FROM runs r
                     WHERE r.status = 'pending' AND r.warm_start_from IS NOT NULL
                       AND NOT EXISTS (SELECT 1 FROM checkpoints k WHERE k.run_id = r.run_id))
)sql"
                                                          : "DELETE FROM checkpoints");
    drop_checkpoints.run();
    summary.dropped_checkpoints = archive.changes();
    if (!resumable) {
      sqlite::Statement drop_packings(archive, "DELETE FROM prepared_packings");
      drop_packings.run();
      summary.dropped_packings = archive.changes();
    }
    // An unfinished run left without its checkpoint starts over: its row says so, not the strain
    // it had reached.
    sqlite::Statement restart(archive, R"sql(
UPDATE runs SET strain = 0, message = 'archived without its checkpoint: starts over'
WHERE status IN ('pending', 'running') AND run_id NOT IN (SELECT run_id FROM checkpoints)
)sql");
    restart.run();
    sqlite::Statement kept(archive, "SELECT count(*) FROM checkpoints");
    kept.step();
    summary.kept_checkpoints = kept.integer(0);
    if (!with_series) {
      sqlite::Statement drop_series(archive, "DELETE FROM run_series");
      drop_series.run();
      summary.dropped_series = archive.changes();
    }
    transaction.commit();
  }
  archive.exec("VACUUM");
  // One self-contained file (no -wal beside it), to be committed or copied as it is.
  archive.exec("PRAGMA journal_mode=DELETE");
  summary.bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  return summary;
}

}  // namespace granular::store
