//! Where the real road networks are (`../shared/data`), and how tests skip without them.
//!
//! Tests and benches on real data call [`require`]. Without the file they print a clear `SKIP`
//! line and return `None`, unless `TDROUTE_REQUIRE_DATA=1` is set (as `.ci/run` does), in which
//! case a missing file is a failure: CI never passes by skipping.

use std::path::PathBuf;

/// The data folder: `$TDROUTE_DATA_DIR`, else `shared/data` beside the repository checkout.
pub fn data_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("TDROUTE_DATA_DIR") {
        return PathBuf::from(dir);
    }
    // common/ -> repository root -> its parent, which holds shared/.
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data")
}

/// Whether a missing data file must fail instead of skip.
pub fn data_required() -> bool {
    std::env::var("TDROUTE_REQUIRE_DATA").is_ok_and(|v| v == "1")
}

/// The path of `relative` (e.g. `tpq-road-networks/cal`) inside the data folder if `probe` (the
/// same path plus a suffix such as `.cnode`) exists. Otherwise prints why the caller skips and
/// returns `None`, or panics when data is required.
pub fn require(relative: &str, probe_suffix: &str) -> Option<PathBuf> {
    let path = data_dir().join(relative);
    let mut probe = path.clone().into_os_string();
    probe.push(probe_suffix);
    if PathBuf::from(&probe).exists() {
        return Some(path);
    }
    let msg = format!(
        "data file {} not found (set TDROUTE_DATA_DIR to the shared/data folder)",
        PathBuf::from(&probe).display()
    );
    if data_required() {
        panic!("TDROUTE_REQUIRE_DATA=1 and {msg}");
    }
    eprintln!("SKIP: {msg}");
    None
}
