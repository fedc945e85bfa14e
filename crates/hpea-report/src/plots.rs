//! The report's figures, also written by `hpea sweep`: the Fig. 7-style impact plot, heat
//! maps of the peak force over speed x contact distance with the limit contour, and the
//! fastest passing grid speed along the arm.

use std::collections::BTreeMap;
use std::path::Path;

use hpea_impact::ImpactResult;
use hpea_plot::ImpactSeries;
use hpea_scenario::Scenario;
use hpea_sweep::{PointResult, SweepSpec};

use crate::ReportError;

/// The most contact distances at which [`sweep_plots`] draws the largest permissible speed
/// along the arm (`max_speed_along_arm.svg`). Each is a full search
/// ([`hpea_sweep::max_speed`]: a scan from 0.005 m/s up to the first non-pass, hundreds of
/// impacts, the slow ones the longest-running) per actuator, so that on a fine grid the one
/// figure cost far more than the sweep itself (316 distances of the electric arm: 20 s
/// against the sweep's 1.5 s on one core). Up to this many every distance is drawn; beyond,
/// this many, evenly spread over the sorted distances with both ends included
/// ([`max_speed_plot_distances`]), and the caption says so. The verdicts of the sweep are
/// not affected: they are its rows.
pub const MAX_SPEED_PLOT_DISTANCES: usize = 21;

/// The distances of `sorted` (ascending, distinct) at which the largest permissible speed
/// is drawn: all of them up to [`MAX_SPEED_PLOT_DISTANCES`], else that many at the indices
/// `round(k (n - 1) / (N - 1))`, `k = 0..N` (distinct, the first and the last included).
pub fn max_speed_plot_distances(sorted: &[f64]) -> Vec<f64> {
    let (n, m) = (sorted.len(), MAX_SPEED_PLOT_DISTANCES);
    if n <= m {
        return sorted.to_vec();
    }
    (0..m)
        .map(|k| sorted[(k * (n - 1) + (m - 1) / 2) / (m - 1)])
        .collect()
}

/// One figure of [`sweep_plots`]: where it was written, what it shows, and the SVG itself
/// (the bytes of the file), so that the report embeds it without reading the file back.
#[derive(Debug, Clone)]
pub struct SweepFigure {
    /// The figure's id in the report (`fig-...`).
    pub id: String,
    /// The file name under the output directory.
    pub file: String,
    /// The figure's title.
    pub title: String,
    /// The caption: what is drawn, with units.
    pub caption: String,
    /// The SVG document written to `file`.
    pub svg: String,
}

/// Writes `svg` to `path`.
fn write_svg(path: &Path, svg: &str) -> Result<(), ReportError> {
    std::fs::write(path, svg).map_err(|e| ReportError::Io {
        path: path.display().to_string(),
        source: e.into(),
    })
}

fn plot_err(p: &Path, e: hpea_plot::PlotError) -> ReportError {
    ReportError::Io {
        path: p.display().to_string(),
        source: format!("cannot plot: {e}").into(),
    }
}

/// The Fig. 7-style plot of the impacts' traces (runs without a trace are left out).
pub fn impact_plot<'a>(
    scenario: &Scenario,
    impacts: impl IntoIterator<Item = &'a ImpactResult>,
    path: &Path,
) -> Result<(), ReportError> {
    let (series, title) = impact_figure(scenario, impacts);
    hpea_plot::plot_impact(&series, &title, path).map_err(|e| plot_err(path, e))
}

/// The same figure as [`impact_plot`] as an SVG document in memory (`path` names it in
/// errors only).
pub fn impact_svg<'a>(
    scenario: &Scenario,
    impacts: impl IntoIterator<Item = &'a ImpactResult>,
    path: &Path,
) -> Result<String, ReportError> {
    let (series, title) = impact_figure(scenario, impacts);
    hpea_plot::impact_panels(&series)
        .and_then(|panels| hpea_plot::render_svg(&panels, &title))
        .map_err(|e| plot_err(path, e))
}

fn impact_figure<'a>(
    scenario: &Scenario,
    impacts: impl IntoIterator<Item = &'a ImpactResult>,
) -> (Vec<ImpactSeries>, String) {
    let series: Vec<ImpactSeries> = impacts
        .into_iter()
        .filter_map(|r| {
            let tr = r.trace.as_ref()?;
            Some(ImpactSeries {
                label: r.actuator.name().to_string(),
                time_s: tr.time_s.clone(),
                impact_force_n: tr.impact_force_n.clone(),
                arm_position_m: tr.arm_position_m.clone(),
                desired_position_m: tr.desired_position_m.clone(),
                piston_position_m: (!tr.piston_position_m.is_empty())
                    .then(|| tr.piston_position_m.clone()),
            })
        })
        .collect();
    let s = &scenario.params.simulation;
    let title = format!(
        "Constrained head impact at {} m/s, d_i = {} m ({})",
        s.speed_m_per_s, s.contact_distance_m, scenario.meta.name
    );
    (series, title)
}

/// Heat maps of the peak force over speed x contact distance per actuator (the worst over
/// payloads and regions) with the smallest applicable limit as contour, and the fastest
/// grid speed along the arm below which every point passes. Reads `out/results.csv`;
/// returns (figure id, file, title, caption) of each plot written.
pub fn sweep_plots(
    spec: &SweepSpec,
    out: &Path,
    sim: &dyn hpea_sweep::Simulator,
) -> Result<Vec<SweepFigure>, ReportError> {
    let path = out.join("results.csv");
    let mut reader = csv::Reader::from_path(&path).map_err(|e| ReportError::Io {
        path: path.display().to_string(),
        source: e.into(),
    })?;
    // (actuator, distance bits, speed bits) -> (max peak, min limit, all pass)
    let mut grid: BTreeMap<(String, u64, u64), (f64, f64, bool)> = BTreeMap::new();
    for row in reader.deserialize::<PointResult>() {
        let r = row.map_err(|e| ReportError::Io {
            path: path.display().to_string(),
            source: e.into(),
        })?;
        let e = grid
            .entry((
                r.actuator.name().to_string(),
                r.contact_distance_m.to_bits(),
                r.speed_m_per_s.to_bits(),
            ))
            .or_insert((f64::NAN, f64::INFINITY, true));
        if let Some(f) = r.peak_force_n {
            e.0 = if e.0.is_nan() { f } else { e.0.max(f) };
        }
        e.1 = e.1.min(r.limit_n.unwrap_or(0.0));
        e.2 &= r.verdict.is_pass();
    }
    let mut speeds: Vec<f64> = spec.speeds_m_per_s.clone();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut dists: Vec<f64> = spec
        .contact_points
        .iter()
        .map(|c| c.contact_distance_m)
        .collect();
    dists.sort_by(f64::total_cmp);
    dists.dedup();
    let passes = |a: &str, d: f64, v: f64| {
        grid.get(&(a.to_string(), d.to_bits(), v.to_bits()))
            .is_some_and(|c| c.2)
    };
    let mut maps = Vec::new();
    let mut lines = Vec::new();
    for a in &spec.actuators {
        let name = a.name();
        let mut z = Vec::new();
        let mut limit = f64::INFINITY;
        let mut best = Vec::new();
        for &d in &dists {
            let mut row = Vec::new();
            for &v in &speeds {
                let cell = grid.get(&(name.to_string(), d.to_bits(), v.to_bits()));
                row.push(cell.map_or(f64::NAN, |c| c.0));
                if let Some(c) = cell {
                    limit = limit.min(c.1);
                }
            }
            // The fastest grid speed at which this and every slower speed passes.
            let fastest = speeds
                .iter()
                .take_while(|&&v| passes(name, d, v))
                .last()
                .copied()
                .unwrap_or(0.0);
            z.push(row);
            best.push(fastest);
        }
        let contour = (limit.is_finite() && limit > 0.0)
            .then(|| (limit, format!("ISO/TS 15066 limit {limit} N")));
        maps.push(hpea_plot::Heatmap {
            title: name.to_string(),
            x_label: "speed [m/s]".into(),
            y_label: "contact distance [m]".into(),
            z_label: "peak force [N]".into(),
            x: speeds.clone(),
            y: dists.clone(),
            z,
            contour,
        });
        lines.push(hpea_plot::Line {
            label: name.to_string(),
            x: dists.clone(),
            y: best,
            color: Some(hpea_plot::series_color(name, lines.len())),
            dashed: false,
        });
    }
    let mut written = Vec::new();
    let p = out.join("peak_force.svg");
    let svg =
        hpea_plot::render_heatmaps_svg(&maps, "Peak impact force over speed and contact distance")
            .map_err(|e| plot_err(&p, e))?;
    write_svg(&p, &svg)?;
    written.push(SweepFigure {
        id: "fig-heatmap".to_string(),
        file: "peak_force.svg".to_string(),
        title: "Peak force over speed and contact distance".to_string(),
        caption: "Largest simulated peak force [N] over the payloads and body regions of the sweep, per actuator, against approach speed [m/s] and contact distance [m]; the black line is the smallest ISO/TS 15066 force limit that applies (drawn on cell edges).".to_string(),
        svg,
    });
    if dists.len() > 1 {
        let p = out.join("max_passing_speed.svg");
        let panel = hpea_plot::Panel {
            y_label: "fastest passing grid speed [m/s]".into(),
            x_label: "contact distance [m]".into(),
            lines,
        };
        let svg = hpea_plot::render_svg(
            &[panel],
            "Fastest speed on the grid that passes at every slower speed",
        )
        .map_err(|e| plot_err(&p, e))?;
        write_svg(&p, &svg)?;
        written.push(SweepFigure {
            id: "fig-grid-speed".to_string(),
            file: "max_passing_speed.svg".to_string(),
            title: "Passing speeds on the sweep grid".to_string(),
            caption: "For each contact distance [m], the fastest grid speed [m/s] up to which every point of the sweep passes, per actuator (0: none passes).".to_string(),
            svg,
        });
        // The largest permissible speed along the arm (scan, then bisection), beside the
        // ISO/TS 15066 Annex A speed (the region's spring alone), for the
        // first contact point's region and the first payload, at up to
        // MAX_SPEED_PLOT_DISTANCES of the sweep's distances.
        let first = &spec.contact_points[0];
        let n_dists = dists.len();
        let plot_dists = max_speed_plot_distances(&dists);
        let dists = &plot_dists;
        let mut curves = Vec::new();
        for a in &spec.actuators {
            let mut probe = spec.clone();
            probe.contact_points = dists
                .iter()
                .map(|&d| hpea_sweep::ContactPoint {
                    label: format!("d={d}"),
                    contact_distance_m: d,
                    ..first.clone()
                })
                .collect();
            let (mut sim_v, mut annex) = (Vec::new(), Vec::new());
            for i in 0..dists.len() {
                // A point where the model does not apply (an ERROR row of the sweep) has no
                // speed to plot; it must not stop the plot of the others.
                let m = hpea_sweep::max_speed(
                    &probe,
                    *a,
                    i,
                    spec.payloads_kg[0],
                    sim,
                    &hpea_sweep::SpeedSearch::MAX_SPEED,
                )
                .ok();
                sim_v.push(
                    m.as_ref()
                        .and_then(|m| m.max_speed_m_per_s)
                        .unwrap_or(f64::NAN),
                );
                annex.push(
                    m.as_ref()
                        .and_then(|m| m.annex_a_max_speed_m_per_s)
                        .unwrap_or(f64::NAN),
                );
            }
            let color = hpea_plot::series_color(a.name(), curves.len());
            // Unresolved points (NaN) are left out of the line.
            let keep = |y: &[f64]| -> (Vec<f64>, Vec<f64>) {
                dists
                    .iter()
                    .zip(y)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(d, v)| (*d, *v))
                    .unzip()
            };
            let (x1, y1) = keep(&sim_v);
            let (x2, y2) = keep(&annex);
            if !x1.is_empty() {
                curves.push(hpea_plot::Line {
                    label: format!("{} simulated", a.name()),
                    x: x1,
                    y: y1,
                    color: Some(color),
                    dashed: false,
                });
            }
            if !x2.is_empty() {
                curves.push(hpea_plot::Line {
                    label: format!("{} ISO/TS 15066 Annex A (region spring)", a.name()),
                    x: x2,
                    y: y2,
                    color: Some(color),
                    dashed: true,
                });
            }
        }
        if !curves.is_empty() {
            let p = out.join("max_speed_along_arm.svg");
            let panel = hpea_plot::Panel {
                y_label: "largest permissible speed [m/s]".into(),
                x_label: "contact distance [m]".into(),
                lines: curves,
            };
            let svg = hpea_plot::render_svg(
                &[panel],
                &format!(
                    "Largest permissible speed along the arm ({}, {})",
                    first.body_region,
                    first.contact_type()
                ),
            )
            .map_err(|e| plot_err(&p, e))?;
            write_svg(&p, &svg)?;
            written.push(SweepFigure {
                id: "fig-speed".to_string(),
                file: "max_speed_along_arm.svg".to_string(),
                title: "Largest permissible speed along the arm".to_string(),
                caption: format!(
                    "Largest permissible speed [m/s] simulated ({}; solid) and the ISO/TS 15066 Annex A speed F/sqrt(mu k) with the region's Table A.3 spring and the same reflected mass (dashed) against contact distance [m], per actuator, for {} ({}) and {} kg payload, at {}; distances where no speed is resolved are left out. The two-body speed with the cover spring in series is in the summary table, not drawn.",
                    hpea_sweep::SpeedSearch::MAX_SPEED.describe(),
                    first.body_region,
                    first.contact_type(),
                    spec.payloads_kg[0],
                    if dists.len() == n_dists {
                        format!("each of the sweep's {n_dists} contact distances")
                    } else {
                        format!(
                            "{} of the sweep's {n_dists} contact distances (evenly spread over them, both ends included; hpea max-speed gives any other)",
                            dists.len()
                        )
                    }
                ),
                svg,
            });
        }
    }
    Ok(written)
}

/// Angle and error of tracking runs (Figs. 9-13 style), written to `path`; the SVG
/// document written is returned.
pub fn tracking_plot(
    kind: hpea_control::trajectory::TrajectoryKind,
    results: &[hpea_control::TrackingResult],
    path: &Path,
) -> Result<String, ReportError> {
    let mut angle = Vec::new();
    let mut error = Vec::new();
    for r in results {
        let Some(tr) = &r.trace else { continue };
        let name = r.actuator.name();
        let color = if name == "hybrid" {
            (0, 0, 0)
        } else {
            (200, 30, 30)
        };
        if angle.is_empty() {
            angle.push(hpea_plot::Line {
                label: "desired".into(),
                x: tr.time_s.clone(),
                y: tr
                    .desired_angle_rad
                    .iter()
                    .map(|a| a.to_degrees())
                    .collect(),
                color: Some((120, 120, 120)),
                dashed: true,
            });
        }
        angle.push(hpea_plot::Line {
            label: format!("{name} (encoder)"),
            x: tr.time_s.clone(),
            y: tr.sensed_angle_rad.iter().map(|a| a.to_degrees()).collect(),
            color: Some(color),
            dashed: false,
        });
        error.push(hpea_plot::Line {
            label: format!("{name}: RMSE {:.4} deg", r.rmse_deg),
            x: tr.time_s.clone(),
            y: tr
                .sensed_angle_rad
                .iter()
                .zip(&tr.desired_angle_rad)
                .map(|(a, d)| (a - d).to_degrees())
                .collect(),
            color: Some(color),
            dashed: false,
        });
    }
    let panels = [
        hpea_plot::Panel {
            y_label: "angle [deg]".into(),
            x_label: "time [s]".into(),
            lines: angle,
        },
        hpea_plot::Panel {
            y_label: "error [deg]".into(),
            x_label: "time [s]".into(),
            lines: error,
        },
    ];
    let svg = hpea_plot::render_svg(&panels, &format!("Tracking {}", kind.name()))
        .map_err(|e| plot_err(path, e))?;
    write_svg(path, &svg)?;
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::{max_speed_plot_distances, MAX_SPEED_PLOT_DISTANCES};

    /// Up to the cap every distance is drawn; beyond it exactly the cap, distinct and
    /// ascending, the first and the last distance included, spread evenly (no gap more
    /// than one index wider than another).
    #[test]
    fn the_max_speed_plot_takes_every_distance_up_to_the_cap_and_spreads_the_cap_beyond() {
        for n in 1..=MAX_SPEED_PLOT_DISTANCES {
            let d: Vec<f64> = (0..n).map(|i| 0.3 + 0.01 * i as f64).collect();
            assert_eq!(max_speed_plot_distances(&d), d, "n = {n}");
        }
        for n in (MAX_SPEED_PLOT_DISTANCES + 1)..2000 {
            let d: Vec<f64> = (0..n).map(|i| 0.3 + 1e-4 * i as f64).collect();
            let picked = max_speed_plot_distances(&d);
            assert_eq!(picked.len(), MAX_SPEED_PLOT_DISTANCES, "n = {n}");
            assert_eq!(picked[0], d[0]);
            assert_eq!(*picked.last().unwrap(), d[n - 1], "n = {n}");
            let idx: Vec<usize> = picked
                .iter()
                .map(|p| d.iter().position(|x| x == p).unwrap())
                .collect();
            let gaps: Vec<usize> = idx.windows(2).map(|w| w[1] - w[0]).collect();
            assert!(gaps.iter().all(|&g| g >= 1), "n = {n}: {idx:?}");
            let (lo, hi) = (gaps.iter().min().unwrap(), gaps.iter().max().unwrap());
            assert!(hi - lo <= 1, "n = {n}: uneven {idx:?}");
        }
    }
}
