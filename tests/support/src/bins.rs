//! Binary paths and service-name prefixes of a test process.

use std::path::PathBuf;

/// Where cargo put the binary `name` of the package under test: beside the `deps` folder the
/// test executable runs from (`target/<profile>/deps/x-hash` -> `target/<profile>/name`). For
/// a crate's own binary prefer `env!("CARGO_BIN_EXE_<name>")`; this is for binaries of another
/// target of the same package (the `td-*` binaries of `tdroute-tests`). Panics, naming the
/// path, if it was not built.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("current exe");
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>");
    let p = dir.join(name);
    assert!(
        p.exists(),
        "{} not built (run through `cargo test` of the package that has it)",
        p.display()
    );
    p
}

/// An iceoryx2 service-name prefix of this test process and `test`: tests run side by side
/// (threads of one process, several processes, demos) without seeing each other's services.
pub fn prefix(test: &str) -> String {
    format!("tdtest/{}/{test}", std::process::id())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_differ_by_test_and_carry_the_process() {
        assert_ne!(prefix("a"), prefix("b"));
        assert!(prefix("a").contains(&std::process::id().to_string()));
    }
}
