//! docs/WIRE.md's table of the version-2 payload ("Snapshot sample") against the bytes a
//! sealed snapshot really has: each row's offset and size formulas are evaluated for several
//! dimensions and the section they name is read from `Snapshot::to_bytes` at that offset.

use tdroute_common::snapshot::{checksum, PayloadLayout, BLOCK_VALUES};
use tdroute_common::Snapshot;

const DOC: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/WIRE.md"));

/// The rows (offset, size, section, type) of the payload table.
fn rows() -> Vec<[String; 4]> {
    let lines: Vec<&str> = DOC.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.trim() == "<!-- payload: version 2 -->")
        .expect("WIRE.md has the payload table marker");
    lines[at + 3..]
        .iter()
        .take_while(|l| l.trim_start().starts_with('|'))
        .map(|l| {
            let c: Vec<String> = l
                .trim()
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().trim_matches('`').to_string())
                .collect();
            [c[0].clone(), c[1].clone(), c[2].clone(), c[3].clone()]
        })
        .collect()
}

/// Evaluates `expr` (integers, `V`, `A`, `B`, `+`, `*`, parentheses).
fn eval(expr: &str, v: usize, a: usize, b: usize) -> usize {
    fn sum(t: &[u8], i: &mut usize, env: (usize, usize, usize)) -> usize {
        let mut x = product(t, i, env);
        while t.get(*i) == Some(&b'+') {
            *i += 1;
            x += product(t, i, env);
        }
        x
    }
    fn product(t: &[u8], i: &mut usize, env: (usize, usize, usize)) -> usize {
        let mut x = atom(t, i, env);
        while t.get(*i) == Some(&b'*') {
            *i += 1;
            x *= atom(t, i, env);
        }
        x
    }
    fn atom(t: &[u8], i: &mut usize, env: (usize, usize, usize)) -> usize {
        let c = t[*i];
        *i += 1;
        match c {
            b'V' => env.0,
            b'A' => env.1,
            b'B' => env.2,
            b'(' => {
                let x = sum(t, i, env);
                assert_eq!(t[*i], b')');
                *i += 1;
                x
            }
            d if d.is_ascii_digit() => {
                let mut x = (d - b'0') as usize;
                while let Some(d) = t.get(*i).filter(|d| d.is_ascii_digit()) {
                    x = x * 10 + (d - b'0') as usize;
                    *i += 1;
                }
                x
            }
            other => panic!(
                "unexpected {:?} in {:?}",
                other as char,
                std::str::from_utf8(t)
            ),
        }
    }
    let t: Vec<u8> = expr.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let mut i = 0;
    let x = sum(&t, &mut i, (v, a, b));
    assert_eq!(i, t.len(), "trailing input in {expr:?}");
    x
}

fn words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

#[test]
fn wire_md_payload_table_matches_the_bytes() {
    let rows = rows();
    let names: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r[2].as_str(), r[3].as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("values", "f32[V]"),
            ("min", "f32[A]"),
            ("last", "f32[A]"),
            ("block_crc", "u32[B]")
        ]
    );
    assert!(DOC.contains("16,384 values (64 KiB)") && BLOCK_VALUES == 16_384);
    for (n_arcs, n_slots) in [(1, 1), (3, 2), (5000, 7), (20_000, 3)] {
        let mut s = Snapshot::filled(9, n_arcs, n_slots, 0.0, 60.0, 1.0);
        for (i, x) in s.tt.iter_mut().enumerate() {
            *x = 1.0 + (i % 101) as f32 * 0.5;
        }
        s.seal();
        let bytes = s.to_bytes();
        let layout = PayloadLayout { n_arcs, n_slots };
        let (v, a, b) = (layout.n_values(), n_arcs, layout.n_blocks());
        let section = |row: &[String; 4]| {
            let (off, len) = (eval(&row[0], v, a, b), eval(&row[1], v, a, b));
            words(&bytes[128 + off..128 + off + len])
        };
        let bits = |xs: &[f32]| xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(section(&rows[0]), bits(&s.tt));
        let mins: Vec<f32> =
            s.tt.chunks(n_slots)
                .map(|p| p.iter().copied().fold(f32::INFINITY, f32::min))
                .collect();
        let lasts: Vec<f32> = s.tt.chunks(n_slots).map(|p| p[n_slots - 1]).collect();
        assert_eq!(section(&rows[1]), bits(&mins));
        assert_eq!(section(&rows[2]), bits(&lasts));
        let crcs: Vec<u32> = s.tt.chunks(BLOCK_VALUES).map(checksum).collect();
        assert_eq!(section(&rows[3]), crcs);
        // The sections tile the payload exactly, and the header's checksum covers the last two.
        let last = &rows[3];
        let end = eval(&last[0], v, a, b) + eval(&last[1], v, a, b);
        assert_eq!(128 + end, bytes.len());
        assert_eq!(crc32(&bytes[128 + 4 * v..]), s.header.checksum);
        assert_eq!(
            u32::from_le_bytes(bytes[64..68].try_into().unwrap()),
            s.header.checksum
        );
        assert_eq!(
            u32::from_le_bytes(bytes[8..12].try_into().unwrap()),
            2,
            "version"
        );
    }
}

/// CRC-32 (IEEE), bit by bit: the documented checksum without the crate.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}
