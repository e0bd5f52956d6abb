#pragma once
// The one planner: which run is ready and in which order it starts, for every claimer
// (`granular run`'s plan, `serve`'s local workers, remote `worker`s and Slurm jobs through the
// HTTP claim). Pure, like ninja's Plan: it reads a snapshot of candidate runs and answers; it
// knows no SQL, threads, physics or HTTP. Who builds the snapshot decides what its facts are:
// the store (store/leases.cpp: claim_next_run reads the candidates, asks choose(), takes the
// chosen run, in one transaction, so a claim stays atomic) or `granular run`'s in-process plan
// (sweeps/plan.hpp: its own completions). This library sits below the store (engine, sched →
// store → sweeps → server), so both can use it.
//
// Extension seam (adaptive refinement, issue 25): a refinement policy reads the same snapshot
// (Store::claim_candidates) and the campaign's results, and proposes runs to add. It plugs in
// *before* choose(), not inside it: the caller records the proposed runs in the store (one
// transaction, with the provenance saying why, so a crash between the decision and the run loses
// nothing), and they come back in the next snapshot as ordinary candidates, ready or waiting by
// the rule below (a refined run may warm-start: WarmStart) and ordered by claim_order (a
// proposal sets its priority and cost). The rule and the order do not change for it; nothing
// here proposes runs yet.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace granular::sched {

// Where a run stands, as far as scheduling is concerned.
enum class Status {
  pending,    // never started, or interrupted (a checkpoint may exist)
  running,    // held by a claimer: ready again only once its lease has expired
  finished,   // converged or unconverged: has its statistics
  failed,     // unstable or an error: ready again only with retry, within the attempts allowed
  cancelled,  // no campaign wants it: never started again
};

const char* to_string(Status status);

// A warm-started run's wait for its source's end state.
enum class WarmStart {
  none,            // a cold start (or its source is not among what the snapshot knows)
  waiting,         // the source has not handed over a starting state yet: not ready
  handed_over,     // the source finished and left this run its starting state
  source_gave_up,  // the source ended without a state (unstable, failed for good, or its end state
                   // is gone, as in an archive): start cold
};

struct Candidate {
  std::string id;  // run identity (content hash)
  Status status = Status::pending;
  // When a running run's lease ends (ms, the snapshot's clock); none: held by a live local
  // process, which never expires (a restart hands it out again, store::reset_interrupted_runs).
  std::optional<std::int64_t> lease_expires_ms = std::nullopt;
  int failures = 0;  // starts that ended in a failure so far (retry limit)
  int priority = 0;  // higher first
  double cost = 0;   // lower first, after priority (the caller's cost model)
  WarmStart warm_start = WarmStart::none;
  bool wanted = true;  // an active campaign the claimer serves wants it
};

struct Rules {
  std::int64_t now_ms = 0;    // the snapshot's clock, for lease expiry
  bool retry_failed = false;  // give failed runs another attempt
  int max_attempts = 3;       // a failed run is not retried once it has failed this often
};

// The readiness rule: wanted; pending, or running with an expired lease (its holder vanished),
// or failed with retry and attempts left; and not waiting for a warm start's source.
bool is_ready(const Candidate& run, const Rules& rules);

// What the claim order reads of a run.
struct OrderKey {
  int priority = 0;
  double cost = 0;
  std::string_view id;
};
inline OrderKey order_key(const Candidate& run) { return {run.priority, run.cost, run.id}; }

// The one claim order: higher priority first, then lower cost, then run id (a total order, so
// every claimer takes the same run next from the same snapshot). Listings in the claim order
// (store::RunListing::by_claim, the order `granular run`'s plan is given) sort by it too.
bool claim_order(const OrderKey& a, const OrderKey& b);
inline bool claim_order(const Candidate& a, const Candidate& b) { return claim_order(order_key(a), order_key(b)); }

// The first ready candidate in the claim order (its index in `runs`), or none.
std::optional<std::size_t> choose(std::span<const Candidate> runs, const Rules& rules);

}  // namespace granular::sched
