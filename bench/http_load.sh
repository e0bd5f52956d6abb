#!/usr/bin/env bash
# HTTP load benchmark: while a campaign runs on the real `granular serve` (two local workers
# busy), wrk GETs /api/campaigns (progress), /api/campaigns/ID/fits, /runs, and the three in
# rotation, at sustained concurrency with the bearer token. Per mix: req/s, p50/p99 latency,
# non-2xx and socket errors, and how many runs finished during it (reads must not block the
# writer). Writes the table to docs/perf/http_load.md (OUT=... to change).
#
#   bench/http_load.sh [build/bin/granular]     env: THREADS=2 CONNECTIONS=16 DURATION=20s
set -euo pipefail
cd "$(dirname "$0")/.."
binary=${1:-build/bin/granular}
threads=${THREADS:-2}
connections=${CONNECTIONS:-16}
duration=${DURATION:-20s}
out=${OUT:-docs/perf/http_load.md}
token=load-bench-token
command -v wrk >/dev/null || { echo "http_load: wrk missing (apt-get install wrk)" >&2; exit 1; }

work=$(mktemp -d)
trap 'kill "$server" 2>/dev/null || true; rm -rf "$work"' EXIT
# 36 short runs (N = 150, strain 2.5): runs finish every few seconds on 2 cores, so each wrk
# phase can show the writer kept going.
cat > "$work/sweep.json" <<'JSON'
{
  "name": "load-bench",
  "grid": {"S": [100, 1000, 10000], "I": {"logspace": [0.01, 0.2], "count": 6}, "mu_p": [0.0, 0.4]},
  "system": {"grains": 150, "height": 12, "seed": 7},
  "convergence": {"transient_strain": 0.5, "min_strain": 1, "max_strain": 2.5, "rel_tol": 0.001},
  "measure": {"sample_strain": 0.01, "gamma_pdf": true}
}
JSON
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$binary" serve --db "$work/load.db" --port "$port" --jobs 2 --token "$token" --sweep "$work/sweep.json" \
  2> "$work/serve.err" &
server=$!
base=http://127.0.0.1:$port
for _ in $(seq 100); do curl -sf "$base/api/health" >/dev/null && break; sleep 0.2; done
auth="Authorization: Bearer $token"
id=$(curl -sf -H "$auth" "$base/api/campaigns" | python3 -c 'import json, sys; print(json.load(sys.stdin)[0]["id"])')

# Finished runs and total, from the progress route.
finished() {
  curl -sf -H "$auth" "$base/api/campaigns/$id" |
    python3 -c 'import json, sys; p = json.load(sys.stdin)["progress"]; print(p["done"] + p["unconverged"] + p["failed"], p["total"])'
}
# Let a few runs finish so fits and runs have data to serialise.
for _ in $(seq 300); do read -r done_runs _ < <(finished); ((done_runs >= 4)) && break; sleep 1; done

rows=()
run_mix() {  # name, paths
  local name=$1 paths=$2 before after total report
  read -r before total < <(finished)
  report=$(PATHS="$paths" TOKEN="$token" wrk -t"$threads" -c"$connections" -d"$duration" --latency \
             -s bench/http_load.lua "$base")
  read -r after total < <(finished)
  echo "$report" >&2
  local rps p50 p99 non2xx socket
  rps=$(awk '/Requests\/sec/ {print $2}' <<<"$report")
  p50=$(awk '$1 == "50%" {print $2}' <<<"$report")
  p99=$(awk '$1 == "99%" {print $2}' <<<"$report")
  non2xx=$(awk '/Non-2xx/ {print $NF}' <<<"$report"); non2xx=${non2xx:-0}
  socket=$(awk '/Socket errors/ {gsub(/,/, ""); print $4 + $6 + $8 + $10}' <<<"$report"); socket=${socket:-0}
  rows+=("| $name | $rps | $p50 | $p99 | $non2xx | $socket | $before → $after of $total |")
  if ((non2xx > 0 || socket > 0)); then echo "http_load: $name: errors" >&2; failures=1; fi
  if ((after <= before && after < total)); then echo "http_load: $name: no run finished meanwhile" >&2; failures=1; fi
}
failures=0
run_mix "progress: GET /api/campaigns" "/api/campaigns"
run_mix "GET /api/campaigns/ID/fits" "/api/campaigns/$id/fits"
run_mix "GET /api/campaigns/ID/runs" "/api/campaigns/$id/runs"
run_mix "mix: progress, fits, runs in rotation" "/api/campaigns /api/campaigns/$id/fits /api/campaigns/$id/runs"

kill -TERM "$server"; wait "$server"; server_exit=$?

mkdir -p "$(dirname "$out")"
{
  echo "# HTTP load while a campaign runs"
  echo
  echo "Regenerate: \`bench/http_load.sh build/bin/granular\` (THREADS=$threads CONNECTIONS=$connections DURATION=$duration)."
  echo "Real \`granular serve\` on loopback with a token and \`--jobs 2\` running the 36-run load-bench sweep"
  echo "(N = 150, strain 2.5) on $(nproc) cores shared with wrk ($threads threads, $connections connections,"
  echo "$duration per row, every request with \`Authorization: Bearer\`). Measured $(date -u +%Y-%m-%dT%H:%MZ)."
  echo
  echo "| routes | req/s | p50 | p99 | non-2xx | socket errors | runs finished during the row |"
  echo "|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "Server exit after SIGTERM: $server_exit."
} > "$out"
cat "$out"
exit "$failures"
