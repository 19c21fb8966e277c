//! OpenStreetMap extracts: `osm:FILE.osm.pbf` (docs/NETWORKS.md, "OpenStreetMap").
//!
//! The import, in the order it runs:
//! 1. [`cache`]: the file is read (bounded like every input) and hashed; a cache made from the
//!    same bytes under the same rules is used as it is.
//! 2. [`pbf`]: otherwise the PBF data is decoded with the `osmpbf` crate: every node position,
//!    and the ways [`rules`] admits for cars (highway class, access, oneway, [`maxspeed`]).
//!    Turn restrictions are counted, not applied.
//! 3. [`graph`]: every node of a car way becomes a network node (OSM id and lon/lat kept),
//!    consecutive way nodes an edge with its haversine length; speeds become categories; the
//!    largest strongly connected component ([`scc`]) is kept.
//! 4. The network is assembled from that graph, and the graph is written to the cache.
//!
//! [`load_with`] returns an [`OsmReport`] with the counts; [`crate::NetworkSpec::load`] prints
//! its one-line summary on stderr.

pub mod cache;
pub mod graph;
pub mod maxspeed;
#[cfg(feature = "osm")]
mod pbf;
pub mod raw;
pub mod rules;
pub mod scc;

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use cache::CacheDir;
pub use rules::OsmRules;

use super::text::{read_bounded, MAX_INPUT_BYTES};
use crate::{CategoryTable, LoadError, RoadNetwork};

/// Counts taken while reading the file (the first three are the ones the shared data's README
/// counts independently).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadCounts {
    /// Ways in the file.
    pub ways: usize,
    /// Ways whose `highway` is a routable class, before the access and oneway rules.
    pub road_ways: usize,
    /// Distinct node ids on those ways.
    pub road_way_nodes: usize,
    /// Those ways with a `maxspeed` tag.
    pub road_ways_with_maxspeed: usize,
    /// Road ways closed to cars (`access`, `vehicle`, `motor_vehicle`, `motorcar`).
    pub excluded_access: usize,
    /// Road ways with `oneway=reversible` / `alternating`.
    pub excluded_reversible: usize,
    /// Road ways tagged `area=yes`.
    pub excluded_area: usize,
    /// Car ways one way only (tagged or implied).
    pub oneway_ways: usize,
    /// Car ways whose `maxspeed` was not understood (the class default was used).
    pub maxspeed_not_understood: usize,
    /// The first such value, for the report.
    pub maxspeed_example: String,
    /// Nodes in the file.
    pub nodes: usize,
    /// The `type=restriction` relations.
    pub restrictions: RestrictionCounts,
}

/// Turn restrictions found (all ignored: docs/NETWORKS.md).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RestrictionCounts {
    /// `type=restriction` relations.
    pub total: usize,
    /// Of those, via a node.
    pub via_node: usize,
    /// Via a way.
    pub via_way: usize,
    /// Without a readable `via`.
    pub other: usize,
}

/// Counts of the graph build.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BuildCounts {
    /// Nodes listed twice in the file (the first kept).
    pub duplicate_nodes: usize,
    /// Way segments dropped because a node was not in the file (clipped extracts).
    pub segments_missing_nodes: usize,
    /// Nodes of the car ways, before the component was chosen.
    pub nodes_before: usize,
    /// Arcs of the car ways, before the component was chosen.
    pub arcs_before: usize,
    /// Nodes kept (the largest strongly connected component).
    pub nodes: usize,
    /// Arcs kept.
    pub arcs: usize,
    /// Categories added for speeds the config's categories do not have.
    pub derived_categories: usize,
}

impl ReadCounts {
    fn to_words(&self) -> Vec<u64> {
        let r = &self.restrictions;
        [
            self.ways,
            self.road_ways,
            self.road_way_nodes,
            self.road_ways_with_maxspeed,
            self.excluded_access,
            self.excluded_reversible,
            self.excluded_area,
            self.oneway_ways,
            self.maxspeed_not_understood,
            self.nodes,
            r.total,
            r.via_node,
            r.via_way,
            r.other,
        ]
        .map(|x| x as u64)
        .to_vec()
    }
    fn from_words(w: &[u64]) -> Option<Self> {
        let w: [u64; 14] = w.try_into().ok()?;
        let w = w.map(|x| x as usize);
        Some(ReadCounts {
            ways: w[0],
            road_ways: w[1],
            road_way_nodes: w[2],
            road_ways_with_maxspeed: w[3],
            excluded_access: w[4],
            excluded_reversible: w[5],
            excluded_area: w[6],
            oneway_ways: w[7],
            maxspeed_not_understood: w[8],
            maxspeed_example: String::new(),
            nodes: w[9],
            restrictions: RestrictionCounts {
                total: w[10],
                via_node: w[11],
                via_way: w[12],
                other: w[13],
            },
        })
    }
}

impl BuildCounts {
    fn to_words(self) -> Vec<u64> {
        [
            self.duplicate_nodes,
            self.segments_missing_nodes,
            self.nodes_before,
            self.arcs_before,
            self.nodes,
            self.arcs,
            self.derived_categories,
        ]
        .map(|x| x as u64)
        .to_vec()
    }
    fn from_words(w: &[u64]) -> Option<Self> {
        let w: [u64; 7] = w.try_into().ok()?;
        let w = w.map(|x| x as usize);
        Some(BuildCounts {
            duplicate_nodes: w[0],
            segments_missing_nodes: w[1],
            nodes_before: w[2],
            arcs_before: w[3],
            nodes: w[4],
            arcs: w[5],
            derived_categories: w[6],
        })
    }
}

/// How the cache was used by one load.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CacheUse {
    /// Caching is off ([`CacheDir::Off`]).
    Off,
    /// The network came from this cache file.
    Hit(PathBuf),
    /// The file was parsed and the cache written; `why` says why it was not used
    /// (`missing`, `stale`: made from other bytes or rules, `corrupt`).
    Written {
        /// The cache file.
        path: PathBuf,
        /// Why the PBF was parsed.
        why: &'static str,
    },
    /// The file was parsed, and writing the cache failed (the load itself succeeded).
    WriteFailed {
        /// The cache file.
        path: PathBuf,
        /// The error.
        error: String,
    },
}

/// What one import did: the counts, the cache, the time.
#[derive(Debug, Clone, PartialEq)]
pub struct OsmReport {
    /// The input file.
    pub path: PathBuf,
    /// Counts of the file's content.
    pub read: ReadCounts,
    /// Counts of the graph build.
    pub build: BuildCounts,
    /// How the cache was used.
    pub cache: CacheUse,
    /// Wall time of the whole load (ms).
    pub elapsed_ms: f64,
}

impl fmt::Display for OsmReport {
    /// One line for stderr: what was kept, what was dropped and why, the cache.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (r, b) = (&self.read, &self.build);
        write!(
            f,
            "osm {}: {} road ways ({} closed to cars, {} reversible, {} areas); kept {} nodes, \
             {} arcs: the largest strongly connected component of the {} nodes, {} arcs of car \
             roads (dropped {} nodes, {} arcs)",
            self.path.display(),
            r.road_ways,
            r.excluded_access,
            r.excluded_reversible,
            r.excluded_area,
            b.nodes,
            b.arcs,
            b.nodes_before,
            b.arcs_before,
            b.nodes_before.saturating_sub(b.nodes),
            b.arcs_before.saturating_sub(b.arcs),
        )?;
        if b.segments_missing_nodes > 0 {
            write!(
                f,
                "; {} way segments cut (node not in the extract)",
                b.segments_missing_nodes
            )?;
        }
        if r.maxspeed_not_understood > 0 {
            write!(
                f,
                "; {} maxspeed values not understood (e.g. '{}', class default used)",
                r.maxspeed_not_understood, r.maxspeed_example
            )?;
        }
        let t = &r.restrictions;
        write!(
            f,
            "; {} turn restrictions ignored ({} via a node, {} via a way; docs/NETWORKS.md)",
            t.total, t.via_node, t.via_way
        )?;
        match &self.cache {
            CacheUse::Off => write!(f, "; cache off")?,
            CacheUse::Hit(p) => write!(f, "; from cache {}", p.display())?,
            CacheUse::Written { path, why } => write!(
                f,
                "; parsed (cache {why}), cache written to {}",
                path.display()
            )?,
            CacheUse::WriteFailed { path, error } => {
                write!(f, "; parsed, cache {} not written: {error}", path.display())?
            }
        }
        write!(f, "; {:.1} ms", self.elapsed_ms)
    }
}

/// The network name of `path`: its file name without `.osm.pbf` (or `.pbf`).
pub fn network_name(path: &Path) -> String {
    let f = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = f
        .strip_suffix(".osm.pbf")
        .or_else(|| f.strip_suffix(".pbf"))
        .unwrap_or(&f);
    if stem.is_empty() {
        f
    } else {
        stem.to_string()
    }
}

/// Loads `path` with the default cache folder ([`cache::default_dir`]).
pub fn load(path: &Path, categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
    load_with(path, categories, &cache::default_dir()).map(|(net, _)| net)
}

/// Loads `path` under `categories` (and the OSM rules they carry), using the cache in `dir`.
pub fn load_with(
    path: &Path,
    categories: &CategoryTable,
    dir: &CacheDir,
) -> Result<(RoadNetwork, OsmReport), LoadError> {
    let started = Instant::now();
    let bytes = read_file(path)?;
    let key = cache::Key::of(&bytes, &rules_description(categories));
    let cache_file = match dir {
        CacheDir::Off => None,
        CacheDir::Dir(d) => Some(cache::cache_path(d, path)),
    };
    let mut why = "missing";
    if let Some(file) = &cache_file {
        if let Ok(cached) = std::fs::read(file) {
            match cache::decode(&cached, &key, categories) {
                Ok((g, read, build)) => {
                    let net = graph::assemble(&g);
                    let report = OsmReport {
                        path: path.to_path_buf(),
                        read,
                        build,
                        cache: CacheUse::Hit(file.clone()),
                        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
                    };
                    return Ok((net, report));
                }
                Err(refused) => why = refused.word(),
            }
        }
    }
    let (g, read, build) = import(path, &bytes, categories)?;
    let net = graph::assemble(&g);
    let cache = match cache_file {
        None => CacheUse::Off,
        Some(file) => match cache::write_atomic(&file, &cache::encode(&key, &g, &read, &build)) {
            Ok(()) => CacheUse::Written { path: file, why },
            Err(e) => CacheUse::WriteFailed {
                path: file,
                error: e.to_string(),
            },
        },
    };
    let report = OsmReport {
        path: path.to_path_buf(),
        read,
        build,
        cache,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    };
    Ok((net, report))
}

/// Everything besides the file that shapes the import, as text for the cache key.
fn rules_description(categories: &CategoryTable) -> String {
    format!("{categories:?}")
}

/// The whole file, refused with a clear message when it cannot be an extract.
fn read_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    let mut file = std::fs::File::open(path).map_err(|e| LoadError::io(path, &e))?;
    let meta = file.metadata().map_err(|e| LoadError::io(path, &e))?;
    if meta.is_dir() {
        return Err(LoadError::file(
            path,
            "is a directory: expected an .osm.pbf file",
        ));
    }
    if !meta.is_file() {
        return Err(LoadError::file(
            path,
            "is not a regular file: expected an .osm.pbf file",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(LoadError::file(
            path,
            format!("larger than {MAX_INPUT_BYTES} bytes: expected a smaller extract"),
        ));
    }
    let bytes = read_bounded(path, &mut file, meta.len(), &|e| LoadError::io(path, &e))?;
    if bytes.is_empty() {
        return Err(LoadError::file(
            path,
            "is empty: expected an OpenStreetMap .osm.pbf extract",
        ));
    }
    let head = &bytes[..bytes.len().min(64)];
    if head.starts_with(b"<?xml") || head.starts_with(b"<osm") {
        return Err(LoadError::file(
            path,
            "is OSM XML: expected the PBF format (.osm.pbf; e.g. `osmium cat FILE.osm -o FILE.osm.pbf`)",
        ));
    }
    Ok(bytes)
}

/// Decodes and builds (no cache).
#[cfg(feature = "osm")]
fn import(
    path: &Path,
    bytes: &[u8],
    categories: &CategoryTable,
) -> Result<(graph::Graph, ReadCounts, BuildCounts), LoadError> {
    let raw = pbf::read(path, bytes, &categories.osm)?;
    let (g, build) = graph::build(&raw, &categories.osm, categories, &network_name(path))
        .map_err(|m| LoadError::file(path, m))?;
    Ok((g, raw.counts, build))
}

/// Without the `osm` feature there is no PBF decoder.
#[cfg(not(feature = "osm"))]
fn import(
    path: &Path,
    _bytes: &[u8],
    _categories: &CategoryTable,
) -> Result<(graph::Graph, ReadCounts, BuildCounts), LoadError> {
    Err(LoadError::file(
        path,
        "this build has no OpenStreetMap support: expected tdroute-common built with feature `osm` \
         (the tdroute-router and tdroute-predictor binaries have it)",
    ))
}
