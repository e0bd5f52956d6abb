#pragma once
// The "refine" of a refined campaign as GET /api/campaigns/{id} answers it (web/API_SHAPES.md),
// and as `granular analyse` prints it without a server.
#include <nlohmann/json.hpp>

#include "store/store.hpp"

namespace granular::server {

// The budget, the core-hours spent and committed, each target (met everywhere, its worst
// precision or error now, and each column) and the runs added with why; null when the campaign's
// sweep has no "refine" section.
nlohmann::json refinement_json(store::Store& reader, const store::Campaign& campaign);

}  // namespace granular::server
