//! Differential: random small graphs written in each format and loaded back give exactly the
//! arcs an obvious reading of the input implies (self loops dropped, lengths clamped).

mod support;

use rand::{Rng, SeedableRng};
use support::TempDir;
use tdroute_common::load::{clamp_length, dimacs, sstd};
use tdroute_common::{CategoryTable, NetworkSpec, RoadNetwork};

/// Sorted (tail, head, length bits) of every arc.
fn arcs_of(net: &RoadNetwork) -> Vec<(u32, u32, u32)> {
    let mut v: Vec<_> = (0..net.n_arcs())
        .map(|a| (net.tail(a), net.head(a), net.length_m(a).to_bits()))
        .collect();
    v.sort_unstable();
    v
}

#[test]
fn random_sstd_and_dimacs_files_load_exactly() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(2005);
    let cats = CategoryTable::default();
    let dir = TempDir::new("roundtrip");
    for case in 0..60 {
        let n: u32 = rng.gen_range(1..12);
        let m: usize = rng.gen_range(1..30);
        let edges: Vec<(u32, u32, u32)> = (0..m)
            .map(|_| {
                (
                    rng.gen_range(0..n),
                    rng.gen_range(0..n),
                    rng.gen_range(0..3000),
                )
            })
            .collect();

        // SSTD, planar (coordinates beyond 180), scale 1: length = L2Distance column.
        let mut cnode = String::new();
        for u in 0..n {
            cnode += &format!("{u} {} {}\n", 200 + u * 7, u * 3);
        }
        let mut cedge = String::new();
        let mut expect = Vec::new();
        for (i, &(u, v, w)) in edges.iter().enumerate() {
            let d = w as f64 / 4.0;
            cedge += &format!("{i} {u} {v} {d}\n");
            if u != v {
                let l = clamp_length(d).to_bits();
                expect.push((u, v, l));
                expect.push((v, u, l));
            }
        }
        dir.write(&format!("s{case}.cnode"), &cnode);
        dir.write(&format!("s{case}.cedge"), &cedge);
        let net = sstd::load(&dir.path(&format!("s{case}")), &cats).unwrap();
        expect.sort_unstable();
        assert_eq!(arcs_of(&net), expect, "sstd case {case}");
        assert_eq!(net.n_nodes(), n as usize);

        // DIMACS, one directed arc per input edge, 1-based, decimetres; gzip on odd cases.
        let mut gr = format!("c case {case}\np sp {n} {m}\n");
        let mut expect = Vec::new();
        for &(u, v, w) in &edges {
            gr += &format!("a {} {} {w}\n", u + 1, v + 1);
            if u != v {
                expect.push((u, v, clamp_length(w as f64 / 10.0).to_bits()));
            }
        }
        let name = format!("d{case}");
        if case % 2 == 1 {
            dir.write_gz(&format!("{name}.gr.gz"), &gr);
        } else {
            dir.write(&format!("{name}.gr"), &gr);
        }
        let spec: NetworkSpec = format!("dimacs:{}", dir.path(&name).display())
            .parse()
            .unwrap();
        let net = spec.load(&cats).unwrap();
        expect.sort_unstable();
        assert_eq!(arcs_of(&net), expect, "dimacs case {case}");
        for a in 0..net.n_arcs() {
            assert_eq!(net.category_of(a), cats.classify(net.length_m(a)));
        }
        // DIMACS through the explicit API gives the same network.
        let again = dimacs::load(&dir.path(&name), &cats).unwrap();
        assert_eq!(again.fingerprint(), net.fingerprint());
    }
}
