//! Routing bench on `cal` (the paper's California network): p50/p99 per mode over 1,000 random
//! queries on a realistic 60-slot snapshot, with petgraph's `dijkstra` (goal given) on the same
//! static weights as the peer measured in the same run; and replanning each query's route on a
//! next snapshot, from its plan replayed (`TdQuery::replan`, with the target's distances kept:
//! `TdQuery::with_distances`) against a fresh search. TD-A* runs with the landmarks' bound, and for
//! comparison with the hierarchy's exact free-flow potential computed per query
//! (`Searcher::set_hierarchy`).
//!
//! `cargo bench -p tdroute-engine --bench routing`. `TDROUTE_BENCH_NETWORK=SPEC` (e.g.
//! `builtin:city`) runs it on another network; `TDROUTE_BENCH_QUERIES=N` changes the count;
//! `TDROUTE_BENCH_SNAPSHOT=FILE` takes a snapshot file for the network instead of the made-up
//! one (e.g. the predictor's: `tdroute-predictor predict --network SPEC --out FILE`), the
//! departures then counted from its start. `TDROUTE_BENCH_POTENTIAL=auto|cch|landmarks` chooses
//! the core's exact potential (`CorePotential`; default `auto`: the CCH on every network with
//! free-flow bounds). Whenever the network has a CCH, the bench also runs fifo TD-A* and the preparation
//! with `CorePotential::Landmarks` (the engine before the CCH) on the same queries and
//! snapshot: the same-run baseline. `TDROUTE_BENCH_QUICK=1` runs only fifo TD-Dijkstra, fifo
//! TD-A* (and the baseline) and the preparation at the snapshot's own slot count (for a quick
//! look at a large network: the full bench takes minutes on Maine). `TDROUTE_BENCH_QUICK=astar`
//! runs fifo TD-A* alone, `TDROUTE_BENCH_REPEAT=N` times (default 1) over the same queries,
//! without the baseline or the answer check: for a profiler (`perf record`) to see the query
//! and little else. `TDROUTE_BENCH_CLOCK=cpu` times each query by the thread's CPU clock
//! instead of the wall clock: on a machine shared with other work it leaves out the time the
//! thread waited for a core (not the cache misses others cause), so A/B runs compare better.
//! `TDROUTE_BENCH_ORDER_CACHE=DIR` also times `RoutingNetwork::with_order_cache` on `DIR` twice
//! (a first start, which computes and writes the order unless `DIR` has it, and a second).

#[path = "../../benches/support/mod.rs"]
mod support;

use std::sync::Arc;
use std::time::Instant;

use petgraph::graph::{DiGraph, NodeIndex};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::{CategoryTable, RoadNetwork, Snapshot};
use tdroute_engine::{
    CorePotential, Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TargetDistances,
    TdQuery,
};

const N_SLOTS: usize = 60;
const SLOT_S: f64 = 60.0;

/// Free-flow times perturbed upward, smooth in time: per arc a congestion wave
/// `1 + amp * (0.5 + 0.5 sin(2 pi t / period + phase))`, a quarter of the arcs heavily congested.
fn realistic_snapshot(net: &RoadNetwork, seed: u64) -> Snapshot {
    snapshot_of_slots(net, seed, N_SLOTS)
}

/// [`realistic_snapshot`] with `n_slots` slots.
fn snapshot_of_slots(net: &RoadNetwork, seed: u64, n_slots: usize) -> Snapshot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = Snapshot::free_flow(net, n_slots, SLOT_S);
    for a in 0..net.n_arcs() {
        let amp: f64 = if rng.gen_bool(0.25) {
            rng.gen_range(0.5..3.0)
        } else {
            rng.gen_range(0.0..0.5)
        };
        let period: f64 = rng.gen_range(600.0..3600.0);
        let phase: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let ff = net.free_flow_time_s(a) as f64;
        for k in 0..n_slots {
            let t = k as f64 * SLOT_S;
            let f = 1.0 + amp * (0.5 + 0.5 * (std::f64::consts::TAU * t / period + phase).sin());
            s.tt[a * n_slots + k] = (ff * f) as f32;
        }
    }
    s.seal();
    s
}

/// Two scoped threads per run: the preparation's parallel parts as a router's two workers run
/// them.
struct TwoThreads;

impl tdroute_engine::Parallel for TwoThreads {
    fn workers(&self) -> usize {
        2
    }
    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        std::thread::scope(|s| {
            s.spawn(|| job(1));
            job(0);
        });
    }
}

/// Microseconds since an arbitrary origin: the thread's CPU clock (`TDROUTE_BENCH_CLOCK=cpu`)
/// or the wall clock.
fn clock_us(cpu: bool, origin: Instant) -> f64 {
    if !cpu {
        return origin.elapsed().as_secs_f64() * 1e6;
    }
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec for the call's duration; the clock id is a
    // constant Linux defines.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as f64 * 1e6 + ts.tv_nsec as f64 * 1e-3
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

struct Row {
    name: &'static str,
    us: Vec<f64>,
    popped: f64,
}

fn main() {
    let Some(spec) = support::bench_network() else {
        return;
    };
    let n_queries = support::env_count("TDROUTE_BENCH_QUERIES", 1000);
    let t = Instant::now();
    let net = Arc::new(spec.load(&CategoryTable::default()).expect("load network"));
    let load_ms = t.elapsed().as_secs_f64() * 1e3;
    let potential = match std::env::var("TDROUTE_BENCH_POTENTIAL").as_deref() {
        Ok("cch") => CorePotential::Cch,
        Ok("landmarks") => CorePotential::Landmarks,
        Ok("auto") | Ok("") | Err(_) => CorePotential::Auto,
        Ok(other) => panic!("TDROUTE_BENCH_POTENTIAL: {other:?}, expected auto, cch or landmarks"),
    };
    let t = Instant::now();
    let rn = Arc::new(RoutingNetwork::with_potential(net.clone(), potential));
    let rn_ms = t.elapsed().as_secs_f64() * 1e3;
    if let Some(dir) = std::env::var_os("TDROUTE_BENCH_ORDER_CACHE").filter(|d| !d.is_empty()) {
        let dir = tdroute_engine::order_cache::CacheDir::Dir(dir.into());
        for start in ["first", "second"] {
            let t = Instant::now();
            let (_, used) = RoutingNetwork::with_order_cache(net.clone(), potential, &dir);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            println!("RoutingNetwork::with_order_cache, {start} start: {ms:.1} ms ({used})");
        }
    }
    let snap = match std::env::var("TDROUTE_BENCH_SNAPSHOT")
        .ok()
        .filter(|f| !f.is_empty())
    {
        Some(file) => {
            let s = Snapshot::read_file(std::path::Path::new(&file))
                .unwrap_or_else(|e| panic!("TDROUTE_BENCH_SNAPSHOT: {e}"));
            s.view()
                .validate(&tdroute_common::snapshot::Expected::of(&net))
                .unwrap_or_else(|e| panic!("TDROUTE_BENCH_SNAPSHOT {file}: {e}"));
            s
        }
        None => realistic_snapshot(&net, 42),
    };
    let (n_slots, slot_s, t0) = (snap.view().n_slots(), snap.header.slot_s, snap.header.t0_s);
    // Per-snapshot work, median of 11: validation (`SnapshotView::validate`: every check a
    // consumer makes, the payload's checksum and values included) and preparation of the
    // validated view (`PreparedSnapshot::from_valid`); `PreparedSnapshot::new` is both.
    let expected = tdroute_common::snapshot::Expected::of(&net);
    let median_ms = |f: &mut dyn FnMut()| {
        let mut ms: Vec<f64> = (0..11)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        ms.sort_by(f64::total_cmp);
        (pct(&ms, 0.5), *ms.last().unwrap())
    };
    let validate_ms = median_ms(&mut || {
        std::hint::black_box(snap.view().validate(&expected).is_ok());
    });
    let valid = snap.view().validate(&expected).expect("valid snapshot");
    let prep_ms = median_ms(&mut || {
        let p = PreparedSnapshot::from_valid(&rn, valid).expect("this network's snapshot");
        std::hint::black_box(p.potential_scale());
    });
    // The router's way: the tables recomputed in place (`Prepared::replace`) with the parallel
    // parts on two workers (here scoped threads, in the router its pool).
    let prep2_ms = {
        let v = || tdroute_common::snapshot::Validated::new(snap.clone(), &expected).unwrap();
        let mut p = tdroute_engine::Prepared::new(rn.clone(), v(), &TwoThreads).unwrap();
        let mut next = Some(v());
        median_ms(&mut || {
            let s = next.take().expect("a snapshot to hand over");
            next = Some(p.replace(s, &TwoThreads).unwrap());
        })
    };
    // The router's per-snapshot work before a route can use it: the summary half of
    // validation and the preparation, at 15, 60 and 240 slots; against the bulk half (every
    // block), which a router runs later on idle workers and which grows with the slots.
    let mut per_slots = Vec::new();
    let quick_env = std::env::var("TDROUTE_BENCH_QUICK").unwrap_or_default();
    let astar_only = quick_env == "astar";
    let quick = quick_env == "1" || astar_only;
    let slot_counts: &[usize] = if quick { &[] } else { &[15, 60, 240] };
    for &n_slots in slot_counts {
        let s = snapshot_of_slots(&net, 42, n_slots);
        let usable_ms = median_ms(&mut || {
            std::hint::black_box(s.view().validate_usable(&expected).is_ok());
        });
        let v = s.view().validate_usable(&expected).expect("valid snapshot");
        let prepare_ms = median_ms(&mut || {
            let p = PreparedSnapshot::from_valid(&rn, v).expect("this network's snapshot");
            std::hint::black_box(p.potential_scale());
        });
        let blocks_ms = median_ms(&mut || {
            std::hint::black_box(v.check_blocks(0..v.n_blocks()).is_ok());
        });
        per_slots.push((
            n_slots,
            s.to_bytes().len(),
            usable_ms,
            prepare_ms,
            blocks_ms,
        ));
    }
    let prep = PreparedSnapshot::new(&rn, snap.view()).expect("valid snapshot");
    let n = net.n_nodes() as u32;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let queries: Vec<(u32, u32, f64)> = (0..n_queries)
        .map(|_| {
            (
                rng.gen_range(0..n),
                rng.gen_range(0..n),
                t0 + rng.gen_range(0.0..1800.0),
            )
        })
        .collect();

    // The same-run baseline: the engine before the CCH (landmarks, and the free-flow hierarchy
    // on small cores), on the same snapshot and queries.
    let baseline = (rn.has_cch() && !astar_only).then(|| {
        let t = Instant::now();
        let base = RoutingNetwork::with_potential(net.clone(), CorePotential::Landmarks);
        let base_ms = t.elapsed().as_secs_f64() * 1e3;
        let prep_ms = median_ms(&mut || {
            let p = PreparedSnapshot::from_valid(&base, valid).expect("this network's snapshot");
            std::hint::black_box(p.potential_scale());
        });
        let p = PreparedSnapshot::from_valid(&base, valid).expect("this network's snapshot");
        let mut s = Searcher::new(&base);
        let (mut route, mut us, mut popped, mut answers) =
            (Route::default(), Vec::new(), 0, Vec::new());
        for &(a, b, t) in queries.iter().take(50) {
            let _ = s.route(&p, &TdQuery::new(a, b, t, Mode::Fifo), &mut route);
        }
        for &(a, b, t) in &queries {
            let t0 = Instant::now();
            let r = s.route(&p, &TdQuery::new(a, b, t, Mode::Fifo), &mut route);
            us.push(t0.elapsed().as_secs_f64() * 1e6);
            popped += s.last_popped();
            answers.push(r.map_or(f64::INFINITY, |()| route.arrival));
        }
        us.sort_by(f64::total_cmp);
        let row = Row {
            name: "fifo TD-A*, baseline: CorePotential::Landmarks (before the CCH)",
            us,
            popped: popped as f64 / queries.len().max(1) as f64,
        };
        (base_ms, prep_ms, row, answers)
    });

    let cpu_clock = std::env::var("TDROUTE_BENCH_CLOCK").is_ok_and(|v| v == "cpu");
    let origin = Instant::now();
    let mut router = Searcher::new(&rn);
    let mut route = Route::default();
    let mut run = |name: &'static str, mode: Mode, astar: bool, answers: &mut Vec<f64>| -> Row {
        router.set_astar(astar);
        router.set_hierarchy(name.contains("exact"));
        // Warm-up pass (buffers, caches), then the measured pass.
        for &(a, b, t) in queries.iter().take(50) {
            let _ = router.route(&prep, &TdQuery::new(a, b, t, mode), &mut route);
        }
        let mut us = Vec::with_capacity(queries.len());
        let mut popped = 0usize;
        answers.clear();
        for &(a, b, t) in &queries {
            let t0 = clock_us(cpu_clock, origin);
            let r = router.route(&prep, &TdQuery::new(a, b, t, mode), &mut route);
            us.push(clock_us(cpu_clock, origin) - t0);
            popped += router.last_popped();
            answers.push(match r {
                Ok(()) => route.planned_travel_time.unwrap_or(route.arrival),
                Err(_) => f64::INFINITY,
            });
        }
        us.sort_by(f64::total_cmp);
        Row {
            name,
            us,
            popped: popped as f64 / queries.len() as f64,
        }
    };
    let (mut a_dij, mut a_astar, mut a_static, mut a_static_astar, mut a_paper) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut a_exact = Vec::new();
    let mut rows = Vec::new();
    if !quick {
        rows.push(run("paper (Alg. 1)", Mode::Paper, false, &mut a_paper));
    }
    if astar_only {
        for _ in 0..support::env_count("TDROUTE_BENCH_REPEAT", 1) {
            rows.push(run("fifo TD-A*", Mode::Fifo, true, &mut a_astar));
        }
    } else {
        rows.extend([
            run("fifo TD-Dijkstra", Mode::Fifo, false, &mut a_dij),
            run("fifo TD-A*", Mode::Fifo, true, &mut a_astar),
            run(
                "fifo TD-A*, exact free-flow potential",
                Mode::Fifo,
                true,
                &mut a_exact,
            ),
        ]);
    }
    if !quick {
        rows.push(run("static Dijkstra", Mode::Static, false, &mut a_static));
        rows.push(run("static A*", Mode::Static, true, &mut a_static_astar));
    }
    let mut a_base = Vec::new();
    if let Some((base_ms, base_prep, row, answers)) = baseline {
        println!(
            "baseline CorePotential::Landmarks: RoutingNetwork::new {base_ms:.1} ms, PreparedSnapshot::from_valid p50 {:.2} ms (max {:.2})",
            base_prep.0, base_prep.1
        );
        rows.insert(3, row);
        a_base = answers;
    }

    let mut a_replan: [Vec<f64>; 4] = Default::default();
    let mut peer_answers = Vec::new();
    if !quick {
        // Replanning: each query's fifo route on this snapshot is the plan; on the next snapshot
        // (a fifth of the arcs' values changed) the plan is replayed and the search bounded by it
        // (`TdQuery::replan`, what the router's replanning workers do), against a fresh TD-A*
        // search on the next snapshot. Same answers expected.
        let mut next = snap.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for a in 0..net.n_arcs() {
            if rng.gen_bool(0.2) {
                let f: f32 = rng.gen_range(0.8..1.6);
                for v in &mut next.tt[a * n_slots..(a + 1) * n_slots] {
                    *v = (*v * f).max(net.free_flow_time_s(a));
                }
            }
        }
        next.seal();
        let prep_next = PreparedSnapshot::new(&rn, next.view()).expect("valid snapshot");
        router.set_astar(true);
        router.set_hierarchy(false);
        // The plans, and their targets' distances as a tracked route keeps them.
        let plans: Vec<Option<(Route, TargetDistances)>> = queries
            .iter()
            .map(|&(a, b, t)| {
                let (mut r, mut kept) = (Route::default(), TargetDistances::default());
                let found = router
                    .route(&prep, &TdQuery::new(a, b, t, Mode::Fifo), &mut r)
                    .ok();
                router.target_distances(&rn, b, &mut kept);
                found.map(|_| (r, kept))
            })
            .collect();
        for &(a, b, t) in queries.iter().take(50) {
            let _ = router.route(&prep_next, &TdQuery::new(a, b, t, Mode::Fifo), &mut route);
            // warm-up
        }
        let mut plan = Route::default();
        let variants = [
            "fifo replan: fresh TD-A* on the next snapshot",
            "fifo replan: plan replayed + bounded TD-A* (replan)",
            "fifo replan: as above, target distances computed per query",
            "fifo replan: as above, target distances kept (with_distances)",
        ];
        for (v, name) in variants.into_iter().enumerate() {
            router.set_hierarchy(v == 2);
            let (mut us, mut popped) = (Vec::with_capacity(queries.len()), 0usize);
            for (&(a, b, t), old) in queries.iter().zip(&plans) {
                let Some((old, kept)) = old else { continue };
                let t0 = Instant::now();
                let r = if v == 0 {
                    router.route(&prep_next, &TdQuery::new(a, b, t, Mode::Fifo), &mut route)
                } else {
                    prep_next
                        .replay(&old.path, &old.arcs, t, &mut plan)
                        .unwrap();
                    if v == 3 {
                        router.route(
                            &prep_next,
                            &TdQuery::replan(&plan).with_distances(kept),
                            &mut route,
                        )
                    } else {
                        router.route(&prep_next, &TdQuery::replan(&plan), &mut route)
                    }
                };
                us.push(t0.elapsed().as_secs_f64() * 1e6);
                popped += router.last_popped();
                a_replan[v].push(r.map_or(f64::INFINITY, |()| route.arrival));
            }
            us.sort_by(f64::total_cmp);
            let n = us.len().max(1) as f64;
            rows.push(Row {
                name,
                us,
                popped: popped as f64 / n,
            });
        }
        router.set_hierarchy(false);

        // Peer: petgraph on the departure slot's weights, one graph per slot.
        let graphs: Vec<DiGraph<(), f64>> = (0..n_slots)
            .map(|k| {
                let mut g = DiGraph::with_capacity(net.n_nodes(), net.n_arcs());
                for _ in 0..net.n_nodes() {
                    g.add_node(());
                }
                for a in 0..net.n_arcs() {
                    g.add_edge(
                        NodeIndex::new(net.tail(a) as usize),
                        NodeIndex::new(net.head(a) as usize),
                        snap.tt[a * n_slots + k] as f64,
                    );
                }
                g
            })
            .collect();
        let view = snap.view();
        let mut peer_us = Vec::with_capacity(queries.len());
        peer_answers.reserve(queries.len());
        for &(a, b, t) in &queries {
            let g = &graphs[view.slot_of(t)];
            let t0 = Instant::now();
            let d = petgraph::algo::dijkstra(
                g,
                NodeIndex::new(a as usize),
                Some(NodeIndex::new(b as usize)),
                |e| *e.weight(),
            );
            peer_us.push(t0.elapsed().as_secs_f64() * 1e6);
            peer_answers.push(
                d.get(&NodeIndex::new(b as usize))
                    .copied()
                    .unwrap_or(f64::INFINITY),
            );
        }
        peer_us.sort_by(f64::total_cmp);
        rows.push(Row {
            name: "petgraph dijkstra (peer)",
            us: peer_us,
            popped: f64::NAN,
        });
    }
    let same = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .filter(|(a, b)| (*a - *b).abs() > 1e-6 * a.abs().max(1.0))
            .count()
    };
    println!(
        "network {} ({} nodes, {} arcs), snapshot {n_slots} slots x {slot_s} s, {} queries",
        net.name(),
        net.n_nodes(),
        net.n_arcs(),
        queries.len()
    );
    match rn.cch_size() {
        Some((n, e, depth)) => println!(
            "potential {potential:?}: CCH of the core, {n} nodes, {e} supergraph edges, elimination tree depth {depth}"
        ),
        None => println!("potential {potential:?}: no CCH (core graph hierarchy: {})", rn.has_hierarchy()),
    }
    println!(
        "load {load_ms:.1} ms, RoutingNetwork::new {rn_ms:.1} ms, validate p50 {:.2} ms (max {:.2}), PreparedSnapshot::from_valid p50 {:.2} ms (max {:.2}), Prepared::replace on 2 workers p50 {:.2} ms (max {:.2})",
        validate_ms.0, validate_ms.1, prep_ms.0, prep_ms.1, prep2_ms.0, prep2_ms.1
    );
    println!("per-snapshot work before use (median of 11, ms) by slot count:");
    println!("| slots | snapshot MB | summary check | prepare | before use (sum) | block check (bulk, off the critical path) |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for (k, bytes, u, p, b) in &per_slots {
        println!(
            "| {k} | {:.1} | {:.3} | {:.3} | {:.3} | {:.3} |",
            *bytes as f64 / 1e6,
            u.0,
            p.0,
            u.0 + p.0,
            b.0
        );
    }
    if let (Some(lo), Some(hi)) = (per_slots.first(), per_slots.last()) {
        println!(
            "before use, 240 vs 15 slots: {:.2}x (block check: {:.2}x)",
            (hi.2 .0 + hi.3 .0) / (lo.2 .0 + lo.3 .0),
            hi.4 .0 / lo.4 .0
        );
    }
    let replanned = (1..4)
        .map(|v| same(&a_replan[v], &a_replan[0]))
        .sum::<usize>();
    if !a_base.is_empty() {
        println!(
            "answers differing: baseline TD-A* vs TD-Dijkstra {}",
            same(&a_base, &a_dij)
        );
    }
    println!("answers differing: TD-A* vs TD-Dijkstra {}, exact potential vs TD-Dijkstra {}, static A* vs static Dijkstra {}, static vs petgraph {}, replanned (3 ways) vs fresh {replanned}", same(&a_astar, &a_dij), same(&a_exact, &a_dij), same(&a_static_astar, &a_static), same(&a_static, &peer_answers));
    let paper_better = a_paper
        .iter()
        .zip(&a_dij)
        .filter(|(p, f)| **p < **f - 1e-9)
        .count();
    println!("paper arrival earlier than fifo optimum (step vs integrated evaluation): {paper_better} of {}", queries.len());
    let peer = rows.iter().find(|r| r.name.starts_with("petgraph"));
    let peer50 = peer.map_or(f64::NAN, |r| pct(&r.us, 0.5));
    let peer99 = peer.map_or(f64::NAN, |r| pct(&r.us, 0.99));
    println!("| mode | p50 us | p99 us | mean us | popped/query | p50 / petgraph p50 | p99 / petgraph p99 |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        let mean = r.us.iter().sum::<f64>() / r.us.len() as f64;
        println!(
            "| {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.2} | {:.2} |",
            r.name,
            pct(&r.us, 0.5),
            pct(&r.us, 0.99),
            mean,
            r.popped,
            pct(&r.us, 0.5) / peer50,
            pct(&r.us, 0.99) / peer99
        );
    }
}
