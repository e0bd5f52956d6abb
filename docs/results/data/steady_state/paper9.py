"""Prints the engine-9 paper-scene table of docs/results/steady_state.md §9 from paper9.sh's JSONs,
then, for each I ≤ 0.01 run, the measured I and V per 5-strain block, and draws their I(strain)
and V(strain) (1-strain means) as docs/results/img/rate_hold.svg. The stored JSONs keep every
10th sample of the I ≤ 0.01 runs' series (paper9.sh writes them whole; `strip` thins them).

The table's bars are the issue's: walls within max(3σ, 0.02), |slip| ≤ 0.05 at each wall,
measured I within 5 % of the target.  Usage: python3 paper9.py FOLDER [SVG]
"""
import glob
import json
import os
import sys

from paper8 import row, table

BLOCK = 5.0  # strain per block of the per-block table


def labelled(line, r):
    """The row with its seed in the first cell when it is not the default 1."""
    if r["seed"] == 1:
        return line
    first, rest = line[2:].split(" | ", 1)
    return f"| {first}, seed {r['seed']} | {rest}"


def blocks(r):
    """(strain at the block's start, mean I / I_target, mean V / V0) per BLOCK of strain."""
    s = r["series"]
    v0 = r["I_target"] * r["height_target"]
    out = {}
    for strain, rate, speed in zip(s["strain"], s["I"], s["V"]):
        out.setdefault(int(strain // BLOCK), []).append((rate, speed))
    return [(k * BLOCK, sum(a for a, _ in v) / len(v) / r["I_target"], sum(b for _, b in v) / len(v) / v0)
            for k, v in sorted(out.items())]


def svg(runs, path):
    """I/I_target (solid) and V/V0 (dashed) against strain, 1-strain means, one colour per run."""
    width, height, left, bottom = 640, 320, 50, 30
    x_max, y_lo, y_hi = 50.0, 0.6, 1.5
    sx = lambda x: left + (width - left - 10) * x / x_max
    sy = lambda y: height - bottom - (height - bottom - 10) * (y - y_lo) / (y_hi - y_lo)
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="11">',
             f'<rect width="{width}" height="{height}" fill="white"/>']
    for y in (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4):
        parts.append(f'<line x1="{left}" x2="{width - 10}" y1="{sy(y):.1f}" y2="{sy(y):.1f}" stroke="#ddd"/>')
        parts.append(f'<text x="{left - 5}" y="{sy(y) + 4:.1f}" text-anchor="end">{y:.1f}</text>')
    for x in range(0, 51, 10):
        parts.append(f'<text x="{sx(x):.1f}" y="{height - bottom + 15}" text-anchor="middle">{x}</text>')
    parts.append(f'<text x="{(width + left) / 2}" y="{height - 3}" text-anchor="middle">strain</text>')
    for n, (name, r) in enumerate(runs):
        s, colour = r["series"], colours[n % len(colours)]
        v0 = r["I_target"] * r["height_target"]
        for key, scale, dash in (("I", r["I_target"], ""), ("V", v0, ' stroke-dasharray="4 3"')):
            bins = {}  # 1-strain means
            for strain, value in zip(s["strain"], s[key]):
                bins.setdefault(int(strain), []).append(value / scale)
            points = [f"{sx(b + 0.5):.1f},{sy(min(max(sum(v) / len(v), y_lo), y_hi)):.1f}" for b, v in sorted(bins.items())]
            parts.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.2"{dash} points="{" ".join(points)}"/>')
        start = r["measuring_start_strain"]
        if start is not None:
            parts.append(f'<line x1="{sx(start):.1f}" x2="{sx(start):.1f}" y1="10" y2="{height - bottom}" stroke="{colour}" stroke-dasharray="1 3"/>')
        parts.append(f'<text x="{left + 10}" y="{height - bottom - 8 - 14 * n}" fill="{colour}">{name}: I/I_target (solid), V/V0 (dashed); dotted: measuring starts</text>')
    parts.append("</svg>")
    open(path, "w").write("\n".join(parts) + "\n")


def main(folder, svg_path):
    finished = table(folder, labelled)
    for name, r in finished:
        if "series" not in r or r["I_target"] > 0.01:
            continue
        print(f"\n{name}: per {BLOCK:g} strain, I/I_target and V/V0")
        print(" ".join(f"[{x:g}) {i:.3f}/{v:.3f}" for x, i, v in blocks(r)))
    low = [(n, r) for n, r in finished if "series" in r and r["I_target"] <= 0.01]
    if low and svg_path:
        svg(low, svg_path)
        print(f"\nwrote {svg_path}")


def strip(folder):
    """Keeps every 10th sample of the I <= 0.01 runs' series and drops the others' series."""
    for path in glob.glob(os.path.join(folder, "*.json")):
        r = json.load(open(path))
        if "series" in r:
            if r["I_target"] <= 0.01:
                r["series"] = {k: v[::10] for k, v in r["series"].items()}
            else:
                del r["series"]
        json.dump(r, open(path, "w"), indent=1)


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "strip":
        sys.exit(strip(sys.argv[2]))
    main(sys.argv[1] if len(sys.argv) > 1 else "paper9", sys.argv[2] if len(sys.argv) > 2 else "")
