//! The range of departures the engine answers, and a departure on a snapshot's relative clock.

/// How far (s) a departure may lie before or after the snapshot's start `t0_s`.
///
/// The search computes on the snapshot's own clock (`t - t0_s`, `cost.rs`), so the precision
/// of a route's times depends on this offset only: an `f64` offset of at most 1e9 s (about 32
/// years) has a resolution of 1.2e-7 s or better, so a route of thousands of arcs keeps its
/// travel time to well under a millisecond. Farther departures (1e16 s has a resolution of 2 s,
/// 1e300 s swallows every travel time) and non-finite ones are refused with
/// [`crate::RouteError::DepartureOutOfRange`] rather than answered wrong (docs/ROUTING.md, "Departure
/// range"). Beyond the last slot the last values hold, so every departure in the range has a
/// well-defined answer.
pub const MAX_DEPARTURE_OFFSET_S: f64 = 1e9;

/// `depart_s` on the relative clock of a snapshot starting at `t0_s` (`depart_s - t0_s`), or
/// `None` if it is refused: farther than [`MAX_DEPARTURE_OFFSET_S`] from `t0_s`, or not a
/// number. For a caller that checks a departure before it asks (the engine's own answer is
/// [`crate::RouteError::DepartureOutOfRange`]).
pub fn relative_departure(depart_s: f64, t0_s: f64) -> Option<f64> {
    let rel = depart_s - t0_s;
    // Written so that NaN (of either) is refused too.
    (rel.abs() <= MAX_DEPARTURE_OFFSET_S).then_some(rel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_departure_range_is_closed_and_refuses_what_is_not_a_number() {
        let t0 = 1e12;
        let m = MAX_DEPARTURE_OFFSET_S;
        assert_eq!(relative_departure(t0 + m, t0), Some(m));
        assert_eq!(relative_departure(t0 - m, t0), Some(-m));
        assert_eq!(relative_departure(t0 + 1.5, t0), Some(1.5));
        for bad in [
            t0 + 1.001 * m,
            t0 - 1.001 * m,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
        ] {
            assert_eq!(relative_departure(bad, t0), None, "{bad}");
        }
        assert_eq!(relative_departure(0.0, f64::NAN), None);
    }
}
