//! Integration tests of the simulated HPEA (Rouzbeh et al. 2019, section IV): geometry
//! (eqs. 2, 7), chamber thermodynamics (eq. 6), PWM valves, mechanics (eqs. 1, 8, 10),
//! sensors, motor (eq. 9) and parameter checking.

use hpea_plant::params::{MotorParams, GRAVITY_M_PER_S2};
use hpea_plant::valve::iso6358_mass_flow_kg_per_s;
use hpea_plant::{Inputs, Plant, PlantParams, Switching, Thermodynamics};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// Plant steps in one controller period (1 ms).
fn steps_per_ms(p: &PlantParams) -> usize {
    (1e-3 / p.integration.dt_s).round() as usize
}

fn duties(u1: f64, u2: f64) -> Inputs {
    Inputs {
        duty_cg1: u1,
        duty_cg2: u2,
        motor_command_v: 0.0,
        ..Default::default()
    }
}

/// A plant with the arm locked at `theta` (section VIII-A: "the arm fixed at 90 deg").
fn locked(params: &PlantParams, theta: f64, p1: f64, p2: f64) -> Plant {
    let mut plant = Plant::new(params, theta, p1, p2).expect("valid plant");
    plant.lock(Some(theta)).expect("angle within the stroke");
    plant
}

/// Runs `ms` controller periods of 1 ms as the controller does: `set_inputs` at the start
/// of each period with `inputs(k)`, then the period's steps, calling `each_step` after every
/// step.
fn run(
    plant: &mut Plant,
    ms: usize,
    mut inputs: impl FnMut(usize) -> Inputs,
    mut each_step: impl FnMut(&Plant),
) {
    let n = steps_per_ms(plant.params());
    for k in 0..ms {
        plant.set_inputs(inputs(k));
        for _ in 0..n {
            plant.advance(1).expect("finite state");
            each_step(plant);
        }
    }
}

/// Choked mass flow from the supply through a fully open valve (ISO 6358, from the
/// parameters, not through the crate's flow function).
fn choked_supply_flow(p: &PlantParams) -> f64 {
    let v = &p.valves;
    v.sonic_conductance_m3_per_s_pa
        * v.reference_density_kg_per_m3
        * p.air.supply_pressure_pa
        * (v.reference_temperature_k / p.air.temperature_k).sqrt()
}

/// The supply duty at which the averaged supply and exhaust flows of a chamber at `p_pa`
/// cancel, so that a locked or resting chamber holds its pressure.
fn holding_duty(params: &PlantParams, p_pa: f64) -> f64 {
    let (a, v) = (&params.air, &params.valves);
    let supply = iso6358_mass_flow_kg_per_s(v, a.supply_pressure_pa, p_pa, a.temperature_k);
    let exhaust = iso6358_mass_flow_kg_per_s(v, p_pa, a.atmospheric_pressure_pa, a.temperature_k);
    exhaust / (supply + exhaust)
}

fn gravity_torque(params: &PlantParams, theta: f64) -> f64 {
    let m = &params.mechanics;
    m.payload_distance_m * m.payload_mass_kg * GRAVITY_M_PER_S2 * theta.sin()
}

// ---------------------------------------------------------------------------------------
// Geometry, eqs. 2 and 7
// ---------------------------------------------------------------------------------------

#[test]
fn chamber_area_from_geometry_matches_table3() {
    let p = PlantParams::paper();
    let a_p = PI / 4.0 * 0.027_f64.powi(2);
    let a_r = PI / 4.0 * (5.0 / 16.0 * 0.0254_f64).powi(2);
    let expected = 4.0 * a_p - 2.0 * a_r;
    let a_g = p.cylinders.chamber_area_m2();
    assert!((a_g - expected).abs() < 1e-15, "A_g {a_g} vs {expected}");
    // Table 3 prints 0.0022 m^2.
    assert!((a_g - 0.0022).abs() < 5e-5, "A_g {a_g}");
    let plant = Plant::at_rest(&p, FRAC_PI_2).unwrap();
    assert_eq!(plant.chamber_area_m2(), a_g);
    // I_total of Table 3 with the nominal 1.4 kg payload.
    assert!((plant.inertia_kg_m2() - 0.773).abs() < 1e-9);
}

#[test]
fn volumes_at_90_deg_are_nearly_equal() {
    let c = PlantParams::paper().cylinders;
    let (v1, v2) = c.volumes_m3(FRAC_PI_2);
    assert!((v1 / 2.58e-4 - 1.0).abs() < 0.01, "V1 {v1}");
    assert!((v2 / 2.56e-4 - 1.0).abs() < 0.01, "V2 {v2}");
    // Eq. 7 at theta = 0 is Table 3's V_01, V_02; the total volume is constant.
    assert_eq!(c.volumes_m3(0.0), (1.50e-4, 3.65e-4));
    for theta in [-0.5, 0.3, 2.0, 3.5] {
        let (a, b) = c.volumes_m3(theta);
        assert!((a + b - 5.15e-4).abs() < 1e-15, "theta {theta}");
    }
}

#[test]
fn angle_limits_span_the_152_mm_stroke_centred_on_90_deg() {
    let c = PlantParams::paper().cylinders;
    let (lo, hi) = c.angle_limits_rad();
    assert!(((hi - lo) * c.pinion_radius_m - 0.152).abs() < 1e-12);
    assert!((0.5 * (lo + hi) - FRAC_PI_2).abs() < 1e-12);
    // The swept volume over the stroke is A_g times the stroke; both groups stay positive.
    let ((v1_lo, v2_lo), (v1_hi, v2_hi)) = (c.volumes_m3(lo), c.volumes_m3(hi));
    assert!(((v1_hi - v1_lo) - c.chamber_area_m2() * 0.152).abs() < 1e-15);
    assert!(
        v1_lo > 0.0 && v2_hi > 0.0,
        "V1 {v1_lo} at lo, V2 {v2_hi} at hi"
    );
    assert!(v2_lo > v1_lo && v1_hi > v2_hi);
}

// ---------------------------------------------------------------------------------------
// Chamber pressures, eq. 6, and valves
// ---------------------------------------------------------------------------------------

#[test]
fn locked_chamber_fills_to_supply_and_never_exceeds_it() {
    let params = PlantParams::paper();
    let (p0, ps) = (
        params.air.atmospheric_pressure_pa,
        params.air.supply_pressure_pa,
    );
    let mut plant = locked(&params, FRAC_PI_2, p0, p0);
    let mut prev = (p0, p0);
    run(
        &mut plant,
        1000,
        |_| duties(1.0, 1.0),
        |pl| {
            let s = pl.state();
            assert!(
                s.p1_pa >= prev.0 && s.p2_pa >= prev.1,
                "not monotonic: {s:?}"
            );
            assert!(
                s.p1_pa <= ps + 1.0 && s.p2_pa <= ps + 1.0,
                "above supply: {s:?}"
            );
            prev = (s.p1_pa, s.p2_pa);
        },
    );
    let s = *plant.state();
    assert!(ps - s.p1_pa < 1e3 && ps - s.p2_pa < 1e3, "after 1 s: {s:?}");

    // Duty 0: supply shut, exhaust open; from supply down to atmosphere. The blowdown is
    // slower than the filling (choked exhaust decays like exp(-t k R T C rho0 / V), a time
    // constant of 0.46 s, then subsonic): it takes about 1.1 s, so allow 1.5 s.
    let mut plant = locked(&params, FRAC_PI_2, ps, ps);
    let mut prev = (ps, ps);
    run(
        &mut plant,
        1500,
        |_| duties(0.0, 0.0),
        |pl| {
            let s = pl.state();
            assert!(
                s.p1_pa <= prev.0 && s.p2_pa <= prev.1,
                "not monotonic: {s:?}"
            );
            assert!(
                s.p1_pa >= p0 - 1.0 && s.p2_pa >= p0 - 1.0,
                "below atmosphere: {s:?}"
            );
            prev = (s.p1_pa, s.p2_pa);
        },
    );
    let s = *plant.state();
    assert!(
        s.p1_pa - p0 < 1e3 && s.p2_pa - p0 < 1e3,
        "after 1.5 s: {s:?}"
    );
}

#[test]
fn initial_filling_rate_matches_eq6() {
    let params = PlantParams::paper();
    let a = &params.air;
    let p0 = a.atmospheric_pressure_pa;
    let dt = params.integration.dt_s;
    let mut plant = locked(&params, FRAC_PI_2, p0, p0);
    plant.set_inputs(duties(1.0, 1.0));
    plant.advance(1).unwrap();
    let mdot = choked_supply_flow(&params);
    let krt = a.heat_capacity_ratio * a.gas_constant_j_per_kg_k * a.temperature_k;
    let (v1, v2) = params.cylinders.volumes_m3(FRAC_PI_2);
    let s = plant.state();
    for (p, v, out) in [
        (s.p1_pa, v1, plant.outputs().mdot_cg1_kg_per_s),
        (s.p2_pa, v2, plant.outputs().mdot_cg2_kg_per_s),
    ] {
        let rate = (p - p0) / dt;
        let expected = krt * mdot / v;
        assert!(
            (rate / expected - 1.0).abs() < 0.01,
            "{rate} vs {expected} Pa/s"
        );
        assert!((out / mdot - 1.0).abs() < 1e-12, "mdot {out} vs {mdot}");
    }
    // About 3 g/s choked at 675 kPa (pneumatics.md).
    assert!((mdot - 3.2e-3).abs() < 0.1e-3, "{mdot}");
}

#[test]
fn polytropic_filling_rate_uses_alpha_in() {
    let mut params = PlantParams::paper();
    params.air.thermodynamics = Thermodynamics::Polytropic {
        alpha_in: 1.3,
        alpha_out: 1.0,
        alpha: 1.2,
    };
    let a = &params.air;
    let p0 = a.atmospheric_pressure_pa;
    let mut plant = locked(&params, FRAC_PI_2, p0, p0);
    plant.set_inputs(duties(1.0, 1.0));
    plant.advance(1).unwrap();
    let rate = (plant.state().p1_pa - p0) / params.integration.dt_s;
    let (v1, _) = params.cylinders.volumes_m3(FRAC_PI_2);
    let expected =
        1.3 * a.gas_constant_j_per_kg_k * a.temperature_k * choked_supply_flow(&params) / v1;
    assert!((rate / expected - 1.0).abs() < 0.01, "{rate} vs {expected}");
}

#[test]
fn moving_piston_adds_the_compression_term_of_eq6() {
    // A free arm driven positive (CG1 filling, CG2 exhausting) expands CG1 and compresses
    // CG2: P' = (k R T mdot - k P V') / V with V1' = A_g r_p omega = -V2'.
    let params = PlantParams::paper();
    let a = &params.air;
    let mut plant = Plant::at_rest(&params, FRAC_PI_2).unwrap();
    run(&mut plant, 100, |_| duties(1.0, 0.0), |_| {});
    let s0 = *plant.state();
    assert!(s0.omega_rad_per_s > 0.5, "arm should be moving: {s0:?}");
    plant.advance(1).unwrap();
    let s1 = *plant.state();
    let out = *plant.outputs();
    let dt = params.integration.dt_s;
    let k = a.heat_capacity_ratio;
    let rt = a.gas_constant_j_per_kg_k * a.temperature_k;
    let (v1, v2) = params.cylinders.volumes_m3(s0.theta_rad);
    let v1_dot =
        params.cylinders.chamber_area_m2() * params.cylinders.pinion_radius_m * s0.omega_rad_per_s;
    let expected1 = (k * rt * out.mdot_cg1_kg_per_s - k * s0.p1_pa * v1_dot) / v1;
    let expected2 = (k * rt * out.mdot_cg2_kg_per_s + k * s0.p2_pa * v1_dot) / v2;
    let rate1 = (s1.p1_pa - s0.p1_pa) / dt;
    let rate2 = (s1.p2_pa - s0.p2_pa) / dt;
    assert!(
        (rate1 / expected1 - 1.0).abs() < 1e-6,
        "{rate1} vs {expected1}"
    );
    assert!(
        (rate2 / expected2 - 1.0).abs() < 1e-6,
        "{rate2} vs {expected2}"
    );
    // The compression term matters here: it is a sizeable part of the rate.
    assert!(k * s0.p1_pa * v1_dot / v1 > 0.05 * expected1.abs());
}

/// Runs a locked arm at 90 deg from atmosphere with a fixed CG1 duty for `ms` periods,
/// recording P1 at every step.
fn p1_trace(params: &PlantParams, duty: f64, ms: usize) -> Vec<f64> {
    let p0 = params.air.atmospheric_pressure_pa;
    let mut plant = locked(params, FRAC_PI_2, p0, p0);
    let mut trace = Vec::new();
    run(
        &mut plant,
        ms,
        |_| duties(duty, 0.5),
        |pl| trace.push(pl.state().p1_pa),
    );
    trace
}

#[test]
fn explicit_switching_with_no_delays_matches_averaged_flow() {
    let averaged = PlantParams::paper();
    let mut explicit = PlantParams::paper();
    explicit.valves.switching = Switching::Explicit {
        opening_delay_s: 0.0,
        closing_delay_s: 0.0,
    };
    let (a, b) = (p1_trace(&averaged, 0.4, 200), p1_trace(&explicit, 0.4, 200));
    // The explicit trace ripples about the averaged one: within a PWM period the pressure
    // moves at most at the choked filling rate k R T mdot_choked / V1 (eq. 6), so the two
    // cannot differ by more than that rate times one period (about 1.5 kPa) unless the
    // averaging itself is wrong.
    let air = &averaged.air;
    let (v1, _) = averaged.cylinders.volumes_m3(FRAC_PI_2);
    let ripple = air.heat_capacity_ratio
        * air.gas_constant_j_per_kg_k
        * air.temperature_k
        * choked_supply_flow(&averaged)
        / v1
        * averaged.valves.pwm_period_s;
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < ripple,
        "worst {worst} Pa vs ripple bound {ripple} Pa"
    );
    // And the filling really happened (a trace stuck at atmosphere would match trivially).
    assert!(a[a.len() - 1] > 150e3, "{}", a[a.len() - 1]);
}

#[test]
fn explicit_switching_delays_create_a_dead_band() {
    let mut params = PlantParams::paper();
    params.valves.switching = Switching::Explicit {
        opening_delay_s: 0.3e-3,
        closing_delay_s: 0.2e-3,
    };
    let p0 = params.air.atmospheric_pressure_pa;
    // Pulse 0.05 ms < d_on - d_off = 0.1 ms: the supply valve never opens, and the exhaust
    // (open for the rest of the period) holds the chamber at atmosphere.
    let short = p1_trace(&params, 0.05, 50);
    assert!(
        short.iter().all(|&p| (p - p0).abs() < 1e-6),
        "max {}",
        short.iter().cloned().fold(f64::MIN, f64::max)
    );
    // Pulse 0.3 ms: open on [0.3, 0.5) ms of each period, the chamber fills.
    let long = p1_trace(&params, 0.3, 50);
    assert!(long[long.len() - 1] > p0 + 5e3, "{}", long[long.len() - 1]);
}

#[test]
fn explicit_switching_repeats_the_pwm_period_until_the_next_command() {
    // PWM at 2 kHz under a 1 kHz controller: each command spans two PWM periods; a PWM
    // generator repeats the period, so the chamber must still follow the averaged model.
    let mut averaged = PlantParams::paper();
    averaged.valves.pwm_period_s = 0.5e-3;
    let mut explicit = averaged.clone();
    explicit.valves.switching = Switching::Explicit {
        opening_delay_s: 0.0,
        closing_delay_s: 0.0,
    };
    let (a, b) = (p1_trace(&averaged, 0.4, 100), p1_trace(&explicit, 0.4, 100));
    let (pa, pb) = (a[a.len() - 1], b[b.len() - 1]);
    // Ripple bound of one 0.5 ms period, as in the test above: under 1 kPa.
    assert!(
        (pa - pb).abs() < 1e3,
        "averaged {pa} Pa vs explicit {pb} Pa"
    );
}

#[test]
fn explicit_switching_has_no_phantom_pulse_before_the_first_command() {
    let mut params = PlantParams::paper();
    params.valves.switching = Switching::Explicit {
        opening_delay_s: 0.0,
        closing_delay_s: 0.8e-3,
    };
    let p0 = params.air.atmospheric_pressure_pa;
    // Duty 0 from t = 0 at atmosphere: nothing ever commands the supply valve open.
    let trace = p1_trace(&params, 0.0, 5);
    let max = trace.iter().cloned().fold(f64::MIN, f64::max);
    assert!(max - p0 < 1e-6, "P1 rose to {max} Pa");
}

#[test]
fn nan_inputs_are_treated_as_closed_supply() {
    let params = PlantParams::paper();
    let mut plant = Plant::at_rest(&params, FRAC_PI_2).unwrap();
    let mut twin = plant.clone();
    plant.set_inputs(Inputs {
        duty_cg1: f64::NAN,
        duty_cg2: f64::NAN,
        motor_command_v: f64::NAN,
        ..Default::default()
    });
    assert_eq!(*plant.inputs(), Inputs::default());
    twin.set_inputs(Inputs::default());
    for _ in 0..50 {
        plant.advance(steps_per_ms(&params)).expect("finite");
        twin.advance(steps_per_ms(&params)).unwrap();
    }
    // Exactly what duty 0 (supply shut, exhaust open) and 0 V do.
    assert_eq!(plant.state(), twin.state());
    assert_eq!(plant.outputs().motor_torque_nm, 0.0);
    // Infinite and out-of-range commands are clipped.
    plant.set_inputs(Inputs {
        duty_cg1: f64::INFINITY,
        duty_cg2: -3.0,
        motor_command_v: f64::NEG_INFINITY,
        ..Default::default()
    });
    let i = *plant.inputs();
    assert_eq!(
        (i.duty_cg1, i.duty_cg2, i.motor_command_v),
        (1.0, 0.0, -10.0)
    );
    plant.advance(100).expect("finite");
}

// ---------------------------------------------------------------------------------------
// Mechanics, eqs. 1, 2, 8 and 10
// ---------------------------------------------------------------------------------------

/// A plant at `theta` whose pneumatic torque exceeds gravity by `imbalance_nm`, pressures
/// centred on the mid pressure.
fn imbalanced(params: &PlantParams, theta: f64, imbalance_nm: f64) -> Plant {
    let c = &params.cylinders;
    let dp =
        (gravity_torque(params, theta) + imbalance_nm) / (c.chamber_area_m2() * c.pinion_radius_m);
    let mid = 0.5 * (params.air.atmospheric_pressure_pa + params.air.supply_pressure_pa);
    Plant::new(params, theta, mid + 0.5 * dp, mid - 0.5 * dp).unwrap()
}

/// Runs `ms` periods with the duties that hold the initial pressures (averaged flows
/// cancel), so that only the mechanics act.
fn hold(plant: &mut Plant, ms: usize, each_step: impl FnMut(&Plant)) {
    let params = plant.params().clone();
    let s = *plant.state();
    let u = duties(
        holding_duty(&params, s.p1_pa),
        holding_duty(&params, s.p2_pa),
    );
    run(plant, ms, |_| u, each_step);
}

#[test]
fn held_at_rest_when_gravity_is_balanced() {
    let params = PlantParams::paper();
    let theta = FRAC_PI_2;
    // Below breakaway: 0.1 N m positive (static 0.23 N m), 0.4 N m negative (breakaway at
    // least the negative kinetic friction, 0.5 N m), and the exact balance of at_rest.
    let plants = [
        imbalanced(&params, theta, 0.1),
        imbalanced(&params, theta, -0.4),
        Plant::at_rest(&params, theta).unwrap(),
    ];
    for mut plant in plants {
        let p_start = *plant.state();
        hold(&mut plant, 100, |pl| {
            let s = pl.state();
            assert_eq!(s.omega_rad_per_s, 0.0, "Karnopp stick broke: {s:?}");
            assert_eq!(s.theta_rad, theta);
        });
        let s = plant.state();
        assert!(
            (s.p1_pa - p_start.p1_pa).abs() < 1.0,
            "{s:?} from {p_start:?}"
        );
        assert!(
            (s.p2_pa - p_start.p2_pa).abs() < 1.0,
            "{s:?} from {p_start:?}"
        );
        // The friction torque takes up the whole imbalance.
        let o = plant.outputs();
        let net = o.pneumatic_torque_nm + o.motor_torque_nm - o.gravity_torque_nm;
        assert!((o.friction_torque_nm - net).abs() < 1e-12);
    }
}

#[test]
fn imbalance_above_breakaway_accelerates_by_eq1() {
    let params = PlantParams::paper();
    let dt = params.integration.dt_s;
    let inertia = params.total_inertia_kg_m2();
    // 1 N m above the breakaway of each direction: 0.23 N m positive, 0.5 N m negative.
    for (imbalance, breakaway) in [(1.23, 0.23), (-1.5, -0.5)] {
        let mut plant = imbalanced(&params, FRAC_PI_2, imbalance);
        let u = duties(
            holding_duty(&params, plant.state().p1_pa),
            holding_duty(&params, plant.state().p2_pa),
        );
        plant.set_inputs(u);
        plant.advance(1).unwrap();
        let w = plant.state().omega_rad_per_s;
        let expected = (imbalance - breakaway) / inertia * dt;
        assert!((w / expected - 1.0).abs() < 1e-6, "omega {w} vs {expected}");
        assert!((plant.outputs().friction_torque_nm - breakaway).abs() < 1e-12);
        // Keeps moving in that direction.
        plant.advance(1000).unwrap();
        assert!(plant.state().omega_rad_per_s * imbalance > 0.0);
    }
}

#[test]
fn gravity_torque_follows_eq10() {
    let params = PlantParams::paper();
    for theta_deg in [30.0, 90.0, 150.0] {
        let theta = deg(theta_deg);
        let mut plant = Plant::at_rest(&params, theta).unwrap();
        plant.lock(Some(theta)).expect("angle within the stroke");
        plant.advance(1).unwrap();
        let expected = 0.7 * 1.4 * GRAVITY_M_PER_S2 * theta.sin();
        let got = plant.outputs().gravity_torque_nm;
        assert!(
            (got - expected).abs() < 1e-12,
            "{theta_deg} deg: {got} vs {expected}"
        );
    }
}

#[test]
fn pneumatic_torque_follows_eq2() {
    let params = PlantParams::paper();
    let c = &params.cylinders;
    let mut plant = locked(&params, deg(60.0), 500e3, 200e3);
    plant.advance(1).unwrap();
    let expected = c.pinion_radius_m * c.chamber_area_m2() * 300e3;
    let got = plant.outputs().pneumatic_torque_nm;
    assert!((got - expected).abs() < 1e-9, "{got} vs {expected}");
    // at_rest pressures balance gravity exactly, symmetric about the mid pressure.
    let theta = deg(120.0);
    let mut plant = Plant::at_rest(&params, theta).unwrap();
    let s = *plant.state();
    let mid = 0.5 * (params.air.atmospheric_pressure_pa + params.air.supply_pressure_pa);
    assert!((0.5 * (s.p1_pa + s.p2_pa) - mid).abs() < 1e-6);
    plant.advance(1).unwrap();
    let o = plant.outputs();
    assert!((o.pneumatic_torque_nm - gravity_torque(&params, theta)).abs() < 1e-9);
}

#[test]
fn stroke_ends_stop_the_arm() {
    let params = PlantParams::paper();
    let (lo, hi) = params.cylinders.angle_limits_rad();
    let mut plant = Plant::at_rest(&params, FRAC_PI_2).unwrap();
    let mut top = f64::MIN;
    run(
        &mut plant,
        1500,
        |_| duties(1.0, 0.0),
        |pl| {
            let s = pl.state();
            assert!(s.theta_rad >= lo && s.theta_rad <= hi, "{s:?}");
            top = top.max(s.theta_rad);
        },
    );
    assert_eq!(top, hi, "the arm should reach the upper stop");
    assert_eq!(plant.state().omega_rad_per_s, 0.0);
}

// ---------------------------------------------------------------------------------------
// Sensors
// ---------------------------------------------------------------------------------------

#[test]
fn encoder_quantises_to_counts() {
    let params = PlantParams::paper();
    let q = 2.0 * PI / 8e4;
    let mut plant = Plant::at_rest(&params, FRAC_PI_2).unwrap();
    let mut distinct = Vec::new();
    for k in 0..200 {
        plant.set_inputs(duties(if k < 100 { 0.9 } else { 0.1 }, 0.5));
        plant.advance(steps_per_ms(&params)).unwrap();
        let truth = plant.state().theta_rad;
        let sensed = plant.sense().theta_rad;
        let counts = (sensed / q).round();
        assert!(
            (sensed - counts * q).abs() < 1e-12,
            "{sensed} not whole counts"
        );
        assert!(
            (sensed - truth).abs() <= 0.5 * q + 1e-12,
            "{sensed} vs {truth}"
        );
        distinct.push(counts);
    }
    distinct.dedup();
    assert!(
        distinct.len() > 50,
        "the arm should have moved: {distinct:?}"
    );
}

#[test]
fn pressure_filter_is_first_order_95hz() {
    let params = PlantParams::paper();
    let p0 = params.air.atmospheric_pressure_pa;
    let dt = params.integration.dt_s;
    let tau = 1.0 / (2.0 * PI * 95.0);
    let gain = 1.0 - (-dt / tau).exp();
    let mut plant = locked(&params, FRAC_PI_2, p0, p0);
    // The exact discrete filter of the piecewise-constant true pressure.
    let mut reference = (p0, p0);
    let mut lag_at_20ms = None;
    for k in 0..100 {
        plant.set_inputs(duties(1.0, if k < 50 { 0.0 } else { 1.0 }));
        for _ in 0..steps_per_ms(&params) {
            let before = *plant.state();
            plant.advance(1).unwrap();
            reference.0 += gain * (before.p1_pa - reference.0);
            reference.1 += gain * (before.p2_pa - reference.1);
            let sensed = plant.sense();
            assert!((sensed.p1_pa / reference.0 - 1.0).abs() < 1e-6);
            assert!((sensed.p2_pa / reference.1 - 1.0).abs() < 1e-6);
        }
        if k == 19 {
            lag_at_20ms = Some(plant.state().p1_pa - plant.sense().p1_pa);
        }
    }
    // Choked filling from atmosphere is an exact ramp of slope k R T mdot / V1; a first-order
    // filter settles to lag it by slope x tau (12 tau after the start).
    let a = &params.air;
    let (v1, _) = params.cylinders.volumes_m3(FRAC_PI_2);
    let slope = a.heat_capacity_ratio
        * a.gas_constant_j_per_kg_k
        * a.temperature_k
        * choked_supply_flow(&params)
        / v1;
    let lag = lag_at_20ms.unwrap();
    assert!(
        (lag / (slope * tau) - 1.0).abs() < 0.03,
        "lag {lag} Pa vs {}",
        slope * tau
    );
}

#[test]
fn noise_is_reproducible_from_the_seed() {
    let mut noisy = PlantParams::paper();
    noisy.sensors.pressure_noise_pa = 500.0;
    let mut reseeded = noisy.clone();
    reseeded.sensors.noise_seed += 1;
    let clean = PlantParams::paper();
    let mut plants: Vec<Plant> = [&noisy, &noisy, &reseeded, &clean]
        .iter()
        .map(|p| Plant::at_rest(p, FRAC_PI_2).unwrap())
        .collect();
    let n = 5000;
    let mut traces = vec![Vec::with_capacity(2 * n); plants.len()];
    for k in 0..n {
        for (plant, trace) in plants.iter_mut().zip(&mut traces) {
            if k % 10 == 0 {
                plant.set_inputs(duties(0.7, 0.3));
            }
            plant.advance(10).unwrap();
            let s = plant.sense();
            trace.extend([s.p1_pa, s.p2_pa]);
        }
    }
    assert_eq!(traces[0], traces[1], "same seed, same sequence");
    assert_ne!(traces[0], traces[2], "different seed, different sequence");
    // Noise does not disturb the plant itself.
    assert_eq!(plants[0].state(), plants[3].state());
    let noise: Vec<f64> = traces[0]
        .iter()
        .zip(&traces[3])
        .step_by(2)
        .map(|(a, b)| a - b)
        .collect();
    let mean = noise.iter().sum::<f64>() / n as f64;
    let sd = (noise.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    assert!((sd / 500.0 - 1.0).abs() < 0.05, "sd {sd} Pa");
    assert!(mean.abs() < 50.0, "mean {mean} Pa");
}

// ---------------------------------------------------------------------------------------
// Motor, eq. 9
// ---------------------------------------------------------------------------------------

/// Motor torque of the last step with the arm locked and command `v`.
fn motor_torque(plant: &mut Plant, v: f64) -> f64 {
    plant.set_inputs(Inputs {
        motor_command_v: v,
        ..duties(0.5, 0.5)
    });
    plant.advance(1).unwrap();
    plant.outputs().motor_torque_nm
}

#[test]
fn motor_torque_is_peak_limited_and_follows_the_map() {
    let params = PlantParams::paper();
    let mut plant = Plant::at_rest(&params, FRAC_PI_2).unwrap();
    plant
        .lock(Some(FRAC_PI_2))
        .expect("angle within the stroke");
    // Default map: 0.05 V dead band, then piecewise linear, odd-symmetric.
    let cases = [
        (0.0, 0.0),
        (0.03, 0.0),
        (-0.05, 0.0),
        (1.25, 0.83 * 1.2 / 2.45),
        (2.5, 0.83),
        (-6.25, -(1.65 + 0.5 * 0.8)),
        (10.0, 3.25),
        (20.0, 3.25),
        (-20.0, -3.25),
    ];
    for (v, tau) in cases {
        let got = motor_torque(&mut plant, v);
        assert!((got - tau).abs() < 1e-12, "{v} V: {got} vs {tau} N m");
    }
    assert_eq!(
        plant.inputs().motor_command_v,
        -10.0,
        "command clipped to its range"
    );
    // Eq. 18: the inverse map gives the command for a wanted torque.
    let u = plant.motor_map().command_v(1.09);
    assert!((motor_torque(&mut plant, u) - 1.09).abs() < 1e-12);

    // A map that reaches past the peak torque is limited to the peak.
    let mut strong = params.clone();
    strong.motor = MotorParams {
        calibration_v_nm: vec![(0.0, 0.0), (10.0, 5.0)],
        ..MotorParams::default()
    };
    let mut plant = Plant::at_rest(&strong, FRAC_PI_2).unwrap();
    plant
        .lock(Some(FRAC_PI_2))
        .expect("angle within the stroke");
    for (v, tau) in [(4.0, 2.0), (6.5, 3.25), (10.0, 3.25), (-8.0, -3.25)] {
        let got = motor_torque(&mut plant, v);
        assert!((got - tau).abs() < 1e-12, "{v} V: {got} vs {tau} N m");
    }
}

// ---------------------------------------------------------------------------------------
// Parameter checking
// ---------------------------------------------------------------------------------------

#[test]
fn bad_parameters_are_errors_naming_the_field() {
    type Mutation = fn(&mut PlantParams);
    let cases: &[(&str, Mutation)] = &[
        ("mechanics.base_inertia_kg_m2", |p| {
            p.mechanics.base_inertia_kg_m2 = -0.1
        }),
        ("mechanics.base_inertia_kg_m2", |p| {
            p.mechanics.base_inertia_kg_m2 = f64::NAN
        }),
        ("mechanics.static_friction_nm", |p| {
            p.mechanics.static_friction_nm = -1.0
        }),
        ("cylinders.rod_diameter_m", |p| {
            p.cylinders.rod_diameter_m = 0.027
        }),
        ("cylinders.rod_diameter_m", |p| {
            p.cylinders.rod_diameter_m = 0.03
        }),
        ("cylinders.cg1_volume_at_zero_m3", |p| {
            p.cylinders.cg1_volume_at_zero_m3 = 0.0
        }),
        ("cylinders.cg2_volume_at_zero_m3", |p| {
            p.cylinders.cg2_volume_at_zero_m3 = 0.0
        }),
        ("cylinders.stroke_m", |p| p.cylinders.stroke_m = 0.3),
        ("air.supply_pressure_pa", |p| {
            p.air.supply_pressure_pa = 90e3
        }),
        ("air.supply_pressure_pa", |p| {
            p.air.supply_pressure_pa = f64::INFINITY
        }),
        ("air.thermodynamics.alpha", |p| {
            p.air.thermodynamics = Thermodynamics::Polytropic {
                alpha_in: 1.4,
                alpha_out: 1.0,
                alpha: 2.0,
            }
        }),
        ("air.thermodynamics.alpha_out", |p| {
            p.air.thermodynamics = Thermodynamics::Polytropic {
                alpha_in: 1.4,
                alpha_out: 0.9,
                alpha: 1.2,
            }
        }),
        ("valves.pwm_period_s", |p| p.valves.pwm_period_s = 1.5e-5),
        ("valves.pwm_period_s", |p| p.integration.dt_s = 3e-5),
        ("valves.pwm_period_s", |p| p.integration.dt_s = 2e-3),
        ("valves.laminar_pressure_ratio", |p| {
            p.valves.laminar_pressure_ratio = 1.0
        }),
        ("valves.switching.opening_delay_s", |p| {
            p.valves.switching = Switching::Explicit {
                opening_delay_s: 2e-3,
                closing_delay_s: 0.0,
            }
        }),
        ("valves.switching.closing_delay_s", |p| {
            p.valves.switching = Switching::Explicit {
                opening_delay_s: 0.0,
                closing_delay_s: 1.1e-3,
            }
        }),
        ("sensors.pressure_noise_pa", |p| {
            p.sensors.pressure_noise_pa = -1.0
        }),
        ("sensors.pressure_filter_hz", |p| {
            p.sensors.pressure_filter_hz = 0.0
        }),
        ("motor.calibration_v_nm", |p| {
            p.motor.calibration_v_nm = vec![(0.0, 0.0), (5.0, 2.0), (4.0, 3.0)]
        }),
        ("motor.calibration_v_nm", |p| {
            p.motor.calibration_v_nm = vec![(0.1, 0.0), (5.0, 2.0)]
        }),
        ("motor.calibration_v_nm", |p| {
            p.motor.calibration_v_nm = vec![]
        }),
    ];
    for (field, mutate) in cases {
        let mut p = PlantParams::paper();
        mutate(&mut p);
        let err = Plant::at_rest(&p, FRAC_PI_2).expect_err(field);
        assert!(
            err.to_string().contains(field),
            "error for {field} does not name it: {err}"
        );
        assert_eq!(p.validate().unwrap_err(), err);
    }
    assert!(PlantParams::paper().validate().is_ok());
}

#[test]
fn initial_state_outside_the_stroke_is_an_error() {
    let params = PlantParams::paper();
    let (lo, hi) = params.cylinders.angle_limits_rad();
    let mid = 300e3;
    for theta in [lo - 1e-6, hi + 1e-6, f64::NAN, f64::INFINITY] {
        let err = Plant::new(&params, theta, mid, mid).expect_err("outside the stroke");
        assert!(err.to_string().contains("initial angle"), "{err}");
        assert!(Plant::at_rest(&params, theta).is_err());
    }
    // The limits themselves are inside.
    assert!(Plant::new(&params, lo, mid, mid).is_ok());
    assert!(Plant::new(&params, hi, mid, mid).is_ok());
}

#[test]
fn initial_pressures_outside_atmosphere_to_supply_are_errors() {
    let params = PlantParams::paper();
    let (p0, ps) = (
        params.air.atmospheric_pressure_pa,
        params.air.supply_pressure_pa,
    );
    for (p1, p2, field) in [
        (p0 - 1.0, p0, "initial CG1 pressure"),
        (ps + 1.0, p0, "initial CG1 pressure"),
        (f64::NAN, p0, "initial CG1 pressure"),
        (p0, p0 - 1.0, "initial CG2 pressure"),
        (p0, ps + 1.0, "initial CG2 pressure"),
    ] {
        let err = Plant::new(&params, FRAC_PI_2, p1, p2).expect_err(field);
        assert!(err.to_string().contains(field), "{err}");
    }
    assert!(Plant::new(&params, FRAC_PI_2, p0, ps).is_ok());
    // A payload too heavy for the supply to balance cannot be at rest.
    let mut heavy = params.clone();
    heavy.mechanics.payload_mass_kg = 20.0;
    let err = Plant::at_rest(&heavy, FRAC_PI_2).expect_err("unbalanceable");
    assert!(err.to_string().contains("initial CG1 pressure"), "{err}");
}

// ---------------------------------------------------------------------------------------
// Property: a free arm under arbitrary duties
// ---------------------------------------------------------------------------------------

/// A duty in [0, 1], with the bang-bang extremes drawn often.
fn duty() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0..=1.0]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random duties (and motor commands), changed every 1 ms for 0.2 s, on a free arm
    /// starting at rest at 90 deg.
    ///
    /// The valve laws alone keep each pressure in [P0, Ps]; piston motion can push it beyond
    /// (compression above supply, expansion below atmosphere), which is physical and needs
    /// speed: an arm slammed into the stroke end at 12 rad/s compresses a chamber far above
    /// supply. From rest at 90 deg the chambers start 70 kPa inside [P0, Ps], the valves move
    /// them at most k R T mdot_choked / V, about 1.5 MPa/s, and 0.2 s of torque brings the
    /// arm to a few rad/s at most (a search over bang-bang sequences found 3.5 rad/s and no
    /// pressure within 25 kPa of either limit). So [P0 - 1 kPa, Ps + 20 kPa] has margin; a
    /// violation means a wrong flow or compression term, not physics.
    #[test]
    fn free_arm_under_random_duties_stays_finite_and_bounded(
        commands in prop::collection::vec((duty(), duty(), -10.0f64..=10.0), 200),
    ) {
        let params = PlantParams::paper();
        let (p0, ps) = (params.air.atmospheric_pressure_pa, params.air.supply_pressure_pa);
        let (lo, hi) = params.cylinders.angle_limits_rad();
        let mut plant = Plant::at_rest(&params, FRAC_PI_2).unwrap();
        let n = steps_per_ms(&params);
        for &(u1, u2, v) in &commands {
            plant.set_inputs(Inputs { duty_cg1: u1, duty_cg2: u2, motor_command_v: v, ..Default::default() });
            for _ in 0..n {
                prop_assert!(plant.advance(1).is_ok(), "{:?}", plant.state());
                let s = *plant.state();
                for p in [s.p1_pa, s.p2_pa] {
                    prop_assert!(p >= p0 - 1e3 && p <= ps + 20e3, "{:?}", s);
                }
                prop_assert!(s.theta_rad >= lo && s.theta_rad <= hi, "{:?}", s);
            }
        }
    }
}

#[test]
fn locking_outside_the_stroke_or_at_nan_is_an_error() {
    let mut plant = Plant::at_rest(&PlantParams::paper(), std::f64::consts::FRAC_PI_2).unwrap();
    assert!(plant.lock(Some(f64::NAN)).is_err());
    assert!(plant.lock(Some(10.0)).is_err());
    assert!(plant.lock(Some(1.0)).is_ok());
}
