//! `tdroute-router subset`: cut a connected piece of about N nodes out of a network (see
//! [`tdroute_common::subset`]) and write it as `OUT.cnode` / `OUT.cedge`, so that every command
//! loads it as `sstd:OUT`. Also writes `OUT.nodes.csv` (`subset_id,original_id`). The written
//! pair is read back and the largest relative change of an arc length is reported.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;
use serde_json::json;
use tdroute_common::bounded::check_count;
use tdroute_common::load::sstd;
use tdroute_common::output::{check_target, write_all};
use tdroute_common::save::{max_rel_length_change, sstd_texts, with_suffix};
use tdroute_common::subset::{cut_with, undirected_edge_count, Growth};
use tdroute_common::{CategoryTable, NetworkSpec};

use super::{bounds, EXIT_BAD_INPUT, EXIT_OK};

/// Arguments of `tdroute-router subset`: cut a connected sub-network for the paper's experiment.
#[derive(Debug, Args)]
pub struct SubsetArgs {
    /// Network to cut from: builtin, builtin:NAME, sstd:PREFIX or dimacs:PREFIX.
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// Nodes in the subset.
    #[arg(long, default_value_t = 80, value_parser = bounds::subset_nodes)]
    pub nodes: usize,
    /// Seed choosing the start node of the region growing.
    #[arg(long, default_value_t = 1, value_parser = bounds::seed)]
    pub seed: u64,
    /// Region growing: dense (the frontier node with most roads into the region first) or bfs.
    #[arg(long, default_value = "dense")]
    pub growth: Growth,
    /// Try the seeds SEED..SEED+K-1 and keep the piece with the most roads (ties: the first), so
    /// that routes have alternatives on a sparse network such as cal.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = bounds::best_of)]
    pub best_of: u64,
    /// Output prefix: writes OUT.cnode, OUT.cedge and OUT.nodes.csv.
    #[arg(long, value_name = "PREFIX")]
    pub out: PathBuf,
    /// Print a JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Cuts the subset, writes it atomically and returns the exit code.
pub fn run(args: &SubsetArgs) -> i32 {
    match execute(args) {
        Ok(()) => EXIT_OK,
        Err(msg) => {
            eprintln!("error: {msg}");
            EXIT_BAD_INPUT
        }
    }
}

fn execute(args: &SubsetArgs) -> Result<(), String> {
    // A `SubsetArgs` built in code skips the parsers.
    check_count(
        args.best_of,
        1..=super::bounds::MAX_BEST_OF,
        "a number of seeds to try",
    )
    .map_err(|e| format!("--best-of {}: {e}", args.best_of))?;
    // Every output is checked before the cut and written together after it.
    let map_path = with_suffix(&args.out, ".nodes.csv");
    for suffix in [".cnode", ".cedge", ".nodes.csv"] {
        check_target(&with_suffix(&args.out, suffix)).map_err(|e| e.to_string())?;
    }
    let cats = CategoryTable::default();
    let net = args.network.load(&cats).map_err(|e| e.to_string())?;
    let mut best: Option<(usize, u64, tdroute_common::subset::Subset)> = None;
    for seed in args.seed..args.seed.saturating_add(args.best_of) {
        let s = cut_with(&net, args.nodes, seed, args.growth)
            .map_err(|e| format!("{}: {e}", args.network))?;
        let edges = undirected_edge_count(&s.network);
        if best.as_ref().is_none_or(|b| edges > b.0) {
            best = Some((edges, seed, s));
        }
    }
    let (_, seed, s) = best.expect("at least one seed tried");
    let (written, [cnode, cedge]) = sstd_texts(&s.network, &args.out).map_err(|e| e.to_string())?;
    let mut map = String::from("subset_id,original_id\n");
    for (i, u) in s.original.iter().enumerate() {
        let _ = writeln!(map, "{i},{u}");
    }
    write_all(&[
        (&written.cnode, cnode.as_bytes()),
        (&written.cedge, cedge.as_bytes()),
        (&map_path, map.as_bytes()),
    ])
    .map_err(|e| e.to_string())?;
    let back = sstd::load(&args.out, &cats).map_err(|e| e.to_string())?;
    let change = max_rel_length_change(&s.network, &back)
        .ok_or("the written files read back as another network (a loader or writer bug)")?;
    let edges = undirected_edge_count(&s.network);
    let mut out = std::io::stdout().lock();
    let printed = if args.json {
        writeln!(
            out,
            "{}",
            json!({
                "source": args.network.to_string(),
                "source_nodes": net.n_nodes(),
                "source_edges": undirected_edge_count(&net),
                "seed": seed,
                "seeds_tried": args.best_of,
                "growth": format!("{:?}", args.growth).to_lowercase(),
                "start_node": s.start,
                "nodes": s.network.n_nodes(),
                "edges": edges,
                "arcs": s.network.n_arcs(),
                "out": format!("sstd:{}", args.out.display()),
                "max_rel_length_change": change,
                "x_shift_m": written.x_shift_m,
            })
        )
    } else {
        writeln!(
            out,
            "subset of {} ({} nodes, {} edges) from start node {} (seed {}): {} nodes, {} edges \
             ({} arcs), average degree {:.2}; paper: 80 nodes, 150 edges\n\
             written as sstd:{} (largest relative length change on reading back: {change:.2e})",
            args.network,
            net.n_nodes(),
            undirected_edge_count(&net),
            s.start,
            seed,
            s.network.n_nodes(),
            edges,
            s.network.n_arcs(),
            2.0 * edges as f64 / s.network.n_nodes() as f64,
            args.out.display(),
        )
    };
    // A closed pipe (e.g. `| head`) is not an error of the cut.
    let _ = printed;
    Ok(())
}
