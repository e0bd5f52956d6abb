"""Prints the engine-8 paper-scene table of docs/results/steady_state.md §8 from paper8.sh's JSONs.

Each row checks the issue's bars: walls within max(3σ, 0.02), |slip| ≤ 0.05 at each wall,
measured I within 5 % of the target.  Usage: python3 paper8.py FOLDER
"""
import glob
import json
import os
import sys


def row(r):
    imb, imb_err = r["wall_imbalance"], r["wall_imbalance_err"]
    walls_ok = abs(imb) <= max(3 * imb_err, 0.02)
    slips_ok = abs(r["slip_top"]) <= 0.05 and abs(r["slip_bottom"]) <= 0.05
    off = r["I"] / r["I_target"] - 1
    mark = lambda ok: "✓" if ok else "✗"
    start = r["measuring_start_strain"]
    limit = f", overlap_limit {r['overlap_limit']:g}" if r["overlap_limit"] != 0.5 else ""
    return (f"| S {r['S']:g}, I {r['I_target']:g}, μp {r['mu_p']:g}{limit} | {start:.2f} | {r['strain']:.1f}, {r['status']} "
            f"| {r['mu']:.4f} ± {r['mu_err']:.4f} | {imb:+.3f} ± {imb_err:.3f} {mark(walls_ok)} "
            f"| {r['slip_top']:.3f} / {r['slip_bottom']:.3f} {mark(slips_ok)} "
            f"| {r['I']:.4g} ({off:+.1%} ± {r['I_err'] / r['I_target']:.1%}) {mark(abs(off) <= 0.05)} "
            f"({r['I_lower']:.4g} / {r['I_upper']:.4g}) | {r['wall_speed_factor']:.3f} | {r['wall_seconds']:.0f} |")


def table(folder, label=lambda line, r: line):
    """Prints the table of FOLDER's JSONs (each row through `label`); returns the (name, run)
    of every finished one."""
    print("| run | measuring from | total strain, status | μ ± err | μ_top − μ_bot | slip top / bottom "
          "| measured I (halves) | V/V₀ | wall s |")
    print("|---|---|---|---|---|---|---|---|---|")
    finished = []
    for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
        try:
            r = json.load(open(path))
        except json.JSONDecodeError:
            print(f"| {os.path.basename(path)} | not finished | | | | | | | |")
            continue
        finished.append((os.path.basename(path)[:-5], r))
        if r["wall_imbalance"] is None:  # ended before measuring
            print(f"| S {r['S']:g}, I {r['I_target']:g}, μp {r['mu_p']:g} | — | {r['strain']:.2f}, {r['status']}: "
                  f"{r['message'][:150]} | | | | | | {r['wall_seconds']:.0f} |")
            continue
        print(label(row(r), r))
    return finished


def main(folder):
    table(folder)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "paper8")
