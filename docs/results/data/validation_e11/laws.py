"""One row per law of the seed: its sentence, our value ± error from the committed stores, the
verdict by the page's rule (values.TWO_SIGMA) and the experiment behind it. Every number comes
from `granular analyse` / `granular export` on the committed stores (stores.py)."""
import math
import statistics

from stores import N2000, N500, by_mu_p, finite, line, usable_runs
from values import crossing_of_one, g, log_slope, line_fit, pm, sigmas, weighted_mean, within

MU_PS = (0.0, 0.4)


def mu_p_name(mu_p):
    return f"μp {mu_p:g}"


def fitted(rows, key):
    """(S, value, error) of the per-S fits that have one."""
    return [(r["S"], r[key], r[key + "_err"]) for r in rows
            if not r.get("insufficient_data") and finite(r.get(key)) and finite(r.get(key + "_err"))]


def list_per_S(points, digits=3):
    return ", ".join(f"{pm(v, e, digits)} (S {s:g})" for s, v, e in points)


class Row:
    """verdict: "agrees", "differs" (why names the experiment that shows the cause) or "open"
    (settle: the experiment that would decide it, and its cost)."""

    def __init__(self, law, seed, ours, verdict, why, settle=None):
        self.law, self.seed, self.ours, self.verdict, self.why, self.settle = law, seed, ours, verdict, why, settle


class Laws:
    """The analyses every row reads, computed once."""

    def __init__(self, stores):
        self.stores = stores
        self.A = stores.analysis()  # the validation campaign joined with the stiff corner and low I
        self.validation_only = stores.analysis(("validation",))
        self.runs = [r for name in N500 for r in usable_runs(stores, name, self.A)]
        # The N 2000 cell (the seed's N) on its own.
        self.size = stores.analysis(N2000) if stores.has("size") else None
        self.size_runs = [r for name in N2000 for r in usable_runs(stores, name, self.size)] if self.size else []
        # The isostatic line located by refinement (issue 25), each crossing to its precision.
        self.refined = stores.analysis(("refined", "refined_stiff"), gamma=False) if stores.has("refined") else None

    def reading(self, name):
        return self.stores.analysis(reading=name)

    def fits(self, mu_p, analysis=None):
        return by_mu_p(analysis or self.A, "fits", mu_p)

    def runs_of(self, mu_p, runs=None):
        return [r for r in (self.runs if runs is None else runs) if abs(r["mu_p"] - mu_p) < 1e-12]

    # ---- μ(I) ---------------------------------------------------------------------------------
    def alpha(self, mu_p, paper):
        collapse = self.fits(mu_p)["mu_I"]["collapse"]
        per_S = fitted(self.fits(mu_p)["mu_I"]["per_S"], "alpha")
        agreeing = [s for s, v, e in per_S if within(v, e, paper)]
        narrow = self.fits(mu_p, self.stores.analysis(I_range=(1e-3, 0.1)))["mu_I"]["collapse"]
        ours = (f"collapse **{pm(collapse['alpha'], collapse['alpha_err'])}** ({collapse['n']} runs, "
                f"χ²/dof {g(collapse['chi2_dof'], 2)}); per S {list_per_S(per_S)}; over I 10⁻³–0.1 only "
                f"{pm(narrow['alpha'], narrow['alpha_err'])}")
        s = sigmas(collapse["alpha"], collapse["alpha_err"], paper)
        verdict = "agrees" if s <= 2 else "differs"
        why = (f"{s:.1f}σ; per S within 2σ at S {', '.join(f'{x:g}' for x in agreeing) or 'none'} of "
               f"{len(per_S)}; over I 10⁻³–0.1 {sigmas(narrow['alpha'], narrow['alpha_err'], paper):.1f}σ")
        return collapse, narrow, per_S, verdict, why

    def mu_c(self, mu_p):
        """μc per S from the collapse, the rise at small S and the step above S 10³."""
        rows = [(r["S"], r["mu_c"], r["mu_c_err"]) for r in self.fits(mu_p)["mu_I"]["collapse"]["mu_c_by_S"]]
        by_S = {s: (v, e) for s, v, e in rows}

        def step(a, b):
            if a not in by_S or b not in by_S:
                return None
            (va, ea), (vb, eb) = by_S[a], by_S[b]
            return vb - va, math.hypot(ea, eb)

        return rows, step(20.0, 100.0), step(1000.0, 10000.0), step(500.0, 1000.0)

    # ---- φ --------------------------------------------------------------------------------------
    def phi_exponents(self, mu_p, analysis=None):
        per_S = fitted(self.fits(mu_p, analysis)["phi_I"]["per_S"], "beta")
        return per_S, weighted_mean([v for _, v, _ in per_S], [e for _, _, e in per_S])

    # ---- δZ -------------------------------------------------------------------------------------
    def dZ(self, mu_p, analysis=None):
        group = self.fits(mu_p, analysis)["dZ_I"]
        per_S = [r for r in group["per_S"] if not r.get("insufficient_data")]
        gammas = fitted(per_S, "gamma")
        # γ against log10 S: the seed's "increases slightly but systematically with S" is a
        # positive slope. S values whose δZ0 error exceeds |δZ0| are left out (an unconstrained
        # plateau trades γ against δZ0).
        constrained = [(s, v, e) for (s, v, e), r in zip(gammas, per_S) if abs(r["dZ0_err"]) < abs(r["dZ0"])]
        trend = line_fit([math.log10(s) for s, _, _ in constrained], [v for _, v, _ in constrained],
                         [e for _, _, e in constrained])
        return group, per_S, gammas, constrained, trend

    def measured_negative(self, mu_p, key="dZ_bulk"):
        """S values where some run measured δZ below zero by more than 2σ, and the most
        negative such run at each."""
        found = {}
        for r in self.runs_of(mu_p):
            v, e = r.get(key), r.get(key + "_err")
            if finite(v) and finite(e) and v + 2 * e < 0:
                if r["S"] not in found or v < found[r["S"]][0]:
                    found[r["S"]] = (v, e, r["I"])
        return dict(sorted(found.items()))

    # ---- energies -------------------------------------------------------------------------------
    def slope_over_S(self, mu_p, key, I_target, error_key=None, runs=None):
        """d ln X / d ln S over the runs at one target I."""
        points = [(r["S"], r.get(key), r.get(error_key) if error_key else None)
                  for r in self.runs_of(mu_p, runs) if abs(r["I_target"] - I_target) < 1e-12]
        return log_slope(points)

    def ratio_slope_over_S(self, mu_p, numerator, denominator, I_target):
        """d ln(X/Y) / d ln S over the runs at one target I (the fit's scatter sets its error)."""
        points = [(r["S"], r[numerator] / r[denominator], None) for r in self.runs_of(mu_p)
                  if abs(r["I_target"] - I_target) < 1e-12 and finite(r.get(numerator)) and finite(r.get(denominator))
                  and r[denominator] > 0]
        return log_slope(points)

    def slope_over_I(self, mu_p, key, I_range, error_key=None):
        points = [(r["I"], r.get(key), r.get(error_key) if error_key else None)
                  for r in self.runs_of(mu_p) if I_range[0] <= r["I_target"] <= I_range[1]]
        return log_slope(points)

    def targets(self, mu_p):
        return sorted({r["I_target"] for r in self.runs_of(mu_p)})

    # ---- δΓ̇ ------------------------------------------------------------------------------------
    def tails_end(self, mu_p, key, runs=None):
        """Per S, the I where δΓ̇/γ̇ (key) crosses 1: the seed's "δΓ̇ = γ̇"."""
        runs = self.runs_of(mu_p, runs)
        S_values = sorted({r["S"] for r in runs})
        return [(s, crossing_of_one([(r["I"], r.get(key)) for r in runs if r["S"] == s])) for s in S_values]

    def core_width_end(self, mu_p):
        """Per S, the I where the p.d.f.'s core width σ_core (median(|Γ̇ − γ̇|/γ̇)/0.6745, which
        the tails cannot inflate; /fits gamma_pdf tail_weight) crosses 1."""
        rows = [(r["S"], r["I"], r["tail_weight"].get("sigma_core")) for r in self.fits(mu_p)["gamma_pdf"]
                if r.get("tail_weight", {}).get("measured")]
        return [(s, crossing_of_one([(I, w) for S, I, w in rows if S == s])) for s in sorted({r[0] for r in rows})]

    # ---- δH -------------------------------------------------------------------------------------
    def dH(self, mu_p):
        runs = [r for r in self.runs_of(mu_p) if finite(r.get("dH"))]
        by_S = {}
        for r in runs:
            by_S.setdefault(r["S"], []).append((r["I_target"], r["dH"]))
        growth = {s: max(v for _, v in rows) / min(v for _, v in rows) for s, rows in by_S.items() if len(rows) > 1}
        by_I = {}
        for r in runs:
            by_I.setdefault(r["I_target"], []).append(r["dH"])
        spread_over_S = {i: max(v) / min(v) for i, v in by_I.items() if len(v) > 1}
        return statistics.median(r["dH"] for r in runs), growth, spread_over_S, runs


def same_within(a, b, k=2.0):
    """Two (value, error) within k combined σ of each other."""
    return finite(a[0]) and finite(b[0]) and abs(a[0] - b[0]) <= k * math.hypot(a[1], b[1])


class SizeCheck:
    """What the N 2000 cell says about a row: each method returns (holds, text), holds None when
    the N 2000 store has nothing to say."""

    def __init__(self, laws):
        self.laws = laws

    def _per_S(self, part, key):
        if not self.laws.size:
            return {}, {}
        large = {s: (v, e) for s, v, e in fitted(by_mu_p(self.laws.size, "fits", 0.0)[part]["per_S"], key)}
        small = {s: (v, e) for s, v, e in fitted(by_mu_p(self.laws.A, "fits", 0.0)[part]["per_S"], key)}
        return small, large

    def fit_unchanged(self, part, key, name):
        small, large = self._per_S(part, key)
        common = sorted(set(small) & set(large))
        if not common:
            return None, "N 2000 not measured"
        same = all(same_within(small[s], large[s]) for s in common)
        values = ", ".join(f"{pm(*large[s])} at S {s:g} (N 500 {pm(*small[s])})" for s in common)
        return same, (f"at N 2000 {name} = {values}, within 2σ of N 500's at every S" if same else
                      f"the cell matters: at N 2000 {name} = {values}")

    def dH_grows(self):
        runs = self.laws.size_runs
        by_S = {}
        for r in runs:
            if finite(r.get("dH")):
                by_S.setdefault(r["S"], []).append(r["dH"])
        growth = {s: max(v) / min(v) for s, v in by_S.items() if len(v) > 2}
        if not growth:
            return None, "N 2000 not measured"
        grows = all(x >= 1.5 for x in growth.values())
        text = ", ".join(f"× {g(x, 2)} at S {s:g}" for s, x in sorted(growth.items()))
        return grows, (f"not the cell: at N 2000 δH grows over I too ({text})" if grows else
                       f"at N 2000 δH varies over I by {text} only")

    def tails_unchanged(self):
        if not self.laws.size_runs:
            return None, "N 2000 not measured"
        large = dict(self.laws.tails_end(0.0, "dGamma", runs=self.laws.size_runs))
        small = dict(self.laws.tails_end(0.0, "dGamma"))
        common = [s for s in sorted(large) if large[s] and small.get(s)]
        if not common:
            return None, "N 2000 not measured"
        same = all(0.67 <= large[s] / small[s] <= 1.5 for s in common)
        text = ", ".join(f"I* {g(large[s], 2)} at S {s:g} (N 500 {g(small[s], 2)})" for s in common)
        return same, (f"not the cell: at N 2000 {text}, within 1.5×" if same else f"the cell moves it: at N 2000 {text}")
