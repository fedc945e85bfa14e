//! Validation of the whole-arm model against closed forms and conservation laws (issue 23):
//! energy with drives, friction and damping off; the two-body peak with the drives off; a
//! stuck arm that keeps its position; the static clamp bound against the settled force.

use hpea_arm::{
    simulate, static_clamp_force, ArmContact, ArmSimulation, BodySupport, JointDrive, Observe,
};
use hpea_contact::{ContactDamping, ContactModel};
use hpea_impact::{InitialState, ProtectiveStopParams, StopCategory};
use nalgebra::{DMatrix, DVector};

/// A three-joint arm with a full (coupled) mass matrix.
fn arm(body: BodySupport) -> ArmContact {
    let l = DMatrix::from_row_slice(3, 3, &[1.1, 0.0, 0.0, 0.4, 0.7, 0.0, -0.2, 0.15, 0.3]);
    let m = &l * l.transpose();
    let drive = |name: &str, kp: f64| JointDrive {
        name: name.into(),
        torque_limit_nm: 150.0,
        position_gain_nm_per_rad: kp,
        derivative_gain_nm_s_per_rad: 2.0 * 0.7 * kp.sqrt(),
        feedforward_torque_nm: 0.0,
        kinetic_friction_nm: 0.0,
        static_friction_nm: 0.0,
        viscous_friction_nm_s_per_rad: 0.0,
        zero_velocity_band_rad_per_s: 1e-3,
        stop_deceleration_rad_per_s2: 2.0,
        brake_torque_nm: 0.0,
    };
    ArmContact {
        drives: vec![drive("a", 4000.0), drive("b", 2500.0), drive("c", 900.0)],
        mass_matrix_kg_m2: m,
        gravity_torque_nm: DVector::from_vec(vec![0.0, -20.0, -6.0]),
        normal_jacobian_m: DVector::from_vec(vec![0.45, 0.3, 0.1]),
        tangent_jacobian_m: [
            DVector::from_vec(vec![0.0, 0.2, -0.15]),
            DVector::from_vec(vec![0.1, 0.0, 0.05]),
        ],
        joint_velocity_rad_per_s: DVector::from_vec(vec![0.4, 0.3, -0.2]),
        contact: ContactModel::new(150_000.0, 25_000.0, ContactDamping::None),
        body,
        tangential_friction_coefficient: 0.0,
        gravity_compensation: true,
    }
}

fn sim(observe: Observe) -> ArmSimulation {
    ArmSimulation {
        dt_s: 1e-5,
        controller_period_s: 1e-3,
        observe,
        initial_state: InitialState::ZeroError,
        controllers_enabled: true,
        stop: None,
        max_excursion: 1.0,
        max_joint_excursion_rad: hpea_arm::model::DEFAULT_MAX_JOINT_EXCURSION_RAD,
        hold_s: 0.05,
        record_trace: true,
    }
}

/// Drives, friction and damping off: the kinetic energy, the contact spring's energy and
/// gravity's potential are conserved to the integrator's order over 1 s.
#[test]
fn energy_is_conserved_with_everything_dissipative_off() {
    let mut a = arm(BodySupport::Clamped);
    a.gravity_torque_nm = DVector::from_vec(vec![0.0, 0.0, 0.0]);
    let mut s = sim(Observe::Window(1.0));
    s.controllers_enabled = false;
    let r = simulate(&a, &s).unwrap();
    let tr = r.trace.unwrap();
    let m = &a.mass_matrix_kg_m2;
    let k = a.contact.series_stiffness_n_per_m;
    let energy = |i: usize| {
        let w = DVector::from_vec(tr.joint_velocity_rad_per_s[i].clone());
        let x = tr.indentation_m[i].max(0.0);
        0.5 * w.dot(&(m * &w)) + 0.5 * k * x * x
    };
    let e0 = energy(0);
    let worst = (0..tr.time_s.len())
        .map(|i| (energy(i) - e0).abs() / e0)
        .fold(0.0, f64::max);
    assert!(
        r.peak_force_n > 10.0,
        "the arm must hit: {}",
        r.peak_force_n
    );
    assert!(worst < 1e-5, "relative energy error {worst}");
}

/// Drives off, a free body, no joint friction: the peak is the two-body closed form of
/// ISO/TS 15066 Annex A with the cover in series, `v sqrt(mu k)`, `mu` the reduced mass of
/// the arm's reflected mass along the normal (Khatib 1995) and the body's `m_H`.
#[test]
fn drives_off_free_body_is_the_two_body_closed_form() {
    for m_h in [0.6, 4.4, 40.0] {
        let mut a = arm(BodySupport::Free {
            effective_mass_kg: m_h,
        });
        a.gravity_torque_nm = DVector::zeros(3);
        let mut s = sim(Observe::Window(0.3));
        s.controllers_enabled = false;
        s.record_trace = false;
        let r = simulate(&a, &s).unwrap();
        let minv = a.mass_matrix_kg_m2.clone().try_inverse().unwrap();
        let m_u = 1.0 / a.normal_jacobian_m.dot(&(&minv * &a.normal_jacobian_m));
        let mu = 1.0 / (1.0 / m_u + 1.0 / m_h);
        let v = a.approach_speed_m_per_s();
        let want = v * (mu * a.contact.series_stiffness_n_per_m).sqrt();
        let rel = (r.peak_force_n - want).abs() / want;
        assert!(
            rel < 1e-6,
            "m_H {m_h}: {} vs {want} ({rel})",
            r.peak_force_n
        );
    }
}

/// With joint friction, a stop that holds (category 2) and the body clamped, the arm comes
/// to rest against the body and stays exactly where it stopped: a stuck joint does not
/// creep (Karnopp's stuck branch sets the velocity to zero).
#[test]
fn a_stuck_arm_keeps_its_position_for_ten_seconds() {
    let mut a = arm(BodySupport::Clamped);
    for d in &mut a.drives {
        d.kinetic_friction_nm = 2.0;
        d.static_friction_nm = 3.0;
        d.viscous_friction_nm_s_per_rad = 0.5;
    }
    a.joint_velocity_rad_per_s = DVector::from_vec(vec![0.02, 0.01, 0.0]);
    let mut s = sim(Observe::Window(10.0));
    let mut stop = ProtectiveStopParams::force(40.0);
    stop.category = Some(StopCategory::Two);
    s.stop = Some(stop);
    let r = simulate(&a, &s).unwrap();
    let tr = r.trace.unwrap();
    let last = tr.joint_displacement_rad.last().unwrap().clone();
    // From 5 s on the position does not move at all.
    let from = tr.time_s.iter().position(|&t| t >= 5.0).unwrap();
    for (i, dq) in tr.joint_displacement_rad[from..].iter().enumerate() {
        assert_eq!(dq, &last, "moved at t = {}", tr.time_s[from + i]);
    }
    assert!(r.final_force_n > 0.0);
    // And the settled observation says the same: settled, the same force.
    let mut s2 = s.clone();
    s2.observe = Observe::Settled(10.0);
    s2.record_trace = false;
    let r2 = simulate(&a, &s2).unwrap();
    assert!(r2.settled, "{:?}", r2.unsettled_reason);
    assert_eq!(r2.final_force_n, r.final_force_n);
    assert!(r2.observed_s < 10.0);
}

/// A clamped arm whose drives keep pushing (no stop) saturates and presses with the static
/// clamp bound: the settled force equals the largest static force the torque box allows
/// (here one joint limits), within the zero-velocity band's share.
#[test]
fn a_saturated_clamp_presses_with_the_static_bound() {
    let mut a = arm(BodySupport::Clamped);
    for d in &mut a.drives {
        d.kinetic_friction_nm = 0.5;
        d.static_friction_nm = 0.5;
        d.torque_limit_nm = 40.0;
    }
    // Only the first joint moves; the others hold their position.
    a.joint_velocity_rad_per_s = DVector::from_vec(vec![0.5, 0.0, 0.0]);
    a.normal_jacobian_m = DVector::from_vec(vec![0.45, 0.0, 0.0]);
    let mut s = sim(Observe::Settled(5.0));
    s.record_trace = false;
    let r = simulate(&a, &s).unwrap();
    let tau: Vec<f64> = a.drives.iter().map(|d| d.torque_limit_nm).collect();
    let b = static_clamp_force(
        a.normal_jacobian_m.as_slice(),
        [
            a.tangent_jacobian_m[0].as_slice(),
            a.tangent_jacobian_m[1].as_slice(),
        ],
        a.gravity_torque_nm.as_slice(),
        &tau,
        0.0,
    )
    .force_n
    .unwrap();
    // (tau_max - g_1)/a_1 with the static friction of joint 1 holding back at most f_s/a_1.
    assert!(r.settled, "{:?}", r.unsettled_reason);
    assert!(
        r.final_force_n <= b * (1.0 + 1e-9),
        "{} above the bound {b}",
        r.final_force_n
    );
    assert!(
        r.final_force_n >= b - 0.5 / 0.45 - 1e-6,
        "{} far below the bound {b}",
        r.final_force_n
    );
}
