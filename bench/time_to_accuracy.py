#!/usr/bin/env python3
"""Time to accuracy: wall seconds from nothing (packing generation and preparation included)
until mu has a relative standard error <= rel_tol, ours against a LAMMPS protocol judged by the
same rule.

  bench/time_to_accuracy.py [--S 1000 --I 0.01 --mu-p 0.4 --rel-tol 0.01] [--reps 1]
                            [--no-ours] [--no-lammps] [--json OUT.json]

Ours: `granular simulate --rel-tol TOL --json` (it stops itself by the rule of
engine/statistics/convergence.hpp); the time is the wall time of the whole process.
LAMMPS: make_packing.py + deck `prepare` + deck `shear` writing the wall-force series (one line
per sample_strain = 0.01, each the mean over the line's steps, every 10th step). This script
reads the series while LAMMPS runs and stops LAMMPS at the first line where the same rule holds
(blocking.converged: transient 2, min strain 5 after it, rel. error <= TOL with Flyvbjerg-
Petersen/Jonsson blocking, >= 20 independent samples, the two halves agree). That is the best a
LAMMPS user could do (an oracle stop, no wasted strain); a real user would run fixed lengths.
mu = (F_x(bottom) - F_x(top)) / (2 P W), the mean of the two walls' shear stresses over P.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blocking  # noqa: E402
import peers  # noqa: E402


def read_series(path, step0, I, dt, width):
    """(strain, mu, H) for each complete line of the LAMMPS series file."""
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            parts = line.split()
            if len(parts) != 5:
                continue  # a line being written
            step, f_bottom, f_top, _, H = (float(p) for p in parts)
            rows.append(((step - step0) * I * dt, (f_bottom - f_top) / (2.0 * width), H))
    return rows


def lammps_to_accuracy(workdir, S, I, mu_p, grains, seed, rel_tol, transient, min_strain,
                       max_strain):
    start = time.perf_counter()
    cpu_start = peers.children_cpu_seconds()
    data, mean_d2 = peers.make_data(workdir, grains, seed)
    restart = f"tta_N{grains}_s{seed}_S{S:g}_mu{mu_p:g}.restart"
    _, prep_log = peers.lammps_run(workdir, dict(mode="prepare", data=data, restart=restart, S=S,
                                                 mu_p=mu_p, mean_d2=mean_d2), f"tta_prepare_{restart}.log")
    prepared = time.perf_counter() - start
    prepared_cpu = peers.children_cpu_seconds() - cpu_start
    # the shear run's step numbers continue from the restart; W is the box width
    step0 = float(re.search(r"PREPARED steps=(\d+)", prep_log).group(1))
    width = float(re.search(r"PREPARED .* W=([0-9.eE+-]+)", prep_log).group(1))

    dt = peers.time_step(S)
    series = os.path.join(workdir, f"tta_series_{restart}.txt")
    if os.path.exists(series):
        os.remove(series)
    log = os.path.join(workdir, f"tta_shear_{restart}.log")
    steps = int(max_strain / (I * dt)) + 1
    command = [peers.LAMMPS, "-in", peers.DECK, "-log", log, "-screen", "none", "-nocite"] + \
        peers.lammps_vars(mode="shear", restart=restart, S=S, I=I, mu_p=mu_p, steps=steps,
                          series=os.path.basename(series), series_every=10, sample_strain=0.01)
    process = subprocess.Popen(command, cwd=workdir, env=peers.ONE_CORE,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    verdict = dict(converged=False)
    checked = 0
    while True:
        finished = process.poll() is not None
        rows = read_series(series, step0, I, dt, width)
        if len(rows) > checked:
            checked = len(rows)
            window = [mu for strain, mu, _ in rows if strain > transient]
            measured = rows[-1][0] - transient
            if blocking.converged(window, measured, min_strain, rel_tol):
                mean, error, n_eff = blocking.block_average(window)
                verdict = dict(converged=True, strain=rows[-1][0], mu=mean, mu_err=error,
                               independent_samples=n_eff,
                               H=sum(r[2] for r in rows if r[0] > transient) / len(window))
                break
        if finished:
            break
        time.sleep(0.5)
    seconds = time.perf_counter() - start
    if process.poll() is None:
        process.kill()
    process.wait()
    cpu = peers.children_cpu_seconds() - cpu_start
    if not verdict["converged"]:
        rows = read_series(series, step0, I, dt, width)
        window = [mu for strain, mu, _ in rows if strain > transient]
        mean, error, n_eff = blocking.block_average(window)
        verdict.update(strain=rows[-1][0] if rows else 0, mu=mean, mu_err=error,
                       independent_samples=n_eff)
    verdict.update(seconds=seconds, prepare_seconds=prepared, cpu_seconds=cpu,
                   prepare_cpu_seconds=prepared_cpu, seed=seed)
    return verdict


def ours_to_accuracy(S, I, mu_p, grains, seed, rel_tol, transient, min_strain, max_strain, extra):
    result, seconds, cpu = peers.ours_simulate(
        ["--S", S, "--I", I, "--mu-p", mu_p, "--grains", grains, "--seed", seed,
         "--rel-tol", rel_tol, "--transient-strain", transient, "--min-strain", min_strain,
         "--max-strain", max_strain] + extra, timeout=7200)
    return dict(converged=result["status"] == "converged", strain=result["strain"],
                mu=result["mu"], mu_err=result["mu_err"], seconds=seconds, cpu_seconds=cpu,
                wall_seconds=result.get("wall_seconds"), seed=seed)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--S", type=float, default=1000)
    parser.add_argument("--I", type=float, default=0.01)
    parser.add_argument("--mu-p", type=float, default=0.4)
    parser.add_argument("--grains", type=int, default=2000)
    parser.add_argument("--rel-tol", type=float, default=0.01)
    parser.add_argument("--transient-strain", type=float, default=2)
    parser.add_argument("--min-strain", type=float, default=5)
    parser.add_argument("--max-strain", type=float, default=50)
    parser.add_argument("--reps", type=int, default=1)
    parser.add_argument("--no-ours", action="store_true")
    parser.add_argument("--no-lammps", action="store_true")
    parser.add_argument("--ours-extra", default="")
    parser.add_argument("--workdir", default=os.path.join(peers.BENCH, "out", "lammps"))
    parser.add_argument("--json", default=os.path.join(peers.BENCH, "out", "time_to_accuracy.json"))
    args = parser.parse_args()
    os.makedirs(args.workdir, exist_ok=True)

    runs = dict(lammps=[], ours=[])
    for rep in range(args.reps):
        seed = rep + 1
        common = (args.S, args.I, args.mu_p, args.grains, seed, args.rel_tol,
                  args.transient_strain, args.min_strain, args.max_strain)
        if not args.no_lammps:
            runs["lammps"].append(lammps_to_accuracy(args.workdir, *common))
            print("lammps", json.dumps(runs["lammps"][-1]), file=sys.stderr, flush=True)
        if not args.no_ours:
            runs["ours"].append(ours_to_accuracy(*common, args.ours_extra.split()))
            print("ours", json.dumps(runs["ours"][-1]), file=sys.stderr, flush=True)
    report = dict(parameters=vars(args), command=" ".join(sys.argv), runs=runs,
                  date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    with open(args.json, "w") as out:
        json.dump(report, out, indent=1)
    print(render(report))


def render(report):
    p = report["parameters"]
    lines = [f"Time to accuracy at S = {p['S']:g}, I = {p['I']:g}, μp = {p['mu_p']:g}, N = {p['grains']}: "
             f"wall seconds from nothing until rel. error of μ <= {p['rel_tol']:g} "
             f"(medians of {max(len(v) for v in report['runs'].values())} run(s), one core each).",
             "",
             "| code | wall s | CPU s | preparation wall s | strain | μ | μ error | converged |",
             "|---|---:|---:|---:|---:|---:|---:|---|"]
    medians = {}
    for code, runs in report["runs"].items():
        if not runs:
            continue
        seconds = blocking.median([r["seconds"] for r in runs])
        cpu = blocking.median([r["cpu_seconds"] for r in runs])
        medians[code] = (seconds, cpu)
        prep = blocking.median([r.get("prepare_seconds", float("nan")) for r in runs])
        strain = blocking.median([r.get("strain", float("nan")) for r in runs])
        mu = blocking.median([r.get("mu", float("nan")) for r in runs])
        err = blocking.median([r.get("mu_err", float("nan")) for r in runs])
        ok = sum(r["converged"] for r in runs)
        lines.append(f"| {code} | {seconds:.1f} | {cpu:.1f} | {prep:.1f} | {strain:.2f} | {mu:.4f} | {err:.4f} | "
                     f"{ok}/{len(runs)} |")
    if len(medians) == 2:
        lines += ["", f"LAMMPS / ours: wall time **{medians['lammps'][0] / medians['ours'][0]:.2f}×**, "
                      f"CPU time **{medians['lammps'][1] / medians['ours'][1]:.2f}×**"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
