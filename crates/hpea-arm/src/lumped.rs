//! The lumped model's one-joint arm as a whole-arm contact (the `n = 1` case): the paper's
//! electric joint of `hpea-impact` (section VII, Table 2) at joint level, so that the
//! whole-arm model can be checked against the lumped model on the runs of Fig. 7 and any
//! grid of speeds and distances (validation case `whole_arm_n1_equals_lumped`).

use hpea_impact::{ImpactParams, Observation};
use nalgebra::{DMatrix, DVector};

use crate::model::{ArmContact, ArmError, ArmSimulation, BodySupport, JointDrive, Observe};

/// The electric joint of `params` as an [`ArmContact`] and its [`ArmSimulation`]: the joint
/// inertia `I_actuator + I_link + m_p d_p^2` (eq. 30 times `d_i^2`), the lever `d_i` along the
/// normal, the PD gains of eqs. 33-35 at joint level (`K_P = I omega_n^2`), the torque limit,
/// the friction torques and the zero-velocity band over `d_i` (rad/s), no gravity torque,
/// no friction across the normal, the stop's deceleration on the joint.
pub fn electric_joint(params: &ImpactParams) -> Result<(ArmContact, ArmSimulation), ArmError> {
    params
        .validate()
        .map_err(|e| hpea_fmt::InvalidParameter::new("params", e.to_string(), "valid"))?;
    let sim = &params.simulation;
    let d = sim.contact_distance_m;
    let e = &params.electric;
    let inertia = e.actuator_inertia_kg_m2
        + params.link.inertia_kg_m2
        + params.payload.mass_kg * params.payload.distance_m.powi(2);
    let (kp, kd) =
        hpea_impact::model::pd_gains_from_bandwidth(inertia, e.bandwidth_hz, e.damping_ratio);
    let drive = JointDrive {
        name: "joint".into(),
        torque_limit_nm: e.max_torque_nm,
        position_gain_nm_per_rad: kp,
        derivative_gain_nm_s_per_rad: kd,
        feedforward_torque_nm: 0.0,
        kinetic_friction_nm: e.friction.kinetic_torque_nm,
        static_friction_nm: e.friction.static_torque_nm,
        viscous_friction_nm_s_per_rad: e.friction.viscous_nm_s_per_rad,
        zero_velocity_band_rad_per_s: sim.zero_velocity_band_m_per_s / d,
        stop_deceleration_rad_per_s2: params
            .stop
            .as_ref()
            .map_or(1.0, |s| s.deceleration_rad_per_s2),
        // The lumped model has no holding brake (`hpea_impact::StopCategory`).
        brake_torque_nm: 0.0,
    };
    let arm = ArmContact {
        drives: vec![drive],
        mass_matrix_kg_m2: DMatrix::from_element(1, 1, inertia),
        gravity_torque_nm: DVector::zeros(1),
        normal_jacobian_m: DVector::from_element(1, d),
        tangent_jacobian_m: [DVector::zeros(1), DVector::zeros(1)],
        joint_velocity_rad_per_s: DVector::from_element(1, sim.speed_m_per_s / d),
        contact: params.contact.model(),
        body: match params.contact.body_mass_kg {
            None => BodySupport::Clamped,
            Some(m) => BodySupport::Free {
                effective_mass_kg: m,
            },
        },
        tangential_friction_coefficient: 0.0,
        gravity_compensation: true,
    };
    let run = ArmSimulation {
        dt_s: sim.dt_s,
        controller_period_s: sim.controller_period_s,
        observe: match sim.observation {
            Observation::Window => Observe::Window(sim.window_s),
            Observation::Settled => Observe::Settled(sim.settling.max_observation_s),
        },
        initial_state: sim.initial_state,
        controllers_enabled: sim.controllers_enabled,
        stop: params.stop.clone(),
        max_excursion: sim.settling.max_excursion_m,
        // The lumped model's contact is along a fixed line whatever the joint angle.
        max_joint_excursion_rad: f64::MAX,
        hold_s: sim.settling.hold_s,
        record_trace: false,
    };
    Ok((arm, run))
}
