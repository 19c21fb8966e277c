//! Text in the pictures without a font service: plotters' `ab_glyph` backend renders from a TTF
//! file registered once per process. System fonts are looked up at fixed paths (DejaVu Sans is
//! in Debian's `fonts-dejavu-core`, installed on this project's machines); `TDROUTE_FONT` names
//! another file. Without any font the plot commands fail with a message saying so.

use std::path::PathBuf;
use std::sync::OnceLock;

use plotters::style::FontStyle;

/// Font files tried in order after `$TDROUTE_FONT`.
pub const CANDIDATES: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

static REGISTERED: OnceLock<Result<PathBuf, String>> = OnceLock::new();

/// The font family of all text: [`ensure`] registers a TrueType file under it.
pub const FAMILY: &str = "sans-serif";

/// Registers a TTF font as plotters' [`FAMILY`] (once); returns the file used.
pub fn ensure() -> Result<PathBuf, String> {
    ensure_with(None)
}

/// As [`ensure`], trying `explicit` first. The first call of a process decides the font; later
/// calls return its result whatever they pass.
pub fn ensure_with(explicit: Option<&std::path::Path>) -> Result<PathBuf, String> {
    REGISTERED
        .get_or_init(|| {
            let mut tried = Vec::new();
            let env = std::env::var_os("TDROUTE_FONT").map(PathBuf::from);
            let first = explicit.map(PathBuf::from).into_iter().chain(env);
            for path in first.chain(CANDIDATES.iter().map(PathBuf::from)) {
                let Ok(bytes) = std::fs::read(&path) else {
                    tried.push(path.display().to_string());
                    continue;
                };
                // plotters keeps a &'static reference: the font lives for the whole process.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                for style in [FontStyle::Normal, FontStyle::Bold] {
                    if plotters::style::register_font(FAMILY, style, bytes).is_err() {
                        return Err(format!("{}: not a usable TrueType font", path.display()));
                    }
                }
                return Ok(path);
            }
            Err(format!(
                "no TrueType font found (tried {}); install fonts-dejavu-core or set TDROUTE_FONT",
                tried.join(", ")
            ))
        })
        .clone()
}
