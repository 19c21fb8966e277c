//! The per-pair CSV of `tdroute-router eval`: one row per source/destination pair with the three
//! routes and their times. It lives in common because two programs read it: the router's `plot`
//! and the predictor's `probe`, which drives the routes through independent traffic runs (the
//! router and the predictor never depend on each other; they exchange files).
//!
//! Columns (times in seconds, latencies in microseconds, lists joined with `-`):
//!
//! | column | meaning |
//! |---|---|
//! | `pair` | 0-based index of the pair |
//! | `from`, `to`, `depart` | the query |
//! | `static_planned` | static route: sum of the departure-slot weights (the paper's `T`) |
//! | `static_realized` | static route driven under fifo evaluation of the prediction |
//! | `paper_own` | paper-mode route: the time Algorithm 1 itself reports (step lookups) |
//! | `paper_fifo` | paper-mode route driven under fifo evaluation |
//! | `fifo` | exact earliest-arrival route under fifo evaluation |
//! | `static_us`, `paper_us`, `fifo_us` | query latency of each mode |
//! | `static_arcs`, `paper_arcs`, `fifo_arcs` | arc ids of each route (CSR ids of the network) |
//! | `static_path`, `paper_path`, `fifo_path` | node ids of each route |

use std::fmt::Write as _;
use std::path::Path;

use crate::{ArcId, LoadError, NodeId};

/// One row of the per-pair CSV.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PairRecord {
    /// 0-based index of the pair.
    pub pair: usize,
    /// Source node.
    pub from: NodeId,
    /// Target node.
    pub to: NodeId,
    /// Departure (s, simulation clock).
    pub depart: f64,
    /// Static route: the sum of the departure-slot weights (the paper's `T`).
    pub static_planned: f64,
    /// Static route driven under fifo evaluation of the prediction.
    pub static_realized: f64,
    /// Paper-mode route: the time Algorithm 1 itself reports (step lookups).
    pub paper_own: f64,
    /// Paper-mode route driven under fifo evaluation.
    pub paper_fifo: f64,
    /// The exact earliest-arrival (fifo) route's travel time.
    pub fifo: f64,
    /// Query latency of the static search (us).
    pub static_us: f64,
    /// Query latency of the paper-mode search (us).
    pub paper_us: f64,
    /// Query latency of the fifo search (us).
    pub fifo_us: f64,
    /// Arc ids of the static route.
    pub static_arcs: Vec<ArcId>,
    /// Arc ids of the paper-mode route.
    pub paper_arcs: Vec<ArcId>,
    /// Arc ids of the fifo route.
    pub fifo_arcs: Vec<ArcId>,
    /// Node ids of the static route.
    pub static_path: Vec<NodeId>,
    /// Node ids of the paper-mode route.
    pub paper_path: Vec<NodeId>,
    /// Node ids of the fifo route.
    pub fifo_path: Vec<NodeId>,
}

/// The header line, in column order.
pub const HEADER: &str = "pair,from,to,depart,static_planned,static_realized,paper_own,paper_fifo,\
fifo,static_us,paper_us,fifo_us,static_arcs,paper_arcs,fifo_arcs,static_path,paper_path,fifo_path";

fn join(xs: &[u32]) -> String {
    let mut s = String::with_capacity(xs.len() * 6);
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            s.push('-');
        }
        let _ = write!(s, "{x}");
    }
    s
}

impl PairRecord {
    /// The CSV line (no newline). Floats use Rust's shortest round-trip formatting, so a reader
    /// recovers the exact values.
    pub fn to_csv_line(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.pair,
            self.from,
            self.to,
            self.depart,
            self.static_planned,
            self.static_realized,
            self.paper_own,
            self.paper_fifo,
            self.fifo,
            self.static_us,
            self.paper_us,
            self.fifo_us,
            join(&self.static_arcs),
            join(&self.paper_arcs),
            join(&self.fifo_arcs),
            join(&self.static_path),
            join(&self.paper_path),
            join(&self.fifo_path),
        )
    }

    /// Saving of the exact fifo route over the static route, both driven under fifo (s).
    pub fn fifo_saving(&self) -> f64 {
        self.static_realized - self.fifo
    }
    /// Saving of the paper-mode route over the static route, both driven under fifo (s).
    pub fn paper_saving(&self) -> f64 {
        self.static_realized - self.paper_fifo
    }
}

/// Writes a header and the records.
pub fn to_csv(records: &[PairRecord]) -> String {
    let mut s = String::with_capacity(64 * (records.len() + 1));
    s.push_str(HEADER);
    s.push('\n');
    for r in records {
        s.push_str(&r.to_csv_line());
        s.push('\n');
    }
    s
}

/// Reads a per-pair CSV; errors name the file, line and column.
pub fn read(path: &Path) -> Result<Vec<PairRecord>, LoadError> {
    let text = crate::load::read_text(path)?;
    parse(&text, path)
}

/// Parses per-pair CSV text (`origin` only names the source in errors).
pub fn parse(text: &str, origin: &Path) -> Result<Vec<PairRecord>, LoadError> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim_end() == HEADER => {}
        _ => {
            return Err(LoadError::at_line(
                origin,
                1,
                format!("expected the header `{HEADER}`"),
            ))
        }
    }
    let names: Vec<&str> = HEADER.split(',').collect();
    let mut out = Vec::new();
    for (i, line) in lines {
        let ln = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.trim_end().split(',').collect();
        if f.len() != names.len() {
            return Err(LoadError::at_line(
                origin,
                ln,
                format!(
                    "expected {} comma-separated fields, found {}",
                    names.len(),
                    f.len()
                ),
            ));
        }
        let bad = |c: usize, what: &str| {
            LoadError::at_line(
                origin,
                ln,
                format!("field {}: expected {what}, found '{}'", names[c], f[c]),
            )
        };
        let num = |c: usize| -> Result<f64, LoadError> {
            f[c].parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(c, "a finite number"))
        };
        let id = |c: usize| -> Result<u32, LoadError> {
            f[c].parse::<u32>()
                .map_err(|_| bad(c, "a non-negative integer"))
        };
        let list = |c: usize| -> Result<Vec<u32>, LoadError> {
            if f[c].is_empty() {
                return Ok(Vec::new());
            }
            f[c].split('-')
                .map(|x| x.parse::<u32>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(c, "ids joined with '-'"))
        };
        out.push(PairRecord {
            pair: id(0)? as usize,
            from: id(1)?,
            to: id(2)?,
            depart: num(3)?,
            static_planned: num(4)?,
            static_realized: num(5)?,
            paper_own: num(6)?,
            paper_fifo: num(7)?,
            fifo: num(8)?,
            static_us: num(9)?,
            paper_us: num(10)?,
            fifo_us: num(11)?,
            static_arcs: list(12)?,
            paper_arcs: list(13)?,
            fifo_arcs: list(14)?,
            static_path: list(15)?,
            paper_path: list(16)?,
            fifo_path: list(17)?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> PairRecord {
        PairRecord {
            pair: 3,
            from: 0,
            to: 9,
            depart: 0.5,
            static_planned: 46.0,
            static_realized: 47.1 / 3.0,
            paper_own: 36.0,
            paper_fifo: 0.1 + 0.2,
            fifo: 35.0,
            static_us: 1.5,
            paper_us: 2.0,
            fifo_us: 3.25,
            static_arcs: vec![1, 4, 7],
            paper_arcs: vec![0, 2],
            fifo_arcs: vec![0],
            static_path: vec![0, 2, 5, 9],
            paper_path: vec![0, 1, 9],
            fifo_path: vec![0, 9],
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let rs = vec![sample(), PairRecord::default()];
        let text = to_csv(&rs);
        assert_eq!(parse(&text, Path::new("x.csv")).unwrap(), rs);
    }

    #[test]
    fn errors_name_line_and_field() {
        let text = format!(
            "{HEADER}\n{}\n",
            sample().to_csv_line().replace(",46,", ",4x6,")
        );
        let e = parse(&text, Path::new("x.csv")).unwrap_err().to_string();
        assert!(e.contains("x.csv:2") && e.contains("static_planned"), "{e}");
        let e = parse("a,b\n", Path::new("x.csv")).unwrap_err().to_string();
        assert!(e.contains("x.csv:1") && e.contains("header"), "{e}");
        let text = format!("{HEADER}\n1,2\n");
        let e = parse(&text, Path::new("x.csv")).unwrap_err().to_string();
        assert!(e.contains("x.csv:2") && e.contains("18"), "{e}");
    }
}
