#!/usr/bin/env python3
"""Peak resident memory of `granular simulate` against N (H = 50 d, a short shear after the
preparation), from GNU time's "%M" (maximum resident set size of the exec'ed process; a
Python-forked child's own ru_maxrss would include the forked interpreter's pages).

  bench/memory.py [--grains 500,1000,2000,4000,8000] [--json bench/out/memory.json]
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402


def peak_rss_mb(command):
    report = os.path.join(peers.BENCH, "out", "memory_time.txt")
    p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", report] + command, env=peers.ONE_CORE,
                       capture_output=True, text=True)
    kilobytes = float(open(report).read().split()[-1])
    return kilobytes / 1024.0, json.loads(p.stdout) if p.stdout.strip() else {}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", default="500,1000,2000,4000,8000")
    parser.add_argument("--json", default=os.path.join(peers.BENCH, "out", "memory.json"))
    args = parser.parse_args()
    rows = []
    for grains in (int(g) for g in args.grains.split(",")):
        command = [peers.GRANULAR, "simulate", "--grains", str(grains), "--height", "50", "--S", "1000",
                   "--I", "0.01", "--mu-p", "0.4", "--transient-strain", "0.02", "--min-strain", "0.02",
                   "--max-strain", "0.05", "--rel-tol", "0", "--json"]
        start = time.perf_counter()
        rss, result = peak_rss_mb(command)
        rows.append(dict(grains=grains, peak_rss_mb=rss, seconds=time.perf_counter() - start,
                         status=result.get("status")))
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    with open(args.json, "w") as out:
        json.dump(dict(command=" ".join(sys.argv), rows=rows), out, indent=1)
    base = rows[0]
    lines = ["| N | peak RSS [MB] | growth per 1000 grains [MB] |", "|---:|---:|---:|"]
    for r in rows:
        slope = (r["peak_rss_mb"] - base["peak_rss_mb"]) / (r["grains"] - base["grains"]) * 1000 \
            if r is not base else float("nan")
        lines.append(f"| {r['grains']} | {r['peak_rss_mb']:.1f} | {slope:.2f} |")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
