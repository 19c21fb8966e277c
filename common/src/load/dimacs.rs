//! DIMACS 9th implementation challenge graphs: `PREFIX.gr` or `PREFIX.gr.gz` (gzip is detected by
//! which of the two exists), and optional coordinates `PREFIX.co` / `PREFIX.co.gz`.
//!
//! - `.gr`: `c` comment lines, one `p sp n m` line, then `a u v w` lines, nodes numbered from 1
//!   (stored 0-based). Each `a` line is one directed arc; the builder pairs reverse arcs as twins.
//!   The number of `a` lines must equal `m`, and `n` must be backed by the file: at most one
//!   node per byte of the `.gr` text (or of the `.co`, which has a line per node). A larger `n`
//!   is refused at the `p` line before anything is allocated for it, so the memory a network
//!   takes is bounded by a multiple of its files' size.
//! - **Weights.** A `-d` file (name containing `-d.`, and any name that is not `-t`) holds
//!   decimetres: length = w / 10 m. A `-t` file (name containing `-t.`) holds travel times in the
//!   challenge's own unit, while tdroute stores lengths and derives times from categories. The
//!   loader turns a `-t` weight into an equivalent length, `w x` [`METRES_PER_TIME_UNIT`] (0.04 m),
//!   the median metres per time unit over the DE arcs longer than 50 m (`-d` weight / `-t`
//!   weight has median 0.4 dm there, p10 0.4, p90 0.6), so lengths keep the file's travel-time
//!   ratios and are of the right order. Use the `-d` file when true distances matter.
//! - Weight 0 becomes [`super::MIN_LENGTH_M`]; a weight whose length exceeds
//!   [`super::MAX_LENGTH_M`] is refused with its line. **Self-loop arcs (`u == v`) are
//!   dropped** (DE has 448), so a loaded network has `m` minus the self loops arcs. Parallel
//!   arcs are kept.
//! - `.co`: `p aux sp co n` (same `n`), then exactly one `v id x y` per node, x and y being
//!   longitude and latitude times 1e6 ([`CoordSystem::LonLat`]). For a `-t` file without its own
//!   `.co` the `-d` sibling's is used (the challenge ships one per state). Without any `.co` every
//!   coordinate is 0 and the system is planar.
//! - The name is the file stem without `.gr` (`USA-road-d.DE`).

use std::path::{Path, PathBuf};

use super::checked_length;
use super::text::{numbered_lines, parse, read_text, stem, with_suffix};
use crate::{CategoryTable, CoordSystem, LoadError, NetworkBuilder, NodeId, RoadNetwork};

/// Metres of equivalent length per `-t` weight unit (see the module doc for how it was measured).
pub const METRES_PER_TIME_UNIT: f64 = 0.04;

/// What the `w` of an `a` line means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightUnit {
    /// `-d` files: decimetres.
    Decimetres,
    /// `-t` files: challenge travel-time units, scaled by [`METRES_PER_TIME_UNIT`].
    TravelTime,
}

impl WeightUnit {
    /// The unit the challenge's naming convention implies for a file stem.
    pub fn of_stem(stem: &str) -> Self {
        if stem.contains("-t.") {
            WeightUnit::TravelTime
        } else {
            WeightUnit::Decimetres
        }
    }
    fn metres(self, w: u64) -> f64 {
        match self {
            WeightUnit::Decimetres => w as f64 / 10.0,
            WeightUnit::TravelTime => w as f64 * METRES_PER_TIME_UNIT,
        }
    }
}

/// Loads a DIMACS graph with the weight unit its name implies ([`WeightUnit::of_stem`]).
pub fn load(prefix: &Path, categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
    load_with_unit(prefix, categories, WeightUnit::of_stem(&stem(prefix)))
}

/// Loads a DIMACS graph reading the weights in `unit`.
pub fn load_with_unit(
    prefix: &Path,
    categories: &CategoryTable,
    unit: WeightUnit,
) -> Result<RoadNetwork, LoadError> {
    let gr = existing(prefix, ".gr").ok_or_else(|| {
        LoadError::file(
            with_suffix(prefix, ".gr"),
            format!(
                "not found (nor {}): expected a DIMACS graph file",
                with_suffix(prefix, ".gr.gz").display()
            ),
        )
    })?;
    let name = stem(prefix);
    let graph = read_graph(&gr)?;
    let n = graph.n;
    let co = existing(prefix, ".co").or_else(|| {
        let sibling = name.replace("-t.", "-d.");
        (sibling != name)
            .then(|| existing(&prefix.with_file_name(sibling), ".co"))
            .flatten()
    });
    let co_text = co.as_ref().map(|p| read_text(p)).transpose()?;
    // The node count is a number in the file: believe it only as far as the file backs it
    // (one node per byte of the graph or coordinate text), before allocating.
    let backed = graph.text_bytes.max(co_text.as_deref().map_or(0, str::len));
    if n > backed {
        return Err(LoadError::at_line(
            &gr,
            graph.problem_line,
            format!(
                "field n: {n} nodes, more than the {backed} bytes of the file{}: expected at \
                 most one node per byte",
                match &co {
                    Some(p) => format!(" and of {}", p.display()),
                    None => String::new(),
                }
            ),
        ));
    }
    let mut b = NetworkBuilder::with_nodes(name.clone(), n);
    let system = match (co, co_text) {
        (Some(co), Some(text)) => {
            read_coords(&co, &text, n, &mut b)?;
            CoordSystem::LonLat
        }
        _ => CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
    };
    for (u, v, w, ln) in graph.arcs {
        let len = checked_length(unit.metres(w)).map_err(|why| {
            LoadError::at_line(&gr, ln, format!("field w: weight {w}: expected {why}"))
        })?;
        b.add_arc(u, v, len, categories.classify(len));
    }
    Ok(b.build(system, categories.clone()))
}

/// `prefix + ext` or `prefix + ext + ".gz"`, whichever exists (plain first).
fn existing(prefix: &Path, ext: &str) -> Option<PathBuf> {
    [ext.to_string(), format!("{ext}.gz")]
        .iter()
        .map(|s| with_suffix(prefix, s))
        .find(|p| p.exists())
}

/// One `a u v w` line, 0-based, with its line number.
type RawArc = (NodeId, NodeId, u64, usize);

/// What a `.gr` file holds.
struct Graph {
    /// The node count of the `p` line (not yet checked against the file, see `load_with_unit`).
    n: usize,
    /// Line of the `p` line.
    problem_line: usize,
    /// Length of the text (after gunzip), which bounds the node count it can declare.
    text_bytes: usize,
    /// The arcs, self loops removed.
    arcs: Vec<RawArc>,
}

/// Reads the problem line and the arcs.
fn read_graph(path: &Path) -> Result<Graph, LoadError> {
    let text = read_text(path)?;
    let mut problem: Option<(usize, usize, usize)> = None; // (n, m, line)
    let mut arcs = Vec::new();
    let mut n_arc_lines = 0usize;
    for (ln, line) in numbered_lines(&text) {
        let toks: Vec<&str> = line.split_whitespace().collect();
        match toks[0] {
            "c" => {}
            "p" => {
                if let Some((_, _, first)) = problem {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!(
                            "second problem line: expected one `p sp n m` (first at line {first})"
                        ),
                    ));
                }
                if toks.len() != 4 || toks[1] != "sp" {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!("expected a problem line `p sp n m`, found '{line}'"),
                    ));
                }
                let n: usize = parse(path, ln, toks[2], "n", "a non-negative integer")?;
                let m: usize = parse(path, ln, toks[3], "m", "a non-negative integer")?;
                if n >= NodeId::MAX as usize {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!("field n: {n} nodes is too many"),
                    ));
                }
                // An `a` line has at least 8 bytes (`a 1 2 0\n`): reserve no more than fit.
                arcs.reserve(m.min(text.len() / 8));
                problem = Some((n, m, ln));
            }
            "a" => {
                let Some((n, _, _)) = problem else {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        "arc line before the problem line: expected `p sp n m` first",
                    ));
                };
                if toks.len() != 4 {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!(
                            "expected 4 fields `a u v w`, found {}: '{line}'",
                            toks.len()
                        ),
                    ));
                }
                let node = |tok: &str, name: &str| -> Result<NodeId, LoadError> {
                    let v: u64 = parse(path, ln, tok, name, "a node id 1..n")?;
                    if v == 0 || v as usize > n {
                        return Err(LoadError::at_line(
                            path,
                            ln,
                            format!("field {name}: expected a node id in 1..={n}, found {v}"),
                        ));
                    }
                    Ok((v - 1) as NodeId)
                };
                let (u, v) = (node(toks[1], "u")?, node(toks[2], "v")?);
                let w: u64 = parse(path, ln, toks[3], "w", "a non-negative integer weight")?;
                n_arc_lines += 1;
                if u != v {
                    arcs.push((u, v, w, ln));
                }
            }
            _ => {
                return Err(LoadError::at_line(
                    path,
                    ln,
                    format!("expected a `c`, `p` or `a` line, found '{line}'"),
                ))
            }
        }
    }
    let Some((n, m, pline)) = problem else {
        return Err(LoadError::file(
            path,
            "no problem line: expected `p sp n m`",
        ));
    };
    if n_arc_lines != m {
        return Err(LoadError::at_line(
            path,
            pline,
            format!("the problem line announces {m} arcs, the file has {n_arc_lines} `a` lines"),
        ));
    }
    Ok(Graph {
        n,
        problem_line: pline,
        text_bytes: text.len(),
        arcs,
    })
}

/// Reads `v id x y` (lon/lat x 1e6) into the builder; every node must get exactly one.
fn read_coords(path: &Path, text: &str, n: usize, b: &mut NetworkBuilder) -> Result<(), LoadError> {
    let mut seen_p = false;
    let mut line_of = vec![0usize; n];
    let mut count = 0usize;
    for (ln, line) in numbered_lines(text) {
        let toks: Vec<&str> = line.split_whitespace().collect();
        match toks[0] {
            "c" => {}
            "p" => {
                if seen_p || toks.len() != 5 || toks[1..4] != ["aux", "sp", "co"] {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!("expected one problem line `p aux sp co n`, found '{line}'"),
                    ));
                }
                let k: usize = parse(path, ln, toks[4], "n", "a non-negative integer")?;
                if k != n {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!("field n: expected {n} (the node count of the graph), found {k}"),
                    ));
                }
                seen_p = true;
            }
            "v" => {
                if !seen_p {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        "coordinate line before the problem line: expected `p aux sp co n` first",
                    ));
                }
                if toks.len() != 4 {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!(
                            "expected 4 fields `v id x y`, found {}: '{line}'",
                            toks.len()
                        ),
                    ));
                }
                let id: u64 = parse(path, ln, toks[1], "id", "a node id 1..n")?;
                if id == 0 || id as usize > n {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!("field id: expected a node id in 1..={n}, found {id}"),
                    ));
                }
                let x: i64 = parse(path, ln, toks[2], "x", "an integer (longitude x 1e6)")?;
                let y: i64 = parse(path, ln, toks[3], "y", "an integer (latitude x 1e6)")?;
                let i = (id - 1) as usize;
                if line_of[i] != 0 {
                    return Err(LoadError::at_line(
                        path,
                        ln,
                        format!("node {id} already has coordinates (line {}): expected one `v` line per node", line_of[i]),
                    ));
                }
                line_of[i] = ln;
                count += 1;
                b.set_coord(i as NodeId, x as f64 / 1e6, y as f64 / 1e6);
            }
            _ => {
                return Err(LoadError::at_line(
                    path,
                    ln,
                    format!("expected a `c`, `p` or `v` line, found '{line}'"),
                ))
            }
        }
    }
    if !seen_p {
        return Err(LoadError::file(
            path,
            "no problem line: expected `p aux sp co n`",
        ));
    }
    if count != n {
        let missing = line_of.iter().position(|&l| l == 0).unwrap_or(0) + 1;
        return Err(LoadError::file(
            path,
            format!(
                "expected coordinates for all {n} nodes, found {count} (node {missing} has none)"
            ),
        ));
    }
    Ok(())
}
