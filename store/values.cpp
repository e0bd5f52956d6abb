// The store's plain values: names of states, time format, build provenance.
#include <unistd.h>

#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

#include "engine/identity.hpp"
#include "store/build_info.hpp"
#include "store/schema.hpp"
#include "store/store.hpp"

namespace granular::store {

const char* to_string(RunState state) { return engine::schema::run_status(state).name; }

RunState run_state_from_string(std::string_view text) {
  if (const auto* row = engine::schema::find_run_status(text)) return row->state;
  std::string names;
  for (const auto& row : engine::schema::run_statuses()) names.append(names.empty() ? "" : ", ").append(row.name);
  throw StoreError("unknown run state '" + std::string(text) + "' (" + names + ")");
}

bool is_terminal(RunState state) { return engine::schema::run_status(state).terminal; }

RunState state_of(engine::RunStatus status) {
  const auto* row = engine::schema::find_run_status(status);
  if (!row || !row->terminal) throw std::invalid_argument("the results say the run is still running");
  return row->state;
}

const char* to_string(WriteOutcome outcome) {
  switch (outcome) {
    case WriteOutcome::stored: return "stored";
    case WriteOutcome::duplicate: return "duplicate";
    case WriteOutcome::stale_lease: return "stale_lease";
    case WriteOutcome::run_finished: return "run_finished";
  }
  return "unknown";
}

PackingKey packing_key(const engine::RunParameters& p) { return PackingKey{engine::preparation_text(p)}; }

Provenance local_provenance(std::uint64_t seed, std::string note) {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  Provenance provenance;
  provenance.code_version = code_version();
  provenance.compiler_flags = compiler_flags();
  provenance.host = host;
  provenance.seed = seed;
  provenance.note = std::move(note);
  return provenance;
}

std::string iso8601_utc(std::int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const auto length = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return std::string(text, length) + "." + std::to_string(1000 + unix_ms % 1000).substr(1) + "Z";
}

int latest_schema_version() { return static_cast<int>(schema::migrations().size()); }

}  // namespace granular::store
