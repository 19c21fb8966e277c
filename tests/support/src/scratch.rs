//! Scratch directories that do not outlive their test.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A fresh directory under the system's temp dir, named after the test process, a tag and a
/// counter (so two tests of one process never share one), removed with everything in it when
/// dropped, also when the test fails.
#[derive(Debug)]
pub struct Scratch(PathBuf);

static NEXT: AtomicU64 = AtomicU64::new(0);

impl Scratch {
    /// Creates the directory `tdroute-test-{tag}-{pid}-{n}`; panics if it cannot.
    pub fn new(tag: &str) -> Self {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let d = std::env::temp_dir().join(format!("tdroute-test-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d)
            .unwrap_or_else(|e| panic!("create scratch dir {}: {e}", d.display()));
        Scratch(d)
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.0
    }

    /// The path of `name` inside (the file need not exist).
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The names of the entries inside, sorted: what a test compares to prove that a command
    /// left nothing behind (no temporary file, no half-written output).
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap_or_else(|e| panic!("read scratch dir {}: {e}", self.0.display()))
            .map(|e| {
                e.expect("a directory entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        v.sort();
        v
    }

    /// Writes `text` to `name` inside and returns its path as a string (for an argument list).
    pub fn file(&self, name: &str, text: &str) -> String {
        let p = self.path(name);
        std::fs::write(&p, text).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
        p.display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_scratch_dirs_differ_and_vanish_when_dropped() {
        let a = Scratch::new("t");
        let b = Scratch::new("t");
        assert_ne!(a.dir(), b.dir());
        let f = a.file("x.txt", "hello");
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "hello");
        a.file("a.txt", "");
        assert_eq!(a.names(), ["a.txt", "x.txt"]);
        let dir = a.dir().to_path_buf();
        drop(a);
        assert!(!dir.exists());
        assert!(b.dir().exists());
    }
}
