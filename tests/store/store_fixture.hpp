#pragma once
// Shared by the store tests: a fresh database file per test, a controllable clock, and
// parameters / results with every field distinct.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/cost.hpp"
#include "engine/parameters.hpp"
#include "engine/results.hpp"
#include "store/store.hpp"

namespace granular::store::testing {

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = std::filesystem::temp_directory_path() /
                 ("granular-store-" + std::to_string(::getpid()) + "-" + info->test_suite_name() +
                  "-" + info->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
    path_ = (directory_ / "test.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }

  // A clock the test moves by hand (Unix ms), and a cost to order claims by: the particle-steps
  // to max_strain (what sweeps::scheduling_cost gives).
  StoreOptions options() {
    StoreOptions options;
    options.clock = [now = now_] { return now->load(); };
    options.run_cost = [](const engine::RunParameters& p) { return engine::shear_particle_steps(p, p.convergence.max_strain); };
    return options;
  }
  Store open() { return Store::open(path_, options()); }
  void advance_clock(std::int64_t ms) { *now_ += ms; }

  std::filesystem::path directory_;
  std::string path_;
  std::shared_ptr<std::atomic<std::int64_t>> now_ =
      std::make_shared<std::atomic<std::int64_t>>(1'800'000'000'000);
};

inline engine::RunParameters point(double S, double I, double mu_p, double max_strain = 20) {
  engine::RunParameters parameters;
  parameters.point = {S, I, mu_p};
  parameters.system.grains = 500;
  parameters.system.height = 25;
  parameters.convergence.max_strain = max_strain;
  return parameters;
}

inline std::uint64_t bits(double value) { return std::bit_cast<std::uint64_t>(value); }

// Results whose every double is different and drawn from all of the number line, plus the
// values a naive store loses: −0, ±inf, NaN with a sign and a payload.
inline engine::RunResults distinct_results(std::uint64_t seed, std::size_t samples = 7) {
  std::mt19937_64 random(seed);
  auto any = [&] {
    std::uniform_real_distribution<double> uniform(-1e3, 1e3);
    return uniform(random);
  };
  auto estimate = [&] { return engine::Estimate{any(), std::abs(any()) * 1e-6}; };
  engine::RunResults r;
  r.status = engine::RunStatus::converged;
  r.message = "converged: rel. error of mu 0.0093 < 0.01 at strain 12.5";
  r.strain = any();
  r.steps = random();  // the full uint64 range
  r.preparation_steps = random();
  r.dt = any();
  r.wall_mass = any();
  r.mu = estimate();
  r.mu_top = estimate();
  r.mu_bot = estimate();
  r.mu_bulk = estimate();
  r.phi = estimate();
  r.I = estimate();
  r.Z = estimate();
  r.Z_nr = estimate();
  r.zeta = {-0.0, 0.0};
  r.dZ = estimate();
  r.dEk = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  r.Ep = estimate();
  r.H = {std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max()};
  r.dEp = any();
  r.dH = std::bit_cast<double>(std::uint64_t{0xfff8000000000000});  // −NaN, what 0/0 gives on x86
  r.dEg = std::bit_cast<double>(std::uint64_t{0x7ff4000000000123});  // NaN with a payload
  r.dGamma = 3.0;                                                     // integral-valued
  r.slip_bottom = any();
  r.slip_top = any();
  r.wall_pressure_ratio = any();
  r.energy_balance_residual = any();
  r.measuring_start_strain = any();
  r.dEp_err = any();
  r.dH_err = any();
  r.wall_imbalance = any();
  r.wall_imbalance_err = any();
  r.overlap_max = any();
  r.overlap_mean = any();
  r.I_lower = estimate();
  r.I_upper = estimate();
  for (int k = 0; k <= 5; ++k) r.gamma_pdf.edges.push_back(any());
  for (int k = 0; k < 5; ++k) r.gamma_pdf.density.push_back(any());
  for (std::size_t k = 0; k < samples; ++k)
    r.series.push_back({any(), any(), any(), any(), any(), any(), any(), any()});
  return r;
}

inline std::vector<std::uint64_t> all_bits(const engine::RunResults& r) {
  std::vector<std::uint64_t> out = {bits(r.strain), r.steps, r.preparation_steps, bits(r.dt),
                                    bits(r.wall_mass)};
  for (const auto* e : {&r.mu, &r.mu_top, &r.mu_bot, &r.mu_bulk, &r.phi, &r.I, &r.Z, &r.Z_nr,
                        &r.zeta, &r.dZ, &r.dEk, &r.Ep, &r.H, &r.I_lower, &r.I_upper}) {
    out.push_back(bits(e->mean));
    out.push_back(bits(e->error));
  }
  for (double v : {r.dEp, r.dH, r.dEg, r.dGamma, r.slip_bottom, r.slip_top, r.wall_pressure_ratio,
                   r.energy_balance_residual, r.measuring_start_strain, r.dEp_err, r.dH_err,
                   r.wall_imbalance, r.wall_imbalance_err, r.overlap_max, r.overlap_mean})
    out.push_back(bits(v));
  out.push_back(0xed9e5);  // separator: edges
  for (double v : r.gamma_pdf.edges) out.push_back(bits(v));
  out.push_back(0xde5);  // separator: densities
  for (double v : r.gamma_pdf.density) out.push_back(bits(v));
  out.push_back(0x5e7);  // separator: series
  for (const auto& s : r.series)
    for (double v : {s.strain, s.mu, s.mu_bulk, s.phi, s.Z, s.H, s.Ek, s.Ep}) out.push_back(bits(v));
  return out;
}

// Claims the campaign's next run, saves an end state (`fill` repeated) at `strain` and finishes
// it with `status`, as a run that keeps its last state ends; returns its id ("" if none ready).
inline std::string finish_next_with_end_state(Store& store, std::int64_t campaign,
                                              engine::RunStatus status, double strain,
                                              std::byte fill = std::byte{1}) {
  auto claimed = store.claim_next_run({"w", {}, campaign});
  EXPECT_TRUE(claimed);
  if (!claimed) return "";
  const std::vector<std::byte> end_state(8, fill);
  EXPECT_EQ(store.save_checkpoint(claimed->lease, strain, end_state), WriteOutcome::stored);
  auto results = distinct_results(3);
  results.status = status;
  EXPECT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
  return claimed->lease.run_id;
}

}  // namespace granular::store::testing
