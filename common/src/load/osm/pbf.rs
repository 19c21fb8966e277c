//! Reading an `.osm.pbf` file with the `osmpbf` crate: every node's position, the ways the car
//! rules ([`super::rules`]) admit, and the counts the import report prints.
//!
//! The file is decoded from memory (the bytes the cache key was hashed from, so the two always
//! agree). `osmpbf` returns an error for most damage, but a few corrupt values make it panic
//! (an unknown relation member type, an overflowing delta in a debug build): the decoding runs
//! under `catch_unwind`, with the panic's own message kept off stderr, and such a file is
//! refused like any other corrupt one.

use std::cell::Cell;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::Once;

use osmpbf::{Element, ElementReader, RelMemberType};

use super::raw::{RawOsm, RawWay};
use super::rules::{car_way, Direction, Excluded, OsmRules};
use super::RestrictionCounts;
use crate::LoadError;

/// Node positions plus way references a file may hold per byte of it. Real extracts hold
/// well under one per byte; a "compression bomb" would hold millions, and is refused before
/// it exhausts memory.
pub const MAX_ELEMENTS_PER_BYTE: usize = 16;

thread_local! {
    /// Set while this thread decodes a PBF file: a panic then stays quiet (it is turned into a
    /// load error).
    static DECODING: Cell<bool> = const { Cell::new(false) };
}
static QUIET_HOOK: Once = Once::new();

/// Installs (once per process) a panic hook that is silent on a thread decoding a PBF file
/// and forwards to the previous hook everywhere else.
fn install_quiet_hook() {
    QUIET_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !DECODING.with(Cell::get) {
                previous(info);
            }
        }));
    });
}

/// Decodes `bytes` (the content of `path`) under `rules`.
pub fn read(path: &Path, bytes: &[u8], rules: &OsmRules) -> Result<RawOsm, LoadError> {
    install_quiet_hook();
    DECODING.with(|d| d.set(true));
    let result = catch_unwind(AssertUnwindSafe(|| decode(path, bytes, rules)));
    DECODING.with(|d| d.set(false));
    match result {
        Ok(r) => r,
        Err(_) => Err(LoadError::file(
            path,
            "corrupt PBF data (the decoder stopped on an impossible value): expected an intact \
             .osm.pbf file",
        )),
    }
}

fn decode(path: &Path, bytes: &[u8], rules: &OsmRules) -> Result<RawOsm, LoadError> {
    let mut raw = RawOsm {
        classes: rules.classes.keys().cloned().collect(),
        ..RawOsm::default()
    };
    let class_index: BTreeMap<&str, usize> = raw
        .classes
        .iter()
        .enumerate()
        .map(|(i, c)| (c.as_str(), i))
        .collect();
    let budget = bytes.len().saturating_mul(MAX_ELEMENTS_PER_BYTE);
    let mut road_refs: Vec<i64> = Vec::new();
    let mut over_budget = false;
    let reader = ElementReader::new(bytes);
    let outcome = reader.for_each(|element| {
        if over_budget {
            return;
        }
        match element {
            Element::DenseNode(n) => raw
                .nodes
                .push((n.id(), n.decimicro_lat(), n.decimicro_lon())),
            Element::Node(n) => raw
                .nodes
                .push((n.id(), n.decimicro_lat(), n.decimicro_lon())),
            Element::Way(w) => {
                raw.counts.ways += 1;
                let tags: Vec<(&str, &str)> = w.tags().collect();
                let tag = |k: &str| tags.iter().find(|t| t.0 == k).map(|t| t.1);
                let Some(class) = tag("highway").and_then(|h| class_index.get(h).copied()) else {
                    return;
                };
                raw.counts.road_ways += 1;
                road_refs.extend(w.refs());
                if tag("maxspeed").is_some() {
                    raw.counts.road_ways_with_maxspeed += 1;
                }
                let rule = &rules.classes[&raw.classes[class]];
                match car_way(&tag, rule, &rules.zone_kmh) {
                    Err(Excluded::Access) => raw.counts.excluded_access += 1,
                    Err(Excluded::Reversible) => raw.counts.excluded_reversible += 1,
                    Err(Excluded::Area) => raw.counts.excluded_area += 1,
                    Ok(car) => {
                        if let Some(value) = car.maxspeed_not_understood {
                            raw.counts.maxspeed_not_understood += 1;
                            if raw.counts.maxspeed_example.is_empty() {
                                raw.counts.maxspeed_example = value.chars().take(40).collect();
                            }
                        }
                        let start = raw.refs.len();
                        raw.refs.extend(w.refs());
                        raw.ways.push(RawWay {
                            start,
                            end: raw.refs.len(),
                            direction: car.direction,
                            forward_kmh: car.forward_kmh,
                            backward_kmh: car.backward_kmh,
                            class,
                        });
                        if car.direction != Direction::Both {
                            raw.counts.oneway_ways += 1;
                        }
                    }
                }
            }
            Element::Relation(r) => {
                let is_restriction = r.tags().any(|(k, v)| {
                    k == "type" && (v == "restriction" || v.starts_with("restriction:"))
                });
                if is_restriction {
                    count_restriction(&mut raw.counts.restrictions, &r);
                }
            }
        }
        if raw.nodes.len() + raw.refs.len() + road_refs.len() > budget {
            over_budget = true;
        }
    });
    if let Err(e) = outcome {
        return Err(LoadError::file(
            path,
            format!(
                "not a readable OpenStreetMap PBF file ({e}): expected an intact .osm.pbf extract"
            ),
        ));
    }
    if over_budget {
        return Err(LoadError::file(
            path,
            format!(
                "holds more than {MAX_ELEMENTS_PER_BYTE} nodes and way references per byte of \
                 the file: expected a real extract (a corrupt or crafted file?)"
            ),
        ));
    }
    road_refs.sort_unstable();
    road_refs.dedup();
    raw.counts.road_way_nodes = road_refs.len();
    raw.counts.nodes = raw.nodes.len();
    Ok(raw)
}

/// Counts one `type=restriction` relation by what its `via` member is.
fn count_restriction(c: &mut RestrictionCounts, r: &osmpbf::Relation<'_>) {
    c.total += 1;
    let via = r
        .members()
        .find(|m| m.role().is_ok_and(|role| role == "via"))
        .map(|m| m.member_type);
    match via {
        Some(RelMemberType::Node) => c.via_node += 1,
        Some(RelMemberType::Way) => c.via_way += 1,
        _ => c.other += 1,
    }
}
