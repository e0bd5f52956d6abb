#!/usr/bin/env python3
"""Initial (loose) configuration of the 2D shear cell as a LAMMPS data file (atom_style sphere).

The scene of docs/design.md §2, in its units (mean diameter d = 1, mean mass m = 1, P = 1):
  type 1  N free disks, diameters uniform in [1-w, 1+w], on a loose square lattice (phi ~ 0.5)
  type 2  bottom wall: one row of glued disks, centre line y = 0
  type 3  top wall:    one row of glued disks, centre line above the lattice (it is compressed
          down to H ~ 50 d by the pressure-controlled top wall in the deck's `prepare` mode)
The cell is built as engine/dynamics/cell_builder.cpp builds ours (other random numbers):
walls are rough, rows of disks of the free grains' size distribution with random surface gaps
uniform in [0, (1-w)/2] scaled to close the periodic row, so free disks nest between them but
cannot pass (a row of touching equal disks is nearly smooth and the flow slips along it).
The cell width W follows from N, H and an assumed packing fraction phi0 = 0.8:
  W = N * pi <d^2> / 4 / (phi0 * (H - 1)),   <d^2> = 1 + w^2/3 for d uniform in [1-w, 1+w].
Masses are set in the deck (mass = d^2/<d^2>_sample, mean free mass exactly 1); the sample's
<d^2> is written in the title line ("mean_d2=...") for the driver to pass on, and the data
file's density column is a placeholder. Standard library only.
"""
import argparse
import math
import random


def wall_row(rng, width, w):
    """Diameters and x positions of a periodic row of disks with random surface gaps."""
    widest_gap = 0.5 * (1 - w)
    diameters, gaps, length = [], [], 0.0
    while True:
        d, g = rng.uniform(1 - w, 1 + w), rng.uniform(0.0, widest_gap)
        if length + d + g > width and len(diameters) >= 2:
            break
        diameters.append(d)
        gaps.append(g)
        length += d + g
    leftover = max(0.0, width - sum(diameters))
    total_gap = sum(gaps)
    xs, x = [], 0.0
    for k, d in enumerate(diameters):
        xs.append(x)
        gap = gaps[k] * leftover / total_gap if total_gap > 0 else leftover / len(diameters)
        # the row must neither overlap itself nor let the smallest free disk through
        assert 0 <= gap < (1 - w), f"wall gap {gap:.3f} out of [0, {1 - w})"
        x += 0.5 * (d + diameters[(k + 1) % len(diameters)]) + gap
    return diameters, xs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=2000)
    parser.add_argument("--height", type=float, default=50.0, help="target gap H/d")
    parser.add_argument("--polydispersity", type=float, default=0.2)
    parser.add_argument("--phi0", type=float, default=0.8, help="packing fraction used to size W")
    parser.add_argument("--width", type=float, help="cell width W (default: from phi0)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()

    rng = random.Random(args.seed)
    w = args.polydispersity
    mean_d2 = 1 + w * w / 3
    width = args.width or args.grains * math.pi * mean_d2 / 4 / (args.phi0 * (args.height - 1))

    # loose lattice: spacing > the largest diameter, so nothing overlaps at the start
    spacing_target = (1 + w) * 1.05
    columns = max(1, int(width / spacing_target))
    spacing_x = width / columns
    rows = math.ceil(args.grains / columns)
    spacing_y = spacing_target
    y0 = 1.0 + w + 0.5 * spacing_y  # clear of the bottom wall's largest disk
    free = []
    for k in range(args.grains):
        row, col = divmod(k, columns)
        d = rng.uniform(1 - w, 1 + w)
        x = (col + 0.5) * spacing_x + rng.uniform(-0.02, 0.02)
        y = y0 + row * spacing_y + rng.uniform(-0.02, 0.02)
        free.append((d, x, y))
    y_top = y0 + (rows - 1) * spacing_y + 1.0 + w + 0.5 * spacing_y

    bottom = wall_row(rng, width, w)
    top = wall_row(rng, width, w)
    sample_d2 = sum(d * d for d, _, _ in free) / len(free)
    atoms = [(1, d, x, y) for d, x, y in free]
    atoms += [(2, d, x, 0.0) for d, x in zip(*bottom)]
    atoms += [(3, d, x, y_top) for d, x in zip(*top)]

    ylo, yhi = -2.0, y_top + 3.0
    with open(args.out, "w") as out:
        out.write(f"2D shear cell: N={args.grains} H={args.height} w={w} seed={args.seed} "
                  f"W={width:.6f} phi0={args.phi0} mean_d2={sample_d2:.12g}\n\n")
        out.write(f"{len(atoms)} atoms\n3 atom types\n\n")
        out.write(f"0 {width:.12g} xlo xhi\n{ylo:.12g} {yhi:.12g} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        out.write("Atoms # sphere\n\n")
        for k, (kind, d, x, y) in enumerate(atoms, start=1):
            out.write(f"{k} {kind} {d:.12g} 1.0 {x % width:.12g} {y:.12g} 0.0\n")
    print(f"W={width:.6f} rows={rows} columns={columns} y_top={y_top:.3f} "
          f"wall_grains={len(bottom[0])}+{len(top[0])}")


if __name__ == "__main__":
    main()
