//! The road category table: sensible defaults, overridable from a TOML config; every bad value
//! is refused with the file and the field named.

use std::path::Path;

use tdroute_common::category::{ARTERIAL, HIGHWAY, LOCAL};
use tdroute_common::{CategoryTable, NetworkSpec};

fn parse(text: &str) -> Result<CategoryTable, String> {
    CategoryTable::from_toml_str(text, Path::new("roads.toml")).map_err(|e| e.to_string())
}

#[test]
fn defaults_and_overrides() {
    let d = CategoryTable::default();
    assert_eq!(parse("").unwrap(), d);
    // Three categories, slower by class, jam below free flow.
    assert_eq!(d.categories.len(), 3);
    for c in &d.categories {
        assert!(c.jam_mps > 0.0 && c.jam_mps < c.free_flow_mps, "{c:?}");
    }
    assert!(d.get(HIGHWAY).free_flow_mps > d.get(ARTERIAL).free_flow_mps);
    assert!(d.get(ARTERIAL).free_flow_mps > d.get(LOCAL).free_flow_mps);
    assert_eq!(d.classify(d.highway_min_length_m), HIGHWAY);
    assert_eq!(d.classify(d.arterial_min_length_m), ARTERIAL);
    assert_eq!(d.classify(1.0), LOCAL);

    let t = parse(
        "[classify]\nhighway_min_length_m = 900\narterial_min_length_m = 100\n\
         [[category]]\nname = 'h'\nfree_flow_kmh = 72\njam_kmh = 9\nlanes = 3\n\
         [[category]]\nname = 'a'\nfree_flow_kmh = 36\njam_kmh = 3.6\n\
         [[category]]\nname = 'l'\nfree_flow_kmh = 18\njam_kmh = 1.8\nlane_width_m = 3\n",
    )
    .unwrap();
    assert_eq!(
        (t.highway_min_length_m, t.arterial_min_length_m),
        (900.0, 100.0)
    );
    assert_eq!(t.get(HIGHWAY).free_flow_mps, 20.0);
    assert_eq!(t.get(HIGHWAY).lanes, 3);
    assert_eq!(t.get(ARTERIAL).jam_mps, 1.0);
    assert_eq!(
        (t.get(ARTERIAL).lanes, t.get(ARTERIAL).lane_width_m),
        (1, 3.5)
    );
    assert_eq!(t.get(LOCAL).lane_width_m, 3.0);
    assert_eq!(t.classify(950.0), HIGHWAY);
    assert_eq!(t.classify(150.0), ARTERIAL);
    assert_eq!(t.classify(50.0), LOCAL);

    // A loaded network takes its free-flow times from the table.
    let city = |t: &CategoryTable| NetworkSpec::Builtin("small".into()).load(t).unwrap();
    let (a, b) = (city(&d), city(&t));
    for arc in 0..a.n_arcs() {
        let want = b.length_m(arc) / t.get(b.category_of(arc)).free_flow_mps;
        assert_eq!(b.free_flow_time_s(arc), want);
    }
    assert!((0..a.n_arcs()).any(|arc| a.free_flow_time_s(arc) != b.free_flow_time_s(arc)));
}

#[test]
fn bad_tables_name_the_file_and_the_field() {
    let cat = |body: &str| format!("[[category]]\nname = 'x'\n{body}\n");
    let cases: Vec<(String, &str)> = vec![
        ("bogus = 1\n".into(), "unknown field `bogus`"),
        (
            cat("free_flow_kmh = 50\njam_kmh = 5\ncolour = 1"),
            "unknown field `colour`",
        ),
        (cat("jam_kmh = 5"), "missing field `free_flow_kmh`"),
        (
            cat("free_flow_kmh = -50\njam_kmh = 5"),
            "free_flow_kmh must be a positive",
        ),
        (
            cat("free_flow_kmh = 50\njam_kmh = 0"),
            "jam_kmh must be a positive",
        ),
        (
            cat("free_flow_kmh = 50\njam_kmh = 60"),
            "jam_kmh must not exceed free_flow_kmh",
        ),
        (
            cat("free_flow_kmh = 50\njam_kmh = 5\nlanes = 0"),
            "lanes must be at least 1",
        ),
        (
            cat("free_flow_kmh = 50\njam_kmh = 5\nlane_width_m = 0"),
            "lane_width_m must be a positive",
        ),
        (cat("free_flow_kmh = 'fast'\njam_kmh = 5"), "invalid type"),
        ("category = []\n".into(), "[[category]] is empty"),
        (
            "[classify]\nhighway_min_length_m = 10\narterial_min_length_m = 50\n".into(),
            "arterial_min_length_m <= highway_min_length_m",
        ),
        (
            "[classify]\narterial_min_length_m = -1\n".into(),
            "0 <= arterial_min_length_m",
        ),
    ];
    for (text, want) in cases {
        let e = parse(&text).expect_err(&text);
        assert!(e.starts_with("roads.toml"), "{text}: {e}");
        assert!(e.contains(want), "{text}: want '{want}' in '{e}'");
    }
}

#[test]
fn config_file_road_tables_beside_other_components_tables() {
    let dir = std::env::temp_dir().join(format!("tdroute-cat-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("shared.toml");
    std::fs::write(
        &p,
        "alpha = 0.1\n[inflow]\nmean = 2\n[classify]\nhighway_min_length_m = 3000\n\
         arterial_min_length_m = 400\n",
    )
    .unwrap();
    let t = CategoryTable::from_config_file(&p).unwrap();
    assert_eq!(
        (t.highway_min_length_m, t.arterial_min_length_m),
        (3000.0, 400.0)
    );
    assert_eq!(t.categories, CategoryTable::default().categories);
    std::fs::write(
        &p,
        "[classify]\nhighway_min_length_m = 10\narterial_min_length_m = 400\n",
    )
    .unwrap();
    let e = CategoryTable::from_config_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("shared.toml") && e.contains("arterial_min_length_m"),
        "{e}"
    );
    std::fs::write(&p, "[classify\n").unwrap();
    let e = CategoryTable::from_config_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("shared.toml") && e.contains("invalid TOML"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
