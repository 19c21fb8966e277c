//! The per-snapshot data the page gets: each arc's predicted delay factor (travel time read
//! under the snapshot's read rule / the network's free-flow time) in one slot, quantized to one
//! byte (docs/VIEW.md, "Delay factors"). One byte per arc keeps a cal snapshot's slot at 43 KB
//! and Maine's at 0.4 MB, where the float values of every slot would be 100 times more.

use tdroute_common::snapshot::SnapshotView;
use tdroute_common::RoadNetwork;

/// Bytes before the per-arc codes: `u64` snapshot sequence, `u32` slot, `u32` n_arcs.
pub const DELAYS_HEADER: usize = 16;
/// Code of an arc without a factor (its free-flow time is zero or not finite).
pub const NO_FACTOR: u8 = 255;
/// Codes per unit of factor: code `c < 255` stands for factor `1 + c / 32` (1 to 8.94).
pub const CODES_PER_UNIT: f32 = 32.0;

/// The code of `factor` (travel time / free-flow time): factors at or below 1 (free flow, or
/// faster) are 0, those past 8.94 are 254, and a factor that is not a number is [`NO_FACTOR`].
pub fn quantize(factor: f32) -> u8 {
    if factor.is_nan() {
        return NO_FACTOR;
    }
    let c = ((factor - 1.0) * CODES_PER_UNIT).round();
    if c <= 0.0 {
        0
    } else if c >= 254.0 {
        254
    } else {
        c as u8
    }
}

/// The factor a code stands for (`None` for [`NO_FACTOR`]); what the page computes.
pub fn factor_of(code: u8) -> Option<f32> {
    (code != NO_FACTOR).then(|| 1.0 + code as f32 / CODES_PER_UNIT)
}

/// The delay bytes of slot `slot` (clamped to the last) of a snapshot of `net` that passed
/// validation (at least its summary half, so every arc's values can be read): the 16-byte
/// header, then one code per arc in CSR order.
pub fn encode(net: &RoadNetwork, view: &SnapshotView<'_>, seq: u64, slot: usize) -> Vec<u8> {
    let k = slot.min(view.n_slots().saturating_sub(1));
    let m = net.n_arcs().min(view.header.n_arcs as usize);
    let mut out = Vec::with_capacity(DELAYS_HEADER + m);
    out.extend_from_slice(&seq.to_le_bytes());
    out.extend_from_slice(&(k as u32).to_le_bytes());
    out.extend_from_slice(&(m as u32).to_le_bytes());
    for a in 0..m {
        let ff = net.free_flow_time_s(a);
        let code = if ff > 0.0 && ff.is_finite() {
            quantize(view.arc(a).get(k) / ff)
        } else {
            NO_FACTOR
        };
        out.push(code);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use tdroute_common::{CategoryTable, NetworkSpec, Snapshot};

    #[test]
    fn quantize_at_the_extremes() {
        assert_eq!(quantize(1.0), 0);
        assert_eq!(quantize(0.5), 0);
        assert_eq!(quantize(-3.0), 0);
        assert_eq!(quantize(f32::NEG_INFINITY), 0);
        assert_eq!(quantize(2.0), 32);
        assert_eq!(quantize(8.9), 253); // (8.9 - 1) * 32 = 252.8
        assert_eq!(quantize(1e30), 254);
        assert_eq!(quantize(f32::INFINITY), 254);
        assert_eq!(quantize(f32::NAN), NO_FACTOR);
        for c in 0..=254u8 {
            assert_eq!(quantize(factor_of(c).unwrap()), c, "code {c} round-trips");
        }
        assert_eq!(factor_of(NO_FACTOR), None);
    }

    /// The codes against the obvious computation from the published profile, on a snapshot
    /// whose values are all honest (so the read rule reads them as published).
    #[test]
    fn codes_follow_the_profile_of_the_slot() {
        let spec: NetworkSpec = "builtin:small".parse().unwrap();
        let net = spec.load(&CategoryTable::default()).unwrap();
        let slots = 4;
        let mut s = Snapshot::free_flow(&net, slots, 60.0);
        for a in 0..net.n_arcs() {
            for k in 0..slots {
                s.tt[a * slots + k] *= 1.0 + ((a * 7 + k * 3) % 11) as f32 * 0.4;
            }
        }
        s.seal();
        let view = s.view();
        for slot in [0, 2, slots - 1, slots + 5] {
            let b = encode(&net, &view, 9, slot);
            let k = slot.min(slots - 1);
            assert_eq!(u64::from_le_bytes(b[..8].try_into().unwrap()), 9);
            assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()) as usize, k);
            assert_eq!(b.len(), DELAYS_HEADER + net.n_arcs());
            for a in 0..net.n_arcs() {
                let want = 1.0 + ((a * 7 + k * 3) % 11) as f32 * 0.4;
                let got = factor_of(b[DELAYS_HEADER + a]).unwrap();
                assert!(
                    (got - want).abs() <= 0.5 / CODES_PER_UNIT + 1e-4,
                    "arc {a} slot {k}: {got} vs {want}"
                );
            }
        }
    }
}
