//! Algorithm 2 of the paper: the speed on an arc from its occupancy, in two variants.
//!
//! Both take the occupancy `occ` (see [`crate::model_tables`] for how each variant measures it),
//! the thresholds `alpha < beta`, and the arc's free-flow speed `vf` and jam speed `vj` (m/s, with
//! `0 < vj <= vf`). Both return a speed in `[vj, vf]`.

use serde::Deserialize;

/// Which speed law the model runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SpeedLaw {
    /// vf up to alpha, linear down to vj at beta, vj above (the default).
    #[default]
    Continuous,
    /// Algorithm 2 as printed in the paper (discontinuous; kept for reproduction).
    Paper,
}

impl SpeedLaw {
    /// Value stored in `ModelParams::speed_law` of the snapshot header.
    pub fn code(self) -> u32 {
        match self {
            SpeedLaw::Continuous => 0,
            SpeedLaw::Paper => 1,
        }
    }
    /// Name as in the config file and the logs (`continuous`, `paper`).
    pub fn name(self) -> &'static str {
        match self {
            SpeedLaw::Continuous => "continuous",
            SpeedLaw::Paper => "paper",
        }
    }
    /// Speed (m/s) at occupancy `occ` under this law.
    #[inline]
    pub fn speed(self, occ: f32, alpha: f32, beta: f32, vf: f32, vj: f32) -> f32 {
        match self {
            SpeedLaw::Continuous => continuous_speed(occ, alpha, beta, vf, vj),
            SpeedLaw::Paper => paper_speed(occ, alpha, beta, vf, vj),
        }
    }
}

/// Algorithm 2 exactly as printed: `v = vf`; if `occ < beta and occ <= alpha` then
/// `v = (vf - vj)(1 - occ) + vj`; else if `occ > beta` then `v = vj`. The middle state
/// (`alpha < occ <= beta`) therefore keeps the free-flow speed, a jump up from the first branch.
///
/// The first branch drops below `vj` only when `occ > 1`, which needs `alpha > 1`; the result is
/// clamped to `[vj, vf]` so the "never below jam speed" bound holds for every configuration.
#[inline]
pub fn paper_speed(occ: f32, alpha: f32, beta: f32, vf: f32, vj: f32) -> f32 {
    let v = if occ < beta && occ <= alpha {
        (vf - vj) * (1.0 - occ) + vj
    } else if occ > beta {
        vj
    } else {
        vf
    };
    v.clamp(vj, vf)
}

/// The continuous three-regime speed-density law: free flow (`vf`) up to `alpha`, a straight line
/// from `vf` at `alpha` to `vj` at `beta`, jam speed (`vj`) beyond. Continuous and monotone
/// non-increasing in `occ`.
#[inline]
pub fn continuous_speed(occ: f32, alpha: f32, beta: f32, vf: f32, vj: f32) -> f32 {
    if occ <= alpha {
        vf
    } else if occ >= beta {
        vj
    } else {
        let v = vf - (vf - vj) * ((occ - alpha) / (beta - alpha));
        v.clamp(vj, vf)
    }
}

/// The paper's three arc states (Algorithm 3): below alpha free flow, up to beta normal, above jam.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum TrafficState {
    /// Occupancy at most alpha.
    Free = 0,
    /// Occupancy above alpha, at most beta.
    Normal = 1,
    /// Occupancy above beta.
    Jam = 2,
}

/// The state of an arc at occupancy `occ`.
#[inline]
pub fn traffic_state(occ: f32, alpha: f32, beta: f32) -> TrafficState {
    if occ <= alpha {
        TrafficState::Free
    } else if occ <= beta {
        TrafficState::Normal
    } else {
        TrafficState::Jam
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const A: f32 = 0.1;
    const B: f32 = 0.35;
    const VF: f32 = 20.0;
    const VJ: f32 = 2.0;
    const EPS: f32 = 1e-4;

    #[test]
    fn paper_every_branch_at_and_around_the_thresholds() {
        // First branch (occ <= alpha and < beta): linear in (1 - occ).
        assert_eq!(paper_speed(0.0, A, B, VF, VJ), VF);
        let at = |o: f32| (VF - VJ) * (1.0 - o) + VJ;
        assert!((paper_speed(A - EPS, A, B, VF, VJ) - at(A - EPS)).abs() < 1e-4);
        assert!((paper_speed(A, A, B, VF, VJ) - at(A)).abs() < 1e-4);
        // Just above alpha, up to and including beta: the literal fall-through keeps vf.
        assert_eq!(paper_speed(A + EPS, A, B, VF, VJ), VF);
        assert_eq!(paper_speed(0.2, A, B, VF, VJ), VF);
        assert_eq!(paper_speed(B, A, B, VF, VJ), VF);
        // Above beta: jam speed.
        assert_eq!(paper_speed(B + EPS, A, B, VF, VJ), VJ);
        assert_eq!(paper_speed(5.0, A, B, VF, VJ), VJ);
        // The discontinuity at alpha is real: speed jumps up.
        assert!(paper_speed(A + EPS, A, B, VF, VJ) > paper_speed(A, A, B, VF, VJ));
    }

    #[test]
    fn paper_first_branch_needs_both_conditions() {
        // alpha >= beta cannot be configured, but the `occ < beta` half of the test still matters
        // when alpha is large: occ in (beta, alpha] is not in the first branch.
        assert_eq!(paper_speed(0.5, 0.6, 0.4, VF, VJ), VJ);
        // occ > 1 with a huge alpha would go below vj: clamped.
        assert_eq!(paper_speed(3.0, 4.0, 5.0, VF, VJ), VJ);
    }

    #[test]
    fn continuous_every_branch_at_and_around_the_thresholds() {
        assert_eq!(continuous_speed(0.0, A, B, VF, VJ), VF);
        assert_eq!(continuous_speed(A - EPS, A, B, VF, VJ), VF);
        assert_eq!(continuous_speed(A, A, B, VF, VJ), VF);
        let just_above = continuous_speed(A + EPS, A, B, VF, VJ);
        assert!(just_above < VF && VF - just_above < 0.01, "{just_above}");
        let mid = continuous_speed((A + B) / 2.0, A, B, VF, VJ);
        assert!((mid - (VF + VJ) / 2.0).abs() < 1e-3, "{mid}");
        let just_below_b = continuous_speed(B - EPS, A, B, VF, VJ);
        assert!(
            just_below_b > VJ && just_below_b - VJ < 0.01,
            "{just_below_b}"
        );
        assert_eq!(continuous_speed(B, A, B, VF, VJ), VJ);
        assert_eq!(continuous_speed(B + EPS, A, B, VF, VJ), VJ);
        assert_eq!(continuous_speed(100.0, A, B, VF, VJ), VJ);
    }

    #[test]
    fn states_split_at_alpha_and_beta() {
        assert_eq!(traffic_state(A, A, B), TrafficState::Free);
        assert_eq!(traffic_state(A + EPS, A, B), TrafficState::Normal);
        assert_eq!(traffic_state(B, A, B), TrafficState::Normal);
        assert_eq!(traffic_state(B + EPS, A, B), TrafficState::Jam);
    }

    fn params() -> impl Strategy<Value = (f32, f32, f32, f32)> {
        (0.0f32..2.0, 0.001f32..2.0, 1.0f32..60.0, 0.01f32..1.0)
            .prop_map(|(a, gap, vf, jfrac)| (a, a + gap, vf, vf * jfrac))
    }

    proptest! {
        #[test]
        fn continuous_is_monotone_non_increasing((a, b, vf, vj) in params(),
                                                 o1 in 0.0f32..5.0, o2 in 0.0f32..5.0) {
            let (lo, hi) = if o1 <= o2 { (o1, o2) } else { (o2, o1) };
            prop_assert!(continuous_speed(hi, a, b, vf, vj) <= continuous_speed(lo, a, b, vf, vj));
        }

        #[test]
        fn both_laws_stay_within_jam_and_free_flow((a, b, vf, vj) in params(), o in 0.0f32..10.0) {
            for law in [SpeedLaw::Continuous, SpeedLaw::Paper] {
                let v = law.speed(o, a, b, vf, vj);
                prop_assert!(v >= vj && v <= vf, "{law:?} {v}");
            }
        }
    }
}
