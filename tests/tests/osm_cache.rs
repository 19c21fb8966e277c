//! The OpenStreetMap import cache (`load::osm::cache`): a hit gives the same network as the
//! parse, arc for arc; a corrupt, truncated, stale (other bytes, other rules) cache is
//! rebuilt, never trusted; writes are atomic (no temporary file left behind).

use std::path::{Path, PathBuf};

use tdroute_common::load::osm::cache::{content_hash, Key};
use tdroute_common::load::osm::rules::OsmToml;
use tdroute_common::load::osm::{load_with, CacheDir, CacheUse, OsmReport};
use tdroute_common::{data, CategoryTable, RoadNetwork};
use tdroute_tests::Scratch;

fn monaco() -> Option<PathBuf> {
    data::require("osm/monaco-latest.osm.pbf", "")
}

fn load(pbf: &Path, cats: &CategoryTable, dir: &Path) -> (RoadNetwork, OsmReport) {
    load_with(pbf, cats, &CacheDir::Dir(dir.to_path_buf())).unwrap_or_else(|e| panic!("{e}"))
}

/// Everything a router or predictor reads of a network, compared field by field.
fn assert_same(a: &RoadNetwork, b: &RoadNetwork) {
    assert_eq!(a.fingerprint(), b.fingerprint());
    assert_eq!((a.n_nodes(), a.n_arcs()), (b.n_nodes(), b.n_arcs()));
    assert_eq!(a.name(), b.name());
    assert_eq!(a.categories(), b.categories());
    for arc in 0..a.n_arcs() {
        assert_eq!(a.twin(arc), b.twin(arc), "twin of {arc}");
        assert_eq!(a.category_of(arc), b.category_of(arc), "category of {arc}");
        assert_eq!(a.tail(arc), b.tail(arc));
    }
    for u in 0..a.n_nodes() as u32 {
        assert_eq!(a.coord(u), b.coord(u));
        assert_eq!(a.osm_id(u), b.osm_id(u));
        assert_eq!(a.is_open(u), b.is_open(u));
    }
}

fn cache_file(r: &OsmReport) -> PathBuf {
    match &r.cache {
        CacheUse::Written { path, .. } | CacheUse::Hit(path) => path.clone(),
        other => panic!("no cache file: {other:?}"),
    }
}

fn why(r: &OsmReport) -> &'static str {
    match &r.cache {
        CacheUse::Written { why, .. } => why,
        CacheUse::Hit(_) => "hit",
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_hit_is_the_same_network_as_the_parse() {
    let Some(pbf) = monaco() else { return };
    let dir = Scratch::new("osm-cache-hit");
    let cats = CategoryTable::default();
    let (parsed, first) = load(&pbf, &cats, dir.dir());
    assert_eq!(why(&first), "missing");
    let (cached, second) = load(&pbf, &cats, dir.dir());
    assert_eq!(why(&second), "hit");
    assert_same(&parsed, &cached);
    assert_eq!(first.read, second.read);
    assert_eq!(first.build, second.build);
    let off = load_with(&pbf, &cats, &CacheDir::Off).unwrap();
    assert_eq!(off.1.cache, CacheUse::Off);
    assert_same(&parsed, &off.0);
    // The only file in the folder is the cache: the temporary file was renamed.
    let files: Vec<_> = std::fs::read_dir(dir.dir()).unwrap().collect();
    assert_eq!(files.len(), 1, "{files:?}");
}

#[test]
fn a_damaged_cache_is_rebuilt_never_trusted() {
    let Some(pbf) = monaco() else { return };
    let dir = Scratch::new("osm-cache-damage");
    let cats = CategoryTable::default();
    let (good, r) = load(&pbf, &cats, dir.dir());
    let file = cache_file(&r);
    let bytes = std::fs::read(&file).unwrap();
    let mut cases: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), Vec::new()),
        ("truncated".into(), bytes[..bytes.len() / 2].to_vec()),
        ("one byte short".into(), bytes[..bytes.len() - 1].to_vec()),
        ("garbage".into(), vec![0xA5; bytes.len()]),
    ];
    for pos in [
        0,
        9,
        40,
        bytes.len() / 3,
        bytes.len() / 2,
        bytes.len() - 5,
        bytes.len() - 1,
    ] {
        let mut b = bytes.clone();
        b[pos] ^= 0x40;
        cases.push((format!("byte {pos} flipped"), b));
    }
    for (what, damaged) in cases {
        std::fs::write(&file, &damaged).unwrap();
        let (net, r) = load(&pbf, &cats, dir.dir());
        assert_eq!(why(&r), "corrupt", "{what}");
        assert_same(&good, &net);
        // ... and the rebuilt cache is good again.
        assert_eq!(std::fs::read(&file).unwrap(), bytes, "{what}");
        assert_eq!(why(&load(&pbf, &cats, dir.dir()).1), "hit", "{what}");
    }
}

#[test]
fn a_cache_of_other_bytes_or_other_rules_is_stale() {
    let Some(pbf) = monaco() else { return };
    let Some(helsinki) = data::require("osm/helsinki.osm.pbf", "") else {
        return;
    };
    let dir = Scratch::new("osm-cache-stale");
    let cats = CategoryTable::default();
    // The same path, new content.
    let input = dir.path("city.osm.pbf");
    std::fs::copy(&pbf, &input).unwrap();
    let cache_dir = dir.path("cache");
    let (a, _) = load(&input, &cats, &cache_dir);
    std::fs::copy(&helsinki, &input).unwrap();
    let (b, r) = load(&input, &cats, &cache_dir);
    assert_eq!(why(&r), "stale");
    assert_ne!(a.fingerprint(), b.fingerprint());
    let fresh = load_with(&input, &cats, &CacheDir::Off).unwrap().0;
    assert_same(&fresh, &b);
    // Other rules: service roads left out.
    let mut no_service = cats.clone();
    let t: OsmToml = toml::from_str("exclude = [\"service\"]").unwrap();
    no_service = no_service.with_osm(Some(t), Path::new("t.toml")).unwrap();
    let (c, r) = load(&input, &no_service, &cache_dir);
    assert_eq!(why(&r), "stale");
    assert!(c.n_arcs() < b.n_arcs(), "{} vs {}", c.n_arcs(), b.n_arcs());
    assert_eq!(why(&load(&input, &no_service, &cache_dir).1), "hit");
    // Other categories shape the speeds, so they are part of the key too.
    let mut slower = cats.clone();
    slower.categories[2].free_flow_mps = 30.0 / 3.6;
    assert_eq!(why(&load(&input, &slower, &cache_dir).1), "stale");
}

#[test]
fn the_key_sees_every_byte_of_the_input() {
    let data: Vec<u8> = (0..10_007u32).map(|i| (i * 31 % 251) as u8).collect();
    let base = Key::of(&data, "rules");
    for pos in [0, 1, 7, 8, 5000, 10_000, 10_006] {
        let mut d = data.clone();
        d[pos] ^= 1;
        let k = Key::of(&d, "rules");
        assert_eq!(k.len, base.len);
        assert_ne!(k.hash, base.hash, "byte {pos}");
        assert_ne!(k.crc, base.crc, "byte {pos}");
    }
    assert_ne!(Key::of(&data, "other").rules, base.rules);
    assert_ne!(content_hash(&data[..10_006]), content_hash(&data));
    assert_ne!(content_hash(&[0; 8]), content_hash(&[0; 16]));
}
