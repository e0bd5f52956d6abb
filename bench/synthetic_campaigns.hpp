#pragma once
// Large synthetic campaigns for the read-path benchmark (bench/http_load.sh) and the campaign-
// page browser test: everything goes through the store's own API (create, claim, finish_run),
// so the rows, histograms and series are what a real service writes.
//
// The statistics follow the paper's constitutive laws with the runs' error bars as noise:
// μ = μc(μp) + a·I^α, φ = φc(S) − b·I^β, δZ = −K·S^(−1/2) + c·I^γ, δE_k ∝ I; the series (200
// samples to the run's strain) fluctuate around the mean; each run carries a 40-bin Γ̇ p.d.f.
// whose width grows as I decreases. About 8 % of runs end unconverged and 2 % unstable.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "store/store.hpp"
#include "sweeps/sweep_file.hpp"

namespace granular::bench {

using engine::Estimate;
using engine::RunResults;

struct Grid {
  int S_count = 0, I_count = 0, mu_p_count = 0;
  std::string name;
};

// The sweep of a synthetic campaign: what differs from the sweep file's defaults
// (sweeps::default_sweep_run(), served by `granular schema`), the rest left to them.
inline std::string sweep_text(const Grid& grid) {
  std::string S = "[", mu_p = "[";
  for (int k = 0; k < grid.S_count; ++k) S += (k ? ", " : "") + std::to_string(std::pow(10.0, 1.3 + 3.0 * k / std::max(1, grid.S_count - 1)));
  for (int k = 0; k < grid.mu_p_count; ++k) mu_p += (k ? ", " : "") + std::to_string(0.8 * k / std::max(1, grid.mu_p_count - 1));
  return R"({"name": ")" + grid.name + R"(", "grid": {"S": )" + S + R"(], "I": {"logspace": [1e-4, 0.2], "count": )" +
         std::to_string(grid.I_count) + R"(}, "mu_p": )" + mu_p +
         R"(]}, "system": {"grains": 1000, "height": 30, "seed": 3}, "convergence": {"rel_tol": 0.01}})";
}

inline RunResults synthetic_results(const engine::RunParameters& p, std::mt19937_64& random) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double S = p.point.stiffness, I = p.point.inertial_number, mu_p = p.point.friction;
  const auto estimate = [&](double mean, double relative_error) {
    const double error = std::abs(mean) * relative_error + 1e-6;
    return Estimate{mean + error * noise(random), error};
  };
  RunResults r;
  const double u = uniform(random);
  r.status = u < 0.02 ? engine::RunStatus::unstable
                      : u < 0.10 ? engine::RunStatus::unconverged : engine::RunStatus::converged;
  r.message = "synthetic";
  r.strain = r.status == engine::RunStatus::converged ? 2 + 10 * uniform(random) : p.convergence.max_strain;
  r.dt = 0.05 / std::sqrt(S);
  r.steps = static_cast<std::uint64_t>(r.strain / (I * r.dt));
  r.preparation_steps = 20000;
  r.wall_mass = 50;
  const double rel = r.status == engine::RunStatus::converged ? 0.01 : 0.03;
  const double mu_c = 0.1 + 0.27 * mu_p / (mu_p + 0.1);
  r.mu = estimate(mu_c + 0.7 * std::pow(I, 0.6), rel);
  r.mu_top = estimate(r.mu.mean, rel);
  r.mu_bot = estimate(r.mu.mean, rel);
  r.mu_bulk = estimate(r.mu.mean, rel);
  r.phi = estimate(0.83 - 0.1 / std::sqrt(S) - 0.1 * mu_p - 0.3 * std::pow(I, 0.7), rel / 10);
  r.I = estimate(I, rel);
  r.dZ = estimate(-2.0 / std::sqrt(S) + 4.0 * std::pow(I, 0.6), rel);
  r.Z = estimate((mu_p > 0 ? 3.0 : 4.0) + r.dZ.mean, rel / 10);
  r.Z_nr = estimate(r.Z.mean + 0.1, rel / 10);
  r.zeta = estimate(0.2 + I, rel);
  r.dEk = estimate(2.0 * I, rel);
  r.Ep = estimate(1.0 / S, rel);
  r.H = estimate(30, rel / 10);
  r.non_rattler_fraction = estimate(0.9, rel);
  r.dEp = 0.5 / S;
  r.dH = 0.01;
  r.dEg = 0.1 * I * I;
  r.dGamma = 0.3 * std::pow(I, -0.3);
  r.slip_bottom = r.slip_top = 0.01;
  r.wall_pressure_ratio = 1;
  r.energy_balance_residual = 1e-4;
  // |Γ̇ − γ̇|/γ̇ on 40 logarithmic bins from 1e-3 to 1e2, roughly exponential of width dGamma.
  for (int k = 0; k <= 40; ++k) r.gamma_pdf.edges.push_back(1e-3 * std::pow(1e5, k / 40.0));
  for (int k = 0; k < 40; ++k) {
    const double x = std::sqrt(r.gamma_pdf.edges[k] * r.gamma_pdf.edges[k + 1]);
    r.gamma_pdf.density.push_back(std::exp(-x / r.dGamma) / r.dGamma * (1 + 0.05 * noise(random)));
  }
  for (int k = 0; k < 200; ++k) {
    engine::Sample s;
    s.strain = r.strain * (k + 1) / 200;
    s.mu = r.mu.mean * (1 + 0.1 * noise(random));
    s.mu_bulk = s.mu;
    s.phi = r.phi.mean * (1 + 0.002 * noise(random));
    s.Z = r.Z.mean * (1 + 0.01 * noise(random));
    s.H = r.H.mean;
    s.Ek = r.dEk.mean * (1 + 0.1 * noise(random));
    s.Ep = r.Ep.mean;
    r.series.push_back(s);
  }
  return r;
}

// Creates the campaign and finishes every run of it with synthetic results; returns its id.
inline std::int64_t fill_synthetic_campaign(store::Store& store, const Grid& grid, std::mt19937_64& random) {
  auto spec = sweeps::parse_sweep(sweep_text(grid));
  auto created = store.create_campaign(spec.name, spec.definition, spec.runs);
  store::ClaimRequest claim;
  claim.worker = "synthetic";
  claim.campaign = created.id;
  while (auto run = store.claim_next_run(claim)) store.finish_run(run->lease, synthetic_results(run->parameters, random));
  return created.id;
}

}  // namespace granular::bench

