// Runs a campaign's refinement adds (issue 25): the run, its link to the campaign and the
// provenance saying why, in one transaction, so a crash between a decision and its run loses
// nothing (the next decision, from the same state, proposes the same runs) and duplicates
// nothing (the same parameters are the same run id; a run already in the campaign is left alone).
#include <set>

#include "engine/identity.hpp"
#include "store/codec.hpp"
#include "store/store_impl.hpp"
#include "store/transitions.hpp"

namespace granular::store {

namespace {

// The provenance note of a refinement decision names its campaign: a run shared by two
// campaigns may be added by both, each for its own reason.
std::string refinement_prefix(std::int64_t campaign_id) {
  return "refine[" + std::to_string(campaign_id) + "]: ";
}

}  // namespace

std::string refined_run_identity(const RefinedRun& run) {
  if (!run.continue_run_id.empty()) return run.continue_run_id;
  return run.warm_start_from.empty()
             ? engine::run_identity(run.parameters)
             : engine::warm_start_identity(run.parameters, run.warm_start_from,
                                           run.source_max_strain);
}

RefinedRunsAdded Store::add_refined_runs(std::int64_t campaign_id, std::span<const RefinedRun> runs,
                                         int priority) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  sqlite::Statement campaign(db, "SELECT name, status FROM campaigns WHERE id = ?1");
  if (!campaign.bind_all(campaign_id).step())
    throw NotFoundError(db.path() + ": no campaign with id " + std::to_string(campaign_id));
  const CampaignStatusRow* status = find_campaign_status(campaign.text(1));
  if (!status) throw StoreError("unknown campaign status '" + campaign.text(1) + "'");
  require_campaign_action(status->status, CampaignAction::extend, campaign.text(0));

  sqlite::Statement linked(db,
                           "SELECT 1 FROM campaign_runs WHERE campaign_id = ?1 AND run_id = ?2");
  sqlite::Statement exists(db, "SELECT 1 FROM runs WHERE run_id = ?1");
  sqlite::Statement link(db, "INSERT INTO campaign_runs (campaign_id, run_id) VALUES (?1, ?2)");
  sqlite::Statement warm(
      db, "UPDATE runs SET warm_start_from = ?2, warm_start_max_strain = ?3 WHERE run_id = ?1");
  sqlite::Statement why(db, R"sql(
INSERT INTO provenance (run_id, recorded_at, code_version, compiler_flags, host, seed, note)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)
)sql");
  sqlite::Statement continued(db, "SELECT r.max_strain, " + codec::parameter_columns("r") + R"sql(
FROM runs r WHERE r.run_id = ?1 AND r.status IN ()sql" +
                                      run_states_sql(RunEvent::extend, RunState::pending) + ")");
  const auto record_why = [&](const std::string& run_id, const RefinedRun& run) {
    const Provenance here =
        local_provenance(run.parameters.system.seed, refinement_prefix(campaign_id) + run.why);
    why.reset();
    why.bind_all(run_id, now, here.code_version, here.compiler_flags, here.host,
                 static_cast<std::int64_t>(here.seed), here.note)
        .run();
  };
  RefinedRunsAdded added;
  std::set<std::string> seen;
  for (const RefinedRun& run : runs) {
    const std::string run_id = refined_run_identity(run);
    if (!seen.insert(run_id).second) continue;
    if (!run.continue_run_id.empty()) {  // more strain: reopened with a larger max_strain
      linked.reset();
      if (!linked.bind_all(campaign_id, run_id).step())
        throw StoreError("run " + run_id + " is not in campaign " + std::to_string(campaign_id) +
                         ": a refinement continues only its own runs");
      continued.reset();
      // Decided before (its max_strain is there already), or neither unconverged nor still to run
      // (the states extend raises: RunEvent::extend): nothing to do.
      if (!continued.bind_all(run_id).step() || continued.real(0) >= run.max_strain) continue;
      RefinedRun stored = run;
      stored.parameters = codec::read_parameters(continued, 1);
      impl_->reopen_with_max_strain(run_id, stored.parameters, run.max_strain,
                                    "more strain (refinement)", now);
      record_why(run_id, stored);
      added.run_ids.push_back(run_id);
      impl_->refresh_campaigns_of_run(run_id);  // it may be another campaign's too
      continue;
    }
    linked.reset();
    if (linked.bind_all(campaign_id, run_id).step()) continue;  // decided before: nothing to do
    exists.reset();
    if (!exists.bind_all(run_id).step()) {
      codec::insert_run(db, run_id, run.parameters, priority, impl_->cost_of(run.parameters), now);
      ++added.new_runs;
      if (!run.warm_start_from.empty()) {  // its source exists: it finished in the store
        warm.reset();
        warm.bind_all(run_id, run.warm_start_from, run.source_max_strain).run();
      }
    }
    link.reset();
    link.bind_all(campaign_id, run_id).run();
    record_why(run_id, run);
    added.run_ids.push_back(run_id);
  }
  if (!added.run_ids.empty()) impl_->refresh_campaign(campaign_id);
  transaction.commit();
  return added;
}

std::vector<Store::RefinableCampaign> Store::refinable_campaigns_mentioning(
    std::string_view text) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT id, name, definition, results_revision FROM campaigns
WHERE status IN ('active', 'done') AND instr(definition, ?1) > 0 ORDER BY id
)sql");
  select.bind_all(text);
  std::vector<RefinableCampaign> campaigns;
  while (select.step()) campaigns.push_back({select.integer(0), select.text(1), select.text(2), select.integer(3)});
  return campaigns;
}

std::vector<std::string> Store::campaign_runs_with_checkpoint(std::int64_t campaign_id) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT k.run_id FROM checkpoints k JOIN campaign_runs cr ON cr.run_id = k.run_id
WHERE cr.campaign_id = ?1 ORDER BY k.run_id
)sql");
  select.bind_all(campaign_id);
  std::vector<std::string> ids;
  while (select.step()) ids.push_back(select.text(0));
  return ids;
}

std::vector<RefinementRecord> Store::refinements_of_campaign(std::int64_t campaign_id) const {
  const std::string prefix = refinement_prefix(campaign_id);
  sqlite::Statement select(impl_->database, R"sql(
SELECT p.run_id, substr(p.note, ?2), p.recorded_at FROM provenance p
JOIN campaign_runs cr ON cr.run_id = p.run_id AND cr.campaign_id = ?1
WHERE substr(p.note, 1, ?3) = ?4 ORDER BY p.id
)sql");
  select.bind_all(campaign_id, static_cast<std::int64_t>(prefix.size() + 1),
                  static_cast<std::int64_t>(prefix.size()), prefix);
  std::vector<RefinementRecord> records;
  while (select.step()) records.push_back({select.text(0), select.text(1), select.integer(2)});
  return records;
}

}  // namespace granular::store
