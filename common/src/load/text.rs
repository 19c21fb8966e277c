//! Reading the text input files: plain or gzip, numbered lines, and field parsing whose errors
//! name the file, the line, the field and what was expected.

use std::ffi::OsString;
use std::io::Read;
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

/// The whole file as UTF-8 text, gunzipped when the name ends in `.gz`.
pub(crate) fn read_text(path: &Path) -> Result<String, LoadError> {
    let raw = std::fs::read(path).map_err(|e| LoadError::io(path, &e))?;
    let bytes = if path.extension().is_some_and(|e| e == "gz") {
        let mut out = Vec::with_capacity(raw.len() * 4);
        flate2::read::GzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .map_err(|e| LoadError::file(path, format!("cannot decompress gzip data: {e}")))?;
        out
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
