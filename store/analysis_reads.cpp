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
