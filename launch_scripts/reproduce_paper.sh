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
# Traffic is given as vehicles per undirected edge ("vpe"): the paper's traffic is random and
# unpublished, and congestion depends on vehicles per road length, so the same vpe gives similar
# congestion on the subset and on the full network it was cut from. 150 vpe jams a good part of
# the cal subset (docs/RESULTS.md shows how lambda grows with it).
seed=1
sub_vpe=150
if [ "$quick" = 1 ]; then
    sub_pairs=500;   slots=30; slot_s=60; warmup=600
    net_pairs=50;    net_slots=20; net_vpe=5; lat_vpe=5
    sweep_alphas="0.05 0.2"; sweep_betas="0.35 0.7"; sweep_pairs=200
    probe_runs=5;    probe_pairs=100
    latency_nets="OL TG cal"
    traffic_vpes="10 150"
    other_subsets="201"
else
    sub_pairs=10000; slots=60; slot_s=60; warmup=1800
    net_pairs=1000;  net_slots=60; net_vpe=150; lat_vpe=10
    sweep_alphas="0.05 0.1 0.2 0.3"; sweep_betas="0.35 0.5 0.7 0.9"; sweep_pairs=2000
    probe_runs=30;   probe_pairs=1000
    latency_nets="OL TG cal DE VT ME"
    traffic_vpes="5 20 50 100 150 300 600 1000"
    other_subsets="201 401 601 801 1001"
    need "$dimacs/USA-road-d.DE.gr.gz" "$dimacs/USA-road-d.VT.gr.gz" "$dimacs/USA-road-d.ME.gr.gz"
fi
# Undirected edges of each network (data/README.md; DIMACS: arcs / 2).
edges_of() {
    case "$1" in
        cal) echo 21693 ;; OL) echo 7035 ;; TG) echo 23874 ;;
        DE) echo 60512 ;; VT) echo 107558 ;; ME) echo 214921 ;;
    esac
}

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
# Dense growth, best of 200 seeds: cal is nearly a tree (average degree 2.06), and on a tree
# every route is the only route; the best of 200 pieces keeps the most alternatives.
cut=(subset --network "sstd:$tpq/cal" --nodes 80 --seed "$seed" --best-of 200 --growth dense
     --out "$out/subset/calsub")
"$R" "${cut[@]}" --json > "$out/subset/subset.json"
"$R" "${cut[@]}" > "$out/subset/subset.txt"

predict() { # spec out vehicles slots [config]
    local cfg=()
    [ -n "${5:-}" ] && cfg=(--config "$5")
    "$P" predict --network "$1" "${cfg[@]}" --vehicles "$3" --slots "$4" --slot-seconds "$slot_s" \
        --warmup "$warmup" --seed "$seed" --out "$2" 2>> "$out/predict.log"
}

log "subset: predict, then eval over $sub_pairs pairs"
sub="sstd:$out/subset/calsub"
sub_edges=$(sed -n 's/.*"edges":\([0-9]*\).*/\1/p' "$out/subset/subset.json")
sub_vehicles=$(( sub_vpe * sub_edges ))
predict "$sub" "$out/subset/snapshot.tdsnap" "$sub_vehicles" "$slots"
rm -f "$out/lambda.csv"
"$R" eval --network "$sub" --snapshot "$out/subset/snapshot.tdsnap" --pairs "$sub_pairs" \
    --seed "$seed" --quiet --csv "$out/subset/pairs.csv" --summary-csv "$out/lambda.csv" \
    --tag run=subset > "$out/subset/eval.txt"

# One subset is one sample: more subsets (each the best of its own 200 seeds), same traffic.
log "other subsets: $other_subsets"
rm -f "$out/subset/others.csv"
for first in $other_subsets; do
    p="$out/subset/other_$first"
    "$R" subset --network "sstd:$tpq/cal" --nodes 80 --seed "$first" --best-of 200 --growth dense \
        --out "$p" --json > "$p.json"
    e=$(sed -n 's/.*"edges":\([0-9]*\).*/\1/p' "$p.json")
    predict "sstd:$p" "$p.tdsnap" $(( sub_vpe * e )) "$slots"
    "$R" eval --network "sstd:$p" --snapshot "$p.tdsnap" --pairs "$sweep_pairs" --seed "$seed" \
        --quiet --summary-csv "$out/subset/others.csv" --tag first_seed="$first" --tag edges="$e" \
        > /dev/null
    rm -f "$p.tdsnap" "$p.cnode" "$p.cedge" "$p.nodes.csv"
done

# How lambda depends on the amount of traffic (unknown for the paper): the subset at several
# densities, same seeds otherwise.
log "subset: traffic density sweep (vehicles per edge: $traffic_vpes)"
rm -f "$out/subset/traffic.csv"
for vpe in $traffic_vpes; do
    snap="$out/subset/snapshot_vpe$vpe.tdsnap"
    predict "$sub" "$snap" $(( vpe * sub_edges )) "$slots"
    "$R" eval --network "$sub" --snapshot "$snap" --pairs "$sweep_pairs" --seed "$seed" --quiet \
        --summary-csv "$out/subset/traffic.csv" --tag vpe="$vpe" > /dev/null
    rm -f "$snap"
done

# ---- 3. full networks (lambda and latency) ----------------------------------------------------
rm -f "$out/networks/summary.csv"
for name in $latency_nets; do
    case "$name" in
        cal|OL|TG) spec="sstd:$tpq/$name" ;;
        *) spec="dimacs:$dimacs/USA-road-d.$name" ;;
    esac
    vpe=$net_vpe
    case "$name" in cal|OL|TG) ;; *) vpe=$lat_vpe ;; esac
    vehicles=$(( vpe * $(edges_of "$name") ))
    log "$name: predict ($vehicles vehicles, $vpe per edge), then eval over $net_pairs pairs"
    predict "$spec" "$out/networks/$name.tdsnap" "$vehicles" "$net_slots"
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
