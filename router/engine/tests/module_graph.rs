//! The engine's files import each other without a circle: every `crate::` path (and every
//! name of a `use crate::{..}` group, re-exports of lib.rs resolved to their file) is an edge
//! from the file that names it to the file that defines it, and that graph has no cycle. Doc
//! comments are not imports and are skipped; test modules are included.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// Code lines of `text`, without comments (doc or plain) at the line's start or end.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `name -> module` for the `pub use module::{..}` re-exports of lib.rs.
fn reexports(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    for line in code(lib).lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, names)) = rest.split_once("::") else {
            continue;
        };
        let names = names
            .trim_end_matches(';')
            .trim_matches(|c| c == '{' || c == '}');
        for n in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            map.insert(n.to_string(), module.to_string());
        }
    }
    map
}

/// The first path segments named after `crate::` in `text`, including each top-level item of
/// a `crate::{..}` group.
fn crate_names(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let end = group
                .char_indices()
                .find(|&(_, c)| {
                    depth += match c {
                        '{' => 1,
                        '}' => -1,
                        _ => 0,
                    };
                    depth == 0
                })
                .map_or(group.len(), |(j, _)| j);
            let (mut item, mut depth) = (String::new(), 0);
            for c in group[..end].chars().chain([',']) {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(first_ident(&item));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                item.push(c);
            }
        } else {
            out.push(first_ident(rest));
        }
    }
    out.retain(|n| !n.is_empty());
    out
}

fn first_ident(s: &str) -> String {
    s.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The engine's file graph (lib.rs excluded: it declares and re-exports, and depends on all).
fn graph(src: &Path) -> Graph {
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let names = reexports(&lib);
    let mut files = BTreeMap::new();
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        if p.extension().is_some_and(|x| x == "rs") && stem != "lib" {
            files.insert(stem, std::fs::read_to_string(&p).unwrap());
        }
    }
    let mut g = Graph::new();
    for (m, text) in &files {
        let deps = g.entry(m.clone()).or_default();
        for n in crate_names(&code(text)) {
            let target = if files.contains_key(&n) {
                Some(n)
            } else {
                names.get(&n).cloned()
            };
            if let Some(t) = target.filter(|t| t != m && files.contains_key(t)) {
                deps.insert(t);
            }
        }
    }
    g
}

/// A cycle of `g` as a list of nodes (first repeated at the end), if there is one.
fn cycle(g: &Graph) -> Option<Vec<String>> {
    fn visit(
        g: &Graph,
        v: &str,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(v.to_string(), 1);
        stack.push(v.to_string());
        for w in g.get(v).into_iter().flatten() {
            match state.get(w.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|x| x == w).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(w.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(g, w, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(v.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in g.keys() {
        if state.get(v.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(g, v, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn the_engines_files_import_each_other_without_a_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph(&src);
    // The graph was read: the search imports the arc costs and the prepared snapshot.
    assert!(
        g["search"].contains("cost") && g["search"].contains("prepared"),
        "{g:?}"
    );
    assert!(g["prepared"].contains("horizon") && g["horizon"].contains("parallel"));
    if let Some(c) = cycle(&g) {
        panic!("import circle: {}", c.join(" -> "));
    }
}

/// The check itself finds circles, through re-exports and `use` groups too.
#[test]
fn a_circle_is_found() {
    let names = reexports("pub use b::{Bee, Other};\npub use c::Sea; // a comment\n");
    assert_eq!(names["Bee"], "b");
    assert_eq!(names["Sea"], "c");
    assert_eq!(
        crate_names("use crate::{a::X, b::{Y, Z}, Bee};\nlet x = crate::c::f();"),
        ["a", "b", "Bee", "c"]
    );
    let mut g = Graph::new();
    for (v, w) in [("a", "b"), ("b", "c"), ("c", "d")] {
        g.entry(v.into()).or_default().insert(w.into());
    }
    assert_eq!(cycle(&g), None);
    g.entry("d".into()).or_default().insert("b".into());
    assert_eq!(cycle(&g).unwrap(), ["b", "c", "d", "b"]);
}
