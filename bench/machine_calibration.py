#!/usr/bin/env python3
"""`granular plan` against measured campaigns on this machine: compiled-in, probe, store-refined.

  bench/machine_calibration.py --stores A.db B.db ... [--work /tmp/calibration] \
      [--out docs/perf/data/machine_calibration.json]

For each finished campaign store (a copy is made first; the originals are never opened for
writing), its sweep (the campaign's stored definition) is planned three ways, at the number of
runs the campaign ran at once (the most claims that overlapped in time):
  - before: `granular plan SWEEP --json`, the compiled-in constants;
  - probe:  `granular plan SWEEP --db PROBE.db --json`, PROBE.db a fresh store holding only this
            machine's rate probe (measured once, by the first such plan);
  - store:  the same probe refined by the finished runs of every other campaign given (leave one
            campaign out): their runs, statistics and provenance copied into a copy of PROBE.db;
  - all:    the same with every campaign's runs, its own included (what the store says next time).
and set against the campaign's measured core-hours (the sum over its runs of the claim's wall
time, started -> finished: what the campaign took of its slots) and its wall time (first start to
last finish). The copying of rows between stores is the only SQL here, on copies.
"""
import argparse
import json
import os
import shutil
import sqlite3
import subprocess
import time

GRANULAR = os.environ.get("GRANULAR", "build/bin/granular")


def plan(sweep, jobs, db=None):
    command = [GRANULAR, "plan", sweep, "--json", "--jobs", str(jobs)] + (["--db", db] if db else [])
    out = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)
    return dict(core_hours=out["core_hours"], wall_hours=out["wall_hours"]["local"],
                source=out["calibration"]["source"]["text"], calibration=out["calibration"])


def copy_store(source, target):
    for suffix in ("", "-wal"):
        if os.path.exists(source + suffix):
            shutil.copy(source + suffix, target + suffix)


def measured(db):
    with sqlite3.connect(db) as c:
        rows = c.execute("SELECT started_at, finished_at FROM runs WHERE started_at IS NOT NULL "
                         "AND finished_at IS NOT NULL").fetchall()
        (definition, name), = c.execute("SELECT definition, name FROM campaigns").fetchall()
    events = sorted([(s, 1) for s, _ in rows] + [(f, -1) for _, f in rows], key=lambda e: (e[0], e[1]))
    running = concurrency = 0
    for _, step in events:
        running += step
        concurrency = max(concurrency, running)
    return dict(name=name, definition=definition, runs=len(rows), jobs=concurrency,
                core_hours=sum(f - s for s, f in rows) / 3.6e6,
                wall_hours=(max(f for _, f in rows) - min(s for s, _ in rows)) / 3.6e6)


def merge(target, sources):
    """Runs, their statistics and provenance of `sources` into `target` (a store of the latest schema)."""
    with sqlite3.connect(target) as c:
        for k, source in enumerate(sources):
            c.execute(f"ATTACH DATABASE ? AS s{k}", (source,))
            for table in ("runs", "run_statistics", "provenance"):
                mine = [r[1] for r in c.execute(f"PRAGMA main.table_info({table})")]
                theirs = {r[1] for r in c.execute(f"PRAGMA s{k}.table_info({table})")}
                columns = ", ".join(x for x in mine if x in theirs and not (table == "provenance" and x == "id"))
                c.execute(f"INSERT OR IGNORE INTO main.{table} ({columns}) SELECT {columns} FROM s{k}.{table}")
            c.commit()
            c.execute(f"DETACH DATABASE s{k}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--stores", nargs="+", required=True)
    parser.add_argument("--work", default="/tmp/calibration")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    copies = []
    for path in args.stores:
        copy = os.path.join(args.work, os.path.basename(path))
        copy_store(path, copy)
        copies.append(copy)
    campaigns = [dict(store=os.path.basename(c), **measured(c)) for c in copies]
    # The probe, once: the first plan on a fresh store measures and records it.
    probe_db = os.path.join(args.work, "probe.db")
    if not os.path.exists(probe_db):
        sweep = os.path.join(args.work, "first.json")
        with open(sweep, "w") as f:
            f.write(campaigns[0]["definition"])
        plan(sweep, 1, probe_db)
    # Every campaign's runs, the planned one's included: what a store that ran it would say next time.
    everything = os.path.join(args.work, "all.db")
    for suffix in ("", "-wal", "-shm"):
        if os.path.exists(everything + suffix):
            os.remove(everything + suffix)
    copy_store(probe_db, everything)
    merge(everything, copies)
    rows = []
    for k, campaign in enumerate(campaigns):
        sweep = os.path.join(args.work, campaign["store"] + ".json")
        with open(sweep, "w") as f:
            f.write(campaign.pop("definition"))
        others = os.path.join(args.work, "without_" + campaign["store"])
        for suffix in ("", "-wal", "-shm"):
            if os.path.exists(others + suffix):
                os.remove(others + suffix)
        copy_store(probe_db, others)
        merge(others, [c for j, c in enumerate(copies) if j != k])
        row = dict(campaign, before=plan(sweep, campaign["jobs"]), probe=plan(sweep, campaign["jobs"], probe_db),
                   store=plan(sweep, campaign["jobs"], others), all=plan(sweep, campaign["jobs"], everything))
        rows.append(row)
        print(f"{campaign['name']:40s} jobs {campaign['jobs']}  core-h: before {row['before']['core_hours']:.4f} "
              f"probe {row['probe']['core_hours']:.4f} store {row['store']['core_hours']:.4f} "
              f"all {row['all']['core_hours']:.4f} measured {campaign['core_hours']:.4f} | wall-h: before {row['before']['wall_hours']:.4f} "
              f"probe {row['probe']['wall_hours']:.4f} store {row['store']['wall_hours']:.4f} "
              f"measured {campaign['wall_hours']:.4f}  [{row['store']['source']}]", flush=True)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(dict(command="bench/machine_calibration.py --stores " + " ".join(args.stores),
                           date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), campaigns=rows), f, indent=1)
        print("wrote", args.out)


if __name__ == "__main__":
    main()
