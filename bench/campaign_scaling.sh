#!/usr/bin/env bash
# Campaign scaling: the same campaign of equal runs with --jobs 1 and --jobs 2, each into a fresh
# database; prints the wall times and the speed-up (target >= 1.9 on 2 idle cores).
#   bench/campaign_scaling.sh [path/to/granular] [runs] [grains] [max_strain]
# The runs differ only in mu_p (0.40, 0.41, ...), so each costs the same and prepares its own
# packing; rel_tol 0 makes every run go to max_strain. Run it on an otherwise idle machine.
set -euo pipefail
granular=${1:-build/bin/granular}
runs=${2:-4}
grains=${3:-400}
max_strain=${4:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mu_p=$(python3 -c "print(', '.join(f'{0.40 + 0.01 * k:.2f}' for k in range($runs)))")
cat > "$work/scaling.json" <<JSON
{"name": "scaling",
 "grid": {"S": [1000], "I": [0.05], "mu_p": [$mu_p]},
 "system": {"grains": $grains, "height": 20},
 "convergence": {"transient_strain": 0.5, "min_strain": 0.5, "max_strain": $max_strain, "rel_tol": 0},
 "measure": {"sample_strain": 0.01, "gamma_pdf": true}}
JSON

measure() {  # "wall_seconds cpu_seconds" of `granular run` with --jobs $1
  python3 - "$granular" "$work/scaling.json" "$work/jobs$1.db" "$1" <<'PY'
import resource, subprocess, sys, time
granular, sweep, db, jobs = sys.argv[1:]
start = time.monotonic()
subprocess.run([granular, "run", sweep, "--db", db, "--jobs", jobs], check=True,
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
wall = time.monotonic() - start
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
print(f"{wall:.2f} {usage.ru_utime + usage.ru_stime:.2f}")
PY
}

read -r wall1 cpu1 < <(measure 1)
read -r wall2 cpu2 < <(measure 2)
echo "runs=$runs grains=$grains max_strain=$max_strain cores=$(nproc) load before=$(cut -d' ' -f1 /proc/loadavg)"
echo "jobs 1: ${wall1} s wall, ${cpu1} s CPU"
echo "jobs 2: ${wall2} s wall, ${cpu2} s CPU"
python3 -c "print(f'speed-up (wall): {$wall1 / $wall2:.2f}x   CPU jobs2/jobs1: {$cpu2 / $cpu1:.2f} (1.00 = no parallel overhead)')"
echo "(the wall-clock speed-up only means something on an otherwise idle machine: check the load)"
