//! The one font figures are drawn with: DejaVu Sans from Debian's fonts-dejavu-core (or the
//! `.ttf` named by `IMPACT_FONT`, then the only one looked for), registered once with plotters
//! as `sans-serif`.

use super::PlotError;
use plotters::style::FontStyle;
use std::path::PathBuf;
use std::sync::OnceLock;

/// Family name the drawing code asks for.
pub const FAMILY: &str = "sans-serif";

/// Where Debian (fonts-dejavu-core) and a few other systems put DejaVu Sans.
const CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
];

/// Registers the font on first call; later calls return the first outcome.
pub fn ensure_registered() -> Result<(), PlotError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    let outcome = DONE.get_or_init(|| register().map_err(|e| e.to_string()));
    match outcome {
        Ok(()) => Ok(()),
        // PlotError is not Clone: look again to build this caller's error.
        Err(_) => register(),
    }
}

fn register() -> Result<(), PlotError> {
    // An explicit IMPACT_FONT is the only place looked at: a typo there must not be hidden by
    // a system font.
    let tried: Vec<PathBuf> = match std::env::var_os("IMPACT_FONT") {
        Some(p) => vec![PathBuf::from(p)],
        None => CANDIDATES.iter().map(PathBuf::from).collect(),
    };
    let Some(path) = tried.iter().find(|p| p.is_file()) else {
        let tried = tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        return Err(PlotError::FontMissing { tried });
    };
    let bytes = std::fs::read(path).map_err(|e| PlotError::FontInvalid { path: path.clone(), why: e.to_string() })?;
    // plotters keeps fonts for the life of the program; one font per process is leaked once.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FAMILY, FontStyle::Normal, bytes)
        .map_err(|_| PlotError::FontInvalid { path: path.clone(), why: "not a TrueType/OpenType font".into() })
}
