//! Distribution of the per-pair saving `static_realized - tau` (s) of the fifo route and of the
//! paper-mode route over the static route, all driven under fifo evaluation, as a histogram.

use plotters::coord::Shift;
use plotters::prelude::*;
use tdroute_common::pair_csv::PairRecord;
use tdroute_common::stats::mean;

use super::chart::{self, mode_colour, LabelAreas, Style};
use super::{DrawResult, Figure};

/// Only pairs where a route differs from the static one are binned: on sparse networks most
/// pairs have one sensible route and a saving of exactly 0, which would flatten the picture; the
/// caption says how many were left out.
#[derive(Debug, Clone)]
pub struct Savings {
    /// Caption.
    pub title: String,
    /// Nonzero savings of the fifo route (s).
    pub fifo: Vec<f64>,
    /// Nonzero savings of the paper-mode route (s).
    pub paper: Vec<f64>,
    /// Histogram bins.
    pub bins: usize,
    /// All pairs, zero savings included (for the legend).
    pub pairs: usize,
    /// Mean fifo saving over all pairs (s): the paper's lambda.
    pub lambda_fifo: f64,
    /// Mean paper-mode saving over all pairs (s).
    pub lambda_paper: f64,
}

impl Savings {
    /// The picture of the pairs of an `eval --csv` file, with `bins` bins.
    pub fn from_records(records: &[PairRecord], title: &str, bins: usize) -> Self {
        let fifo: Vec<f64> = records.iter().map(|r| r.fifo_saving()).collect();
        let paper: Vec<f64> = records.iter().map(|r| r.paper_saving()).collect();
        let moved = |xs: &[f64]| xs.iter().copied().filter(|x| x.abs() > 1e-9).collect();
        Savings {
            title: title.to_string(),
            lambda_fifo: mean(&fifo),
            lambda_paper: mean(&paper),
            fifo: moved(&fifo),
            paper: moved(&paper),
            bins: bins.max(1),
            pairs: records.len(),
        }
    }

    /// Bin counts of `xs` over `[lo, hi)` (the last bin includes `hi`).
    pub fn histogram(xs: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<usize> {
        let mut counts = vec![0; bins];
        let w = (hi - lo) / bins as f64;
        for &x in xs {
            let i = if w > 0.0 {
                ((x - lo) / w).floor() as isize
            } else {
                0
            };
            counts[i.clamp(0, bins as isize - 1) as usize] += 1;
        }
        counts
    }
}

impl Figure for Savings {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let all = self.fifo.iter().chain(&self.paper);
        let lo = all.clone().copied().fold(f64::INFINITY, f64::min).min(0.0);
        let mut hi = all.copied().fold(f64::NEG_INFINITY, f64::max);
        if hi.is_nan() || hi <= lo {
            hi = lo + 1.0;
        }
        let w = (hi - lo) / self.bins as f64;
        let hf = Self::histogram(&self.fifo, lo, hi, self.bins);
        let hp = Self::histogram(&self.paper, lo, hi, self.bins);
        let top = hf.iter().chain(&hp).copied().max().unwrap_or(1).max(1) as f64;
        let style = Style::REPORT;
        let areas = LabelAreas { x: 45, y: 60 };
        let mut chart = chart::cartesian(
            root,
            &style,
            Some(&self.title),
            areas,
            lo..hi,
            0.0..top * 1.08,
        )?;
        chart::axes(
            &mut chart,
            &style,
            "saving over the static route, both driven under fifo (s); pairs with 0 not drawn",
            "pairs",
        )
        .draw()?;
        let bars = |h: &[usize], shrink: f64| {
            h.iter()
                .enumerate()
                .map(move |(i, &c)| {
                    let x0 = lo + i as f64 * w;
                    (
                        [(x0 + shrink * w, 0.0), (x0 + (1.0 - shrink) * w, c as f64)],
                        c,
                    )
                })
                .collect::<Vec<_>>()
        };
        let (blue, orange) = (mode_colour::FIFO, mode_colour::PAPER);
        chart
            .draw_series(
                bars(&hf, 0.05)
                    .into_iter()
                    .map(|(r, _)| Rectangle::new(r, blue.mix(0.75).filled())),
            )?
            .label(format!(
                "fifo route (exact): {} pairs with a saving; lambda over all {} = {:.2} s",
                self.fifo.len(),
                self.pairs,
                self.lambda_fifo
            ))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], blue.filled()));
        chart
            .draw_series(
                bars(&hp, 0.25)
                    .into_iter()
                    .map(|(r, _)| Rectangle::new(r, orange.stroke_width(2))),
            )?
            .label(format!(
                "paper route (Algorithm 1): {} pairs differ; lambda = {:.2} s",
                self.paper.len(),
                self.lambda_paper
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 14, y + 5)], orange.stroke_width(2))
            });
        chart::legend(&mut chart, &style, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_counts_every_value_once() {
        let xs = [0.0, 0.5, 1.0, 2.0, 10.0];
        let h = Savings::histogram(&xs, 0.0, 10.0, 5);
        assert_eq!(h, vec![3, 1, 0, 0, 1]);
        assert_eq!(h.iter().sum::<usize>(), xs.len());
        assert_eq!(
            Savings::histogram(&[3.0, 3.0], 3.0, 3.0, 4),
            vec![2, 0, 0, 0]
        );
    }
}
