#pragma once
// How a run the refinement admits is made (issue 25; a part of analysis/refinement.hpp): what
// it stops on and, when the sweep asks for warm starts, the finished run it starts from. Pure.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/refinement.hpp"

namespace granular::analysis {

// "dZ, I": the statistics of the stopping rule a run with these bits stops on ("mu, I, phi, Z,
// dZ, Ep, dEk" for 0, every statistic).
std::string stopping_text(std::uint64_t stopping_statistics);

// The proposal with "; stops on …" added to its reason and, with `warm_start`, the run it starts
// from: of the runs at its (μp, S) that finished with an end state and that the analysis used,
// the one nearest in ln I (the higher I on a tie), named in warm_start_from and the reason
// ("; warm start from run … (I …)", or "; cold start (…)" when there is none).
Proposal with_stopping_and_start(Proposal proposal, bool warm_start,
                                 const std::vector<ExistingPoint>& existing);

}  // namespace granular::analysis
