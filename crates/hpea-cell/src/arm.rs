//! The whole-arm contact of a trajectory row (issue 23): the robot at the sample, the contact
//! point, its normal and the programmed joint velocity, turned into `hpea-arm`'s joint-space
//! model ([`hpea_arm::ArmContact`]) with every free joint's drive, and judged by the one
//! verdict composition of `hpea-sweep` ([`hpea_sweep::assess_observed`]).
//!
//! Every joint's drive is the scenario's electric actuator at joint level (`[electric]`:
//! bandwidth and damping ratio give `K_P = M_ii omega_n^2`, `K_D = 2 zeta sqrt(K_P M_ii)`,
//! eqs. 33-35 with the joint's own inertia at the pose; its friction torques), with the
//! joint's torque limit from `[robot.drives]` or the URDF `effort`, gravity compensation, and
//! the joint's braking deceleration of `[robot.stop]`. With `robot.actuator_inertia =
//! "added"` (the default) the scenario's `electric.actuator_inertia_kg_m2` is added to every
//! free joint's diagonal of `M` where `[robot] armature_kg_m2` does not state the joint's
//! own: each joint carries an actuator, as the paper's joint does.

use std::collections::BTreeMap;

use hpea_arm::{ArmContact, ArmSimulation, BodySupport, JointDrive, Observe, StaticClamp};
use hpea_impact::{ImpactParams, ProtectiveStopParams};
use hpea_robot::{Configuration, Robot, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s^2 (the base frame's z axis points up, REP 103).
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

/// The zero-velocity band of every joint's Karnopp friction, rad/s: the lumped model's
/// 1 mm/s at the paper's 0.7 m lever (`simulation.zero_velocity_band_m_per_s / 0.7 m`),
/// rounded down.
pub const DEFAULT_JOINT_BAND_RAD_PER_S: f64 = 1e-3;

/// One joint's drive as `[robot.drives.<joint>]` states it; every field optional (module
/// docs for the defaults).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveParams {
    /// The largest motor torque, gravity compensation included, N m (default: the URDF
    /// `effort`; URDF efforts are often placeholders, give the maker's figure here).
    pub torque_limit_nm: Option<f64>,
    /// The position loop's bandwidth, Hz (default `electric.bandwidth_hz`).
    pub bandwidth_hz: Option<f64>,
    /// Its damping ratio (default `electric.damping_ratio`).
    pub damping_ratio: Option<f64>,
    /// Kinetic friction torque, N m (default `electric.friction.kinetic_torque_nm`).
    pub kinetic_friction_nm: Option<f64>,
    /// Static friction torque, N m, at least the kinetic (default
    /// `electric.friction.static_torque_nm`).
    pub static_friction_nm: Option<f64>,
    /// Viscous friction, N m s/rad (default `electric.friction.viscous_nm_s_per_rad`).
    pub viscous_friction_nm_s_per_rad: Option<f64>,
    /// The holding brake's torque when power is removed (stop categories 0 and 1), N m
    /// (default: the joint's torque limit, a brake sized to hold what the motor can, as
    /// the makers size them to hold the arm at full payload; 0 for a joint without a brake).
    pub brake_torque_nm: Option<f64>,
}

/// The whole-arm model's options of a check (`[robot]` and `[robot.drives]`).
#[derive(Debug, Clone, PartialEq)]
pub struct WholeArm {
    /// Per joint name.
    pub drives: BTreeMap<String, DriveParams>,
    /// Coulomb friction coefficient across the normal (`robot.tangential_friction_coefficient`).
    pub tangential_friction_coefficient: f64,
    /// Scan speeds of each row's speed search (`robot.check.whole_arm_scan_points`).
    pub scan_points: usize,
}

/// The default coefficient of friction between a robot's cover and a person (skin or
/// clothing): 0.5. Published values for dry skin against polymers and textiles lie
/// between about 0.2 and 0.8 (M.-D. Derler and L.-C. Gerhardt, "Tribology of skin", Tribol.
/// Lett. 2012); friction lets the contact carry torque of joints that have no lever along
/// the normal, which can only raise the static clamp bound. A user with measurements
/// states their own.
pub const DEFAULT_TANGENTIAL_FRICTION_COEFFICIENT: f64 = 0.5;

/// Scan speeds of the whole-arm speed search (geometric from the search's start to its
/// stop), then bisection: fewer than the lumped model's 800 because each evaluation is a
/// joint-space run.
pub const DEFAULT_WHOLE_ARM_SCAN_POINTS: usize = 48;

impl Default for WholeArm {
    fn default() -> Self {
        WholeArm {
            drives: BTreeMap::new(),
            tangential_friction_coefficient: DEFAULT_TANGENTIAL_FRICTION_COEFFICIENT,
            scan_points: DEFAULT_WHOLE_ARM_SCAN_POINTS,
        }
    }
}

/// Two unit tangents across `n`.
fn tangents(n: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let seed = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = (seed - n * n.dot(&seed)).normalize();
    let t2 = n.cross(&t1);
    [t1, t2]
}

/// What [`build`] needs of the check.
pub(crate) struct Inputs<'a> {
    pub robot: &'a Robot,
    pub base: &'a ImpactParams,
    pub whole_arm: &'a WholeArm,
    /// Whether the scenario's actuator inertia is added to every joint.
    pub add_actuator_inertia: bool,
    /// The armature the scenario states per joint.
    pub stated_armature: &'a dyn Fn(&str) -> bool,
}

/// The whole-arm contact at a sample and its static clamp bound: `config` the robot at the
/// sample, the point on `link` (link frame), `normal` into the region, `qdot` the
/// programmed joint velocity, `decel` each free joint's braking deceleration,
/// `body` clamped or free, `contact` the cover and region springs.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    inp: &Inputs<'_>,
    config: &Configuration<'_>,
    link: usize,
    point_link_m: &[f64; 3],
    normal: &[f64; 3],
    qdot: &[f64],
    decel: &[f64],
    body: BodySupport,
    contact: hpea_contact::ContactModel,
) -> Result<(ArmContact, StaticClamp), String> {
    let n_vec = Unit::new_normalize(Vector3::from(*normal)).into_inner();
    let (_, jac) = config.point_jacobian(link, &Vector3::from(*point_link_m));
    let a = jac.transpose() * n_vec;
    let [t1, t2] = tangents(&n_vec);
    let at1 = jac.transpose() * t1;
    let at2 = jac.transpose() * t2;
    let g = config.gravity_torque_nm(&Vector3::new(0.0, 0.0, -STANDARD_GRAVITY_M_PER_S2));
    let mut m = config.mass_matrix().clone();
    let free: Vec<&hpea_robot::Joint> = inp.robot.free_joints().collect();
    let e = &inp.base.electric;
    let mut drives = Vec::with_capacity(free.len());
    for (i, j) in free.iter().enumerate() {
        if j.kind == hpea_robot::JointKind::Prismatic {
            return Err(format!(
                "joint `{}` is prismatic: the whole-arm model's drives are rotary",
                j.name
            ));
        }
        if inp.add_actuator_inertia && !(inp.stated_armature)(&j.name) {
            m[(i, i)] += e.actuator_inertia_kg_m2;
        }
        let over = inp
            .whole_arm
            .drives
            .get(&j.name)
            .cloned()
            .unwrap_or_default();
        let limit = over
            .torque_limit_nm
            .or_else(|| j.limits.as_ref().map(|l| l.effort).filter(|x| *x > 0.0))
            .ok_or_else(|| {
                format!(
                    "joint `{}` has no torque limit: its URDF effort is 0 or missing; state robot.drives.{}.torque_limit_nm",
                    j.name, j.name
                )
            })?;
        let inertia = m[(i, i)];
        let (kp, kd) = hpea_impact::model::pd_gains_from_bandwidth(
            inertia,
            over.bandwidth_hz.unwrap_or(e.bandwidth_hz),
            over.damping_ratio.unwrap_or(e.damping_ratio),
        );
        drives.push(JointDrive {
            name: j.name.clone(),
            torque_limit_nm: limit,
            position_gain_nm_per_rad: kp,
            derivative_gain_nm_s_per_rad: kd,
            feedforward_torque_nm: 0.0,
            kinetic_friction_nm: over
                .kinetic_friction_nm
                .unwrap_or(e.friction.kinetic_torque_nm),
            static_friction_nm: over
                .static_friction_nm
                .unwrap_or(e.friction.static_torque_nm),
            viscous_friction_nm_s_per_rad: over
                .viscous_friction_nm_s_per_rad
                .unwrap_or(e.friction.viscous_nm_s_per_rad),
            zero_velocity_band_rad_per_s: DEFAULT_JOINT_BAND_RAD_PER_S,
            stop_deceleration_rad_per_s2: decel[i],
            brake_torque_nm: over.brake_torque_nm.unwrap_or(limit),
        });
    }
    let arm = ArmContact {
        drives,
        mass_matrix_kg_m2: m,
        gravity_torque_nm: g,
        normal_jacobian_m: a,
        tangent_jacobian_m: [at1, at2],
        joint_velocity_rad_per_s: nalgebra_vector(qdot),
        contact,
        body,
        tangential_friction_coefficient: inp.whole_arm.tangential_friction_coefficient,
        gravity_compensation: true,
    };
    arm.validate().map_err(|e| e.to_string())?;
    let limits: Vec<f64> = arm.drives.iter().map(|d| d.torque_limit_nm).collect();
    let clamp = hpea_arm::static_clamp_force(
        arm.normal_jacobian_m.as_slice(),
        [
            arm.tangent_jacobian_m[0].as_slice(),
            arm.tangent_jacobian_m[1].as_slice(),
        ],
        arm.gravity_torque_nm.as_slice(),
        &limits,
        arm.tangential_friction_coefficient,
    );
    Ok((arm, clamp))
}

fn nalgebra_vector(x: &[f64]) -> nalgebra::DVector<f64> {
    nalgebra::DVector::from_column_slice(x)
}

/// The whole-arm run's settings from the scenario's `[simulation]` and the row's stop.
pub(crate) fn simulation(base: &ImpactParams, stop: ProtectiveStopParams) -> ArmSimulation {
    let s = &base.simulation;
    ArmSimulation {
        dt_s: s.dt_s,
        controller_period_s: s.controller_period_s,
        observe: Observe::Settled(s.settling.max_observation_s),
        initial_state: s.initial_state,
        controllers_enabled: s.controllers_enabled,
        stop: Some(stop),
        max_excursion: s.settling.max_excursion_m,
        max_joint_excursion_rad: hpea_arm::model::DEFAULT_MAX_JOINT_EXCURSION_RAD,
        hold_s: s.settling.hold_s,
        record_trace: false,
    }
}
