//! The cell's parameters as a scenario states them: the robot's covers, its stop behaviour,
//! the person's body regions (or a posture that places them), and the check's options.
//! Every field is SI with its unit in the name; unknown fields are rejected.

use hpea_iso15066::BodyRegion;
use serde::{Deserialize, Serialize};

use crate::error::CellError;
use hpea_impact::ProtectiveStopParams;

/// The deceleration that stands for an immediate stop (a stopping time or distance of zero):
/// 1e9 rad/s^2, at rest within the first controller sample of the stop.
pub const IMMEDIATE_STOP_DECELERATION_RAD_PER_S2: f64 = 1e9;

/// The soft cover of one link (or of every link without its own: `link = "*"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoverParams {
    /// The link's name as in the URDF, or `*` for every link with collision geometry and no
    /// cover of its own.
    pub link: String,
    /// Thickness: the collision shapes are inflated by it (a rounded offset surface), m.
    pub thickness_m: f64,
    /// The cover's contact stiffness `K_c` (eq. 40), N/m.
    pub stiffness_n_per_m: f64,
    /// The outer radius of curvature at a contact for the Hertz pressure (replaces the
    /// radius of the scenario's `[contact_surface]`), m; none: the scenario's surface.
    #[serde(default)]
    pub contact_radius_m: Option<f64>,
}

/// A manufacturer's stopping table of one joint (e.g. the stopping time and distance graphs
/// of a robot's user manual, read at the cell's payload and extension): the stopping time or
/// the stopping distance against the joint speed at the stop request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoppingTable {
    /// The free joint, by its URDF name.
    pub joint: String,
    /// Joint speeds, strictly increasing, >= 0, rad/s (m/s for a prismatic joint).
    pub speed_rad_per_s: Vec<f64>,
    /// Stopping times at those speeds, s (exactly one of the two columns).
    #[serde(default)]
    pub stopping_time_s: Option<Vec<f64>>,
    /// Stopping distances at those speeds, rad (m); the time is `2 s / w`, constant
    /// deceleration from `w` to rest.
    #[serde(default)]
    pub stopping_distance_rad: Option<Vec<f64>>,
}

impl StoppingTable {
    /// The stopping time at joint speed `w` (>= 0): linear between the table's speeds; below
    /// the first, the first speed's (stopping times grow with speed, so this over-states
    /// them); above the last, the last time scaled by `w / w_last` (constant deceleration),
    /// never below the last.
    pub fn time_at(&self, w: f64) -> f64 {
        let v = &self.speed_rad_per_s;
        let times: Vec<f64> = match (&self.stopping_time_s, &self.stopping_distance_rad) {
            (Some(t), _) => t.clone(),
            (None, Some(d)) => v
                .iter()
                .zip(d)
                .map(|(w, s)| if *w > 0.0 { 2.0 * s / w } else { 0.0 })
                .collect(),
            (None, None) => return 0.0,
        };
        let n = v.len();
        if w <= v[0] {
            return times[0];
        }
        for k in 1..n {
            if w <= v[k] {
                let s = (w - v[k - 1]) / (v[k] - v[k - 1]);
                return times[k - 1] + s * (times[k] - times[k - 1]);
            }
        }
        let last = times[n - 1];
        if v[n - 1] > 0.0 {
            (last * w / v[n - 1]).max(last)
        } else {
            last
        }
    }
}

/// How the robot brakes once a stop is asked for: exactly one of the three.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakingParams {
    /// A constant deceleration of every free joint (one value for all, or one per free joint
    /// in URDF order), rad/s^2 (m/s^2 for a prismatic joint): the stopping time at a sample
    /// is `max_i |qdot_i| / a_i`.
    #[serde(default)]
    pub deceleration_rad_per_s2: Option<Vec<f64>>,
    /// The manufacturer's stopping time, s (the worst over the joints, for the payload and
    /// speed of the cell, as published e.g. in the robot's stopping-time tables).
    #[serde(default)]
    pub stopping_time_s: Option<f64>,
    /// Stopping tables, one per free joint: the stopping time at a sample is the largest of
    /// the joints' at their speeds.
    #[serde(default)]
    pub table: Option<Vec<StoppingTable>>,
}

/// The robot's stop behaviour: what bounds how far it can still move once a person is in
/// the way (the reach horizon of the shape cast, [`StopParams::horizon_s`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopParams {
    /// The stop category (IEC 60204-1): the reaction of the impact model on a clamped
    /// contact ([`StopParams::impact_stop`]).
    pub category: u8,
    /// Time from the stop request until braking starts, s: the reach horizon's, and the
    /// clamped contact's from detection until the stop takes effect.
    pub reaction_time_s: f64,
    /// The braking.
    pub braking: BrakingParams,
}

fn validate_tables(tables: &[StoppingTable], free: &[String]) -> Result<(), CellError> {
    for (i, t) in tables.iter().enumerate() {
        let f = |n: &str| format!("robot.stop.braking.table[{i}].{n}");
        if !free.contains(&t.joint) {
            return Err(CellError::invalid(
                f("joint"),
                t.joint.as_str(),
                &format!("a free joint of the robot ({})", free.join(", ")),
            ));
        }
        if tables[..i].iter().any(|o| o.joint == t.joint) {
            return Err(CellError::invalid(
                f("joint"),
                t.joint.as_str(),
                "each joint once",
            ));
        }
        let v = &t.speed_rad_per_s;
        if v.is_empty()
            || v.iter().any(|x| !x.is_finite() || *x < 0.0)
            || v.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(CellError::invalid(
                f("speed_rad_per_s"),
                format!("{v:?}"),
                "finite speeds >= 0, strictly increasing, at least one",
            ));
        }
        let (name, col) = match (&t.stopping_time_s, &t.stopping_distance_rad) {
            (Some(c), None) => ("stopping_time_s", c),
            (None, Some(c)) => ("stopping_distance_rad", c),
            _ => {
                return Err(CellError::invalid(
                    f("stopping_time_s"),
                    "both or neither",
                    "exactly one of stopping_time_s and stopping_distance_rad",
                ))
            }
        };
        if col.len() != v.len() || col.iter().any(|x| !x.is_finite() || *x < 0.0 || *x > 100.0) {
            return Err(CellError::invalid(
                f(name),
                format!("{col:?}"),
                &format!("{} finite values in [0, 100], one per speed", v.len()),
            ));
        }
    }
    if let Some(j) = free.iter().find(|j| !tables.iter().any(|t| &t.joint == *j)) {
        return Err(CellError::invalid(
            "robot.stop.braking.table",
            format!("no entry for `{j}`"),
            "one table per free joint (where a manufacturer publishes only the main axes, give the wrists the nearest axis's table)",
        ));
    }
    Ok(())
}

impl StopParams {
    /// Checks every value; `free` are the robot's free joints in URDF order.
    pub fn validate(&self, free: &[String]) -> Result<(), CellError> {
        let dof = free.len();
        self.stop_category()?;
        hpea_fmt::within(
            "robot.stop.reaction_time_s",
            self.reaction_time_s,
            0.0,
            10.0,
        )?;
        let b = &self.braking;
        match (&b.deceleration_rad_per_s2, b.stopping_time_s, &b.table) {
            (None, None, Some(tables)) => validate_tables(tables, free),
            (Some(a), None, None) => {
                if a.len() != 1 && a.len() != dof {
                    return Err(CellError::invalid(
                        "robot.stop.braking.deceleration_rad_per_s2",
                        format!("{} values", a.len()),
                        &format!("one value, or one per free joint ({dof})"),
                    ));
                }
                for &x in a {
                    if !(x.is_finite() && x > 0.0) {
                        return Err(CellError::invalid(
                            "robot.stop.braking.deceleration_rad_per_s2",
                            x,
                            "finite decelerations > 0",
                        ));
                    }
                }
                Ok(())
            }
            (None, Some(t), None) => {
                hpea_fmt::within("robot.stop.braking.stopping_time_s", t, 0.0, 10.0)?;
                Ok(())
            }
            _ => Err(CellError::invalid(
                "robot.stop.braking",
                "none or more than one",
                "exactly one of deceleration_rad_per_s2, stopping_time_s and table",
            )),
        }
    }

    /// The stop category as the impact model's type ([`hpea_impact::StopCategory`], the one
    /// IEC 60204-1 category of both models): `robot.stop.category` must be 0, 1 or 2.
    pub fn stop_category(&self) -> Result<hpea_impact::StopCategory, CellError> {
        hpea_impact::StopCategory::try_from(self.category).map_err(|_| {
            CellError::invalid(
                "robot.stop.category",
                self.category,
                "0, 1 or 2 (IEC 60204-1)",
            )
        })
    }

    /// The deceleration of a clamped contact's stop of category 1 or 2 on its driving joint,
    /// the free joint `joint` (index in URDF order, among `free`) moving at `w` (rad/s, its
    /// speed at the sample) when the stop is asked for, rad/s^2:
    ///
    /// * `braking.deceleration_rad_per_s2`: the joint's (or the one value for all);
    /// * `braking.stopping_time_s` `T`, or a stopping-time table (the joint's `T` at `w`):
    ///   `w / (2 T)`. Conservative: of the braking profiles that bring `w` to rest within
    ///   `T` without speeding up, the one that travels farthest keeps `w` for the whole of
    ///   `T` (`w T`); a constant deceleration `a` travels `w^2 / (2a)`, which is `w T` for
    ///   `a = w / (2T)`. The impact model's set point then never stops short of where the
    ///   robot may still be (it takes `2T` to rest);
    /// * a stopping-distance table (the joint's distance `s` at `w`, as the table's time
    ///   `2 s / w` states it): `w^2 / (2 s)`, the constant deceleration that travels exactly
    ///   the published distance.
    ///
    /// A stopping time or distance of zero, or a joint at rest, is an immediate stop:
    /// [`IMMEDIATE_STOP_DECELERATION_RAD_PER_S2`].
    pub fn deceleration_rad_per_s2(&self, joint: usize, free: &[String], w: f64) -> f64 {
        let w = w.abs();
        let b = &self.braking;
        let a = match (&b.deceleration_rad_per_s2, b.stopping_time_s, &b.table) {
            (Some(a), _, _) => return if a.len() == 1 { a[0] } else { a[joint] },
            (None, Some(t), _) => w / (2.0 * t),
            (None, None, Some(tables)) => {
                match tables.iter().find(|t| Some(&t.joint) == free.get(joint)) {
                    Some(t) if t.stopping_distance_rad.is_some() => w / t.time_at(w),
                    Some(t) => w / (2.0 * t.time_at(w)),
                    None => f64::NAN,
                }
            }
            (None, None, None) => f64::NAN,
        };
        if a.is_finite() && a > 0.0 {
            a
        } else {
            IMMEDIATE_STOP_DECELERATION_RAD_PER_S2
        }
    }

    /// The protective stop of a clamped contact's impact: the scenario's `[stop]` (its
    /// detector and `after`), or, without one, the stop category alone (which detects with
    /// the momentum observer at its default threshold, never the ideal force sensor), with
    /// the robot's category, its reaction time and the driving joint's deceleration
    /// `deceleration_rad_per_s2` ([`StopParams::deceleration_rad_per_s2`]). The scenario's
    /// `[stop]` must agree with the robot's ([`StopParams::agrees_with`]).
    pub fn impact_stop(
        &self,
        scenario: Option<&ProtectiveStopParams>,
        deceleration_rad_per_s2: f64,
    ) -> ProtectiveStopParams {
        let category = self.stop_category().ok();
        let mut stop = match (scenario, category) {
            (Some(s), _) => s.clone(),
            (None, Some(c)) => ProtectiveStopParams::with_category(c),
            (None, None) => {
                ProtectiveStopParams::momentum_observer(hpea_impact::DEFAULT_OBSERVER_THRESHOLD_NM)
            }
        };
        stop.category = category;
        stop.reaction_time_s = self.reaction_time_s;
        stop.deceleration_rad_per_s2 = deceleration_rad_per_s2;
        stop
    }

    /// Whether the scenario's `[stop]` agrees with the robot's stop: one reaction time, the
    /// same category (or none stated: the robot's), and no deceleration of its own (the
    /// clamped contacts brake as `robot.stop.braking` says). `deceleration_stated`: whether
    /// the scenario states one, which its value alone cannot tell when it is the default's
    /// (the scenario loader knows from the file); a value other than the default is refused
    /// either way.
    pub fn agrees_with(
        &self,
        scenario: Option<&ProtectiveStopParams>,
        deceleration_stated: bool,
    ) -> Result<(), CellError> {
        let Some(s) = scenario else {
            return Ok(());
        };
        let message = if s.reaction_time_s != self.reaction_time_s {
            format!(
                "robot.stop.reaction_time_s = {} s and stop.reaction_time_s = {} s disagree: the robot has one reaction time (make them equal)",
                self.reaction_time_s, s.reaction_time_s
            )
        } else if let Some(c) = s.category.filter(|&c| u8::from(c) != self.category) {
            format!(
                "robot.stop.category = {} and stop.category = {} disagree: the robot has one stop category (make them equal, or leave stop.category out: the clamped contacts take the robot's)",
                self.category,
                u8::from(c)
            )
        } else if deceleration_stated
            || s.deceleration_rad_per_s2 != hpea_impact::DEFAULT_STOP_DECELERATION_RAD_PER_S2
        {
            format!(
                "stop.deceleration_rad_per_s2 = {} rad/s^2 with a [robot]: the clamped contacts brake as robot.stop.braking says (leave stop.deceleration_rad_per_s2 out)",
                s.deceleration_rad_per_s2
            )
        } else {
            return Ok(());
        };
        Err(CellError::Check { message })
    }

    /// The time the robot can still move at a sample with joint velocity `qdot` (free joints,
    /// named `free` in URDF order): the reaction time plus the stopping time.
    pub fn horizon_s(&self, qdot: &[f64], free: &[String]) -> f64 {
        if let Some(tables) = &self.braking.table {
            let stop = tables
                .iter()
                .filter_map(|t| {
                    let i = free.iter().position(|j| *j == t.joint)?;
                    Some(t.time_at(qdot[i].abs()))
                })
                .fold(0.0, f64::max);
            return self.reaction_time_s + stop;
        }
        let stop = match (
            &self.braking.deceleration_rad_per_s2,
            self.braking.stopping_time_s,
        ) {
            (_, Some(t)) => t,
            (Some(a), None) => qdot
                .iter()
                .enumerate()
                .map(|(i, v)| v.abs() / if a.len() == 1 { a[0] } else { a[i] })
                .fold(0.0, f64::max),
            (None, None) => 0.0,
        };
        self.reaction_time_s + stop
    }
}

/// The shape of a body region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RegionShapeKind {
    /// `center_m`, `radius_m`.
    Sphere,
    /// `a_m`, `b_m` (the segment's ends), `radius_m`.
    Capsule,
    /// `center_m`, `half_extents_m`, optional `yaw_deg` (rotation about the base z axis).
    Box,
}

/// One ISO/TS 15066 body region placed in the cell (base frame of the robot).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionParams {
    /// A name, unique in the cell (e.g. `left-hand`).
    pub name: String,
    /// The ISO/TS 15066 body region whose limits apply.
    pub region: BodyRegion,
    /// Backed by a fixture, table or wall (quasi-static, clamping contact) or free
    /// (transient).
    pub constrained: bool,
    /// The shape.
    pub shape: RegionShapeKind,
    /// Centre (sphere, box), m.
    #[serde(default)]
    pub center_m: Option<[f64; 3]>,
    /// Radius (sphere, capsule), m.
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// First end of the capsule's segment, m.
    #[serde(default)]
    pub a_m: Option<[f64; 3]>,
    /// Second end of the capsule's segment, m.
    #[serde(default)]
    pub b_m: Option<[f64; 3]>,
    /// Half side lengths of the box, m.
    #[serde(default)]
    pub half_extents_m: Option<[f64; 3]>,
    /// Rotation of the box about the base z axis, degrees (default 0).
    #[serde(default)]
    pub yaw_deg: Option<f64>,
}

/// Standard worker postures that place every body region at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PostureKind {
    /// Standing upright at a table, facing it, both hands resting on its top.
    StandingAtTable,
}

/// A posture ([`crate::posture`]): the person placed by where they stand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureParams {
    /// Which posture.
    pub kind: PostureKind,
    /// Where the person stands: the point on the floor midway between the feet, base frame
    /// x and y, m.
    pub position_m: [f64; 2],
    /// The direction the person faces, degrees about the base z axis from +x.
    pub facing_deg: f64,
    /// Body height (stature), m (default 1.75, about the 50th percentile male of DIN 33402-2).
    #[serde(default = "default_height_m")]
    pub height_m: f64,
    /// Height of the table top above the floor, m (default 0.9).
    #[serde(default = "default_table_height_m")]
    pub table_height_m: f64,
    /// Height of the floor in the robot's base frame, m (default 0: the base stands on it).
    #[serde(default)]
    pub floor_z_m: f64,
}

fn default_height_m() -> f64 {
    1.75
}

fn default_table_height_m() -> f64 {
    0.9
}

/// The person in the cell: regions listed one by one, a posture, or both (the posture's
/// regions first).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonParams {
    /// A posture that places the standard regions.
    #[serde(default)]
    pub posture: Option<PostureParams>,
    /// Regions placed one by one.
    #[serde(default)]
    pub regions: Vec<RegionParams>,
}

/// Options of the check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckOptions {
    /// The speed search behind each row's speed scale (the rule of `hpea max-speed`): the
    /// smallest approach speed searched, m/s (default 0.005, as `hpea max-speed`).
    #[serde(default = "default_search_start")]
    pub search_start_m_per_s: f64,
    /// The largest, m/s (default 10).
    #[serde(default = "default_search_stop")]
    pub search_stop_m_per_s: f64,
    /// Scan speeds, geometric from start to stop (default 800, as `hpea max-speed`).
    #[serde(default = "default_scan_points")]
    pub search_scan_points: usize,
    /// Relative bracket at which the bisection stops (default 0.001).
    #[serde(default = "default_rel_tol")]
    pub search_rel_tol: f64,
    /// Scan speeds of the whole-arm model's search (default
    /// [`crate::arm::DEFAULT_WHOLE_ARM_SCAN_POINTS`]), geometric over the same range.
    #[serde(default = "default_whole_arm_scan_points")]
    pub whole_arm_scan_points: usize,
}

fn default_whole_arm_scan_points() -> usize {
    crate::arm::DEFAULT_WHOLE_ARM_SCAN_POINTS
}

fn default_search_start() -> f64 {
    hpea_sweep::SpeedSearch::MAX_SPEED.start
}
fn default_search_stop() -> f64 {
    hpea_sweep::SpeedSearch::MAX_SPEED.stop
}
fn default_scan_points() -> usize {
    hpea_sweep::SpeedSearch::MAX_SPEED.scan_points
}
fn default_rel_tol() -> f64 {
    hpea_sweep::SpeedSearch::MAX_SPEED.rel_tol
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            search_start_m_per_s: default_search_start(),
            search_stop_m_per_s: default_search_stop(),
            search_scan_points: default_scan_points(),
            search_rel_tol: default_rel_tol(),
            whole_arm_scan_points: default_whole_arm_scan_points(),
        }
    }
}

impl CheckOptions {
    /// The search of every row's speed scale.
    pub fn search(&self) -> Result<hpea_sweep::SpeedSearch, CellError> {
        let s = hpea_sweep::SpeedSearch {
            start: self.search_start_m_per_s,
            stop: self.search_stop_m_per_s,
            scan_points: self.search_scan_points,
            rel_tol: self.search_rel_tol,
            unit: "m/s",
        };
        s.validate().map_err(|e| CellError::Check {
            message: format!("robot.check: {e}"),
        })?;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(time: bool) -> StoppingTable {
        StoppingTable {
            joint: "j".into(),
            speed_rad_per_s: vec![0.5, 1.0, 2.0],
            stopping_time_s: time.then(|| vec![0.1, 0.2, 0.3]),
            stopping_distance_rad: (!time).then(|| vec![0.025, 0.1, 0.3]),
        }
    }

    /// Linear between the speeds, the first below, scaled above the last.
    #[test]
    fn a_stopping_table_is_interpolated_conservatively() {
        let t = table(true);
        assert_eq!(t.time_at(0.0), 0.1);
        assert!((t.time_at(0.75) - 0.15).abs() < 1e-12);
        assert!((t.time_at(1.5) - 0.25).abs() < 1e-12);
        assert!((t.time_at(4.0) - 0.6).abs() < 1e-12);
        // Distances: t = 2 s / w = 0.1, 0.2, 0.3 s at the table's speeds.
        let d = table(false);
        for w in [0.5, 1.0, 2.0, 0.75] {
            assert!((d.time_at(w) - t.time_at(w)).abs() < 1e-12, "{w}");
        }
    }

    #[test]
    fn a_table_must_cover_every_free_joint_once() {
        let stop = |tables: Vec<StoppingTable>| StopParams {
            category: 1,
            reaction_time_s: 0.1,
            braking: BrakingParams {
                deceleration_rad_per_s2: None,
                stopping_time_s: None,
                table: Some(tables),
            },
        };
        let free = ["j".to_string(), "k".to_string()];
        let e = stop(vec![table(true)])
            .validate(&free)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no entry for `k`"), "{e}");
        let mut k = table(true);
        k.joint = "k".into();
        stop(vec![table(true), k.clone()]).validate(&free).unwrap();
        let h = stop(vec![table(true), k]).horizon_s(&[0.75, 1.5], &free);
        assert!((h - 0.1 - 0.25).abs() < 1e-12, "{h}");
        let mut bad = table(true);
        bad.speed_rad_per_s = vec![1.0, 0.5, 2.0];
        let e = stop(vec![bad]).validate(&free).unwrap_err().to_string();
        assert!(e.contains("table[0].speed_rad_per_s"), "{e}");
    }

    fn braking(b: BrakingParams) -> StopParams {
        StopParams {
            category: 1,
            reaction_time_s: 0.1,
            braking: b,
        }
    }

    /// The clamped contact's deceleration: as given per joint; `w / (2T)` from a stopping
    /// time (the constant deceleration that goes `w T`, the farthest any braking within `T`
    /// can: `w^2 / (2a) = w T`); `w^2 / (2s)` from a stopping distance (exactly `s`); an
    /// immediate stop for a zero stopping time.
    #[test]
    fn the_deceleration_is_the_braking_data_read_conservatively() {
        let free = vec!["a".to_string(), "j".to_string()];
        let none = BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: None,
            table: None,
        };
        let per_joint = braking(BrakingParams {
            deceleration_rad_per_s2: Some(vec![3.0, 7.0]),
            ..none.clone()
        });
        assert_eq!(per_joint.deceleration_rad_per_s2(1, &free, 0.4), 7.0);
        let time = braking(BrakingParams {
            stopping_time_s: Some(0.25),
            ..none.clone()
        });
        let (w, t) = (1.2, 0.25);
        let a = time.deceleration_rad_per_s2(1, &free, -w);
        assert!((a - w / (2.0 * t)).abs() < 1e-12);
        assert!((w * w / (2.0 * a) - w * t).abs() < 1e-12, "travels w T");
        let t_table = table(true);
        let d_table = table(false);
        let a_time = braking(BrakingParams {
            table: Some(vec![
                StoppingTable {
                    joint: "a".into(),
                    ..t_table.clone()
                },
                t_table.clone(),
            ]),
            ..none.clone()
        })
        .deceleration_rad_per_s2(1, &free, 1.0);
        assert!((a_time - 1.0 / (2.0 * 0.2)).abs() < 1e-12, "{a_time}");
        let a_dist = braking(BrakingParams {
            table: Some(vec![
                StoppingTable {
                    joint: "a".into(),
                    ..d_table.clone()
                },
                d_table,
            ]),
            ..none.clone()
        })
        .deceleration_rad_per_s2(1, &free, 1.0);
        // 0.1 rad at 1 rad/s: w^2 / (2 s) = 5 rad/s^2.
        assert!((a_dist - 5.0).abs() < 1e-12, "{a_dist}");
        let zero = braking(BrakingParams {
            stopping_time_s: Some(0.0),
            ..none.clone()
        });
        assert_eq!(
            zero.deceleration_rad_per_s2(0, &free, 1.0),
            IMMEDIATE_STOP_DECELERATION_RAD_PER_S2
        );
    }

    /// The robot's stop, and a scenario's `[stop]` that must agree with it.
    #[test]
    fn the_impact_stop_is_the_robots_and_a_scenario_stop_must_agree() {
        let robot = braking(BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: Some(0.25),
            table: None,
        });
        let alone = robot.impact_stop(None, 2.0);
        assert_eq!(alone.category, Some(hpea_impact::StopCategory::One));
        assert_eq!(
            alone.detector(),
            Some(hpea_impact::Detector::MomentumObserver)
        );
        assert_eq!(
            (alone.reaction_time_s, alone.deceleration_rad_per_s2),
            (0.1, 2.0)
        );
        let mut force = ProtectiveStopParams::force(50.0);
        force.reaction_time_s = 0.1;
        assert!(robot.agrees_with(Some(&force), false).is_ok());
        let with = robot.impact_stop(Some(&force), 2.0);
        assert_eq!(with.detector(), Some(hpea_impact::Detector::Force));
        assert_eq!(with.category, Some(hpea_impact::StopCategory::One));
        let mut other = force.clone();
        other.category = Some(hpea_impact::StopCategory::Zero);
        let e = robot
            .agrees_with(Some(&other), false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("stop.category = 0") && e.contains("robot.stop.category = 1"),
            "{e}"
        );
        let mut same = force.clone();
        same.category = Some(hpea_impact::StopCategory::One);
        assert!(robot.agrees_with(Some(&same), false).is_ok());
        let mut decel = force.clone();
        decel.deceleration_rad_per_s2 = 3.0;
        let e = robot
            .agrees_with(Some(&decel), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("stop.deceleration_rad_per_s2"), "{e}");
        // The default's value, stated: refused too (only the loader can tell it is stated).
        let e = robot
            .agrees_with(Some(&same), true)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("stop.deceleration_rad_per_s2 = 10 rad/s^2"),
            "{e}"
        );
        let mut slow = force;
        slow.reaction_time_s = 0.2;
        let e = robot
            .agrees_with(Some(&slow), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("reaction_time_s"), "{e}");
    }
}
