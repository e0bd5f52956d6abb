#pragma once
// The one table of per-run statistics: key, unit, meaning and reducer of every number a run
// reports. The store's columns, the JSON/CSV output, GET /api/schema, the tests' bit-for-bit
// comparisons and the run's own reduction of its record (engine/run/results.cpp) walk it, so
// adding a statistic is one line here, its member in engine/results.hpp, and, for one reduced
// from the record, its sample column (engine/run/sample_columns.hpp, same key) with the physics
// that measures it.
#include <span>
#include <string_view>

#include "engine/results.hpp"

namespace granular::engine::schema {

// How a statistic is had from the record's steady part (or not from it at all).
enum class Reducer {
  mean_with_block_error,         // the block average of its series and its error (an Estimate)
  finite_mean_with_block_error,  // the same over the samples that have the count (NaN elsewhere)
  block_mean,                    // the block average's mean alone (a scalar)
  time_standard_deviation,       // σ of its series in time (statistics::fluctuation_amplitude)
  time_standard_deviation_error, // the error of that σ (blocking of the squared deviations)
  strain_block_standard_deviation, // σ of its series' 1-strain block means (NaN under 3 blocks)
  histogram,                     // from the record's Γ̇ histogram
  scalar,                        // one number per run, computed by the run itself
};
// snake_case, as GET /api/schema serves it ("mean_with_block_error", "scalar", ...).
std::string_view reducer_name(Reducer reducer);

struct StatisticField {
  std::string_view key;      // JSON key and store column (an estimate's error: key + "_err")
  std::string_view unit;     // in d, m, P units; "" when dimensionless
  std::string_view meaning;  // one line (README's statistics table says more)
  // Exactly one is set: a time average with its block-averaging error, or a plain number.
  Estimate RunResults::*estimate = nullptr;
  double RunResults::*scalar = nullptr;
  Reducer reducer = Reducer::scalar;
  // The sample column it reduces (engine/run/sample_columns.hpp); "" for histogram and scalar.
  std::string_view series;
};

// Every statistic, in the order of the JSON/CSV output.
std::span<const StatisticField> statistic_fields();
const StatisticField* find_statistic(std::string_view key);

// The sample series' columns (RunResults::series, the store's run_series table).
struct SampleField {
  std::string_view key;
  double Sample::*member;
};
std::span<const SampleField> sample_fields();

}  // namespace granular::engine::schema
