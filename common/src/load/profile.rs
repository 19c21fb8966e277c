//! Profile CSV: a network given only by its arcs' travel-time profiles, converted exactly into a
//! regular [`Snapshot`] (used for the paper's Table 4 and for hand-made test cases).
//!
//! ```text
//! from,to,time,travel_time
//! 0,1,0,8
//! 0,1,6,1
//! ```
//!
//! - One row per directed arc `from -> to` per breakpoint. A value holds from its `time` (s) until
//!   that arc's next breakpoint; the last one holds for ever. Every arc has a breakpoint at the
//!   earliest time of the file, `t0`.
//! - Times are decimal seconds with at most 3 decimals (read as integer milliseconds). The slot
//!   length is the greatest common divisor of `time - t0` over all rows (1 s if every row has the
//!   same time), `n_slots = (max time - t0) / slot + 1`, and each arc's steps are expanded into
//!   `tt[arc * n_slots + k]`, `arc` being the CSR arc id of `(from, to)` in the built network.
//! - Node ids are `0..=max id` (unused ids are isolated nodes), and the file must back them: the
//!   largest id must be below the file's length in bytes, or the row holding it is refused
//!   before anything is allocated for it. Profile arcs have no geometry:
//!   **every arc is 1 m long, category 0, and every coordinate is 0** (planar). Only the snapshot's travel times are meaningful.
//! - A repeated `(arc, time)` with the same value is accepted once; with another value it is an
//!   error naming both lines. Malformed rows, travel times that are not positive and finite,
//!   times with more than 3 decimals, an arc without a `t0` breakpoint, a bad or missing header
//!   and an empty file are errors with the line number.
//! - The snapshot carries the network fingerprint, `t0`, the slot length, and is sealed.

use std::collections::HashMap;
use std::path::Path;

use super::text::{numbered_lines, read_text};
use crate::{
    CategoryTable, CoordSystem, LoadError, NetworkBuilder, RoadNetwork, Snapshot, SnapshotHeader,
};

/// The only accepted header.
pub const HEADER: &str = "from,to,time,travel_time";

/// Upper bound on `n_arcs x n_slots`, so a stray time such as `86400.001` cannot ask for gigabytes.
pub const MAX_VALUES: usize = 1 << 27;

/// Loads a profile CSV into its network and the sealed snapshot of its travel times.
pub fn load(path: &Path) -> Result<(RoadNetwork, Snapshot), LoadError> {
    let text = read_text(path)?;
    let mut lines = numbered_lines(&text);
    let Some((hl, header)) = lines.next() else {
        return Err(LoadError::file(
            path,
            format!("empty file: expected the header `{HEADER}`"),
        ));
    };
    let clean: String = header
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(",");
    if clean != HEADER {
        return Err(LoadError::at_line(
            path,
            hl,
            format!("expected the header `{HEADER}`, found '{header}'"),
        ));
    }

    // Distinct arcs in order of first appearance; breakpoints per arc: time_ms -> (value, line).
    let mut arc_index: HashMap<(u32, u32), usize> = HashMap::new();
    let mut arcs: Vec<((u32, u32), usize)> = Vec::new(); // (from, to), first line
    let mut points: Vec<HashMap<i64, (f32, usize)>> = Vec::new();
    let mut max_node = (0u32, 0usize); // (largest node id, its first line)
    for (ln, line) in lines {
        let toks: Vec<&str> = line.split(',').map(str::trim).collect();
        if toks.len() != 4 {
            return Err(LoadError::at_line(
                path,
                ln,
                format!(
                    "expected 4 fields `{HEADER}`, found {}: '{line}'",
                    toks.len()
                ),
            ));
        }
        let node = |tok: &str, name: &str| -> Result<u32, LoadError> {
            tok.parse::<u32>().map_err(|_| {
                LoadError::at_line(
                    path,
                    ln,
                    format!("field {name}: expected a non-negative integer node id, found '{tok}'"),
                )
            })
        };
        let (from, to) = (node(toks[0], "from")?, node(toks[1], "to")?);
        let time = parse_millis(toks[2]).map_err(|why| {
            LoadError::at_line(path, ln, format!("field time: {why}, found '{}'", toks[2]))
        })?;
        let tt: f32 = toks[3].parse().map_err(|_| {
            LoadError::at_line(
                path,
                ln,
                format!(
                    "field travel_time: expected a number of seconds, found '{}'",
                    toks[3]
                ),
            )
        })?;
        if !(tt.is_finite() && tt > 0.0) {
            return Err(LoadError::at_line(
                path,
                ln,
                format!(
                    "field travel_time: expected a positive finite number of seconds, found '{}'",
                    toks[3]
                ),
            ));
        }
        if from.max(to) > max_node.0 {
            max_node = (from.max(to), ln);
        }
        let a = *arc_index.entry((from, to)).or_insert_with(|| {
            arcs.push(((from, to), ln));
            points.push(HashMap::new());
            arcs.len() - 1
        });
        if let Some(&(old, old_ln)) = points[a].get(&time) {
            if old != tt {
                return Err(LoadError::at_line(
                    path,
                    ln,
                    format!(
                        "arc {from}->{to} at time {} has travel time {} here but {} at line {old_ln}: expected one value per arc and time",
                        toks[2], toks[3], old
                    ),
                ));
            }
        } else {
            points[a].insert(time, (tt, ln));
        }
    }
    if arcs.is_empty() {
        return Err(LoadError::file(
            path,
            format!("no data rows: expected rows `{HEADER}` after the header"),
        ));
    }

    // The node count follows from the largest id, a number in the file: believe it only as far
    // as the file backs it (one node per byte), before allocating.
    if max_node.0 as usize >= text.len() {
        return Err(LoadError::at_line(
            path,
            max_node.1,
            format!(
                "node id {} is larger than the file ({} bytes): expected node ids 0..n-1 with n \
                 at most one per byte of the file",
                max_node.0,
                text.len()
            ),
        ));
    }
    let all_times = || points.iter().flat_map(|p| p.keys().copied());
    let t0 = all_times().min().expect("at least one row");
    let t_max = all_times().max().expect("at least one row");
    for (a, &((from, to), first_ln)) in arcs.iter().enumerate() {
        if !points[a].contains_key(&t0) {
            return Err(LoadError::at_line(
                path,
                first_ln,
                format!(
                    "arc {from}->{to} has no breakpoint at the earliest time {}: expected every arc to start at t0",
                    t0 as f64 / 1000.0
                ),
            ));
        }
    }
    let slot_ms = all_times().fold(0u64, |g, t| gcd(g, (t - t0) as u64));
    let slot_ms = if slot_ms == 0 { 1000 } else { slot_ms };
    let n_slots = ((t_max - t0) as u64 / slot_ms + 1) as usize;
    if n_slots.saturating_mul(arcs.len()) > MAX_VALUES {
        return Err(LoadError::file(
            path,
            format!(
                "{} arcs x {n_slots} slots of {} s exceeds {MAX_VALUES} values: expected breakpoints on a coarser common grid",
                arcs.len(),
                slot_ms as f64 / 1000.0
            ),
        ));
    }

    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "profile".into());
    let mut b = NetworkBuilder::with_nodes(name, max_node.0 as usize + 1);
    for &((from, to), _) in &arcs {
        b.add_arc(from, to, 1.0, 0);
    }
    let net = b.build(
        CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        CategoryTable::default(),
    );
    let n_values = net.n_arcs() * n_slots;
    let mut tt = Vec::new();
    tt.try_reserve_exact(n_values).map_err(|_| {
        LoadError::file(
            path,
            format!(
                "{} arcs x {n_slots} slots of {} s: cannot hold {n_values} travel times in memory",
                arcs.len(),
                slot_ms as f64 / 1000.0
            ),
        )
    })?;
    tt.resize(n_values, 0.0);
    let header = SnapshotHeader::new(
        net.fingerprint(),
        net.n_arcs() as u32,
        n_slots as u32,
        t0 as f64 / 1000.0,
        slot_ms as f64 / 1000.0,
    );
    let mut snap = Snapshot {
        header,
        tt,
        summary: Vec::new(),
    };
    for (a, &((from, to), _)) in arcs.iter().enumerate() {
        let csr = net
            .out_arcs(from)
            .find(|&c| net.head(c) == to)
            .expect("every profile arc is in the network");
        let mut steps: Vec<(usize, f32)> = points[a]
            .iter()
            .map(|(&t, &(v, _))| (((t - t0) as u64 / slot_ms) as usize, v))
            .collect();
        steps.sort_unstable_by_key(|&(k, _)| k);
        debug_assert_eq!(steps[0].0, 0);
        let row = &mut snap.tt[csr * n_slots..(csr + 1) * n_slots];
        for (i, &(k, v)) in steps.iter().enumerate() {
            let end = steps.get(i + 1).map_or(n_slots, |s| s.0);
            row[k..end].fill(v);
        }
    }
    snap.seal();
    debug_assert!(snap.tt.iter().all(|&v| v > 0.0));
    Ok((net, snap))
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Decimal seconds (optional sign, at most 3 significant decimals) as integer milliseconds.
/// Extra decimals that are zero (`1.5000`) are fine; non-zero ones lie off the 1 ms grid.
pub fn parse_millis(s: &str) -> Result<i64, &'static str> {
    const EXPECTED: &str = "expected decimal seconds such as 12 or 12.345";
    let (neg, body) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    if int.is_empty() && frac.is_empty()
        || !int.bytes().all(|c| c.is_ascii_digit())
        || !frac.bytes().all(|c| c.is_ascii_digit())
    {
        return Err(EXPECTED);
    }
    if frac.len() > 3 && frac.bytes().skip(3).any(|c| c != b'0') {
        return Err("more than 3 decimals: expected times on the 1 ms grid");
    }
    let whole: i64 = if int.is_empty() {
        0
    } else {
        int.parse().map_err(|_| "expected |time| <= 1e12 s")?
    };
    if whole > 1_000_000_000_000 {
        return Err("expected |time| <= 1e12 s");
    }
    let mut ms = 0i64;
    for i in 0..3 {
        ms = ms * 10 + frac.as_bytes().get(i).map_or(0, |c| (c - b'0') as i64);
    }
    let v = whole * 1000 + ms;
    Ok(if neg { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table4() -> (RoadNetwork, Snapshot) {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/profiles/table4.csv");
        load(&p).unwrap()
    }

    fn arc(net: &RoadNetwork, u: u32, v: u32) -> usize {
        net.out_arcs(u).find(|&a| net.head(a) == v).unwrap()
    }

    #[test]
    fn table4_converts_to_a_2s_grid_and_reproduces_the_papers_walk() {
        let (net, snap) = table4();
        assert_eq!(net.n_nodes(), 10);
        assert_eq!(net.n_arcs(), 13);
        let h = snap.header;
        assert_eq!((h.t0_s, h.slot_s, h.n_slots), (0.0, 2.0, 17));
        assert_eq!(h.fingerprint, net.fingerprint());
        assert!(snap.view().validate_self().is_ok());
        let view = snap.view();
        // Paper-mode walk 0-1-3-7-9: the weight is looked up at the entry time.
        let mut t = 0.0;
        let mut weights = Vec::new();
        for (u, v) in [(0, 1), (1, 3), (3, 7), (7, 9)] {
            let w = view.profile(arc(&net, u, v))[view.slot_of(t)] as f64;
            weights.push(w);
            t += w;
        }
        assert_eq!(weights, [8.0, 12.0, 12.0, 4.0]);
        assert_eq!(t, 36.0);
        // Step-wise expansion: E2-4 is 16 over [6, 8), 11 over [8, 18), 1 over [18, 20), 7 after.
        let p = view.profile(arc(&net, 2, 4));
        assert_eq!(p[2], 8.0);
        assert_eq!(&p[3..4], &[16.0]);
        assert!(p[4..9].iter().all(|&v| v == 11.0));
        assert_eq!(p[9], 1.0);
        assert!(p[10..].iter().all(|&v| v == 7.0));
        for a in 0..net.n_arcs() {
            assert_eq!(net.length_m(a), 1.0);
            assert_eq!(net.category_of(a), 0);
        }
    }

    #[test]
    fn millis_parse_exactly() {
        assert_eq!(parse_millis("12"), Ok(12_000));
        assert_eq!(parse_millis("12.5"), Ok(12_500));
        assert_eq!(parse_millis("0.001"), Ok(1));
        assert_eq!(parse_millis("-1.25"), Ok(-1_250));
        assert_eq!(parse_millis(".5"), Ok(500));
        assert_eq!(parse_millis("1.5000"), Ok(1_500));
        assert!(parse_millis("1.0005").unwrap_err().contains("3 decimals"));
        for bad in ["", ".", "1e3", "abc", "1.2.3", "--1", " "] {
            assert!(parse_millis(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn gcd_of_times_is_exact_for_random_grids() {
        // Property: for any grid (slot s, t0) and any breakpoints on it, the loader recovers a slot
        // that is a multiple of s with every breakpoint on it, and every value at its slot.
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for case in 0..50 {
            let slot_ms: i64 = rng.gen_range(1..5000);
            let t0: i64 = rng.gen_range(-100_000..100_000);
            let mut csv = String::from("from,to,time,travel_time\n");
            let mut expect = Vec::new();
            for a in 0..3u32 {
                let mut k = 0i64;
                let mut ks = vec![0i64];
                for _ in 0..rng.gen_range(0..4) {
                    k += rng.gen_range(1..6);
                    ks.push(k);
                }
                for &k in &ks {
                    let v = rng.gen_range(1..100) as f32;
                    let t = t0 + k * slot_ms;
                    let sign = if t < 0 { "-" } else { "" };
                    let (s, ms) = (t.abs() / 1000, t.abs() % 1000);
                    csv += &format!("{a},{},{sign}{s}.{ms:03},{v}\n", a + 1);
                    expect.push((a, t, v));
                }
            }
            let p = std::env::temp_dir()
                .join(format!("tdroute-prof-{}-{case}.csv", std::process::id()));
            std::fs::write(&p, &csv).unwrap();
            let (net, snap) = load(&p).unwrap();
            std::fs::remove_file(&p).unwrap();
            let view = snap.view();
            assert_eq!(snap.header.t0_s, t0 as f64 / 1000.0);
            let got_slot = (snap.header.slot_s * 1000.0).round() as i64;
            if expect.iter().all(|e| e.1 == t0) {
                assert_eq!(
                    (got_slot, snap.header.n_slots),
                    (1000, 1),
                    "single time: 1 slot of 1 s"
                );
            } else {
                // The recovered slot is slot_ms x gcd of the step counts.
                assert_eq!(got_slot % slot_ms, 0, "{csv}");
                assert!(expect.iter().all(|e| (e.1 - t0) % got_slot == 0), "{csv}");
            }
            for (a, t, v) in expect {
                let k = ((t - t0) / got_slot) as usize;
                assert_eq!(view.profile(arc(&net, a, a + 1))[k], v, "{csv}");
            }
        }
    }
}
