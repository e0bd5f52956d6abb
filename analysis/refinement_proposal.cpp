#include "analysis/refinement_proposal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "analysis/refinement_steps.hpp"
#include "engine/statistics/convergence.hpp"

namespace granular::analysis {

using refinement_steps::same_S;

std::string stopping_text(std::uint64_t bits) {
  std::string names;
  for (std::size_t k = 0; k < engine::statistics::kStoppingStatistics.size(); ++k)
    if (engine::statistics::stops_on(bits, k))
      names += (names.empty() ? "" : ", ") +
               std::string(engine::statistics::kStoppingStatistics[k].name);
  return names;
}

Proposal with_stopping_and_start(Proposal p, bool warm_start,
                                 const std::vector<ExistingPoint>& existing) {
  p.reason += "; stops on " + stopping_text(p.stopping_statistics);
  if (p.rel_tol > 0) {  // not the sweep's (a line's third of its precision, a fit's half)
    char tolerance[32];
    std::snprintf(tolerance, sizeof tolerance, "%.3g", p.rel_tol);
    p.reason += std::string(" at rel_tol ") + tolerance;
  }
  if (p.sign_stop == engine::kSignStopDZBulk)
    p.reason += ", or once dZ_bulk's sign is 3 errors clear of 0 (sign_stop)";
  if (!warm_start) return p;
  const ExistingPoint* source = nullptr;
  double best = 0;
  for (const ExistingPoint& e : existing) {
    if (!e.has_end_state || e.run_id.empty() || !e.left_out.empty() ||
        !same_S(e.mu_p, p.mu_p) || !same_S(e.S, p.S) || !(e.I_target > 0))
      continue;
    const double distance = std::abs(std::log(e.I_target / p.I));
    if (!source || distance < best - 1e-12 ||
        (distance <= best + 1e-12 && e.I_target > source->I_target)) {
      source = &e;
      best = distance;
    }
  }
  if (!source) {
    p.reason += "; cold start (no finished run at this S to start from)";
    return p;
  }
  p.warm_start_from = source->run_id;
  p.warm_start_I = source->I_target;
  char I[32];
  std::snprintf(I, sizeof I, "%.3g", source->I_target);
  p.reason += "; warm start from run " + source->run_id + " (I " + I + ")";
  return p;
}

}  // namespace granular::analysis
