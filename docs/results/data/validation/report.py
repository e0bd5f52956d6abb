#!/usr/bin/env python3
"""Prints docs/results/validation.md's measured rows from a served validation campaign.

usage: report.py BASE_URL DB   (e.g. http://localhost:8080 validation.db; the server must serve
       the campaign "validation", e.g. `granular serve --db validation.db --jobs 0`)
The fits and crossovers come from the service (/fits, /crossovers); E_p, δE_p, δH and the
per-run table from the store, read-only."""
import json, math, sqlite3, sys, urllib.request

base, db_path = sys.argv[1], sys.argv[2]
get = lambda path: json.load(urllib.request.urlopen(base + path))
fits = get("/api/campaigns/validation/fits")
crossovers = get("/api/campaigns/validation/crossovers")
db = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)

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
query = """select r.S, r.mu_p, s.I, r.status, s.mu, s.mu_err, s.Ep, s.dEp, s.dEk, s.dH, s.slip_top,
                  s.slip_bottom, s.wall_imbalance, s.wall_imbalance_err
           from runs r join run_statistics s using(run_id) where s.mu is not null order by r.mu_p, r.S, r.I"""
for row in db.execute(query):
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
