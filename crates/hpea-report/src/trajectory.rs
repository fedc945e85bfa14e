//! The trajectory check of a scenario with a `[robot]` (`hpea check-trajectory`, and the
//! report's section on it): its files (`results.csv`, `summary.json`, the speed-scale and
//! cell figures) and its part of `report.json`. The check itself is `hpea-cell`'s.

use std::path::Path;

use hpea_cell::{CheckResult, RegionShapeKind, Row, Worst};
use hpea_iso15066::Outcome;
use hpea_plot::{Line, Marker, Outline, Panel};
use hpea_scenario::cell::CellSetup;
use hpea_scenario::Scenario;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::json;
use sha2::{Digest, Sha256};

use crate::{io, ReportError};

fn internal(e: impl std::fmt::Display) -> ReportError {
    ReportError::Internal(e.to_string())
}

/// Loads the scenario's cell and checks its motion with the lumped model; `progress` is
/// called per sample and per contact. Bad input (the URDF, the cell, the motion) is
/// [`ReportError::Input`].
pub fn run(
    scenario: &Scenario,
    trajectory: Option<&Path>,
    progress: &(dyn Fn() + Sync),
) -> Result<(CellSetup, CheckResult), ReportError> {
    run_cancellable(scenario, trajectory, progress, &|| false)
}

/// [`run`] that stops with [`ReportError::Cancelled`] once `cancel` returns true
/// ([`hpea_cell::Check::run_cancellable`]).
pub fn run_cancellable(
    scenario: &Scenario,
    trajectory: Option<&Path>,
    progress: &(dyn Fn() + Sync),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<(CellSetup, CheckResult), ReportError> {
    let input = |e: &dyn std::fmt::Display| ReportError::Input(e.to_string());
    let setup = CellSetup::load(scenario, trajectory).map_err(|e| input(&e))?;
    let result = {
        let check = setup.check(scenario).map_err(|e| input(&e))?;
        check
            .run_cancellable(
                &setup.trajectory,
                &hpea_impact::Lumped::default(),
                progress,
                cancel,
            )
            .map_err(|e| match e {
                hpea_cell::CellError::InvalidParameter(_) | hpea_cell::CellError::Robot(_) => {
                    input(&e)
                }
                hpea_cell::CellError::Cancelled => ReportError::Cancelled,
                _ => internal(e),
            })?
    };
    Ok((setup, result))
}

/// One segment or region of the check in `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryGroup {
    /// The segment's or region's name.
    pub name: String,
    /// Rows (contacts x actuators); 0: no contact reachable.
    pub rows: usize,
    /// The worst verdict (none without rows).
    #[schemars(with = "Option<String>")]
    pub verdict: Option<Outcome>,
    /// The smallest speed scale (none: a row has no passing speed, or no rows).
    pub speed_scale: Option<f64>,
    /// The worst row: time, link, region, peak force, limit and note.
    pub worst_time_s: Option<f64>,
    /// The link of the worst row.
    pub worst_link: Option<String>,
    /// The region of the worst row.
    pub worst_region: Option<String>,
    /// Its peak force, N.
    pub worst_peak_force_n: Option<f64>,
    /// Its force limit, N.
    pub worst_limit_n: Option<f64>,
    /// Its note.
    pub worst_note: Option<String>,
}

/// The trajectory check in `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryPart {
    /// The robot's name in the URDF.
    pub robot: String,
    /// The URDF as resolved, and the SHA-256 of its bytes.
    pub urdf: String,
    /// SHA-256 of the URDF file.
    pub urdf_sha256: String,
    /// Where the motion came from.
    pub trajectory: String,
    /// SHA-256 of the trajectory file (none for waypoints in the scenario, which the
    /// parameter hash covers).
    pub trajectory_sha256: Option<String>,
    /// Samples, contacts, rows.
    pub samples: usize,
    /// Contacts found.
    pub contacts: usize,
    /// Rows (contacts x actuators).
    pub rows: usize,
    /// The verdict over every row.
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// Why.
    pub note: String,
    /// The smallest speed scale of the motion.
    pub speed_scale: Option<f64>,
    /// The shortest and longest reach horizon, s.
    pub reach_horizon_s: [f64; 2],
    /// Per segment.
    pub segments: Vec<TrajectoryGroup>,
    /// Per region of the cell.
    pub regions: Vec<TrajectoryGroup>,
    /// The links whose visual geometry stood in for their collision geometry (`[robot]
    /// collision_from_visual`); absent when it was not used.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub collision_from_visual: Vec<String>,
}

fn sha256_of(path: &Path) -> Result<String, ReportError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    Ok(format!("{:x}", Sha256::digest(&bytes)))
}

fn group(rows: &[Row], name: &str, w: &Option<Worst>) -> TrajectoryGroup {
    let r = w.as_ref().map(|w| &rows[w.worst_row]);
    TrajectoryGroup {
        name: name.to_string(),
        rows: w.as_ref().map_or(0, |w| w.rows),
        verdict: w.as_ref().map(|w| w.verdict),
        speed_scale: w.as_ref().and_then(|w| w.speed_scale),
        worst_time_s: r.map(|r| r.time_s),
        worst_link: r.map(|r| r.link.clone()),
        worst_region: r.map(|r| r.region.clone()),
        worst_peak_force_n: r.and_then(|r| r.peak_force_n),
        worst_limit_n: r.and_then(|r| r.limit_n),
        worst_note: r.map(|r| r.note.clone()),
    }
}

/// The part of `report.json`.
pub fn part(setup: &CellSetup, result: &CheckResult) -> Result<TrajectoryPart, ReportError> {
    let s = &result.summary;
    let file = Path::new(&setup.trajectory_origin);
    Ok(TrajectoryPart {
        robot: setup.robot.name.clone(),
        urdf: setup.urdf_path.display().to_string(),
        urdf_sha256: sha256_of(&setup.urdf_path)?,
        trajectory: setup.trajectory_origin.clone(),
        trajectory_sha256: if file.is_file() {
            Some(sha256_of(file)?)
        } else {
            None
        },
        samples: s.samples,
        contacts: s.contacts,
        rows: s.rows,
        verdict: s.verdict,
        note: s.note.clone(),
        speed_scale: s.speed_scale,
        reach_horizon_s: s.horizon_s,
        segments: s
            .segments
            .iter()
            .map(|(n, w)| group(&result.rows, n, w))
            .collect(),
        regions: s
            .regions
            .iter()
            .map(|(n, w)| group(&result.rows, n, w))
            .collect(),
        collision_from_visual: setup.collision_from_visual.clone(),
    })
}

/// The values of one column of `results.csv`, typed.
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnValues {
    /// Numbers; `None` is an empty cell.
    Number(Vec<Option<f64>>),
    /// Counts (the sample's index).
    Count(Vec<usize>),
    /// `true` / `false`.
    Flag(Vec<bool>),
    /// Text; `""` is an empty cell.
    Text(Vec<String>),
}

impl ColumnValues {
    /// The cell of row `i` as `results.csv` writes it.
    fn cell(&self, i: usize) -> String {
        match self {
            ColumnValues::Number(v) => v[i].map_or(String::new(), |x| format!("{x}")),
            ColumnValues::Count(v) => v[i].to_string(),
            ColumnValues::Flag(v) => v[i].to_string(),
            ColumnValues::Text(v) => v[i].clone(),
        }
    }
}

/// One column of `results.csv`: its header and its values, one per row.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The header.
    pub name: String,
    /// The values, in row order.
    pub values: ColumnValues,
}

/// The columns of `results.csv` in its order (one row per sample x link x region x
/// actuator; the configuration `q1 .. qn` last): what [`results_csv`] writes and what the
/// Python bindings return.
pub fn results_columns(setup: &CellSetup, result: &CheckResult) -> Vec<Column> {
    let rows = &result.rows;
    // A NaN is no number: an empty cell (a contact the cast could not resolve has no
    // point, normal, time or speed; its row is ERROR and its note says why).
    let num = |name: &str, f: &dyn Fn(&Row) -> Option<f64>| Column {
        name: name.to_string(),
        values: ColumnValues::Number(rows.iter().map(|r| f(r).filter(|x| !x.is_nan())).collect()),
    };
    let text = |name: &str, f: &dyn Fn(&Row) -> String| Column {
        name: name.to_string(),
        values: ColumnValues::Text(rows.iter().map(f).collect()),
    };
    let mut columns = vec![
        num("time_s", &|r| Some(r.time_s)),
        Column {
            name: "sample".into(),
            values: ColumnValues::Count(rows.iter().map(|r| r.sample).collect()),
        },
        text("segment", &|r| r.segment.clone()),
        text("actuator", &|r| r.actuator.to_string()),
        text("link", &|r| r.link.clone()),
        text("region", &|r| r.region.clone()),
        text("body_region", &|r| r.body_region.to_string()),
        Column {
            name: "constrained".into(),
            values: ColumnValues::Flag(rows.iter().map(|r| r.constrained).collect()),
        },
        text("contact_type", &|r| r.contact_type.to_string()),
        num("point_x_m", &|r| Some(r.contact.point_link_m[0])),
        num("point_y_m", &|r| Some(r.contact.point_link_m[1])),
        num("point_z_m", &|r| Some(r.contact.point_link_m[2])),
        num("normal_x", &|r| Some(r.contact.normal[0])),
        num("normal_y", &|r| Some(r.contact.normal[1])),
        num("normal_z", &|r| Some(r.contact.normal[2])),
        num("touch_x_m", &|r| Some(r.contact.touch_base_m[0])),
        num("touch_y_m", &|r| Some(r.contact.touch_base_m[1])),
        num("touch_z_m", &|r| Some(r.contact.touch_base_m[2])),
        num("time_to_contact_s", &|r| Some(r.contact.time_to_contact_s)),
        num("approach_speed_m_per_s", &|r| {
            Some(r.contact.approach_speed_m_per_s)
        }),
        num("reflected_mass_kg", &|r| {
            r.contact.reflected_mass_kg.as_ref().ok().copied()
        }),
        text("driving_joint", &|r| r.contact.driving_joint.clone()),
        num("lever_arm_m", &|r| Some(r.contact.lever_arm_m)),
        num("peak_force_n", &|r| r.peak_force_n),
        num("limit_n", &|r| r.limit_n),
        num("peak_pressure_pa", &|r| r.peak_pressure_pa),
        num("pressure_limit_pa", &|r| r.pressure_limit_pa),
        text("verdict", &|r| r.verdict.to_string()),
        num("speed_scale", &|r| r.speed_scale),
        num("max_speed_m_per_s", &|r| r.max_speed_m_per_s),
        num("annex_a_max_speed_m_per_s", &|r| {
            r.annex_a_max_speed_m_per_s
        }),
        text("detector", &|r| {
            r.detector.map_or(String::new(), |d| d.name().to_string())
        }),
        num("detection_time_s", &|r| r.detection_time_s),
        num("stop_category", &|r| r.stop_category.map(f64::from)),
        num("stop_deceleration_rad_per_s2", &|r| {
            r.stop_deceleration_rad_per_s2
        }),
        text("model", &|r| r.model.to_string()),
        num("static_clamp_force_n", &|r| r.static_clamp_force_n),
        num("force_left_n", &|r| r.force_left_n),
        num("two_body_force_n", &|r| r.two_body_force_n),
        text("note", &|r| r.note.clone()),
    ];
    for j in 0..setup.robot.dof() {
        columns.push(Column {
            name: format!("q{}", j + 1),
            values: ColumnValues::Number(
                rows.iter()
                    .map(|r| Some(setup.trajectory.q[r.sample][j]))
                    .collect(),
            ),
        });
    }
    columns
}

/// `results.csv`: [`results_columns`], one row per sample x link x region x actuator.
pub fn results_csv(setup: &CellSetup, result: &CheckResult) -> Result<Vec<u8>, ReportError> {
    let columns = results_columns(setup, result);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(columns.iter().map(|c| c.name.as_str()))
        .map_err(internal)?;
    for i in 0..result.rows.len() {
        w.write_record(columns.iter().map(|c| c.values.cell(i)))
            .map_err(internal)?;
    }
    w.into_inner().map_err(internal)
}

fn worst_json(rows: &[Row], w: &Option<Worst>) -> serde_json::Value {
    match w {
        None => json!(null),
        Some(w) => {
            let r = &rows[w.worst_row];
            json!({
                "rows": w.rows,
                "verdict": w.verdict.to_string(),
                "speed_scale": w.speed_scale,
                "worst": {
                    "time_s": r.time_s,
                    "actuator": r.actuator.to_string(),
                    "link": r.link,
                    "region": r.region,
                    "body_region": r.body_region.to_string(),
                    "peak_force_n": r.peak_force_n,
                    "limit_n": r.limit_n,
                    "speed_scale": r.speed_scale,
                    "detector": r.detector.map(|d| d.name()),
                    "detection_time_s": r.detection_time_s,
                    "stop_category": r.stop_category,
                    "note": r.note,
                }
            })
        }
    }
}

/// `summary.json`.
pub fn summary_json(
    scenario: &Scenario,
    setup: &CellSetup,
    result: &CheckResult,
) -> serde_json::Value {
    let s = &result.summary;
    let stop = &setup.section.stop;
    let mut out = json!({
        "scenario": scenario.origin,
        "robot": {
            "name": setup.robot.name,
            "urdf": setup.urdf_path.display().to_string(),
            "dof": setup.robot.dof(),
            "free_joints": setup.robot.free_joints().map(|j| j.name.clone()).collect::<Vec<_>>(),
            "total_mass_kg": setup.robot.total_mass_kg(),
            "actuator_inertia": setup.section.actuator_inertia,
        },
        "trajectory": setup.trajectory_origin,
        "actuators": scenario.meta.actuators.iter().map(|a| a.to_string()).collect::<Vec<_>>(),
        "stop": {
            "category": stop.category,
            "reaction_time_s": stop.reaction_time_s,
            "braking": stop.braking,
            "reach_horizon_s": s.horizon_s,
            // What the clamped contacts' impacts react by: the robot's category and
            // reaction time, the detector of the scenario's [stop] (or, without one, the
            // momentum observer a category alone uses).
            "clamped_contacts": {
                "category": stop.category,
                "reaction_time_s": stop.reaction_time_s,
                "detector": stop
                    .impact_stop(scenario.params.stop.as_ref(), 1.0)
                    .detector()
                    .map(|d| d.name()),
                "detector_from": if scenario.params.stop.is_some() { "[stop]" } else { "robot.stop.category" },
            },
        },
        "limits": scenario.check.limits.id(),
        "samples": s.samples,
        "contacts": s.contacts,
        "rows": s.rows,
        "verdict": s.verdict.to_string(),
        "note": s.note,
        "speed_scale": s.speed_scale,
        "segments": s.segments.iter().map(|(name, w)| json!({"segment": name, "result": worst_json(&result.rows, w)})).collect::<Vec<_>>(),
        "regions": s.regions.iter().map(|(name, w)| json!({"region": name, "result": worst_json(&result.rows, w)})).collect::<Vec<_>>(),
        "files": ["results.csv", "summary.json", "speed_scale.svg", "cell.svg", "cell_3d.svg"],
    });
    // Only where it was used: the links whose visual geometry was cast.
    if !setup.collision_from_visual.is_empty() {
        out["robot"]["collision_from_visual"] = json!({
            "links": setup.collision_from_visual,
            "note": "these links have no <collision> element: their visual geometry was cast (meshes as their convex hulls), [robot] collision_from_visual = true",
        });
    }
    out
}

/// The speed scale along the trajectory (smallest over the contacts of each sample, per
/// actuator) and the reflected mass at those contacts.
pub fn speed_scale_svg(
    scenario: &Scenario,
    setup: &CellSetup,
    result: &CheckResult,
) -> Result<String, ReportError> {
    let mut scale_lines = Vec::new();
    let mut mass_lines = Vec::new();
    for &a in &scenario.meta.actuators {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let mut ms = Vec::new();
        for (k, &t) in setup.trajectory.time_s.iter().enumerate() {
            let rows: Vec<&Row> = result
                .rows
                .iter()
                .filter(|r| r.sample == k && r.actuator == a)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let s = rows
                .iter()
                .map(|r| r.speed_scale.unwrap_or(0.0))
                .fold(f64::INFINITY, f64::min);
            let m = rows
                .iter()
                .filter_map(|r| r.contact.reflected_mass_kg.as_ref().ok().copied())
                .fold(0.0, f64::max);
            xs.push(t);
            ys.push(s.min(10.0));
            ms.push(m);
        }
        if xs.is_empty() {
            continue;
        }
        scale_lines.push(Line {
            label: format!("{a}: speed scale (capped at 10)"),
            x: xs.clone(),
            y: ys,
            color: None,
            dashed: false,
        });
        mass_lines.push(Line {
            label: format!("{a}: largest reflected mass at a contact"),
            x: xs,
            y: ms,
            color: None,
            dashed: false,
        });
    }
    let t = &setup.trajectory.time_s;
    let one = Line {
        label: "speed scale 1 (as programmed)".into(),
        x: vec![t[0], t[t.len() - 1]],
        y: vec![1.0, 1.0],
        color: Some((120, 120, 120)),
        dashed: true,
    };
    if scale_lines.is_empty() {
        scale_lines.push(Line {
            label: "no contact reachable".into(),
            x: vec![t[0], t[t.len() - 1]],
            y: vec![0.0, 0.0],
            color: Some((120, 120, 120)),
            dashed: false,
        });
    }
    // The reflected mass of the last link's origin (the tool flange) along its own velocity,
    // at every moving sample: what any contact there would meet.
    let last = setup.robot.links.len() - 1;
    let origin = hpea_robot::Vector3::zeros();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (k, q) in setup.trajectory.q.iter().enumerate() {
        let Ok(c) = setup.robot.configuration(q, &result.qdot[k]) else {
            continue;
        };
        let x = c.link_pose(last).translation.vector;
        let v = c.velocity_at(last, &x);
        if v.norm() < 1e-9 {
            continue;
        }
        if let Ok(m) = c.reflected_mass(last, &origin, &hpea_robot::Unit::new_normalize(v)) {
            xs.push(t[k]);
            ys.push(m.reflected_mass_kg);
        }
    }
    if !xs.is_empty() {
        mass_lines.push(Line {
            label: format!("{} along its velocity", setup.robot.links[last].name),
            x: xs,
            y: ys,
            color: Some((60, 60, 60)),
            dashed: true,
        });
    }
    if mass_lines.is_empty() {
        mass_lines.push(Line {
            label: String::new(),
            x: vec![t[0], t[t.len() - 1]],
            y: vec![0.0, 0.0],
            color: Some((120, 120, 120)),
            dashed: false,
        });
    }
    scale_lines.push(one);
    let panels = [
        Panel {
            y_label: "speed scale (-)".into(),
            x_label: "time (s)".into(),
            lines: scale_lines,
        },
        Panel {
            y_label: "reflected mass (kg)".into(),
            x_label: "time (s)".into(),
            lines: mass_lines,
        },
    ];
    hpea_plot::render_svg(
        &panels,
        "Speed scale and reflected mass along the trajectory",
    )
    .map_err(internal)
}

/// A view of the cell: the base frame projected orthographically onto a screen with unit
/// axes `right` and `up` (orthonormal, both perpendicular to the viewing direction).
#[derive(Debug, Clone, Copy)]
struct View {
    right: [f64; 3],
    up: [f64; 3],
    title: &'static str,
    x_label: &'static str,
    y_label: &'static str,
}

impl View {
    /// From above: x right, y up.
    const TOP: View = View {
        right: [1.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
        title: "The cell from above: regions, link paths, worst contacts",
        x_label: "x (m)",
        y_label: "y (m)",
    };
    /// Isometric, seen from (-1, -1, 1) (behind the -x, -y corner, above): right
    /// `(1, -1, 0)/sqrt 2`, up `(1, 1, 2)/sqrt 6`.
    const ISOMETRIC: View = View {
        right: [
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
            0.0,
        ],
        up: [
            0.408_248_290_463_863,
            0.408_248_290_463_863,
            0.816_496_580_927_726,
        ],
        title: "The cell in 3D (isometric projection): regions, link paths, worst contacts",
        x_label: "(x - y)/sqrt 2 (m)",
        y_label: "(x + y + 2z)/sqrt 6 (m)",
    };

    fn project(&self, p: [f64; 3]) -> (f64, f64) {
        let dot = |a: [f64; 3]| a[0] * p[0] + a[1] * p[1] + a[2] * p[2];
        (dot(self.right), dot(self.up))
    }
}

/// The outline of a circle of radius `r` about the projected point `c`.
fn circle(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=32)
        .map(|i| {
            let a = i as f64 / 32.0 * std::f64::consts::TAU;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

/// The outlines of one region in `view` (a sphere projects to a circle, a capsule to its
/// two end circles joined by tangents, a box to its twelve edges).
fn region_outlines(p: &hpea_cell::RegionParams, view: &View) -> Vec<Vec<(f64, f64)>> {
    match p.shape {
        RegionShapeKind::Sphere => vec![circle(
            view.project(p.center_m.unwrap_or_default()),
            p.radius_m.unwrap_or(0.0),
        )],
        RegionShapeKind::Capsule => {
            let (a, b) = (
                view.project(p.a_m.unwrap_or_default()),
                view.project(p.b_m.unwrap_or_default()),
            );
            let r = p.radius_m.unwrap_or(0.0);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            let (nx, ny) = if len > 1e-9 {
                (-dy / len * r, dx / len * r)
            } else {
                (r, 0.0)
            };
            vec![
                vec![
                    (a.0 + nx, a.1 + ny),
                    (b.0 + nx, b.1 + ny),
                    (b.0 - nx, b.1 - ny),
                    (a.0 - nx, a.1 - ny),
                    (a.0 + nx, a.1 + ny),
                ],
                circle(a, r),
                circle(b, r),
            ]
        }
        RegionShapeKind::Box => {
            let c = p.center_m.unwrap_or_default();
            let h = p.half_extents_m.unwrap_or_default();
            let (s, co) = p.yaw_deg.unwrap_or(0.0).to_radians().sin_cos();
            let corner = |u: f64, v: f64, w: f64| {
                let (x, y, z) = (u * h[0], v * h[1], w * h[2]);
                view.project([c[0] + co * x - s * y, c[1] + s * x + co * y, c[2] + z])
            };
            let face = |w: f64| {
                [
                    (-1.0, -1.0),
                    (1.0, -1.0),
                    (1.0, 1.0),
                    (-1.0, 1.0),
                    (-1.0, -1.0),
                ]
                .iter()
                .map(|&(u, v)| corner(u, v, w))
                .collect::<Vec<_>>()
            };
            let mut out = vec![face(-1.0), face(1.0)];
            for (u, v) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                out.push(vec![corner(u, v, -1.0), corner(u, v, 1.0)]);
            }
            out
        }
    }
}

fn cell_view_svg(
    setup: &CellSetup,
    result: &CheckResult,
    view: &View,
) -> Result<String, ReportError> {
    let mut shapes = Vec::new();
    for r in &setup.cell.regions {
        let p = &r.params;
        let color = Some(if p.constrained {
            (200, 80, 60)
        } else {
            (90, 120, 200)
        });
        for (i, points) in region_outlines(p, view).into_iter().enumerate() {
            shapes.push(Outline {
                // One legend entry per region.
                label: if i == 0 {
                    format!(
                        "{} ({})",
                        p.name,
                        if p.constrained { "constrained" } else { "free" }
                    )
                } else {
                    String::new()
                },
                points,
                color,
                filled: false,
            });
        }
    }
    // The path of each link's origin: the forward kinematics once per sample, for every link.
    let mut links: Vec<usize> = setup.cell.parts.iter().map(|p| p.link).collect();
    links.dedup();
    let poses: Vec<_> = setup
        .trajectory
        .q
        .iter()
        .filter_map(|q| setup.robot.link_poses(q).ok())
        .collect();
    for l in links {
        let points: Vec<(f64, f64)> = poses
            .iter()
            .map(|p| {
                let t = p[l].translation.vector;
                view.project([t.x, t.y, t.z])
            })
            .collect();
        if points.len() >= 2 {
            shapes.push(Outline {
                label: format!("path of {}", setup.robot.links[l].name),
                points,
                color: None,
                filled: false,
            });
        }
    }
    let markers: Vec<Marker> = result
        .summary
        .regions
        .iter()
        .filter_map(|(name, w)| w.as_ref().map(|w| (name, &result.rows[w.worst_row])))
        // A worst row without a touch point (an unresolved cast) has no place to mark.
        .filter(|(_, r)| r.contact.touch_base_m.iter().all(|x| x.is_finite()))
        .map(|(name, r)| {
            let (x, y) = view.project(r.contact.touch_base_m);
            Marker {
                label: format!("worst on {name}: {}", r.verdict),
                x,
                y,
            }
        })
        .collect();
    hpea_plot::render_outlines_svg(&shapes, &markers, view.title, view.x_label, view.y_label)
        .map_err(internal)
}

/// A top view (x-y) of the cell: the regions, the path of each link with collision
/// geometry, the worst contact of each region marked (where the touch happens).
pub fn cell_svg(setup: &CellSetup, result: &CheckResult) -> Result<String, ReportError> {
    cell_view_svg(setup, result, &View::TOP)
}

/// The same in an isometric (3D-projected) view from above the `-x, -y` corner.
pub fn cell_3d_svg(setup: &CellSetup, result: &CheckResult) -> Result<String, ReportError> {
    cell_view_svg(setup, result, &View::ISOMETRIC)
}

/// Writes the five files into `out` (created if needed); nothing is written unless all
/// five were rendered.
pub fn write_outputs(
    scenario: &Scenario,
    setup: &CellSetup,
    result: &CheckResult,
    out: &Path,
) -> Result<Vec<&'static str>, ReportError> {
    let csv = results_csv(setup, result)?;
    let summary =
        serde_json::to_string_pretty(&summary_json(scenario, setup, result)).map_err(internal)?;
    let scale = speed_scale_svg(scenario, setup, result)?;
    let cell = cell_svg(setup, result)?;
    let cell_3d = cell_3d_svg(setup, result)?;
    std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
    let files: [(&'static str, &[u8]); 5] = [
        ("results.csv", &csv),
        ("speed_scale.svg", scale.as_bytes()),
        ("cell.svg", cell.as_bytes()),
        ("cell_3d.svg", cell_3d.as_bytes()),
        ("summary.json", summary.as_bytes()),
    ];
    for (name, bytes) in files {
        let path = out.join(name);
        std::fs::write(&path, bytes).map_err(|e| io(&path, e))?;
    }
    Ok(files.iter().map(|f| f.0).collect())
}
