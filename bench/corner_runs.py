#!/usr/bin/env python3
"""Measured runs at the four (S, I) corners of the paper's grid, against `granular plan`.

  bench/corner_runs.py [--sweep sweeps/examples/paper_mu_of_I.json] [--mu-p 0.4]
                       [--budget 240] [--out docs/perf/data/corner_runs.json]

The corners are (S_min, I_min), (S_min, I_max), (S_max, I_min), (S_max, I_max) of the sweep's
grid, at one mu_p, with the sweep's own sections and overrides (so the dt of each corner is the
sweep's). `granular plan --json` on a sweep of just these points gives each run's predicted dt,
steps per strain, strain and core-hours. Each corner is then simulated alone, on one core:
- a corner whose predicted core-seconds fit in --budget runs exactly as the sweep defines it,
  to its end; measured and predicted strain and core-seconds are set side by side;
- a longer one (the I = 1e-5 corners: days) runs for about --budget CPU seconds of shear only
  (fixed transient, nothing converged) and is EXTRAPOLATED: its measured preparation seconds
  plus the predicted strain x steps per strain x N at its measured particle-steps per second.
  What this checks is dt, steps per strain and the throughput at that corner; the strain such a
  run needs (its transient and convergence at I = 1e-5) is the model's, not measured.
CPU seconds, not wall, decide: the machine is shared (say how loaded when quoting).
"""
import argparse
import copy
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def flags_of(values):
    """`simulate` flags of sweep-section values (the flags are generated from the same table)."""
    flags = []
    for key, value in values.items():
        flag = "--" + key.replace("_", "-")
        if isinstance(value, bool):
            if not value:
                flags.append("--no-" + key.replace("_", "-"))
        elif key == "stopping_statistics":
            order = ["mu", "I", "phi", "Z", "dZ", "Ep", "dEk"]
            bits = sum(1 << order.index(name) for name in value)
            flags += [flag, 0 if bits == (1 << len(order)) - 1 else bits]
        else:
            flags += [flag, value]
    return flags


def selects(where, point):
    """The sweep's override rule: per axis {"min", "max"} inclusive, or one value."""
    for axis, condition in where.items():
        x = point[axis]
        if isinstance(condition, dict):
            if x < condition.get("min", -float("inf")) * (1 - 1e-9) or x > condition.get("max", float("inf")) * (1 + 1e-9):
                return False
        elif abs(x - condition) > 1e-9 * abs(condition):
            return False
    return True


def run_sections(canonical, point):
    sections = {k: dict(canonical[k]) for k in ("system", "convergence", "measure")}
    for entry in canonical.get("overrides", []):
        if selects(entry["where"], point):
            for k in sections:
                sections[k].update(entry.get(k, {}))
    return sections


plan = peers.granular_plan


def grid_axis(axis):
    if isinstance(axis, list):
        return sorted(axis)
    a, b = axis.get("logspace", axis.get("linspace"))
    return sorted([a, b])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", default=os.path.join(ROOT, "sweeps", "examples", "paper_mu_of_I.json"))
    parser.add_argument("--mu-p", type=float, default=0.4)
    parser.add_argument("--budget", type=float, default=240, help="CPU seconds of shear for an extrapolated corner")
    parser.add_argument("--out", default=os.path.join(peers.BENCH, "out", "corner_runs.json"))
    args = parser.parse_args()
    with open(args.sweep) as f:
        sweep = json.load(f)
    S, I = grid_axis(sweep["grid"]["S"]), grid_axis(sweep["grid"]["I"])
    corners = [dict(S=s, I=i, mu_p=args.mu_p) for s in (S[0], S[-1]) for i in (I[0], I[-1])]
    points = copy.deepcopy(sweep)
    points.pop("grid")
    points["points"] = corners
    predicted_plan = plan(points)
    # the sections as the file gives them: a key it leaves out takes the engine's default, which
    # `simulate` shares with the sweep for every key paper_mu_of_I.json does not set
    canonical = {k: sweep.get(k, {}) for k in ("system", "convergence", "measure")}
    canonical["overrides"] = sweep.get("overrides", [])
    rate_key = "frictional_rate" if args.mu_p > 0 else "frictionless_rate"
    rate = predicted_plan["calibration"][rate_key]
    references = [peers.reference_rate(args.mu_p)]
    print(f"reference scene now: {references[0]:.3g} particle-steps/cpu-s (the model's rate: {rate:.3g})", flush=True)
    out = []
    for corner, predicted in zip(corners, predicted_plan["per_run"]):
        sections = run_sections(canonical, corner)
        grains = sections["system"]["grains"]
        predicted_seconds = predicted["core_hours"] * 3600
        full = predicted_seconds <= args.budget
        convergence = dict(sections["convergence"])
        if not full:
            # shear for about `budget` CPU seconds at the model's rate, fixed transient, no stopping
            strain = args.budget * rate / (grains * predicted["steps_per_strain"])
            convergence.update(transient_strain=strain / 2, max_transient_strain=0, min_strain=strain / 4,
                               max_strain=strain, rel_tol=0)
        flags = ["--S", corner["S"], "--I", corner["I"], "--mu-p", corner["mu_p"]]
        measure = dict(sections["measure"])
        if not full:
            measure["sample_strain"] = min(measure.get("sample_strain", 0.01), convergence["max_strain"] / 40)
        flags += flags_of(sections["system"]) + flags_of(convergence) + flags_of(measure)
        print(f"S {corner['S']:g} I {corner['I']:g} mu_p {corner['mu_p']:g}: "
              f"{'full run' if full else 'partial run'}, predicted {predicted_seconds:.4g} core-s", flush=True)
        result, wall, cpu = peers.ours_simulate(flags, timeout=7200)
        shear_rate = result["particle_steps_per_second"]
        shear_seconds = grains * result["steps"] / shear_rate
        preparation_seconds = max(0.0, cpu - shear_seconds)
        row = dict(corner, full_run=full, status=result["status"], message=result.get("message", ""),
                   dt=result["dt"], predicted_dt=predicted["dt"],
                   steps_per_strain=result["steps"] / result["strain"] if result["strain"] > 0 else None,
                   predicted_steps_per_strain=predicted["steps_per_strain"],
                   strain=result["strain"], predicted_strain=predicted["strain"],
                   measuring_start_strain=result.get("measuring_start_strain"),
                   particle_steps_per_cpu_second=shear_rate, model_rate=rate,
                   preparation_steps=result["preparation_steps"], preparation_seconds=preparation_seconds,
                   predicted_preparation_particle_steps=predicted["preparation_particle_steps"],
                   cpu=cpu, wall=wall, predicted_core_seconds=predicted_seconds,
                   mu=result.get("mu"), mu_err=result.get("mu_err"))
        if full:
            row["measured_core_seconds"] = cpu
        else:
            row["measured_core_seconds"] = preparation_seconds + \
                predicted["strain"] * predicted["steps_per_strain"] * grains / shear_rate
        # a run that ended at a bound (overlap_bound, unstable) before its strain measures no
        # cost the model could be set against
        ended_early = full and result["status"] not in ("converged", "unconverged")
        row["ratio"] = None if ended_early else predicted_seconds / row["measured_core_seconds"]
        out.append(row)
        print(f"  {result['status']}, strain {result['strain']:.4g} (predicted {predicted['strain']:.4g}), dt "
              f"{result['dt']:.4g} (predicted {predicted['dt']:.4g}), {shear_rate:.3g} particle-steps/cpu-s "
              f"(model {rate:.3g}), preparation {preparation_seconds:.1f} s, cpu {cpu:.1f} s, wall {wall:.1f} s; "
              f"{'measured' if full else 'extrapolated'} {row['measured_core_seconds'] / 3600:.4g} core-h against "
              f"predicted {predicted_seconds / 3600:.4g}" +
              (f" (ratio {row['ratio']:.2f})" if row["ratio"] else f": ended at {result['status']}, no ratio"), flush=True)
    references.append(peers.reference_rate(args.mu_p))
    speed = sum(references) / len(references) / rate
    print(f"reference scene before and after: {references[0]:.3g}, {references[1]:.3g} particle-steps/cpu-s: this "
          f"machine runs at {speed:.2f} of the model's rate now", flush=True)
    for row in [r for r in out if r["ratio"]]:
        row["ratio_at_todays_speed"] = row["ratio"] / speed
        print(f"S {row['S']:g} I {row['I']:g}: predicted / measured core-seconds {row['ratio']:.2f}, "
              f"at the machine's speed of today {row['ratio_at_todays_speed']:.2f}")
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(dict(command="bench/corner_runs.py " + " ".join(sys.argv[1:]),
                       date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                       load_average=os.getloadavg(), reference_rates=references, machine_speed=speed, sweep=os.path.relpath(args.sweep, ROOT), corners=out), f, indent=1)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
