#!/usr/bin/env python3
"""mu at fixed I against S for frictionless grains, LAMMPS against ours on the same scene (issue 24:
is muc(S)'s rise at mu_p 0 the linear spring-dashpot model's, or our engine's?).

  bench/mu_of_S_peer.py [--points 20:0.01,100:0.01,1000:0.01,20:0.001,100:0.001]
                        [--codes lammps,lammps_per_pair,lammps_clipped,ours] [--transient 2 --measured 8]
                        [--json docs/results/data/mu_peer/mu_peer.json]

The scene of the validation campaign: N 500, H 25, w 0.2, e 0.5, kt/kn 0.5, mu_p 0, seed 1,
dt = t_c/50, one core each. Both codes shear a fixed strain (--transient discarded, then
--measured), no stopping rule, no steady-state truncation, and mu's mean and error are taken
from each code's series of sample means (one per 0.01 strain) by the same estimator
(bench/blocking.py: Flyvbjerg-Petersen blocking with Jonsson's automatic level).
LAMMPS: bench/lammps/shear_cell.in, the packing of make_packing.py compressed under P in the
deck's `prepare` mode, then `shear` at V = I H0 with the wall-force series (every 10th step
averaged into a line): mu = (F_x(bottom) - F_x(top)) / (2 P W), as bench/time_to_accuracy.py.
Three LAMMPS set-ups (--codes), all with fix nve (no tangential force at mu_p 0, so no rotation):
  lammps           the deck's default gran/hooke: one gamma_n per unit effective mass, e = 0.5
                   for the mean pair only (the deck's header);
  lammps_per_pair  -var damping per_pair: pair granular, e = 0.5 for every pair, unclipped;
  lammps_clipped   -var damping per_pair_clipped: ours' law exactly, e = 0.5 for every pair
                   with the force clipped at zero (limit_damping) and ours' zeta.
Ours: `granular simulate --json --series --rel-tol 0 --max-transient-strain 0 --no-gamma-pdf`.
Each point is merged into the JSON as it finishes (a rerun of a point replaces it), so points
can be run one invocation at a time. The page: docs/results/data/mu_peer/make_page.py.
"""
import argparse
import fcntl
import json
import math
import os
import platform
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blocking  # noqa: E402
import peers  # noqa: E402

DEFAULT_JSON = os.path.join(peers.ROOT, "docs", "results", "data", "mu_peer", "mu_peer.json")
SAMPLE_STRAIN = 0.01
# the LAMMPS set-ups, by the deck's damping: the deck's default; e for every pair; and ours exactly,
# e for every pair with the force clipped at zero
CODES = {"lammps": "mean_pair", "lammps_per_pair": "per_pair", "lammps_clipped": "per_pair_clipped", "ours": None}
SETUPS = {"mean_pair": "pair gran/hooke, one gamma_n (e 0.5 for the mean pair)",
          "per_pair": "pair granular hooke, damping tsuji (e 0.5 for every pair)",
          "per_pair_clipped": "pair granular hooke, damping tsuji limit_damping (e 0.5 for every pair, no attraction)"}


def parse_points(text):
    return [tuple(float(v) for v in item.split(":")) for item in text.split(",")]


def measured_mu(strains, mus, transient):
    """mean, blocking error and independent samples of mu over the samples after the transient."""
    window = [mu for strain, mu in zip(strains, mus) if strain > transient + 1e-9]
    mean, error, n_eff = blocking.block_average(window)
    return dict(mu=mean, mu_err=error, independent_samples=n_eff, samples=len(window))


def clipped_restitution(zeta):
    """e of the linear spring-dashpot clipped at zero force (engine/contact/restitution.hpp)."""
    omega_d = math.sqrt(1.0 - zeta * zeta)
    theta = math.pi - math.atan2(2.0 * zeta * omega_d, 1.0 - 2.0 * zeta * zeta)
    return -math.exp(-zeta * theta / omega_d) * (math.cos(theta) - zeta / omega_d * math.sin(theta))


def damping_ratio(e, clipped):
    """zeta for restitution e: the unclipped oscillator's, or ours (the clipped law's)."""
    if not clipped:
        return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)
    low, high = 0.0, 1.0
    for _ in range(100):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if clipped_restitution(middle) > e else (low, middle)
    return 0.5 * (low + high)


def tsuji_coefficient(zeta):
    """The c of LAMMPS's `damping tsuji` whose polynomial alpha(c) is 2 zeta: then pair granular's
    dashpot, alpha(c) sqrt(m_eff k_n), is ours, gamma = 2 zeta sqrt(m_eff k_n)."""
    alpha = [1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218]  # pair_granular.cpp
    low, high = 0.0, 1.0  # alpha falls from 1.27 at c = 0 to 0 at c = 1
    for _ in range(60):
        middle = 0.5 * (low + high)
        if sum(a * middle ** k for k, a in enumerate(alpha)) > 2 * zeta:
            low = middle
        else:
            high = middle
    return low


def lammps_point(workdir, S, I, args, damping):
    """Prepares (cached per S) and shears the deck's cell; mu from its wall-force series.
    damping: the deck's mean_pair (gran/hooke, one gamma_n) or per_pair (ours: e for every pair)."""
    tag = f"N{args.grains}_H{args.height:g}_s{args.seed}_S{S:g}"
    restart = f"mu_peer_{tag}.restart"
    prep_log = os.path.join(workdir, f"mu_peer_prepare_{tag}.log")
    zeta = damping_ratio(0.5, clipped=damping == "per_pair_clipped")
    setup = dict(pair="gran/hooke", grain_fix="nve", damping=damping, tsuji_c=tsuji_coefficient(zeta))
    cpu_start = peers.children_cpu_seconds()
    if not (os.path.exists(os.path.join(workdir, restart)) and os.path.exists(prep_log)):
        data, mean_d2 = peers.make_data(workdir, args.grains, args.seed, height=args.height)
        peers.lammps_run(workdir, dict(mode="prepare", data=data, restart=restart, S=S, mu_p=0,
                                       mean_d2=mean_d2, **setup), os.path.basename(prep_log))
    text = open(prep_log).read()
    step0 = float(re.search(r"PREPARED steps=(\d+)", text).group(1))
    width = float(re.search(r"PREPARED .* W=([0-9.eE+-]+)", text).group(1))
    dt = peers.time_step(S)
    steps = int(round((args.transient + args.measured) / (I * dt)))
    series = f"mu_peer_series_{tag}_I{I:g}_{damping}.txt"
    if os.path.exists(os.path.join(workdir, series)):
        os.remove(os.path.join(workdir, series))
    _, log = peers.lammps_run(workdir, dict(mode="shear", restart=restart, S=S, I=I, mu_p=0, steps=steps,
                                            series=series, series_every=10, sample_strain=SAMPLE_STRAIN,
                                            **setup), f"mu_peer_shear_{tag}_I{I:g}_{damping}.log")
    cpu = peers.children_cpu_seconds() - cpu_start
    from time_to_accuracy import read_series  # the deck's series format, read as that script does
    rows = read_series(os.path.join(workdir, series), step0, I, dt, width)
    H0 = float(re.search(r"H0=([0-9.eE+-]+)", log).group(1))
    result = measured_mu([r[0] for r in rows], [r[1] for r in rows], args.transient)
    heights = [r[2] for r in rows if r[0] > args.transient]
    result.update(strain=rows[-1][0] if rows else 0.0, H=sum(heights) / len(heights),
                  I_measured=I * H0 / (sum(heights) / len(heights)), steps=steps, cpu_seconds=cpu,
                  setup=SETUPS[damping] + ", fix nve", tsuji_c=setup["tsuji_c"])
    return result


def ours_point(S, I, args):
    """`granular simulate` for a fixed strain; mu from its series by the same estimator."""
    total = args.transient + args.measured
    result, _, cpu = peers.ours_simulate(
        ["--S", S, "--I", I, "--mu-p", 0, "--grains", args.grains, "--height", args.height,
         "--seed", args.seed, "--transient-strain", args.transient, "--max-transient-strain", 0,
         "--min-strain", args.measured, "--max-strain", total, "--rel-tol", 0,
         "--sample-strain", SAMPLE_STRAIN, "--no-gamma-pdf", "--series"], timeout=7200)
    series = result["series"]
    point = measured_mu(series["strain"], series["mu"], args.transient)
    point.update(strain=result["strain"], H=result.get("H"), I_measured=result.get("I"),
                 engine_mu=result["mu"], engine_mu_err=result["mu_err"], status=result["status"],
                 cpu_seconds=cpu, steady_from=result.get("steady_from_strain"))
    return point


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", default="20:0.01,100:0.01,1000:0.01,20:0.001,100:0.001")
    parser.add_argument("--codes", default="lammps,lammps_per_pair,lammps_clipped,ours", help=f"some of {','.join(CODES)}")
    parser.add_argument("--grains", type=int, default=500)
    parser.add_argument("--height", type=float, default=25.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--transient", type=float, default=2.0)
    parser.add_argument("--measured", type=float, default=8.0)
    parser.add_argument("--workdir", default=os.path.join(peers.BENCH, "out", "mu_peer"))
    parser.add_argument("--json", default=DEFAULT_JSON)
    args = parser.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    header = dict(scene=dict(grains=args.grains, height=args.height, polydispersity=0.2, restitution=0.5,
                             kt_over_kn=0.5, mu_p=0, seed=args.seed, dt_fraction=0.02,
                             transient_strain=args.transient, measured_strain=args.measured,
                             sample_strain=SAMPLE_STRAIN),
                  machine=machine(),
                  lammps=peers.lammps_version())
    for S, I in parse_points(args.points):
        for code in args.codes.split(","):
            result = (ours_point(S, I, args) if code == "ours" else
                      lammps_point(args.workdir, S, I, args, CODES[code]))
            result.update(code=code, S=S, I=I, date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                          load=os.getloadavg()[0], command="bench/mu_of_S_peer.py " + " ".join(sys.argv[1:]))
            merge(args.json, header, result)
            print(f"{code} S={S:g} I={I:g}: mu={result['mu']:.4f} +- {result['mu_err']:.4f} "
                  f"(cpu {result['cpu_seconds']:.0f} s)", file=sys.stderr, flush=True)


def machine():
    """Host name, CPU model and core count."""
    model = platform.processor() or platform.machine()
    if os.path.exists("/proc/cpuinfo"):
        names = [line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")]
        model = names[0] if names else model
    return f"{platform.node()} ({model}, {os.cpu_count()} cores)"


def merge(path, header, result):
    """Adds one point to the JSON (replacing the same code, S, I), under a lock: two invocations
    (one per code) may run side by side."""
    with open(os.path.join("/tmp", os.path.basename(path) + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        report = json.load(open(path)) if os.path.exists(path) else dict(points=[])
        report.update(header)
        report["points"] = [p for p in report["points"] if (p["code"], p["S"], p["I"]) !=
                            (result["code"], result["S"], result["I"])] + [result]
        report["points"].sort(key=lambda p: (p["I"], p["S"], p["code"]))
        with open(path + ".tmp", "w") as out:
            json.dump(report, out, indent=1)
            out.write("\n")
        os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
