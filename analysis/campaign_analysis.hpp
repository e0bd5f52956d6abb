#pragma once
// The analysis of a campaign: for every μp, the paper's fits (Figs. 1–4) and crossovers (Fig. 5)
// from the finished runs, each parameter as value ± standard error. Pure: plain structs in and out.
//
// Which runs enter: status "converged", "unconverged" (an unconverged run keeps honest block-
// averaging errors, only larger) or "overlap_bound" (stopped at the linear law's validity bound:
// what it measured before is a steady window with its own errors), and only when its flow was
// simple shear (simple_shear.hpp: something measured, the walls agree, the bulk not localized).
// Finished runs that fail either test are listed in `excluded` with the reason; unfinished ones
// ("pending", "running", "cancelled") are only counted.
// Weighted fits use 1/σ² from the runs' errors; a run whose error is zero or non-finite is left
// out of that fit (counted in FitStatus::n_excluded). See fit_types.hpp for the error scaling.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/results.hpp"
#include "analysis/counting_rules.hpp"
#include "analysis/crossovers.hpp"
#include "analysis/fit_types.hpp"
#include "analysis/gamma_pdf_fit.hpp"
#include "analysis/power_laws.hpp"
#include "analysis/run_point.hpp"
#include "analysis/simple_shear.hpp"

namespace granular::analysis {

// μ(I) = μc + a·I^α (paper Fig. 1).
struct MuFit {
  FitStatus fit;
  Parameter mu_c, a, alpha;
};

// The collapse: one μc per S, a and α shared by every S (the paper's Fig. 1a reduces μ − μc(S)).
struct MuCollapseFit {
  FitStatus fit;
  std::vector<double> S;          // the S values that entered, ascending
  std::vector<Parameter> mu_c;    // μc at each of them
  Parameter a, alpha;
};

// φc − φ = b·I^β (paper Fig. 2).
struct PhiFit {
  FitStatus fit;
  Parameter phi_c, b, beta;
};

// δZ(I) = δZ0 + c·I^γ (paper Fig. 4a).
struct DeltaZFit {
  FitStatus fit;
  Parameter dZ0, c, gamma;
};

template <class Fit>
struct AtS {
  double S = 0;
  int n_runs = 0;  // usable runs at this S
  Fit fit;
};

struct RunGammaPdfFit {
  double S = 0, I = 0;
  double I_error = 0;  // the run's measured I and its standard error
  GammaPdfFit fit;
  TailWeight tail;  // the weight beyond 3σ_core that the tails line compares with a Gaussian's
  double I_target = 0;  // the run's target I
};

struct Crossovers {
  CrossoverLine isostatic;            // δZ = 0
  CrossoverLine kinetic_potential;    // δE_k = δE_p
  CrossoverLine potential_geometric;  // δE_p = δE_g
  CrossoverLine gamma_tails;          // Γ̇ tails: weight beyond 3σ_core = twice a Gaussian's
  CrossoverLine mu_doubling;          // μ = 2μc
};

// A finished run left out of the fits and crossovers, and why (simple_shear.hpp).
struct ExcludedRun {
  std::string run_id;
  double S = 0, I = 0, I_target = 0, mu_p = 0;  // I: the measured one (NaN when nothing was measured)
  std::string status;
  Exclusion exclusion;
};

// The δZ(I) fits of one counting rule: δZ = δZ0 + c·I^γ per S, and −δZ0 = K·S^p across S.
struct DeltaZByCount {
  std::string count;  // the statistic's key (CountingRule::key)
  std::vector<AtS<DeltaZFit>> per_S;
  PowerLawFit minus_dZ0_vs_S;
};

struct MuPAnalysis {
  double mu_p = 0;
  int n_runs = 0;     // runs of this μp
  int n_usable = 0;   // of which entered the fits: a measuring status and simple shear
  int n_excluded = 0; // of which finished but left out (listed in CampaignAnalysis::excluded)
  std::vector<double> S_values;  // distinct S among the usable runs, ascending

  MuFit mu_global;               // one μc, a, α over all S
  MuCollapseFit mu_collapse;     // μc(S) with shared a, α
  std::vector<AtS<MuFit>> mu_per_S;     // μc(S) (Fig. 1b) from independent per-S fits
  std::vector<AtS<PhiFit>> phi_per_S;   // φc(S) (Fig. 2b)
  PowerLawFit dEk_vs_I;                 // δE_k = c·I^p over all S (Fig. 3 inset; paper p = 1)
  // δZ = δZ0 + c·I^γ per S and −δZ0 = K·S^p (Fig. 4b; paper p = −1/2), by the count fit_count().
  std::vector<AtS<DeltaZFit>> dZ_per_S;
  PowerLawFit minus_dZ0_vs_S;
  // The same two fits for each counting rule of kCountingRules, in its order: how much δZ0(S)
  // depends on which grains are counted (docs/results/counting.md).
  std::vector<DeltaZByCount> dZ_by_count;
  std::vector<RunGammaPdfFit> gamma_pdf; // per run with a histogram (Fig. 3)
  Crossovers crossovers;
};

struct CampaignAnalysis {
  std::vector<MuPAnalysis> by_mu_p;  // ascending μp
  int n_runs = 0;
  int n_skipped = 0;  // runs whose status keeps them out (unfinished, unstable, failed)
  // Every finished run left out (status or flow), by μp, S and target I: what the fits did not see.
  std::vector<ExcludedRun> excluded;
};

// True for the run statuses whose statistics may enter the fits (measuring_status): converged,
// unconverged, overlap_bound. The flow must also be simple shear (simple_shear_exclusion).
bool usable_status(const std::string& status);

// One μp's runs (all with that μp); runs with another status are counted and skipped.
MuPAnalysis analyse_mu_p(double mu_p, const std::vector<RunPoint>& runs);

// Groups the runs by μp and S (relative tolerance 1e-9) and analyses each μp.
CampaignAnalysis analyse_campaign(const std::vector<RunPoint>& runs);

}  // namespace granular::analysis
