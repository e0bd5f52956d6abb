// Warm start along I: which runs wait for a source's end state, and storing the starting states
// a finished source hands them (inside finish_run's transaction).
#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

std::vector<WarmStartDependent> Store::warm_start_dependents(
    const std::string& source_run_id) const {
  sqlite::Statement select(impl_->database, "SELECT r.run_id, r.warm_start_max_strain, " +
                                                codec::parameter_columns("r") + R"sql(
FROM runs r
WHERE r.warm_start_from = ?1 AND r.status = 'pending'
  AND NOT EXISTS (SELECT 1 FROM checkpoints k WHERE k.run_id = r.run_id)
ORDER BY r.run_id
)sql");
  select.bind_all(source_run_id);
  std::vector<WarmStartDependent> dependents;
  while (select.step())
    dependents.push_back({select.text(0), codec::read_parameters(select, 2), select.real(1)});
  return dependents;
}

std::vector<std::string> Store::finished_warm_start_sources(std::int64_t campaign_id) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT DISTINCT r.warm_start_from FROM runs r
JOIN campaign_runs cr ON cr.run_id = r.run_id
JOIN runs s ON s.run_id = r.warm_start_from
WHERE cr.campaign_id = ?1 AND r.status = 'pending' AND s.status IN ('converged', 'unconverged')
  AND NOT EXISTS (SELECT 1 FROM checkpoints k WHERE k.run_id = r.run_id)
  AND EXISTS (SELECT 1 FROM checkpoints k WHERE k.run_id = s.run_id)
ORDER BY r.warm_start_from
)sql");
  select.bind_all(campaign_id);
  std::vector<std::string> sources;
  while (select.step()) sources.push_back(select.text(0));
  return sources;
}

void Store::save_start_states(std::span<const StartState> start_states) {
  sqlite::Transaction transaction(impl_->database);
  impl_->store_start_states(start_states);
  transaction.commit();
}

void Store::Impl::store_start_states(std::span<const StartState> start_states) {
  if (start_states.empty()) return;
  const auto at = now();
  sqlite::Statement insert(database, R"sql(
INSERT INTO checkpoints (run_id, strain, data, saved_at)
SELECT ?1, 0, ?2, ?3 WHERE EXISTS (SELECT 1 FROM runs WHERE run_id = ?1 AND status = 'pending')
ON CONFLICT (run_id) DO NOTHING
)sql");
  sqlite::Statement note(database, R"sql(
INSERT INTO provenance (run_id, recorded_at, code_version, compiler_flags, host, seed, note)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)
)sql");
  for (const StartState& start : start_states) {
    insert.reset();
    insert.bind_all(start.run_id, start.state, at).run();
    if (database.changes() == 0) continue;
    const Provenance here = local_provenance(start.seed, start.note);
    note.reset();
    note.bind_all(start.run_id, at, here.code_version, here.compiler_flags, here.host,
                  static_cast<std::int64_t>(start.seed), here.note)
        .run();
  }
}

}  // namespace granular::store
