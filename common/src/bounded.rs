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
