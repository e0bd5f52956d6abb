// The campaigns: create/resume, find, list with progress, cancel, extend, retry the failed; and
// the campaign status that follows its runs (refresh_campaign).
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "engine/identity.hpp"
#include "engine/schema/run_statuses.hpp"
#include "engine/version.hpp"
#include "store/codec.hpp"
#include "store/store_impl.hpp"
#include "store/transitions.hpp"

namespace granular::store {

namespace {

CampaignStatus campaign_status_from(std::string_view text) {
  if (const CampaignStatusRow* row = find_campaign_status(text)) return row->status;
  throw StoreError("unknown campaign status '" + std::string(text) + "'");
}

// The progress counts in the order of CampaignProgress's members after total, each over the
// states the run status table counts as it (engine/schema/run_statuses.hpp: unstable is counted
// in failed).
std::string progress_counts_sql() {
  using enum RunState;
  std::string sql;
  for (RunState count : {pending, running, converged, unconverged, failed, cancelled, overlap_bound}) {
    std::string states;
    for (const auto& row : engine::schema::run_statuses())
      if (row.counted_as == count) states.append(states.empty() ? "'" : ", '").append(row.name).append("'");
    sql += "       coalesce(sum(r.status IN (" + states + ")), 0),\n";
  }
  return sql;
}

// id, name, definition, status, created, updated, the eight progress counts, the two revisions,
// the runs' measured CPU seconds and how many runs have one.
const std::string& campaign_select() {
  static const std::string sql = R"sql(
SELECT c.id, c.name, c.definition, c.status, c.created_at, c.updated_at,
       count(r.run_id),
)sql" + progress_counts_sql() + R"sql(       c.revision, c.results_revision,
       coalesce(sum(r.cpu_seconds), 0), count(r.cpu_seconds)
FROM campaigns c
LEFT JOIN campaign_runs cr ON cr.campaign_id = c.id
LEFT JOIN runs r ON r.run_id = cr.run_id
)sql";
  return sql;
}

Campaign read_campaign(const sqlite::Statement& row) {
  Campaign campaign;
  campaign.id = row.integer(0);
  campaign.name = row.text(1);
  campaign.definition = row.text(2);
  campaign.status = campaign_status_from(row.text(3));
  campaign.created_ms = row.integer(4);
  campaign.updated_ms = row.integer(5);
  auto count = [&](int column) { return static_cast<int>(row.integer(column)); };
  campaign.progress = {count(6), count(7), count(8), count(9), count(10), count(11), count(12), count(13)};
  campaign.revision = row.integer(14);
  campaign.results_revision = row.integer(15);
  campaign.cpu_seconds = row.real(16);
  campaign.cpu_measured_runs = count(17);
  return campaign;
}

// NotFoundError for an unknown id; TransitionError if the campaign's status does not allow the
// action (store/transitions.hpp). Inside the action's transaction, so the status cannot change
// between the check and the write.
void require_action(sqlite::Database& database, std::int64_t id, CampaignAction action) {
  sqlite::Statement select(database, "SELECT name, status FROM campaigns WHERE id = ?1");
  if (!select.bind_all(id).step())
    throw NotFoundError(database.path() + ": no campaign with id " + std::to_string(id));
  require_campaign_action(campaign_status_from(select.text(1)), action, select.text(0));
}

// A campaign action as one transaction: the action is required first (require_action), then
// `write()` runs and the count it returns (runs cancelled, reopened, retried) is committed.
template <class Write>
int campaign_action(sqlite::Database& db, std::int64_t id, CampaignAction action, Write&& write) {
  sqlite::Transaction transaction(db);
  require_action(db, id, action);
  const int count = write();
  transaction.commit();
  return count;
}

}  // namespace

void Store::Impl::refresh_campaign(std::optional<std::int64_t> campaign_id) {
  // done <-> active follows whether any run is still pending or running; cancelled stays. The
  // campaign named is touched (updated_at, hence its revision); of all campaigns (none named)
  // only those whose status changes, so that submitting one campaign leaves the others' revision
  // and ETag alone (issue 21, item 15).
  static const std::string follows = R"sql(
CASE WHEN EXISTS (SELECT 1 FROM campaign_runs cr JOIN runs r ON r.run_id = cr.run_id
                  WHERE cr.campaign_id = campaigns.id AND r.status IN ('pending', 'running'))
     THEN 'active' ELSE 'done' END)sql";
  sqlite::Statement update(database, "UPDATE campaigns SET status = " + follows + R"sql(,
  updated_at = ?2
WHERE (?1 IS NULL OR id = ?1) AND status != 'cancelled' AND (?1 IS NOT NULL OR status != )sql" +
                                         follows + ")");
  update.bind_all(campaign_id, now()).run();
}

void Store::Impl::refresh_campaigns_of_run(const std::string& run_id) {
  sqlite::Statement campaigns(database, "SELECT campaign_id FROM campaign_runs WHERE run_id = ?1");
  campaigns.bind_all(run_id);
  std::vector<std::int64_t> ids;
  while (campaigns.step()) ids.push_back(campaigns.integer(0));
  for (const auto id : ids) refresh_campaign(id);
}

namespace {

// Run ids in list order; a warm-started run's names its source's (engine::warm_start_identity),
// so sources are resolved first (the lines are chains, without cycles).
std::vector<std::string> identities(std::span<const engine::RunParameters> runs,
                                    std::span<const std::optional<std::size_t>> sources) {
  std::vector<std::string> ids(runs.size());
  std::vector<std::size_t> chain;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    // Walk down to the first run whose id is known or that starts cold, then resolve back up.
    for (std::size_t at = k; ids[at].empty();) {
      chain.push_back(at);
      if (sources.empty() || !sources[at] || !ids[*sources[at]].empty()) break;
      at = *sources[at];
      if (chain.size() > runs.size()) throw std::invalid_argument("create_campaign: warm start sources form a cycle");
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const std::size_t at = *it;
      if (sources.empty() || !sources[at])
        ids[at] = engine::run_identity(runs[at]);
      else
        ids[at] = engine::warm_start_identity(runs[at], ids[*sources[at]], runs[*sources[at]].convergence.max_strain);
    }
    chain.clear();
  }
  return ids;
}

}  // namespace

CampaignCreated Store::create_campaign(
    const std::string& name, const std::string& definition,
    std::span<const engine::RunParameters> runs, int priority,
    std::span<const std::optional<std::size_t>> warm_start_sources,
    OtherDefinition on_other_definition) {
  if (!warm_start_sources.empty() && warm_start_sources.size() != runs.size())
    throw std::invalid_argument("create_campaign: one warm start source (or none) per run");
  const std::vector<std::string> run_ids = identities(runs, warm_start_sources);
  auto& db = impl_->database;
  const auto now = impl_->now();
  sqlite::Transaction transaction(db);
  CampaignCreated created;

  sqlite::Statement existing(db, "SELECT id, definition, status FROM campaigns WHERE name = ?1");
  if (existing.bind_all(name).step()) {
    created.id = existing.integer(0);
    if (existing.text(1) != definition) {
      if (on_other_definition == OtherDefinition::conflict)
        throw ConflictError(db.path() + ": a campaign named '" + name + "' (id " +
                            std::to_string(created.id) +
                            ") exists with a different definition; choose another name, or resume "
                            "it with its original file");
      // results_revision too: the refinement's state (its budget) is read with the analysis;
      // revision grows by the campaign_changed trigger
      sqlite::Statement replace(db, R"sql(
UPDATE campaigns SET definition = ?2, updated_at = ?3, results_revision = results_revision + 1 WHERE id = ?1
)sql");
      replace.bind_all(created.id, definition, now).run();
    }
    created.resumed = true;
    sqlite::Statement other_engine(db, R"sql(
SELECT r.engine_version FROM runs r JOIN campaign_runs cr ON cr.run_id = r.run_id
WHERE cr.campaign_id = ?1 AND r.engine_version != ?2 LIMIT 1
)sql");
    if (other_engine.bind_all(created.id, engine::kEngineVersion).step())
      throw ConflictError(db.path() + ": campaign '" + name + "' was computed by " +
                          other_engine.text(0) + ", this build is " + engine::kEngineVersion +
                          "; its runs would all be simulated again: start it under a new name");
    require_campaign_action(campaign_status_from(existing.text(2)), CampaignAction::submit, name);
    if (existing.text(2) == "cancelled") {
      sqlite::Statement reactivate(db, R"sql(
UPDATE runs SET status = 'pending', updated_at = ?2
WHERE status = 'cancelled' AND run_id IN (SELECT run_id FROM campaign_runs WHERE campaign_id = ?1)
)sql");
      reactivate.bind_all(created.id, now).run();
      sqlite::Statement activate(db,
                                 "UPDATE campaigns SET status = 'active', updated_at = ?2 WHERE id = ?1");
      activate.bind_all(created.id, now).run();
    }
  } else {
    sqlite::Statement insert(db, R"sql(
INSERT INTO campaigns (name, definition, status, created_at, updated_at)
VALUES (?1, ?2, 'active', ?3, ?3)
)sql");
    insert.bind_all(name, definition, now).run();
    created.id = db.last_insert_rowid();
  }

  sqlite::Statement find(db, "SELECT status, max_strain, priority FROM runs WHERE run_id = ?1");
  // An existing run asked for with more strain grows; unconverged/cancelled ones run again. A
  // run this campaign asks nothing new of is not written (its other campaigns' revisions stay).
  const std::string reopens = "status = 'cancelled' OR (status IN (" +
                              run_states_sql(RunEvent::submit, RunState::pending) +
                              ") AND ?2 > max_strain)";
  sqlite::Statement raise(db, R"sql(
UPDATE runs SET max_strain = max(max_strain, ?2), cost = ?3, priority = max(priority, ?4),
  status = CASE WHEN )sql" + reopens + R"sql( THEN 'pending' ELSE status END,
  updated_at = ?5
WHERE run_id = ?1 AND (max_strain < ?2 OR priority < ?4 OR )sql" + reopens + ")");
  sqlite::Statement link(db,
                         "INSERT OR IGNORE INTO campaign_runs (campaign_id, run_id) VALUES (?1, ?2)");
  std::set<std::string> linked;
  std::vector<std::size_t> new_warm_runs;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const engine::RunParameters& parameters = runs[k];
    const std::string& run_id = run_ids[k];
    if (!linked.insert(run_id).second) continue;
    find.reset();
    if (!find.bind_all(run_id).step()) {
      codec::insert_run(db, run_id, parameters, priority, impl_->cost_of(parameters), now);
      ++created.new_runs;
      if (!warm_start_sources.empty() && warm_start_sources[k]) new_warm_runs.push_back(k);
    } else {
      auto grown = parameters;
      grown.convergence.max_strain = std::max(find.real(1), parameters.convergence.max_strain);
      raise.reset();
      raise.bind_all(run_id, grown.convergence.max_strain, impl_->cost_of(grown), priority, now)
          .run();
    }
    link.reset();
    link.bind_all(created.id, run_id).run();
  }
  // After every run exists: warm_start_from references the source's row.
  sqlite::Statement warm(db, "UPDATE runs SET warm_start_from = ?2, warm_start_max_strain = ?3 WHERE run_id = ?1");
  for (const std::size_t k : new_warm_runs) {
    const std::size_t source = *warm_start_sources[k];
    warm.reset();
    warm.bind_all(run_ids[k], run_ids[source], runs[source].convergence.max_strain).run();
  }
  created.runs = static_cast<int>(linked.size());
  if (created.resumed) {
    sqlite::Statement count(db, "SELECT count(*) FROM campaign_runs WHERE campaign_id = ?1");
    count.bind_all(created.id).step();
    created.runs = static_cast<int>(count.integer(0));
  }
  impl_->refresh_campaign(created.id);
  impl_->refresh_campaign(std::nullopt);
  transaction.commit();
  return created;
}

std::optional<Campaign> Store::find_campaign(std::int64_t id) const {
  sqlite::Statement select(impl_->database,
                           campaign_select() + "WHERE c.id = ?1 GROUP BY c.id");
  if (!select.bind_all(id).step()) return std::nullopt;
  return read_campaign(select);
}

std::optional<Campaign> Store::find_campaign(std::string_view id_or_name) const {
  sqlite::Statement select(impl_->database,
                           campaign_select() + "WHERE c.name = ?1 GROUP BY c.id");
  if (select.bind_all(id_or_name).step()) return read_campaign(select);
  if (id_or_name.empty() || id_or_name.size() > 18 ||
      id_or_name.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  return find_campaign(static_cast<std::int64_t>(std::stoll(std::string(id_or_name))));
}

std::vector<Campaign> Store::list_campaigns() const {
  sqlite::Statement select(impl_->database,
                           campaign_select() + "GROUP BY c.id ORDER BY c.id");
  std::vector<Campaign> campaigns;
  while (select.step()) campaigns.push_back(read_campaign(select));
  return campaigns;
}

int Store::cancel_campaign(std::int64_t id) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return campaign_action(db, id, CampaignAction::cancel, [&] {
    sqlite::Statement cancel(db,
                             "UPDATE campaigns SET status = 'cancelled', updated_at = ?2 WHERE id = ?1");
    cancel.bind_all(id, now).run();
    // Pending runs that no other active campaign wants.
    sqlite::Statement runs(db, R"sql(
UPDATE runs SET status = 'cancelled', message = 'campaign cancelled', updated_at = ?2
WHERE status IN ()sql" + run_states_sql(RunEvent::cancel, RunState::cancelled) + R"sql()
  AND run_id IN (SELECT run_id FROM campaign_runs WHERE campaign_id = ?1)
  AND NOT EXISTS (SELECT 1 FROM campaign_runs cr JOIN campaigns c ON c.id = cr.campaign_id
                  WHERE cr.run_id = runs.run_id AND c.status = 'active')
)sql");
    runs.bind_all(id, now).run();
    return static_cast<int>(db.changes());
  });
}

void Store::Impl::reopen_with_max_strain(const std::string& run_id,
                                         engine::RunParameters parameters, double max_strain,
                                         const char* message, std::int64_t now) {
  parameters.convergence.max_strain = max_strain;
  sqlite::Statement reopen(database, R"sql(
UPDATE runs SET max_strain = ?2, cost = ?3, status = 'pending', finished_at = NULL,
  message = ?4, updated_at = ?5
WHERE run_id = ?1
)sql");
  reopen.bind_all(run_id, max_strain, cost_of(parameters), std::string(message), now).run();
}

int Store::extend_campaign(std::int64_t id, double max_strain) {
  if (!std::isfinite(max_strain) || max_strain <= 0)
    throw StoreError("max_strain " + std::to_string(max_strain) + ": must be a positive number");
  auto& db = impl_->database;
  const auto now = impl_->now();
  return campaign_action(db, id, CampaignAction::extend, [&] {
    sqlite::Statement select(db, "SELECT r.run_id, " + codec::parameter_columns("r") + R"sql(
FROM runs r JOIN campaign_runs cr ON cr.run_id = r.run_id
WHERE cr.campaign_id = ?1 AND r.status IN ()sql" + run_states_sql(RunEvent::extend, RunState::pending) + R"sql()
  AND r.max_strain < ?2
)sql");
    select.bind_all(id, max_strain);
    std::vector<std::pair<std::string, engine::RunParameters>> unconverged;
    while (select.step()) unconverged.emplace_back(select.text(0), codec::read_parameters(select, 1));
    for (const auto& [run_id, parameters] : unconverged)
      impl_->reopen_with_max_strain(run_id, parameters, max_strain, "extended", now);
    const int reopened = static_cast<int>(unconverged.size());
    impl_->refresh_campaign(std::nullopt);
    return reopened;
  });
}

int Store::retry_failed_runs(std::int64_t id) {
  auto& db = impl_->database;
  const auto now = impl_->now();
  return campaign_action(db, id, CampaignAction::retry_failed, [&] {
    sqlite::Statement retry(db, R"sql(
UPDATE runs SET status = 'pending', finished_at = NULL, updated_at = ?2
WHERE status IN ()sql" + run_states_sql(RunEvent::retry_failed, RunState::pending) + R"sql()
  AND run_id IN (SELECT run_id FROM campaign_runs WHERE campaign_id = ?1)
)sql");
    retry.bind_all(id, now).run();
    const int retried = static_cast<int>(db.changes());
    impl_->refresh_campaign(std::nullopt);
    return retried;
  });
}

}  // namespace granular::store
