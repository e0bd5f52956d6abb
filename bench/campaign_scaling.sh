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

seconds() {  # wall seconds of `granular run` with --jobs $1
  local start end
  start=$(date +%s.%N)
  "$granular" run "$work/scaling.json" --db "$work/jobs$1.db" --jobs "$1" > /dev/null 2> "$work/jobs$1.err"
  end=$(date +%s.%N)
  python3 -c "print(f'{$end - $start:.2f}')"
}

t1=$(seconds 1)
t2=$(seconds 2)
echo "runs=$runs grains=$grains max_strain=$max_strain cores=$(nproc) load=$(cut -d' ' -f1 /proc/loadavg)"
echo "jobs 1: ${t1} s"
echo "jobs 2: ${t2} s"
python3 -c "print(f'speed-up: {$t1 / $t2:.2f}x')"
