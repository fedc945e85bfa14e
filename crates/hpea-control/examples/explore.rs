use hpea_control::trajectory::*;
use hpea_control::*;
use hpea_plant::PlantParams;
fn main() {
    let pp = PlantParams::paper();
    let m = identify_valves(&pp, &IdentificationParams::default()).unwrap();
    let setup = ClosedLoop {
        plant: pp.clone(),
        controller: ControllerParams::default(),
        valves: m,
    };
    let tr = Trajectory::new(TrajectoryKind::MulticycloidalFast);
    for f in [0.0, -0.53, 0.347] {
        for est in [None, Some(EstimatorParams::default())] {
            let r = track(
                &setup,
                &tr,
                &TrackingOptions {
                    mode: Mode::Hybrid,
                    payload_inertia_change: f,
                    estimator: est,
                    ..Default::default()
                },
            )
            .unwrap();
            println!(
                "f={f} est={}: rmse {:.4} maxae {:.4} sse {:?} est {:?}",
                r.estimator,
                r.rmse_deg,
                r.max_abs_error_deg,
                r.steady_state_error_deg,
                r.payload_estimate.map(|e| (
                    e.raw_payload_mass_kg,
                    e.raw_inertia_kg_m2,
                    e.nominal_torque_error_rms_nm,
                    e.estimated_torque_error_rms_nm,
                    e.accepted
                ))
            );
        }
    }
}
