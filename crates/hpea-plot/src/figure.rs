//! Figure files and documents: the output format from the extension, the size bounds, and
//! writing SVG or PNG so that nothing is written when drawing fails.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::{
    BitMapBackend, DrawingArea, DrawingAreaErrorKind, DrawingBackend, IntoDrawingArea, SVGBackend,
};

use crate::*;

/// File extensions accepted by every plotting function of this crate.
pub const ALLOWED_EXTENSIONS: &[&str] = &["svg", "png"];

/// Figure width used by [`plot_lines`] and [`plot_impact`], in pixels.
pub const FIGURE_WIDTH: u32 = 1000;

/// Height of the title strip at the top of a figure, in pixels.
pub const TITLE_HEIGHT: u32 = 50;

/// Height of each panel used by [`plot_lines`], in pixels (two panels plus
/// the title strip give a 1000x800 figure).
pub const PANEL_HEIGHT: u32 = 375;

pub(crate) const MIN_WIDTH: u32 = 300;

pub(crate) const MIN_PANEL_HEIGHT: u32 = 150;

pub(crate) const MAX_SIDE: u32 = 8_192;

/// Output format chosen from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Svg,
    Png,
}

pub(crate) fn format_of(path: &Path) -> Result<Format, PlotError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => Err(PlotError::UnsupportedExtension {
            path: path.to_path_buf(),
        }),
    }
}

pub(crate) fn draw_err<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// An SVG document of `size` drawn by `draw_svg`.
pub(crate) fn svg_string(
    size: (u32, u32),
    draw_svg: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_svg(&root)?;
    }
    Ok(svg)
}

/// Writes a figure to `path`: SVG drawn by `draw_svg` into a string, PNG
/// rendered by `render_rgb` into a buffer first, so that nothing is written
/// if drawing fails.
pub(crate) fn write_figure(
    path: &Path,
    format: Format,
    size: (u32, u32),
    draw_svg: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError>,
    render_rgb: impl FnOnce() -> Result<Vec<u8>, PlotError>,
) -> Result<(), PlotError> {
    let write_err = |source: Box<dyn std::error::Error + Send + Sync>| PlotError::Write {
        path: path.to_path_buf(),
        source,
    };
    match format {
        Format::Svg => {
            let svg = svg_string(size, draw_svg)?;
            std::fs::write(path, svg).map_err(|e| write_err(e.into()))
        }
        Format::Png => {
            let rgb = render_rgb()?;
            let mut backend = BitMapBackend::new(path, size);
            backend
                .blit_bitmap((0, 0), size, &rgb)
                .map_err(|e| write_err(e.to_string().into()))?;
            backend
                .present()
                .map_err(|e| write_err(e.to_string().into()))
        }
    }
}
