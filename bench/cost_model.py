#!/usr/bin/env python3
"""The cost model of `granular plan` (sweeps/cost.hpp) against measured runs.

  bench/cost_model.py calibrate [--out docs/perf/data/cost_calibration.json]
  bench/cost_model.py validate --db /tmp/v.db --sweep SWEEP.json [--out docs/perf/data/cost_validation.json]
  bench/cost_model.py check SWEEP.json [SWEEP.json ...] [--out docs/perf/data/cost_check.json]
  bench/cost_model.py speed

calibrate: runs a calibration set (seed 2, S 100/1000/10000 x I 0.1/0.01 x mu_p 0/0.4, N = 400,
H = 20, 1 + 2..5 strain, the Gamma-dot p.d.f. on) with `granular simulate --json`, one at a time,
and fits the model's constants from the measured CPU seconds and statistics:
  - particle-steps per core-second per kernel and the cost per sample per grain, by linear least
    squares of  cpu = N (shear + preparation steps) / rate(kernel) + samples N s_sample;
  - v_mu = (mu_err/mu)^2 (measured strain) = v_k (I/0.01)^q, per kernel k, by least squares in
    logs: the relative error of mu after a measured strain gamma is sqrt(v_mu / gamma);
  - the preparation time per unit height at fall speed 1: preparation_steps dt v_fall(S) / H.
validate: the stopping rule's statistics and the automatic transient from measured runs: the
finished runs of a campaign's store (a read-only copy: `cp /work/science/validation.db /tmp/v.db`)
plus the runs in docs/results (the paper scene, N 2000; the I = 1e-3 counting runs, N 500). Fits,
per statistic s of the stopping rule, v_s = (relative error of s)^2 x measured strain
= v_s,k (I/0.01)^q_s (one intercept per kernel k, one slope, least squares in logs), takes the
median strain at which the steady-state test passed, and sets `granular plan`'s prediction for
the campaign's sweep (--sweep) against each finished run: strain, particle-steps (load-free) and
wall seconds (the store's started/finished clock: on a loaded machine, say how loaded).
check: for every run of the sweeps, `granular plan --json` predicts the strain, particle-steps
and core-seconds; each run is then simulated alone (its own packing, as `estimate_run`) and
the measured CPU seconds, strain and steps are set against the prediction, per run and in total.
speed: this machine's rate on the calibration scene now over the model's (both kernels): run it
before and after a measured campaign and pass the mean to `validate --machine-speed`, so that a
wall time on a host running 3x slower than the idle core the model was calibrated on is set
against the model at that speed (the host's speed changes from day to day).
CPU seconds, not wall: the machine is shared (and its two cores are one physical core, so load
on one slows the other even in CPU time: say so when quoting).
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import granular_schema  # noqa: E402
import peers  # noqa: E402


def fall_speed(S):
    return min(1.0, 0.05 * math.sqrt(S))


def simulate(run, system, convergence, measure):
    flags = ["--S", run["S"], "--I", run["I"], "--mu-p", run["mu_p"],
             "--grains", system["grains"], "--height", system["height"], "--seed", system["seed"],
             "--polydispersity", system["polydispersity"], "--restitution", system["restitution"],
             "--kt-over-kn", system["kt_over_kn"], "--dt-fraction", system["dt_fraction"],
             "--transient-strain", convergence["transient_strain"], "--min-strain", convergence["min_strain"],
             "--max-strain", convergence["max_strain"], "--rel-tol", convergence["rel_tol"],
             "--sample-strain", measure["sample_strain"]]
    if not measure["gamma_pdf"]:
        flags.append("--no-gamma-pdf")
    result, wall, cpu = peers.ours_simulate(flags, timeout=7200)
    return dict(S=run["S"], I=run["I"], mu_p=run["mu_p"], grains=system["grains"], height=system["height"],
                transient=convergence["transient_strain"], sample_strain=measure["sample_strain"],
                gamma_pdf=measure["gamma_pdf"], wall=wall, cpu=cpu, status=result["status"],
                strain=result["strain"], steps=result["steps"], preparation_steps=result["preparation_steps"],
                dt=result["dt"], mu=result["mu"], mu_err=result["mu_err"])


def canonical(sweep_path):
    """The sweep's sections with defaults filled in, as the service stores them."""
    out = subprocess.run([peers.GRANULAR, "plan", sweep_path, "--json"], capture_output=True, text=True, check=True)
    plan = json.loads(out.stdout)
    with open(sweep_path) as f:
        sweep = json.load(f)
    defaults = granular_schema.sweep_defaults()  # the service's own (`granular schema --json`)
    system = dict(defaults["system"], **sweep.get("system", {}))
    convergence = dict(defaults["convergence"], **sweep.get("convergence", {}))
    measure = dict(defaults["measure"], **sweep.get("measure", {}))
    return plan, system, convergence, measure


def least_squares(a, b):
    """x minimising |a x - b|, by the normal equations (a few columns, well scaled by the caller)."""
    n = len(a[0])
    scale = [max(abs(row[j]) for row in a) or 1.0 for j in range(n)]
    a = [[row[j] / scale[j] for j in range(n)] for row in a]
    m = [[sum(row[i] * row[j] for row in a) for j in range(n)] + [sum(row[i] * bi for row, bi in zip(a, b))]
         for i in range(n)]
    for i in range(n):  # Gauss-Jordan with partial pivoting
        pivot = max(range(i, n), key=lambda k: abs(m[k][i]))
        m[i], m[pivot] = m[pivot], m[i]
        for k in range(n):
            if k != i:
                f = m[k][i] / m[i][i]
                m[k] = [mk - f * mi for mk, mi in zip(m[k], m[i])]
    return [m[i][n] / m[i][i] / scale[i] for i in range(n)]


def calibrate(args):
    system = {"grains": 400, "height": 20, "polydispersity": 0.2, "restitution": 0.5, "kt_over_kn": 0.5,
              "seed": 2, "dt_fraction": 0.02}
    measure = {"sample_strain": 0.01, "gamma_pdf": True}
    runs = []
    for S in (100, 1000, 10000):
        for I in (0.1, 0.01):
            for mu_p in (0.0, 0.4):
                # fewer strain units where a strain unit costs more
                strain = 10 if I == 0.1 else 3
                convergence = {"transient_strain": 1, "min_strain": strain - 1, "max_strain": strain, "rel_tol": 0}
                r = simulate(dict(S=S, I=I, mu_p=mu_p), system, convergence, measure)
                runs.append(r)
                print(f"S {S:6g} I {I:5g} mu_p {mu_p:3g}: {r['cpu']:7.2f} cpu-s, strain {r['strain']:.2f}, "
                      f"steps {r['steps']} + {r['preparation_steps']} preparation, mu {r['mu']:.4f} +- {r['mu_err']:.4f}",
                      flush=True)
    # cpu = x0 [frictionless particle-steps] + x1 [frictional particle-steps] + x2 [samples x N]
    rows, rhs = [], []
    for r in runs:
        particle_steps = r["grains"] * (r["steps"] + r["preparation_steps"])
        samples = max(0.0, r["strain"] - r["transient"]) / r["sample_strain"]
        rows.append([particle_steps if r["mu_p"] == 0 else 0.0, particle_steps if r["mu_p"] > 0 else 0.0,
                     samples * r["grains"]])
        rhs.append(r["cpu"])
    # relative least squares: every run weighs the same whatever its length
    a = [[v / t for v in row] for row, t in zip(rows, rhs)]
    x = least_squares(a, [1.0] * len(rhs))
    # ln v = ln v_k + q ln(I/0.01): one slope q, one intercept per kernel (least squares)
    # plus the paper scene's two long runs (N = 2000, converged at rel_tol 0.01, docs/results)
    scene = []
    for name in ("paper_scene_mu0.4.json", "paper_scene_mu0.json"):
        with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "results", name)) as f:
            d = json.load(f)
        scene.append(dict(I=d["I_target"], mu_p=d["mu_p"], mu=d["mu"], mu_err=d["mu_err"], strain=d["strain"],
                          transient=d["transient_strain"]))
    v_rows, v_rhs = [], []
    for r in runs + scene:
        v = (r["mu_err"] / r["mu"]) ** 2 * (r["strain"] - r["transient"])
        v_rows.append([1.0 if r["mu_p"] == 0 else 0.0, 1.0 if r["mu_p"] > 0 else 0.0, math.log(r["I"] / 0.01)])
        v_rhs.append(math.log(v))
    v_fit = least_squares(v_rows, v_rhs)
    variance = {"frictionless": math.exp(v_fit[0]), "frictional": math.exp(v_fit[1])}
    preparation = statistics.median(r["preparation_steps"] * r["dt"] * fall_speed(r["S"]) / r["height"] for r in runs)
    fit = {"frictionless_rate": 1 / x[0], "frictional_rate": 1 / x[1],
           "gamma_pdf_sample_seconds_per_grain": x[2],
           "frictionless_mu_variance": variance["frictionless"], "frictional_mu_variance": variance["frictional"],
           "mu_variance_exponent": v_fit[2],
           "preparation_time_per_height": preparation}
    residuals = [sum(ai * xi for ai, xi in zip(row, x)) - 1 for row in a]
    print(json.dumps(fit, indent=2))
    print("relative residuals of the cpu fit:", " ".join(f"{v:+.2f}" for v in residuals))
    save(args.out, dict(command="bench/cost_model.py calibrate", date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                        system=system, measure=measure, runs=runs, fit=fit, residuals=residuals))


# The stopping rule's statistics (engine/statistics/convergence.hpp kStoppingStatistics): key,
# tolerance factor, scale floor.
STOPPING = (("mu", 1, 0), ("I", 1, 0), ("phi", 1, 0), ("Z", 1, 0), ("dZ", 1, 1), ("Ep", 3, 0), ("dEk", 3, 0))
RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "results")


def store_runs(db):
    """Finished runs of a store file, statistics included (NaN is stored as an 8-byte blob)."""
    import sqlite3
    import struct
    keys = ["S", "I_target", "mu_p", "grains", "height", "status", "message", "started_at", "finished_at",
            "transient_strain", "max_transient_strain", "strain", "measuring_start_strain", "steps",
            "preparation_steps", "dt"] + [k for s in STOPPING for k in (s[0], s[0] + "_err")]
    columns = ["r.S", "r.I", "r.mu_p", "r.grains", "r.height", "r.status", "r.message", "r.started_at",
               "r.finished_at", "r.transient_strain", "r.max_transient_strain", "s.strain",
               "s.measuring_start_strain", "s.steps", "s.preparation_steps", "s.dt"] + \
              [f"s.{k}" for s in STOPPING for k in (s[0], s[0] + "_err")]
    connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = connection.execute(f"SELECT {', '.join(columns)} FROM runs r JOIN run_statistics s USING (run_id) "
                              "WHERE r.status IN ('converged', 'unconverged', 'unstable')").fetchall()

    def value(x):
        return struct.unpack("<d", x)[0] if isinstance(x, bytes) else x
    out = []
    for row in rows:
        r = dict(zip(keys, (value(x) for x in row)))
        r["wall"] = (r["finished_at"] - r["started_at"]) / 1000.0
        r["source"] = os.path.basename(db)
        out.append(r)
    return out


def result_runs():
    """The docs/results runs (JSON of `simulate --json`), with the measured strain they had."""
    out = []
    for name in ("paper_scene_mu0.4.json", "paper_scene_mu0.json", "data/count_S10000_I0.001_mu0.json",
                 "data/count_S1000_I0.001_mu0.json", "data/count_S100_I0.001_mu0.4.json",
                 "data/count_S100_I0.001_mu0.json"):
        with open(os.path.join(RESULTS, name)) as f:
            d = json.load(f)
        d["I_target"], d["source"] = d["I_target"], name
        # these ran with a fixed transient: measuring began at transient_strain
        d["measuring_start_strain"] = d.get("measuring_start_strain") or d["transient_strain"]
        out.append(d)
    return out


def statistic_variances(runs):
    """v_s per run: (error / max(|value|, floor))^2 x measured strain, for runs that measured."""
    points = []
    for r in runs:
        measured = r["strain"] - r["measuring_start_strain"]
        if not r["measuring_start_strain"] or measured <= 0 or r.get("mu") is None or math.isnan(r["mu"]):
            continue
        v = {}
        for name, _, floor in STOPPING:
            x, e = r[name], r[name + "_err"]
            v[name] = (e / max(abs(x), floor)) ** 2 * measured if x and not math.isnan(e) and e > 0 else None
        points.append(dict(I=r["I_target"], mu_p=r["mu_p"], S=r["S"], grains=r["grains"], v=v))
    return points


def fit_variances(points):
    fit = {}
    for name, _, _ in STOPPING:
        rows, rhs = [], []
        for p in points:
            if p["v"][name]:
                rows.append([1.0 if p["mu_p"] == 0 else 0.0, 1.0 if p["mu_p"] > 0 else 0.0, math.log(p["I"] / 0.01)])
                rhs.append(math.log(p["v"][name]))
        x = least_squares(rows, rhs)
        residual = [sum(a * b for a, b in zip(row, x)) - y for row, y in zip(rows, rhs)]
        fit[name] = dict(frictionless=math.exp(x[0]), frictional=math.exp(x[1]), exponent=x[2],
                         points=len(rows), rms_log_residual=math.sqrt(sum(e * e for e in residual) / len(rows)))
    return fit


def validate(args):
    runs = store_runs(args.db)
    others = result_runs()
    points = statistic_variances(runs + others)
    fit = fit_variances(points)
    print("v_s = v_s,k (I/0.01)^q_s  (k: frictionless / frictional)")
    for name, f in fit.items():
        print(f"  {name:4s} {f['frictionless']:.2e} / {f['frictional']:.2e}, q {f['exponent']:+.2f} "
              f"({f['points']} runs, rms residual of ln v {f['rms_log_residual']:.2f})")
    automatic = [r for r in runs if r["max_transient_strain"] > 0 and r["status"] != "unstable"]
    steady = sorted(r["measuring_start_strain"] for r in automatic if r["measuring_start_strain"] > 0)
    never = [(r["S"], r["I_target"], r["mu_p"]) for r in automatic if not r["measuring_start_strain"] > 0]
    by_I = {}
    for r in automatic:
        by_I.setdefault(r["I_target"], [0, 0])[0 if r["measuring_start_strain"] > 0 else 1] += 1
    if automatic:  # a campaign with the truncation off (max_transient_strain 0) has none
        print(f"steady part found in {len(steady)} of {len(automatic)} runs, from strain "
              f"{' '.join(f'{x:.2f}' for x in steady)}"
              + (f": median {statistics.median(steady):.2f}" if steady else ""))
        # engine 11's calibration (sweeps/cost.hpp steady_start_after_transient)
        after = [r["measuring_start_strain"] - r["transient_strain"] for r in automatic if r["measuring_start_strain"] > 0]
        if after:
            print(f"  steady start after transient_strain: median {statistics.median(after):.2f}")
    print("  by I (steady, never steady):", {k: tuple(v) for k, v in sorted(by_I.items())})
    # the prediction of the model as built (run `granular plan` on the campaign's sweep)
    out = subprocess.run([peers.GRANULAR, "plan", args.sweep, "--json"], capture_output=True, text=True, check=True)
    plan = json.loads(out.stdout)
    predicted = {(p["S"], p["I"], p["mu_p"]): p for p in plan["per_run"]}
    compared = []
    for r in sorted(runs, key=lambda r: (r["I_target"], r["S"], r["mu_p"])):
        p = predicted.get((r["S"], r["I_target"], r["mu_p"]))
        if not p or r["status"] == "unstable":
            continue
        steps = r["grains"] * (r["steps"] + r["preparation_steps"])
        rate = plan["calibration"]["frictional_rate" if r["mu_p"] > 0 else "frictionless_rate"]
        own_preparation = r["grains"] * r["preparation_steps"]  # alone, every run prepares its packing
        predicted_steps = p["particle_steps"] - p["preparation_particle_steps"] + own_preparation
        c = dict(S=r["S"], I=r["I_target"], mu_p=r["mu_p"], status=r["status"], strain=r["strain"],
                 measuring_start_strain=r["measuring_start_strain"], predicted_strain=p["strain"],
                 predicted_transient=p.get("transient_strain"), slowest=p.get("slowest_statistic"),
                 particle_steps=steps, predicted_particle_steps=predicted_steps,
                 steps_ratio=predicted_steps / steps, wall=r["wall"], predicted_core_seconds=predicted_steps / rate,
                 wall_ratio=predicted_steps / rate / r["wall"])
        compared.append(c)
        print(f"S {c['S']:6g} I {c['I']:6g} mu_p {c['mu_p']:3g} {c['status']:11s} strain {c['strain']:5.2f} "
              f"(steady from {c['measuring_start_strain']:5.2f}; predicted {c['predicted_strain']:5.2f}, {c['slowest']}) "
              f"particle-steps ratio {c['steps_ratio']:.2f}, wall {c['wall']:7.1f} s (predicted {c['predicted_core_seconds']:6.1f}, "
              f"ratio {c['wall_ratio']:.2f})")
    walls = sorted(c["wall_ratio"] for c in compared)
    if walls:
        line = (f"wall: predicted core-seconds / measured wall over {len(walls)} runs: median "
                f"{statistics.median(walls):.2f}, range {walls[0]:.2f}..{walls[-1]:.2f}, within 30 % in "
                f"{sum(0.7 <= x <= 1.3 for x in walls)}")
        if args.machine_speed:
            at_speed = sorted(x / args.machine_speed for x in walls)
            for c in compared:
                c["wall_ratio_at_machine_speed"] = c["wall_ratio"] / args.machine_speed
            line += (f"; at the measured machine speed {args.machine_speed:.2f}: median "
                     f"{statistics.median(at_speed):.2f}, range {at_speed[0]:.2f}..{at_speed[-1]:.2f}, within 30 % "
                     f"in {sum(0.7 <= x <= 1.3 for x in at_speed)}")
        print(line)
    ratios = sorted(c["steps_ratio"] for c in compared)
    if ratios:
        within = sum(0.7 <= x <= 1.3 for x in ratios)
        print(f"particle-steps predicted/measured over {len(ratios)} runs: median {statistics.median(ratios):.2f}, "
              f"range {ratios[0]:.2f}..{ratios[-1]:.2f}, within 30 % in {within}")
    save(args.out, dict(command=f"bench/cost_model.py validate --db {args.db} --sweep {args.sweep}"
                        + (f" --machine-speed {args.machine_speed}" if args.machine_speed else ""),
                        machine_speed=args.machine_speed,
                        date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), fit=fit, points=points,
                        steady_strains=steady, never_steady=never, compared=compared))


def check(args):
    checked = []
    for sweep_path in args.sweeps:
        plan, system, convergence, measure = canonical(sweep_path)
        calibration = plan["calibration"]
        preparation = {}  # the plan counts a shared packing once, on its first run
        for predicted in plan["per_run"]:
            preparation.setdefault((predicted["S"], predicted["mu_p"]), predicted["preparation_particle_steps"])
        for predicted in plan["per_run"]:
            r = simulate(predicted, system, convergence, measure)
            # alone, a run prepares its own packing: add its preparation where the plan shares it
            rate = calibration["frictional_rate" if predicted["mu_p"] > 0 else "frictionless_rate"]
            own_preparation = preparation[(predicted["S"], predicted["mu_p"])] - predicted["preparation_particle_steps"]
            r["predicted_strain"] = predicted["strain"]
            r["predicted_particle_steps"] = predicted["particle_steps"] + own_preparation
            r["predicted_core_seconds"] = predicted["core_hours"] * 3600 + own_preparation / rate
            r["sweep"] = os.path.basename(sweep_path)
            checked.append(r)
        total_predicted = plan["core_hours"] * 3600
        measured = sum(r["cpu"] for r in checked if r["sweep"] == os.path.basename(sweep_path))
        print(f"{sweep_path}: predicted {total_predicted:.1f} core-s (shared packings counted once), "
              f"measured {measured:.1f} cpu-s run by run (each preparing its own packing)", flush=True)
    for r in checked:
        r["particle_steps"] = r["grains"] * (r["steps"] + r["preparation_steps"])
        r["cpu_ratio"] = r["predicted_core_seconds"] / r["cpu"]
        print(f"{r['sweep']:14s} S {r['S']:6g} I {r['I']:6g} mu_p {r['mu_p']:3g}: strain {r['strain']:5.2f} "
              f"(pred {r['predicted_strain']:5.2f}), cpu {r['cpu']:7.2f} s (pred {r['predicted_core_seconds']:7.2f}, "
              f"ratio {r['cpu_ratio']:.2f})", flush=True)
    save(args.out, dict(command="bench/cost_model.py check " + " ".join(args.sweeps),
                        date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), runs=checked))


def speed(args):
    out = subprocess.run([peers.GRANULAR, "plan", os.path.join(RESULTS, "..", "..", "sweeps", "examples", "demo.json"),
                          "--json"], capture_output=True, text=True, check=True)
    calibration = json.loads(out.stdout)["calibration"]
    factors = []
    for mu_p, key in ((0.0, "frictionless_rate"), (0.4, "frictional_rate")):
        rate = peers.reference_rate(mu_p)
        factors.append(rate / calibration[key])
        print(f"mu_p {mu_p:g}: {rate:.3g} particle-steps per CPU second, the model's {calibration[key]:.3g}: "
              f"speed {factors[-1]:.2f}")
    print(f"machine speed {sum(factors) / len(factors):.2f} (load average {os.getloadavg()[0]:.1f})")


def save(path, data):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "w") as f:
        json.dump(data, f, indent=1)
    print("wrote", path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("calibrate")
    c.add_argument("--out", default="bench/out/cost_calibration.json")
    v = sub.add_parser("validate")
    v.add_argument("--db", required=True)
    v.add_argument("--sweep", required=True)
    v.add_argument("--out", default="bench/out/cost_validation.json")
    v.add_argument("--machine-speed", type=float, default=None,
                   help="this machine's rate over the model's while the campaign ran (`speed`): wall "
                        "ratios are also given at that speed")
    m = sub.add_parser("speed", help="this machine's particle-steps per CPU second on the calibration "
                                     "scene now, over the model's rate")
    k = sub.add_parser("check")
    k.add_argument("sweeps", nargs="+")
    k.add_argument("--out", default="bench/out/cost_check.json")
    args = parser.parse_args()
    {"calibrate": calibrate, "validate": validate, "check": check, "speed": speed}[args.command](args)


if __name__ == "__main__":
    main()
