//! A settled observation is a verdict on every later force (issue 23, item 3): over random
//! electric, pneumatic and hybrid runs, the force a settled run is assessed on
//! (`max(peak, energy bound)`) is at least the largest force of the same run watched for a
//! fixed 10 s, within the settling band of the criteria that have no bound (a contact at
//! rest, or separated). With the old Karnopp stuck branch, which kept the velocity in the
//! band, the stuck arm crept into the body and the 10 s window exceeded the settled force
//! by about 8 % (0.31 m, 0.01 m/s: 127.90 N settled, 138.95 N at 6.2 s).

use hpea_impact::{simulate, Actuator, ImpactParams, InitialState, Observation, RunOptions};
use proptest::prelude::*;

fn run(p: &ImpactParams, a: Actuator) -> (f64, f64, bool, f64) {
    let settled = simulate(p, a, RunOptions::default()).unwrap();
    let mut w = p.clone();
    w.simulation.observation = Observation::Window;
    w.simulation.window_s = 10.0;
    let window = simulate(&w, a, RunOptions::default()).unwrap();
    let band = p.simulation.settling.band_n(settled.peak_force_n);
    (
        settled.assessed_force_n(),
        window.peak_force_n,
        settled.settled,
        band,
    )
}

/// The run: the settled verdict is the 10 s window's.
#[test]
fn the_slow_electric_run_at_0_31_m_is_not_exceeded_in_10_s() {
    let mut p = ImpactParams::paper();
    p.simulation.speed_m_per_s = 0.01;
    p.simulation.contact_distance_m = 0.31;
    let (assessed, window, settled, _) = run(&p, Actuator::Electric);
    assert!(settled);
    assert!(
        assessed >= window,
        "settled {assessed} N, the 10 s window {window} N"
    );
    // Below the 130 N skull limit either way: the same verdict.
    assert!(window < 130.0 && assessed < 130.0, "{assessed} {window}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn a_settled_force_bounds_a_10_s_window(
        kind in 0usize..3,
        speed in 0.003f64..0.4,
        d in 0.3f64..0.9,
        kinetic in 0.2f64..4.0,
        extra_static in 0.0f64..3.0,
        lag in proptest::bool::ANY,
    ) {
        let a = Actuator::ALL[kind];
        let mut p = ImpactParams::paper();
        p.simulation.speed_m_per_s = speed;
        p.simulation.contact_distance_m = d;
        p.simulation.initial_state = if lag { InitialState::SteadyLag } else { InitialState::ZeroError };
        for f in [&mut p.electric.friction, &mut p.pneumatic.friction] {
            f.kinetic_torque_nm = kinetic;
            f.static_torque_nm = kinetic + extra_static;
        }
        if p.validate_for(a).is_err() {
            return Ok(());
        }
        let (assessed, window, settled, band) = run(&p, a);
        if settled {
            prop_assert!(
                assessed + band >= window,
                "{a} v {speed} d {d}: settled {assessed} N (band {band}), 10 s window {window} N"
            );
        }
    }
}
