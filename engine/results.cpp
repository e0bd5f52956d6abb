#include "engine/results.hpp"

#include "engine/schema/run_statuses.hpp"

namespace granular::engine {

const char* to_string(RunStatus status) {
  const schema::RunStatusRow* row = schema::find_run_status(status);
  return row ? row->name : "unknown";
}

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::preparing: return "preparing";
    case Phase::transient: return "transient";
    case Phase::measuring: return "measuring";
    case Phase::finished: return "finished";
  }
  return "unknown";
}

}  // namespace granular::engine
