// Provenance records: where and with which build a run's numbers were computed.
#include "store/store_impl.hpp"

namespace granular::store {

void Store::add_provenance(const std::string& run_id, const Provenance& provenance) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  sqlite::Statement exists(db, "SELECT 1 FROM runs WHERE run_id = ?1");
  if (!exists.bind_all(run_id).step())
    throw NotFoundError(db.path() + ": no run with id " + run_id);
  sqlite::Statement insert(db, R"sql(
INSERT INTO provenance (run_id, recorded_at, code_version, compiler_flags, host, seed, note)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)
)sql");
  const auto recorded = provenance.recorded_ms != 0 ? provenance.recorded_ms : impl_->now();
  insert.bind_all(run_id, recorded, provenance.code_version, provenance.compiler_flags,
                  provenance.host, static_cast<std::int64_t>(provenance.seed), provenance.note)
      .run();
  transaction.commit();
}

std::vector<Provenance> Store::provenance_of(const std::string& run_id) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT code_version, compiler_flags, host, seed, note, recorded_at FROM provenance
WHERE run_id = ?1 ORDER BY id
)sql");
  select.bind_all(run_id);
  std::vector<Provenance> records;
  while (select.step())
    records.push_back(Provenance{select.text(0), select.text(1), select.text(2),
                                 static_cast<std::uint64_t>(select.integer(3)), select.text(4),
                                 select.integer(5)});
  return records;
}

}  // namespace granular::store
