//! A joint trajectory: the free joints sampled over time (issue 10's CSV, `time_s, q1..qn`
//! with the joint names in the header), and the velocities it implies.
//!
//! Between samples the motion is taken as linear in joint space (the interpolation a sampled
//! CSV states nothing against): segment `k`, from sample `k` to `k + 1`, moves at the constant
//! joint velocity `(q_{k+1} - q_k) / (t_{k+1} - t_k)`. A point's velocity on a segment is
//! `J(q) qdot` (it varies along the segment with `q`; evaluate it where it is needed).

use nalgebra::{DVector, Vector3};

use crate::error::RobotError;
use crate::model::Robot;

/// The free joints of a robot sampled over time, in the robot's free-joint order.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times, strictly increasing, s.
    pub time_s: Vec<f64>,
    /// One configuration per sample, in the order of [`Robot::free_joints`].
    pub q: Vec<Vec<f64>>,
    /// The segment (a named part of the motion, e.g. `approach`, `place`) of each sample: the
    /// CSV's optional `segment` column, or `motion` for every sample without one.
    pub segment: Vec<String>,
}

fn bad(field: String, value: impl hpea_fmt::Shown, allowed: impl Into<String>) -> RobotError {
    hpea_fmt::InvalidParameter::new(field, value, allowed).into()
}

/// The relative allowance on a joint's velocity limit for the rounding of `dq / dt`: a motion
/// timed at exactly the limit (e.g. `[robot.motion]` at the limit's speed) computes its
/// segment speeds to within a few ulps of it, never 1e-9 above.
const SPEED_ROUNDING: f64 = 1e-9;

impl Trajectory {
    /// Parses the CSV text of a trajectory for `robot`: a header `time_s` followed by the
    /// names of the robot's free joints (each exactly once, in any order; the columns are
    /// reordered to the URDF's order), then one row per sample. At least two samples, times
    /// finite and strictly increasing, every position finite and within its joint's limits,
    /// every joint speed between samples within its URDF velocity limit
    /// ([`Trajectory::check_joint_speeds`]). `file` names the source in the messages.
    pub fn from_csv_str(text: &str, robot: &Robot, file: &str) -> Result<Trajectory, RobotError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .flexible(true)
            .from_reader(text.as_bytes());
        let free: Vec<String> = robot.free_joints().map(|j| j.name.clone()).collect();
        let header = reader
            .headers()
            .map_err(|e| bad(format!("{file}: header"), e.to_string(), "a CSV header"))?
            .clone();
        let expected = format!("time_s, then the free joints {}", free.join(", "));
        if header.get(0) != Some("time_s") {
            return Err(bad(
                format!("{file}: header column 1"),
                header.get(0).unwrap_or("").to_string(),
                expected,
            ));
        }
        let mut column_of = vec![usize::MAX; free.len()];
        let mut segment_column = None;
        for (c, name) in header.iter().enumerate().skip(1) {
            if name == "segment" && segment_column.is_none() {
                segment_column = Some(c);
                continue;
            }
            let i = free.iter().position(|f| f == name).ok_or_else(|| {
                bad(
                    format!("{file}: header column {}", c + 1),
                    name.to_string(),
                    expected.clone(),
                )
            })?;
            if column_of[i] != usize::MAX {
                return Err(bad(
                    format!("{file}: header column {}", c + 1),
                    name.to_string(),
                    format!("each free joint once ({expected})"),
                ));
            }
            column_of[i] = c;
        }
        if let Some(i) = column_of.iter().position(|&c| c == usize::MAX) {
            return Err(bad(
                format!("{file}: header"),
                format!("no column `{}`", free[i]),
                expected,
            ));
        }
        let free_index: Vec<usize> = robot.free.clone();
        let mut time_s = Vec::new();
        let mut q = Vec::new();
        let mut segment = Vec::new();
        let mut rows = Vec::new();
        for (r, record) in reader.records().enumerate() {
            let row = r + 2; // the header is line 1
            rows.push(row);
            let record = record
                .map_err(|e| bad(format!("{file}: row {row}"), e.to_string(), "a CSV row"))?;
            if record.len() != header.len() {
                return Err(bad(
                    format!("{file}: row {row}"),
                    format!("{} columns", record.len()),
                    format!("{} columns, as the header", header.len()),
                ));
            }
            let number = |c: usize, name: &str| -> Result<f64, RobotError> {
                let text = record.get(c).unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        bad(
                            format!("{file}: row {row}, {name}"),
                            text.to_string(),
                            "a finite number",
                        )
                    })
            };
            let t = number(0, "time_s")?;
            if let Some(&prev) = time_s.last() {
                if t <= prev {
                    return Err(bad(
                        format!("{file}: row {row}, time_s"),
                        t,
                        format!(
                            "a time after the previous sample's {} s",
                            hpea_fmt::short(prev)
                        ),
                    ));
                }
            }
            let mut sample = Vec::with_capacity(free.len());
            for (i, &c) in column_of.iter().enumerate() {
                let v = number(c, &free[i])?;
                robot.check_position(
                    free_index[i],
                    v,
                    &format!("{file}: row {row}, {}", free[i]),
                )?;
                sample.push(v);
            }
            time_s.push(t);
            q.push(sample);
            segment.push(match segment_column {
                Some(c) => {
                    let name = record.get(c).unwrap_or("").to_string();
                    if name.is_empty() {
                        return Err(bad(
                            format!("{file}: row {row}, segment"),
                            "\"\"".to_string(),
                            "a segment name",
                        ));
                    }
                    name
                }
                None => "motion".to_string(),
            });
        }
        if time_s.len() < 2 {
            return Err(bad(
                format!("{file}: rows"),
                format!("{} samples", time_s.len()),
                "at least two samples (a motion)",
            ));
        }
        let out = Trajectory { time_s, q, segment };
        out.check_joint_speeds(robot, &|k| format!("{file}: row {}", rows[k]))?;
        Ok(out)
    }

    /// Checks the joint speed of every segment against the joint's URDF velocity limit
    /// (`<limit velocity>`, where the URDF gives one above 0) and that it is finite: a motion
    /// faster than the robot can move is not the robot's motion, and the check would assess
    /// impacts at speeds it never reaches (and sweep huge angles within the reach horizon).
    /// The error names the sample that ends the segment (`row_of(k)` for sample `k`, its
    /// index and time), the joint, its speed and the limit.
    pub fn check_joint_speeds(
        &self,
        robot: &Robot,
        row_of: &dyn Fn(usize) -> String,
    ) -> Result<(), RobotError> {
        let free: Vec<&crate::model::Joint> = robot.free_joints().collect();
        for k in 0..self.segments() {
            let qd = self.segment_velocity(k);
            for (joint, &v) in free.iter().zip(&qd) {
                let unit = joint.kind.unit();
                let limit = joint
                    .limits
                    .map(|l| l.velocity)
                    .filter(|&l| l > 0.0 && l.is_finite());
                let over = limit.is_some_and(|l| v.abs() > l * (1.0 + SPEED_ROUNDING));
                if !v.is_finite() || over {
                    let allowed = match limit {
                        Some(l) => format!(
                            "at most {} {unit}/s, the URDF velocity limit of joint `{}`",
                            hpea_fmt::short(l),
                            joint.name
                        ),
                        None => "a finite speed".to_string(),
                    };
                    return Err(bad(
                        format!(
                            "{} (sample {}, t = {} s), speed of {} since the previous sample (t = {} s)",
                            row_of(k + 1),
                            k + 1,
                            hpea_fmt::short(self.time_s[k + 1]),
                            joint.name,
                            hpea_fmt::short(self.time_s[k])
                        ),
                        format!("{} {unit}/s", hpea_fmt::rounded(v.abs())),
                        allowed,
                    ));
                }
            }
        }
        Ok(())
    }

    /// A motion through `waypoints` (free-joint configurations, in URDF order): linear in
    /// joint space from each to the next, every joint at most `joint_speed` (rad/s, m/s for
    /// a prismatic joint), the slowest joint of a leg setting its time (no blending), sampled
    /// every `sample_period_s` and at every waypoint. Leg `k` is segment `leg-k` (from 1).
    /// A `joint_speed` above a moving joint's URDF velocity limit is refused
    /// ([`Trajectory::check_joint_speeds`]).
    pub fn from_waypoints(
        robot: &Robot,
        waypoints: &[Vec<f64>],
        joint_speed: f64,
        sample_period_s: f64,
    ) -> Result<Trajectory, RobotError> {
        let speed = hpea_fmt::within(
            "robot.motion.joint_speed_rad_per_s",
            joint_speed,
            1e-6,
            100.0,
        )?;
        let dt = hpea_fmt::within("robot.motion.sample_period_s", sample_period_s, 1e-5, 10.0)?;
        if waypoints.len() < 2 {
            return Err(bad(
                "robot.motion.waypoints".into(),
                format!("{} waypoints", waypoints.len()),
                "at least two (a motion)",
            ));
        }
        for (k, w) in waypoints.iter().enumerate() {
            robot.joint_positions(w).map_err(|e| {
                bad(
                    format!("robot.motion.waypoints[{k}]"),
                    e.to_string(),
                    "a configuration of the free joints within their limits",
                )
            })?;
        }
        let mut out = Trajectory {
            time_s: vec![0.0],
            q: vec![waypoints[0].clone()],
            segment: vec!["leg-1".into()],
        };
        let mut t0 = 0.0;
        for (k, pair) in waypoints.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            let longest = a
                .iter()
                .zip(b)
                .map(|(x, y)| (y - x).abs())
                .fold(0.0, f64::max);
            if longest == 0.0 {
                return Err(bad(
                    format!("robot.motion.waypoints[{}]", k + 1),
                    "the previous waypoint",
                    "a waypoint that differs from the one before it",
                ));
            }
            let duration = longest / speed;
            let steps = (duration / dt).ceil().max(1.0) as usize;
            for i in 1..=steps {
                let s = i as f64 / steps as f64;
                out.time_s.push(t0 + duration * s);
                out.q
                    .push(a.iter().zip(b).map(|(x, y)| x + (y - x) * s).collect());
                // The sample that ends a leg belongs to it; the next leg starts after it.
                out.segment.push(format!("leg-{}", k + 1));
            }
            t0 += duration;
        }
        out.check_joint_speeds(robot, &|_| "robot.motion".to_string())?;
        Ok(out)
    }

    /// The number of segments (samples - 1).
    pub fn segments(&self) -> usize {
        self.time_s.len().saturating_sub(1)
    }

    /// The constant joint velocity of segment `k` (from sample `k` to `k + 1`).
    pub fn segment_velocity(&self, k: usize) -> Vec<f64> {
        let dt = self.time_s[k + 1] - self.time_s[k];
        self.q[k + 1]
            .iter()
            .zip(&self.q[k])
            .map(|(b, a)| (b - a) / dt)
            .collect()
    }
}

impl Robot {
    /// The linear velocity `J(q) qdot` (base frame) of the point `point_link_m` on `link`.
    pub fn point_velocity(
        &self,
        q: &[f64],
        qdot: &[f64],
        link: &str,
        point_link_m: &Vector3<f64>,
    ) -> Result<Vector3<f64>, RobotError> {
        if qdot.len() != self.dof() || qdot.iter().any(|x| !x.is_finite()) {
            return Err(bad(
                "qdot".into(),
                format!("{} values", qdot.len()),
                format!("{} finite values", self.dof()),
            ));
        }
        let j = self.point_jacobian(q, link, point_link_m)?;
        Ok(j * DVector::from_column_slice(qdot))
    }
}
