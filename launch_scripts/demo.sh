#!/usr/bin/env bash
# The tdroute demo (README): predictor, router and a tracking client on one machine.
#
#   launch_scripts/demo.sh [NETWORK_SPEC] [--duration SECONDS] [--speed-factor F] [--view [ADDR:PORT]]
#   launch_scripts/demo.sh osm:../shared/data/osm/andorra-latest.osm.pbf   # a real map
#   launch_scripts/demo.sh --view --duration 600   # and watch it in a browser (docs/VIEW.md)
#
# Builds the release binaries if needed, starts `tdroute-predictor run` and `tdroute-router run`
# on NETWORK_SPEC (default `builtin`, the built-in city), then tracks routes with
# `tdroute-router ask --track` so you see them replanned as the predicted traffic changes, prints
# the router's status, and stops everything on Ctrl-C or after --duration (default 30 s). Every
# run uses its own service prefix (demo/<pid>) and checks that no iceoryx2 service of it is left
# in shared memory afterwards (exit status 1 if one is, or if the router stopped early). Logs go
# to target/demo-<pid>/. With --view it also starts `tdroute-router view` (default
# 127.0.0.1:8080) and prints the URL to open.
set -euo pipefail
cd "$(dirname "$0")/.."

NETWORK=builtin
DURATION=30
SPEED=60
VIEW=
while [ $# -gt 0 ]; do
    case "$1" in
        --view)
            VIEW=127.0.0.1:8080
            if [ $# -gt 1 ] && [[ "$2" == *:[0-9]* ]]; then VIEW="$2"; shift; fi
            shift ;;
        --duration) DURATION="$2"; shift 2 ;;
        --speed-factor) SPEED="$2"; shift 2 ;;
        -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
        -*) echo "demo.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
        *) NETWORK="$1"; shift ;;
    esac
done

BIN=target/release
if [ ! -x "$BIN/tdroute-router" ] || [ ! -x "$BIN/tdroute-predictor" ] || [ -n "$(find router predictor common -newer "$BIN/tdroute-router" -name '*.rs' -print -quit)" ]; then
    echo "== building release binaries (first time: a few minutes)"
    cargo build --release --quiet -p tdroute-router -p tdroute-predictor
fi

PREFIX="demo/$$"
LOGS="target/demo-$$"
mkdir -p "$LOGS"
PIDS=()
CLEANED=0
FAILED=0

cleanup() {
    [ "$CLEANED" = 1 ] && return
    CLEANED=1
    trap - INT TERM
    echo
    echo "== stopping"
    for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -KILL "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    if left=$("$BIN/tdroute-router" services --network "$NETWORK" --prefix "$PREFIX"); then
        echo "== shared memory: no service of prefix $PREFIX left"
    else
        echo "== WARNING: services left in shared memory: $left" >&2
        FAILED=1
    fi
    echo "== logs in $LOGS/"
    # Non-zero when something went wrong (CI runs the demo as a smoke test).
    [ "$FAILED" = 0 ] || exit 1
}
trap cleanup EXIT
STOP=0
trap 'STOP=1' INT TERM

echo "== network $NETWORK, prefix $PREFIX, ${DURATION}s, ${SPEED}x simulated time"
"$BIN/tdroute-predictor" run --network "$NETWORK" --prefix "$PREFIX" --speed-factor "$SPEED" \
    --publish-period 1 --quiet 2> "$LOGS/predictor.log" &
PIDS+=($!)
"$BIN/tdroute-router" run --network "$NETWORK" --prefix "$PREFIX" --period 1 --verbose \
    2> "$LOGS/router.log" &
PIDS+=($!)

# Wait for the router to hold a snapshot.
for _ in $(seq 100); do
    if "$BIN/tdroute-router" status --network "$NETWORK" --prefix "$PREFIX" --json --timeout-ms 200 2>/dev/null \
        | grep -q '"has_snapshot":true'; then break; fi
    sleep 0.2
done

if [ -n "$VIEW" ]; then
    "$BIN/tdroute-router" view --network "$NETWORK" --prefix "$PREFIX" --listen "$VIEW" \
        > "$LOGS/view.log" 2>&1 &
    PIDS+=($!)
    for _ in $(seq 100); do grep -q '^view: http' "$LOGS/view.log" 2>/dev/null && break; sleep 0.1; done
    if URL=$(grep -o 'http://[^ ]*' "$LOGS/view.log" | head -1); then
        echo "== view: open $URL in a browser"
    else
        echo "== view did not start:" >&2; cat "$LOGS/view.log" >&2; FAILED=1
    fi
fi

# Pick route ends: opposite corners by node id, then other pairs. On an OpenStreetMap extract
# the ends are places (the nearest road node to LAT,LON; Andorra and Monaco have their own).
ENDS=(--from --to)
if [ "${NETWORK%%:*}" = builtin ]; then
    PAIRS=("0 288" "16 272" "144 0" "280 8")
    [ "$NETWORK" = builtin:small ] && PAIRS=("0 24" "4 20" "12 0")
elif [ "${NETWORK%%:*}" = osm ]; then
    ENDS=(--from-coord --to-coord)
    case "$NETWORK" in
        # Andorra la Vella -> Pas de la Casa, Encamp -> La Massana, Sant Julia -> Canillo
        *andorra*) PAIRS=("42.5078,1.5211 42.5425,1.7334" "42.5347,1.5805 42.5453,1.5149" "42.4637,1.4913 42.5676,1.5981") ;;
        # Monte-Carlo -> Fontvieille, the port -> Larvotto
        *monaco*) PAIRS=("43.7396,7.4278 43.7311,7.4169" "43.7350,7.4213 43.7448,7.4369") ;;
        *) PAIRS=("0 1000" "1000 0"); ENDS=(--from --to) ;;
    esac
else
    PAIRS=("0 1000" "1000 0")
fi

END=$((SECONDS + DURATION))
i=0
while [ $SECONDS -lt $END ] && [ "$STOP" = 0 ]; do
    read -r FROM TO <<< "${PAIRS[$((i % ${#PAIRS[@]}))]}"
    echo "== tracking a route $FROM -> $TO (departing now; updates as new snapshots land)"
    LEFT=$((END - SECONDS))
    # In the background plus `wait`: a Ctrl-C then interrupts the wait and runs the trap at
    # once (bash defers traps while a foreground child runs and ignores a SIGINT it handled).
    "$BIN/tdroute-router" ask --network "$NETWORK" --prefix "$PREFIX" "${ENDS[0]}" "$FROM" "${ENDS[1]}" "$TO" \
        --track --for "$LEFT" &
    CLIENT=$!
    PIDS+=("$CLIENT")
    wait "$CLIENT" || true
    # Stop if the router is gone (e.g. it got the Ctrl-C first).
    kill -0 "${PIDS[1]}" 2>/dev/null || { echo "== router stopped"; FAILED=1; break; }
    i=$((i + 1))
done

if [ "$STOP" = 1 ]; then
    echo "== interrupted"
elif kill -0 "${PIDS[1]}" 2>/dev/null; then
    echo "== router status"
    "$BIN/tdroute-router" status --network "$NETWORK" --prefix "$PREFIX" || true
fi
