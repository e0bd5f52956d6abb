#!/usr/bin/env python3
"""Prints the μ(I) line at S 1000 of docs/results/steady_state.md §9 (engine 9; §8 engine 8) from
the service: one row per run, then the per-S fits.

usage: mu_fits.py BASE_URL [CAMPAIGN]   (after `granular run mu_of_I_S1000.json --db mu9.db --jobs 2`
       and `granular serve --db mu9.db --jobs 0 --port P`; BASE_URL http://127.0.0.1:P; CAMPAIGN
       defaults to the name in mu_of_I_S1000.json)"""
import json, os, sys, urllib.request

base = sys.argv[1]
get = lambda path: json.load(urllib.request.urlopen(base + path))
sweep = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mu_of_I_S1000.json")
name = sys.argv[2] if len(sys.argv) > 2 else json.load(open(sweep))["name"]
fits = get(f"/api/campaigns/{name}/fits")
runs = get(f"/api/campaigns/{name}/runs")
runs = runs["runs"] if isinstance(runs, dict) else runs

pm = lambda v, e: "—" if v is None else (f"{v:.4g} ± {e:.2g}" if e is not None else f"{v:.4g}")
print("| μp | I target | status | measuring from | μ ± err | measured I | walls | slip top / bottom |")
print("|---|---|---|---|---|---|---|---|")
for r in sorted(runs, key=lambda r: (r["mu_p"], r["I_target"] if "I_target" in r else r["I"])):
    target = r.get("I_target", r.get("I"))
    start = r.get("measuring_start_strain")
    print(f"| {r['mu_p']:g} | {target:g} | {r['status']} | {'—' if start is None else format(start, '.2f')} | "
          f"{pm(r.get('mu'), r.get('mu_err'))} | {pm(r.get('I'), r.get('I_err'))} | "
          f"{pm(r.get('wall_imbalance'), r.get('wall_imbalance_err'))} | "
          f"{'—' if r.get('slip_top') is None else format(r['slip_top'], '.3f')} / "
          f"{'—' if r.get('slip_bottom') is None else format(r['slip_bottom'], '.3f')} |")
for group in fits["by_mu_p"]:
    print(f"\nμp {group['mu_p']:g}: {group['usable_runs']} usable runs of {group['runs']}")
    for row in group["mu_I"]["per_S"]:
        if row.get("insufficient_data"):
            print(f"  S {row['S']:g}: not fitted ({row.get('reason')})")
        else:
            print(f"  S {row['S']:g}: alpha {pm(row['alpha'], row['alpha_err'])}, mu_c {pm(row['mu_c'], row['mu_c_err'])}, "
                  f"a {pm(row.get('a'), row.get('a_err'))}, n {row['n']}, chi2/dof {row['chi2_dof']:.2f}")
    for e in group.get("excluded_runs", []) if isinstance(group.get("excluded_runs"), list) else []:
        print(f"  excluded: I {e.get('I_target')}, {e.get('reason')}")
for e in fits.get("excluded", []):
    print(f"excluded: μp {e['mu_p']:g}, I {e['I_target']:g}: {e['rule']}: {e['reason']}")
