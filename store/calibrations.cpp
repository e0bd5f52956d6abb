// The cost model's calibrations: rate probes per machine, and the timings of finished runs that
// refine them (sweeps/cost_calibration.hpp does the arithmetic; here only the rows).
#include <map>

#include "engine/schema/parameter_fields.hpp"
#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

void Store::record_rate_probe(const RateProbeRecord& probe) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  sqlite::Statement insert(db, R"sql(
INSERT INTO calibrations (host, cpu_model, engine_version, measured_at, mu_p, S, I, grains,
                          particle_steps, cpu_seconds, wall_seconds)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)
)sql");
  const std::int64_t at = probe.measured_ms != 0 ? probe.measured_ms : impl_->now();
  for (const RateMeasurement& m : probe.measurements) {
    insert.bind_all(probe.machine.host, probe.machine.cpu_model, probe.machine.engine_version, at, m.mu_p, m.S,
                    m.I, static_cast<std::int64_t>(m.grains), m.particle_steps, m.cpu_seconds, m.wall_seconds)
        .run();
    insert.reset();
  }
  transaction.commit();
}

std::optional<RateProbeRecord> Store::latest_rate_probe(const MachineIdentity& machine) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT measured_at, mu_p, S, I, grains, particle_steps, cpu_seconds, wall_seconds FROM calibrations
WHERE host = ?1 AND cpu_model = ?2 AND engine_version = ?3 AND measured_at = (
  SELECT max(measured_at) FROM calibrations WHERE host = ?1 AND cpu_model = ?2 AND engine_version = ?3)
ORDER BY id
)sql");
  select.bind_all(machine.host, machine.cpu_model, machine.engine_version);
  std::optional<RateProbeRecord> probe;
  while (select.step()) {
    if (!probe) probe = RateProbeRecord{machine, select.integer(0), {}};
    probe->measurements.push_back(RateMeasurement{select.real(1), select.real(2), select.real(3),
                                                  static_cast<int>(select.integer(4)), select.real(5),
                                                  select.real(6), select.real(7)});
  }
  return probe;
}

CalibrationStamp Store::calibration_stamp(const MachineIdentity& machine) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT (SELECT coalesce(max(measured_at), 0) FROM calibrations
        WHERE host = ?1 AND cpu_model = ?2 AND engine_version = ?3),
       count(*), coalesce(max(finished_at), 0)
FROM runs WHERE status IN ('converged', 'unconverged', 'overlap_bound')
)sql");
  select.bind_all(machine.host, machine.cpu_model, machine.engine_version).step();
  return CalibrationStamp{select.integer(0), select.integer(1), select.integer(2)};
}

std::vector<FinishedRunTiming> Store::finished_run_timings(const std::string& engine_version,
                                                           const std::string& host) const {
  static const std::string sql = "SELECT r.run_id, " + codec::parameter_columns("r") + R"sql(,
  s.strain, s.steps, s.preparation_steps, r.warm_start_from IS NOT NULL, r.started_at, r.finished_at,
  r.status, s.measuring_start_strain, r.cpu_seconds
FROM runs r JOIN run_statistics s ON s.run_id = r.run_id
WHERE r.engine_version = ?1 AND r.status IN ('converged', 'unconverged', 'overlap_bound')
  AND r.attempts = 1 AND r.started_at IS NOT NULL AND r.finished_at IS NOT NULL
  AND (SELECT p.host FROM provenance p WHERE p.run_id = r.run_id ORDER BY p.id LIMIT 1) = ?2
ORDER BY r.started_at, r.run_id
)sql";
  auto& db = impl_->database;
  sqlite::Statement select(db, sql);
  select.bind_all(engine_version, host);
  std::vector<FinishedRunTiming> runs;
  while (select.step()) {
    FinishedRunTiming run;
    run.run_id = select.text(0);
    run.parameters = codec::read_parameters(select, 1);
    const int next = 1 + static_cast<int>(engine::schema::parameter_fields().size());
    run.strain = select.real(next);
    run.steps = static_cast<std::uint64_t>(select.integer(next + 1));
    run.preparation_steps = static_cast<std::uint64_t>(select.integer(next + 2));
    run.warm_started = select.integer(next + 3) != 0;
    run.started_ms = select.integer(next + 4);
    run.finished_ms = select.integer(next + 5);
    run.state = run_state_from_string(select.text(next + 6));
    run.measuring_start_strain = select.real(next + 7);
    if (!select.is_null(next + 8)) run.cpu_seconds = select.real(next + 8);
    runs.push_back(std::move(run));
  }
  sqlite::Statement campaigns(db, "SELECT run_id, campaign_id FROM campaign_runs ORDER BY campaign_id");
  std::map<std::string, std::vector<std::int64_t>> of_run;
  while (campaigns.step()) of_run[campaigns.text(0)].push_back(campaigns.integer(1));
  for (auto& run : runs) run.campaigns = of_run[run.run_id];
  return runs;
}

}  // namespace granular::store
