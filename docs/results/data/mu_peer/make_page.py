#!/usr/bin/env python3
"""docs/results/mu_c_peer.md from the committed JSON (issue 24: is muc(S)'s rise for frictionless
grains the linear spring-dashpot model's, or our engine's?).

    docs/results/data/mu_peer/make_page.py [--check]

Reads mu_peer.json (next to this script; written by bench/mu_of_S_peer.py, which runs LAMMPS and
ours) and writes the page: the verdict first, computed from the table, then the table. With
--check it writes nothing and exits 1 if the committed page differs from what the JSON gives.
Runs no simulation. Standard library only.
"""
import argparse
import json
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[3]
PAGE = ROOT / "docs/results/mu_c_peer.md"
AGREEMENT_SIGMAS = 2.0  # the codes agree at a point when |delta mu| <= 2 sigma combined
# the codes, in the page's order: LAMMPS with ours' contact law first
SHORT = {"lammps_clipped": "LAMMPS ours-law", "lammps_per_pair": "LAMMPS per-pair e", "lammps": "LAMMPS mean-pair",
         "ours": "ours"}


def difference(a, b):
    """(a - b, its combined error, |a - b| in sigmas) of two {mu, mu_err}."""
    delta = a["mu"] - b["mu"]
    sigma = math.hypot(a["mu_err"], b["mu_err"])
    return delta, sigma, abs(delta) / sigma


def signed(value, digits=4):
    # no "-0.0000": what rounds to zero is printed as +0
    return f"{0.0 if abs(value) < 0.5 * 10 ** -digits else value:+.{digits}f}"


def rises(by_point, code, I, S_values):
    """mu(S_max) - mu(S_min) at I for one code, or None."""
    low, high = by_point.get((code, min(S_values), I)), by_point.get((code, max(S_values), I))
    return difference(high, low) if low and high else None


def verdict(by_point, codes, lammps_code):
    """The page's top: does LAMMPS's mu rise with S like ours? Computed from the points."""
    lines = []
    significant, same = [], []
    for I in sorted({I for (_, _, I) in by_point}, reverse=True):
        # the S range both the reference LAMMPS set-up and ours cover; the other set-ups where they do
        S_values = sorted({S for (c, S, i) in by_point if i == I and c == "ours" and (lammps_code, S, I) in by_point})
        if len(S_values) < 2:
            continue
        parts = []
        for code, _ in codes:
            if rises(by_point, code, I, S_values):
                delta, sigma, z = rises(by_point, code, I, S_values)
                parts.append(f"{SHORT[code]} {signed(delta)} ± {sigma:.4f} ({z:.1f}σ)")
        lammps_rise = rises(by_point, lammps_code, I, S_values)
        ours_rise = rises(by_point, "ours", I, S_values)
        apart = abs(lammps_rise[0] - ours_rise[0]) / math.hypot(lammps_rise[1], ours_rise[1])
        significant.append(lammps_rise[2] > AGREEMENT_SIGMAS)
        same.append(apart <= AGREEMENT_SIGMAS)
        lines.append(f"- I {I:g}, S {min(S_values):g} → {max(S_values):g}: μ rises by " + ", ".join(parts)
                     + f"; {SHORT[lammps_code]} and ours rise by amounts {apart:.1f}σ apart.")
    if not significant:
        return [f"No verdict yet: no I has two S values measured by {SHORT[lammps_code]} and ours."]
    if all(significant) and all(same):
        head = (f"**Yes: LAMMPS's μ rises with S as ours does.** At each I below, {SHORT[lammps_code]}'s μ "
                f"rises from the softest to the stiffest S by more than {AGREEMENT_SIGMAS:g}σ, and by the same "
                f"amount as ours within {AGREEMENT_SIGMAS:g}σ. So μc(S)'s rise for frictionless grains is a "
                "property of the linear spring-dashpot model on this scene, not of our engine.")
    elif all(significant):
        head = (f"**LAMMPS's μ rises with S too, but not by the same amount as ours** at every I: the rise is the "
                "model's, its size differs between the codes (below).")
    else:
        head = (f"**No: {SHORT[lammps_code]}'s μ does not rise with S by more than {AGREEMENT_SIGMAS:g}σ at every I**, "
                "where ours does: the rise may be our engine's.")
    return [head, ""] + lines


def agreement_lines(by_point, codes):
    lines = []
    for code, _ in codes:
        if code == "ours":
            continue
        pairs = [difference(by_point[("ours", S, I)], p) for (c, S, I), p in by_point.items()
                 if c == code and ("ours", S, I) in by_point]
        agree = sum(z <= AGREEMENT_SIGMAS for _, _, z in pairs)
        # the offset pooled over the points: their inverse-variance weighted mean
        weights = [1.0 / (s * s) for _, s, _ in pairs]
        pooled = sum(w * d for w, (d, _, _) in zip(weights, pairs)) / sum(weights)
        pooled_err = 1.0 / math.sqrt(sum(weights))
        lines.append(f"- ours against {SHORT[code]}: the codes agree at {agree} of {len(pairs)} points; ours − LAMMPS "
                     f"from {signed(min(d for d, _, _ in pairs))} to {signed(max(d for d, _, _ in pairs))}, pooled "
                     f"over the points {signed(pooled)} ± {pooled_err:.4f} ({abs(pooled) / pooled_err:.1f}σ).")
    return lines


def saturation_lines(by_point, codes):
    """mu between S 1000 and the stiffest S above it, at each I where every code has both."""
    lines = []
    for I in sorted({I for (_, _, I) in by_point}, reverse=True):
        stiff = sorted(S for (c, S, i) in by_point if c == "ours" and i == I and S > 1000)
        having = [k for k, _ in codes if stiff and (k, 1000.0, I) in by_point and (k, stiff[-1], I) in by_point]
        if len(having) < 2:
            continue
        parts = [f"{SHORT[k]} {signed(d)} ± {s:.4f} ({z:.1f}σ)"
                 for k in having for d, s, z in [difference(by_point[(k, stiff[-1], I)], by_point[(k, 1000.0, I)])]]
        lines.append(f"- Above S 10³ (the seed's saturation), I {I:g}, S 1000 → {stiff[-1]:g}: μ changes by "
                     + ", ".join(parts) + ".")
    return lines


def rate_mismatch_lines(by_point, lammps_code):
    """How much of ours − LAMMPS the two codes' different measured I can explain: ours' slope
    dmu/dln I between the two I at that S, times ln(I_ours / I_lammps)."""
    effects, ratios, gaps = [], [], []
    for (code, S, I), lammps in by_point.items():
        ours = by_point.get(("ours", S, I))
        if code != lammps_code or not ours:
            continue
        ratios.append(ours["I_measured"] / lammps["I_measured"])
        gaps.append(ours["H"] / lammps["H"])
        others = [p for (c, s, i), p in by_point.items() if c == "ours" and s == S and i != I]
        if others:
            other = others[0]
            slope = (ours["mu"] - other["mu"]) / math.log(ours["I_measured"] / other["I_measured"])
            effects.append(slope * math.log(ratios[-1]))
    if not ratios:
        return []
    line = (f"- The measured I: ours / {SHORT[lammps_code]} is {min(ratios):.3f}–{max(ratios):.3f} (ours sets V from "
            "⟨H⟩ in the transient, LAMMPS from the prepared H₀)")
    if effects:
        line += (f"; times ours' slope dμ/d ln I at that S, this accounts for {signed(min(effects))} to "
                 f"{signed(max(effects))} of ours − LAMMPS")
    return [line + ".", f"- The gap: ours' H / {SHORT[lammps_code]}'s is {min(gaps):.3f}–{max(gaps):.3f} at the same N "
            "(the two cells' widths and wall rows are drawn by different builders; N 2000, H 50 gives ours the same μ "
            "as N 500, H 25, docs/results/validation.md)."]


def page(report):
    points = report["points"]
    by_point = {(p["code"], p["S"], p["I"]): p for p in points}
    codes = [(c, SHORT[c]) for c in SHORT if any(p["code"] == c for p in points)]
    lammps_code = next(c for c, _ in codes if c != "ours")
    scene = report["scene"]
    dates = sorted(p["date"] for p in points)
    lines = ["# μ at fixed I against S for frictionless grains: LAMMPS against ours (issue 24)", ""]
    lines += verdict(by_point, codes, lammps_code)
    lines += saturation_lines(by_point, codes)
    lines += agreement_lines(by_point, codes)
    lines += rate_mismatch_lines(by_point, lammps_code)
    lines += [
        "",
        "The seed: μc \"gently increases at small S, and saturates above S ≃ 10³\". Our validation campaign "
        "(docs/results/validation.md) finds μc(S) at μp 0 rising from S 20 to 10⁴, and μ at fixed I with it. Here the "
        "same scene is sheared by LAMMPS (Debian's `lmp`, " + report["lammps"] + ", deck "
        "`bench/lammps/shear_cell.in`) and by `granular simulate`, the same strain each, and μ is read from "
        "each code's wall forces by the same estimator.",
        "",
        f"Scene: N {scene['grains']}, H {scene['height']:g}, polydispersity {scene['polydispersity']:g}, "
        f"e {scene['restitution']:g}, kt/kn {scene['kt_over_kn']:g}, μp {scene['mu_p']:g}, dt = t_c/50, "
        f"one realization (seed {scene['seed']}; the two codes draw their packings with different generators). "
        f"Each run shears {scene['transient_strain'] + scene['measured_strain']:g} strain at the target I and "
        f"measures μ = τ/P from the two walls' shear forces over the last {scene['measured_strain']:g}, one "
        f"sample per {scene['sample_strain']:g} strain; μ ± its blocking error (Flyvbjerg–Petersen with "
        "Jonsson's level, `bench/blocking.py`, the same code for both series).",
        "",
        f"**Rule**: the codes agree at a point when |Δμ| ≤ {AGREEMENT_SIGMAS:g}σ, σ the two blocking errors "
        "combined in quadrature.",
        "",
        "The LAMMPS set-ups (the deck's `-var damping`): *ours-law* (`per_pair_clipped`) is our contact law "
        "exactly: pair granular, normal model hooke, `damping tsuji limit_damping` with its coefficient solved "
        "so that F_d = 2ζ√(m_eff k_n) v_n with ours' ζ, and the force clipped at zero at the end of a contact; "
        "e = 0.500 for every pair (checked on colliding disks of d 0.8+0.8, 1+1, 1.2+0.8). *per-pair e* "
        "(`per_pair`) is the same unclipped, with the unclipped oscillator's ζ (e 0.500 too; the dashpot's "
        "pull at the end of a contact kept). *mean-pair* (`mean_pair`, the deck's default, as in "
        "`bench/time_to_accuracy.py`) is gran/hooke, unclipped, one γ_n per unit mass set for the mean pair "
        "(e 0.50 there, 0.58 for two disks of d 0.8, ≈ 0.38 for a grain on a wall). All three: fix nve (no "
        "tangential force at μp 0, so no rotation), dt from the unclipped ζ (ours' 1 % longer), the top wall "
        "one rigid body of its grains' mass under P, not braked, V = I H₀ from the prepared gap. Ours: the "
        "top wall's mass ratio 1, braked over the first 2 strain (discarded), V = I ⟨H⟩ over that transient.",
        "",
    ]
    header = ["I", "S"] + [f"μ {SHORT[c]}" for c, _ in codes]
    others = [c for c, _ in codes if c != "ours"]
    header += [f"ours − {SHORT[c]} (σ)" for c in others] + [f"agree with {SHORT[c]}" for c in others]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for I, S in sorted({(p["I"], p["S"]) for p in points}, key=lambda k: (-k[0], k[1])):
        row = [f"{I:g}", f"{S:g}"]
        for code, _ in codes:
            p = by_point.get((code, S, I))
            row.append(f"{p['mu']:.4f} ± {p['mu_err']:.4f}" if p else "—")
        verdicts = []
        for code in others:
            if (code, S, I) in by_point and ("ours", S, I) in by_point:
                delta, sigma, z = difference(by_point[("ours", S, I)], by_point[(code, S, I)])
                row.append(f"{signed(delta)} ± {sigma:.4f} ({z:.1f}σ)")
                verdicts.append("yes" if z <= AGREEMENT_SIGMAS else "**no**")
            else:
                row.append("—")
                verdicts.append("—")
        lines.append("| " + " | ".join(row + verdicts) + " |")
    lines += ["", "Each run:", "",
              "| code | S | I target | I measured | H | strain | samples | independent samples | CPU s | load |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for p in sorted(points, key=lambda p: (-p["I"], p["S"], p["code"])):
        lines.append(f"| {SHORT[p['code']]} | {p['S']:g} | {p['I']:g} | {p['I_measured']:.5f} | {p['H']:.3f} | "
                     f"{p['strain']:.2f} | {p['samples']} | {p['independent_samples']:.0f} | {p['cpu_seconds']:.0f} | "
                     f"{p['load']:.1f} |")
    commands = sorted({p["command"] for p in points})
    lines += ["", f"Measured on {report['machine']}, {dates[0]} – {dates[-1]}, one core per run under `nice -n 10` "
              "beside other work (the load column; it changes the time, not μ).", "",
              "Regenerate the JSON (runs LAMMPS and ours; `$LAMMPS` names the binary, default `lmp`): "
              + ", then ".join(f"`{c}`" for c in commands) + ". Regenerate this page from the committed JSON: "
              "`docs/results/data/mu_peer/make_page.py` (CI runs it with `--check`).", ""]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="exit 1 if the committed page differs")
    args = parser.parse_args()
    text = page(json.loads((HERE / "mu_peer.json").read_text()))
    if args.check:
        if not PAGE.exists() or PAGE.read_text() != text:
            print(f"{PAGE} differs from what mu_peer.json gives: run {sys.argv[0]}", file=sys.stderr)
            sys.exit(1)
        return
    PAGE.write_text(text)
    print(f"wrote {PAGE}")


if __name__ == "__main__":
    main()
