//! Mutation tests of every input loader (SSTD, DIMACS, profile CSV, snapshot file, config TOML):
//! real and small files, edited at random (a token replaced by an extreme number, a byte
//! changed, inserted or deleted, a line doubled, the file cut), fed to the binaries that read
//! them. Whatever the file says, a run must end by itself, within a time limit, under a memory
//! limit (`ulimit -v`, see `tdroute_test_support::run_limited`), with a documented exit code
//! (0 done, 1 no route, 2 bad input) and no panic, abort or internal error. (`cargo fuzz`
//! needs a nightly toolchain; proptest with a fixed seed gives the same cases on every run,
//! and shrinks a failure to a small edit.)

use std::path::{Path, PathBuf};
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use tdroute_common::{data, CategoryTable, NetworkSpec, RoadNetwork, SnapshotHeader};
use tdroute_test_support::{run_limited, small_snapshot, Outcome, Scratch, MEMORY_LIMIT};

const ROUTER: &str = env!("CARGO_BIN_EXE_td-router");
const PREDICTOR: &str = env!("CARGO_BIN_EXE_td-predictor");
/// Cases per loader.
const CASES: u32 = 256;
/// Generous: a debug build on a shared machine; a hang is minutes, not seconds.
const WALL: Duration = Duration::from_secs(60);

/// The same cases on every run (proptest's seed is otherwise random).
fn runner(salt: u8) -> TestRunner {
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        max_shrink_iters: 64,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[salt; 32]),
    )
}

/// Numbers at their extremes, and a few non-numbers, that replace a token of a text file.
const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "-0",
    "1",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e39",
    "3e38",
    "1e-300",
    "1e-37",
    "1e-45",
    "0.0001",
    "65536",
    "1000000",
    "100000000",
    "2147483647",
    "4294967295",
    "4294967296",
    "2147483648",
    "18446744073709551615",
    "18446744073709551616",
    "99999999999",
    "86400.001",
    "",
    "x",
];

/// One edit of a text file. Indices are taken modulo what the file has.
#[derive(Debug, Clone)]
enum Edit {
    /// Replaces a token; `early` picks one of the first 8 (headers, counts, the first rows),
    /// where a file declares what the rest must hold.
    Token {
        index: usize,
        with: usize,
        early: bool,
    },
    Byte {
        pos: usize,
        byte: u8,
    },
    Insert {
        pos: usize,
        bytes: Vec<u8>,
    },
    Delete {
        pos: usize,
        len: usize,
    },
    DupLine {
        index: usize,
    },
    Truncate {
        pos: usize,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        6 => (any::<usize>(), 0..EXTREMES.len(), any::<bool>())
            .prop_map(|(index, with, early)| Edit::Token { index, with, early }),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(pos, byte)| Edit::Byte { pos, byte }),
        1 => (any::<usize>(), proptest::collection::vec(
            prop_oneof![Just(b'\n'), Just(b' '), Just(b','), Just(b'9'), Just(b'-'), Just(b'.'), any::<u8>()],
            1..4,
        ))
            .prop_map(|(pos, bytes)| Edit::Insert { pos, bytes }),
        1 => (any::<usize>(), 1..40usize).prop_map(|(pos, len)| Edit::Delete { pos, len }),
        1 => any::<usize>().prop_map(|index| Edit::DupLine { index }),
        1 => any::<usize>().prop_map(|pos| Edit::Truncate { pos }),
    ]
}

/// Byte spans of the tokens of `text` (runs of anything but separators).
fn tokens(text: &[u8]) -> Vec<(usize, usize)> {
    let sep = |b: u8| b" \t\r\n,=[]\"'".contains(&b);
    let mut out = Vec::new();
    let mut start = None;
    for (i, &b) in text.iter().enumerate() {
        match (start, sep(b)) {
            (None, false) => start = Some(i),
            (Some(s), true) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, text.len()));
    }
    out
}

fn apply(text: &mut Vec<u8>, e: &Edit) {
    let n = text.len();
    match e {
        Edit::Token { index, with, early } => {
            let t = tokens(text);
            let span = if *early { t.len().min(8) } else { t.len() };
            if let Some(&(a, b)) = t.get(index % span.max(1)) {
                text.splice(a..b, EXTREMES[*with].bytes());
            }
        }
        Edit::Byte { pos, byte } if n > 0 => text[pos % n] = *byte,
        Edit::Insert { pos, bytes } => {
            let p = pos % (n + 1);
            text.splice(p..p, bytes.iter().copied());
        }
        Edit::Delete { pos, len } if n > 0 => {
            let p = pos % n;
            text.drain(p..(p + len).min(n));
        }
        Edit::DupLine { index } => {
            let lines: Vec<&[u8]> = text.split_inclusive(|&b| b == b'\n').collect();
            if !lines.is_empty() {
                let k = index % lines.len();
                let mut out = Vec::with_capacity(n * 2);
                for (i, l) in lines.iter().enumerate() {
                    out.extend_from_slice(l);
                    if i == k {
                        out.extend_from_slice(l);
                    }
                }
                *text = out;
            }
        }
        Edit::Truncate { pos } => text.truncate(pos % (n + 1)),
        _ => {}
    }
}

/// A text seed: the files of one input, the index of the one to mutate is chosen per case.
#[derive(Debug, Clone)]
struct Seed {
    /// (file name, content), written side by side into the case's folder.
    files: Vec<(String, Vec<u8>)>,
}

/// Writes `seed` into `dir` with `edits` applied to file `target`.
fn write_case(dir: &Path, seed: &Seed, target: usize, edits: &[Edit]) {
    let target = target % seed.files.len();
    for (i, (name, content)) in seed.files.iter().enumerate() {
        let mut bytes = content.clone();
        if i == target {
            for e in edits {
                apply(&mut bytes, e);
            }
        }
        std::fs::write(dir.join(name), bytes).unwrap();
    }
}

fn run(bin: &str, args: &[&str], dir: &Path) -> Outcome {
    run_limited(bin, args, dir, MEMORY_LIMIT, WALL)
}

fn check(o: &Outcome, codes: &[i32], what: &str) -> Result<(), TestCaseError> {
    o.clean(codes)
        .map_err(|e| TestCaseError::fail(format!("{what}: {e}")))
}

/// `predict` on the network, then (when that worked) `route` on it with its snapshot.
fn predict_then_route(spec: &str, config: Option<&Path>, dir: &Path) -> Result<(), TestCaseError> {
    let out = dir.join("out.snap");
    let _ = std::fs::remove_file(&out);
    let mut args = vec![
        "predict",
        "--network",
        spec,
        "--vehicles",
        "30",
        "--slots",
        "2",
        "--slot-seconds",
        "30",
        "--warmup",
        "30",
        "--out",
        out.to_str().unwrap(),
    ];
    let c = config.map(|c| c.to_str().unwrap().to_string());
    if let Some(c) = &c {
        args.extend(["--config", c]);
    }
    let o = run(PREDICTOR, &args, dir);
    check(&o, &[0, 2], "predict")?;
    if o.code == Some(0) {
        let mut args = vec![
            "route",
            "--network",
            spec,
            "--snapshot",
            out.to_str().unwrap(),
            "--from",
            "0",
            "--to",
            "1",
        ];
        if let Some(c) = &c {
            args.extend(["--config", c]);
        }
        check(&run(ROUTER, &args, dir), &[0, 1, 2], "route")?;
    }
    Ok(())
}

fn small() -> RoadNetwork {
    NetworkSpec::Builtin("small".into())
        .load(&CategoryTable::default())
        .unwrap()
}

/// The first `n` nodes of a real SSTD network and the edges among them, as SSTD text, or
/// `None` without the data folder.
fn sstd_excerpt(name: &str, n: usize) -> Option<Seed> {
    let prefix = data::require(&format!("tpq-road-networks/{name}"), ".cnode")?;
    let read = |ext: &str| {
        let mut p = prefix.clone().into_os_string();
        p.push(ext);
        std::fs::read_to_string(PathBuf::from(p)).unwrap()
    };
    let cnode: String = read(".cnode")
        .lines()
        .take(n)
        .map(|l| format!("{l}\n"))
        .collect();
    let cedge: String = read(".cedge")
        .lines()
        .filter(|l| {
            let f: Vec<usize> = l
                .split(' ')
                .skip(1)
                .take(2)
                .map(|t| t.parse().unwrap())
                .collect();
            f[0] < n && f[1] < n
        })
        .map(|l| format!("{l}\n"))
        .collect();
    Some(Seed {
        files: vec![
            ("m.cnode".into(), cnode.into()),
            ("m.cedge".into(), cedge.into()),
        ],
    })
}

fn sstd_of(net: &RoadNetwork) -> Seed {
    let tmp = Scratch::new("mut-sstd-seed");
    tdroute_common::save::write_sstd(net, &tmp.path("s")).unwrap();
    Seed {
        files: vec![
            (
                "m.cnode".into(),
                std::fs::read(tmp.path("s.cnode")).unwrap(),
            ),
            (
                "m.cedge".into(),
                std::fs::read(tmp.path("s.cedge")).unwrap(),
            ),
        ],
    }
}

/// `net` as DIMACS `.gr` (decimetre weights) and, for a lon/lat network, `.co`.
fn dimacs_of(net: &RoadNetwork) -> Seed {
    let mut gr = format!(
        "c from {}\np sp {} {}\n",
        net.name(),
        net.n_nodes(),
        net.n_arcs()
    );
    for a in 0..net.n_arcs() {
        let w = (net.length_m(a) * 10.0).round() as u64;
        gr += &format!("a {} {} {w}\n", net.tail(a) + 1, net.head(a) + 1);
    }
    let mut files = vec![("m.gr".to_string(), gr.into_bytes())];
    if net.coord_system() == tdroute_common::CoordSystem::LonLat {
        let mut co = format!("p aux sp co {}\n", net.n_nodes());
        for u in 0..net.n_nodes() as u32 {
            let c = net.coord(u);
            co += &format!(
                "v {} {} {}\n",
                u + 1,
                (c.x * 1e6).round(),
                (c.y * 1e6).round()
            );
        }
        files.push(("m.co".into(), co.into_bytes()));
    }
    Seed { files }
}

/// Runs the proptest over `seeds`, calling `exercise(case_dir)` after writing each case.
fn mutate(
    tag: &str,
    salt: u8,
    seeds: Vec<Seed>,
    exercise: impl Fn(&Path) -> Result<(), TestCaseError>,
) {
    let scratch = Scratch::new(tag);
    let dir = scratch.dir().to_path_buf();
    let strategy = (
        0..seeds.len(),
        0..4usize,
        proptest::collection::vec(edit(), 1..4),
    );
    runner(salt)
        .run(&strategy, |(seed, target, edits)| {
            for e in std::fs::read_dir(&dir).unwrap() {
                let _ = std::fs::remove_file(e.unwrap().path());
            }
            write_case(&dir, &seeds[seed], target, &edits);
            exercise(&dir)
        })
        .unwrap();
}

#[test]
fn mutated_sstd_files_never_crash_hang_or_exhaust_memory() {
    let mut seeds = vec![sstd_of(&small())];
    seeds.extend(sstd_excerpt("OL", 150));
    seeds.extend(sstd_excerpt("cal", 150));
    mutate("mut-sstd", 1, seeds, |dir| {
        predict_then_route(&format!("sstd:{}", dir.join("m").display()), None, dir)
    });
}

#[test]
fn mutated_dimacs_files_never_crash_hang_or_exhaust_memory() {
    let mut seeds = vec![dimacs_of(&small())];
    if let Some(cal) = sstd_excerpt("cal", 150) {
        // Real lon/lat topology (a corner of cal), written as DIMACS with coordinates.
        let d = Scratch::new("mut-dimacs-seed");
        for (name, content) in &cal.files {
            std::fs::write(d.path(name), content).unwrap();
        }
        let net =
            tdroute_common::load::sstd::load(&d.path("m"), &CategoryTable::default()).unwrap();
        seeds.push(dimacs_of(&net));
    }
    mutate("mut-dimacs", 2, seeds, |dir| {
        predict_then_route(&format!("dimacs:{}", dir.join("m").display()), None, dir)
    });
}

#[test]
fn mutated_profile_csvs_never_crash_hang_or_exhaust_memory() {
    let table4 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/profiles/table4.csv");
    // Table 4 of the paper (several breakpoints per arc), and a ring with one breakpoint per
    // arc, where a single edited row still makes a complete arc.
    let mut ring = String::from("from,to,time,travel_time\n");
    for u in 0..12 {
        let v = (u + 1) % 12;
        ring += &format!("{u},{v},0,{}\n{v},{u},0,{}\n", 5 + u, 7 + u);
    }
    let seeds = vec![
        Seed {
            files: vec![("m.csv".into(), std::fs::read(table4).unwrap())],
        },
        Seed {
            files: vec![("m.csv".into(), ring.into_bytes())],
        },
    ];
    mutate("mut-profile", 3, seeds, |dir| {
        let p = dir.join("m.csv");
        let p = p.to_str().unwrap();
        for to in ["9", "4"] {
            let o = run(
                ROUTER,
                &["route", "--profile", p, "--from", "0", "--to", to],
                dir,
            );
            check(&o, &[0, 1, 2], "route --profile")?;
        }
        Ok(())
    });
}

#[test]
fn mutated_configs_never_crash_hang_or_exhaust_memory() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/CONFIG.md"))
            .unwrap();
    let start = doc.find("```toml\n").expect("CONFIG.md has a toml example") + 8;
    let example = &doc[start..start + doc[start..].find("```").unwrap()];
    let every_key = "alpha = 0.1\nbeta = 0.35\ndt_s = 1.0\nspeed_law = \"continuous\"\n\
        turn_transform = \"greenshields\"\njam_weight = 0.05\nexit_weight = 1.0\n\
        open_nodes = [0, 1, 2]\n[inflow]\ninitial_mean = 2.0\nsigma = 1.0\nperiod_s = 60.0\n\
        max_count = 5\n[[vehicle]]\nname = \"car\"\nshare = 0.85\nthickness_m = 1.8\n\
        length_m = 7.5\nmax_speed_kmh = 130.0\n[classify]\nhighway_min_length_m = 2000.0\n\
        arterial_min_length_m = 500.0\n[[category]]\nname = \"highway\"\nfree_flow_kmh = 100.0\n\
        jam_kmh = 10.0\nlanes = 2\nlane_width_m = 3.5\n[[category]]\nname = \"arterial\"\n\
        free_flow_kmh = 60.0\njam_kmh = 7.0\n[[category]]\nname = \"local\"\n\
        free_flow_kmh = 40.0\njam_kmh = 5.0\n";
    let seeds = vec![
        Seed {
            files: vec![("m.toml".into(), example.as_bytes().to_vec())],
        },
        Seed {
            files: vec![("m.toml".into(), every_key.as_bytes().to_vec())],
        },
    ];
    mutate("mut-config", 4, seeds, |dir| {
        predict_then_route("builtin:small", Some(&dir.join("m.toml")), dir)
    });
}

/// One edit of a snapshot file (binary): a header field or payload value set to an extreme,
/// a byte changed, the file cut or extended; `reseal` recomputes the checksum afterwards so the
/// content checks behind it are reached too.
#[derive(Debug, Clone)]
enum BinEdit {
    U32 {
        field: usize,
        value: usize,
    },
    /// Both size fields at once (n_slots, n_arcs), so their product reaches the extremes.
    Sizes {
        slots: usize,
        arcs: usize,
    },
    F64 {
        field: usize,
        value: usize,
    },
    Payload {
        index: usize,
        value: usize,
    },
    Byte {
        pos: usize,
        byte: u8,
    },
    Truncate {
        pos: usize,
    },
    Append {
        len: usize,
    },
}

const U32_FIELDS: &[usize] = &[
    std::mem::offset_of!(SnapshotHeader, version),
    std::mem::offset_of!(SnapshotHeader, header_size),
    std::mem::offset_of!(SnapshotHeader, n_slots),
    std::mem::offset_of!(SnapshotHeader, n_arcs),
    std::mem::offset_of!(SnapshotHeader, flags),
];
const U32_VALUES: &[u32] = &[0, 1, 2, 3, 87, 88, 89, 128, 1 << 31, u32::MAX - 1, u32::MAX];
const F64_FIELDS: &[usize] = &[
    std::mem::offset_of!(SnapshotHeader, t0_s),
    std::mem::offset_of!(SnapshotHeader, slot_s),
];
const F64_VALUES: &[f64] = &[
    0.0,
    -0.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    1e-300,
    5e-324,
    86_400.0,
    1e12,
    f64::MAX,
];
const F32_VALUES: &[f32] = &[0.0, -1.0, f32::NAN, f32::INFINITY, 1e-45, 3.4e38, 1e30];

fn bin_edit() -> impl Strategy<Value = BinEdit> {
    prop_oneof![
        3 => (0..U32_FIELDS.len(), 0..U32_VALUES.len()).prop_map(|(field, value)| BinEdit::U32 { field, value }),
        2 => (0..U32_VALUES.len(), 0..U32_VALUES.len()).prop_map(|(slots, arcs)| BinEdit::Sizes { slots, arcs }),
        3 => (0..F64_FIELDS.len(), 0..F64_VALUES.len()).prop_map(|(field, value)| BinEdit::F64 { field, value }),
        2 => (any::<usize>(), 0..F32_VALUES.len()).prop_map(|(index, value)| BinEdit::Payload { index, value }),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(pos, byte)| BinEdit::Byte { pos, byte }),
        1 => any::<usize>().prop_map(|pos| BinEdit::Truncate { pos }),
        1 => (1..64usize).prop_map(|len| BinEdit::Append { len }),
    ]
}

fn apply_bin(b: &mut Vec<u8>, e: &BinEdit) {
    let n = b.len();
    match *e {
        BinEdit::U32 { field, value } if n >= 128 => {
            let at = U32_FIELDS[field];
            b[at..at + 4].copy_from_slice(&U32_VALUES[value].to_le_bytes());
        }
        BinEdit::Sizes { slots, arcs } if n >= 128 => {
            let at = std::mem::offset_of!(SnapshotHeader, n_slots);
            b[at..at + 4].copy_from_slice(&U32_VALUES[slots].to_le_bytes());
            let at = std::mem::offset_of!(SnapshotHeader, n_arcs);
            b[at..at + 4].copy_from_slice(&U32_VALUES[arcs].to_le_bytes());
        }
        BinEdit::F64 { field, value } if n >= 128 => {
            let at = F64_FIELDS[field];
            let v = F64_VALUES[value];
            b[at..at + 8].copy_from_slice(&v.to_le_bytes());
        }
        BinEdit::Payload { index, value } if n >= 132 => {
            let at = 128 + 4 * (index % ((n - 128) / 4));
            b[at..at + 4].copy_from_slice(&F32_VALUES[value].to_le_bytes());
        }
        BinEdit::Byte { pos, byte } if n > 0 => b[pos % n] = byte,
        BinEdit::Truncate { pos } => b.truncate(pos % (n + 1)),
        BinEdit::Append { len } => b.extend(std::iter::repeat_n(0x41, len)),
        _ => {}
    }
}

/// Recomputes the checksums (the block checksums from the values, the header's over the
/// summaries) but keeps the published minima and last values as they are, when the bytes parse
/// as a snapshot of the announced size: a mutated value or summary then gets past the checksums
/// and meets the summary checks, the read rule and the block checks.
fn reseal(b: &mut [u8]) {
    let Ok(mut s) = tdroute_common::Snapshot::from_bytes(b) else {
        return;
    };
    s.seal_keeping_summaries();
    let sealed = s.to_bytes();
    if sealed.len() == b.len() {
        b.copy_from_slice(&sealed);
    }
}

#[test]
fn mutated_snapshot_files_never_crash_hang_or_exhaust_memory() {
    let scratch = Scratch::new("mut-snapshot");
    let dir = scratch.dir().to_path_buf();
    let good = small_snapshot(PREDICTOR, &dir, "good.snap", 3);
    let seed = std::fs::read(&good).unwrap();
    assert_eq!(
        small().n_arcs(),
        88,
        "U32_VALUES holds the arc count of builtin:small"
    );
    let m = dir.join("m.snap");
    let strategy = (
        proptest::collection::vec(bin_edit(), 1..4),
        any::<bool>(),
        any::<bool>(),
    );
    runner(5)
        .run(&strategy, |(edits, resealed, with_router)| {
            let mut b = seed.clone();
            for e in &edits {
                apply_bin(&mut b, e);
            }
            if resealed {
                reseal(&mut b);
            }
            std::fs::write(&m, &b).unwrap();
            let ms = m.to_str().unwrap();
            let o = if with_router {
                run(
                    ROUTER,
                    &[
                        "route",
                        "--network",
                        "builtin:small",
                        "--snapshot",
                        ms,
                        "--from",
                        "0",
                        "--to",
                        "12",
                    ],
                    &dir,
                )
            } else {
                run(
                    PREDICTOR,
                    &["inspect", ms, "--network", "builtin:small"],
                    &dir,
                )
            };
            check(
                &o,
                &[0, 1, 2],
                if with_router { "route" } else { "inspect" },
            )
        })
        .unwrap();
}
