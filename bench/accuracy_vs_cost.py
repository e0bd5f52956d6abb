#!/usr/bin/env python3
"""Accuracy against cost: for one reference state point, vary the time step (--dt-fraction),
the system size N, the strain window and the convergence tolerance, and report each run's cost
(wall and CPU seconds, preparation included) against its error in mu, phi and Z relative to a
long, small-dt reference run, and whether the reported error bars are honest
(|x - x_ref| <= 2 sqrt(err^2 + err_ref^2)).

  bench/accuracy_vs_cost.py [--S 1000 --I 0.1 --mu-p 0.4] [--quick] [--out-dir bench/out]

Writes accuracy_vs_cost.json, accuracy_vs_cost.md and accuracy_vs_cost.svg into --out-dir.
Scaled down for a shared 2-core machine (see --help and the defaults): the reference point is
I = 0.1 (10x fewer steps per strain than I = 0.01), the base cell is N = 500 (H = 25 d, the
paper's W/H) and the reference run is that cell at dt = t_c/200 over 40 strain units
(--reference-strain); the N-runs therefore measure the finite-size error too. dt varies from t_c/10 (the longest the
engine accepts) to t_c/100. When N varies, H = 50 sqrt(N/2000) so that W/H stays that of the
paper's cell.
"""
import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402

QUANTITIES = ("mu", "phi", "Z")


def run(point, flags):
    arguments = ["--S", point["S"], "--I", point["I"], "--mu-p", point["mu_p"], "--no-gamma-pdf"]
    for key, value in flags.items():
        arguments += [f"--{key}", value]
    result, wall, cpu = peers.ours_simulate(arguments, timeout=7200)
    return dict(flags=flags, wall=wall, cpu=cpu, status=result["status"], strain=result["strain"],
                steps=result["steps"], **{q: result[q] for q in QUANTITIES},
                **{f"{q}_err": result.get(f"{q}_err") for q in QUANTITIES})


def height_for(grains):
    return round(50.0 * math.sqrt(grains / 2000.0), 2)


def plan(quick):
    """(group, flags) of the runs; every run uses 2 strain units of transient."""
    base = {"grains": 500, "height": height_for(500), "transient-strain": 2, "min-strain": 5, "max-strain": 12,
            "rel-tol": 0}
    runs = []
    # the engine refuses dt_fraction > 0.1 (fewer than 10 steps per contact): t_c/10 is the longest
    for fraction in ([0.1, 0.07, 0.05, 0.03, 0.02, 0.01] if not quick else [0.1, 0.01]):
        runs.append(("dt", dict(base, **{"dt-fraction": fraction})))
    for grains in ([250, 1000, 2000, 4000, 8000] if not quick else [2000]):
        runs.append(("N", dict(base, grains=grains, height=height_for(grains))))
    for window in ([2, 5, 20] if not quick else [2]):
        runs.append(("strain window", dict(base, **{"min-strain": min(window, 5), "max-strain": 2 + window})))
    for tol in ([0.05, 0.02, 0.01, 0.005] if not quick else [0.02]):
        runs.append(("rel-tol", dict(base, **{"rel-tol": tol, "min-strain": 2, "max-strain": 40})))
    return runs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--S", type=float, default=1000)
    parser.add_argument("--I", type=float, default=0.1)
    parser.add_argument("--mu-p", type=float, default=0.4)
    parser.add_argument("--reference-strain", type=float, default=40)
    parser.add_argument("--reference-dt-fraction", type=float, default=0.005)
    parser.add_argument("--quick", action="store_true", help="a few runs only (a smoke test)")
    parser.add_argument("--out-dir", default=os.path.join(peers.BENCH, "out"))
    parser.add_argument("--reuse-reference", action="store_true",
                        help="take the reference from a previous accuracy_vs_cost.json")
    args = parser.parse_args()
    point = dict(S=args.S, I=args.I, mu_p=args.mu_p)
    os.makedirs(args.out_dir, exist_ok=True)
    json_path = os.path.join(args.out_dir, "accuracy_vs_cost.json")

    reference = None
    if args.reuse_reference and os.path.exists(json_path):
        reference = json.load(open(json_path))["reference"]
    if reference is None:
        print("reference run ...", file=sys.stderr, flush=True)
        reference = run(point, {"grains": 500, "height": height_for(500), "dt-fraction": args.reference_dt_fraction,
                                "transient-strain": 2, "min-strain": 5,
                                "max-strain": args.reference_strain, "rel-tol": 0})
        print(json.dumps(reference), file=sys.stderr, flush=True)
    runs = []
    for group, flags in plan(args.quick):
        r = run(point, flags)
        r["group"] = group
        for q in QUANTITIES:
            diff = r[q] - reference[q]
            r[f"{q}_rel_error"] = abs(diff) / abs(reference[q])
            combined = math.hypot(r[f"{q}_err"] or 0.0, reference[f"{q}_err"] or 0.0)
            r[f"{q}_z"] = diff / combined if combined > 0 else math.inf
        runs.append(r)
        print(group, json.dumps(r), file=sys.stderr, flush=True)
        report = dict(point=point, reference=reference, runs=runs, command=" ".join(sys.argv),
                      date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
        with open(json_path, "w") as out:
            json.dump(report, out, indent=1)
    markdown = render(report)
    with open(os.path.join(args.out_dir, "accuracy_vs_cost.md"), "w") as out:
        out.write(markdown)
    with open(os.path.join(args.out_dir, "accuracy_vs_cost.svg"), "w") as out:
        out.write(svg(report))
    print(markdown)


def describe(flags):
    keys = ("dt-fraction", "grains", "height", "max-strain", "rel-tol")
    return ", ".join(f"{k} {flags[k]:g}" for k in keys if k in flags and isinstance(flags[k], (int, float)))


def render(report):
    p, ref = report["point"], report["reference"]
    lines = [f"Accuracy against cost at S = {p['S']:g}, I = {p['I']:g}, μp = {p['mu_p']:g} (one core, Γ̇ off). "
             f"Reference: {describe(ref['flags'])}: μ = {ref['mu']:.4f} ± {ref['mu_err']:.4f}, "
             f"φ = {ref['phi']:.4f} ± {ref['phi_err']:.4f}, Z = {ref['Z']:.3f} ± {ref['Z_err']:.3f} "
             f"({ref['cpu']:.0f} CPU s). Error = |x − x_ref|/x_ref; z = (x − x_ref)/sqrt(err² + err_ref²): "
             "an honest error bar gives |z| ≲ 2.",
             "",
             "| varied | run | status | strain | CPU s | wall s | μ err | μ rel. err (reported) | z(μ) | φ err | z(φ) | Z err | z(Z) |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in report["runs"]:
        reported = (r["mu_err"] or math.nan) / abs(r["mu"]) if r["mu"] else math.nan
        lines.append(f"| {r['group']} | {describe(r['flags'])} | {r['status']} | {r['strain']:.1f} | "
                     f"{r['cpu']:.0f} | {r['wall']:.0f} | {r['mu_rel_error']:.2%} | {reported:.2%} | "
                     f"{r['mu_z']:+.1f} | {r['phi_rel_error']:.2%} | {r['phi_z']:+.1f} | "
                     f"{r['Z_rel_error']:.2%} | {r['Z_z']:+.1f} |")
    honest = [abs(r["mu_z"]) <= 2 for r in report["runs"] if math.isfinite(r["mu_z"])]
    lines += ["", f"Error bars of μ honest (|z| <= 2) in {sum(honest)} of {len(honest)} runs."]
    return "\n".join(lines) + "\n"


def svg(report):
    """Relative error of μ against CPU seconds, log-log, one colour per varied parameter."""
    width, height, left, right, top, bottom = 720, 460, 70, 170, 30, 50
    runs = [r for r in report["runs"] if r["mu_rel_error"] > 0 and r["cpu"] > 0]
    if not runs:
        return "<svg xmlns='http://www.w3.org/2000/svg'/>"
    xs = [math.log10(r["cpu"]) for r in runs]
    ys = [math.log10(r["mu_rel_error"]) for r in runs]
    reported = [math.log10(max(1e-6, (r["mu_err"] or 0) / abs(r["mu"]))) for r in runs]
    x0, x1 = math.floor(min(xs)), math.ceil(max(xs))
    y0, y1 = math.floor(min(ys + reported)), math.ceil(max(ys + reported))
    x1 = max(x1, x0 + 1)
    y1 = max(y1, y0 + 1)

    def px(x):
        return left + (x - x0) / (x1 - x0) * (width - left - right)

    def py(y):
        return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom)

    colours = {"dt": "#1b9e77", "N": "#d95f02", "strain window": "#7570b3", "rel-tol": "#e7298a"}
    out = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' "
           f"font-family='sans-serif' font-size='12'>",
           f"<rect width='{width}' height='{height}' fill='white'/>"]
    for k in range(x0, x1 + 1):
        out.append(f"<line x1='{px(k):.1f}' y1='{py(y0):.1f}' x2='{px(k):.1f}' y2='{py(y1):.1f}' stroke='#ddd'/>")
        out.append(f"<text x='{px(k):.1f}' y='{height - bottom + 18}' text-anchor='middle'>10<tspan dy='-5' font-size='9'>{k}</tspan></text>")
    for k in range(y0, y1 + 1):
        out.append(f"<line x1='{px(x0):.1f}' y1='{py(k):.1f}' x2='{px(x1):.1f}' y2='{py(k):.1f}' stroke='#ddd'/>")
        out.append(f"<text x='{left - 8}' y='{py(k) + 4:.1f}' text-anchor='end'>10<tspan dy='-5' font-size='9'>{k}</tspan></text>")
    out.append(f"<text x='{(left + width - right) / 2:.0f}' y='{height - 10}' text-anchor='middle'>CPU seconds (preparation included)</text>")
    out.append(f"<text transform='translate(16 {(top + height - bottom) / 2:.0f}) rotate(-90)' text-anchor='middle'>"
               "relative error of μ vs reference</text>")
    for r, x, y, yr in zip(runs, xs, ys, reported):
        c = colours.get(r["group"], "black")
        out.append(f"<circle cx='{px(x):.1f}' cy='{py(y):.1f}' r='5' fill='{c}'><title>{r['group']}: "
                   f"{describe(r['flags'])}</title></circle>")
        out.append(f"<line x1='{px(x) - 6:.1f}' y1='{py(yr):.1f}' x2='{px(x) + 6:.1f}' y2='{py(yr):.1f}' "
                   f"stroke='{c}' stroke-width='2'/>")
    for k, (name, c) in enumerate(colours.items()):
        y = top + 20 + 20 * k
        out.append(f"<circle cx='{width - right + 20}' cy='{y}' r='5' fill='{c}'/>"
                   f"<text x='{width - right + 32}' y='{y + 4}'>{name}</text>")
    y = top + 20 + 20 * len(colours)
    out.append(f"<line x1='{width - right + 14}' y1='{y}' x2='{width - right + 26}' y2='{y}' stroke='black' "
               f"stroke-width='2'/><text x='{width - right + 32}' y='{y + 4}'>reported error</text>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    main()
