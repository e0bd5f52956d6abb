#!/usr/bin/env bash
# Configures and builds into build/ (Release); the executable lands at build/bin/granular.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
