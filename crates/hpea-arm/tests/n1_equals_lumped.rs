//! The whole-arm model on the paper's one-joint arm is the lumped model (`hpea impact`):
//! within 1e-9 relative over the Fig. 7 electric run and a grid of speeds, distances,
//! initial states and protective stops (issue 23).

use hpea_arm::{lumped::electric_joint, simulate};
use hpea_impact::{
    simulate as lumped, Actuator, ImpactParams, InitialState, Observation, ProtectiveStopParams,
    RunOptions, StopCategory,
};

fn close(a: f64, b: f64, what: &str, tag: &str) {
    let tol = 1e-9 * a.abs().max(b.abs()).max(1e-3);
    assert!(
        (a - b).abs() <= tol,
        "{tag}: {what}: whole arm {a} vs lumped {b}"
    );
}

fn compare(params: &ImpactParams, tag: &str) {
    let l = lumped(params, Actuator::Electric, RunOptions::default()).unwrap();
    let (arm, sim) = electric_joint(params).unwrap();
    let w = simulate(&arm, &sim).unwrap();
    close(w.peak_force_n, l.peak_force_n, "peak", tag);
    close(w.time_of_peak_s, l.time_of_peak_s, "time of peak", tag);
    close(
        w.first_contact_peak_force_n,
        l.first_contact_peak_force_n,
        "first peak",
        tag,
    );
    close(w.final_force_n, l.final_force_n, "final force", tag);
    assert_eq!(w.contact_lost, l.contact_lost, "{tag}: contact lost");
    assert_eq!(w.detection_time_s, l.detection_time_s, "{tag}: detection");
    assert_eq!(w.stop_time_s, l.stop_time_s, "{tag}: stop");
    if let (Some(a), Some(b)) = (w.peak_force_after_stop_n, l.peak_force_after_stop_n) {
        close(a, b, "peak after stop", tag);
    }
    assert_eq!(w.after_stop, l.after_stop, "{tag}: after stop");
    close(w.observed_s, l.observed_s, "observed", tag);
}

fn window(speed: f64, d: f64, window_s: f64) -> ImpactParams {
    let mut p = ImpactParams::paper();
    p.simulation.speed_m_per_s = speed;
    p.simulation.contact_distance_m = d;
    p.simulation.observation = Observation::Window;
    p.simulation.window_s = window_s;
    p
}

#[test]
fn fig7_electric_run_is_the_lumped_run() {
    // Fig. 7: 0.25 m/s at 0.7 m, the 0.1 s window.
    compare(&window(0.25, 0.7, 0.1), "fig7");
}

#[test]
fn a_grid_of_speeds_and_distances_is_the_lumped_run() {
    for &v in &[0.02, 0.1, 0.25, 0.6, 1.2] {
        for &d in &[0.3, 0.5, 0.7, 0.9] {
            for init in [InitialState::ZeroError, InitialState::SteadyLag] {
                let mut p = window(v, d, 0.4);
                p.simulation.initial_state = init;
                compare(&p, &format!("v {v} d {d} {init:?}"));
            }
        }
    }
}

#[test]
fn stops_are_the_lumped_stops() {
    let stops = [
        ProtectiveStopParams::force(60.0),
        ProtectiveStopParams::force(60.0).with_category_checked(StopCategory::Zero),
        ProtectiveStopParams::force(60.0).with_category_checked(StopCategory::One),
        ProtectiveStopParams::force(60.0).with_category_checked(StopCategory::Two),
        ProtectiveStopParams::momentum_observer(5.0),
        ProtectiveStopParams::position_error(0.002),
    ];
    for (k, s) in stops.iter().enumerate() {
        for &v in &[0.1, 0.25, 0.8] {
            for &d in &[0.4, 0.7] {
                let mut p = window(v, d, 0.6);
                p.stop = Some(s.clone());
                compare(&p, &format!("stop {k} v {v} d {d}"));
            }
        }
    }
}

trait WithCategory {
    fn with_category_checked(self, c: StopCategory) -> ProtectiveStopParams;
}

impl WithCategory for ProtectiveStopParams {
    fn with_category_checked(mut self, c: StopCategory) -> ProtectiveStopParams {
        self.category = Some(c);
        self
    }
}
