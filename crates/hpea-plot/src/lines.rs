//! Stacks of line panels ([`Panel`] of [`Line`]s): validation, decimation, drawing, and the
//! file ([`plot_lines`]), in-memory SVG ([`render_svg`]) and RGB ([`render_lines_rgb`])
//! outputs.

use std::fmt;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::{Circle, DashedPathElement, MultiLineText, PathElement, Text};
use plotters::prelude::{
    BitMapBackend, ChartBuilder, Color, DashedLineSeries, DrawingArea, DrawingBackend,
    IntoDrawingArea, LineSeries, RGBColor, ShapeStyle, BLACK, WHITE,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::*;

/// Maximum number of points drawn per line; longer lines are decimated with
/// [`decimate_min_max`] so that peaks survive.
pub const MAX_POINTS_PER_LINE: usize = 4000;

/// One line of a [`Panel`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Line {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`.
    pub y: Vec<f64>,
    /// RGB colour; `None` picks a distinct colour from a palette.
    pub color: Option<(u8, u8, u8)>,
    /// Draw dashed instead of solid.
    pub dashed: bool,
}

/// One panel (a set of axes) of a [`plot_lines`] figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Y-axis label, with units.
    pub y_label: String,
    /// X-axis label, with units.
    pub x_label: String,
    /// The lines drawn in this panel.
    pub lines: Vec<Line>,
}

/// Reduces a line to at most `max_points` points (at least 4 are always
/// allowed) for drawing.
///
/// The first and last points are kept; the points in between are split into
/// equal index buckets and, from each bucket, the minimum and the maximum of
/// `y` are kept in their original order, so peaks survive. Lines that are
/// already short enough are returned unchanged. `x` and `y` must have the
/// same length (the shorter length is used otherwise).
pub fn decimate_min_max(x: &[f64], y: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    let max_points = max_points.max(4);
    if n <= max_points {
        return (x[..n].to_vec(), y[..n].to_vec());
    }
    let buckets = (max_points - 2) / 2;
    let inner = n - 2; // indices 1..n-1
    let mut ox = Vec::with_capacity(max_points);
    let mut oy = Vec::with_capacity(max_points);
    ox.push(x[0]);
    oy.push(y[0]);
    for b in 0..buckets {
        let start = 1 + b * inner / buckets;
        let end = 1 + (b + 1) * inner / buckets;
        if start >= end {
            continue;
        }
        let (mut imin, mut imax) = (start, start);
        for i in start..end {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let (a, c) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        ox.push(x[a]);
        oy.push(y[a]);
        if c != a {
            ox.push(x[c]);
            oy.push(y[c]);
        }
    }
    ox.push(x[n - 1]);
    oy.push(y[n - 1]);
    (ox, oy)
}

pub(crate) fn check_finite(
    item: &dyn fmt::Display,
    field: &'static str,
    v: &[f64],
) -> Result<(), PlotError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(PlotError::NonFinite {
            item: item.to_string(),
            field,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

pub(crate) fn check_len(
    item: &dyn fmt::Display,
    field: &'static str,
    expected: usize,
    v: &[f64],
) -> Result<(), PlotError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(PlotError::LengthMismatch {
            item: item.to_string(),
            field,
            expected,
            found: v.len(),
        })
    }
}

pub(crate) struct LineName<'a> {
    panel: usize,
    line: usize,
    label: &'a str,
}

impl fmt::Display for LineName<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "panel {} line {} ('{}')",
            self.panel, self.line, self.label
        )
    }
}

pub(crate) fn validate_panels(panels: &[Panel]) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Err(PlotError::EmptyInput {
            what: "no panels".into(),
        });
    }
    for (p, panel) in panels.iter().enumerate() {
        if panel.lines.is_empty() {
            return Err(PlotError::EmptyInput {
                what: format!("panel {p} ('{}') has no lines", panel.y_label),
            });
        }
        for (l, line) in panel.lines.iter().enumerate() {
            let name = LineName {
                panel: p,
                line: l,
                label: &line.label,
            };
            if line.x.is_empty() {
                return Err(PlotError::EmptyInput {
                    what: format!("{name} has no points"),
                });
            }
            check_len(&name, "y", line.x.len(), &line.y)?;
            check_finite(&name, "x", &line.x)?;
            check_finite(&name, "y", &line.y)?;
        }
    }
    Ok(())
}

/// Cosine of the sharpest interior angle kept inside one drawn path (45°).
pub(crate) const SHARP_TURN_COS: f64 = 0.707;

/// Splits a polyline given in backend pixels into overlapping index ranges
/// (each range ends where the next starts) so that no range contains a turn
/// sharper than 45°, ignoring repeated pixels.
///
/// plotters strokes lines wider than 1 px by polygonising them with
/// uncapped inner miter joins; at a near-reversal (a one-sample force spike,
/// say) the inner miter point lies far from the line and the fill paints a
/// long spurious spike, even across into the next panel. Drawing the pieces
/// separately keeps every join mild. Returns no range when the line covers
/// a single pixel.
pub(crate) fn split_at_sharp_turns(px: &[BackendCoord]) -> Vec<std::ops::Range<usize>> {
    let mut ranges = Vec::new();
    let mut start = 0usize;
    // Last two distinct pixels with their indices.
    let mut prev2: Option<(usize, BackendCoord)> = None;
    let mut prev1: Option<(usize, BackendCoord)> = None;
    for (i, &p) in px.iter().enumerate() {
        match prev1 {
            None => {
                prev1 = Some((i, p));
                continue;
            }
            Some((_, q)) if q == p => continue,
            _ => {}
        }
        if let (Some((_, a)), Some((kb, b))) = (prev2, prev1) {
            let u = (f64::from(a.0 - b.0), f64::from(a.1 - b.1));
            let v = (f64::from(p.0 - b.0), f64::from(p.1 - b.1));
            let cos = (u.0 * v.0 + u.1 * v.1) / (u.0.hypot(u.1) * v.0.hypot(v.1));
            if cos > SHARP_TURN_COS {
                ranges.push(start..kb + 1);
                start = kb;
            }
        }
        prev2 = prev1;
        prev1 = Some((i, p));
    }
    if prev2.is_some() {
        ranges.push(start..px.len());
    }
    ranges
}

/// Draws validated panels onto `root`.
pub(crate) fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    title: &str,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (width, _) = root.dim_in_pixel();
    let (title_area, body) = root.split_vertically(TITLE_HEIGHT);
    if !title.is_empty() {
        let style = font(26).pos(Pos::new(HPos::Center, VPos::Center));
        title_area
            .draw(&Text::new(
                title.to_string(),
                ((width / 2) as i32, (TITLE_HEIGHT / 2) as i32),
                style,
            ))
            .map_err(draw_err)?;
    }

    let areas = body.split_evenly((panels.len(), 1));
    for (p, (panel, area)) in panels.iter().zip(areas.iter()).enumerate() {
        let (x0, x1) = axis_range(
            panel.lines.iter().flat_map(|l| l.x.iter().copied()),
            0.02,
            || format!("panel {p} x axis"),
        )?;
        let (y0, y1) = axis_range(
            panel.lines.iter().flat_map(|l| l.y.iter().copied()),
            0.06,
            || format!("panel {p} y axis"),
        )?;

        let mut chart = ChartBuilder::on(area)
            .margin_top(8)
            .margin_bottom(8)
            .margin_left(12)
            .margin_right(30)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;

        let x_fmt = move |v: &f64| format_tick(*v, x0, x1);
        let y_fmt = move |v: &f64| format_tick(*v, y0, y1);
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(font(15))
            .axis_desc_style(font(17))
            .x_labels(10)
            .y_labels(8)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240))
            .axis_style(BLACK)
            .draw()
            .map_err(draw_err)?;

        let points: Vec<Vec<(f64, f64)>> = panel
            .lines
            .iter()
            .map(|line| {
                let (xs, ys) = decimate_min_max(&line.x, &line.y, MAX_POINTS_PER_LINE);
                xs.into_iter().zip(ys).collect()
            })
            .collect();

        let mut labels = Vec::new();
        for (l, (line, pts)) in panel.lines.iter().zip(&points).enumerate() {
            let (r, g, b) = line.color.unwrap_or(OTHER_COLORS[l % OTHER_COLORS.len()]);
            let style = ShapeStyle {
                color: RGBColor(r, g, b).to_rgba(),
                filled: false,
                stroke_width: 2,
            };
            let px: Vec<BackendCoord> = pts.iter().map(|p| chart.backend_coord(p)).collect();
            let pieces = split_at_sharp_turns(&px);
            if pieces.is_empty() {
                // A single point (or all points on one pixel): draw a dot.
                let anno = chart
                    .draw_series(std::iter::once(Circle::new(pts[0], 3, style.filled())))
                    .map_err(draw_err)?;
                if !line.label.is_empty() {
                    anno.label(line.label.as_str())
                        .legend(move |(x, y)| Circle::new((x + 12, y), 3, style.filled()));
                }
            }
            for (k, range) in pieces.into_iter().enumerate() {
                let piece = pts[range].iter().copied();
                let legend = k == 0 && !line.label.is_empty();
                if line.dashed {
                    let anno = chart
                        .draw_series(DashedLineSeries::new(piece, 9, 6, style))
                        .map_err(draw_err)?;
                    if legend {
                        anno.label(line.label.as_str()).legend(move |(x, y)| {
                            DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, style)
                        });
                    }
                } else {
                    let anno = chart
                        .draw_series(LineSeries::new(piece, style))
                        .map_err(draw_err)?;
                    if legend {
                        anno.label(line.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 24, y)], style)
                        });
                    }
                }
            }
            if !line.label.is_empty() {
                labels.push(line.label.as_str());
            }
        }

        if !labels.is_empty() {
            let label_font = font(LEGEND_FONT_SIZE);
            let mut text = MultiLineText::<(i32, i32), &str>::new((0, 0), &label_font);
            for label in &labels {
                text.push_line(*label);
            }
            let (tw, th) = text
                .estimate_dimension()
                .map_err(|e| PlotError::Draw(format!("font error: {e}")))?;
            let legend_dim = (
                tw + (LEGEND_SAMPLE_WIDTH + 2 * LEGEND_MARGIN) as i32,
                th + (2 * LEGEND_MARGIN) as i32,
            );
            let plot_dim = chart.plotting_area().dim_in_pixel();
            let position = choose_legend_position(&points, (x0, x1, y0, y1), legend_dim, plot_dim);
            chart
                .configure_series_labels()
                .position(position)
                .margin(LEGEND_MARGIN)
                .legend_area_size(LEGEND_SAMPLE_WIDTH)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .label_font(font(LEGEND_FONT_SIZE))
                .draw()
                .map_err(draw_err)?;
        }
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

pub(crate) fn default_size(n_panels: usize) -> (u32, u32) {
    let n = u32::try_from(n_panels).unwrap_or(u32::MAX);
    (
        FIGURE_WIDTH,
        TITLE_HEIGHT.saturating_add(PANEL_HEIGHT.saturating_mul(n)),
    )
}

pub(crate) fn check_size(n_panels: usize, (width, height): (u32, u32)) -> Result<(), PlotError> {
    let reject = |reason: String| PlotError::InvalidSize {
        width,
        height,
        reason,
    };
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(reject(format!("each side must be at most {MAX_SIDE} px")));
    }
    if width < MIN_WIDTH {
        return Err(reject(format!("width must be at least {MIN_WIDTH} px")));
    }
    let n = u32::try_from(n_panels).unwrap_or(u32::MAX);
    let min_h = TITLE_HEIGHT.saturating_add(MIN_PANEL_HEIGHT.saturating_mul(n));
    if height < min_h {
        return Err(reject(format!(
            "{n_panels} panel(s) need a height of at least {min_h} px"
        )));
    }
    Ok(())
}

/// Renders panels into an RGB buffer (3 bytes per pixel, row-major,
/// `width * height * 3` bytes), exactly as [`plot_lines`] would draw them
/// into a PNG of that size.
pub fn render_lines_rgb(
    panels: &[Panel],
    title: &str,
    (width, height): (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    validate_panels(panels)?;
    check_size(panels.len(), (width, height))?;
    ensure_font()?;
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let backend = BitMapBackend::with_buffer(&mut buf, (width, height));
        let root = backend.into_drawing_area();
        draw_figure(&root, panels, title)?;
    }
    Ok(buf)
}

/// Draws a stack of panels (top to bottom) with a title into `path`
/// (`.svg` or `.png`). The figure is [`FIGURE_WIDTH`] wide and
/// [`TITLE_HEIGHT`] + [`PANEL_HEIGHT`] per panel high (1000x800 for two
/// panels). Lines longer than [`MAX_POINTS_PER_LINE`] are decimated for
/// drawing with [`decimate_min_max`].
///
/// Nothing is written if validation or drawing fails.
pub fn plot_lines(panels: &[Panel], title: &str, path: &Path) -> Result<(), PlotError> {
    let format = format_of(path)?;
    validate_panels(panels)?;
    let size = default_size(panels.len());
    check_size(panels.len(), size)?;
    ensure_font()?;
    write_figure(
        path,
        format,
        size,
        |root| draw_figure(root, panels, title),
        || render_lines_rgb(panels, title, size),
    )
}

/// Draws a stack of panels (top to bottom) with a title as an SVG document in memory: the
/// same bytes [`plot_lines`] writes to a `.svg` path, for callers that embed the figure
/// (the report) instead of reading a file back.
pub fn render_svg(panels: &[Panel], title: &str) -> Result<String, PlotError> {
    validate_panels(panels)?;
    let size = default_size(panels.len());
    check_size(panels.len(), size)?;
    ensure_font()?;
    svg_string(size, |root| draw_figure(root, panels, title))
}
