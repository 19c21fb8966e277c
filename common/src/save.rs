//! Writing a network as an SSTD pair (`PREFIX.cnode`, `PREFIX.cedge`), so that every command can
//! load it back with the fixed spec syntax `sstd:PREFIX` (used for subsets, see [`crate::subset`]).
//!
//! The SSTD loader decides what the numbers mean, so the writer picks numbers it reads back as the
//! same lengths:
//! - **lon/lat networks** (cal, DIMACS with coordinates): coordinates are written with Rust's
//!   shortest round-trip formatting (exact), and the loader recomputes every length as the same
//!   great-circle distance, bit for bit for networks whose lengths came from their coordinates
//!   (cal). The L2Distance column gets the Euclidean distance in degrees, as in the original files.
//!   A DIMACS network's lengths came from its weights, not its coordinates: written this way they
//!   become great-circle lengths ([`max_rel_length_change`] tells by how much).
//! - **planar networks** (OL, TG, built-in): the loader reads planar lengths as L2Distance x the
//!   scale of the file stem, which is 1 m per unit for any name but `OL` and `TG`. So coordinates
//!   are written in metres and L2Distance is the arc length in metres. If all coordinates would fall
//!   inside +-180 x +-90 (which the loader takes for lon/lat), x is shifted right until the minimum
//!   x is 200: lengths do not depend on coordinates there, pictures only move.
//! - SSTD edges are undirected: an arc and its twin are written as one edge. A one-way arc, or a
//!   twin pair whose two lengths differ, cannot be written; the writer refuses such a network.
#![warn(missing_docs)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::network::NO_ARC;
use crate::{CoordSystem, RoadNetwork};

/// What [`write_sstd`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The node file (`PREFIX.cnode`).
    pub cnode: PathBuf,
    /// The edge file (`PREFIX.cedge`).
    pub cedge: PathBuf,
    /// Nodes written.
    pub n_nodes: usize,
    /// Undirected edges written (one per arc and its twin).
    pub n_edges: usize,
    /// Metres the planar x coordinates were shifted by (0 when none was needed).
    pub x_shift_m: f64,
}

/// Why a network cannot be written as SSTD.
#[derive(Debug, thiserror::Error)]
#[allow(missing_docs)] // the variants are documented; their fields are named by the messages
pub enum SaveError {
    /// Writing or renaming a file failed, or a target is not a regular file.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The network has an arc SSTD cannot express.
    #[error("arc {arc} ({tail} -> {head}) is one-way or differs from its twin: SSTD edges are undirected")]
    NotUndirected { arc: usize, tail: u32, head: u32 },
}

/// `prefix` with `suffix` appended to its last component (`out` + `.cnode`).
pub fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Writes `net` as `PREFIX.cnode` / `PREFIX.cedge` through [`crate::output::write_all`]: both
/// targets are checked first and each is written to a temporary file, then renamed, so a
/// failure leaves no half-written pair behind.
pub fn write_sstd(net: &RoadNetwork, prefix: &Path) -> Result<Written, SaveError> {
    let (written, texts) = sstd_texts(net, prefix)?;
    crate::output::write_all(&[
        (&written.cnode, texts[0].as_bytes()),
        (&written.cedge, texts[1].as_bytes()),
    ])?;
    Ok(written)
}

/// What [`write_sstd`] would write, not written: the file names and sizes, and the texts of
/// `PREFIX.cnode` and `PREFIX.cedge`, for a caller that writes them together with files of its
/// own (`tdroute-router subset` adds the node map), all or none.
pub fn sstd_texts(net: &RoadNetwork, prefix: &Path) -> Result<(Written, [String; 2]), SaveError> {
    for a in 0..net.n_arcs() {
        let t = net.twin(a);
        if t == NO_ARC || net.length_m(t as usize) != net.length_m(a) {
            return Err(SaveError::NotUndirected {
                arc: a,
                tail: net.tail(a),
                head: net.head(a),
            });
        }
    }
    let n = net.n_nodes();
    let (lonlat, scale) = match net.coord_system() {
        CoordSystem::LonLat => (true, 1.0),
        CoordSystem::Planar { metres_per_unit } => (false, metres_per_unit),
    };
    let mut x_shift_m = 0.0;
    if !lonlat {
        let inside = (0..n as u32).all(|u| {
            let c = net.coord(u);
            (c.x * scale).abs() <= 180.0 && (c.y * scale).abs() <= 90.0
        });
        if inside {
            let min_x = (0..n as u32)
                .map(|u| net.coord(u).x * scale)
                .fold(f64::INFINITY, f64::min);
            x_shift_m = 200.0 - min_x;
        }
    }
    let mut nodes = String::with_capacity(n * 32);
    for u in 0..n as u32 {
        let c = net.coord(u);
        let (x, y) = if lonlat {
            (c.x, c.y)
        } else {
            (c.x * scale + x_shift_m, c.y * scale)
        };
        let _ = writeln!(nodes, "{u} {x} {y}");
    }
    let mut edges = String::with_capacity(net.n_arcs() * 16);
    let mut id = 0usize;
    for a in 0..net.n_arcs() {
        let t = net.twin(a) as usize;
        if t < a {
            continue;
        }
        let (u, v) = (net.tail(a), net.head(a));
        let dist = if lonlat {
            let (p, q) = (net.coord(u), net.coord(v));
            ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt()
        } else {
            net.length_m(a) as f64
        };
        let _ = writeln!(edges, "{id} {u} {v} {dist}");
        id += 1;
    }
    let written = Written {
        cnode: with_suffix(prefix, ".cnode"),
        cedge: with_suffix(prefix, ".cedge"),
        n_nodes: n,
        n_edges: id,
        x_shift_m,
    };
    Ok((written, [nodes, edges]))
}

/// Largest relative difference of arc lengths between two networks with the same arcs, matched
/// by (tail, head) in sorted order (a written network and the one read back: the loader may list
/// the arcs in another order), or `None` if their arcs differ.
pub fn max_rel_length_change(a: &RoadNetwork, b: &RoadNetwork) -> Option<f64> {
    let arcs = |net: &RoadNetwork| {
        let mut v: Vec<(u32, u32, f32)> = (0..net.n_arcs())
            .map(|x| (net.tail(x), net.head(x), net.length_m(x)))
            .collect();
        v.sort_by(|p, q| (p.0, p.1).cmp(&(q.0, q.1)).then(p.2.total_cmp(&q.2)));
        v
    };
    let (x, y) = (arcs(a), arcs(b));
    if a.n_nodes() != b.n_nodes() || x.len() != y.len() {
        return None;
    }
    let mut worst = 0.0f64;
    for (p, q) in x.iter().zip(&y) {
        if (p.0, p.1) != (q.0, q.1) {
            return None;
        }
        worst = worst.max(((p.2 - q.2).abs() / p.2.max(1e-6)) as f64);
    }
    Some(worst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::{builtin, sstd};
    use crate::CategoryTable;

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tdroute-save-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn planar_round_trip_keeps_lengths_and_shifts_small_boxes() {
        let cats = CategoryTable::default();
        let net = builtin::load("small", &cats).unwrap();
        let sub = crate::subset::cut(&net, 6, 3).unwrap().network;
        let dir = tmpdir("planar");
        for (what, g) in [("full", &net), ("sub", &sub)] {
            let prefix = dir.join(what);
            let w = write_sstd(g, &prefix).unwrap();
            assert_eq!(w.n_edges * 2, g.n_arcs());
            let back = sstd::load(&prefix, &cats).unwrap();
            assert!(matches!(back.coord_system(), CoordSystem::Planar { .. }));
            let change = max_rel_length_change(g, &back).expect("same arcs");
            assert!(change < 1e-6, "{what}: lengths changed by {change}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_one_way_arcs() {
        let mut b = crate::NetworkBuilder::new("oneway");
        b.add_node(0.0, 0.0);
        b.add_node(1.0, 0.0);
        b.add_arc(0, 1, 5.0, 0);
        let g = b.build(
            CoordSystem::Planar {
                metres_per_unit: 1.0,
            },
            CategoryTable::default(),
        );
        let dir = tmpdir("oneway");
        let err = write_sstd(&g, &dir.join("x")).unwrap_err();
        assert!(
            matches!(err, SaveError::NotUndirected { arc: 0, .. }),
            "{err}"
        );
        assert!(!dir.join("x.cnode").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn cal_subset_round_trip_is_exact() {
        let Some(prefix) = crate::data::require("tpq-road-networks/cal", ".cnode") else {
            return;
        };
        let cats = CategoryTable::default();
        let cal = sstd::load(&prefix, &cats).unwrap();
        let s = crate::subset::cut(&cal, 80, 1).unwrap();
        let dir = tmpdir("cal");
        let out = dir.join("calsub");
        write_sstd(&s.network, &out).unwrap();
        let back = sstd::load(&out, &cats).unwrap();
        assert_eq!(back.coord_system(), CoordSystem::LonLat);
        assert_eq!(back.n_nodes(), 80);
        assert_eq!(max_rel_length_change(&s.network, &back), Some(0.0));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
