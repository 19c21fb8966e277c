//! The crate layering, checked on the real dependency tree (`cargo tree`): a program that only
//! asks a router for routes links the client crate, and that must stay small: no command-line
//! parser, no plotting, no progress bars. The routing engine must not pull in the transport.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

/// The distinct crates (`name vX.Y.Z`) of `package`'s normal dependency tree, itself included.
fn tree(package: &str) -> BTreeSet<String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new(env!("CARGO"))
        .current_dir(&root)
        .args([
            "tree",
            "-p",
            package,
            "-e",
            "normal",
            "--prefix",
            "none",
            "--offline",
            "--locked",
        ])
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree -p {package} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .expect("utf-8")
        .lines()
        .filter_map(|l| {
            // `name vX.Y.Z (path or "proc-macro")` and ` (*)` for a repeat.
            let mut words = l.split_whitespace();
            Some(format!("{} {}", words.next()?, words.next()?))
        })
        .collect()
}

fn names(tree: &BTreeSet<String>) -> BTreeSet<&str> {
    tree.iter()
        .filter_map(|c| c.split_whitespace().next())
        .collect()
}

/// The number stated in the crate doc (src/lib.rs): "... its N crates ...".
fn documented_count() -> usize {
    let doc = include_str!("../src/lib.rs");
    let at = doc
        .find(" crates in all")
        .expect("src/lib.rs states the number of crates (\"N crates in all\")");
    doc[..at]
        .rsplit(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
        .expect("a number before \" crates in all\"")
}

#[test]
fn the_client_has_no_cli_plotting_or_progress_bar_crates() {
    let t = tree("tdroute-client");
    let n = names(&t);
    // Not an empty or unparsed output: the transport and the wire types are there.
    assert!(n.contains("tdroute-client"), "{n:?}");
    assert!(n.contains("iceoryx2"), "{n:?}");
    assert!(n.contains("tdroute-common"), "{n:?}");
    for banned in [
        "clap",
        "plotters",
        "indicatif",
        "tdroute-engine",
        "tdroute-router",
    ] {
        assert!(
            !n.contains(banned),
            "{banned} is in tdroute-client's dependency tree: {n:?}"
        );
    }
    assert_eq!(
        t.len(),
        documented_count(),
        "tdroute-client's tree has {} crates; update the count in router/client/src/lib.rs: {t:?}",
        t.len()
    );
}

#[test]
fn the_engine_has_no_transport() {
    let n = tree("tdroute-engine");
    let n = names(&n);
    assert!(
        n.contains("tdroute-engine") && n.contains("tdroute-common"),
        "{n:?}"
    );
    for banned in ["iceoryx2", "clap", "plotters", "indicatif"] {
        assert!(
            !n.iter().any(|c| c.starts_with(banned)),
            "{banned} is in tdroute-engine's dependency tree: {n:?}"
        );
    }
}
