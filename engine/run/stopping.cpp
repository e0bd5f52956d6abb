#include "engine/run/stopping.hpp"

#include <sstream>
#include <string_view>
#include <vector>

namespace granular::engine::run {

statistics::MultiVerdict convergence_verdict(const Record& record, const RunParameters& parameters) {
  const std::array<const std::vector<double>*, statistics::kStoppingStatistics.size()> series = record.stopping_series();
  std::vector<statistics::StatisticSeries> held;  // the ones the run's stopping_statistics names
  for (std::size_t k = 0; k < series.size(); ++k) {
    if (!statistics::stops_on(parameters.convergence.stopping_statistics, k)) continue;
    const statistics::StoppingStatistic& rule = statistics::kStoppingStatistics[k];
    held.push_back({rule.name.data(), record.steady(*series[k]), rule.tolerance_factor, rule.scale_floor});
  }
  return statistics::check_convergence(held, record.measured_strain(parameters.measure.sample_strain),
                                       parameters.convergence);
}

std::string held_statistics_text(std::uint64_t stopping_statistics) {
  std::vector<std::string_view> names;
  for (std::size_t k = 0; k < statistics::kStoppingStatistics.size(); ++k)
    if (statistics::stops_on(stopping_statistics, k)) names.push_back(statistics::kStoppingStatistics[k].name);
  std::string text;
  for (std::size_t k = 0; k < names.size(); ++k)
    text.append(k == 0 ? "" : k + 1 == names.size() ? " and " : ", ").append(names[k]);
  return names.size() == statistics::kStoppingStatistics.size() ? text + " all" : text;
}

namespace {

// The stopping rule's verdict, or with sign_stop the sign's where that passes first: a run placed
// only to show δZ_bulk's sign stops once it is settled (statistics::check_sign), its other
// statistics where they are.
struct StopVerdict {
  statistics::MultiVerdict verdict;
  std::optional<statistics::ConvergenceVerdict> sign;  // set when the sign decided
};
// The sign rule on the record's steady δZ_bulk.
statistics::ConvergenceVerdict sign_verdict(const Record& record, const RunParameters& parameters) {
  return statistics::check_sign("dZ_bulk", record.steady(record["dZ_bulk"]),
                                record.measured_strain(parameters.measure.sample_strain), parameters.convergence);
}
StopVerdict stopping_verdict(const Record& record, const RunParameters& parameters) {
  StopVerdict stop{convergence_verdict(record, parameters), std::nullopt};
  if (stop.verdict.verdict.converged || parameters.convergence.sign_stop != kSignStopDZBulk)
    return stop;
  statistics::ConvergenceVerdict sign = sign_verdict(record, parameters);
  if (sign.converged) stop.sign = std::move(sign);
  return stop;
}
bool stops(const StopVerdict& stop) {
  return stop.verdict.verdict.converged || stop.sign.has_value();
}

}  // namespace

std::optional<std::string> stop_if_converged(Record& record, StoppingNotes& notes, const RunParameters& parameters,
                                             double load, const std::string& brake_note) {
  if (record.samples() >= record.next_truncation_at) decide_steady_start(record, parameters.convergence);
  StopVerdict stop = stopping_verdict(record, parameters);
  if (stops(stop)) {
    decide_steady_start(record, parameters.convergence);
    stop = stopping_verdict(record, parameters);
  }
  const statistics::MultiVerdict& verdict = stop.verdict;
  if (!stops(stop)) {
    if (!verdict.statistic.empty()) notes.last_unconverged = verdict.statistic;
    return std::nullopt;
  }
  const statistics::SteadyVerdict steady = steady_verdict(record, parameters, load);
  if (!steady.steady) {
    notes.last_unconverged = "the steady test";
    notes.steady_reason = steady.reason;
    return std::nullopt;
  }
  const std::string held = held_statistics_text(parameters.convergence.stopping_statistics);
  std::string message;
  if (stop.sign) {  // the sign's figures, then what the stopping rule had not met
    message = stop.sign->reason + " and steady (sign_stop dZ_bulk: " + held + " not held to rel_tol; " +
              verdict.verdict.reason + ")";
  } else {  // μ's figures, then what decided
    message = verdict.verdict.reason + "; " + held + " within tolerance and steady";
    if (!notes.last_unconverged.empty()) message += ", " + notes.last_unconverged + " the last to pass";
  }
  message += "; " + steady.reason + "; " + record.steady_note;
  if (!brake_note.empty()) message += "; " + brake_note;
  return message;
}

std::string stop_unconverged(Record& record, const RunParameters& parameters, double load,
                             const std::string& brake_note) {
  decide_steady_start(record, parameters.convergence);
  std::ostringstream out;
  out << "reached max_strain " << parameters.convergence.max_strain << " without converging";
  if (parameters.convergence.rel_tol == 0) out << " (rel_tol 0: ran to max_strain as asked)";
  out << "; " << convergence_verdict(record, parameters).verdict.reason;
  // A sign_stop run that reached max_strain: why the sign did not settle either.
  if (parameters.convergence.sign_stop == kSignStopDZBulk)
    out << "; " << sign_verdict(record, parameters).reason;
  out << "; " << steady_verdict(record, parameters, load).reason << "; " << record.steady_note;
  if (!brake_note.empty()) out << "; " << brake_note;
  return out.str();
}

}  // namespace granular::engine::run
