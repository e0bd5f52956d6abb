#!/usr/bin/env python3
"""docs/results/dH_wall_control.md from the committed stores (issue 24: does delta H still grow
with I under the seed's top wall, one without inertia "adjusted at each time-step to keep the
confining pressure P constant"?).

    docs/results/data/validation_e11/dH_wall_control_page.py [--binary build/bin/granular] [--check]

Reads the campaigns dH_wall_control (the feedback wall's gain 1), dH_wall_control_tau0p2 and
dH_wall_control_tau5 of dH_wall_control.db.gz (next to this script) and, for our wall on the same
seed and packing, dH_wall_mass_1 of docs/results/data/dH_wall_mass/dh.db.gz, through `granular
export --format json`, and writes the page's tables and verdicts. With --check it writes nothing
and exits 1 if the committed page differs from what the stores give.
"""
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[3]
PAGE = ROOT / "docs/results/dH_wall_control.md"
STORE = HERE / "dH_wall_control.db.gz"
# Our wall at S 1000 on the same cell and seed: the validation campaign's μp 0 line.
VALIDATION_STORE = HERE / "validation_e11.db.gz"
sys.path.insert(0, str(HERE))
from stores import Stores, page_arguments, write_pages  # noqa: E402
# (column title, store, campaign): our wall first, then the feedback wall by its gain.
WALLS = [
    ("ours (inertial, M_w ratio 1)", "inertial", "dH_wall_mass_1"),
    ("feedback, τ_w 0.2", "feedback", "dH_wall_control_tau0p2"),
    ("feedback, τ_w 1", "feedback", "dH_wall_control"),
    ("feedback, τ_w 5", "feedback", "dH_wall_control_tau5"),
]
# The wall the brief asks about: the feedback wall at its default gain (the columns' impedance).
DEFAULT_FEEDBACK = "dH_wall_control"
# The cell (the sweeps' system section and grid): the lag of a feedback wall is τ_w (H/d) I/sqrt(S).
HEIGHT, STIFFNESS = 25, 100


def lag(tau, inertial_number):
    """How far the feedback wall lags the flow, in strain: τ_w (H/d) I / sqrt(S)."""
    return tau * HEIGHT * inertial_number / math.sqrt(STIFFNESS)


def number(value, digits=3):
    return "—" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}g}"


def log_slope(runs):
    """d ln δH / d ln I by weighted least squares (weights from each run's blocking error), ± its error."""
    points = [(math.log(r["I"]), math.log(r["dH"]), r["dH_err"] / r["dH"]) for r in runs
              if r.get("dH") and r.get("dH_err") and r.get("I")]
    if len(points) < 3:
        return None, None
    w = [1 / s ** 2 for _, _, s in points]
    sw = sum(w)
    mx = sum(wi * x for wi, (x, _, _) in zip(w, points)) / sw
    my = sum(wi * y for wi, (_, y, _) in zip(w, points)) / sw
    sxx = sum(wi * (x - mx) ** 2 for wi, (x, _, _) in zip(w, points))
    slope = sum(wi * (x - mx) * (y - my) for wi, (x, y, _) in zip(w, points)) / sxx
    # the error from the scatter about the line when it exceeds the blocking errors (χ²/dof > 1)
    chi2 = sum(wi * (y - my - slope * (x - mx)) ** 2 for wi, (x, y, _) in zip(w, points)) / (len(points) - 2)
    return slope, math.sqrt(max(1.0, chi2) / sxx)


def growth(runs):
    """δH at the highest I over δH at the lowest, ± its error from the two runs' blocking errors."""
    low, high = runs[0], runs[-1]
    ratio = high["dH"] / low["dH"]
    return ratio, ratio * math.hypot(high["dH_err"] / high["dH"], low["dH_err"] / low["dH"])


def verdict_of(slope, error):
    if slope is None:
        return "not measured"
    return "grows with I" if slope > 2 * error else ("falls with I" if slope < -2 * error else "is flat within 2σ")


def seed_mean(runs_by_seed, target, key="dH"):
    """The mean over the realizations at one I, ± its standard error from their scatter, and how many."""
    values = [r[key] for runs in runs_by_seed for r in runs if r["I_target"] == target and r.get(key) is not None]
    if not values:
        return None, None, 0
    mean = sum(values) / len(values)
    spread = (math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1) / len(values))
              if len(values) > 1 else None)
    return mean, spread, len(values)


def realizations_section(inertial, feedback):
    """Our wall against the feedback wall (τ_w 1), three realizations each."""
    targets = sorted({r["I_target"] for runs in inertial + feedback for r in runs})
    lines = ["## Both walls, three realizations (seeds 1–3), the feedback wall at its default gain", "",
             "Mean over the realizations ± its standard error from their scatter (how many in brackets).", "",
             "| I target | δH, ours | δH, feedback | μ, ours | μ, feedback | φ, ours | φ, feedback | "
             "P_wall/P, ours | P_wall/P, feedback |",
             "|---|---|---|---|---|---|---|---|---|"]
    means = {"ours": [], "feedback": []}
    for target in targets:
        cells = []
        for key in ("dH", "mu", "phi", "wall_pressure_ratio"):
            for name, runs in (("ours", inertial), ("feedback", feedback)):
                mean, spread, count = seed_mean(runs, target, key)
                digits = {"wall_pressure_ratio": 5, "phi": 4}.get(key, 3)
                cells.append(f"{number(mean, digits)} ± {number(spread, 2)} ({count})" if count else "—")
                if key == "dH":
                    means[name].append(mean)
        lines.append(f"| {target:g} | " + " | ".join(cells) + " |")
    # How far apart the walls' μ and φ are at each I, in units of the two means' combined error.
    apart = {}
    for key in ("mu", "phi"):
        gaps = []
        for target in targets:
            (a, ea, _), (b, eb, _) = seed_mean(inertial, target, key), seed_mean(feedback, target, key)
            if a is not None and b is not None and ea and eb:
                gaps.append(abs(a - b) / math.hypot(ea, eb))
        apart[key] = max(gaps) if gaps else None
    ratios = {name: (values[-1] / values[0] if values and values[0] else None) for name, values in means.items()}
    spans = {name: (max(values) / min(values) if values and min(values) > 0 else None) for name, values in means.items()}
    lines += ["", f"From I {targets[0]:g} to {targets[-1]:g} the mean δH grows ×{number(ratios['ours'])} under our "
              f"wall and ×{number(ratios['feedback'])} under the feedback wall (max/min over the four I: "
              f"{number(spans['ours'])} and {number(spans['feedback'])}); the walls' μ differ by at most "
              f"{number(apart['mu'], 2)}σ and their φ by at most {number(apart['phi'], 2)}σ at any I (σ: the two "
              "means' errors combined).", ""]
    return lines, means, apart


def gain_section(by_wall):
    """Seed 1 under our wall and the feedback wall at three gains."""
    targets = sorted({r["I_target"] for runs in by_wall.values() for r in runs})
    lines = ["## The feedback wall's gain (seed 1, the same packing under every wall)", "",
             "τ_w = `wall_feedback_time`: the wall relaxes a force error on its own contacts in τ_w sqrt(m/k_n) "
             "and the gap's load in τ_w (H/d) sqrt(m/k_n), i.e. it lags the flow by τ_w (H/d) I/sqrt(S) in strain "
             f"(τ_w × {number(lag(1, targets[0]), 2)} at I {targets[0]:g} … τ_w × {number(lag(1, targets[-1]), 2)} "
             f"at I {targets[-1]:g} here). δH ± its blocking error:", "",
             "| I target | " + " | ".join(title for title, _, _ in WALLS) + " |",
             "|---|" + "---|" * len(WALLS)]
    for target in targets:
        cells = []
        for _, _, campaign in WALLS:
            found = [r for r in by_wall[campaign] if r["I_target"] == target]
            cells.append(f"{number(found[0]['dH'])} ± {number(found[0]['dH_err'], 2)}" if found else "—")
        lines.append(f"| {target:g} | " + " | ".join(cells) + " |")
    slope_cells, growth_cells, verdicts = [], [], {}
    for _, _, campaign in WALLS:
        runs = sorted(by_wall[campaign], key=lambda r: r["I_target"])
        slope, error = log_slope(runs)
        ratio, ratio_error = growth(runs) if len(runs) > 1 else (None, None)
        verdicts[campaign] = verdict_of(slope, error)
        slope_cells.append(f"{number(slope, 2)} ± {number(error, 2)} ({verdicts[campaign].removeprefix('is ')})")
        growth_cells.append(f"×{number(ratio)} ± {number(ratio_error, 2)}")
    lines += [f"| δH({targets[-1]:g})/δH({targets[0]:g}) | " + " | ".join(growth_cells) + " |",
              "| d ln δH / d ln I | " + " | ".join(slope_cells) + " |", ""]
    return lines, verdicts


def stiffness_section(stiff_feedback, stiff_ours, soft_feedback):
    """S 1000 under both walls (seed 1), and the feedback wall's δH at S 1000 over its δH at S 100."""
    targets = sorted(r["I_target"] for r in stiff_feedback)
    lines = ["## S 1000 (seed 1; our wall: the validation campaign's line, the same cell and seed)", "",
             "| I target | δH, ours | δH, feedback | δH feedback, S 1000 / S 100 | μ, ours | μ, feedback | φ, ours | "
             "φ, feedback |",
             "|---|---|---|---|---|---|---|---|"]
    ratios, s_apart = [], []
    for target in targets:
        f = next(r for r in stiff_feedback if r["I_target"] == target)
        o = next((r for r in stiff_ours if abs(r["I_target"] - target) < 1e-12), None)
        s = next((r for r in soft_feedback if r["I_target"] == target), None)
        ratio = f["dH"] / s["dH"] if s and s.get("dH") else None
        if ratio:
            ratios.append(ratio)
            # how far S 1000 is from S 100 at this I, in the two runs' errors combined
            s_apart.append(abs(f["dH"] - s["dH"]) / math.hypot(f["dH_err"], s["dH_err"]))
        cell = (lambda r, key, digits=3: f"{number(r.get(key), digits)} ± {number(r.get(key + '_err'), 2)}"
                if r else "—")
        lines.append(f"| {target:g} | {cell(o, 'dH')} | {cell(f, 'dH')} | {number(ratio)} | {cell(o, 'mu')} | "
                     f"{cell(f, 'mu')} | {cell(o, 'phi', 4)} | {cell(f, 'phi', 4)} |")
    feedback_runs = sorted(stiff_feedback, key=lambda r: r["I_target"])
    ours_runs = sorted(stiff_ours, key=lambda r: r["I_target"])
    values = [r["dH"] for r in feedback_runs]
    # μ and φ of the two walls at each I, in units of the two runs' errors combined
    apart = max(abs(f[key] - o[key]) / math.hypot(f[key + "_err"], o[key + "_err"])
                for f in feedback_runs for o in ours_runs if abs(f["I_target"] - o["I_target"]) < 1e-12
                for key in ("mu", "phi"))
    summary = {"feedback": growth(feedback_runs)[0], "ours": growth(ours_runs)[0] if len(ours_runs) > 1 else None,
               "verdict": verdict_of(*log_slope(feedback_runs)), "ours_verdict": verdict_of(*log_slope(ours_runs)),
               "low": min(values), "high": max(values), "ratio_low": min(ratios), "ratio_high": max(ratios),
               "apart": apart, "S_apart": max(s_apart)}
    lines += ["", f"Under the feedback wall δH at S 1000 is {number(min(values))}–{number(max(values))} d over the "
              f"four I (max/min {number(max(values) / min(values))}), × {number(min(ratios))}–{number(max(ratios))} "
              f"its value at S 100 at the same I; μ and φ of the two walls differ by at most {number(apart, 2)}σ "
              "(σ: the two runs' errors combined).", ""]
    return lines, summary


def runs_section(by_wall, feedback_seeds):
    lines = ["## Every run", "",
             "| wall | seed | I target | I measured | μ | φ | H | δH ± blocking error | P_wall/P | status | strain |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = [(title, r) for title, _, campaign in WALLS for r in by_wall[campaign]]
    rows += [("feedback, τ_w 1", r) for runs in feedback_seeds[1:] for r in runs]
    for title, r in rows:
        lines.append(f"| {title} | {r['seed']} | {r['I_target']:g} | {number(r.get('I'))} | {number(r.get('mu'))} | "
                     f"{number(r.get('phi'), 4)} | {number(r.get('H'), 4)} | {number(r.get('dH'))} ± "
                     f"{number(r.get('dH_err'), 2)} | {number(r.get('wall_pressure_ratio'), 5)} | {r['status']} | "
                     f"{number(r.get('strain'))} |")
    return lines


def page(by_wall, inertial_seeds, feedback_seeds, stiff):
    lines = [
        "# δH under the seed's top wall (issue 24)",
        "",
        "The seed: \"The vertical position of the top wall is adjusted at each time-step to keep the confining "
        "pressure P constant\", and \"δH is found to be independent of both S and I … δH ≃ 0.1 d\". Ours is a "
        "massive wall (M_w = `wall_mass_ratio` × the mass of its grains) under the load P W; over M_w ratio "
        "0.1–10 its mass moves δH less than I does ([dH_wall_mass.md](dH_wall_mass.md)). "
        "The seed's wall, as a mode of the engine (`\"wall_control\": \"pressure_feedback\"`, README "
        "\"Concepts\"): no inertia, each step ΔH = dt (P_wall − P) W / ζ_w, ζ_w = τ_w (W/d) sqrt(k_n m), τ_w = 1 "
        "by default (the impedance of the columns of grains under the wall; engine/dynamics/wall_feedback.hpp). "
        "Both walls shear the same packing (the packing is prepared under our wall in both modes), with the "
        "same brake in the transient.",
        "",
        "S 100, μp 0, N 500, H 25, stopped on μ, I and φ at rel_tol 0.02 or 20 strain (the settings of "
        "dH_wall_mass_1). `dH` is the time standard deviation of the gap over the steady part (README, "
        "\"Statistics\"); P_wall/P is `wall_pressure_ratio`.",
        "",
    ]
    section, means, apart = realizations_section(inertial_seeds, feedback_seeds)
    within = max(apart.values()) < 2
    lines += section
    gains, verdicts = gain_section(by_wall)
    lines += gains
    growths = {campaign: growth(sorted(by_wall[campaign], key=lambda r: r["I_target"]))[0] for _, _, campaign in WALLS}
    low = {campaign: sorted(by_wall[campaign], key=lambda r: r["I_target"])[0]["dH"] for _, _, campaign in WALLS}
    stiff_summary = None
    if stiff:
        section, stiff_summary = stiffness_section(*stiff)
        lines += section
        within = within and stiff_summary["apart"] < 2
    lines += [
        "## What it shows",
        "",
        f"- At S 100, under our wall δH {verdicts['dH_wall_mass_1']} (seed 1: ×{number(growths['dH_wall_mass_1'])} "
        f"from I 0.003 to 0.1); under the feedback wall at its default gain it {verdicts[DEFAULT_FEEDBACK]} "
        f"(×{number(growths[DEFAULT_FEEDBACK])}), and its three-realization mean stays within "
        f"{number(min(means['feedback']))}–{number(max(means['feedback']))} d over the four I, against "
        f"{number(min(means['ours']))}–{number(max(means['ours']))} d under ours. So δH's growth with I is not "
        "the layer's alone: on the same packings a wall without inertia removes it.",
        f"- The gain decides what is left: from I 0.003 to 0.1 δH changes ×{number(growths['dH_wall_control_tau0p2'])} "
        f"with a 5× faster feedback (τ_w 0.2), ×{number(growths[DEFAULT_FEEDBACK])} at τ_w 1 and "
        f"×{number(growths['dH_wall_control_tau5'])} with a 5× slower one (τ_w 5; slopes and verdicts in the gain "
        f"table). At I 0.003 too, where every one of these walls relaxes within {number(lag(5, 0.003), 2)} strain, "
        f"δH falls with the gain ({number(low['dH_wall_mass_1'])} d ours, {number(low['dH_wall_control_tau0p2'])}, "
        f"{number(low[DEFAULT_FEEDBACK])}, {number(low['dH_wall_control_tau5'])} d at τ_w 0.2, 1, 5): a damped wall "
        "takes out a part of the gap's fluctuation at every I, a fast one (ours, of any mass) follows it, and "
        "the part a fast wall follows is the part that grows with I.",
    ]
    if stiff_summary:
        lines.append(
            f"- At S 1000 the feedback wall's δH {stiff_summary['verdict']} (×{number(stiff_summary['feedback'])} from "
            f"I 0.003 to 0.1, {number(stiff_summary['low'])}–{number(stiff_summary['high'])} d) where ours "
            f"{stiff_summary['ours_verdict']} (×{number(stiff_summary['ours'])}), and it is "
            f"×{number(stiff_summary['ratio_low'])}–{number(stiff_summary['ratio_high'])} its S 100 value at the same "
            f"I (up to {number(stiff_summary['S_apart'], 2)}σ apart, σ the two runs' blocking errors combined)" +
            (": under the seed's wall δH depends on S at fixed I, so neither wall gives the seed's \"independent of "
             "both S and I\" on this cell." if stiff_summary["S_apart"] > 2 else
             ": under the seed's wall δH does not depend on S within 2σ at any I."))
    lines += [
        "- The feedback wall's P_wall/P is 1 + ζ_w ΔH/(P W T) by construction (ΔH the gap's net change over the "
        "steady part, T its duration): its offset from 1 (largest at I 0.1, where ζ_w/(P W T) per unit of ΔH is "
        "largest) is the gap's drift across the window, not an error of the control; under our wall the "
        "offset is M_w's mean acceleration, ≈ 0.",
        "- The seed does not say how fast its wall followed P, and δH's dependence on I changes with that speed, "
        "so the seed's δH is a property of its wall control as much as of its layer. Its \"≃ 0.1 d\" is larger "
        "than this cell's under the feedback wall (N 500, H 25 here; N 2000, H ≈ 50 in the seed).",
        ("- μ and φ agree between the walls within 2σ at every I and both S (the tables above), and so does the "
         "measured I (every run below): the rheology is the same under both walls, only the gap's fluctuation is "
         "the wall's."
         if within else
         "- μ or φ differ between the walls by more than 2σ at some I (the tables above): the wall changes the "
         "rheology there, not only the gap's fluctuation."),
        "",
    ]
    lines += runs_section(by_wall, feedback_seeds)
    lines += ["", "Regenerate: `docs/results/data/validation_e11/dH_wall_control_page.py` (the stores: "
              "`docs/results/data/validation_e11/dH_wall_control.db.gz`, made with `granular run "
              "sweeps/examples/dH_wall_control[_tau0p2|_tau5|_seed2|_seed3|_S1000].json --db wall.db`, and "
              "`docs/results/data/dH_wall_mass/dh.db.gz` and `validation_e11.db.gz` for our wall).", ""]
    return "\n".join(lines)


# The three committed stores this page reads (stores.Stores: gunzipped, read by `granular export`).
TABLE = {"feedback": (STORE.name, "dH_wall_control", "the seed's wall"),
         "inertial": ("../dH_wall_mass/dh.db.gz", "dH_wall_mass_1", "our wall"),
         "validation": (VALIDATION_STORE.name, "validation_e11", "the validation campaign")}


def main():
    args = page_arguments(__doc__, ROOT)
    stores = Stores(args.binary, TABLE, HERE)
    try:
        by_wall = {campaign: sorted(stores.campaign_runs(store, campaign), key=lambda r: r["I_target"])
                   for _, store, campaign in WALLS}
        inertial_seeds = [stores.campaign_runs("inertial", f"dH_wall_mass_1{suffix}") for suffix in ("", "_seed2", "_seed3")]
        feedback_seeds = [stores.campaign_runs("feedback", f"dH_wall_control{suffix}") for suffix in ("", "_seed2", "_seed3")]
        stiff_feedback = stores.campaign_runs("feedback", "dH_wall_control_S1000")
        stiff = None
        if stiff_feedback and stores.has("validation"):
            validation = stores.campaign_runs("validation", "validation_e11")
            stiff_ours = [r for r in validation if r["S"] == 1000 and r["mu_p"] == 0 and r.get("dH") is not None]
            stiff = (stiff_feedback, stiff_ours, by_wall[DEFAULT_FEEDBACK])
    finally:
        stores.close()
    return write_pages({PAGE: page(by_wall, inertial_seeds, feedback_seeds, stiff)}, args.check, __file__, ROOT)

if __name__ == "__main__":
    sys.exit(main())
