#!/usr/bin/env bash
# Pipeline latency measurement: builds release, runs predictor + router + a
# client load for --duration seconds under its own service prefix, prints p50/p90/p99/p99.9/max
# per stage and writes latency.json, latency.csv, latency.png into --out.
#
#   launch_scripts/latency.sh [--duration S] [--network SPEC] [--out DIR] [--bench] [measure options]
#   launch_scripts/latency.sh --stress [--quick] [--duration S] [--network SPEC] [--out DIR]
#
# --bench adds the snapshot hand-off benchmark (4 KB vs 40 MB vs a Unix socket) and, without
# --network, runs on the paper's cal network (docs/BENCHMARKS.md "Pipeline"). Every other option
# goes to `tdroute-router measure` (see `tdroute-router measure --help`).
#
# --stress: proof under load (docs/BENCHMARKS.md "Under load"). On cal (from the data folder)
# unless --network: the scheduling-latency floor first (cyclictest from Debian's rt-tests,
# SCHED_FIFO 90, one thread per core, idle and then under the load), then a competing load on
# every core (stress-ng --cpu N --vm 1, installed with apt-get if missing; else measure's
# built-in burner) during `measure --stress`: the pipeline with 1000 tracked routes and paced
# requests, without and then with the real-time profile, --duration seconds each (default 300,
# 10 minutes in all; --quick 30 each, for CI). Every row is reported; nothing is asserted.
#
# Stopping: Ctrl-C (or SIGTERM) ends the load early and still writes the report; the predictor
# and router (in their own process group, so a terminal's Ctrl-C reaches only `measure`) are
# then stopped with SIGTERM, which removes their shared memory.
set -euo pipefail
cd "$(dirname "$0")/.."

duration=""
out=target/latency
network=""
stress=0
quick=0
rest=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --duration) duration="${2:?--duration needs a value}"; shift 2 ;;
        --out) out="${2:?--out needs a value}"; shift 2 ;;
        --network) network="${2:?--network needs a value}"; shift 2 ;;
        --stress) stress=1; shift ;;
        --quick) quick=1; shift ;;
        -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
        *) rest+=("$1"); shift ;;
    esac
done
if [[ $quick == 1 && $stress == 0 ]]; then
    echo "error: --quick goes with --stress" >&2; exit 2
fi

cargo build --release --locked -p tdroute-router -p tdroute-predictor
prefix="tdlatency/$$"
if [[ $stress == 1 ]]; then
    [[ -z "$duration" ]] && { [[ $quick == 1 ]] && duration=30 || duration=300; }
    if [[ -z "$network" ]]; then
        data="${TDROUTE_DATA_DIR:-$(cd .. && pwd)/shared/data}"
        network="sstd:$data/tpq-road-networks/cal"
    fi
    mkdir -p "$out"
    ncpu=$(nproc)
    # Debian packages for the load and the floor, when root and apt can get them.
    want=()
    command -v stress-ng >/dev/null || want+=(stress-ng)
    command -v cyclictest >/dev/null || want+=(rt-tests)
    if [[ ${#want[@]} -gt 0 && $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
        echo "latency.sh: installing ${want[*]} (apt-get)" >&2
        { apt-get install -y -q "${want[@]}" || { apt-get update -q && apt-get install -y -q "${want[@]}"; }; } \
            > "$out/apt.log" 2>&1 || echo "latency.sh: apt-get failed (see $out/apt.log)" >&2
    fi
    [[ $quick == 1 ]] && cyc_s=5 || cyc_s=15
    cyclic() {  # $1: label; prints the worst max latency (us) over the threads
        if ! command -v cyclictest >/dev/null; then echo "n/a"; return; fi
        cyclictest -m -p 90 -t "$ncpu" -a -i 500 -D "$cyc_s" -q > "$out/cyclictest-$1.txt" 2>&1 || true
        awk '/Max:/ { for (i = 1; i <= NF; i++) if ($i == "Max:") m = ($(i+1) > m ? $(i+1) : m) }
             END { print (m == "" ? "n/a" : m) }' "$out/cyclictest-$1.txt"
    }
    load_pids=()
    stop_load() {
        [[ ${#load_pids[@]} -gt 0 ]] || return 0
        kill -TERM "${load_pids[@]}" 2>/dev/null || true
        wait "${load_pids[@]}" 2>/dev/null || true
        load_pids=()
    }
    trap 'stop_load' EXIT
    idle_max=$(cyclic idle)
    burn=()
    if command -v stress-ng >/dev/null; then
        stress-ng --cpu "$ncpu" --vm 1 --vm-bytes 256M --quiet > "$out/stress-ng.log" 2>&1 &
        load_pids=($!)
        loadname="stress-ng --cpu $ncpu --vm 1 --vm-bytes 256M"
    else
        burn=(--burn "$ncpu")
        loadname="measure's built-in burner ($ncpu threads)"
        # The floor under the same kind of load: busy loops of our own for cyclictest's run.
        for _ in $(seq "$ncpu"); do ( while :; do :; done ) & load_pids+=($!); done
    fi
    sleep 1
    load_max=$(cyclic load)
    [[ ${#burn[@]} -gt 0 ]] && stop_load
    echo "cyclictest max (us, SCHED_FIFO 90, $ncpu threads, ${cyc_s} s): idle $idle_max, under load $load_max ($loadname)" \
        | tee "$out/cyclictest.txt"
    printf '{"idle_max_us": "%s", "load_max_us": "%s", "load": "%s", "seconds": %s}\n' \
        "$idle_max" "$load_max" "$loadname" "$cyc_s" > "$out/cyclictest.json"
    code=0
    target/release/tdroute-router measure --stress --network "$network" --duration "$duration" \
        --out "$out" --prefix "$prefix" "${burn[@]}" "${rest[@]}" &
    pid=$!
    trap 'kill -TERM "$pid" 2>/dev/null || true' INT TERM
    wait "$pid" || code=$?
    if kill -0 "$pid" 2>/dev/null; then code=0; wait "$pid" || code=$?; fi
    trap - INT TERM
    stop_load
    trap - EXIT
    echo "load during the runs: $loadname; cyclictest: idle $idle_max us, under load $load_max us"
    exit "$code"
fi
[[ -z "$duration" ]] && duration=30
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
