use hpea_impact::*;
fn main() {
    for init in [InitialState::ZeroError, InitialState::SteadyLag] {
        for w in [0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5] {
            let mut p = ImpactParams::paper();
            p.simulation.window_s = w;
            p.simulation.initial_state = init;
            for a in Actuator::ALL {
                let r = simulate(&p, a, RunOptions::default()).unwrap();
                println!("{init:?} w={w} {a}: peak {:.2} at {:.4}, first {:.2} at {:.4}, lost {:?} n={} sat={} skull {:.3}mm final {:.2}",
              r.peak_force_n, r.time_of_peak_s, r.first_contact_peak_force_n, r.time_of_first_contact_peak_s, r.contact_lost_time_s, r.contact_count, r.actuator_saturated, r.max_skull_deflection_m*1e3, r.final_force_n);
            }
        }
    }
}
