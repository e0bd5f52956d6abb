#!/bin/sh
# The paper's scene (N 2000, H 50, defaults) with engine 9: the rows of steady_state.md §9.
# Usage: sh paper9.sh [granular binary] ; writes paper9/*.json (with their series), then:
#   python3 paper9.py paper9 ../../img/rate_hold.svg
# About 3 CPU-hours in all; two at a time on two cores: I 0.003 ~35 min each, I 0.01 ~7 min,
# I >= 0.1 ~1.5 min, the soft corners ~1 min.
set -e
G=${1:-granular}
mkdir -p paper9
for mu in 0 0.4; do for I in 0.2 0.1; do
  "$G" simulate --S 1000 --I $I --mu-p $mu --json --series > paper9/S1000_I${I}_mu$mu.json
done; done
"$G" simulate --S 1000 --I 0.01 --mu-p 0.4 --max-strain 30 --json --series > paper9/S1000_I0.01_mu0.4.json
# I 0.003 at the default max_strain 50, two realizations.
"$G" simulate --S 1000 --I 0.003 --mu-p 0.4 --json --series > paper9/S1000_I0.003_mu0.4_max50.json
"$G" simulate --S 1000 --I 0.003 --mu-p 0.4 --seed 2 --json --series > paper9/S1000_I0.003_mu0.4_seed2.json
# Soft corners (μp 0); S 20, I 0.06 in four realizations (its deepest contacts reach the bound).
for pt in "20 0.06" "50 0.2" "20 0.1"; do set -- $pt
  "$G" simulate --S $1 --I $2 --mu-p 0 --json --series > paper9/S$1_I$2_mu0.json || true
done
for seed in 2 3 4; do
  "$G" simulate --S 20 --I 0.06 --mu-p 0 --seed $seed --json --series > paper9/S20_I0.06_mu0_seed$seed.json || true
done
