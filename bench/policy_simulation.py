"""The refinement policy's stopping criteria on modelled data, for bench/paper_full_refined.py:
the expected (linearised) errors a column's runs would give, with per-run noise measured in the
committed stores, and the policy's rules that add runs while an error exceeds its target's.

Noise (NoiseModel): per statistic (mu, dZ_bulk, the relative error of I) and per mu_p (0, 0.4),
ln(sigma sqrt(N m)) = b0 + b1 ln I + b2 ln S fitted by least squares over the N 500 runs of
validation_e11 and its two low-I companions (m the measuring strain, strain - measuring start),
then sigma = exp(...) / sqrt(N m) at N and at the measuring strain `granular plan` gives the run
(its strain - transient_strain, on its stopping statistics and rel_tol). gamma_tails' g error is
the relative weight error of the tail, median over the runs bracketing its measured crossings,
scaled the same way. No draws: the estimate is deterministic. Standard library only (the linear
algebra is a few parameters' normal equations).

The rules copied (C++ is the reference; keep in step):
  - fits (analysis/refinement_steps.cpp error_step, more_strain_at_bound): while the error of the
    fitted parameter (the linearised covariance of the weighted least squares of
    analysis/power_laws.cpp fit_offset_power_law, y = c_g + a I^p, no chi2 scaling: a model
    fitted to itself) exceeds the tolerance, a run at the column's lowest I / sqrt(10) within
    bounds.I; at the bound, the same I again with half its run's rel_tol, to 0.0025, unless that
    run reached its max_strain (a sign-stopped run there converged: it does not), and then the
    column's lowest run that reached its max_strain goes on to more strain
    (refinement_steps.cpp more_strain_for_fit; refined_columns.more_strain_for_fit);
  - a located crossing (analysis/crossovers.cpp locate_crossing, refinement_steps.cpp
    crossing_step): sigma_u from the bracketing runs' g errors (and a common error) or the
    bracket's resolution, with their own ln I errors in quadrature; met at sigma_u <= precision;
    else a secant step clamped to the bracket's middle half, or a bisection where the error is
    the bracket's or the difference of g is under 2 sigma; stalled once the bracket is narrower
    than the precision;
  - a crossing not yet bracketed (refinement_steps.cpp extend, refinement_extension.cpp): a run
    1.25 x past the zero predicted beyond the end nearer g = 0 (the line's shape, else the end's
    slope, else the chord), a factor 2..10; stalled at the bound, and where g at that end is at
    zero within 2 sigma and so flat toward its neighbour that sigma_g / (sqrt 2 x the steepest
    slope the two runs allow, theirs + 2 sigma) exceeds the precision (best_precision_beyond).
  - a crossing stalled on its runs' noise (either stall above; refinement_steps.cpp
    more_strain_on_run): the noisiest run goes on to a larger max_strain, but only a run that
    ended at its max_strain (unconverged); one that converged cannot go on and the column stays
    stalled. The model's noise stalls are all gamma_tails', whose runs stop on I and converge
    (about 8 of 50 strain at I 0.1-0.2), so refined_columns.line_runs checks that and refuses
    to go on quietly where a run would be continued: the model does not price more strain.
"""
import math
import statistics

SQRT10 = math.sqrt(10)
SAME_RUN = 5e-3  # analysis/refinement_steps.hpp kSameRun
FINEST_REL_TOL = 0.0025  # refinement_steps.cpp kFinestRelTol
W_GAUSS = math.erfc(3 / math.sqrt(2))  # the Gaussian's weight beyond 3 sigma (gamma_tails' g)
MEASURING_STATUSES = ("converged", "unconverged")


def inverse(matrix):
    """Gauss-Jordan with partial pivoting; None where singular."""
    n = len(matrix)
    a = [list(row) + [1.0 if i == j else 0.0 for j in range(n)] for i, row in enumerate(matrix)]
    for col in range(n):
        pivot = max(range(col, n), key=lambda r: abs(a[r][col]))
        if abs(a[pivot][col]) < 1e-300:
            return None
        a[col], a[pivot] = a[pivot], a[col]
        scale = a[col][col]
        a[col] = [v / scale for v in a[col]]
        for r in range(n):
            if r != col and a[r][col] != 0:
                factor = a[r][col]
                a[r] = [v - factor * w for v, w in zip(a[r], a[col])]
    return [row[n:] for row in a]


def normal_matrix(rows, weights):
    """J^T W J."""
    k = len(rows[0])
    return [[sum(w * row[i] * row[j] for row, w in zip(rows, weights)) for j in range(k)] for i in range(k)]


def least_squares(rows, y):
    """Ordinary least squares coefficients."""
    inv = inverse(normal_matrix(rows, [1.0] * len(rows)))
    k = len(rows[0])
    rhs = [sum(row[i] * v for row, v in zip(rows, y)) for i in range(k)]
    return [sum(inv[i][j] * rhs[j] for j in range(k)) for i in range(k)]


def round3(I):
    return float(f"{I:.3g}")


def group_of(mu_p):
    """A mu_p the validation did not run follows the nearer of the two it did (0, 0.4)."""
    return 0.0 if mu_p < 0.1 else 0.4


def measuring_strain(run):
    return run["strain"] - (run.get("measuring_start_strain") or 0)


class NoiseModel:
    """sigma of a run's statistic at (mu_p, S, I, N, measuring strain)."""

    def __init__(self, runs, analyse):
        self.laws, self.n_runs = {}, {}
        for group in (0.0, 0.4):
            of = [r for r in runs if r["mu_p"] == group and r["status"] in MEASURING_STATUSES
                  and r.get("mu_err") and r.get("dZ_bulk_err") and r.get("I_err") and measuring_strain(r) > 0]
            self.n_runs[group] = len(of)
            for name, sigma in (("mu", lambda r: r["mu_err"]), ("dZ_bulk", lambda r: r["dZ_bulk_err"]),
                                ("I", lambda r: r["I_err"] / r["I"])):
                X = [[1, math.log(r["I"]), math.log(r["S"])] for r in of]
                y = [math.log(sigma(r) * math.sqrt(r["grains"] * measuring_strain(r))) for r in of]
                self.laws[(group, name)] = tuple(least_squares(X, y))
            self.laws[(group, "tails")] = self._tails(analyse, group, runs)

    @staticmethod
    def _tails(analyse, group, runs):
        """(median normalised g error, median |dg/dln I|) over the runs bracketing gamma_tails'
        measured crossings."""
        fits = next(f for f in analyse["fits"]["by_mu_p"] if f["mu_p"] == group)
        lines = next(c for c in analyse["crossovers"]["by_mu_p"] if c["mu_p"] == group)["lines"]
        line = next(L for L in lines if L["name"] == "gamma_tails")
        strain = {(r["S"], round3(r["I"])): (r["grains"], measuring_strain(r)) for r in runs if r["mu_p"] == group}
        errors, slopes = [], []
        for p in (p for p in line["points"] if p["along"] == "I"):
            ends = []
            for I in (p["I_below"], p["I_above"]):
                g = next((x for x in fits["gamma_pdf"] if x["S"] == p["S"] and abs(x["I"] / I - 1) < 1e-6), None)
                w = g and g["tail_weight"]
                if not w or not w.get("weight_err") or (p["S"], round3(I)) not in strain:
                    break
                N, m = strain[(p["S"], round3(I))]
                errors.append(w["weight_err"] / w["weight"] * math.sqrt(N * m))
                ends.append((math.log(I), math.log(w["weight"] / W_GAUSS) - math.log(2)))
            if len(ends) == 2:
                slopes.append(abs((ends[1][1] - ends[0][1]) / (ends[1][0] - ends[0][0])))
        return statistics.median(errors), statistics.median(slopes), len(errors)

    def sigma(self, name, mu_p, S, I, grains, strain):
        group = group_of(mu_p)
        if name == "tails":
            return self.laws[(group, "tails")][0] / math.sqrt(grains * strain)
        b0, b1, b2 = self.laws[(group, name)]
        return math.exp(b0 + b1 * math.log(I) + b2 * math.log(S)) / math.sqrt(grains * strain)

    def check(self, runs):
        """Measured / predicted sigma on other runs (the N 2000 stores): the median per statistic."""
        ratios = {"mu": [], "dZ_bulk": [], "I": []}
        for r in runs:
            if r["status"] not in MEASURING_STATUSES or not r.get("mu_err") or measuring_strain(r) <= 0:
                continue
            for name, value in (("mu", r["mu_err"]), ("dZ_bulk", r["dZ_bulk_err"]), ("I", r["I_err"] / r["I"])):
                model = self.sigma(name, r["mu_p"], r["S"], r["I"], r["grains"], measuring_strain(r))
                ratios[name].append(value / model)
        return {k: dict(median=statistics.median(v), min=float(min(v)), max=float(max(v)), runs=len(v))
                for k, v in ratios.items() if v}


# ---- the fits' expected errors ----

def offset_power_law_errors(groups, amplitude, exponent):
    """Errors of (offsets..., a, p) of y = c_g + a x^p fitted by weighted least squares to points
    on the model: groups = [[(x, sigma), ...] per offset]; the inverse of J^T W J (power_laws.cpp's
    parametrisation, theta = ln p, whose error times p is p's). None where the fit would refuse."""
    rows, weights = [], []
    n_groups = len(groups)
    for g, points in enumerate(groups):
        for x, sigma in points:
            power = x ** exponent
            row = [0.0] * n_groups + [power, amplitude * power * math.log(x) * exponent]
            row[g] = 1.0
            rows.append(row)
            weights.append(1 / sigma ** 2)
    xs = {round3(x) for points in groups for x, _ in points}
    if len(rows) < n_groups + 3 or len(xs) < 3:
        return None
    covariance = inverse(normal_matrix(rows, weights))
    if covariance is None:
        return None
    errors = [math.sqrt(max(covariance[i][i], 0.0)) for i in range(len(covariance))]
    return errors[:n_groups], errors[n_groups], exponent * errors[n_groups + 1]


# ---- a located crossing's expected error (analysis/crossovers.cpp locate_crossing) ----

def parabola_minus_chord(u1, g1, u2, g2, u3, g3, u_chord):
    """|zero of the parabola through three runs - the chord's zero| in ln I, the zero taken in the
    bracket [u1, u2] (analysis/crossovers.cpp parabola_minus_chord)."""
    s12, s23 = (g2 - g1) / (u2 - u1), (g3 - g2) / (u3 - u2)
    c = (s23 - s12) / (u3 - u1)
    g = lambda x: g1 + x * (s12 + c * (x - (u2 - u1)))
    a, b = 0.0, u2 - u1
    for _ in range(60):
        m = 0.5 * (a + b)
        if (g(a) < 0) == (g(m) < 0):
            a = m
        else:
            b = m
    return abs(u1 + 0.5 * (a + b) - u_chord)


def interpolation_error(samples, k, u_chord):
    """The larger of the two sides' parabola_minus_chord for the bracket (k, k + 1), each side's
    third run the nearest at least half the bracket's width beyond it (crossovers.cpp)."""
    u1, u2 = math.log(samples[k][0]), math.log(samples[k + 1][0])
    half = (u2 - u1) / 2
    below = next((j for j in range(k - 1, -1, -1) if u1 - math.log(samples[j][0]) >= half), None)
    above = next((j for j in range(k + 2, len(samples)) if math.log(samples[j][0]) - u2 >= half), None)
    return max([parabola_minus_chord(u1, samples[k][1], u2, samples[k + 1][1],
                                     math.log(samples[j][0]), samples[j][1], u_chord)
                for j in (below, above) if j is not None] or [0.0])


def locate(samples, common_error=0.0):
    """samples: [(I, g, g_error, I_rel_error)] ascending in I. None without a sign change, else
    dict(I, sigma_u, below, above, bisect)."""
    changes = [k for k in range(len(samples) - 1) if (samples[k][1] < 0) != (samples[k + 1][1] < 0)]
    if not changes:
        return None
    (I1, g1, s1, e1), (I2, g2, s2, e2) = samples[changes[0]], samples[changes[0] + 1]
    u1, u2 = math.log(I1), math.log(I2)
    delta, d = u2 - u1, g1 - g2
    u_star = u1 + g1 * delta / d
    propagated = s1 > 0 and s2 > 0
    if propagated:
        sigma_u = math.sqrt(delta ** 2 / d ** 4 * (g2 ** 2 * s1 ** 2 + g1 ** 2 * s2 ** 2)
                            + (delta / d) ** 2 * common_error ** 2)
    else:
        sigma_u = delta / math.sqrt(12)
    poorly = propagated and abs(d) < 2 * math.hypot(s1, s2)
    if poorly:
        sigma_u = max(sigma_u, delta / math.sqrt(12))
    t = min(max(g1 / d, 0.0), 1.0)
    sigma_u = math.hypot(sigma_u, math.hypot((1 - t) * e1, t * e2))
    sigma_u = math.hypot(sigma_u, interpolation_error(samples, changes[0], u_star))
    if len(changes) > 1:
        sigma_u = max(sigma_u, (math.log(samples[changes[-1] + 1][0]) - u1) / math.sqrt(12))
    return dict(I=math.exp(u_star), sigma_u=sigma_u, below=I1, above=I2, bisect=poorly or not propagated,
                t=t, epsilon_below=e1, epsilon_above=e2)


def narrowing_step(found, precision, lo, hi, existing):
    """crossing_step once located: (I to add, why) or (None, "met"/"stalled: ...")."""
    if found["sigma_u"] <= precision:
        return None, "met"
    a, b = math.log(found["below"]), math.log(found["above"])
    width = b - a
    if width <= precision:
        return None, "stalled: bracket narrower than the precision (the runs' noise)"
    u = 0.5 * (a + b) if found["bisect"] else min(max(math.log(found["I"]), a + 0.25 * width), b - 0.25 * width)
    # The bracket's runs' measured-I noise: a run added at u pairs with the run on I*'s side and
    # leaves e_near e_new / (e_near (+) e_new) at best, e_new interpolated in ln I to u
    e1, e2 = found["epsilon_below"], found["epsilon_above"]
    if e1 > 0 and e2 > 0:
        x = (u - a) / width
        e_new = math.exp((1 - x) * math.log(e1) + x * math.log(e2))
        e_near = e1 if found["t"] < 0.5 else e2
        if e_near * e_new / math.hypot(e_near, e_new) > precision:
            return None, "stalled: the measured I's noise sets the error"
    I = round3(min(max(math.exp(u), lo), hi))
    if any(abs(I - e) <= SAME_RUN * max(I, e) for e in existing):
        return None, "stalled: would repeat a run"
    return I, "bisect" if found["bisect"] else "secant"


# ---- a fit's step (refinement_steps.cpp error_step, more_strain_at_bound) ----

def fit_step(error, tolerance, runs, lo, max_strain):
    """runs: [(I, rel_tol, strain)] of the column. (I, rel_tol) to add, or (None, why)."""
    if error is not None and error <= tolerance:
        return None, "met"
    lowest = min(I for I, _, _ in runs)
    if lowest <= lo * (1 + SAME_RUN):
        there = [(rel_tol, strain) for I, rel_tol, strain in runs if abs(I - lowest) <= SAME_RUN * lowest]
        rel_tol, strain = min(there)
        if strain >= max_strain * (1 - 1e-9):
            return None, "stalled at the bound: its run there reached max_strain"
        if rel_tol / 2 < FINEST_REL_TOL * (1 - 1e-9):
            return None, "stalled at the bound: rel_tol 0.0025 already"
        return (lowest, rel_tol / 2), "the same I again, half the rel_tol"
    I = round3(max(lowest / SQRT10, lo))
    if any(abs(I - e) <= SAME_RUN * max(I, e) for e, _, _ in runs):
        return None, "stalled: would repeat a run"
    return (I, None), "a lower I"


# ---- a crossing not yet bracketed (refinement_steps.cpp extend, refinement_extension.cpp) ----

def zero_through(end, g_end, other, g_other, gamma):
    """ln(I_zero / I_end) on the straight line through two runs in tau = ((I/I_end)^gamma - 1)/gamma
    (ln(I/I_end) at gamma 0), as analysis/refinement_extension.cpp; None where they give no zero."""
    ratio = other / end
    tau = (ratio ** gamma - 1) / gamma if gamma > 0 else math.log(ratio)
    if tau == 0 or g_other == g_end:
        return None
    tau_zero = -g_end * tau / (g_other - g_end)
    if gamma == 0:
        return tau_zero
    power_at_zero = 1 + gamma * tau_zero
    return math.log(power_at_zero) / gamma if power_at_zero > 0 else None


def best_precision_beyond(end, neighbour):
    """The best relative precision in I* a crossing beyond the column's end could be located to,
    where g is at zero within 2 sigma there: sigma_g / (sqrt 2 x the steepest slope in ln I the end
    run and its neighbour allow, their slope + 2 sigma of it) (refinement_steps.cpp
    best_precision_beyond). end, neighbour: (I, g, g_error); None where the end is not at zero
    within its noise or a run has no error."""
    (I_end, g_end, s_end), (I_next, g_next, s_next) = end, neighbour
    if not (s_end > 0 and s_next > 0) or abs(g_end) > 2 * s_end:
        return None
    steepest = (abs(g_next - g_end) + 2 * math.hypot(s_end, s_next)) / abs(math.log(I_next / I_end))
    return s_end / (math.sqrt(2) * steepest)


def extension_step(column, g, lo, hi, rule, shape_gamma, samples=None, precision=None):
    """The run past the end with the smaller |g| while g has one sign over the column: 1.25 x past
    the zero predicted there (a factor 2..10, within the bounds): on the line's shape
    g = A((I/I*)^shape_gamma - 1) through the end run and its neighbour (shape_gamma None: no
    shape), else on the straight line in ln I through those two runs, else on the chord through
    the column's two end runs. `rule` "chord": the chord always. `samples`: the column's runs as
    refined_columns.line_samples models them, (I, g, g_error, ...), g at its scale with its
    errors (`g` is up to a scale, without errors): for the stall where g is flat at zero within
    its noise. Returns (I to add, "extend") or (None, why it stalls)."""
    go_down = abs(g[0]) < abs(g[-1])
    e, n, o = (0, 1, -1) if go_down else (-1, -2, 0)  # the end, its neighbour, the other end
    rules = [(o, 0.0)] if rule == "chord" else [(n, 0.0), (o, 0.0)]
    if shape_gamma is not None and rule != "chord":
        rules.insert(0, (n, shape_gamma))
    distance = math.log(SQRT10)
    for through, gamma in rules:
        to_zero = zero_through(column[e], g[e], column[through], g[through], gamma)
        if to_zero is not None and to_zero != 0 and (to_zero < 0) == go_down:
            distance = 1.25 * abs(to_zero)
            break
    distance = min(max(distance, math.log(2)), math.log(10))
    end = column[e]
    if abs(math.log(end / (lo if go_down else hi))) < SAME_RUN:
        return None, "stalled at the bound"
    best = samples and best_precision_beyond(samples[e][:3], samples[n][:3])
    if best and best > precision:
        return None, f"stalled at zero within its noise: flat toward its neighbour, +-{100 * best:.3g} % at best"
    edge = lo if go_down else hi
    nxt = min(max(end * math.exp(-distance if go_down else distance), lo), hi)
    # within 25 % of the bound: to the bound (refinement_steps.cpp)
    if abs(math.log(nxt / edge)) < math.log(1.25):
        nxt = edge
    return round3(nxt), "extend"


def replica_check(analyse, runs):
    """The copies above against analysis on the committed runs themselves: per-S dZ0 and mu_c
    errors (the covariance times sqrt(max(1, chi2/dof)), as analysis scales it) and the isostatic
    crossings' errors, over the columns where analysis used every run with a result (it leaves
    some out). Returns {what: (columns compared, the largest relative difference)}."""
    out = {}
    usable = lambda r: r["status"] in MEASURING_STATUSES + ("overlap_bound",) and r.get("dZ_bulk") is not None
    for fits, lines in zip(analyse["fits"]["by_mu_p"], analyse["crossovers"]["by_mu_p"]):
        of = [r for r in runs if r["mu_p"] == fits["mu_p"] and usable(r)]
        for what, per_S, value, amplitude, exponent, error in (
                ("dZ0", fits["dZ_I"]["per_S"], "dZ_bulk_err", "c", "gamma", "dZ0_err"),
                ("mu_c", fits["mu_I"]["per_S"], "mu_err", "a", "alpha", "mu_c_err")):
            for fit in per_S:
                at = [r for r in of if r["S"] == fit["S"]]
                if fit["insufficient_data"] or len(at) != fit["n"]:
                    continue
                e = offset_power_law_errors([[(r["I"], r[value]) for r in at]], fit[amplitude], fit[exponent])
                simulated = e[0][0] * math.sqrt(max(1.0, fit["chi2_dof"]))
                n, worst = out.get(what, (0, 0.0))
                out[what] = (n + 1, max(worst, abs(simulated / fit[error] - 1)))
        line = next(L for L in lines["lines"] if L["name"] == "isostatic")
        for p in (p for p in line["points"] if p["along"] == "I"):
            at = sorted((r for r in of if r["S"] == p["S"]), key=lambda r: r["I"])
            found = locate([(r["I"], r["dZ_bulk"], r["dZ_bulk_err"], r["I_err"] / r["I"]) for r in at])
            if not found or abs(found["I"] / p["I"] - 1) > 1e-6:
                continue  # analysis left a run out there
            n, worst = out.get("isostatic I*", (0, 0.0))
            out["isostatic I*"] = (n + 1, max(worst, abs(found["sigma_u"] / (p["I_err"] / p["I"]) - 1)))
    return out
