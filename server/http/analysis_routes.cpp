// The analysis routes (routes.hpp lists them): fits, crossovers and Γ̇ p.d.f.s of a campaign.
#include <memory>

#include "analysis/store_reader.hpp"
#include "server/http/api_json.hpp"
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"

namespace granular::server {
namespace {

using nlohmann::json;
using CachedBodies = VersionedCache<AnalysisBodies>::Entry;

CachedBodies analysis_of(const ApiContext& api, AnalysisCaches& caches,
                         const store::CampaignRevisions& campaign) {
  return caches.bodies.get(campaign.id, campaign.results_revision, [&] {
    // Statistics and histograms in one snapshot, no series: the analysis needs neither the
    // series nor one query per run.
    store::CampaignAnalysisInputs inputs = api.reader().analysis_inputs_of_campaign(campaign.id);
    std::vector<analysis::RunPoint> points = analysis::run_points(inputs);
    for (analysis::RunPoint& point : points) {
      const engine::GammaHistogram& h = point.gamma_pdf;
      if (h.density.empty()) continue;
      point.gamma_pdf_fit = caches.gamma_pdf_fits.get(
          point.run_id, {h.edges, h.density}, [&] { return analysis::fit_gamma_pdf(h); });
    }
    json histograms = json::object();
    for (const auto& run : inputs.runs) {
      auto histogram = inputs.gamma_pdfs.find(run.run_id);
      if (run.statistics && histogram != inputs.gamma_pdfs.end())
        histograms[run.run_id] = gamma_pdf_json(histogram->second);
    }
    const analysis::CampaignAnalysis result = analysis::analyse_campaign(points);
    AnalysisBodies bodies{
        fits_json(result).dump(), crossovers_json(result).dump(),
        json{{"results_revision", inputs.results_revision}, {"gamma_pdfs", std::move(histograms)}}
            .dump()};
    return CachedBodies{inputs.results_revision,
                        std::make_shared<const AnalysisBodies>(std::move(bodies))};
  });
}

// One of the three answers: 304 while the campaign's results_revision is the client's.
httplib::Server::Handler answer(const ApiContext& api, AnalysisCaches& caches, const char* route,
                                std::string AnalysisBodies::*part) {
  return guarded(
      [&api, &caches, route, part](const httplib::Request& request, httplib::Response& response) {
        const auto campaign = revisions_or_404(api.reader(), request.matches[1]);
        if (answered_not_modified(request, response,
                                  version_tag(route, campaign.id, campaign.results_revision)))
          return;
        CachedBodies bodies = analysis_of(api, caches, campaign);
        set_etag(response, version_tag(route, campaign.id, bodies.version));
        send_json_text(response, (*bodies.value).*part);
      });
}

}  // namespace

void mount_analysis_routes(httplib::Server& server, const ApiContext& api, AnalysisCaches& caches) {
  server.Get(R"(/api/campaigns/([^/]+)/fits)", answer(api, caches, "fits", &AnalysisBodies::fits));
  server.Get(R"(/api/campaigns/([^/]+)/crossovers)",
             answer(api, caches, "crossovers", &AnalysisBodies::crossovers));
  // Every Γ̇ histogram of the campaign in one answer (the page asked once per run before).
  server.Get(R"(/api/campaigns/([^/]+)/gamma_pdfs)",
             answer(api, caches, "gamma_pdfs", &AnalysisBodies::gamma_pdfs));
}

}  // namespace granular::server
