//! The one chart scaffold every picture uses: the font family and text sizes, the caption,
//! margin and label areas of a cartesian chart, its axes and legend, the colour scale, the
//! colours of the routing modes, and the output (PNG and SVG, or PNG alone).
//!
//! A picture is a [`Figure`]: it says its size and draws itself on any plotters backend with
//! the helpers here, so every picture of the project looks alike and the plotters set-up is
//! written once. The font is registered by [`super::font`].

use std::path::{Path, PathBuf};

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use super::font::FAMILY;

/// What a figure's drawing code returns.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A plotters result of drawing on backend `DB`.
pub type Drawn<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The chart [`cartesian`] builds over the ranges `X` and `Y`.
pub type Cartesian<'a, DB, X, Y> = ChartContext<
    'a,
    DB,
    Cartesian2d<<X as AsRangedCoord>::CoordDescType, <Y as AsRangedCoord>::CoordDescType>,
>;

/// A picture that can be drawn on any plotters backend, so one drawing routine gives both the
/// PNG and the SVG ([`render`]).
pub trait Figure {
    /// Size in pixels (PNG) or user units (SVG).
    fn size(&self) -> (u32, u32) {
        (960, 680)
    }
    /// Draws the picture on `root`, which [`render`] has filled white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// A text style of `px` pixels in [`FAMILY`], for captions, labels and text elements.
pub fn font(px: u32) -> (&'static str, u32) {
    (FAMILY, px)
}

/// Text sizes, margin and legend background shared by a family of pictures, so that their
/// charts match without each repeating the numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Caption (title) text size (px).
    pub caption_px: u32,
    /// Tick labels, axis descriptions and legend entries (px).
    pub label_px: u32,
    /// Margin around the chart (px).
    pub margin_px: u32,
    /// Opacity of the legend's white background (the curves behind it stay visible).
    pub legend_alpha: f64,
}

impl Style {
    /// The pictures of the paper reproduction (`tdroute-router plot`, docs/RESULTS.md).
    pub const REPORT: Style = Style {
        caption_px: 22,
        label_px: 15,
        margin_px: 15,
        legend_alpha: 0.85,
    };
    /// The pipeline-latency histogram of `tdroute-router measure` (a wider picture, larger text).
    pub const MEASURE: Style = Style {
        caption_px: 24,
        label_px: 16,
        margin_px: 20,
        legend_alpha: 0.8,
    };
}

/// Room below (`x`) and left of (`y`) the plot for tick labels and axis descriptions (px).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LabelAreas {
    /// Height of the area under the plot.
    pub x: u32,
    /// Width of the area left of the plot.
    pub y: u32,
}

/// A cartesian chart on `root` with `style`'s margin, the caption `title` (none when `None`,
/// e.g. when no font is available) and `areas` for the axes' labels.
pub fn cartesian<'a, DB, X, Y>(
    root: &'a DrawingArea<DB, Shift>,
    style: &Style,
    title: Option<&str>,
    areas: LabelAreas,
    x: X,
    y: Y,
) -> Drawn<Cartesian<'a, DB, X, Y>, DB>
where
    DB: DrawingBackend,
    X: AsRangedCoord,
    Y: AsRangedCoord,
{
    let mut b = ChartBuilder::on(root);
    if let Some(title) = title {
        b.caption(title, font(style.caption_px));
    }
    b.margin(style.margin_px)
        .x_label_area_size(areas.x)
        .y_label_area_size(areas.y)
        .build_cartesian_2d(x, y)
}

/// The mesh of `chart` with both axis descriptions and `style`'s label text; the caller adds
/// what is particular to its chart (tick counts, formatters) and calls `draw`.
pub fn axes<'a, 'b, X, Y, DB>(
    chart: &'b mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    style: &Style,
    x_desc: &str,
    y_desc: &str,
) -> MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged + ValueFormatter<X::ValueType>,
    Y: Ranged + ValueFormatter<Y::ValueType>,
    DB: DrawingBackend,
{
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(style.label_px));
    mesh
}

/// Draws the legend of `chart`'s labelled series at `position`: a bordered box on a
/// see-through white background.
pub fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    style: &Style,
    position: SeriesLabelPosition,
) -> Drawn<(), DB>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(style.legend_alpha))
        .border_style(BLACK)
        .label_font(font(style.label_px))
        .position(position)
        .draw()
}

/// Colours of the three routing modes, the same in every picture that compares them.
pub mod mode_colour {
    use plotters::style::RGBColor;
    /// `fifo`, the exact time-dependent route.
    pub const FIFO: RGBColor = RGBColor(40, 90, 180);
    /// `paper`, the paper's Algorithm 1.
    pub const PAPER: RGBColor = RGBColor(230, 120, 20);
    /// `static`, Dijkstra on the departure slot.
    pub const STATIC: RGBColor = RGBColor(120, 120, 120);
}

/// Viridis colour of `x` in `[lo, hi]` (clamped): the colour scale of heat maps and delay maps,
/// dark for low values and light for high ones.
pub fn viridis(x: f64, lo: f64, hi: f64) -> RGBColor {
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
    ViridisRGB.get_color_normalized(x.clamp(lo, hi), lo, hi)
}

fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Fills `root` white, draws `fig` and finishes the drawing; errors name `path`.
fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &impl Figure,
    path: &Path,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    fig.draw(&root).map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))
}

/// `fig` as the bytes of a PNG file, drawn in memory (`path` only names it in messages).
/// Encoding in memory and writing through `tdroute_common::output` is what makes a full disk
/// an error: plotters' own PNG writer drops the last buffered write's error.
pub fn png_bytes(fig: &impl Figure, path: &Path) -> Result<Vec<u8>, String> {
    use image::ImageEncoder as _;
    let (w, h) = fig.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    draw_on(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        fig,
        path,
    )?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| format!("{}: cannot encode the PNG: {e}", path.display()))?;
    Ok(png)
}

/// `fig` as the text of an SVG file, drawn in memory (`path` only names it in messages).
pub fn svg_text(fig: &impl Figure, path: &Path) -> Result<String, String> {
    let mut svg = String::new();
    draw_on(
        SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area(),
        fig,
        path,
    )?;
    Ok(svg)
}

/// Draws `fig` into `PREFIX.png` and `PREFIX.svg`; returns both paths. Both are drawn before
/// either is written, and written together through `tdroute_common::output::write_all` (each
/// atomically, both targets checked first): a failure leaves neither file half written. Fails
/// with a message saying how to get one if no font can be registered (the pictures carry text).
pub fn render(fig: &impl Figure, prefix: &Path) -> Result<[PathBuf; 2], String> {
    super::font::ensure()?;
    let png = with_suffix(prefix, ".png");
    let svg = with_suffix(prefix, ".svg");
    let png_data = png_bytes(fig, &png)?;
    let svg_data = svg_text(fig, &svg)?;
    tdroute_common::output::write_all(&[(&png, &png_data), (&svg, svg_data.as_bytes())])
        .map_err(|e| e.to_string())?;
    Ok([png, svg])
}

/// Draws `fig` into the PNG file `path` alone (atomically). Registers no font: for a figure
/// that leaves its text out when there is none (the measure histogram).
pub fn render_png(fig: &impl Figure, path: &Path) -> Result<(), String> {
    let png = png_bytes(fig, path)?;
    tdroute_common::output::write_atomic(path, &png).map_err(|e| e.to_string())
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
            root.draw(&Text::new("lambda 387 s", (10, 30), font(24)))?;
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
        // PNG alone: the same bytes as render's PNG.
        let alone = dir.join("alone.png");
        render_png(&Probe, &alone).unwrap();
        assert_eq!(std::fs::read(&alone).unwrap(), img);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_path_is_an_error_naming_it() {
        let bad = Path::new("/nonexistent-dir-of-tdroute/x.png");
        let e = render_png(&Probe, bad).unwrap_err();
        assert!(e.contains("/nonexistent-dir-of-tdroute/x.png"), "{e}");
    }

    #[test]
    fn viridis_runs_dark_to_light() {
        let (a, b) = (viridis(0.0, 0.0, 1.0), viridis(1.0, 0.0, 1.0));
        let lum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        assert!(lum(a) < lum(b));
        assert_eq!(viridis(-5.0, 0.0, 1.0), a);
    }
}
