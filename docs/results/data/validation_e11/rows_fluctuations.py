"""The law table's rows of the energies, δH, the Γ̇ tails and μ = 2μc (page_rows.py assembles them)."""
import math

from laws import MU_PS, Row, SizeCheck, mu_p_name
from stores import WALL_CONTROL_GAINS, WALL_CONTROL_SEEDS, WALL_CONTROL_STIFF, finite, line
from values import crossing_of_one, g, log_slope, pm, sigmas, within
from row_texts import capitalized, cost, q, statistics_median


def dEk_row(laws):
    rows = []
    for mu_p in MU_PS:
        fit = laws.fits(mu_p)["dEk_I"]["global"]
        low = laws.slope_over_I(mu_p, "dEk", (1e-5, 0.03), "dEk_err")
        high = laws.slope_over_I(mu_p, "dEk", (0.03, 1.0), "dEk_err")
        ours = (f"**{pm(fit['exponent'], fit['exponent_err'])}** ({fit['n']} runs); over I ≤ 0.03 "
                f"{pm(low[0], low[1]) if low else '—'}, over I ≥ 0.03 {pm(high[0], high[1]) if high else '—'}")
        s = sigmas(fit["exponent"], fit["exponent_err"], 1.0)
        if s <= 2:
            rows.append(Row(f"δE_k ∝ I, {mu_p_name(mu_p)}", q("This argument therefore gives δE_k ∼ d²PI, a "
                            "prediction nicely obeyed by our measurements"), ours, "agrees", f"{s:.1f}σ"))
            continue
        frictional_runs = [r for r in laws.runs_of(mu_p) if r["I_target"] <= 0.03]
        ranges = (f"over I ≤ 0.03 the exponent is {pm(low[0], low[1]) if low else '—'} "
                  f"({sigmas(low[0], low[1], 1.0):.1f}σ), over I ≥ 0.03 {pm(high[0], high[1]) if high else '—'} "
                  f"({sigmas(high[0], high[1], 1.0):.1f}σ)" if low and high else "")
        other = laws.fits(0.0)["dEk_I"]["global"]
        rotation = rotation_text(laws) if mu_p > 0 else ""
        cell, cell_explains = frictional_cell(laws) if mu_p > 0 else frictionless_cell(laws)
        line_S = [(100.0, r["I_target"], mu_p) for r in laws.runs_of(mu_p) if r["S"] == 100.0 and r["I_target"] <= 0.03]
        if mu_p == 0 and cell_explains:
            settle = None
        elif mu_p == 0:
            settle = ("two more realizations (seeds 2 and 3) of this μp's runs at I ≤ 0.03: an exponent "
                      f"{abs(fit['exponent'] - 1) * 100:.0f} % from 1 with errors from one realization "
                      f"({2 * len(frictional_runs)} runs, "
                      f"{cost(laws, [(r['S'], r['I_target'], mu_p) for r in frictional_runs] * 2)})")
        elif cell_explains:
            settle = None
        elif cell:
            settle = ("the seed's Fig. 3 inset data (not in its LaTeX source): neither the spins nor the cell make "
                      "the frictional δE_k follow I here")
        elif rotation:
            settle = ("the cell: the S 100 line at I ≤ 0.03 in the seed's N 2000 cell "
                      f"({len(line_S)} runs, {cost(laws, line_S, grains=2000, height=50)})")
        else:
            settle = ("δE_k with each grain's rotational energy beside the translational one (`dEk_rot`, measure key "
                      f"`rotational_energy`), on this μp's runs at I ≤ 0.03 again ({len(frictional_runs)} runs, "
                      f"{cost(laws, [(r['S'], r['I_target'], mu_p) for r in frictional_runs])}): which part falls "
                      "faster than I")
        rows.append(Row(f"δE_k ∝ I, {mu_p_name(mu_p)}", q("This argument therefore gives δE_k ∼ d²PI, a prediction "
                        "nicely obeyed by our measurements"), ours, "differs" if cell_explains else "open",
                        f"{s:.1f}σ: {ranges}; the localized runs are left out of every fit" + (
                            f"; the frictionless runs of the same cells give {pm(other['exponent'], other['exponent_err'])}"
                            if mu_p > 0 else "") + rotation + cell,
                        settle))
    return rows


def rotation_text(laws):
    """The rotational-energy experiment (the rotation store): δE_k's exponent over I ≤ 0.03 with
    each grain's rotational fluctuating energy added (`--reading dEk=dEk_total`) against the
    translational one, on the same runs; "" without the store."""
    if not laws.stores.has("rotation"):
        return ""
    low = (1e-5, 0.03)
    translational = laws.fits(0.4, laws.stores.analysis(("rotation",), I_range=low))["dEk_I"]["global"]
    total = laws.fits(0.4, laws.stores.analysis(("rotation",), reading="dEk=dEk_total", I_range=low))["dEk_I"]["global"]
    runs = [r for r in laws.stores.runs("rotation") if r["I_target"] <= 0.03 and finite(r.get("dEk_rot"))]
    shares = [r["dEk_rot"] / r["dEk"] for r in runs if r["dEk"] > 0]
    if not shares or not finite(total.get("exponent")):
        return ""
    return (f". Not the rotation: the S 100 line again with each grain's rotational energy (`dEk_rot`, "
            f"sweeps/examples/dEk_rotation.json, the same trajectories) gives over I ≤ 0.03 "
            f"{pm(total['exponent'], total['exponent_err'])} for δE_k + δE_k,rot (`--reading dEk=dEk_total`) against "
            f"{pm(translational['exponent'], translational['exponent_err'])} for δE_k alone on the same {len(runs)} runs; "
            f"the spins hold {g(min(shares), 2)}–{g(max(shares), 2)} of the translational part there")


def frictionless_cell(laws):
    """The frictionless δE_k exponent on the N 2000 runs (size stores) against the N 500 runs at
    the same (S, target I), each a weighted fit of ln δE_k on ln I (values.log_slope); (text,
    whether the two differ by more than 2σ with 1 between them: the cell sets the exponent at that
    level)."""
    large = [r for r in laws.size_runs if r["mu_p"] == 0 and finite(r.get("dEk"))]
    keys = {(r["S"], r["I_target"]) for r in large}
    small = [r for r in laws.runs_of(0.0) if (r["S"], r["I_target"]) in keys and finite(r.get("dEk"))]
    if len(large) < 3 or len(small) < 3:
        return "", False
    a = log_slope([(r["I"], r["dEk"], r.get("dEk_err")) for r in small])
    b = log_slope([(r["I"], r["dEk"], r.get("dEk_err")) for r in large])
    if not (a and b):
        return "", False
    apart = abs(a[0] - b[0]) > 2 * math.hypot(a[1], b[1])
    explains = apart and min(a[0], b[0]) <= 1.0 <= max(a[0], b[0])
    S_values = ", ".join(f"{S:g}" for S in sorted({r["S"] for r in large}))
    text = (f"; {'the cell: ' if explains else ''}on the same (S, I) points (S {S_values}, {len(large)} runs) "
            f"N 500 gives {pm(a[0], a[1])} and the seed's N 2000 {pm(b[0], b[1])} (fits of ln δE_k on ln I)"
            + (", more than 2σ apart on either side of 1: the cell moves the exponent by more than its "
               "distance from 1, which one cell's error does not show" if explains else ""))
    return text, explains


def frictional_cell(laws):
    """The N 2000 experiment of the frictional δE_k (the size_frictional store): its exponent over
    I ≤ 0.03 against the N 500 S 100 line's (the rotation store: the validation runs' trajectories);
    (text, whether N 2000 follows I within 2σ where N 500 does not)."""
    if not (laws.stores.has("size_frictional") and laws.stores.has("rotation")):
        return "", False
    low = (1e-5, 0.03)
    large = laws.fits(0.4, laws.stores.analysis(("size_frictional",), I_range=low))["dEk_I"]["global"]
    small = laws.fits(0.4, laws.stores.analysis(("rotation",), I_range=low))["dEk_I"]["global"]
    if not (finite(large.get("exponent")) and finite(small.get("exponent"))):
        return "", False
    explains = within(large["exponent"], large["exponent_err"], 1.0) and not within(small["exponent"], small["exponent_err"], 1.0)
    text = (f"; {'the cell: ' if explains else 'not the cell: '}in the seed's N 2000 cell (H 50, "
            f"sweeps/examples/size_N2000_e11_frictional.json) the S 100 line gives over I ≤ 0.03 "
            f"{pm(large['exponent'], large['exponent_err'])} ({large['n']} runs), against "
            f"{pm(small['exponent'], small['exponent_err'])} at N 500"
            + (", within 2σ of 1 where N 500 is not: δE_k's fall at small I is the small cell's" if explains else ""))
    return text, explains


def falls_as_I_falls(per_I):
    """Whether slopes [(I, (slope, error, ...))] in ascending I never rise by more than 2σ from one
    I to the next lower one (the slope falls, or stays, as I falls)."""
    known = [x for x in per_I if x[1]]
    return all(a[1][0] <= b[1][0] + 2 * math.hypot(a[1][1], b[1][1]) for a, b in zip(known, known[1:]))


def Ep_slopes(laws):
    """E_p's S-slope per target I, per μp."""
    return {mu_p: [(I, laws.slope_over_S(mu_p, "Ep", I, "Ep_err")) for I in laws.targets(mu_p)] for mu_p in MU_PS}


def energy_rows(laws):
    rows = []
    lowest = {mu_p: min(I for I in laws.targets(mu_p) if laws.slope_over_S(mu_p, "Ep", I, "Ep_err")) for mu_p in MU_PS}
    slopes = Ep_slopes(laws)
    ours = "; ".join(f"{mu_p_name(m)}: " + ", ".join(f"{pm(s[0], s[1])} (I {g(I)})" for I, s in slopes[m] if s)
                     for m in MU_PS)
    at_lowest = {m: laws.slope_over_S(m, "Ep", lowest[m], "Ep_err") for m in MU_PS}
    agrees = all(within(s[0], s[1], -1.0) for s in at_lowest.values())
    falling = all(falls_as_I_falls(slopes[m]) for m in MU_PS)
    if agrees:
        rows.append(Row("E_p ∝ S⁻¹ (small I)", q("Both are found to scale as S⁻¹, at least in the limit of small I"),
                        ours, "agrees", "the slope at our lowest I within 2σ of −1"))
    else:
        rows.append(Row("E_p ∝ S⁻¹ (small I)", q("Both are found to scale as S⁻¹, at least in the limit of small I"),
                        ours, "differs" if falling else "open",
                        ("the slope steepens towards −1 as I falls at every step of I (within 2σ) and reaches "
                         + ", ".join(f"{pm(s[0], s[1])} at I {g(lowest[m])} ({mu_p_name(m)})" for m, s in at_lowest.items())
                         + ": the seed's “at least in the limit of small I”; our lowest I is not that limit for E_p "
                           "(the per-I slopes, same runs)") if falling else "the slope does not steepen as I falls",
                        None if falling else
                        f"I 10⁻⁴ at S 20–200 (4 runs, {cost(laws, [(S, 1e-4, 0.0) for S in (20.0, 50.0, 100.0, 200.0)])})"))
    return rows


def dEp_rows(laws):
    """δE_p ∝ S⁻¹ with the three readings, and the δE_k = δE_p and δE_p = δE_g lines."""
    readings = (("`dEp` (ours: σ in time of the cell's E_p per grain)", "dEp", "dEp_err"),
                ("`dEp_grains` (σ over the grains)", "dEp_grains", "dEp_grains_err"),
                ("`dEp_blocks` (σ of 1-strain block means)", "dEp_blocks", None))
    rows = []
    text = []
    best = None
    for label, key, error_key in readings:
        per_I = {m: [(I, laws.slope_over_S(m, key, I, error_key)) for I in laws.targets(m) if I <= 0.01] for m in MU_PS}
        per_I = {m: [(I, s) for I, s in v if s] for m, v in per_I.items()}
        values = [s for v in per_I.values() for _, s in v]
        text.append(f"{label}: " + ", ".join(f"{pm(s[0], s[1])} (I {g(I)}, {mu_p_name(m)})" for m in MU_PS for I, s in per_I[m]))
        hits = sum(1 for s in values if within(s[0], s[1], -1.0))
        if best is None or hits > best[1]:
            best = (label, hits, len(values))
    ratio = size_ratio(laws)
    # The seed's cell is N 2000: the S-slope of each reading there, at the one I run over S 20–500.
    large = []
    for label, key, error_key in readings:
        slope = laws.slope_over_S(0.0, key, 1e-3, error_key, runs=laws.size_runs)
        if slope:
            large.append((label.split(" ")[0], slope))
    large_text = ("; at N 2000, I 10⁻³, μp 0 (S " + ", ".join(f"{r['S']:g}" for r in laws.size_runs if r["I_target"] == 1e-3)
                  + "): " + ", ".join(f"{name} {pm(s[0], s[1])}" for name, s in large)) if large else ""
    explained = [name for name, s in large if within(s[0], s[1], -1.0)]
    verdict = "differs" if explained or best[1] > best[2] / 2 else "open"
    follows, follows_text = follows_Ep(laws)
    if verdict == "open" and follows:
        verdict = "follows"
    rows.append(Row("δE_p ∝ S⁻¹ (small I)", q("Both are found to scale as S⁻¹, at least in the limit of small I"),
                    "; ".join(text) + (f"; N 2000 against N 500: {ratio}" if ratio else "") + large_text + follows_text,
                    "differs" if verdict == "follows" else verdict,
                    (f"read as E_p's “standard deviation” over the grains (the seed's Fig. SI5 caption; `dEp_grains`, the "
                     f"reading that does not change with the cell: N 2000 against N 500, {ratio}), δE_p "
                     "follows E_p as the seed says (“a fraction of E_p, following the same scaling in the limit I → 0”): "
                     "the S-slope of `dEp_grains`/E_p falls towards 0 as I falls at every step of I (within 2σ; beside), "
                     "so δE_p takes E_p's scaling as I falls, and E_p itself is not yet ∝ S⁻¹ at our lowest I "
                     "(row E_p above: its slope steepens towards −1 as I falls); no reading scales as S⁻¹ at I ≤ 0.01 "
                     f"(the best, {best[0]}, at {best[1]} of {best[2]} points) because E_p does not there"
                     if verdict == "follows" else
                     f"no reading of δE_p scales as S⁻¹ at I ≤ 0.01 at N 500 (the slopes beside; the best, {best[0]}, "
                     f"at {best[1]} of {best[2]} points), nor at N 2000 (beside); at N 2000 the readings are "
                     f"{ratio or 'not measured'} their N 500 values (section System size)" if verdict == "open" else
                     f"at the seed's N (2000) {', '.join(explained)} scales as S⁻¹ within 2σ, where at N 500 it does not: "
                     "δE_p depends on the cell (section System size)" if explained else
                     f"the reading {best[0]} gives −1 within 2σ at {best[1]} of {best[2]} points"),
                    ("the seed's δE_p is not defined beyond “the amplitude of its fluctuations”; no reading scales as "
                     "S⁻¹ in its cell either (N 2000, S 20–500, beside), so only its Fig. SI data (not in its LaTeX "
                     "source) would say which quantity it plotted" if large else
                     "the seed's δE_p is not defined beyond “the amplitude of its fluctuations”; its Fig. SI data, or "
                     "the N 2000 cell at S 200–1000, I 10⁻³ (3 runs, "
                     f"{cost(laws, [(S, 1e-3, 0.0) for S in (200.0, 500.0, 1000.0)], grains=2000, height=50)}), "
                     "would say which reading and whether S⁻¹ holds at its N") if verdict == "open" else None))
    for mu_p in MU_PS:
        ours_fit = line(laws.A, mu_p, "dEk_eq_dEp")["fit"]
        grains_fit = line(laws.reading("dEp=dEp_grains"), mu_p, "dEk_eq_dEp")["fit"]
        ours = (f"`dEp`: β = **{pm(ours_fit.get('beta'), ours_fit.get('beta_err'))}**; `dEp_grains`: "
                f"{pm(grains_fit.get('beta'), grains_fit.get('beta_err'))}")
        s = sigmas(ours_fit.get("beta"), ours_fit.get("beta_err"), 1.0)
        seed = q("The crossover from a potential energy dominated regime to a kinetic energy dominated regime "
                 "occurs for δE_k = δE_p. According to the scaling laws discussed above, it scales as I ∝ S⁻¹")
        if s <= 2:
            rows.append(Row(f"δE_k = δE_p line ∝ S⁻¹, {mu_p_name(mu_p)}", seed, ours, "agrees", f"{s:.1f}σ"))
        elif within(grains_fit.get("beta"), grains_fit.get("beta_err"), 1.0):
            rows.append(Row(f"δE_k = δE_p line ∝ S⁻¹, {mu_p_name(mu_p)}", seed, ours, "differs",
                            f"{s:.1f}σ, because our δE_p does not scale as S⁻¹ (row above); with δE_p read as the "
                            f"spread over grains the line is within 2σ "
                            f"({sigmas(grains_fit['beta'], grains_fit['beta_err'], 1.0):.1f}σ; `--reading dEp=dEp_grains`)"))
        else:
            rows.append(Row(f"δE_k = δE_p line ∝ S⁻¹, {mu_p_name(mu_p)}", seed, ours, "open", f"{s:.1f}σ with every reading",
                            "as the δE_p row"))
    # δE_p = δE_g at small I: where the line is at I ≤ 0.03 (the grid's S are a factor 2–2.5 apart).
    points = {m: [p for p in line(laws.A, m, "dEp_eq_dEg")["points"] if p.get("I", 1) <= 0.03] for m in MU_PS}
    found = [p["S"] for v in points.values() for p in v]
    near = bool(found) and all(15 <= s <= 60 for s in found)
    rows.append(Row("δE_p = δE_g at S ≈ 30 (small I)",
                    q("occurs when δE_p = δE_g, which is, for this system size, around S ≃ 30 at small I"),
                    "; ".join(f"{mu_p_name(m)}: " + (", ".join(f"S {g(p['S'], 2)} at I {g(p['I'], 2)}" for p in v) or "none at I ≤ 0.03")
                              for m, v in points.items()),
                    "agrees" if near else "open",
                    "test: every crossing at I ≤ 0.03 within a factor 2 of S 30 (the seed's “around”, on grids "
                    "whose S are a factor 2–2.5 apart) " + ("yes" if near else "no") +
                    "; with δE_p read over grains the line moves to S ≈ 10³ (section The readings)",
                    None if near else "the N 2000 cell (the seed's size) at S 20–100, I ≤ 0.01"))
    return rows


def follows_Ep(laws):
    """Whether δE_p over the grains follows E_p's scaling as I falls, as the seed says: the S-slope
    of dEp_grains/E_p falls as I falls at every step (within 2σ), ends more than 2σ below where it
    starts, for both μp, and E_p's own slope steepens as I falls (the E_p row). Returns (bool, text)."""
    ratio = {m: [(I, laws.ratio_slope_over_S(m, "dEp_grains", "Ep", I)) for I in laws.targets(m)] for m in MU_PS}
    ratio = {m: [(I, s) for I, s in v if s] for m, v in ratio.items()}
    Ep = Ep_slopes(laws)
    ok = all(len(ratio[m]) >= 3 and falls_as_I_falls(ratio[m]) and falls_as_I_falls(Ep[m]) and
             ratio[m][0][1][0] < ratio[m][-1][1][0] - 2 * math.hypot(ratio[m][0][1][1], ratio[m][-1][1][1])
             for m in MU_PS)
    text = ("; the S-slope of `dEp_grains`/E_p: " +
            "; ".join(f"{mu_p_name(m)} " + ", ".join(f"{pm(s[0], s[1])} (I {g(I)})" for I, s in ratio[m]) for m in MU_PS))
    return ok, text


def size_ratio(laws):
    if not laws.size_runs:
        return ""
    pairs = []
    for r in laws.size_runs:
        twin = next((x for x in laws.runs_of(0.0) if x["S"] == r["S"] and x["I_target"] == r["I_target"]), None)
        if twin and finite(twin.get("dEp")) and finite(r.get("dEp")):
            pairs.append((r["dEp"] / twin["dEp"], r["dEp_grains"] / twin["dEp_grains"]))
    if not pairs:
        return ""
    return (f"`dEp` × {g(min(p[0] for p in pairs), 2)}–{g(max(p[0] for p in pairs), 2)}, "
            f"`dEp_grains` × {g(min(p[1] for p in pairs), 2)}–{g(max(p[1] for p in pairs), 2)} ({len(pairs)} points)")


def mean_dH_by_I(runs):
    """δH's mean over the runs at each target I."""
    by_I = {}
    for r in runs:
        if finite(r.get("dH")):
            by_I.setdefault(r["I_target"], []).append(r["dH"])
    return {i: sum(v) / len(v) for i, v in sorted(by_I.items())}


def wall_control_check(laws):
    """What the seed's wall (docs/results/dH_wall_control.md) says about δH's growth with I:
    (flat, text), flat None when the store is not committed."""
    stores = laws.stores
    if not stores.has("wall_control"):
        return None, ""
    means = mean_dH_by_I([r for c in WALL_CONTROL_SEEDS for r in stores.campaign_runs("wall_control", c)])
    if len(means) < 2:
        return None, ""
    values = list(means.values())
    span = max(values) / min(values)
    ours = laws.dH(0.0)[1].get(100.0)
    gains = []
    for tau, campaign in sorted(WALL_CONTROL_GAINS.items()):
        m = mean_dH_by_I(stores.campaign_runs("wall_control", campaign))
        if len(m) > 1:
            first, last = list(m.values())[0], list(m.values())[-1]
            gains.append(f"× {g(last / first, 2)} at τ_w {g(tau, 2)}")
    stiff = mean_dH_by_I(stores.campaign_runs("wall_control", WALL_CONTROL_STIFF))
    stiff_text = ""
    if len(stiff) > 1:
        first, last = list(stiff.values())[0], list(stiff.values())[-1]
        stiff_text = (f"; at S 1000 the same wall's δH changes × {g(last / first, 2)} from I {g(min(stiff), 2)} to "
                      f"{g(max(stiff), 2)} ({g(min(stiff.values()), 2)}–{g(max(stiff.values()), 2)} d), so it "
                      "depends on S at high I")
    low, high = min(means), max(means)
    # flat: within the factor 1.5 the N 2000 check calls no growth
    flat = span < 1.5
    text = (f"the wall's control: under the seed's wall (`wall_control` pressure_feedback, no inertia, its default "
            f"gain; the same S 100 cell, {len(WALL_CONTROL_SEEDS)} seeds) δH is {g(min(values), 2)}–{g(max(values), 2)} d "
            f"over I {g(low, 2)}–{g(high, 2)} (max/min {g(span, 2)}), where ours varies × {g(ours, 2)} at S 100; a "
            f"faster or slower feedback changes it from I {g(low, 2)} to {g(high, 2)} by {', '.join(gains)}{stiff_text} "
            "([dH_wall_control.md](dH_wall_control.md)): δH's dependence on I is the pressure control's (its "
            "speed, which the seed does not give), not the layer's alone" +
            (", and its \"≃ 0.1 d\" is larger than this cell's under that wall" if max(values) < 0.1 else ""))
    return flat, text


def dH_row(laws):
    parts = []
    growth_all = []
    for mu_p in MU_PS:
        median, growth, spread, _ = laws.dH(mu_p)
        growth_all += list(growth.values())
        slope = laws.slope_over_I(mu_p, "dH", (1e-5, 1.0), "dH_err")
        parts.append(f"{mu_p_name(mu_p)}: median **{g(median, 2)} d**; grows × {g(min(growth.values()), 2)}–"
                     f"{g(max(growth.values()), 2)} over I at fixed S (d ln δH / d ln I = {pm(slope[0], slope[1])}); "
                     f"max/min over S at fixed I {g(min(spread.values()), 2)}–{g(max(spread.values()), 2)}")
    flat, control = wall_control_check(laws)
    if flat:
        return Row("δH ≈ 0.1 d, independent of S and I",
                   q("δH is found to be independent of both S and I, and is on the order of a fraction of the grain "
                     "size: δH ≃ 0.1 d"),
                   "; ".join(parts), "differs",
                   "size: a fraction of d (the medians beside); independent of I: not under our wall. Not the top wall's "
                   "inertia: a wall 100× heavier or lighter moves δH ×1.2 at most while I moves it ×2–3 "
                   f"([dH_wall_mass.md](dH_wall_mass.md)); {control}; {SizeCheck(laws).dH_grows()[1]} (section "
                   "System size)")
    return Row("δH ≈ 0.1 d, independent of S and I",
               q("δH is found to be independent of both S and I, and is on the order of a fraction of the grain size: "
                 "δH ≃ 0.1 d"),
               "; ".join(parts), "open",
               "size: yes (a fraction of d); independent of I: no. Not the top wall's inertia: a wall 100× heavier "
               "or lighter moves δH ×1.2 at most while I moves it ×2–3 ([dH_wall_mass.md](dH_wall_mass.md), from "
               f"its committed store); {SizeCheck(laws).dH_grows()[1]} (section System size)",
               "the seed's wall, “adjusted at each time-step to keep the confining pressure P constant”, as a wall "
               "mode beside ours (engine work), and the S 100 line again with it (4 runs, "
               f"{cost(laws, [(100.0, I, 0.0) for I in (3e-3, 1e-2, 3e-2, 0.1)])})")


DISPLACEMENT_WINDOWS = ((0.01, "disp_w0p01"), (0.03, "disp_w0p03"), (0.1, "disp_w0p1"))


def displacement_ends(laws):
    """Per snapshot window (strain) and S: where δΓ̇/γ̇ crosses 1 with u_i the instantaneous velocity
    and with u_i each grain's displacement since the previous snapshot over the time between them,
    both over the flow's mean rate (`dGamma_mean_rate`, `dGamma_displacement_mean_rate`; None where
    the ratio stays on one side of 1), and the displacement ratios at I ≤ 3·10⁻³ (its low-I level)."""
    out = []
    for window, name in DISPLACEMENT_WINDOWS:
        if not laws.stores.has(name):
            continue
        runs = [r for r in laws.stores.runs(name) if r["status"] in ("converged", "unconverged")]
        for S in sorted({r["S"] for r in runs}):
            line_runs = [r for r in runs if r["S"] == S]
            out.append((window, S,
                        crossing_of_one([(r["I"], r.get("dGamma_mean_rate")) for r in line_runs]),
                        crossing_of_one([(r["I"], r.get("dGamma_displacement_mean_rate")) for r in line_runs]),
                        [r["dGamma_displacement_mean_rate"] for r in line_runs
                         if r["I_target"] <= 3e-3 and finite(r.get("dGamma_displacement_mean_rate"))]))
    return out


def displacement_text(ends):
    """The sentence of the window experiment, and whether one window reproduces the seed: at every S
    a crossing within a factor 2 of 2·10⁻³ with the ratio clearly above 1 (≥ 1.2) below it, so
    that the crossing is not the noise of a ratio that stays near 1."""
    if not ends:
        return "", False
    parts, reproduces = [], False
    for window in sorted({e[0] for e in ends}):
        at = [e for e in ends if e[0] == window]
        parts.append(f"{window:g} strain apart: " + ", ".join(
            f"{'I* ' + g(d, 2) if d else 'no crossing'} at S {S:g} (level {g(min(low), 2)}–{g(max(low), 2)} at I ≤ 3·10⁻³)"
            for _, S, _, d, low in at if low))
        reproduces = reproduces or all(d and 1e-3 <= d <= 4e-3 and low and max(low) >= 1.2 for _, _, _, d, low in at)
    instantaneous = [e[2] for e in ends if e[2]]
    text = ("not the velocities' time window: with u_i each grain's displacement between snapshots instead of its velocity "
            "“at time t” (`dGamma_displacement_mean_rate`, `sweeps/examples/gamma_displacement*.json`, μp 0) δΓ̇/γ̇ stops "
            "growing as I falls and levels off at a value the window sets, so the end moves from I* "
            + (f"{g(min(instantaneous), 2)}–{g(max(instantaneous), 2)}" if instantaneous else "—")
            + " (instantaneous, the same runs) only to: " + "; ".join(parts)
            + "; no window gives a crossing at 2·10⁻³ with tails (a level above 1) below it")
    return text, reproduces


def tails_row(laws):
    parts, all_crossings = [], []
    for mu_p in MU_PS:
        for label, key in (("κ d", "dGamma"), ("κ 1.5 d", "dGamma_kappa1p5"), ("κ 2 d", "dGamma_kappa2")):
            crossings = [(s, x) for s, x in laws.tails_end(mu_p, key) if x]
            if key == "dGamma":
                all_crossings += [x for _, x in crossings]
            if crossings:
                parts.append(f"{mu_p_name(mu_p)}, {label}: I* {g(min(x for _, x in crossings), 2)}–"
                             f"{g(max(x for _, x in crossings), 2)} over S {g(crossings[0][0])}–{g(crossings[-1][0])}")
    tails = {m: line(laws.A, m, "gamma_tails")["fit"] for m in MU_PS}
    core = [x for m in MU_PS for _, x in laws.core_width_end(m) if x]
    core_text = (f"not the tails inflating the standard deviation: the p.d.f.'s core width (median-based σ_core, "
                 f"which the tails cannot inflate) equals γ̇ at I {g(min(core), 2)}–{g(max(core), 2)}" if core else "")
    mean_rate = [r for r in laws.stores.runs("mean_rate") if r["status"] in ("converged", "unconverged")]
    mean_rate_ends = [(s, crossing_of_one([(r["I"], r.get(key)) for r in mean_rate if r["S"] == s]))
                      for key in ("dGamma", "dGamma_mean_rate") for s in sorted({r["S"] for r in mean_rate})]
    normalisation_text = ("not the normalisation: over the flow's mean rate, every sample in (`dGamma_mean_rate`, the "
                          "seed's “rescaled by γ̇”), δΓ̇ = γ̇ at I " +
                          ", ".join(f"{g(x, 2)} at S {s:g}" for s, x in mean_rate_ends[len(mean_rate_ends) // 2:]) +
                          " against ours (each sample's own rate) " +
                          ", ".join(f"{g(x, 2)}" for s, x in mean_rate_ends[:len(mean_rate_ends) // 2]) +
                          " on the same runs (docs/results/definitions.md)"
                          if mean_rate and all(x for _, x in mean_rate_ends) else "")
    # Under the seed's wall (the δH row's experiment), on the same S 100 cell.
    walled = [r for r in laws.stores.runs("wall_control") if r["status"] in ("converged", "unconverged")]
    wall_end = crossing_of_one([(r["I"], r.get("dGamma")) for r in walled if r["S"] == 100.0]) if walled else None
    wall_text = (f"not the wall: under the seed's wall (`pressure_feedback`, S 100) δΓ̇ = γ̇ at I {g(wall_end, 2)}"
                 if wall_end else "")
    # κ: how far the widest kernel moves the end, at each S where both cross.
    kappa_ratios = [a / b for m in MU_PS for (s, a), (_, b) in zip(laws.tails_end(m, "dGamma"), laws.tails_end(m, "dGamma_kappa2"))
                    if a and b]
    kappa_text = (f"not κ: a kernel twice as wide (`dGamma_kappa2`) moves the end down by × {g(min(kappa_ratios), 2)}–"
                  f"{g(max(kappa_ratios), 2)}" if kappa_ratios else "")
    window_text, window_spans = displacement_text(displacement_ends(laws))
    near = all_crossings and all(1e-3 <= x <= 4e-3 for x in all_crossings)
    flat = all(abs(x - statistics_median(all_crossings)) / statistics_median(all_crossings) < 1 for x in all_crossings)
    return Row("Γ̇ tails end (δΓ̇ = γ̇) at I ≈ 2·10⁻³, independent of S",
               q("when the standard deviation is on the order of the mean: δΓ̇ = γ̇ … this corresponds to a value of "
                 "I around 2·10⁻³, independently of S"),
               "; ".join(parts) + "; the tail-weight line `W(r > 3σ) = 2 W_G`: " +
               "; ".join(f"{mu_p_name(m)} β = {pm(f.get('beta'), f.get('beta_err'))}" for m, f in tails.items()),
               "agrees" if near else "differs" if window_spans else "open",
               (f"test: every crossing within a factor 2 of 2·10⁻³ ({'yes' if near else 'no'}); independent of S "
                f"(every crossing within a factor 2 of their median) ({'yes' if flat else 'no'}). "
                + (f"A snapshot window the seed does not state reproduces its 2·10⁻³: {window_text}. " if window_spans else "")
                + capitalized("; ".join(t for t in (kappa_text, core_text, normalisation_text, wall_text) if t)) +
                f"; {SizeCheck(laws).tails_unchanged()[1]} (section System size)"
                + (f"; {window_text}" if window_text and not window_spans else "")),
               None if window_spans else ("every term of the estimator where ours could differ from the seed's is measured (κ, the normalisation, "
                "the core width against the standard deviation, the velocities' time window; and the cell) and none brings the end within a factor 2 of "
                f"2·10⁻³ (the nearest, the core width, ends at I {g(min(core), 2) if core else '—'}), so the gap is not "
                "in the terms of the estimator compared, nor in the cell or the wall" + (f" (the seed's wall: I {g(wall_end, 2)})" if wall_end else "")
                + ". What remains is the seed's own data: its Fig. 3 p.d.f.s (S 50, 200, 2000; not in its LaTeX source) "
                "read against ours at the same S and I in its cell (N 2000), one run per (S, I) at I 10⁻³ and 10⁻² "
                f"(6 runs, {cost(laws, [(S, I, 0.0) for S in (50.0, 200.0, 2000.0) for I in (1e-3, 1e-2)], grains=2000, height=50)}) "
                "once the figure is digitized"
                if normalisation_text else
                "the one term of the estimator where ours differs from the seed's (docs/results/definitions.md): we "
                "rescale each sample's Γ̇ by that snapshot's bulk rate, which at low I fluctuates by more than its "
                "mean, the seed by the flow's γ̇. Γ̇ over the mean rate on the S 100 and 1000 lines at I 10⁻³–0.03 "
                f"would settle it (8 runs to 6 strain, {cost(laws, [(S, I, 0.0) for S in (100.0, 1000.0) for I in (1e-3, 3e-3, 1e-2, 3e-2)], max_strain=6)})"))


def doubling_row(laws):
    lines = {m: line(laws.A, m, "mu_eq_2muc") for m in MU_PS}
    parts = []
    for m, l in lines.items():
        along_I = [p for p in l["points"] if p.get("along") == "I"]
        if along_I:
            parts.append(f"{mu_p_name(m)}: I* {g(min(p['I'] for p in along_I), 2)}–{g(max(p['I'] for p in along_I), 2)} "
                         f"over S {g(min(p['S'] for p in along_I))}–{g(max(p['S'] for p in along_I))} "
                         f"(β = {pm(l['fit'].get('beta'), l['fit'].get('beta_err'))})")
        else:
            top = max((r["mu"] for r in laws.runs_of(m)), default=math.nan)
            parts.append(f"{mu_p_name(m)}: μ < 2μc at every run (μ ≤ {g(top)} up to I 0.2)")
    frictionless = [p["I"] for p in lines[0.0]["points"] if p.get("along") == "I"]
    # The seed's 8·10⁻² between our two μp: every frictionless crossing below it, none frictional up to I 0.2.
    bracket = frictionless and max(frictionless) < 0.08 and not [p for p in lines[0.4]["points"] if p.get("along") == "I"]
    return Row("μ = 2μc at I ≃ 8·10⁻², independent of S",
               q("also found to be at a constant value of I ≃ 8·10⁻². This line rather corresponds to the typical "
                 "value of I for which μ doubles with respect to μc"),
               "; ".join(parts), "differs" if bracket else "open",
               (f"the line depends on μp, which the seed's sentence does not give: at I ≤ {g(max(frictionless), 2)} for μp 0 and "
                "above I 0.2 for μp 0.4, so the seed's 8·10⁻² lies between our two μp (both lines from the same campaign)"
                if bracket else "test: within a factor 2 of 8·10⁻²"),
               None if bracket else
               f"μp 0.1 at S 100 and 1000, I 0.03 and 0.1 (4 runs, {cost(laws, [(S, I, 0.1) for S in (100.0, 1000.0) for I in (0.03, 0.1)])})")
