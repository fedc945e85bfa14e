//! Sweep points and the largest permissible speed against the impact engine and closed form.

use super::*;

/// `Check::SweepPaperPoint`.
pub(crate) fn sweep_paper_point(case: &Case) -> Result<Value, String> {
    let a = need_actuator(case)?;
    let spec = hpea_sweep::SweepSpec {
        base: paper(),
        actuators: vec![a],
        contact_points: vec![hpea_sweep::ContactPoint {
            label: "paper".into(),
            contact_distance_m: 0.7,
            body_region: BodyRegion::SkullAndForehead,
            constrained: true,
            surface: hpea_sweep::ContactSurface::NotGiven,
            cover_stiffness_n_per_m: None,
            cover_thickness_m: None,
        }],
        payloads_kg: vec![0.0],
        speeds_m_per_s: vec![0.25],
        pressure_measure: Default::default(),
        limits: hpea_iso15066::LimitSet::default_shared(),
    };
    let sim = hpea_impact::Lumped::default();
    let row = hpea_sweep::evaluate(&spec, &spec.point(0), &sim);
    let direct = simulate(&paper(), a, RunOptions::default()).map_err(|e| err(&e))?;
    let f = row
        .peak_force_n
        .ok_or_else(|| format!("sweep point failed: {}", row.note))?;
    Ok(Value::Number(
        (f - direct.peak_force_n) / direct.peak_force_n,
        format!(
            "sweep {f:.5} N, impact engine {:.5} N, verdict {}",
            direct.peak_force_n, row.verdict
        ),
    ))
}

/// `Check::MaxSpeedClosedForm`.
pub(crate) fn max_speed_closed_form(case: &Case) -> Result<Value, String> {
    let region = case.body_region.ok_or("needs `body_region`")?;
    let constrained = case.constrained.ok_or("needs `constrained`")?;
    let mut base = closed_form_params();
    // A largest permissible speed needs settled verdicts.
    base.simulation.observation = hpea_impact::Observation::Settled;
    let spec = hpea_sweep::SweepSpec {
        base,
        actuators: vec![Actuator::Electric],
        contact_points: vec![hpea_sweep::ContactPoint {
            label: "closed form".into(),
            contact_distance_m: 0.7,
            body_region: region,
            constrained,
            surface: hpea_sweep::ContactSurface::NotGiven,
            cover_stiffness_n_per_m: None,
            cover_thickness_m: None,
        }],
        payloads_kg: vec![0.0],
        speeds_m_per_s: vec![0.0],
        pressure_measure: Default::default(),
        limits: hpea_iso15066::LimitSet::default_shared(),
    };
    let sim = hpea_impact::Lumped::default();
    let m = hpea_sweep::max_speed(
        &spec,
        Actuator::Electric,
        0,
        0.0,
        &sim,
        &hpea_sweep::SpeedSearch::MAX_SPEED,
    )
    .map_err(|e| err(&e))?;
    let v = m
        .max_speed_m_per_s
        .ok_or_else(|| format!("no max speed: {}", m.note))?;
    // The simulation's spring is the cover and the region in series: the reference is
    // the two-body speed with the cover, not the Annex A speed (the region's k alone).
    let c = m
        .two_body_with_cover_max_speed_m_per_s
        .ok_or("no two-body speed")?;
    Ok(Value::Against {
            value: v,
            reference: c,
            detail: format!(
                "{} ({}), m_R = {:.4} kg, {} scan speeds, bisection {} steps, bracket {:.2e}, limited by {}",
                region,
                m.contact_type,
                m.robot_mass_kg,
                m.scan_evaluations,
                m.iterations,
                m.relative_bracket,
                m.limiting
            ),
        })
}
