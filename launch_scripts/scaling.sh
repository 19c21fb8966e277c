#!/usr/bin/env bash
# The scaling picture of docs/RESULTS.md ("With the CCH potential"): the routing bench's quick
# run (fifo TD-Dijkstra, fifo TD-A* with the default CCH potential and, in the same run, with
# the landmarks it replaced, and the per-snapshot preparation) on every network of the data
# folder from Oldenburg (6k nodes) to Maine (195k), then the table and the two log-log plots.
#
#   launch_scripts/scaling.sh [--out DIR] [--data DIR] [--only NAME,...]
#
# Writes DIR/NAME.log per network (default DIR: target/scaling), DIR/table.md and
# DIR/scaling_cch.svg, DIR/scaling_cch_prep.svg (launch_scripts/scaling_plot.py). A network
# whose file is missing fails the run (exit 2, naming it): nothing is skipped. Takes about 5
# minutes on a quiet 2-core machine (Maine's TD-Dijkstra queries are most of it).
set -euo pipefail
cd "$(dirname "$0")/.."

out=target/scaling
data=${TDROUTE_DATA_DIR:-../shared/data}
only=""
while [[ $# -gt 0 ]]; do
    case "$1" in
        --out) out="$2"; shift 2 ;;
        --data) data="$2"; shift 2 ;;
        --only) only="$2"; shift 2 ;;
        -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
        *) echo "error: unknown argument '$1' (expected --out DIR, --data DIR, --only NAME,...)" >&2; exit 2 ;;
    esac
done

# Absolute paths: cargo runs the bench binary in the engine's folder.
if [[ ! -d "$data" ]]; then
    echo "error: $data: no data folder (expected ../shared/data, or --data DIR)" >&2
    exit 2
fi
data=$(cd "$data" && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
t=$data/tpq-road-networks
d=$data/dimacs9-tiger-states
o=$data/osm
# name spec file-that-must-exist
networks=(
    "OL sstd:$t/OL $t/OL.cnode"
    "TG sstd:$t/TG $t/TG.cnode"
    "cal sstd:$t/cal $t/cal.cnode"
    "monaco osm:$o/monaco-latest.osm.pbf $o/monaco-latest.osm.pbf"
    "andorra osm:$o/andorra-latest.osm.pbf $o/andorra-latest.osm.pbf"
    "helsinki osm:$o/helsinki.osm.pbf $o/helsinki.osm.pbf"
    "DE dimacs:$d/USA-road-d.DE $d/USA-road-d.DE.gr.gz"
    "VT dimacs:$d/USA-road-d.VT $d/USA-road-d.VT.gr.gz"
    "ME dimacs:$d/USA-road-d.ME $d/USA-road-d.ME.gr.gz"
)
for n in "${networks[@]}"; do
    read -r name _ file <<<"$n"
    if [[ -n "$only" && ",$only," != *",$name,"* ]]; then continue; fi
    if [[ ! -e "$file" ]]; then
        echo "error: $file: missing (network $name; expected the data folder of ../shared/data, or --data DIR)" >&2
        exit 2
    fi
done

# Build once, then run the bench binary per network (the OSM imports are cached under DIR).
cargo bench -p tdroute-engine --bench routing --no-run 2>&1 | tail -1
export TDROUTE_CACHE_DIR="$out/cache"
for n in "${networks[@]}"; do
    read -r name spec _ <<<"$n"
    if [[ -n "$only" && ",$only," != *",$name,"* ]]; then continue; fi
    log="$out/$name.log"
    echo "== $name ($spec) $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg)"
    {
        echo "== $spec $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
        TDROUTE_BENCH_QUICK=1 TDROUTE_BENCH_NETWORK="$spec" \
            cargo bench -q -p tdroute-engine --bench routing 2>&1
        echo "== end $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    } >"$log"
done
python3 launch_scripts/scaling_plot.py "$out"
echo "wrote $out/table.md, $out/scaling_cch.svg, $out/scaling_cch_prep.svg"
