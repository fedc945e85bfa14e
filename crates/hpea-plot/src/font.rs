//! The embedded font (see the crate docs for why) and the text styles every figure uses.

use std::sync::OnceLock;

use plotters::prelude::{IntoFont, TextStyle};
use plotters::style::FontStyle;

use crate::*;

/// The embedded DejaVu Sans font (see the crate docs).
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Font family name under which the embedded font is registered and which
/// every text drawn by this crate uses.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters (once per process).
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES)
                .map_err(|_| "DejaVuSans.ttf is not a valid font file".to_string())
        })
        .clone()
        .map_err(PlotError::Font)
}

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().into()
}
