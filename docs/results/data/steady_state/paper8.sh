#!/bin/sh
# The paper's scene (N 2000, H 50, defaults) with engine 8: the rows of steady_state.md §8.
# Usage: sh paper8.sh [granular binary] ; writes paper8/*.json, then: python3 paper8.py paper8
set -e
G=${1:-granular}
mkdir -p paper8
for mu in 0 0.4; do for I in 0.2 0.1; do
  "$G" simulate --S 1000 --I $I --mu-p $mu --json > paper8/S1000_I${I}_mu$mu.json
done; done
# Low I: 30 strain (about 30 and 12 CPU-minutes).
"$G" simulate --S 1000 --I 0.01 --mu-p 0.4 --max-strain 30 --json > paper8/S1000_I0.01_mu0.4.json
"$G" simulate --S 1000 --I 0.003 --mu-p 0.4 --max-strain 30 --json > paper8/S1000_I0.003_mu0.4.json
# The same at the default max_strain 50 (about 50 CPU-minutes): the same trajectory to strain 30.
"$G" simulate --S 1000 --I 0.003 --mu-p 0.4 --json > paper8/S1000_I0.003_mu0.4_max50.json
# Soft corners (μp 0).
for pt in "20 0.06" "50 0.2" "20 0.1"; do set -- $pt
  "$G" simulate --S $1 --I $2 --mu-p 0 --json > paper8/S$1_I$2_mu0.json || true
done
