//! Tests of the lumped impact integrator (`hpea_impact::sim`, section VII of Rouzbeh et al.
//! 2019) against models with known solutions, in the style of diffsol's test models: a free
//! mass on a linear contact spring (closed form), energy conservation of the velocity-Verlet
//! step, the zero-order hold of the sampled controllers, the pneumatic force delay of eq. 37,
//! the protective-stop timing, the settling criteria of `settle.rs`, and invariants under
//! proptest.
//!
//! Every test names the property it checks, and a comment says which wrong implementation
//! makes it fail. No expected value here is produced by the code under test: the references
//! are closed forms (mass-spring, elastic two-body collision), the controller laws of eqs. 32,
//! 36-38 evaluated on the recorded state, or the timing rules stated in the docs.

use hpea_impact::params::FrictionParams;
use hpea_impact::{
    simulate, Actuator, AfterStop, ContactPointModel, ImpactParams, ImpactResult, Observation,
    ProtectiveStopParams, RunOptions, SettledBy, Trace,
};
use proptest::prelude::*;

const TRACE: RunOptions = RunOptions {
    record_trace: true,
    max_trace_rows: 0,
};

fn no_friction() -> FrictionParams {
    FrictionParams {
        kinetic_torque_nm: 0.0,
        static_torque_nm: 0.0,
        viscous_nm_s_per_rad: 0.0,
    }
}

/// The paper's parameters with the controllers off, no friction and the default linear
/// undamped contact law: a free mass (or, pneumatic and hybrid, the arm and piston coupled
/// by `K_air`) hitting the spring `K_hc`. Observed for a fixed `window_s`.
fn free_mass_on_spring(speed_m_per_s: f64, contact_distance_m: f64, window_s: f64) -> ImpactParams {
    let mut p = ImpactParams::paper();
    p.simulation.controllers_enabled = false;
    p.simulation.speed_m_per_s = speed_m_per_s;
    p.simulation.contact_distance_m = contact_distance_m;
    p.simulation.observation = Observation::Window;
    p.simulation.window_s = window_s;
    p.electric.friction = no_friction();
    p.pneumatic.friction = no_friction();
    p
}

/// The electric arm's mass at the contact point, eq. 30, computed here from the paper's
/// Table 1-2 inertias (not by the crate): `(I_actuator + I_link) / d_i^2`.
fn electric_mass_kg(p: &ImpactParams) -> f64 {
    (p.electric.actuator_inertia_kg_m2 + p.link.inertia_kg_m2)
        / p.simulation.contact_distance_m.powi(2)
}

/// `K_hc = K_h K_c / (K_h + K_c)`, eq. 41, computed here.
fn series_stiffness_n_per_m(p: &ImpactParams) -> f64 {
    let (k_h, k_c) = (
        p.contact.body_stiffness_n_per_m,
        p.contact.cover_stiffness_n_per_m,
    );
    k_h * k_c / (k_h + k_c)
}

fn run(p: &ImpactParams, a: Actuator, o: RunOptions) -> ImpactResult {
    simulate(p, a, o).unwrap_or_else(|e| panic!("{a}: {e}"))
}

fn trace_of(r: &ImpactResult) -> &Trace {
    r.trace.as_ref().expect("trace was asked for")
}

fn steps_per_sample(p: &ImpactParams) -> usize {
    (p.simulation.controller_period_s / p.simulation.dt_s).round() as usize
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn clip(f: f64, limit: f64) -> f64 {
    f.clamp(-limit, limit)
}

// ---------------------------------------------------------------------------------------
// Closed form: a free mass on a linear spring.
// ---------------------------------------------------------------------------------------

/// A mass `m` hitting a linear spring `k` at `v` (no drive, no friction, no damping) reaches
/// `F_peak = v sqrt(k m)` after a quarter period and leaves after `pi sqrt(m/k)`.
///
/// Tolerance: velocity Verlet is second order; its frequency error on a linear oscillator is
/// `(omega dt)^2 / 24` and its amplitude error and the sampling of the peak at whole steps
/// are below `(omega dt)^2 / 8` each, so both relative errors are bounded by `(omega dt)^2`
/// (1.1e-6 at the paper's dt = 10 us). Catches: a first-order scheme (error ~ omega dt =
/// 1e-3), a wrong mass reduction (eq. 30) or series stiffness (eq. 41), a contact law that
/// is not `K_hc x`, and a loss-of-contact time that is not interpolated between steps.
#[test]
fn free_mass_on_linear_spring_matches_closed_form_peak_and_contact_duration() {
    for (v, d_i) in [(0.25, 0.7), (1.0, 0.7), (0.1, 0.4), (2.0, 1.2)] {
        let p = free_mass_on_spring(v, d_i, 0.2);
        let (m, k) = (electric_mass_kg(&p), series_stiffness_n_per_m(&p));
        let omega = (k / m).sqrt();
        let tol = (omega * p.simulation.dt_s).powi(2);
        let r = run(&p, Actuator::Electric, RunOptions::default());
        let f_peak = v * (k * m).sqrt();
        let duration = std::f64::consts::PI / omega;
        assert!(
            rel_err(r.peak_force_n, f_peak) <= tol,
            "v = {v}, d_i = {d_i}: peak {} N, closed form {f_peak} N (tolerance {tol:.1e})",
            r.peak_force_n
        );
        let lost = r.contact_lost_time_s.expect("the mass leaves the spring");
        assert!(
            rel_err(lost, duration) <= tol,
            "v = {v}, d_i = {d_i}: contact lasted {lost} s, closed form {duration} s"
        );
        // The peak comes half-way through the contact (a quarter period), at a whole step.
        assert!(
            (r.time_of_peak_s - 0.5 * duration).abs() <= p.simulation.dt_s,
            "peak at {} s, closed form {} s",
            r.time_of_peak_s,
            0.5 * duration
        );
        assert_eq!(r.contact_count, 1, "one contact, then the mass flies off");
        assert_eq!(r.first_contact_peak_force_n, r.peak_force_n);
        // The deflections follow from the peak through the two springs in series (eq. 41).
        assert!(
            rel_err(
                r.max_body_deflection_m,
                f_peak / p.contact.body_stiffness_n_per_m
            ) <= tol
        );
        assert!(
            rel_err(
                r.max_cover_deflection_m,
                f_peak / p.contact.cover_stiffness_n_per_m
            ) <= tol
        );
    }
}

/// Without damping the mass leaves the spring at the speed it came in with (a conservative
/// force), and the energy `m v^2/2 + k x^2/2` along the trace stays within `(omega dt)^2` of
/// its initial value: bounded, not drifting, at every step of the contact.
///
/// Catches: explicit Euler or any non-symplectic update (the energy grows every period), a
/// velocity update with only the old or only the new acceleration (first order, energy
/// error ~ omega dt), and a contact force evaluated at the wrong position.
#[test]
fn undamped_rebound_speed_equals_approach_speed_and_energy_is_conserved() {
    let v0 = 0.25;
    let p = free_mass_on_spring(v0, 0.7, 0.05);
    let (m, k) = (electric_mass_kg(&p), series_stiffness_n_per_m(&p));
    let tol = ((k / m).sqrt() * p.simulation.dt_s).powi(2);
    let r = run(&p, Actuator::Electric, TRACE);
    let tr = trace_of(&r);
    let v_out = *tr.arm_velocity_m_per_s.last().unwrap();
    assert!(
        rel_err(-v_out, v0) <= tol,
        "rebound at {v_out} m/s after an approach at {v0} m/s"
    );
    let e0 = 0.5 * m * v0 * v0;
    let drift = energy_drift(tr, m, k, e0);
    assert!(
        drift <= tol,
        "energy drift {drift:.2e} > (omega dt)^2 = {tol:.1e}"
    );
}

/// Largest relative deviation of `m v^2/2 + k max(x, 0)^2/2` from `e0` along the trace.
fn energy_drift(tr: &Trace, m: f64, k: f64, e0: f64) -> f64 {
    tr.arm_position_m
        .iter()
        .zip(&tr.arm_velocity_m_per_s)
        .map(|(&x, &v)| {
            let pen = x.max(0.0);
            ((0.5 * m * v * v + 0.5 * k * pen * pen) - e0).abs() / e0
        })
        .fold(0.0, f64::max)
}

/// The energy error of the velocity-Verlet step is second order: halving `dt` divides the
/// largest deviation by about 4 (between 3 and 5 here).
///
/// Catches: a first-order step (ratio about 2) and a scheme whose energy error does not
/// shrink with `dt` at all (ratio about 1, e.g. an error in the contact-onset handling).
#[test]
fn verlet_energy_error_is_second_order_in_the_step() {
    let v0 = 0.5;
    let drifts: Vec<f64> = [1e-4, 5e-5, 2.5e-5]
        .iter()
        .map(|&dt| {
            let mut p = free_mass_on_spring(v0, 0.7, 0.05);
            p.simulation.dt_s = dt;
            let (m, k) = (electric_mass_kg(&p), series_stiffness_n_per_m(&p));
            let r = run(&p, Actuator::Electric, TRACE);
            energy_drift(trace_of(&r), m, k, 0.5 * m * v0 * v0)
        })
        .collect();
    for w in drifts.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.0..=5.0).contains(&ratio),
            "energy errors {drifts:?}: halving dt divided the error by {ratio:.2}, not ~4"
        );
    }
}

/// A free body region (Annex A two-body model, `contact.body_mass_kg`) hit by the free arm:
/// the closed form of the elastic collision of two masses through a spring. The peak is
/// `v sqrt(k mu)` with the reduced mass `mu = m m_H/(m + m_H)`, the contact lasts
/// `pi sqrt(mu/k)`, and afterwards the body moves away at `2 m v/(m + m_H)` while the arm
/// moves at `(m - m_H) v/(m + m_H)`. The run then settles as *separated*.
///
/// Catches: the free body treated as constrained (peak `v sqrt(k m)`, 16 % higher here),
/// the contact force not applied to the body (no reduced mass), and a separated test that
/// fires before the hold time (or never).
#[test]
fn free_body_collision_matches_two_body_closed_form_and_settles_as_separated() {
    let v0 = 0.25;
    let m_h = 4.4; // ISO/TS 15066 Table A.3, skull and forehead.
    let mut p = free_mass_on_spring(v0, 0.7, 0.05);
    p.contact.body_mass_kg = Some(m_h);
    p.simulation.observation = Observation::Settled;
    let (m, k) = (electric_mass_kg(&p), series_stiffness_n_per_m(&p));
    let mu = m * m_h / (m + m_h);
    let tol = ((k / mu).sqrt() * p.simulation.dt_s).powi(2);
    let r = run(&p, Actuator::Electric, TRACE);
    let f_peak = v0 * (k * mu).sqrt();
    assert!(
        rel_err(r.peak_force_n, f_peak) <= tol,
        "peak {} N, two-body closed form {f_peak} N",
        r.peak_force_n
    );
    let duration = std::f64::consts::PI * (mu / k).sqrt();
    let lost = r.contact_lost_time_s.expect("the bodies separate");
    assert!(
        rel_err(lost, duration) <= tol,
        "contact {lost} s vs {duration} s"
    );
    let v_arm = (m - m_h) / (m + m_h) * v0;
    let v_out = *trace_of(&r).arm_velocity_m_per_s.last().unwrap();
    assert!(
        (v_out - v_arm).abs() <= tol * v0,
        "arm leaves at {v_out} m/s, closed form {v_arm} m/s"
    );
    // Separated: settled by the free-body test, one hold time after the contact was lost
    // (rounded to the controller samples it is evaluated at).
    assert!(r.settled, "{:?}", r.settling);
    assert_eq!(r.settling.settled_by, Some(SettledBy::Separated));
    let at = r.settling.settled_at_s.unwrap();
    let hold = p.simulation.settling.hold_s;
    let t_s = p.simulation.controller_period_s;
    assert!(
        at >= lost + hold - t_s && at <= lost + hold + 2.0 * t_s,
        "separated at {at} s; contact lost at {lost} s, hold {hold} s"
    );
    assert_eq!(
        r.settling.force_bound_n, None,
        "no energy bound for a free body"
    );
    assert!(
        (r.observed_s - at).abs() < 1e-9,
        "observation ends when it settled"
    );
}

// ---------------------------------------------------------------------------------------
// Homogeneity: without controllers and friction the model is linear.
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// With controllers and friction off, every actuator's model is a linear spring-mass
    /// system started from the unloaded surface at the speed `v`, and the one-sided contact
    /// law `K_hc max(x, 0)` is positively homogeneous: the whole response scales with `v`,
    /// so the peak at `lambda v` is `lambda` times the peak at `v` (and grows with speed),
    /// at every contact distance.
    ///
    /// Catches: a contact law with an offset or a nonlinear term, a piston or initial air
    /// spring preload that does not vanish with the drive off, and a speed applied to only
    /// some of the bodies.
    #[test]
    fn uncontrolled_frictionless_peak_scales_linearly_with_speed(
        a in prop::sample::select(Actuator::ALL.to_vec()),
        v in 0.05_f64..1.5,
        lambda in 1.1_f64..3.0,
        d_i in 0.4_f64..1.2,
    ) {
        let slow = run(&free_mass_on_spring(v, d_i, 0.05), a, RunOptions::default());
        let fast = run(&free_mass_on_spring(lambda * v, d_i, 0.05), a, RunOptions::default());
        prop_assert!(fast.peak_force_n > slow.peak_force_n);
        prop_assert!(
            rel_err(fast.peak_force_n, lambda * slow.peak_force_n) <= 1e-9,
            "{}: peak {} N at {} m/s but {} N at {} m/s",
            a, slow.peak_force_n, v, fast.peak_force_n, lambda * v
        );
    }
}

// ---------------------------------------------------------------------------------------
// Sampled controllers: zero-order hold and the pneumatic delay of eq. 37.
// ---------------------------------------------------------------------------------------

/// The paper's run observed over a fixed window with every step recorded.
fn paper_window(a: Actuator, window_s: f64) -> (ImpactParams, ImpactResult) {
    let mut p = ImpactParams::paper();
    p.simulation.observation = Observation::Window;
    p.simulation.window_s = window_s;
    let r = run(&p, a, TRACE);
    (p, r)
}

/// The main actuator's command of eq. 32 (electric) or eq. 36 (pneumatic and hybrid) from
/// the recorded state at trace row `n`: `F_ff - K_P e - K_D e'`, clipped to the limit, with
/// `e = x_r - x_d` and `e' = x_r' - v_0` (the desired trajectory moves at `v_0`).
fn main_command(m: &ContactPointModel, tr: &Trace, v0: f64, n: usize) -> f64 {
    let e = tr.arm_position_m[n] - tr.desired_position_m[n];
    let de = tr.arm_velocity_m_per_s[n] - v0;
    clip(
        m.friction_compensation_n - m.position_gain_n_per_m * e - m.derivative_gain_n_s_per_m * de,
        m.actuator_force_limit_n,
    )
}

/// A control law evaluated on trace row `n` (the model, the trace, `v_0`, `n`).
type Law = fn(&ContactPointModel, &Trace, f64, usize) -> f64;

/// The hybrid's motor command of eq. 38, clipped.
fn motor_command(m: &ContactPointModel, tr: &Trace, v0: f64, n: usize) -> f64 {
    let e = tr.arm_position_m[n] - tr.desired_position_m[n];
    let de = tr.arm_velocity_m_per_s[n] - v0;
    clip(
        -m.motor_position_gain_n_per_m * e - m.motor_derivative_gain_n_s_per_m * de,
        m.motor_force_limit_n.unwrap(),
    )
}

/// Trace row `i` (time `i dt`) holds the forces that acted over the step from `(i-1) dt` to
/// `i dt`. A controller sampled at step `n` (a multiple of the steps per sample `S`) with
/// the state of row `n` therefore first shows in row `n + 1`, and the force may change
/// between rows `i-1` and `i` only when `i - 1` is a multiple of `S`.
///
/// The held value is the control law evaluated on the state at the sample instant: the
/// electric force (eq. 32) and the hybrid's motor force (eq. 38) equal the law at the last
/// sample, at every step.
///
/// Catches: a controller evaluated at every integration step (continuous control), one
/// sampled with a state one step late or early, and a hold that is not a hold (e.g. the
/// command interpolated between samples).
#[test]
fn controller_output_changes_only_at_samples_and_holds_the_law_at_the_sample() {
    for a in [Actuator::Electric, Actuator::Hybrid] {
        let (p, r) = paper_window(a, 0.05);
        let tr = trace_of(&r);
        let s = steps_per_sample(&p);
        let v0 = p.simulation.speed_m_per_s;
        let (held, law): (&[f64], Law) = match a {
            Actuator::Electric => (&tr.actuator_force_n, main_command),
            _ => (&tr.motor_force_n, motor_command),
        };
        let mut changes = 0;
        for i in 1..held.len() {
            if held[i] != held[i - 1] {
                changes += 1;
                assert_eq!(
                    (i - 1) % s,
                    0,
                    "{a}: the held force changed between rows {} and {i}, not at a sample",
                    i - 1
                );
            }
            // The value held over the step (i-1 -> i) is the law at the last sample.
            let n = (i - 1) / s * s;
            let expected = law(&r.model, tr, v0, n);
            assert!(
                (held[i] - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                "{a}: row {i} holds {} N, the law at the sample {n} gives {expected} N",
                held[i]
            );
        }
        // Not vacuous: the controller did act, at several samples (the hybrid's motor is
        // saturated for most of this window).
        assert!(
            changes >= 5,
            "{a}: only {changes} changes of the held force"
        );
    }
}

/// Eq. 37: the pneumatic force delivered at `t` is the force commanded at `t - t_d`, and
/// before `t_d` has passed it is the force commanded in the initial state. With the trace,
/// the force delivered over step `m` is the command of the sample `floor((m - D)/S)` (D the
/// delay in steps), or the initial command while `m < D`. Checked for the paper's 5 ms, for
/// 3 ms and for no delay, on the pneumatic and the hybrid.
///
/// Catches: a delay off by one step or one sample, a delay rounded to whole samples, the
/// history indexed from the wrong end, and a delayed force that starts at zero instead of
/// the initial command.
#[test]
fn pneumatic_force_is_the_command_delayed_by_exactly_t_d() {
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        for t_d in [0.005, 0.003, 0.0] {
            let mut p = ImpactParams::paper();
            p.simulation.observation = Observation::Window;
            p.simulation.window_s = 0.05;
            p.pneumatic.force_delay_s = t_d;
            let r = run(&p, a, TRACE);
            let tr = trace_of(&r);
            let s = steps_per_sample(&p);
            let d = (t_d / p.simulation.dt_s).round() as usize;
            let v0 = p.simulation.speed_m_per_s;
            // The initial command: zero error, zero error rate (InitialState::ZeroError).
            let initial = clip(
                r.model.friction_compensation_n,
                r.model.actuator_force_limit_n,
            );
            let f = &tr.actuator_force_n;
            assert_eq!(f[0], initial);
            for (i, &delivered) in f.iter().enumerate().skip(1) {
                let m = i - 1;
                let expected = if m < d {
                    initial
                } else {
                    main_command(&r.model, tr, v0, (m - d) / s * s)
                };
                assert!(
                    (delivered - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                    "{a}, t_d = {t_d} s: row {i} delivers {delivered} N, the command {t_d} s earlier was {expected} N"
                );
            }
        }
    }
}

/// A step: a protective stop that vents the pneumatic actuator commands zero force at the
/// sample the stop takes effect; the delivered force is exactly zero from `t_d` later on,
/// and not before.
///
/// Catches: a vent that cuts the delivered force at once (no delay) or later than `t_d`.
#[test]
fn vented_pneumatic_force_steps_to_zero_exactly_t_d_after_the_stop() {
    let mut p = ImpactParams::paper();
    p.simulation.observation = Observation::Window;
    p.simulation.window_s = 0.1;
    p.stop = Some(ProtectiveStopParams {
        after: AfterStop::Vent,
        ..ProtectiveStopParams::force(20.0)
    });
    let r = run(&p, Actuator::Pneumatic, TRACE);
    let dt = p.simulation.dt_s;
    let stop_step = (r.stop_time_s.expect("the stop took effect") / dt).round() as usize;
    let d = (p.pneumatic.force_delay_s / dt).round() as usize;
    let f = &trace_of(&r).actuator_force_n;
    assert!(
        stop_step + d + 10 < f.len(),
        "window too short for the test"
    );
    // Row i holds the force over step i-1: zero from step stop_step + d on.
    assert_ne!(
        f[stop_step + d],
        0.0,
        "the force was cut before t_d had passed"
    );
    assert!(
        f[stop_step + d + 1..].iter().all(|&x| x == 0.0),
        "the vented force is not zero from t_d after the stop on"
    );
}

// ---------------------------------------------------------------------------------------
// Protective stop timing.
// ---------------------------------------------------------------------------------------

/// The detector fires at the first controller sample at which the watched quantity has
/// reached its threshold (the contact force, or `|x_r - x_d|`), and the stop takes effect
/// the reaction time later, rounded up to a whole sample: 0 -> 0, 2.5 ms -> 3 samples,
/// 10 ms -> 10, 10.5 ms -> 11 at the paper's 1 ms period. With `track`, the desired
/// position is frozen from then on.
///
/// Catches: detection between samples or one sample late, a reaction time rounded down or
/// to the nearest sample, and a stop that does not freeze the set point.
#[test]
fn protective_stop_detects_at_first_sample_past_threshold_and_acts_after_rounded_up_reaction() {
    let reactions = [(0.0, 0_u64), (0.0025, 3), (0.01, 10), (0.0105, 11)];
    for a in Actuator::ALL {
        for (detector, threshold) in [("force", 30.0), ("position", 2e-3)] {
            for (reaction_s, samples) in reactions {
                let mut p = ImpactParams::paper();
                p.simulation.observation = Observation::Window;
                p.simulation.window_s = 0.2;
                let mut stop = if detector == "force" {
                    ProtectiveStopParams::force(threshold)
                } else {
                    ProtectiveStopParams::position_error(threshold)
                };
                stop.reaction_time_s = reaction_s;
                p.stop = Some(stop);
                let r = run(&p, a, TRACE);
                let tr = trace_of(&r);
                let s = steps_per_sample(&p);
                let dt = p.simulation.dt_s;
                let watched = |n: usize| match detector {
                    "force" => tr.impact_force_n[n],
                    _ => (tr.arm_position_m[n] - tr.desired_position_m[n]).abs(),
                };
                let first = (0..tr.time_s.len())
                    .step_by(s)
                    .find(|&n| watched(n) >= threshold)
                    .unwrap_or_else(|| panic!("{a} {detector}: threshold never reached"));
                let ctx = format!("{a}, {detector} detector, reaction {reaction_s} s");
                let detected = r.detection_time_s.expect("the detector fired");
                assert!(
                    (detected - first as f64 * dt).abs() < 1e-9,
                    "{ctx}: detected at {detected} s, first sample past the threshold at {} s",
                    first as f64 * dt
                );
                let stop_at = r.stop_time_s.expect("the stop took effect");
                let expected = detected + samples as f64 * p.simulation.controller_period_s;
                assert!(
                    (stop_at - expected).abs() < 1e-9,
                    "{ctx}: stop at {stop_at} s, expected {expected} s"
                );
                assert_eq!(r.after_stop, Some(AfterStop::Track));
                // Track: x_d frozen from the stop on.
                let k = (stop_at / dt).round() as usize;
                let x_frozen = tr.desired_position_m[k];
                assert!(
                    tr.desired_position_m[k..].iter().all(|&x| x == x_frozen),
                    "{ctx}: the desired position still moves after the stop"
                );
                assert!(tr.desired_position_m[k - 1] < x_frozen || k == 0);
                let after = r.peak_force_after_stop_n.unwrap();
                let tail_max = tr.impact_force_n[k..].iter().copied().fold(0.0, f64::max);
                assert!(
                    (after - tail_max).abs() <= 1e-12 * (1.0 + tail_max),
                    "{ctx}: peak after stop {after} N, trace says {tail_max} N"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Settling criteria (settle.rs), one targeted case each.
// ---------------------------------------------------------------------------------------

/// Criterion 1, "saturated for good": the paper's electric run saturates against the head
/// and settles by the energy bound. The bound must really bound the future: observed for
/// 2 s instead, no later force exceeds `max(peak, F_bound)` by more than the band (the
/// caveat of settle.rs: the Karnopp creep inside the zero-velocity band), nor `F_bound` itself
/// by more than the band. The same for the
/// pneumatic run, which settles only at the 5 s cap with a bound above its peak.
///
/// Catches: an energy bound that leaves out a term (kinetic energy of the piston, the air
/// spring, the drive force), saturation treated as permanent when it is not, and a verdict
/// force that is the peak alone when the bound is larger.
#[test]
fn energy_bound_settles_a_saturated_run_and_bounds_every_later_force() {
    for (a, later_window_s) in [(Actuator::Electric, 2.0), (Actuator::Pneumatic, 10.0)] {
        let p = ImpactParams::paper();
        let r = run(&p, a, RunOptions::default());
        assert!(r.settled, "{a}: {:?}", r.settling);
        assert_eq!(r.settling.settled_by, Some(SettledBy::EnergyBound), "{a}");
        assert!(
            r.actuator_saturated,
            "{a}: settled by the bound without saturation"
        );
        let bound = r.settling.force_bound_n.expect("energy bound");
        let assessed = r.assessed_force_n();
        assert_eq!(assessed, bound.max(r.peak_force_n));
        let at = r.settling.settled_at_s.unwrap();
        let mut w = p.clone();
        w.simulation.observation = Observation::Window;
        w.simulation.window_s = later_window_s;
        let long = run(&w, a, TRACE);
        let tr = trace_of(&long);
        let band = p.simulation.settling.band_n(r.peak_force_n);
        let later_max = tr
            .time_s
            .iter()
            .zip(&tr.impact_force_n)
            .filter(|(&t, _)| t >= at)
            .map(|(_, &f)| f)
            .fold(0.0, f64::max);
        assert!(
            later_max <= bound + band,
            "{a}: after settling at {at} s the force reached {later_max} N, above the bound {bound} N + band {band} N"
        );
        // The window run is the same run: identical up to the settling time.
        assert_eq!(long.peak_force_n.max(r.peak_force_n), long.peak_force_n);
    }
}

/// The energy bound of an uncontrolled, frictionless, undamped run is a closed form: the
/// drive is fixed (zero) from the start, the energy is the kinetic energy at contact onset,
/// `M v^2/2` with `M` everything that moves (the electric arm; for the pneumatic and hybrid
/// the arm `M_r - M_p` and the piston `M_p` together, both at `v` with the air spring
/// unstretched), and the largest spring force it allows is `F_bound = v sqrt(K_hc M)`. The
/// electric arm reaches it (its peak); the pneumatic arm does not (part of the energy stays
/// in the piston and the air spring), and its verdict is taken on the bound.
///
/// Tolerance: the discrete energy of velocity Verlet is within `(omega dt)^2` of the true
/// one, with `omega^2 = (K_hc + K_air)/m_arm + K_air/m_p` bounding the highest mode.
///
/// Catches: an energy bound that leaves out a body's kinetic energy or the air spring's
/// energy, a wrong factor in `F + sqrt(F^2 + 2 K_hc V)`, and a bound not reported for a
/// fixed drive.
#[test]
fn energy_bound_of_an_uncontrolled_run_is_the_closed_form_from_its_kinetic_energy() {
    let v0 = 0.25;
    for a in Actuator::ALL {
        let mut p = free_mass_on_spring(v0, 0.7, 0.05);
        p.simulation.observation = Observation::Settled;
        let k = series_stiffness_n_per_m(&p);
        let d2 = p.simulation.contact_distance_m.powi(2);
        let (m_total, omega2) = match a {
            Actuator::Electric => {
                let m = electric_mass_kg(&p);
                (m, k / m)
            }
            _ => {
                let m = (p.pneumatic.actuator_inertia_kg_m2 + p.link.inertia_kg_m2) / d2;
                let m_p = p.pneumatic.piston_equivalent_mass_kg;
                let k_air = p.pneumatic.air.table_stiffness_n_per_m;
                (m, (k + k_air) / (m - m_p) + k_air / m_p)
            }
        };
        let tol = omega2 * p.simulation.dt_s.powi(2);
        let r = run(&p, a, RunOptions::default());
        assert!(r.settled, "{a}: {:?}", r.settling);
        assert_eq!(r.settling.settled_by, Some(SettledBy::EnergyBound), "{a}");
        let bound = r.settling.force_bound_n.unwrap();
        let expected = v0 * (k * m_total).sqrt();
        assert!(
            rel_err(bound, expected) <= tol,
            "{a}: energy bound {bound} N, closed form v sqrt(K_hc M) = {expected} N"
        );
        assert!(
            r.peak_force_n <= bound * (1.0 + tol),
            "{a}: peak above the bound"
        );
        assert_eq!(r.assessed_force_n(), bound.max(r.peak_force_n));
    }
}

/// Criterion 2, "stationary": after a protective stop with `track` the set point is fixed;
/// the electric arm comes to rest pressing on the head and the run settles as stationary
/// once force and velocity stayed within their bands for the hold time. Observed longer,
/// the force indeed stays within the band of its value at settling.
///
/// Without friction: with the paper's Karnopp friction the stopped electric arm creeps at
/// the zero-velocity band speed (1 mm/s, the caveat of settle.rs) and its force wanders by
/// several newtons, so that run never settles (it is INCONCLUSIVE, which is conservative).
///
/// Catches: a stationary test that does not wait the hold time, ignores the velocity, or
/// fires while the set point still moves.
#[test]
fn stationary_settles_a_stopped_arm_at_rest_after_the_hold_time() {
    let mut p = ImpactParams::paper();
    p.electric.friction = no_friction();
    p.stop = Some(ProtectiveStopParams::force(30.0));
    let a = Actuator::Electric;
    let r = run(&p, a, RunOptions::default());
    assert!(r.settled, "{:?}", r.settling);
    assert_eq!(r.settling.settled_by, Some(SettledBy::Stationary));
    let at = r.settling.settled_at_s.unwrap();
    let stop_at = r.stop_time_s.unwrap();
    let hold = p.simulation.settling.hold_s;
    assert!(
        at >= stop_at + hold - 1e-9,
        "settled at {at} s, stop at {stop_at} s"
    );
    let mut w = p.clone();
    w.simulation.observation = Observation::Window;
    w.simulation.window_s = at + 1.0;
    let long = run(&w, a, TRACE);
    let tr = trace_of(&long);
    let band = p.simulation.settling.band_n(r.peak_force_n);
    let vb = p.simulation.settling.velocity_band_m_per_s;
    for (i, &t) in tr.time_s.iter().enumerate() {
        if t >= at - hold {
            assert!(
                (tr.impact_force_n[i] - r.final_force_n).abs() <= band,
                "at {t} s the force is {} N, the settled force {} N",
                tr.impact_force_n[i],
                r.final_force_n
            );
            assert!(tr.arm_velocity_m_per_s[i].abs() <= vb, "moving at {t} s");
        }
    }
}

/// Not settled: a run cut off by `max_observation_s` before anything settles is not settled
/// and says why, naming the setting; it is observed for exactly that long.
///
/// Catches: a run that ends at the cap reported as settled (a PASS on a partial result).
#[test]
fn run_cut_off_at_the_observation_cap_is_not_settled_and_says_why() {
    let mut p = ImpactParams::paper();
    p.simulation.settling.max_observation_s = 0.01;
    for a in Actuator::ALL {
        let r = run(&p, a, RunOptions::default());
        assert!(!r.settled, "{a}: settled within 10 ms: {:?}", r.settling);
        assert_eq!(r.settling.settled_by, None);
        let why = r.settling.reason.as_deref().unwrap_or_default();
        assert!(why.contains("max_observation_s"), "{a}: {why}");
        assert!(
            (r.observed_s - 0.01).abs() < 1e-9,
            "{a}: observed {}",
            r.observed_s
        );
        assert!(!r.observed_contact().settled);
    }
}

/// Unbounded: a response that carries the arm beyond `max_excursion_m` ends at once, is not
/// settled, and says so (here the free arm rebounding off a free body, with a 5 cm limit).
///
/// Catches: an excursion test that is never evaluated, or whose result is dropped.
#[test]
fn run_leaving_the_excursion_limit_is_not_settled_and_says_unbounded() {
    let mut p = free_mass_on_spring(0.25, 0.7, 0.05);
    p.contact.body_mass_kg = Some(4.4);
    p.simulation.observation = Observation::Settled;
    p.simulation.settling.max_excursion_m = 0.05;
    let r = run(&p, Actuator::Electric, RunOptions::default());
    assert!(!r.settled);
    let why = r.settling.reason.as_deref().unwrap_or_default();
    assert!(
        why.contains("without bound") && why.contains("max_excursion_m"),
        "{why}"
    );
    // The gap opens at (v_h - v_r) = v0 (elastic collision): 5 cm after about 0.2 s.
    assert!(r.observed_s < 0.3, "observed {} s", r.observed_s);
}

// ---------------------------------------------------------------------------------------
// Invariants and determinism.
// ---------------------------------------------------------------------------------------

/// Recording the trace splits the integration into one-step segments; the summary must not
/// change by a bit.
///
/// Catches: segment boundaries that change the arithmetic (e.g. a re-evaluation of the
/// forces at every segment start), which would make the trace show another run.
#[test]
fn recording_the_trace_does_not_change_the_result() {
    for a in Actuator::ALL {
        let mut p = ImpactParams::paper();
        p.stop = Some(ProtectiveStopParams::force(40.0));
        let plain = run(&p, a, RunOptions::default());
        let mut traced = run(&p, a, TRACE);
        traced.trace = None;
        assert_eq!(plain, traced, "{a}");
    }
}

fn check_invariants(p: &ImpactParams, r: &ImpactResult) -> Result<(), TestCaseError> {
    let a = r.actuator;
    for (name, x) in [
        ("peak", r.peak_force_n),
        ("time of peak", r.time_of_peak_s),
        ("first contact peak", r.first_contact_peak_force_n),
        ("final force", r.final_force_n),
        ("observed", r.observed_s),
        ("body deflection", r.max_body_deflection_m),
        ("cover deflection", r.max_cover_deflection_m),
        ("assessed", r.assessed_force_n()),
    ] {
        prop_assert!(x.is_finite() && x >= 0.0, "{}: {} = {}", a, name, x);
    }
    prop_assert!(
        r.peak_force_n >= r.final_force_n,
        "{}: final force above the peak",
        a
    );
    prop_assert!(r.peak_force_n >= r.first_contact_peak_force_n);
    prop_assert!(r.assessed_force_n() >= r.peak_force_n);
    let cap = p.simulation.settling.max_observation_s;
    prop_assert!(
        r.observed_s <= cap * (1.0 + 1e-12),
        "{}: observed {} s > {} s",
        a,
        r.observed_s,
        cap
    );
    prop_assert!(r.time_of_peak_s <= r.observed_s + 1e-12);
    if r.settled {
        prop_assert!(r.settling.settled_by.is_some() && r.settling.reason.is_none());
        prop_assert!(r.settling.settled_at_s.unwrap() <= r.observed_s + 1e-12);
    } else {
        prop_assert!(
            r.settling.reason.is_some(),
            "{}: not settled without a reason",
            a
        );
    }
    prop_assert_eq!(r.contact_lost, r.contact_lost_time_s.is_some());
    if let Some(b) = r.settling.force_bound_n {
        prop_assert!(b.is_finite());
    }
    if let Some(t) = r.stop_time_s {
        prop_assert!(t >= r.detection_time_s.unwrap());
        prop_assert!(r.peak_force_after_stop_n.unwrap() <= r.peak_force_n);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Over speeds, contact distances, actuators, payloads and optional stops, every result
    /// is finite, the peak is at least the final and the first-contact force, the assessed
    /// force is at least the peak, the observation stays within the 5 s cap, and a run that
    /// did not settle says why.
    ///
    /// Catches: a peak that misses the last step, an assessed force below the peak (a
    /// non-conservative verdict), an observation that overruns its cap, and an unsettled
    /// result without a reason.
    #[test]
    fn every_result_is_finite_conservative_and_within_the_observation_cap(
        a in prop::sample::select(Actuator::ALL.to_vec()),
        v in 0.0_f64..2.0,
        d_i in 0.3_f64..1.2,
        payload_kg in 0.0_f64..3.0,
        stop in prop::option::of((10.0_f64..200.0, 0.0_f64..0.05,
            prop::sample::select(vec![AfterStop::Track, AfterStop::Hold, AfterStop::Vent]))),
    ) {
        let mut p = ImpactParams::paper();
        p.simulation.speed_m_per_s = v;
        p.simulation.contact_distance_m = d_i;
        p.payload.mass_kg = payload_kg;
        p.stop = stop.map(|(f, t, after)| ProtectiveStopParams {
            reaction_time_s: t,
            after,
            ..ProtectiveStopParams::force(f)
        });
        let r = simulate(&p, a, RunOptions::default());
        let r = r.map_err(|e| TestCaseError::fail(format!("{a}: {e}")))?;
        check_invariants(&p, &r)?;
    }
}
