//! lambda over the alpha/beta grid: the counterpart of the paper's Figure 15 ("mean time
//! difference between the proposed algorithm and Dijkstra's algorithm with varying values of
//! alpha and beta"), drawn as a heat map with the value written in each cell.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{self, LabelAreas, Style};
use super::table::Table;
use super::{viridis, DrawResult, Figure};

/// One value per (alpha, beta) cell.
#[derive(Debug, Clone)]
pub struct LambdaGrid {
    /// Caption.
    pub title: String,
    /// Name of the summary column shown (for the note under the map).
    pub metric: String,
    /// `(alpha, beta, value)` per cell.
    pub cells: Vec<(f64, f64, f64)>,
}

impl LambdaGrid {
    /// Reads the columns `alpha`, `beta` and `metric` of a summary CSV.
    pub fn from_summary(path: &Path, metric: &str, title: &str) -> Result<Self, String> {
        let t = Table::read(path)?;
        let (a, b, v) = (t.numbers("alpha")?, t.numbers("beta")?, t.numbers(metric)?);
        if a.is_empty() {
            return Err(format!("{}: no data rows", path.display()));
        }
        Ok(LambdaGrid {
            title: title.to_string(),
            metric: metric.to_string(),
            cells: a
                .into_iter()
                .zip(b)
                .zip(v)
                .map(|((a, b), v)| (a, b, v))
                .collect(),
        })
    }

    fn axis(values: impl Iterator<Item = f64>) -> Vec<f64> {
        let mut v: Vec<f64> = values.collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }
}

impl Figure for LambdaGrid {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let xs = Self::axis(self.cells.iter().map(|c| c.0));
        let ys = Self::axis(self.cells.iter().map(|c| c.1));
        let lo = self.cells.iter().map(|c| c.2).fold(f64::INFINITY, f64::min);
        let hi = self
            .cells
            .iter()
            .map(|c| c.2)
            .fold(f64::NEG_INFINITY, f64::max);
        let (nx, ny) = (xs.len() as f64, ys.len() as f64);
        let style = Style::REPORT;
        let mut chart = chart::cartesian(
            root,
            &style,
            Some(&self.title),
            LabelAreas { x: 75, y: 60 },
            -0.5..nx - 0.5,
            -0.5..ny - 0.5,
        )?;
        let (xs2, ys2) = (xs.clone(), ys.clone());
        chart::axes(
            &mut chart,
            &style,
            "alpha (occupancy where free flow ends)",
            "beta (occupancy of a jam)",
        )
        .disable_mesh()
        .x_labels(xs.len())
        .y_labels(ys.len())
        .x_label_formatter(&move |x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < xs2.len() {
                format!("{}", xs2[i as usize])
            } else {
                String::new()
            }
        })
        .y_label_formatter(&move |y| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < ys2.len() {
                format!("{}", ys2[i as usize])
            } else {
                String::new()
            }
        })
        .draw()?;
        let index = |v: &[f64], x: f64| v.iter().position(|&y| y == x).unwrap_or(0) as f64;
        chart.draw_series(self.cells.iter().map(|&(a, b, v)| {
            let (i, j) = (index(&xs, a), index(&ys, b));
            Rectangle::new(
                [(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)],
                viridis(v, lo, hi).filled(),
            )
        }))?;
        chart.draw_series(self.cells.iter().map(|&(a, b, v)| {
            let (i, j) = (index(&xs, a), index(&ys, b));
            let dark = v > lo + 0.6 * (hi - lo);
            let colour = if dark { BLACK } else { WHITE };
            Text::new(
                format!("{v:.1}"),
                (i - 0.12, j + 0.04),
                chart::font(16).into_font().color(&colour),
            )
        }))?;
        root.draw(&Text::new(
            format!("cell value: {} (s); empty cell: no run", self.metric),
            (20, self.size().1 as i32 - 20),
            chart::font(14),
        ))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_summary_columns_and_renders() {
        let dir = std::env::temp_dir().join(format!("tdroute-plot-grid-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("grid.csv");
        let mut text = String::from("alpha,beta,lambda_fifo\n");
        for (i, a) in [0.1, 0.2, 0.3].iter().enumerate() {
            for (j, b) in [0.5, 0.7, 0.9].iter().enumerate() {
                text.push_str(&format!("{a},{b},{}\n", (i * 3 + j) as f64 * 1.5));
            }
        }
        std::fs::write(&csv, text).unwrap();
        let g = LambdaGrid::from_summary(&csv, "lambda_fifo", "lambda test").unwrap();
        assert_eq!(g.cells.len(), 9);
        assert_eq!(g.cells[4], (0.2, 0.7, 6.0));
        let [png, svg] = crate::plot::render(&g, &dir.join("grid")).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 2000);
        assert!(std::fs::read_to_string(&svg).unwrap().contains("12.0"));
        assert!(LambdaGrid::from_summary(&csv, "lambda_x", "t")
            .unwrap_err()
            .contains("no column 'lambda_x'"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
