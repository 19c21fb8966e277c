//! `tdroute-router route ... | head` (and `arcs ... | head`): a reader that has gone away is not
//! a crash. With stdout
//! a pipe whose read end is already closed, every write fails with EPIPE; the binary must still
//! exit with the query's code and not panic ("failed printing to stdout").

use std::path::PathBuf;
use std::process::{Command, Stdio};

fn table4() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/profiles/table4.csv")
        .display()
        .to_string()
}

/// Runs the binary with stdout a pipe nobody reads; returns (exit code, stderr).
fn run_closed(args: &[&str]) -> (Option<i32>, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_tdroute-router"))
        .args(args)
        .stdout(Stdio::from(writer))
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_closed_stdout_keeps_the_exit_code_and_does_not_panic() {
    let t = table4();
    let cases: Vec<(Vec<&str>, i32)> = vec![
        (vec!["--from", "0", "--to", "9"], 0),
        (vec!["--from", "0", "--to", "9", "--mode", "static"], 0),
        (vec!["--from", "0", "--to", "9", "--json"], 0),
        (vec!["--from", "9", "--to", "0", "--json"], 1),
    ];
    for (args, want) in cases {
        let mut all = vec!["route", "--profile", t.as_str()];
        all.extend_from_slice(&args);
        let (code, err) = run_closed(&all);
        assert_eq!(code, Some(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    // The arc table: its first write fails, and nothing more is tried or reported.
    for json in [false, true] {
        let mut args = vec!["arcs", "--network", "builtin:city"];
        if json {
            args.push("--json");
        }
        let (code, err) = run_closed(&args);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}
