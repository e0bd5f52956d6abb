#!/usr/bin/env python3
"""docs/results/dH_wall_mass.md from the committed store (issue 24: is delta H's growth with I
the top wall's?).

    docs/results/data/dH_wall_mass/make_page.py [--binary build/bin/granular] [--check]

Reads the nine campaigns dH_wall_mass_{0p1,1,10}[_seed2|_seed3] of dh.db.gz (next to this script; gunzipped to
a temporary file) through `granular export --format json`, and writes the page's tables. With
--check it writes nothing and exits 1 if the committed page differs from what the store gives.
"""
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[3]
PAGE = ROOT / "docs/results/dH_wall_mass.md"
sys.path.insert(0, str(HERE.parent / "validation_e11"))
from stores import Stores, page_arguments, write_pages  # noqa: E402
RATIOS = [("0p1", 0.1), ("1", 1.0), ("10", 10.0)]
SEEDS = [("", 1), ("_seed2", 2), ("_seed3", 3)]


def number(value, digits=3):
    return "—" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}g}"


def page(runs_by_ratio):
    lines = [
        "# δH against the top wall's mass (issue 24)",
        "",
        "The seed: \"δH is found to be independent of both S and I, and is on the order of a fraction "
        "of the grain size: δH ≃ 0.1 d\" (its top wall \"is adjusted at each time-step to keep the "
        "confining pressure P constant\"). Ours is a massive body (M_w = `wall_mass_ratio` × the mass of "
        "its grains) under P, braked in the transient. If δH's growth with I were the wall's inertia, δH "
        "would change with M_w at fixed I.",
        "",
        "S 100, μp 0, N 500, H 25 (the validation cell), three realizations per point (seeds 1–3), stopped "
        "on μ, I and φ at rel_tol 0.02 or 20 strain. `dH` is the time standard deviation of the gap over "
        "the steady part (README, \"Statistics\"); a cell gives the mean over the realizations ± its "
        "standard error from their scatter (how many in brackets); each run's own blocking error is in "
        "the list below.",
        "",
        "| I target | " + " | ".join(f"δH (M_w ratio {r:g})" for _, r in RATIOS) + " | max/min over M_w |",
        "|---|" + "---|" * (len(RATIOS) + 1),
    ]
    targets = sorted({run["I_target"] for runs in runs_by_ratio.values() for run in runs})
    for target in targets:
        cells, values = [], []
        for key, _ in RATIOS:
            found = [r["dH"] for r in runs_by_ratio[key] if r["I_target"] == target and r.get("dH") is not None]
            if not found:
                cells.append("—")
                continue
            # the mean over the realizations, and its standard error from their scatter
            mean = sum(found) / len(found)
            spread = math.sqrt(sum((v - mean) ** 2 for v in found) / (len(found) - 1) / len(found)) if len(found) > 1 else None
            values.append(mean)
            cells.append(f"{number(mean)} ± {number(spread, 2)} ({len(found)})")
        ratio = number(max(values) / min(values)) if len(values) > 1 and min(values) > 0 else "—"
        lines.append(f"| {target:g} | " + " | ".join(cells) + f" | {ratio} |")
    # The verdict, from the table: δH's growth over the I range at each wall mass, against its
    # change with the wall mass at each I.
    means = {key: {t: sum(v) / len(v) for t in targets
                   if (v := [r["dH"] for r in runs_by_ratio[key] if r["I_target"] == t and r.get("dH") is not None])}
             for key, _ in RATIOS}
    growth = [means[key][targets[-1]] / means[key][targets[0]] for key, _ in RATIOS]
    by_mass = [max(means[k][t] for k, _ in RATIOS) / min(means[k][t] for k, _ in RATIOS) for t in targets]
    verdict = ("so the growth with I is not the wall's: a wall 100× heavier or lighter moves δH less than I does"
               if max(by_mass) < min(growth) else "so the wall's mass accounts for a part of the growth with I")
    lines += ["", f"From I {targets[0]:g} to {targets[-1]:g}, δH grows ×{min(growth):.2f}–{max(growth):.2f} at each "
              f"wall mass; at a fixed I the wall mass changes it by ×{max(by_mass):.2f} at most, {verdict}. "
              "This cell's δH is 0.05–0.15 d, the seed's \"≃ 0.1 d\" in magnitude, but not independent of I.",
              "", "Each run's measured I, μ and status:", "",
              "| M_w ratio | seed | I target | I measured | μ | H | δH ± blocking error | status | strain |",
              "|---|---|---|---|---|---|---|---|---|"]
    for key, ratio in RATIOS:
        for run in sorted(runs_by_ratio[key], key=lambda r: (r["I_target"], r["seed"])):
            lines.append(f"| {ratio:g} | {run['seed']} | {run['I_target']:g} | {number(run.get('I'))} | "
                         f"{number(run.get('mu'))} | {number(run.get('H'), 4)} | {number(run.get('dH'))} ± "
                         f"{number(run.get('dH_err'), 2)} | {run['status']} | {number(run.get('strain'))} |")
    lines += ["", "Regenerate: `docs/results/data/dH_wall_mass/make_page.py` (the store: "
              "`docs/results/data/dH_wall_mass/dh.db.gz`; the sweeps beside it, each run with `granular run "
              "dH_wall_mass_R[_seedK].json --db dh.db`).", ""]
    return "\n".join(lines)


def main():
    args = page_arguments(__doc__, ROOT)
    stores = Stores(args.binary, {"dh": ("dh.db.gz", "dH_wall_mass_1", "the wall-mass campaigns")}, HERE)
    try:
        runs = {key: [run for suffix, _ in SEEDS for run in stores.campaign_runs("dh", f"dH_wall_mass_{key}{suffix}")]
                for key, _ in RATIOS}
    finally:
        stores.close()
    return write_pages({PAGE: page(runs)}, args.check, __file__, ROOT)

if __name__ == "__main__":
    sys.exit(main())
