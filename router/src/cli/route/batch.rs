//! `route --queries FILE`: a batch of queries, one CSV line each, answered on one snapshot
//! (docs/CLI.md, "Batch"). A header line names the columns, so each end can be a node id
//! (`from`), an OpenStreetMap node id (`from_osm`) or a position (`from_lat,from_lon`), as the
//! flags of a single query can; without a header the columns are `from,to,depart`.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use serde_json::json;
use tdroute_common::bounded::parse_in;
use tdroute_common::NodeId;
use tdroute_engine::{
    Mode, PreparedSnapshot, Route, RouteError, RoutingNetwork, Searcher, TdQuery,
};

use super::super::bounds;
use super::super::endpoints::{add_geometry, EndNames, Endpoint};
use super::super::{EXIT_BAD_INPUT, EXIT_OK};
use super::answer::{describe, error_json, exit_code, route_json};

/// Where one end of a query is in a line: the index of its column (two for a position).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EndColumn {
    Node(usize),
    Osm(usize),
    Coord { lat: usize, lon: usize },
}

/// The columns of a batch file, from its header (or the default `from,to,depart`).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Columns {
    from: EndColumn,
    to: EndColumn,
    depart: usize,
    /// How many fields every line has.
    width: usize,
}

/// Every column name a header may use.
const NAMES: [&str; 9] = [
    "from", "from_osm", "from_lat", "from_lon", "to", "to_osm", "to_lat", "to_lon", "depart",
];

impl Columns {
    /// `from,to,depart`: what a file without a header has.
    fn default_order() -> Self {
        Columns {
            from: EndColumn::Node(0),
            to: EndColumn::Node(1),
            depart: 2,
            width: 3,
        }
    }

    /// Whether `line` is a header: its first field is a column name (a query's first field
    /// is a number).
    fn is_header(line: &str) -> bool {
        let first = line.split(',').next().unwrap_or("").trim();
        first.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && !first.eq_ignore_ascii_case("nan")
            && !first.eq_ignore_ascii_case("inf")
    }

    /// The columns a header names. Each name at most once, each end in exactly one form, and
    /// `depart`; otherwise a message saying what was expected.
    fn from_header(line: &str) -> Result<Self, String> {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let mut at = [None; NAMES.len()];
        for (i, f) in fields.iter().enumerate() {
            let k = NAMES.iter().position(|n| n == f).ok_or_else(|| {
                format!(
                    "header: unknown column '{f}': expected the columns {}",
                    NAMES.join(", ")
                )
            })?;
            if at[k].replace(i).is_some() {
                return Err(format!("header: column '{f}' given twice"));
            }
        }
        let end = |side: &str, base: usize| -> Result<EndColumn, String> {
            let (node, osm, lat, lon) = (at[base], at[base + 1], at[base + 2], at[base + 3]);
            match (node, osm, lat, lon) {
                (Some(c), None, None, None) => Ok(EndColumn::Node(c)),
                (None, Some(c), None, None) => Ok(EndColumn::Osm(c)),
                (None, None, Some(lat), Some(lon)) => Ok(EndColumn::Coord { lat, lon }),
                _ => Err(format!(
                    "header: the {side} end needs exactly one of the columns {side}, \
                     {side}_osm, or {side}_lat and {side}_lon together"
                )),
            }
        };
        let depart = at[8].ok_or("header: the column depart is missing")?;
        Ok(Columns {
            from: end("from", 0)?,
            to: end("to", 4)?,
            depart,
            width: fields.len(),
        })
    }
}

/// One end of a line as written (not yet looked up in the network).
fn end_of(fields: &[&str], col: EndColumn, side: &str) -> Result<Endpoint, String> {
    let field = |name: String, s: &str, e: String| format!("field {name}: {e}, found '{s}'");
    match col {
        EndColumn::Node(c) => bounds::node(fields[c])
            .map(Endpoint::Node)
            .map_err(|e| field(side.to_string(), fields[c], e)),
        EndColumn::Osm(c) => fields[c].parse::<i64>().map(Endpoint::Osm).map_err(|_| {
            let e = "expected an OpenStreetMap node id (an integer)".to_string();
            field(format!("{side}_osm"), fields[c], e)
        }),
        EndColumn::Coord { lat, lon } => {
            let lat_v = parse_in(fields[lat], -90.0..=90.0, "a latitude (degrees)")
                .map_err(|e| field(format!("{side}_lat"), fields[lat], e))?;
            let lon_v = parse_in(fields[lon], -180.0..=180.0, "a longitude (degrees)")
                .map_err(|e| field(format!("{side}_lon"), fields[lon], e))?;
            Ok(Endpoint::Coord {
                lat: lat_v,
                lon: lon_v,
            })
        }
    }
}

/// How the messages of a batch name an end's forms.
fn names(side: &str) -> EndNames {
    EndNames {
        instead: format!("node ids in a column {side}"),
        osm: format!("field {side}_osm"),
        coord: format!("fields {side}_lat,{side}_lon"),
    }
}

/// Parses and resolves one query line: (from, to, depart), or what was wrong.
fn parse_query(
    line: &str,
    cols: &Columns,
    rn: &RoutingNetwork,
) -> Result<(NodeId, NodeId, f64), String> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != cols.width {
        return Err(format!(
            "expected {} fields, found {}",
            cols.width,
            fields.len()
        ));
    }
    // The flags' parsers, so a field is refused exactly as the flag would be.
    let from = end_of(&fields, cols.from, "from")?;
    let to = end_of(&fields, cols.to, "to")?;
    let d = fields[cols.depart];
    let depart = bounds::depart(d).map_err(|e| format!("field depart: {e}, found '{d}'"))?;
    let net = rn.network();
    Ok((
        from.resolve_as(net, &names("from"))?,
        to.resolve_as(net, &names("to"))?,
        depart,
    ))
}

/// Batch mode: one JSON object per non-empty line, in order. Exit code: 0 when every line got a
/// route, else 1 when the worst was an unreachable target, 2 when any line was malformed or
/// named an unknown node. The run always goes on to the end of the file; a header it cannot
/// read, or an unreadable file, exits 2 before printing anything.
pub(super) fn batch(
    path: &Path,
    mode: Mode,
    rn: &RoutingNetwork,
    prep: &PreparedSnapshot,
    searcher: &mut Searcher,
) -> i32 {
    let text = match tdroute_common::load::read_text(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let mut cols = Columns::default_order();
    let mut header_at = None;
    if let Some((i, line)) = text.lines().enumerate().find(|(_, l)| !l.trim().is_empty()) {
        if Columns::is_header(line) {
            match Columns::from_header(line) {
                Ok(c) => cols = c,
                Err(e) => {
                    eprintln!("error: {}:{}: {e}", path.display(), i + 1);
                    return EXIT_BAD_INPUT;
                }
            }
            header_at = Some(i);
        }
    }
    let n_nodes = rn.network().n_nodes();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut route = Route::default();
    let mut code = EXIT_OK;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || Some(i) == header_at {
            continue;
        }
        let obj = match parse_query(line, &cols, rn) {
            Err(msg) => {
                let msg = format!("{}:{}: {msg}", path.display(), i + 1);
                eprintln!("error: {msg}");
                code = code.max(EXIT_BAD_INPUT);
                error_json(mode, None, &msg)
            }
            Ok((from, to, depart)) => {
                let started = Instant::now();
                let query = TdQuery::new(from, to, depart, mode);
                let result = searcher.route(prep, &query, &mut route);
                let us = started.elapsed().as_secs_f64() * 1e6;
                match result {
                    Ok(()) => {
                        let mut v = route_json(&route, us);
                        add_geometry(&mut v, rn.network(), from, to, &route.path);
                        v
                    }
                    Err(e) => {
                        code = code.max(exit_code(e));
                        let msg = describe(e, from, to, "field depart", n_nodes);
                        if let RouteError::DepartureOutOfRange { .. } = e {
                            eprintln!("error: {}:{}: {msg}", path.display(), i + 1);
                        }
                        let mut v = error_json(mode, Some((from, to, depart)), &msg);
                        v["line"] = json!(i + 1);
                        v
                    }
                }
            }
        };
        if writeln!(out, "{obj}").is_err() {
            return EXIT_BAD_INPUT; // stdout closed
        }
    }
    let _ = out.flush();
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_name_each_end_in_one_form() {
        let c = Columns::from_header("from,to,depart").unwrap();
        assert_eq!(c, Columns::default_order());
        let c = Columns::from_header("depart, to_osm ,from_lat,from_lon").unwrap();
        assert_eq!(
            c,
            Columns {
                from: EndColumn::Coord { lat: 2, lon: 3 },
                to: EndColumn::Osm(1),
                depart: 0,
                width: 4
            }
        );
        for (bad, says) in [
            ("from,to", "depart is missing"),
            ("from,from_osm,to,depart", "from end needs exactly one"),
            ("from,to_lat,depart", "to end needs exactly one"),
            ("from,to,depart,from", "given twice"),
            ("from,to,departure", "unknown column 'departure'"),
        ] {
            let e = Columns::from_header(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn a_query_line_is_not_a_header() {
        for line in ["0,1,2", "-1,2,3", "nan,1,2", "inf,1,2", " 7 ,1,2", ""] {
            assert!(!Columns::is_header(line), "{line}");
        }
        for line in ["from,to,depart", "from_osm,to_osm,depart", "x,y,z"] {
            assert!(Columns::is_header(line), "{line}");
        }
    }
}
