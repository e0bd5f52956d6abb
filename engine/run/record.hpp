#pragma once
// The record (README, "Where measuring starts"): every sample from the release of the wall brake
// on, one entry per sample in every series, and where its steady part begins, decided from the
// whole record so far; every statistic, the stopping rule and the physical test take the steady
// part only.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/measure/local_shear_rate.hpp"
#include "engine/measure/profile.hpp"
#include "engine/parameters.hpp"
#include "engine/run/sample_columns.hpp"
#include "engine/run/sampler.hpp"
#include "engine/statistics/convergence.hpp"
#include "engine/statistics/steady_state.hpp"

namespace granular::engine::run {

// Where the steady part begins is decided again every kTruncationEvery samples, and every 5 % of
// the record once that is longer (the decision costs O(n) per candidate start), and always before
// the run stops.
inline constexpr std::size_t kTruncationEvery = 25;

struct Record {
  // Samples of the record, from transient_strain on, one entry per sample in every column of
  // kSampleColumns (engine/run/sample_columns.hpp), indexed as that table.
  std::array<std::vector<double>, kColumnCount> columns;
  // The grains' x momentum (the walls' momentum-balance bound) and the strain of each sample.
  std::vector<double> momentum, recorded_strain;
  // Overlaps of the record's sampled contacts (in radii of the smaller grain): deepest, sum, count.
  OverlapTally overlaps;
  // u(y) averaged over the record's samples so far (docs/design.md: δE_k and the kinetic stress take
  // velocities relative to the mean profile, not to each snapshot's own profile). The overlaps,
  // the profile and the Γ̇ histogram are running sums over the whole record, not cut at the
  // steady start: the rate hold keeps u(y) on target from the record's first windows on.
  measure::VelocityProfile mean_profile;
  measure::GammaAccumulator gamma;
  // The same with κ = 1.5 d and 2 d (checkpoint fields of their own: a state written before
  // them resumes with them empty, measured from the resumption on).
  measure::GammaAccumulator gamma_kappa1p5, gamma_kappa2;
  // Γ̇ in absolute units and the snapshots' bulk rates, every sample in (with gamma_mean_rate):
  // dGamma_mean_rate, the seed's normalisation by the flow's rate (a field of its own too).
  measure::AbsoluteGammaSums gamma_mean_rate;
  // Γ̇/γ̇ from the grains' displacements between samples (with gamma_displacement:
  // dGamma_displacement), and the time the displacements (Bodies::x_travel) were last zeroed.
  // Checkpointed under their own keys, and only when asked for.
  measure::GammaAccumulator gamma_displacement;
  // The same Γ̇ in absolute units with the bulk rates of those velocities, every sample in:
  // dGamma_displacement_mean_rate, over the record's mean rate (as dGamma_mean_rate).
  measure::AbsoluteGammaSums gamma_displacement_mean_rate;
  double travel_start_time = std::numeric_limits<double>::quiet_NaN();

  // Where the steady part of the record begins (decide_steady_start): the strain, the sample
  // (an index into the recorded series), and why.
  double measuring_start_strain = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t steady_first = 0;
  std::uint64_t next_truncation_at = 0;
  std::string steady_note;
  double record_start_strain = std::numeric_limits<double>::quiet_NaN();

  // The record starts at this strain, steady from its start until decided otherwise.
  void begin(double strain);
  // A sample into every column and recorded_strain; not into `momentum`, which the run adds once
  // the rate hold has acted on the sample (Simulation's record_sample).
  void append(const SampleMeasures& sample, double strain);

  // A column by its key: record["mu"]; a key not in kSampleColumns does not compile.
  std::vector<double>& operator[](ColumnKey key) { return columns[key.index]; }
  const std::vector<double>& operator[](ColumnKey key) const { return columns[key.index]; }
  // The same found at run time (null if there is no such column).
  const std::vector<double>* find(std::string_view key) const;

  std::size_t samples() const { return (*this)["mu"].size(); }
  // The steady part of a recorded series.
  std::span<const double> steady(const std::vector<double>& series) const;
  // The strain the steady part's samples stand for, one sample_strain each (the raw strain
  // difference can fall a step short of min_strain when the part holds min_strain/sample_strain
  // samples).
  double measured_strain(double sample_strain) const;

  // The recorded series of statistics::kStoppingStatistics, in its order.
  std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> stopping_series() const;
};

// ---- where the steady part begins ----------------------------------------------------
// t0 = the latest of the steady starts (statistics::steady_start, Chodera's rule) of the
// statistics the run stops on (but δE_k: see record.cpp), and always of the measured I (the control's target) and H (the
// compaction), at most at max_transient_strain (0: no truncation, the record from
// transient_strain on is the measurement). Decided from the whole record so far.
void decide_steady_start(Record& record, const ConvergenceParameters& convergence);

// The physical test of the steady part (statistics::check_steady_window).
statistics::SteadyVerdict steady_verdict(const Record& record, const RunParameters& parameters, double load);

}  // namespace granular::engine::run
