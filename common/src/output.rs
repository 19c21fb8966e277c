//! Writing output files so that a failure never leaves half a file behind and never replaces
//! what it must not: the one way every command writes (snapshots, CSV files, networks,
//! pictures, reports).
//!
//! Each file is written to a temporary file in the same folder (so the rename cannot cross a
//! file system), flushed to disk (`fsync`), then renamed over the target: a reader sees the old
//! file or the whole new one, never a mix. On every error path the temporary file is removed
//! and the target is left as it was (a full disk, a file-size limit, a folder that vanished).
//! A target must be a new path or a regular file; a symbolic link to a regular file is followed
//! (the link stays, its target is replaced). A FIFO, a device such as `/dev/null`, a socket or a
//! directory is refused before anything is written: renaming over it would replace it with a
//! regular file.
//!
//! A command that writes several files checks every target first ([`check_target`] or
//! [`write_all`]), so a bad second output does not leave a first one written.

use std::io::Write as _;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an output file could not be written. The message starts with the path the user gave.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and is not a regular file (or a link to one).
    #[error(
        "{path}: is {what}: expected a regular file or a new path (outputs are written to a \
         temporary file and renamed over it)"
    )]
    NotRegular {
        /// The target as given.
        path: PathBuf,
        /// What it is instead: `a FIFO`, `a directory`, ...
        what: &'static str,
    },
    /// Creating, writing, syncing or renaming failed (full disk, no permission, ...).
    #[error("{path}: cannot write: {err}")]
    Io {
        /// The target as given.
        path: PathBuf,
        /// The failure of the system call.
        err: std::io::Error,
    },
    /// The caller's writer (e.g. a picture encoder) failed on the temporary file.
    #[error("{path}: {message}")]
    Writer {
        /// The target as given.
        path: PathBuf,
        /// What the writer said.
        message: String,
    },
}

impl OutputError {
    fn io(path: &Path, err: std::io::Error) -> Self {
        OutputError::Io {
            path: path.to_path_buf(),
            err,
        }
    }
}

/// The file a write to `path` replaces: `path` itself when it is new or a regular file, the
/// file a symbolic link leads to when that is a regular file; anything else is refused (see the
/// module doc). Call it for every output before writing the first, when a command writes
/// several.
pub fn check_target(path: &Path) -> Result<PathBuf, OutputError> {
    let refuse = |what| OutputError::NotRegular {
        path: path.to_path_buf(),
        what,
    };
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(path.to_path_buf()),
        Err(e) => return Err(OutputError::io(path, e)),
    };
    let (meta, target) = if meta.file_type().is_symlink() {
        let target =
            std::fs::canonicalize(path).map_err(|_| refuse("a symbolic link to nothing"))?;
        let meta = std::fs::metadata(&target).map_err(|e| OutputError::io(path, e))?;
        (meta, target)
    } else {
        (meta, path.to_path_buf())
    };
    let t = meta.file_type();
    if t.is_file() {
        return Ok(target);
    }
    Err(refuse(if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }))
}

static NEXT: AtomicU64 = AtomicU64::new(0);

/// A temporary file beside its target, removed when dropped unless [`Staged::commit`] renamed
/// it: every error path, a panic included, cleans up.
struct Staged {
    /// The path as the user gave it (for messages).
    shown: PathBuf,
    /// The file replaced ([`check_target`]).
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl Staged {
    fn new(path: &Path) -> Result<Self, OutputError> {
        let target = check_target(path)?;
        let name = target
            .file_name()
            .ok_or_else(|| OutputError::Writer {
                path: path.to_path_buf(),
                message: "expected a file name, found a folder path".into(),
            })?
            .to_string_lossy()
            .into_owned();
        let dir = target.parent().unwrap_or(Path::new(""));
        // The target's name comes last, so the temporary file keeps its extension (encoders
        // that pick the format from the name see the same one).
        let tmp = dir.join(format!(
            ".tmp-{}-{}-{name}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        Ok(Staged {
            shown: path.to_path_buf(),
            target,
            tmp,
            committed: false,
        })
    }

    /// Flushes the temporary file to disk and renames it over the target.
    fn commit(mut self) -> Result<(), OutputError> {
        let f = std::fs::File::open(&self.tmp).map_err(|e| OutputError::io(&self.shown, e))?;
        f.sync_all().map_err(|e| OutputError::io(&self.shown, e))?;
        std::fs::rename(&self.tmp, &self.target).map_err(|e| OutputError::io(&self.shown, e))?;
        self.committed = true;
        // The rename itself reaches the disk with the folder; best effort (some file systems
        // refuse to sync a folder).
        if let Some(dir) = self.target.parent().filter(|d| !d.as_os_str().is_empty()) {
            if let Ok(d) = std::fs::File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn write_bytes(staged: &Staged, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |e| OutputError::io(&staged.shown, e);
    let mut f = std::fs::File::create(&staged.tmp).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.flush().map_err(io)
}

/// Writes `bytes` to `path` atomically (see the module doc).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_all(&[(path, bytes)])
}

/// Writes several files, each atomically, and checks every target before writing any: a
/// refused or unwritable one leaves none of them written (renamed). Once every temporary file
/// is complete they are renamed in order; only a failure of a rename itself (rare: the folder
/// vanished) can leave the earlier ones in place.
pub fn write_all(files: &[(&Path, &[u8])]) -> Result<(), OutputError> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, _) in files {
        staged.push(Staged::new(path)?);
    }
    for (s, (_, bytes)) in staged.iter().zip(files) {
        write_bytes(s, bytes)?;
    }
    for s in staged {
        s.commit()?;
    }
    Ok(())
}

/// Writes `path` atomically through `write`, which creates the file at the temporary path it
/// is given (for writers that insist on a path of their own). The temporary path ends with
/// the target's file name, extension included.
pub fn write_with(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), OutputError> {
    let staged = Staged::new(path)?;
    write(&staged.tmp).map_err(|message| OutputError::Writer {
        path: path.to_path_buf(),
        message,
    })?;
    staged.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tdroute-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn listing(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_replaces_and_follows_a_link_to_a_regular_file() {
        let d = dir("write");
        let p = d.join("a.csv");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let link = d.join("link.csv");
        std::os::unix::fs::symlink(&p, &link).unwrap();
        write_atomic(&link, b"three").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&p).unwrap(), b"three");
        assert_eq!(listing(&d), ["a.csv", "link.csv"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn refuses_special_files_and_writes_nothing_of_a_set_with_one_bad_target() {
        let d = dir("refuse");
        let e = write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
        assert_eq!(
            e.to_string(),
            "/dev/null: is a character device: expected a regular file or a new path (outputs \
             are written to a temporary file and renamed over it)"
        );
        let e = write_atomic(&d, b"x").unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        let good = d.join("good.csv");
        let sub = d.join("sub");
        std::fs::create_dir(&sub).unwrap();
        let e = write_all(&[(&good, b"g"), (&sub, b"s")]).unwrap_err();
        assert!(matches!(e, OutputError::NotRegular { .. }), "{e}");
        assert!(!good.exists());
        // A folder that does not exist: nothing written, nothing left.
        let missing = d.join("no/such/dir/x.csv");
        let e = write_all(&[(&good, b"g"), (&missing, b"m")]).unwrap_err();
        assert!(
            e.to_string().starts_with(&missing.display().to_string()),
            "{e}"
        );
        assert!(!good.exists());
        assert_eq!(listing(&d), ["sub"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failing_writer_leaves_the_old_file_and_no_temporary() {
        let d = dir("writer");
        let p = d.join("pic.png");
        std::fs::write(&p, b"old").unwrap();
        let e = write_with(&p, |tmp| {
            assert!(tmp.to_string_lossy().ends_with("pic.png"));
            std::fs::write(tmp, b"half").unwrap();
            Err("encoder failed".into())
        })
        .unwrap_err();
        assert_eq!(e.to_string(), format!("{}: encoder failed", p.display()));
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(listing(&d), ["pic.png"]);
        write_with(&p, |tmp| {
            std::fs::write(tmp, b"new").map_err(|e| e.to_string())
        })
        .unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(listing(&d), ["pic.png"]);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
