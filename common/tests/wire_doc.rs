//! docs/WIRE.md must describe every wire struct exactly as the code lays it out: each table's
//! offsets, sizes, field names and types are compared with `offset_of!`-derived layouts.

use tdroute_common::wire::layout::{all, Layout};

const DOC: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/WIRE.md"));

struct DocTable {
    type_name: String,
    size: usize,
    align: usize,
    rows: Vec<(usize, usize, String, String)>,
}

fn cell(s: &str) -> String {
    s.trim().trim_matches('`').to_string()
}

fn parse(doc: &str) -> Vec<DocTable> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(rest) = line.trim().strip_prefix("<!-- layout: ") else {
            continue;
        };
        let rest = rest.trim_end_matches("-->").trim();
        let mut parts = rest.split_whitespace();
        let type_name = parts.next().unwrap().to_string();
        let mut size = 0;
        let mut align = 0;
        for p in parts {
            if let Some(v) = p.strip_prefix("size=") {
                size = v.parse().unwrap();
            } else if let Some(v) = p.strip_prefix("align=") {
                align = v.parse().unwrap();
            }
        }
        let mut rows = Vec::new();
        // Marker, header row, separator row, then the field rows.
        for row in lines[i + 3..]
            .iter()
            .take_while(|l| l.trim_start().starts_with('|'))
        {
            let c: Vec<&str> = row.trim().trim_matches('|').split('|').collect();
            assert!(c.len() >= 4, "bad row in table of {type_name}: {row}");
            rows.push((
                cell(c[0])
                    .parse()
                    .unwrap_or_else(|_| panic!("offset in {row}")),
                cell(c[1])
                    .parse()
                    .unwrap_or_else(|_| panic!("size in {row}")),
                cell(c[2]),
                cell(c[3]),
            ));
        }
        out.push(DocTable {
            type_name,
            size,
            align,
            rows,
        });
    }
    out
}

fn expected_table(l: &Layout) -> String {
    let mut s = format!(
        "<!-- layout: {} size={} align={} -->\n| offset | size | field | type | units / meaning |\n|---:|---:|---|---|---|\n",
        l.type_name, l.size, l.align
    );
    for f in &l.fields {
        s += &format!(
            "| {} | {} | `{}` | `{}` | |\n",
            f.offset, f.size, f.name, f.ty
        );
    }
    s
}

#[test]
fn wire_md_matches_the_code_layouts() {
    let tables = parse(DOC);
    let code = all();
    for l in &code {
        let t = tables
            .iter()
            .find(|t| t.type_name == l.type_name)
            .unwrap_or_else(|| {
                panic!(
                    "docs/WIRE.md has no table for {}; expected:\n{}",
                    l.type_name,
                    expected_table(l)
                )
            });
        let rows: Vec<(usize, usize, String, String)> = l
            .markdown_rows()
            .into_iter()
            .map(|(o, s, n, ty)| (o, s, n.to_string(), ty))
            .collect();
        assert!(
            t.size == l.size && t.align == l.align && t.rows == rows,
            "docs/WIRE.md table of {} differs from the code; expected:\n{}",
            l.type_name,
            expected_table(l)
        );
    }
    for t in &tables {
        assert!(
            code.iter().any(|l| l.type_name == t.type_name),
            "docs/WIRE.md documents {} which is not a wire type",
            t.type_name
        );
    }
}

#[test]
fn wire_md_names_every_service() {
    let names = tdroute_common::ipc::ServiceNames::new("PREFIX", "NETWORK").unwrap();
    for n in names.all() {
        let pattern = n
            .replace("PREFIX", "{prefix}")
            .replace("NETWORK", "{network}");
        assert!(
            DOC.contains(&pattern),
            "docs/WIRE.md does not mention {pattern}"
        );
    }
}
