#pragma once
// The seed's readings of a disputed statistic, analysed in place of ours on the same runs
// (issue 24; docs/results/definitions.md quotes the seed for each). A reading replaces one
// statistic of a RunPoint by another stored key before the fits run, so the fits, crossovers
// and exclusions are the product's own and only the input differs: `granular analyse
// --reading phi=phi_cell` gives φc − φ's exponents with the whole cell's φ.
#include <span>
#include <string>
#include <vector>

#include "analysis/run_point.hpp"
#include "engine/results.hpp"

namespace granular::analysis {

struct Reading {
  const char* statistic;  // the RunPoint statistic replaced, by key (phi, dZ, dZ_bulk, dEp, dEk)
  const char* key;        // the stored statistic read in its place (dEk_total: dEk + dEk_rot)
  const char* seed;       // the seed's words this reading takes literally
  void (*apply)(RunPoint& point, const engine::RunResults& results);
};

// Every reading, in the order docs/results/definitions.md gives them.
std::span<const Reading> readings();

// The reading "statistic=key"; std::invalid_argument naming the text and the readings there are.
const Reading& reading_named(const std::string& text);

// The readings applied in order to a run that has results (a run without is left as it is).
void apply_readings(RunPoint& point, const engine::RunResults& results,
                    const std::vector<const Reading*>& chosen);

}  // namespace granular::analysis
