// Reading what a campaign's analysis needs without the series: runs with statistics and all
// their Γ̇ histograms in bulk (one query per campaign, not one per run).
#include "store/codec.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

namespace {

std::int64_t results_revision_of(sqlite::Database& database, std::int64_t campaign_id) {
  sqlite::Statement select(database, "SELECT results_revision FROM campaigns WHERE id = ?1");
  if (!select.bind_all(campaign_id).step())
    throw NotFoundError(database.path() + ": no campaign with id " + std::to_string(campaign_id));
  return select.integer(0);
}

}  // namespace

std::optional<CampaignRevisions> Store::find_campaign_revisions(std::string_view id_or_name) const {
  sqlite::Statement by_name(impl_->database, "SELECT id, revision, results_revision FROM campaigns WHERE name = ?1");
  if (by_name.bind_all(id_or_name).step()) return CampaignRevisions{by_name.integer(0), by_name.integer(1), by_name.integer(2)};
  if (id_or_name.empty() || id_or_name.size() > 18 ||
      id_or_name.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  sqlite::Statement by_id(impl_->database, "SELECT id, revision, results_revision FROM campaigns WHERE id = ?1");
  if (!by_id.bind_all(static_cast<std::int64_t>(std::stoll(std::string(id_or_name)))).step()) return std::nullopt;
  return CampaignRevisions{by_id.integer(0), by_id.integer(1), by_id.integer(2)};
}

std::map<std::string, engine::GammaHistogram> Store::gamma_pdfs_of_campaign(std::int64_t campaign_id) const {
  // Rows come ordered by run, then bin: each run's edges and densities are contiguous. The last
  // edge of a histogram has no density (NULL), as in codec::read_gamma_pdf.
  sqlite::Statement select(impl_->database, R"sql(
SELECT g.run_id, g.edge, g.density FROM campaign_runs cr JOIN run_gamma_pdf g ON g.run_id = cr.run_id
WHERE cr.campaign_id = ?1 ORDER BY g.run_id, g.bin
)sql");
  select.bind_all(campaign_id);
  std::map<std::string, engine::GammaHistogram> histograms;
  engine::GammaHistogram* current = nullptr;
  std::string current_run;
  while (select.step()) {
    std::string run_id = select.text(0);
    if (!current || run_id != current_run) {
      current = &histograms[run_id];
      current_run = std::move(run_id);
    }
    current->edges.push_back(select.real(1));
    if (!select.is_null(2)) current->density.push_back(select.real(2));
  }
  return histograms;
}

CampaignAnalysisInputs Store::analysis_inputs_of_campaign(std::int64_t campaign_id) const {
  auto& db = impl_->database;
  // One snapshot: the revision, the statistics and the histograms from the same commit.
  sqlite::Transaction snapshot(db, sqlite::Transaction::Kind::read);
  CampaignAnalysisInputs inputs;
  inputs.results_revision = results_revision_of(db, campaign_id);
  inputs.runs = runs_of_campaign(campaign_id);
  inputs.gamma_pdfs = gamma_pdfs_of_campaign(campaign_id);
  return inputs;
}

}  // namespace granular::store
