#!/usr/bin/env bash
# The web view's two targets (docs/BENCHMARKS.md, "Web view"), in one set of runs:
#
#   launch_scripts/view_bench.sh [--network SPEC] [--duration S] [--rounds N] [--out DIR] [--no-browser]
#                                [--browser-nice N]
#
# Runs `tdroute-router measure` (predictor + router under paced load) ROUNDS times without and
# ROUNDS times with the view attached, interleaved (off, on, off, on, ...), so both see the same
# machine load. In an "on" run the view serves a headless chromium that shows the page the whole
# time (so the view pushes, the page fetches every snapshot's delay bytes and draws them).
# Reports per run the router's request p99 (`request_service`) and the client round-trip p99
# from measure's latency.json, and, for the "on" runs, the time from the router receiving each
# snapshot to the page having drawn it (the view's /api/latency: router_received_ns ->
# shown_ns, CLOCK_MONOTONIC of one host). With --no-browser the view's only client is a
# `curl` reading the push channel (the view's own cost, without a browser's rendering on the
# same cores). The view runs at its default niceness (19); the browser at --browser-nice (19:
# a browser beside a router should run niced, docs/VIEW.md; 0 for a browser at normal
# priority). Each run's load average (1 min, at its start) is printed beside its figures, and
# the page's own timing (its network draw, push frame -> pixels) from /api/latency.
# Default network: cal from the data folder.
# Needs chromium (launch_scripts/install_browser.sh), python3 and the release binaries.
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${TDROUTE_DATA_DIR:-$(cd .. && pwd)/shared/data}"
NETWORK="sstd:$DATA/tpq-road-networks/cal"
DURATION=40
ROUNDS=3
OUT=target/view-bench
BROWSER=1
BROWSER_NICE=19
while [ $# -gt 0 ]; do
    case "$1" in
        --network) NETWORK="$2"; shift 2 ;;
        --duration) DURATION="$2"; shift 2 ;;
        --rounds) ROUNDS="$2"; shift 2 ;;
        --out) OUT="$2"; shift 2 ;;
        --no-browser) BROWSER=0; shift ;;
        --browser-nice) BROWSER_NICE="$2"; shift 2 ;;
        -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
        *) echo "view_bench.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
command -v chromium >/dev/null || { echo "view_bench.sh: chromium missing (launch_scripts/install_browser.sh)" >&2; exit 2; }
cargo build --release --quiet -p tdroute-router -p tdroute-predictor
BIN=target/release
mkdir -p "$OUT"
case "$BROWSER_NICE" in [0-9]|1[0-9]) ;; *) echo "view_bench.sh: --browser-nice $BROWSER_NICE: expected 0..19" >&2; exit 2 ;; esac
echo "== $NETWORK, $ROUNDS x (without, with the view), ${DURATION}s of load each; load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== view at its default niceness; $([ "$BROWSER" = 1 ] && echo "headless chromium at nice $BROWSER_NICE" || echo "no browser: curl reads the push channel")"

# "VIEW_TICKS BROWSER_TICKS": utime + stime of the view, and of every process whose command
# line names the run's browser profile folder (chromium's renderer, GPU and utility processes).
cpu_ticks() { # VIEW_PID RUN_DIR
    local v b=0 p
    v=$(awk '{print $14 + $15}' "/proc/$1/stat" 2>/dev/null || echo 0)
    for p in $(pgrep -f -- "$2/chromium-profile" || true); do
        b=$((b + $(awk '{print $14 + $15}' "/proc/$p/stat" 2>/dev/null || echo 0)))
    done
    echo "$v $b"
}

one_run() { # MODE ROUND
    local mode=$1 round=$2 dir="$OUT/$1-$2" prefix="tdviewbench/$$/$1$2"
    mkdir -p "$dir"
    cut -d' ' -f1 /proc/loadavg > "$dir/loadavg"
    "$BIN/tdroute-router" measure --network "$NETWORK" --duration "$DURATION" --prefix "$prefix" \
        --out "$dir" > "$dir/measure.log" 2>&1 &
    local measure=$! view= browser=
    if [ "$mode" = on ]; then
        for _ in $(seq 600); do
            "$BIN/tdroute-router" status --network "$NETWORK" --prefix "$prefix" --json --timeout-ms 200 2>/dev/null \
                | grep -q '"has_snapshot":true' && break
            sleep 0.2
        done
        "$BIN/tdroute-router" view --network "$NETWORK" --prefix "$prefix" --listen 127.0.0.1:0 \
            > "$dir/view.log" 2>&1 &
        view=$!
        local url=
        for _ in $(seq 300); do url=$(grep -o 'http://[^ ]*' "$dir/view.log" | head -1) && [ -n "$url" ] && break; sleep 0.1; done
        if [ "$BROWSER" = 1 ]; then
            nice -n "$BROWSER_NICE" chromium --headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage --window-size=1200,800 \
                --user-data-dir="$dir/chromium-profile" "$url" > /dev/null 2>&1 &
        else
            curl -sN "${url}api/events" > /dev/null &
        fi
        browser=$!
        # The view stays for the load's duration (which starts about when the router has its
        # first snapshot), then leaves before measure stops the pipeline and checks that no
        # service is left.
        local end=$((SECONDS + DURATION - 2))
        local t0=$SECONDS c0
        c0=$(cpu_ticks "$view" "$dir")
        while [ $SECONDS -lt $end ] && kill -0 "$measure" 2>/dev/null; do
            curl -s -m 2 "${url}api/latency" -o "$dir/view-latency.tmp" && mv "$dir/view-latency.tmp" "$dir/view-latency.json"
            sleep 2
        done
        # CPU time of the view and of the browser's processes (or curl) over the run, as a
        # share of one core.
        echo "$c0 $(cpu_ticks "$view" "$dir") $((SECONDS - t0)) $(getconf CLK_TCK)" > "$dir/cpu"
        kill "$browser" 2>/dev/null; wait "$browser" 2>/dev/null || true
        kill "$view" 2>/dev/null; wait "$view" 2>/dev/null || true
    fi
    wait "$measure" || echo "measure exited $? ($dir/measure.log)"
    rm -rf "$dir/chromium-profile"
}

for r in $(seq "$ROUNDS"); do
    one_run off "$r"
    one_run on "$r"
done

python3 - "$OUT" "$ROUNDS" <<'PY'
import json, sys, os, statistics
out, rounds = sys.argv[1], int(sys.argv[2])
def p99(run, stage):
    j = json.load(open(os.path.join(out, run, "latency.json")))
    return next((s["p99_us"] for s in j["stages"] if s["stage"] == stage), float("nan"))
load = lambda run: open(os.path.join(out, run, "loadavg")).read().strip()
print("| round | request_service p99 without / with (us) | c_round_trip p99 without / with (us) | load average at start without / with |")
print("|---|---|---|---|")
rs = {"off": [], "on": []}; rt = {"off": [], "on": []}
for r in range(1, rounds + 1):
    for m in ("off", "on"):
        rs[m].append(p99(f"{m}-{r}", "request_service")); rt[m].append(p99(f"{m}-{r}", "c_round_trip"))
    print(f"| {r} | {rs['off'][-1]:.1f} / {rs['on'][-1]:.1f} ({100*(rs['on'][-1]/rs['off'][-1]-1):+.1f} %) | "
          f"{rt['off'][-1]:.1f} / {rt['on'][-1]:.1f} | {load(f'off-{r}')} / {load(f'on-{r}')} |")
med = statistics.median
print(f"| median | {med(rs['off']):.1f} / {med(rs['on']):.1f} ({100*(med(rs['on'])/med(rs['off'])-1):+.1f} %) | "
      f"{med(rt['off']):.1f} / {med(rt['on']):.1f} ({100*(med(rt['on'])/med(rt['off'])-1):+.1f} %) | |")
ratios = sorted(100 * (b / a - 1) for a, b in zip(rs["off"], rs["on"]))
print(f"request_service p99, with / without per round: median {med(ratios):+.1f} %, range {ratios[0]:+.1f} % .. {ratios[-1]:+.1f} %")
shown, draw, page = [], [], []
for r in range(1, rounds + 1):
    p = os.path.join(out, f"on-{r}", "view-latency.json")
    if os.path.exists(p):
        for t in json.load(open(p)):
            if t["router_received_ns"] and t["shown_ns"]:
                shown.append((t["shown_ns"] - t["router_received_ns"]) / 1e6)
            if t.get("draw_ms") is not None:
                draw.append(t["draw_ms"])
            if t.get("page_ms") is not None:
                page.append(t["page_ms"])
for r in range(1, rounds + 1):
    p = os.path.join(out, f"on-{r}", "cpu")
    if os.path.exists(p):
        v0, b0, v1, b1, secs, hz = (float(x) for x in open(p).read().split())
        print(f"on-{r}: CPU over {secs:.0f} s: view {100 * (v1 - v0) / hz / max(secs, 1):.1f} % of a core, "
              f"browser {100 * (b1 - b0) / hz / max(secs, 1):.1f} %")
for name, v in (("page's network draw", draw), ("push frame -> page drawn", page)):
    if v:
        v.sort()
        print(f"{name}: {len(v)} snapshots, p50 {v[len(v) // 2]:.1f} ms, p90 {v[min(len(v) - 1, int(0.9 * len(v)))]:.1f} ms, max {v[-1]:.1f} ms")
if shown:
    shown.sort()
    q = lambda f: shown[min(len(shown) - 1, int(f * len(shown)))]
    print(f"router received -> page drawn: {len(shown)} snapshots, p50 {q(0.5):.1f} ms, p90 {q(0.9):.1f} ms, "
          f"p99 {q(0.99):.1f} ms, max {shown[-1]:.1f} ms; within 200 ms: {sum(1 for s in shown if s <= 200)}/{len(shown)}")
else:
    print("router received -> page drawn: no snapshot timed (see the on-*/view.log files)")
PY
