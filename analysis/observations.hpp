#pragma once
// The (x, y ± σ) points a fit sees, and the rule deciding which runs can enter a weighted fit.
#include <string>
#include <vector>

namespace granular::analysis {

struct Observation {
  double x = 0;
  double y = 0;
  double sigma = 0;  // standard error of y
  int group = 0;     // e.g. index of the S value in a collapse fit
};

struct UsableObservations {
  std::vector<Observation> kept;
  int n_excluded = 0;
  std::string why_excluded;  // empty when nothing was dropped
};

// Keeps the points a weighted fit can use: finite x (and x > 0 when the model takes log x), finite
// y, and a finite σ > 0. A zero or non-finite σ would be an infinite or undefined weight, so such a
// run is left out rather than guessed at; the count and the reason are returned.
UsableObservations usable_observations(const std::vector<Observation>& points, bool require_positive_x);

// Number of distinct x values (relative tolerance 1e-9): a model with an exponent in x needs
// several of them, however many points share one x.
int distinct_abscissae(const std::vector<Observation>& points);

}  // namespace granular::analysis
