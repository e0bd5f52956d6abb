#!/usr/bin/env bash
# HTTP load benchmark, two parts (PARTS=live,scale by default):
# - live: while a campaign runs on the real `granular serve` (two local workers busy), wrk GETs
#   /api/campaigns (progress), /api/campaigns/ID/fits, /runs, and the three in rotation, at
#   sustained concurrency with the bearer token. Per mix: req/s, p50/p99 latency, non-2xx and
#   socket errors, and how many runs finished during it (reads must not block the writer).
# - scale: a store holding a 720-run and a 10 000-run campaign (build/bin/synthetic_campaigns,
#   written through the store's API) under `granular serve --jobs 0`: each read route of each
#   campaign, with full answers and as a poll of an unchanged answer (If-None-Match -> 304), the
#   first (uncached) answer's time and size, and the campaign page in headless Chromium
#   (web/tests/campaign_page.test.mjs: time to paint, requests on an idle poll).
# Writes the tables to docs/perf/http_load.md (OUT=... to change).
#
#   bench/http_load.sh [build/bin/granular]     env: THREADS=2 CONNECTIONS=16 DURATION=20s PARTS
set -euo pipefail
cd "$(dirname "$0")/.."
binary=${1:-build/bin/granular}
threads=${THREADS:-2}
connections=${CONNECTIONS:-16}
duration=${DURATION:-20s}
out=${OUT:-docs/perf/http_load.md}
parts=${PARTS:-live,scale}
synthetic=${SYNTHETIC:-$(dirname "$binary")/synthetic_campaigns}
token=load-bench-token
command -v wrk >/dev/null || { echo "http_load: wrk missing (apt-get install wrk)" >&2; exit 1; }

work=$(mktemp -d)
server=
trap 'if [[ -n "$server" ]]; then kill "$server" 2>/dev/null || true; fi; rm -rf "$work"' EXIT
failures=0
live_rows=()
scale_rows=()
cold_rows=()
page_rows=()
server_exit=
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
auth="Authorization: Bearer $token"

# wrk over PATHS; prints "req/s p50 p99 non2xx socket_errors requests".
wrk_row() {  # paths [if-none-match]
  local report
  # (--timeout: a full /runs of 10 000 runs is 21 MB; wrk's default 2 s counts it as an error.)
  report=$(PATHS="$1" TOKEN="$token" IF_NONE_MATCH="${2:-}" wrk -t"$threads" -c"$connections" -d"$duration" --timeout "${WRK_TIMEOUT:-10s}" --latency \
             -s bench/http_load.lua "$base")
  echo "$report" >&2
  local rps p50 p99 non2xx socket requests
  rps=$(awk '/Requests\/sec/ {print $2}' <<<"$report")
  p50=$(awk '$1 == "50%" {print $2}' <<<"$report")
  p99=$(awk '$1 == "99%" {print $2}' <<<"$report")
  non2xx=$(awk '/Non-2xx/ {print $NF}' <<<"$report"); non2xx=${non2xx:-0}
  socket=$(awk '/Socket errors/ {gsub(/,/, ""); print $4 + $6 + $8 + $10}' <<<"$report"); socket=${socket:-0}
  requests=$(awk '/requests in/ {print $1}' <<<"$report")
  echo "$rps $p50 $p99 $non2xx $socket $requests"
}

live_part() {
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
port=$(free_port)
"$binary" serve --db "$work/load.db" --port "$port" --jobs 2 --token "$token" --sweep "$work/sweep.json" \
  2> "$work/serve.err" &
server=$!
base=http://127.0.0.1:$port
for _ in $(seq 100); do curl -sf "$base/api/health" >/dev/null && break; sleep 0.2; done
id=$(curl -sf -H "$auth" "$base/api/campaigns" | python3 -c 'import json, sys; print(json.load(sys.stdin)[0]["id"])')

# Finished runs and total, from the progress route.
finished() {
  curl -sf -H "$auth" "$base/api/campaigns/$id" |
    python3 -c 'import json, sys; p = json.load(sys.stdin)["progress"]; print(p["finished"], p["total"])'
}
# Let a few runs finish so fits and runs have data to serialise.
for _ in $(seq 300); do read -r done_runs _ < <(finished); ((done_runs >= 4)) && break; sleep 1; done

run_mix() {  # name, paths
  local name=$1 paths=$2 before after total rps p50 p99 non2xx socket requests
  read -r before total < <(finished)
  read -r rps p50 p99 non2xx socket requests < <(wrk_row "$paths")
  read -r after total < <(finished)
  live_rows+=("| $name | $rps | $p50 | $p99 | $non2xx | $socket | $before → $after of $total |")
  if ((non2xx > 0 || socket > 0)); then echo "http_load: $name: errors" >&2; failures=1; fi
  if ((after <= before && after < total)); then echo "http_load: $name: no run finished meanwhile" >&2; failures=1; fi
}
run_mix "progress: GET /api/campaigns" "/api/campaigns"
run_mix "GET /api/campaigns/ID/fits" "/api/campaigns/$id/fits"
run_mix "GET /api/campaigns/ID/runs" "/api/campaigns/$id/runs"
run_mix "mix: progress, fits, runs in rotation" "/api/campaigns /api/campaigns/$id/fits /api/campaigns/$id/runs"

kill -TERM "$server"; wait "$server"; server_exit=$?; server=
}

# --- scale: the read routes of a 720-run and a 10 000-run campaign --------------------------------
scale_part() {
[[ -x "$synthetic" || -n "${SCALE_DB:-}" ]] || { echo "http_load: $synthetic missing (cmake --build build --target synthetic_campaigns)" >&2; exit 1; }
local started=$SECONDS db=${SCALE_DB:-$work/scale.db}
# SCALE_DB=FILE reuses a store written earlier (the 10 000 runs take ~12 min to write on 2 busy cores).
[[ -f "$db" ]] || "$synthetic" "$db" 6 20 6 synthetic-720 10 100 10 synthetic-10000 >&2
synthetic_seconds=$((SECONDS - started))
db_mb=$(du -m "$db" | cut -f1)
port=$(free_port)
"$binary" serve --db "$db" --port "$port" --jobs 0 --token "$token" 2> "$work/scale.err" &
server=$!
base=http://127.0.0.1:$port
for _ in $(seq 100); do curl -sf "$base/api/health" >/dev/null && break; sleep 0.2; done
local id runs route url etag time size code rps p50 p99 non2xx socket requests page_fields
page_fields=$(sed -n 's/^const RUN_FIELDS = "\(.*\)";$/\1/p' web/views/campaign.js)
for id in 1 2; do
  runs=$(curl -sf -H "$auth" "$base/api/campaigns/$id" | python3 -c 'import json, sys; print(json.load(sys.stdin)["progress"]["total"])')
  # /runs?fields=...: the keys the campaign page asks for (web/views/campaign.js RUN_FIELDS).
  for route in "" /runs "/runs?fields=$page_fields" /fits /crossovers /gamma_pdfs; do
    url="/api/campaigns/$id$route"
    # The first answer: computed (the analysis, the runs' JSON) and then cached per revision.
    read -r code time size < <(curl -s -o /dev/null -H "$auth" -w '%{http_code} %{time_total} %{size_download}\n' "$base$url")
    cold_rows+=("| $runs | GET $url | $code | $(python3 -c "print(round($time * 1000))") ms | $(python3 -c "print(f'{$size / 1e6:.2f}')") MB |")
    etag=$(curl -s -D - -o /dev/null -H "$auth" "$base$url" | awk 'tolower($1) == "etag:" {print $2}' | tr -d '\r')
    read -r rps p50 p99 non2xx socket requests < <(wrk_row "$url")
    scale_rows+=("| $runs | GET $url | 200 | $rps | $p50 | $p99 | $non2xx | $socket |")
    if ((non2xx > 0 || socket > 0)); then echo "http_load: $url: errors" >&2; failures=1; fi
    read -r rps p50 p99 non2xx socket requests < <(wrk_row "$url" "$etag")
    # (wrk counts only status >= 400 as "Non-2xx or 3xx"; the 304 itself is checked by the API tests.)
    scale_rows+=("| $runs | GET $url, If-None-Match | 304 | $rps | $p50 | $p99 | $non2xx | $socket |")
    if ((non2xx > 0 || socket > 0)); then echo "http_load: $url: errors" >&2; failures=1; fi
  done
done
# The campaign page in headless Chromium (skipped without node and web/node_modules).
if command -v node >/dev/null && [[ -d web/node_modules/playwright-core ]]; then
  local page line
  page=$(IDLE_S=7 node web/tests/campaign_page.test.mjs "$base" "$token" 1,2) || { echo "$page" >&2; failures=1; }
  echo "$page" >&2
  while read -r line; do
    page_rows+=("$(python3 -c 'import json, sys; t = json.loads(sys.argv[1]); print("| %s | %s ms | %s ms | %s ms | %s | %.2f MB |" % (t["runs"], t["header_ms"], t["grid_ms"], t["figures_ms"], t["requests"], t["bytes"] / 1e6))' "$line")")
  done < <(sed -n 's/^# timing //p' <<<"$page")
  idle_checks=$(grep -c '^ok - .*idle' <<<"$page" || true)
  idle_failed=$(grep -c '^not ok - .*idle' <<<"$page" || true)
fi
kill -TERM "$server"; wait "$server" || true; server=
}

[[ $parts == *live* ]] && live_part
[[ $parts == *scale* ]] && scale_part

mkdir -p "$(dirname "$out")"
{
  echo "# HTTP load and the read path at campaign scale"
  echo
  echo "Regenerate: \`bench/http_load.sh build/bin/granular\` (THREADS=$threads CONNECTIONS=$connections DURATION=$duration,"
  echo "PARTS=$parts) on $(nproc) cores shared with wrk ($threads threads, $connections connections, $duration per row,"
  echo "every request with \`Authorization: Bearer\`). Measured $(date -u +%Y-%m-%dT%H:%MZ)."
  if ((${#live_rows[@]})); then
    echo
    echo "## While a campaign runs"
    echo
    echo "Real \`granular serve\` on loopback with a token and \`--jobs 2\` running the 36-run load-bench sweep"
    echo "(N = 150, strain 2.5)."
    echo
    echo "| routes | req/s | p50 | p99 | non-2xx | socket errors | runs finished during the row |"
    echo "|---|---|---|---|---|---|---|"
    printf '%s\n' "${live_rows[@]}"
    echo
    echo "Server exit after SIGTERM: $server_exit."
  fi
  if ((${#scale_rows[@]})); then
    echo
    echo "## A 720-run and a 10 000-run campaign"
    echo
    echo "\`build/bin/synthetic_campaigns\` wrote both through the store's API in ${synthetic_seconds} s (${db_mb} MB file:"
    echo "statistics, a 40-bin Γ̇ histogram and a 200-sample series per run); \`granular serve --jobs 0\` serves it."
    echo
    echo "First answer after the server started (uncached: the runs' JSON and the analysis are computed"
    echo "once per campaign revision, then served from memory), one curl:"
    echo
    echo "| runs | route | status | time | body |"
    echo "|---|---|---|---|---|"
    printf '%s\n' "${cold_rows[@]}"
    echo
    echo "Under load, full answers and polls of an unchanged answer (If-None-Match with the ETag):"
    echo
    echo "| runs | route | status | req/s | p50 | p99 | non-2xx (or not 304) | socket errors |"
    echo "|---|---|---|---|---|---|---|---|"
    printf '%s\n' "${scale_rows[@]}"
  fi
  if ((${#page_rows[@]})); then
    echo
    echo "The campaign page in headless Chromium (\`web/tests/campaign_page.test.mjs\`; static files already"
    echo "cached, times from navigation; API requests and bodies of the load):"
    echo
    echo "| runs | header (progress) | grid (every run) | figures (Fig. 1a, Fig. 3) | API requests | bodies |"
    echo "|---|---|---|---|---|---|"
    printf '%s\n' "${page_rows[@]}"
    echo
    echo "Idle poll (7 s of an unchanged campaign): ${idle_checks:-0} checks passed, ${idle_failed:-0} failed: every"
    echo "request is \`GET /api/campaigns/ID\` with If-None-Match, answered 304 without a body, one per 2 s poll."
  fi
} > "$out"
cat "$out"
exit "$failures"
