//! The four desired link trajectories of Table 5 (Rouzbeh et al. 2019, section VIII).
//!
//! The paper names the trajectories (numbered 1-4 in Table 5) but gives no closed forms; the
//! definitions below are **this project's definition** and are kept fixed so results stay
//! comparable between runs.
//!
//! # Conventions
//!
//! The link angle `theta` is 0 with the link pointing down and positive clockwise; `theta` =
//! 90 deg is horizontal, where the gravity torque is largest. The API is in SI units: angles in
//! rad, angular velocity in rad/s, angular acceleration in rad/s², times and durations in s.
//! Time `t` = 0 is the start of a run.
//!
//! # Cycloidal move
//!
//! A cycloidal move from `theta0` by `dtheta` over `T` ([`cycloid`]):
//!
//! ```text
//! theta(t)  = theta0 + dtheta (t/T - sin(2 pi t/T) / (2 pi))
//! omega(t)  = dtheta / T (1 - cos(2 pi t/T))
//! alpha(t)  = 2 pi dtheta / T² sin(2 pi t/T)          for 0 <= t <= T
//! ```
//!
//! Velocity and acceleration are zero at both ends, so a sequence of cycloidal moves and dwells
//! has continuous angle, velocity and acceleration (the jerk jumps at the segment boundaries).
//!
//! # The trajectories
//!
//! | No. | name                       | definition                                                    | length |
//! |-----|----------------------------|---------------------------------------------------------------|--------|
//! | 1   | `sine-0.5hz`               | `theta(t) = 45 deg (1 - cos(2 pi f t))`, f = 0.5 Hz, 4 periods | 8 s    |
//! | 2   | `sine-1hz`                 | `theta(t) = 15 deg (1 - cos(2 pi f t))`, f = 1 Hz, 8 periods   | 8 s    |
//! | 3   | `multicycloidal-fast`      | segment list below                                             | 6.5 s  |
//! | 4   | `multicycloidal-slow-step` | segment list below                                             | 15 s   |
//!
//! The sines start at rest at 0 deg: the 0.5 Hz one swings to 90 deg and back, the 1 Hz one
//! to 30 deg. Their acceleration is *not* zero at the start and the end
//! (`alpha = A (2 pi f)²`): the desired trajectory starts with a jump in acceleration, which
//! is accepted. Why the 1 Hz amplitude is smaller: with 45 deg at 1 Hz the chamber groups
//! would need about 4 g/s, more than the simulated valves deliver choked (3.2 g/s at supply),
//! and in simulation pneumatic-only tracking is already lost at 22.5 deg; the paper shows
//! its 1 Hz experiment (Fig. 10) but does not state the amplitude.
//!
//! `multicycloidal-fast` (all moves cycloidal):
//!
//! | t / s     | segment                 |
//! |-----------|-------------------------|
//! | 0 - 1     | dwell at 0 deg          |
//! | 1 - 1.5   | 0 -> 30 deg             |
//! | 1.5 - 2   | dwell at 30 deg         |
//! | 2 - 2.5   | 30 -> 60 deg            |
//! | 2.5 - 3   | dwell at 60 deg         |
//! | 3 - 3.5   | 60 -> 90 deg            |
//! | 3.5 - 4.5 | dwell at 90 deg         |
//! | 4.5 - 5.5 | 90 -> 0 deg             |
//! | 5.5 - 6.5 | dwell at 0 deg          |
//!
//! `multicycloidal-slow-step`: the same shape with every move and dwell twice as long, except
//! the 90 deg dwell which lasts 4 s and contains the 0.045 deg step:
//!
//! | t / s      | segment                                   |
//! |------------|-------------------------------------------|
//! | 0 - 2      | dwell at 0 deg                            |
//! | 2 - 3      | 0 -> 30 deg                               |
//! | 3 - 4      | dwell at 30 deg                           |
//! | 4 - 5      | 30 -> 60 deg                              |
//! | 5 - 6      | dwell at 60 deg                           |
//! | 6 - 7      | 60 -> 90 deg                              |
//! | 7 - 8.5    | dwell at 90 deg                           |
//! | 8.5 - 8.7  | 90 -> 90.045 deg (the small move)         |
//! | 8.7 - 11   | dwell at 90.045 deg                       |
//! | 11 - 13    | 90.045 -> 0 deg                           |
//! | 13 - 15    | dwell at 0 deg                            |
//!
//! # Evaluation windows
//!
//! * [`Trajectory::dwell_windows`]: the last half of every dwell (consecutive dwell segments
//!   count as one dwell), where the desired velocity is exactly 0; the steady-state error is
//!   measured there. The sines have none.
//! * [`Trajectory::step_window`]: for `multicycloidal-slow-step` only, from the start of the
//!   0.045 deg move to the end of the dwell that follows it, 8.5 - 11 s.
//!
//! Outside `[0, duration]`, [`Trajectory::at`] holds the trajectory at rest at its start or end
//! angle (velocity and acceleration 0).

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The trajectories of Table 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryKind {
    /// No. 1: 45 deg (1 - cos(2 pi 0.5 Hz t)), 4 periods, 8 s.
    #[serde(rename = "sine-0.5hz")]
    Sine05Hz,
    /// No. 2: 15 deg (1 - cos(2 pi 1 Hz t)), 8 periods, 8 s.
    #[serde(rename = "sine-1hz")]
    Sine1Hz,
    /// No. 3: 0 -> 30 -> 60 -> 90 -> 0 deg with 0.5 s moves, 6.5 s.
    MulticycloidalFast,
    /// No. 4: the slow version of no. 3 with a 0.045 deg move at 90 deg, 15 s.
    MulticycloidalSlowStep,
}

impl TrajectoryKind {
    /// All kinds, in the order of Table 5.
    pub const ALL: [Self; 4] = [
        Self::Sine05Hz,
        Self::Sine1Hz,
        Self::MulticycloidalFast,
        Self::MulticycloidalSlowStep,
    ];

    /// The name used on the command line and in files, e.g. `"sine-0.5hz"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sine05Hz => "sine-0.5hz",
            Self::Sine1Hz => "sine-1hz",
            Self::MulticycloidalFast => "multicycloidal-fast",
            Self::MulticycloidalSlowStep => "multicycloidal-slow-step",
        }
    }

    /// The trajectory number in Table 5 (1..=4).
    pub fn table5_number(self) -> u8 {
        match self {
            Self::Sine05Hz => 1,
            Self::Sine1Hz => 2,
            Self::MulticycloidalFast => 3,
            Self::MulticycloidalSlowStep => 4,
        }
    }
}

impl fmt::Display for TrajectoryKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not one of [`TrajectoryKind::name`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown trajectory {0:?} (expected sine-0.5hz, sine-1hz, multicycloidal-fast or multicycloidal-slow-step)")]
pub struct UnknownTrajectoryKind(pub String);

impl FromStr for TrajectoryKind {
    type Err = UnknownTrajectoryKind;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownTrajectoryKind(s.to_owned()))
    }
}

/// The desired state of the link at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Desired angle, rad.
    pub angle_rad: f64,
    /// Desired angular velocity, rad/s.
    pub velocity_rad_per_s: f64,
    /// Desired angular acceleration, rad/s².
    pub acceleration_rad_per_s2: f64,
}

impl Setpoint {
    /// At rest at `angle_rad`.
    pub fn at_rest(angle_rad: f64) -> Self {
        Self {
            angle_rad,
            velocity_rad_per_s: 0.0,
            acceleration_rad_per_s2: 0.0,
        }
    }
}

/// A cycloidal move from `theta0_rad` by `dtheta_rad` over `duration_s`, evaluated at `t_s`
/// (seconds from the start of the move); see the module docs for the formulas.
///
/// Before the move (`t_s <= 0`) it is at rest at `theta0_rad`, after it (`t_s >= duration_s`)
/// at rest at exactly `theta0_rad + dtheta_rad`. `duration_s` must be positive.
pub fn cycloid(theta0_rad: f64, dtheta_rad: f64, duration_s: f64, t_s: f64) -> Setpoint {
    if t_s <= 0.0 {
        return Setpoint::at_rest(theta0_rad);
    }
    if t_s >= duration_s {
        return Setpoint::at_rest(theta0_rad + dtheta_rad);
    }
    let s = t_s / duration_s;
    let (sin, cos) = (2.0 * PI * s).sin_cos();
    Setpoint {
        angle_rad: theta0_rad + dtheta_rad * (s - sin / (2.0 * PI)),
        velocity_rad_per_s: dtheta_rad / duration_s * (1.0 - cos),
        acceleration_rad_per_s2: 2.0 * PI * dtheta_rad / (duration_s * duration_s) * sin,
    }
}

/// One piece of a piecewise trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Segment {
    /// Rest at the current angle for `duration_s` seconds.
    Dwell {
        /// Length, s.
        duration_s: f64,
    },
    /// A cycloidal move by `dtheta_rad` (rad, signed) over `duration_s` seconds.
    Cycloid {
        /// Angle change, rad.
        dtheta_rad: f64,
        /// Length, s.
        duration_s: f64,
    },
}

impl Segment {
    /// Length of the segment, s.
    pub fn duration_s(&self) -> f64 {
        match *self {
            Self::Dwell { duration_s } | Self::Cycloid { duration_s, .. } => duration_s,
        }
    }

    /// Angle change over the segment, rad.
    pub fn dtheta_rad(&self) -> f64 {
        match *self {
            Self::Dwell { .. } => 0.0,
            Self::Cycloid { dtheta_rad, .. } => dtheta_rad,
        }
    }
}

/// Why [`Trajectory::from_segments`] refused a segment list.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// No segments.
    #[error("a trajectory needs at least one segment")]
    Empty,
    /// A duration that is zero, negative or not finite.
    #[error("segment {index}: duration must be positive and finite, got {duration_s} s")]
    BadDuration {
        /// Index of the segment.
        index: usize,
        /// The offending duration, s.
        duration_s: f64,
    },
    /// A start angle or angle change that is not finite.
    #[error("angle must be finite, got {angle_rad} rad (segment {index:?}, None = start angle)")]
    NonFiniteAngle {
        /// Index of the segment, or `None` for the start angle.
        index: Option<usize>,
        /// The offending value, rad.
        angle_rad: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    /// `A (1 - cos(2 pi f t))` for `periods` periods.
    Sine {
        frequency_hz: f64,
        periods: u32,
        amplitude_rad: f64,
    },
    /// Segments with their start times (s) and start angles (rad).
    Piecewise {
        segments: Vec<Segment>,
        start_times_s: Vec<f64>,
        start_angles_rad: Vec<f64>,
    },
}

/// A desired trajectory `theta_d(t)` of the link, with its velocity and acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    kind: Option<TrajectoryKind>,
    shape: Shape,
    start_angle_rad: f64,
    duration_s: f64,
    step_window: Option<(f64, f64)>,
}

/// Amplitude `A` of the 0.5 Hz sine, 45 deg in rad (0 to 90 deg).
const SINE_05HZ_AMPLITUDE_RAD: f64 = PI / 4.0;
/// Amplitude `A` of the 1 Hz sine (see the module docs).
const SINE_1HZ_AMPLITUDE_RAD: f64 = 15.0 * PI / 180.0;

/// Size of the small move in `multicycloidal-slow-step`, rad (0.045 deg).
pub const SMALL_STEP_RAD: f64 = 0.045 * PI / 180.0;

impl Trajectory {
    /// The trajectory of Table 5 named by `kind` (see the module docs).
    pub fn new(kind: TrajectoryKind) -> Self {
        let deg = f64::to_radians;
        let dwell = |duration_s| Segment::Dwell { duration_s };
        let mv = |dtheta_deg: f64, duration_s| Segment::Cycloid {
            dtheta_rad: deg(dtheta_deg),
            duration_s,
        };
        let sine = |frequency_hz, periods, amplitude_rad| Self {
            kind: Some(kind),
            shape: Shape::Sine {
                frequency_hz,
                periods,
                amplitude_rad,
            },
            start_angle_rad: 0.0,
            duration_s: f64::from(periods) / frequency_hz,
            step_window: None,
        };
        let mut trajectory = match kind {
            TrajectoryKind::Sine05Hz => return sine(0.5, 4, SINE_05HZ_AMPLITUDE_RAD),
            TrajectoryKind::Sine1Hz => return sine(1.0, 8, SINE_1HZ_AMPLITUDE_RAD),
            TrajectoryKind::MulticycloidalFast => {
                let segments = [
                    dwell(1.0),
                    mv(30.0, 0.5),
                    dwell(0.5),
                    mv(30.0, 0.5),
                    dwell(0.5),
                    mv(30.0, 0.5),
                    dwell(1.0),
                    mv(-90.0, 1.0),
                    dwell(1.0),
                ];
                Self::from_segments(0.0, &segments)
            }
            TrajectoryKind::MulticycloidalSlowStep => {
                let back = Segment::Cycloid {
                    dtheta_rad: -(deg(90.0) + SMALL_STEP_RAD),
                    duration_s: 2.0,
                };
                let segments = [
                    dwell(2.0),
                    mv(30.0, 1.0),
                    dwell(1.0),
                    mv(30.0, 1.0),
                    dwell(1.0),
                    mv(30.0, 1.0),
                    dwell(1.5),
                    step_segment(),
                    dwell(2.3),
                    back,
                    dwell(2.0),
                ];
                Self::from_segments(0.0, &segments)
            }
        }
        .expect("Table 5 segment lists are valid");
        trajectory.kind = Some(kind);
        if let Shape::Piecewise {
            segments,
            start_times_s,
            ..
        } = &trajectory.shape
        {
            // The step window runs from the start of the small move to the end of the next dwell.
            trajectory.step_window = segments
                .iter()
                .position(|s| *s == step_segment())
                .map(|i| (start_times_s[i], start_times_s[i + 2]));
        }
        trajectory
    }

    /// A trajectory starting at rest at `start_angle_rad` and following `segments` in order.
    ///
    /// Fails on an empty list, on a duration that is not positive and finite, or on a
    /// non-finite angle. The result has no [`kind`](Self::kind) and no step window.
    pub fn from_segments(
        start_angle_rad: f64,
        segments: &[Segment],
    ) -> Result<Self, TrajectoryError> {
        if segments.is_empty() {
            return Err(TrajectoryError::Empty);
        }
        if !start_angle_rad.is_finite() {
            return Err(TrajectoryError::NonFiniteAngle {
                index: None,
                angle_rad: start_angle_rad,
            });
        }
        let mut start_times_s = Vec::with_capacity(segments.len() + 1);
        let mut start_angles_rad = Vec::with_capacity(segments.len() + 1);
        let (mut t, mut angle) = (0.0, start_angle_rad);
        for (index, segment) in segments.iter().enumerate() {
            let duration_s = segment.duration_s();
            if !(duration_s.is_finite() && duration_s > 0.0) {
                return Err(TrajectoryError::BadDuration { index, duration_s });
            }
            if !segment.dtheta_rad().is_finite() {
                return Err(TrajectoryError::NonFiniteAngle {
                    index: Some(index),
                    angle_rad: segment.dtheta_rad(),
                });
            }
            start_times_s.push(t);
            start_angles_rad.push(angle);
            t += duration_s;
            angle += segment.dtheta_rad();
        }
        // Sentinels: the end time and end angle.
        start_times_s.push(t);
        start_angles_rad.push(angle);
        Ok(Self {
            kind: None,
            shape: Shape::Piecewise {
                segments: segments.to_vec(),
                start_times_s,
                start_angles_rad,
            },
            start_angle_rad,
            duration_s: t,
            step_window: None,
        })
    }

    /// The Table 5 trajectory this is, or `None` if built with [`from_segments`](Self::from_segments).
    pub fn kind(&self) -> Option<TrajectoryKind> {
        self.kind
    }

    /// Natural length of one run, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The segments of a piecewise trajectory (empty for the sines).
    pub fn segments(&self) -> &[Segment] {
        match &self.shape {
            Shape::Sine { .. } => &[],
            Shape::Piecewise { segments, .. } => segments,
        }
    }

    /// The desired setpoint at time `t_s` (s from the start of the run).
    ///
    /// Before 0 the trajectory is held at rest at its start angle, after
    /// [`duration_s`](Self::duration_s) at rest at its end angle.
    pub fn at(&self, t_s: f64) -> Setpoint {
        if t_s < 0.0 {
            return Setpoint::at_rest(self.start_angle_rad);
        }
        if t_s > self.duration_s {
            return Setpoint::at_rest(self.at(self.duration_s).angle_rad);
        }
        match &self.shape {
            Shape::Sine {
                frequency_hz,
                amplitude_rad,
                ..
            } => {
                let w = 2.0 * PI * frequency_hz;
                // Reduce the phase to one period so whole periods are exact.
                let (sin, cos) = (2.0 * PI * (frequency_hz * t_s).fract()).sin_cos();
                Setpoint {
                    angle_rad: amplitude_rad * (1.0 - cos),
                    velocity_rad_per_s: amplitude_rad * w * sin,
                    acceleration_rad_per_s2: amplitude_rad * w * w * cos,
                }
            }
            Shape::Piecewise {
                segments,
                start_times_s,
                start_angles_rad,
            } => {
                // Last segment starting at or before t (t = duration falls in the last one).
                let i = (start_times_s[..segments.len()].partition_point(|&s| s <= t_s))
                    .saturating_sub(1);
                let (t0, theta0) = (start_times_s[i], start_angles_rad[i]);
                match segments[i] {
                    Segment::Dwell { .. } => Setpoint::at_rest(theta0),
                    Segment::Cycloid {
                        dtheta_rad,
                        duration_s,
                    } => cycloid(theta0, dtheta_rad, duration_s, t_s - t0),
                }
            }
        }
    }

    /// Angle at `t` = 0, rad.
    pub fn start_angle_rad(&self) -> f64 {
        self.start_angle_rad
    }

    /// Time intervals (s) where the desired velocity is exactly 0, for the steady-state error:
    /// the last half of every dwell, consecutive dwell segments merged. Empty for the sines.
    pub fn dwell_windows(&self) -> Vec<(f64, f64)> {
        let Shape::Piecewise {
            segments,
            start_times_s,
            ..
        } = &self.shape
        else {
            return Vec::new();
        };
        let mut windows = Vec::new();
        let mut dwell_start: Option<f64> = None;
        for (i, segment) in segments.iter().enumerate() {
            match segment {
                Segment::Dwell { .. } => {
                    dwell_start.get_or_insert(start_times_s[i]);
                }
                Segment::Cycloid { .. } => {
                    if let Some(t0) = dwell_start.take() {
                        windows.push(last_half(t0, start_times_s[i]));
                    }
                }
            }
        }
        if let Some(t0) = dwell_start {
            windows.push(last_half(t0, self.duration_s));
        }
        windows
    }

    /// For `multicycloidal-slow-step`: the interval (s) from the start of the 0.045 deg move to
    /// the end of the dwell after it, where its tracking and settling are judged. `None` for the
    /// other trajectories.
    pub fn step_window(&self) -> Option<(f64, f64)> {
        self.step_window
    }

    /// Minimum and maximum desired angle over the run, rad.
    pub fn angle_range_rad(&self) -> (f64, f64) {
        match &self.shape {
            // Every run covers at least half a period.
            Shape::Sine { amplitude_rad, .. } => (0.0, 2.0 * amplitude_rad),
            // Cycloidal moves are monotonic, so the extremes are at segment ends.
            Shape::Piecewise {
                start_angles_rad, ..
            } => start_angles_rad
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                    (lo.min(a), hi.max(a))
                }),
        }
    }
}

fn step_segment() -> Segment {
    Segment::Cycloid {
        dtheta_rad: SMALL_STEP_RAD,
        duration_s: 0.2,
    }
}

fn last_half(t0: f64, t1: f64) -> (f64, f64) {
    (0.5 * (t0 + t1), t1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycloid_ends_are_at_rest() {
        let a = cycloid(0.3, 0.5, 0.7, 0.0);
        let b = cycloid(0.3, 0.5, 0.7, 0.7);
        assert_eq!(a, Setpoint::at_rest(0.3));
        assert_eq!(b, Setpoint::at_rest(0.8));
        let mid = cycloid(0.3, 0.5, 0.7, 0.35);
        assert!((mid.angle_rad - 0.55).abs() < 1e-15);
        assert!((mid.velocity_rad_per_s - 2.0 * 0.5 / 0.7).abs() < 1e-12);
    }

    #[test]
    fn step_window_is_where_documented() {
        let (a, b) = Trajectory::new(TrajectoryKind::MulticycloidalSlowStep)
            .step_window()
            .unwrap();
        assert!((a - 8.5).abs() < 1e-12 && (b - 11.0).abs() < 1e-12);
    }

    #[test]
    fn fast_dwell_windows() {
        let w = Trajectory::new(TrajectoryKind::MulticycloidalFast).dwell_windows();
        assert_eq!(
            w,
            vec![(0.5, 1.0), (1.75, 2.0), (2.75, 3.0), (4.0, 4.5), (6.0, 6.5)]
        );
    }

    #[test]
    fn sine_phase_reduction_matches_plain_formula() {
        let tr = Trajectory::new(TrajectoryKind::Sine05Hz);
        for i in 0..=800 {
            let t = f64::from(i) * 0.01;
            let plain = PI / 4.0 * (1.0 - (PI * t).cos());
            assert!((tr.at(t).angle_rad - plain).abs() < 1e-12);
        }
    }
}
