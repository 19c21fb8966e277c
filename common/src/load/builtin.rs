//! Built-in synthetic networks, so the project runs with no data files at all.
//!
//! `city` (the default) is a 4 km x 4 km street grid: 17 x 17 intersections 250 m apart, shifted a
//! little off the lattice so arc lengths vary. Every fourth inner street (rows and columns 4, 8
//! and 12) is a two-lane arterial, the rest are local streets; each arterial leaves the grid on
//! both sides through a 600 m highway link to a dead-end entry node, and those 12 entry nodes
//! are the open boundary where traffic comes and goes: 301 nodes, 556 two-way roads, 1,112 arcs.
//! `small` is the same layout at 5 x 5, 200 m apart, with one arterial each way (row and column
//! 2), for tests: 29 nodes, 44 roads, 88 arcs. docs/NETWORKS.md states these counts and the
//! fingerprints as a contract; the tests below pin them.

use crate::category::{ARTERIAL, HIGHWAY, LOCAL};
use crate::{CategoryTable, CoordSystem, LoadError, NetworkBuilder, RoadNetwork};

/// The network `builtin` means without a name.
pub const DEFAULT: &str = "city";
/// Every built-in name.
pub const NAMES: [&str; 2] = ["city", "small"];

/// Road categories a built-in network uses: 0 (highway), 1 (arterial), 2 (local).
pub const CATEGORIES_USED: usize = 3;

/// Whether `categories` has every category the built-in networks use; the error is worded for
/// the config file the table came from (`[[category]]: ...`), which the caller names.
pub fn check_categories(categories: &CategoryTable) -> Result<(), String> {
    let n = categories.categories.len();
    if n < CATEGORIES_USED {
        return Err(format!(
            "[[category]]: built-in networks use categories 0 (highway), 1 (arterial) and 2 \
             (local): expected at least {CATEGORIES_USED}, found {n}"
        ));
    }
    Ok(())
}

/// The built-in network `name` (one of [`NAMES`]) with road categories from `categories`
/// (which must hold at least highway, arterial and local), so that the project runs, and its
/// tests and demo work, without any data file.
pub fn load(name: &str, categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
    check_categories(categories).map_err(|m| LoadError::file("", m))?;
    match name {
        "city" => Ok(grid_city("builtin-city", 17, 250.0, 4, categories)),
        "small" => Ok(grid_city("builtin-small", 5, 200.0, 2, categories)),
        _ => Err(LoadError::file(
            "",
            format!(
                "unknown built-in network '{name}', expected one of: {}",
                NAMES.join(", ")
            ),
        )),
    }
}

/// Deterministic jitter in [-1, 1] from a node index (SplitMix64), so no RNG is needed.
fn jitter(i: u64) -> f64 {
    let mut z = i.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn grid_city(
    name: &str,
    side: usize,
    spacing: f64,
    arterial_every: usize,
    cats: &CategoryTable,
) -> RoadNetwork {
    let mut b = NetworkBuilder::new(name);
    let mut pos: Vec<(f64, f64)> = Vec::new();
    let mut node = |b: &mut NetworkBuilder, x: f64, y: f64| {
        pos.push((x, y));
        b.add_node(x, y)
    };
    let id = |r: usize, c: usize| (r * side + c) as u32;
    for r in 0..side {
        for c in 0..side {
            let i = (r * side + c) as u64;
            let x = c as f64 * spacing + 0.15 * spacing * jitter(2 * i);
            let y = r as f64 * spacing + 0.15 * spacing * jitter(2 * i + 1);
            node(&mut b, x, y);
        }
    }
    let is_arterial = |k: usize| k.is_multiple_of(arterial_every) && k != 0 && k != side - 1;
    let mut edges = Vec::new();
    for r in 0..side {
        for c in 0..side {
            if c + 1 < side {
                edges.push((
                    id(r, c),
                    id(r, c + 1),
                    if is_arterial(r) { ARTERIAL } else { LOCAL },
                ));
            }
            if r + 1 < side {
                edges.push((
                    id(r, c),
                    id(r + 1, c),
                    if is_arterial(c) { ARTERIAL } else { LOCAL },
                ));
            }
        }
    }
    // Entry links: a highway stub at both ends of every arterial.
    let out = 600.0;
    let last = (side - 1) as f64 * spacing;
    for k in (0..side).filter(|&k| is_arterial(k)) {
        let kk = k as f64 * spacing;
        for (x, y, anchor) in [
            (-out, kk, id(k, 0)),
            (last + out, kk, id(k, side - 1)),
            (kk, -out, id(0, k)),
            (kk, last + out, id(side - 1, k)),
        ] {
            let e = node(&mut b, x, y);
            edges.push((e, anchor, HIGHWAY));
        }
    }
    for (u, v, cat) in edges {
        let (a, c) = (pos[u as usize], pos[v as usize]);
        let d = ((a.0 - c.0).powi(2) + (a.1 - c.1).powi(2)).sqrt() as f32;
        b.add_edge(u, v, d, cat);
    }
    b.build(
        CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        cats.clone(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn city_is_connected_with_open_entry_nodes() {
        let net = load("city", &CategoryTable::default()).unwrap();
        assert_eq!(net.n_nodes(), 17 * 17 + 12);
        let open = (0..net.n_nodes() as u32)
            .filter(|&u| net.is_open(u))
            .count();
        assert_eq!(open, 12);
        // Breadth-first search over arcs reaches every node.
        let mut seen = vec![false; net.n_nodes()];
        let mut stack = vec![0u32];
        seen[0] = true;
        while let Some(u) = stack.pop() {
            for a in net.out_arcs(u) {
                let v = net.head(a);
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    stack.push(v);
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
        assert!((0..net.n_arcs()).all(|a| net.length_m(a) > 100.0));
    }

    /// The numbers docs/NETWORKS.md promises to clients that never load the network.
    #[test]
    fn counts_and_fingerprints_are_the_documented_ones() {
        let cats = CategoryTable::default();
        for (name, nodes, arcs, open, fingerprint) in [
            ("city", 301, 1112, 12, 0xd1d0_a999_d30c_d426u64),
            ("small", 29, 88, 4, 0x9f06_dcc4_3f9e_88f0),
        ] {
            let net = load(name, &cats).unwrap();
            assert_eq!((net.n_nodes(), net.n_arcs()), (nodes, arcs), "{name}");
            let n_open = (0..nodes as u32).filter(|&u| net.is_open(u)).count();
            assert_eq!(n_open, open, "{name}");
            assert_eq!(
                net.fingerprint(),
                fingerprint,
                "{name}: {:#018x}",
                net.fingerprint()
            );
        }
    }

    #[test]
    fn unknown_name_lists_the_known_ones() {
        let e = load("paris", &CategoryTable::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("city, small"), "{e}");
    }
}
