#pragma once
// The results of a run from its record: every statistic over the steady part with its block
// error, the fluctuations, the walls' balance and slips, the overlaps, the ledger's wall load and
// energy balance, and Γ̇'s histogram.
#include <cstdint>
#include <limits>
#include <string>

#include "engine/results.hpp"
#include "engine/run/ledger.hpp"
#include "engine/run/record.hpp"
#include "engine/system.hpp"

namespace granular::engine::run {

// The statistics of the record's steady part (the rest of RunResults, the run's status, steps
// and time series, is the run's own).
RunResults steady_statistics(const Record& record, const RecordLedger& ledger, const Constants& constants,
                             bool gamma_pdf);

// Steps of the shear transient with a contact past overlap_limit, and the strain of the first
// (checkpointed with the run).
struct TransientOverlaps {
  std::uint64_t steps = 0;
  double first_strain = std::numeric_limits<double>::quiet_NaN();

  void count(double strain) {
    if (steps++ == 0) first_strain = strain;
  }
};
template <class A>
void serialize_value(A& a, TransientOverlaps& t) {
  a(t.steps); a(t.first_strain);
}

// The end of the message when the discarded transient went past the validity bound (else empty).
std::string transient_overlap_note(const TransientOverlaps& overlaps, double overlap_limit);

}  // namespace granular::engine::run
