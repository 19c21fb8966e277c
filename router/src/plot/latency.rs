//! Query latency against network size: one point per network and mode (p50 over the evaluated
//! pairs, from the summary CSV of `eval` with a `network` tag), log-log.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{self, mode_colour, LabelAreas, Style};
use super::table::Table;
use super::{DrawResult, Figure};

/// The query-latency picture (`plot latency`): p50 per mode against the number of nodes.
#[derive(Debug, Clone)]
pub struct Latency {
    /// Caption.
    pub title: String,
    /// (network name, nodes, [static, paper, fifo] p50 latency in us).
    pub rows: Vec<(String, f64, [f64; 3])>,
}

impl Latency {
    /// Reads columns `nodes`, `static_us_p50`, `paper_us_p50`, `fifo_us_p50` and the label
    /// `run` (a tag) or else `network`.
    pub fn from_summary(path: &Path, title: &str) -> Result<Self, String> {
        let t = Table::read(path)?;
        let names = t.text("run").or_else(|_| t.text("network"))?;
        let nodes = t.numbers("nodes")?;
        let s = t.numbers("static_us_p50")?;
        let p = t.numbers("paper_us_p50")?;
        let f = t.numbers("fifo_us_p50")?;
        let mut rows: Vec<_> = (0..names.len())
            .map(|i| (names[i].clone(), nodes[i], [s[i], p[i], f[i]]))
            .collect();
        if rows.is_empty() {
            return Err(format!("{}: no data rows", path.display()));
        }
        rows.sort_by(|a, b| a.1.total_cmp(&b.1));
        Ok(Latency {
            title: title.to_string(),
            rows,
        })
    }
}

impl Figure for Latency {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let xs = self.rows.iter().map(|r| r.1);
        let ys = self.rows.iter().flat_map(|r| r.2);
        let x0 = xs.clone().fold(f64::INFINITY, f64::min) / 1.5;
        let x1 = xs.fold(f64::NEG_INFINITY, f64::max) * 1.5;
        let y0 = ys.clone().fold(f64::INFINITY, f64::min).max(0.01) / 1.5;
        let y1 = ys.fold(f64::NEG_INFINITY, f64::max) * 1.5;
        let style = Style::REPORT;
        let mut chart = chart::cartesian(
            root,
            &style,
            Some(&self.title),
            LabelAreas { x: 45, y: 70 },
            (x0..x1).log_scale(),
            (y0..y1).log_scale(),
        )?;
        let si = |v: &f64| {
            if *v >= 1000.0 {
                format!("{}k", (*v / 1000.0).round())
            } else {
                format!("{}", v.round())
            }
        };
        chart::axes(&mut chart, &style, "nodes", "query latency p50 (us)")
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&si)
            .y_label_formatter(&si)
            .draw()?;
        let styles = [
            ("static (Dijkstra, departure slot)", mode_colour::STATIC),
            ("paper (Algorithm 1)", mode_colour::PAPER),
            ("fifo (exact TD-A*)", mode_colour::FIFO),
        ];
        for (m, (label, colour)) in styles.into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = self.rows.iter().map(|r| (r.1, r.2[m])).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart.draw_series(pts.iter().map(|&q| Circle::new(q, 4, colour.filled())))?;
        }
        chart.draw_series(
            self.rows
                .iter()
                .map(|r| Text::new(r.0.clone(), (r.1, r.2[2] / 1.35), chart::font(14))),
        )?;
        chart::legend(&mut chart, &style, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    }
}
