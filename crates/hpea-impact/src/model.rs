//! The three actuators and their lumped parameters at the contact point (eq. 30, Table 2).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::air::air_stiffness_n_per_m;
use crate::error::ImpactError;
use crate::params::{AirStiffnessModel, FrictionParams, ImpactParams};

/// The actuator driving the joint (Fig. 6 a-c).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Actuator {
    /// Motor + 100:1 harmonic drive, PD + feedforward (Fig. 6a, eqs. 32-35, 39).
    Electric,
    /// Four cylinders through rack and pinion, air spring and force delay (Fig. 6b,
    /// eqs. 36, 37, 42, 43).
    Pneumatic,
    /// The HPEA: the pneumatic actuator plus a direct-drive motor in parallel (Fig. 6c,
    /// eqs. 38, 44).
    Hybrid,
}

impl Actuator {
    /// All three, in the order of Fig. 6.
    pub const ALL: [Actuator; 3] = [Actuator::Electric, Actuator::Pneumatic, Actuator::Hybrid];

    /// The kebab-case name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Actuator::Electric => "electric",
            Actuator::Pneumatic => "pneumatic",
            Actuator::Hybrid => "hybrid",
        }
    }

    /// Whether the model has the air spring, the piston mass and the force delay.
    pub fn is_pneumatic(self) -> bool {
        !matches!(self, Actuator::Electric)
    }
}

impl fmt::Display for Actuator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Actuator {
    type Err = ImpactError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Actuator::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| ImpactError::invalid("actuator", s, "electric, pneumatic or hybrid"))
    }
}

/// One actuator's model reduced to the contact point: what Table 2 lists, computed from the
/// joint-level parameters at `contact_distance_m`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactPointModel {
    /// Which actuator.
    pub actuator: Actuator,
    /// `d_i`.
    pub contact_distance_m: f64,
    /// Equivalent robot mass `M_r = (I_actuator + I_link + m_payload d_payload^2)/d_i^2`
    /// (eq. 30, with the payload term this project adds).
    pub equivalent_mass_kg: f64,
    /// The mass of the body that carries the cover: `M_r` for the electric actuator,
    /// `M_r^- = M_r - M_p` for the pneumatic and hybrid ones.
    pub arm_mass_kg: f64,
    /// `M_p`, the equivalent piston and rod mass (pneumatic and hybrid only).
    pub piston_mass_kg: Option<f64>,
    /// `K_hc = K_h K_c / (K_h + K_c)` (eq. 41).
    pub head_cover_stiffness_n_per_m: f64,
    /// `f_k` at the contact point.
    pub kinetic_friction_n: f64,
    /// `f_s` at the contact point.
    pub static_friction_n: f64,
    /// `k_v` at the contact point.
    pub viscous_friction_n_s_per_m: f64,
    /// Natural frequency of eq. 33 (electric only).
    pub natural_frequency_rad_per_s: Option<f64>,
    /// `K_P,e` (eq. 34) or `K_PL = K_P/d_i^2` (eq. 36).
    pub position_gain_n_per_m: f64,
    /// `K_D,e` (eq. 35) or `K_DL = K_D/d_i^2` (eq. 36).
    pub derivative_gain_n_s_per_m: f64,
    /// Largest force of the main actuator at the contact point: the electric controller
    /// force `max_torque/d_i` (56.4 N at 0.7 m) or the pneumatic force.
    pub actuator_force_limit_n: f64,
    /// Friction feedforward `tau_f*/d_i` of eq. 36 (pneumatic and hybrid).
    pub friction_compensation_n: f64,
    /// `K_PLM = K_P,m/d_i^2` (hybrid only, eq. 38).
    pub motor_position_gain_n_per_m: f64,
    /// `K_DLM = K_D,m/d_i^2` (hybrid only, eq. 38).
    pub motor_derivative_gain_n_s_per_m: f64,
    /// Motor force limit, peak torque / `d_i` (hybrid only).
    pub motor_force_limit_n: Option<f64>,
    /// `K_air` (pneumatic and hybrid).
    pub air_stiffness_n_per_m: Option<f64>,
    /// Which variant produced `air_stiffness_n_per_m`.
    pub air_stiffness_model: Option<AirStiffnessModel>,
    /// `t_d` of eq. 37 (pneumatic and hybrid).
    pub force_delay_s: Option<f64>,
}

fn friction_at_contact(f: &FrictionParams, d_i: f64) -> (f64, f64, f64) {
    (
        f.kinetic_torque_nm / d_i,
        f.static_torque_nm / d_i,
        f.viscous_nm_s_per_rad / (d_i * d_i),
    )
}

/// Natural frequency from bandwidth and damping ratio, eq. 33:
/// `omega_n = 2 pi f_bw / (zeta + sqrt(1 + zeta^2))`.
pub fn natural_frequency_rad_per_s(bandwidth_hz: f64, damping_ratio: f64) -> f64 {
    2.0 * std::f64::consts::PI * bandwidth_hz
        / (damping_ratio + (1.0 + damping_ratio * damping_ratio).sqrt())
}

/// PD gains of eqs. 34-35: `K_P = M omega_n^2`, `K_D = 2 zeta sqrt(K_P M)`.
pub fn pd_gains_from_bandwidth(mass_kg: f64, bandwidth_hz: f64, damping_ratio: f64) -> (f64, f64) {
    let wn = natural_frequency_rad_per_s(bandwidth_hz, damping_ratio);
    let kp = mass_kg * wn * wn;
    (kp, 2.0 * damping_ratio * (kp * mass_kg).sqrt())
}

/// The largest torque the cylinders can deliver, `A_g r_p (P_s - P_0)` (eq. 2 with one
/// chamber group at supply and the other at atmosphere).
pub fn pneumatic_torque_limit_nm(params: &ImpactParams) -> f64 {
    let a = &params.pneumatic.air;
    params
        .pneumatic
        .max_torque_nm
        .unwrap_or_else(|| a.rack_and_pinion().torque_limit_nm(&a.supply()))
}

/// The error of a pneumatic or hybrid arm without mass, `M_r - M_p <= 0` (eq. 42 divides
/// by the arm mass `M_r^- = M_r - M_p`), naming the field that departs from the paper's
/// preset (a field a scenario states; every other one is the preset, and the preset is
/// valid), with the range that follows from the others. `M_r = (I_a + I_link + m d_p^2) /
/// d_i^2` falls with a smaller actuator or link inertia and a longer lever arm, and `M_p`
/// is the piston mass: these four can make the arm massless (the payload only adds to
/// `M_r`). Checked in that order; when several depart, the piston mass is named first,
/// and the link (the body that carries the cover) when none does. Issue 24, item 8: `[link]
/// inertia_kg_m2 = 0` was reported against `pneumatic.piston_equivalent_mass_kg`.
fn arm_mass_error(params: &ImpactParams, m_r: f64) -> ImpactError {
    let paper = ImpactParams::paper();
    let p = &params.pneumatic;
    let d_i = params.simulation.contact_distance_m;
    let d2 = d_i * d_i;
    let m_p = p.piston_equivalent_mass_kg;
    let payload = params.payload.mass_kg * params.payload.distance_m.powi(2);
    let why = format!(
        "eq. 42 needs the arm mass M_r - M_p > 0, with M_r = (pneumatic.actuator_inertia_kg_m2 + link.inertia_kg_m2 + payload.mass_kg payload.distance_m^2) / simulation.contact_distance_m^2 = {m_r:.4} kg and M_p = pneumatic.piston_equivalent_mass_kg = {m_p} kg at d_i = {d_i} m"
    );
    if m_p != paper.pneumatic.piston_equivalent_mass_kg {
        return ImpactError::invalid(
            "pneumatic.piston_equivalent_mass_kg",
            m_p,
            &format!(
                "below the equivalent robot mass M_r = {m_r:.4} kg at d_i = {d_i} m (eq. 42 needs M_r - M_p > 0)"
            ),
        );
    }
    let link = params.link.inertia_kg_m2;
    let actuator = p.actuator_inertia_kg_m2;
    let (field, value, bound, unit) =
        if link == paper.link.inertia_kg_m2 && actuator != paper.pneumatic.actuator_inertia_kg_m2 {
            (
                "pneumatic.actuator_inertia_kg_m2",
                actuator,
                m_p * d2 - link - payload,
                "kg m^2",
            )
        } else if link == paper.link.inertia_kg_m2 && d_i != paper.simulation.contact_distance_m {
            (
                "simulation.contact_distance_m",
                d_i,
                ((actuator + link + payload) / m_p).sqrt(),
                "m",
            )
        } else {
            (
                "link.inertia_kg_m2",
                link,
                m_p * d2 - actuator - payload,
                "kg m^2",
            )
        };
    let side = if field == "simulation.contact_distance_m" {
        "<"
    } else {
        ">"
    };
    ImpactError::invalid(
        field,
        value,
        &format!(
            "a finite number {side} {} {unit} for a pneumatic or hybrid run: {why}",
            hpea_fmt::rounded(bound)
        ),
    )
}

impl ContactPointModel {
    /// Reduces `params` to the contact point for `actuator`, after checking what this
    /// actuator's run uses ([`ImpactParams::validate_for`]: the other actuators' sections
    /// are not this run's business); a pneumatic arm mass `M_r - M_p <= 0` is rejected
    /// here (`arm_mass_error`).
    pub fn new(params: &ImpactParams, actuator: Actuator) -> Result<Self, ImpactError> {
        params.validate_for(actuator)?;
        let d_i = params.simulation.contact_distance_m;
        let d2 = d_i * d_i;
        let payload = params.payload.mass_kg * params.payload.distance_m.powi(2);
        let c = &params.contact;
        let k_hc = c.body_stiffness_n_per_m * c.cover_stiffness_n_per_m
            / (c.body_stiffness_n_per_m + c.cover_stiffness_n_per_m);
        match actuator {
            Actuator::Electric => {
                let e = &params.electric;
                let m_r = (e.actuator_inertia_kg_m2 + params.link.inertia_kg_m2 + payload) / d2;
                let (kp, kd) = pd_gains_from_bandwidth(m_r, e.bandwidth_hz, e.damping_ratio);
                let (fk, fs, kv) = friction_at_contact(&e.friction, d_i);
                Ok(ContactPointModel {
                    actuator,
                    contact_distance_m: d_i,
                    equivalent_mass_kg: m_r,
                    arm_mass_kg: m_r,
                    piston_mass_kg: None,
                    head_cover_stiffness_n_per_m: k_hc,
                    kinetic_friction_n: fk,
                    static_friction_n: fs,
                    viscous_friction_n_s_per_m: kv,
                    natural_frequency_rad_per_s: Some(natural_frequency_rad_per_s(
                        e.bandwidth_hz,
                        e.damping_ratio,
                    )),
                    position_gain_n_per_m: kp,
                    derivative_gain_n_s_per_m: kd,
                    actuator_force_limit_n: e.max_torque_nm / d_i,
                    friction_compensation_n: 0.0,
                    motor_position_gain_n_per_m: 0.0,
                    motor_derivative_gain_n_s_per_m: 0.0,
                    motor_force_limit_n: None,
                    air_stiffness_n_per_m: None,
                    air_stiffness_model: None,
                    force_delay_s: None,
                })
            }
            Actuator::Pneumatic | Actuator::Hybrid => {
                let p = &params.pneumatic;
                let m_r = (p.actuator_inertia_kg_m2 + params.link.inertia_kg_m2 + payload) / d2;
                let m_p = p.piston_equivalent_mass_kg;
                if m_r - m_p <= 0.0 {
                    return Err(arm_mass_error(params, m_r));
                }
                let (fk, fs, kv) = friction_at_contact(&p.friction, d_i);
                let hybrid = actuator == Actuator::Hybrid;
                let h = &params.hybrid;
                Ok(ContactPointModel {
                    actuator,
                    contact_distance_m: d_i,
                    equivalent_mass_kg: m_r,
                    arm_mass_kg: m_r - m_p,
                    piston_mass_kg: Some(m_p),
                    head_cover_stiffness_n_per_m: k_hc,
                    kinetic_friction_n: fk,
                    static_friction_n: fs,
                    viscous_friction_n_s_per_m: kv,
                    natural_frequency_rad_per_s: None,
                    position_gain_n_per_m: p.position_gain_nm_per_rad / d2,
                    derivative_gain_n_s_per_m: p.derivative_gain_nm_s_per_rad / d2,
                    actuator_force_limit_n: pneumatic_torque_limit_nm(params) / d_i,
                    friction_compensation_n: p.friction_compensation_torque_nm / d_i,
                    motor_position_gain_n_per_m: if hybrid {
                        h.motor_position_gain_nm_per_rad / d2
                    } else {
                        0.0
                    },
                    motor_derivative_gain_n_s_per_m: if hybrid {
                        h.motor_derivative_gain_nm_s_per_rad / d2
                    } else {
                        0.0
                    },
                    motor_force_limit_n: hybrid.then(|| h.motor_peak_torque_nm / d_i),
                    air_stiffness_n_per_m: Some(air_stiffness_n_per_m(&p.air, d_i)),
                    air_stiffness_model: Some(p.air.model),
                    force_delay_s: Some(p.force_delay_s),
                })
            }
        }
    }
}
