//! `tdroute-router arcs`: the network's arc table in CSR order, so that a program that reads
//! snapshots without this code base can map a road `(u, v)` to its column: the travel time of
//! arc `a` in slot `k` is `tt[a * n_slots + k]` (docs/WIRE.md, "Snapshot sample"). How the ids
//! are ordered, and how parallel arcs are told apart, is in docs/CLI.md ("tdroute-router arcs").

use std::collections::HashMap;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use clap::Args;
use serde_json::{json, Value};
use tdroute_common::network::NO_ARC;
use tdroute_common::{NetworkSpec, RoadNetwork};

use super::source::categories;
use super::{EXIT_BAD_INPUT, EXIT_OK};

/// The arguments of `arcs` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct ArcsArgs {
    /// Network: builtin, builtin:NAME, sstd:PREFIX or dimacs:PREFIX.
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// Config file whose road tables (`[classify]`, `[[category]]`) give the categories, and so
    /// the free-flow times, e.g. the predictor's config (docs/CONFIG.md).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// JSON lines: a header object, then one object per arc.
    #[arg(long)]
    pub json: bool,
}

/// What the header says about the arc order (the same words as docs/CLI.md).
pub const ORDER: &str = "arc ids are the CSR order: by tail node id, then, among the arcs of one \
                         tail, in the order the network was read (input order)";

/// The CSV columns of the text form, in order (the JSON objects use the same names).
pub const COLUMNS: [&str; 8] = [
    "arc",
    "from",
    "to",
    "length_m",
    "category",
    "free_flow_s",
    "twin",
    "parallel",
];

/// Runs `arcs`; exit 0, or 2 when the network or config cannot be loaded. A closed stdout (the
/// reader went away, e.g. `| head`) ends the output early with exit 0.
pub fn run(args: &ArcsArgs) -> i32 {
    let net = match categories(args.config.as_deref())
        .and_then(|cats| args.network.load(&cats).map_err(|e| e.to_string()))
    {
        Ok(net) => net,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let mut out = BufWriter::new(std::io::stdout().lock());
    // A write error can only be a reader that went away: nothing is left to tell.
    let _ = write_table(&net, &args.network.name(), args.json, &mut out).and_then(|()| out.flush());
    EXIT_OK
}

/// For each arc, how many arcs with the same tail and head have a smaller id: 0 for the first
/// (or only) arc of a road `(u, v)`, 1 for the next parallel one, and so on.
pub fn parallel_ranks(net: &RoadNetwork) -> Vec<u32> {
    let mut rank = vec![0u32; net.n_arcs()];
    let mut seen: HashMap<u32, u32> = HashMap::new();
    for u in 0..net.n_nodes() {
        seen.clear();
        for a in net.out_arcs(u as u32) {
            let k = seen.entry(net.head(a)).or_insert(0);
            rank[a] = *k;
            *k += 1;
        }
    }
    rank
}

/// An `f32` as the JSON number with its shortest decimal form (`1.1`, not
/// `1.100000023841858`), which parses back to the same `f32`; `null` if not finite.
fn short(x: f32) -> Value {
    format!("{x}")
        .parse::<f64>()
        .map_or(Value::Null, |v| json!(v))
}

/// The header: which network, so a reader can check it against a snapshot's header
/// (`fingerprint`, `n_arcs`) and find its services (`service_network`: the network part of the
/// service names, docs/CLI.md "Service names").
pub fn header_json(net: &RoadNetwork, service_network: &str) -> Value {
    json!({
        "network": net.name(),
        "service_network": service_network,
        "n_nodes": net.n_nodes(),
        "n_arcs": net.n_arcs(),
        "fingerprint": format!("{:#018x}", net.fingerprint()),
        "order": ORDER,
        "columns": COLUMNS,
    })
}

/// Writes the table: text (a `#` comment line with the header, then CSV with a header row) or
/// JSON lines (the header object, then one object per arc), one arc per line in id order.
pub fn write_table(
    net: &RoadNetwork,
    service_network: &str,
    json: bool,
    out: &mut impl Write,
) -> std::io::Result<()> {
    let ranks = parallel_ranks(net);
    let cats = net.categories();
    if json {
        writeln!(out, "{}", header_json(net, service_network))?;
    } else {
        writeln!(
            out,
            "# network {}: {} nodes, {} arcs, fingerprint {:#018x}; {ORDER}",
            net.name(),
            net.n_nodes(),
            net.n_arcs(),
            net.fingerprint()
        )?;
        writeln!(out, "{}", COLUMNS.join(","))?;
    }
    for (a, &parallel) in ranks.iter().enumerate() {
        let twin = net.twin(a);
        let twin = (twin != NO_ARC).then_some(twin);
        let category = &cats.get(net.category_of(a)).name;
        if json {
            let v = json!({
                "arc": a,
                "from": net.tail(a),
                "to": net.head(a),
                "length_m": short(net.length_m(a)),
                "category": category,
                "free_flow_s": short(net.free_flow_time_s(a)),
                "twin": twin,
                "parallel": parallel,
            });
            writeln!(out, "{v}")?;
        } else {
            writeln!(
                out,
                "{a},{},{},{},{category},{},{},{}",
                net.tail(a),
                net.head(a),
                net.length_m(a),
                net.free_flow_time_s(a),
                twin.map_or(String::new(), |t| t.to_string()),
                parallel
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use tdroute_common::network::{CoordSystem, NetworkBuilder};
    use tdroute_common::CategoryTable;

    /// Two parallel roads 0 -> 1 (the second one-way), one 1 -> 2, read in that order.
    fn parallel() -> RoadNetwork {
        let mut b = NetworkBuilder::with_nodes("par", 3);
        b.add_edge(0, 1, 100.0, 2);
        b.add_arc(0, 1, 150.0, 2);
        b.add_edge(1, 2, 80.0, 1);
        b.build(
            CoordSystem::Planar {
                metres_per_unit: 1.0,
            },
            CategoryTable::default(),
        )
    }

    #[test]
    fn parallel_arcs_are_ranked_in_id_order() {
        let net = parallel();
        let r = parallel_ranks(&net);
        let of = |u: u32, v: u32| -> Vec<(usize, u32)> {
            net.out_arcs(u)
                .filter(|&a| net.head(a) == v)
                .map(|a| (a, r[a]))
                .collect()
        };
        let zero_one = of(0, 1);
        assert_eq!(zero_one.len(), 2);
        assert_eq!((zero_one[0].1, zero_one[1].1), (0, 1));
        assert!(zero_one[0].0 < zero_one[1].0);
        // Input order within the tail: the 100 m road was read first.
        assert_eq!(net.length_m(zero_one[0].0), 100.0);
        assert_eq!(of(1, 2), vec![(of(1, 2)[0].0, 0)]);
    }

    #[test]
    fn text_and_json_lines_carry_every_arc() {
        let net = parallel();
        let mut text = Vec::new();
        write_table(&net, "par", false, &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("# network par: 3 nodes, 5 arcs, fingerprint 0x"));
        assert_eq!(lines[1], COLUMNS.join(","));
        assert_eq!(lines.len(), 2 + net.n_arcs());
        // The one-way 0 -> 1 has no twin: an empty field.
        let oneway = (0..net.n_arcs()).find(|&a| net.twin(a) == NO_ARC).unwrap();
        assert!(lines[2 + oneway].ends_with(",,1"), "{}", lines[2 + oneway]);

        let mut js = Vec::new();
        write_table(&net, "par", true, &mut js).unwrap();
        let js: Vec<Value> = String::from_utf8(js)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(js[0]["n_arcs"], 5);
        assert_eq!(js[0]["fingerprint"], format!("{:#018x}", net.fingerprint()));
        assert_eq!(js.len(), 1 + net.n_arcs());
        for (a, v) in js[1..].iter().enumerate() {
            assert_eq!(v["arc"], a);
            assert_eq!(v["from"], net.tail(a));
            assert_eq!(v["to"], net.head(a));
            assert_eq!(v["length_m"].as_f64().unwrap() as f32, net.length_m(a));
        }
        assert_eq!(js[1 + oneway]["twin"], Value::Null);
    }

    #[test]
    fn short_numbers_parse_back_to_the_same_f32() {
        for x in [1.1f32, 0.1, 123.456, 1e-7, 3.0e9] {
            let v = short(x);
            assert_eq!(v.as_f64().unwrap() as f32, x);
            assert!(v.to_string().len() <= format!("{x}").len() + 2, "{v}");
        }
        assert_eq!(short(f32::NAN), Value::Null);
    }
}
