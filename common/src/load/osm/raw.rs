//! What the PBF decoder ([`super::pbf`], feature `osm`) hands to the graph builder
//! ([`super::graph`]): plain data, compiled without the decoder so that the builder and the
//! cache build and test in every configuration.

use super::rules::Direction;
use super::ReadCounts;

/// One way the car rules admit, its nodes at `refs[start..end]` of [`RawOsm::refs`].
#[derive(Debug, Clone, Copy)]
pub struct RawWay {
    /// First index into [`RawOsm::refs`].
    pub start: usize,
    /// One past the last.
    pub end: usize,
    /// Directions a car may drive.
    pub direction: Direction,
    /// Free-flow speed along the node order (km/h).
    pub forward_kmh: f64,
    /// Against it (km/h).
    pub backward_kmh: f64,
    /// Index into [`RawOsm::classes`] of its highway class.
    pub class: usize,
}

/// What a PBF file holds for the car network.
#[derive(Debug, Default)]
pub struct RawOsm {
    /// Every node: (OSM id, latitude, longitude in 1e-7 degrees), in file order.
    pub nodes: Vec<(i64, i32, i32)>,
    /// Node ids of the admitted ways, concatenated.
    pub refs: Vec<i64>,
    /// The admitted ways.
    pub ways: Vec<RawWay>,
    /// Highway class names, indexed by [`RawWay::class`].
    pub classes: Vec<String>,
    /// Counts for the report.
    pub counts: ReadCounts,
}
