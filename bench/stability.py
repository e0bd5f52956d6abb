#!/usr/bin/env python3
"""Numerical stability stress suite: runs the corners of the parameter space with
`granular simulate` (small cells, short strains, a timeout per case) and checks that each case
either runs stably -- finite statistics, wall pressure held (<P_wall>/P within 1 %), energy
balance within 1 %, exit 0 -- or ends `unstable` (exit 1) with a message; never NaN in the
results, never a hang. Called by bench/stability.sh.

  bench/stability.py [--quick] [--timeout 300] [--out-dir bench/out]

Writes stability.json and stability.md. Cells: N = 200, H = 15 d unless the case says otherwise
(scaled down from the paper's N = 2000 for a shared 2-core machine); strains are short (the
checks are about blowing up, not about converged statistics), so the 1 % tolerances on wall
pressure and energy are judged over a short window and reported, not enforced, for I <= 1e-4.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402

BASE = {"S": 1000, "I": 0.01, "mu-p": 0.4, "grains": 200, "height": 15, "transient-strain": 0.2,
        "min-strain": 0.2, "max-strain": 0.6, "rel-tol": 0, "sample-strain": 0.01}


def case(name, quick=False, **flags):
    strain = flags.pop("strain", None)
    merged = dict(BASE, **flags)
    if strain is not None:
        merged.update({"transient-strain": strain / 3, "min-strain": strain / 3, "max-strain": strain})
    return dict(name=name, flags=merged, quick=quick)


CASES = [
    case("paper scene, small", quick=True),
    case("S = 10 (very soft)", quick=True, S=10),
    case("S = 100", S=100),
    case("S = 1e4", S=1e4, strain=0.3),
    case("S = 1e5 (rigid)", S=1e5, strain=0.1),
    case("I = 1e-5 (quasi-static)", I=1e-5, strain=0.03, **{"sample-strain": 0.001}),
    case("I = 1e-3", I=1e-3, strain=0.3),
    case("I = 0.1", quick=True, I=0.1, strain=2),
    # The gaseous wall bounces: ⟨F_y⟩ − P W = M_w ΔV_y / T over a window T, so the wall load
    # converges only as 1/T (12 % off over 2 strain units, 4.8 % over 6, 0.4 % over 30 at N = 200).
    case("I = 0.5 (gaseous)", quick=True, I=0.5, **{"transient-strain": 10, "min-strain": 10, "max-strain": 40}),
    case("mu_p = 0 (frictionless kernel)", quick=True, **{"mu-p": 0}),
    case("mu_p = 1", **{"mu-p": 1}),
    case("mu_p = 4", **{"mu-p": 4}),
    case("e = 0.14 (strongest damping allowed)", **{"restitution": 0.14}),
    case("e = 0.1 (overdamped: refused)", quick=True, **{"restitution": 0.1}),
    case("e = 0.9", **{"restitution": 0.9}),
    case("e = 1 (elastic)", quick=True, **{"restitution": 1.0}),
    case("polydispersity 0 (monodisperse)", **{"polydispersity": 0}),
    case("polydispersity 0.5", **{"polydispersity": 0.5}),
    case("soft and gaseous: S = 10, I = 0.5", S=10, I=0.5, strain=3),
    case("rigid and slow: S = 1e5, I = 1e-4", S=1e5, I=1e-4, strain=0.01, **{"sample-strain": 0.001}),
    case("soft, gaseous, long dt: S = 10, I = 0.5, t_c/20", quick=True, S=10, I=0.5, strain=3,
         **{"dt-fraction": 0.05}),
    case("soft, gaseous, longest dt: S = 10, I = 0.5, t_c/10", S=10, I=0.5, strain=3, **{"dt-fraction": 0.1}),
    case("rigid, longest dt: S = 1e5, t_c/10", S=1e5, strain=0.1, **{"dt-fraction": 0.1}),
    case("e = 1, longest dt: t_c/10", **{"restitution": 1.0, "dt-fraction": 0.1}),
] + [case(f"dt = t_c/{1 / f:g}", quick=f == 0.1, **{"dt-fraction": f})
     for f in (0.03, 0.05, 0.07, 0.1)] + [
    # validation stops here: dt_fraction <= 0.1 (>= 10 steps per contact; the tangential mode, up
    # to sqrt(3) faster, still gets >= 5.8)
    case("dt = t_c/8 (refused)", quick=True, **{"dt-fraction": 0.125}),
]

FINITE_KEYS = ("mu", "mu_err", "phi", "Z", "H", "I", "wall_pressure_ratio", "energy_balance_residual")


def judge(flags, returncode, result, timed_out):
    """(verdict, detail): 'stable', 'unstable' / 'overlap_bound' (a clean stop), or 'FAIL' (what went wrong)."""
    if timed_out:
        return "FAIL", "hang: timeout"
    if returncode == 2:
        return "refused", (result or {}).get("error", "bad input (exit 2)")
    if result is None:
        return "FAIL", f"exit {returncode} without JSON"
    status = result.get("status")
    if status == "unstable":
        if returncode != 1:
            return "FAIL", f"unstable but exit {returncode}"
        if not result.get("message"):
            return "FAIL", "unstable without a message"
        return "unstable", result["message"]
    if status == "overlap_bound":
        # The contact law's validity bound: a physical stop with exit 0 and a message naming it.
        if returncode != 0:
            return "FAIL", f"overlap_bound but exit {returncode}"
        if "validity bound" not in result.get("message", ""):
            return "FAIL", "overlap_bound without a message naming the bound"
        return "overlap_bound", result["message"]
    if returncode != 0:
        return "FAIL", f"status {status} but exit {returncode}"
    missing = [k for k in FINITE_KEYS if not isinstance(result.get(k), (int, float)) or not math.isfinite(result[k])]
    if missing:
        return "FAIL", "not finite: " + ", ".join(missing)
    pressure = result["wall_pressure_ratio"] - 1.0
    energy = result["energy_balance_residual"]
    notes = [f"P_wall/P-1 = {pressure:+.2%}", f"energy residual = {energy:+.2%}"]
    lenient = flags["I"] <= 1e-4
    if not lenient and (abs(pressure) > 0.01 or abs(energy) > 0.01):
        return "FAIL", "; ".join(notes) + " (beyond 1 %)"
    return "stable", "; ".join(notes) + (" (short window: not enforced)" if lenient else "")


def run_case(c, timeout):
    command = [peers.GRANULAR, "simulate", "--json", "--no-gamma-pdf"]
    for key, value in c["flags"].items():
        command += [f"--{key}", str(value)]
    start = time.perf_counter()
    try:
        p = subprocess.run(command, env=peers.ONE_CORE, capture_output=True, text=True, timeout=timeout)
        timed_out, returncode, stdout, stderr = False, p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        timed_out, returncode, stdout, stderr = True, None, "", ""
    seconds = time.perf_counter() - start
    result = None
    try:
        result = json.loads(stdout) if stdout.strip() else None
    except json.JSONDecodeError:
        pass
    if result is None and returncode == 2:
        result = {"error": stderr.strip().splitlines()[-1] if stderr.strip() else "exit 2"}
    verdict, detail = judge(c["flags"], returncode, result, timed_out)
    return dict(name=c["name"], flags=c["flags"], seconds=seconds, exit=returncode, verdict=verdict,
                detail=detail, status=(result or {}).get("status"), mu=(result or {}).get("mu"),
                strain=(result or {}).get("strain"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only the quick corners")
    parser.add_argument("--timeout", type=float, default=300)
    parser.add_argument("--out-dir", default=os.path.join(peers.BENCH, "out"))
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    rows = []
    for c in CASES:
        if args.quick and not c["quick"]:
            continue
        rows.append(run_case(c, args.timeout))
        r = rows[-1]
        print(f"{r['verdict']:9s} {r['name']}: {r['detail']} ({r['seconds']:.0f} s)", file=sys.stderr, flush=True)
        with open(os.path.join(args.out_dir, "stability.json"), "w") as out:
            json.dump(dict(command=" ".join(sys.argv), rows=rows,
                           date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())), out, indent=1)
    lines = ["| case | status | verdict | strain | μ | detail | wall s |", "|---|---|---|---:|---:|---|---:|"]
    for r in rows:
        mu = f"{r['mu']:.3f}" if isinstance(r["mu"], (int, float)) else "–"
        strain = f"{r['strain']:.3g}" if isinstance(r["strain"], (int, float)) else "–"
        detail = r["detail"].replace("|", "/")
        lines.append(f"| {r['name']} | {r['status']} | {r['verdict']} | {strain} | {mu} | {detail} | {r['seconds']:.0f} |")
    failures = sum(r["verdict"] == "FAIL" for r in rows)
    refused = sum(r["verdict"] == "refused" for r in rows)
    lines += ["", f"{len(rows)} cases, {failures} failures (NaN, hang, unstable without message, or a stable run "
              f"outside the 1 % tolerances); {refused} refused at validation (exit 2, by design)."]
    markdown = "\n".join(lines) + "\n"
    with open(os.path.join(args.out_dir, "stability.md"), "w") as out:
        out.write(markdown)
    print(markdown)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
