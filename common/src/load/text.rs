//! Reading the text input files: plain or gzip, numbered lines, and field parsing whose errors
//! name the file, the line, the field and what was expected.

use std::ffi::OsString;
use std::io::Read;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::LoadError;

/// `prefix` with `suffix` appended to its last component (`cal` + `.cnode` = `cal.cnode`).
/// `Path::with_extension` would be wrong here: DIMACS stems such as `USA-road-d.DE` contain dots.
pub(crate) fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = OsString::from(prefix.as_os_str());
    s.push(suffix);
    PathBuf::from(s)
}

/// The last path component of `prefix` as text, for network names.
pub(crate) fn stem(prefix: &Path) -> String {
    prefix
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The most bytes a loader reads from one input file (after gunzip): 8 GiB, four times the
/// largest DIMACS graph of the challenge. Beyond it the file is refused instead of read, so an
/// endless stream (`/dev/zero`, a FIFO that never ends) or a gzip bomb cannot exhaust memory.
pub const MAX_INPUT_BYTES: u64 = 8 << 30;

/// Bytes read per step from a stream whose length is not known in advance.
const CHUNK: usize = 1 << 20;

/// The whole file as UTF-8 text, gunzipped when the name ends in `.gz`: how every text input
/// is read (the loaders, and the CSV files of `route --queries`, `eval` and `plot`).
///
/// Memory is sized by what the file holds: a regular file's length is known up front, a stream
/// (FIFO, device, gzip output) is read in chunks; every buffer is grown with `try_reserve`, so a
/// file larger than the memory available is an error naming it, never an abort. A device
/// (`/dev/zero`) is refused before reading.
pub fn read_text(path: &Path) -> Result<String, LoadError> {
    let mut file = std::fs::File::open(path).map_err(|e| LoadError::io(path, &e))?;
    let meta = file.metadata().map_err(|e| LoadError::io(path, &e))?;
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(LoadError::file(path, "is a directory: expected a file"));
    }
    // A device never ends (`/dev/zero`, `/dev/urandom`) or is not text: refused before reading.
    // Pipes and FIFOs are read (to their end, bounded).
    if kind.is_char_device() || kind.is_block_device() {
        return Err(LoadError::file(
            path,
            "is a device: expected a file or a pipe",
        ));
    }
    let hint = if meta.is_file() { meta.len() } else { 0 };
    let raw = read_bounded(path, &mut file, hint, &|e| LoadError::io(path, &e))?;
    let bytes = if path.extension().is_some_and(|e| e == "gz") {
        let mut gz = flate2::read::GzDecoder::new(&raw[..]);
        let hint = (raw.len() as u64).saturating_mul(4).min(MAX_INPUT_BYTES);
        read_bounded(path, &mut gz, hint, &|e| {
            LoadError::file(path, format!("cannot decompress gzip data: {e}"))
        })?
    } else {
        raw
    };
    String::from_utf8(bytes).map_err(|e| {
        let line = 1 + e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        LoadError::at_line(path, line, "expected UTF-8 text")
    })
}

/// Reads `r` to its end, at most [`MAX_INPUT_BYTES`], reserving `hint` bytes first; `io_error`
/// words a failed read.
pub(crate) fn read_bounded(
    path: &Path,
    r: &mut dyn Read,
    hint: u64,
    io_error: &dyn Fn(std::io::Error) -> LoadError,
) -> Result<Vec<u8>, LoadError> {
    let too_big = || {
        LoadError::file(
            path,
            format!("larger than {MAX_INPUT_BYTES} bytes: expected a smaller input file"),
        )
    };
    let no_memory = |want: usize| {
        LoadError::file(
            path,
            format!("cannot hold {want} bytes in memory: expected a file that fits"),
        )
    };
    if hint > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    let mut out: Vec<u8> = Vec::new();
    // One byte more than the hint, so reaching the end needs no second reservation.
    let first = (hint as usize).saturating_add(1);
    out.try_reserve_exact(first).map_err(|_| no_memory(first))?;
    loop {
        if out.len() == out.capacity() {
            let more = out.len().max(CHUNK);
            out.try_reserve(more)
                .map_err(|_| no_memory(out.len() + more))?;
        }
        let start = out.len();
        out.resize(out.capacity(), 0);
        let n = loop {
            match r.read(&mut out[start..]) {
                Ok(n) => break n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(io_error(e)),
            }
        };
        out.truncate(start + n);
        if n == 0 {
            return Ok(out);
        }
        if out.len() as u64 > MAX_INPUT_BYTES {
            return Err(too_big());
        }
    }
}

/// Non-blank lines with their 1-based line numbers (a trailing `\r` is dropped).
pub(crate) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty())
}

/// Splits a whitespace-separated line into exactly `N` fields, or says what the line should be.
pub(crate) fn fields<'a, const N: usize>(
    path: &Path,
    line_no: usize,
    line: &'a str,
    layout: &str,
) -> Result<[&'a str; N], LoadError> {
    let toks: Vec<&str> = line.split_whitespace().collect();
    toks.try_into().map_err(|t: Vec<&str>| {
        LoadError::at_line(
            path,
            line_no,
            format!(
                "expected {N} fields `{layout}`, found {}: '{line}'",
                t.len()
            ),
        )
    })
}

/// Parses field `name` of a line, or says which field it was and what it should be.
pub(crate) fn parse<T: FromStr>(
    path: &Path,
    line_no: usize,
    tok: &str,
    name: &str,
    expected: &str,
) -> Result<T, LoadError> {
    tok.parse().map_err(|_| {
        LoadError::at_line(
            path,
            line_no,
            format!("field {name}: expected {expected}, found '{tok}'"),
        )
    })
}

/// Parses a finite float field.
pub(crate) fn parse_finite(
    path: &Path,
    line_no: usize,
    tok: &str,
    name: &str,
) -> Result<f64, LoadError> {
    let v: f64 = parse(path, line_no, tok, name, "a finite number")?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(LoadError::at_line(
            path,
            line_no,
            format!("field {name}: expected a finite number, found '{tok}'"),
        ))
    }
}
