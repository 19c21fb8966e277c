//! SSTD 2005 road networks (Li et al., "On Trip Planning Queries in Spatial Databases"):
//! `PREFIX.cnode` with lines `NodeID X Y` and `PREFIX.cedge` with lines
//! `EdgeID StartNodeID EndNodeID L2Distance`, single-space separated, no header, undirected edges.
//!
//! - Node ids must be `0..n-1`, listed in order (the published files are); anything else is an
//!   error naming the line.
//! - **Coordinates.** If every `|x| <= 180` and `|y| <= 90` the coordinates are longitude/latitude
//!   (`cal`) and an edge's length is the great-circle distance between its endpoints: the file's
//!   L2Distance is in degrees, which is not a length (a degree of longitude at 42 N is 25 % shorter
//!   than at the equator). The column is still parsed and checked (finite, >= 0). Otherwise the
//!   coordinates are planar and the length is `L2Distance x metres_per_unit`.
//! - **Scale of the planar files.** OL and TG are normalised to `[0, 10000]` with no unit given.
//!   [`default_metres_per_unit`] picks realistic extents:
//!   - `OL` (Oldenburg, Germany): the road map spans roughly 25 km, so **2.5 m per unit**; the
//!     median edge (53 units) then is 133 m, a city block.
//!   - `TG` (San Joaquin County, California): the county is about 90 km north to south, so
//!     **9 m per unit**; the median edge (17 units) is 153 m, the 90th percentile 690 m.
//!   - any other stem: 1 m per unit. [`load_with_scale`] overrides the scale (and forces the
//!     planar interpretation) for other files.
//! - Edges with length below [`super::MIN_LENGTH_M`] are raised to it, edges longer than
//!   [`super::MAX_LENGTH_M`] are refused with their line; self-loop edges are dropped; parallel
//!   edges are kept (OL has 6, TG 77 exact duplicates).
//! - The network name is the file stem (`cal`, `OL`, `TG`).

use std::path::Path;

use super::checked_length;
use super::text::{fields, numbered_lines, parse, parse_finite, read_text, stem, with_suffix};
use crate::network::{haversine_m, Coord};
use crate::{CategoryTable, CoordSystem, LoadError, NetworkBuilder, NodeId, RoadNetwork};

/// Metres per planar unit for the known SSTD stems (see the module doc); 1.0 otherwise.
pub fn default_metres_per_unit(stem: &str) -> f64 {
    match stem {
        "OL" => 2.5,
        "TG" => 9.0,
        _ => 1.0,
    }
}

/// Loads `PREFIX.cnode` / `PREFIX.cedge`, detecting lon/lat vs planar coordinates.
pub fn load(prefix: &Path, categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
    load_with_scale(prefix, categories, None)
}

/// Like [`load`]; with `Some(metres_per_unit)` the coordinates are taken as planar with that
/// scale, whatever their range (for files whose planar coordinates happen to fit in +-180/+-90).
pub fn load_with_scale(
    prefix: &Path,
    categories: &CategoryTable,
    metres_per_unit: Option<f64>,
) -> Result<RoadNetwork, LoadError> {
    let node_path = with_suffix(prefix, ".cnode");
    let edge_path = with_suffix(prefix, ".cedge");
    if let Some(s) = metres_per_unit {
        if !(s.is_finite() && s > 0.0) {
            return Err(LoadError::file(
                prefix,
                format!(
                    "metres per unit must be a positive finite number, got {}",
                    crate::bounded::compact(s)
                ),
            ));
        }
    }
    let coords = read_nodes(&node_path)?;
    let n = coords.len();
    let lonlat = metres_per_unit.is_none()
        && coords
            .iter()
            .all(|c| c.x.abs() <= 180.0 && c.y.abs() <= 90.0);
    let name = stem(prefix);
    let scale = metres_per_unit.unwrap_or_else(|| default_metres_per_unit(&name));

    let mut b = NetworkBuilder::new(name);
    for c in &coords {
        b.add_node(c.x, c.y);
    }
    let text = read_text(&edge_path)?;
    let layout = "EdgeID StartNodeID EndNodeID L2Distance";
    let mut seen_edge = false;
    for (ln, line) in numbered_lines(&text) {
        seen_edge = true;
        let [id, s, e, d] = fields::<4>(&edge_path, ln, line, layout)?;
        parse::<u64>(&edge_path, ln, id, "EdgeID", "a non-negative integer")?;
        let node = |tok: &str, name: &str| -> Result<NodeId, LoadError> {
            let v: u64 = parse(&edge_path, ln, tok, name, "a non-negative integer node id")?;
            if v as usize >= n {
                return Err(LoadError::at_line(
                    &edge_path,
                    ln,
                    format!(
                        "field {name}: expected a node id below {n} (the node count of {}), found {v}",
                        node_path.display()
                    ),
                ));
            }
            Ok(v as NodeId)
        };
        let (u, v) = (node(s, "StartNodeID")?, node(e, "EndNodeID")?);
        let dist = parse_finite(&edge_path, ln, d, "L2Distance")?;
        if dist < 0.0 {
            return Err(LoadError::at_line(
                &edge_path,
                ln,
                format!("field L2Distance: expected a distance >= 0, found '{d}'"),
            ));
        }
        if u == v {
            continue; // self loop: dropped (see the module doc of `load`)
        }
        let metres = if lonlat {
            haversine_m(coords[u as usize], coords[v as usize])
        } else {
            dist * scale
        };
        let len = checked_length(metres).map_err(|why| {
            let what = if lonlat {
                "the great-circle length between its nodes".to_string()
            } else {
                format!(
                    "field L2Distance: '{d}' x {} m per unit",
                    crate::bounded::compact(scale)
                )
            };
            LoadError::at_line(&edge_path, ln, format!("{what}: expected {why}"))
        })?;
        b.add_edge(u, v, len, categories.classify(len));
    }
    if !seen_edge {
        return Err(LoadError::file(
            &edge_path,
            format!("empty file: expected lines `{layout}`"),
        ));
    }
    let system = if lonlat {
        CoordSystem::LonLat
    } else {
        CoordSystem::Planar {
            metres_per_unit: scale,
        }
    };
    Ok(b.build(system, categories.clone()))
}

/// Parses `NodeID X Y` lines; ids must run 0, 1, 2, ... in order.
fn read_nodes(path: &Path) -> Result<Vec<Coord>, LoadError> {
    let text = read_text(path)?;
    let mut coords = Vec::with_capacity(text.len() / 27);
    for (ln, line) in numbered_lines(&text) {
        let [id, x, y] = fields::<3>(path, ln, line, "NodeID X Y")?;
        let id: u64 = parse(path, ln, id, "NodeID", "a non-negative integer")?;
        if id != coords.len() as u64 {
            return Err(LoadError::at_line(
                path,
                ln,
                format!(
                    "field NodeID: expected {} (node ids must be 0..n-1 in order), found {id}",
                    coords.len()
                ),
            ));
        }
        let x = parse_finite(path, ln, x, "X")?;
        let y = parse_finite(path, ln, y, "Y")?;
        coords.push(Coord { x, y });
    }
    if coords.is_empty() {
        return Err(LoadError::file(
            path,
            "empty file: expected lines `NodeID X Y`",
        ));
    }
    Ok(coords)
}
