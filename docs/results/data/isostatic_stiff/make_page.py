#!/usr/bin/env python3
"""docs/results/isostatic_stiff.md and its figure, from the committed store next to this script
(issue 25: the isostatic line at S 1000 and 2000 by refinement, and β over S 20-2000 with
isostatic_refine's crossings; no number typed by hand).

    docs/results/data/isostatic_stiff/make_page.py [--binary build/bin/granular] [--check]

The store (isostatic_stiff.db.gz, `granular archive --no-series` of the campaign's store, which
began as a copy of isostatic_refine's) and isostatic_refine's own committed store (its campaign
as it has gone on since, ../isostatic_refine/isostatic_refine.db.gz) are read through `granular
analyse` (the two campaigns joined: the crossings and β over every S; the refinement's state),
`granular export` (each run; `--decisions`) and `granular plan` (what a grid would cost, on the
compiled-in calibration). stiff_fits.db.gz beside it is the store of stiff_fits, the same grid at S 2000
with isostatic_refine's μc and tails targets, read the same way. The campaign's own `granular run` logs beside the store give the
decisions a free core took while another run went on. With --check nothing is written: it exits
1 if the page differs (CI: DocsPages.IsostaticStiffPageIsWhatItsCommittedStoreGives).
"""
import math
import importlib.util
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[3]
REFINE_DIR = HERE.parent / "isostatic_refine"
sys.path.insert(0, str(HERE.parent / "validation_e11"))
sys.path.insert(0, str(REFINE_DIR))

from stores import by_mu_p, finite  # noqa: E402
from figure import crossing_figure  # noqa: E402

# isostatic_refine's page: its sections read a refined campaign and are reused here.
_spec = importlib.util.spec_from_file_location("isostatic_refine_page", REFINE_DIR / "make_page.py")
refine_page = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(refine_page)

PAGE = ROOT / "docs/results/isostatic_stiff.md"
FIGURE = ROOT / "docs/results/img/isostatic_stiff.svg"
SWEEP = ROOT / "sweeps/examples/isostatic_stiff.json"
ARCHIVE = "isostatic_stiff.db.gz"
RESUMABLE = "isostatic_stiff_resumable.db.gz"  # `granular archive --resumable`: resumes the campaign
TABLE = {"stiff": (ARCHIVE, "isostatic_stiff", "sweeps/examples/isostatic_stiff.json"),
         "refine": ("../isostatic_refine/isostatic_refine.db.gz", "isostatic_refine",
                    "sweeps/examples/isostatic_refine.json, its own committed store"),
         "fits": ("stiff_fits.db.gz", "stiff_fits", "sweeps/examples/stiff_fits.json")}
FITS_SWEEP = ROOT / "sweeps/examples/stiff_fits.json"
LOGS = sorted(HERE.glob("run_*.log"))  # the campaign's `granular run` stderr, one per session
MU_P = refine_page.MU_P
pm, cell, lowest_above_zero = refine_page.pm, refine_page.cell, refine_page.lowest_above_zero


def isostatic(refine):
    return next((t for t in refine["targets"] if t.get("line") == "isostatic"), {"columns": []})


def budget_section(refine, decisions, runs_by_id, grid_runs):
    added, longer = refine_page.runs_added(decisions)
    decided = list(dict.fromkeys(d["run_id"] for d in decisions))  # each run once
    # The store's state now (the decisions log's; export's status is its latest result's, which a
    # run reopened for more strain keeps until it ends again)
    state = {d["run_id"]: d.get("status") for d in decisions}
    ended = [i for i in decided if i in runs_by_id and state[i] not in ("pending", "running")]
    measured = [runs_by_id[i]["cpu_seconds"] for i in ended if finite(runs_by_id[i].get("cpu_seconds"))]
    grid_cpu = [r["cpu_seconds"] for r in grid_runs if finite(r.get("cpu_seconds"))]
    unfinished = [i for i in decided if i not in ended]
    return [
        "## The budget", "",
        f"Budget **{refine['budget_core_hours']:g} core-hours** for the whole campaign, grid included, as the cost "
        f"model counts it. Spent {refine['spent_core_hours']:.3g}; committed (spent + predicted for what is still to "
        f"run) {refine['committed_core_hours']:.3g}; left {refine['left_core_hours']:.3g}.", "",
        f"The grid's new runs (S 2000; its S 1000 runs are isostatic_refine's, the same runs in both stores): {len(grid_cpu)} "
        f"with **{sum(grid_cpu) / 3600:.3g} CPU core-hours** measured. The refinement added **{len(added)} runs**"
        + (f" and took {longer} on to more strain" if longer else "") + ": "
        f"{len(measured)} finished with **{sum(measured) / 3600:.3g} CPU core-hours** measured, predicted "
        f"{sum(d['predicted_core_hours'] for d in decisions if finite(d.get('predicted_core_hours'))):.3g} for all "
        f"{len(decisions)} decisions" + (f"; {len(unfinished)} still to run when the store was archived" if unfinished else "")
        + ".", ""]


def line_section(joined, alone, refine, runs):
    """The isostatic crossings over every S (both campaigns), β there and over isostatic_refine's S
    alone, and the columns not located yet."""
    out = ["## The isostatic line over S 20–2000", "",
           "From `granular analyse --campaign isostatic_stiff --with <isostatic_refine's store>:isostatic_refine`: each crossing "
           "δZ_bulk = 0 along I at an S, and the power law I* ∝ S^(−β) fitted through them; beside it, β from "
           "isostatic_refine's campaign alone.", "",
           "| μp | crossings along I (S: I* ± error) | β ± error (every S) | χ²/dof | β ± error (isostatic_refine alone) |",
           "|---|---|---|---|---|"]
    for mu_p in MU_P:
        line = refine_page.line_named(joined, mu_p, "isostatic")
        before = refine_page.line_named(alone, mu_p, "isostatic")
        if not line:
            continue
        points = ", ".join(f"{p['S']:g}: {pm(p['I'], p['I_err'])}" for p in refine_page.along_I(line))

        def beta(l):
            fit = l["fit"] if l else {"insufficient_data": True}
            return "—" if fit.get("insufficient_data") else pm(fit.get("beta"), fit.get("beta_err"))
        chi = "—" if line["fit"].get("insufficient_data") else f"{line['fit'].get('chi2_dof'):.3g}"
        out.append(f"| {mu_p:g} | {points} | {beta(line)} | {chi} | {beta(before)} |")
    out.append("")
    out += local_slopes(joined)
    open_columns = [c for c in isostatic(refine)["columns"] if not c["met"]]
    if open_columns:
        out += ["Not located yet at this campaign's S:", ""]
        for c in open_columns:
            lowest = lowest_above_zero(c, runs)
            where = (f"`dZ_bulk` {pm(lowest['dZ_bulk'], lowest.get('dZ_bulk_err'))} at I {lowest['I']:.3g}, its lowest "
                     "finished run: I* lies below it" if lowest else "not within its precision yet")
            out.append(f"- μp {c['mu_p']:g}, S {c['S']:g} ({c['state']}): {where}. Next: {cell(c['reason'])}.")
        out.append("")
    return out


def local_slopes(joined):
    """β between neighbouring S, the two crossings' errors in quadrature: where one power law
    through every S fits badly (χ²/dof), whether the line steepens or flattens."""
    out = ["The seed fits one power law: the isostatic line \"follows the empirical power law I ∝ S^−β\" with "
           "\"β ≃ 1.7 … independent of μp, within error bars\" (its Sec. \"Cross-overs between regimes\"). The local slope "
           "between neighbouring S, β_k = ln(I*_k/I*_k+1)/ln(S_k+1/S_k), its error the two "
           "crossings' relative errors in quadrature over ln(S_k+1/S_k), shows where one power law holds:", "",
           "| μp | S | β_k ± error |", "|---|---|---|"]
    verdicts = []
    for mu_p in MU_P:
        line = refine_page.line_named(joined, mu_p, "isostatic")
        points = sorted(refine_page.along_I(line), key=lambda p: p["S"]) if line else []
        slopes = []
        for a, b in zip(points, points[1:]):
            span = math.log(b["S"] / a["S"])
            slope = math.log(a["I"] / b["I"]) / span
            error = math.hypot(a["I_err"] / a["I"], b["I_err"] / b["I"]) / span
            slopes.append((a["S"], b["S"], slope, error))
            out.append(f"| {mu_p:g} | {a['S']:g}–{b['S']:g} | {pm(slope, error)} |")
        if len(slopes) >= 2:
            first, last = slopes[0], slopes[-1]
            gap = (last[2] - first[2]) / math.hypot(first[3], last[3])
            rising = all(b[2] > a[2] for a, b in zip(slopes, slopes[1:]))
            verdicts.append(
                f"μp {mu_p:g}: β_k goes from {first[2]:.3g} (S {first[0]:g}–{first[1]:g}) to {last[2]:.3g} "
                f"(S {last[0]:g}–{last[1]:g}), {abs(gap):.2g} errors apart"
                + (", rising at every step: the line steepens with S, and one power law does not describe it"
                   if rising and gap > 3 else
                   ": steeper at the largest S than at the smallest, and one power law does not describe it"
                   if gap > 3 else
                   ": shallower at the largest S than at the smallest, and one power law does not describe it"
                   if gap < -3 else ": within 3 errors, one power law is not ruled out"))
    out.append("")
    if verdicts:
        out += ["; ".join(verdicts) + ".", ""]
    return out


def plateau_section(joined, refine):
    """Where the line's crossing is decided: δZ_bulk's plateau δZ₀ at each S (analyse's per-S fit
    δZ_bulk = δZ₀ + c I^γ) against the law −δZ₀ ∝ S^exponent analyse fits through them (the
    seed's S^(−1/2)), for the S where a column stalled."""
    stalled = [c for c in isostatic(refine)["columns"] if c["state"] == "stalled"]
    out = ["## Where the crossing is decided: δZ_bulk's plateau", "",
           "The crossing lies where δZ_bulk = δZ₀ + c I^γ reaches zero, I* = (−δZ₀/c)^(1/γ), so it is decided by the "
           "plateau δZ₀ (the seed: −δZ₀ ∝ S^(−1/2)). Per S, analyse's fit of δZ_bulk over the runs of both campaigns, "
           "and the power law −δZ₀ = A S^(−k) analyse fits through every S's δZ₀:", "",
           "| μp | S | δZ₀ ± error (χ²/dof) | on the law | (δZ₀ − law)/error |", "|---|---|---|---|---|"]
    for mu_p in MU_P:
        fits = by_mu_p(joined, "fits", mu_p)
        counted = fits["dZ_I"]["by_count"].get("dZ_bulk") if fits else None
        if not counted:
            continue
        law = counted["dZ0_vs_S"]
        for row in counted["per_S"]:
            if row.get("insufficient_data") or not finite(row.get("dZ0")):
                continue
            on_law = -law["prefactor"] * row["S"] ** law["exponent"] if not law.get("insufficient_data") else None
            pull = (row["dZ0"] - on_law) / row["dZ0_err"] if on_law is not None and row["dZ0_err"] else None
            out.append(f"| {mu_p:g} | {row['S']:g} | {pm(row['dZ0'], row['dZ0_err'])} ({row['chi2_dof']:.2g}) | "
                       f"{'—' if on_law is None else f'{on_law:.3g}'} | {'—' if pull is None else f'{pull:+.1f}'} |")
        if not law.get("insufficient_data"):
            out.append(f"| {mu_p:g} | law | A = {pm(law['prefactor'], law['prefactor_err'])}, "
                       f"k = {pm(-law['exponent'], law['exponent_err'])} (χ²/dof {law['chi2_dof']:.2g}) | | |")
    out.append("")
    for c in stalled:
        out.append(f"- μp {c['mu_p']:g}, S {c['S']:g} stalled: {cell(c['reason'])}. Where δZ_bulk has levelled off "
                   "at zero within the runs' noise, the crossing is not resolved at this N and strain: a lower I "
                   "measures the plateau again. The table gives, per S, how far the fitted plateau lies from the law "
                   "through every S.")
    return out + [""] if stalled else out


def idle_core_section():
    """The decisions a free core took while another run went on, from the committed run logs."""
    if not LOGS:
        return []
    events, current = [], None
    for log in LOGS:
        for line in log.read_text().splitlines():
            if "refine: a core is free" in line:
                current = {"log": log.name, "running": line.split("free, ")[1].split(" running")[0], "added": []}
                events.append(current)
            elif "refine: added run" in line and current is not None:
                current["added"].append(line.split("added run ")[1].split(":")[0])
            elif "refine: more strain on run" in line and current is not None:
                current["added"].append(line.split("more strain on run ")[1].split(":")[0] + " (more strain)")
            elif "refine:" not in line:
                current = None
    out = ["## A free core decides the columns whose runs have ended", "",
           "A column (μp, S) is decided once its own runs have ended, also while another column's run goes on "
           "(README, the sweep reference's `refine`); before, the campaign decided only once every run of a round had "
           "ended, and one core idled meanwhile. The campaign's `granular run` logs, committed beside the store "
           f"({', '.join(f'`{log.name}`' for log in LOGS)}), say each time it happened:", ""]
    if not events:
        return out + ["- none yet in these logs.", ""]
    out += [f"- `{e['log']}`: with {e['running']} run(s) going on, added {', '.join(f'`{r}`' for r in e['added'])}"
            for e in events]
    return out + ["", "Per column the decisions are the same in whatever order the columns finish "
                  "(`Refinement.AColumnDecidedOnItsOwnRunsGivesTheSameRunsInWhateverOrderTheColumnsFinish`); where the "
                  "budget binds, which column's run is admitted last can follow that order.", ""]


def tail_ratios(analysis, mu_p):
    """The tails' g at each run, by I: W beyond 3σ_core (snapped to a bin edge) over twice the
    Gaussian's weight there, with its error (None: it needs 3 or more non-empty bins beyond the
    threshold), from analyse's Γ̇ p.d.f. fits: [(I, W/(2 W_G), error)]."""
    group = by_mu_p(analysis, "fits", mu_p)
    out = []
    for f in sorted(group["gamma_pdf"] if group else [], key=lambda f: f["I"]):
        tail = f.get("tail_weight") or {}
        if not tail.get("measured") or not finite(tail.get("gaussian_weight")) or not tail["gaussian_weight"] > 0:
            continue
        twice = 2 * tail["gaussian_weight"]
        error = tail.get("weight_err")
        out.append((f["I"], tail["weight"] / twice, error / twice if finite(error) else None))
    return out


def fits_section(stores):
    """μc(S) and the Γ̇ tails line over S 20–2000: stiff_fits (isostatic_refine's μc and tails
    targets at S 2000, its own store) joined with isostatic_refine (S 20–1000)."""
    if not stores.has("fits"):
        return []
    sweep = json.loads(FITS_SWEEP.read_text())
    joined = stores.analysis(("fits", "refine"), gamma=True)
    fits_alone = stores.analysis(("fits",), gamma=True)
    fits_refine = fits_alone["refine"]
    decisions = stores.decisions("fits")
    targets = {t.get("fit") or t.get("line"): t for t in sweep["refine"]["targets"]}
    tolerance, precision = targets["mu_c"]["error"], targets["gamma_tails"]["precision"]
    lo, hi = sweep["refine"]["bounds"]["I"]
    out = ["## μc(S) and the Γ̇ tails line over S 20–2000", "",
           f"isostatic_refine's other two targets, μc per S to ±{tolerance:g} and the Γ̇ tails line to "
           f"±{100 * precision:g} % in I*, at the S this campaign adds: `sweeps/examples/stiff_fits.json`, S 2000, the "
           "same grid, system and convergence as this campaign's S 2000 (so the same runs, the same ids and, the "
           f"engine being deterministic, the same results), new runs within I [{lo:g}, {hi:g}], a budget of "
           f"{sweep['refine']['budget_core_hours']:g} core-hours; run as `nice -n 19 granular run "
           "sweeps/examples/stiff_fits.json --db fits.db --jobs 1` in a store of its own while this campaign ran (one "
           "`run` per store), archived beside this one (`stiff_fits.db.gz`). Spent "
           f"{fits_refine['spent_core_hours']:.3g} core-hours by the cost model, {len(decisions)} decisions. From "
           "`granular analyse --campaign stiff_fits --with <isostatic_refine's store>:isostatic_refine`:", "",
           "| μp | μc per S (S: μc ± error) | within ±%g |" % tolerance, "|---|---|---|"]
    for mu_p in MU_P:
        group = by_mu_p(joined, "fits", mu_p)
        per_S = [p for p in (group["mu_I"]["per_S"] if group else []) if not p.get("insufficient_data")]
        met = sum(1 for p in per_S if finite(p.get("mu_c_err")) and p["mu_c_err"] <= tolerance)
        out.append(f"| {mu_p:g} | " + ", ".join(f"{p['S']:g}: {pm(p.get('mu_c'), p.get('mu_c_err'))}" for p in per_S)
                   + f" | {met} of {len(per_S)} S |")
    out += ["", "| μp | Γ̇ tails crossings along I (S: I* ± error) | within ±%g %% | β ± error | χ²/dof |" % (100 * precision),
            "|---|---|---|---|---|"]
    for mu_p in MU_P:
        line = refine_page.line_named(joined, mu_p, "gamma_tails")
        if not line:
            continue
        points = refine_page.along_I(line)
        met = sum(1 for p in points if finite(p.get("I_err")) and p["I_err"] <= precision * p["I"])
        fit = line["fit"]
        beta = "—" if fit.get("insufficient_data") else pm(fit.get("beta"), fit.get("beta_err"))
        chi = "—" if fit.get("insufficient_data") else f"{fit.get('chi2_dof'):.3g}"
        out.append(f"| {mu_p:g} | " + ", ".join(f"{p['S']:g}: {pm(p['I'], p['I_err'])}" for p in points)
                   + f" | {met} of {len(points)} S | {beta} | {chi} |")
    out.append("")
    missing = [(mu_p, m) for mu_p in MU_P for line in [refine_page.line_named(joined, mu_p, "gamma_tails")] if line
               for m in line["missing"]]
    out += [f"- no tails crossing at μp {mu_p:g}, S {m['S']:g}: {cell(m['reason'])}." for mu_p, m in missing]
    # How long the added tails runs measured: they stop on I (sched::kTargetStatistics), and the
    # tail's weight is read from the Γ̇ p.d.f. over that window alone.
    fits_runs = {r["run_id"]: r for r in stores.runs("fits")}
    tails = [fits_runs[d["run_id"]] for d in decisions if d.get("target") == "gamma_tails" and d["run_id"] in fits_runs]
    measured = [r["strain"] - r["measuring_start_strain"] for r in tails
                if finite(r.get("strain")) and finite(r.get("measuring_start_strain"))]
    if measured:
        out.append(f"- the {len(measured)} tails runs stiff_fits added stop on I, as every tails run the refinement adds "
                   f"(isostatic_refine's too), and measured {min(measured):.2g}–{max(measured):.2g} strain: the tail's "
                   "weight W(r > 3σ) is read from the Γ̇ p.d.f. of that window, and its error from the tail's "
                   "bin-to-bin scatter. The line is not a power law in S over S 20–2000 (χ²/dof above): the "
                   "crossings move by more than their errors from one S to the next.")
    out += [""] if missing or measured else []
    out += ["The tail's weight against the line's criterion at S 2000, run by run (analyse's Γ̇ p.d.f. fits: W = "
            "the weight beyond r_t, the first bin edge at or above 3σ_core, W_G the Gaussian's; g = ln(W/2W_G), > 0 "
            "below the line; no error where fewer than 3 bins beyond r_t hold counts, and there the crossing's error "
            "is the bracket's resolution):", "", "| μp | I: W/(2 W_G) ± error |", "|---|---|"]
    for mu_p in MU_P:
        rows = [f"{I:.3g}: {ratio:.2f}" + (f" ± {error:.2f}" if finite(error) else " (no error)")
                for I, ratio, error in tail_ratios(fits_alone, mu_p)]
        out.append(f"| {mu_p:g} | {', '.join(rows)} |")
    out.append("")
    # Where the runs past the crossing carry no error, say what the crossing's error is.
    for mu_p in MU_P:
        line = refine_page.line_named(fits_alone, mu_p, "gamma_tails")
        for point in refine_page.along_I(line) if line else []:
            past = [(ratio, error) for I, ratio, error in tail_ratios(fits_alone, mu_p)
                    if I >= point["I_above"] * (1 - 1e-9)]
            bare = [ratio for ratio, error in past if not finite(error)]
            if past and len(bare) == len(past) and point.get("error_from_bracket"):
                out += [f"At μp {mu_p:g}, S {point['S']:g} every run from the crossing's upper run on (I "
                        f"{point['I_above']:.3g} and above) has no error and W/(2 W_G) {min(bare):.2f}–"
                        f"{max(bare):.2f}: the tail sits near the line's criterion over that whole range, and the "
                        f"crossing's ±{100 * point['I_err'] / point['I']:.2g} % is the bracket's resolution, not a "
                        "measure of where in that band W = 2 W_G holds. The policy reads a bracket without errors as "
                        "resolved to its width, so it asks for no more strain there; more strain or more grains on "
                        "those runs would give their tails an error.", ""]
    targets_table = refine_page.targets_section(fits_refine)
    targets_table[0] = "### stiff_fits: every target at S 2000"
    out += targets_table
    out += ["### stiff_fits: the decisions log", "",
            "`granular export --db stiff_fits.db --campaign stiff_fits --decisions`.", ""]
    return out + (refine_page.decisions_table(decisions) if decisions else ["No run was added.", ""])


def merged_refine(refine, alone_refine):
    """The campaign's refinement state, with isostatic_refine's isostatic columns at the S this
    campaign does not have (the figure draws every bracket)."""
    S_here = {(c["mu_p"], c["S"]) for c in isostatic(refine)["columns"]}
    extra = [c for c in isostatic(alone_refine)["columns"] if (c["mu_p"], c["S"]) not in S_here]
    targets = [dict(t, columns=t["columns"] + extra) if t.get("line") == "isostatic" else t
               for t in refine["targets"]]
    return dict(refine, targets=targets)


def page(stores, sweep):
    joined = stores.analysis(("stiff", "refine"), gamma=False)
    alone = stores.analysis(("refine",), gamma=False)
    stiff = stores.analysis(("stiff",), gamma=False)
    refine = stiff["refine"]
    decisions = stores.decisions("stiff")
    runs = stores.runs("stiff")
    runs_by_id = {r["run_id"]: r for r in runs}
    added_ids = {d["run_id"] for d in decisions}
    earlier = {r["run_id"] for r in stores.runs("refine")}
    grid_runs = [r for r in runs if r["run_id"] not in added_ids and r["run_id"] not in earlier]
    size_kb = stores.archive_size("stiff") / 1000
    lo, hi = sweep["refine"]["bounds"]["I"]
    below = [(c["S"], lowest["I"], c["mu_p"]) for c in isostatic(refine)["columns"] if not c["met"]
             for lowest in [lowest_above_zero(c, runs)] if lowest]
    parts = [
        "# The isostatic line at S 1000 and 2000, β over S 20–2000, and μc(S) and the tails line to S 2000, by "
        "refinement (issue 25)", "",
        "Generated by `docs/results/data/isostatic_stiff/make_page.py` from the committed store "
        f"`docs/results/data/isostatic_stiff/{ARCHIVE}` ({size_kb:.0f} kB): edit the script, not this page; CI "
        "regenerates it and fails if it differs.", "",
        f"The campaign: `sweeps/examples/isostatic_stiff.json`, S {', '.join(f'{S:g}' for S in sweep['grid']['S'])}, "
        f"μp 0 and 0.4, the grid's I {', '.join(f'{I:g}' for I in sweep['grid']['I'])} (N 500, H 25), with a `refine` "
        f"section: the isostatic line to ±{100 * sweep['refine']['targets'][0]['precision']:g} % in I* at every S, new "
        f"runs within I [{lo:g}, {hi:g}] (isostatic_refine stopped at 10⁻⁴), warm starts, a budget of "
        f"{sweep['refine']['budget_core_hours']:g} core-hours. Run as `nice -n 19 granular run "
        "sweeps/examples/isostatic_stiff.json --db stiff.db --jobs 2` in a copy of isostatic_refine's store "
        "([isostatic_refine.md](isostatic_refine.md)), whose S 1000 runs are this grid's, on this 2-core machine, "
        "stopped with SIGTERM and resumed between sessions."
        + (f" `{RESUMABLE}` beside the store is the same store as `granular archive --resumable --no-series` wrote "
           "it at the last stop, the unfinished runs' checkpoints kept: `gunzip -c` it to `stiff.db` and the same "
           "command resumes the campaign where it stopped, on any machine (a new machine starts without the working "
           "store: this campaign's two running runs once started over from nothing)."
           if (HERE / RESUMABLE).exists() else ""), "",
        "![I* against S: the crossings with their brackets](img/isostatic_stiff.svg)", ""]
    parts += budget_section(refine, decisions, runs_by_id, grid_runs)
    parts += line_section(joined, alone, refine, runs)
    parts += plateau_section(joined, refine)
    parts += refine_page.targets_section(refine)
    if any(c["met"] for c in isostatic(refine)["columns"]):
        parts += refine_page.uniform_section(stores, sweep, runs, refine)
    else:  # a uniform grid's spacing is set by the precision the met brackets reached
        parts += ["## Against a uniform grid", "", "No column of this campaign is met yet, so there is no precision "
                  "reached to price a uniform grid at; [isostatic_refine.md](isostatic_refine.md) has the comparison "
                  "for S 20–1000.", ""]
    parts += fits_section(stores)
    parts += idle_core_section()
    parts += ["## The decisions log", "",
              "`granular export --db isostatic_stiff.db --campaign isostatic_stiff --decisions`: every run the "
              "refinement added, in the order decided.", ""]
    parts += refine_page.decisions_table(decisions)
    lines = (("isostatic", "isostatic", "none"),)
    return "\n".join(parts), crossing_figure(joined, merged_refine(refine, alone["refine"]), lines, below)


def main():
    return refine_page.write_page(__doc__, __file__, TABLE, HERE, SWEEP, page, PAGE, FIGURE)


if __name__ == "__main__":
    sys.exit(main())
