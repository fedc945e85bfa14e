//! The Fig. 7-style impact figure: force and arm position against time for each actuator.

use std::path::Path;

use crate::*;

/// One actuator's time trace for a Fig. 7-style plot. SI units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImpactSeries {
    /// "electric" | "pneumatic" | "hybrid" or anything (colour is chosen
    /// from it, case-insensitively).
    pub label: String,
    /// Time \[s\].
    pub time_s: Vec<f64>,
    /// Impact force F_i \[N\].
    pub impact_force_n: Vec<f64>,
    /// x_r: arm position at the impact point relative to the head surface
    /// (positive = into the head) \[m\].
    pub arm_position_m: Vec<f64>,
    /// x_d: desired position \[m\].
    pub desired_position_m: Vec<f64>,
    /// x_p: piston position for pneumatic/hybrid actuators \[m\]. Validated
    /// (length, finiteness) but not drawn in the Fig. 7 layout.
    pub piston_position_m: Option<Vec<f64>>,
}

pub(crate) fn validate_series(series: &[ImpactSeries]) -> Result<(), PlotError> {
    if series.is_empty() {
        return Err(PlotError::EmptyInput {
            what: "no impact series".into(),
        });
    }
    for (i, s) in series.iter().enumerate() {
        let name = format!("series {i} ('{}')", s.label);
        let n = s.time_s.len();
        if n == 0 {
            return Err(PlotError::EmptyInput {
                what: format!("{name} has no samples"),
            });
        }
        check_len(&name, "impact_force_n", n, &s.impact_force_n)?;
        check_len(&name, "arm_position_m", n, &s.arm_position_m)?;
        check_len(&name, "desired_position_m", n, &s.desired_position_m)?;
        if let Some(p) = &s.piston_position_m {
            check_len(&name, "piston_position_m", n, p)?;
        }
        check_finite(&name, "time_s", &s.time_s)?;
        check_finite(&name, "impact_force_n", &s.impact_force_n)?;
        check_finite(&name, "arm_position_m", &s.arm_position_m)?;
        check_finite(&name, "desired_position_m", &s.desired_position_m)?;
        if let Some(p) = &s.piston_position_m {
            check_finite(&name, "piston_position_m", p)?;
        }
    }
    Ok(())
}

/// Builds the two Fig. 7 panels from impact series (after validating them):
/// top, impact force F_i \[N\] against time \[ms\]; bottom, arm position x_r \[mm\]
/// (solid) and desired position x_d \[mm\] (lighter, dashed) against time \[ms\].
///
/// Series whose time vector and x_d are identical share one x_d line
/// (labelled `"x_d (all)"` in grey when every series shares it, or
/// `"a/b x_d"` for a subset).
pub fn impact_panels(series: &[ImpactSeries]) -> Result<Vec<Panel>, PlotError> {
    validate_series(series)?;
    let mut other = 0usize;
    let colors: Vec<(u8, u8, u8)> = series
        .iter()
        .map(|s| {
            let known = matches!(
                s.label.trim().to_ascii_lowercase().as_str(),
                "hybrid" | "pneumatic" | "electric"
            );
            let c = series_color(&s.label, other);
            if !known {
                other += 1;
            }
            c
        })
        .collect();
    let scale = |v: &[f64], k: f64| v.iter().map(|x| x * k).collect::<Vec<f64>>();

    let force_lines = series
        .iter()
        .zip(&colors)
        .map(|(s, &c)| Line {
            label: s.label.clone(),
            x: scale(&s.time_s, 1e3),
            y: s.impact_force_n.clone(),
            color: Some(c),
            dashed: false,
        })
        .collect();

    let mut pos_lines = Vec::with_capacity(series.len() * 2);
    for (s, &c) in series.iter().zip(&colors) {
        pos_lines.push(Line {
            label: format!("{} x_r", s.label),
            x: scale(&s.time_s, 1e3),
            y: scale(&s.arm_position_m, 1e3),
            color: Some(c),
            dashed: false,
        });
    }
    // Series that share the same desired trajectory (same time vector and
    // x_d) get a single dashed x_d line, so identical references do not hide
    // each other behind the last one drawn.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, s) in series.iter().enumerate() {
        let same = groups.iter_mut().find(|g| {
            let first = &series[g[0]];
            first.time_s == s.time_s && first.desired_position_m == s.desired_position_m
        });
        match same {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    for group in &groups {
        let first = &series[group[0]];
        let (label, color) = if group.len() == 1 {
            (
                format!("{} x_d", first.label),
                lighten(colors[group[0]], 0.5),
            )
        } else if group.len() == series.len() {
            ("x_d (all)".to_string(), (128, 128, 128))
        } else {
            let names: Vec<&str> = group.iter().map(|&i| series[i].label.as_str()).collect();
            (
                format!("{} x_d", names.join("/")),
                lighten(colors[group[0]], 0.5),
            )
        };
        pos_lines.push(Line {
            label,
            x: scale(&first.time_s, 1e3),
            y: scale(&first.desired_position_m, 1e3),
            color: Some(color),
            dashed: true,
        });
    }

    Ok(vec![
        Panel {
            y_label: "impact force F_i [N]".into(),
            x_label: "time [ms]".into(),
            lines: force_lines,
        },
        Panel {
            y_label: "arm position x_r [mm]".into(),
            x_label: "time [ms]".into(),
            lines: pos_lines,
        },
    ])
}

/// Draws a Fig. 7-style impact plot into `path` (`.svg` or `.png`, 1000x800
/// px): impact force against time on top, arm position x_r (solid) and
/// desired position x_d (lighter, dashed) against time below, one colour per
/// series (hybrid black, pneumatic red, electric green, others distinct).
pub fn plot_impact(series: &[ImpactSeries], title: &str, path: &Path) -> Result<(), PlotError> {
    format_of(path)?;
    let panels = impact_panels(series)?;
    plot_lines(&panels, title, path)
}
