#!/usr/bin/env python3
"""Prints docs/results/steady_detection.md's tables from two stores of the same campaign, one run
by the engine before the truncation (engine 10) and one after (engine 11).

usage: report.py GRANULAR BEFORE.db AFTER.db CAMPAIGN
  GRANULAR  the `granular` binary whose analysis serves the fits (the same for both stores)
Each store is served read-only in turn (`granular serve --jobs 0` on a free port) for /fits,
/crossovers and /runs; the per-run table reads the store itself, read-only."""
import contextlib, json, math, socket, sqlite3, subprocess, sys, time, urllib.request

granular, before_db, after_db, campaign = sys.argv[1:5]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def served(db):
    port = free_port()
    server = subprocess.Popen([granular, "serve", "--db", db, "--jobs", "0", "--port", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(300):
            try:
                urllib.request.urlopen(base + "/api/health")
                break
            except OSError:
                time.sleep(0.1)
        yield lambda path: json.load(urllib.request.urlopen(base + path))
    finally:
        server.terminate()
        server.wait()


def pm(value, error, digits=3):
    if value is None:
        return "—"
    return f"{value:.{digits}g} ± {error:.2g}" if error is not None else f"{value:.{digits}g}"


def fit_line(name, f, value_key, err_key):
    if f.get("insufficient_data"):
        return f"{name}: not fitted ({f.get('reason')})"
    return f"{name}: {pm(f[value_key], f[err_key])} (n {f['n']}, chi2/dof {f['chi2_dof']:.2f})"


def per_run(db):
    """(S, I, mu_p) -> the run's status, start, strain, max_strain, message."""
    connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    query = """select r.S, r.I, r.mu_p, s.status, s.measuring_start_strain, s.strain, r.max_strain, s.message, r.run_id
               from runs r join run_statistics s using(run_id)
               where r.run_id in (select c.run_id from campaign_runs c join campaigns k on k.id = c.campaign_id
                                  where k.name = ?)"""
    rows = {}
    for S, I, mu_p, status, start, strain, max_strain, message, run_id in connection.execute(query, (campaign,)):
        start = start if isinstance(start, float) else None
        rows[(S, round(I, 12), mu_p)] = dict(status=status, start=start, strain=strain, max_strain=max_strain,
                                             message=message, run_id=run_id)
    return rows


def fits_summary(get):
    fits = get(f"/api/campaigns/{campaign}/fits")
    crossovers = get(f"/api/campaigns/{campaign}/crossovers")
    lines = []
    excluded = {row["run_id"]: row for row in fits.get("excluded", [])}
    for group in fits["by_mu_p"]:
        lines.append(f"mu_p {group['mu_p']:g}: {group['usable_runs']} usable runs of {group['runs']}")
        mu = group["mu_I"]
        lines.append("  " + fit_line("mu(I) collapse alpha", mu["collapse"], "alpha", "alpha_err"))
        for row in mu["per_S"]:
            text = fit_line(f"S {row['S']:g} alpha", row, "alpha", "alpha_err")
            if not row.get("insufficient_data"):
                text += f", mu_c {pm(row['mu_c'], row['mu_c_err'])}"
            lines.append("  " + text)
        for row in group["dZ_I"]["per_S"]:
            text = fit_line(f"dZ(I), S {row['S']:g}: gamma", row, "gamma", "gamma_err")
            if not row.get("insufficient_data"):
                text += f", dZ0 {pm(row['dZ0'], row['dZ0_err'])}"
            lines.append("  " + text)
        lines.append("  " + fit_line("-dZ0 vs S: exponent", group["dZ_I"]["dZ0_vs_S"], "exponent", "exponent_err"))
    for group in crossovers["by_mu_p"]:
        for line in group["lines"]:
            if line["name"] not in ("isostatic", "gamma_tails"):
                continue
            fit = line["fit"]
            points = ", ".join(f"(S {p['S']:g}, I {p['I']:.3g})" for p in line["points"] if "S" in p and "I" in p)
            lines.append(f"  mu_p {group['mu_p']:g} crossover {line['name']}: points {points or '—'}; beta {pm(fit.get('beta'), fit.get('beta_err'))} "
                         f"{line.get('not_found_reason', '')}")
    return lines, excluded


def measured_share(run):
    if run["start"] is None:
        return 0.0
    return (run["strain"] - run["start"]) / run["max_strain"]


results = {}
for label, db in (("before", before_db), ("after", after_db)):
    with served(db) as get:
        summary, excluded = fits_summary(get)
    results[label] = dict(runs=per_run(db), summary=summary, excluded=excluded)

before, after = results["before"], results["after"]
print(f"## per run: where measuring started and the share of max_strain measured ({campaign})")
print("S | I | mu_p | before: status, from, share, fits | after: status, from, share, fits")
print("---|---|---|---|---")
keys = sorted(set(before["runs"]) | set(after["runs"]))
for key in keys:
    cells = []
    for side in (before, after):
        run = side["runs"].get(key)
        if run is None:
            cells.append("—")
            continue
        start = "nothing" if run["start"] is None else f"{run['start']:.2f}"
        out = side["excluded"].get(run["run_id"])
        used = f"out: {out['rule']}" if out else "in"
        cells.append(f"{run['status']}, {start}, {measured_share(run):.0%}, {used}")
    print(f"{key[0]:g} | {key[1]:.3g} | {key[2]:g} | {cells[0]} | {cells[1]}")

print()
for label, side in (("before", before), ("after", after)):
    runs = side["runs"].values()
    nothing = sum(1 for r in runs if r["start"] is None)
    late = sum(1 for r in runs if r["start"] is not None and r["start"] > 0.6 * r["max_strain"])
    through = sum(1 for r in runs if "passed through a wall" in (r["message"] or "") or "left the cell" in (r["message"] or ""))
    shares = sorted(measured_share(r) for r in runs)
    median = shares[len(shares) // 2] if shares else float("nan")
    statuses = {}
    for r in runs:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    latest = max((r["start"] for r in runs if r["start"] is not None), default=float("nan"))
    print(f"{label}: {len(shares)} runs {statuses}; nothing measured {nothing}; measuring from beyond 60 % of max_strain {late}; "
          f"latest start {latest:.2f}; "
          f"a grain through a wall {through}; median share measured {median:.0%}; in the fits "
          f"{len(shares) - len(side['excluded'])}")
for label, side in (("before", before), ("after", after)):
    print(f"\n## fits, {label}")
    print("\n".join(side["summary"]))

# The measured I against its target, per run, for the campaigns that hold I (the demo).
print("\n## delivered I (measured I / target - 1) and its error")
for label, db in (("before", before_db), ("after", after_db)):
    connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = connection.execute("""select r.S, r.mu_p, r.I, s.I, s.I_err from runs r join run_statistics s using(run_id)
                                 where s.I is not null order by r.S, r.mu_p, r.I""").fetchall()
    rows = [r for r in rows if isinstance(r[3], float)]
    worst = max(rows, key=lambda r: abs(r[3] / r[2] - 1)) if rows else None
    within = sum(1 for r in rows if abs(r[3] / r[2] - 1) < 0.05)
    print(f"{label}: {within} of {len(rows)} runs within 5 % of their target I; the farthest S {worst[0]:g}, mu_p {worst[1]:g}, "
          f"I {worst[2]:.3g}: {100 * (worst[3] / worst[2] - 1):+.1f} % +- {100 * worst[4] / worst[2]:.1f} %")

# The simple-shear checks of the steady part: the walls' balance and the slip at each wall.
print("\n## walls and slip of the steady part (after)")
connection = sqlite3.connect(f"file:{after_db}?mode=ro", uri=True)
rows = connection.execute("""select r.S, r.mu_p, r.I, s.wall_imbalance, s.wall_imbalance_err, s.slip_top, s.slip_bottom
                             from runs r join run_statistics s using(run_id) order by r.S, r.mu_p, r.I""").fetchall()
rows = [r for r in rows if all(isinstance(x, float) for x in r[3:])]
agree = sum(1 for r in rows if abs(r[3]) <= 3 * r[4] or abs(r[3]) <= 0.02)
worst_slip = max((max(r[5], r[6]) for r in rows), default=float("nan"))
print(f"{agree} of {len(rows)} runs with the walls agreeing (|mu_top - mu_bot| <= max(3 sigma, 0.02)); largest slip at a wall {worst_slip:.3f}")
for S, mu_p, I, imbalance, error, top, bottom in rows:
    print(f"  S {S:g}, mu_p {mu_p:g}, I {I:.3g}: mu_top - mu_bot {imbalance:+.4f} +- {error:.4f}; slip top {top:.3f}, bottom {bottom:.3f}")
