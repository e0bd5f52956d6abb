#!/usr/bin/env bash
# The main job from nothing: installs what is missing, builds the `granular` executable only (the
# test binaries are scripts/build.sh's), and runs `granular serve` on the embedded default
# database (granular.db) with the demo campaign; dashboard on http://127.0.0.1:8080. Stop with
# Ctrl-C (running runs are checkpointed); run it again to resume.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh --target granular
exec build/bin/granular serve --db granular.db --sweep sweeps/examples/demo.json "$@"
