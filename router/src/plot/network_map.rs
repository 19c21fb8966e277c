//! A map of a network with every road coloured by its predicted delay over free flow at one
//! slot, and routes (e.g. the static and the dynamic route of one pair) drawn over it.
//!
//! Delay factor of an arc = `tt[slot] / reference`. The reference is the free-flow time for
//! snapshots of the traffic model (which never go below it), and the arc's fastest slot for
//! snapshots no model produced (profiles such as Table 4, whose arcs have no real length, and
//! hand-made files that may go below free flow). A road's two arcs are drawn as one line with the
//! larger factor. Lon/lat maps are scaled by cos(latitude) so that shapes are not stretched. A
//! network without coordinates (a profile) is drawn in layers by hop distance from node 0.

use plotters::coord::Shift;
use plotters::prelude::*;
use tdroute_common::network::NO_ARC;
use tdroute_common::{ArcId, CoordSystem, RoadNetwork, SnapshotView};

use super::chart::{self, LabelAreas, Style};
use super::{viridis, DrawResult, Figure};

/// The map's chart: a smaller caption and margin than the other pictures', for more map.
const MAP: Style = Style {
    caption_px: 20,
    margin_px: 12,
    ..Style::REPORT
};

/// A route to draw: label, arcs, colour.
#[derive(Debug, Clone)]
pub struct MapRoute {
    /// Legend entry.
    pub label: String,
    /// The route's arcs, in order.
    pub arcs: Vec<ArcId>,
    /// Line colour.
    pub colour: RGBColor,
}

/// The map picture (`plot map`): roads coloured by delay factor, routes on top.
#[derive(Debug, Clone)]
pub struct NetworkMap {
    /// Caption.
    pub title: String,
    /// Per node: drawing position.
    pub pos: Vec<(f64, f64)>,
    /// Per drawn road: tail, head, delay factor.
    pub roads: Vec<(u32, u32, f64)>,
    /// The routes to draw and their node sequences (first drawn on top).
    pub routes: Vec<(MapRoute, Vec<u32>)>,
    /// Upper end of the colour scale (99th percentile of the factors).
    pub scale_max: f64,
    /// Whether node ids are written (small networks only).
    pub show_node_ids: bool,
}

/// Delay factor of `arc` at `slot` (see the module doc).
pub fn delay_factor(net: &RoadNetwork, snap: &SnapshotView, arc: usize, slot: usize) -> f64 {
    let p = snap.profile(arc);
    let fastest = p.iter().copied().fold(f32::INFINITY, f32::min) as f64;
    let from_model = snap.header.params.speed_law != tdroute_common::snapshot::NOT_FROM_MODEL;
    let ff = net.free_flow_time_s(arc) as f64;
    let reference = if from_model { ff.min(fastest) } else { fastest };
    p[slot.min(p.len() - 1)] as f64 / reference
}

/// Positions for a network without coordinates: column = hop distance from node 0 (undirected),
/// nodes of a column spread evenly; unreachable nodes in a last column.
fn layered(net: &RoadNetwork) -> Vec<(f64, f64)> {
    let n = net.n_nodes();
    let mut adj = vec![Vec::new(); n];
    for a in 0..net.n_arcs() {
        adj[net.tail(a) as usize].push(net.head(a));
        adj[net.head(a) as usize].push(net.tail(a));
    }
    let mut depth = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::from([0u32]);
    depth[0] = 0;
    while let Some(u) = queue.pop_front() {
        for &v in &adj[u as usize] {
            if depth[v as usize] == usize::MAX {
                depth[v as usize] = depth[u as usize] + 1;
                queue.push_back(v);
            }
        }
    }
    let last = depth
        .iter()
        .filter(|&&d| d != usize::MAX)
        .max()
        .copied()
        .unwrap_or(0)
        + 1;
    let depth: Vec<usize> = depth.into_iter().map(|d| d.min(last)).collect();
    let mut pos = vec![(0.0, 0.0); n];
    for d in 0..=last {
        let col: Vec<usize> = (0..n).filter(|&u| depth[u] == d).collect();
        for (i, &u) in col.iter().enumerate() {
            pos[u] = (
                d as f64,
                (i as f64 + 0.5) / col.len() as f64 * last.max(1) as f64,
            );
        }
    }
    pos
}

impl NetworkMap {
    /// The map of `net` coloured by `snap`'s delays at `slot`, with `routes` over it.
    pub fn new(
        net: &RoadNetwork,
        snap: &SnapshotView,
        slot: usize,
        routes: Vec<MapRoute>,
        title: &str,
    ) -> Self {
        let n = net.n_nodes();
        let coords: Vec<_> = (0..n as u32).map(|u| net.coord(u)).collect();
        let flat = coords
            .iter()
            .all(|c| c.x == coords[0].x && c.y == coords[0].y);
        let pos: Vec<(f64, f64)> = if flat {
            layered(net)
        } else {
            let k = match net.coord_system() {
                CoordSystem::LonLat => {
                    let lat = coords.iter().map(|c| c.y).sum::<f64>() / n as f64;
                    lat.to_radians().cos()
                }
                CoordSystem::Planar { .. } => 1.0,
            };
            coords.iter().map(|c| (c.x * k, c.y)).collect()
        };
        let mut roads = Vec::new();
        for a in 0..net.n_arcs() {
            let t = net.twin(a);
            if t != NO_ARC && (t as usize) < a {
                continue;
            }
            let mut f = delay_factor(net, snap, a, slot);
            if t != NO_ARC {
                f = f.max(delay_factor(net, snap, t as usize, slot));
            }
            roads.push((net.tail(a), net.head(a), f));
        }
        let mut fs: Vec<f64> = roads.iter().map(|r| r.2).collect();
        fs.sort_by(f64::total_cmp);
        let scale_max = tdroute_common::stats::quantile_sorted(&fs, 0.99).max(1.01);
        let routes = routes
            .into_iter()
            .map(|r| {
                let mut nodes: Vec<u32> = r.arcs.iter().map(|&a| net.tail(a as usize)).collect();
                if let Some(&last) = r.arcs.last() {
                    nodes.push(net.head(last as usize));
                }
                (r, nodes)
            })
            .collect();
        NetworkMap {
            title: title.to_string(),
            pos,
            roads,
            routes,
            scale_max,
            show_node_ids: n <= 120,
        }
    }
}

impl Figure for NetworkMap {
    fn size(&self) -> (u32, u32) {
        (1000, 860)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (main, bar) = root.split_horizontally(880);
        let xs = self.pos.iter().map(|p| p.0);
        let ys = self.pos.iter().map(|p| p.1);
        let (x0, x1) = (
            xs.clone().fold(f64::INFINITY, f64::min),
            xs.fold(f64::NEG_INFINITY, f64::max),
        );
        let (y0, y1) = (
            ys.clone().fold(f64::INFINITY, f64::min),
            ys.fold(f64::NEG_INFINITY, f64::max),
        );
        // Same scale on both axes: pad the shorter extent.
        let span = (x1 - x0).max(y1 - y0).max(1e-9) * 1.06;
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let mut chart = chart::cartesian(
            &main,
            &MAP,
            Some(&self.title),
            LabelAreas::default(),
            cx - span / 2.0..cx + span / 2.0,
            cy - span / 2.0..cy + span / 2.0,
        )?;
        let p = |u: u32| self.pos[u as usize];
        let width = if self.roads.len() > 5000 { 1 } else { 2 };
        chart.draw_series(self.roads.iter().map(|&(u, v, f)| {
            PathElement::new(
                vec![p(u), p(v)],
                viridis(f, 1.0, self.scale_max).stroke_width(width),
            )
        }))?;
        for (route, nodes) in self.routes.iter().rev() {
            let colour = route.colour;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    nodes.iter().map(|&u| p(u)).collect::<Vec<_>>(),
                    colour.mix(0.85).stroke_width(5),
                )))?
                .label(route.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(5))
                });
        }
        if let Some((_, nodes)) = self.routes.first() {
            for (u, name) in [(nodes.first(), "from"), (nodes.last(), "to")] {
                if let Some(&u) = u {
                    chart.draw_series(std::iter::once(Circle::new(p(u), 7, BLACK.filled())))?;
                    chart.draw_series(std::iter::once(
                        EmptyElement::at(p(u))
                            + Text::new(name.to_string(), (10, -22), chart::font(17)),
                    ))?;
                }
            }
        }
        if self.show_node_ids {
            chart.draw_series(self.pos.iter().enumerate().map(|(i, &q)| {
                Text::new(
                    format!("{i}"),
                    q,
                    chart::font(12).into_font().color(&RGBColor(60, 60, 60)),
                )
            }))?;
        }
        if !self.routes.is_empty() {
            chart::legend(&mut chart, &MAP, SeriesLabelPosition::LowerLeft)?;
        }
        // Colour bar: delay factor from 1 to the 99th percentile.
        let steps = 60;
        let (_, h) = bar.dim_in_pixel();
        let (top, bottom) = (60i32, h as i32 - 80);
        for i in 0..steps {
            let f0 = i as f64 / steps as f64;
            let y = bottom - ((bottom - top) as f64 * (f0 + 1.0 / steps as f64)) as i32;
            let yb = bottom - ((bottom - top) as f64 * f0) as i32;
            let v = 1.0 + f0 * (self.scale_max - 1.0);
            bar.draw(&Rectangle::new(
                [(20, y), (50, yb)],
                viridis(v, 1.0, self.scale_max).filled(),
            ))?;
        }
        bar.draw(&Text::new(
            format!("{:.2}", self.scale_max),
            (55, top - 5),
            chart::font(14),
        ))?;
        bar.draw(&Text::new("1.00", (55, bottom - 10), chart::font(14)))?;
        bar.draw(&Text::new("delay", (10, top - 45), chart::font(14)))?;
        bar.draw(&Text::new("factor", (10, top - 28), chart::font(14)))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tdroute_common::{CategoryTable, Snapshot};

    #[test]
    fn delay_factors_and_render_on_the_builtin_city() {
        let net = tdroute_common::load::builtin::load("small", &CategoryTable::default()).unwrap();
        let mut snap = Snapshot::free_flow(&net, 4, 60.0);
        // Arc 0 three times slower in slot 2.
        snap.tt[2] *= 3.0;
        snap.seal();
        let view = snap.view();
        assert!((delay_factor(&net, &view, 0, 2) - 3.0).abs() < 1e-5);
        assert!((delay_factor(&net, &view, 0, 1) - 1.0).abs() < 1e-6);
        let route = MapRoute {
            label: "test route".into(),
            arcs: vec![0],
            colour: RGBColor(200, 0, 0),
        };
        let map = NetworkMap::new(&net, &view, 2, vec![route], "small");
        assert_eq!(map.routes[0].1, vec![net.tail(0), net.head(0)]);
        let worst = map.roads.iter().map(|r| r.2).fold(0.0, f64::max);
        assert!(
            (worst - 3.0).abs() < 1e-5,
            "a road takes its worse direction"
        );
        let dir = std::env::temp_dir().join(format!("tdroute-plot-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let [png, _] = crate::plot::render(&map, &dir.join("map")).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 2000);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
