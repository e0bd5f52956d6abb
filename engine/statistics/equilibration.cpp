#include "engine/statistics/equilibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace granular::engine::statistics {
namespace {

double mean_of(std::span<const double> x) {
  double sum = 0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

// c(t) = (1/n) Σ_{s<n−t} (x_s − x̄)(x_{s+t} − x̄): the biased estimator, whose sequence is
// positive definite (the unbiased 1/(n − t) one is not, and inflates the tail).
double autocovariance(std::span<const double> x, double mean, std::size_t lag) {
  double sum = 0;
  for (std::size_t s = 0; s + lag < x.size(); ++s) sum += (x[s] - mean) * (x[s + lag] - mean);
  return sum / static_cast<double>(x.size());
}

}  // namespace

double statistical_inefficiency(std::span<const double> samples) {
  const std::size_t n = samples.size();
  if (n < 4) return 1.0;
  // A constant series (whose c0 is rounding noise about its rounded mean) has no correlation.
  const auto [low, high] = std::minmax_element(samples.begin(), samples.end());
  if (*low == *high) return 1.0;
  const double mean = mean_of(samples);
  const double c0 = autocovariance(samples, mean, 0);
  if (!(c0 > 0)) return 1.0;
  // Initial positive sequence: Γ_m = ρ(2m) + ρ(2m+1), kept while Γ_m > 0, each clipped to the
  // previous one (initial monotone sequence); then g = −1 + 2 Σ_m Γ_m (Geyer 1992, Eq. 3.3:
  // the sum of all ρ(t) from t = −∞ to ∞ is 2 Σ_m Γ_m − ρ(0)).
  double sum = 0;
  double previous = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; 2 * m + 1 < n; ++m) {
    const double pair =
        (autocovariance(samples, mean, 2 * m) + autocovariance(samples, mean, 2 * m + 1)) / c0;
    if (pair <= 0) break;
    const double monotone = std::min(pair, previous);
    sum += monotone;
    previous = monotone;
  }
  return std::max(1.0, 2.0 * sum - 1.0);
}

EffectiveEstimate effective_estimate(std::span<const double> samples) {
  EffectiveEstimate result;
  const std::size_t n = samples.size();
  if (n == 0) return result;
  result.estimate.mean = mean_of(samples);
  if (n < 2) return result;
  result.inefficiency = statistical_inefficiency(samples);
  result.independent_samples = static_cast<double>(n) / result.inefficiency;
  const double c0 = autocovariance(samples, result.estimate.mean, 0);
  // σ(x̄) = sqrt(g c0 / n); c0 with 1/(n − 1) so that white noise gives the textbook σ/√n.
  result.estimate.error = std::sqrt(result.inefficiency * c0 * static_cast<double>(n) /
                                    static_cast<double>(n - 1) / static_cast<double>(n));
  return result;
}

std::vector<Equilibration> equilibration_profile(std::span<const double> samples, std::size_t candidates,
                                                 std::size_t min_tail) {
  std::vector<Equilibration> profile;
  const std::size_t n = samples.size();
  if (n < min_tail || n < 2) return profile;
  const std::size_t stride = std::max<std::size_t>(1, n / std::max<std::size_t>(1, candidates));
  for (std::size_t start = 0; start + min_tail <= n; start += stride) {
    const std::span<const double> tail = samples.subspan(start);
    const double g = statistical_inefficiency(tail);
    // n_eff(t0) = (n − t0) / g(t0)
    profile.push_back({start, g, static_cast<double>(tail.size()) / g});
  }
  return profile;
}

Equilibration detect_equilibration(std::span<const double> samples, std::size_t candidates,
                                   std::size_t min_tail) {
  const std::vector<Equilibration> profile = equilibration_profile(samples, candidates, min_tail);
  if (profile.empty()) return Equilibration{0, 1, static_cast<double>(samples.size())};
  Equilibration best = profile.front();
  for (const Equilibration& e : profile)
    if (e.independent_samples > best.independent_samples) best = e;
  return best;
}

std::vector<double> batch_means(std::span<const double> samples, std::size_t batch) {
  std::vector<double> means(samples.size() / batch);
  for (std::size_t b = 0; b < means.size(); ++b) means[b] = mean_of(samples.subspan(b * batch, batch));
  return means;
}

std::size_t mser_start(std::span<const double> samples, std::size_t batch) {
  batch = std::max<std::size_t>(1, batch);
  const std::size_t batches = samples.size() / batch;
  if (batches < 4) return 0;
  const std::vector<double> means = batch_means(samples, batch);
  // Suffix sums give every tail's mean and variance in one pass from the end.
  std::size_t best_start = 0;
  double best = std::numeric_limits<double>::infinity();
  double sum = 0, sum_squares = 0;
  std::vector<double> statistic(batches, 0.0);
  for (std::size_t b = batches; b-- > 0;) {
    sum += means[b];
    sum_squares += means[b] * means[b];
    const double count = static_cast<double>(batches - b);
    // MSER(d) = Σ_{j≥d} (Y_j − Ȳ_d)² / (k − d)²  (k batches, Y the batch means)
    statistic[b] = (sum_squares - sum * sum / count) / (count * count);
  }
  for (std::size_t b = 0; b <= batches / 2; ++b) {
    if (statistic[b] < best) {
      best = statistic[b];
      best_start = b;
    }
  }
  return best_start * batch;
}

}  // namespace granular::engine::statistics
