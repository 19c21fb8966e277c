//! The read rule: how a consumer reads a travel time, whatever the payload holds
//! (docs/WIRE.md, "Reading a value").
//!
//! Value `k < n_slots - 1` of arc `a` reads as itself when it is finite and at least the arc's
//! published minimum `min[a]`, and as `min[a]` otherwise (NaN, infinite, zero, negative or
//! below the minimum); the last slot reads as the arc's published `last[a]`, never from the
//! values. On a snapshot that passed validation `min[a]` is finite and positive and
//! `min[a] <= last[a] < inf`, so every value read is finite, positive and at least `min[a]`:
//! lower bounds built from the minima (the search's potentials) hold for exactly the values a
//! search uses, and no value in the bulk can crash, stall or mislead it, whether or not the
//! bulk has been checked yet. An honest producer's values read as themselves.

/// One arc's travel times under the read rule: cheap to make (two numbers and a slice) and
/// to read ([`Self::get`] is a bounds check and two comparisons).
#[derive(Debug, Clone, Copy)]
pub struct ArcValues<'a> {
    /// Slots `0..n_slots - 1` of the arc, as published.
    head: &'a [f32],
    min: f32,
    last: f32,
}

impl<'a> ArcValues<'a> {
    /// The arc whose slots `0..n_slots - 1` are `head` and whose published summaries are `min`
    /// and `last`. `last` is read under the rule too (it is never below `min` and never
    /// infinite), so even an unvalidated summary gives finite values when `min` is finite.
    #[inline(always)]
    pub fn new(head: &'a [f32], min: f32, last: f32) -> Self {
        ArcValues {
            head,
            min,
            last: read(last, min),
        }
    }

    /// The value of slot `k` under the read rule (slots past the last read as the last).
    #[inline(always)]
    pub fn get(&self, k: usize) -> f32 {
        match self.head.get(k) {
            Some(&v) => read(v, self.min),
            None => self.last,
        }
    }

    /// The arc's published minimum: no value read is below it.
    #[inline(always)]
    pub fn min(&self) -> f32 {
        self.min
    }

    /// Where slot `k`'s value is in memory (for a prefetch), if it is read from the values.
    #[inline(always)]
    pub fn address(&self, k: usize) -> Option<&'a f32> {
        self.head.get(k)
    }
}

/// The rule for one value: `v` if `min <= v < inf`, else `min`.
#[inline(always)]
pub fn read(v: f32, min: f32) -> f32 {
    if v >= min && v <= f32::MAX {
        v
    } else {
        min
    }
}
