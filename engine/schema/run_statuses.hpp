#pragma once
// The one table of run statuses: the name a run's status is written with everywhere (the
// store's runs and run_statistics columns, the CLI, the HTTP API, the dashboard), what it means
// and what the code asks of it. The engine's outcome (RunStatus, RunResults::status) and the
// store's life of a run (RunState, store::RunState) both map through it.
//
// The store's runs table holds these names in an SQL CHECK written by the migrations
// (store/schema.cpp); a new status needs a migration that rebuilds that CHECK (migration 9 shows
// how), and tests/store/schema_test.cpp holds the CHECK of a new store to this table.
#include <optional>
#include <span>
#include <string_view>

#include "engine/results.hpp"

namespace granular::engine::schema {

// The life of a run in the store (the store's RunState), in the order of the table below.
enum class RunState { pending, running, converged, unconverged, unstable, overlap_bound, failed, cancelled };

struct RunStatusRow {
  RunState state;
  const char* name;                 // the one spelling: stored, printed and served
  std::string_view meaning;         // one line
  std::optional<RunStatus> engine;  // the engine's outcome of this name, if the engine reports it
  // Settled: no process works on it, it stays so until a campaign action reopens it
  // (store::is_terminal; every state but pending and running).
  bool terminal;
  // Ended in a status of its own, not only stopped or never run: counted in a campaign's
  // `finished`, listed by the analysis (every terminal state but cancelled).
  bool finished;
  // Its statistics were measured and may enter the fits (the analysis's measuring_status).
  bool measured;
  // Counted as failed, planned again only with retry (the planner's `failed`).
  bool failure;
  // The campaign progress count the run is in (store::CampaignProgress, the API's `progress`
  // keys): its own state, but an unstable run is counted in `failed`.
  RunState counted_as;
  // What the run's state says to someone looking at a campaign, for the dashboard's styles
  // (one colour per kind): waiting, working, within_tolerance, short_of_tolerance, at_bound,
  // failure, withdrawn. Two states of one kind look alike (unstable and failed).
  std::string_view kind;
};

// Every status, in the order of RunState.
std::span<const RunStatusRow> run_statuses();
const RunStatusRow& run_status(RunState state);
// The row of the engine's outcome (every RunStatus has one: nullptr only for a number outside
// the enum), or of a name (nullptr when no status has it).
const RunStatusRow* find_run_status(RunStatus status);
const RunStatusRow* find_run_status(std::string_view name);

}  // namespace granular::engine::schema
