#!/usr/bin/env python3
"""docs/results/isostatic_refine.md and its figure, from the committed store next to this script
(issue 25: the isostatic line, μc(S) and the tails line found by refinement; no number typed by
hand).

    docs/results/data/isostatic_refine/make_page.py [--binary build/bin/granular] [--check]

The store (isostatic_refine.db.gz, `granular archive --no-series` of the campaign's store) is
read through `granular analyse` (the fits, the crossovers and the refinement's state, as the
service computes them), `granular export` (each run, and `--decisions`: the decisions log) and
`granular plan` (what a grid would cost, on the compiled-in calibration so that the page does
not depend on the machine that regenerates it). The kill -9 section reads the two logs committed
beside the store. With --check nothing is written: it exits 1 if the page differs (CI:
DocsPages.IsostaticRefinePageIsWhatItsCommittedStoreGives).
"""
import json
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[3]
sys.path.insert(0, str(HERE.parent / "validation_e11"))
sys.path.insert(0, str(HERE))

from stores import Stores, by_mu_p, finite, page_arguments, write_pages  # noqa: E402
from figure import crossing_figure  # noqa: E402

PAGE = ROOT / "docs/results/isostatic_refine.md"
FIGURE = ROOT / "docs/results/img/isostatic_refine.svg"
SWEEP = ROOT / "sweeps/examples/isostatic_refine.json"
TABLE = {"refine": ("isostatic_refine.db.gz", "isostatic_refine",
                    "sweeps/examples/isostatic_refine.json, run in a copy of the validation_e11 store")}
MU_P = (0.0, 0.4)


def pm(value, error, digits=3):
    if not finite(value):
        return "—"
    if not finite(error):
        return f"{value:.{digits}g}"
    return f"{value:.{digits}g} ± {error:.2g}"


def percent(x):
    return "—" if not finite(x) else f"{100 * x:.3g} %"


def cell(text):
    """Text for a table cell: a '|' (as in |g|) would end the cell."""
    return str(text).replace("|", "\\|")


def target_name(target):
    return target.get("line") or target.get("fit")


def target_goal(target):
    return f"±{100 * target['precision']:g} % in I*" if "line" in target else f"±{target['error']:g}"


def runs_added(decisions):
    """The decisions that added a run, and how many took a run the campaign had on to more strain
    (a decision with max_strain: not a run added)."""
    added = [d for d in decisions if not d.get("max_strain")]
    return added, len(decisions) - len(added)


def budget_section(refine, decisions, runs_by_id):
    added, longer = runs_added(decisions)
    measured = [runs_by_id[d["run_id"]]["cpu_seconds"] for d in added
                if d["run_id"] in runs_by_id and finite(runs_by_id[d["run_id"]].get("cpu_seconds"))]
    unfinished = [d for d in decisions if d["status"] in ("pending", "running")]
    return [
        "## The budget",
        "",
        f"Budget **{refine['budget_core_hours']:g} core-hours** for the whole campaign, grid included, as the cost "
        f"model counts it. Spent {refine['spent_core_hours']:.3g}; committed (spent + predicted for what is still to run) "
        f"{refine['committed_core_hours']:.3g}; left {refine['left_core_hours']:.3g}. The grid's runs were the "
        "validation campaign's (the same parameters, so the same run ids in the same store): they cost nothing new, and "
        "the model prices them without measured CPU time (that campaign ran before runs recorded it).",
        "",
        f"The refinement added **{len(added)} runs**" + (f" and took {longer} on to more strain" if longer else "") +
        f": {len(measured)} added runs finished with **{sum(measured) / 3600:.3g} CPU "
        f"core-hours** measured, predicted {sum(d['predicted_core_hours'] for d in decisions if finite(d.get('predicted_core_hours'))):.3g} "
        f"for all {len(decisions)} decisions" + (f"; {len(unfinished)} still to run when the store was archived" if unfinished else "") + ".",
        "",
    ]


def targets_section(refine):
    out = ["## Every target, per (μp, S)", "",
           "`state`: met, add (a run is to be added), stalled (nothing the bounds allow would help; the reason says "
           "why), budget (the budget is spent), waiting (a run of the column is still to end). For a line, I* with its error from `/crossovers` and the bracket "
           "[I_low, I_high] of the two runs it lies between; for a fit, its error now.", ""]
    for target in refine["targets"]:
        met = sum(1 for c in target["columns"] if c["met"])
        out += [f"### {target_name(target)}: {target_goal(target)} — met in {met} of {len(target['columns'])} columns",
                "", "| μp | S | state | now | I* | bracket | why |", "|---|---|---|---|---|---|---|"]
        for c in target["columns"]:
            now = percent(c["precision_now"]) if "line" in target else pm(c.get("error_now"), None)
            bracket = (f"[{c['I_low']:.3g}, {c['I_high']:.3g}]" if finite(c.get("I_low")) and finite(c.get("I_high"))
                       else "—")
            out.append(f"| {c['mu_p']:g} | {c['S']:g} | {c['state']} | {now} | {pm(c.get('I_star'), c.get('I_err'))} "
                       f"| {bracket} | {cell(c['reason'])} |")
        out.append("")
    return out


def line_named(analysis, mu_p, name):
    group = by_mu_p(analysis, "crossovers", mu_p)
    return next((l for l in group["lines"] if l["name"] == name), None) if group else None


def along_I(line):
    return sorted((p for p in line["points"] if p["along"] == "I"), key=lambda p: p["S"])


def lines_section(analysis):
    out = ["## The lines and μc(S) they give", "",
           "From `granular analyse` on the campaign (its crossovers: each crossing along I at a grid S, and the "
           "power law I* ∝ S^(−β) fitted through them).", "",
           "| line | μp | crossings along I (S: I* ± error) | β ± error | χ²/dof |", "|---|---|---|---|---|"]
    for name, label in (("isostatic", "isostatic (δZ_bulk = 0)"), ("gamma_tails", "Γ̇ tails (W(r > 3σ) = 2 W_G)")):
        for mu_p in MU_P:
            line = line_named(analysis, mu_p, name)
            if not line:
                continue
            points = ", ".join(f"{p['S']:g}: {pm(p['I'], p['I_err'])}" for p in along_I(line))
            fit = line["fit"]
            beta = "—" if fit.get("insufficient_data") else pm(fit.get("beta"), fit.get("beta_err"))
            chi = "—" if fit.get("insufficient_data") else f"{fit.get('chi2_dof'):.3g}"
            out.append(f"| {label} | {mu_p:g} | {points} | {beta} | {chi} |")
    out += ["", "| μp | μc per S (S: μc ± error) |", "|---|---|"]
    for mu_p in MU_P:
        group = by_mu_p(analysis, "fits", mu_p)
        per_S = group["mu_I"]["per_S"] if group else []
        out.append(f"| {mu_p:g} | " + ", ".join(f"{p['S']:g}: {pm(p.get('mu_c'), p.get('mu_c_err'))}" for p in per_S) + " |")
    out.append("")
    return out


def grid_sweep(sweep, grid=None, points=None):
    """The campaign's sweep without its refine section, on another set of runs, for `plan`."""
    out = {k: v for k, v in sweep.items() if k not in ("refine", "grid", "points", "comment")}
    out["name"] = "priced"
    if grid:
        out["grid"] = grid
    if points:
        out["points"] = points
    return out


def uniform_section(stores, sweep, runs, refine):
    """The campaign's runs priced by plan, against two uniform grids over the same S that pin the
    same crossings at least as tightly."""
    S_values = sorted({r["S"] for r in runs})
    used = [{"S": r["S"], "I": r["I_target"], "mu_p": r["mu_p"]} for r in runs]
    ours = stores.plan_sweep(grid_sweep(sweep, points=used))
    # Union: every I any run of that μp used, at every S.
    union_points = [{"S": S, "I": I, "mu_p": mu_p} for mu_p in MU_P
                    for I in sorted({round(r["I_target"], 12) for r in runs if r["mu_p"] == mu_p}) for S in S_values]
    union = stores.plan_sweep(grid_sweep(sweep, points=union_points))
    # Log-uniform: the widest bracket among the met line columns, as a constant ratio over the bounds.
    lo, hi = sweep["refine"]["bounds"]["I"]
    ratios = [c["I_high"] / c["I_low"] for t in refine["targets"] if "line" in t for c in t["columns"]
              if c["met"] and finite(c.get("I_low")) and finite(c.get("I_high")) and c["I_low"] > 0]
    ratio = max(ratios) if ratios else 10.0
    count = max(2, math.ceil(math.log(hi / lo) / math.log(ratio)) + 1)
    log_uniform = stores.plan_sweep(grid_sweep(sweep, grid={
        "S": S_values, "I": {"logspace": [lo, hi], "count": count}, "mu_p": list(MU_P)}))
    return [
        "## Against a uniform grid",
        "",
        "Each priced by `granular plan` (compiled-in calibration, every statistic converging: the added runs, which "
        "stop on their target's statistics, are priced as full runs here, so the refinement's own figure is an upper "
        "bound).",
        "",
        "| campaign | runs | core-hours (plan) | × the refinement's |",
        "|---|---|---|---|",
        f"| the refinement: the grid and the runs it added | {len(used)} | {ours:.3g} | 1 |",
        f"| every I the campaign used for a μp, at every S | {len(union_points)} | {union:.3g} | {union / ours:.2g} |",
        f"| I log-uniform over the bounds [{lo:g}, {hi:g}] at the widest met bracket's ratio {ratio:.3g} "
        f"({count} I), at every S | {count * len(S_values) * len(MU_P)} | {log_uniform:.3g} | {log_uniform / ours:.2g} |",
        "",
    ]


def runs_added_in(log):
    """The run ids a committed `granular run` log says the refinement added, in order."""
    path = HERE / log
    lines = path.read_text().splitlines() if path.exists() else []
    return ([l.split("added run ")[1].split(":")[0] for l in lines if "refine: added run" in l] +
            [l.split("more strain on run ")[1].split(":")[0] for l in lines if "refine: more strain on run" in l])


# The campaign's resumes with a newer policy, in the order they happened: each one's `granular run`
# log beside the store, and what its paragraph says of the runs it added ({lead}: "The last" for
# the last paragraph, else "Then").
RESUMES = [
    ("new_policy.log",
     "{n} decisions (from run {first} on) were made after the campaign was stopped (SIGTERM) and resumed with a "
     "newer build whose extension of an unbracketed column reads the slope at its end rather than the chord "
     "through its two ends (its log `new_policy.log` beside the store). Every decision before them is the chord's."),
    ("shape_policy.log",
     "{lead} {n} (from run {first} on) were made after a second stop and resume, with the build whose extension of "
     "an unbracketed isostatic column reads the line's shape, δZ_bulk = A((I/I*)^0.47 − 1) through the end run and "
     "its neighbour (README, the sweep reference's `refine`; its log `shape_policy.log`); each reason says which "
     "rule it used."),
    ("tighten_policy.log",
     "{lead} {n} (from run {first} on) were made after a third resume, with the build that decides a column as soon "
     "as its own runs have ended (a core free while another run goes on) and whose μc and δZ₀ fits at the lower I "
     "bound ask the same I again with half the tolerance (more strain, not more points; its log "
     "`tighten_policy.log`)."),
    ("interpolation_policy.log",
     "{lead} {n} (from run {first} on) were made after a fourth resume, with the build whose crossings carry the "
     "interpolation's error (README, \"Crossovers\": the chord's zero against a parabola's, since δZ_bulk bends in "
     "ln I). The isostatic crossings at μp 0.4 whose brackets were a factor 3–10 wide (the localized runs at I 0.01 "
     "left out) were no longer met, and each got a secant step; the tails at S 50 and 1000 likewise. The first of "
     "these resumes took its third run nearest the bracket, and one decision (the isostatic column at μp 0, S 50) "
     "came from a tails run just beyond a bracket end, its noise read as a bend; the build after it takes the "
     "nearest run at least half the bracket's width away, and decided the last one (both resumes' logs, in order, "
     "are `interpolation_policy.log`)."),
    ("fit_more_strain.log",
     "{lead} decision (run {first}) was made on 2026-12-25, resumed from the committed store with the build whose fits "
     "stalled at the lower I bound take their column's lowest run that ended at its max_strain on to more strain "
     "(README, the sweep reference's `refine`, `more_strain_for_fit`): μc at μp 0.4, S 20 (0.00334 against 0.003; "
     "its runs at the bound I 10⁻⁴ crossed their overlap bound, its run at 3·10⁻⁴ is left out as localized) took the grid's run "
     "at I 0.003 from 20 to 42 strain, run again from its start (the plain archive had not kept its end state), "
     "and met it (its log `fit_more_strain.log`)."),
]


def decisions_section(decisions):
    out = ["## The decisions log", "",
           "`granular export --db isostatic_refine.db --campaign isostatic_refine --decisions`: every run the "
           "refinement added, in the order decided, with the target it serves, the bracket it narrows, its predicted "
           "cost, the reason, and its state in the store.", ""]
    seen, resumes = set(), []
    for log, text in RESUMES:
        added = [run for run in runs_added_in(log) if run not in seen]
        seen.update(added)
        if added:
            resumes.append((text, added))
    for k, (text, added) in enumerate(resumes):
        lead = "The last" if k == len(resumes) - 1 else "Then"
        out += [text.format(lead=lead, n=len(added), first=added[0]), ""]
    return out + decisions_table(decisions)


def decisions_table(decisions):
    """The decisions log as a table: each added run, in the order decided."""
    out = ["| # | target | μp | S | I | bracket | predicted core-h | state | reason |", "|---|---|---|---|---|---|---|---|---|"]
    for k, d in enumerate(decisions, 1):
        out.append(f"| {k} | {d.get('target', '')} | {d.get('mu_p', 0):g} | {d.get('S', 0):g} | {d.get('I', 0):.3g} | "
                   f"[{d.get('I_low', 0):.3g}, {d.get('I_high', 0):.3g}] | {d.get('predicted_core_hours', 0):.3g} | "
                   f"{d['status']} | {cell(d.get('reason', ''))} |")
    out.append("")
    return out


def live_strains(text):
    """The progress lines of runs in flight, "  S=500 I=0.000255 mu_p=0  measuring  strain 3.14/20 ...":
    run (S, I, μp) -> the strains it was seen at, in order."""
    seen = {}
    for l in text.splitlines():
        parts = l.split()
        if len(parts) >= 5 and parts[0].startswith("S=") and "strain" in parts:
            seen.setdefault(" ".join(parts[:3]), []).append(parts[parts.index("strain") + 1])
    return seen


def kill_section():
    """The kill -9 experiment, from the two committed logs (the run killed, the run resumed)."""
    killed, resumed = HERE / "killed.log", HERE / "resumed.log"
    if not killed.exists() or not resumed.exists():
        return []
    before_text, after_text = killed.read_text(), resumed.read_text()
    before = [l.split("added run ")[1].split(":")[0] for l in before_text.splitlines() if "refine: added run" in l]
    after = [l.split("added run ")[1].split(":")[0] for l in after_text.splitlines() if "refine: added run" in l]
    repeated = sorted(set(before) & set(after))
    strains_before, strains_after = live_strains(before_text), live_strains(after_text)
    in_flight = [(run, strains_before[run][-1], strains_after[run][0]) for run in strains_before if run in strains_after]
    out = ["## Killed with SIGKILL mid-campaign, and resumed", "",
           "`kill -9` of `granular run` while the runs of a refinement round were in flight, then the same command "
           "again (its two logs, `killed.log` and `resumed.log`, are committed beside the store).", "",
           f"- Decisions before the kill: {len(before)}; after the resume: {len(after)} new ones; decided twice: "
           f"{len(repeated)}" + (f" ({', '.join(repeated)})" if repeated else "") + ".",
           f"- The first line of the resumed run: `{after_text.splitlines()[0].strip()}`." if after_text else "",
           "- The runs in flight at the kill, each resumed from its last checkpoint (the strain it was last seen at "
           "before the kill, and first after):", ""]
    out += [f"  - `{run}`: {last} before, {first} after" for run, last, first in in_flight]
    return out + ["", "An uninterrupted twin of this campaign would cost as much again, so the claim that the resumed "
                  "campaign decides as an uninterrupted one rests on the decisions being a function of the store "
                  "alone, and on the test that kills a small refined campaign after each of its decisions and "
                  "compares every decision and run with a campaign never interrupted "
                  "(`SlowRefineCampaign.KilledAfterEachDecisionResumesToTheSameDecisionsAndRuns`, "
                  "tests/e2e/refine_campaign_test.cpp).", ""]


def lowest_above_zero(column, runs):
    """The lowest-I finished run of a column whose finished runs all have dZ_bulk > 0, else None."""
    finished = [r for r in runs if r["mu_p"] == column["mu_p"] and r["S"] == column["S"]
                and finite(r.get("dZ_bulk")) and r["status"] in ("converged", "unconverged")]
    if not finished or any(r["dZ_bulk"] <= 0 for r in finished):
        return None
    return min(finished, key=lambda r: r["I"])


def below_bound_section(refine, runs):
    """The isostatic columns whose runs are all above zero down to the lower I bound: the crossing
    lies below it, and the line's next campaign (sweeps/examples/isostatic_stiff.json, bounds from
    10⁻⁵) takes it there."""
    target = next((t for t in refine["targets"] if t.get("line") == "isostatic"), None)
    # Stalled at the bound, or waiting for a run still to end, with every finished run above zero.
    stalled = [(c, lowest) for c in (target["columns"] if target else [])
               if (c["state"] == "stalled" and "g > 0" in c["reason"] and "bound" in c["reason"])
               or c["state"] == "waiting" for lowest in [lowest_above_zero(c, runs)] if lowest]
    if not stalled:
        return []
    with_results = {r["run_id"] for r in runs}  # `granular export` lists the runs with a result
    parts = []
    for c, lowest in stalled:
        open_runs = sorted(d["I"] for d in refine["added_runs"] if d.get("mu_p") == c["mu_p"]
                           and d.get("S") == c["S"] and d["run_id"] not in with_results)
        parts.append(f"μp {c['mu_p']:g}, S {c['S']:g}: `dZ_bulk` {pm(lowest['dZ_bulk'], lowest.get('dZ_bulk_err'))} "
                     f"at I {lowest['I']:.3g}, its lowest finished run"
                     + (f" (its run at I {', '.join(f'{i:.3g}' for i in open_runs)} was still to end when the "
                        "store was archived)" if open_runs else ""))
    return ["**Below the bound.** " + "; ".join(parts) + ". There the isostatic crossing lies below the lower I bound of 10⁻⁴ "
            "(the column stalls, or waits for its run at the bound); `sweeps/examples/isostatic_stiff.json` (S 1000 and 2000, bounds from 10⁻⁵) continues "
            "the line there.", ""]


def page(stores, sweep):
    analysis = stores.analysis(("refine",))
    refine = analysis["refine"]
    decisions = stores.decisions("refine")
    runs = stores.runs("refine")
    runs_by_id = {r["run_id"]: r for r in runs}
    size_kb = stores.archive_size("refine") / 1000
    parts = [
        "# The isostatic line, μc(S) and the tails line, by refinement (issue 25)",
        "",
        "Generated by `docs/results/data/isostatic_refine/make_page.py` from the committed store "
        f"`docs/results/data/isostatic_refine/isostatic_refine.db.gz` ({size_kb:.0f} kB): edit the script, not this "
        "page; CI regenerates it and fails if it differs.",
        "",
        "The campaign: `sweeps/examples/isostatic_refine.json`, the validation grid (μp 0 and 0.4; S 20, 50, 100, 200, "
        "500, 1000; I 10⁻³ to 0.2, and 3·10⁻⁴ at S ≤ 100; N 500, H 25) with a `refine` section: the isostatic line "
        "and the Γ̇ tails line to ±10 % in I* at every S, μc per S to ±0.003, new runs within I [10⁻⁴, 0.3], "
        f"a budget of {sweep['refine']['budget_core_hours']:g} core-hours. Run as "
        "`nice -n 19 granular run sweeps/examples/isostatic_refine.json --db iso.db --jobs 2` in a copy of the "
        "validation store, on this 2-core machine.",
        "",
        "![I* against S: the crossings with their brackets](img/isostatic_refine.svg)",
        "",
    ]
    parts += ["The same store on the dashboard (`granular serve --db <the store, gunzipped> --jobs 0 --port 8578`, then "
              "`node docs/results/data/validation/screenshots.mjs http://127.0.0.1:8578 2 <folder>`): the Refinement "
              "panel, and Fig. 5 with each target's bracket now shaded and the added runs listed.", "",
              "| | |", "|---|---|",
              "| ![Fig. 5, μp 0](img/isostatic_refine/fig-5-0.png) | ![Fig. 5, μp 0.4](img/isostatic_refine/fig-5-0_4.png) |",
              "", "![The Refinement panel](img/isostatic_refine/refine-panel.png)", ""]
    parts += budget_section(refine, decisions, runs_by_id)
    parts += lines_section(analysis)
    parts += below_bound_section(refine, runs)
    parts += targets_section(refine)
    parts += uniform_section(stores, sweep, runs, refine)
    parts += kill_section()
    parts += decisions_section(decisions)
    return "\n".join(parts), crossing_figure(analysis, refine)


def write_page(doc, script, table, here, sweep, page_of, page, figure):
    """A refined campaign's page and its figure: the stores of `table` (in `here`) read by the
    binary the command line names, `page_of(stores, the sweep)` -> (text, svg), written to `page`
    and `figure` (with --check, compared only)."""
    args = page_arguments(doc, ROOT)
    stores = Stores(args.binary, table, here)
    try:
        text, svg = page_of(stores, json.loads(sweep.read_text()))
    finally:
        stores.close()
    return write_pages({page: text, figure: svg}, args.check, script, ROOT)


def main():
    return write_page(__doc__, __file__, TABLE, HERE, SWEEP, page, PAGE, FIGURE)


if __name__ == "__main__":
    sys.exit(main())
