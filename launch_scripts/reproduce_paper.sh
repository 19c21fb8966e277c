#!/usr/bin/env bash
# Reproduces the paper's experiments (Section IV) end to end and goes past them; see
# docs/RESULTS.md for what each output means and how it compares with the paper.
#
#   launch_scripts/reproduce_paper.sh [--quick] [--out DIR] [--data DIR] [--jobs N]
#
#   --quick     small settings (a few minutes); the default run takes under 30 minutes on the
#               project's 2-core machine.
#   --out DIR   results folder (default: results/, gitignored). Existing files are overwritten.
#   --data DIR  the shared data folder (default: $TDROUTE_DATA_DIR, else ../shared/data beside
#               the repository). Needs tpq-road-networks/{cal,OL,TG}.{cnode,cedge}; the default
#               run also uses dimacs9-tiger-states/USA-road-d.{DE,VT,ME}.{gr,co}.gz for the
#               latency picture.
#
# Steps: build (release); Table 4 in all three modes; the 80-node California subset; a
# prediction and `eval` (lambda) on the subset and on full cal, OL and TG; the alpha/beta sweep
# (one prediction per grid cell); probe runs (routes driven through independent traffic runs);
# pictures. Everything is seeded: the same command gives the same numbers (latencies aside).
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
quick=0
out="$here/results"
data="${TDROUTE_DATA_DIR:-$here/../shared/data}"
while [ $# -gt 0 ]; do
    case "$1" in
        --quick) quick=1 ;;
        --out) out="${2:?--out needs a directory}"; shift ;;
        --data) data="${2:?--data needs a directory}"; shift ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        *) echo "reproduce_paper.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
    shift
done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
tpq="$data/tpq-road-networks"
dimacs="$data/dimacs9-tiger-states"

need() {
    for f in "$@"; do
        if [ ! -f "$f" ]; then
            echo "reproduce_paper.sh: missing data file $f" >&2
            echo "  (give the shared data folder with --data DIR or TDROUTE_DATA_DIR)" >&2
            exit 3
        fi
    done
}
need "$tpq/cal.cnode" "$tpq/cal.cedge" "$tpq/OL.cnode" "$tpq/OL.cedge" "$tpq/TG.cnode" "$tpq/TG.cedge"

# ---- settings -------------------------------------------------------------------------------
seed=1
if [ "$quick" = 1 ]; then
    sub_pairs=500;   sub_vehicles=400;  slots=30; slot_s=60; warmup=600
    net_pairs=50;    net_slots=20
    sweep_alphas="0.05 0.2"; sweep_betas="0.35 0.7"; sweep_pairs=200
    probe_runs=5;    probe_pairs=100
    latency_nets="OL TG cal"
else
    sub_pairs=10000; sub_vehicles=400;  slots=60; slot_s=60; warmup=1800
    net_pairs=1000;  net_slots=60
    sweep_alphas="0.05 0.1 0.2 0.3"; sweep_betas="0.35 0.5 0.7 0.9"; sweep_pairs=2000
    probe_runs=30;   probe_pairs=1000
    latency_nets="OL TG cal DE VT ME"
    need "$dimacs/USA-road-d.DE.gr.gz" "$dimacs/USA-road-d.VT.gr.gz" "$dimacs/USA-road-d.ME.gr.gz"
fi
# Vehicles per node on the full networks: enough for congestion on the arterials.
vehicles_for() { echo $(( $1 * 2 )); }

log() { echo "[$(date -u +%H:%M:%S)] $*" >&2; }
start_all=$(date +%s)

# ---- build ----------------------------------------------------------------------------------
log "building release binaries"
(cd "$here" && cargo build --release --locked -q -p tdroute-router -p tdroute-predictor)
bin="${CARGO_TARGET_DIR:-$here/target}/release"
R="$bin/tdroute-router"
P="$bin/tdroute-predictor"

mkdir -p "$out"/{table4,subset,networks,sweep,probe,figures}
{
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "commit: $(cd "$here" && git rev-parse --short HEAD 2>/dev/null || echo unknown)"
    echo "mode: $([ "$quick" = 1 ] && echo quick || echo default)"
    echo "machine: $(uname -srm), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
    echo "memory: $(free -g | awk '/Mem:/ {print $2 " GiB"}')"
} > "$out/machine.txt"

# ---- 1. Table 4 -----------------------------------------------------------------------------
log "Table 4: the paper's 10-node example in all three modes"
t4="$here/examples/profiles/table4.csv"
for mode in static paper fifo; do
    "$R" route --profile "$t4" --from 0 --to 9 --mode "$mode" --json > "$out/table4/route_$mode.json"
done
"$R" eval --profile "$t4" --pair 0:9 --quiet > "$out/table4/eval.txt"
"$R" eval --profile "$t4" --pair 0:9 --quiet --json > "$out/table4/eval.json"
"$R" eval --profile "$t4" --pair 0:9 --quiet --csv "$out/table4/pairs.csv" > /dev/null

# ---- 2. the California subset ---------------------------------------------------------------
log "cutting the 80-node subset of cal"
"$R" subset --network "sstd:$tpq/cal" --nodes 80 --seed "$seed" --out "$out/subset/calsub" --json \
    > "$out/subset/subset.json"
"$R" subset --network "sstd:$tpq/cal" --nodes 80 --seed "$seed" --out "$out/subset/calsub" \
    > "$out/subset/subset.txt"

predict() { # spec out vehicles slots [config]
    local cfg=()
    [ -n "${5:-}" ] && cfg=(--config "$5")
    "$P" predict --network "$1" "${cfg[@]}" --vehicles "$3" --slots "$4" --slot-seconds "$slot_s" \
        --warmup "$warmup" --seed "$seed" --out "$2" 2>> "$out/predict.log"
}

log "subset: predict, then eval over $sub_pairs pairs"
sub="sstd:$out/subset/calsub"
predict "$sub" "$out/subset/snapshot.tdsnap" "$sub_vehicles" "$slots"
rm -f "$out/lambda.csv"
"$R" eval --network "$sub" --snapshot "$out/subset/snapshot.tdsnap" --pairs "$sub_pairs" \
    --seed "$seed" --quiet --csv "$out/subset/pairs.csv" --summary-csv "$out/lambda.csv" \
    --tag run=subset > "$out/subset/eval.txt"

# ---- 3. full networks (lambda and latency) ----------------------------------------------------
rm -f "$out/networks/summary.csv"
for name in $latency_nets; do
    case "$name" in
        cal|OL|TG) spec="sstd:$tpq/$name" ;;
        *) spec="dimacs:$dimacs/USA-road-d.$name" ;;
    esac
    nodes=$(case "$name" in cal) echo 21048;; OL) echo 6105;; TG) echo 18263;;
        DE) echo 49109;; VT) echo 97975;; ME) echo 194505;; esac)
    log "$name: predict ($(vehicles_for "$nodes") vehicles), then eval over $net_pairs pairs"
    predict "$spec" "$out/networks/$name.tdsnap" "$(vehicles_for "$nodes")" "$net_slots"
    also=()
    case "$name" in cal|OL|TG) also=(--summary-csv "$out/lambda.csv") ;; esac
    "$R" eval --network "$spec" --snapshot "$out/networks/$name.tdsnap" --pairs "$net_pairs" \
        --seed "$seed" --quiet --csv "$out/networks/$name.pairs.csv" \
        --summary-csv "$out/networks/summary.csv" "${also[@]}" --tag run="$name" \
        > "$out/networks/$name.eval.txt"
done

# ---- 4. the alpha/beta sweep on the subset ----------------------------------------------------
log "alpha/beta sweep on the subset: alpha in {$sweep_alphas}, beta in {$sweep_betas}"
rm -f "$out/sweep/summary.csv"
for a in $sweep_alphas; do
    for b in $sweep_betas; do
        cfg="$out/sweep/model_a${a}_b${b}.toml"
        printf 'alpha = %s\nbeta = %s\n' "$a" "$b" > "$cfg"
        snap="$out/sweep/snapshot_a${a}_b${b}.tdsnap"
        predict "$sub" "$snap" "$sub_vehicles" "$slots" "$cfg"
        "$R" eval --network "$sub" --snapshot "$snap" --pairs "$sweep_pairs" --seed "$seed" \
            --quiet --summary-csv "$out/sweep/summary.csv" --tag alpha="$a" --tag beta="$b" \
            > /dev/null
        rm -f "$snap"
    done
done

# ---- 5. probe runs: the routes driven through independent traffic runs ------------------------
log "probe: $probe_runs independent runs, $probe_pairs pairs"
"$P" probe --network "$sub" --vehicles "$sub_vehicles" --slots "$slots" --slot-seconds "$slot_s" \
    --warmup "$warmup" --seed "$seed" --snapshot "$out/subset/snapshot.tdsnap" \
    --pairs-csv "$out/subset/pairs.csv" --max-pairs "$probe_pairs" --runs "$probe_runs" \
    --csv "$out/probe/runs.csv" --json > "$out/probe/probe.json" 2>> "$out/predict.log"
"$P" probe --network "$sub" --vehicles "$sub_vehicles" --slots "$slots" --slot-seconds "$slot_s" \
    --warmup "$warmup" --seed "$seed" --pairs-csv "$out/subset/pairs.csv" \
    --max-pairs "$probe_pairs" --runs "$probe_runs" > "$out/probe/probe.txt" 2>> "$out/predict.log"

# ---- 6. pictures ------------------------------------------------------------------------------
log "pictures"
f="$out/figures"
"$R" plot lambda-grid --summary "$out/sweep/summary.csv" --metric lambda_fifo \
    --title "lambda (s), exact fifo vs Dijkstra, cal subset, over alpha x beta" \
    --out "$f/lambda_grid" > /dev/null
"$R" plot lambda-grid --summary "$out/sweep/summary.csv" --metric lambda_paper_published \
    --title "lambda (s) as the paper measures it (planned Dijkstra vs Algorithm 1's own time)" \
    --out "$f/lambda_grid_published" > /dev/null
"$R" plot savings --pairs-csv "$out/subset/pairs.csv" \
    --title "saving per pair over Dijkstra, cal subset, $sub_pairs pairs" --out "$f/savings_subset" > /dev/null
"$R" plot savings --pairs-csv "$out/networks/cal.pairs.csv" \
    --title "saving per pair over Dijkstra, full cal, $net_pairs pairs" --out "$f/savings_cal" > /dev/null
"$R" plot map --network "$sub" --snapshot "$out/subset/snapshot.tdsnap" \
    --pairs-csv "$out/subset/pairs.csv" --out "$f/map_subset" > /dev/null
"$R" plot map --profile "$t4" --pairs-csv "$out/table4/pairs.csv" --pair 0 --slot 0 \
    --title "Table 4 network, delay factor at t = 0, pair 0 -> 9" --out "$f/map_table4" > /dev/null
"$R" plot latency --summary "$out/networks/summary.csv" --out "$f/latency" > /dev/null

rm -f "$out"/networks/*.tdsnap
elapsed=$(( $(date +%s) - start_all ))
echo "elapsed: ${elapsed} s" >> "$out/machine.txt"
log "done in ${elapsed} s; results in $out"
