// `granular run SWEEP.json`: runs or resumes a campaign into the store, with a live progress
// display on stderr and a summary table on stdout.
//
// Resume: running the same file again continues the campaign (finished runs are kept,
// interrupted ones continue from their last checkpoint). SIGINT/SIGTERM: every running run
// checkpoints and is given back, then the command exits 0 ("interrupted; run again to resume").
// Exit codes: 0 ok (or cleanly interrupted; overlap_bound is a finished run), 1 a run failed or
// ended unstable, 2 bad input.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "cli/cli_args.hpp"
#include "cli/commands.hpp"
#include "server/campaign_refinement.hpp"
#include "store/runner_lock.hpp"
#include "store/store.hpp"
#include "sweeps/campaign_runner.hpp"
#include "sweeps/cost.hpp"
#include "sweeps/machine_calibration.hpp"
#include "sweeps/plan.hpp"
#include "sweeps/progress_report.hpp"
#include "sweeps/sweep_file.hpp"
#include "sweeps/thread_pool_runner.hpp"
#include "sweeps/warm_start_handover.hpp"

namespace granular::commands {
namespace {

std::atomic<bool> g_stop_requested{false};
void request_stop(int) { g_stop_requested = true; }

using Clock = std::chrono::steady_clock;

using sweeps::duration_text;
using sweeps::number_text;

// Wraps the pool: while waiting for a completion it redraws the display (at most ~2/s), and it
// reports each completion. Everything here runs on the main thread, as does the plan.
// Not at a terminal (a log file, a batch job): a line per finished run and a summary with
// core-hours and ETA from the plan's cost model every 30 s and at the end (issue 21, item 17).
class DisplayingRunner : public sweeps::Runner {
 public:
  DisplayingRunner(sweeps::ThreadPoolRunner& pool, const sweeps::Plan& plan, const sweeps::ProgressBoard& board,
                   std::string name, std::map<std::string, double> costs, store::SharedStore& store,
                   std::int64_t campaign)
      : pool_(pool), plan_(plan), board_(board), name_(std::move(name)), costs_(std::move(costs)),
        store_(store), campaign_(campaign), tty_(isatty(STDERR_FILENO) == 1), started_(Clock::now()) {
    if (!tty_) spent_at_start_ = model_cost().spent;
    for (const auto& [id, cost] : costs_) {
      total_cost_ += cost;
      auto state = plan_.run(id).state;
      if (state == sweeps::RunState::finished || state == sweeps::RunState::failed) done_cost_at_start_ += cost;
    }
    done_cost_ = done_cost_at_start_;
  }

  std::size_t slots() const override { return pool_.slots(); }
  void start(const sweeps::RunTicket& ticket) override { pool_.start(ticket); }
  void stop() override { pool_.stop(); }
  Completion wait() override {
    for (;;) {
      if (auto completion = pool_.wait_for(std::chrono::milliseconds(500))) {
        if (completion->outcome != sweeps::Outcome::interrupted) done_cost_ += costs_[completion->id];
        if (!tty_) report(*completion);
        if (!tty_ && Clock::now() - last_plain_ > std::chrono::seconds(30)) plain_status();
        return *completion;
      }
      if (tty_) redraw();
      else if (Clock::now() - last_plain_ > std::chrono::seconds(30)) plain_status();
    }
  }

  // Runs the plan gained while driven (a refinement's), with their predicted core-seconds.
  void add_runs(const std::map<std::string, double>& costs) {
    for (const auto& [id, cost] : costs)
      if (costs_.emplace(id, cost).second) total_cost_ += cost;
  }

  void finish() {
    if (tty_) clear();
    else plain_status();  // the last summary: what the campaign cost and what is left
  }

 private:
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  // Cost done so far, running runs counted by their strain.
  double cost_done_now(const std::vector<sweeps::LiveRun>& live) const {
    double done = done_cost_;
    for (const auto& run : live) {
      auto it = costs_.find(run.run_id);
      if (it != costs_.end() && run.progress.target_strain > 0)
        done += it->second * std::min(1.0, run.progress.strain / run.progress.target_strain);
    }
    return done;
  }

  std::string eta(const std::vector<sweeps::LiveRun>& live) const {
    double gained = cost_done_now(live) - done_cost_at_start_;
    if (gained <= 0) return "?";
    return duration_text(elapsed() * (total_cost_ - cost_done_now(live)) / gained);
  }

  std::string counts_line(const std::vector<sweeps::LiveRun>& live) const {
    sweeps::PlanCounts c = plan_.counts();
    std::ostringstream out;
    out << c.finished + c.failed << "/" << c.total << " finished (" << c.failed << " failed), " << c.running
        << " running, " << c.pending << " pending";
    if (c.cancelled) out << ", " << c.cancelled << " cancelled";
    out << "  elapsed " << duration_text(elapsed()) << "  ETA " << eta(live);
    return out.str();
  }

  static std::string run_line(const sweeps::LiveRun& run) {
    std::ostringstream out;
    out << "  S=" << number_text(run.point.stiffness) << " I=" << number_text(run.point.inertial_number)
        << " mu_p=" << number_text(run.point.friction) << "  " << engine::to_string(run.progress.phase)
        << "  strain " << number_text(run.progress.strain, 3) << "/" << number_text(run.progress.target_strain, 3);
    if (std::isfinite(run.progress.mu)) out << "  mu " << number_text(run.progress.mu) << " +- " << number_text(run.progress.mu_err, 2);
    return out.str();
  }

  void clear() {
    if (lines_drawn_ > 0) std::cerr << "\x1b[" << lines_drawn_ << "F\x1b[J";
    lines_drawn_ = 0;
  }

  void redraw() {
    auto live = board_.running();
    double fraction = total_cost_ > 0 ? cost_done_now(live) / total_cost_ : 1;
    const int width = 30;
    int filled = std::clamp(static_cast<int>(fraction * width), 0, width);
    std::ostringstream frame;
    frame << name_ << " [" << std::string(filled, '#') << std::string(width - filled, '-') << "] "
          << counts_line(live) << "\x1b[K\n";
    for (const auto& run : live) frame << run_line(run) << "\x1b[K\n";
    clear();
    std::cerr << frame.str() << std::flush;
    lines_drawn_ = 1 + static_cast<int>(live.size());
  }

  // On the machine's calibration, as `plan --db` prices the campaign.
  sweeps::CostProgress cost_of(const std::vector<store::RunRecord>& runs) const {
    const auto calibration =
        store_.with([&](store::Store& s) { return sweeps::cached_store_calibration(s); });
    return sweeps::cost_progress(runs, calibration.constants);
  }

  sweeps::CostProgress model_cost() const {
    return cost_of(store_.with([&](store::Store& s) { return s.runs_of_campaign(campaign_); }));
  }

  // The campaign as the store has it (running runs at their latest checkpoint), with the
  // core-hours of the plan's model and the ETA at this process's pace.
  void plain_status() {
    last_plain_ = Clock::now();
    const auto runs = store_.with([&](store::Store& s) { return s.runs_of_campaign(campaign_); });
    const sweeps::CostProgress cost = cost_of(runs);
    const auto eta = sweeps::eta_seconds(cost.left, cost.spent - spent_at_start_, elapsed());
    std::cerr << name_ << ": " << sweeps::summary_line(sweeps::progress_of(runs), cost, eta) << "  elapsed "
              << duration_text(elapsed()) << "\n";
    for (const auto& run : board_.running()) std::cerr << run_line(run) << "\n";
  }

  void report(const Completion& completion) {
    if (completion.outcome == sweeps::Outcome::interrupted) {
      std::cerr << name_ << ": run " << completion.id << " interrupted\n";
      return;
    }
    const auto record = store_.with([&](store::Store& s) { return s.find_run(completion.id); });
    if (record) std::cerr << name_ << ": " << sweeps::finished_run_line(*record) << "\n";
  }

  sweeps::ThreadPoolRunner& pool_;
  const sweeps::Plan& plan_;
  const sweeps::ProgressBoard& board_;
  std::string name_;
  std::map<std::string, double> costs_;
  store::SharedStore& store_;
  std::int64_t campaign_;
  bool tty_;
  double spent_at_start_ = 0;
  Clock::time_point started_, last_plain_ = Clock::now();
  double total_cost_ = 0, done_cost_ = 0, done_cost_at_start_ = 0;
  int lines_drawn_ = 0;
};

void print_summary(const std::vector<store::RunRecord>& records) {
  std::printf("%-10s %-10s %-6s %-14s %-20s %-8s %-8s %-7s\n", "S", "I", "mu_p", "status", "mu +- err", "phi", "Z",
              "strain");
  for (const auto& r : records) {
    std::string mu = "-", phi = "-", Z = "-";
    if (r.statistics) {
      mu = number_text(r.statistics->mu.mean) + " +- " + number_text(r.statistics->mu.error, 2);
      phi = number_text(r.statistics->phi.mean);
      Z = number_text(r.statistics->Z.mean);
    }
    std::printf("%-10s %-10s %-6s %-14s %-20s %-8s %-8s %-7s\n", number_text(r.parameters.point.stiffness).c_str(),
                number_text(r.parameters.point.inertial_number).c_str(),
                number_text(r.parameters.point.friction).c_str(), store::to_string(r.state), mu.c_str(),
                phi.c_str(), Z.c_str(), number_text(r.strain, 3).c_str());
  }
  for (const auto& r : records)
    if ((r.state == store::RunState::unstable || r.state == store::RunState::overlap_bound ||
         r.state == store::RunState::failed) && !r.message.empty())
      std::printf("S=%s I=%s mu_p=%s %s: %s\n", number_text(r.parameters.point.stiffness).c_str(),
                  number_text(r.parameters.point.inertial_number).c_str(),
                  number_text(r.parameters.point.friction).c_str(), store::to_string(r.state), r.message.c_str());
}

// A refinement round on stderr: the runs added and why; once it adds none, where each target
// stands and the budget.
void report_refinement(const std::string& name, const refinement::RoundResult& round) {
  for (std::size_t k = 0; k < round.added.run_ids.size(); ++k)
    std::cerr << name << ": refine: "
              << refinement::decision_verb(round.added_proposals[k], round.added.run_ids[k]) << ": "
              << refinement::why_text(round.added_proposals[k]) << "\n";
  if (!round.finished()) return;
  for (const auto& c : round.decision.columns)
    std::cerr << name << ": refine: " << c.target << " mu_p " << number_text(c.mu_p) << " S " << number_text(c.S)
              << ": " << c.state << " (" << number_text(c.now, 3) << "): " << c.reason << "\n";
  std::cerr << name << ": refine: " << (round.decision.all_met() ? "every target met" : "stopped") << "; committed "
            << number_text(round.committed_core_hours, 3) << " of " << number_text(round.budget_core_hours, 3)
            << " core-hours" << (round.decision.budget_exhausted ? " (budget spent)" : "") << "\n";
}

// A core free with nothing ready while a run goes on: the columns whose runs have all ended are
// decided now (the others wait for theirs), so the core does not idle until the last run of the
// round ends; the runs added join the driven plan. The same decisions as at the round's end
// (analysis/refinement.hpp). A fault adds nothing: the round once the plan is done tries again.
void refine_ended_columns(sweeps::Plan& driven, DisplayingRunner& display, store::SharedStore& shared,
                          std::int64_t campaign, const sweeps::SweepSpec& spec) {
  try {
    const auto round =
        shared.with([&](store::Store& s) { return refinement::refine_round(s, campaign, spec); });
    if (round.finished()) return;
    std::cerr << spec.name << ": refine: a core is free, " << driven.counts().running
              << " running: the columns whose runs have all ended are decided\n";
    report_refinement(spec.name, round);
    std::map<std::string, double> added;
    for (std::size_t k = 0; k < round.added.run_ids.size(); ++k)
      added[round.added.run_ids[k]] = round.added_proposals[k].predicted_core_hours * 3600;
    display.add_runs(added);
    driven.add(sweeps::describe_runs(shared.with(
        [&](store::Store& s) { return s.runs_of_campaign(campaign, store::RunListing::by_claim); })));
  } catch (const std::exception& e) {
    std::cerr << spec.name << ": refine: " << e.what() << "\n";
  }
}

}  // namespace

int run(int argc, char** argv) {
  cli::Args args("granular run SWEEP.json [--db granular.db] [--jobs N] [--checkpoint-seconds S] [--retry-failed] "
                 "[--extend-max-strain X]",
                 "Runs a campaign from a sweep file (docs/design.md §3), or resumes it: running the same file again\n"
                 "keeps finished runs and continues interrupted ones from their last checkpoint. A live display\n"
                 "goes to stderr, a summary table to stdout. SIGINT/SIGTERM checkpoint every running run and\n"
                 "exit 0; run again to resume. Exit 1 if a run failed or ended unstable, 2 on bad input (a run\n"
                 "stopped at the overlap bound, overlap_bound, is a physical limit and keeps exit 0).");
  args.positional("SWEEP.json", "the sweep file")
      .option("db", "granular.db", "SQLite database file (created if missing)")
      .option("jobs", std::to_string(sweeps::ThreadPoolRunner::default_jobs()), "runs at once (default: one per core)")
      .option("checkpoint-seconds", "120", "wall seconds between two checkpoints of a run")
      .flag("retry-failed", "run again the campaign's unstable and failed runs (not overlap_bound ones: "
                            "the same run crosses the bound again; raise overlap_limit or S instead)")
      .option("extend-max-strain", "", "raise max_strain of the campaign's unconverged runs to X and continue them "
                                       "from their checkpoints");
  if (!args.parse(argc, argv)) return 0;
  const std::int64_t jobs_flag = args.integer("jobs");
  if (jobs_flag < 1) throw cli::UsageError("--jobs " + args.text("jobs") + ": must be >= 1 (granular run runs locally)");
  const double checkpoint_seconds = args.positive("checkpoint-seconds");
  std::optional<double> extend_to;
  if (args.given("extend-max-strain")) extend_to = args.positive("extend-max-strain");

  sweeps::SweepSpec spec;
  try {
    spec = sweeps::load_sweep_file(args.positionals()[0]);
  } catch (const sweeps::SweepError& error) {
    throw cli::UsageError(args.positionals()[0] + ": " + error.what());
  }

  const store::RunnerLock runner_lock = store::RunnerLock::acquire(args.text("db"), "granular run " + spec.name);
  store::StoreOptions store_options;
  store_options.run_cost = sweeps::scheduling_cost;  // the claim order's cost policy
  store::SharedStore shared(store::Store::open(args.text("db"), store_options));
  sweeps::Submission created;
  try {
    created = shared.with([&](store::Store& s) { return sweeps::submit_campaign(s, spec); });
  } catch (const store::ConflictError& error) {
    throw cli::UsageError(std::string(error.what()) + " (rename the sweep, or use another --db)");
  }
  const std::int64_t campaign = created.id;
  if (extend_to) {
    // It only raises: at or below every run's max_strain it would silently do nothing.
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& r : shared.with([&](store::Store& s) { return s.runs_of_campaign(campaign); }))
      lowest = std::min(lowest, r.parameters.convergence.max_strain);
    if (*extend_to <= lowest)
      throw cli::UsageError("--extend-max-strain " + args.text("extend-max-strain") +
                            ": must be above the campaign's max_strain " + number_text(lowest) +
                            " (it raises max_strain, never lowers it)");
  }
  shared.with([&](store::Store& s) {
    s.reset_interrupted_runs();
    if (args.is_set("retry-failed")) s.retry_failed_runs(campaign);
    if (extend_to) s.extend_campaign(campaign, *extend_to);
  });
  std::cerr << "campaign " << campaign << " \"" << spec.name << "\": " << created.runs << " runs ("
            << (created.resumed ? "resumed" : "new") << ", " << created.new_runs << " not in the store before)\n";
  if (created.budget_changed)
    std::cerr << "campaign " << campaign << ": " << sweeps::describe(*created.budget_changed)
              << " (the rest of its sweep is unchanged)\n";

  sweeps::CampaignRunOptions options;
  options.jobs = static_cast<std::size_t>(jobs_flag);
  options.checkpoint_interval = std::chrono::duration<double>(checkpoint_seconds);
  sweeps::ProgressBoard board;
  sweeps::CampaignExecutor executor(shared, campaign, board, options);

  g_stop_requested = false;
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  // The plan, then (with "refine") the runs the refinement adds, round by round, until it adds
  // none: every target met, or the budget spent.
  for (;;) {
    // The plan starts runs in the store's claim order, the order every claimer takes them in.
    sweeps::Plan plan(sweeps::describe_runs(
        shared.with([&](store::Store& s) { return s.runs_of_campaign(campaign, store::RunListing::by_claim); })));
    // The display's ETA weighs each run by the plan's core-seconds on this machine's calibration
    // (a packing its runs share counted once, as plan counts it).
    const sweeps::CostCalibration calibration =
        shared.with([&](store::Store& s) { return sweeps::cached_store_calibration(s); }).constants;
    const auto records = shared.with([&](store::Store& s) { return s.runs_of_campaign(campaign); });
    std::vector<engine::RunParameters> parameters;
    for (const auto& r : records) parameters.push_back(r.parameters);
    const sweeps::CampaignEstimate estimate = sweeps::estimate_campaign(parameters, calibration);
    std::map<std::string, double> costs;
    for (std::size_t k = 0; k < records.size(); ++k)
      costs[records[k].run_id] = estimate.runs[k].core_seconds;
    sweeps::ThreadPoolRunner pool(
        options.jobs, [&](const sweeps::RunTicket& t, const std::atomic<bool>& stop) { return executor(t, stop); },
        g_stop_requested);
    DisplayingRunner display(pool, plan, board, spec.name, costs, shared, campaign);
    // A core free with nothing ready while a run goes on (refine_ended_columns).
    const auto refine_on_a_free_core = [&](sweeps::Plan& driven) {
      if (spec.refine) refine_ended_columns(driven, display, shared, campaign, spec);
    };
    sweeps::drive(
        plan, display, [&] { return g_stop_requested.load() || executor.conflict(); },
        refine_on_a_free_core);
    display.finish();
    if (!spec.refine || g_stop_requested || executor.conflict()) break;
    const auto round = shared.with([&](store::Store& s) { return refinement::refine_round(s, campaign, spec); });
    report_refinement(spec.name, round);
    if (round.finished()) break;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  if (executor.conflict()) {
    std::cerr << "granular run: another process is running campaign " << campaign << "; stopped\n";
    return 1;
  }
  const auto records = shared.with([&](store::Store& s) { return s.runs_of_campaign(campaign); });
  print_summary(records);
  if (g_stop_requested) {
    std::cerr << "interrupted: running runs checkpointed; run the same command again to resume\n";
    return 0;
  }
  // A run still pending here never became ready: a warm start whose source keeps an end state
  // that does not offer it one (sweeps/warm_start_handover.cpp). Said, not left silent.
  std::vector<std::string> never_started;
  for (const store::RunRecord& r : records)
    if (r.state == store::RunState::pending) never_started.push_back(r.run_id);
  if (!never_started.empty()) {
    std::cerr
        << "granular run: " << never_started.size()
        << " run(s) did not start: each waits for a warm start's state that its source cannot give";
    for (const std::string& id : never_started) std::cerr << ' ' << id.substr(0, 12);
    std::cerr << "\n";
  }
  bool any_failed = std::any_of(records.begin(), records.end(), [](const store::RunRecord& r) {
    return r.state == store::RunState::unstable || r.state == store::RunState::failed;
  });
  return any_failed || !never_started.empty() ? 1 : 0;
}

}  // namespace granular::commands
