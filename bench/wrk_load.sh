#!/usr/bin/env bash
# The request path under load, as an external client sees it (issue 25): wrk (Debian's `wrk`)
# against a started release binary on SQLite with 2 workers draining `modal` jobs, the queue cap
# raised so that it is not what answers, auth = "none". Three runs of 10 s, 2 threads, 16
# keep-alive connections: async submissions, status GETs of one job, the job listing.
# Usage: bench/wrk_load.sh [path/to/stochtower]   (default target/release/stochtower)
# Compare with another server by pointing URL= at it (then nothing is started here);
# EXTRA_CONFIG='solver_nice = 0' adds lines to the started server's configuration.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/stochtower}
command -v wrk >/dev/null || { echo "needs wrk (apt-get install wrk)" >&2; exit 2; }
work=$(mktemp -d)
server=""
trap '[ -n "$server" ] && kill $server 2>/dev/null; wait 2>/dev/null; rm -rf "$work"' EXIT
if [ -z "${URL:-}" ]; then
  printf 'max_queued_jobs = 10000000\n%s\n' "${EXTRA_CONFIG:-}" >"$work/config.toml"
  "$bin" serve --bind 127.0.0.1:0 --database "$work/wrk.db" --workers 2 --config "$work/config.toml" >"$work/out" 2>"$work/log" &
  server=$!
  for _ in $(seq 100); do grep -q listening "$work/out" && break; sleep 0.1; done
  URL=$(sed -n 's/.*listening on //p' "$work/out")
fi
body='{"inputs": {"structure": {"tower": "nrel5mw-thesis"}, "options": {"modes": 3}}}'
cat >"$work/submit.lua" <<LUA
wrk.method = "POST"
wrk.body = '$body'
wrk.headers["Content-Type"] = "application/json"
wrk.headers["Prefer"] = "respond-async"
LUA
job=$(curl -s -X POST -H 'Content-Type: application/json' -H 'Prefer: respond-async' -d "$body" "$URL/processes/modal/execution" | python3 -c 'import json,sys; print(json.load(sys.stdin)["jobID"])')
echo "server $URL"
echo "== async submissions (the workers drain them meanwhile)"
wrk -t2 -c16 -d10s --latency -s "$work/submit.lua" "$URL/processes/modal/execution"
echo "== status GETs of one job (the workers still draining)"
wrk -t2 -c16 -d10s --latency "$URL/jobs/$job"
echo "== the job listing, 50 a page"
wrk -t2 -c16 -d10s --latency "$URL/jobs?limit=50"
curl -s "$URL/healthz"; echo
