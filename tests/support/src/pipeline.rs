//! The live pipeline the cross-process tests start.

use crate::Proc;

/// A live pipeline on `builtin` under `prefix`: the rebuilt predictor (2,000 vehicles,
/// publishing every `publish_period_s` seconds) and router (the same period), as the C API
/// and the view tests drive them. Returns (predictor, router).
pub fn start_builtin_pipeline(prefix: &str, publish_period_s: &str) -> (Proc, Proc) {
    let predictor = Proc::start(
        "td-predictor",
        &[
            "run",
            "--network",
            "builtin",
            "--prefix",
            prefix,
            "--publish-period",
            publish_period_s,
            "--vehicles",
            "2000",
            "--quiet",
        ],
    );
    let router = Proc::start(
        "td-router",
        &[
            "run",
            "--network",
            "builtin",
            "--prefix",
            prefix,
            "--period",
            publish_period_s,
        ],
    );
    (predictor, router)
}
