#pragma once
// JSON shapes of the HTTP API (web/API_SHAPES.md): campaigns, runs, fits and crossovers. The
// per-run statistics come from the one mapping in server/results_json.hpp.
#include <nlohmann/json.hpp>
#include <vector>

#include "analysis/campaign_analysis.hpp"
#include "store/store.hpp"

namespace granular::server {

nlohmann::json progress_json(const store::CampaignProgress& progress);
nlohmann::json campaign_summary_json(const store::Campaign& campaign);
// Summary plus the stored definition (parsed back) and the Slurm jobs the service started.
nlohmann::json campaign_json(const store::Campaign& campaign, const std::vector<store::SlurmJob>& jobs);

// One run: its parameters and state, and its statistics once it has a result.
nlohmann::json run_json(const store::RunRecord& run);
// The run plus its time series (strain, mu, phi, Z, H, ...), for the run page.
nlohmann::json run_with_series_json(const store::RunRecord& run, const std::vector<engine::Sample>& series);

// {"edges": [...], "density": [...]}, as in a run's results.
nlohmann::json gamma_pdf_json(const engine::GammaHistogram& histogram);

// A refinement decision as its run's provenance records it (server/campaign_refinement.hpp
// why_text): {"target", "mu_p", "S", "I", "I_low", "I_high", "predicted_core_hours", "reason"}
// read back from the note, and "why", the note itself (alone for a note of another form).
nlohmann::json refinement_decision_json(const std::string& why);

nlohmann::json fits_json(const analysis::CampaignAnalysis& analysis);
nlohmann::json crossovers_json(const analysis::CampaignAnalysis& analysis);

}  // namespace granular::server
