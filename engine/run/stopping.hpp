#pragma once
// When the run stops (README, "Convergence" and "Where measuring starts"): once the record's
// steady part passes the stopping rule, every statistic it holds within rel_tol, and the physical
// test; or at max_strain with what the truncation gives. Each way has its message.
#include <cstdint>
#include <optional>
#include <string>

#include "engine/parameters.hpp"
#include "engine/run/record.hpp"
#include "engine/statistics/convergence.hpp"

namespace granular::engine::run {

// What the stopping rule remembers between samples, for the messages (checkpointed with the run).
struct StoppingNotes {
  std::string last_unconverged;  // the statistic that failed the stopping rule most recently
  std::string steady_reason;     // the physical test's last failure
};

// The stopping rule over every statistic of statistics::kStoppingStatistics (μ first, each
// with its tolerance factor and scale floor; README, "Convergence").
statistics::MultiVerdict convergence_verdict(const Record& record, const RunParameters& parameters);

// "mu, I, phi, Z, dZ, Ep and dEk all" or "mu" / "mu and I": what the stopping rule held.
std::string held_statistics_text(std::uint64_t stopping_statistics);

// The run stops once the steady part passes the stopping rule (every statistic it holds) and
// the physical test; where the part begins is decided again on the whole record first. After a
// sample of the record: the converged run's message, or nullopt while it goes on.
std::optional<std::string> stop_if_converged(Record& record, StoppingNotes& notes, const RunParameters& parameters,
                                             double load, const std::string& brake_note);

// At max_strain: what the truncation gives (the steady start is decided on the whole record),
// under a message that says the stopping rule was not met, and why.
std::string stop_unconverged(Record& record, const RunParameters& parameters, double load,
                             const std::string& brake_note);

}  // namespace granular::engine::run
