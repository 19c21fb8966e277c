//! Bad OpenStreetMap input: an empty, truncated, corrupt or foreign file, an extract with no
//! car roads. The binaries exit 2 with a message naming the file and no panic; the loader
//! itself, fed hundreds of randomly damaged copies of a real extract (bytes flipped, ranges
//! zeroed, cut, spliced), always returns (a network or an error) and never panics.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use tdroute_common::load::osm::{load_with, CacheDir};
use tdroute_common::{data, CategoryTable};
use tdroute_tests::Scratch;

fn monaco() -> Option<Vec<u8>> {
    data::require("osm/monaco-latest.osm.pbf", "").map(|p| std::fs::read(p).unwrap())
}

/// Reads a protobuf varint at `*i`.
fn varint(b: &[u8], i: &mut usize) -> u64 {
    let (mut v, mut shift) = (0u64, 0);
    loop {
        let x = b[*i];
        *i += 1;
        v |= u64::from(x & 0x7f) << shift;
        shift += 7;
        if x & 0x80 == 0 {
            return v;
        }
    }
}

/// The fields of a protobuf message: (field number, varint value or bytes).
fn fields(msg: &[u8]) -> Vec<(u64, Result<u64, &[u8]>)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < msg.len() {
        let key = varint(msg, &mut i);
        match key & 7 {
            0 => out.push((key >> 3, Ok(varint(msg, &mut i)))),
            2 => {
                let len = varint(msg, &mut i) as usize;
                out.push((key >> 3, Err(&msg[i..i + len])));
                i += len;
            }
            w => panic!("unexpected wire type {w}"),
        }
    }
    out
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// The blobs of a PBF file: it is a sequence of (4-byte big-endian header length,
/// `BlobHeader` message whose field 3 is the blob's size, `Blob` message).
fn blobs(pbf: &[u8]) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut at = 0;
    while at + 4 <= pbf.len() {
        let hlen = u32::from_be_bytes(pbf[at..at + 4].try_into().unwrap()) as usize;
        let header = &pbf[at + 4..at + 4 + hlen];
        let size = fields(header)
            .iter()
            .find_map(|f| (f.0 == 3).then(|| f.1.unwrap()))
            .unwrap() as usize;
        out.push(&pbf[at..at + 4 + hlen + size]);
        at += 4 + hlen + size;
    }
    assert_eq!(at, pbf.len(), "blobs tile the file");
    out
}

/// Byte offsets where the file's blobs end.
fn blob_ends(pbf: &[u8]) -> Vec<usize> {
    blobs(pbf)
        .iter()
        .scan(0, |at, b| {
            *at += b.len();
            Some(*at)
        })
        .collect()
}

/// The decompressed content of a data blob (`Blob` field 3 is the zlib data).
fn inflate(blob: &[u8]) -> Vec<u8> {
    let hlen = u32::from_be_bytes(blob[..4].try_into().unwrap()) as usize;
    let zlib = fields(&blob[4 + hlen..])
        .into_iter()
        .find_map(|f| (f.0 == 3).then(|| f.1.unwrap_err()))
        .expect("zlib-compressed blob");
    let mut out = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::ZlibDecoder::new(zlib), &mut out).unwrap();
    out
}

/// A data blob holding `content` (compressed again, sizes recomputed).
fn deflate(content: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut z, content).unwrap();
    let zlib = z.finish().unwrap();
    let mut blob = Vec::new();
    put_varint(&mut blob, 2 << 3); // raw_size
    put_varint(&mut blob, content.len() as u64);
    put_varint(&mut blob, (3 << 3) | 2); // zlib_data
    put_varint(&mut blob, zlib.len() as u64);
    blob.extend_from_slice(&zlib);
    let mut header = Vec::new();
    put_varint(&mut header, (1 << 3) | 2); // type
    put_varint(&mut header, 7);
    header.extend_from_slice(b"OSMData");
    put_varint(&mut header, 3 << 3); // datasize
    put_varint(&mut header, blob.len() as u64);
    let mut out = (header.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(&header);
    out.extend_from_slice(&blob);
    out
}

/// `td-router route` on `osm:FILE`: exit code and stderr.
fn route_on(file: &Path) -> (Option<i32>, String) {
    let router = tdroute_tests::bin("td-router");
    let mut cmd = Command::new(router);
    cmd.env("TDROUTE_CACHE_DIR", "off")
        .args(["route", "--network"])
        .arg(format!("osm:{}", file.display()))
        .args([
            "--snapshot",
            "/nonexistent.snap",
            "--from",
            "0",
            "--to",
            "1",
        ]);
    let out = tdroute_tests::run_with_timeout(&mut cmd, Duration::from_secs(60));
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn damaged_files_are_refused_with_exit_2_and_the_file_named() {
    let Some(pbf) = monaco() else { return };
    let ends = blob_ends(&pbf);
    assert!(ends.len() > 3, "{ends:?}");
    let dir = Scratch::new("osm-bad");
    let mut flipped = pbf.clone();
    for i in (ends[1] + 40..ends[2]).step_by(97) {
        flipped[i] ^= 0xff;
    }
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty", Vec::new(), "is empty"),
        (
            "truncated",
            pbf[..pbf.len() / 2].to_vec(),
            "not a readable OpenStreetMap PBF",
        ),
        (
            "cut in a blob",
            pbf[..ends[1] + 30].to_vec(),
            "not a readable OpenStreetMap PBF",
        ),
        ("zlib data damaged", flipped, "PBF"),
        (
            "xml",
            b"<?xml version='1.0'?>\n<osm version=\"0.6\"></osm>\n".to_vec(),
            "OSM XML",
        ),
        (
            "text",
            b"hello world, not a pbf file\n".to_vec(),
            "not a readable",
        ),
        // The header blob alone: a valid file with nothing in it.
        ("header only", pbf[..ends[0]].to_vec(), "no car roads"),
        // Header and the first data blob: nodes only (PBF files list nodes first).
        ("nodes only", pbf[..ends[1]].to_vec(), "no car roads"),
    ];
    for (what, bytes, says) in cases {
        let file = dir.path(&format!("{}.osm.pbf", what.replace(' ', "-")));
        std::fs::write(&file, &bytes).unwrap();
        let (code, stderr) = route_on(&file);
        assert_eq!(code, Some(2), "{what}: {stderr}");
        assert!(
            stderr.contains(&file.display().to_string()),
            "{what}: {stderr}"
        );
        assert!(
            stderr.contains(says),
            "{what}: expected '{says}' in {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    }
    let missing = dir.path("missing.osm.pbf");
    let (code, stderr) = route_on(&missing);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("missing.osm.pbf: cannot read"), "{stderr}");
    let (code, stderr) = route_on(dir.dir());
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("is a directory"), "{stderr}");
}

#[derive(Debug, Clone)]
enum Damage {
    Flip {
        pos: usize,
        mask: u8,
    },
    Zero {
        pos: usize,
        len: usize,
    },
    Cut {
        pos: usize,
    },
    /// Repeats the bytes `pos..pos + len` (a blob boundary shifted, a length field misread).
    Splice {
        pos: usize,
        len: usize,
    },
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        4 => (any::<usize>(), 1..=255u8).prop_map(|(pos, mask)| Damage::Flip { pos, mask }),
        2 => (any::<usize>(), 1..64usize).prop_map(|(pos, len)| Damage::Zero { pos, len }),
        1 => any::<usize>().prop_map(|pos| Damage::Cut { pos }),
        1 => (any::<usize>(), 1..200usize).prop_map(|(pos, len)| Damage::Splice { pos, len }),
    ]
}

fn apply(b: &mut Vec<u8>, d: &Damage) {
    let n = b.len().max(1);
    match *d {
        Damage::Flip { pos, mask } => {
            let p = pos % n;
            if p < b.len() {
                b[p] ^= mask;
            }
        }
        Damage::Zero { pos, len } => {
            let p = pos % n;
            let e = (p + len).min(b.len());
            b[p.min(e)..e].fill(0);
        }
        Damage::Cut { pos } => b.truncate(pos % n),
        Damage::Splice { pos, len } => {
            let p = pos % n;
            let e = (p + len).min(b.len());
            let copy = b[p.min(e)..e].to_vec();
            b.splice(p.min(e)..p.min(e), copy);
        }
    }
}

#[test]
fn randomly_damaged_extracts_never_panic_the_loader() {
    let Some(pbf) = monaco() else { return };
    let parts: Vec<Vec<u8>> = blobs(&pbf).iter().map(|b| b.to_vec()).collect();
    // The blobs' decompressed content, damaged and compressed again below: the damage then
    // reaches the protobuf decoding and the import, not only zlib's checksum. (Blob 0 is the
    // header; the others hold nodes, then ways, then relations.)
    let contents: Vec<Vec<u8>> = parts[1..].iter().map(|b| inflate(b)).collect();
    assert_eq!(inflate(&deflate(&contents[0])), contents[0]);
    let dir = Scratch::new("osm-mutate");
    let file: PathBuf = dir.path("m.osm.pbf");
    let config = Config {
        cases: 200,
        failure_persistence: None,
        max_shrink_iters: 32,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[16; 32]));
    let cats = CategoryTable::default();
    let (ok, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    runner
        .run(
            &(
                any::<usize>(),
                proptest::collection::vec(damage(), 1..4),
                any::<bool>(),
            ),
            |(which, edits, raw)| {
                let mut bytes = Vec::new();
                if raw {
                    // The file's own bytes, damaged (framing, zlib data).
                    bytes = pbf.clone();
                    for e in &edits {
                        apply(&mut bytes, e);
                    }
                } else {
                    // One blob's decompressed content damaged, the rest intact.
                    let k = 1 + which % contents.len();
                    for (i, part) in parts.iter().enumerate() {
                        if i == k {
                            let mut c = contents[k - 1].clone();
                            for e in &edits {
                                apply(&mut c, e);
                            }
                            bytes.extend_from_slice(&deflate(&c));
                        } else {
                            bytes.extend_from_slice(part);
                        }
                    }
                }
                std::fs::write(&file, &bytes).unwrap();
                match load_with(&file, &cats, &CacheDir::Off) {
                    Ok((net, _)) => {
                        ok.set(ok.get() + 1);
                        prop_assert!(net.n_nodes() > 0 && net.n_arcs() > 0);
                    }
                    Err(e) => {
                        refused.set(refused.get() + 1);
                        let msg = e.to_string();
                        prop_assert!(msg.starts_with(&file.display().to_string()), "{msg}");
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    // Both outcomes occur: damage inside a block's strings or coordinates can leave a
    // loadable file, damage to the framing or the zlib data cannot.
    let (ok, refused) = (ok.get(), refused.get());
    assert!(ok > 0 && refused > 0, "{ok} loaded, {refused} refused");
}

/// `td-router ARGS` with the cache in `cache`: exit code and stderr.
fn router(args: &[&str], cache: &Path) -> (Option<i32>, String) {
    let mut cmd = Command::new(tdroute_tests::bin("td-router"));
    cmd.env("TDROUTE_CACHE_DIR", cache).args(args);
    let out = tdroute_tests::run_with_timeout(&mut cmd, Duration::from_secs(60));
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_route_ends_exit_2_naming_the_flag_and_the_value() {
    let Some(pbf) = data::require("osm/monaco-latest.osm.pbf", "") else {
        return;
    };
    let dir = Scratch::new("osm-ends");
    let spec = format!("osm:{}", pbf.display());
    let prefix = tdroute_tests::prefix("osm-ends");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        // Refused by the flag's parser (clap echoes the value typed).
        (
            vec![
                "ask",
                "--network",
                &spec,
                "--from-coord",
                "91,7.4",
                "--to",
                "1",
            ],
            "'91,7.4' for '--from-coord",
        ),
        (
            vec![
                "ask",
                "--network",
                &spec,
                "--from-coord",
                "NaN,7.4",
                "--to",
                "1",
            ],
            "latitude",
        ),
        (
            vec![
                "ask",
                "--network",
                &spec,
                "--from",
                "0",
                "--to-coord",
                "43.7,1e300",
            ],
            "longitude",
        ),
        (
            vec!["ask", "--network", &spec, "--from-osm", "x", "--to", "1"],
            "'x' for '--from-osm",
        ),
        (vec!["ask", "--from-osm", "1", "--to", "2"], "--network"),
        (
            vec![
                "ask",
                "--network",
                &spec,
                "--from",
                "0",
                "--from-osm",
                "1",
                "--to",
                "2",
            ],
            "cannot be used with",
        ),
        // Resolved against the network, before any router is asked.
        (
            vec![
                "ask",
                "--network",
                &spec,
                "--prefix",
                &prefix,
                "--from-osm",
                "1",
                "--to",
                "2",
            ],
            "--from-osm 1: no node of network monaco-latest",
        ),
        (
            vec![
                "ask",
                "--network",
                &spec,
                "--prefix",
                &prefix,
                "--from",
                "0",
                "--to-coord",
                "48.85,2.35",
            ],
            "--to-coord 48.85,2.35: the nearest node",
        ),
        (
            vec![
                "ask",
                "--network",
                "builtin:small",
                "--prefix",
                &prefix,
                "--from-coord",
                "1,2",
                "--to",
                "2",
            ],
            "planar",
        ),
        (
            vec![
                "eval",
                "--network",
                &spec,
                "--snapshot",
                "/nonexistent.snap",
                "--from-osm",
                "1",
            ],
            "--to-osm",
        ),
    ];
    for (args, says) in cases {
        let (code, stderr) = router(&args, dir.dir());
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(says),
            "{args:?}: expected '{says}' in {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
