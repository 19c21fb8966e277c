//! The latency histogram image (`latency.png`): one curve per client-measured stage, share of
//! samples per logarithmic latency bin.
//!
//! Drawn with the pictures' chart scaffold ([`crate::plot::chart`]). Text goes through
//! plotters' `ab_glyph` backend with a TrueType file found at run time (`--font`,
//! `$TDROUTE_FONT`, or a common system path), so nothing depends on fontconfig and it works
//! headless. Without any font the curves are drawn with no text and the caller is told.

use std::path::{Path, PathBuf};

use hdrhistogram::Histogram;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::chart::{self, LabelAreas, Style};
use crate::plot::{DrawResult, Figure};

/// Bins per factor of 10.
const BINS_PER_DECADE: f64 = 12.0;

/// Loads and registers a font as "sans-serif" (shared with the other pictures:
/// [`crate::plot::font`]); returns the file used, `None` when there is none.
pub fn register_font(explicit: Option<&Path>) -> Option<PathBuf> {
    crate::plot::font::ensure_with(explicit).ok()
}

/// Share (%) of `h`'s samples per log bin of width 1/BINS_PER_DECADE decades starting at
/// `lo_log` (log10 of us): `(bin centre us, percent)` for each of `n` bins.
pub fn log_bins(h: &Histogram<u64>, lo_log: f64, n: usize) -> Vec<(f64, f64)> {
    let mut counts = vec![0u64; n];
    for v in h.iter_recorded() {
        let us = (v.value_iterated_to() as f64 / 1e3).max(1e-3);
        let b = ((us.log10() - lo_log) * BINS_PER_DECADE).floor();
        let b = (b.max(0.0) as usize).min(n - 1);
        counts[b] += v.count_at_value();
    }
    let total = h.len().max(1) as f64;
    counts
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let centre = 10f64.powf(lo_log + (i as f64 + 0.5) / BINS_PER_DECADE);
            (centre, 100.0 * *c as f64 / total)
        })
        .collect()
}

/// The latency histogram as a [`Figure`]: one curve of log-bin shares per stage.
struct LatencyHistogram<'a> {
    title: &'a str,
    curves: Vec<(&'a str, Vec<(f64, f64)>)>,
    /// log10 of the x range's ends (us).
    lo_log: f64,
    hi_log: f64,
    y_max: f64,
    with_text: bool,
}

/// Curve colours, one per stage in order (matplotlib's default cycle).
const PALETTE: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

impl Figure for LatencyHistogram<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 720)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let style = Style::MEASURE;
        let with_text = self.with_text;
        let (title, areas) = if with_text {
            (Some(self.title), LabelAreas { x: 50, y: 70 })
        } else {
            (None, LabelAreas::default())
        };
        let mut chart = chart::cartesian(
            root,
            &style,
            title,
            areas,
            (10f64.powf(self.lo_log)..10f64.powf(self.hi_log)).log_scale(),
            0.0..self.y_max,
        )?;
        if with_text {
            chart::axes(
                &mut chart,
                &style,
                "latency (us, log scale)",
                "share of samples per bin (%)",
            )
            .x_label_formatter(&|v| format!("{v:.0}"))
            .draw()?;
        } else {
            chart.configure_mesh().x_labels(0).y_labels(0).draw()?;
        }
        for (i, (name, pts)) in self.curves.iter().enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            let s = chart.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?;
            if with_text {
                s.label(*name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
                });
            }
        }
        if with_text {
            chart::legend(&mut chart, &style, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}

/// Draws the curves of `series` (label, histogram in ns) into a PNG at `path`; `with_text`
/// false leaves out every text (no font registered).
pub fn draw(
    path: &Path,
    title: &str,
    series: &[(&str, &Histogram<u64>)],
    with_text: bool,
) -> Result<(), String> {
    chart::render_png(&figure(title, series, with_text)?, path)
}

/// [`draw`] into `PREFIX.png` and `PREFIX.svg` (the stress comparison in docs/); returns both.
pub fn draw_png_svg(
    prefix: &Path,
    title: &str,
    series: &[(&str, &Histogram<u64>)],
    with_text: bool,
) -> Result<[PathBuf; 2], String> {
    chart::render(&figure(title, series, with_text)?, prefix)
}

fn figure<'a>(
    title: &'a str,
    series: &[(&'a str, &Histogram<u64>)],
    with_text: bool,
) -> Result<LatencyHistogram<'a>, String> {
    let live: Vec<_> = series.iter().filter(|(_, h)| !h.is_empty()).collect();
    if live.is_empty() {
        return Err("no samples to plot".into());
    }
    let lo = live
        .iter()
        .map(|(_, h)| h.min() as f64 / 1e3)
        .fold(f64::MAX, f64::min)
        .max(0.1);
    let hi = live
        .iter()
        .map(|(_, h)| h.max() as f64 / 1e3)
        .fold(0.0, f64::max)
        .max(lo * 10.0);
    let (lo_log, hi_log) = (lo.log10().floor(), hi.log10().ceil());
    let n = ((hi_log - lo_log) * BINS_PER_DECADE).round().max(1.0) as usize;
    let curves: Vec<(&str, Vec<(f64, f64)>)> = live
        .iter()
        .map(|(name, h)| (*name, log_bins(h, lo_log, n)))
        .collect();
    let y_max = curves
        .iter()
        .flat_map(|(_, c)| c.iter().map(|p| p.1))
        .fold(1.0, f64::max)
        * 1.1;
    Ok(LatencyHistogram {
        title,
        curves,
        lo_log,
        hi_log,
        y_max,
        with_text,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_every_sample_once() {
        let mut h = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3).unwrap();
        for v in [1_000u64, 1_100, 10_000, 100_000, 100_000] {
            h.record(v).unwrap();
        }
        let bins = log_bins(&h, 0.0, 3 * BINS_PER_DECADE as usize);
        let total: f64 = bins.iter().map(|b| b.1).sum();
        assert!((total - 100.0).abs() < 1e-9, "{total}");
        // 1 us and 1.1 us share the first bin; 100 us (twice) is 40 %.
        assert!((bins[0].1 - 40.0).abs() < 1e-9, "{:?}", &bins[..2]);
        let last = bins.iter().rev().find(|b| b.1 > 0.0).unwrap();
        assert!((last.1 - 40.0).abs() < 1e-9 && (90.0..120.0).contains(&last.0));
    }

    #[test]
    fn draws_a_png_with_and_without_text() {
        let dir = std::env::temp_dir().join(format!("tdroute-plot-latency-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut h = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3).unwrap();
        for v in 1..2000u64 {
            h.record(v * 37).unwrap();
        }
        let font = register_font(None);
        for text in [false, font.is_some()] {
            let p = dir.join(format!("t{text}.png"));
            draw(&p, "test", &[("a", &h)], text).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
        }
        let empty = Histogram::<u64>::new_with_bounds(1, 1000, 3).unwrap();
        assert!(draw(&dir.join("x.png"), "t", &[("e", &empty)], false).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
