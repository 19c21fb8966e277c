//! The `tdroute-router route` binary on the paper's Table 4 profile: JSON fields, human output,
//! batch mode, and every exit code (0 route, 1 unreachable, 2 bad input).

use std::path::PathBuf;
use std::process::Output;

use serde_json::Value;
use tdroute_common::{load::builtin, CategoryTable, Snapshot};
use tdroute_test_support::{self as support, code, stderr, stdout, Scratch};

fn table4() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/profiles/table4.csv")
        .display()
        .to_string()
}

fn run(args: &[&str]) -> Output {
    support::run(env!("CARGO_BIN_EXE_tdroute-router"), args)
}

#[test]
fn json_route_has_the_contract_fields() {
    let p = table4();
    let o = run(&[
        "route",
        "--profile",
        &p,
        "--from",
        "0",
        "--to",
        "9",
        "--mode",
        "paper",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["mode"], "paper");
    assert_eq!(v["from"], 0);
    assert_eq!(v["to"], 9);
    assert_eq!(v["depart"], 0.0);
    assert_eq!(v["arrival"], 36.0);
    assert_eq!(v["travel_time"], 36.0);
    assert_eq!(v["path"], serde_json::json!([0, 1, 3, 7, 9]));
    assert_eq!(v["arcs"].as_array().unwrap().len(), 4);

    let o = run(&[
        "route",
        "--profile",
        &p,
        "--from",
        "0",
        "--to",
        "9",
        "--mode",
        "static",
        "--json",
    ]);
    assert_eq!(code(&o), 0);
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["planned_travel_time"], 43.0);
    let (arr, tt) = (
        v["arrival"].as_f64().unwrap(),
        v["travel_time"].as_f64().unwrap(),
    );
    assert_eq!(arr, tt); // departs at 0
    assert_ne!(
        arr, 43.0,
        "static reports the realized (fifo-driven) time, not the planned one"
    );

    // Default mode is fifo; a later departure is honoured.
    let o = run(&[
        "route",
        "--profile",
        &p,
        "--from",
        "0",
        "--to",
        "9",
        "--depart",
        "3.5",
        "--json",
    ]);
    assert_eq!(code(&o), 0);
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["mode"], "fifo");
    assert_eq!(v["depart"], 3.5);
    assert!(v.get("planned_travel_time").is_none());
}

#[test]
fn human_output_is_a_short_summary() {
    let o = run(&[
        "route",
        "--profile",
        &table4(),
        "--from",
        "0",
        "--to",
        "9",
        "--mode",
        "paper",
    ]);
    assert_eq!(code(&o), 0);
    let out = stdout(&o);
    assert!(out.contains("paper route 0 -> 9"), "{out}");
    assert!(out.contains("arrive 36.000 s"), "{out}");
    assert!(out.contains("path: 0 1 3 7 9"), "{out}");
    assert!(out.lines().count() <= 3);
}

#[test]
fn unreachable_target_exits_1_with_a_message() {
    // Node 9 is the sink of Table 4: nothing leaves it.
    let o = run(&["route", "--profile", &table4(), "--from", "9", "--to", "0"]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("unreachable"), "{}", stderr(&o));
    let o = run(&[
        "route",
        "--profile",
        &table4(),
        "--from",
        "9",
        "--to",
        "0",
        "--json",
    ]);
    assert_eq!(code(&o), 1);
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(v["error"].as_str().unwrap().contains("unreachable"));
    // The same words as on stderr and in a batch line.
    assert_eq!(
        format!("error: {}\n", v["error"].as_str().unwrap()),
        stderr(&o)
    );
    assert_eq!(
        v["error"], "no route: node 0 is unreachable from node 9",
        "{v}"
    );
}

#[test]
fn bad_input_exits_2() {
    let p = table4();
    // Unknown node.
    let o = run(&["route", "--profile", &p, "--from", "0", "--to", "99"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("unknown node 99"), "{}", stderr(&o));
    // clap: bad mode, missing source, both sources.
    for args in [
        vec![
            "route",
            "--profile",
            &p,
            "--from",
            "0",
            "--to",
            "9",
            "--mode",
            "fast",
        ],
        vec!["route", "--from", "0", "--to", "9"],
        vec![
            "route",
            "--profile",
            &p,
            "--network",
            "builtin",
            "--from",
            "0",
            "--to",
            "9",
        ],
        vec!["route", "--profile", &p, "--from", "0"],
        vec!["route", "--profile", &p, "--queries", &p, "--depart", "3"],
    ] {
        assert_eq!(code(&run(&args)), 2, "{args:?}");
    }
    // Missing and malformed profile files name the file (and line).
    let o = run(&[
        "route",
        "--profile",
        "/nonexistent/t4.csv",
        "--from",
        "0",
        "--to",
        "1",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("/nonexistent/t4.csv"));
    let s = Scratch::new("bad");
    let bad = s.file("bad.csv", "from,to,time,travel_time\n0,1,0,8\n0,1,x,3\n");
    let o = run(&["route", "--profile", &bad, "--from", "0", "--to", "1"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("bad.csv:3"), "{}", stderr(&o));
}

#[test]
fn network_and_snapshot_files_are_validated() {
    let s = Scratch::new("snap");
    let net = builtin::load("small", &CategoryTable::default()).unwrap();
    let good = Snapshot::free_flow(&net, 4, 60.0);
    good.write_file(&s.path("good.snap")).unwrap();
    let g = s.path("good.snap").display().to_string();
    let o = run(&[
        "route",
        "--network",
        "builtin:small",
        "--snapshot",
        &g,
        "--from",
        "0",
        "--to",
        "7",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["path"][0], 0);
    // Snapshot of another network: refused by validation.
    let city = builtin::load("city", &CategoryTable::default()).unwrap();
    Snapshot::free_flow(&city, 4, 60.0)
        .write_file(&s.path("city.snap"))
        .unwrap();
    let c = s.path("city.snap").display().to_string();
    let o = run(&[
        "route",
        "--network",
        "builtin:small",
        "--snapshot",
        &c,
        "--from",
        "0",
        "--to",
        "7",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("another network"), "{}", stderr(&o));
    // A corrupted payload: checksum.
    let mut bytes = std::fs::read(s.path("good.snap")).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    std::fs::write(s.path("bad.snap"), bytes).unwrap();
    let b = s.path("bad.snap").display().to_string();
    let o = run(&[
        "route",
        "--network",
        "builtin:small",
        "--snapshot",
        &b,
        "--from",
        "0",
        "--to",
        "7",
    ]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("checksum"), "{}", stderr(&o));
    // --network without --snapshot is a usage error.
    assert_eq!(
        code(&run(&[
            "route",
            "--network",
            "builtin:small",
            "--from",
            "0",
            "--to",
            "7"
        ])),
        2
    );
}

fn batch(s: &Scratch, text: &str) -> (i32, Vec<Value>) {
    let q = s.file("q.csv", text);
    let o = run(&[
        "route",
        "--profile",
        &table4(),
        "--queries",
        &q,
        "--mode",
        "paper",
    ]);
    let lines = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (code(&o), lines)
}

#[test]
fn batch_prints_one_object_per_line_and_goes_on() {
    let s = Scratch::new("batch");
    let (c, v) = batch(&s, "from,to,depart\n0,9,0\n9,0,0\n0,x,1\n0,99,0\n\n1,9,8\n");
    assert_eq!(
        c, 2,
        "a malformed line or unknown node makes the batch exit 2"
    );
    assert_eq!(v.len(), 5);
    assert_eq!(v[0]["arrival"], 36.0);
    assert!(v[1]["error"].as_str().unwrap().contains("unreachable"));
    assert!(
        v[2]["error"].as_str().unwrap().contains("q.csv:4"),
        "{}",
        v[2]
    );
    assert!(v[3]["error"].as_str().unwrap().contains("unknown node 99"));
    assert_eq!(v[4]["from"], 1);
    assert!(v[4]["arrival"].as_f64().unwrap() > 8.0);
    // Only unreachable problems: exit 1; all good (no header): exit 0.
    assert_eq!(batch(&s, "0,9,0\n9,0,0\n").0, 1);
    let (c, v) = batch(&s, "0,9,0\n0,3,0\n");
    assert_eq!((c, v.len()), (0, 2));
    for key in [
        "mode",
        "from",
        "to",
        "depart",
        "arrival",
        "travel_time",
        "path",
    ] {
        assert!(v[1].get(key).is_some(), "{key}");
    }
}

/// A header names the columns in any order; one it cannot read stops the batch before any
/// output; an end form the network cannot resolve (positions on planar coordinates, OSM ids
/// on a network without them) is refused per line, naming the column.
#[test]
fn batch_headers_choose_the_columns_and_bad_ones_exit_2_before_any_output() {
    let s = Scratch::new("batch-header");
    let (c, v) = batch(&s, "depart,to,from\n0,9,0\n");
    assert_eq!(c, 0);
    assert_eq!(
        (v[0]["from"].as_u64(), v[0]["to"].as_u64()),
        (Some(0), Some(9))
    );
    assert_eq!(v[0]["arrival"], 36.0, "the same answer as from,to,depart");
    for (header, says) in [
        ("from,to,when", "unknown column 'when'"),
        ("from,to", "depart is missing"),
        ("from,from_osm,to,depart", "from end needs exactly one"),
        ("from,to_lat,depart", "to end needs exactly one"),
        ("from,to,depart,to", "given twice"),
    ] {
        let q = s.file("h.csv", &format!("{header}\n0,9,0\n"));
        let o = run(&["route", "--profile", &table4(), "--queries", &q]);
        assert_eq!(code(&o), 2, "{header}");
        assert_eq!(stdout(&o), "", "{header}: nothing printed");
        let e = stderr(&o);
        assert!(e.contains("h.csv:1") && e.contains(says), "{header}: {e}");
    }
    let q = s.file(
        "forms.csv",
        "from_lat,from_lon,to,depart\n1,2,9,0\n\nfrom_osm,to,depart\n",
    );
    let o = run(&["route", "--profile", &table4(), "--queries", &q]);
    assert_eq!(code(&o), 2);
    let e = stderr(&o);
    assert!(
        e.contains("forms.csv:2: fields from_lat,from_lon 1,2") && e.contains("planar"),
        "{e}"
    );
    let q = s.file("osm.csv", "from_osm,to,depart\n5,9,0\n0,9,x\n");
    let o = run(&["route", "--profile", &table4(), "--queries", &q]);
    let e = stderr(&o);
    assert!(
        e.contains("osm.csv:2: field from_osm 5") && e.contains("no OpenStreetMap ids"),
        "{e}"
    );
    assert!(e.contains("osm.csv:3: field depart"), "{e}");
    assert_eq!(stdout(&o).lines().count(), 2, "one object per line");
}

#[test]
fn config_gives_the_road_categories_and_bad_ones_exit_2() {
    let s = Scratch::new("config");
    let net = builtin::load("small", &CategoryTable::default()).unwrap();
    Snapshot::free_flow(&net, 4, 60.0)
        .write_file(&s.path("good.snap"))
        .unwrap();
    let g = s.path("good.snap").display().to_string();
    let route = |config: &str| {
        run(&[
            "route",
            "--network",
            "builtin:small",
            "--snapshot",
            &g,
            "--config",
            config,
            "--from",
            "0",
            "--to",
            "7",
            "--json",
        ])
    };
    // The predictor's config file: model keys are left to the predictor, road tables are read.
    let shared = s.file(
        "shared.toml",
        "alpha = 0.2\nbeta = 0.5\n[inflow]\nperiod_s = 60.0\n\
         [[category]]\nname = 'h'\nfree_flow_kmh = 120\njam_kmh = 10\n\
         [[category]]\nname = 'a'\nfree_flow_kmh = 50\njam_kmh = 5\n\
         [[category]]\nname = 'l'\nfree_flow_kmh = 30\njam_kmh = 3\n",
    );
    let o = route(&shared);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["path"][0], 0);
    // A bad category value names the file and the field.
    let bad = s.file(
        "bad.toml",
        "[[category]]\nname = 'h'\nfree_flow_kmh = 50\njam_kmh = 80\n\
         [[category]]\nname = 'a'\nfree_flow_kmh = 50\njam_kmh = 5\n\
         [[category]]\nname = 'l'\nfree_flow_kmh = 30\njam_kmh = 3\n",
    );
    let o = route(&bad);
    assert_eq!(code(&o), 2);
    let e = stderr(&o);
    assert!(e.contains("bad.toml") && e.contains("jam_kmh"), "{e}");
    // A category key the road tables do not know.
    let unknown = s.file(
        "unknown.toml",
        "[[category]]\nname = 'h'\nfree_flow_kmh = 50\njam_kmh = 5\nspeed = 3\n",
    );
    let o = route(&unknown);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("unknown.toml"), "{}", stderr(&o));
    // Missing file.
    let o = route(&s.path("missing.toml").display().to_string());
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("missing.toml"), "{}", stderr(&o));
}

#[test]
fn cancel_and_max_clients_bad_input_exits_2() {
    let net = ["--network", "builtin"];
    // cancel: missing or malformed ids (clap names the option).
    for (args, what) in [
        (vec!["cancel", "--route", "7"], "--client-id"),
        (vec!["cancel", "--client-id", "7"], "--route"),
        (vec!["cancel", "--route", "abc", "--client-id", "7"], "abc"),
        (
            vec!["cancel", "--route", "-1", "--client-id", "7"],
            "--route",
        ),
        (vec!["cancel", "--route", "1", "--client-id", "1e3"], "1e3"),
    ] {
        let o = run(&[&args[..], &net[..]].concat());
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
    let o = run(&[
        "ask",
        "--from",
        "0",
        "--to",
        "1",
        "--client-id",
        "x",
        "--network",
        "builtin",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    // No router on this prefix: exit 3 with the usual message, not a hang.
    let o = run(&[
        "cancel",
        "--network",
        "builtin",
        "--prefix",
        "tdtest/nobody/cancel",
        "--route",
        "1",
        "--client-id",
        "2",
        "--timeout-ms",
        "200",
    ]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("no router answered"), "{}", stderr(&o));
    // run --max-clients out of range, before anything is loaded or created.
    for n in ["0", "257"] {
        let o = run(&["run", "--network", "builtin", "--max-clients", n]);
        assert_eq!(code(&o), 2, "{n}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!(
                "invalid value '{n}' for '--max-clients <N>': expected a number of clients in \
                 1..=256"
            )),
            "{}",
            stderr(&o)
        );
    }
}

/// The documented departure range (1e9 s either side of the snapshot's start, docs/ROUTING.md):
/// at its limits a route is answered like a departure in the same regime nearer the snapshot
/// (past the horizon, before the start); outside it, and for what is not a number, exit 2 with
/// a message naming `--depart`, the value and the range. Batch mode likewise, per line.
#[test]
fn departures_outside_the_range_exit_2() {
    let p = table4();
    let route = |depart: &str| {
        let flag = format!("--depart={depart}");
        run(&[
            "route",
            "--profile",
            &p,
            "--from",
            "0",
            "--to",
            "9",
            &flag,
            "--json",
        ])
    };
    let json = |o: &Output| -> Value { serde_json::from_str(stdout(o).trim()).unwrap() };
    // Table 4 has 17 slots of 2 s from 0: 1e6 is past the horizon, -1e6 before the start.
    for (limit, nearer) in [("1e9", "1e6"), ("-1e9", "-1e6")] {
        let (o, r) = (route(limit), route(nearer));
        assert_eq!((code(&o), code(&r)), (0, 0), "{limit}: {}", stderr(&o));
        let (v, w) = (json(&o), json(&r));
        assert_eq!(v["path"], w["path"], "{limit}");
        let (a, b) = (
            v["travel_time"].as_f64().unwrap(),
            w["travel_time"].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-6, "{limit}: {a} vs {b}");
        assert!(a > 0.0, "{limit}: a real travel time");
    }
    // Beyond what any snapshot accepts, or not a number: refused while the arguments are
    // parsed, as by `ask` and `eval` (tests/tests/bad_input_flags.rs).
    for bad in ["1e16", "1e300", "-1e300", "NaN", "inf", "-inf"] {
        let o = route(bad);
        assert_eq!(code(&o), 2, "{bad}");
        assert!(
            stderr(&o).contains(&format!(
                "invalid value '{bad}' for '--depart <SECONDS>': expected seconds on the \
                 simulation clock in [-1.001e12, 1.001e12]"
            )),
            "{bad}: {}",
            stderr(&o)
        );
    }
    // Outside this snapshot's range: the engine's message, and --json's error object.
    for bad in ["1.0000000000000002e9", "-1.0000000000000002e9", "1e11"] {
        let o = route(bad);
        assert_eq!(code(&o), 2, "{bad}");
        let e = stderr(&o);
        assert!(e.contains("--depart"), "{bad}: {e}");
        assert!(
            e.contains("outside the accepted range [-1000000000, 1000000000] s"),
            "{bad}: {e}"
        );
        // --json still prints one object, with the error.
        assert!(
            json(&o)["error"].as_str().unwrap().contains("--depart"),
            "{bad}"
        );
    }
    let s = Scratch::new("range");
    let (c, v) = batch(&s, "0,9,1e300\n0,9,1e9\n0,9,-1e11\n");
    assert_eq!(c, 2);
    assert_eq!(v.len(), 3);
    // A depart beyond every snapshot is a malformed line (the flag's parser); one beyond this
    // snapshot's range the engine's refusal.
    let e = v[0]["error"].as_str().unwrap();
    assert!(
        e.contains(":1: field depart: expected seconds on the simulation clock in")
            && e.contains("found '1e300'"),
        "{e}"
    );
    let e = v[2]["error"].as_str().unwrap();
    assert!(
        e.contains("field depart") && e.contains("accepted range"),
        "{e}"
    );
    assert_eq!(v[2]["line"], 3);
    assert!(v[1]["travel_time"].as_f64().unwrap() > 0.0);
}

/// `arcs --json` as (header, one object per arc).
fn arcs_json(spec: &str) -> (Value, Vec<Value>) {
    let o = run(&["arcs", "--network", spec, "--json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let mut lines = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect::<Vec<_>>()
        .into_iter();
    let header = lines.next().expect("a header line");
    (header, lines.collect())
}

#[test]
fn the_arc_table_round_trips_to_the_network_in_csr_order() {
    let net = builtin::load("city", &CategoryTable::default()).unwrap();
    let (h, arcs) = arcs_json("builtin:city");
    assert_eq!(h["n_arcs"], net.n_arcs());
    assert_eq!(h["n_nodes"], net.n_nodes());
    assert_eq!(h["network"], net.name());
    assert_eq!(h["service_network"], "city");
    assert_eq!(h["fingerprint"], format!("{:#018x}", net.fingerprint()));
    assert_eq!(arcs.len(), net.n_arcs());
    let mut last_tail = 0;
    for (a, v) in arcs.iter().enumerate() {
        assert_eq!(v["arc"], a, "ids are dense 0..n_arcs in line order");
        let (u, w) = (v["from"].as_u64().unwrap(), v["to"].as_u64().unwrap());
        assert_eq!((u as u32, w as u32), (net.tail(a), net.head(a)), "arc {a}");
        assert!(u >= last_tail, "sorted by tail at arc {a}");
        last_tail = u;
        assert!(net.out_arcs(u as u32).contains(&a));
        assert_eq!(v["length_m"].as_f64().unwrap() as f32, net.length_m(a));
        assert_eq!(
            v["free_flow_s"].as_f64().unwrap() as f32,
            net.free_flow_time_s(a)
        );
        let twin = v["twin"].as_u64().map_or(u32::MAX, |t| t as u32);
        assert_eq!(twin, net.twin(a));
        assert_eq!(v["parallel"], 0, "the city has no parallel roads");
    }
    // The text form: a comment line, the CSV header, then the same arcs.
    let o = run(&["arcs", "--network", "builtin:city"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    let first = lines.next().unwrap();
    assert!(first.starts_with("# network "), "{first}");
    assert!(
        first.contains(&format!("{:#018x}", net.fingerprint())),
        "{first}"
    );
    assert_eq!(
        lines.next(),
        Some("arc,from,to,length_m,category,free_flow_s,twin,parallel")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), net.n_arcs());
    for (a, r) in rows.iter().enumerate() {
        assert_eq!(r[0].parse::<usize>().unwrap(), a);
        assert_eq!(r[1].parse::<u32>().unwrap(), net.tail(a));
        assert_eq!(r[2].parse::<u32>().unwrap(), net.head(a));
        assert_eq!(r[3].parse::<f32>().unwrap(), net.length_m(a));
        assert_eq!(r[4], arcs[a]["category"]);
    }
}

#[test]
fn parallel_arcs_get_ranks_in_input_order() {
    let s = Scratch::new("arcs-parallel");
    // Two parallel arcs 1 -> 2 (the second longer), one 2 -> 1, one 2 -> 3; nodes from 1.
    s.file(
        "par.gr",
        "p sp 3 4\na 1 2 100\na 2 3 70\na 1 2 300\na 2 1 100\n",
    );
    let spec = format!("dimacs:{}", s.path("par").display());
    let (h, arcs) = arcs_json(&spec);
    assert_eq!(h["n_arcs"], 4);
    let key = |v: &Value| (v["from"].as_u64().unwrap(), v["to"].as_u64().unwrap());
    let parallel: Vec<&Value> = arcs.iter().filter(|v| key(v) == (0, 1)).collect();
    assert_eq!(parallel.len(), 2, "{arcs:?}");
    assert_eq!(
        (&parallel[0]["parallel"], &parallel[1]["parallel"]),
        (&0.into(), &1.into())
    );
    // Ids by tail, then input order: the 10 m arc (read first) has the smaller id.
    assert!(parallel[0]["arc"].as_u64() < parallel[1]["arc"].as_u64());
    assert_eq!(parallel[0]["length_m"], 10.0);
    assert_eq!(parallel[1]["length_m"], 30.0);
    // Node 1's arcs come after node 0's: 1 -> 2 was read before 1 -> 0.
    let tail1: Vec<(u64, u64)> = arcs.iter().map(key).filter(|k| k.0 == 1).collect();
    assert_eq!(tail1, vec![(1, 2), (1, 0)]);
}

#[test]
fn arcs_bad_input_exits_2() {
    let s = Scratch::new("arcs-bad");
    let bad = s.file("bad.gr", "p sp 2 1\na 1 7 10\n");
    let bad = format!("dimacs:{}", bad.trim_end_matches(".gr"));
    for (args, what) in [
        (vec!["arcs"], "--network"),
        (vec!["arcs", "--network", "nonsense:x"], "nonsense"),
        (
            vec!["arcs", "--network", "sstd:/nonexistent/x"],
            "/nonexistent/x",
        ),
        (vec!["arcs", "--network", &bad], "bad.gr:2"),
        (
            vec![
                "arcs",
                "--network",
                "builtin",
                "--config",
                "/nonexistent/c.toml",
            ],
            "c.toml",
        ),
        (vec!["arcs", "--network", "builtin", "--jsn"], "--jsn"),
    ] {
        let o = run(&args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).is_empty(), "{args:?}: nothing on stdout");
    }
}

#[test]
fn the_arc_table_of_oldenburg_tells_its_parallel_roads_apart() {
    let Some(prefix) = tdroute_common::data::require("tpq-road-networks/OL", ".cnode") else {
        return;
    };
    let spec = format!("sstd:{}", prefix.display());
    let net = tdroute_common::load::sstd::load(&prefix, &CategoryTable::default()).unwrap();
    let (h, arcs) = arcs_json(&spec);
    assert_eq!(h["fingerprint"], format!("{:#018x}", net.fingerprint()));
    assert_eq!(arcs.len(), net.n_arcs());
    let mut keys = std::collections::HashSet::new();
    for (a, v) in arcs.iter().enumerate() {
        assert_eq!(v["arc"], a);
        assert_eq!(
            (
                v["from"].as_u64().unwrap() as u32,
                v["to"].as_u64().unwrap() as u32
            ),
            (net.tail(a), net.head(a))
        );
        assert!(
            keys.insert((v["from"].clone(), v["to"].clone(), v["parallel"].clone())),
            "(from, to, parallel) is unique: {v}"
        );
    }
    // NETWORKS.md: OL has 6 parallel edges, two arcs each.
    let extra = arcs.iter().filter(|v| v["parallel"] != 0).count();
    assert_eq!(extra, 12);
}
