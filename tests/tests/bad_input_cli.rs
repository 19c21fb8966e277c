//! The careless-user inputs against both binaries, each under a memory limit: a count
//! or id a file cannot back, a length that overflows `f32`, a flag value echoed as typed, a
//! config that does not suit a built-in network. Each exits 2 at once with `FILE:LINE` (or the
//! flag, or the config file) instead of aborting, hanging or failing later as an internal error.

use std::time::Duration;

use tdroute_test_support::{run_limited, small_snapshot, Outcome, Scratch, MEMORY_LIMIT};

const ROUTER: &str = env!("CARGO_BIN_EXE_td-router");
const PREDICTOR: &str = env!("CARGO_BIN_EXE_td-predictor");
const WALL: Duration = Duration::from_secs(30);

fn run(bin: &str, args: &[&str], dir: &Scratch) -> Outcome {
    run_limited(bin, args, dir.dir(), MEMORY_LIMIT, WALL)
}

/// Exit 2, quickly, with `needle` on stderr and none of the failure signs.
fn refused(o: &Outcome, needle: &str) {
    o.clean(&[2]).unwrap();
    assert!(
        o.stderr.contains(needle),
        "expected {needle:?} in {}",
        o.stderr
    );
    assert!(o.elapsed < Duration::from_secs(10), "took {:?}", o.elapsed);
}

/// A valid snapshot of builtin:small, for the commands that need one.
fn small(dir: &Scratch) -> String {
    small_snapshot(PREDICTOR, dir.dir(), "small.snap", 2)
        .to_str()
        .unwrap()
        .to_string()
}

/// Makes a FIFO at `p` (with the `mkfifo` tool: no unsafe code here).
fn mkfifo(p: &std::path::Path) {
    let o = tdroute_test_support::run("mkfifo", &[p]);
    assert!(o.status.success(), "mkfifo {}: {o:?}", p.display());
}

#[test]
fn dimacs_node_count_the_file_cannot_back_exits_2_from_route_and_predict() {
    let dir = Scratch::new("bad-input-dimacs");
    let gr = dir.path("h.gr");
    std::fs::write(&gr, "p sp 4000000000 2\na 1 2 10\na 2 1 10\n").unwrap();
    let spec = format!("dimacs:{}", dir.path("h").display());
    let snap = small(&dir);
    let want = format!("{}:1: field n: 4000000000 nodes", gr.display());
    let o = run(
        ROUTER,
        &[
            "route",
            "--network",
            &spec,
            "--snapshot",
            &snap,
            "--from",
            "0",
            "--to",
            "1",
        ],
        &dir,
    );
    refused(&o, &want);
    let out = dir.path("x.snap");
    let o = run(
        PREDICTOR,
        &[
            "predict",
            "--network",
            &spec,
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    refused(&o, &want);
    assert!(!out.exists());
}

#[test]
fn profile_node_id_the_file_cannot_back_exits_2() {
    let dir = Scratch::new("bad-input-profile");
    let p = dir.path("p.csv");
    std::fs::write(&p, "from,to,time,travel_time\n0,1,0,5\n1,4000000000,0,5\n").unwrap();
    let o = run(
        ROUTER,
        &[
            "route",
            "--profile",
            p.to_str().unwrap(),
            "--from",
            "0",
            "--to",
            "1",
        ],
        &dir,
    );
    refused(&o, &format!("{}:3: node id 4000000000", p.display()));
}

#[test]
fn sstd_length_infinite_in_f32_is_refused_by_the_loader_not_by_snapshot_validation() {
    let dir = Scratch::new("bad-input-sstd");
    std::fs::write(dir.path("n.cnode"), "0 200 0\n1 300 0\n2 400 0\n").unwrap();
    std::fs::write(dir.path("n.cedge"), "0 0 1 100\n1 1 2 1e39\n").unwrap();
    let spec = format!("sstd:{}", dir.path("n").display());
    let out = dir.path("x.snap");
    let o = run(
        PREDICTOR,
        &[
            "predict",
            "--network",
            &spec,
            "--vehicles",
            "10",
            "--slots",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    refused(
        &o,
        &format!(
            "{}:2: field L2Distance: '1e39' x 1 m per unit",
            dir.path("n.cedge").display()
        ),
    );
}

#[test]
fn router_flags_echo_the_value_as_typed() {
    let dir = Scratch::new("bad-input-router-flags");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--deadline-ms=-1"],
            "invalid value '-1' for '--deadline-ms <D>': expected a positive number of \
             milliseconds in (0, 60000]",
        ),
        (&["--deadline-ms", "1e300"], "'1e300' for '--deadline-ms"),
        (&["--deadline-ms", "NaN"], "'NaN' for '--deadline-ms"),
        (&["--deadline-ms", "0"], "'0' for '--deadline-ms"),
        (
            &["--period", "1e300"],
            "invalid value '1e300' for '--period <S>': expected a number of seconds in \
             [0.001, 3600]",
        ),
        (&["--period", "1e-300"], "'1e-300' for '--period"),
    ];
    for (extra, needle) in cases {
        let mut args = vec![
            "run",
            "--network",
            "builtin:small",
            "--prefix",
            "tdbad/never",
        ];
        args.extend_from_slice(extra);
        let o = run(ROUTER, &args, &dir);
        refused(&o, needle);
        assert!(!o.stderr.contains("-0.001"), "{}", o.stderr);
    }
}

#[test]
fn one_category_on_a_builtin_network_names_the_config_file_in_every_command() {
    let dir = Scratch::new("bad-input-cats");
    let cfg = dir.path("one.toml");
    std::fs::write(
        &cfg,
        "[[category]]\nname = 'a'\nfree_flow_kmh = 50\njam_kmh = 5\n",
    )
    .unwrap();
    let c = cfg.to_str().unwrap();
    let snap = small(&dir);
    let want = format!(
        "error: {c}: [[category]]: built-in networks use categories 0 (highway), 1 (arterial) \
         and 2 (local): expected at least 3, found 1"
    );
    let out = dir.path("x.snap");
    let runs: [(&str, Vec<&str>); 3] = [
        (
            PREDICTOR,
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--config",
                c,
                "--out",
                out.to_str().unwrap(),
            ],
        ),
        (
            ROUTER,
            vec![
                "route",
                "--network",
                "builtin:small",
                "--snapshot",
                &snap,
                "--config",
                c,
                "--from",
                "0",
                "--to",
                "1",
            ],
        ),
        (
            ROUTER,
            vec![
                "run",
                "--network",
                "builtin:small",
                "--config",
                c,
                "--prefix",
                "tdbad/never",
            ],
        ),
    ];
    for (bin, args) in runs {
        let o = run(bin, &args, &dir);
        refused(&o, &want);
        assert!(o.stderr.starts_with(&want), "{args:?}: {}", o.stderr);
    }
}

/// `/dev/zero` never ends and a FIFO has no length: a snapshot or profile read from either is
/// refused from its header or its kind, not read until memory runs out.
#[test]
fn endless_and_special_input_files_are_refused_without_reading_them_whole() {
    let dir = Scratch::new("bad-input-special");
    let route_snap = |snap: &str| {
        run(
            ROUTER,
            &[
                "route",
                "--network",
                "builtin:small",
                "--snapshot",
                snap,
                "--from",
                "0",
                "--to",
                "1",
            ],
            &dir,
        )
    };
    refused(
        &route_snap("/dev/zero"),
        "/dev/zero: not a snapshot: magic 0x0000000000000000, expected 0x544452534e415000",
    );
    refused(
        &run(PREDICTOR, &["inspect", "/dev/zero"], &dir),
        "/dev/zero: not a snapshot",
    );
    refused(
        &run(
            ROUTER,
            &[
                "route",
                "--profile",
                "/dev/zero",
                "--from",
                "0",
                "--to",
                "1",
            ],
            &dir,
        ),
        "/dev/zero: is a device: expected a file or a pipe",
    );
    // The CSV inputs of route, plot and probe are read as the loaders read theirs.
    let snap = small(&dir);
    for (bin, args) in [
        (
            ROUTER,
            vec![
                "route",
                "--network",
                "builtin:small",
                "--snapshot",
                &snap,
                "--queries",
                "/dev/zero",
            ],
        ),
        (
            ROUTER,
            vec!["plot", "savings", "--pairs-csv", "/dev/zero", "--out", "x"],
        ),
        (
            ROUTER,
            vec![
                "plot",
                "lambda-grid",
                "--summary",
                "/dev/zero",
                "--out",
                "x",
            ],
        ),
        (
            PREDICTOR,
            vec![
                "probe",
                "--network",
                "builtin:small",
                "--pairs-csv",
                "/dev/zero",
            ],
        ),
    ] {
        refused(
            &run(bin, &args, &dir),
            "/dev/zero: is a device: expected a file or a pipe",
        );
    }
    // A FIFO whose header announces 2^32 x 2^32 values, then ends.
    let good = std::fs::read(small(&dir)).unwrap();
    let mut head = good[..128].to_vec();
    let at = std::mem::offset_of!(tdroute_common::SnapshotHeader, n_slots);
    head[at..at + 8].copy_from_slice(&[0xff; 8]);
    let fifo = dir.path("snap.fifo");
    mkfifo(&fifo);
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut body = head;
            body.extend_from_slice(&[0u8; 4096]);
            let _ = std::fs::write(&fifo, body);
        })
    };
    // A regular file one byte longer than its header announces.
    let long = dir.path("long.snap");
    let mut bytes = good.clone();
    bytes.push(0);
    std::fs::write(&long, &bytes).unwrap();
    refused(
        &route_snap(long.to_str().unwrap()),
        &format!(
            "wrong size: {} bytes where the header announces {} (too long)",
            good.len() + 1,
            good.len()
        ),
    );
    let o = route_snap(fifo.to_str().unwrap());
    writer.join().unwrap();
    refused(
        &o,
        "4224 bytes where the header announces 18446744073709551615",
    );
}

/// The CSV readers of `plot` report `FILE:LINE: field F: expected ..., found '...'` like the
/// loaders: 1-based lines, the header is line 1, blank lines counted.
#[test]
fn plot_csv_errors_name_the_file_line_and_field() {
    let dir = Scratch::new("bad-input-plot-csv");
    let bad = dir.path("bad.csv");
    let p = bad.to_str().unwrap();
    std::fs::write(
        &bad,
        "alpha,beta,lambda_fifo,nodes,static_us_p50,paper_us_p50,fifo_us_p50,run\n\
         0.1,0.5,1,10,1,1,1,a\n\nx,0.5,1,20,NaN,1,1,b\n",
    )
    .unwrap();
    let out = dir.path("pic");
    let o = out.to_str().unwrap();
    refused(
        &run(
            ROUTER,
            &["plot", "lambda-grid", "--summary", p, "--out", o],
            &dir,
        ),
        &format!("error: {p}:4: field alpha: expected a finite number, found 'x'"),
    );
    refused(
        &run(
            ROUTER,
            &["plot", "latency", "--summary", p, "--out", o],
            &dir,
        ),
        &format!("error: {p}:4: field static_us_p50: expected a finite number, found 'NaN'"),
    );
    std::fs::write(&bad, "alpha,beta,lambda_fifo\n0.1,0.5\n").unwrap();
    refused(
        &run(
            ROUTER,
            &["plot", "lambda-grid", "--summary", p, "--out", o],
            &dir,
        ),
        &format!("error: {p}:2: expected 3 fields as in the header, found 2"),
    );
    assert_eq!(dir.names(), ["bad.csv"]);
}

/// Every command says `error: ` first (eval, subset, plot and arcs used their own prefix) and
/// writes a node range as `0..=N`.
#[test]
fn every_command_speaks_one_error_style() {
    let dir = Scratch::new("bad-input-style");
    let snap = small(&dir);
    let cases: &[&[&str]] = &[
        &[
            "eval",
            "--network",
            "builtin:small",
            "--snapshot",
            "/nonexistent.snap",
        ],
        &["subset", "--network", "sstd:/nonexistent", "--out", "x"],
        &[
            "plot",
            "savings",
            "--pairs-csv",
            "/nonexistent.csv",
            "--out",
            "x",
        ],
        &["arcs", "--network", "sstd:/nonexistent"],
    ];
    for args in cases {
        let o = run(ROUTER, args, &dir);
        refused(&o, "error: ");
        assert!(o.stderr.starts_with("error: "), "{args:?}: {}", o.stderr);
        assert!(
            !o.stderr.contains("tdroute-router"),
            "{args:?}: {}",
            o.stderr
        );
    }
    let o = run(
        ROUTER,
        &[
            "route",
            "--network",
            "builtin:small",
            "--snapshot",
            &snap,
            "--from",
            "0",
            "--to",
            "29",
        ],
        &dir,
    );
    refused(&o, "error: unknown node 29: the network has nodes 0..=28");
}

/// Counts that size allocations (vehicles, slots x arcs) beyond what memory holds: exit 2 at
/// once naming the counts, never an abort (exit 134), from both commands that simulate (`run`
/// checks `/dev/shm` for the snapshot first, with a message of its own).
#[test]
fn counts_beyond_memory_are_refused_not_aborted() {
    let dir = Scratch::new("bad-input-alloc");
    let out = dir.path("x.snap");
    let o_s = out.to_str().unwrap();
    let prefix = tdroute_test_support::prefix("alloc");
    for (counts, predict_says, run_says) in [
        (
            "--vehicles 1e8 --slots 2",
            "--vehicles 100000000 on 88 arcs x --slots 2 needs about 25.6 GB",
            "more than this process can allocate",
        ),
        (
            "--vehicles 100 --slots 10000000",
            "--vehicles 100 on 88 arcs x --slots 10000000 needs about 14.1 GB",
            "not enough shared memory",
        ),
    ] {
        let counts: Vec<&str> = counts.split(' ').collect();
        let mut args = vec!["predict", "--network", "builtin:small", "--out", o_s];
        args.extend(&counts);
        let o = run(PREDICTOR, &args, &dir);
        refused(&o, predict_says);
        assert!(
            o.stderr.contains("more than this process can allocate"),
            "{}",
            o.stderr
        );
        let mut args = vec!["run", "--network", "builtin:small", "--prefix", &prefix];
        args.extend(&counts);
        refused(&run(PREDICTOR, &args, &dir), run_says);
    }
    assert!(!out.exists());
}

/// `tdroute-router run --capacity N` allocates N route slots at start: a capacity that memory
/// cannot hold exits 2 at once, never 134.
#[test]
fn a_route_capacity_beyond_memory_is_refused_not_aborted() {
    let dir = Scratch::new("bad-input-capacity");
    let prefix = tdroute_test_support::prefix("capacity");
    let o = run(
        ROUTER,
        &[
            "run",
            "--network",
            "builtin:small",
            "--prefix",
            &prefix,
            "--capacity",
            "1048576",
        ],
        &dir,
    );
    refused(
        &o,
        "error: --capacity 1048576 on 29 nodes needs about 51.8 GB of memory",
    );
}
