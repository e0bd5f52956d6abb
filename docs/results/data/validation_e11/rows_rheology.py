"""The law table's rows of μ(I), μc(S), φ, δZ and the isostatic line (page_rows.py assembles them)."""
import math

from laws import MU_PS, Row, SizeCheck, list_per_S, mu_p_name
from stores import N500, by_mu_p, finite, line, peer_points, usable_runs
from values import g, line_fit, pm, sigmas, weighted_mean, within
from row_texts import cost, q


def alpha_rows(laws):
    rows = []
    for mu_p, paper in ((0.0, 0.5), (0.4, 1.0)):
        collapse, narrow, per_S, verdict, sigma_text = laws.alpha(mu_p, paper)
        ours = (f"collapse **{pm(collapse['alpha'], collapse['alpha_err'])}** ({collapse['n']} runs, χ²/dof "
                f"{g(collapse['chi2_dof'], 2)}); per S {list_per_S(per_S)}; over I 10⁻³–0.1 "
                f"{pm(narrow['alpha'], narrow['alpha_err'])}")
        settle = None
        # The collapse over the lower and the upper decades (the φ rows' two ranges): a law that
        # bends has exponents more than 2σ apart; the seed's number between them says the range it
        # was fitted over decides it.
        low = laws.fits(mu_p, laws.stores.analysis(I_range=(1e-5, 0.03)))["mu_I"]["collapse"]
        high = laws.fits(mu_p, laws.stores.analysis(I_range=(0.01, 1.0)))["mu_I"]["collapse"]
        ranges = [c for c in (low, high) if finite(c.get("alpha")) and finite(c.get("alpha_err"))]
        bends = (len(ranges) == 2 and abs(low["alpha"] - high["alpha"]) > 2 * math.hypot(low["alpha_err"], high["alpha_err"])
                 and min(low["alpha"], high["alpha"]) <= paper <= max(low["alpha"], high["alpha"]))
        if verdict == "agrees":
            why = sigma_text
        elif within(narrow["alpha"], narrow["alpha_err"], paper):
            why = (f"{sigma_text}: μ(I) bends at I = 0.2, so one power law over 10⁻³–0.2 misses it; the fit over "
                   f"I 10⁻³–0.1 agrees (`granular analyse --I-range 0.001:0.1`)")
        elif bends:
            verdict = "differs"
            _, cell = SizeCheck(laws).fit_unchanged("mu_I", "alpha", "α") if mu_p == 0 else (None, "")
            why = (f"{sigma_text}. μ(I) − μc is not one power law over our range: its exponent "
                   f"{'falls' if high['alpha'] < low['alpha'] else 'rises'} with I, {pm(low['alpha'], low['alpha_err'])} "
                   f"over I ≤ 0.03 against {pm(high['alpha'], high['alpha_err'])} over I ≥ 0.01 (collapses, "
                   f"`granular analyse --I-range`), {sigmas(low['alpha'] - high['alpha'], math.hypot(low['alpha_err'], high['alpha_err']), 0):.1f}σ "
                   f"apart, and the seed's {paper:g} lies between them: the value depends on the range fitted, which "
                   "the seed does not state" + (f"; {cell} (section System size)" if cell else ""))
        else:
            _, cell = SizeCheck(laws).fit_unchanged("mu_I", "alpha", "α") if mu_p == 0 else (None, "")
            if mu_p == 0 and laws.size:
                large = by_mu_p(laws.size, "fits", 0.0)["mu_I"]["collapse"]
                S_values = ", ".join(f"{r['S']:g}" for r in large["mu_c_by_S"])
                cell += (f"; the N 2000 collapse (S {S_values}; the seed's N) gives "
                         f"{pm(large['alpha'], large['alpha_err'])}, {sigmas(large['alpha'], large['alpha_err'], paper):.1f}σ "
                         "from the seed's: whether the cell is the cause is not resolved by these errors")
            verdict = "open"
            why = f"{sigma_text}. Not the fit range (10⁻³–0.1 above)" + (f"; {cell} (section System size)" if cell else "")
            grid = sorted({(r["S"], r["I_target"], 0.0) for r in laws.runs_of(0.0) if r["S"] > 100})
            settle = ("the seed's own fit range is not stated; its cell (N 2000) over this grid's S > 100 "
                      f"would settle whether α = 0.5 holds there ({len(grid)} runs, "
                      f"{cost(laws, grid, grains=2000, height=50)})")
        rows.append(Row(f"μ(I) = μc + a·I^α, {mu_p_name(mu_p)}: α = {paper:g}",
                        q("the exponent α sharply changes around μp = 0.04 from 0.5 in the frictionless limit "
                          "(μp = 0) to 1 in the frictional case"), ours, verdict, why, settle))
    return rows


def mu_c_rows(laws):
    rows = []
    for mu_p in MU_PS:
        by_S, rise, beyond, before = laws.mu_c(mu_p)
        rises = rise is not None and rise[0] > 2 * rise[1]
        saturates = beyond is not None and abs(beyond[0]) <= 2 * beyond[1]
        ours = (", ".join(f"{pm(v, e)} (S {s:g})" for s, v, e in by_S) +
                f"; S 20 → 100: {pm(*rise)}" + (f"; S 10³ → 10⁴: {pm(*beyond)}" if beyond else ""))
        at_10k = [r for r in laws.runs_of(mu_p) if r["S"] == 10000.0]
        low_10k = min((r["I_target"] for r in at_10k), default=math.nan)
        test = (f"test: rises S 20 → 100 by > 2σ ({'yes' if rises else 'no'}), and S 10³ → 10⁴ within 2σ "
                f"({'yes' if saturates else 'no'})")
        settle = None
        # LAMMPS on our contact law from S 10³ to 10⁴ at I 10⁻³, where ours still rises (μp 0 only).
        peer = peer_points()
        lammps, own = peer.get("lammps_clipped", {}), peer.get("ours", {})
        peer_step = None
        if mu_p == 0 and all(k in lammps and k in own for k in ((1000.0, 1e-3), (1e4, 1e-3))):
            peer_step = tuple((c[(1e4, 1e-3)][0] - c[(1000.0, 1e-3)][0],
                               math.hypot(c[(1e4, 1e-3)][1], c[(1000.0, 1e-3)][1])) for c in (lammps, own))
        if rises and saturates:
            verdict, why = "agrees", test
        elif peer_step and peer_step[0][0] > 2 * peer_step[0][1]:
            verdict = "differs"
            why = (f"{test}. Above S 10³ at low I the linear spring–dashpot law on this scene keeps rising: LAMMPS "
                   f"with our contact law, I 10⁻³, S 10³ → 10⁴: μ {pm(*peer_step[0], 2)}, ours in the same set-up "
                   f"{pm(*peer_step[1], 2)} ([mu_c_peer.md](mu_c_peer.md)); the seed's saturation is not this model's "
                   "on this cell")
        else:
            verdict = "open"
            steps = []
            for I in sorted({r["I_target"] for r in at_10k}):
                a = next((r for r in laws.runs_of(mu_p) if r["S"] == 1000.0 and r["I_target"] == I), None)
                b = next((r for r in at_10k if r["I_target"] == I), None)
                if a and b:
                    steps.append((I, b["mu"] - a["mu"], math.hypot(a["mu_err"], b["mu_err"])))
            flat = sum(1 for _, d, e in steps if abs(d) <= 2 * e)
            why = (f"{test}. μc(10⁴) rests on {len(at_10k)} runs at I ≥ {g(low_10k)} only (the collapse "
                   f"extrapolates it a decade and more); μ itself, at each I run at both S 10³ and 10⁴, moves by "
                   + ", ".join(f"{pm(d, e, 2)} (I {g(I)})" for I, d, e in steps)
                   + f": within 2σ at {flat} of {len(steps)}. Between S 500 and 10³, both measured down to "
                   f"I 10⁻⁴–3·10⁻⁴, μc moves by {pm(*before)}. LAMMPS on the same scene and contact law gives "
                   "our μ and its rise with S ([mu_c_peer.md](mu_c_peer.md)), so the rise is the model's, not "
                   "our engine's")
            if peer_step:
                why += (f". LAMMPS with our contact law, I 10⁻³, S 10³ → 10⁴: μ {pm(*peer_step[0], 2)} (ours in the "
                        f"same set-up {pm(*peer_step[1], 2)})")
            missing = [(1e4, I, mu_p) for I in (1e-3, 3e-4) if not any(r["I_target"] == I for r in at_10k)]
            if peer_step:
                missing = []
            settle = (f"S 10⁴ at I {' and '.join(g(I) for _, I, _ in missing)} for this μp ({len(missing)} "
                      f"run{'s' if len(missing) > 1 else ''}, {cost(laws, missing)})" if missing else
                      ("second realizations (seeds 2, 3) at S 10³ and 10⁴, I 10⁻³ in both codes: whether the "
                       "two codes part above S 10³" if peer_step else "LAMMPS at S 10⁴, I 10⁻³ beside ours (`bench/mu_of_S_peer.py --points 10000:0.001`, 10 strain: "
                      f"ours {cost(laws, [(1e4, 1e-3, mu_p)], max_strain=10)}, LAMMPS about 3× that, docs/perf): whether "
                      "the rise above S 10³ at low I is the model's, as it is below"))
        rows.append(Row(f"μc(S), {mu_p_name(mu_p)}",
                        q("It also gently increases at small S, and saturates above S ≃ 10³"), ours, verdict, why,
                        settle))
    return rows


def phi_rows(laws):
    rows = []
    for mu_p, paper in ((0.0, 0.6), (0.4, 0.8)):
        per_S, full = laws.phi_exponents(mu_p)
        variants = []
        for label, reading, I_range in (("whole cell (`phi_cell`)", "phi=phi_cell", None),
                                        ("overlaps once (`phi_overlap_corrected`)", "phi=phi_overlap_corrected", None),
                                        ("I ≤ 0.03", None, (1e-5, 0.03)),
                                        ("I ≥ 0.01", None, (0.01, 1.0)),
                                        ("whole cell, I ≤ 0.1", "phi=phi_cell", (1e-5, 0.1))):
            _, mean = laws.phi_exponents(mu_p, laws.stores.analysis(reading=reading, I_range=I_range))
            if mean and mean[2] >= 2:
                variants.append((label, mean))
        ours = (f"per S {list_per_S(per_S)}; mean over S **{pm(full[0], full[1])}**; " +
                "; ".join(f"{label}: {pm(m[0], m[1])} ({m[2]} S)" for label, m in variants))
        low = next((m for label, m in variants if label == "I ≤ 0.03"), None)
        # The upper range's exponent; where too few I lie above 0.01 per S for φc free (μp 0.4's
        # I 0.2 runs localize), the whole range's, which the upper decades dominate.
        high = next((m for label, m in variants if label == "I ≥ 0.01"), None)
        high_label = "I ≥ 0.01"
        if high is None:
            high, high_label = full, "the whole range (too few runs above I 0.01 per S to fit it alone)"
        settle = None
        # The law bends when the low range's exponent lies more than 2σ below the upper one's; the
        # bend explains the seed's number when that lies between the two, or nearer the low one.
        bends = low and low[0] < high[0] - 2 * math.hypot(low[1], high[1])
        between = low and (low[0] <= paper <= high[0] or abs(low[0] - paper) < abs(full[0] - paper))
        if within(full[0], full[1], paper):
            verdict, why = "agrees", f"{sigmas(full[0], full[1], paper):.1f}σ"
        elif bends and between:
            verdict = "differs"
            why = (f"{sigmas(full[0], full[1], paper):.1f}σ over the whole range: φc − φ is not one power law here; "
                   f"its exponent rises with I, {pm(low[0], low[1])} over I ≤ 0.03 against {pm(high[0], high[1])} over "
                   f"{high_label} (`granular analyse --I-range`), so the value depends on the range fitted, and the "
                   f"seed's {paper:g} lies {'between them' if low[0] <= paper <= high[0] else 'nearer the low range'}; "
                   f"the seed does not state its range; not the reading of φ (the readings beside it)" +
                   phi_cell_text(laws, mu_p))
        else:
            verdict = "open"
            why = (f"{sigmas(full[0], full[1], paper):.1f}σ; no reading of φ and no range of I gives {paper:g} "
                   "(beside)" + phi_cell_text(laws, mu_p))
            points = [(S, 3e-4, mu_p) for S in (200.0, 500.0, 1000.0)
                      if not any(r["S"] == S and r["I_target"] == 3e-4 and r["mu_p"] == mu_p
                                 for name in N500 for r in laws.stores.runs(name))]
            settle = ("the seed's φ region and fit range are not stated; its Fig. 2 data (not in its LaTeX source) "
                      "would settle it" + (f". Here: the readings at I 3·10⁻⁴ for S {', '.join(f'{S:g}' for S, _, _ in points)} "
                                           f"({len(points)} runs, {cost(laws, points)})" if points else
                                           "; the runs down to I 3·10⁻⁴ at S 200–1000 ran and did not bring it nearer (any left out of the fits "
                                           "are listed under Runs left out)"))
        rows.append(Row(f"φc − φ ∝ I^b, {mu_p_name(mu_p)}: b = {paper:g}",
                        q(f"Solid lines: power laws with exponents 0.6 and 0.8, respectively for frictionless and "
                          f"frictional particles") + " (Fig. 2)", ours, verdict, why, settle))
    return rows


def phi_cell_text(laws, mu_p):
    """The N 2000 cell's φ exponents (μp 0 only)."""
    if mu_p != 0:
        return ""
    _, text = SizeCheck(laws).fit_unchanged("phi_I", "beta", "b")
    return f"; {text} (section System size)"


def lowest_run(runs, S, key="dZ_bulk"):
    at_S = [r for r in runs if r["S"] == S and finite(r.get(key))]
    return min(at_S, key=lambda r: r["I"]) if at_S else None


def on_plateau(fit, lowest, key="dZ_bulk"):
    """The S reaches its plateau when its lowest-I run measures δZ nearer δZ₀ than the crossing:
    below δZ₀/2 (the fit's δZ₀ < 0), so δZ₀ is pinned by a measurement, not traded against γ by
    the fit."""
    return (lowest is not None and finite(fit.get("dZ0")) and fit["dZ0"] < 0
            and lowest[key] < fit["dZ0"] / 2)


def pointwise_exponents(runs, fit, key="dZ_bulk", top_I=0.03):
    """d ln(δZ − δZ₀)/d ln I between neighbouring runs of one S, with the fit's δZ₀, at I ≤ top_I
    (above it δZ nears its ceiling 2D, Z → 0): the exponent the runs themselves give, fit by fit."""
    line_runs = sorted((r for r in runs if r["S"] == fit["S"] and finite(r.get(key)) and r["I"] <= top_I * 1.05),
                       key=lambda r: r["I"])
    out = []
    for a, b in zip(line_runs, line_runs[1:]):
        da, db = a[key] - fit["dZ0"], b[key] - fit["dZ0"]
        if da > 0 and db > 0 and b["I"] > a["I"] * 1.5:
            out.append(math.log(db / da) / math.log(b["I"] / a["I"]))
    return out


def plateau_trend(runs, per_S, key="dZ_bulk"):
    """γ and its trend with log10 S over the S that reach their plateau in the count `key` and
    whose law fits (χ²/dof ≤ 10)."""
    chosen = [r for r in per_S if r["S"] <= 1000 and finite(r.get("gamma")) and r.get("chi2_dof", math.inf) <= 10
              and on_plateau(r, lowest_run(runs, r["S"], key), key)]
    trend = line_fit([math.log10(r["S"]) for r in chosen], [r["gamma"] for r in chosen],
                     [r["gamma_err"] for r in chosen])
    return chosen, trend


def size_gammas(laws, mu_p):
    """γ per S of the N 2000 cell (the seed's N), where it has a fitted line."""
    group = by_mu_p(laws.size, "fits", mu_p) if laws.size else None
    if not group:
        return []
    return [(r["S"], r["gamma"], r["gamma_err"]) for r in group["dZ_I"]["per_S"]
            if not r.get("insufficient_data") and finite(r.get("gamma"))]


def plateau_evidence(runs, per_S, key, name):
    """Whether γ falls with S beyond 2σ over the S on their plateau in the count `key` (and whose
    law fits), with the sentence that shows it: where each S's lowest run sits, γ per S, the trend,
    and the exponent read run by run."""
    chosen, trend = plateau_trend(runs, per_S, key)
    if trend is None:
        return False, False, f"{name}: fewer than 3 S on their plateau"
    lowest = {r["S"]: lowest_run(runs, r["S"], key) for r in chosen}
    pointwise = {r["S"]: pointwise_exponents(runs, r, key) for r in chosen}
    text = (f"{name} (`{key}`): over the S whose lowest run sits on its plateau (below δZ₀/2: "
            + ", ".join(f"S {s:g} at I {g(lowest[s]['I'], 2)}" for s in lowest)
            + ") and whose law fits (χ²/dof ≤ 10), γ " + ", ".join(f"{pm(r['gamma'], r['gamma_err'])} (S {r['S']:g})" for r in chosen)
            + f", trend **{pm(*trend[:2])}** per decade; read run by run (d ln(δZ − δZ₀)/d ln I between neighbouring "
            "runs at I ≤ 0.03) " + "; ".join(f"{g(min(v), 2)}–{g(max(v), 2)} at S {s:g}" for s, v in pointwise.items() if v))
    return trend[0] < -2 * trend[1], trend[0] > 2 * trend[1], text


def dZ_exponent_rows(laws):
    rows = []
    seeds = {0.0: ("δZ … increases as a power law of I whose exponent, close to 0.5, increases slightly but "
                   "systematically with S", 0.5),
             0.4: ("The exponent of the law δZ(I) is close to 0.7, i.e. a bit larger than its value in the "
                   "frictionless case, with a slight increasing trend with S", 0.7)}
    zeta = "dZ_bulk=dZ_bulk_zeta_fraction"
    for mu_p in MU_PS:
        text, paper = seeds[mu_p]
        # With friction, the second realization of the S 20-100 lines joins the row when committed;
        # otherwise the page's own analysis and runs.
        joined = N500 + ("seed2",) if mu_p > 0 and laws.stores.has("seed2") else N500
        if joined == N500:
            analysis, runs = laws.A, laws.runs_of(mu_p)
        else:
            analysis = laws.stores.analysis(joined, gamma=False)
            runs = laws.runs_of(mu_p, [r for name in joined for r in usable_runs(laws.stores, name, analysis)])
        _, per_S, gammas, constrained, trend = laws.dZ(mu_p, analysis)
        mean = weighted_mean([v for _, v, _ in constrained], [e for _, _, e in constrained])
        _, zeta_per_S, zeta_gammas, zeta_constrained, zeta_trend = laws.dZ(mu_p, laws.stores.analysis(joined, reading=zeta))
        zeta_mean = weighted_mean([v for _, v, _ in zeta_constrained], [e for _, _, e in zeta_constrained])
        ours = (("with the second realization of S 20–100 (seed 2, `sweeps/examples/dZ_frictional_seed2.json`): "
                 if "seed2" in joined else "") + f"`dZ_bulk` per S {list_per_S(gammas)}; mean **{pm(mean[0], mean[1])}**, trend "
                f"**{pm(trend[0], trend[1]) if trend else '—'}** per decade of S; ζ as the fraction of sliding "
                f"contacts: mean {pm(zeta_mean[0], zeta_mean[1])}, trend {pm(*zeta_trend[:2]) if zeta_trend else '—'}")
        close = within(mean[0], mean[1], paper)
        increasing = trend is not None and trend[0] > -2 * trend[1]
        test = (f"test: mean within 2σ of {paper:g} ({'yes' if close else 'no'}); trend not negative beyond 2σ "
                f"({'yes' if increasing else 'no'})")
        settle = None
        # The experiment: every S whose lowest run is on its plateau (the stiff corner and
        # sweeps/examples/dZ_plateau.json took S 200-500 down to I 10⁻⁴), the law fitting there, in
        # our count and, with friction, in the seed's ζ (the fraction of sliding contacts); the
        # exponent read run by run instead of fit by fit; and the seed's cell (N 2000).
        # (laws.dZ's per_S are the fitted S already)
        readings = [(per_S, "dZ_bulk", "ours")]
        if mu_p > 0:
            readings.append((zeta_per_S, "dZ_bulk_zeta_fraction", "the seed's ζ, the fraction of sliding contacts"))
        evidence = [plateau_evidence(runs, rs, key, name) for rs, key, name in readings]
        falls = any(f for f, _, _ in evidence) and not any(r for _, r, _ in evidence)
        large = size_gammas(laws, mu_p)
        size_falls = len(large) >= 2 and large[-1][1] + 2 * large[-1][2] < large[0][1] - 2 * large[0][2]
        if close and increasing:
            verdict, why = "agrees", test
        elif falls:
            verdict = "differs"
            why = (f"{test}. γ falls with S in the flows themselves, not in the fit's reach (the runs at I ≤ 10⁻⁴ are the "
                   "stiff corner's and `sweeps/examples/dZ_plateau.json`'s): " + "; ".join(t for _, _, t in evidence))
            if large:
                why += (f"; in the seed's cell (N 2000) {'it falls too' if size_falls else 'the same S give'}: "
                        + ", ".join(f"{pm(v, e)} (S {s:g})" for s, v, e in large))
            counts = by_mu_p(analysis, "fits", mu_p)["dZ_I"]["by_count"]
            others = []
            for key, name in (("dZ", "every grain"), ("dZ_backbone", "the backbone")):
                if key in counts:
                    on, t = plateau_trend(runs, [r for r in counts[key]["per_S"] if not r.get("insufficient_data")], key)
                    over = ", ".join(f"{r['S']:g}" for r in on)
                    others.append(f"{name} (`{key}`) {pm(*t[:2]) if t else '—'} per decade over S {over}")
            why += "; the trend on the plateau in the other counts: " + "; ".join(others)
        else:
            verdict = "open"
            why = test + ". " + "; ".join(t for _, _, t in evidence)
            if "seed2" in joined:
                # Done: the second realization. What is left is the seed's cell, where the law may fit further in S.
                first_S20 = next(((r["gamma"], r["gamma_err"]) for r in laws.dZ(mu_p)[1] if r["S"] == 20.0), (None, None))
                both_S20 = next(((r["gamma"], r["gamma_err"]) for r in per_S if r["S"] == 20.0), (None, None))
                points = [(S, I, mu_p) for S in (50.0, 100.0, 200.0) for I in (3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.2)]
                settle = ("at N 500 the law fits only at S ≤ 200 (χ²/dof " + ", ".join(
                    f"{g(r['chi2_dof'], 2)} at S {r['S']:g}" for r in per_S if r["S"] >= 500 and r["S"] <= 1000)
                    + " above), and over S 20–200 the trend is not resolved even with a second realization "
                    f"(S 20: γ {pm(*first_S20)} from the first realization alone, {pm(*both_S20)} with the second, "
                    f"over {next((r['n'] for r in per_S if r['S'] == 20.0), 0)} runs); the seed's cell (N 2000, H 50) "
                    f"on the S 50–200 lines, I 3·10⁻⁴–0.2 (`sweeps/examples/size_N2000_e11_frictional_lines.json`, "
                    f"{len(points)} runs, {cost(laws, points, grains=2000, height=50)}), would test both")
            else:
                points = [(S, I, mu_p) for S in (20.0, 50.0, 100.0) for I in (3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.2)]
                settle = (f"a second realization (seed 2) of the S 20–100 lines, to halve γ's errors where the law fits "
                          f"({len(points)} runs, {cost(laws, points)})")
        rows.append(Row(f"δZ = δZ₀ + c·I^γ, {mu_p_name(mu_p)}: γ", q(text), ours, verdict, why, settle))
    return rows


def dZ0_row(laws):
    parts, verdicts = [], []
    for mu_p in MU_PS:
        fit = laws.fits(mu_p)["dZ_I"]["dZ0_vs_S"]
        negative = laws.measured_negative(mu_p)
        ok = within(fit["exponent"], fit["exponent_err"], -0.5)
        verdicts.append(ok)
        parts.append(f"{mu_p_name(mu_p)}: −δZ₀ ∝ S^(**{pm(fit['exponent'], fit['exponent_err'])}**) "
                     f"(χ²/dof {g(fit['chi2_dof'], 2)}); a run with `dZ_bulk` < 0 by more than 2σ at S "
                     + ", ".join(f"{s:g} ({pm(v, e, 2)} at I {g(i, 2)})" for s, (v, e, i) in negative.items()))
    largest = {mu_p: max((r for r in laws.runs_of(mu_p) if r["S"] == max(x["S"] for x in laws.runs_of(mu_p) if x["S"] <= 1000)),
                         key=lambda r: -r["I_target"] if False else 1 / r["I_target"]) for mu_p in MU_PS}
    lowest = "; ".join(f"at S {r['S']:g} ({mu_p_name(mu_p)}) the lowest I, {g(r['I'], 2)}, gives {pm(r['dZ_bulk'], r['dZ_bulk_err'], 2)}"
                       for mu_p, r in largest.items())
    return Row("−δZ₀ ∝ S^(−1/2), δZ₀ < 0",
               q("In the limit I → 0, δZ tends to a negative constant δZ₀ … it varies as −δZ₀ ∼ S^(−1/2) for both "
                 "frictional and frictionless grains"),
               "; ".join(parts), "agrees" if all(verdicts) else "differs",
               ("exponent within 2σ for both μp; δZ₀ < 0 is measured directly (not extrapolated) at every S listed; "
                + lowest) if all(verdicts) else "exponent beyond 2σ")


def isostatic_betas(analysis):
    """β per μp of one analysis's isostatic line, the S of its crossings along I, whether each is
    within 2σ of the seed's 1.7, and the two μp's difference in σ: (fits, ranges, each,
    difference), or None where a μp has no fitted line."""
    fits, ranges = {}, {}
    for mu_p in MU_PS:
        found = line(analysis, mu_p, "isostatic")
        if not found or found["fit"].get("insufficient_data"):
            return None
        fits[mu_p] = found["fit"]
        ranges[mu_p] = sorted(p["S"] for p in found["points"] if p.get("along") == "I")
    each = {mu_p: within(f["beta"], f["beta_err"], 1.7) for mu_p, f in fits.items()}
    a, b = fits[0.0], fits[0.4]
    difference = abs(a["beta"] - b["beta"]) / math.hypot(a["beta_err"], b["beta_err"])
    return fits, ranges, each, difference


def refined_isostatic(laws):
    """β from the refined campaigns (isostatic_refine joined with isostatic_stiff, whose crossings
    the refinement placed, each toward ±10 % in I*), and the row's test on it: (value text, test
    text), or None."""
    betas = isostatic_betas(laws.refined) if laws.refined else None
    if not betas:
        return None
    fits, ranges, each, difference = betas
    value = ("refined ([isostatic_refine.md](isostatic_refine.md), [isostatic_stiff.md](isostatic_stiff.md)): "
             + ", ".join(f"{mu_p_name(m)} β = {pm(f['beta'], f['beta_err'])} (S {', '.join(f'{s:g}' for s in ranges[m])})"
                         for m, f in fits.items()) + f", {difference:.1f}σ apart")
    return value, (f"on the refined β: each within 2σ of 1.7 ({', '.join(mu_p_name(m) + (' yes' if ok else ' no') for m, ok in each.items())}), "
                   f"the two within 2σ of each other ({'yes' if difference <= 2 else 'no'})")


def isostatic_row(laws):
    fits, ranges, each, difference = isostatic_betas(laws.A)
    ours = "; ".join(f"{mu_p_name(m)}: β = **{pm(f['beta'], f['beta_err'])}** (crossings along I at S "
                     f"{', '.join(f'{s:g}' for s in ranges[m])})" for m, f in fits.items())
    ours += f"; the two differ by {difference:.1f}σ"
    # The line's local slope between the largest S with a crossing and S 1000, where no run crosses:
    # the crossing at S 1000 is below the lowest I run there, so the local β exceeds a bound.
    bounds = []
    for mu_p in MU_PS:
        points = [p for p in line(laws.A, mu_p, "isostatic")["points"] if p.get("along") == "I"]
        runs_1000 = [r for r in laws.runs_of(mu_p) if r["S"] == 1000.0 and finite(r.get("dZ_bulk"))]
        if points and runs_1000 and all(r["dZ_bulk"] > 0 for r in runs_1000):
            last = max(points, key=lambda p: p["S"])
            lowest_I = min(r["I"] for r in runs_1000)
            bounds.append((mu_p, last, lowest_I, math.log(last["I"] / lowest_I) / math.log(1000.0 / last["S"])))
    test = (f"test: each β within 2σ of 1.7 ({', '.join(mu_p_name(m) + (' yes' if ok else ' no') for m, ok in each.items())}); "
            f"the two within 2σ of each other ({'yes' if difference <= 2 else 'no'})")
    refined = refined_isostatic(laws)
    if refined:
        ours += "; " + refined[0]
        test += "; " + refined[1]
    if all(each.values()) and difference <= 2:
        return Row("isostatic line I* ∝ S^(−β)", q("The exponent β ≃ 1.7 is found to be independent of μp, within error bars"),
                   ours, "agrees", test)
    # The μp whose β disagrees: does its line steepen beyond the S range of its crossings?
    failing = [m for m, ok in each.items() if not ok]
    steep = [b for b in bounds if b[0] in failing and b[3] > fits[b[0]]["beta"] + 2 * fits[b[0]]["beta_err"]]
    if failing and len(steep) == len(failing):
        why = (f"{test}. The line steepens with S: at S 1000 no grid run crosses zero, so the crossing there is "
               "below the grid's lowest I (the refined runs locate it there, isostatic_stiff.md), and the local β "
               "from the largest S with a grid crossing exceeds the fitted one by more than 2σ: "
               + "; ".join(f"{mu_p_name(m)} > {bound:.2f} (S {last['S']:g} → 1000, I* {g(last['I'], 2)} → < {g(low, 2)})"
                           for m, last, low, bound in steep)
               + ". Our crossings span S 50–500; the seed's S run from 20 to 2·10⁴ (its Fig. 1 caption), "
                 "where a steepening line gives a larger β (the stiff corner, section below)")
        return Row("isostatic line I* ∝ S^(−β)", q("The exponent β ≃ 1.7 is found to be independent of μp, within error bars"),
                   ours, "differs", why)
    return Row("isostatic line I* ∝ S^(−β)", q("The exponent β ≃ 1.7 is found to be independent of μp, within error bars"),
               ours, "open", test,
               f"I 3·10⁻⁵ at S 1000 for both μp (2 runs, {cost(laws, [(1000.0, 3e-5, 0.0), (1000.0, 3e-5, 0.4)])})")
