// The HTTP API against a real SQLite file and a real cpp-httplib server on loopback.
#include "server/http/api.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <thread>

#include "analysis/store_reader.hpp"
#include "api_server.hpp"
#include "engine/simulation.hpp"
#include "server/http/api_json.hpp"
#include "server/run_parameters_json.hpp"
#include "sweeps/rate_probe.hpp"

namespace granular::server {
namespace {

using nlohmann::json;
using testing::ApiTest;
using testing::kSweep;

TEST_F(ApiTest, CreatesListsAndDescribesACampaign) {
  json created = post("/api/campaigns", kSweep, 201);
  EXPECT_EQ(created["runs"], 2);
  json list = get("/api/campaigns");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["name"], "tiny");
  EXPECT_EQ(list[0]["progress"]["total"], 2);
  EXPECT_EQ(list[0]["progress"]["pending"], 2);
  json campaign = get("/api/campaigns/" + created["id"].dump());
  EXPECT_EQ(campaign["definition"]["system"]["grains"], 60);
  json runs = get("/api/campaigns/tiny/runs");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["status"], "pending");
  // Posting the same sweep again resumes it (200, same id).
  json again = post("/api/campaigns", kSweep, 200);
  EXPECT_EQ(again["id"], created["id"]);
}

// The estimate names its calibration: a request never probes, so a fresh store's is the
// compiled-in one; once the store holds a probe of this machine, the estimate uses it.
TEST_F(ApiTest, TheEstimateSaysWhichCalibrationItUsed) {
  json created = post("/api/campaigns", kSweep, 201);
  EXPECT_EQ(created["estimate"]["calibration"]["source"]["text"], "compiled-in");
  store::RateProbeRecord probe{sweeps::this_machine(), 0, {}};
  for (const auto& scene : sweeps::rate_probe_scenes())
    probe.measurements.push_back({scene.point.friction, scene.point.stiffness, scene.point.inertial_number,
                                  scene.system.grains, 1e8, 1.0, 1.0});
  writer_->with([&](store::Store& s) { s.record_rate_probe(probe); });
  json again = post("/api/campaigns", kSweep, 200);
  const json& source = again["estimate"]["calibration"]["source"];
  EXPECT_EQ(source["frictionless"], "probe") << source;
  EXPECT_EQ(again["estimate"]["calibration"]["frictional_rate"], 1e8);
}

TEST_F(ApiTest, BadSweepIs400WithThePath) {
  json error = post("/api/campaigns", R"({"grid": {"S": [100, -5]}})", 400);
  EXPECT_EQ(error["path"], "/grid/S/1");
  EXPECT_NE(error["error"].get<std::string>().find("must be in [1, 1e+07]"), std::string::npos);
  json typo = post("/api/campaigns", R"({"grid": {"S": [100]}, "sytem": {}})", 400);
  EXPECT_NE(typo["error"].get<std::string>().find("did you mean"), std::string::npos);
  json not_json = post("/api/campaigns", "{", 400);
  EXPECT_TRUE(not_json.contains("error"));
}

TEST_F(ApiTest, UnknownIdsAre404AndBigBodiesAre413) {
  get("/api/campaigns/99", 404);
  get("/api/campaigns/nope/runs", 404);
  get("/api/runs/0123abcd", 404);
  post("/api/campaigns/99/cancel", "{}", 404);
  auto result = client_->Post("/api/campaigns", std::string(2 << 20, ' '), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 413);
}

TEST_F(ApiTest, StaticFilesOnlyFromWeb) {
  auto index = client_->Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  for (const char* path : {"/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/..%2fCMakeLists.txt"}) {
    auto result = client_->Get(path);
    if (result) {
      EXPECT_NE(result->status, 200) << path;
    }
  }
}

TEST_F(ApiTest, TokenGuardsEveryApiRouteButHealth) {
  shutdown();
  start("s3cret");
  EXPECT_EQ(client_->Get("/api/health")->status, 200);
  EXPECT_EQ(client_->Get("/api/campaigns")->status, 401);
  EXPECT_EQ(client_->Post("/api/work/lease", "{}", "application/json")->status, 401);
  headers_ = {{"Authorization", "Bearer wrong"}};
  EXPECT_EQ(client_->Get("/api/campaigns", headers_)->status, 401);
  headers_ = {{"Authorization", "Bearer s3cret"}};
  EXPECT_EQ(client_->Get("/api/campaigns", headers_)->status, 200);
}

TEST_F(ApiTest, CancelAndExtend) {
  json created = post("/api/campaigns", kSweep, 201);
  std::string id = created["id"].dump();
  json cancelled = post("/api/campaigns/" + id + "/cancel", "{}", 200);
  EXPECT_EQ(cancelled["cancelled_runs"], 2);
  EXPECT_EQ(get("/api/campaigns/" + id)["progress"]["cancelled"], 2);
  json bad = post("/api/campaigns/" + id + "/extend", R"({"max_strain": -1})", 400);
  EXPECT_EQ(bad["path"], "/max_strain");
}

TEST_F(ApiTest, PostRoutesTakeACampaignNameAsGetDoes) {
  json created = post("/api/campaigns", kSweep, 201);
  EXPECT_EQ(post("/api/campaigns/tiny/extend", R"({"max_strain": 2})", 200)["id"], created["id"]);
  EXPECT_EQ(post("/api/campaigns/tiny/retry", "{}", 200)["id"], created["id"]);
  EXPECT_EQ(post("/api/campaigns/tiny/cancel", "{}", 200)["id"], created["id"]);
  EXPECT_EQ(post("/api/campaigns/tiny/resume", "{}", 200)["id"], created["id"]);
  post("/api/campaigns/nope/cancel", "{}", 404);
}

// The worker protocol end to end with a real (tiny) simulation: lease, checkpoint, result;
// results sent twice change nothing; a stale lease is refused.
TEST_F(ApiTest, WorkerProtocolLeaseCheckpointResult) {
  post("/api/campaigns", kSweep, 201);
  json lease = post("/api/work/lease", R"({"worker": "test"})", 200);
  std::string run_id = lease["run_id"];
  std::string lease_id = lease["lease_id"].dump();
  EXPECT_FALSE(lease["has_checkpoint"].get<bool>());
  engine::RunParameters parameters = run_parameters_from_json(lease["parameters"]);
  EXPECT_EQ(parameters.system.grains, 60);
  // The worker's own provenance record; one with a lease that is not the run's is refused.
  const std::string record = R"({"note": "started", "host": "node7", "code_version": "v9", "compiler_flags": "-O3",
                                 "seed": 1})";
  EXPECT_EQ(post("/api/work/" + run_id + "/provenance?lease=" + lease_id, record, 200)["outcome"], "stored");
  EXPECT_EQ(post("/api/work/" + run_id + "/provenance?lease=" + lease_id + "7", record, 200)["outcome"], "stale_lease");
  post("/api/work/" + run_id + "/provenance?lease=" + lease_id, R"({"note": "started"})", 400);
  json provenance = get("/api/runs/" + run_id)["provenance"];
  ASSERT_EQ(provenance.size(), 1u) << provenance.dump();
  EXPECT_EQ(provenance[0]["host"], "node7");
  EXPECT_EQ(provenance[0]["code_version"], "v9");
  EXPECT_EQ(provenance[0]["note"], "started");

  engine::Simulation simulation(parameters);
  simulation.advance(3000);
  std::vector<std::byte> state = simulation.checkpoint();
  std::string blob(reinterpret_cast<const char*>(state.data()), state.size());
  std::string strain = std::to_string(simulation.progress().strain + 1e-9);
  auto saved = client_->Post(("/api/work/" + run_id + "/checkpoint?lease=" + lease_id + "&strain=" + strain).c_str(),
                             headers_, blob, "application/octet-stream");
  ASSERT_TRUE(saved);
  EXPECT_EQ(saved->status, 200) << saved->body;
  EXPECT_EQ(json::parse(saved->body)["outcome"], "stored");
  auto fetched = client_->Get(("/api/work/" + run_id + "/checkpoint").c_str(), headers_);
  ASSERT_TRUE(fetched);
  EXPECT_EQ(fetched->body, blob);
  // A worker that sends no CPU time (an older build): the run's stays unmeasured.
  EXPECT_TRUE(get("/api/runs/" + run_id).at("cpu_seconds").is_null());
  // Garbage is not a checkpoint.
  auto garbage = client_->Post(("/api/work/" + run_id + "/checkpoint?lease=" + lease_id + "&strain=99").c_str(),
                               headers_, std::string("not a checkpoint"), "application/octet-stream");
  ASSERT_TRUE(garbage);
  EXPECT_EQ(garbage->status, 400);

  while (!simulation.done()) simulation.advance(100000);
  std::vector<std::byte> final_state = simulation.checkpoint();
  std::string final_blob(reinterpret_cast<const char*>(final_state.data()), final_state.size());
  std::string result_path = "/api/work/" + run_id + "/result?lease=" + lease_id;
  // A CPU time that is not a number >= 0 is refused before anything is stored.
  for (const char* bad : {"-1", "abc", "nan", "2s"}) {
    auto refused = client_->Post((result_path + "&cpu_seconds=" + bad).c_str(), headers_,
                                 final_blob, "application/octet-stream");
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400) << bad;
  }
  result_path += "&cpu_seconds=2.5";
  auto first = client_->Post(result_path.c_str(), headers_, final_blob, "application/octet-stream");
  ASSERT_TRUE(first);
  EXPECT_EQ(json::parse(first->body)["outcome"], "stored");
  auto second = client_->Post(result_path.c_str(), headers_, final_blob, "application/octet-stream");
  ASSERT_TRUE(second);
  EXPECT_EQ(json::parse(second->body)["outcome"], "duplicate");
  auto stale = client_->Post(("/api/work/" + run_id + "/result?lease=" + std::to_string(std::stoll(lease_id) + 7)).c_str(),
                             headers_, final_blob, "application/octet-stream");
  ASSERT_TRUE(stale);
  EXPECT_NE(json::parse(stale->body)["outcome"], "stored");

  // The stored statistics are the simulation's, bit for bit.
  json run = get("/api/runs/" + run_id);
  engine::RunResults expected = simulation.results();
  EXPECT_EQ(run["mu"].get<double>(), expected.mu.mean);
  EXPECT_EQ(run["status"], engine::to_string(expected.status));
  EXPECT_FALSE(run["series"]["strain"].empty());
  EXPECT_EQ(run["cpu_seconds"].get<double>(), 2.5);  // once: the duplicate added nothing
  // The campaign's spent core-hours are that measured CPU time, priced on the store's calibration
  // (computed off the request path: a later poll has them).
  json campaign;
  for (int k = 0; k < 100; ++k) {
    campaign = get("/api/campaigns/tiny");
    if (campaign["core_hours_spent_measured_runs"] == 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(campaign["core_hours_spent_measured_runs"], 1) << campaign.dump();
  EXPECT_GE(campaign["core_hours_spent"].get<double>(), 2.5 / 3600);
  EXPECT_TRUE(campaign["calibration"]["text"].is_string()) << campaign.dump();
  EXPECT_DOUBLE_EQ(campaign["cpu_hours"].get<double>(), 2.5 / 3600);
  EXPECT_DOUBLE_EQ(get("/api/campaigns")[0]["cpu_hours"].get<double>(), 2.5 / 3600);
}

TEST_F(ApiTest, FitsAndCrossoversAnswerWithInsufficientDataOnATinyCampaign) {
  json created = post("/api/campaigns", kSweep, 201);
  json fits = get("/api/campaigns/" + created["id"].dump() + "/fits");
  ASSERT_EQ(fits["by_mu_p"].size(), 0u);  // nothing finished yet
  json crossovers = get("/api/campaigns/" + created["id"].dump() + "/crossovers");
  EXPECT_TRUE(crossovers["by_mu_p"].is_array());
}

// --- the read path: conditional reads, bulk histograms, the cached analysis --------------------

// A result with statistics near μ(I) = 0.3 + I^0.5 and a 4-bin Γ̇ histogram.
engine::RunResults result_for(const engine::RunParameters& parameters, double shift) {
  const double I = parameters.point.inertial_number;
  engine::RunResults r;
  r.status = engine::RunStatus::converged;
  r.strain = 1;
  r.mu = {0.3 + std::sqrt(I) + shift, 0.01};
  r.phi = {0.8 - 0.3 * I, 0.001};
  r.I = {I, 0.001};
  r.dZ = {0.1 + I, 0.01};
  r.dZ_bulk = {0.05 + I, 0.01};
  r.dZ_backbone = {I, 0.01};
  r.dEk = {2 * I, 0.01};
  r.dEp = 0.1;
  r.dEg = 0.01;
  r.dGamma = 1 / I;
  r.gamma_pdf = {{0.01, 0.1, 1, 10, 100}, {1 + shift, 0.5, 0.1, 0.01}};
  for (int k = 0; k < 5; ++k) r.series.push_back({0.2 * k, 0.4, 0.4, 0.8, 4, 8, 0.1, 0.2});
  return r;
}

class ApiReadPath : public ApiTest {
 protected:
  // A conditional GET: status, body and ETag.
  httplib::Result get_if(const std::string& path, const std::string& etag) {
    httplib::Headers headers = headers_;
    if (!etag.empty()) headers.emplace("If-None-Match", etag);
    return client_->Get(path.c_str(), headers);
  }
  // Claims and finishes the next run of `campaign` through the writer; returns its id.
  std::string finish_next(std::int64_t campaign, double shift) {
    return writer_->with([&](store::Store& s) {
      auto claimed = s.claim_next_run({"test", {}, campaign});
      EXPECT_TRUE(claimed);
      EXPECT_EQ(s.finish_run(claimed->lease, result_for(claimed->parameters, shift)), store::WriteOutcome::stored);
      return claimed->lease.run_id;
    });
  }
};

const char* kFourRuns = R"({"name": "four", "grid": {"S": [1000], "I": [0.01, 0.02, 0.05, 0.1], "mu_p": [0.4]},
  "system": {"grains": 60, "height": 8, "bulk_margin": 2}})";

TEST_F(ApiReadPath, UnchangedAnswersAre304WithoutABodyAndChangesAreSeen) {
  const std::int64_t id = post("/api/campaigns", kFourRuns, 201)["id"];
  const std::string base = "/api/campaigns/" + std::to_string(id);
  finish_next(id, 0);
  finish_next(id, 0);

  std::map<std::string, std::string> etags;
  for (const std::string route : {"", "/runs", "/fits", "/crossovers", "/gamma_pdfs"}) {
    auto first = get_if(base + route, "");
    ASSERT_TRUE(first);
    ASSERT_EQ(first->status, 200) << route;
    ASSERT_FALSE(first->get_header_value("ETag").empty()) << route;
    etags[route] = first->get_header_value("ETag");
    auto again = get_if(base + route, etags[route]);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304) << route;
    EXPECT_TRUE(again->body.empty()) << route;
    EXPECT_EQ(again->get_header_value("ETag"), etags[route]) << route;
    EXPECT_EQ(first->get_header_value_count("ETag"), 1u) << route;
    // A tag from elsewhere, or none, gets the body.
    EXPECT_EQ(get_if(base + route, "\"other\"")->status, 200) << route;
  }
  auto list = get_if("/api/campaigns", "");
  EXPECT_EQ(get_if("/api/campaigns", list->get_header_value("ETag"))->status, 304);

  // A checkpoint changes the runs (strain) and the campaign, not what the analysis reads.
  std::optional<store::LeaseRef> lease;
  writer_->with([&](store::Store& s) {
    auto claimed = s.claim_next_run({"test", {}, id});
    ASSERT_TRUE(claimed);
    lease = claimed->lease;
    const std::vector<std::byte> blob(8, std::byte{1});
    s.save_checkpoint(claimed->lease, 0.5, blob);
  });
  EXPECT_EQ(get_if(base, etags[""])->status, 200);
  EXPECT_EQ(get_if(base + "/runs", etags["/runs"])->status, 200);
  // (The claim changed a run's state, which the analysis reads: fits move too.)
  auto fits_after_claim = get_if(base + "/fits", etags["/fits"]);
  EXPECT_EQ(fits_after_claim->status, 200);
  const std::string fits_tag = fits_after_claim->get_header_value("ETag");
  const std::string runs_tag = get_if(base + "/runs", "")->get_header_value("ETag");
  writer_->with([&](store::Store& s) {
    ASSERT_TRUE(lease);
    const std::vector<std::byte> blob(8, std::byte{2});
    s.save_checkpoint(*lease, 0.7, blob);
  });
  EXPECT_EQ(get_if(base + "/runs", runs_tag)->status, 200);
  EXPECT_EQ(get_if(base + "/fits", fits_tag)->status, 304);

  // A result changes everything the page shows.
  const json before = json::parse(get_if(base, "")->body);
  finish_next(id, 0);
  const json after = json::parse(get_if(base, "")->body);
  EXPECT_GT(after["revision"].get<std::int64_t>(), before["revision"].get<std::int64_t>());
  EXPECT_GT(after["results_revision"].get<std::int64_t>(), before["results_revision"].get<std::int64_t>());
  EXPECT_EQ(get_if(base + "/fits", fits_tag)->status, 200);
  EXPECT_EQ(json::parse(get_if(base + "/gamma_pdfs", etags["/gamma_pdfs"])->body)["gamma_pdfs"].size(), 3u);
}

TEST_F(ApiReadPath, RunsWithFieldsAreTheFullRunsCutToThoseKeys) {
  const std::int64_t id = post("/api/campaigns", kFourRuns, 201)["id"];
  const std::string base = "/api/campaigns/" + std::to_string(id);
  finish_next(id, 0);
  finish_next(id, 0.01);
  const json full = get(base + "/runs");
  ASSERT_EQ(full.size(), 4u);
  // In any order, repeated: the same set of keys, sorted. (A key no run can have is a 400:
  // ApiInput.UnknownKeysAndQueryValuesAre400WithADidYouMean.)
  auto cut = get_if(base + "/runs?fields=mu,status,run_id,mu", "");
  ASSERT_TRUE(cut);
  ASSERT_EQ(cut->status, 200);
  const json runs = json::parse(cut->body);
  ASSERT_EQ(runs.size(), full.size());
  int finished = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    EXPECT_EQ(runs[k]["run_id"], full[k]["run_id"]);
    EXPECT_EQ(runs[k]["status"], full[k]["status"]);
    EXPECT_EQ(runs[k].contains("mu"), full[k].contains("mu"));
    if (full[k].contains("mu")) {
      EXPECT_EQ(runs[k]["mu"], full[k]["mu"]);
    }
    EXPECT_LE(runs[k].size(), 3u) << runs[k].dump();
    if (full[k]["status"] != "pending") ++finished;
  }
  EXPECT_EQ(finished, 2);
  // Its own tag: 304 for the same keys in another order, not for the full list or other keys.
  const std::string tag = cut->get_header_value("ETag");
  EXPECT_EQ(get_if(base + "/runs?fields=run_id,status,mu", tag)->status, 304);
  EXPECT_EQ(get_if(base + "/runs", tag)->status, 200);
  EXPECT_EQ(get_if(base + "/runs?fields=run_id,status", tag)->status, 200);
  // A new result is seen through the cut list too.
  finish_next(id, 0.02);
  auto after = get_if(base + "/runs?fields=mu,status,run_id,mu", tag);
  EXPECT_EQ(after->status, 200);
  int now_finished = 0;
  for (const auto& run : json::parse(after->body)) now_finished += run["status"] != "pending";
  EXPECT_EQ(now_finished, 3);
  // Keys are names: anything else is refused with the parameter named.
  for (const std::string bad : {"", "mu,", "mu-status", "a%20b"}) {
    json error = get(base + "/runs?fields=" + bad, 400);
    EXPECT_EQ(error["path"], "fields") << bad;
    EXPECT_NE(error["error"].get<std::string>().find("must be a run key"), std::string::npos)
        << error.dump();
  }
}

TEST_F(ApiReadPath, BulkHistogramsAndCachedFitsAreWhatTheFullResultsGive) {
  const std::int64_t id = post("/api/campaigns", kFourRuns, 201)["id"];
  const std::string base = "/api/campaigns/" + std::to_string(id);
  // An analysis at two runs first: the later one reuses these runs' Γ̇ p.d.f. fits.
  for (double shift : {0.0, 0.01}) finish_next(id, shift);
  const json per_run = get(base + "/fits")["by_mu_p"][0]["gamma_pdf"];
  EXPECT_EQ(per_run.size(), 2u);
  // Each run's tail weight, the one the tails line compares: beyond the edge r_t = 10 lies the
  // last bin alone, W = 0.01·(100 − 10); one tail bin gives no error.
  for (const json& run : per_run) {
    ASSERT_TRUE(run.contains("tail_weight")) << run.dump();
    const json& tail = run["tail_weight"];
    EXPECT_TRUE(tail["measured"]) << run.dump();
    EXPECT_EQ(tail["threshold"], 10.0) << run.dump();
    EXPECT_NEAR(tail["weight"].get<double>(), 0.9, 1e-12) << run.dump();
    EXPECT_TRUE(tail["weight_err"].is_null()) << run.dump();
  }
  for (double shift : {-0.01, 0.02}) finish_next(id, shift);

  // One request for every histogram; each equals the one /api/runs/{id} gives.
  json bulk = get(base + "/gamma_pdfs");
  ASSERT_EQ(bulk["gamma_pdfs"].size(), 4u);
  for (const auto& [run_id, histogram] : bulk["gamma_pdfs"].items())
    EXPECT_EQ(histogram, get("/api/runs/" + run_id)["gamma_pdf"]) << run_id;

  // The cached analysis (from the series-free store read) equals the analysis of the full
  // results loaded run by run, as the route computed it before.
  auto store = store::Store::open_read_only(db_path_);
  std::vector<analysis::RunPoint> points;
  for (const auto& run : store.runs_of_campaign(id)) points.push_back(analysis::run_point(run, store.load_results(run.run_id)->gamma_pdf));
  const analysis::CampaignAnalysis expected = analysis::analyse_campaign(points);
  ASSERT_EQ(expected.by_mu_p.size(), 1u);
  EXPECT_FALSE(expected.by_mu_p[0].mu_global.fit.insufficient_data);
  EXPECT_EQ(get(base + "/fits"), fits_json(expected));
  EXPECT_EQ(get(base + "/crossovers"), crossovers_json(expected));
}

}  // namespace
}  // namespace granular::server
