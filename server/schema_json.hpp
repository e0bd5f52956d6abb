#pragma once
// The tables the code follows, as JSON: the body of GET /api/schema and of `granular schema`, so
// that the dashboard, the Python in bench/ and docs read names, units, meanings, ranges and
// defaults instead of spelling them (issue 23; web/API_SHAPES.md has the shape).
#include <nlohmann/json.hpp>
#include <string>

#include "store/store.hpp"

namespace granular::server {

// {"parameters", "statistics", "run_statuses", "campaign_statuses", "sweep_file"}.
nlohmann::json schema_json();
// schema_json().dump(), made once: the tables are compiled in.
const std::string& schema_text();

// What a campaign's status allows (store/transitions.hpp), by route name (resume = submit
// again), each true or the reason it would be refused: a campaign's "actions" and a campaign
// status's row of the schema.
nlohmann::json campaign_actions_json(store::CampaignStatus status);

}  // namespace granular::server
