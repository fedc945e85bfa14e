//! Top views of a robot cell with equal axis scaling: [`plot_outlines`].

use std::path::Path;

use plotters::coord::Shift;
use plotters::element::{Cross, PathElement, Polygon, Rectangle, Text};
use plotters::prelude::{
    BitMapBackend, ChartBuilder, Color, DrawingArea, DrawingBackend, IntoDrawingArea, RGBColor,
    ShapeStyle, BLACK, WHITE,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::{
    axis_range, draw_err, ensure_font, font, format_of, format_tick, PlotError, FIGURE_WIDTH,
    MAX_SIDE, OTHER_COLORS, TITLE_HEIGHT,
};

/// A closed outline in a top view, in metres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outline {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Corner points `(x, y)` \[m\] of a closed polyline: the last point is
    /// joined back to the first (repeating the first point at the end is
    /// allowed). At least two points.
    pub points: Vec<(f64, f64)>,
    /// RGB colour; `None` picks a distinct colour from a palette.
    pub color: Option<(u8, u8, u8)>,
    /// Fill the inside with a translucent tint of the colour.
    pub filled: bool,
}

/// A labelled point in a top view (drawn as a black cross with its label
/// beside it and listed in the legend).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marker {
    /// Text beside the cross and in the legend (empty: neither).
    pub label: String,
    /// Position x \[m\].
    pub x: f64,
    /// Position y \[m\].
    pub y: f64,
}

const MARGIN_TOP: u32 = 10;
const MARGIN_BOTTOM: u32 = 10;
const MARGIN_LEFT: u32 = 12;
const MARGIN_RIGHT: u32 = 20;
const X_LABEL_AREA: u32 = 50;
const Y_LABEL_AREA: u32 = 80;
const MIN_PLOT_SIDE: u32 = 100;
const MIN_DEFAULT_PLOT_HEIGHT: f64 = 300.0;
const MAX_DEFAULT_PLOT_HEIGHT: f64 = 800.0;
const LEGEND_FONT: u32 = 15;
const LEGEND_ROW: i32 = 24;
const LEGEND_SAMPLE: i32 = 28;
const LEGEND_PAD: i32 = 10;
const MAX_LEGEND_WIDTH: u32 = 360;
const FILL_ALPHA: f64 = 0.3;
const STROKE: u32 = 2;
const MARKER_SIZE: i32 = 6;

/// A legend entry.
enum Entry<'a> {
    Shape {
        label: &'a str,
        color: RGBColor,
        filled: bool,
    },
    Marker(&'a str),
}

impl Entry<'_> {
    fn label(&self) -> &str {
        match self {
            Entry::Shape { label, .. } | Entry::Marker(label) => label,
        }
    }
}

/// Validated input.
struct Scene<'a> {
    /// Closed polylines (first point repeated at the end).
    paths: Vec<Vec<(f64, f64)>>,
    colors: Vec<RGBColor>,
    shapes: &'a [Outline],
    markers: &'a [Marker],
    /// Data ranges with a margin, before equalising the scale.
    x_range: (f64, f64),
    y_range: (f64, f64),
    /// Width of the legend column in pixels (0 without legend entries).
    legend_width: u32,
}

impl Scene<'_> {
    fn entries(&self) -> Vec<Entry<'_>> {
        let shapes = self
            .shapes
            .iter()
            .zip(&self.colors)
            .filter(|(s, _)| !s.label.is_empty())
            .map(|(s, &color)| Entry::Shape {
                label: &s.label,
                color,
                filled: s.filled,
            });
        let markers = self
            .markers
            .iter()
            .filter(|m| !m.label.is_empty())
            .map(|m| Entry::Marker(&m.label));
        shapes.chain(markers).collect()
    }
}

fn non_finite(item: String, field: &'static str, index: usize, value: f64) -> PlotError {
    PlotError::NonFinite {
        item,
        field,
        index,
        value,
    }
}

/// Validates the input and measures the legend (needs the font).
fn prepare<'a>(shapes: &'a [Outline], markers: &'a [Marker]) -> Result<Scene<'a>, PlotError> {
    if shapes.is_empty() && markers.is_empty() {
        return Err(PlotError::EmptyInput {
            what: "no outlines and no markers".into(),
        });
    }
    let mut paths = Vec::with_capacity(shapes.len());
    let mut colors = Vec::with_capacity(shapes.len());
    for (k, s) in shapes.iter().enumerate() {
        let name = || format!("outline {k} ('{}')", s.label);
        if s.points.len() < 2 {
            return Err(PlotError::EmptyInput {
                what: format!(
                    "{} has {} point(s), at least 2 are needed",
                    name(),
                    s.points.len()
                ),
            });
        }
        for (i, &(x, y)) in s.points.iter().enumerate() {
            if !x.is_finite() {
                return Err(non_finite(name(), "points.x", i, x));
            }
            if !y.is_finite() {
                return Err(non_finite(name(), "points.y", i, y));
            }
        }
        let mut path = s.points.clone();
        if path.first() != path.last() {
            path.push(s.points[0]);
        }
        paths.push(path);
        let (r, g, b) = s.color.unwrap_or(OTHER_COLORS[k % OTHER_COLORS.len()]);
        colors.push(RGBColor(r, g, b));
    }
    for (k, m) in markers.iter().enumerate() {
        let name = || format!("marker {k} ('{}')", m.label);
        if !m.x.is_finite() {
            return Err(non_finite(name(), "x", 0, m.x));
        }
        if !m.y.is_finite() {
            return Err(non_finite(name(), "y", 0, m.y));
        }
    }
    let all = || {
        shapes
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .chain(markers.iter().map(|m| (m.x, m.y)))
    };
    let x_range = axis_range(all().map(|p| p.0), 0.05, || "x axis".into())?;
    let y_range = axis_range(all().map(|p| p.1), 0.05, || "y axis".into())?;

    ensure_font()?;
    let mut scene = Scene {
        paths,
        colors,
        shapes,
        markers,
        x_range,
        y_range,
        legend_width: 0,
    };
    let style = font(LEGEND_FONT);
    let mut text_w = 0u32;
    for e in scene.entries() {
        let (w, _) = style
            .font
            .box_size(e.label())
            .map_err(|e| PlotError::Draw(format!("font error: {e}")))?;
        text_w = text_w.max(w);
    }
    if !scene.entries().is_empty() {
        let extra = (LEGEND_SAMPLE + 3 * LEGEND_PAD) as u32 + MARGIN_RIGHT;
        scene.legend_width = text_w.saturating_add(extra).min(MAX_LEGEND_WIDTH);
    }
    Ok(scene)
}

/// A data range `(lo, hi)`.
type Range = (f64, f64);

/// Widens `x` or `y` (about their centres) so that one data unit has the
/// same length in pixels on both axes, for a plotting area `pixels` =
/// (x length, y length) pixels long.
fn equal_aspect_ranges(
    (x0, x1): Range,
    (y0, y1): Range,
    (lx, ly): (f64, f64),
) -> Result<(Range, Range), PlotError> {
    let (lx, ly) = (lx.max(1.0), ly.max(1.0));
    let (sx, sy) = (x1 - x0, y1 - y0);
    // Pixels per data unit: the smaller of the two fits both spans.
    let scale = (lx / sx).min(ly / sy);
    let (hx, hy) = (lx / scale / 2.0, ly / scale / 2.0);
    let (cx, cy) = (x0 + sx / 2.0, y0 + sy / 2.0);
    let r = ((cx - hx, cx + hx), (cy - hy, cy + hy));
    let ok = |(a, b): Range| a.is_finite() && b.is_finite() && (b - a).is_finite() && b > a;
    if scale.is_finite() && scale > 0.0 && ok(r.0) && ok(r.1) {
        Ok(r)
    } else {
        Err(PlotError::RangeTooLarge {
            what: "top view (equal axis scaling)".into(),
        })
    }
}

fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin_top(MARGIN_TOP)
        .margin_bottom(MARGIN_BOTTOM)
        .margin_left(MARGIN_LEFT)
        .margin_right(MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    b
}

fn draw_outlines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    (title, x_label, y_label): (&str, &str, &str),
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
    let (chart_area, _) = body.split_horizontally(width - scene.legend_width);

    // Measure the plotting area, then equalise the scale for it. plotters
    // maps a range onto (pixels - 1) pixels.
    let (pw, ph) = chart_builder(&chart_area)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(draw_err)?
        .plotting_area()
        .dim_in_pixel();
    let (lx, ly) = (f64::from(pw) - 1.0, f64::from(ph) - 1.0);
    let ((x0, x1), (y0, y1)) = equal_aspect_ranges(scene.x_range, scene.y_range, (lx, ly))?;

    let mut chart = chart_builder(&chart_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    let x_fmt = move |v: &f64| format_tick(*v, x0, x1);
    let y_fmt = move |v: &f64| format_tick(*v, y0, y1);
    let y_ticks = ((10.0 * ly / lx.max(1.0)).round() as usize).clamp(3, 15);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(font(15))
        .axis_desc_style(font(17))
        .x_labels(10)
        .y_labels(y_ticks)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240))
        .axis_style(BLACK)
        .draw()
        .map_err(draw_err)?;

    for ((shape, path), &color) in scene.shapes.iter().zip(&scene.paths).zip(&scene.colors) {
        if shape.filled {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    path.clone(),
                    color.mix(FILL_ALPHA).filled(),
                )))
                .map_err(draw_err)?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                path.clone(),
                color.stroke_width(STROKE),
            )))
            .map_err(draw_err)?;
    }

    let (plot_x, plot_y) = chart.plotting_area().get_pixel_range();
    let marker_style = BLACK.stroke_width(STROKE);
    let label_style = font(LEGEND_FONT);
    for m in scene.markers {
        chart
            .draw_series(std::iter::once(Cross::new(
                (m.x, m.y),
                MARKER_SIZE,
                marker_style,
            )))
            .map_err(draw_err)?;
        if m.label.is_empty() {
            continue;
        }
        // Label up and to the right of the cross, or to the left near the
        // right edge of the plot.
        let (px, py) = chart.backend_coord(&(m.x, m.y));
        let (tw, _) = root
            .estimate_text_size(&m.label, &label_style)
            .map_err(draw_err)?;
        let off = MARKER_SIZE + 3;
        let (tx, h) = if px + off + tw as i32 > plot_x.end {
            (px - off, HPos::Right)
        } else {
            (px + off, HPos::Left)
        };
        let ty = (py - off).max(plot_y.start + 2);
        root.draw(&Text::new(
            m.label.clone(),
            (tx, ty),
            label_style.pos(Pos::new(h, VPos::Bottom)),
        ))
        .map_err(draw_err)?;
    }

    let entries = scene.entries();
    if !entries.is_empty() {
        draw_legend(root, &entries, scene.legend_width, plot_y.start)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    legend_width: u32,
    top: i32,
) -> Result<(), PlotError> {
    let (width, _) = root.dim_in_pixel();
    let x0 = (width - legend_width) as i32;
    let x1 = width as i32 - MARGIN_RIGHT as i32;
    let y1 = top + 2 * LEGEND_PAD + LEGEND_ROW * entries.len() as i32;
    root.draw(&Rectangle::new([(x0, top), (x1, y1)], WHITE.filled()))
        .map_err(draw_err)?;
    root.draw(&Rectangle::new(
        [(x0, top), (x1, y1)],
        ShapeStyle::from(RGBColor(160, 160, 160)),
    ))
    .map_err(draw_err)?;
    let text_style = font(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, e) in entries.iter().enumerate() {
        let y = top + LEGEND_PAD + LEGEND_ROW * k as i32 + LEGEND_ROW / 2;
        let sx = x0 + LEGEND_PAD;
        match e {
            Entry::Shape { color, filled, .. } => {
                let rect = [(sx, y - 7), (sx + LEGEND_SAMPLE, y + 7)];
                if *filled {
                    root.draw(&Rectangle::new(rect, color.mix(FILL_ALPHA).filled()))
                        .map_err(draw_err)?;
                }
                root.draw(&Rectangle::new(rect, color.stroke_width(STROKE)))
                    .map_err(draw_err)?;
            }
            Entry::Marker(_) => root
                .draw(&Cross::new(
                    (sx + LEGEND_SAMPLE / 2, y),
                    MARKER_SIZE,
                    BLACK.stroke_width(STROKE),
                ))
                .map_err(draw_err)?,
        }
        root.draw(&Text::new(
            e.label().to_string(),
            (sx + LEGEND_SAMPLE + LEGEND_PAD, y),
            text_style.clone(),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

fn default_size(scene: &Scene) -> (u32, u32) {
    let fixed_w = scene.legend_width + Y_LABEL_AREA + MARGIN_LEFT + MARGIN_RIGHT;
    let pw = f64::from(FIGURE_WIDTH.saturating_sub(fixed_w).max(MIN_PLOT_SIDE));
    let (sx, sy) = (
        scene.x_range.1 - scene.x_range.0,
        scene.y_range.1 - scene.y_range.0,
    );
    let ratio = sy / sx;
    let ph = if ratio.is_finite() {
        (pw * ratio).clamp(MIN_DEFAULT_PLOT_HEIGHT, MAX_DEFAULT_PLOT_HEIGHT)
    } else {
        MAX_DEFAULT_PLOT_HEIGHT
    };
    let height = TITLE_HEIGHT + ph.round() as u32 + X_LABEL_AREA + MARGIN_TOP + MARGIN_BOTTOM;
    (FIGURE_WIDTH.max(fixed_w + MIN_PLOT_SIDE), height)
}

fn check_size(scene: &Scene, (width, height): (u32, u32)) -> Result<(), PlotError> {
    let min_w = scene.legend_width + Y_LABEL_AREA + MARGIN_LEFT + MARGIN_RIGHT + MIN_PLOT_SIDE;
    let min_h = TITLE_HEIGHT + X_LABEL_AREA + MARGIN_TOP + MARGIN_BOTTOM + MIN_PLOT_SIDE;
    let reason = if width > MAX_SIDE || height > MAX_SIDE {
        format!("each side must be at most {MAX_SIDE} px")
    } else if width < min_w || height < min_h {
        format!("this top view needs at least {min_w}x{min_h} px")
    } else {
        return Ok(());
    };
    Err(PlotError::InvalidSize {
        width,
        height,
        reason,
    })
}

/// Default size of a [`plot_outlines`] figure: [`FIGURE_WIDTH`] wide (a
/// legend column at the right when any shape or marker has a label), and as
/// high as the data's aspect ratio needs (the plotting area between 300 and
/// 800 px high). Validates the input like [`plot_outlines`].
pub fn outline_figure_size(
    shapes: &[Outline],
    markers: &[Marker],
) -> Result<(u32, u32), PlotError> {
    Ok(default_size(&prepare(shapes, markers)?))
}

/// Renders a top view into an RGB buffer (3 bytes per pixel, row-major,
/// `width * height * 3` bytes), exactly as [`plot_outlines`] would draw it
/// into a PNG of that size ([`outline_figure_size`] gives the default).
/// Any size keeps the axis scaling equal; the spare room goes to the axis
/// with less data.
pub fn render_outlines_rgb(
    shapes: &[Outline],
    markers: &[Marker],
    title: &str,
    x_label: &str,
    y_label: &str,
    (width, height): (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let scene = prepare(shapes, markers)?;
    check_size(&scene, (width, height))?;
    render_rgb(&scene, (title, x_label, y_label), (width, height))
}

fn render_rgb(
    scene: &Scene,
    labels: (&str, &str, &str),
    (width, height): (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        draw_outlines(&root, scene, labels)?;
    }
    Ok(buf)
}

/// Draws a top view of a robot cell into `path` (`.svg` or `.png`) with
/// **equal axis scaling**: one metre on x is exactly as long as one metre
/// on y (the axis with less data gets a wider range instead).
///
/// Each [`Outline`] is a closed polyline (2 px line in its colour, or a
/// palette colour; `filled` adds a translucent fill), drawn in order, so
/// later shapes lie on top. Each [`Marker`] is a black cross with its label
/// beside it. A legend at the right lists the labelled shapes and markers.
///
/// The figure size is [`outline_figure_size`]. Inputs are validated first
/// (neither shapes nor markers, an outline with fewer than two points,
/// non-finite coordinates, a data span too large to plot), so bad data gives
/// a [`PlotError`] and nothing is written.
pub fn plot_outlines(
    shapes: &[Outline],
    markers: &[Marker],
    title: &str,
    x_label: &str,
    y_label: &str,
    path: &Path,
) -> Result<(), PlotError> {
    let format = format_of(path)?;
    let scene = prepare(shapes, markers)?;
    let size = default_size(&scene);
    check_size(&scene, size)?;
    let labels = (title, x_label, y_label);
    crate::write_figure(
        path,
        format,
        size,
        |root| draw_outlines(root, &scene, labels),
        || render_rgb(&scene, labels, size),
    )
}

/// Draws the top view of [`plot_outlines`] as an SVG document in memory: the same bytes
/// [`plot_outlines`] writes to a `.svg` path. Inputs are validated as for
/// [`plot_outlines`].
pub fn render_outlines_svg(
    shapes: &[Outline],
    markers: &[Marker],
    title: &str,
    x_label: &str,
    y_label: &str,
) -> Result<String, PlotError> {
    let scene = prepare(shapes, markers)?;
    let size = default_size(&scene);
    check_size(&scene, size)?;
    let labels = (title, x_label, y_label);
    crate::svg_string(size, |root| draw_outlines(root, &scene, labels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_widens_the_short_axis() {
        // 10 m x 2 m data into a square plotting area: y gets widened to 10 m.
        let (x, y) = equal_aspect_ranges((0.0, 10.0), (0.0, 2.0), (500.0, 500.0)).unwrap();
        assert_eq!(x, (0.0, 10.0));
        assert!(
            (y.0 + 4.0).abs() < 1e-12 && (y.1 - 6.0).abs() < 1e-12,
            "{y:?}"
        );
        // Square data into a wide area: x gets widened.
        let (x, y) = equal_aspect_ranges((0.0, 1.0), (0.0, 1.0), (800.0, 400.0)).unwrap();
        assert_eq!(y, (0.0, 1.0));
        assert!(
            (x.0 + 0.5).abs() < 1e-12 && (x.1 - 1.5).abs() < 1e-12,
            "{x:?}"
        );
        // Pixels per metre equal on both axes.
        for (xr, yr, px) in [
            ((-3.0, 7.0), (1.0, 1.5), (640.0, 333.0)),
            ((0.0, 0.1), (-20.0, 20.0), (901.0, 250.0)),
        ] {
            let (x, y) = equal_aspect_ranges(xr, yr, px).unwrap();
            let (kx, ky) = (px.0 / (x.1 - x.0), px.1 / (y.1 - y.0));
            assert!((kx / ky - 1.0).abs() < 1e-12, "{kx} vs {ky}");
            assert!(x.0 <= xr.0 && x.1 >= xr.1 && y.0 <= yr.0 && y.1 >= yr.1);
        }
        assert!(matches!(
            equal_aspect_ranges((-1e308, 1e308), (0.0, 1.0), (100.0, 1000.0)),
            Err(PlotError::RangeTooLarge { .. })
        ));
    }
}
