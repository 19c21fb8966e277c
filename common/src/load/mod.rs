//! Network loaders. Every error names the file and line and says what was expected.
//!
//! | spec / function | files | coordinates | arc length (m) | arcs |
//! |---|---|---|---|---|
//! | `builtin[:NAME]`, [`builtin::load`] | none (synthetic `city`, `small`) | planar metres | geometry | two per street |
//! | `sstd:PREFIX`, [`sstd::load`] | `PREFIX.cnode` `NodeID X Y`, `PREFIX.cedge` `EdgeID Start End L2Distance` | lon/lat if every \|x\| <= 180 and \|y\| <= 90, else planar | great-circle between endpoints (lon/lat), else L2Distance x metres per unit ([`sstd::default_metres_per_unit`]) | two per edge (undirected) |
//! | `dimacs:PREFIX`, [`dimacs::load`] | `PREFIX.gr[.gz]` (`p sp n m`, `a u v w`), optional `PREFIX.co[.gz]` (`v id x y`, lon/lat x 1e6) | lon/lat with `.co`, else all 0 (planar) | `-d`: w / 10 (decimetres); `-t`: w x [`dimacs::METRES_PER_TIME_UNIT`] | one per `a` line, reverse arcs become twins |
//! | `osm:FILE.osm.pbf`, [`osm::load`] | an OpenStreetMap PBF extract (feature `osm`), cached ([`osm::cache`]) | lon/lat | haversine between consecutive way nodes | per way segment: two twins, or one for a one-way road |
//! | profile CSV, [`profile::load`] | `from,to,time,travel_time` | all 0 (planar) | 1 m (no geometry) | one per distinct (from, to) |
//!
//! Shared policies:
//! - Lengths below [`MIN_LENGTH_M`] (zero-length edges, weight-0 arcs) are raised to it, so every
//!   travel time is positive; lengths above [`MAX_LENGTH_M`] are refused with the line, so every
//!   travel time is finite.
//! - Every count a file declares must be backed by what the file holds: a DIMACS `p` line's
//!   node count and the largest node id of a profile CSV are at most one node per byte of the
//!   file, so memory is sized by the file, never by a number in it. Input
//!   files are read up to [`MAX_INPUT_BYTES`].
//! - Self-loop edges/arcs (`u == v`) in SSTD and DIMACS files are dropped: they never lie on a
//!   shortest path and a loop would only add a degenerate "road" to the traffic model.
//! - Parallel edges are kept, each as its own arcs.
//! - Categories come from the arc length through [`crate::CategoryTable::classify`]; profile
//!   arcs, which have no length, are category 0; OpenStreetMap arcs get theirs from the highway
//!   class and `maxspeed` ([`osm::rules`]).
//!
//! See `docs/NETWORKS.md` for the user-facing description.

pub mod builtin;
pub mod dimacs;
pub mod osm;
pub mod profile;
pub mod sstd;
pub(crate) mod text;

pub use text::{read_text, MAX_INPUT_BYTES};

/// The smallest arc length (m) a loader produces: 0.1 m, one DIMACS distance unit (a decimetre),
/// so a clamped zero-length arc is never longer than the shortest real arc of a DIMACS file.
pub const MIN_LENGTH_M: f32 = 0.1;

/// The longest arc a loader accepts (m): 10,000 km, a quarter of the equator. A longer arc is
/// a broken file (a stray exponent in a distance column, a scale meant for another file), and
/// refusing it keeps every travel time the model derives from a length (length / speed, with
/// speeds bounded as in docs/CONFIG.md) finite in `f32`.
pub const MAX_LENGTH_M: f64 = 1e7;

/// `length_m` raised to [`MIN_LENGTH_M`].
pub fn clamp_length(length_m: f64) -> f32 {
    (length_m as f32).max(MIN_LENGTH_M)
}

/// [`clamp_length`] of a length that must be at most [`MAX_LENGTH_M`]; the error says so
/// (the caller adds the file, line and field).
pub fn checked_length(length_m: f64) -> Result<f32, String> {
    if length_m <= MAX_LENGTH_M {
        Ok(clamp_length(length_m))
    } else {
        Err(format!(
            "an arc length of at most {MAX_LENGTH_M:e} m (10,000 km), found {} m",
            crate::bounded::compact(length_m)
        ))
    }
}
