use hpea_control::*;
use hpea_control::trajectory::*;
use hpea_plant::PlantParams;
fn main() {
    let t0 = std::time::Instant::now();
    let pp = PlantParams::paper();
    let m = identify_valves(&pp, &IdentificationParams::default()).unwrap();
    println!("fit cg1 {:.2}% cg2 {:.2}% in {:?}", m.cg1.fit_rmse_percent, m.cg2.fit_rmse_percent, t0.elapsed());
    let setup = ClosedLoop { plant: pp.clone(), controller: ControllerParams::default(), valves: m };
    let r = pressure_tracking(&setup, 1, 8.0, false).unwrap();
    println!("fig8: rmse {:.0} Pa ({:.2}%), max {:.0} Pa ({:.2}%), sat {}", r.rmse_pa, r.rmse_percent_of_max, r.max_abs_error_pa, r.max_abs_error_percent_of_max, r.duty_saturated);
    for kind in TrajectoryKind::ALL {
        for mode in [Mode::Pneumatic, Mode::Hybrid] {
            let t1 = std::time::Instant::now();
            let r = track(&setup, &Trajectory::new(kind), &TrackingOptions{mode, ..Default::default()}).unwrap();
            println!("{kind} {:?}: rmse {:.4} maxae {:.4} sse {:?} pmax {:.0} Pa motor rms {:.3} pneu rms {:.2} ({:?})", mode, r.rmse_deg, r.max_abs_error_deg, r.steady_state_error_deg, r.max_pressure_error_pa, r.motor_torque_rms_nm, r.pneumatic_torque_rms_nm, t1.elapsed());
        }
    }
}
