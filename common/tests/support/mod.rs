//! Temporary input files for the loader tests: a unique folder under the system temp dir,
//! removed when dropped.

// Each test binary compiles this module and uses a different subset of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

pub struct TempDir(PathBuf);

static NEXT: AtomicUsize = AtomicUsize::new(0);

impl TempDir {
    pub fn new(tag: &str) -> Self {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("tdroute-{tag}-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
    /// Writes `name` with `text` and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
    /// Writes `name` gzip-compressed.
    pub fn write_gz(&self, name: &str, text: &str) -> PathBuf {
        use std::io::Write;
        let p = self.0.join(name);
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(text.as_bytes()).unwrap();
        std::fs::write(&p, e.finish().unwrap()).unwrap();
        p
    }
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Asserts the error text names `file` at `line` (or no line) and contains every `needle`.
pub fn assert_err(err: impl std::fmt::Display, file: &Path, line: Option<usize>, needles: &[&str]) {
    let e = err.to_string();
    let head = match line {
        Some(l) => format!("{}:{l}: ", file.display()),
        None => format!("{}: ", file.display()),
    };
    assert!(e.starts_with(&head), "expected '{head}...', got '{e}'");
    for n in needles {
        assert!(e.contains(n), "expected '{n}' in '{e}'");
    }
}
