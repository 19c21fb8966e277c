#!/usr/bin/env bash
# The C API's round trip next to the Rust client's, on the same live router (release builds):
# starts a predictor and a router on a network (default builtin), then runs the C bench and
# the Rust bench alternately, ROUNDS times each (default 3) with N asks each (default 5000),
# and prints every run's JSON line and the ratio of the medians. docs/BENCHMARKS.md records it.
#
#   launch_scripts/capi_bench.sh [--network SPEC] [--rounds R] [--asks N] [--pair FROM TO]
set -euo pipefail
cd "$(dirname "$0")/.."
spec=builtin; rounds=3; asks=5000; from=3; to=296
while [ $# -gt 0 ]; do
    case "$1" in
        --network) spec=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        --asks) asks=$2; shift 2 ;;
        --pair) from=$2; to=$3; shift 3 ;;
        *) echo "capi_bench.sh: unknown argument $1" >&2; exit 2 ;;
    esac
done
./launch_scripts/build_c_examples.sh >/dev/null
cargo build --release --locked -p tdroute-capi --example rust_roundtrip 2>/dev/null
bin=target/release
prefix="capibench/$$"
case "$spec" in builtin|builtin:city) net=city ;; builtin:*) net=${spec#builtin:} ;; *) net=$(basename "${spec#*:}") ;; esac
"$bin/tdroute-predictor" run --network "$spec" --prefix "$prefix" --quiet &
pred=$!
"$bin/tdroute-router" run --network "$spec" --prefix "$prefix" > /dev/null &
router=$!
trap 'kill -TERM $pred $router 2>/dev/null; wait $pred $router 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do
    "$bin/tdroute-router" status --prefix "$prefix" --network "$spec" --json 2>/dev/null | grep -q '"has_snapshot": *1' && break
    sleep 0.2
done
# The predictor's rollout takes a core for a third of every period; with only two cores it
# lands on one bench or the other at random. Pause it while the benches run (the router keeps
# the snapshot it has), so both clients meet the same quiet router.
kill -STOP $pred
c50=(); r50=()
for i in $(seq 1 "$rounds"); do
    c=$("$bin/c-examples/tdroute_bench" "$prefix" "$net" "$from" "$to" "$asks"); echo "$c"
    r=$("$bin/examples/rust_roundtrip" "$prefix" "$net" "$from" "$to" "$asks"); echo "$r"
    c50+=("$(sed 's/.*"p50_us":\([0-9.]*\).*/\1/' <<<"$c")")
    r50+=("$(sed 's/.*"p50_us":\([0-9.]*\).*/\1/' <<<"$r")")
done
kill -CONT $pred
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
cm=$(median "${c50[@]}"); rm=$(median "${r50[@]}")
awk -v c="$cm" -v r="$rm" 'BEGIN { printf "capi_bench.sh: round trip p50, median of the runs: C %.2f us, Rust %.2f us, C/Rust %.3f (C adds %.2f us)\n", c, r, c / r, c - r }'
