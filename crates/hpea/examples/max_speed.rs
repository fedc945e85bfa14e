//! The largest permissible speed of the electric arm (the paper's, Table 2) on the
//! constrained head and chest, beside the ISO/TS 15066 Annex A speed and the two-body speed
//! with the cover.
//!
//! [`hpea::sweep::max_speed`] scans the approach speed and bisects the first bracket
//! ([`SpeedSearch::MAX_SPEED`]: 5 mm/s to 10 m/s, relative tolerance 1e-3); every speed is
//! simulated until the contact has settled and judged by the same policy as a sweep point.
//! The Annex A speed is the standard's closed form `F_max / sqrt(mu k)` with the region's
//! spring constant alone (no cover), so it is lower than the simulated speed, whose cover
//! spring is in series with the body's.
//!
//! `cargo run --release -p hpea --example max_speed`

use hpea::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::paper();
    let base = scenario.validated_params()?.clone();
    let d_m = base.simulation.contact_distance_m;
    let payload_kg = base.payload.mass_kg;
    let spec = SweepSpec {
        base,
        actuators: vec![Actuator::Electric],
        contact_points: [BodyRegion::SkullAndForehead, BodyRegion::Chest]
            .into_iter()
            .map(|region| ContactPoint {
                label: format!("d={d_m}"),
                contact_distance_m: d_m,
                body_region: region,
                constrained: true,
                surface: ContactSurface::NotGiven,
                cover_stiffness_n_per_m: None,
                cover_thickness_m: None,
            })
            .collect(),
        payloads_kg: vec![payload_kg],
        speeds_m_per_s: vec![0.0],
        pressure_measure: scenario.contact_surface.pressure_measure,
        limits: scenario.check.limits.clone(),
    };
    spec.validate()?;
    let lumped = hpea::impact::Lumped::default();

    let speed = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.4}"));
    println!(
        "electric arm, d = {d_m} m, payload {payload_kg} kg, constrained (quasi-static), force only (no contact surface)"
    );
    println!(
        "{:<20} {:>17} {:>10} {:>17} {:>22}  limited by",
        "body region", "simulated (m/s)", "converged", "Annex A (m/s)", "two-body, cover (m/s)"
    );
    for contact in 0..spec.contact_points.len() {
        let m = max_speed(
            &spec,
            Actuator::Electric,
            contact,
            payload_kg,
            &lumped,
            &SpeedSearch::MAX_SPEED,
        )?;
        println!(
            "{:<20} {:>17} {:>10} {:>17} {:>22}  {} {}",
            m.body_region,
            speed(m.max_speed_m_per_s),
            m.converged,
            speed(m.annex_a_max_speed_m_per_s),
            speed(m.two_body_with_cover_max_speed_m_per_s),
            m.lowest_non_pass_verdict
                .map_or("-".to_string(), |v| v.to_string()),
            m.limiting,
        );
    }
    Ok(())
}
