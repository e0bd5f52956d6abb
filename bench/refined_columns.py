"""The runs the refinement policy adds to one column of sweeps/examples/paper_full_refined.json,
for bench/paper_full_refined.py: the policy's rules (bench/policy_simulation.py) on a model of the
column's data. The model's values are the laws `granular analyse` fits on the committed stores
(the lines' expected I*(S) and g shapes, mu = mu_c + a I^alpha of the collapse fit, dZ_bulk =
dZ0 + c I^gamma with -dZ0 the power law in S and c, gamma the per-S fits' trend in ln S); its
errors are NoiseModel's at the strain `granular plan` gives each run."""
import copy
import math
import os
import re
import statistics

import peers
import policy_simulation as policy
from policy_simulation import SQRT10, group_of, round3


def g_model(line, I, I_star, shape):
    """The compared quantity g of a line near its crossing, up to a scale (which the policy's
    extension and secant steps do not see). isostatic: dZ_bulk = -dZ0 ((I/I*)^p - 1), convex in
    ln I and flat toward its plateau at low I (p fitted on the committed stores, isostatic_shape);
    the others: ln(I/I*), as their g are logarithms (ln(dEk/dEp), ...; those measured are about
    straight in ln I)."""
    return (I / I_star) ** shape - 1 if line == "isostatic" else math.log(I / I_star)


def default_more_strain_factor():
    """sched/refine_spec.hpp kDefaultMoreStrainFactor."""
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "sched", "refine_spec.hpp")) as f:
        return float(re.search(r"kDefaultMoreStrainFactor = ([0-9.]+);", f.read()).group(1))


class Context:
    """What the simulation reads: the noise model, the fitted laws, plan's strains."""

    def __init__(self, refined, joined, runs, grid_plan, stats, shape, of_precision=None, noise_scale=1.0,
                 dZ_shape="per-S fits", misfit=None):
        self.noise = policy.NoiseModel(runs, joined)
        self.joined, self.runs = joined, runs
        # None: the laws fit the runs (chi2/dof 1, the analysis's error scale 1); "relative": the
        # committed fit's chi2/dof at the nearest S (N 500) scales the error, as analysis does;
        # "absolute": that misfit keeps its size while the noise shrinks to N 2000's
        self.misfit = misfit
        self.misfit_noise_ratio = refined["system"]["grains"] * refined["convergence"]["max_strain"] / (
            500 * statistics.median(policy.measuring_strain(r) for r in runs if r["grains"] == 500))
        self.shape = shape  # the isostatic shape p measured: dZ_bulk's slope at I* is depth x p
        self.noise_scale, self.dZ_shape, self.stats = noise_scale, dZ_shape, stats
        self.grains = refined["system"]["grains"]
        self.max_strain = refined["convergence"]["max_strain"]
        # refine.max_strain, the most strain a run is taken on to; absent: sched::kDefaultMoreStrainFactor
        # times the sweep's (read from the header, so that the script and the C++ stay in step)
        self.more_strain_cap = refined.get("refine", {}).get("max_strain", default_more_strain_factor() * self.max_strain)
        self.rel_tol = refined["convergence"]["rel_tol"]  # the sweep's
        self.of_precision = of_precision or {}  # sched::kTargetRelTol
        self.base = {k: refined[k] for k in ("system", "convergence", "measure")}
        self.tables = {}
        self.grid = {(r["mu_p"], r["S"], round3(r["I"])): (r["strain"], r["transient_strain"])
                     for r in grid_plan["per_run"]}
        self.laws = {}
        for fits in joined["fits"]["by_mu_p"]:
            collapse, depth = fits["mu_I"]["collapse"], fits["dZ_I"]["dZ0_vs_S"]
            per_S = [f for f in fits["dZ_I"]["per_S"] if not f["insufficient_data"] and f["S"] <= 1000]
            self.laws[fits["mu_p"]] = dict(a=collapse["a"], alpha=collapse["alpha"],
                                           chi2_dof=dict(alpha=[(0, collapse["chi2_dof"])],
                                                         mu_c=[(f["S"], f["chi2_dof"]) for f in fits["mu_I"]["per_S"]
                                                               if not f["insufficient_data"]],
                                                         dZ0=[(f["S"], f["chi2_dof"]) for f in fits["dZ_I"]["per_S"]
                                                              if not f["insufficient_data"]]),
                                           depth=(depth["prefactor"], depth["exponent"]),
                                           gamma=line_in_log_S([(f["S"], f["gamma"]) for f in per_S]),
                                           log_c=line_in_log_S([(f["S"], math.log(f["c"])) for f in per_S]))

    def error_scale(self, target, mu_p, S):
        """The analysis's sqrt(max(1, chi2/dof)) under the misfit assumption."""
        if self.misfit is None:
            return 1.0
        at = self.laws[group_of(mu_p)]["chi2_dof"][target]
        _, chi2 = min(at, key=lambda a: abs(math.log(a[0] / S)) if a[0] > 0 else 0)
        return math.sqrt(max(1.0, chi2 * (self.misfit_noise_ratio if self.misfit == "absolute" else 1.0)))

    def depth(self, mu_p, S):
        """-dZ0(S), the plateau's depth: the power law of the per-S fits' dZ0."""
        prefactor, exponent = self.laws[group_of(mu_p)]["depth"]
        return prefactor * S ** exponent

    def dZ_law(self, mu_p, S, I_iso, shape):
        """(c, gamma) of dZ_bulk = dZ0 + c I^gamma at S."""
        law = self.laws[group_of(mu_p)]
        if self.dZ_shape == "isostatic shape":
            return self.depth(mu_p, S) / I_iso ** shape, shape
        return math.exp(law["log_c"](S)), law["gamma"](S)

    def strain(self, stops_on, rel_tol, mu_p, I):
        """(strain, transient) of a run, from `granular plan` (it depends on I, mu_p = 0 or not,
        the stopping statistics and rel_tol, not on S): a table in ln I, interpolated."""
        key = (tuple(stops_on), rel_tol)
        if key not in self.tables:
            self.tables[key] = self._table(stops_on, rel_tol)
        rows = self.tables[key][0.0 if mu_p == 0 else 0.4]
        u = math.log(I)
        for (u1, s1, t1), (u2, s2, t2) in zip(rows, rows[1:]):
            if u1 <= u <= u2:
                w = (u - u1) / (u2 - u1)
                return s1 + w * (s2 - s1), t1 + w * (t2 - t1)
        return rows[0][1:] if u < rows[0][0] else rows[-1][1:]

    def _table(self, stops_on, rel_tol):
        Is = [1e-5 * (0.5 / 1e-5) ** (k / 63) for k in range(64)]
        sweep = copy.deepcopy(self.base)
        sweep.update(name="strain_table", points=[{"S": 1000, "I": I, "mu_p": m} for I in Is for m in (0.0, 0.4)])
        sweep["convergence"].update(stopping_statistics=list(stops_on), rel_tol=rel_tol)
        table = {0.0: [], 0.4: []}
        for r in peers.granular_plan(sweep)["per_run"]:
            table[r["mu_p"]].append((math.log(r["I"]), r["strain"], r["transient_strain"]))
        return {m: sorted(rows) for m, rows in table.items()}

    def line_rel_tol(self, line, precision):
        """The rel_tol of a run added for `line` (sched::rel_tol_for): precision x its
        kTargetRelTol fraction, else the sweep's."""
        return self.of_precision[line] * precision if line in self.of_precision else self.rel_tol

    def run(self, mu_p, S, I, stops_on=None, rel_tol=None):
        """A run of the column: a grid run (stops_on None: every statistic, plan's grid strain)
        or an added one (rel_tol None: the sweep's)."""
        rel_tol = rel_tol or self.rel_tol
        strain, transient = (self.grid[(mu_p, S, round3(I))] if stops_on is None
                             else self.strain(stops_on, rel_tol, mu_p, I))
        return dict(I=I, rel_tol=rel_tol, strain=strain, measuring=strain - transient, added=stops_on is not None)

    def sigma(self, name, mu_p, S, run):
        return self.noise_scale * self.noise.sigma(name, mu_p, S, run["I"], self.grains, run["measuring"])


def line_in_log_S(points):
    """y = y0 + y1 ln S through the (S, y) of the per-S fits (least squares), as a function."""
    y0, y1 = policy.least_squares([[1, math.log(S)] for S, _ in points], [y for _, y in points])
    return lambda S: y0 + y1 * math.log(S)


# ---- a line's column ----

def line_samples(ctx, line, mu_p, S, runs, I_star, shape):
    """(samples for locate, the common error) on the model, with each run's expected errors."""
    law = ctx.laws[group_of(mu_p)]
    common = 0.0
    if line == "mu_eq_2muc":  # 2 sigma of the per-S mu_c, from the column's runs
        fit = policy.offset_power_law_errors([[(r["I"], ctx.sigma("mu", mu_p, S, r)) for r in runs]],
                                             law["a"], law["alpha"])
        common = 2 * fit[0][0] if fit else 0.0
    samples = []
    for r in sorted(runs, key=lambda r: r["I"]):
        I = r["I"]
        if line == "isostatic":
            g = ctx.depth(mu_p, S) * ctx.shape / shape * g_model(line, I, I_star, shape)
            error = ctx.sigma("dZ_bulk", mu_p, S, r)
        elif line == "mu_eq_2muc":
            g, error = law["a"] * (I ** law["alpha"] - I_star ** law["alpha"]), ctx.sigma("mu", mu_p, S, r)
        elif line == "gamma_tails":
            g, error = -ctx.noise.laws[(group_of(mu_p), "tails")][1] * g_model(line, I, I_star, shape), \
                ctx.sigma("tails", mu_p, S, r)
        else:  # dEk_eq_dEp, dEp_eq_dEg: stored without errors, the bracket's resolution
            g, error = g_model(line, I, I_star, shape), 0.0
        samples.append((I, g, error, ctx.sigma("I", mu_p, S, r)))
    return samples, common


def line_runs(ctx, line, mu_p, S, I_grid, I_star, bounds, precision, shape, narrowing=None, rule="shape",
              policy_gamma=None):
    """The runs the policy adds to locate one crossing (analysis/refinement.cpp): extension while
    g has one sign over the column (policy.extension_step; the isostatic shape only for that line
    and rule "shape"; stalled at a bound or where g is flat at zero within its noise), then narrowing while the located crossing's expected error exceeds the
    precision (narrowing None), or `narrowing` runs at I* x 0.95, x 1.05 (the old guess). Each
    added run stops on the line's statistics at its rel_tol (ctx.line_rel_tol).
    Returns ([run], why it ends)."""
    lo, hi = bounds
    stops_on, rel_tol = ctx.stats[line], ctx.line_rel_tol(line, precision)
    if I_star is None:  # no crossing along I: g nearest zero at high I, so one run at the bound
        return ([ctx.run(mu_p, S, round3(hi), stops_on, rel_tol)], "extends up to the bound, stalls") \
            if max(I_grid) < hi else ([], "stalled at the bound")
    runs = [ctx.run(mu_p, S, I) for I in I_grid]
    added = []
    for _ in range(40):
        column = sorted(r["I"] for r in runs)
        g = [g_model(line, I, I_star, shape) for I in column]
        if min(g) < 0 < max(g):
            if narrowing is not None:
                return added + [dict(ctx.run(mu_p, S, round3(I_star * f), stops_on, rel_tol), step="narrow")
                                for f in (0.95, 1.05, 1.0)[:narrowing]], "met (old guess)"
            samples, common = line_samples(ctx, line, mu_p, S, runs, I_star, shape)
            found = policy.locate(samples, common)
            I, why = policy.narrowing_step(found, precision, lo, hi, column)
        else:
            gamma = policy_gamma if rule == "shape" and line == "isostatic" else None
            samples, _ = line_samples(ctx, line, mu_p, S, runs, I_star, shape)
            I, why = policy.extension_step(column, g, lo, hi, rule, gamma, samples, precision)
        if I is None:
            if why.startswith(("stalled: bracket narrower", "stalled at zero within its noise",
                               "stalled: the measured I's noise")):
                # more_strain_on_run: the noisiest run (of the bracket, the noisier; for the
                # measured I's noise the one whose noise weighs most; else the end nearer g = 0)
                # goes on, if it reached its max_strain
                if why.startswith("stalled: the measured I"):
                    below = (1 - found["t"]) * found["epsilon_below"] >= found["t"] * found["epsilon_above"]
                    noisiest = found["below"] if below else found["above"]
                elif why.startswith("stalled: bracket"):
                    ends = [x for x in samples if x[0] in (found["below"], found["above"])]
                    noisiest = max(ends, key=lambda x: x[2])[0]
                else:
                    noisiest = column[0] if abs(g[0]) < abs(g[-1]) else column[-1]
                run = next(r for r in runs if r["I"] == noisiest)
                if run["strain"] >= ctx.max_strain * (1 - 1e-9):
                    raise NotImplementedError(f"{line} mu_p {mu_p} S {S}: a noise-stalled column whose runs "
                                              "reached max_strain would go on (more_strain_on_run); the model "
                                              "does not price more strain on a run")
                why += f"; its run at I {noisiest:.3g} converged at strain {run['strain']:.3g}: it cannot go on"
            return added, why
        added.append(dict(ctx.run(mu_p, S, I, stops_on, rel_tol), step="narrow" if min(g) < 0 < max(g) else "extend"))
        # At the I bound the isostatic line's run stops on dZ_bulk's sign (sched::kTargetSignStop)
        added[-1]["sign"] = line == "isostatic" and abs(math.log(I / lo)) < policy.SAME_RUN
        runs.append(added[-1])
    return added, "stopped after 40 runs"


# ---- a fit's column ----

def fit_error(ctx, target, mu_p, S_runs, I_iso, shape):
    """The expected error of mu_c or dZ0 at one S (S_runs {S: runs}, one S), or alpha over the
    mu_p's S: the linearised covariance of analysis's offset power law on the model."""
    law = ctx.laws[group_of(mu_p)]
    if target in ("mu_c", "alpha"):
        groups = [[(r["I"], ctx.sigma("mu", mu_p, S, r)) for r in runs] for S, runs in sorted(S_runs.items())]
        fit = policy.offset_power_law_errors(groups, law["a"], law["alpha"])
        if fit is None:
            return None
        return fit[0][0] * ctx.error_scale("mu_c", mu_p, min(S_runs)) if target == "mu_c" else \
            fit[2] * ctx.error_scale("alpha", mu_p, 1)
    (S, runs), = S_runs.items()
    c, gamma = ctx.dZ_law(mu_p, S, I_iso, shape)
    fit = policy.offset_power_law_errors([[(r["I"], ctx.sigma("dZ_bulk", mu_p, S, r)) for r in runs]], c, gamma)
    return None if fit is None else fit[0][0] * ctx.error_scale("dZ0", mu_p, S)


def more_strain_for_fit(ctx, runs, error, tolerance):
    """analysis/refinement_steps.cpp more_strain_for_fit: a fit stalled at the lower I bound takes
    the column's lowest run that reached its max_strain on to more strain, its measuring strain
    2 (error/tolerance)^2 times (2 to 16), rounded up to a whole strain, at most ctx.more_strain_cap.
    A sign-stop run at the bound (the isostatic line's, "sign") stops on its sign, converged in
    C++: it cannot go on. Returns (run, its new max_strain), or None where no run can go on."""
    able = [r for r in runs if r["strain"] >= r.get("max_strain", ctx.max_strain) * (1 - 1e-9)
            and not r.get("sign")]
    if not able or not (error is not None and error > tolerance):
        return None
    run = min(able, key=lambda r: r["I"])
    factor = min(max(2 * (error / tolerance) ** 2, 2.0), 16.0)
    transient = run["strain"] - run["measuring"]
    new = min(math.ceil(transient + factor * run["measuring"]), ctx.more_strain_cap)
    if new < run.get("max_strain", ctx.max_strain) + 1:
        return None
    return run, new


def fit_runs(ctx, target, mu_p, S, runs, tolerance, lo, I_iso, shape):
    """The runs the policy adds for mu_c or dZ0 at one column: while the error exceeds the
    tolerance, a run at the lowest I / sqrt(10); at the bound, the same I with half the rel_tol;
    where that run reached its max_strain, more strain on the column's lowest run that can go on
    (more_strain_for_fit: the run's dict grows in place, its strain and max_strain).
    Returns ([run], why, the error at the end, [(run, from strain, to strain)])."""
    runs, added, continued = list(runs), [], []
    for _ in range(20):
        error = fit_error(ctx, target, mu_p, {S: runs}, I_iso, shape)
        # A sign-stop run ends on its sign, converged (C++ strain_capped false): not at max_strain
        step, why = policy.fit_step(error, tolerance, [(r["I"], r["rel_tol"], 0 if r.get("sign") else r["strain"])
                                                       for r in runs], lo, ctx.max_strain)
        if step is None:
            if not why.startswith("stalled at the bound: its run there reached max_strain"):
                return added, why, error, continued
            more = more_strain_for_fit(ctx, runs, error, tolerance)
            if more is None:
                return added, why + "; no run can go on to more strain", error, continued
            run, new = more
            continued.append((run, run["strain"], new))
            transient = run["strain"] - run["measuring"]
            run.update(strain=new, measuring=new - transient, max_strain=new)
            continue
        added.append(dict(ctx.run(mu_p, S, step[0], ctx.stats[target], step[1]), again=step[1] is not None))
        runs.append(added[-1])
    return added, "stopped after 20 runs", error, continued


def alpha_runs(ctx, mu_p, S_runs, tolerance, lo):
    """alpha is shared by a mu_p's S: while its error exceeds the tolerance, one run at the S
    where the policy's step is cheapest (cost ~ sqrt(S) x strain / I). Returns ([(S, run)], why,
    the error at the end)."""
    S_runs = {S: list(runs) for S, runs in S_runs.items()}
    added = []
    for _ in range(20):
        error = fit_error(ctx, "alpha", mu_p, S_runs, None, None)
        best = None
        for S, runs in sorted(S_runs.items()):
            step, why = policy.fit_step(error, tolerance, [(r["I"], r["rel_tol"], r["strain"]) for r in runs],
                                        lo, ctx.max_strain)
            if step is None:
                if why == "met":
                    return added, why, error
                continue
            run = dict(ctx.run(mu_p, S, step[0], ctx.stats["alpha"], step[1]), again=step[1] is not None)
            cost = math.sqrt(S) * run["strain"] / run["I"]
            if best is None or cost < best[0]:
                best = (cost, S, run)
        if best is None:
            return added, "stalled at every S", error
        added.append(best[1:])
        S_runs[best[1]].append(best[2])
    return added, "stopped after 20 runs", error


def old_fit_runs(target, I_grid, lo, I_iso):
    """The old guess (before the fits were simulated): mu_c and alpha: one run at the column's
    lowest I / sqrt(10); dZ0: steps of 1/sqrt(10) down to I*_iso / 10, or the bound."""
    low = min(I_grid)
    if target in ("mu_c", "alpha"):
        I = max(low / SQRT10, lo)
        return [round3(I)] if I < low * 0.99 else []
    runs, I = [], low
    goal = max(lo, (I_iso or low) / 10)
    while I > goal * 1.01:
        I = max(I / SQRT10, lo)
        runs.append(round3(I))
    return runs


# ---- what the noise model is, printed ----

def noise_summary(ctx, checks):
    """The noise model, its check on `checks` (other runs) and the copies' check against analyse."""
    noise = ctx.noise
    measuring = [r for r in checks if r["status"] in policy.MEASURING_STATUSES]
    return dict(law="ln(sigma sqrt(N m)) = b0 + b1 ln I + b2 ln S (I: sigma_I / I)",
                runs=noise.n_runs, laws={f"mu_p {g}, {name}": list(v) for (g, name), v in noise.laws.items()},
                check_N2000_measured_over_model=noise.check(checks),
                replica_check=policy.replica_check(ctx.joined, ctx.runs),
                check_runs=", ".join(f"{k} {min(v):g}-{max(v):g}" for k, v in (
                    ("N", [r["grains"] for r in measuring]), ("S", [r["S"] for r in measuring]),
                    ("I", [r["I_target"] for r in measuring]),
                    ("strain", [round(r["strain"], 1) for r in measuring]))))


def show_noise(ctx, checks):
    summary = noise_summary(ctx, checks)
    print(f"\nnoise model, {summary['law']}, fitted on the N 500 runs of the three stores "
          f"(mu_p 0: {summary['runs'][0.0]}, mu_p 0.4: {summary['runs'][0.4]} runs):")
    for key, v in summary["laws"].items():
        print(f"   {key:22s} " + ("tails: median sigma_g sqrt(N m) %.3g, |dg/dln I| %.3g, over %d runs" % tuple(v)
                                   if key.endswith("tails") else "b0 %.3f  b1 %.3f  b2 %.3f" % tuple(v)))
    print("   e.g. at N 2000, S 1000, mu_p 0, over 47.2 measuring strain (a run holding I) / 5 (a fit's run):")
    for I in (2e-5, 1e-4, 1e-3, 1e-2):
        print(f"     I {I:7.0e}: " + ", ".join(
            f"{name} {ctx.noise.sigma(name, 0.0, 1000, I, 2000, 47.2):.2g} / "
            f"{ctx.noise.sigma(name, 0.0, 1000, I, 2000, 5):.2g}"
            for name in ("mu", "dZ_bulk", "I")))
    for group, law in sorted(ctx.laws.items()):
        print(f"   model at mu_p {group}: mu = mu_c + {law['a']:.3g} I^{law['alpha']:.3g}; -dZ0 = "
              f"{law['depth'][0]:.3g} S^{law['depth'][1]:.3g}; dZ_bulk's c, gamma at S 20 / 2e4: "
              f"{math.exp(law['log_c'](20)):.3g}, {law['gamma'](20):.3g} / {math.exp(law['log_c'](2e4)):.3g}, "
              f"{law['gamma'](2e4):.3g}; committed chi2/dof (N 500) of the per-S dZ fits: "
              + ", ".join(f"S {S:g} {c:.2g}" for S, c in law["chi2_dof"]["dZ0"]))
    print("   the fit and crossing errors copied from analysis/, on the committed runs against analyse's: " + "; ".join(
        f"{what} {n} columns, within {100 * worst:.2g} %" for what, (n, worst) in summary["replica_check"].items()))
    print(f"   check runs: {summary['check_runs']}")
    print("   check, measured / model sigma on the N 2000 runs of the size study: " + "; ".join(
        f"{k} median {v['median']:.2f} ({v['min']:.2f}-{v['max']:.2f}, {v['runs']} runs)"
        for k, v in summary["check_N2000_measured_over_model"].items()))


# ---- the runs at a bound that only show g's sign ----

def bound_runs(ctx, detail, per_run, bounds, shape, grid_core_hours, stretch):
    """The runs of the line columns that end "stalled at the bound" which sit at that bound: they
    bracket no crossing and are there only to show that g keeps its sign up to the bound. Their
    price is plan's (per_run, the main estimate's), and a priori what a "sign-only stop" would
    save: the run stopping once its modelled g is at 3 sigma of zero. Assumed: sigma ~ 1/sqrt(the
    measuring strain) (the noise model's law, ctx.sigma), g the model the column's line uses
    (line_samples), and at fixed I a run's particle-steps past its preparation ~ its strain (plan's
    steps per strain do not change with strain); the stop keeps at least the sweep's min_strain and
    plan's transient. A run another target also asks for (the policy merges them) keeps its strain.
    The 1/sqrt law is checked at N 2000 over 5.4-20 strain only; where min_strain sets the stop, the
    run still measures for min_strain less the transient, and g's margin there is reported.
    The policy asks these runs for the stopping mode sign_stop (dZ_bulk 3 block errors clear of 0,
    engine/statistics/convergence.hpp check_sign); the engine's rule also wants 20 independent
    samples and agreeing halves, which this model does not check."""
    min_strain = ctx.base["convergence"]["min_strain"]
    at_bound = {round3(b) for b in bounds}
    refinement = sum(r["core_hours"] for r in per_run)
    rows = []
    for d in detail:
        if d["ends"] != "stalled at the bound" or d["I_star"] is None:
            continue
        for I in (I for I in d["runs"] if I in at_bound):
            r = next(r for r in per_run if (r["mu_p"], r["S"], round3(r["I"])) == (d["mu_p"], d["S"], I)
                     and d["target"] in r["targets"])
            run = dict(I=r["I"], measuring=r["strain"] - r["transient_strain"])
            (_, g, error, _), = line_samples(ctx, d["target"], d["mu_p"], d["S"], [run], d["I_star"], shape)[0]
            # |g| = 3 sigma(m), sigma(m) = error sqrt(measuring / m)
            measuring_3sigma = run["measuring"] * (3 * error / abs(g)) ** 2 if g else math.inf
            strain = min(r["strain"], max(min_strain, r["transient_strain"] + measuring_3sigma)) \
                if r["targets"] == [d["target"]] else r["strain"]
            preparation = r["preparation_particle_steps"]
            stopped = r["core_hours"] * (preparation + (r["particle_steps"] - preparation) * strain / r["strain"]) \
                / r["particle_steps"]
            rows.append(dict(target=d["target"], mu_p=d["mu_p"], S=d["S"], I=r["I"], I_star=d["I_star"],
                             targets=r["targets"], strain=r["strain"], core_hours=r["core_hours"], g=g,
                             g_error=error, g_over_sigma=abs(g) / error if error else None,
                             strain_at_3sigma=r["transient_strain"] + measuring_3sigma, sign_only_strain=strain,
                             g_over_sigma_at_sign_only_stop=abs(g) / error * math.sqrt(
                                 (strain - r["transient_strain"]) / run["measuring"]) if error else None,
                             sign_only_core_hours=stopped))
    cost = sum(x["core_hours"] for x in rows)
    sign_only = sum(x["sign_only_core_hours"] for x in rows)
    saved = cost - sign_only
    total = grid_core_hours + refinement
    return dict(runs=len(rows), core_hours=cost, share_of_refinement=cost / refinement, share_of_total=cost / total,
                sign_only_core_hours=sign_only, sign_only_saves=saved, total=total,
                total_if_sign_only=total - saved, stretch_target=stretch,
                under_stretch_target_if_sign_only=total - saved <= stretch, per_run=rows)


def show_bound_runs(report):
    print(f"\nruns at a bound that only show g's sign (columns stalled at the bound): {report['runs']} runs, "
          f"{report['core_hours']:.1f} core-hours, {100 * report['share_of_refinement']:.0f} % of the refinement, "
          f"{100 * report['share_of_total']:.0f} % of the total {report['total']:.1f}")
    for x in report["per_run"]:
        at_plan, at_stop = x["g_over_sigma"] or math.inf, x["g_over_sigma_at_sign_only_stop"] or math.inf
        print(f"   {x['target']} mu_p {x['mu_p']:g} S {x['S']:g} I {x['I']:.3g} (I* {x['I_star']:.2g}): "
              f"{x['core_hours']:.1f} core-hours over {x['strain']:.3g} strain; g {x['g']:.3g}, |g|/sigma "
              f"{at_plan:.1f} at that strain, 3 sigma at {x['strain_at_3sigma']:.3g} strain; a sign-only stop at "
              f"{x['sign_only_strain']:.3g} (|g|/sigma {at_stop:.1f}): {x['sign_only_core_hours']:.1f}")
    print(f"   stopped on dZ_bulk's sign (sign_stop): {report['sign_only_core_hours']:.1f} core-hours for these runs, "
          f"saves {report['sign_only_saves']:.1f}: total {report['total_if_sign_only']:.1f} against the stretch "
          f"target {report['stretch_target']} ({'under' if report['under_stretch_target_if_sign_only'] else 'over'})")
