//! Heat maps for design-space sweeps: [`plot_heatmaps`].

use std::collections::BTreeMap;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::{PathElement, Rectangle, Text};
use plotters::prelude::{
    BitMapBackend, ChartBuilder, Color, DrawingArea, DrawingBackend, IntoDrawingArea, RGBColor,
    ShapeStyle, BLACK, WHITE,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::{
    axis_range, check_finite, draw_err, ensure_font, font, format_of, format_tick, PlotError,
    MAX_SIDE, TITLE_HEIGHT,
};

/// One heat map: `z[j][i]` is the value at (`x[i]`, `y[j]`); NaN cells are
/// drawn grey ("no data").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heatmap {
    /// Panel title, e.g. `"electric"`.
    pub title: String,
    /// X-axis label with unit, e.g. `"speed [m/s]"`.
    pub x_label: String,
    /// Y-axis label with unit, e.g. `"contact distance [m]"`.
    pub y_label: String,
    /// Colour-bar label with unit, e.g. `"peak force [N]"`.
    pub z_label: String,
    /// Grid abscissae: finite, strictly increasing, at least one value.
    pub x: Vec<f64>,
    /// Grid ordinates: finite, strictly increasing, at least one value.
    pub y: Vec<f64>,
    /// `y.len()` rows of `x.len()` values; NaN means "no data", infinite
    /// values are rejected.
    pub z: Vec<Vec<f64>>,
    /// Optional contour: level and legend label, e.g.
    /// `(130.0, "ISO limit 130 N")`.
    pub contour: Option<(f64, String)>,
}

/// A straight line segment `((x0, y0), (x1, y1))` in data coordinates.
pub type Segment = ((f64, f64), (f64, f64));

/// Maps per row of a [`plot_heatmaps`] figure; more maps wrap into further
/// rows.
pub const HEATMAPS_PER_ROW: usize = 3;
/// Width of one heat-map panel in the default figure size, in pixels.
pub const HEATMAP_PANEL_WIDTH: u32 = 460;
/// Height of one heat-map panel in the default figure size, in pixels.
pub const HEATMAP_PANEL_HEIGHT: u32 = 400;
/// Width of the colour-bar column at the right of a heat-map figure.
pub const COLORBAR_WIDTH: u32 = 130;
/// Height of the legend strip at the bottom of a heat-map figure (only
/// present when there is something to explain: a contour or "no data").
pub const HEATMAP_LEGEND_HEIGHT: u32 = 40;

/// Colour of NaN ("no data") cells.
pub const NO_DATA_COLOR: (u8, u8, u8) = (190, 190, 190);

const MIN_HEATMAP_PANEL_WIDTH: u32 = 220;
const MIN_HEATMAP_PANEL_HEIGHT: u32 = 200;
const CONTOUR_WIDTH: u32 = 3;
const COLORBAR_STEPS: usize = 200;

/// Anchor colours of the gradient (nine evenly spaced samples of matplotlib's
/// viridis: dark purple, blue, teal, green, yellow).
const GRADIENT: [(u8, u8, u8); 9] = [
    (0x44, 0x01, 0x54),
    (0x47, 0x2c, 0x7a),
    (0x3b, 0x51, 0x8b),
    (0x2c, 0x71, 0x8e),
    (0x21, 0x90, 0x8d),
    (0x27, 0xad, 0x81),
    (0x5c, 0xc8, 0x63),
    (0xaa, 0xdc, 0x32),
    (0xfd, 0xe7, 0x25),
];

/// Viridis-like colour for `t` in `[0, 1]` (clamped; NaN gives
/// [`NO_DATA_COLOR`]): piecewise-linear between nine anchor colours, from
/// dark purple (low) to yellow (high). Perceived brightness increases
/// monotonically, so the map also reads in greyscale.
pub fn colormap(t: f64) -> (u8, u8, u8) {
    if t.is_nan() {
        return NO_DATA_COLOR;
    }
    let s = t.clamp(0.0, 1.0) * (GRADIENT.len() - 1) as f64;
    let k = (s.floor() as usize).min(GRADIENT.len() - 2);
    let f = s - k as f64;
    let (a, b) = (GRADIENT[k], GRADIENT[k + 1]);
    let mix = |p: u8, q: u8| -> u8 {
        (f64::from(p) + (f64::from(q) - f64::from(p)) * f)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges for grid values `v` (finite, strictly increasing, at least one
/// value): `v.len() + 1` edges, half-way between neighbours; the outer cells
/// extend by half the neighbouring spacing, and a single value gets a cell
/// of ±5 % of its magnitude (±0.5 for zero).
pub fn heatmap_cell_edges(v: &[f64]) -> Result<Vec<f64>, PlotError> {
    cell_edges("grid", "values", v)
}

fn cell_edges(item: &str, field: &'static str, v: &[f64]) -> Result<Vec<f64>, PlotError> {
    if v.is_empty() {
        return Err(PlotError::EmptyInput {
            what: format!("{item} has no '{field}' values"),
        });
    }
    check_finite(&item, field, v)?;
    if let Some(i) = (1..v.len()).find(|&i| v[i] <= v[i - 1]) {
        return Err(PlotError::NotIncreasing {
            item: item.to_string(),
            field,
            index: i,
            value: v[i],
            previous: v[i - 1],
        });
    }
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    if n == 1 {
        let mag = v[0].abs();
        let half = if mag > 1e-280 { mag * 0.05 } else { 0.5 };
        e.push(v[0] - half);
        e.push(v[0] + half);
    } else {
        e.push(v[0] - (v[1] - v[0]) / 2.0);
        for i in 1..n {
            e.push(v[i - 1] + (v[i] - v[i - 1]) / 2.0);
        }
        e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
    }
    let (lo, hi) = (e[0], e[n]);
    if e.iter().all(|x| x.is_finite()) && (hi - lo).is_finite() && hi > lo {
        Ok(e)
    } else {
        Err(PlotError::RangeTooLarge {
            what: format!("{item} '{field}' axis"),
        })
    }
}

/// A validated map with its cell edges and contour.
struct Prepared {
    x_edges: Vec<f64>,
    y_edges: Vec<f64>,
    /// Contour polylines in data coordinates.
    contour: Vec<Vec<(f64, f64)>>,
}

fn map_name(k: usize, map: &Heatmap) -> String {
    format!("heatmap {k} ('{}')", map.title)
}

fn prepare(k: usize, map: &Heatmap) -> Result<Prepared, PlotError> {
    let name = map_name(k, map);
    let x_edges = cell_edges(&name, "x", &map.x)?;
    let y_edges = cell_edges(&name, "y", &map.y)?;
    if map.z.len() != map.y.len() {
        return Err(PlotError::LengthMismatch {
            item: name,
            field: "z (rows)",
            expected: map.y.len(),
            found: map.z.len(),
        });
    }
    for (j, row) in map.z.iter().enumerate() {
        let row_name = format!("{name} row {j}");
        if row.len() != map.x.len() {
            return Err(PlotError::LengthMismatch {
                item: row_name,
                field: "z",
                expected: map.x.len(),
                found: row.len(),
            });
        }
        if let Some(i) = row.iter().position(|v| v.is_infinite()) {
            return Err(PlotError::NonFinite {
                item: row_name,
                field: "z",
                index: i,
                value: row[i],
            });
        }
    }
    let contour = match &map.contour {
        Some((level, _)) if !level.is_finite() => {
            return Err(PlotError::NonFinite {
                item: name,
                field: "contour level",
                index: 0,
                value: *level,
            })
        }
        Some((level, _)) => chain_segments(&lattice_segments(&map.z, *level))
            .into_iter()
            .map(|path| {
                path.into_iter()
                    .map(|(a, b)| (x_edges[a], y_edges[b]))
                    .collect()
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(Prepared {
        x_edges,
        y_edges,
        contour,
    })
}

/// A vertex of the cell-edge lattice: `(a, b)` is the point
/// (`x_edges[a]`, `y_edges[b]`).
type Vertex = (usize, usize);

/// The cell edges separating a cell above `level` (`z > level`) from an
/// adjacent (left/right or up/down) cell at or below it; NaN cells have no
/// boundary.
fn lattice_segments(z: &[Vec<f64>], level: f64) -> Vec<(Vertex, Vertex)> {
    let mut segs = Vec::new();
    let above = |v: f64| v > level;
    for (j, row) in z.iter().enumerate() {
        for (i, &v) in row.iter().enumerate() {
            if v.is_nan() {
                continue;
            }
            if let Some(&w) = row.get(i + 1) {
                if !w.is_nan() && above(v) != above(w) {
                    segs.push(((i + 1, j), (i + 1, j + 1)));
                }
            }
            if let Some(&w) = z.get(j + 1).and_then(|r| r.get(i)) {
                if !w.is_nan() && above(v) != above(w) {
                    segs.push(((i, j + 1), (i + 1, j + 1)));
                }
            }
        }
    }
    segs
}

/// Joins lattice segments into polylines (open chains first, starting at
/// their ends, then closed loops), so that thick lines get proper joins at
/// corners instead of notches.
fn chain_segments(segs: &[(Vertex, Vertex)]) -> Vec<Vec<Vertex>> {
    let mut adj: BTreeMap<Vertex, Vec<usize>> = BTreeMap::new();
    for (k, &(a, b)) in segs.iter().enumerate() {
        adj.entry(a).or_default().push(k);
        adj.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let odd: Vec<Vertex> = adj
        .iter()
        .filter(|(_, e)| e.len() % 2 == 1)
        .map(|(v, _)| *v)
        .collect();
    let starts = odd.into_iter().chain(segs.iter().map(|s| s.0));
    let mut paths = Vec::new();
    for start in starts {
        loop {
            let mut cur = start;
            let mut path = vec![cur];
            while let Some(&k) = adj.get(&cur).and_then(|e| e.iter().find(|&&k| !used[k])) {
                used[k] = true;
                let (a, b) = segs[k];
                cur = if a == cur { b } else { a };
                path.push(cur);
            }
            if path.len() < 2 {
                break;
            }
            paths.push(drop_collinear(path));
        }
    }
    paths
}

/// Removes interior points of a lattice path that lie on a straight run
/// (thick-line rasterisers draw a slight kink at such points).
fn drop_collinear(path: Vec<Vertex>) -> Vec<Vertex> {
    let mut out: Vec<Vertex> = Vec::with_capacity(path.len());
    for p in path {
        if let [.., a, b] = out[..] {
            if (a.0 == b.0 && b.0 == p.0) || (a.1 == b.1 && b.1 == p.1) {
                out.pop();
            }
        }
        out.push(p);
    }
    out
}

/// The contour of `map` at `level` as cell-edge segments in data
/// coordinates: every edge between two adjacent (left/right or up/down)
/// cells of which one is above the level (`z > level`) and the other is at
/// or below it. Cells are the rectangles of [`heatmap_cell_edges`]; NaN
/// cells have no boundary. The contour therefore follows cell edges (a
/// staircase) and is not interpolated between grid values.
///
/// `map` is validated as by [`plot_heatmaps`] (its own `contour` field is
/// ignored); `level` must be finite.
pub fn contour_segments(map: &Heatmap, level: f64) -> Result<Vec<Segment>, PlotError> {
    let check = Heatmap {
        contour: Some((level, String::new())),
        ..map.clone()
    };
    let p = prepare(0, &check)?;
    Ok(lattice_segments(&map.z, level)
        .into_iter()
        .map(|((a0, b0), (a1, b1))| {
            (
                (p.x_edges[a0], p.y_edges[b0]),
                (p.x_edges[a1], p.y_edges[b1]),
            )
        })
        .collect())
}

/// Everything needed to draw a validated figure.
struct Figure<'a> {
    maps: &'a [Heatmap],
    prepared: Vec<Prepared>,
    /// Shared colour scale, `None` when no cell has data.
    z_range: Option<(f64, f64)>,
    z_label: String,
    /// Distinct contour labels (legend entries) and distinct levels.
    contour_labels: Vec<String>,
    contour_levels: Vec<f64>,
    any_nan: bool,
}

impl Figure<'_> {
    fn has_legend(&self) -> bool {
        self.any_nan || !self.contour_labels.is_empty()
    }
}

fn contour_label((level, label): &(f64, String)) -> String {
    if label.trim().is_empty() {
        format!("contour {level}")
    } else {
        label.clone()
    }
}

fn prepare_figure(maps: &[Heatmap]) -> Result<Figure<'_>, PlotError> {
    if maps.is_empty() {
        return Err(PlotError::EmptyInput {
            what: "no heat maps".into(),
        });
    }
    let prepared = maps
        .iter()
        .enumerate()
        .map(|(k, m)| prepare(k, m))
        .collect::<Result<Vec<_>, _>>()?;
    let finite = || {
        maps.iter()
            .flat_map(|m| m.z.iter().flatten().copied())
            .filter(|v| v.is_finite())
    };
    let z_range = if finite().next().is_some() {
        Some(axis_range(finite(), 0.0, || "colour scale (z)".into())?)
    } else {
        None
    };
    let mut z_labels: Vec<&str> = Vec::new();
    let mut contour_labels = Vec::new();
    let mut contour_levels: Vec<f64> = Vec::new();
    for m in maps {
        if !m.z_label.is_empty() && !z_labels.contains(&m.z_label.as_str()) {
            z_labels.push(&m.z_label);
        }
        if let Some(c) = &m.contour {
            let label = contour_label(c);
            if !contour_labels.contains(&label) {
                contour_labels.push(label);
            }
            if !contour_levels.contains(&c.0) {
                contour_levels.push(c.0);
            }
        }
    }
    let any_nan = maps
        .iter()
        .any(|m| m.z.iter().flatten().any(|v| v.is_nan()));
    Ok(Figure {
        maps,
        prepared,
        z_range,
        z_label: z_labels.join(" / "),
        contour_labels,
        contour_levels,
        any_nan,
    })
}

fn grid_shape(n: usize) -> (usize, usize) {
    let cols = n.clamp(1, HEATMAPS_PER_ROW);
    (n.div_ceil(cols), cols)
}

/// Default size of a [`plot_heatmaps`] figure for `maps`: up to
/// [`HEATMAPS_PER_ROW`] panels of [`HEATMAP_PANEL_WIDTH`] x
/// [`HEATMAP_PANEL_HEIGHT`] per row, the colour bar ([`COLORBAR_WIDTH`]) at
/// the right, the title strip at the top and, if there is a contour or a
/// NaN cell, the legend strip at the bottom.
pub fn heatmap_figure_size(maps: &[Heatmap]) -> (u32, u32) {
    let (rows, cols) = grid_shape(maps.len());
    let legend = maps
        .iter()
        .any(|m| m.contour.is_some() || m.z.iter().flatten().any(|v| v.is_nan()));
    size_for(rows, cols, legend)
}

fn size_for(rows: usize, cols: usize, legend: bool) -> (u32, u32) {
    let rows = u32::try_from(rows).unwrap_or(u32::MAX);
    let cols = u32::try_from(cols).unwrap_or(u32::MAX);
    (
        HEATMAP_PANEL_WIDTH
            .saturating_mul(cols)
            .saturating_add(COLORBAR_WIDTH),
        TITLE_HEIGHT
            .saturating_add(HEATMAP_PANEL_HEIGHT.saturating_mul(rows))
            .saturating_add(if legend { HEATMAP_LEGEND_HEIGHT } else { 0 }),
    )
}

fn check_heatmap_size(fig: &Figure, (width, height): (u32, u32)) -> Result<(), PlotError> {
    let reject = |reason: String| PlotError::InvalidSize {
        width,
        height,
        reason,
    };
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(reject(format!(
            "each side must be at most {MAX_SIDE} px (too many heat maps?)"
        )));
    }
    let (rows, cols) = grid_shape(fig.maps.len());
    let rows = u32::try_from(rows).unwrap_or(u32::MAX);
    let cols = u32::try_from(cols).unwrap_or(u32::MAX);
    let min_w = MIN_HEATMAP_PANEL_WIDTH
        .saturating_mul(cols)
        .saturating_add(COLORBAR_WIDTH);
    let legend = if fig.has_legend() {
        HEATMAP_LEGEND_HEIGHT
    } else {
        0
    };
    let min_h = TITLE_HEIGHT
        .saturating_add(MIN_HEATMAP_PANEL_HEIGHT.saturating_mul(rows))
        .saturating_add(legend);
    if width < min_w || height < min_h {
        return Err(reject(format!(
            "{} heat map(s) in {rows} row(s) of {cols} need at least {min_w}x{min_h} px",
            fig.maps.len()
        )));
    }
    Ok(())
}

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

fn draw_heatmaps<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    title: &str,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (width, height) = root.dim_in_pixel();
    let (title_area, rest) = root.split_vertically(TITLE_HEIGHT);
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
    let body_height = height - TITLE_HEIGHT;
    let (body, legend_area) = if fig.has_legend() {
        rest.split_vertically(body_height - HEATMAP_LEGEND_HEIGHT)
    } else {
        rest.split_vertically(body_height)
    };
    let (grid, bar_area) = body.split_horizontally(width - COLORBAR_WIDTH);
    let (rows, cols) = grid_shape(fig.maps.len());
    let areas = grid.split_evenly((rows, cols));

    let (zlo, zhi) = fig.z_range.unwrap_or((0.0, 1.0));
    let color_of = |v: f64| -> RGBColor {
        if v.is_nan() || fig.z_range.is_none() {
            rgb(NO_DATA_COLOR)
        } else {
            rgb(colormap((v - zlo) / (zhi - zlo)))
        }
    };

    // Pixel rows covered by the plotting areas, to align the colour bar.
    let mut plot_top = i32::MAX;
    let mut plot_bottom = i32::MIN;
    for ((map, prep), area) in fig.maps.iter().zip(&fig.prepared).zip(areas.iter()) {
        let (x0, x1) = (prep.x_edges[0], prep.x_edges[map.x.len()]);
        let (y0, y1) = (prep.y_edges[0], prep.y_edges[map.y.len()]);
        let mut builder = ChartBuilder::on(area);
        builder
            .margin_top(6)
            .margin_bottom(6)
            .margin_left(8)
            .margin_right(22)
            .x_label_area_size(48)
            .y_label_area_size(72);
        if !map.title.is_empty() {
            builder.caption(map.title.as_str(), font(20));
        }
        let mut chart = builder
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        let x_fmt = move |v: &f64| format_tick(*v, x0, x1);
        let y_fmt = move |v: &f64| format_tick(*v, y0, y1);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(map.x_label.as_str())
            .y_desc(map.y_label.as_str())
            .label_style(font(14))
            .axis_desc_style(font(16))
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .axis_style(BLACK)
            .draw()
            .map_err(draw_err)?;

        let cells = map.z.iter().enumerate().flat_map(|(j, row)| {
            row.iter().enumerate().map(move |(i, &v)| {
                Rectangle::new(
                    [
                        (prep.x_edges[i], prep.y_edges[j]),
                        (prep.x_edges[i + 1], prep.y_edges[j + 1]),
                    ],
                    color_of(v).filled(),
                )
            })
        });
        chart.draw_series(cells).map_err(draw_err)?;
        let contour_style = BLACK.stroke_width(CONTOUR_WIDTH);
        chart
            .draw_series(
                prep.contour
                    .iter()
                    .map(|path| PathElement::new(path.clone(), contour_style)),
            )
            .map_err(draw_err)?;
        // Frame around the cells.
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, y1)],
                ShapeStyle::from(BLACK),
            )))
            .map_err(draw_err)?;
        let (_, py) = chart.plotting_area().get_pixel_range();
        plot_top = plot_top.min(py.start);
        plot_bottom = plot_bottom.max(py.end);
    }

    draw_colorbar(&bar_area, fig, (plot_top, plot_bottom))?;
    if fig.has_legend() {
        draw_legend(&legend_area, fig)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Figure,
    (plot_top, plot_bottom): (i32, i32),
) -> Result<(), PlotError> {
    let (_, ay) = area.get_pixel_range();
    let margin_top = (plot_top - ay.start).max(0);
    let margin_bottom = (ay.end - plot_bottom).max(0);
    let (zlo, zhi) = fig.z_range.unwrap_or((0.0, 1.0));
    let mut chart = ChartBuilder::on(area)
        .margin_top(margin_top)
        .margin_bottom(margin_bottom)
        .margin_left(14)
        .margin_right(4)
        .right_y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, zlo..zhi)
        .map_err(draw_err)?;
    let z_fmt = move |v: &f64| format_tick(*v, zlo, zhi);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(fig.z_label.as_str())
        .label_style(font(14))
        .axis_desc_style(font(16))
        .y_labels(if fig.z_range.is_some() { 8 } else { 0 })
        .y_label_formatter(&z_fmt)
        .axis_style(BLACK)
        .draw()
        .map_err(draw_err)?;
    if fig.z_range.is_some() {
        let step = (zhi - zlo) / COLORBAR_STEPS as f64;
        chart
            .draw_series((0..COLORBAR_STEPS).map(|k| {
                let a = zlo + step * k as f64;
                let b = if k + 1 == COLORBAR_STEPS {
                    zhi
                } else {
                    a + step
                };
                let t = (k as f64 + 0.5) / COLORBAR_STEPS as f64;
                Rectangle::new([(0.0, a), (1.0, b)], rgb(colormap(t)).filled())
            }))
            .map_err(draw_err)?;
        // Contour levels inside the scale, as black marks across the bar.
        let style = BLACK.stroke_width(CONTOUR_WIDTH);
        chart
            .draw_series(
                fig.contour_levels
                    .iter()
                    .filter(|&&l| l >= zlo && l <= zhi)
                    .map(|&l| PathElement::new(vec![(0.0, l), (1.0, l)], style)),
            )
            .map_err(draw_err)?;
    } else {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, zlo), (1.0, zhi)],
                rgb(NO_DATA_COLOR).filled(),
            )))
            .map_err(draw_err)?;
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, zlo), (1.0, zhi)],
            ShapeStyle::from(BLACK),
        )))
        .map_err(draw_err)?;
    Ok(())
}

/// One entry of the bottom legend.
enum Entry<'a> {
    Contour(&'a str),
    NoData,
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), PlotError> {
    const SAMPLE: i32 = 30;
    const GAP: i32 = 8;
    const SPACING: i32 = 30;
    let style = font(15);
    let mut entries: Vec<Entry> = fig
        .contour_labels
        .iter()
        .map(|l| Entry::Contour(l))
        .collect();
    if fig.any_nan {
        entries.push(Entry::NoData);
    }
    let text_of = |e: &Entry| -> String {
        match e {
            Entry::Contour(l) => (*l).to_string(),
            Entry::NoData => "no data".to_string(),
        }
    };
    let widths = entries
        .iter()
        .map(|e| {
            area.estimate_text_size(&text_of(e), &style)
                .map(|(w, _)| w as i32)
                .map_err(draw_err)
        })
        .collect::<Result<Vec<i32>, _>>()?;
    let total: i32 = widths.iter().map(|w| w + SAMPLE + GAP).sum::<i32>()
        + SPACING * (entries.len() as i32 - 1).max(0);
    let (w, h) = area.dim_in_pixel();
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    let text_style = style.pos(Pos::new(HPos::Left, VPos::Center));
    for (e, tw) in entries.iter().zip(widths) {
        match e {
            Entry::Contour(_) => area
                .draw(&PathElement::new(
                    vec![(x, y), (x + SAMPLE, y)],
                    BLACK.stroke_width(CONTOUR_WIDTH),
                ))
                .map_err(draw_err)?,
            Entry::NoData => {
                area.draw(&Rectangle::new(
                    [(x + 6, y - 9), (x + SAMPLE - 6, y + 9)],
                    rgb(NO_DATA_COLOR).filled(),
                ))
                .map_err(draw_err)?;
                area.draw(&Rectangle::new(
                    [(x + 6, y - 9), (x + SAMPLE - 6, y + 9)],
                    ShapeStyle::from(BLACK),
                ))
                .map_err(draw_err)?;
            }
        }
        area.draw(&Text::new(
            text_of(e),
            (x + SAMPLE + GAP, y),
            text_style.clone(),
        ))
        .map_err(draw_err)?;
        x += SAMPLE + GAP + tw + SPACING;
    }
    Ok(())
}

/// Renders heat maps into an RGB buffer (3 bytes per pixel, row-major,
/// `width * height * 3` bytes), exactly as [`plot_heatmaps`] would draw them
/// into a PNG of that size ([`heatmap_figure_size`] gives the default).
pub fn render_heatmaps_rgb(
    maps: &[Heatmap],
    title: &str,
    (width, height): (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let fig = prepare_figure(maps)?;
    check_heatmap_size(&fig, (width, height))?;
    ensure_font()?;
    render_rgb(&fig, title, (width, height))
}

fn render_rgb(
    fig: &Figure,
    title: &str,
    (width, height): (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        draw_heatmaps(&root, fig, title)?;
    }
    Ok(buf)
}

/// Draws heat maps for a design-space sweep into `path` (`.svg` or `.png`).
///
/// * Panels are laid out side by side, up to [`HEATMAPS_PER_ROW`] per row
///   (more maps wrap into further rows), each with its title, axis labels
///   and ticks; the figure title is drawn above them.
/// * All panels share one colour scale, from the minimum to the maximum of
///   all finite `z` values, shown by a colour bar at the right labelled with
///   the maps' `z_label` (distinct labels are joined with `" / "`). The
///   gradient is [`colormap`] (viridis-like); NaN cells are grey
///   ([`NO_DATA_COLOR`]) and get a "no data" legend entry.
/// * Every value is a filled rectangle centred on its grid point, with edges
///   half-way between neighbouring grid values (see [`heatmap_cell_edges`]).
/// * A contour is drawn as thick black lines **along cell edges**, between
///   adjacent cells on opposite sides of the level (`z > level` against
///   `z <= level`), see [`contour_segments`]: it is a staircase on the grid,
///   not interpolated between grid values. Each distinct contour label gets
///   a legend entry below the panels, and each level is marked on the
///   colour bar.
///
/// The figure size is [`heatmap_figure_size`]. Inputs are validated first
/// (no maps, empty, non-finite or not strictly increasing axes, a `z` of the
/// wrong shape, infinite `z` values, a non-finite contour level, too many
/// maps for the maximum image size): any of these is a [`PlotError`], and
/// nothing is written.
pub fn plot_heatmaps(maps: &[Heatmap], title: &str, path: &Path) -> Result<(), PlotError> {
    let format = format_of(path)?;
    let fig = prepare_figure(maps)?;
    let size = heatmap_figure_size(maps);
    check_heatmap_size(&fig, size)?;
    ensure_font()?;
    crate::write_figure(
        path,
        format,
        size,
        |root| draw_heatmaps(root, &fig, title),
        || render_rgb(&fig, title, size),
    )
}

/// Draws the heat-map figure of [`plot_heatmaps`] as an SVG document in memory: the same
/// bytes [`plot_heatmaps`] writes to a `.svg` path, for callers that embed the figure (the
/// report) instead of reading a file back. Inputs are validated as for [`plot_heatmaps`].
pub fn render_heatmaps_svg(maps: &[Heatmap], title: &str) -> Result<String, PlotError> {
    let fig = prepare_figure(maps)?;
    let size = heatmap_figure_size(maps);
    check_heatmap_size(&fig, size)?;
    ensure_font()?;
    crate::svg_string(size, |root| draw_heatmaps(root, &fig, title))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg_set(segs: &[(Vertex, Vertex)]) -> Vec<(Vertex, Vertex)> {
        let mut s = segs.to_vec();
        s.sort();
        s
    }

    #[test]
    fn lattice_segments_and_chaining() {
        // A 2x2 block above the level in the middle of a 4x4 grid: a closed
        // square loop of 8 unit edges.
        let mut z = vec![vec![0.0; 4]; 4];
        for row in &mut z[1..3] {
            row[1] = 2.0;
            row[2] = 2.0;
        }
        let segs = lattice_segments(&z, 1.0);
        assert_eq!(segs.len(), 8);
        let paths = chain_segments(&segs);
        assert_eq!(paths.len(), 1);
        // Straight runs are merged: the four corners plus the closing point.
        assert_eq!(paths[0].len(), 5, "{paths:?}");
        assert_eq!(paths[0][0], paths[0][4], "closed loop");
        // A vertical boundary through the whole grid: one open chain.
        let z = vec![vec![0.0, 0.0, 5.0]; 3];
        let segs = lattice_segments(&z, 1.0);
        assert_eq!(
            seg_set(&segs),
            vec![((2, 0), (2, 1)), ((2, 1), (2, 2)), ((2, 2), (2, 3))]
        );
        let paths = chain_segments(&segs);
        assert_eq!(paths, vec![vec![(2, 0), (2, 3)]]);
        // Equal to the level counts as "not above".
        assert!(lattice_segments(&[vec![1.0, 1.0]], 1.0).is_empty());
        // NaN neighbours give no boundary.
        assert!(lattice_segments(&[vec![0.0, f64::NAN, 5.0]], 1.0).is_empty());
        // Checkerboard saddle: all segments are used exactly once.
        let z = vec![vec![0.0, 2.0], vec![2.0, 0.0]];
        let segs = lattice_segments(&z, 1.0);
        assert_eq!(segs.len(), 4);
        let paths = chain_segments(&segs);
        let length: usize = paths
            .iter()
            .flat_map(|p| p.windows(2))
            .map(|w| w[0].0.abs_diff(w[1].0) + w[0].1.abs_diff(w[1].1))
            .sum();
        assert_eq!(length, 4, "every unit edge drawn once");
        assert!(chain_segments(&[]).is_empty());
    }

    #[test]
    fn colormap_is_monotone_in_brightness() {
        let lum = |(r, g, b): (u8, u8, u8)| {
            0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b)
        };
        let mut prev = -1.0;
        for k in 0..=100 {
            let l = lum(colormap(k as f64 / 100.0));
            assert!(l > prev, "brightness not increasing at {k}");
            prev = l;
        }
        assert_eq!(colormap(0.0), GRADIENT[0]);
        assert_eq!(colormap(1.0), GRADIENT[8]);
        assert_eq!(colormap(-3.0), GRADIENT[0]);
        assert_eq!(colormap(7.0), GRADIENT[8]);
        assert_eq!(colormap(f64::NAN), NO_DATA_COLOR);
    }

    #[test]
    fn grid_shapes() {
        assert_eq!(grid_shape(1), (1, 1));
        assert_eq!(grid_shape(3), (1, 3));
        assert_eq!(grid_shape(4), (2, 3));
        assert_eq!(grid_shape(7), (3, 3));
    }
}
