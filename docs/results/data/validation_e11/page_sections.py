"""The sections of docs/results/validation.md around the law table: the campaign, the seed's
readings side by side, the counting rules, the stiff corner, the N 2000 cell, the runs left out,
and the README's summary. Every number from the committed stores (stores.py)."""
import math
import posixpath

from laws import MU_PS, fitted, mu_p_name
from stores import N500, STORES, READINGS, by_mu_p, finite, line
from values import g, pm, weighted_mean, within

REGENERATE = """    granular run sweeps/examples/validation_e11.json --db val.db --jobs 2     # and likewise each
    granular run sweeps/examples/stiff_corner.json --db corner.db --jobs 2      # sweep of the list
    ...                                                                         # above, one store each
    granular archive --db val.db --out validation_e11.db --no-series && gzip -9 -n validation_e11.db
    ...                                                  # each store, into docs/results/data/validation_e11/
    python3 docs/results/data/validation_e11/make_page.py      # --check: what CI runs"""


def steps(runs):
    return sum(r["steps"] * r["grains"] for r in runs)


def header(laws):
    stores = laws.stores
    lines = ["**Stores** (committed, gzipped `granular archive --no-series` copies: every run's statistics, "
             "histograms and provenance, no series or end states; `granular serve --db` serves them):", ""]
    for name, (archive, campaign, what) in STORES.items():
        if not stores.has(name):
            lines.append(f"- `{archive}`: not committed yet ({what})")
            continue
        runs = stores.runs(name)
        statuses = {}
        for r in runs:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        engines = sorted({r.get("engine_version") for r in runs if r.get("engine_version") is not None})
        link = posixpath.normpath(f"data/validation_e11/{archive}")
        lines.append(f"- [`{link.removeprefix('data/validation_e11/').removeprefix('data/')}`]({link}), "
                     f"{stores.archive_size(name) / 1024:.0f} KiB, campaign `{campaign}`: {what}. {len(runs)} runs with "
                     f"a result (" + ", ".join(f"{n} {s}" for s, n in sorted(statuses.items())) +
                     f"), {g(steps(runs), 3)} particle-steps")
    lines += ["", "The fits are the service's own (`granular analyse` prints the bodies of `/fits` and "
              "`/crossovers`): the validation campaign joined with the stiff corner unless a row says otherwise; "
              "the N 2000 cell is analysed on its own. N 500, H 25, automatic transient, `min_strain` 2, "
              "`max_strain` 20, `rel_tol` 0.02, Γ̇ histograms and every seed reading on. Regenerate:", "",
              REGENERATE]
    return "\n".join(lines)


def readings_section(laws):
    out = ["## The seed's readings side by side, on the same runs", "",
           "Each reading replaces one statistic before the service's fits run (`granular analyse --reading`, "
           "analysis/readings.hpp); docs/results/definitions.md quotes the seed for each. Which one the product "
           "uses by default, and why: README, \"Decisions where the design is silent\".", ""]
    # ζ: only μp > 0 can move (at μp 0 the two readings are the same number).
    zeta = laws.reading("dZ_bulk=dZ_bulk_zeta_fraction")
    out += ["### ζ: sliding contacts per grain (ours) against the fraction of sliding contacts (μp 0.4)", "",
            "| S | γ, ours | γ, fraction | δZ₀, ours | δZ₀, fraction |", "|---|---|---|---|---|"]
    ours_rows = {r["S"]: r for r in by_mu_p(laws.A, "fits", 0.4)["dZ_I"]["per_S"] if not r.get("insufficient_data")}
    zeta_rows = {r["S"]: r for r in by_mu_p(zeta, "fits", 0.4)["dZ_I"]["per_S"] if not r.get("insufficient_data")}
    for S in sorted(set(ours_rows) | set(zeta_rows)):
        a, b = ours_rows.get(S, {}), zeta_rows.get(S, {})
        out.append(f"| {S:g} | {pm(a.get('gamma'), a.get('gamma_err'))} | {pm(b.get('gamma'), b.get('gamma_err'))} | "
                   f"{pm(a.get('dZ0'), a.get('dZ0_err'))} | {pm(b.get('dZ0'), b.get('dZ0_err'))} |")
    for label, analysis in (("ours", laws.A), ("fraction", zeta)):
        fit = by_mu_p(analysis, "fits", 0.4)["dZ_I"]["dZ0_vs_S"]
        iso = line(analysis, 0.4, "isostatic")["fit"]
        out.append(f"\n{label}: −δZ₀ ∝ S^({pm(fit['exponent'], fit['exponent_err'])}), isostatic β = "
                   f"{pm(iso.get('beta'), iso.get('beta_err'))}.")
    # φ: three readings and two ranges.
    out += ["", "### φ: the bulk slab with overlaps counted twice (ours), the whole cell, overlaps once", "",
            "Exponent b of φc − φ = c·I^b per S (φc free per S), and their weighted mean:", "",
            "| μp | reading | I range | " + " | ".join(f"S {s:g}" for s in (20, 50, 100, 200, 500, 1000, 10000)) + " | mean |",
            "|---|---|---|" + "---|" * 8]
    for mu_p in MU_PS:
        for reading in (None, "phi=phi_cell", "phi=phi_overlap_corrected"):
            for I_range, label in ((None, "all"), ((1e-5, 0.03), "≤ 0.03"), ((0.01, 1.0), "≥ 0.01")):
                per_S, mean = laws.phi_exponents(mu_p, laws.stores.analysis(reading=reading, I_range=I_range))
                cells = {s: pm(v, e, 2) for s, v, e in per_S}
                out.append(f"| {mu_p:g} | {'`' + reading.split('=')[1] + '`' if reading else '`phi` (ours)'} | {label} | "
                           + " | ".join(cells.get(float(s), "—") for s in (20, 50, 100, 200, 500, 1000, 10000))
                           + f" | {pm(mean[0], mean[1], 2) if mean else '—'} |")
    # δE_p: its S-slope at each I, three readings.
    out += ["", "### δE_p: in time of the cell's mean (ours), over the grains, over 1-strain blocks", "",
            "d ln δE_p / d ln S over the S of each target I (the seed: S⁻¹ at small I):", "",
            "| μp | I | `dEp` (ours) | `dEp_grains` | `dEp_blocks` | E_p itself |", "|---|---|---|---|---|---|"]
    for mu_p in MU_PS:
        for I in laws.targets(mu_p):
            cells = [laws.slope_over_S(mu_p, key, I, error_key) for key, error_key in
                     (("dEp", "dEp_err"), ("dEp_grains", "dEp_grains_err"), ("dEp_blocks", None), ("Ep", "Ep_err"))]
            if any(cells):
                out.append(f"| {mu_p:g} | {g(I)} | " + " | ".join(pm(c[0], c[1], 2) if c else "—" for c in cells) + " |")
    for name in ("dEp=dEp_grains", "dEp=dEp_blocks"):
        analysis = laws.reading(name)
        out.append(f"\nWith `{name.split('=')[1]}`: " + "; ".join(
            f"{mu_p_name(m)} δE_k = δE_p β = {pm(line(analysis, m, 'dEk_eq_dEp')['fit'].get('beta'), line(analysis, m, 'dEk_eq_dEp')['fit'].get('beta_err'))}, "
            f"δE_p = δE_g at " + (", ".join(f"(S {g(p['S'], 2)}, I {g(p['I'], 2)})" for p in line(analysis, m, 'dEp_eq_dEg')['points'][:4]) or "none")
            for m in MU_PS) + ".")
    # κ: where δΓ̇/γ̇ = 1.
    out += ["", "### Γ̇ with κ = d (ours, the seed's), 1.5 d and 2 d", "",
            "I where δΓ̇/γ̇ crosses 1, per S (interpolated in ln I, ln δΓ̇ between the two runs that bracket it):", "",
            "| μp | κ | " + " | ".join(f"S {s:g}" for s in (20, 50, 100, 200, 500, 1000, 10000)) + " |", "|---|---|" + "---|" * 7]
    for mu_p in MU_PS:
        for label, key in (("d", "dGamma"), ("1.5 d", "dGamma_kappa1p5"), ("2 d", "dGamma_kappa2")):
            found = dict(laws.tails_end(mu_p, key))
            out.append(f"| {mu_p:g} | {label} | " + " | ".join(g(found.get(float(s)), 2) for s in (20, 50, 100, 200, 500, 1000, 10000)) + " |")
    return "\n".join(out)


def counting_table(laws):
    out = ["δZ₀ per S from δZ = δZ₀ + c·I^γ (`/fits` `dZ_I.by_count`), and p of −δZ₀ = K·S^p (the seed: −1/2), "
           "on the validation campaign joined with the stiff corner:", "",
           "| count | μp | " + " | ".join(f"S {s:g}" for s in (20, 50, 100, 200, 500, 1000)) + " | p |",
           "|---|---|" + "---|" * 7]
    for mu_p in MU_PS:
        for count, group in by_mu_p(laws.A, "fits", mu_p)["dZ_I"]["by_count"].items():
            cells = {r["S"]: pm(r.get("dZ0"), r.get("dZ0_err"), 3) for r in group["per_S"] if not r.get("insufficient_data")}
            fit = group["dZ0_vs_S"]
            out.append(f"| `{count}` | {mu_p:g} | " + " | ".join(cells.get(float(s), "—") for s in (20, 50, 100, 200, 500, 1000))
                       + f" | {pm(fit.get('exponent'), fit.get('exponent_err'))} (χ²/dof {g(fit.get('chi2_dof'), 2)}) |")
    # Which counts meet −δZ₀ ∝ S^(−1/2) within 2σ for both μp, and how well each fits.
    meets, chi2 = [], {}
    counts = list(by_mu_p(laws.A, "fits", 0.0)["dZ_I"]["by_count"])
    for count in counts:
        fits = [by_mu_p(laws.A, "fits", m)["dZ_I"]["by_count"][count]["dZ0_vs_S"] for m in MU_PS]
        if all(within(f.get("exponent"), f.get("exponent_err"), -0.5) for f in fits):
            meets.append(count)
        chi2[count] = max(f.get("chi2_dof") or math.inf for f in fits)
    chosen = by_mu_p(laws.A, "fits", 0.0)["dZ_I"]["count"]
    out += ["", f"Counts whose p is within 2σ of −1/2 for both μp: {', '.join(f'`{c}`' for c in meets) or 'none'}. "
            f"The fits use `{chosen}`" + (
                f", the one among them whose δZ₀(S) fits best (largest χ²/dof over the two μp: "
                + ", ".join(f"`{c}` {g(chi2[c], 2)}" for c in meets) + ")." if chosen in meets and
                chi2[chosen] == min(chi2[c] for c in meets) else
                " (chosen on the engine-9 campaign; on these stores it is not the best of them: see the table).")]
    return "\n".join(out)


def corner_section(laws):
    runs = laws.stores.runs("corner")
    out = ["## The stiff corner (`sweeps/examples/stiff_corner.json`)", "",
           "| S | μp | I target | I measured | status | μ | `dZ_bulk` | measured from strain |", "|---|---|---|---|---|---|---|---|"]
    for r in sorted(runs, key=lambda r: (r["mu_p"], r["S"], r["I_target"])):
        out.append(f"| {r['S']:g} | {r['mu_p']:g} | {g(r['I_target'])} | {g(r['I'])} | {r['status']} | {pm(r['mu'], r['mu_err'])} | "
                   f"{pm(r['dZ_bulk'], r['dZ_bulk_err'])} | {g(r['measuring_start_strain'], 3)} |")
    out += ["", "What the corner changed (the validation campaign alone → joined with the corner):", "",
            "| | μp | without | with |", "|---|---|---|---|"]
    for mu_p in MU_PS:
        a, b = by_mu_p(laws.validation_only, "fits", mu_p), by_mu_p(laws.A, "fits", mu_p)
        for S in (500.0, 1000.0):
            ra = next((r for r in a["dZ_I"]["per_S"] if r["S"] == S and not r.get("insufficient_data")), {})
            rb = next((r for r in b["dZ_I"]["per_S"] if r["S"] == S and not r.get("insufficient_data")), {})
            out.append(f"| δZ₀, S {S:g} | {mu_p:g} | {pm(ra.get('dZ0'), ra.get('dZ0_err'))} | {pm(rb.get('dZ0'), rb.get('dZ0_err'))} |")
            out.append(f"| γ, S {S:g} | {mu_p:g} | {pm(ra.get('gamma'), ra.get('gamma_err'))} | {pm(rb.get('gamma'), rb.get('gamma_err'))} |")
            ca = next((r for r in a["mu_I"]["collapse"]["mu_c_by_S"] if r["S"] == S), {})
            cb = next((r for r in b["mu_I"]["collapse"]["mu_c_by_S"] if r["S"] == S), {})
            out.append(f"| μc, S {S:g} | {mu_p:g} | {pm(ca.get('mu_c'), ca.get('mu_c_err'))} | {pm(cb.get('mu_c'), cb.get('mu_c_err'))} |")
        fa, fb = a["dZ_I"]["dZ0_vs_S"], b["dZ_I"]["dZ0_vs_S"]
        out.append(f"| p of −δZ₀ ∝ S^p | {mu_p:g} | {pm(fa.get('exponent'), fa.get('exponent_err'))} | {pm(fb.get('exponent'), fb.get('exponent_err'))} |")
        ia, ib = line(laws.validation_only, mu_p, "isostatic")["fit"], line(laws.A, mu_p, "isostatic")["fit"]
        out.append(f"| isostatic β | {mu_p:g} | {pm(ia.get('beta'), ia.get('beta_err'))} | {pm(ib.get('beta'), ib.get('beta_err'))} |")
    negative = {m: laws.measured_negative(m) for m in MU_PS}
    out += ["", "δZ₀ < 0 is measured directly (a run with `dZ_bulk` below zero by more than 2σ) at S " +
            "; ".join(f"{', '.join(f'{s:g}' for s in v)} ({mu_p_name(m)})" for m, v in negative.items()) +
            ". At S 1000 every run is above zero, the lowest I included: the plateau there is below I 10⁻⁴."]
    return "\n".join(out)


def plateau_section(laws):
    """The dZ_plateau runs and what they changed in δZ's fits (the N 500 stores without them →
    with them)."""
    out = ["## The plateau runs (`sweeps/examples/dZ_plateau.json`)", ""]
    if not laws.stores.has("plateau"):
        return "\n".join(out + ["The store is not committed yet."])
    runs = laws.stores.runs("plateau")
    out += ["| S | μp | I target | I measured | status | strain | `dZ_bulk` | `dZ` | μ |", "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(runs, key=lambda r: (r["mu_p"], r["S"], r["I_target"])):
        out.append(f"| {r['S']:g} | {r['mu_p']:g} | {g(r['I_target'])} | {g(r['I'])} | {r['status']} | {g(r['strain'], 3)} | "
                   f"{pm(r['dZ_bulk'], r['dZ_bulk_err'])} | {pm(r['dZ'], r['dZ_err'])} | {pm(r['mu'], r['mu_err'])} |")
    without = laws.stores.analysis(tuple(n for n in N500 if n != "plateau"), gamma=False)
    out += ["", "What they changed in δZ = δZ₀ + c·I^γ (`dZ_bulk`; without them → with them):", "",
            "| μp | S | γ | δZ₀ | χ²/dof |", "|---|---|---|---|---|"]
    for mu_p in MU_PS:
        before = {r["S"]: r for r in by_mu_p(without, "fits", mu_p)["dZ_I"]["per_S"] if not r.get("insufficient_data")}
        after = {r["S"]: r for r in by_mu_p(laws.A, "fits", mu_p)["dZ_I"]["per_S"] if not r.get("insufficient_data")}
        for S in sorted({r["S"] for r in runs if r["mu_p"] == mu_p}):
            a, b = before.get(S, {}), after.get(S, {})
            out.append(f"| {mu_p:g} | {S:g} | {pm(a.get('gamma'), a.get('gamma_err'))} → {pm(b.get('gamma'), b.get('gamma_err'))} | "
                       f"{pm(a.get('dZ0'), a.get('dZ0_err'))} → {pm(b.get('dZ0'), b.get('dZ0_err'))} | "
                       f"{g(a.get('chi2_dof'), 2)} → {g(b.get('chi2_dof'), 2)} |")
    return "\n".join(out)


def size_section(laws):
    out = ["## System size: the S 20 and S 100 lines at N 2000, H 50 (the seed's N)", ""]
    if not laws.size_runs:
        return "\n".join(out + ["The N 2000 store is not committed yet."])
    out += ["| S | I | μ, N 500 / 2000 | φ, N 500 / 2000 | `dZ_bulk`, N 500 / 2000 | `dEp` ×10³ | `dEp_grains` ×10³ | δH / d |",
            "|---|---|---|---|---|---|---|---|"]
    for r in sorted(laws.size_runs, key=lambda r: (r["S"], r["I_target"])):
        twin = next((x for x in laws.runs_of(0.0) if x["S"] == r["S"] and x["I_target"] == r["I_target"]), None)
        if not twin:
            continue

        def both(key, digits=3, scale=1.0):
            return f"{g(twin[key] * scale, digits)} / {g(r[key] * scale, digits)}" if finite(twin.get(key)) and finite(r.get(key)) else "—"

        out.append(f"| {r['S']:g} | {g(r['I_target'])} | {pm(twin['mu'], twin['mu_err'])} / {pm(r['mu'], r['mu_err'])} | "
                   f"{both('phi', 4)} | {both('dZ_bulk')} | {both('dEp', 3, 1e3)} | {both('dEp_grains', 3, 1e3)} | {both('dH', 2)} |")
    small = {s: (v, e) for s, v, e in fitted(by_mu_p(laws.A, "fits", 0.0)["mu_I"]["per_S"], "alpha")}
    large = fitted(by_mu_p(laws.size, "fits", 0.0)["mu_I"]["per_S"], "alpha")
    phi_large = fitted(by_mu_p(laws.size, "fits", 0.0)["phi_I"]["per_S"], "beta")
    phi_small = {s: (v, e) for s, v, e in fitted(by_mu_p(laws.A, "fits", 0.0)["phi_I"]["per_S"], "beta")}
    out += ["", "α per S: " + "; ".join(f"S {s:g}: {pm(*small.get(s, (math.nan, math.nan)))} (N 500), {pm(v, e)} (N 2000)" for s, v, e in large) + ".",
            "φc − φ exponent per S: " + "; ".join(f"S {s:g}: {pm(*phi_small.get(s, (math.nan, math.nan)))} (N 500), {pm(v, e)} (N 2000)" for s, v, e in phi_large) + "."]
    return "\n".join(out)


def exclusions(laws):
    out = ["## Runs left out of every fit", "",
           "The simple-shear rule of README \"What reaches a fit\" (`excluded` of `/fits`):", ""]
    for r in sorted(laws.A["fits"]["excluded"], key=lambda r: (r["mu_p"], r["S"], r["I_target"])):
        out.append(f"- S {r['S']:g}, I {g(r['I_target'])}, {mu_p_name(r['mu_p'])}: `{r['rule']}` ({r['status']})")
    return "\n".join(out)


def readme_summary(laws, rows):
    by = {v: [r for r in rows if r.verdict == v] for v in ("agrees", "differs", "open")}
    out = [f"- **The paper's laws** (docs/results/validation.md, generated with its tables from the committed stores "
           f"by `docs/results/data/validation_e11/make_page.py`; CI fails if the page is not what the stores give). "
           f"{len(rows)} rows, one per law of the seed, each judged by one rule (within 2σ, or the seed's sentence "
           f"tested as written):",
           f"  - agree ({len(by['agrees'])}): " + "; ".join(r.law for r in by["agrees"]) + ".",
           f"  - differ, with the experiment that shows why ({len(by['differs'])}): " + "; ".join(r.law for r in by["differs"]) + ".",
           f"  - open ({len(by['open'])}), each with the experiment that would settle it: " + "; ".join(r.law for r in by["open"]) + "."]
    return "\n".join(out)
