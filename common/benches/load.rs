//! Load time of the real networks: `cargo bench -p tdroute-common --bench load`.
//!
//! Baseline measured in the same run: reading the same files (gunzipped where needed) and
//! splitting every line into tokens, i.e. the least any text loader must do. The ratio says how
//! much parsing, validation, length computation and CSR building cost on top.

use std::io::Read;
use std::path::Path;
use std::time::{Duration, Instant};

use tdroute_common::data::require;
use tdroute_common::load::{dimacs, sstd};
use tdroute_common::CategoryTable;

fn best_of(runs: usize, mut f: impl FnMut() -> usize) -> (Duration, usize) {
    let mut best = Duration::MAX;
    let mut out = 0;
    for _ in 0..runs {
        let t = Instant::now();
        out = std::hint::black_box(f());
        best = best.min(t.elapsed());
    }
    (best, out)
}

fn tokens(paths: &[std::path::PathBuf]) -> usize {
    let mut n = 0;
    for p in paths {
        let raw = std::fs::read(p).unwrap();
        let text = if p.extension().is_some_and(|e| e == "gz") {
            let mut s = String::new();
            flate2::read::GzDecoder::new(&raw[..])
                .read_to_string(&mut s)
                .unwrap();
            s
        } else {
            String::from_utf8(raw).unwrap()
        };
        n += text
            .lines()
            .map(|l| l.split_whitespace().count())
            .sum::<usize>();
    }
    n
}

fn report(name: &str, files: &[std::path::PathBuf], load: impl FnMut() -> usize) {
    let (base, _) = best_of(5, || tokens(files));
    let (t, arcs) = best_of(5, load);
    println!(
        "{name:<16} load {:>8.2} ms  baseline read+split {:>7.2} ms  ratio {:>5.2}  ({arcs} arcs)",
        t.as_secs_f64() * 1e3,
        base.as_secs_f64() * 1e3,
        t.as_secs_f64() / base.as_secs_f64()
    );
}

fn with(prefix: &Path, s: &str) -> std::path::PathBuf {
    let mut p = prefix.as_os_str().to_owned();
    p.push(s);
    p.into()
}

fn main() {
    let cats = CategoryTable::default();
    for stem in ["cal", "OL", "TG"] {
        if let Some(p) = require(&format!("tpq-road-networks/{stem}"), ".cnode") {
            report(stem, &[with(&p, ".cnode"), with(&p, ".cedge")], || {
                sstd::load(&p, &cats).unwrap().n_arcs()
            });
        }
    }
    for state in ["DE", "VT", "ME"] {
        if let Some(p) = require(
            &format!("dimacs9-tiger-states/USA-road-d.{state}"),
            ".gr.gz",
        ) {
            report(
                &format!("USA-road-d.{state}"),
                &[with(&p, ".gr.gz"), with(&p, ".co.gz")],
                || dimacs::load(&p, &cats).unwrap().n_arcs(),
            );
        }
    }
}
