//! The pictures of the paper reproduction (docs/RESULTS.md), each written as PNG and SVG.
//!
//! One file per kind of picture; each builds a [`Figure`] from files other commands wrote (the
//! per-pair CSV and the summary CSV of `eval`, a network and a snapshot), and [`render`] draws it
//! on both backends.

pub mod font;
pub mod lambda_grid;
pub mod latency;
pub mod network_map;
pub mod savings;
pub mod table;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

/// What a figure's drawing code returns.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A picture that can be drawn on any plotters backend.
pub trait Figure {
    /// Size in pixels (PNG) or user units (SVG).
    fn size(&self) -> (u32, u32) {
        (960, 680)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Draws `fig` into `PREFIX.png` and `PREFIX.svg`; returns both paths.
pub fn render(fig: &impl Figure, prefix: &Path) -> Result<[PathBuf; 2], String> {
    font::ensure()?;
    let png = with_suffix(prefix, ".png");
    let svg = with_suffix(prefix, ".svg");
    let size = fig.size();
    let fail = |p: &Path, e: &dyn std::fmt::Display| format!("{}: {e}", p.display());
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&png, &e))?;
        fig.draw(&root).map_err(|e| fail(&png, &e))?;
        root.present().map_err(|e| fail(&png, &e))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&svg, &e))?;
        fig.draw(&root).map_err(|e| fail(&svg, &e))?;
        root.present().map_err(|e| fail(&svg, &e))?;
    }
    Ok([png, svg])
}

/// Viridis colour of `x` in `[lo, hi]` (clamped).
pub fn viridis(x: f64, lo: f64, hi: f64) -> RGBColor {
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
    ViridisRGB.get_color_normalized(x.clamp(lo, hi), lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure with text, shapes and a line: proves the font renders (text pixels are dark).
    struct Probe;
    impl Figure for Probe {
        fn size(&self) -> (u32, u32) {
            (200, 80)
        }
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
        where
            DB::ErrorType: 'static,
        {
            root.draw(&Text::new("lambda 387 s", (10, 30), ("sans-serif", 24)))?;
            Ok(())
        }
    }

    #[test]
    fn renders_text_to_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("tdroute-plot-render-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let [png, svg] = render(&Probe, &dir.join("probe")).unwrap();
        let img = std::fs::read(&png).unwrap();
        assert_eq!(&img[1..4], b"PNG");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.contains("<svg") && text.contains("lambda 387 s"),
            "{text}"
        );
        // Text pixels: the PNG must not be a blank white image (decode via a raw bitmap render).
        let mut buf = vec![255u8; 200 * 80 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (200, 80)).into_drawing_area();
            Probe.draw(&root).unwrap();
            root.present().unwrap();
        }
        let dark = buf.chunks(3).filter(|p| p[0] < 128).count();
        assert!(
            dark > 50,
            "only {dark} dark pixels: the font did not render"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn viridis_runs_dark_to_light() {
        let (a, b) = (viridis(0.0, 0.0, 1.0), viridis(1.0, 0.0, 1.0));
        let lum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        assert!(lum(a) < lum(b));
        assert_eq!(viridis(-5.0, 0.0, 1.0), a);
    }
}
