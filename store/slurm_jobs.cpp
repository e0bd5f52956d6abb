// The Slurm jobs the service submitted, with its own view of their state.
#include "store/store_impl.hpp"

namespace granular::store {

void Store::record_slurm_job(const SlurmJob& job) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  sqlite::Statement insert(db, R"sql(
INSERT OR REPLACE INTO slurm_jobs (job_id, workers, state, detail, submitted_at, updated_at)
VALUES (?1, ?2, ?3, ?4, ?5, ?6)
)sql");
  insert.bind_all(job.job_id, job.workers, job.state, job.detail,
                  job.submitted_ms != 0 ? job.submitted_ms : now,
                  job.updated_ms != 0 ? job.updated_ms : now)
      .run();
  transaction.commit();
}

void Store::update_slurm_job_states(
    std::span<const std::pair<std::string, std::string>> states) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  sqlite::Statement update(db, R"sql(
UPDATE slurm_jobs SET state = ?2, updated_at = ?3 WHERE job_id = ?1
)sql");
  for (const auto& [job_id, state] : states) {
    update.reset();
    update.bind_all(job_id, state, now).run();
  }
  transaction.commit();
}

std::vector<SlurmJob> Store::list_slurm_jobs() const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT job_id, workers, state, detail, submitted_at, updated_at FROM slurm_jobs
ORDER BY submitted_at DESC, job_id DESC
)sql");
  std::vector<SlurmJob> jobs;
  while (select.step())
    jobs.push_back(SlurmJob{select.text(0), static_cast<int>(select.integer(1)), select.text(2),
                            select.text(3), select.integer(4), select.integer(5)});
  return jobs;
}

}  // namespace granular::store
