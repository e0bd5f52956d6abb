#pragma once
// The analysis's one reader of the store: a stored run in the analysis's terms (RunPoint). The
// server reads the rows (store::CampaignAnalysisInputs), maps them here, and writes what the
// analysis computes from them as JSON; the analysis itself knows neither SQL nor JSON.
#include <vector>

#include "analysis/readings.hpp"
#include "analysis/run_point.hpp"
#include "store/store.hpp"

namespace granular::analysis {

// What the analysis needs of a stored run; `gamma_pdf` is its Γ̇ histogram (empty when the run
// has none or its status keeps it out of the fits).
RunPoint run_point(const store::RunRecord& run, const engine::GammaHistogram& gamma_pdf);

// Every run of a campaign's inputs as a RunPoint, each with its Γ̇ histogram when its status lets
// it into the fits, and the chosen seed readings (readings.hpp) in place of ours.
std::vector<RunPoint> run_points(const store::CampaignAnalysisInputs& inputs,
                                 const std::vector<const Reading*>& chosen_readings = {});

}  // namespace granular::analysis
