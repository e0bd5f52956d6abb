#include "engine/run/record.hpp"

#include <algorithm>
#include <sstream>
#include <string_view>

#include "engine/run/text.hpp"
#include "engine/statistics/block_average.hpp"

namespace granular::engine::run {

// Every statistic the run can stop on is a recorded column.
static_assert([] {
  for (const statistics::StoppingStatistic& statistic : statistics::kStoppingStatistics)
    if (column_index(statistic.name) == kColumnCount) return false;
  return true;
}());

void Record::begin(double strain) {
  measuring_start_strain = record_start_strain = strain;
  steady_first = 0;
  steady_note = "measured from the start of the record";
  mean_profile = {};
}

void Record::append(const SampleMeasures& sample, double strain) {
  for (std::size_t k = 0; k < kColumnCount; ++k) columns[k].push_back(kSampleColumns[k].take(sample));
  recorded_strain.push_back(strain);
}

const std::vector<double>* Record::find(std::string_view key) const {
  const std::size_t index = column_index(key);
  return index < kColumnCount ? &columns[index] : nullptr;
}

std::span<const double> Record::steady(const std::vector<double>& series) const {
  return std::span<const double>(series).subspan(std::min<std::size_t>(steady_first, series.size()));
}

double Record::measured_strain(double sample_strain) const {
  return static_cast<double>(steady((*this)["mu"]).size()) * sample_strain;
}

std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> Record::stopping_series() const {
  std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> series{};
  for (std::size_t k = 0; k < series.size(); ++k) series[k] = find(statistics::kStoppingStatistics[k].name);
  return series;
}

void decide_steady_start(Record& record, const ConvergenceParameters& convergence) {
  const std::size_t n = record.samples();
  record.next_truncation_at = n + std::max(kTruncationEvery, n / 20);
  const double cap = convergence.max_transient_strain;
  const std::vector<double>& strains = record.recorded_strain;
  std::size_t latest = 0;
  if (cap > 0) latest = static_cast<std::size_t>(std::upper_bound(strains.begin(), strains.end(), cap) - strains.begin());
  const std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> stopping = record.stopping_series();
  std::vector<std::span<const double>> candidates;
  std::vector<std::string_view> names;
  for (std::size_t k = 0; k < stopping.size(); ++k) {
    if (!statistics::stops_on(convergence.stopping_statistics, k) && stopping[k] != &record["I"]) continue;
    // δE_k is taken against the record's running mean profile u(y), which is itself still
    // converging over the record's first samples: its early trend is the reference's, not the
    // flow's, and it decided the start of 4 of the 13 runs that measured from past 4 strain of
    // 10 in the paper's cell (docs/results/steady_detection.md). It stays held by the stopping rule.
    if (stopping[k] == &record["dEk"]) continue;
    candidates.emplace_back(*stopping[k]);
    names.push_back(statistics::kStoppingStatistics[k].name);
  }
  // A run that may stop on δZ_bulk's sign measures it from where it is steady too.
  if (convergence.sign_stop == kSignStopDZBulk) {
    candidates.emplace_back(record["dZ_bulk"]);
    names.push_back("dZ_bulk");
  }
  candidates.emplace_back(record["H"]);
  names.push_back("H");
  const statistics::SteadyStart start = statistics::steady_start(candidates, latest);
  record.steady_first = start.start;
  record.measuring_start_strain = record.steady_first == 0 ? record.record_start_strain : strains[record.steady_first - 1];
  std::ostringstream out;
  out << "measured from strain " << shortest(record.measuring_start_strain) << " (";
  if (record.steady_first == 0)
    out << "every statistic steady from the start of the record at " << shortest(record.record_start_strain) << ")";
  else if (start.capped == statistics::SteadyStart::Cap::latest)
    out << names[start.deciding] << " settles later: capped at max_transient_strain " << shortest(cap) << ")";
  else if (start.capped == statistics::SteadyStart::Cap::half)
    out << names[start.deciding] << " settles later: capped at half the record)";
  else
    out << names[start.deciding] << " the last to settle)";
  record.steady_note = out.str();
}

statistics::SteadyVerdict steady_verdict(const Record& record, const RunParameters& parameters, double load) {
  const std::span<const double> samples = record.steady(record["H"]);
  // T = n sample_strain / γ̇
  const double duration = static_cast<double>(samples.size()) * parameters.measure.sample_strain /
                          parameters.point.inertial_number;
  return statistics::check_steady_window(
      {record.steady(record["mu_top"]), record.steady(record["mu_bot"]), samples, record.steady(record.momentum), duration,
       load, 2 * statistics::block_average(record.steady(record["mu"])).error});
}

}  // namespace granular::engine::run
