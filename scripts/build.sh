#!/usr/bin/env bash
# Configures and builds into build/ (Release, tests, warnings as errors); the executable lands at
# build/bin/granular. Extra arguments go to `cmake --build`, e.g. `--target granular`.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DGRANULAR_WERROR=ON >/dev/null
cmake --build build -j"$(nproc)" "$@"
