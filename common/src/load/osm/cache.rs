//! The binary cache of an imported OpenStreetMap network, so that the second start on a city
//! takes milliseconds instead of the PBF parse.
//!
//! **Where** ([`default_dir`]): `$TDROUTE_CACHE_DIR` (`off` or empty: no cache), else
//! `$XDG_CACHE_HOME/tdroute`, else `$HOME/.cache/tdroute`; the file is
//! `STEM-HASH.osmcache`, HASH of the input's absolute path. Deleting the folder clears it.
//!
//! **When it is trusted**: its header must name the same input (byte length, a 64-bit content
//! hash and the CRC-32 of the whole file), the same import rules and categories (a hash of
//! them) and this importer's [`IMPORT_VERSION`]; its own CRC-32 must match, and every index,
//! length and coordinate in it must be in range. Anything else (stale, corrupt, truncated,
//! from another version) is rebuilt from the PBF file and overwritten, never used.
//!
//! **Writing** goes to a temporary file in the same folder, renamed over the old one, so a
//! reader (another process starting at the same moment) sees the old file or the new one,
//! never half of one.
//!
//! Layout (little-endian): magic `TDROSMC\x01`, u32 version, u64 input length, u64 content
//! hash, u32 input CRC-32, u64 rules hash, then the [`Graph`] (name, categories, nodes as
//! osm id + lon + lat, edges as u + v + length + two category bytes), the report counts, and
//! a u32 CRC-32 of everything before it.

use std::path::{Path, PathBuf};

use super::graph::{Edge, Graph, MAX_CATEGORIES, NO_CATEGORY};
use super::{BuildCounts, ReadCounts};
use crate::category::{Category, CategoryTable};
use crate::load::{MAX_LENGTH_M, MIN_LENGTH_M};

/// Bumped whenever the import (rules, graph build, layout) changes, so older caches rebuild.
pub const IMPORT_VERSION: u32 = 1;

const MAGIC: &[u8; 8] = b"TDROSMC\x01";

/// Where caches go, or that they are off.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CacheDir {
    /// No cache: every load parses the PBF file.
    Off,
    /// This folder (created when first written).
    Dir(PathBuf),
}

/// The cache folder from the environment (see the module doc).
pub fn default_dir() -> CacheDir {
    if let Some(v) = std::env::var_os("TDROUTE_CACHE_DIR") {
        return if v.is_empty() || v == "off" {
            CacheDir::Off
        } else {
            CacheDir::Dir(PathBuf::from(v))
        };
    }
    if let Some(x) = std::env::var_os("XDG_CACHE_HOME").filter(|x| !x.is_empty()) {
        return CacheDir::Dir(PathBuf::from(x).join("tdroute"));
    }
    match std::env::var_os("HOME").filter(|h| !h.is_empty()) {
        Some(h) => CacheDir::Dir(PathBuf::from(h).join(".cache/tdroute")),
        None => CacheDir::Off,
    }
}

/// The cache file of `input` in `dir`.
pub fn cache_path(dir: &Path, input: &Path) -> PathBuf {
    let abs = std::fs::canonicalize(input).unwrap_or_else(|_| input.to_path_buf());
    let stem = super::network_name(input);
    let h = fnv(abs.as_os_str().as_encoded_bytes());
    dir.join(format!("{stem}-{h:016x}.osmcache"))
}

/// What identifies the input and the rules a cache was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// Input length (bytes).
    pub len: u64,
    /// 64-bit content hash of the input ([`content_hash`]).
    pub hash: u64,
    /// CRC-32 of the input.
    pub crc: u32,
    /// Hash of the import rules and categories.
    pub rules: u64,
}

impl Key {
    /// The key of input `bytes` imported under the rules and categories described by `rules`.
    pub fn of(bytes: &[u8], rules: &str) -> Self {
        Key {
            len: bytes.len() as u64,
            hash: content_hash(bytes),
            crc: crc32fast::hash(bytes),
            rules: fnv(rules.as_bytes()) ^ u64::from(IMPORT_VERSION),
        }
    }
}

/// FNV-1a, 64 bit, byte by byte (short inputs: paths, rule descriptions).
fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A fast 64-bit hash of a whole file: 8 bytes per step, multiply and xor-shift, seeded
/// with the length. Not cryptographic; with the CRC-32 beside it an edited file that keeps
/// its length matches both only by a 1-in-2^96 accident.
pub fn content_hash(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15 ^ bytes.len() as u64;
    let mut chunks = bytes.chunks_exact(8);
    for c in &mut chunks {
        let w = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
        h = (h ^ w).wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 32;
    }
    for &b in chunks.remainder() {
        h = (h ^ u64::from(b)).wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^= h >> 29;
    }
    h
}

/// The cache bytes of `g` and its counts under `key`.
pub fn encode(key: &Key, g: &Graph, read: &ReadCounts, build: &BuildCounts) -> Vec<u8> {
    let mut w = Vec::with_capacity(64 + g.osm_ids.len() * 24 + g.edges.len() * 14);
    w.extend_from_slice(MAGIC);
    put_u32(&mut w, IMPORT_VERSION);
    put_u64(&mut w, key.len);
    put_u64(&mut w, key.hash);
    put_u32(&mut w, key.crc);
    put_u64(&mut w, key.rules);
    put_str(&mut w, &g.name);
    put_u32(&mut w, g.categories.categories.len() as u32);
    for c in &g.categories.categories {
        put_str(&mut w, &c.name);
        put_u32(&mut w, c.free_flow_mps.to_bits());
        put_u32(&mut w, c.jam_mps.to_bits());
        put_u32(&mut w, c.lanes);
        put_u32(&mut w, c.lane_width_m.to_bits());
    }
    put_u32(&mut w, g.osm_ids.len() as u32);
    for (id, &(lon, lat)) in g.osm_ids.iter().zip(&g.coords) {
        put_u64(&mut w, *id as u64);
        put_u64(&mut w, lon.to_bits());
        put_u64(&mut w, lat.to_bits());
    }
    put_u32(&mut w, g.edges.len() as u32);
    for e in &g.edges {
        put_u32(&mut w, e.u);
        put_u32(&mut w, e.v);
        put_u32(&mut w, e.length_m.to_bits());
        w.push(e.forward);
        w.push(e.backward);
    }
    let words = read.to_words();
    put_u32(&mut w, words.len() as u32);
    for x in words {
        put_u64(&mut w, x);
    }
    put_str(&mut w, &read.maxspeed_example);
    let words = build.to_words();
    put_u32(&mut w, words.len() as u32);
    for x in words {
        put_u64(&mut w, x);
    }
    let crc = crc32fast::hash(&w);
    put_u32(&mut w, crc);
    w
}

/// Why a cache file was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// Intact, but made from other input bytes, other rules or another importer version.
    Stale,
    /// Damaged: checksum, layout or a value out of range.
    Corrupt,
}

impl Refused {
    /// `stale` or `corrupt`, as the import report says it.
    pub fn word(self) -> &'static str {
        match self {
            Refused::Stale => "stale",
            Refused::Corrupt => "corrupt",
        }
    }
}

/// Decodes cache `bytes` if they are intact and made under `key`; `base` gives the category
/// table's other settings. Anything else is refused (the caller rebuilds).
pub fn decode(
    bytes: &[u8],
    key: &Key,
    base: &CategoryTable,
) -> Result<(Graph, ReadCounts, BuildCounts), Refused> {
    let split = bytes.len().checked_sub(4).ok_or(Refused::Corrupt)?;
    let (body, tail) = bytes.split_at(split);
    let crc = u32::from_le_bytes(tail.try_into().map_err(|_| Refused::Corrupt)?);
    if crc32fast::hash(body) != crc {
        return Err(Refused::Corrupt);
    }
    let mut r = Reader(body);
    if r.take(8) != Some(MAGIC) {
        return Err(Refused::Corrupt);
    }
    let header = (|| {
        Some((
            r.u32()?,
            Key {
                len: r.u64()?,
                hash: r.u64()?,
                crc: r.u32()?,
                rules: r.u64()?,
            },
        ))
    })()
    .ok_or(Refused::Corrupt)?;
    if header != (IMPORT_VERSION, *key) {
        return Err(Refused::Stale);
    }
    graph(&mut r, base).ok_or(Refused::Corrupt)
}

/// The graph and counts after the header.
fn graph(r: &mut Reader<'_>, base: &CategoryTable) -> Option<(Graph, ReadCounts, BuildCounts)> {
    let name = r.string()?;
    let n_cat = r.count(1 + 16)?;
    if n_cat == 0 || n_cat > MAX_CATEGORIES {
        return None;
    }
    let mut categories = base.clone();
    categories.categories.clear();
    for _ in 0..n_cat {
        categories.categories.push(Category {
            name: r.string()?,
            free_flow_mps: f32::from_bits(r.u32()?),
            jam_mps: f32::from_bits(r.u32()?),
            lanes: r.u32()?,
            lane_width_m: f32::from_bits(r.u32()?),
        });
    }
    categories.validate(Path::new("")).ok()?;
    let n = r.count(24)?;
    let mut osm_ids = Vec::with_capacity(n);
    let mut coords = Vec::with_capacity(n);
    for _ in 0..n {
        osm_ids.push(r.u64()? as i64);
        let lon = f64::from_bits(r.u64()?);
        let lat = f64::from_bits(r.u64()?);
        if !((-180.0..=180.0).contains(&lon) && (-90.0..=90.0).contains(&lat)) {
            return None;
        }
        coords.push((lon, lat));
    }
    let m = r.count(14)?;
    let mut edges = Vec::with_capacity(m);
    let cat_ok = |c: u8| c == NO_CATEGORY || (c as usize) < n_cat;
    for _ in 0..m {
        let e = Edge {
            u: r.u32()?,
            v: r.u32()?,
            length_m: f32::from_bits(r.u32()?),
            forward: r.u8()?,
            backward: r.u8()?,
        };
        let len_ok = e.length_m >= MIN_LENGTH_M && f64::from(e.length_m) <= MAX_LENGTH_M;
        if (e.u as usize) >= n
            || (e.v as usize) >= n
            || !len_ok
            || !cat_ok(e.forward)
            || !cat_ok(e.backward)
        {
            return None;
        }
        edges.push(e);
    }
    let k = r.count(8)?;
    let words: Vec<u64> = (0..k).map(|_| r.u64()).collect::<Option<_>>()?;
    let mut read = ReadCounts::from_words(&words)?;
    read.maxspeed_example = r.string()?;
    let k = r.count(8)?;
    let words: Vec<u64> = (0..k).map(|_| r.u64()).collect::<Option<_>>()?;
    let build = BuildCounts::from_words(&words)?;
    if !r.0.is_empty() || build.nodes != n {
        return None;
    }
    Some((
        Graph {
            name,
            osm_ids,
            coords,
            edges,
            categories,
        },
        read,
        build,
    ))
}

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then a rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}.{nanos}.tmp", std::process::id()));
    let tmp = PathBuf::from(tmp);
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn put_u32(w: &mut Vec<u8>, x: u32) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_u64(w: &mut Vec<u8>, x: u64) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_str(w: &mut Vec<u8>, s: &str) {
    put_u32(w, s.len() as u32);
    w.extend_from_slice(s.as_bytes());
}

/// Reads the cache body front to back; every read is checked against what is left.
struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let (a, b) = self.0.split_at_checked(n)?;
        self.0 = b;
        Some(a)
    }
    fn u8(&mut self) -> Option<u8> {
        Some(self.take(1)?[0])
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn string(&mut self) -> Option<String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).ok()
    }
    /// A count of items of at least `item` bytes each, refused if the rest cannot hold them
    /// (so a corrupt count never sizes an allocation).
    fn count(&mut self, item: usize) -> Option<usize> {
        let n = self.u32()? as usize;
        (n.checked_mul(item)? <= self.0.len()).then_some(n)
    }
}
