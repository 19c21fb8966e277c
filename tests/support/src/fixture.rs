//! Input files several process tests start from, made by the real binaries so that they are
//! what a user's run would produce.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::limited::{run_limited, MEMORY_LIMIT};

/// Writes a valid snapshot of `builtin:small` (50 vehicles, `slots` slots of 60 s, seed 1) to
/// `dir/name` with the predictor at `predictor` (run under the default memory limit, so the
/// fixture itself is made as the tests run the binaries); panics, with its stderr, if that
/// fails. Returns the path.
pub fn small_snapshot(predictor: &str, dir: &Path, name: &str, slots: u32) -> PathBuf {
    let out = dir.join(name);
    let slots = slots.to_string();
    let o = run_limited(
        predictor,
        &[
            "predict",
            "--network",
            "builtin:small",
            "--vehicles",
            "50",
            "--slots",
            &slots,
            "--out",
            out.to_str().expect("a UTF-8 scratch path"),
        ],
        dir,
        MEMORY_LIMIT,
        Duration::from_secs(60),
    );
    o.clean(&[0])
        .unwrap_or_else(|e| panic!("the small snapshot fixture: {e}"));
    out
}
