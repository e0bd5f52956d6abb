#pragma once
// The one table of per-run statistics: key, unit and meaning of every number a run reports.
// The store's columns, the JSON/CSV output, the dashboard's run table and the tests' bit-for-bit
// comparisons walk it, so adding a statistic is one line here plus its member in
// engine/results.hpp and the physics that fills it.
#include <span>
#include <string_view>

#include "engine/results.hpp"

namespace granular::engine::schema {

struct StatisticField {
  std::string_view key;      // JSON key and store column (an estimate's error: key + "_err")
  std::string_view unit;     // in d, m, P units; "" when dimensionless
  std::string_view meaning;  // one line (README's statistics table says more)
  // Exactly one is set: a time average with its block-averaging error, or a plain number.
  Estimate RunResults::*estimate = nullptr;
  double RunResults::*scalar = nullptr;
};

// Every statistic, in the order of the JSON/CSV output.
std::span<const StatisticField> statistic_fields();

// The sample series' columns (RunResults::series, the store's run_series table).
struct SampleField {
  std::string_view key;
  double Sample::*member;
};
std::span<const SampleField> sample_fields();

}  // namespace granular::engine::schema
