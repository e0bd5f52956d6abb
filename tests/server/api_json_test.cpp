// The run objects of /runs and /api/runs/{id} (server/http/api_json.cpp).
#include "server/http/api_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <span>
#include <tuple>
#include <vector>

#include "analysis/campaign_analysis.hpp"
#include "analysis/fit_curves.hpp"
#include "analysis/power_laws.hpp"
#include "engine/statistics/block_average.hpp"

#include "server/results_json.hpp"
#include "store/store.hpp"

namespace granular::server {
namespace {

// max_transient_strain 0 turns the truncation off; a run says so by name, finished or not
// (issue 21: the demo ran with it off and nothing on the run page said so).
TEST(ApiJson, EveryRunSaysWhetherItsSteadyStateTestWasOn) {
  store::RunRecord run;
  run.run_id = "1";
  run.parameters.convergence.transient_strain = 1;
  run.parameters.convergence.max_transient_strain = 0;
  EXPECT_EQ(run_json(run).at("steady_test"), false);  // pending: no statistics yet
  engine::RunResults measured;
  measured.status = engine::RunStatus::unconverged;
  measured.strain = 6;
  measured.measuring_start_strain = 1;
  run.state = store::RunState::unconverged;
  run.statistics = measured;
  EXPECT_EQ(run_json(run).at("steady_test"), false);
  run.parameters.convergence.max_transient_strain = 25;
  EXPECT_EQ(run_json(run).at("steady_test"), true);
}

// The run page draws the running mean of μ the server sends (issue 23: no statistics in the
// dashboard): each point is block_average of the μ samples from the steady start up to it.
TEST(ApiJson, RunningMeanIsTheEnginesBlockAverageOfEachPrefix) {
  store::RunRecord run;
  run.run_id = "1";
  run.parameters.convergence.transient_strain = 1;
  engine::RunResults measured;
  measured.status = engine::RunStatus::converged;
  measured.measuring_start_strain = 1.5;
  run.state = store::RunState::converged;
  run.statistics = measured;
  std::vector<engine::Sample> series;
  std::vector<double> steady;  // μ of the samples at strain ≥ 1.5
  for (int k = 0; k < 1000; ++k) {
    engine::Sample s;
    s.strain = 0.01 * k;
    s.mu = 0.3 + 0.02 * std::sin(0.37 * k) + 0.01 * std::cos(1.3 * k * k);
    if (s.strain >= 1.5) steady.push_back(s.mu);
    series.push_back(s);
  }
  const auto out = run_with_series_json(run, series);
  const auto& running = out.at("mu_running");
  ASSERT_EQ(running.at("strain").size(), running.at("mean").size());
  ASSERT_EQ(running.at("strain").size(), running.at("error").size());
  EXPECT_LE(running.at("strain").size(), 121u);
  EXPECT_GE(running.at("strain").size(), 100u);
  EXPECT_DOUBLE_EQ(running.at("from_strain").get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(running.at("strain").back().get<double>(), series.back().strain);  // ends at the whole series
  for (std::size_t i = 0; i < running.at("strain").size(); ++i) {
    const double strain = running.at("strain")[i].get<double>();
    // The prefix: every steady sample up to this strain.
    std::size_t end = 0;
    while (end < steady.size() && series[series.size() - steady.size() + end].strain <= strain) ++end;
    ASSERT_GE(end, kRunningMeanMinSamples);
    const engine::Estimate expected = engine::statistics::block_average(std::span<const double>(steady.data(), end));
    EXPECT_EQ(running.at("mean")[i].get<double>(), expected.mean) << i;
    EXPECT_EQ(running.at("error")[i].get<double>(), expected.error) << i;
  }
  // The series' keys are unchanged beside it.
  EXPECT_EQ(out.at("series").at("mu").size(), series.size());
}

// Every served fit curve is the fit's own model (power_laws.hpp, gamma_pdf_fit.hpp) with the
// served parameters, at each of its points, over the fitted range (issue 23: the dashboard
// draws the points and evaluates no model).
TEST(ApiJson, ServedFitCurvesAreTheFittedModelAtTheirPoints) {
  using analysis::Observation;
  const std::vector<double> I = {1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1};
  std::vector<Observation> mu, phi, dEk;
  for (std::size_t k = 0; k < I.size(); ++k) {
    const double wiggle = 1 + 0.01 * std::sin(3.0 * k);
    mu.push_back({I[k], (0.3 + 0.5 * std::pow(I[k], 0.6)) * wiggle, 0.002});
    phi.push_back({I[k], (0.82 - 0.3 * std::pow(I[k], 0.8)) * wiggle, 0.002});
    dEk.push_back({I[k], 2 * I[k] * wiggle, 0.02 * I[k]});
  }
  const analysis::OffsetPowerLawFit mu_fit = analysis::fit_offset_power_law(mu);
  const analysis::OffsetPowerLawFit phi_fit = analysis::fit_offset_power_law(phi);
  ASSERT_FALSE(mu_fit.fit.insufficient_data);
  ASSERT_FALSE(phi_fit.fit.insufficient_data);
  analysis::MuPAnalysis m;
  m.mu_global = {mu_fit.fit, mu_fit.offsets[0], mu_fit.amplitude, mu_fit.exponent};
  m.mu_collapse = {mu_fit.fit, {100}, {mu_fit.offsets[0]}, mu_fit.amplitude, mu_fit.exponent};
  m.phi_per_S.push_back({100, 7, {phi_fit.fit, phi_fit.offsets[0], {-phi_fit.amplitude.value, phi_fit.amplitude.error}, phi_fit.exponent}});
  m.dEk_vs_I = analysis::fit_power_law(dEk);
  ASSERT_FALSE(m.dEk_vs_I.fit.insufficient_data);
  engine::GammaHistogram histogram;
  for (int k = 0; k <= 40; ++k) histogram.edges.push_back(std::pow(10.0, -2 + 0.1 * k));
  for (int k = 0; k < 40; ++k) {
    const double x = std::log(std::sqrt(histogram.edges[k] * histogram.edges[k + 1]));
    histogram.density.push_back(0.8 * std::exp(-0.3 * x * x) / std::pow(1 + 0.5 * std::abs(x), 2.0) * (1 + 0.02 * std::sin(k)));
  }
  m.gamma_pdf.push_back({100, 0.01, 0, analysis::fit_gamma_pdf(histogram), {}});
  ASSERT_FALSE(m.gamma_pdf[0].fit.fit.insufficient_data);
  analysis::CampaignAnalysis campaign;
  campaign.by_mu_p.push_back(m);
  const nlohmann::json fits = fits_json(campaign).at("by_mu_p").at(0);

  // The curve's points, checked against model(x) with the parameters served beside it.
  const auto expect_model = [](const nlohmann::json& curve, double x_min, double x_max, std::size_t points,
                               const auto& model, const char* what) {
    const auto& x = curve.at("x");
    const auto& y = curve.at("y");
    ASSERT_EQ(x.size(), points) << what;
    ASSERT_EQ(y.size(), points) << what;
    EXPECT_DOUBLE_EQ(x.front().get<double>(), x_min) << what;
    EXPECT_DOUBLE_EQ(x.back().get<double>(), x_max) << what;
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(y[i].get<double>(), model(x[i].get<double>())) << what << " at " << i;
      if (i > 0) {
        EXPECT_GT(x[i].get<double>(), x[i - 1].get<double>()) << what;
      }
    }
  };
  const auto p = [](const nlohmann::json& fit, const char* key) { return fit.at(key).get<double>(); };
  // Over I: every fit's curve against the model with its served parameters.
  const auto& global = fits.at("mu_I").at("global");
  const auto& collapse = fits.at("mu_I").at("collapse");
  const auto& phi_S = fits.at("phi_I").at("per_S").at(0);
  const auto& dEk_fit = fits.at("dEk_I").at("global");
  using analysis::offset_power_law_model;
  const std::vector<std::tuple<const char*, nlohmann::json, std::function<double(double)>>> over_I = {
      {"mu_I.global.curve", global.at("curve"),
       [&](double x) { return offset_power_law_model(p(global, "mu_c"), p(global, "a"), p(global, "alpha"), x); }},
      {"mu_I.global.excess_curve", global.at("excess_curve"),
       [&](double x) { return offset_power_law_model(0, p(global, "a"), p(global, "alpha"), x); }},
      {"mu_I.collapse.excess_curve", collapse.at("excess_curve"),
       [&](double x) { return offset_power_law_model(0, p(collapse, "a"), p(collapse, "alpha"), x); }},
      {"phi_I.per_S.curve", phi_S.at("curve"),
       [&](double x) { return offset_power_law_model(p(phi_S, "phi_c"), -p(phi_S, "b"), p(phi_S, "beta"), x); }},
      {"phi_I.per_S.excess_curve", phi_S.at("excess_curve"),
       [&](double x) { return offset_power_law_model(0, p(phi_S, "b"), p(phi_S, "beta"), x); }},
      {"dEk_I.global.curve", dEk_fit.at("curve"),
       [&](double x) { return analysis::power_law_model(p(dEk_fit, "prefactor"), p(dEk_fit, "exponent"), x); }},
  };
  for (const auto& [what, curve, model] : over_I)
    expect_model(curve, I.front(), I.back(), analysis::kCurvePoints, model, what);
  const auto& gamma = fits.at("gamma_pdf").at(0);
  const analysis::GammaPdfParameters gp{p(gamma, "A"), p(gamma, "B"), p(gamma, "C"), p(gamma, "a"), p(gamma, "b")};
  const double r_min = std::sqrt(histogram.edges[0] * histogram.edges[1]);
  const double r_max = std::sqrt(histogram.edges[39] * histogram.edges[40]);
  const auto& gamma_curve = gamma.at("curve");
  ASSERT_EQ(gamma_curve.at("x").size(), std::size_t(analysis::kGammaPdfCurvePoints));
  EXPECT_NEAR(gamma_curve.at("x").front().get<double>(), r_min, 1e-12 * r_min);
  EXPECT_NEAR(gamma_curve.at("x").back().get<double>(), r_max, 1e-12 * r_max);
  for (std::size_t i = 0; i < gamma_curve.at("x").size(); ++i) {
    const double r = gamma_curve.at("x")[i].get<double>();
    EXPECT_EQ(gamma_curve.at("y")[i].get<double>(), analysis::gamma_pdf_model(gp, std::log(r))) << i;
  }
  // An insufficient fit keeps its keys and has an empty curve.
  const auto& dZ0 = fits.at("dZ_I").at("dZ0_vs_S");
  EXPECT_TRUE(dZ0.at("insufficient_data").get<bool>());
  EXPECT_TRUE(dZ0.at("curve").at("x").empty());
  EXPECT_TRUE(dZ0.at("curve").at("y").empty());
}

}  // namespace
}  // namespace granular::server
