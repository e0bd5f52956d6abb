// A run's checkpoint: saved and discarded by its lease holder (each one transaction, the lease
// checked first), loaded for a claim or a resume.
#include "store/store_impl.hpp"

namespace granular::store {

WriteOutcome Store::save_checkpoint(const LeaseRef& lease, double strain,
                                    std::span<const std::byte> data, double cpu_seconds) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return lease_write(db, lease, [&] {
    sqlite::Statement stored(db, "SELECT strain FROM checkpoints WHERE run_id = ?1");
    // Not above the stored strain: the same checkpoint again, or an older one arriving late.
    if (stored.bind_all(lease.run_id).step() && !(strain > stored.real(0)))
      return WriteOutcome::duplicate;
    sqlite::Statement replace(db, R"sql(
INSERT OR REPLACE INTO checkpoints (run_id, strain, data, saved_at) VALUES (?1, ?2, ?3, ?4)
)sql");
    replace.bind_all(lease.run_id, strain, data, now).run();
    sqlite::Statement progress(db, "UPDATE runs SET strain = ?2, updated_at = ?3 WHERE run_id = ?1");
    progress.bind_all(lease.run_id, strain, now).run();
    add_cpu_seconds(db, lease.run_id, cpu_seconds);
    return WriteOutcome::stored;
  });
}

std::optional<Checkpoint> Store::load_checkpoint(const std::string& run_id) const {
  sqlite::Statement select(impl_->database,
                           "SELECT strain, data, saved_at FROM checkpoints WHERE run_id = ?1");
  if (!select.bind_all(run_id).step()) return std::nullopt;
  return Checkpoint{select.real(0), select.blob(1), select.integer(2)};
}

WriteOutcome Store::discard_checkpoint(const LeaseRef& lease) {
  auto& db = impl_->database;
  return lease_write(db, lease, [&] {
    sqlite::Statement drop(db, "DELETE FROM checkpoints WHERE run_id = ?1");
    drop.bind_all(lease.run_id).run();
    const bool dropped = db.changes() > 0;
    return dropped ? WriteOutcome::stored : WriteOutcome::duplicate;
  });
}

}  // namespace granular::store
