//! A small design-space sweep collected into a `Vec<PointResult>`: no files, no output
//! directory. Each point is simulated with the lumped model and judged by
//! [`hpea::sweep::evaluate`] (force and pressure, settled runs only can PASS); rows come
//! back in index order whatever the thread count (rayon's indexed `collect`).
//!
//! `cargo run --release -p hpea --example sweep_in_memory`

use hpea::prelude::*;
use rayon::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut scenario = Scenario::paper();
    // A 20 mm sphere with the default cover (1 MPa elastomer) on a rigid body: the pressure
    // is assessed too (Hertz point contact, `hpea::contact::pressure`).
    scenario.contact_surface.set_radius_m(0.02);
    let surface = scenario.contact_surface()?;
    let contact_point = |region: BodyRegion, d_m: f64| ContactPoint {
        label: format!("d={d_m}"),
        contact_distance_m: d_m,
        body_region: region,
        constrained: true,
        surface,
        cover_stiffness_n_per_m: None,
        cover_thickness_m: None,
    };
    let spec = SweepSpec {
        base: scenario.validated_params()?.clone(),
        actuators: Actuator::ALL.to_vec(),
        contact_points: vec![
            contact_point(BodyRegion::SkullAndForehead, 0.5),
            contact_point(BodyRegion::SkullAndForehead, 0.7),
            contact_point(BodyRegion::Chest, 0.7),
        ],
        payloads_kg: vec![0.0, 1.0],
        speeds_m_per_s: vec![0.1, 0.25, 0.4],
        pressure_measure: scenario.contact_surface.pressure_measure,
        limits: scenario.check.limits.clone(),
    };
    spec.validate()?;

    // The lumped model of section VII; a failed run becomes an ERROR row, never a PASS.
    let lumped = hpea::impact::Lumped::default();
    let rows: Vec<PointResult> = (0..spec.len())
        .into_par_iter()
        .map(|i| evaluate(&spec, &spec.point(i), &lumped))
        .collect();

    println!("{} points; every 5th:", rows.len());
    println!(
        "{:>5} {:<10} {:<18} {:>5} {:>6} {:>7} {:>6} {:>7} {:>6} {:>7}  verdict",
        "index", "actuator", "region", "d/m", "m_p/kg", "v/(m/s)", "F/N", "limit", "p/kPa", "limit"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
    for r in rows.iter().step_by(5) {
        println!(
            "{:>5} {:<10} {:<18} {:>5} {:>6} {:>7} {:>6} {:>7} {:>6} {:>7}  {}",
            r.index,
            r.actuator.name(),
            r.body_region.to_string(),
            r.contact_distance_m,
            r.payload_kg,
            r.speed_m_per_s,
            opt(r.peak_force_n),
            opt(r.limit_n),
            opt(r.peak_pressure_pa.map(|p| p / 1e3)),
            opt(r.pressure_limit_pa.map(|p| p / 1e3)),
            r.verdict,
        );
    }
    let worst_verdict = worst(rows.iter().map(|r| r.verdict)).ok_or("empty sweep")?;
    if let Some(r) = rows.iter().find(|r| r.verdict == worst_verdict) {
        println!(
            "first {worst_verdict} point: index {}, {} on {} at {} m/s, force margin {} N, pressure margin {} kPa{}",
            r.index,
            r.actuator.name(),
            r.body_region,
            r.speed_m_per_s,
            opt(r.margin_n),
            opt(r.pressure_margin_pa.map(|p| p / 1e3)),
            if r.note.is_empty() {
                String::new()
            } else {
                format!(" ({})", r.note)
            },
        );
    }
    let passing = rows.iter().filter(|r| r.verdict == Outcome::Pass).count();
    println!(
        "worst verdict: {worst_verdict} ({passing} of {} points PASS)",
        rows.len()
    );
    Ok(())
}
