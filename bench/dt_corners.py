#!/usr/bin/env python3
"""The time step at the grid's corners: mu, phi and Z at dt_fraction 0.02 (the default t_c/50,
the reference), 0.05 and 0.1, at (S, I) = (20, 0.1), (20, 1e-3), (1e4, 0.1), (1e4, 1e-3), mu_p 0
and 0.4 (docs/perf/dt_rule.md).

  bench/dt_corners.py run [--track cheap|stiff|all] [--out bench/out/dt_corners.jsonl]
  bench/dt_corners.py report [--out bench/out/dt_corners.jsonl] [--md docs/perf/data/dt_corners.md]

run: one `granular simulate --json` at a time (N 500, H 25, seed 1, the Gamma-dot p.d.f. off, a
fixed transient: --max-transient-strain 0, so that every dt measures over the same strain
window), each result appended to --out as one JSON line as soon as it ends, so a run killed at a
deadline keeps what finished. Runs already in --out are skipped. The `cheap` track is the
corners whose strain is cheap (S = 20, or I = 0.1; (20, 0.1) crosses the overlap bound, so
(20, 0.01) stands in for it); the `stiff` track is (1e4, 1e-3), where a
unit of strain at t_c/50 is 1.4e9 particle-steps, the window is short and only t_c/10 is
compared (its errors are
reported as they are). Two tracks can run side by side (two processes).

report: per corner and mu_p, each dt's mu, phi, Z with their block errors, the difference from
the t_c/50 run, that difference over the t_c/50 run's own error (the criterion of dt_rule.md:
|bias| <= 1/2 of the statistical error of the default run), and z = difference / sqrt(e^2 + e_ref^2).
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402

QUANTITIES = ("mu", "phi", "Z")
FRACTIONS = (0.1, 0.05, 0.02)
REFERENCE = 0.02
# (S, I): transient and total strain; the stiff low-I corner gets the window the machine allows.
CORNERS = {
    # (20, 0.1) crosses the overlap bound at t_c/50 (docs/results/steady_state.md): (20, 0.01) is
    # the softest point with a flow that stays within it, the low-S high-I corner in practice.
    "cheap": [((10000, 0.1), 2, 12), ((20, 0.01), 2, 12), ((20, 0.1), 2, 12), ((20, 0.001), 2, 6)],
    "stiff": [((10000, 0.001), 0.3, 1.0)],
    # The middle of the grid (S = 200 ... 5000: 58 % of the full grid's cost under the rule of
    # dt_rule.md), measured with engine 6 (docs/perf/dt_rule.md, "The middle S").
    "middle": [((1000, 0.01), 2, 12), ((200, 0.01), 2, 12), ((200, 0.001), 1, 5), ((1000, 0.001), 1, 4),
               ((5000, 0.001), 0.5, 2)],
}
# At (1e4, 1e-3) one unit of strain at t_c/50 costs about 150 CPU seconds of this machine's loaded
# core: t_c/10 against the reference only.
TRACK_FRACTIONS = {"cheap": FRACTIONS, "stiff": (0.1, 0.02), "middle": FRACTIONS}


def plan(track):
    tracks = ["cheap", "stiff", "middle"] if track == "all" else [track]
    runs = []
    for name in tracks:
        for (S, I), transient, strain in CORNERS[name]:
            for mu_p in (0.4, 0.0):
                for fraction in TRACK_FRACTIONS[name]:  # cheapest first: a killed track keeps the long steps' answers
                    runs.append(dict(S=S, I=I, mu_p=mu_p, dt_fraction=fraction, transient=transient, strain=strain))
    return runs


def key(r):
    return (r["S"], r["I"], r["mu_p"], r["dt_fraction"])


def load(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def run(args):
    done = {key(r) for r in load(args.out)}
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    for p in plan(args.track):
        if key(p) in done:
            continue
        flags = ["--S", p["S"], "--I", p["I"], "--mu-p", p["mu_p"], "--grains", 500, "--height", 25, "--seed", 1,
                 "--dt-fraction", p["dt_fraction"], "--max-transient-strain", 0, "--transient-strain", p["transient"],
                 "--min-strain", 0, "--max-strain", p["strain"], "--rel-tol", 0, "--no-gamma-pdf"]
        try:
            result, wall, cpu = peers.ours_simulate(flags, timeout=6 * 3600)
        except Exception as error:  # an unstable run exits 1: keep its message
            result, wall, cpu = dict(status="failed", message=str(error)[-400:]), float("nan"), float("nan")
        r = dict(p, wall=wall, cpu=cpu, command="granular simulate " + " ".join(str(f) for f in flags) + " --json",
                 **{k: result.get(k) for k in ("status", "message", "strain", "steps", "preparation_steps", "dt",
                                                "measuring_start_strain", "overlap_max")},
                 **{q: result.get(q) for q in QUANTITIES}, **{f"{q}_err": result.get(f"{q}_err") for q in QUANTITIES})
        with open(args.out, "a") as f:
            f.write(json.dumps(r) + "\n")
        print(f"S {p['S']:g} I {p['I']:g} mu_p {p['mu_p']:g} dt {p['dt_fraction']:g}: {r['status']}, "
              f"mu {r['mu']} +- {r['mu_err']}, phi {r['phi']}, Z {r['Z']}, cpu {cpu:.0f} s", flush=True)


def number(x, digits=4):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def report(args):
    runs = load(args.out)
    lines = ["| S | I | μp | dt | status | strain | CPU s | μ ± e | Δμ/e_ref | φ ± e | Δφ/e_ref | Z ± e | ΔZ/e_ref | worst |Δ|/e_ref |",
             "|---:|---:|---:|---|---|---:|---:|---|---:|---|---:|---|---:|---:|"]
    verdicts = []
    groups = {}
    for r in runs:
        groups.setdefault((r["S"], r["I"], r["mu_p"]), {})[r["dt_fraction"]] = r
    for (S, I, mu_p), by_dt in sorted(groups.items()):
        ref = by_dt.get(REFERENCE)
        for fraction in sorted(by_dt):
            r = by_dt[fraction]
            cells, worst = [], 0.0
            for q in QUANTITIES:
                value, error = r.get(q), r.get(f"{q}_err")
                cells.append(f"{number(value)} ± {number(error, 2)}" if value else "—")
                if ref and fraction != REFERENCE and value and ref.get(q) and ref.get(f"{q}_err"):
                    ratio = (value - ref[q]) / ref[f"{q}_err"]
                    worst = max(worst, abs(ratio))
                    cells.append(f"{ratio:+.2f}")
                else:
                    cells.append("ref" if fraction == REFERENCE else "—")
            measured = r["status"] in ("converged", "unconverged") and r.get("mu")
            ok = measured and ref and fraction != REFERENCE
            if ok:
                verdicts.append((S, I, mu_p, fraction, worst))
            lines.append(f"| {S:g} | {I:g} | {mu_p:g} | t_c/{1 / fraction:.0f} | {r['status']} | {number(r.get('strain'), 3)} "
                         f"| {number(r.get('cpu'), 3)} | " + " | ".join(cells) + f" | {worst:.2f} |" if ok else
                         f"| {S:g} | {I:g} | {mu_p:g} | t_c/{1 / fraction:.0f} | {r['status']} | {number(r.get('strain'), 3)} "
                         f"| {number(r.get('cpu'), 3)} | " + " | ".join(cells) + " | — |")
    text = "\n".join(lines) + "\n"
    # Two runs at different dt are independent realizations (dt_fraction is a preparation
    # parameter: another packing), so their difference carries noise sqrt(e^2 + e_ref^2) even with
    # no bias. Per dt and quantity: the mean of z = diff / sqrt(e^2 + e_ref^2) over the points
    # (a bias of b e_ref at every point moves it by about b / sqrt(2)) and its standard error.
    for fraction in FRACTIONS:
        if fraction == REFERENCE:
            continue
        for q in QUANTITIES:
            zs = []
            for (S, I, mu_p), by_dt in groups.items():
                r, ref = by_dt.get(fraction), by_dt.get(REFERENCE)
                stable = all(x and x["status"] in ("converged", "unconverged") for x in (r, ref))
                if not (stable and r.get(q) and ref.get(q) and r.get(f"{q}_err") and ref.get(f"{q}_err")):
                    continue
                if not (r and ref and r.get(q) and ref.get(q) and r.get(f"{q}_err") and ref.get(f"{q}_err")):
                    continue
                zs.append((r[q] - ref[q]) / math.hypot(r[f"{q}_err"], ref[f"{q}_err"]))
            if zs:
                mean = sum(zs) / len(zs)
                text += (f"- t_c/{1 / fraction:.0f}, {q}: z = {' '.join(f'{z:+.2f}' for z in zs)}; mean {mean:+.2f} "
                         f"+- {1 / math.sqrt(len(zs)):.2f} over {len(zs)} points\n")
    print(text)
    if args.md:
        os.makedirs(os.path.dirname(args.md) or ".", exist_ok=True)
        with open(args.md, "w") as f:
            f.write(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--track", choices=("cheap", "stiff", "middle", "all"), default="all")
    r.add_argument("--out", default="bench/out/dt_corners.jsonl")
    p = sub.add_parser("report")
    p.add_argument("--out", default="bench/out/dt_corners.jsonl")
    p.add_argument("--md", default="")
    args = parser.parse_args()
    run(args) if args.command == "run" else report(args)


if __name__ == "__main__":
    main()
