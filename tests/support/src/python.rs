//! A Python virtual environment under `target/` for the tests that check against Python
//! (the iceoryx2 interop example, the OSM reference import): created on first use with the
//! packages from PyPI, reused afterwards. `TDROUTE_PYTHON` chooses the interpreter (default
//! `python3`). A failed step fails the test with the command that failed; nothing is skipped.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `cmd` and returns its output, failing the test (with both streams) unless it succeeds.
pub fn checked(cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The workspace's `target/` (the test executable is `target/<profile>/deps/x-hash`).
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.ancestors().nth(3).expect("target/").to_path_buf()
}

/// The python of the venv `target/<name>`, in which `import <modules>` works: the venv is
/// created and `packages` installed with pip when it does not.
pub fn python_venv(name: &str, modules: &str, packages: &[&str]) -> PathBuf {
    let venv = target_dir().join(name);
    let py = venv.join("bin/python");
    let has = |py: &Path| {
        Command::new(py)
            .args(["-c", &format!("import {modules}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !has(&py) {
        let interp = std::env::var("TDROUTE_PYTHON").unwrap_or_else(|_| "python3".into());
        checked(Command::new(&interp).arg("-m").arg("venv").arg(&venv));
        checked(
            Command::new(&py)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                ])
                .args(packages),
        );
        assert!(
            has(&py),
            "{modules} still not importable in {}",
            venv.display()
        );
    }
    py
}
