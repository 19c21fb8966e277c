#!/usr/bin/env bash
# Pipeline latency measurement: builds release, runs predictor + router + a
# client load for --duration seconds under its own service prefix, prints p50/p90/p99/p99.9/max
# per stage and writes latency.json, latency.csv, latency.png into --out.
#
#   launch_scripts/latency.sh [--duration S] [--network SPEC] [--out DIR] [--bench] [measure options]
#
# --bench adds the snapshot hand-off benchmark (4 KB vs 40 MB vs a Unix socket) and, without
# --network, runs on the paper's cal network (docs/BENCHMARKS.md "Pipeline"). Every other option
# goes to `tdroute-router measure` (see `tdroute-router measure --help`).
#
# Stopping: Ctrl-C (or SIGTERM) ends the load early and still writes the report; the predictor
# and router (in their own process group, so a terminal's Ctrl-C reaches only `measure`) are
# then stopped with SIGTERM, which removes their shared memory.
set -euo pipefail
cd "$(dirname "$0")/.."

duration=30
out=target/latency
network=""
rest=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --duration) duration="${2:?--duration needs a value}"; shift 2 ;;
        --out) out="${2:?--out needs a value}"; shift 2 ;;
        --network) network="${2:?--network needs a value}"; shift 2 ;;
        -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
        *) rest+=("$1"); shift ;;
    esac
done

cargo build --release --locked -p tdroute-router -p tdroute-predictor
prefix="tdlatency/$$"
args=(measure --duration "$duration" --out "$out" --prefix "$prefix")
[[ -n "$network" ]] && args+=(--network "$network")
code=0
# `measure` handles SIGINT/SIGTERM itself (stops the load, then its children); forward them.
target/release/tdroute-router "${args[@]}" "${rest[@]}" &
pid=$!
trap 'kill -TERM "$pid" 2>/dev/null || true' INT TERM
wait "$pid" || code=$?
# A signal interrupts the first wait: wait again for the real exit.
if kill -0 "$pid" 2>/dev/null; then code=0; wait "$pid" || code=$?; fi
trap - INT TERM

# `measure` itself checks that no service of its prefix is left in shared memory after the
# predictor and router stopped, and exits non-zero if one is.
exit "$code"
