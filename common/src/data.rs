//! Where the real road networks are (`../shared/data`), and how tests skip without them.
//!
//! Tests and benches on real data call [`require`]. Without the file they print a clear `SKIP`
//! line and return `None`, unless `TDROUTE_REQUIRE_DATA=1` is set (as `.ci/run` does), in which
//! case a missing file is a failure: CI never passes by skipping. Cargo hides what passing
//! tests print, so each skip is also appended to the file named by [`SKIP_LOG_ENV`], if set:
//! `launch_scripts/test.sh` counts them and says how many tests skipped.

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Environment variable naming a file that [`require`] appends one line to per skip:
/// `TEST<TAB>MISSING_FILE`, where TEST is the test executable and the test's thread name (libtest
/// names a test's thread after the test).
pub const SKIP_LOG_ENV: &str = "TDROUTE_SKIP_LOG";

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
    if let Some(log) = std::env::var_os(SKIP_LOG_ENV) {
        log_skip(Path::new(&log), Path::new(&probe));
    }
    None
}

/// Appends `TEST<TAB>missing` to `log` (see [`SKIP_LOG_ENV`]); best effort: a skip is never
/// turned into a failure by an unwritable log.
fn log_skip(log: &Path, missing: &Path) {
    let exe = std::env::current_exe()
        .ok()
        .and_then(|e| e.file_name().map(|f| f.to_string_lossy().into_owned()))
        .unwrap_or_default();
    let thread = std::thread::current();
    // Tests run on the main thread (one test thread, custom harnesses) are told apart by file.
    let test = match thread.name() {
        Some(name) if name != "main" => name.to_string(),
        _ => format!("main:{}", missing.display()),
    };
    let line = format!("{exe}::{test}\t{}\n", missing.display());
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
    {
        // One write of the whole line: appends of parallel tests do not interleave.
        let _ = f.write_all(line.as_bytes());
    }
}
