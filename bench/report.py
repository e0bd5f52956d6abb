#!/usr/bin/env python3
"""Prints the performance report as markdown from the JSON results in bench/out (written by
lammps_side_by_side.py, time_to_accuracy.py, engine_step_bench --benchmark_out, memory.py,
accuracy_vs_cost.py, stability.py). bench/report.sh runs the measurements first."""
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lammps_side_by_side  # noqa: E402
import time_to_accuracy  # noqa: E402
import accuracy_vs_cost  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "out")


def load(name):
    """The JSON result, or None when missing or still being written."""
    try:
        return json.load(open(os.path.join(OUT, name)))
    except (OSError, json.JSONDecodeError):
        return None


def benchmarks(report):
    """name -> (cpu ns per iteration, counters) of a Google Benchmark JSON report; a benchmark run
    with --benchmark_repetitions gives the median of its repetitions (each field separately)."""
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
    runs = {}
    for b in report["benchmarks"]:
        if b.get("run_type") == "aggregate" or "error_occurred" in b:
            continue
        runs.setdefault(b.get("run_name", b["name"]), []).append(b)
    table = {}
    for name, reps in runs.items():
        merged = dict(reps[0])
        for key, value in reps[0].items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                merged[key] = statistics.median(r[key] for r in reps)
        merged["repetitions"] = len(reps)
        table[name] = (merged["cpu_time"] * scale[merged["time_unit"]], merged)
    return table


def step_section(report):
    table = benchmarks(report)
    ctx = report["context"]
    lines = [f"Google Benchmark (`build-bench/bin/engine_step_bench`), CPU time, "
             f"{ctx.get('num_cpus')} × {ctx.get('mhz_per_cpu')} MHz, load average "
             f"{', '.join(f'{x:.1f}' for x in ctx.get('load_avg', []))} at the start.", ""]

    def pick(prefix):
        return [(name, v) for name, v in table.items() if name.startswith(prefix)]

    lines += ["**Whole step** (1000 steps per iteration, sample steps and their measurements included; "
              "BM_ShearStep from the start of shear (the braked transient), BM_SteadyShearStep from a state "
              "1 strain into the record (the energy ledger kept); medians of the repetitions where the "
              "benchmark was repeated):", "",
              "| benchmark | ns / particle-step | M particle-steps / CPU s | steps per rebuild |",
              "|---|---:|---:|---:|"]
    for name, (ns, b) in pick("BM_ShearStep/") + pick("BM_SteadyShearStep/"):
        lines.append(f"| {name} | {b['ns_per_particle_step']:.1f} | {b['particle_steps_per_s'] / 1e6:.1f} | "
                     f"{b.get('steps_per_rebuild', float('nan')):.0f} |")
    scaling = pick("BM_ShearStepScaling/")
    if scaling:
        costs = [b["ns_per_particle_step"] for _, (_, b) in scaling]
        lines += ["", "**Scaling with N** (H = 50 d, W ∝ N; N > 4000 tiled from N = 2000; Γ̇ off):", "",
                  "| N | ns / particle-step | relative to the mean |", "|---:|---:|---:|"]
        mean = sum(costs) / len(costs)
        for (name, (_, b)), c in zip(scaling, costs):
            grains = name.split("N:")[1].split("/")[0]
            lines.append(f"| {grains} | {c:.1f} | {c / mean:.2f} |")
        lines += ["", f"Spread (max/min − 1): **{max(costs) / min(costs) - 1:.0%}** (target: flat within 20 %)."]
    stages = pick("BM_Stage_") + pick("BM_Order_")
    if stages:
        lines += ["", "**Stages** (one call on a sheared N = 2000 state):", "",
                  "| stage | CPU µs per call | ns / particle |", "|---|---:|---:|"]
        for name, (ns, b) in stages:
            lines.append(f"| {name} | {ns / 1e3:.2f} | {b['ns_per_particle_step']:.2f} |")
    lines += ["", skips(table)]
    return "\n".join(lines) + "\n"


def skips(table):
    """What each skip buys, per particle-step of the N = 2000, S = 1000, I = 0.01 scene."""
    def entry(prefix):
        return next((v for name, v in table.items() if name.startswith(prefix)), None)

    def ns(prefix):
        v = entry(prefix)
        return v[1]["ns_per_particle_step"] if v else math.nan

    steps_per_sample = 0.01 / (0.01 * 0.00114340529711675)  # sample_strain / (I dt)
    step = ns("BM_ShearStep/N:2000/mu_p_x1000:400/gamma_pdf:0")
    step_gamma = ns("BM_ShearStep/N:2000/mu_p_x1000:400/gamma_pdf:1")
    rebuild_entry = entry("BM_ShearStep/N:2000/mu_p_x1000:400/gamma_pdf:0")
    steps_per_rebuild = rebuild_entry[1].get("steps_per_rebuild", math.nan) if rebuild_entry else math.nan
    friction = ns("BM_Stage_ContactForces<true>/N:2000/mu_p_x1000:400")
    frictionless = ns("BM_Stage_ContactForces<false>/N:2000/mu_p_x1000:400")
    recording = ns("BM_Stage_ContactForcesRecording<true>/N:2000/mu_p_x1000:400")
    measure = ns("BM_Stage_MeasureSample/N:2000/mu_p_x1000:400")
    gamma = ns("BM_Stage_LocalShearRate/N:2000/mu_p_x1000:400")
    rebuild = ns("BM_Stage_Rebuild/N:2000/mu_p_x1000:400")
    check = ns("BM_Stage_SkinCheck/N:2000/mu_p_x1000:400")
    sorted_small = ns("BM_Order_ContactForces/N:2000/mu_p_x1000:400/sorted:1")
    random_small = ns("BM_Order_ContactForces/N:2000/mu_p_x1000:400/sorted:0")
    sorted_big = ns("BM_Order_ContactForces/N:20000/mu_p_x1000:400/sorted:1")
    random_big = ns("BM_Order_ContactForces/N:20000/mu_p_x1000:400/sorted:0")
    sample_cost = measure + (recording - friction)
    rows = [
        ("μp = 0 kernel (no springs, torques, rotation)", "contact stage on the same μp = 0.4 geometry",
         friction, frictionless),
        ("measurements only at sample steps", f"every step vs every {steps_per_sample:.0f}th step",
         step + sample_cost, step + sample_cost / steps_per_sample),
        ("Γ̇ only when asked (--no-gamma-pdf)", "every sample vs never (whole step)",
         step_gamma, step),
        ("Γ̇ only at sample steps", "every step vs every sample", step + gamma, step + gamma / steps_per_sample),
        ("rebuild only beyond the skin", f"every step vs skin check + every {steps_per_rebuild:.0f}th step",
         rebuild, check + rebuild / steps_per_rebuild),
        ("spatial order, N = 2000", "random order vs the engine's cell order (contact stage)", random_small, sorted_small),
        ("spatial order, N = 20000", "random order vs the engine's cell order (contact stage)", random_big, sorted_big),
    ]
    lines = ["**What each skip buys** (ns per particle-step; without → with the skip):", "",
             "| skip | comparison | without | with | saved |", "|---|---|---:|---:|---:|"]
    for name, what, without, with_skip in rows:
        saved = 1 - with_skip / without if without and without == without else math.nan
        lines.append(f"| {name} | {what} | {without:.2f} | {with_skip:.2f} | {saved:.0%} |")
    return "\n".join(lines) + "\n"


def memory_section(report):
    lines = ["| N | peak RSS [MB] |", "|---:|---:|"]
    for r in report["rows"]:
        lines.append(f"| {r['grains']} | {r['peak_rss_mb']:.1f} |")
    return "\n".join(lines) + "\n"


def main():
    parts = ["# Performance report", ""]
    side = load("side_by_side.json")
    if side:
        parts += ["## Throughput against LAMMPS", "", lammps_side_by_side.render(side)]
    tta = load("time_to_accuracy.json")
    if tta:
        parts += ["## Time to accuracy", "", time_to_accuracy.render(tta)]
    step = load("engine_step_bench.json")
    scaling = load("engine_step_bench_scaling.json")
    if step and scaling:  # a separate invocation with repetitions: its benchmarks replace the single runs
        repeated = {b.get("run_name", b["name"]) for b in scaling["benchmarks"]}
        step["benchmarks"] = [b for b in step["benchmarks"] if b.get("run_name", b["name"]) not in repeated]
        step["benchmarks"] += scaling["benchmarks"]
    if step:
        parts += ["## The step, its stages, scaling and skips", "", step_section(step)]
    memory = load("memory.json")
    if memory:
        parts += ["## Memory", "", memory_section(memory)]
    accuracy = load("accuracy_vs_cost.json")
    if accuracy:
        parts += ["## Accuracy against cost", "", accuracy_vs_cost.render(accuracy)]
    stability = os.path.join(OUT, "stability.md")
    if os.path.exists(stability):
        parts += ["## Numerical stability", "", open(stability).read()]
    print("\n".join(parts))


if __name__ == "__main__":
    main()
