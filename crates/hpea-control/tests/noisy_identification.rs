//! Identification from noisy pressure sensors (issue 14): the `windowed-fit` method against
//! the noise-free fit.

use hpea_control::identify::identification_samples;
use hpea_control::inverse_valve::InverseValveModel;
use hpea_control::{identify_valves, IdentificationMethod, IdentificationParams};
use hpea_plant::{ChamberGroup, PlantParams};

fn noisy(noise_pa: f64) -> PlantParams {
    let mut p = PlantParams::paper();
    p.sensors.pressure_noise_pa = noise_pa;
    p
}

#[test]
#[ignore = "exploration: prints the fit RMSE against the noise level"]
fn explore_noise_levels() {
    let clean = PlantParams::paper();
    let windowed = IdentificationParams {
        method: IdentificationMethod::WindowedFit,
        ..Default::default()
    };
    let reference =
        identification_samples(&clean, &IdentificationParams::default(), ChamberGroup::Cg1)
            .unwrap();
    let clean_sd = identify_valves(&clean, &IdentificationParams::default()).unwrap();
    let clean_w = identify_valves(&clean, &windowed).unwrap();
    println!(
        "noise-free: sample-difference fit {:.3} %, on reference {:.3} %; windowed fit {:.3} %, on reference {:.3} %",
        clean_sd.cg1.fit_rmse_percent,
        clean_sd.cg1.rmse_percent(&reference),
        clean_w.cg1.fit_rmse_percent,
        clean_w.cg1.rmse_percent(&reference)
    );
    for noise in [100.0, 300.0, 1000.0, 2000.0, 5000.0] {
        let s = identification_samples(&noisy(noise), &windowed, ChamberGroup::Cg1).unwrap();
        let m = InverseValveModel::fit(ChamberGroup::Cg1, &s, windowed.orders).unwrap();
        println!(
            "{noise} Pa: windowed fit {:.3} %, on reference {:.3} %",
            m.fit_rmse_percent,
            m.rmse_percent(&reference)
        );
    }
}

#[test]
#[ignore = "exploration: tracking with valve models identified from noisy data"]
fn explore_tracking() {
    use hpea_control::trajectory::{Trajectory, TrajectoryKind};
    use hpea_control::{track, ClosedLoop, Mode, TrackingOptions};
    let clean = PlantParams::paper();
    let windowed = IdentificationParams {
        method: IdentificationMethod::WindowedFit,
        ..Default::default()
    };
    let ref_w = identification_samples(&clean, &windowed, ChamberGroup::Cg1).unwrap();
    let sets = [
        (
            "sd clean",
            identify_valves(&clean, &IdentificationParams::default()).unwrap(),
        ),
        ("w clean", identify_valves(&clean, &windowed).unwrap()),
        (
            "w 1kPa",
            identify_valves(&noisy(1000.0), &windowed).unwrap(),
        ),
        (
            "w 3kPa",
            identify_valves(&noisy(3000.0), &windowed).unwrap(),
        ),
    ];
    for (name, v) in &sets {
        println!(
            "{name}: cg1 fit {:.3} % on windowed clean ref {:.3} %",
            v.cg1.fit_rmse_percent,
            v.cg1.rmse_percent(&ref_w)
        );
        let setup = ClosedLoop {
            plant: clean.clone(),
            controller: Default::default(),
            valves: v.clone(),
        };
        for kind in TrajectoryKind::ALL {
            let mut line = format!("  {:>24}", kind.name());
            for mode in [Mode::Pneumatic, Mode::Hybrid] {
                let r = track(
                    &setup,
                    &Trajectory::new(kind),
                    &TrackingOptions {
                        mode,
                        ..Default::default()
                    },
                );
                match r {
                    Ok(r) => line += &format!(" {} {:.4} deg", mode.name(), r.rmse_deg),
                    Err(e) => line += &format!(" {} err {e}", mode.name()),
                }
            }
            println!("{line}");
        }
    }
}

#[test]
#[ignore = "exploration: window length and the noise level at which identification degrades"]
fn explore_degradation() {
    use hpea_control::trajectory::{Trajectory, TrajectoryKind};
    use hpea_control::{track, ClosedLoop, Mode, TrackingOptions};
    let clean = PlantParams::paper();
    for (window, noise) in [
        (0.03, 0.0),
        (0.03, 1000.0),
        (0.02, 10000.0),
        (0.02, 30000.0),
        (0.02, 100000.0),
    ] {
        let id = IdentificationParams {
            method: IdentificationMethod::WindowedFit,
            window_s: window,
            ..Default::default()
        };
        let ref_w = identification_samples(&clean, &id, ChamberGroup::Cg1).unwrap();
        let v = match identify_valves(&noisy(noise), &id) {
            Ok(v) => v,
            Err(e) => {
                println!("{window} s {noise} Pa: {e}");
                continue;
            }
        };
        let setup = ClosedLoop {
            plant: clean.clone(),
            controller: Default::default(),
            valves: v.clone(),
        };
        let mut line = format!(
            "{window} s {noise} Pa: fit {:.3} % on ref {:.3} %",
            v.cg1.fit_rmse_percent,
            v.cg1.rmse_percent(&ref_w)
        );
        for mode in [Mode::Pneumatic, Mode::Hybrid] {
            match track(
                &setup,
                &Trajectory::new(TrajectoryKind::MulticycloidalFast),
                &TrackingOptions {
                    mode,
                    ..Default::default()
                },
            ) {
                Ok(r) => line += &format!(" {} {:.4} deg", mode.name(), r.rmse_deg),
                Err(e) => line += &format!(" {} err {e}", mode.name()),
            }
        }
        println!("{line}");
    }
}

#[test]
fn windowed_fit_with_1kpa_noise_stays_within_1_5x_of_the_noise_free_fit() {
    let clean = identify_valves(&PlantParams::paper(), &IdentificationParams::default()).unwrap();
    let windowed = IdentificationParams {
        method: IdentificationMethod::WindowedFit,
        ..Default::default()
    };
    let noisy_fit = identify_valves(&noisy(1000.0), &windowed).unwrap();
    for (n, c) in [(&noisy_fit.cg1, &clean.cg1), (&noisy_fit.cg2, &clean.cg2)] {
        let ratio = n.fit_rmse_percent / c.fit_rmse_percent;
        assert!(
            ratio <= 1.5,
            "{} vs {}: {ratio}",
            n.fit_rmse_percent,
            c.fit_rmse_percent
        );
    }
    // The sample-difference method on the same data fails or fits far worse: the test can
    // tell the methods apart.
    if let Ok(m) = identify_valves(&noisy(1000.0), &IdentificationParams::default()) {
        assert!(m.cg1.fit_rmse_percent > 1.5 * clean.cg1.fit_rmse_percent);
    }
}

#[test]
fn windowed_fit_rejects_a_window_of_fewer_than_four_samples() {
    let id = IdentificationParams {
        method: IdentificationMethod::WindowedFit,
        window_s: 0.002,
        ..Default::default()
    };
    let e = identify_valves(&PlantParams::paper(), &id)
        .unwrap_err()
        .to_string();
    assert!(e.contains("identification.window_s"), "{e}");
}

#[test]
fn the_controller_model_defaults_to_the_plant_and_a_mismatch_changes_the_tracking() {
    use hpea_control::trajectory::{Trajectory, TrajectoryKind};
    use hpea_control::{
        track, ClosedLoop, ControllerParams, Mode, NominalModelParams, TrackingOptions,
    };
    let plant = PlantParams::paper();
    assert_eq!(NominalModelParams::default().applied_to(&plant), plant);
    let valves = identify_valves(&plant, &IdentificationParams::default()).unwrap();
    let run = |controller: ControllerParams| {
        let setup = ClosedLoop {
            plant: plant.clone(),
            controller,
            valves: valves.clone(),
        };
        track(
            &setup,
            &Trajectory::new(TrajectoryKind::Sine1Hz),
            &TrackingOptions {
                mode: Mode::Pneumatic,
                ..Default::default()
            },
        )
        .unwrap()
        .rmse_deg
    };
    let same = run(ControllerParams::default());
    let mut stated = ControllerParams::default();
    // Stating the plant's own values is no mismatch.
    stated.model.supply_pressure_pa = Some(plant.air.supply_pressure_pa);
    stated.model.cg1_volume_at_zero_m3 = Some(plant.cylinders.cg1_volume_at_zero_m3);
    assert_eq!(run(stated), same);
    let mut wrong = ControllerParams::default();
    wrong.model.cg1_volume_at_zero_m3 = Some(1.2 * plant.cylinders.cg1_volume_at_zero_m3);
    wrong.model.supply_pressure_pa = Some(0.95 * plant.air.supply_pressure_pa);
    let mismatched = run(wrong);
    assert!(mismatched != same, "{mismatched} vs {same}");
    let mut bad = ControllerParams::default();
    bad.model.temperature_k = Some(-1.0);
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("controller.model.temperature_k"));
}

#[test]
fn pressure_readings_are_quantised_to_the_resolution() {
    let mut p = noisy(500.0);
    p.sensors.pressure_resolution_pa = 250.0;
    let mut plant = hpea_plant::Plant::at_rest(&p, 1.0).unwrap();
    for _ in 0..10 {
        let s = plant.sense();
        for v in [s.p1_pa, s.p2_pa] {
            assert_eq!((v / 250.0).round() * 250.0, v);
        }
    }
    p.sensors.pressure_resolution_pa = -1.0;
    assert!(p
        .validate()
        .unwrap_err()
        .to_string()
        .contains("sensors.pressure_resolution_pa"));
}
