// `granular analyse --db F --campaign ID|NAME [--with DB:CAMPAIGN,...] [--reading S=KEY,...]`:
// the fits and crossovers of a campaign, the bodies of GET /api/campaigns/{id}/fits and
// /crossovers in one JSON object, without a server. --with adds the runs of other campaigns,
// from the same store or another (a run in two of them counts once), so that a campaign run
// elsewhere joins the analysis; --reading analyses the seed's reading of a statistic in place
// of ours (analysis/readings.hpp); --I-range keeps the runs of a range of target I (how a fitted
// exponent depends on the fit's range). For a campaign whose sweep has a "refine" section it also
// prints "refine", the refinement's state as GET /api/campaigns/{id} has it (budget spent and
// left, each target per column, the runs added and why), from the campaign's own store; null
// otherwise. The results pages are generated from this output.
#include <iostream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "analysis/campaign_analysis.hpp"
#include "analysis/store_reader.hpp"
#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/http/api_json.hpp"
#include "server/http/refinement_json.hpp"
#include "store/store.hpp"

namespace granular::commands {
namespace {

std::vector<std::string> comma_list(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) items.push_back(item);
  return items;
}

struct Source {
  std::string db, campaign;
};

// "DB:CAMPAIGN" (the campaign an id or a name; the last ':' separates them).
Source source_named(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw cli::UsageError("--with " + text +
                          ": must be DB:CAMPAIGN (a store file and a campaign id or name)");
  return {text.substr(0, colon), text.substr(colon + 1)};
}

store::Campaign campaign_of(store::Store& db, const Source& source) {
  auto campaign = db.find_campaign(std::string_view(source.campaign));
  if (!campaign)
    throw cli::UsageError("--campaign " + source.campaign + ": no such campaign in " + source.db);
  return *campaign;
}

std::vector<analysis::RunPoint> points_of(store::Store& db, const Source& source,
                                          const std::vector<const analysis::Reading*>& chosen) {
  return analysis::run_points(db.analysis_inputs_of_campaign(campaign_of(db, source).id), chosen);
}

// "LOW:HIGH" of --I-range, both > 0 and LOW <= HIGH; empty: every I.
std::pair<double, double> I_range(const std::string& text) {
  if (text.empty()) return {0.0, std::numeric_limits<double>::infinity()};
  const auto colon = text.find(':');
  const std::string rule = ": must be LOW:HIGH with 0 < LOW <= HIGH (target I)";
  if (colon == std::string::npos) throw cli::UsageError("--I-range " + text + rule);
  try {
    std::size_t end_low = 0, end_high = 0;
    const double low = std::stod(text.substr(0, colon), &end_low);
    const double high = std::stod(text.substr(colon + 1), &end_high);
    if (end_low != colon || end_high != text.size() - colon - 1 || !(low > 0) || !(low <= high))
      throw std::invalid_argument(text);
    return {low, high};
  } catch (const std::logic_error&) {
    throw cli::UsageError("--I-range " + text + rule);
  }
}

}  // namespace

int analyse(int argc, char** argv) {
  cli::Args args(
      "granular analyse --db granular.db --campaign ID|NAME [--with DB:CAMPAIGN,...] "
      "[--reading STATISTIC=KEY,...] [--I-range LOW:HIGH] [--no-gamma-pdf]",
      "Prints a campaign's fits and crossovers as JSON: {\"fits\": ..., \"crossovers\": ...}, the "
      "bodies\n"
      "of GET /api/campaigns/{id}/fits and /crossovers (web/API_SHAPES.md), computed from the "
      "store;\n"
      "for a refined campaign also \"refine\", its refinement state as GET /api/campaigns/{id} has "
      "it\n"
      "(budget spent and left, each target per column, the runs added and why; null otherwise).");
  std::string known;
  for (const auto& reading : analysis::readings())
    known += std::string(known.empty() ? "" : ", ") + reading.statistic + "=" + reading.key;
  args.option("db", "granular.db", "SQLite database file (read only)")
      .option("campaign", "", "campaign id or name")
      .option("with", "",
              "more campaigns whose runs join the analysis, DB:CAMPAIGN, comma-separated")
      .option("reading", "",
              "the seed's readings analysed in place of ours, comma-separated: " + known)
      .option("I-range", "",
              "only the runs whose target I is in LOW:HIGH (inclusive), e.g. 0.001:0.1")
      .flag("no-gamma-pdf",
            "leave the runs' Gamma p.d.f.s out: no Fig. 3 fits and no tails line, for analyses that do not "
            "need them (each p.d.f. fit costs more than all the other fits together)");
  if (!args.parse(argc, argv)) return 0;
  if (args.text("campaign").empty()) throw cli::UsageError("--campaign: needed (an id or a name)");

  std::vector<const analysis::Reading*> chosen;
  for (const std::string& name : comma_list(args.text("reading"))) {
    try {
      chosen.push_back(&analysis::reading_named(name));
    } catch (const std::invalid_argument& error) {
      throw cli::UsageError(std::string("--") + error.what());
    }
  }
  const auto [I_low, I_high] = I_range(args.text("I-range"));
  std::vector<Source> sources{{args.text("db"), args.text("campaign")}};
  for (const std::string& text : comma_list(args.text("with")))
    sources.push_back(source_named(text));

  std::vector<analysis::RunPoint> points;
  std::set<std::string> seen;
  nlohmann::json from = nlohmann::json::array();
  // The main store stays open for the refinement state below; the others only while read.
  store::Store main_db = store::Store::open_read_only(sources.front().db);
  for (const Source& source : sources) {
    int added = 0;
    std::optional<store::Store> other;
    if (&source != &sources.front()) other.emplace(store::Store::open_read_only(source.db));
    for (analysis::RunPoint& point : points_of(other ? *other : main_db, source, chosen))
      if (point.I_target >= I_low && point.I_target <= I_high && seen.insert(point.run_id).second) {
        if (args.is_set("no-gamma-pdf")) point.gamma_pdf = {};
        points.push_back(std::move(point));
        ++added;
      }
    from.push_back({{"db", source.db}, {"campaign", source.campaign}, {"runs", added}});
  }
  nlohmann::json names = nlohmann::json::array();
  for (const auto* reading : chosen)
    names.push_back(std::string(reading->statistic) + "=" + reading->key);
  const analysis::CampaignAnalysis result = analysis::analyse_campaign(points);
  const nlohmann::json refine =
      server::refinement_json(main_db, campaign_of(main_db, sources.front()));
  std::cout << nlohmann::json{{"sources", from},
                              {"refine", refine},
                              {"readings", names},
                              {"I_range", {I_low, I_high}},
                              {"fits", server::fits_json(result)},
                              {"crossovers", server::crossovers_json(result)}}
                   .dump(1)
            << "\n";
  return 0;
}

}  // namespace granular::commands
