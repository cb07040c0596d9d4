//! The TrueType font the plots use, read once from the system (Debian: fonts-dejavu-core).

use std::sync::OnceLock;

use vkao::error::{Error, Result};

/// Where the font is looked for, first match wins.
const CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// The family name the plots ask plotters for.
pub const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();

/// Registers the font with plotters (once); `$VKAO_FONT` names another TrueType file.
pub fn ensure_font() -> Result<()> {
    let outcome = REGISTERED.get_or_init(|| {
        let custom = std::env::var("VKAO_FONT").ok();
        let path = custom
            .iter()
            .map(String::as_str)
            .chain(CANDIDATES.iter().copied())
            .find(|p| std::path::Path::new(p).is_file())
            .ok_or(
                "no TrueType font found for the plots (install fonts-dejavu-core or set VKAO_FONT)",
            )?;
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read font {path}: {e}"))?;
        // plotters keeps fonts for the life of the program.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, bytes)
            .map_err(|_| format!("{path} is not a usable TrueType font"))
    });
    outcome
        .clone()
        .map_err(|message| Error::invalid("font", message))
}
