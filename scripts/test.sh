#!/usr/bin/env bash
# The whole test suite from nothing: setup, Release build, every test; then the fast tests
# again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
# A real single-node Slurm for the Slurm tests (they skip themselves without SLURM_CONF). The
# assignment makes a failed start fail the script (a bare eval "$(...)" would hide it).
slurm_environment="$(scripts/slurm-start.sh)"
eval "$slurm_environment"
trap scripts/slurm-stop.sh EXIT
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 1200)

# -g1: line tables only, enough for the sanitizers' reports, and a faster build than -g.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DGRANULAR_SANITIZE=ON -DBUILD_TESTING=ON \
  -DGRANULAR_WERROR=ON >/dev/null
cmake --build build-asan -j"$(nproc)"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -L fast -j"$(nproc)" --timeout 1200)
echo "all tests passed"
