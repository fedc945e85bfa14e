//! Identification from noisy pressure sensors (issue 14): the `windowed-fit` method with
//! `pressure_noise_pa` of white noise on the sensed pressures, against the noise-free fit.

use super::{hpea_setup, Case, Check, Value};
use hpea_control::identify::identification_samples;
use hpea_control::trajectory::{Trajectory, TrajectoryKind};
use hpea_control::{
    identify_valves, track, ClosedLoop, IdentificationMethod, IdentificationParams, Mode,
    TrackingOptions, ValveModels,
};

fn windowed() -> IdentificationParams {
    IdentificationParams {
        method: IdentificationMethod::WindowedFit,
        ..Default::default()
    }
}

/// The valve models identified by `windowed-fit` from the paper's plant with the case's
/// pressure noise (the noise seed is the plant's default).
fn noisy_models(case: &Case) -> Result<ValveModels, String> {
    let noise = case
        .pressure_noise_pa
        .ok_or_else(|| format!("case `{}` needs `pressure_noise_pa`", case.id))?;
    let mut plant = hpea_plant::PlantParams::paper();
    plant.sensors.pressure_noise_pa = noise;
    identify_valves(&plant, &windowed()).map_err(|e| e.to_string())
}

/// `Check::NoisyValveFitRatio`: the fit RMSE of the noisy `windowed-fit` identification over
/// the noise-free fit's (the default method, as `hpea identify-valves` prints it);
/// `Check::NoisyValvePredictionRatio`: both `windowed-fit` models (noisy and noise-free)
/// evaluated on the same noise-free `windowed-fit` samples, noisy over noise-free.
pub(crate) fn fit_ratio(case: &Case) -> Result<Value, String> {
    let g = case
        .chamber_group
        .unwrap_or(hpea_control::ChamberGroup::Cg1);
    let noisy = noisy_models(case)?;
    let noisy = g.pick(&noisy.cg1, &noisy.cg2);
    if case.check == Check::NoisyValveFitRatio {
        let clean = hpea_setup()?;
        let clean = g.pick(&clean.valves.cg1, &clean.valves.cg2);
        return Ok(Value::Number(
            noisy.fit_rmse_percent / clean.fit_rmse_percent,
            format!(
                "CG{g}: windowed-fit with noise {:.3} % ({} samples), noise-free sample-difference fit {:.3} % ({} samples)",
                noisy.fit_rmse_percent, noisy.samples, clean.fit_rmse_percent, clean.samples
            ),
        ));
    }
    let plant = hpea_plant::PlantParams::paper();
    let reference = identification_samples(&plant, &windowed(), g).map_err(|e| e.to_string())?;
    let clean = identify_valves(&plant, &windowed()).map_err(|e| e.to_string())?;
    let clean = g.pick(&clean.cg1, &clean.cg2);
    let (a, b) = (
        noisy.rmse_percent(&reference),
        clean.rmse_percent(&reference),
    );
    Ok(Value::Number(
        a / b,
        format!(
            "CG{g}, on the {} noise-free windowed-fit samples: model fitted with noise {a:.3} %, noise-free windowed fit {b:.3} %",
            reference.len()
        ),
    ))
}

/// `Check::NoisyTrackingRatio`: every Table 5 trajectory in both modes, tracked by the
/// noise-free plant with the valve models from the noisy `windowed-fit` identification and
/// with the noise-free (default) ones: the largest ratio of the RMSEs.
pub(crate) fn tracking_ratio(case: &Case) -> Result<Value, String> {
    let clean = hpea_setup()?;
    let noisy = ClosedLoop {
        valves: noisy_models(case)?,
        ..clean.clone()
    };
    let mut worst = 0.0_f64;
    let mut detail = Vec::new();
    for kind in TrajectoryKind::ALL {
        for mode in [Mode::Pneumatic, Mode::Hybrid] {
            let run = |setup: &ClosedLoop| {
                track(
                    setup,
                    &Trajectory::new(kind),
                    &TrackingOptions {
                        mode,
                        ..Default::default()
                    },
                )
                .map(|r| r.rmse_deg)
                .map_err(|e| e.to_string())
            };
            let (a, b) = (run(&noisy)?, run(clean)?);
            worst = worst.max(a / b);
            detail.push(format!("{} {} {a:.4}/{b:.4}", kind.name(), mode.name()));
        }
    }
    Ok(Value::Number(
        worst,
        format!(
            "RMSE deg, noisy/noise-free identification: {}",
            detail.join(", ")
        ),
    ))
}

/// `Check::MonteCarloReproducible`: two samples of `hpea robustness`'s Monte Carlo (the
/// paper's scenario, hybrid, trajectory 3) on one and on two threads, twice from the same
/// seed: every draw, tracking RMSE and peak force bit for bit the same, and another seed
/// draws other factors.
pub(crate) fn monte_carlo_reproducible(_case: &Case) -> Result<Value, String> {
    use hpea_coupled::robustness::{draw, monte_carlo, Nominal, Spread};
    let clean = hpea_setup()?;
    let impact = hpea_impact::ImpactParams::paper();
    let impact_plant = hpea_coupled::impact_plant(&impact, &clean.plant);
    let nominal = Nominal {
        plant: clean.plant.clone(),
        controller: clean.controller.clone(),
        impact,
        full: Default::default(),
        tracking_valves: clean.valves.clone(),
        impact_valves: identify_valves(&impact_plant, &Default::default())
            .map_err(|e| e.to_string())?,
        trajectory: TrajectoryKind::MulticycloidalFast,
        actuator: hpea_impact::Actuator::Hybrid,
    };
    let spread = Spread::default();
    let key = |threads: usize| -> Result<Vec<(u64, u64, u64)>, String> {
        Ok(monte_carlo(&nominal, &spread, 2026, 2, Some(threads))
            .map_err(|e| e.to_string())?
            .iter()
            .map(|r| {
                (
                    r.draw.friction.to_bits(),
                    r.tracking_rmse_deg.map_or(0, f64::to_bits),
                    r.impact.as_ref().map_or(0, |i| i.peak_force_n.to_bits()),
                )
            })
            .collect())
    };
    let (one, two) = (key(1)?, key(2)?);
    let other = draw(2027, 0, &spread).friction.to_bits() != one[0].0;
    let same = one == two && one.iter().all(|k| k.1 != 0 && k.2 != 0);
    Ok(Value::Bool(
        same && other,
        format!(
            "seed 2026, 2 samples: 1 and 2 threads {} ({:?}); seed 2027 draws other factors: {other}",
            if one == two { "identical" } else { "DIFFER" },
            one.iter()
                .map(|k| (f64::from_bits(k.1), f64::from_bits(k.2)))
                .collect::<Vec<_>>()
        ),
    ))
}
