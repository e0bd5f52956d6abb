#!/usr/bin/env python3
"""The table of docs/results/definitions.md "The normalisation, measured", from the committed store
gamma_mean_rate.db.gz next to this script (sweeps/examples/gamma_mean_rate.json):

    docs/results/data/validation_e11/gamma_mean_rate.py

Per (S, I): dGamma (each sample's own bulk rate, samples with a rate <= 0 skipped), dGamma_mean_rate
(the record's mean bulk rate, every sample in: the seed's reading), and the core width of our p.d.f.
(sigma_core = median(|Gamma - gamma|/gamma)/0.6745, as analysis/gamma_pdf_fit.cpp tail_weight
takes it); per S, where each crosses 1 in I, interpolated in (ln I, ln value) between the two
bracketing runs. Standard library only (the store is read with sqlite3 directly).
"""
import gzip
import math
import pathlib
import shutil
import sqlite3
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
ARCHIVE = HERE / "gamma_mean_rate.db.gz"


def open_store():
    folder = pathlib.Path(tempfile.mkdtemp(prefix="gamma_mean_rate_"))
    path = folder / "gamma_mean_rate.db"
    with gzip.open(ARCHIVE, "rb") as packed, open(path, "wb") as out:
        shutil.copyfileobj(packed, out)
    return sqlite3.connect(str(path))


def core_width(db, run_id):
    """median(r)/0.6745 from the stored histogram of r = |Gamma - gamma|/gamma (None without one)."""
    bins = db.execute("SELECT edge, density FROM run_gamma_pdf WHERE run_id = ? ORDER BY bin", (run_id,)).fetchall()
    cumulative = 0.0
    for (low, density), (high, _) in zip(bins, bins[1:]):
        if density is None:
            continue
        weight = density * (high - low)
        if weight > 0 and cumulative + weight >= 0.5:
            return (low + (0.5 - cumulative) / density) / 0.6744897501960817
        cumulative += weight
    return None


def crossing(points):
    """I where value = 1, interpolated in (ln I, ln value) between the bracketing runs."""
    found = []
    for (i0, v0), (i1, v1) in zip(points, points[1:]):
        if v0 > 0 and v1 > 0 and (v0 - 1) * (v1 - 1) <= 0 and v0 != v1:
            t = math.log(v0) / (math.log(v0) - math.log(v1))
            found.append(math.exp(math.log(i0) + t * (math.log(i1) - math.log(i0))))
    return found


def value_at(points, target):
    """The value at I = target, interpolated in (ln I, ln value) between the bracketing runs."""
    for (i0, v0), (i1, v1) in zip(points, points[1:]):
        if i0 <= target <= i1 and v0 > 0 and v1 > 0:
            t = (math.log(target) - math.log(i0)) / (math.log(i1) - math.log(i0))
            return math.exp(math.log(v0) + t * (math.log(v1) - math.log(v0)))
    return None


def main():
    db = open_store()
    rows = db.execute(
        """SELECT r.S, r.I, r.run_id, s.dGamma, s.dGamma_mean_rate, s.I FROM runs r
           JOIN run_statistics s ON s.run_id = r.run_id WHERE r.mu_p = 0 ORDER BY r.S, r.I""").fetchall()
    print("| S | I | measured I | `dGamma` (ours) | `dGamma_mean_rate` (seed) | σ_core of ours |")
    print("|---|---|---|---|---|---|")
    by_s = {}
    for s, i, run_id, ours, seeds, measured in rows:
        core = core_width(db, run_id)
        print(f"| {s:g} | {i:g} | {measured:.4g} | {ours:.4g} | {seeds:.4g} | {core:.3g} |")
        by_s.setdefault(s, []).append((i, ours, seeds, core))
    print()
    print("| S | `dGamma` = 1 at I | `dGamma_mean_rate` = 1 at I | σ_core = 1 at I "
          "| `dGamma_mean_rate` at the seed's I = 2·10⁻³ |")
    print("|---|---|---|---|---|")
    for s, points in by_s.items():
        cells = [", ".join(f"{x:.3g}" for x in crossing([(p[0], p[k]) for p in points])) or "none"
                 for k in (1, 2, 3)]
        at_seeds = value_at([(p[0], p[2]) for p in points], 2e-3)
        print(f"| {s:g} | " + " | ".join(cells) + f" | {at_seeds:.3g} |")


if __name__ == "__main__":
    main()
