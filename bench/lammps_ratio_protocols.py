#!/usr/bin/env python3
"""Why two LAMMPS side-by-side runs give different ratios (issue 25 item 5): the throughput ratio
ours / LAMMPS on the frictional scene under several timing protocols, the codes alternating
repetition by repetition, medians reported. Per CPU second (each process's CPU share taken out,
as bench/lammps_side_by_side.py's second table), so that the load of a shared machine cancels.

  bench/lammps_ratio_protocols.py [--reps 3] [--steps 20000] [--warm-strain 1] [--S 1000 --mu-p 0.4]
                                  [--setups start,long,steady,...] [--json bench/out/ratio_protocols.json]

Each repetition times these set-ups of each code, alternating (rates per CPU second):
  start       bench/lammps_side_by_side.py: --steps right after the start of shear (the ramp's
              affine profile; ours' braked wall); LAMMPS's Loop time with no output, newton off
              (the deck's default); ours' own particle_steps_per_second, Gamma on.
  +newton     LAMMPS with `newton on` (LAMMPS's own default, which a deck of one's own gets).
  long        the same over --warm-strain of shear plus --steps, mostly the steady flow.
  long+out    LAMMPS: long, writing what a user measuring mu needs (the wall-force series, fix
              ave/time every 10 steps, and thermo every 1000 steps).
  long-Gamma  ours: long with --no-gamma-pdf (a mu-only run).
  process     the whole process, preparation included: LAMMPS make_packing + prepare + shear of
              --steps, ours one `granular simulate`; CPU seconds per shear particle-step.
  steady      the steady flow only, each code timed over --steps from a state already sheared
              into it: LAMMPS from a restart written after --warm-strain of shear from the
              prepared packing (once, reused), its Loop time; ours the record's step (the energy
              ledger kept, Gamma on) from bench/packing_cache.hpp's steady state (1 strain into
              the record, cached in $GRANULAR_BENCH_CACHE, default bench/out/bench_packings), timed
              by build/bin/shear_instructions (this thread's CPU seconds of the steps alone; S 1000
              and I 0.01 only, the bench's scene).
The ratios: each protocol against the same one, and long-Gamma against long+out (a mu-only user
on both sides). --setups steady times only that pair (the two codes still alternating).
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

LAMMPS_SETUPS = ["start", "start+newton", "long", "long+newton", "long+out", "process", "steady"]
OURS_SETUPS = ["start", "long", "long-Gamma", "process", "steady"]
RATIOS = [("start", "start"), ("start", "start+newton"), ("long", "long"), ("long", "long+newton"),
          ("long-Gamma", "long+out"), ("long-Gamma", "long"), ("process", "process"), ("steady", "steady")]
# ours' steady set-up: the bench helper next to the granular executable, and its state cache
SHEAR_INSTRUCTIONS = os.environ.get("SHEAR_INSTRUCTIONS") or os.path.join(
    os.path.dirname(peers.GRANULAR), "shear_instructions")
BENCH_CACHE = os.environ.get("GRANULAR_BENCH_CACHE") or os.path.join(peers.BENCH, "out", "bench_packings")


def lammps_steady_restart(workdir, restart, args):
    """A restart --warm-strain of shear after the prepared packing (the steady flow), written once."""
    steady = f"steady_w{args.warm_strain:g}_I{args.I:g}_{restart}"
    if not os.path.exists(os.path.join(workdir, steady)):
        warm_steps = int(round(args.warm_strain / (args.I * peers.time_step(args.S))))
        peers.lammps_shear(workdir, restart, args.S, args.I, args.mu_p, warm_steps, save_restart=1, save=steady)
    return steady


def ours_steady_rate(args):
    """Particle-steps per CPU second of the record's step in the steady flow (shear_instructions:
    the thread's CPU seconds of the steps alone)."""
    if args.S != 1000 or args.I != 0.01:
        raise SystemExit("the steady set-up times the bench's scene only: --S 1000 --I 0.01")
    os.makedirs(BENCH_CACHE, exist_ok=True)
    out = subprocess.run([SHEAR_INSTRUCTIONS, str(args.grains), str(args.mu_p), str(args.steps), "steady"],
                         env=dict(peers.ONE_CORE, GRANULAR_BENCH_CACHE=BENCH_CACHE), capture_output=True,
                         text=True, check=True).stdout.split()
    fields = dict(zip(out[::2], out[1::2]))
    return float(fields["particle_steps"]) / float(fields["cpu_seconds"])


def lammps_rate(workdir, restart, args, setup, long_steps):
    """Free-grain particle-steps per CPU second of the shear (process: of the whole process)."""
    if setup == "process":
        cpu_start = peers.children_cpu_seconds()
        fresh, _ = peers.lammps_prepare(workdir, args.S, args.mu_p, args.grains, reuse=False)
        _, _, free = peers.lammps_shear(workdir, fresh, args.S, args.I, args.mu_p, args.steps)
        return free * args.steps / (peers.children_cpu_seconds() - cpu_start)
    extra = dict(newton_pair="on") if setup.endswith("+newton") else {}
    if setup == "long+out":
        extra = dict(series="ratio_series.txt", series_every=10, sample_strain=0.01, thermo_every=1000)
    if setup == "steady":
        restart, extra = lammps_steady_restart(workdir, restart, args), dict(ramp="no")
    steps = long_steps if setup.startswith("long") else args.steps
    _, cpu_rate, _ = peers.lammps_shear(workdir, restart, args.S, args.I, args.mu_p, steps, **extra)
    return cpu_rate


def ours_rate(args, setup, long_steps):
    """Particle-steps per CPU second of the shear (its own figure over the process's CPU share), or
    per CPU second of the whole process (process)."""
    if setup == "steady":
        return ours_steady_rate(args)
    steps = long_steps if setup.startswith("long") else args.steps
    strain = steps * args.I * peers.time_step(args.S)
    result, wall, cpu = peers.ours_simulate(
        ["--S", args.S, "--I", args.I, "--mu-p", args.mu_p, "--grains", args.grains, "--rel-tol", 0,
         "--transient-strain", strain / 2, "--min-strain", strain / 4, "--max-strain", strain]
        + (["--no-gamma-pdf"] if setup == "long-Gamma" else []))
    if setup == "process":
        return args.grains * result["steps"] / cpu
    return result["particle_steps_per_second"] * wall / cpu


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--warm-strain", type=float, default=1.0)
    parser.add_argument("--S", type=float, default=1000)
    parser.add_argument("--I", type=float, default=0.01)
    parser.add_argument("--mu-p", type=float, default=0.4)
    parser.add_argument("--grains", type=int, default=2000)
    parser.add_argument("--setups", default="",
                        help="comma-separated set-ups to time (default: all), e.g. steady")
    parser.add_argument("--workdir", default=os.path.join(peers.BENCH, "out", "lammps"))
    parser.add_argument("--json", default=os.path.join(peers.BENCH, "out", "ratio_protocols.json"))
    args = parser.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    long_steps = args.steps + int(round(args.warm_strain / (args.I * peers.time_step(args.S))))
    restart, _ = peers.lammps_prepare(args.workdir, args.S, args.mu_p, args.grains)
    rates = dict(lammps={k: [] for k in LAMMPS_SETUPS}, ours={k: [] for k in OURS_SETUPS})
    # one repetition: the set-ups of the two codes interleaved, LAMMPS's start+newton and
    # long+newton right after their newton-off twins
    order = [("lammps", "start"), ("lammps", "start+newton"), ("ours", "start"), ("lammps", "long"),
             ("lammps", "long+newton"), ("ours", "long"), ("lammps", "long+out"), ("ours", "long-Gamma"),
             ("lammps", "process"), ("ours", "process"), ("lammps", "steady"), ("ours", "steady")]
    if args.setups:
        wanted = set(args.setups.split(","))
        order = [(code, setup) for code, setup in order if setup in wanted]
    for rep in range(args.reps):
        for code, setup in order:
            rate = (lammps_rate(args.workdir, restart, args, setup, long_steps) if code == "lammps"
                    else ours_rate(args, setup, long_steps))
            rates[code][setup].append(rate)
            print(f"rep {rep + 1}: {code} {setup} {rate / 1e6:.2f}M p-steps/CPU s, load {os.getloadavg()[0]:.1f}",
                  file=sys.stderr, flush=True)
    report = dict(machine=platform.node(), date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                  lammps=peers.lammps_version(), command="bench/lammps_ratio_protocols.py " + " ".join(sys.argv[1:]),
                  parameters=vars(args), rates=rates, load=os.getloadavg()[0])
    with open(args.json, "w") as out:
        json.dump(report, out, indent=1)
    print(render(report))


def render(report):
    p = report["parameters"]
    lammps = {k: median(v) for k, v in report["rates"]["lammps"].items() if v}
    ours = {k: median(v) for k, v in report["rates"]["ours"].items() if v}
    lines = [f"Ours / LAMMPS per CPU second, S {p['S']:g}, μp {p['mu_p']:g}, N {p['grains']}, I {p['I']:g}, "
             f"{p['steps']} steps (long: after {p['warm_strain']:g} strain more), medians of {p['reps']} "
             f"alternating repetitions ({report['lammps']}; {report['date']}; load {report['load']:.1f}):", "",
             "| ours set-up | LAMMPS set-up | ours [M p-steps / CPU s] | LAMMPS [M p-steps / CPU s] | ours / LAMMPS |",
             "|---|---|---:|---:|---:|"]
    for mine, theirs in RATIOS:
        if mine not in ours or theirs not in lammps:
            continue  # a set-up this run did not time
        lines.append(f"| {mine} | {theirs} | {ours[mine] / 1e6:.2f} | {lammps[theirs] / 1e6:.2f} | "
                     f"{ours[mine] / lammps[theirs]:.2f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
