//! The inputs of a whole-arm contact: the arm at contact onset ([`ArmContact`]), each joint's
//! drive ([`JointDrive`]) and how the run is integrated and watched ([`ArmSimulation`]).

use hpea_contact::ContactModel;
use hpea_fmt::InvalidParameter;
use hpea_impact::{InitialState, ProtectiveStopParams};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Why a whole-arm run has no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmError {
    /// A value out of range, named as in the scenario (or the field of these types).
    #[error(transparent)]
    InvalidParameter(#[from] InvalidParameter),
    /// The integration produced a value that is not a finite number.
    #[error("the whole-arm integration blew up at t = {time_s} s: {variable} = {value}")]
    NonFinite {
        /// Time from contact onset, s.
        time_s: f64,
        /// Which variable.
        variable: String,
        /// Its value.
        value: f64,
    },
}

fn invalid(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> ArmError {
    ArmError::InvalidParameter(InvalidParameter::new(field, value.to_string(), allowed))
}

/// The largest number of free joints (the stuck-joint partitions are cached per subset).
pub const MAX_JOINTS: usize = 12;

/// The default of [`ArmSimulation::max_joint_excursion_rad`]: 0.25 rad (14 degrees). `M(q)`,
/// `J(q)` and `g(q)` are frozen at the contact pose (crate docs); they change with the pose
/// at the order of the angle moved (for a rotation by `theta` the lever arms change by
/// `1 - cos theta`, 3 % at 0.25 rad, and the directions by `sin theta`), so a run in which a
/// joint has moved farther no longer describes the arm and is not a settled result.
pub const DEFAULT_MAX_JOINT_EXCURSION_RAD: f64 = 0.25;

/// Tangential contact stiffness over the normal (series) stiffness: the elastic part of the
/// Coulomb contact across the normal (an elastic-Coulomb, or "bristle", friction model,
/// e.g. Haessig and Friedland 1991). The sources give no value for skin on a robot cover;
/// equal stiffness is the common choice. It only sets how far the contact point moves
/// tangentially before it slides or sticks; the force across the normal is capped at
/// `mu F_n` whatever it is.
pub const TANGENTIAL_STIFFNESS_RATIO: f64 = 1.0;

/// One free joint's drive and friction, at joint level (N m, rad).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointDrive {
    /// The joint's name.
    pub name: String,
    /// The largest motor torque, gravity compensation included, N m (URDF `effort`, or the
    /// maker's figure from `[robot.drives]`).
    pub torque_limit_nm: f64,
    /// `K_P`, N m/rad (eq. 34 at joint level: `K_P = I omega_n^2`).
    pub position_gain_nm_per_rad: f64,
    /// `K_D`, N m s/rad (eq. 35: `K_D = 2 zeta sqrt(K_P I)`).
    pub derivative_gain_nm_s_per_rad: f64,
    /// A constant feedforward torque (friction compensation, eq. 36's `tau_f*`), N m.
    pub feedforward_torque_nm: f64,
    /// Kinetic (Coulomb) friction torque `f_k`, N m.
    pub kinetic_friction_nm: f64,
    /// Static friction torque `f_s >= f_k`, N m.
    pub static_friction_nm: f64,
    /// Viscous friction `k_v`, N m s/rad.
    pub viscous_friction_nm_s_per_rad: f64,
    /// Karnopp's zero-velocity band, rad/s.
    pub zero_velocity_band_rad_per_s: f64,
    /// The controlled deceleration of stop categories 1 and 2 on this joint, rad/s^2.
    pub stop_deceleration_rad_per_s2: f64,
    /// The holding brake's torque, N m, applied when power is removed (stop categories 0 and
    /// 1, IEC 60204-1): from then on it adds to the joint's static and kinetic friction.
    /// 0: no holding brake (the lumped model's joint, free but for its friction).
    pub brake_torque_nm: f64,
}

impl JointDrive {
    fn validate(&self, i: usize) -> Result<(), ArmError> {
        let f = |name: &str| format!("drives[{i}] (`{}`).{name}", self.name);
        hpea_fmt::positive(f("torque_limit_nm"), self.torque_limit_nm)?;
        hpea_fmt::non_negative(f("position_gain_nm_per_rad"), self.position_gain_nm_per_rad)?;
        hpea_fmt::non_negative(
            f("derivative_gain_nm_s_per_rad"),
            self.derivative_gain_nm_s_per_rad,
        )?;
        if !self.feedforward_torque_nm.is_finite() {
            return Err(invalid(
                f("feedforward_torque_nm"),
                self.feedforward_torque_nm,
                "a finite number",
            ));
        }
        hpea_fmt::non_negative(f("kinetic_friction_nm"), self.kinetic_friction_nm)?;
        hpea_fmt::non_negative(f("static_friction_nm"), self.static_friction_nm)?;
        if self.static_friction_nm < self.kinetic_friction_nm {
            return Err(invalid(
                f("kinetic_friction_nm"),
                self.kinetic_friction_nm,
                format!(
                    "<= static_friction_nm = {} (Karnopp's model needs f_s >= f_k)",
                    self.static_friction_nm
                ),
            ));
        }
        hpea_fmt::non_negative(
            f("viscous_friction_nm_s_per_rad"),
            self.viscous_friction_nm_s_per_rad,
        )?;
        hpea_fmt::positive(
            f("zero_velocity_band_rad_per_s"),
            self.zero_velocity_band_rad_per_s,
        )?;
        hpea_fmt::positive(
            f("stop_deceleration_rad_per_s2"),
            self.stop_deceleration_rad_per_s2,
        )?;
        hpea_fmt::non_negative(f("brake_torque_nm"), self.brake_torque_nm)?;
        Ok(())
    }
}

/// What holds the body region on the far side of the contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodySupport {
    /// Clamped: the region's spring against a fixed support (quasi-static contact).
    Clamped,
    /// Free: the region's effective mass `m_H` (ISO/TS 15066 Table A.3) on its spring,
    /// otherwise unrestrained (transient contact, the two-body model of Annex A with the
    /// drive still acting).
    Free {
        /// `m_H`, kg.
        effective_mass_kg: f64,
    },
}

/// The arm at contact onset and what it touches. Joint quantities over the free joints, in
/// their order; the geometry is frozen at onset (crate docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmContact {
    /// Each free joint's drive.
    pub drives: Vec<JointDrive>,
    /// `M(q)` (links, payload, armature), kg m^2.
    pub mass_matrix_kg_m2: DMatrix<f64>,
    /// `g(q)`, the joint torques that hold the arm against gravity, N m (`M q'' + g = tau`).
    pub gravity_torque_nm: DVector<f64>,
    /// `J_c^T n`: how far the contact point moves along the normal `n` (into the body) per
    /// radian of each joint, m/rad.
    pub normal_jacobian_m: DVector<f64>,
    /// `J_c^T t_1`, `J_c^T t_2` for two unit tangents across the normal, m/rad.
    pub tangent_jacobian_m: [DVector<f64>; 2],
    /// The programmed joint velocity at onset (the motion continues into the body), rad/s.
    pub joint_velocity_rad_per_s: DVector<f64>,
    /// The cover and body springs in series, with their damping (`hpea-contact`).
    pub contact: ContactModel,
    /// Clamped or free.
    pub body: BodySupport,
    /// Coulomb friction coefficient `mu` across the normal (`|F_t| <= mu F_n`).
    pub tangential_friction_coefficient: f64,
    /// Whether the controller adds `g(q)` to its command (as robot controllers do).
    pub gravity_compensation: bool,
}

impl ArmContact {
    /// Number of free joints.
    pub fn joints(&self) -> usize {
        self.drives.len()
    }

    /// The approach speed along the normal at onset, `n^T J q'`, m/s.
    pub fn approach_speed_m_per_s(&self) -> f64 {
        self.normal_jacobian_m.dot(&self.joint_velocity_rad_per_s)
    }

    /// The same contact with the programmed joint velocity scaled by `scale` (a retimed
    /// motion: the approach speed scales with it).
    pub fn with_speed_scale(&self, scale: f64) -> ArmContact {
        let mut c = self.clone();
        c.joint_velocity_rad_per_s *= scale;
        c
    }

    /// Checks sizes, finiteness and ranges; fields named as in these types.
    pub fn validate(&self) -> Result<(), ArmError> {
        let n = self.drives.len();
        if n == 0 || n > MAX_JOINTS {
            return Err(invalid(
                "drives",
                format!("{n} joints"),
                format!("1 to {MAX_JOINTS} free joints"),
            ));
        }
        for (i, d) in self.drives.iter().enumerate() {
            d.validate(i)?;
        }
        let m = &self.mass_matrix_kg_m2;
        if m.nrows() != n || m.ncols() != n || m.iter().any(|x| !x.is_finite()) {
            return Err(invalid(
                "mass_matrix_kg_m2",
                format!("{} x {}", m.nrows(), m.ncols()),
                format!("{n} x {n} finite values"),
            ));
        }
        if m.clone().cholesky().is_none() {
            return Err(invalid(
                "mass_matrix_kg_m2",
                "not positive definite",
                "a symmetric positive-definite matrix",
            ));
        }
        for (name, v) in [
            ("gravity_torque_nm", &self.gravity_torque_nm),
            ("normal_jacobian_m", &self.normal_jacobian_m),
            ("tangent_jacobian_m[0]", &self.tangent_jacobian_m[0]),
            ("tangent_jacobian_m[1]", &self.tangent_jacobian_m[1]),
            ("joint_velocity_rad_per_s", &self.joint_velocity_rad_per_s),
        ] {
            if v.len() != n || v.iter().any(|x| !x.is_finite()) {
                return Err(invalid(
                    name,
                    format!("{} values", v.len()),
                    format!("{n} finite values"),
                ));
            }
        }
        if self.normal_jacobian_m.norm() == 0.0 {
            return Err(invalid(
                "normal_jacobian_m",
                0,
                "a contact point some joint moves along the normal",
            ));
        }
        hpea_fmt::non_negative(
            "tangential_friction_coefficient",
            self.tangential_friction_coefficient,
        )?;
        if let BodySupport::Free { effective_mass_kg } = self.body {
            hpea_fmt::positive("body.effective_mass_kg", effective_mass_kg)?;
        }
        hpea_fmt::positive(
            "contact.series_stiffness_n_per_m",
            self.contact.series_stiffness_n_per_m,
        )?;
        Ok(())
    }
}

/// How long a run is watched.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Observe {
    /// Exactly this long (a comparison, never a verdict on its own), s.
    Window(f64),
    /// Until the arm has come to rest for good ([`crate::run`]), at most this long, s.
    Settled(f64),
}

/// How a whole-arm run is integrated and watched.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSimulation {
    /// Integration step, s.
    pub dt_s: f64,
    /// Controller period (a whole number of steps), s.
    pub controller_period_s: f64,
    /// How long.
    pub observe: Observe,
    /// The tracking error at onset (`hpea_impact::InitialState`).
    pub initial_state: InitialState,
    /// Whether the controllers act (off: the drives give no torque, no gravity compensation).
    pub controllers_enabled: bool,
    /// The robot's protective stop, on every joint.
    pub stop: Option<ProtectiveStopParams>,
    /// A run whose indentation grows beyond this is unstable, m
    /// (`simulation.settling.max_excursion_m`).
    pub max_excursion: f64,
    /// The largest joint displacement from the contact pose the frozen geometry describes,
    /// rad ([`DEFAULT_MAX_JOINT_EXCURSION_RAD`]): beyond it the run ends, not settled.
    pub max_joint_excursion_rad: f64,
    /// How long a free body must stay separated and moving away faster than the arm can
    /// follow before the run counts as settled, s (`simulation.settling.hold_s`).
    pub hold_s: f64,
    /// Record the time trace.
    pub record_trace: bool,
}

/// The longest a run is watched, s: a protective stop that takes effect late, or brakes
/// slowly, extends the observation to its end plus [`STOP_SETTLE_MARGIN_S`], at most this.
pub const MAX_OBSERVATION_S: f64 = 60.0;

/// What the observation extends beyond the end of a stop's deceleration, s.
pub const STOP_SETTLE_MARGIN_S: f64 = 1.0;

impl ArmSimulation {
    /// Checks the values; fields named as in a scenario's `[simulation]`.
    pub fn validate(&self) -> Result<(), ArmError> {
        hpea_fmt::within("simulation.dt_s", self.dt_s, 1e-7, 1e-3)?;
        hpea_fmt::positive("simulation.controller_period_s", self.controller_period_s)?;
        let steps = self.controller_period_s / self.dt_s;
        if (steps - steps.round()).abs() > 1e-6 * steps || steps.round() < 1.0 {
            return Err(invalid(
                "simulation.controller_period_s",
                self.controller_period_s,
                format!("a whole multiple of simulation.dt_s = {}", self.dt_s),
            ));
        }
        let t = match self.observe {
            Observe::Window(t) | Observe::Settled(t) => t,
        };
        hpea_fmt::within("simulation.observation_s", t, self.dt_s, 60.0)?;
        if t / self.dt_s > 2e8 {
            return Err(invalid(
                "simulation.dt_s",
                self.dt_s,
                format!(">= {} s (at most 2e8 steps over {t} s)", t / 2e8),
            ));
        }
        hpea_fmt::positive("simulation.settling.max_excursion_m", self.max_excursion)?;
        hpea_fmt::positive("max_joint_excursion_rad", self.max_joint_excursion_rad)?;
        hpea_fmt::non_negative("simulation.settling.hold_s", self.hold_s)?;
        if let Some(s) = &self.stop {
            s.validate()
                .map_err(|e| invalid("stop", e, "a valid [stop]"))?;
        }
        Ok(())
    }
}
