//! Algorithm 3 of the paper: the transform from an arc's traffic to its weight as a next arc.
//!
//! The paper says only "based on state, a quadratic fundamental-diagram transformation is applied
//! on edge traffic". We take the quadratic fundamental diagram literally: Greenshields' flow
//! `q(k) = vf k (1 - k/kj)` is a parabola with its peak at the critical density `kc = kj/2`, and
//! on its falling (congested) branch `q/q_max = 1 - ((k - kc)/(kj - kc))^2`. With alpha as the
//! critical occupancy and beta as the jam occupancy:
//!
//! - free state (`occ <= alpha`): the arc is below capacity and takes whoever comes: weight 1;
//! - normal state (`alpha < occ <= beta`): `1 - ((occ - alpha)/(beta - alpha))^2`, the share of
//!   its peak flow the arc still carries, falling from 1 to 0 with zero slope at alpha;
//! - jam state (`occ > beta`): 0.
//!
//! Every weight is then raised to at least `jam_weight` (> 0), so a jammed arc is still chosen now
//! and then (traffic in a real jam still creeps in) and the weights never sum to zero.
//! `uniform` gives every arc weight 1 (a pure random walk), for comparison and tests.

use serde::Deserialize;

/// How an arc's traffic becomes its weight as the next arc at a node (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TurnTransform {
    /// The quadratic fundamental diagram's congested branch (the default).
    #[default]
    Greenshields,
    /// Every arc weighs 1: a pure random walk, for comparison and tests.
    Uniform,
}

impl TurnTransform {
    /// Value stored in `ModelParams::turn_transform` of the snapshot header.
    pub fn code(self) -> u32 {
        match self {
            TurnTransform::Greenshields => 0,
            TurnTransform::Uniform => 1,
        }
    }
    /// Name as in the config file and the logs (`greenshields`, `uniform`).
    pub fn name(self) -> &'static str {
        match self {
            TurnTransform::Greenshields => "greenshields",
            TurnTransform::Uniform => "uniform",
        }
    }

    /// Weight of an arc at occupancy `occ`; always in `[jam_weight, 1]`.
    #[inline]
    pub fn weight(self, occ: f32, alpha: f32, beta: f32, jam_weight: f32) -> f32 {
        match self {
            TurnTransform::Uniform => 1.0,
            TurnTransform::Greenshields => {
                let w = if occ <= alpha {
                    1.0
                } else if occ <= beta {
                    let x = (occ - alpha) / (beta - alpha);
                    1.0 - x * x
                } else {
                    0.0
                };
                w.max(jam_weight)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greenshields_by_state() {
        let t = TurnTransform::Greenshields;
        let w = |o| t.weight(o, 0.1, 0.3, 0.05);
        assert_eq!(w(0.0), 1.0);
        assert_eq!(w(0.1), 1.0);
        assert!((w(0.2) - 0.75).abs() < 1e-6);
        assert!((w(0.3) - 0.05).abs() < 1e-6);
        assert_eq!(w(0.9), 0.05);
        // Non-increasing.
        let mut prev = f32::INFINITY;
        for i in 0..100 {
            let v = w(i as f32 * 0.005);
            assert!(v <= prev);
            prev = v;
        }
        assert_eq!(TurnTransform::Uniform.weight(0.9, 0.1, 0.3, 0.05), 1.0);
    }
}
