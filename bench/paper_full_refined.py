#!/usr/bin/env python3
"""The paper's full grid under 880 core-hours (issue 25, item 5): `granular plan` on
sweeps/examples/paper_full.json and on sweeps/examples/paper_full_refined.json, by lever and by
region, and an a-priori estimate of what the refined file's refinement adds.

  GRANULAR=build/bin/granular python3 bench/paper_full_refined.py \
      [--out docs/perf/data/paper_full_refined.json]

Nothing runs. Every core-hour printed is `granular plan`'s (compiled-in calibration). What is the
model's a-priori estimate, not plan's, is which runs the refinement will add: per (mu_p, S) column
of the refined grid and per target, the runs the policy of analysis/refinement.hpp adds until
its own stopping criteria hold on a model of the column's data (bench/refined_columns.py, the
rules in bench/policy_simulation.py): extension toward the line's expected I*(S), then narrowing
while the located crossing's expected error exceeds the line's precision; for mu_c, alpha and dZ0
a lower I while the fit's expected error (the linearised covariance of analysis's weighted least
squares, on the fitted laws) exceeds the target's. I*(S) comes from the crossings `granular
analyse` measures in the committed validation store
(docs/results/data/validation_e11/validation_e11.db.gz), joined with the same cell's two low-I
stores (stiff_corner, validation_e11_low_I), extrapolated by the power laws it fits. Each run's
errors: a noise model fitted on those stores' N 500 runs (policy_simulation.NoiseModel),
scaled to N 2000 and to the strain plan gives the run, checked against the N 2000 runs of the
size study. No random draws: the estimate is deterministic. Those runs are then priced by
`granular plan` on a points sweep per set of stopping statistics and rel_tol, each run stopping
on its targets' statistics (sched/refine_spec.hpp kTargetStatistics, read from the header) at
their rel_tol (kTargetRelTol, read the same way: the isostatic line's a third of its precision;
a run two targets share at the tighter, the sweep's where one keeps it); its noise is modelled
at that rel_tol's strain. The
per-column runs, and how each column ends, are in the output's "columns"; the old fixed guesses
(2 narrowing runs per crossing; fits by fixed steps) are a sensitivity row.
"""
import argparse
import copy
import gzip
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter, defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402
from policy_simulation import group_of, round3  # noqa: E402
from refined_columns import (Context, alpha_runs, bound_runs, fit_runs, line_runs, noise_summary,  # noqa: E402
                             old_fit_runs, show_bound_runs, show_noise)

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
EXAMPLES = os.path.join(ROOT, "sweeps", "examples")
STORES = [os.path.join(ROOT, "docs", "results", "data", "validation_e11", name + ".db.gz")
          for name in ("validation_e11", "stiff_corner", "validation_e11_low_I")]
# The N 2000 runs of the size study (engine 11, the same cell): the noise model's check.
CHECK_STORES = [os.path.join(ROOT, "docs", "results", "data", "validation_e11", name + ".db.gz")
                for name in ("size_N2000_e11", "size_N2000_e11_frictional", "size_N2000_e11_stiff")]
ALL = ["mu", "I", "phi", "Z", "dZ", "Ep", "dEk"]  # engine::statistics::kStoppingStatistics, in order
CHEAP = ["mu", "phi", "Z", "dZ", "Ep"]  # converge within min_strain at low I (cost_model.md)
DT_RULE = [{"where": {"S": {"min": 1e4}}, "system": {"dt_fraction": 0.1}}]  # dt_rule.md, every statistic
STRETCH_TARGET = 300  # core-hours, issue 13's stretch target (campaign_cost.md)
OLD_NARROWING_RUNS = 2  # the old guess per located crossing: a secant step and its safeguard


plan = peers.granular_plan


def refine_spec_table(name):
    """The text of the constexpr table `name` in sched/refine_spec.hpp, from its opening brace to
    its closing "};", for the readers below (so that the script and the C++ stay in step)."""
    with open(os.path.join(ROOT, "sched", "refine_spec.hpp")) as f:
        text = f.read()
    table = text[text.index(name + "[] = {"):]
    return table[:table.index("};")]


def target_statistics():
    """kTargetStatistics of sched/refine_spec.hpp: what a run added for each target stops on."""
    rows = re.findall(r'\{"(\w+)", \{"(\w*)", "(\w*)", "(\w*)"\}\}', refine_spec_table("kTargetStatistics"))
    return {row[0]: [s for s in row[1:] if s] for row in rows}


def target_rel_tol():
    """kTargetRelTol of sched/refine_spec.hpp: {target: of_precision}, the rel_tol of a run added
    for that line as a fraction of its precision (a line not listed: the sweep's)."""
    rows = re.findall(r'\{"(\w+)", ([0-9.]+)(?: / ([0-9.]+))?\}', refine_spec_table("kTargetRelTol"))
    return {name: float(a) / float(b or 1) for name, a, b in rows}


def I_band(I):
    return ("I < 1e-4" if I < 1e-4 * 0.999 else "1e-4 <= I < 1e-3" if I < 1e-3 * 0.999
            else "1e-3 <= I < 1e-2" if I < 1e-2 * 0.999 else "I >= 1e-2")


def S_band(S):
    return "S 20-100" if S <= 100 else "S 200-1000" if S <= 1000 else "S 2000-5000" if S <= 5000 else "S 1e4-2e4"


def mu_p_group(mu_p):
    return "mu_p 0, 0.4" if mu_p in (0.0, 0.4) else "mu_p 1, 4" if mu_p >= 1 else "mu_p 0.01-0.2"


def regions(per_run):
    by_cell, by_mu_p = defaultdict(float), defaultdict(float)
    for r in per_run:
        by_cell[f"{I_band(r['I'])} | {S_band(r['S'])}"] += r["core_hours"]
        by_mu_p[mu_p_group(r["mu_p"])] += r["core_hours"]
    return dict(by_cell), dict(by_mu_p)


# ---- the lines' expected I*(S), from the committed validation store ----

def measured_lines(analyse):
    """{(mu_p, line): {"at_S": {S: I*}, "law": (prefactor, exponent) or None}}."""
    lines = {}
    for column in analyse["crossovers"]["by_mu_p"]:
        for line in column["lines"]:
            fit = line.get("fit") or {}
            law = (fit["prefactor"], fit["exponent"]) if fit.get("exponent") is not None else None
            at_S = {}
            for p in line["points"]:
                if p["along"] == "I":
                    at_S.setdefault(p["S"], []).append(p["I"])
            at_S = {S: math.exp(sum(map(math.log, v)) / len(v)) for S, v in at_S.items()}
            lines[(column["mu_p"], line["name"])] = {"at_S": at_S, "law": law}
    return lines


def expected_I_star(lines, line, mu_p, S):
    """(I*, how): measured at that S, else the fitted power law, else (no law) the geometric mean
    of the crossings measured at other S (a line flat in S); None where no crossing was found at
    that mu_p: the column then extends toward the end where g is nearer zero (high I for these,
    validation_e11's runs), to the bound."""
    entry = lines[(group_of(mu_p), line)]  # a mu_p not run: the nearer of 0, 0.4
    if S in entry["at_S"]:
        return entry["at_S"][S], "measured"
    if entry["law"]:
        prefactor, exponent = entry["law"]
        return prefactor * S ** exponent, "power law"
    if entry["at_S"]:
        values = list(entry["at_S"].values())
        return math.exp(sum(map(math.log, values)) / len(values)), "flat (mean of measured)"
    return None, "no crossing measured: extends up to the bound"


def policy_shape_exponent():
    """kIsostaticShapeExponent of analysis/refinement_extension.hpp: the gamma of the shape
    g = A((I/I*)^gamma - 1) the policy reads for the isostatic line (the measured p, rounded)."""
    with open(os.path.join(ROOT, "analysis", "refinement_extension.hpp")) as f:
        return float(re.search(r"kIsostaticShapeExponent = ([0-9.]+);", f.read()).group(1))


def isostatic_shape(analyse, exports):
    """p of g = (I/I*)^p - 1 for the isostatic line: the median over the runs of the columns with a
    crossing along I, with -dZ0 = the fitted power law of dZ_bulk's plateau at that mu_p."""
    estimates = []
    for fits, crossings in zip(analyse["fits"]["by_mu_p"], analyse["crossovers"]["by_mu_p"]):
        plateau = fits["dZ_I"]["by_count"]["dZ_bulk"]["dZ0_vs_S"]
        line = next(L for L in crossings["lines"] if L["name"] == "isostatic")
        for point in (p for p in line["points"] if p["along"] == "I"):
            depth = plateau["prefactor"] * point["S"] ** plateau["exponent"]
            for r in exports:
                if r["mu_p"] != crossings["mu_p"] or r["S"] != point["S"] or r.get("dZ_bulk") is None:
                    continue
                x, y = r["I"] / point["I"], r["dZ_bulk"] / depth + 1
                if y > 0 and abs(math.log(x)) > 0.5:
                    estimates.append(math.log(y) / math.log(x))
    estimates.sort()
    return estimates[len(estimates) // 2], len(estimates)


def columns_of(sweep):
    """{(mu_p, S): [I...]} of the sweep's grid and points."""
    columns = defaultdict(set)
    grid = sweep.get("grid", {})
    if grid:
        for m in grid["mu_p"]:
            for S in grid["S"]:
                for I in grid["I"]:
                    columns[(m, S)].add(I)
    for p in sweep.get("points", []):
        columns[(p["mu_p"], p["S"])].add(p["I"])
    return {k: sorted(v) for k, v in columns.items()}


def a_priori_refinement(refined, lines, stats, shape, ctx, lower_beyond=1.0, narrowing=None, rule="shape",
                        fits="simulated"):
    """The points the refinement is expected to add, per target, and their price by plan. The lines
    first, each on the grid's runs of its column; then the fits on the grid's runs and those the
    lines (and the fits before them) add to the column: dZ0 (its runs are the lowest), mu_c, then
    alpha over a mu_p's S (the policy decides every target on every run of the column, round by
    round; here one target after another). A point two targets ask for is one run stopping on
    the union of their statistics (as the policy merges them); its cost is shared equally among
    them. `lower_beyond` divides an isostatic I* extrapolated beyond the measured S (the
    sensitivity to a line steeper than its fit). `narrowing` (an int) and `fits` "old": the old
    guesses instead of the simulated criteria."""
    spec = refined["refine"]
    lo, hi = spec["bounds"]["I"]
    policy_gamma = policy_shape_exponent()
    columns = columns_of(refined)
    targets = {t.get("line") or t.get("fit"): t for t in spec["targets"]}
    # (mu_p, S, I, None) -> {target: rel_tol} of the runs the targets ask for there; a fit's run
    # again at half the rel_tol, a later round's, is its own run: (mu_p, S, I, its rel_tol)
    wanted = defaultdict(dict)
    added = defaultdict(list)  # (mu_p, S) -> the runs added there so far
    detail = []

    def I_star_of(name, m, S, is_line):
        I_star, how = expected_I_star(lines, name if is_line else "isostatic", m, S)
        if I_star is not None and how == "power law" and (name == "isostatic" or not is_line):
            I_star /= lower_beyond
        return I_star, how

    def record(name, m, S, runs, why, I_star=None, how=None, error=None):
        detail.append(dict(target=name, mu_p=m, S=S, I_star=I_star, I_star_from=how, ends=why, error=error,
                           runs=[r["I"] for r in runs], rel_tol=[r["rel_tol"] for r in runs],
                           narrowing=sum(r.get("step") == "narrow" for r in runs)))
        for r in runs:
            wanted[(m, S, r["I"], r["rel_tol"] if r.get("again") else None)][name] = r["rel_tol"]
        added[(m, S)].extend(runs)

    for name, target in targets.items():
        if "line" in target:
            for (m, S), I_grid in sorted(columns.items()):
                I_star, how = I_star_of(name, m, S, True)
                runs, why = line_runs(ctx, name, m, S, I_grid, I_star, (lo, hi), target["precision"], shape,
                                      narrowing, rule, policy_gamma)
                record(name, m, S, runs, why, I_star, how)
    # A grid run a fit took on to more strain keeps it for the next target: (mu_p, S, I) -> run
    grown = {}
    continued = []  # (target, run, from strain, to strain)
    for name in (n for n in ("dZ0", "mu_c") if n in targets):
        for (m, S), I_grid in sorted(columns.items()):
            I_iso, how = I_star_of(name, m, S, False)
            if fits == "old":
                runs, why, error = [ctx.run(m, S, I, stats[name]) for I in old_fit_runs(name, I_grid, lo, I_iso)], \
                    "old guess", None
            else:
                column = [grown.get((m, S, I)) or ctx.run(m, S, I) for I in I_grid] + added[(m, S)]
                runs, why, error, more = fit_runs(ctx, name, m, S, column, targets[name]["error"], lo, I_iso, shape)
                for run, before, after in more:
                    if not run["added"]:
                        grown[(m, S, run["I"])] = run
                    continued.append(dict(target=name, mu_p=m, S=S, I=run["I"], from_strain=before,
                                          to_strain=after, stops_on=stats[name] if run["added"] else None))
                if more:
                    why += "; " + ", ".join(f"its run at I {r['I']:.3g} on to max_strain {a:g}" for r, _, a in more)
            record(name, m, S, runs, why, I_iso, how, error)
    for m in sorted({m for m, _ in columns}) if "alpha" in targets else []:
        S_of = sorted(S for mm, S in columns if mm == m)
        if fits == "old":  # at the cheapest S (cost ~ sqrt(S))
            record("alpha", m, S_of[0], [ctx.run(m, S_of[0], I, stats["alpha"])
                                         for I in old_fit_runs("alpha", columns[(m, S_of[0])], lo, None)], "old guess")
            continue
        S_runs = {S: [ctx.run(m, S, I) for I in columns[(m, S)]] + added[(m, S)] for S in S_of}
        runs, why, error = alpha_runs(ctx, m, S_runs, targets["alpha"]["error"], lo)
        for S in sorted({S for S, _ in runs}) or [None]:
            record("alpha", m, S, [r for s, r in runs if s == S], why, error=error)
    # One run per point, at the tightest of its targets' rel_tol, the sweep's where one keeps it
    # (analysis/refinement.cpp stopping_at)
    at = defaultdict(set)  # (mu_p, S, I, rel_tol) -> targets
    for (m, S, I, _), asked in wanted.items():
        rel_tols = set(asked.values())
        at[(m, S, I, ctx.rel_tol if ctx.rel_tol in rel_tols else min(rel_tols))] |= set(asked)
    groups = defaultdict(list)  # (the union of the targets' statistics, rel_tol) -> points
    for point, names in at.items():
        union = {x for t in names for x in stats[t]}
        groups[(tuple(x for x in ALL if x in union), point[3])].append(point)
    per_run, by_target = [], defaultdict(lambda: dict(runs=0, core_hours=0.0))
    for (stops_on, rel_tol), points in sorted(groups.items()):
        sweep = copy.deepcopy({k: refined[k] for k in ("system", "convergence", "measure")})
        sweep.update(name="a_priori_" + "_".join(stops_on),
                     points=[{"S": S, "I": I, "mu_p": m} for m, S, I, _ in sorted(points)])
        sweep["convergence"].update(stopping_statistics=list(stops_on), rel_tol=rel_tol)
        if any(S >= 1e4 for _, S, _, _ in points):
            sweep["overrides"] = copy.deepcopy(DT_RULE)
        for r in plan(sweep)["per_run"]:
            names = at[(r["mu_p"], r["S"], round3(r["I"]), rel_tol)]
            r["targets"], r["stops_on"], r["rel_tol"] = sorted(names), list(stops_on), rel_tol
            per_run.append(r)
            for t in sorted(names):
                by_target[t]["runs"] += 1
                by_target[t]["core_hours"] += r["core_hours"] / len(names)
    # More strain on a run: plan's price of the run to its new max_strain less its price to the
    # old, both run to max_strain (rel_tol 0: a continued run is one that did not converge)
    for c in continued:
        prices = []
        for max_strain in (c["to_strain"], c["from_strain"]):
            sweep = copy.deepcopy({k: refined[k] for k in ("system", "convergence", "measure")})
            sweep.update(name="a_priori_more_strain", points=[{"S": c["S"], "I": c["I"], "mu_p": c["mu_p"]}])
            sweep["convergence"].update(max_strain=max_strain, rel_tol=0)
            if c["S"] >= 1e4:
                sweep["overrides"] = copy.deepcopy(DT_RULE)
            prices.append(plan(sweep)["per_run"][0])
        r = dict(prices[0], core_hours=prices[0]["core_hours"] - prices[1]["core_hours"], targets=[c["target"]],
                 stops_on=list(prices[0].get("stops_on") or c["stops_on"] or ALL), rel_tol=0,
                 more_strain=dict(from_strain=c["from_strain"], to_strain=c["to_strain"]))
        per_run.append(r)
        by_target[c["target"]]["runs"] += 1
        by_target[c["target"]]["core_hours"] += r["core_hours"]
        by_target[c["target"]]["more_strain_on_runs"] = by_target[c["target"]].get("more_strain_on_runs", 0) + 1
    for t, row in by_target.items():
        row["stops_on"] = stats[t]
        row["columns_end"] = dict(Counter(d["ends"].split(":")[0] for d in detail if d["target"] == t))
        located = [d["narrowing"] for d in detail
                   if d["target"] == t and d["I_star"] and d["ends"].startswith(("met", "stalled:"))]
        if any(t == (x.get("line")) for x in refined["refine"]["targets"]):
            row["narrowing_runs_per_located_crossing"] = dict(sorted(Counter(located).items()))
    return per_run, dict(by_target), detail


def per_point_stopping(sweep, lines, stats):
    """Stopping on what each run of the uniform grid is for: the laws' cheap statistics
    everywhere, and a line's statistics (I, dEk, ...) where that line is expected within a factor
    sqrt(10) of the run's I; at I >= 0.01 every statistic (cheap there)."""
    s = copy.deepcopy(sweep)
    s["convergence"]["stopping_statistics"] = CHEAP
    overrides = s.setdefault("overrides", [])
    for m in sweep["grid"]["mu_p"]:
        for S in sweep["grid"]["S"]:
            for I in grid_I(sweep):
                wanted = set(ALL) if I >= 0.01 * 0.999 else set(CHEAP)
                for line in ("isostatic", "dEk_eq_dEp", "dEp_eq_dEg", "gamma_tails", "mu_eq_2muc"):
                    I_star, _ = expected_I_star(lines, line, m, S)
                    if I_star is not None and abs(math.log(I / I_star)) <= math.log(math.sqrt(10)) + 1e-9:
                        wanted |= set(stats[line])
                if wanted != set(CHEAP):
                    overrides.append({"where": {"S": S, "I": I, "mu_p": m},
                                      "convergence": {"stopping_statistics": [x for x in ALL if x in wanted]}})
    return s


def grid_I(sweep):
    I = sweep["grid"]["I"]
    if isinstance(I, dict):
        a, b = I["logspace"]
        n = I["count"]
        return [a * (b / a) ** (k / (n - 1)) for k in range(n)]
    return I


def committed_stores(workdir):
    """`granular analyse` of the validation store alone and joined with its two low-I companions
    (the same cell, engine 11: stiff_corner, validation_e11_low_I), and their runs (`export`)."""
    names = [os.path.basename(path)[:-len(".db.gz")] for path in STORES]
    db = {name: os.path.join(workdir, name + ".db") for name in names}
    for name, path in zip(names, STORES):
        with gzip.open(path) as src, open(db[name], "wb") as dst:
            shutil.copyfileobj(src, dst)

    def granular(*args):
        out = subprocess.run([peers.GRANULAR, *args], capture_output=True, text=True, check=True)
        return json.loads(out.stdout)
    first = names[0]
    alone = granular("analyse", "--db", db[first], "--campaign", first)
    joined = granular("analyse", "--db", db[first], "--campaign", first, "--with",
                      ",".join(f"{db[n]}:{n}" for n in names[1:]))
    runs = [r for n in names for r in granular("export", "--db", db[n], "--campaign", n, "--format", "json")]
    checks = []
    for path in CHECK_STORES:
        name = os.path.basename(path)[:-len(".db.gz")]
        with gzip.open(path) as src, open(os.path.join(workdir, name + ".db"), "wb") as dst:
            shutil.copyfileobj(src, dst)
        checks += granular("export", "--db", os.path.join(workdir, name + ".db"), "--campaign", name,
                           "--format", "json")
    return alone, joined, runs, checks


def show(label, result_or_runs, total=None):
    per_run = result_or_runs["per_run"] if isinstance(result_or_runs, dict) else result_or_runs
    total = total if total is not None else sum(r["core_hours"] for r in per_run)
    cells, groups = regions(per_run)
    print(f"\n{label}: {len(per_run)} runs, {total:.1f} core-hours")
    for k in sorted(cells):
        print(f"   {k:40s} {cells[k]:9.1f}")
    print("   by mu_p: " + ", ".join(f"{k} {v:.1f}" for k, v in sorted(groups.items())))
    return dict(label=label, runs=len(per_run), core_hours=total, by_region=cells, by_mu_p=groups)


def markdown(rows, by_target, added):
    """The tables of docs/perf/campaign_cost.md, "Every statistic under 880 core-hours"."""
    main_rows = rows[:6]
    short = ["as defined", "+ dt rule", "+ stopping on purpose", "refined: grid", "refined: refinement (a priori)",
             "refined: total"]
    print("\n| lever | runs | core-hours | mu_p 0, 0.4 | mu_p 0.01-0.2 | mu_p 1, 4 |\n|---|---:|---:|---:|---:|---:|")
    for row in rows:
        g = row["by_mu_p"]
        print(f"| {row['label']} | {row['runs']} | {row['core_hours']:.1f} | " +
              " | ".join(f"{g.get(k, 0):.1f}" for k in ("mu_p 0, 0.4", "mu_p 0.01-0.2", "mu_p 1, 4")) + " |")
    cells = sorted({c for row in main_rows for c in row["by_region"]},
                   key=lambda c: (["I < 1e-4", "1e-4 <= I < 1e-3", "1e-3 <= I < 1e-2", "I >= 1e-2"].index(c.split(" | ")[0]),
                                  ["S 20-100", "S 200-1000", "S 2000-5000", "S 1e4-2e4"].index(c.split(" | ")[1])))
    print("\n| I | S | " + " | ".join(short) + " |\n|---|---|" + "---:|" * len(short))
    for c in cells:
        print(f"| {c} | " + " | ".join(f"{row['by_region'].get(c, 0):.1f}" for row in main_rows) + " |")
    print("\n| target | runs | core-hours | stops on |\n|---|---:|---:|---|")
    for name, row in by_target.items():
        print(f"| {name} | {row['runs']} | {row['core_hours']:.1f} | {', '.join(row['stops_on'])} |")
    early = [r for r in added if "I" not in r["stops_on"]]
    holding = [r for r in added if "I" in r["stops_on"]]
    for label, these in (("added runs that do not hold I (fits only)", early), ("those that do", holding)):
        print(f"\n{label}: {len(these)}" + (f", strain {min(r['strain'] for r in these):.3g}-"
                                             f"{max(r['strain'] for r in these):.3g}" if these else ""))


def sensitivities(refined, grid, lines, lines_alone, stats, shape, ctx):
    """The a-priori total under other assumptions (the old guesses among them), and toward the
    stretch target (300) two variants of the file's refine section (not the file: each gives up a
    result the paper reports)."""
    def variant(change):
        v = copy.deepcopy(refined)
        change(v["refine"])
        return v

    def context(**change):
        c = copy.copy(ctx)
        c.__dict__.update(change)
        return c
    cases = [
        ("the old guesses: 2 narrowing runs per located crossing, mu_c and alpha one run lower, dZ0 down to "
         "I*_iso/10", refined, dict(narrowing=OLD_NARROWING_RUNS, fits="old")),
        ("the old guess for the fits only (narrowing simulated)", refined, dict(fits="old")),
        ("the old guess for the narrowing only (fits simulated)", refined, dict(narrowing=OLD_NARROWING_RUNS)),
        ("the isostatic line's added runs at the sweep's rel_tol (before kTargetRelTol: precision/3)", refined,
         dict(ctx=context(of_precision={}))),
        ("every run's noise 2x the noise model's", refined, dict(ctx=context(noise_scale=2.0))),
        ("every run's noise 0.5x the noise model's", refined, dict(ctx=context(noise_scale=0.5))),
        ("the fits' errors scaled by the committed fits' misfit, sqrt(chi2/dof) at the nearest S (at N 500)",
         refined, dict(ctx=context(misfit="relative"))),
        ("the committed fits' misfit kept at its size while the noise shrinks to N 2000's",
         refined, dict(ctx=context(misfit="absolute"))),
        ("dZ_bulk's c, gamma from the isostatic shape (c = -dZ0/I*^p, gamma = p), not the per-S fits",
         refined, dict(ctx=context(dZ_shape="isostatic shape"))),
        ("lines from validation_e11 alone (no low-I companions)", refined, dict(lines=lines_alone)),
        # The stiff corner measured dZ_bulk > 0 at S 1000, I 1e-4 (mu_p 0): the line lies below its
        # power law's 1.4e-4 there.
        ("isostatic I* 3x below its power law where extrapolated", refined, dict(lower_beyond=3.0)),
        ("isostatic g straight in ln I (p -> 0: the end's slope is exact, the policy's shape wrong)", refined,
         dict(shape=1e-6)),
        ("if the policy extended on the end's slope in ln I (before it read the isostatic shape)",
         refined, dict(rule="slope")),
        ("if the policy extended on the chord through the column's two ends (before it read the end's slope)",
         refined, dict(rule="chord")),
        ("refine bounds.I from 1e-5, the paper's lowest I",
         variant(lambda r: r["bounds"].update(I=[1e-5, r["bounds"]["I"][1]])), {}),
        ("refine bounds.I from 1e-4 (the lines below it bounded, not located)",
         variant(lambda r: r["bounds"].update(I=[1e-4, r["bounds"]["I"][1]])), {}),
        ("without the dZ0 target (dZ0 from the grid's own runs)",
         variant(lambda r: r.update(targets=[t for t in r["targets"] if t.get("fit") != "dZ0"])), {}),
    ]
    rows = []
    for label, sweep, change in cases:
        kwargs = dict(lines=lines, shape=shape, ctx=ctx)
        kwargs.update(change)
        runs, by_target, _ = a_priori_refinement(sweep, kwargs.pop("lines"), stats, kwargs.pop("shape"),
                                                 kwargs.pop("ctx"), **kwargs)
        rows.append(show(f"grid + refinement, {label}", grid["per_run"] + runs,
                         grid["core_hours"] + sum(r["core_hours"] for r in runs)))
        rows[-1]["refinement"] = by_target
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="bench/out/paper_full_refined.json")
    args = parser.parse_args()
    with open(os.path.join(EXAMPLES, "paper_full.json")) as f:
        full = json.load(f)
    with open(os.path.join(EXAMPLES, "paper_full_refined.json")) as f:
        refined = json.load(f)
    stats = target_statistics()
    workdir = tempfile.mkdtemp(prefix="paper_full_refined_")
    try:
        alone, joined, runs, checks = committed_stores(workdir)
    finally:
        shutil.rmtree(workdir)
    lines, lines_alone = measured_lines(joined), measured_lines(alone)
    shape, shape_runs = isostatic_shape(joined, runs)
    for (m, name), entry in sorted(lines.items()):
        if entry["law"]:
            print(f"I*(S) of {name} at mu_p {m}: {entry['law'][0]:.3g} S^{entry['law'][1]:.3g}")
    print(f"isostatic g = dZ_bulk ~ (I/I*)^p - 1: p = {shape:.3f} (median over {shape_runs} runs); "
          f"the policy reads gamma {policy_shape_exponent()} (kIsostaticShapeExponent)")
    dt_ruled = copy.deepcopy(full)
    dt_ruled["overrides"] = copy.deepcopy(DT_RULE)
    rows = [show("paper_full.json as defined (plan)", plan(full)),
            show("+ dt rule: t_c/10 at S >= 1e4 (plan)", plan(dt_ruled)),
            show("+ stopping on each run's purpose (plan)", plan(per_point_stopping(dt_ruled, lines, stats)))]
    grid = plan(refined)
    rows.append(show("paper_full_refined.json, its grid (plan)", grid))
    ctx = Context(refined, joined, runs, grid, stats, shape, target_rel_tol())
    show_noise(ctx, checks)
    added, by_target, detail = a_priori_refinement(refined, lines, stats, shape, ctx)
    print("\nthe refinement, a priori (runs: the model's count; core-hours: plan's price of those runs;"
          " a run two targets share counts for both, its cost split)")
    for name, row in by_target.items():
        print(f"   {name:12s} {row['runs']:4d} runs  {row['core_hours']:8.1f} core-hours  stops on "
              f"{', '.join(row['stops_on'])}; columns end {row['columns_end']}" +
              (f"; narrowing runs per located crossing (count: columns) {row['narrowing_runs_per_located_crossing']}"
               if "narrowing_runs_per_located_crossing" in row else ""))
    rows.append(show("its refinement, a priori (model's runs, plan's prices)", added))
    total = grid["core_hours"] + sum(r["core_hours"] for r in added)
    rows.append(show("paper_full_refined.json, grid + refinement", grid["per_run"] + added, total))
    print(f"\nbudget_core_hours {refined['refine']['budget_core_hours']}: grid {grid['core_hours']:.1f} "
          f"+ refinement a priori {total - grid['core_hours']:.1f} = {total:.1f}")
    at_bound = bound_runs(ctx, detail, added, refined["refine"]["bounds"]["I"], shape, grid["core_hours"],
                          STRETCH_TARGET)
    show_bound_runs(at_bound)
    # The policy stops those runs on dZ_bulk's sign (sign_stop, sched::kTargetSignStop): the total
    # with them at the strain their sign needs.
    stopped_on_sign = {(x["mu_p"], x["S"], x["I"]): x["sign_only_core_hours"] for x in at_bound["per_run"]}
    signed = [dict(r, core_hours=r["core_hours"] if "more_strain" in r else
                   stopped_on_sign.get((r["mu_p"], r["S"], r["I"]), r["core_hours"])) for r in added]
    rows.append(show("+ sign stop at the I bound (a priori)", grid["per_run"] + signed,
                     grid["core_hours"] + sum(r["core_hours"] for r in signed)))
    rows += sensitivities(refined, grid, lines, lines_alone, stats, shape, ctx)
    markdown(rows, by_target, added)
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(dict(command="bench/paper_full_refined.py", rows=rows,
                       refinement=by_target, noise=noise_summary(ctx, checks),
                       columns=detail, bound_runs=at_bound), f, indent=1)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
