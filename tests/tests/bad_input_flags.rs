//! Every numeric flag of every command of both binaries, at its extremes (0, -1, NaN, inf,
//! 1e300, u32::MAX + 1, one past its documented end): refused while the arguments are parsed,
//! exit 2 within moments, with clap's message echoing the value exactly as typed and the range
//! that was expected (docs/CLI.md, "Limits"), and nothing written.
//!
//! The table is (binary, command line without the flag, flag, values refused). The values are
//! given as `--flag=VALUE`, so a negative number is always read as the flag's value.

use std::time::Duration;

use tdroute_test_support::{run_limited, Outcome, Scratch, MEMORY_LIMIT};

const ROUTER: &str = env!("CARGO_BIN_EXE_td-router");
const PREDICTOR: &str = env!("CARGO_BIN_EXE_td-predictor");

/// The extremes every numeric flag refuses: not numbers, or beyond every documented range (an
/// integer flag refuses them as not whole numbers in range).
const NON_FINITE: &[&str] = &["NaN", "nan", "inf", "-inf", "1e300", "-1e300"];

// Command lines the flag under test is added to (split at spaces); they name files that do
// not exist: a refused flag must stop the command before anything is read or written.
const ROUTE: &str = "route --network builtin:small --snapshot never.snap";
const ROUTE_FT: &str = "route --network builtin:small --snapshot never.snap --from 0 --to 1";
const ASK: &str = "ask --network builtin:small --prefix tdbad/never --from 0 --to 1";
const ASK_TO: &str = "ask --network builtin:small --prefix tdbad/never --to 1";
const TRACK: &str = "ask --network builtin:small --prefix tdbad/never --from 0 --to 1 --track";
const CANCEL: &str = "cancel --network builtin:small --prefix tdbad/never --route 1";
const CANCEL_ID: &str = "cancel --network builtin:small --prefix tdbad/never --client-id 1";
const STATUS: &str = "status --network builtin:small --prefix tdbad/never";
const RUN: &str = "run --network builtin:small --prefix tdbad/never";
const EVAL: &str = "eval --network builtin:small --snapshot never.snap --csv never.csv";
const SAVINGS: &str = "plot savings --pairs-csv never.csv --out never";
const MAP: &str = "plot map --network builtin:small --snapshot never.snap --out never";
const SUBSET: &str = "subset --network builtin:small --out never";
const MEASURE: &str = "measure --out never-dir --prefix tdbad/never";
const VIEW: &str = "view --network builtin:small --prefix tdbad/never --listen 127.0.0.1:0";
const VIEW_ANY: &str = "view --network builtin:small --prefix tdbad/never";
const PREDICT: &str = "predict --network builtin:small --out never.snap";
const PRUN: &str = "run --network builtin:small --prefix tdbad/never";
const PROBE: &str = "probe --network builtin:small --pairs-csv never.csv";
const INSPECT: &str = "inspect never.snap";

/// (binary, command line, flag, the values it must refuse besides [`NON_FINITE`]).
type Row = (
    &'static str,
    &'static str,
    &'static str,
    &'static [&'static str],
);

#[rustfmt::skip]
const TABLE: &[Row] = &[
    // tdroute-router
    (ROUTER, ROUTE, "--from", &["-1", "1.5", "1e3", "4294967295", "4294967296", "x"]),
    (ROUTER, ROUTE, "--to", &["-1", "4294967296"]),
    (ROUTER, ROUTE_FT, "--depart", &["1.0011e12", "-1.0011e12", "x"]),
    (ROUTER, ASK, "--timeout-ms", &["-1", "3600001", "4294967296"]),
    (ROUTER, ASK, "--client-id", &["-1", "1e3", "18446744073709551616"]),
    (ROUTER, ASK, "--depart", &["1.0011e12"]),
    (ROUTER, ASK_TO, "--from", &["-1", "4294967296"]),
    (ROUTER, TRACK, "--for", &["-1", "31536001", "4294967296"]),
    (ROUTER, TRACK, "--updates", &["0", "-1", "18446744073709551616"]),
    (ROUTER, CANCEL_ID, "--route", &["-1", "18446744073709551616"]),
    (ROUTER, CANCEL, "--client-id", &["-1", "18446744073709551616"]),
    (ROUTER, STATUS, "--timeout-ms", &["-1", "4294967296"]),
    (ROUTER, RUN, "--capacity", &["0", "-1", "1048577", "4294967296"]),
    (ROUTER, RUN, "--stale-after", &["0", "-1", "1001", "4294967296"]),
    (ROUTER, RUN, "--period", &["0", "-1", "3601", "1e-300"]),
    (ROUTER, RUN, "--deadline-ms", &["0", "-1", "60001", "4294967296"]),
    (ROUTER, RUN, "--threads", &["0", "-1", "65", "4294967296"]),
    (ROUTER, RUN, "--max-clients", &["0", "-1", "257", "4294967296"]),
    (ROUTER, EVAL, "--pairs", &["0", "-1", "1000001", "4294967296"]),
    (ROUTER, EVAL, "--seed", &["-1", "1e3", "18446744073709551616"]),
    (ROUTER, EVAL, "--depart", &["1.0011e12"]),
    (ROUTER, EVAL, "--pair", &["1:-1", "x:1", "4294967296:1", "1"]),
    (ROUTER, SAVINGS, "--bins", &["0", "-1", "10001", "4294967296"]),
    (ROUTER, MAP, "--pair", &["-1", "4294967295", "4294967296"]),
    (ROUTER, MAP, "--slot", &["-1", "4294967296"]),
    (ROUTER, SUBSET, "--nodes", &["0", "1", "-1", "4294967296"]),
    (ROUTER, SUBSET, "--seed", &["-1", "18446744073709551616"]),
    (ROUTER, SUBSET, "--best-of", &["0", "-1", "10001", "4294967296"]),
    (ROUTER, MEASURE, "--duration", &["0", "-1", "31536001", "4294967296"]),
    (ROUTER, MEASURE, "--rate", &["0", "-1", "100001"]),
    (ROUTER, MEASURE, "--track", &["-1", "1048577", "4294967296"]),
    (ROUTER, MEASURE, "--publish-period", &["0", "-1", "3601"]),
    (ROUTER, MEASURE, "--vehicles", &["-1", "100000001", "4294967296"]),
    (ROUTER, MEASURE, "--slots", &["0", "-1", "4294967296"]),
    (ROUTER, MEASURE, "--predictor-nice", &["-1", "20", "4294967296"]),
    (ROUTER, MEASURE, "--predictor-window", &["-1", "3600000"]),
    (ROUTER, MEASURE, "--threads", &["0", "65"]),
    (ROUTER, MEASURE, "--capacity", &["0", "1048577"]),
    (ROUTER, MEASURE, "--handoff-rounds", &["0", "1", "100001"]),
    (ROUTER, MEASURE, "--seed", &["-1"]),
    (ROUTER, MEASURE, "--startup-timeout", &["0", "-1", "3601"]),
    (ROUTER, VIEW, "--status-period-ms", &["0", "-1", "9", "60001", "4294967295", "4294967296"]),
    (ROUTER, VIEW, "--timeout-ms", &["-1", "3600001", "4294967296"]),
    (ROUTER, VIEW, "--nice", &["-1", "20", "4294967295", "4294967296"]),
    (ROUTER, VIEW_ANY, "--listen", &["0", "-1", "4294967295", "localhost:8080", "127.0.0.1",
        "127.0.0.1:", "127.0.0.1:65536", "127.0.0.1:-1", "127.0.0.1:4294967296", "300.0.0.1:80",
        ":8080", "", "::1:8080", "[::1]", "127.0.0.1:80x", "http://127.0.0.1:8080/"]),
    // tdroute-predictor
    (PREDICTOR, PREDICT, "--vehicles", &["-1", "100000001", "4294967296"]),
    (PREDICTOR, PREDICT, "--slots", &["0", "-1", "4294967296"]),
    (PREDICTOR, PREDICT, "--slot-seconds", &["0", "-1", "-0", "86400.001"]),
    (PREDICTOR, PREDICT, "--warmup", &["-1", "604801", "4294967296"]),
    (PREDICTOR, PREDICT, "--seed", &["-1", "18446744073709551616"]),
    (PREDICTOR, PRUN, "--speed-factor", &["0", "-1", "1000001"]),
    (PREDICTOR, PRUN, "--publish-period", &["0", "-1", "3601"]),
    (PREDICTOR, PRUN, "--duration", &["0", "-1", "31536001"]),
    (PREDICTOR, PRUN, "--nice", &["-1", "20", "4294967296"]),
    (PREDICTOR, PRUN, "--router-window", &["-1", "3600000"]),
    (PREDICTOR, PRUN, "--vehicles", &["-1", "100000001"]),
    (PREDICTOR, PRUN, "--slots", &["0", "4294967296"]),
    (PREDICTOR, PROBE, "--runs", &["0", "1", "-1", "10001", "4294967296"]),
    (PREDICTOR, PROBE, "--max-pairs", &["0", "-1"]),
    (PREDICTOR, PROBE, "--probe-seed", &["-1", "18446744073709551616"]),
    (PREDICTOR, INSPECT, "--top", &["-1", "18446744073709551616"]),
];

/// `bin` with the words of `line` and then `extra`, in `dir`, under the memory limit.
fn run(bin: &str, line: &str, extra: &[&str], dir: &Scratch) -> Outcome {
    let mut args: Vec<&str> = line.split(' ').collect();
    args.extend_from_slice(extra);
    run_limited(bin, &args, dir.dir(), MEMORY_LIMIT, Duration::from_secs(30))
}

#[test]
fn every_numeric_flag_refuses_its_extremes_at_once_echoing_them() {
    let dir = Scratch::new("bad-input-flags");
    let mut failures = Vec::new();
    let mut runs = 0;
    for &(bin, line, flag, bad) in TABLE {
        for v in bad.iter().chain(NON_FINITE) {
            // `--pair` takes FROM:TO: the extremes are its first part.
            let v = if flag == "--pair" && !bad.contains(v) {
                format!("{v}:1")
            } else {
                v.to_string()
            };
            let arg = format!("{flag}={v}");
            let o = run(bin, line, &[&arg], &dir);
            runs += 1;
            let want = format!("invalid value '{v}' for '{flag} <");
            let ok = o.clean(&[2]).is_ok()
                && o.stderr.starts_with("error: ")
                && o.stderr.contains(&want)
                && o.stderr.contains("expected")
                && o.elapsed < Duration::from_secs(10);
            if !ok {
                failures.push(format!("{bin} {line} {arg}: {o:?}"));
            }
        }
    }
    // Nothing was written by any refused command.
    assert!(dir.names().is_empty(), "left behind: {:?}", dir.names());
    assert!(runs > 300, "only {runs} runs");
    assert!(
        failures.is_empty(),
        "{} of {runs} not refused as expected:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The messages name what the value is and the documented range, as docs/CLI.md's table does.
#[test]
fn the_messages_name_the_range() {
    let dir = Scratch::new("bad-input-flag-words");
    let depart = "expected seconds on the simulation clock in [-1.001e12, 1.001e12]";
    #[rustfmt::skip]
    let cases: &[(&str, &str, String)] = &[
        (ROUTER, "eval --network builtin:small --snapshot x --depart=NaN",
         format!("invalid value 'NaN' for '--depart <SECONDS>': {depart}")),
        (ROUTER, "route --profile x --from 0 --to 1 --depart=inf",
         format!("invalid value 'inf' for '--depart <SECONDS>': {depart}")),
        (ROUTER, "ask --from 0 --to 1 --depart=1e300",
         format!("invalid value '1e300' for '--depart <SECONDS>': {depart}")),
        (ROUTER, "subset --network builtin --out x --nodes 1",
         "invalid value '1' for '--nodes <NODES>': expected a number of nodes in 2..=4294967295"
             .into()),
        (ROUTER, "status --timeout-ms 1e300",
         "invalid value '1e300' for '--timeout-ms <MS>': expected milliseconds in 0..=3600000"
             .into()),
        (PREDICTOR, "predict --network builtin --out x --vehicles 1e9",
         "invalid value '1e9' for '--vehicles <VEHICLES>': expected a number of vehicles in \
          0..=100000000".into()),
        (PREDICTOR, "run --network builtin --nice 20",
         "invalid value '20' for '--nice <N>': expected a niceness in 0..=19".into()),
    ];
    for (bin, line, want) in cases {
        let o = run(bin, line, &[], &dir);
        o.clean(&[2]).unwrap();
        assert!(
            o.stderr.contains(want),
            "{line}: expected {want:?} in {}",
            o.stderr
        );
    }
}

/// `view --listen` takes only loopback addresses unless `--allow-remote` is given: another
/// one is refused before the network is loaded or anything listens, naming the address and
/// the flag that would allow it.
#[test]
fn view_refuses_a_remote_listen_address_without_allow_remote() {
    let dir = Scratch::new("bad-input-view-listen");
    for addr in [
        "0.0.0.0:0",
        "[::]:0",
        "192.0.2.1:8080",
        "[2001:db8::1]:8080",
    ] {
        let arg = format!("--listen={addr}");
        let o = run(ROUTER, VIEW_ANY, &[&arg], &dir);
        o.clean(&[2]).unwrap();
        assert!(
            o.stderr
                .contains(&format!("--listen {addr}: not a loopback address"))
                && o.stderr.contains("--allow-remote")
                && o.elapsed < Duration::from_secs(10),
            "{addr}: {o:?}"
        );
    }
    assert!(dir.names().is_empty(), "left behind: {:?}", dir.names());
}

/// `measure --vehicles` passes its value to the predictor: both bound it the same way.
#[test]
fn the_router_bounds_what_it_passes_to_the_predictor_as_the_predictor_does() {
    assert_eq!(
        tdroute_router::cli::bounds::MAX_VEHICLES,
        tdroute_predictor::cli::sim_args::MAX_VEHICLES
    );
}
