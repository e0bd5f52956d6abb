#!/usr/bin/env python3
"""Throughput side by side: LAMMPS (Debian's lmp, GRANULAR package) against `granular simulate`
on the paper's scene (N = 2000, H = 50 d, I = 0.01, dt = t_c/50), one core each, alternating
the two codes repetition by repetition, medians reported.

  bench/lammps_side_by_side.py [--reps 5] [--steps 20000] [--points 1000:0.4,1000:0,...]
                               [--no-ours] [--no-lammps] [--json OUT.json] [--markdown OUT.md]

LAMMPS: each (S, mu_p) packing is prepared once (timed separately, cached in --workdir), then
each repetition shears it for --steps steps; particle-steps/s = 2000 * steps / "Loop time"
(LAMMPS's own timer: start-up, file reading and preparation excluded).
Ours: `granular simulate --json` shears the same number of steps (--max-strain = steps * I * dt,
--rel-tol 0); particle_steps_per_second is its own figure over the shear phase (preparation
excluded). Both: free grains only, OMP_NUM_THREADS=1.
For mu_p = 0 two LAMMPS set-ups are timed: the paper's pair gran/hooke/history, and the fastest
LAMMPS way for frictionless grains (pair gran/hooke, no history, fix nve without rotation);
the ratio is quoted against the faster one.
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402
from blocking import median  # noqa: E402

LAMMPS_SETUPS = {
    "hooke/history": dict(pair="gran/hooke/history", grain_fix="nve/sphere disc"),
    "hooke+nve": dict(pair="gran/hooke", grain_fix="nve"),
}


def parse_points(text):
    points = []
    for item in text.split(","):
        S, mu = item.split(":")
        points.append((float(S), float(mu)))
    return points


def ours_arguments(S, I, mu_p, grains, steps, extra):
    strain = steps * I * peers.time_step(S)
    return (["--S", S, "--I", I, "--mu-p", mu_p, "--grains", grains, "--rel-tol", 0,
             "--transient-strain", strain / 2, "--min-strain", strain / 4,
             "--max-strain", strain] + extra)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--grains", type=int, default=2000)
    parser.add_argument("--I", type=float, default=0.01)
    parser.add_argument("--points", default="1000:0.4,1000:0,100:0.4,100:0,10000:0.4,10000:0")
    parser.add_argument("--no-ours", action="store_true")
    parser.add_argument("--no-lammps", action="store_true")
    parser.add_argument("--ours-extra", default="", help="extra flags for granular simulate")
    parser.add_argument("--workdir", default=os.path.join(peers.BENCH, "out", "lammps"))
    parser.add_argument("--json", default=os.path.join(peers.BENCH, "out", "side_by_side.json"))
    parser.add_argument("--markdown", default=os.path.join(peers.BENCH, "out", "side_by_side.md"))
    args = parser.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    extra = args.ours_extra.split()

    rows = []
    for S, mu_p in parse_points(args.points):
        setups = ["hooke/history"] + (["hooke+nve"] if mu_p == 0 else [])
        row = dict(S=S, mu_p=mu_p, I=args.I, grains=args.grains, steps=args.steps,
                   lammps={name: [] for name in setups}, lammps_cpu={}, ours=[], ours_cpu=[],
                   lammps_prepare_seconds=None, load=[])
        restart = None
        if not args.no_lammps:
            restart, prep = peers.lammps_prepare(args.workdir, S, mu_p, args.grains)
            row["lammps_prepare_seconds"] = prep
        for rep in range(args.reps):
            if not args.no_lammps:
                for name in setups:
                    rate, cpu_rate, _ = peers.lammps_shear(args.workdir, restart, S, args.I, mu_p,
                                                           args.steps, **LAMMPS_SETUPS[name])
                    row["lammps"][name].append(rate)
                    row["lammps_cpu"].setdefault(name, []).append(cpu_rate)
            if not args.no_ours:
                result, wall, cpu = peers.ours_simulate(
                    ours_arguments(S, args.I, mu_p, args.grains, args.steps, extra))
                rate = result["particle_steps_per_second"]
                row["ours"].append(rate)
                # per CPU second: the process's CPU share (cpu/wall) taken as the shear phase's
                row["ours_cpu"].append(rate * wall / cpu if cpu > 0 else rate)
            row["load"].append(os.getloadavg()[0])
            print(f"S={S:g} mu_p={mu_p:g} rep {rep + 1}/{args.reps}: "
                  + " ".join(f"lammps[{k}]={v[-1] / 1e6:.2f}M" for k, v in row["lammps"].items() if v)
                  + " " + " ".join(f"lammps_cpu[{k}]={v[-1] / 1e6:.2f}M" for k, v in row["lammps_cpu"].items() if v)
                  + (f" ours={row['ours'][-1] / 1e6:.2f}M ours_cpu={row['ours_cpu'][-1] / 1e6:.2f}M" if row["ours"] else "")
                  + f" load={row['load'][-1]:.1f}",
                  file=sys.stderr, flush=True)
        rows.append(row)

    report = dict(machine=platform.node(), processor=platform.processor(),
                  date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                  lammps=subprocess.run([peers.LAMMPS, "-h"], capture_output=True, text=True)
                  .stdout.splitlines()[1].strip(),
                  command=" ".join(sys.argv), rows=rows)
    with open(args.json, "w") as out:
        json.dump(report, out, indent=1)
    markdown = render(report)
    with open(args.markdown, "w") as out:
        out.write(markdown)
    print(markdown)


def render(report):
    """Both ratio tables: per wall second and per CPU second."""
    return (render_table(report, "lammps", "ours", "per wall-clock second (each code's own timer)")
            + "\n" + render_table(report, "lammps_cpu", "ours_cpu",
                                   "per CPU second (wall rate / the process's CPU share: robust to load "
                                   "from other processes on the shared 2-core machine)"))


def render_table(report, lammps_key, ours_key, what):
    """The ratio table: medians in millions of particle-steps per second (one core)."""
    lines = [f"Throughput, one core, N = {report['rows'][0]['grains']}, I = {report['rows'][0]['I']:g}, "
             f"dt = t_c/50, {report['rows'][0]['steps']} shear steps per repetition, "
             f"medians of {len(report['rows'][0]['ours'] or next(iter(report['rows'][0]['lammps'].values())))} "
             f"alternating repetitions ({report['lammps']}; {report['date']}); {what}; "
             f"load average during the runs {min(min(r['load']) for r in report['rows']):.1f}–"
             f"{max(max(r['load']) for r in report['rows']):.1f}.",
             "",
             "| S | μp | LAMMPS gran/hooke/history [M p-steps/s] | LAMMPS best [M p-steps/s] | ours [M p-steps/s] | ours / LAMMPS best |",
             "|---:|---:|---:|---:|---:|---:|"]
    for row in report["rows"]:
        lammps = row[lammps_key]
        history = median(lammps.get("hooke/history", []))
        best = max(median(v) for v in lammps.values()) if lammps else float("nan")
        best_name = max(lammps, key=lambda k: median(lammps[k])) if lammps else ""
        ours = median(row[ours_key])
        ratio = ours / best if row[ours_key] and best == best else float("nan")
        lines.append(f"| {row['S']:g} | {row['mu_p']:g} | {history / 1e6:.2f} | {best / 1e6:.2f} ({best_name}) | "
                     f"{ours / 1e6:.2f} | {ratio:.2f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
