#include "analysis/observations.hpp"

#include <algorithm>
#include <cmath>

namespace granular::analysis {

UsableObservations usable_observations(const std::vector<Observation>& points, bool require_positive_x) {
  UsableObservations out;
  int bad_value = 0, bad_error = 0, bad_domain = 0;
  for (const Observation& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      ++bad_value;
    } else if (require_positive_x && !(p.x > 0)) {
      ++bad_domain;
    } else if (!std::isfinite(p.sigma) || !(p.sigma > 0)) {
      ++bad_error;
    } else {
      out.kept.push_back(p);
    }
  }
  out.n_excluded = bad_value + bad_error + bad_domain;
  auto note = [&out](int count, const char* what) {
    if (count == 0) return;
    if (!out.why_excluded.empty()) out.why_excluded += "; ";
    out.why_excluded += std::to_string(count) + " " + what;
  };
  note(bad_value, "with a non-finite value");
  note(bad_domain, "with x <= 0");
  note(bad_error, "without a usable error (zero, negative or non-finite)");
  return out;
}

int distinct_abscissae(const std::vector<Observation>& points) {
  std::vector<double> xs;
  for (const Observation& p : points) xs.push_back(p.x);
  std::sort(xs.begin(), xs.end());
  int distinct = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i == 0 || std::abs(xs[i] - xs[i - 1]) > 1e-9 * std::max(std::abs(xs[i]), std::abs(xs[i - 1]))) ++distinct;
  }
  return distinct;
}

}  // namespace granular::analysis
