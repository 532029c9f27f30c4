#!/usr/bin/env bash
# Status GETs (wrk, 2 threads, 16 connections, 10 s) while two long PDE jobs keep both solver
# threads busy, the release binary on SQLite. Usage: bench/wrk_busy.sh SOLVER_NICE (0 or 10).
set -eu
cd "$(dirname "$0")/.."
work=$(mktemp -d)
printf 'solver_nice = %s\n' "$1" > $work/c.toml
"${BIN:-target/release/stochtower}" serve --bind 127.0.0.1:0 --database $work/b.db --workers 2 --config $work/c.toml > $work/out 2>$work/log &
pid=$!
for _ in $(seq 100); do grep -q listening $work/out && break; sleep 0.1; done
URL=$(sed -n 's/.*listening on //p' $work/out)
long='{"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}}, "options": {"solver": "power", "tolerance": 1e-300, "max_iterations": 1000000}}}'
job=$(curl -s -X POST -H 'Content-Type: application/json' -H 'Prefer: respond-async' -d '{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}}' $URL/processes/modal/execution | python3 -c 'import json,sys; print(json.load(sys.stdin)["jobID"])')
for i in 1 2; do curl -s -o /dev/null -X POST -H 'Content-Type: application/json' -H 'Prefer: respond-async' -d "$long" $URL/processes/pde/execution; done
sleep 2
ps -L -o tid,ni,pcpu,comm -p $pid | grep -E "solver|NI" | head -4
wrk -t2 -c16 -d10s --latency $URL/jobs/$job | grep -E "Requests/sec|50%|99%"
kill $pid; wait 2>/dev/null; rm -rf $work
