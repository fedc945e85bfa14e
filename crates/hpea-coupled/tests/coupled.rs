//! Tests of `hpea-coupled`: the impact driven by the full HPEA plant and control loop, the
//! identification of the locked-air stiffness, the protective stop in the full model, bad
//! input, and the `Simulator` implementation (`FullModel`).
//!
//! Every test names the property it checks, and a comment says which wrong implementation
//! makes it fail. References are independent of the code under test where one exists: the
//! secant of eq. 6 against its tangent (a bound on their difference from the second
//! derivative), the timing rules stated in the docs, the lumped model for the electric
//! actuator (whose full model it is, by the crate's documented design).

use std::sync::OnceLock;

use hpea_control::{ControllerParams, ValveModels};
use hpea_coupled::{
    identify_air, impact_plant, linearised_stiffness_nm_per_rad, locked_valve_stiffness_nm_per_rad,
    prepare, simulate_full, CoupledError, FullImpactParams, FullImpactResult, FullModel,
};
use hpea_impact::params::AirParams;
use hpea_impact::{
    simulate, Actuator, AfterStop, AirStiffnessModel, ImpactParams, ImpactResult, Observation,
    ProtectiveStopParams, RunOptions, Simulator,
};
use hpea_plant::{Plant, PlantParams};
use proptest::prelude::*;

const TRACE: RunOptions = RunOptions {
    record_trace: true,
    max_trace_rows: 0,
};

/// The impact plant of the paper's parameters (no payload) and its valve models, identified
/// once per test binary (about 1.3 s).
fn setup() -> &'static (PlantParams, ValveModels) {
    static SETUP: OnceLock<(PlantParams, ValveModels)> = OnceLock::new();
    SETUP.get_or_init(|| {
        let plant = impact_plant(&ImpactParams::paper(), &PlantParams::paper());
        let valves = hpea_control::identify_valves(&plant, &Default::default())
            .expect("valve identification of the paper's plant");
        (plant, valves)
    })
}

fn full_run(p: &ImpactParams, a: Actuator, o: RunOptions) -> FullImpactResult {
    let (plant, valves) = setup();
    simulate_full(
        p,
        plant,
        &ControllerParams::default(),
        &FullImpactParams::default(),
        valves,
        a,
        o,
    )
    .unwrap_or_else(|e| panic!("{a}: {e}"))
}

fn assert_finite(r: &ImpactResult) {
    for (name, x) in [
        ("peak_force_n", r.peak_force_n),
        ("time_of_peak_s", r.time_of_peak_s),
        ("first_contact_peak_force_n", r.first_contact_peak_force_n),
        ("final_force_n", r.final_force_n),
        ("observed_s", r.observed_s),
        ("max_body_deflection_m", r.max_body_deflection_m),
        ("max_cover_deflection_m", r.max_cover_deflection_m),
    ] {
        assert!(x.is_finite() && x >= 0.0, "{}: {name} = {x}", r.actuator);
    }
}

// ---------------------------------------------------------------------------------------
// The full-model impact at the paper's operating point.
// ---------------------------------------------------------------------------------------

/// At the paper's operating point (0.25 m/s, 0.7 m, 90 deg) the pneumatic and hybrid full
/// models make contact, give finite results, and either settle (and then the criterion's
/// claim holds in the trace: over the hold time before settling the force stayed within the
/// band and the arm within the velocity band) or say why not. The arm arrives at the
/// commanded speed (steady tracking before contact, within 10 %), and the locked-air
/// stiffness at contact is reported.
///
/// Catches: a run that ends without contact or with a non-finite state reported as a
/// result, a settled flag without the band-and-hold behind it, an unsettled run without a
/// reason, and an approach that has not reached steady speed at contact.
#[test]
fn full_model_at_the_paper_operating_point_is_finite_and_settles_or_says_why() {
    let p = ImpactParams::paper();
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        let full = full_run(&p, a, RunOptions::default());
        let r = &full.result;
        assert_finite(r);
        assert!(r.contact_made && r.peak_force_n > 0.0, "{a}: no contact");
        assert!(
            r.peak_force_n >= r.final_force_n && r.peak_force_n >= r.first_contact_peak_force_n
        );
        assert!(r.observed_s <= p.simulation.settling.max_observation_s * (1.0 + 1e-12));
        let v = full.measured_approach_speed_m_per_s;
        assert!(
            (v - p.simulation.speed_m_per_s).abs() <= 0.1 * p.simulation.speed_m_per_s,
            "{a}: the arm arrived at {v} m/s"
        );
        let k = full.effective_air_stiffness_n_per_m.expect("reported");
        assert!(k.is_finite() && k > 0.0, "{a}: K_air = {k}");
        if !r.settled {
            assert!(r.settling.reason.is_some(), "{a}: not settled, no reason");
            continue;
        }
        assert!(r.settling.reason.is_none());
        let at = r.settling.settled_at_s.unwrap();
        assert!(
            (r.observed_s - at).abs() < 1e-9,
            "{a}: observation ends at settling"
        );
        // The same run over a fixed window, with the trace: the band-and-hold held.
        let mut w = p.clone();
        w.simulation.observation = Observation::Window;
        w.simulation.window_s = at;
        let long = full_run(&w, a, TRACE);
        let tr = long.result.trace.as_ref().unwrap();
        let cfg = &p.simulation.settling;
        let band = cfg.band_n(r.peak_force_n);
        let hold: Vec<usize> = (0..tr.time_s.len())
            .filter(|&i| tr.time_s[i] >= at - cfg.hold_s + 1e-9)
            .collect();
        let (lo, hi) = hold.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &i| {
            (lo.min(tr.impact_force_n[i]), hi.max(tr.impact_force_n[i]))
        });
        assert!(
            hi - lo <= band,
            "{a}: the force moved {} N during the hold",
            hi - lo
        );
        assert_eq!(
            long.result.peak_force_n, r.peak_force_n,
            "{a}: same run, same peak"
        );
    }
}

/// A run the full model calls settled stays settled: observed for 5 s instead, no later
/// force exceeds the peak by more than the band. The full model settles on band-and-hold
/// alone (it has no energy bound), while the desired position keeps moving into the head,
/// so this is the check that the settled verdict is not premature.
///
/// Catches: a settling test that fires while the drive is still building up force (a PASS
/// on a peak that is later exceeded).
#[test]
fn full_model_settled_peak_is_not_exceeded_later() {
    let p = ImpactParams::paper();
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        let r = full_run(&p, a, RunOptions::default()).result;
        if !r.settled {
            continue;
        }
        let mut w = p.clone();
        w.simulation.observation = Observation::Window;
        w.simulation.window_s = p.simulation.settling.max_observation_s;
        let long = full_run(&w, a, RunOptions::default()).result;
        let band = p.simulation.settling.band_n(r.peak_force_n);
        assert!(
            long.peak_force_n <= r.peak_force_n + band,
            "{a}: settled at {:?} s with peak {} N, but the force reached {} N within {} s",
            r.settling.settled_at_s,
            r.peak_force_n,
            long.peak_force_n,
            w.simulation.window_s
        );
    }
}

/// The same claim at slow approaches, where the desired position moves into the head so
/// slowly that the arm counts as at rest (below the 2 mm/s velocity band) and the force
/// grows by less than the band over a hold time: a run settled at 0.5 or 1 mm/s must not be
/// exceeded later either.
///
/// Catches: a settling test that counts a slowly rising force as settled although the set
/// point still moves (the lumped model's *stationary* test requires a fixed set point for
/// this reason; the full model's band-and-hold does not).
///
/// Regression (found by this test, fixed): the band-and-hold settled the pneumatic at
/// 0.5 mm/s at 0.50 s with 0.28 N while the force reached 4.9 N within 10 s; settling now
/// also needs the drive fixed (set point fixed, or the demand saturated).
#[test]
fn full_model_slow_approach_settled_peak_is_not_exceeded_later() {
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        for v in [0.0005, 0.001] {
            let mut p = ImpactParams::paper();
            p.simulation.speed_m_per_s = v;
            let r = full_run(&p, a, RunOptions::default()).result;
            if !r.settled {
                continue;
            }
            let mut w = p.clone();
            w.simulation.observation = Observation::Window;
            w.simulation.window_s = 10.0;
            let long = full_run(&w, a, RunOptions::default()).result;
            let band = p.simulation.settling.band_n(r.peak_force_n);
            assert!(
                long.peak_force_n <= r.peak_force_n + band,
                "{a}, {v} m/s: settled at {:?} s with peak {} N, but the force reached {} N within 10 s",
                r.settling.settled_at_s,
                r.peak_force_n,
                long.peak_force_n
            );
        }
    }
}

/// A plant whose true supply pressure is 3 % above the controller's model (the Monte
/// Carlo's draw, `controller.model.supply_pressure_pa` nominal): the demand saturates at the
/// model's supply, so the run settles as the nominal one does, and its settled peak is not
/// exceeded over a 10 s look; a 3 % lower true supply settles as before.
///
/// Catches: the saturation test taken against the plant's true supply instead of the
/// controller's clamp (such runs never settled: 8 of the 20 samples of the Monte Carlo in
/// validation/README.md, every one with a drawn supply above the nominal), and a saturation
/// test loosened so far that a force still rising after "settled" passes.
#[test]
fn full_model_settles_when_the_true_supply_differs_from_the_controllers_model() {
    let (nominal, valves) = setup();
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        for factor in [1.03, 0.97] {
            let mut plant = nominal.clone();
            plant.air.supply_pressure_pa *= factor;
            let mut ctrl = ControllerParams::default();
            ctrl.model.supply_pressure_pa = Some(nominal.air.supply_pressure_pa);
            let run = |p: &ImpactParams| {
                simulate_full(
                    p,
                    &plant,
                    &ctrl,
                    &FullImpactParams::default(),
                    valves,
                    a,
                    RunOptions::default(),
                )
                .unwrap_or_else(|e| panic!("{a} x{factor}: {e}"))
                .result
            };
            let p = ImpactParams::paper();
            let r = run(&p);
            assert!(
                r.settled,
                "{a}, true supply x{factor}: not settled: {:?}",
                r.settling.reason
            );
            let mut w = p.clone();
            w.simulation.observation = Observation::Window;
            w.simulation.window_s = 10.0;
            let long = run(&w);
            let band = p.simulation.settling.band_n(r.peak_force_n);
            assert!(
                long.peak_force_n <= r.peak_force_n + band,
                "{a} x{factor}: settled with peak {} N, but the force reached {} N within 10 s",
                r.peak_force_n,
                long.peak_force_n
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// Over approach speeds and contact distances (within the stroke), every full-model
    /// result is finite, its peak is at least the final and the first-contact force, the
    /// observation stays within the 5 s cap, and a run that did not settle says why.
    ///
    /// Catches: a non-finite plant state returned as a result, a peak that misses a plant
    /// step, an observation that overruns its cap, and an unsettled result without a reason.
    #[test]
    fn full_model_results_are_finite_and_within_the_observation_cap(
        a in prop::sample::select(vec![Actuator::Pneumatic, Actuator::Hybrid]),
        v in 0.05_f64..1.0,
        d_i in 0.5_f64..0.9,
    ) {
        let mut p = ImpactParams::paper();
        p.simulation.speed_m_per_s = v;
        p.simulation.contact_distance_m = d_i;
        let r = full_run(&p, a, RunOptions::default()).result;
        assert_finite(&r);
        prop_assert!(r.contact_made);
        prop_assert!(r.peak_force_n >= r.final_force_n);
        prop_assert!(r.peak_force_n >= r.first_contact_peak_force_n);
        prop_assert!(r.assessed_force_n() >= r.peak_force_n);
        let cap = p.simulation.settling.max_observation_s;
        prop_assert!(r.observed_s <= cap * (1.0 + 1e-12), "observed {} s", r.observed_s);
        prop_assert_eq!(r.settled, r.settling.reason.is_none());
        prop_assert_eq!(r.contact_lost, r.contact_lost_time_s.is_some());
    }
}

/// The electric actuator's full model is the lumped model (a rigid transmission, see the
/// crate docs): `simulate_full` gives exactly `hpea_impact::simulate`'s result, and no air
/// stiffness.
///
/// Catches: the electric actuator routed through the plant (which has no harmonic drive),
/// or run with other parameters than the lumped model's.
#[test]
fn electric_full_model_is_the_lumped_model() {
    let p = ImpactParams::paper();
    let full = full_run(&p, Actuator::Electric, RunOptions::default());
    let lumped = simulate(&p, Actuator::Electric, RunOptions::default()).unwrap();
    assert_eq!(full.result, lumped);
    assert_eq!(full.effective_air_stiffness_n_per_m, None);
    assert_eq!(
        full.measured_approach_speed_m_per_s,
        p.simulation.speed_m_per_s
    );
}

// ---------------------------------------------------------------------------------------
// Locked-air stiffness: simulated test, linearisation, lumped impact-point variant.
// ---------------------------------------------------------------------------------------

/// The displacement of the locked-valve test.
const DELTA_RAD: f64 = 1e-4;

/// How far the secant of the locked-valve test may be from the tangent of the
/// linearisation. With shut valves `P_j V_j^n` is constant, so the torque is a smooth
/// function of the angle and the secant over `delta` differs from the tangent by
/// `delta/2 * |tau''/tau'|`, at most `(n + 1)/2 * delta * A_g r_p / min(V1, V2)` per chamber
/// group. The plant integrates the pressures with explicit Euler steps of the same size
/// relative to the volume, an error of the same order: the tolerance is twice the bound.
fn secant_tolerance(params: &PlantParams, theta_rad: f64) -> f64 {
    let g = params.cylinders.rack_and_pinion();
    let (v1, v2) = g.volumes_m3(theta_rad);
    let n = params.air.volume_change_index();
    2.0 * (n + 1.0) / 2.0 * DELTA_RAD * g.displacement_m3_per_rad() / v1.min(v2)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The simulated locked-valve stiffness (the plant's arm moved 1e-4 rad in 10 ms with
    /// every valve shut) agrees with the linearisation of eq. 6,
    /// `n A_g^2 r_p^2 (P1/V1 + P2/V2)` ([`linearised_stiffness_nm_per_rad`], on
    /// `hpea_pneumatics::RackAndPinion`), within the secant bound (at most 1.6e-4 relative
    /// over the stroke), at any angle within the stroke and any chamber pressures between
    /// atmosphere and supply.
    ///
    /// Catches: a torque read one plant step before the compression is complete (the
    /// displacement and the compression then disagree by one step in 1000: -1e-3; this was
    /// the case before the fix of `locked_valve_stiffness_nm_per_rad`), a wrong polytropic
    /// index, a volume from the wrong side of eq. 7, and valves that are not shut.
    #[test]
    fn locked_valve_stiffness_agrees_with_the_linearisation_of_eq_6(
        s in 0.05_f64..0.95,
        p1_frac in 0.0_f64..1.0,
        p2_frac in 0.0_f64..1.0,
    ) {
        let params = PlantParams::paper();
        let (lo, hi) = params.cylinders.angle_limits_rad();
        let theta = lo + s * (hi - lo);
        let (p0, ps) = (params.air.atmospheric_pressure_pa, params.air.supply_pressure_pa);
        let (p1, p2) = (p0 + p1_frac * (ps - p0), p0 + p2_frac * (ps - p0));
        let plant = Plant::new(&params, theta, p1, p2).unwrap();
        let locked = locked_valve_stiffness_nm_per_rad(&plant, DELTA_RAD).unwrap();
        let linear = linearised_stiffness_nm_per_rad(&params, theta, p1, p2);
        let tol = secant_tolerance(&params, theta);
        prop_assert!(
            ((locked - linear) / linear).abs() <= tol,
            "theta {:.1} deg, P1 {:.0} Pa, P2 {:.0} Pa: locked {} N m/rad, linearised {} N m/rad, relative {:.2e} > {:.2e}",
            theta.to_degrees(), p1, p2, locked, linear, locked / linear - 1.0, tol
        );
    }
}

/// The same hardware through the lumped model's `impact-point` air stiffness
/// ([`AirParams::from_hardware`], both groups at the mid pressure, `n` = the plant's `k`):
/// the linearisation reduced to the contact point is that variant exactly (one formula,
/// `hpea_pneumatics`), and the simulated locked-valve test agrees with it within the secant
/// bound, at several angles and contact distances. [`identify_air`] reports the same two
/// numbers.
///
/// Catches: the lumped variant and the full model's linearisation drifting apart (two
/// copies of eq. 49), a contact-point reduction by `d_i` instead of `d_i^2`, and an
/// `identify_air` that tests another state than the one it reports.
#[test]
fn locked_valve_stiffness_agrees_with_the_lumped_impact_point_air_stiffness() {
    let params = PlantParams::paper();
    let mid = params.air.supply().mid_pressure_pa();
    for deg in [45.0_f64, 90.0, 135.0] {
        for d_i in [0.4, 0.7, 1.0] {
            let theta = deg.to_radians();
            let mut air = AirParams::from_hardware(
                params.cylinders.rack_and_pinion(),
                params.air.supply(),
                deg,
            );
            air.model = AirStiffnessModel::ImpactPoint;
            air.polytropic_index = params.air.volume_change_index();
            let lumped = hpea_impact::air::air_stiffness_n_per_m(&air, d_i);
            let linear = linearised_stiffness_nm_per_rad(&params, theta, mid, mid) / (d_i * d_i);
            assert!(
                ((linear - lumped) / lumped).abs() <= 1e-12,
                "{deg} deg, {d_i} m: linearised {linear} N/m, impact-point {lumped} N/m"
            );
            let plant = Plant::new(&params, theta, mid, mid).unwrap();
            let locked =
                locked_valve_stiffness_nm_per_rad(&plant, DELTA_RAD).unwrap() / (d_i * d_i);
            let tol = secant_tolerance(&params, theta);
            assert!(
                ((locked - lumped) / lumped).abs() <= tol,
                "{deg} deg, {d_i} m: locked-valve {locked} N/m, impact-point {lumped} N/m"
            );
        }
    }
    let (plant, valves) = setup();
    let id = identify_air(
        plant,
        &ControllerParams::default(),
        valves,
        std::f64::consts::FRAC_PI_2,
        0.7,
        5.0,
    )
    .unwrap();
    let linear =
        linearised_stiffness_nm_per_rad(plant, std::f64::consts::FRAC_PI_2, mid, mid) / 0.49;
    assert!(((id.linearised_n_per_m - linear) / linear).abs() <= 1e-12);
    let tol = secant_tolerance(plant, std::f64::consts::FRAC_PI_2);
    assert!(
        ((id.locked_valve_n_per_m - linear) / linear).abs() <= tol,
        "identify_air: locked {} N/m, linearised {linear} N/m",
        id.locked_valve_n_per_m
    );
}

// ---------------------------------------------------------------------------------------
// Protective stop in the full model.
// ---------------------------------------------------------------------------------------

/// In the full model the force detector fires at the first controller sample at which the
/// contact force (the plant's, at the start of the sample) has reached the threshold, the
/// stop takes effect the reaction time later rounded up to a whole sample, and the peak
/// after the stop is the largest force from then on. For `track`, `hold` and `vent`.
///
/// Catches: detection between samples or a sample late, a reaction time rounded down, a
/// stop that never takes effect, and a peak-after-stop taken over the wrong interval.
#[test]
fn full_model_stop_detects_at_first_sample_past_threshold_and_acts_after_rounded_up_reaction() {
    let (plant, _) = setup();
    let period = ControllerParams::default().period_s;
    let steps = (period / plant.integration.dt_s).round() as usize;
    let threshold = 20.0;
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        for (reaction_s, samples, after) in [
            (0.0, 0_usize, AfterStop::Track),
            (0.0025, 3, AfterStop::Hold),
            (0.01, 10, AfterStop::Vent),
        ] {
            let mut p = ImpactParams::paper();
            p.simulation.observation = Observation::Window;
            p.simulation.window_s = 0.3;
            p.stop = Some(ProtectiveStopParams {
                reaction_time_s: reaction_s,
                after,
                ..ProtectiveStopParams::force(threshold)
            });
            let r = full_run(&p, a, TRACE).result;
            let ctx = format!("{a}, reaction {reaction_s} s, {after:?}");
            let tr = r.trace.as_ref().unwrap();
            let first = (0..tr.time_s.len())
                .step_by(steps)
                .position(|n| tr.impact_force_n[n] >= threshold)
                .unwrap_or_else(|| panic!("{ctx}: threshold never reached"));
            let detected = r.detection_time_s.expect("the detector fired");
            assert!(
                (detected - first as f64 * period).abs() < 1e-9,
                "{ctx}: detected at {detected} s, first sample past the threshold at {} s",
                first as f64 * period
            );
            let stop_at = r.stop_time_s.expect("the stop took effect");
            let expected = detected + samples as f64 * period;
            assert!(
                (stop_at - expected).abs() < 1e-9,
                "{ctx}: stop at {stop_at} s, expected {expected} s"
            );
            assert_eq!(r.after_stop, Some(after), "{ctx}");
            let k = (first + samples) * steps;
            let tail_max = tr.impact_force_n[k..].iter().copied().fold(0.0, f64::max);
            let after_peak = r.peak_force_after_stop_n.unwrap();
            assert!(
                (after_peak - tail_max).abs() <= 1e-12 * (1.0 + tail_max),
                "{ctx}: peak after the stop {after_peak} N, trace {tail_max} N"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Bad input.
// ---------------------------------------------------------------------------------------

fn invalid_field(e: &CoupledError) -> Option<String> {
    match e {
        CoupledError::InvalidParameter(ip) => Some(ip.to_string()),
        CoupledError::Impact(hpea_impact::ImpactError::InvalidParameter(ip)) => {
            Some(ip.to_string())
        }
        _ => None,
    }
}

/// Bad input is an error that names the field (as spelled in a scenario) and its value,
/// never a panic or a result: the `[full]` section, the impact parameters, the actuator,
/// the identification's arguments, and a payload without valve models.
///
/// Catches: a check that is missing (the run would start from an impossible state), an
/// error that does not say which field, and a NaN that slips through a `<`/`>` check.
#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let (plant, valves) = setup();
    let ctrl = ControllerParams::default();
    let paper = ImpactParams::paper();
    let try_full = |full: FullImpactParams, p: &ImpactParams, a: Actuator| {
        prepare(p, plant, &ctrl, &full, valves, a).map(|_| ())
    };
    let d = FullImpactParams::default;
    let cases: Vec<(&str, Result<(), CoupledError>)> = vec![
        (
            "full.approach_s",
            try_full(
                FullImpactParams {
                    approach_s: -1.0,
                    ..d()
                },
                &paper,
                Actuator::Pneumatic,
            ),
        ),
        (
            "full.impact_angle_deg",
            try_full(
                FullImpactParams {
                    impact_angle_deg: f64::NAN,
                    ..d()
                },
                &paper,
                Actuator::Hybrid,
            ),
        ),
        (
            "full.accel_s",
            try_full(
                FullImpactParams {
                    accel_s: 0.0,
                    ..d()
                },
                &paper,
                Actuator::Pneumatic,
            ),
        ),
        (
            "full.settle_s",
            try_full(
                FullImpactParams {
                    settle_s: f64::INFINITY,
                    ..d()
                },
                &paper,
                Actuator::Pneumatic,
            ),
        ),
        // An approach that would start outside the cylinders' stroke.
        (
            "full.approach_s",
            try_full(
                FullImpactParams {
                    approach_s: 30.0,
                    ..d()
                },
                &paper,
                Actuator::Pneumatic,
            ),
        ),
        ("actuator", try_full(d(), &paper, Actuator::Electric)),
        ("simulation.speed_m_per_s", {
            let mut p = paper.clone();
            p.simulation.speed_m_per_s = -0.1;
            try_full(d(), &p, Actuator::Hybrid)
        }),
        ("contact.body_stiffness_n_per_m", {
            let mut p = paper.clone();
            p.contact.body_stiffness_n_per_m = f64::NAN;
            try_full(d(), &p, Actuator::Pneumatic)
        }),
        (
            "contact distance",
            identify_air(plant, &ctrl, valves, 1.5, 0.0, 5.0).map(|_| ()),
        ),
        (
            "step torque",
            identify_air(plant, &ctrl, valves, 1.5, 0.7, f64::NAN).map(|_| ()),
        ),
    ];
    for (field, result) in cases {
        let e = result.expect_err(field);
        let msg =
            invalid_field(&e).unwrap_or_else(|| panic!("{field}: not an InvalidParameter: {e}"));
        assert!(
            msg.contains(field),
            "expected the field `{field}` in: {msg}"
        );
    }
    // A payload whose valve models were not identified.
    let model = FullModel::new(plant.clone(), ctrl.clone(), d());
    let e = model
        .run(&paper, Actuator::Pneumatic, RunOptions::default())
        .expect_err("no valve models");
    assert!(
        matches!(e, CoupledError::NoValveModels { payload_kg } if payload_kg == 0.0),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------
// The Simulator trait.
// ---------------------------------------------------------------------------------------

/// `FullModel` as a sweep's `Simulator` gives exactly what calling the full model directly
/// gives (`simulate_full` with the valve models it identified, `FullModel::run`), for every
/// actuator, also through `&dyn Simulator`; its own valve identification equals the one done
/// by hand for the same plant; a payload it has no valve models for is an error through
/// the trait too.
///
/// Catches: a trait implementation that runs with other options or another plant (e.g. the
/// payload not applied), valve models keyed by the wrong payload, and an error swallowed
/// into a result.
#[test]
fn full_model_simulator_agrees_with_calling_it_directly() {
    let (_, valves) = setup();
    let paper = ImpactParams::paper();
    let mut model = FullModel::new(
        PlantParams::paper(),
        ControllerParams::default(),
        FullImpactParams::default(),
    );
    model
        .identify_valves(&paper, &Default::default(), &[0.0])
        .unwrap();
    assert_eq!(model.valves.get(&0.0_f64.to_bits()), Some(valves));
    let sim: &dyn Simulator = &model;
    for a in Actuator::ALL {
        let through_trait = sim.simulate(&paper, a).unwrap();
        let run = model.run(&paper, a, RunOptions::default()).unwrap().result;
        let direct = full_run(&paper, a, RunOptions::default()).result;
        assert_eq!(through_trait, run, "{a}");
        assert_eq!(through_trait, direct, "{a}");
    }
    let mut heavy = paper.clone();
    heavy.payload.mass_kg = 1.0;
    let e = sim
        .simulate(&heavy, Actuator::Hybrid)
        .expect_err("no valve models for 1 kg");
    assert!(e.to_string().contains("no valve models"), "{e}");
    // The electric actuator needs no valve models (its full model is the lumped one).
    assert!(sim.simulate(&heavy, Actuator::Electric).is_ok());
}

// ---------------------------------------------------------------------------------------
// What a FullModel computes once and reuses: the valve models and the approach.
// ---------------------------------------------------------------------------------------

/// The paper's plant and the full model's parameters, with the valve models identified for
/// 0 and 1.5 kg of payload (about 2.6 s, once per test binary).
fn two_payload_model() -> &'static FullModel {
    static MODEL: OnceLock<FullModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let mut m = FullModel::new(
            PlantParams::paper(),
            ControllerParams::default(),
            FullImpactParams::default(),
        );
        m.identify_valves(&ImpactParams::paper(), &Default::default(), &[0.0, 1.5])
            .expect("identification at 0 and 1.5 kg");
        m
    })
}

/// The valve identification depends on the payload: the identification plant starts with
/// chamber pressures that balance the payload's gravity torque, so the models identified at
/// 0 and 1.5 kg differ, and a run at 1.5 kg with the 0 kg models gives another result. A
/// `FullModel` runs each payload with the models identified for it: its run at 1.5 kg is
/// `simulate_full` with the 1.5 kg models, bit for bit.
///
/// Catches: valve models shared between payloads (identification kept per configuration
/// keyed on too little), and a model that looks its valve models up by another payload.
#[test]
fn valve_models_are_identified_per_payload_and_used_for_it() {
    let m = two_payload_model();
    let light = &m.valves[&0.0_f64.to_bits()];
    let heavy = &m.valves[&1.5_f64.to_bits()];
    assert_ne!(light, heavy, "the identification depends on the payload");
    let mut p = ImpactParams::paper();
    p.payload.mass_kg = 1.5;
    let plant = impact_plant(&p, &PlantParams::paper());
    let direct = |valves: &ValveModels| {
        simulate_full(
            &p,
            &plant,
            &ControllerParams::default(),
            &FullImpactParams::default(),
            valves,
            Actuator::Hybrid,
            RunOptions::default(),
        )
        .unwrap()
        .result
    };
    let through_model = m
        .run(&p, Actuator::Hybrid, RunOptions::default())
        .unwrap()
        .result;
    assert_eq!(through_model, direct(heavy));
    assert_ne!(
        direct(heavy),
        direct(light),
        "a run with another payload's valve models differs"
    );
}

/// Reusing the approach (`FullModel::reuse_approaches`, the default) gives bit for bit what
/// running every approach whole gives (`simulate_full`, traces included), over body
/// stiffnesses and covers (what a sweep's body regions change), two speeds, two contact
/// distances, two payloads, both pneumatic actuators, without a stop, with a force stop and
/// with a momentum-observer stop (whose observer runs through the approach), visited in an
/// order that mixes them. It is shared: one approach state is kept per (payload, actuator,
/// joint speed, observer), fewer than the runs, and a second pass over the same runs keeps
/// no more.
///
/// Catches: an approach kept under a key that leaves out something it depends on (the
/// payload, the actuator, the speed, the contact distance through `v / d_i`, the observer:
/// a run would continue from another's approach), a shared approach that went on into a
/// sample where the cover touches (that sample must be rerun with each run's contact law),
/// and a kept state that is never found again.
#[test]
fn reused_approaches_give_the_results_of_whole_approaches() {
    let reusing = two_payload_model().clone();
    assert!(reusing.reuse_approaches && reusing.kept_approaches() == 0);
    let mut whole = reusing.clone();
    whole.reuse_approaches = false;
    let observer_stop = ProtectiveStopParams {
        observer_threshold_nm: Some(5.0),
        threshold_n: None,
        ..ProtectiveStopParams::force(1.0)
    };
    let mut runs = Vec::new();
    for (k_body, k_cover) in [(150e3, 25e3), (25e3, 25e3), (150e3, 8e3)] {
        for stop in [
            None,
            Some(ProtectiveStopParams::force(60.0)),
            Some(observer_stop.clone()),
        ] {
            for (v, d) in [(0.25, 0.7), (0.4, 0.7), (0.25, 0.5)] {
                for m in [0.0, 1.5] {
                    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
                        let mut p = ImpactParams::paper();
                        p.simulation.observation = Observation::Window;
                        p.simulation.window_s = 0.05;
                        p.simulation.speed_m_per_s = v;
                        p.simulation.contact_distance_m = d;
                        p.payload.mass_kg = m;
                        p.contact.body_stiffness_n_per_m = k_body;
                        p.contact.cover_stiffness_n_per_m = k_cover;
                        p.stop = stop.clone();
                        runs.push((p, a));
                    }
                }
            }
        }
    }
    for pass in 0..2 {
        for (i, (p, a)) in runs.iter().enumerate() {
            let r = reusing.run(p, *a, TRACE).unwrap();
            let w = whole.run(p, *a, TRACE).unwrap();
            assert_eq!(r, w, "pass {pass}, run {i}: {a} {:?}", p.simulation);
        }
        // 3 joint speeds x 2 payloads x 2 actuators x (no observer, observer).
        assert_eq!(reusing.kept_approaches(), 24, "pass {pass}");
    }
    assert_eq!(whole.kept_approaches(), 0);
}
