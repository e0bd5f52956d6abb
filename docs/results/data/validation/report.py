#!/usr/bin/env python3
"""Prints docs/results/validation.md's measured rows from a served validation campaign.

usage: report.py BASE_URL DB [CAMPAIGN]   (e.g. http://localhost:8080 validation.db; the server
       must serve the campaign, "validation" by default, e.g. `granular serve --db validation.db --jobs 0`)
The fits and crossovers come from the service (/fits, /crossovers); E_p, δE_p, δH and the
per-run table from the store, read-only."""
import json, math, sqlite3, sys, urllib.request

base, db_path = sys.argv[1], sys.argv[2]
campaign = sys.argv[3] if len(sys.argv) > 3 else "validation"
get = lambda path: json.load(urllib.request.urlopen(base + path))
fits = get(f"/api/campaigns/{campaign}/fits")
crossovers = get(f"/api/campaigns/{campaign}/crossovers")
db = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
# The store may hold other campaigns: every query below reads this campaign's runs only.
IN_CAMPAIGN = "r.run_id in (select c.run_id from campaign_runs c join campaigns k on k.id = c.campaign_id where k.name = ?)"

def pm(value, error, digits=3):
    if value is None:
        return "—"
    return f"{value:.{digits}g} ± {error:.2g}" if error is not None else f"{value:.{digits}g}"

def fit_line(name, f, value_key, err_key):
    if f.get("insufficient_data"):
        return f"{name}: not fitted ({f.get('reason')})"
    return f"{name}: {pm(f[value_key], f[err_key])} (n {f['n']}, excluded {f.get('n_excluded', 0)}, chi2/dof {f['chi2_dof']:.2f})"

for group in fits["by_mu_p"]:
    mu_p = group["mu_p"]
    print(f"\n## mu_p = {mu_p}: {group['usable_runs']} usable runs of {group['runs']}")
    mu = group["mu_I"]
    print(fit_line("mu(I) collapse alpha", mu["collapse"], "alpha", "alpha_err"))
    for row in mu["collapse"].get("mu_c_by_S", []):
        print(f"   mu_c(S={row['S']:g}) = {pm(row['mu_c'], row['mu_c_err'])}")
    for row in mu["per_S"]:
        print("   per S " + fit_line(f"S={row['S']:g} alpha", row, "alpha", "alpha_err") +
              (f", mu_c {pm(row['mu_c'], row['mu_c_err'])}" if not row.get("insufficient_data") else ""))
    for row in group["phi_I"]["per_S"]:
        print("   " + fit_line(f"phi_c - phi, S={row['S']:g}: exponent", row, "beta", "beta_err"))
    for row in group["dZ_I"]["per_S"]:
        print("   " + fit_line(f"dZ(I), S={row['S']:g}: gamma", row, "gamma", "gamma_err") +
              (f", dZ0 {pm(row['dZ0'], row['dZ0_err'])}" if not row.get("insufficient_data") else ""))
    print(fit_line("-dZ0 vs S: exponent", group["dZ_I"]["dZ0_vs_S"], "exponent", "exponent_err"))
    print(fit_line("dEk vs I: exponent", group["dEk_I"]["global"], "exponent", "exponent_err"))

for group in crossovers["by_mu_p"]:
    print(f"\n## crossovers, mu_p = {group['mu_p']}")
    for line in group["lines"]:
        fit = line["fit"]
        points = ", ".join(f"(S {p['S']:g}, I {p['I']:.3g})" for p in line["points"][:8] if "S" in p and "I" in p)
        print(f"{line['name']} [{line['definition']}]: shape {line['shape']}; points {points or '—'}; "
              f"beta {pm(fit.get('beta'), fit.get('beta_err'))}; vertical {line.get('vertical_part')}; "
              f"{line.get('not_found_reason', '')}")

print("\n## per-run energies and gap fluctuation (measured runs)")
print("S | mu_p | I | status | mu ± err | Ep | dEp | dEk | dH | slip top/bot | walls")
query = f"""select r.S, r.mu_p, s.I, r.status, s.mu, s.mu_err, s.Ep, s.dEp, s.dEk, s.dH, s.slip_top,
                  s.slip_bottom, s.wall_imbalance, s.wall_imbalance_err
           from runs r join run_statistics s using(run_id) where s.mu is not null and {IN_CAMPAIGN}
           order by r.mu_p, r.S, r.I"""
for row in db.execute(query, (campaign,)):
    row = [x if isinstance(x, (int, float, str)) else None for x in row]  # NaN is stored as a blob
    S, mu_p, I, status, mu, mu_err, Ep, dEp, dEk, dH, st, sb, wi, wie = row
    g = lambda x, spec=".3g": "—" if x is None else format(x, spec)
    print(f"{S:g} | {mu_p:g} | {g(I)} | {status} | {pm(mu, mu_err)} | {g(Ep)} | {g(dEp)} | {g(dEk)} | "
          f"{g(dH)} | {g(st, '.3f')}/{g(sb, '.3f')} | {pm(wi, wie, 2)}")

# The counting rules side by side (issue 12 item 1): the service's own δZ = δZ0 + c I^γ fits per
# S for each count (/fits: dZ_I.by_count), and −δZ0 = K S^p across S.
print("\n## delta Z0(S) per counting rule (dZ_I.by_count of /fits)")
for group in fits["by_mu_p"]:
    for count, fitted in group["dZ_I"].get("by_count", {}).items():
        cells = []
        for row in fitted["per_S"]:
            if row.get("insufficient_data"):
                cells.append(f"S {row['S']:g}: not fitted ({row.get('runs', '?')} runs)")
            else:
                cells.append(f"S {row['S']:g}: dZ0 {pm(row['dZ0'], row['dZ0_err'])}, gamma {pm(row['gamma'], row['gamma_err'])} "
                             f"(n {row['n']})")
        print(f"{count}, mu_p {group['mu_p']:g}: " + "; ".join(cells))
        print("   " + fit_line("-dZ0 vs S: exponent", fitted["dZ0_vs_S"], "exponent", "exponent_err"))

# E_p, δE_p ∝ S⁻¹ (paper Fig. 3) and δH ≈ 0.1 d (SI): the service has no fit of these across S,
# so they are fitted here, per μp and target I, over the runs the service's fits use (a measuring
# status and not in /fits "excluded"): weighted least squares of ln y = ln c + p ln S.
excluded = {row["run_id"] for row in fits.get("excluded", [])}
# The measuring statuses are the server's table's (GET /api/schema: run_statuses[].measured).
usable = tuple(row["name"] for row in get("/api/schema")["run_statuses"] if row["measured"])

def log_slope(points):
    """(p, error of p) of ln y = ln c + p ln S; weights 1/σ_ln², σ_ln = error/value (floor 1 %)."""
    if len(points) < 3:
        return None
    w = [1 / max(e / y, 0.01) ** 2 for _, y, e in points]
    xs = [math.log(S) for S, _, _ in points]
    ys = [math.log(y) for _, y, _ in points]
    sw = sum(w)
    mx = sum(wi * x for wi, x in zip(w, xs)) / sw
    my = sum(wi * y for wi, y in zip(w, ys)) / sw
    sxx = sum(wi * (x - mx) ** 2 for wi, x in zip(w, xs))
    p = sum(wi * (x - mx) * (y - my) for wi, x, y in zip(w, xs, ys)) / sxx
    chi2 = sum(wi * (y - my - p * (x - mx)) ** 2 for wi, x, y in zip(w, xs, ys))
    dof = len(points) - 2
    scale = max(1.0, chi2 / dof) if dof > 0 else 1.0  # inflate the error by √(χ²/dof) when > 1
    return p, math.sqrt(scale / sxx), chi2 / dof if dof > 0 else float("nan")

print("\n## E_p and dE_p against S at fixed target I (paper: both ∝ S^-1)")
query = f"""select r.run_id, r.S, r.I, r.mu_p, r.status, s.Ep, s.Ep_err, s.dEp, s.dEp_err, s.dH, s.dH_err
           from runs r join run_statistics s using(run_id) where s.Ep is not null and {IN_CAMPAIGN}"""
rows = [r for r in db.execute(query, (campaign,)) if r[0] not in excluded and r[4] in usable]
for mu_p in sorted({r[3] for r in rows}):
    for I in sorted({r[2] for r in rows if r[3] == mu_p}):
        line = sorted((r for r in rows if r[3] == mu_p and r[2] == I), key=lambda r: r[1])
        cells = []
        for name, vi, ei in (("Ep", 5, 6), ("dEp", 7, 8)):
            pts = [(r[1], r[vi], r[ei]) for r in line
                   if isinstance(r[vi], float) and isinstance(r[ei], float) and r[vi] > 0]
            fit = log_slope(pts)
            cells.append(f"{name} ~ S^{fit[0]:.3f} ± {fit[1]:.3f} (chi2/dof {fit[2]:.1f}, S {pts[0][0]:g}-{pts[-1][0]:g}, n {len(pts)})"
                         if fit else f"{name}: {len(pts)} S, not fitted")
        print(f"mu_p {mu_p:g}, I {I:g}: " + "; ".join(cells))

print("\n## dH (standard deviation of the gap, in mean diameters; paper ≈ 0.1 d, independent of S and I)")
for mu_p in sorted({r[3] for r in rows}):
    values = sorted((r[9], r[1], r[2]) for r in rows if r[3] == mu_p and isinstance(r[9], float))
    if values:
        mid = values[len(values) // 2][0]
        print(f"mu_p {mu_p:g}: {len(values)} runs, median {mid:.3f}, range {values[0][0]:.3f} (S {values[0][1]:g}, I {values[0][2]:g})"
              f" – {values[-1][0]:.3f} (S {values[-1][1]:g}, I {values[-1][2]:g})")
        for I in sorted({v[2] for v in values}):
            at_I = [v for v in values if v[2] == I]
            print(f"   I {I:g}: " + ", ".join(f"S {S:g} {dH:.3f}" for dH, S, _ in sorted(at_I, key=lambda v: v[1])))

# What the campaign cost: every run's own wall time (one core each) and particle-steps (N × steps,
# preparation included), from the store.
print("\n## cost (the campaign's runs, from the store)")
query = f"""select count(*), sum(r.grains * (s.steps + coalesce(s.preparation_steps, 0))),
                  sum(r.finished_at - r.started_at) / 1000.0, max(r.finished_at - r.started_at) / 1000.0
           from runs r join run_statistics s using(run_id)
           where {IN_CAMPAIGN} and r.finished_at is not null and r.started_at is not null"""
n, particle_steps, core_seconds, longest = db.execute(query, (campaign,)).fetchone()
print(f"{n} finished runs: {particle_steps:.3e} particle-steps, {core_seconds / 3600:.2f} core-hours "
      f"({particle_steps / core_seconds:.3g} particle-steps per core-second), longest run {longest / 60:.1f} min")
