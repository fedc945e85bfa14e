//! # hpea-plot
//!
//! Plotting for the hpea-safety project: Fig. 7-style impact plots (impact
//! force and arm position against time for electric, pneumatic and hybrid
//! actuators) and a small generic multi-panel line-plot helper that later
//! figures can reuse.
//!
//! * [`plot_impact`] draws the two-panel impact figure from [`ImpactSeries`].
//! * [`plot_lines`] draws any stack of [`Panel`]s made of [`Line`]s; it is
//!   what [`plot_impact`] uses underneath (via [`impact_panels`]).
//! * [`render_lines_rgb`] renders the same figure into an in-memory RGB
//!   buffer (useful for tests and for callers that encode images themselves).
//! * [`plot_heatmaps`] draws design-space sweeps as [`Heatmap`] panels with a
//!   shared colour scale, colour bar and an optional contour (e.g. a force
//!   limit); [`render_heatmaps_rgb`] and [`render_heatmaps_svg`] are its in-memory
//!   counterparts.
//! * [`plot_outlines`] draws a top view of a robot cell ([`Outline`]s and
//!   [`Marker`]s) with equal axis scaling; [`render_outlines_rgb`] and
//!   [`render_outlines_svg`] are its in-memory counterparts.
//! * [`render_svg`] is [`plot_lines`]'s in-memory SVG counterpart.
//!
//! One concept per file: `font` (the embedded font), `error`, `figure` (formats, sizes,
//! writing), `colors`, `axes`, `legend`, `lines` (panels of lines), `impact` (the Fig. 7
//! figure), `heatmap`, `outline`.
//!
//! The output format is chosen from the file extension: `.svg` or `.png`
//! (case-insensitive). Inputs are validated first (empty inputs, mismatched
//! vector lengths, non-finite values), so bad data gives a [`PlotError`] and
//! never a panic, and no file is created.
//!
//! ## Why the font is embedded
//!
//! plotters normally finds fonts through the operating system (font-kit /
//! fontconfig, the `ttf` feature). A fresh machine or CI container has no
//! fontconfig and often no fonts at all, so text would either fail to render
//! or the crate would fail to build. Instead this crate embeds
//! `assets/fonts/DejaVuSans.ttf` (committed in the repository, with its
//! license beside it) with `include_bytes!` and registers it once, through a
//! [`std::sync::OnceLock`], with plotters' pure-Rust `ab_glyph` text backend
//! ([`plotters::style::register_font`]). Rendering is therefore identical on
//! every machine and needs no system packages.
//!
//! The font is registered under the family name [`FONT_FAMILY`]
//! (`"sans-serif"`), and every text this crate draws uses that family. Using
//! the generic CSS name has two benefits: any text plotters draws with its own
//! default family (which is also `"sans-serif"`) still finds the embedded
//! font, and the SVG output says `font-family="sans-serif"`, which every SVG
//! viewer can honour (SVG text is not rasterised by us, the viewer picks a
//! sans-serif face; layout was measured with DejaVu Sans, one of the widest
//! common sans faces, so labels do not overflow with narrower fallbacks).
//!
//! Do not enable plotters' `ttf` feature anywhere in the workspace: cargo
//! unifies features, and with `ttf` on plotters would switch back to
//! system fonts (font-kit), ignoring the registered font.

#![warn(missing_docs)]

mod axes;
mod colors;
mod error;
mod figure;
mod font;
mod heatmap;
mod impact;
mod legend;
mod lines;
mod outline;

use axes::*;
pub use colors::*;
pub use error::*;
pub use figure::*;
pub use font::*;
pub use heatmap::{
    colormap, contour_segments, heatmap_cell_edges, heatmap_figure_size, plot_heatmaps,
    render_heatmaps_rgb, render_heatmaps_svg, Heatmap, Segment, COLORBAR_WIDTH, HEATMAPS_PER_ROW,
    HEATMAP_LEGEND_HEIGHT, HEATMAP_PANEL_HEIGHT, HEATMAP_PANEL_WIDTH, NO_DATA_COLOR,
};
pub use impact::*;
use legend::*;
pub use lines::*;
pub use outline::{
    outline_figure_size, plot_outlines, render_outlines_rgb, render_outlines_svg, Marker, Outline,
};

/// A pixel position on the backend (plotters' `BackendCoord`).
pub(crate) type BackendCoord = (i32, i32);

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::SeriesLabelPosition;
    use std::path::Path;

    #[test]
    fn decimation_keeps_peaks_and_bounds() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
        y[54_321] = 50.0;
        y[77_777] = -40.0;
        let (dx, dy) = decimate_min_max(&x, &y, MAX_POINTS_PER_LINE);
        assert!(dx.len() <= MAX_POINTS_PER_LINE);
        assert_eq!(dx.len(), dy.len());
        assert!(dy.contains(&50.0) && dy.contains(&-40.0));
        assert_eq!(dx[0], 0.0);
        assert_eq!(*dx.last().unwrap(), (n - 1) as f64);
        assert!(dx.windows(2).all(|w| w[0] < w[1]), "order preserved");
    }

    #[test]
    fn decimation_short_unchanged() {
        let x = [1.0, 2.0, 3.0];
        let y = [4.0, 5.0, 6.0];
        assert_eq!(decimate_min_max(&x, &y, 4000), (x.to_vec(), y.to_vec()));
        assert_eq!(decimate_min_max(&[], &[], 4000), (vec![], vec![]));
    }

    #[test]
    fn axis_range_handles_constants_and_huge() {
        let (lo, hi) = axis_range([0.0, 0.0].into_iter(), 0.05, String::new).unwrap();
        assert!(lo < 0.0 && hi > 0.0);
        let (lo, hi) = axis_range([3.0].into_iter(), 0.05, String::new).unwrap();
        assert!(lo < 3.0 && hi > 3.0);
        let (lo, hi) = axis_range([0.0, 10.0].into_iter(), 0.05, String::new).unwrap();
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
        assert!(matches!(
            axis_range([-1e308, 1e308].into_iter(), 0.05, String::new),
            Err(PlotError::RangeTooLarge { .. })
        ));
    }

    #[test]
    fn tick_formatting() {
        assert_eq!(format_tick(1400.0, -90.0, 1590.0), "1400");
        assert_eq!(format_tick(0.25, 0.0, 2.0), "0.25");
        assert_eq!(format_tick(0.1 + 0.2, 0.0, 1.0), "0.3");
        assert_eq!(format_tick(-2.0, -3.0, 10.0), "-2");
        assert_eq!(format_tick(1e-17, -1.0, 1.0), "0");
        assert_eq!(format_tick(-1e-17, -1.0, 1.0), "0");
        assert_eq!(format_tick(0.002, 0.0, 0.0099), "0.002");
        assert_eq!(format_tick(1.5e7, 0.0, 2e7), "1.5e7");
        assert_eq!(format_tick(2.5e-5, 0.0, 1e-4), "2.5e-5");
        assert_eq!(format_tick(1e300, -1e300, 1e300), "1e300");
    }

    #[test]
    fn legend_avoids_data() {
        // Data rising to the upper right: the legend should go elsewhere.
        let line: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64, i as f64)).collect();
        let pos = choose_legend_position(&[line], (0.0, 100.0, 0.0, 100.0), (150, 80), (800, 300));
        assert!(
            !matches!(
                pos,
                SeriesLabelPosition::UpperRight | SeriesLabelPosition::LowerLeft
            ),
            "{pos:?}"
        );
        // Empty corner preferred in order: flat line at the bottom -> upper right.
        let flat = vec![(0.0, 0.0), (100.0, 0.0)];
        let pos = choose_legend_position(&[flat], (0.0, 100.0, -1.0, 100.0), (150, 80), (800, 300));
        assert!(matches!(pos, SeriesLabelPosition::UpperRight), "{pos:?}");
    }

    #[test]
    fn sharp_turns_split_paths() {
        // Smooth line: one piece.
        let smooth: Vec<BackendCoord> = (0..50).map(|i| (i, i / 2)).collect();
        assert_eq!(split_at_sharp_turns(&smooth), vec![0..50]);
        // One-sample spike: up and straight back down, with repeated pixels.
        let spike = [
            (0, 100),
            (10, 100),
            (10, 100),
            (11, 0),
            (12, 100),
            (20, 100),
        ];
        let pieces = split_at_sharp_turns(&spike);
        assert_eq!(pieces, vec![0..4, 3..6]);
        // Pieces overlap by one point, so the line stays connected.
        for w in pieces.windows(2) {
            assert_eq!(w[0].end - 1, w[1].start);
        }
        // Degenerate lines.
        assert!(split_at_sharp_turns(&[]).is_empty());
        assert!(split_at_sharp_turns(&[(1, 1)]).is_empty());
        assert!(split_at_sharp_turns(&[(1, 1), (1, 1)]).is_empty());
        assert_eq!(split_at_sharp_turns(&[(1, 1), (2, 2)]), vec![0..2]);
        // Exact reversal along one line.
        assert_eq!(
            split_at_sharp_turns(&[(0, 0), (5, 0), (1, 0)]),
            vec![0..2, 1..3]
        );
    }

    #[test]
    fn colors_match_labels() {
        assert_eq!(series_color("Hybrid", 0), (0, 0, 0));
        assert_eq!(series_color("PNEUMATIC", 0), (214, 39, 40));
        assert_eq!(series_color(" electric ", 0), (0, 150, 0));
        assert_ne!(series_color("a", 0), series_color("b", 1));
    }

    #[test]
    fn extension_check() {
        assert_eq!(format_of(Path::new("a/b.SVG")).unwrap(), Format::Svg);
        assert_eq!(format_of(Path::new("b.png")).unwrap(), Format::Png);
        let e = format_of(Path::new("b.pdf")).unwrap_err().to_string();
        assert!(
            e.contains("b.pdf") && e.contains(".svg") && e.contains(".png"),
            "{e}"
        );
        assert!(format_of(Path::new("noext")).is_err());
    }

    #[test]
    fn font_registers() {
        ensure_font().unwrap();
        ensure_font().unwrap();
    }
}
