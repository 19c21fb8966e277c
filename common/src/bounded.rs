//! Numbers a user types, checked against documented bounds, and numbers printed back readably.
//!
//! Every duration-like or size-like flag of the command-line tools has an upper bound (listed in
//! docs/CLI.md): an extreme value (`1e300`, `inf`, `NaN`, a negative) would otherwise turn into a
//! loop that never ends, an allocation that aborts, or a `Duration` conversion that panics.
//! [`parse_in`] is shaped as a clap `value_parser`, so the refusal happens while the arguments
//! are parsed (exit 2) and clap's message echoes the text exactly as typed:
//! `invalid value '1e300' for '--slot-seconds <SLOT_SECONDS>': expected seconds in (0, 86400]`.

use std::fmt::Write as _;
use std::ops::{Bound, RangeBounds};

/// Parses `text` as a number within `range`, or says what was expected: `what` in interval
/// notation, e.g. `expected seconds in (0, 86400]`. NaN and infinities are never in range.
pub fn parse_in(text: &str, range: impl RangeBounds<f64>, what: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) => check_in(v, range, what),
        Err(_) => Err(format!("expected {what} in {}", interval(&range))),
    }
}

/// An integer type a count or id flag can hold: what [`parse_count`] needs to read it, also
/// when it is written in scientific notation (`1e6`), and to compare it with its range.
pub trait Integer: Copy + PartialOrd + std::fmt::Display + std::str::FromStr {
    /// `v` as this type if it is a whole number this type holds exactly, else `None`.
    fn from_whole(v: f64) -> Option<Self>;
}

macro_rules! integer {
    ($($t:ty),*) => {$(
        impl Integer for $t {
            fn from_whole(v: f64) -> Option<Self> {
                // 2^53: beyond it an f64 no longer holds every integer, so `1.8e19` could name
                // a neighbour of what was meant.
                let exact = v.fract() == 0.0 && v.abs() <= 9_007_199_254_740_992.0;
                (exact && v >= <$t>::MIN as f64 && v <= <$t>::MAX as f64).then(|| v as $t)
            }
        }
    )*};
}
integer!(u16, u32, u64, usize, i32, i64);

/// Parses `text` as a whole number within `range` (`1e6` is read as 1000000), or says what was
/// expected: `expected a number of runs in 2..=10000`. The integer counterpart of [`parse_in`]
/// for counts, ids and seeds: a count beyond its range would size an allocation that aborts the
/// process, or a loop that never ends; clap's own integer parser would name neither the range
/// nor the unit.
pub fn parse_count<T: Integer>(
    text: &str,
    range: std::ops::RangeInclusive<T>,
    what: &str,
) -> Result<T, String> {
    let t = text.trim();
    let v = t
        .parse::<T>()
        .ok()
        .or_else(|| t.parse::<f64>().ok().and_then(T::from_whole));
    match v {
        Some(v) if range.contains(&v) => Ok(v),
        _ => Err(expected_count(&range, what)),
    }
}

/// The message of [`parse_count`], [`parse_id`] and [`check_count`]: `expected WHAT in A..=B`.
fn expected_count<T: Integer>(range: &std::ops::RangeInclusive<T>, what: &str) -> String {
    format!("expected {what} in {}..={}", range.start(), range.end())
}

/// Parses `text` as an id within `range`, written in plain digits only (`1e3` is refused): the
/// counterpart of [`parse_count`] for node ids, client ids and seeds, which name one thing
/// rather than measure an amount. Same message as [`parse_count`].
pub fn parse_id<T: Integer>(
    text: &str,
    range: std::ops::RangeInclusive<T>,
    what: &str,
) -> Result<T, String> {
    match text.trim().parse::<T>() {
        Ok(v) if range.contains(&v) => Ok(v),
        _ => Err(expected_count(&range, what)),
    }
}

/// `v` if it is within `range`, else the message of [`parse_count`]: for counts that did not
/// come through a parser (set in code, read from a file).
pub fn check_count<T: Integer>(
    v: T,
    range: std::ops::RangeInclusive<T>,
    what: &str,
) -> Result<T, String> {
    if range.contains(&v) {
        Ok(v)
    } else {
        Err(expected_count(&range, what))
    }
}

/// Fails, instead of aborting the process later, when `bytes` of memory cannot be had now: a
/// count the user typed (vehicles, slots x arcs, pairs) sizes allocations that Rust turns into
/// an abort when they fail. Reserves `bytes` once (address space only: the pages are never
/// touched) and gives them back; refused under a memory limit (`ulimit -v`) or beyond what the
/// kernel's overcommit heuristic grants. `what` says what the memory is for, in the message.
pub fn ensure_memory(bytes: usize, what: &str) -> Result<(), String> {
    let mut probe: Vec<u8> = Vec::new();
    probe.try_reserve_exact(bytes).map_err(|_| {
        format!(
            "{what} needs about {} of memory, more than this process can allocate",
            human_bytes(bytes)
        )
    })
}

/// `bytes` as a short human reading: `512 B`, `3.2 MB`, `4.0 GB` (powers of 1000).
pub fn human_bytes(bytes: usize) -> String {
    let b = bytes as f64;
    if b < 1e3 {
        format!("{bytes} B")
    } else if b < 1e6 {
        format!("{:.1} kB", b / 1e3)
    } else if b < 1e9 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.1} GB", b / 1e9)
    }
}

/// `v` if it is finite and within `range`, else the message of [`parse_in`]: for values that
/// did not come through a parser (set in code, read from a file).
pub fn check_in(v: f64, range: impl RangeBounds<f64>, what: &str) -> Result<f64, String> {
    if v.is_finite() && range.contains(&v) {
        Ok(v)
    } else {
        Err(format!("expected {what} in {}", interval(&range)))
    }
}

/// `range` in interval notation: `(0, 86400]`, `[0, inf)`.
pub fn interval(range: &impl RangeBounds<f64>) -> String {
    let mut s = String::new();
    match range.start_bound() {
        Bound::Included(a) => {
            let _ = write!(s, "[{}", compact(*a));
        }
        Bound::Excluded(a) => {
            let _ = write!(s, "({}", compact(*a));
        }
        Bound::Unbounded => s.push_str("(-inf"),
    }
    s.push_str(", ");
    match range.end_bound() {
        Bound::Included(b) => {
            let _ = write!(s, "{}]", compact(*b));
        }
        Bound::Excluded(b) => {
            let _ = write!(s, "{})", compact(*b));
        }
        Bound::Unbounded => s.push_str("inf)"),
    }
    s
}

/// `x` (an `f32` or `f64`) as a short string: plain digits for ordinary magnitudes, scientific
/// notation beyond (`Display` of `1e300` is 301 digits, of `1e-300` a wall of zeros). An `f32`
/// prints as typed (`1e-37`, not its `f64` widening).
pub fn compact<T>(x: T) -> String
where
    T: Copy + Into<f64> + std::fmt::Display + std::fmt::LowerExp,
{
    let a = x.into().abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_in_accepts_the_range_and_names_it_otherwise() {
        let r = (Bound::Excluded(0.0), Bound::Included(86400.0));
        assert_eq!(parse_in("60", r, "seconds"), Ok(60.0));
        assert_eq!(parse_in("86400", r, "seconds"), Ok(86400.0));
        for bad in ["0", "-1", "86400.5", "1e300", "inf", "-inf", "NaN", "x", ""] {
            assert_eq!(
                parse_in(bad, r, "seconds"),
                Err("expected seconds in (0, 86400]".into()),
                "{bad}"
            );
        }
        assert_eq!(parse_in("0", 0.0..=1e6, "a factor"), Ok(0.0));
        assert_eq!(
            parse_in("2e6", 0.0..1e6, "a factor").unwrap_err(),
            "expected a factor in [0, 1000000)"
        );
    }

    #[test]
    fn parse_count_accepts_whole_numbers_in_range_in_any_notation() {
        assert_eq!(parse_count::<u32>("7", 2..=10, "runs"), Ok(7));
        assert_eq!(
            parse_count::<usize>("1e6", 0..=1_000_000, "vehicles"),
            Ok(1_000_000)
        );
        assert_eq!(parse_count::<u64>("-0", 0..=5, "x"), Ok(0));
        assert_eq!(parse_count::<i32>("-3", -5..=5, "x"), Ok(-3));
        assert_eq!(
            parse_count::<u64>(" 18446744073709551615 ", 0..=u64::MAX, "a seed"),
            Ok(u64::MAX)
        );
        for bad in [
            "1",
            "11",
            "-1",
            "NaN",
            "inf",
            "-inf",
            "1e300",
            "2.5",
            "4294967296",
            "x",
            "",
            "18446744073709551616",
        ] {
            assert_eq!(
                parse_count::<u32>(bad, 2..=10, "a number of runs"),
                Err("expected a number of runs in 2..=10".into()),
                "{bad}"
            );
        }
        // An id is written in digits: 1e3 names no node.
        assert_eq!(parse_id::<u32>("1000", 0..=2000, "a node id"), Ok(1000));
        for bad in ["1e3", "-1", "2001", "1.0", ""] {
            assert_eq!(
                parse_id::<u32>(bad, 0..=2000, "a node id"),
                Err("expected a node id in 0..=2000".into()),
                "{bad}"
            );
        }
        // Scientific notation beyond 2^53 is not trusted to name one integer.
        assert!(parse_count::<u64>("1e19", 0..=u64::MAX, "x").is_err());
        assert_eq!(
            check_count(3usize, 1..=2, "threads"),
            Err("expected threads in 1..=2".into())
        );
        assert_eq!(check_count(2usize, 1..=2, "threads"), Ok(2));
    }

    #[test]
    fn ensure_memory_refuses_what_no_machine_has() {
        assert_eq!(ensure_memory(1 << 20, "a test"), Ok(()));
        let e = ensure_memory(usize::MAX / 2, "--vehicles 1").unwrap_err();
        assert!(
            e.starts_with("--vehicles 1 needs about ")
                && e.ends_with("GB of memory, more than this process can allocate"),
            "{e}"
        );
        assert_eq!(human_bytes(512), "512 B");
        assert_eq!(human_bytes(3_200_000), "3.2 MB");
    }

    #[test]
    fn compact_keeps_ordinary_numbers_and_shortens_extremes() {
        assert_eq!(compact(2.5), "2.5");
        assert_eq!(compact(-1.0), "-1");
        assert_eq!(compact(86400.0), "86400");
        assert_eq!(compact(0.0), "0");
        assert_eq!(compact(1e300), "1e300");
        assert_eq!(compact(1e-300), "1e-300");
        assert_eq!(compact(f64::INFINITY), "inf");
        assert_eq!(compact(1e-37f32), "1e-37");
        assert_eq!(compact(130f32), "130");
    }
}
