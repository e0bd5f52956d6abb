#!/bin/sh
# Regenerates the performance tables (ratio against LAMMPS, time to accuracy, step/stage/
# scaling/skip benchmarks, memory) and prints them as markdown on stdout.
#   bench/report.sh                 measure everything again (about an hour on 2 shared cores)
#   bench/report.sh --quick         S = 1000 ratio table only (3 repetitions) + the step benchmarks
#   bench/report.sh --render        no measuring: print the tables from bench/out/*.json
# Uses build-bench/ (cmake -S . -B build-bench && cmake --build build-bench --target granular
# engine_step_bench) unless GRANULAR / BENCH_BUILD say otherwise. One core per code, one code at
# a time; the LAMMPS peer is Debian's `lmp` on bench/lammps/shear_cell.in.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${BENCH_BUILD:-$root/build-bench}
export GRANULAR=${GRANULAR:-$build/bin/granular}
mode=${1:-full}
out=$here/out
mkdir -p "$out" "$out/gbench"

step_bench() {
  (cd "$out/gbench" && OMP_NUM_THREADS=1 "$build/bin/engine_step_bench" \
      --benchmark_out="$out/engine_step_bench.json" --benchmark_out_format=json "$@" >&2)
}

case $mode in
  --render) ;;
  --quick)
    python3 "$here/lammps_side_by_side.py" --reps 3 --points 1000:0.4,1000:0 >&2
    step_bench --benchmark_filter='BM_ShearStep/|BM_Stage_'
    ;;
  full|--full)
    python3 "$here/lammps_side_by_side.py" --reps 5 >&2
    python3 "$here/time_to_accuracy.py" >&2
    step_bench
    python3 "$here/memory.py" >&2
    ;;
  *) echo "usage: bench/report.sh [--quick|--render]" >&2; exit 2 ;;
esac
python3 "$here/report.py"
