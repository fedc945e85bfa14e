//! The whole-arm model (`hpea-arm`, issue 23): the `n = 1` case against the lumped model,
//! the static clamp against the torque box with gravity written out here, the two-body
//! closed form with the drives off, energy with everything dissipative off, and a stuck arm
//! that keeps its position.

use hpea_arm::{
    lumped::electric_joint, simulate as simulate_arm, ArmContact, ArmSimulation, BodySupport,
    JointDrive, Observe,
};
use hpea_contact::{ContactDamping, ContactModel};
use hpea_impact::{InitialState, Observation, ProtectiveStopParams, StopCategory};
use hpea_robot::{Robot, Unit, Vector3};
use nalgebra::DVector;

use super::*;

const UR5E: &str = include_str!("../../../../robots/ur5e.urdf");

/// Viscous joint friction of the static-clamp cases: it damps the saturated joint's
/// oscillation on the contact spring and gives no torque at rest, so the equilibrium is the
/// torque box's.
const VISCOUS_NM_S_PER_RAD: f64 = 0.5;

/// The position gain of the joints in these cases, N m/rad (at most half `M_ii / T_s^2`).
const STIFF_GAIN_NM_PER_RAD: f64 = 3000.0;

/// How long a static-clamp case presses, s: the binding drive's set point runs ahead at
/// 0.05 rad/s until its error saturates the drive, then the arm settles.
const CLAMP_WINDOW_S: f64 = 15.0;

/// `Check::WholeArmN1EqualsLumped`: the largest relative difference of the peak, the first
/// contact's peak and the final force between the whole-arm model on the paper's one joint
/// and `hpea impact` (the lumped model), over Fig. 7's electric run and a grid of speeds,
/// distances and stops.
pub(crate) fn n1_equals_lumped() -> Result<Value, String> {
    let mut worst: f64 = 0.0;
    let mut runs = 0;
    let stops: [Option<ProtectiveStopParams>; 3] = [
        None,
        Some(ProtectiveStopParams::force(60.0)),
        Some(ProtectiveStopParams::with_category(StopCategory::One)),
    ];
    for &(v, d) in &[(0.25, 0.7), (0.05, 0.3), (0.1, 0.5), (0.6, 0.9), (1.2, 0.4)] {
        for stop in &stops {
            let mut p = ImpactParams::paper();
            p.simulation.speed_m_per_s = v;
            p.simulation.contact_distance_m = d;
            p.simulation.observation = Observation::Window;
            p.simulation.window_s = 0.4;
            p.stop = stop.clone();
            let l = simulate(&p, Actuator::Electric, RunOptions::default()).map_err(|e| err(&e))?;
            let (arm, sim) = electric_joint(&p).map_err(|e| err(&e))?;
            let w = simulate_arm(&arm, &sim).map_err(|e| err(&e))?;
            for (a, b) in [
                (w.peak_force_n, l.peak_force_n),
                (w.first_contact_peak_force_n, l.first_contact_peak_force_n),
                (w.final_force_n, l.final_force_n),
            ] {
                worst = worst.max((a - b).abs() / b.abs().max(1e-3));
            }
            runs += 1;
        }
    }
    Ok(Value::Against {
        value: worst,
        reference: 0.0,
        detail: format!("{runs} runs (Fig. 7 and a grid of 5 points x 3 stops)"),
    })
}

/// The UR5e at `q`, a contact at the flange (wrist_3_link, 0.1 m out) pressing straight
/// down on a clamped body (`n = -z`), the joints' URDF efforts as limits.
fn ur5e_contact(q: &[f64]) -> Result<(ArmContact, Vec<f64>), String> {
    let robot = Robot::from_urdf_str(UR5E, &[]).map_err(|e| err(&e))?;
    let c = robot.configuration(q, &[0.0; 6]).map_err(|e| err(&e))?;
    let link = robot.link_index("wrist_3_link").map_err(|e| err(&e))?;
    let n = Unit::new_normalize(Vector3::new(0.0, 0.0, -1.0)).into_inner();
    let (_, jac) = c.point_jacobian(link, &Vector3::new(0.0, 0.0, 0.1));
    let a = jac.transpose() * n;
    let t1 = jac.transpose() * Vector3::x();
    let t2 = jac.transpose() * Vector3::y();
    let g = c.gravity_torque_nm(&Vector3::new(0.0, 0.0, -9.80665));
    let limits: Vec<f64> = robot
        .free_joints()
        .map(|j| j.limits.as_ref().map_or(0.0, |l| l.effort))
        .collect();
    let m = c.mass_matrix().clone();
    let drives = robot
        .free_joints()
        .enumerate()
        .map(|(i, j)| {
            // Stiff position loops (the torque box assumes every joint holds up to its
            // limit), capped at half of M_ii / T_s^2 so that the loop sampled at 1 ms stays
            // stable on a light joint.
            let kp = STIFF_GAIN_NM_PER_RAD.min(0.5 * m[(i, i)] / 1e-6);
            let kd = 2.0 * 0.7 * (kp * m[(i, i)]).sqrt();
            JointDrive {
                name: j.name.clone(),
                torque_limit_nm: limits[i],
                position_gain_nm_per_rad: kp,
                derivative_gain_nm_s_per_rad: kd,
                feedforward_torque_nm: 0.0,
                kinetic_friction_nm: 0.0,
                static_friction_nm: 0.0,
                viscous_friction_nm_s_per_rad: VISCOUS_NM_S_PER_RAD,
                zero_velocity_band_rad_per_s: 1e-3,
                stop_deceleration_rad_per_s2: 1.0,
                brake_torque_nm: 0.0,
            }
        })
        .collect();
    Ok((
        ArmContact {
            drives,
            mass_matrix_kg_m2: m,
            gravity_torque_nm: g,
            normal_jacobian_m: a,
            tangent_jacobian_m: [t1, t2],
            joint_velocity_rad_per_s: DVector::zeros(6),
            contact: ContactModel::new(75_000.0, 25_000.0, ContactDamping::None),
            body: BodySupport::Clamped,
            tangential_friction_coefficient: 0.0,
            gravity_compensation: true,
        },
        limits,
    ))
}

fn window(t: f64, trace: bool) -> ArmSimulation {
    ArmSimulation {
        dt_s: 1e-5,
        controller_period_s: 1e-3,
        observe: Observe::Window(t),
        initial_state: InitialState::ZeroError,
        controllers_enabled: true,
        stop: None,
        max_excursion: 1.0,
        max_joint_excursion_rad: hpea_arm::model::DEFAULT_MAX_JOINT_EXCURSION_RAD,
        hold_s: 0.5,
        record_trace: trace,
    }
}

/// `Check::WholeArmStaticClamp`: at the UR5e pose `q_rad`, the joint whose torque box binds
/// first (computed here: `f_i = (tau_max,i - sign(a_i) g_i) / |a_i|`, the smallest over
/// joints with `a_i = (J^T n)_i != 0`, gravity `g` from `hpea-robot`) moves into the body,
/// the others hold their position; the force the whole arm settles at with that drive
/// saturated, against the bound.
pub(crate) fn static_clamp(case: &Case) -> Result<Value, String> {
    let q = case.q_rad.clone().ok_or("case needs q_rad")?;
    let (mut arm, limits) = ur5e_contact(&q)?;
    let a = arm.normal_jacobian_m.clone();
    let g = arm.gravity_torque_nm.clone();
    let (mut bound, mut k) = (f64::INFINITY, 0);
    for i in 0..6 {
        if a[i].abs() > 1e-9 {
            let f = (limits[i] - a[i].signum() * g[i]) / a[i].abs();
            if f < bound {
                (bound, k) = (f, i);
            }
        }
    }
    if !bound.is_finite() || bound <= 0.0 {
        return Err(format!(
            "no positive torque-box bound at this pose ({bound})"
        ));
    }
    arm.joint_velocity_rad_per_s[k] = 0.05 * a[k].signum();
    let r = simulate_arm(&arm, &window(CLAMP_WINDOW_S, false)).map_err(|e| err(&e))?;
    if r.observed_s < CLAMP_WINDOW_S - 1e-9 {
        return Err(format!(
            "the run ended at {} s: {:?}",
            r.observed_s, r.unsettled_reason
        ));
    }
    let lp = hpea_arm::static_clamp_force(
        a.as_slice(),
        [
            arm.tangent_jacobian_m[0].as_slice(),
            arm.tangent_jacobian_m[1].as_slice(),
        ],
        g.as_slice(),
        &limits,
        0.0,
    );
    Ok(Value::Against {
        value: r.final_force_n,
        reference: bound,
        detail: format!(
            "binding joint {} (a = {:.4} m, g = {:.2} N m); hpea_arm::static_clamp_force {:.3} N; peak {:.1} N",
            arm.drives[k].name,
            a[k],
            g[k],
            lp.force_n.unwrap_or(f64::NAN),
            r.peak_force_n
        ),
    })
}

/// `Check::WholeArmTwoBodyDrivesOff`: the UR5e at `q_rad`, every joint moving at a joint
/// velocity that gives 0.5 m/s into a free chest (`m_H = 40 kg`, 25 N/mm, cover 25 kN/m),
/// drives and friction off: the peak against `v sqrt(mu k)` with `m_R = 1/(a^T M^-1 a)`.
pub(crate) fn two_body_drives_off(case: &Case) -> Result<Value, String> {
    let q = case.q_rad.clone().ok_or("case needs q_rad")?;
    let (mut arm, _) = ur5e_contact(&q)?;
    arm.gravity_torque_nm = DVector::zeros(6);
    arm.contact = ContactModel::new(25_000.0, 25_000.0, ContactDamping::None);
    arm.body = BodySupport::Free {
        effective_mass_kg: 40.0,
    };
    let a = arm.normal_jacobian_m.clone();
    // Along a: a^T w = |a|^2 s = v.
    let v = 0.5;
    arm.joint_velocity_rad_per_s = &a * (v / a.norm_squared());
    for d in &mut arm.drives {
        d.viscous_friction_nm_s_per_rad = 0.0;
    }
    let mut sim = window(0.3, false);
    sim.controllers_enabled = false;
    let r = simulate_arm(&arm, &sim).map_err(|e| err(&e))?;
    let minv = arm
        .mass_matrix_kg_m2
        .clone()
        .try_inverse()
        .ok_or("M not invertible")?;
    let m_r = 1.0 / a.dot(&(&minv * &a));
    let mu = 40.0 * m_r / (40.0 + m_r);
    let k = 25_000.0 * 25_000.0 / 50_000.0;
    Ok(Value::Against {
        value: r.peak_force_n,
        reference: v * (mu * k).sqrt(),
        detail: format!("m_R = {m_r:.3} kg, mu = {mu:.3} kg, k = {k} N/m, v = {v} m/s"),
    })
}

/// `Check::WholeArmEnergy`: the UR5e at `q_rad` hitting a clamped body at 0.5 m/s with
/// drives, friction, gravity and damping off: the largest relative change of
/// `w^T M w / 2 + K x^2 / 2` over 1 s.
pub(crate) fn energy(case: &Case) -> Result<Value, String> {
    let q = case.q_rad.clone().ok_or("case needs q_rad")?;
    let (mut arm, _) = ur5e_contact(&q)?;
    arm.gravity_torque_nm = DVector::zeros(6);
    let a = arm.normal_jacobian_m.clone();
    arm.joint_velocity_rad_per_s = &a * (0.5 / a.norm_squared());
    for d in &mut arm.drives {
        d.viscous_friction_nm_s_per_rad = 0.0;
    }
    let mut sim = window(1.0, true);
    sim.controllers_enabled = false;
    let r = simulate_arm(&arm, &sim).map_err(|e| err(&e))?;
    let tr = r.trace.ok_or("no trace")?;
    let k = arm.contact.series_stiffness_n_per_m;
    let m = &arm.mass_matrix_kg_m2;
    let e = |i: usize| {
        let w = DVector::from_vec(tr.joint_velocity_rad_per_s[i].clone());
        let x = tr.indentation_m[i].max(0.0);
        0.5 * w.dot(&(m * &w)) + 0.5 * k * x * x
    };
    let e0 = e(0);
    let worst = (0..tr.time_s.len())
        .map(|i| (e(i) - e0).abs() / e0)
        .fold(0.0, f64::max);
    Ok(Value::Against {
        value: worst,
        reference: 0.0,
        detail: format!(
            "peak {:.1} N, {} steps",
            r.peak_force_n,
            tr.time_s.len() - 1
        ),
    })
}

/// `Check::WholeArmStick`: the UR5e at `q_rad` pressing on a clamped body with joint
/// friction and a category 2 stop (the rest position held): the largest joint displacement
/// between 5 s and 10 s, rad (zero: a stuck arm keeps its position).
pub(crate) fn stick(case: &Case) -> Result<Value, String> {
    let q = case.q_rad.clone().ok_or("case needs q_rad")?;
    let (mut arm, _) = ur5e_contact(&q)?;
    for d in &mut arm.drives {
        d.kinetic_friction_nm = 2.0;
        d.static_friction_nm = 3.0;
        d.viscous_friction_nm_s_per_rad = 0.5;
    }
    let a = arm.normal_jacobian_m.clone();
    arm.joint_velocity_rad_per_s = &a * (0.05 / a.norm_squared());
    let mut sim = window(10.0, true);
    let mut stop = ProtectiveStopParams::force(40.0);
    stop.category = Some(StopCategory::Two);
    sim.stop = Some(stop);
    let r = simulate_arm(&arm, &sim).map_err(|e| err(&e))?;
    if r.observed_s < 10.0 - 1e-9 {
        return Err(format!(
            "the run ended at {} s: {:?}",
            r.observed_s, r.unsettled_reason
        ));
    }
    let tr = r.trace.ok_or("no trace")?;
    let from = tr
        .time_s
        .iter()
        .position(|&t| t >= 5.0)
        .ok_or("short trace")?;
    let last = tr.joint_displacement_rad.last().ok_or("empty trace")?;
    let worst = tr.joint_displacement_rad[from..]
        .iter()
        .flat_map(|dq| dq.iter().zip(last).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max);
    Ok(Value::Against {
        value: worst,
        reference: 0.0,
        detail: format!(
            "force left {:.2} N, detection at {:?} s",
            r.final_force_n, r.detection_time_s
        ),
    })
}
