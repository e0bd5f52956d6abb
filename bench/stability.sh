#!/bin/sh
# Numerical stability stress suite (see bench/stability.py): every corner either runs stably
# or ends `unstable` with a message; never NaN, never a hang. Exit 1 if any case fails.
#   bench/stability.sh [--quick] [--timeout SECONDS]      (GRANULAR=path/to/granular to override)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
exec python3 "$here/stability.py" "$@"
