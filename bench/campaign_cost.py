#!/usr/bin/env python3
"""`granular plan` on every example sweep, and the full grid's estimate broken down by lever and
by region of the grid (docs/perf/campaign_cost.md).

  bench/campaign_cost.py [--out docs/perf/data/campaign_cost.json]

Levers are variants of sweeps/examples/paper_full.json planned with the same model (nothing is
run): each changes one field of the sweep (or a few, together), and their effect is the ratio
of the totals. Regions: the total split by I, by S and by mu_p, for the grid as defined and for
the cheapest combination.
"""
import argparse
import copy
import json
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402

EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "sweeps", "examples")


def plan(sweep):
    return peers.granular_plan(sweep, "--jobs", "4", "--workers", "20")


def levers(full):
    """(name, sweep) pairs: the full grid as it is, then one change at a time, then together."""
    def change(base, section, **values):
        s = copy.deepcopy(base)
        s.setdefault(section, {}).update(values)
        return s
    mu = change(full, "convergence", stopping_statistics=["mu"])
    mu_dt10 = change(mu, "system", dt_fraction=0.1)
    return [("as defined (dt t_c/50, transient 2 + automatic steady-state test, rel_tol 0.01, all 7 statistics, Γ̇ on)", full),
            ("stopping rule on μ only (stopping_statistics [\"mu\"])", mu),
            ("dt = t_c/20", change(full, "system", dt_fraction=0.05)),
            ("dt = t_c/10", change(full, "system", dt_fraction=0.1)),
            ("fixed 2-strain transient (max_transient_strain 0)", change(full, "convergence", max_transient_strain=0)),
            ("rel_tol 0.02 (instead of 0.01)", change(full, "convergence", rel_tol=0.02)),
            ("max_strain 25 (instead of 50)", change(full, "convergence", max_strain=25)),
            ("μ only + dt t_c/20", change(mu, "system", dt_fraction=0.05)),
            ("μ only + dt t_c/10", mu_dt10),
            ("μ only + dt t_c/10 + a 2-strain transient (what a warm start along I could approach)",
             change(mu_dt10, "convergence", max_transient_strain=0))]


def regions(result):
    by = {"I": defaultdict(float), "S": defaultdict(float), "mu_p": defaultdict(float)}
    for r in result["per_run"]:
        by["I"][f"{r['I']:.2g}"] += r["core_hours"]
        by["S"][f"{r['S']:g}"] += r["core_hours"]
        by["mu_p"][f"{r['mu_p']:g}"] += r["core_hours"]
    return {k: dict(v) for k, v in by.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="bench/out/campaign_cost.json")
    args = parser.parse_args()
    examples = {}
    for name in sorted(os.listdir(EXAMPLES)):
        if not name.endswith(".json"):
            continue
        with open(os.path.join(EXAMPLES, name)) as f:
            sweep = json.load(f)
        result = plan(sweep)
        examples[name] = {k: result[k] for k in ("runs", "core_hours", "particle_steps", "longest", "wall_hours")}
        lw = result["longest"]
        print(f"{name:26s} {result['runs']:4d} runs  {result['particle_steps']:9.3e} particle-steps  "
              f"{result['core_hours']:9.4g} core-hours  longest {lw['core_hours']:.3g} h (S {lw['S']:g}, I {lw['I']:g}, "
              f"mu_p {lw['mu_p']:g})  wall {result['wall_hours']['local']:.3g} h on 4 cores, "
              f"{result['wall_hours']['slurm']:.3g} h on 20x4")
    with open(os.path.join(EXAMPLES, "paper_full.json")) as f:
        full = json.load(f)
    lever_results = []
    for name, sweep in levers(full):
        result = plan(sweep)
        lever_results.append(dict(lever=name, core_hours=result["core_hours"], regions=regions(result),
                                  longest=result["longest"]))
        print(f"paper_full, {name}: {result['core_hours']:.4g} core-hours, longest {result['longest']['core_hours']:.3g} h")
    # dt per point (docs/perf/dt_rule.md): t_c/10 where the measured corners allow it, t_c/50 below,
    # as the sweep file's own "overrides" (sweeps/examples/paper_mu_of_I.json is the last one).
    # Every statistic: S >= 1e4. mu alone (a mu(I) campaign): S >= 200 (the middle-S data).
    for label, base, threshold in (("as defined", full, 1e4), ("μ only", levers(full)[1][1], 1e4),
                                   ("μ only", levers(full)[1][1], 200)):
        ruled = copy.deepcopy(base)
        ruled["overrides"] = [{"where": {"S": {"min": threshold}}, "system": {"dt_fraction": 0.1}}]
        result = plan(ruled)
        name = f"{label}, dt by the rule of dt_rule.md (t_c/10 at S >= {threshold:g}, t_c/50 below)"
        lever_results.append(dict(lever=name, core_hours=result["core_hours"], regions=regions(result),
                                  longest=result["longest"]))
        print(f"paper_full, {name}: {result['core_hours']:.4g} core-hours, "
              f"longest {result['longest']['core_hours']:.3g} h")
    by_lever = {r["lever"]: r for r in lever_results}
    dt_rule = "μ only, dt by the rule of dt_rule.md (t_c/10 at S >= {:g}, t_c/50 below)"
    for label, lever in (("as defined", lever_results[0]), ("μ only + t_c/10", by_lever["μ only + dt t_c/10"]),
                         ("μ only + dt rule, every statistic", by_lever[dt_rule.format(1e4)]),
                         ("μ only + dt rule for μ", by_lever[dt_rule.format(200)])):
        for axis in ("I", "S", "mu_p"):
            print(f"{label} by {axis}:", {k: round(v, 1) for k, v in lever["regions"][axis].items()})
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(dict(command="bench/campaign_cost.py", examples=examples, levers=lever_results), f, indent=1)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
