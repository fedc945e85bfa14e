//! Tests of the IEC 60204-1 stop categories and of the momentum observer in the lumped model
//! (issue 14): category 0 removes the drive after the reaction time, category 1 decelerates
//! the desired motion at `deceleration_rad_per_s2 d_i` and then removes it, category 2
//! decelerates and holds the rest position with power kept; a category alone detects with
//! the momentum observer (De Luca and Mattone 2005) on the sampled velocity and the
//! actuator force the controller knows.
//!
//! The references are closed forms (a free mass on the contact spring once the drive is
//! off, the constant-deceleration set point, the observer's first-order response to the
//! true contact torque) or another run with the reaction stated without a category. Each
//! test says which wrong implementation makes it fail.

use hpea_impact::params::FrictionParams;
use hpea_impact::{
    simulate, Actuator, AfterStop, Detector, ImpactParams, ImpactResult, Observation,
    ObserverTrace, ProtectiveStopParams, RunOptions, StopCategory, Trace,
};

const TRACE: RunOptions = RunOptions {
    record_trace: true,
    max_trace_rows: 0,
};

fn run(p: &ImpactParams, a: Actuator, o: RunOptions) -> ImpactResult {
    simulate(p, a, o).unwrap_or_else(|e| panic!("{a}: {e}"))
}

fn trace_of(r: &ImpactResult) -> &Trace {
    r.trace.as_ref().expect("trace was asked for")
}

/// The paper's impact with a stop of category `c` (the momentum observer detects),
/// observed for a fixed 0.3 s: a drive that is off is fixed for good, so the settled
/// observation would end at the stop on the energy bound (conservative: the force left is
/// then the force at the stop), before the force has decayed.
fn category(c: StopCategory) -> ImpactParams {
    let mut p = ImpactParams::paper();
    p.stop = Some(ProtectiveStopParams::with_category(c));
    p.simulation.observation = Observation::Window;
    p.simulation.window_s = 0.3;
    p
}

/// The step (trace row) the stop took effect at.
fn stop_row(r: &ImpactResult) -> usize {
    (r.stop_time_s.expect("the stop took effect") / r.dt_s).round() as usize
}

/// `K_hc = K_h K_c / (K_h + K_c)`, eq. 41, computed here.
fn series_stiffness_n_per_m(p: &ImpactParams) -> f64 {
    let (k_h, k_c) = (
        p.contact.body_stiffness_n_per_m,
        p.contact.cover_stiffness_n_per_m,
    );
    k_h * k_c / (k_h + k_c)
}

/// Category 0, electric, no friction: once the drive is off (the stop's step on) the arm is
/// a free mass on the contact spring, so from the state `(x_s, v_s)` at the stop the force
/// is `K_hc (x_s cos(w tau) + v_s/w sin(w tau))` while positive, then zero (the arm flies
/// off at constant speed), `w = sqrt(K_hc/M_r)`.
///
/// Tolerance: velocity Verlet's phase error on a linear oscillator is `(w dt)^2/24` per
/// radian and its amplitude error below `(w dt)^2/8`; over the `w tau` radians observed the
/// force error is below `(w dt)^2 (1 + w tau)` of the amplitude. Catches: a drive left on
/// after the stop (the controller would keep pressing: the force would not fall to zero),
/// a drive cut at the detection instead of after the reaction time (the state at the stop
/// row would not be where the free motion starts), and any holding force.
#[test]
fn category_0_electric_force_after_the_stop_is_the_free_mass_on_the_spring() {
    let mut p = category(StopCategory::Zero);
    p.electric.friction = FrictionParams {
        kinetic_torque_nm: 0.0,
        static_torque_nm: 0.0,
        viscous_nm_s_per_rad: 0.0,
    };
    let r = run(&p, Actuator::Electric, TRACE);
    assert_eq!(r.stop_category, Some(StopCategory::Zero));
    assert_eq!(r.detector, Some(Detector::MomentumObserver));
    let td = r.detection_time_s.expect("the observer detects the head");
    let ts = r.stop_time_s.unwrap();
    // Effective one reaction time (10 ms, whole samples) after the detection.
    assert!(
        (ts - td - 0.01).abs() < 1e-9,
        "detected {td} s, stopped {ts} s"
    );
    let tr = trace_of(&r);
    let s = stop_row(&r);
    let (x_s, v_s) = (tr.arm_position_m[s], tr.arm_velocity_m_per_s[s]);
    assert!(x_s > 0.0, "still in contact at the stop: {x_s} m");
    let k = series_stiffness_n_per_m(&p);
    let m = r.model.equivalent_mass_kg;
    let w = (k / m).sqrt();
    let amp = k * (x_s * x_s + (v_s / w).powi(2)).sqrt();
    let mut left = false;
    let mut worst = 0.0_f64;
    let mut tau_max = 0.0;
    for j in s + 1..tr.time_s.len() {
        // Row j holds the force held over step j-1: zero from the stop's step on.
        assert_eq!(tr.actuator_force_n[j], 0.0, "drive on at row {j}");
        let tau = (j - s) as f64 * r.dt_s;
        let x = x_s * (w * tau).cos() + v_s / w * (w * tau).sin();
        left |= x <= 0.0 || w * tau > std::f64::consts::PI;
        let f = if left { 0.0 } else { k * x };
        worst = worst.max((tr.impact_force_n[j] - f).abs());
        tau_max = tau;
    }
    let tol = (w * r.dt_s).powi(2) * (1.0 + w * tau_max.min(std::f64::consts::PI / w));
    assert!(left, "the arm never left the head after the drive was cut");
    assert!(
        worst <= tol * amp,
        "largest difference {worst} N from the free oscillation (amplitude {amp} N, tolerance {} N)",
        tol * amp
    );
    assert_eq!(r.final_force_n, 0.0);
}

/// Category 0 with the paper's friction: the drive is exactly zero from the stop on, and
/// the only force left to hold the arm against the head is static friction: the final
/// force is at most `f_s` at the contact point, and well below category 2's (power kept).
///
/// Catches: a category 0 that keeps tracking (the force left would be the controller's
/// saturated push, some 56 N), and a category 2 that removes power.
#[test]
fn category_0_electric_leaves_at_most_static_friction_and_category_2_keeps_pressing() {
    let c0 = run(&category(StopCategory::Zero), Actuator::Electric, TRACE);
    let tr = trace_of(&c0);
    let s = stop_row(&c0);
    assert!(tr.actuator_force_n[s + 1..].iter().all(|&f| f == 0.0));
    let f_s = c0.model.static_friction_n;
    assert!(
        c0.final_force_n <= f_s,
        "force left {} N with the drive off, static friction {f_s} N",
        c0.final_force_n
    );
    assert_eq!(c0.after_stop, Some(AfterStop::Vent));
    let c2 = run(&category(StopCategory::Two), Actuator::Electric, TRACE);
    assert_eq!(c2.after_stop, Some(AfterStop::Track));
    assert!(
        c2.final_force_n > c0.final_force_n + 1.0,
        "category 2 left {} N, category 0 {} N",
        c2.final_force_n,
        c0.final_force_n
    );
}

/// The set point of categories 1 and 2, in closed form from the stop on: from `x_s` at the
/// approach speed `v_0`, `x_d = x_s + v_0 tau - a tau^2/2` with `a = deceleration d_i` until
/// `tau = v_0/a`, then `x_s + v_0^2/(2a)` for good. Category 2 keeps the drive on at rest
/// (the controllers hold the rest position: the desired position no longer moves, the arm
/// comes to rest pressing); category 1 cuts it at the first controller sample at rest.
///
/// Catches: a deceleration in rad/s^2 applied as m/s^2 (no `d_i`), a set point frozen at
/// once (category 0's), a ramp that never ends, power removed in category 2 or kept in
/// category 1.
#[test]
fn categories_1_and_2_decelerate_the_set_point_then_cut_or_keep_the_drive() {
    for c in [StopCategory::One, StopCategory::Two] {
        for a in [Actuator::Electric, Actuator::Pneumatic, Actuator::Hybrid] {
            let mut p = category(c);
            // A slower deceleration than the default, so that the ramp lasts 72 ms.
            p.stop.as_mut().unwrap().deceleration_rad_per_s2 = 5.0;
            let r = run(&p, a, TRACE);
            let tr = trace_of(&r);
            let s = stop_row(&r);
            let d_i = p.simulation.contact_distance_m;
            let acc = 5.0 * d_i;
            let v0 = p.simulation.speed_m_per_s;
            let x_s = tr.desired_position_m[s];
            let t_rest = v0 / acc;
            let period = p.simulation.controller_period_s;
            // The first sample at rest: the end of the ramp, rounded up to a sample.
            let rest_row = s + ((t_rest / period - 1e-9).ceil() * period / r.dt_s).round() as usize;
            assert!(
                rest_row + 10 < tr.time_s.len(),
                "{c:?} {a}: observed too briefly"
            );
            for j in s..tr.time_s.len() {
                let tau = ((j - s) as f64 * r.dt_s).min(t_rest);
                let x = x_s + v0 * tau - 0.5 * acc * tau * tau;
                assert!(
                    (tr.desired_position_m[j] - x).abs() <= 1e-12,
                    "{c:?} {a}: x_d {} m at {} s, closed form {x} m",
                    tr.desired_position_m[j],
                    tr.time_s[j]
                );
            }
            // Row j holds the forces held over step j-1. The motor (electric, or the
            // hybrid's) acts at once, the pneumatic command `t_d` later (eq. 37).
            let delay = r
                .model
                .force_delay_s
                .map_or(0, |t_d| (t_d / r.dt_s).round() as usize);
            let drive_after: Vec<f64> = (rest_row + 1..tr.time_s.len())
                .map(|j| {
                    let main = if j > rest_row + delay {
                        tr.actuator_force_n[j]
                    } else {
                        0.0
                    };
                    main.abs() + tr.motor_force_n[j].abs()
                })
                .collect();
            match c {
                StopCategory::One => {
                    assert_eq!(r.after_stop, Some(AfterStop::Vent), "{a}");
                    assert!(drive_after.iter().all(|&f| f == 0.0), "{a}: drive still on");
                }
                _ => {
                    assert_eq!(r.after_stop, Some(AfterStop::Track), "{a}");
                    assert!(
                        drive_after.iter().any(|&f| f != 0.0),
                        "{a}: category 2 removed power"
                    );
                }
            }
            // The drive acts during the ramp (the controllers track the decelerating set
            // point): not zero just before the rest sample.
            let during = if a == Actuator::Electric {
                tr.actuator_force_n[rest_row - 1]
            } else {
                tr.actuator_force_n[rest_row - 1] + tr.motor_force_n[rest_row - 1]
            };
            assert!(during != 0.0, "{c:?} {a}: no drive during the deceleration");
        }
    }
}

/// A category 0 or 1 stop removes power as `after = "vent"` (or `"hold"`) does in the lumped
/// model: a category 0 stop gives exactly the run of the same detector with `after` stated
/// and no category (the lumped model and the full model share the rule,
/// `ProtectiveStopParams::final_reaction`).
///
/// Catches: a category mapped to another reaction than the full model's, and a category 0
/// that decelerates.
#[test]
fn category_0_is_the_stated_reaction_without_a_category() {
    for a in Actuator::ALL {
        for after in [AfterStop::Vent, AfterStop::Hold] {
            let stated = ProtectiveStopParams {
                after,
                ..ProtectiveStopParams::momentum_observer(1.0)
            };
            let mut p = ImpactParams::paper();
            p.stop = Some(stated.clone());
            let plain = run(&p, a, RunOptions::default());
            p.stop = Some(ProtectiveStopParams {
                category: Some(StopCategory::Zero),
                ..stated
            });
            let cat = run(&p, a, RunOptions::default());
            assert_eq!(cat.stop_category, Some(StopCategory::Zero));
            let mut cat_plain = cat.clone();
            cat_plain.stop_category = None;
            assert_eq!(
                format!("{cat_plain:?}"),
                format!("{plain:?}"),
                "{a} {after:?}"
            );
        }
    }
}

/// A stop that states a category and no detector detects with the momentum observer at its
/// default threshold, never with the ideal force sensor; a stated detector is kept.
#[test]
fn a_category_alone_detects_with_the_momentum_observer() {
    for a in Actuator::ALL {
        let r = run(&category(StopCategory::One), a, RunOptions::default());
        assert_eq!(r.detector, Some(Detector::MomentumObserver), "{a}");
        let td = r.detection_time_s.expect("detected");
        assert!(td > 0.0 && td < 0.02, "{a}: detected at {td} s");
        let mut p = ImpactParams::paper();
        p.stop = Some(ProtectiveStopParams {
            category: Some(StopCategory::One),
            ..ProtectiveStopParams::force(20.0)
        });
        assert_eq!(
            run(&p, a, RunOptions::default()).detector,
            Some(Detector::Force)
        );
    }
}

/// The ideal observer's response to the recorded contact torque: `r' = K_O (tau - r)`,
/// discretised exactly for the torque averaged over each sample interval.
fn ideal(trace: &ObserverTrace, gain_per_s: f64, period_s: f64) -> Vec<f64> {
    let g = 1.0 - (-gain_per_s * period_s).exp();
    let mut r = 0.0;
    trace
        .contact_torque_nm
        .iter()
        .map(|&tau| {
            r += g * (tau - r);
            r
        })
        .collect()
}

/// The lumped observer's estimate against the ideal observer's response to the true
/// contact torque `-F_i d_i`, with a threshold no contact reaches (so that the stop never
/// changes the run): after one time constant `1/K_O` the difference is at most 5 % of the
/// largest contact torque (the tolerance of the full model's validation,
/// `observer-estimate-*`), plus the static friction `f_s d_i` once the joint has stuck (the
/// nominal friction model is zero inside the zero-velocity band: the static friction that
/// holds a stuck joint is indeterminate, and the estimate carries it until it decays with
/// `1/K_O` after the joint moves again). The model is otherwise exact but for the rectangle
/// rule (at most `K_O T_s/(2e)` = 0.9 %) and, pneumatic and hybrid, the piston's motion
/// relative to the arm (`M_p (x_p'' - x_r'')`, which the delivered force `F_p` leaves out).
///
/// Catches: a wrong momentum (the arm mass instead of `M_r`, or the piston's velocity), the
/// actuator force of the wrong interval, friction with the wrong sign, a torque that is not
/// the force times `d_i`, and the sign of the external torque.
#[test]
fn the_lumped_observer_tracks_the_contact_torque() {
    for a in Actuator::ALL {
        let mut p = ImpactParams::paper();
        p.stop = Some(ProtectiveStopParams::momentum_observer(1e6));
        let r = run(&p, a, TRACE);
        assert_eq!(r.detection_time_s, None);
        let tr = r.observer_trace.as_ref().expect("observer trace");
        let gain = p.stop.as_ref().unwrap().observer_gain_per_s;
        let period = p.simulation.controller_period_s;
        let ideal = ideal(tr, gain, period);
        let peak = tr
            .contact_torque_nm
            .iter()
            .fold(0.0_f64, |m, t| m.max(t.abs()));
        // -F_i d_i: the contact pushes the arm back.
        let largest = tr.contact_torque_nm.iter().fold(0.0_f64, |m, &t| m.min(t));
        assert!(
            (largest + r.peak_force_n * r.contact_distance_m).abs()
                < 0.05 * r.peak_force_n * r.contact_distance_m,
            "{a}: largest contact torque {largest} N m, peak force {} N",
            r.peak_force_n
        );
        let skip = (1.0 / (gain * period)).ceil() as usize;
        let full = trace_of(&r);
        let sps = (period / r.dt_s).round() as usize;
        let band = p.simulation.zero_velocity_band_m_per_s;
        let f_s_nm = r.model.static_friction_n * r.contact_distance_m;
        let mut stuck = false;
        let mut worst_moving = 0.0_f64;
        for (k, (e, i)) in tr.estimate_nm.iter().zip(&ideal).enumerate() {
            stuck |= full.arm_velocity_m_per_s[k * sps].abs() <= band;
            if k < skip {
                continue;
            }
            let allowed = 0.05 * peak + if stuck { f_s_nm } else { 0.0 };
            assert!(
                (e - i).abs() <= allowed,
                "{a}: at {} s the estimate {e} N m is {} N m from the ideal response {i} N m (allowed {allowed} N m, largest contact torque {peak} N m)",
                tr.time_s[k],
                (e - i).abs()
            );
            if !stuck {
                worst_moving = worst_moving.max((e - i).abs());
            }
        }
        println!("{a}: largest difference before the joint first sticks {worst_moving} N m of {peak} N m");
    }
}

/// The lanes of `simulate_batch` run the stop categories' events per lane: bit for bit the
/// scalar runs, for every category and actuator, next to runs without a stop.
///
/// Catches: per-run state of the categories or the observer kept outside `Run` (the lanes
/// would share or lose it).
#[test]
fn lanes_give_the_scalar_runs_with_stop_categories() {
    let mut jobs = Vec::new();
    for c in [
        None,
        Some(StopCategory::Zero),
        Some(StopCategory::One),
        Some(StopCategory::Two),
    ] {
        for (i, v) in [0.1, 0.25, 0.6].into_iter().enumerate() {
            let mut p = match c {
                Some(c) => category(c),
                None => ImpactParams::paper(),
            };
            p.simulation.speed_m_per_s = v;
            if i == 2 {
                p.stop
                    .get_or_insert_with(|| ProtectiveStopParams::force(20.0))
                    .after = AfterStop::Hold;
            }
            jobs.push(p);
        }
    }
    let refs: Vec<(&ImpactParams, Actuator)> = jobs
        .iter()
        .flat_map(|p| Actuator::ALL.into_iter().map(move |a| (p, a)))
        .collect();
    let batch = hpea_impact::simulate_batch(&refs, RunOptions::default());
    for (&(p, a), b) in refs.iter().zip(&batch) {
        let s = simulate(p, a, RunOptions::default());
        assert_eq!(format!("{s:?}"), format!("{b:?}"), "{a}");
    }
}
