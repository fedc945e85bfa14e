//! The sensitivity table of validation/README.md (issue 14): one parameter at a time,
//! +/-20 %, the headline numbers. Run with
//! `cargo test --release -p hpea-coupled --test sensitivity -- --ignored --nocapture`.

use hpea_control::trajectory::{Trajectory, TrajectoryKind};
use hpea_control::{identify_valves, track, ClosedLoop, Mode, TrackingOptions};
use hpea_coupled::{identify_air, impact_plant, simulate_full};
use hpea_impact::{Actuator, ImpactParams, RunOptions};
use hpea_plant::PlantParams;
use rayon::prelude::*;

type Edit = fn(&mut PlantParams, f64);

fn headline(plant: &PlantParams) -> Result<[f64; 9], String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let valves = identify_valves(plant, &Default::default()).map_err(|x| e(&x))?;
    let setup = ClosedLoop {
        plant: plant.clone(),
        controller: Default::default(),
        valves,
    };
    let rmse = |mode| {
        track(
            &setup,
            &Trajectory::new(TrajectoryKind::MulticycloidalFast),
            &TrackingOptions {
                mode,
                ..Default::default()
            },
        )
        .map(|r| r.rmse_deg)
        .map_err(|x| e(&x))
    };
    let (hy, pn) = (rmse(Mode::Hybrid)?, rmse(Mode::Pneumatic)?);
    let cut = 1.0 - hy / pn;
    let impact = ImpactParams::paper();
    let ip = impact_plant(&impact, plant);
    let iv = identify_valves(&ip, &Default::default()).map_err(|x| e(&x))?;
    let peak = |a| {
        simulate_full(
            &impact,
            &ip,
            &Default::default(),
            &Default::default(),
            &iv,
            a,
            RunOptions::default(),
        )
        .map(|r| r.result.peak_force_n)
        .map_err(|x| e(&x))
    };
    let air = |step| {
        identify_air(
            &ip,
            &Default::default(),
            &iv,
            std::f64::consts::FRAC_PI_2,
            0.7,
            step,
        )
        .map_err(|x| e(&x))
    };
    let a5 = air(5.0)?;
    let a1 = air(1.0)?;
    Ok([
        pn,
        hy,
        cut,
        peak(Actuator::Pneumatic)?,
        peak(Actuator::Hybrid)?,
        a5.locked_valve_n_per_m,
        a1.delay_50_s.unwrap_or(f64::NAN) * 1e3,
        a5.delay_50_s.unwrap_or(f64::NAN) * 1e3,
        air(10.0)?.delay_50_s.unwrap_or(f64::NAN) * 1e3,
    ])
}

#[test]
#[ignore = "prints the sensitivity table (about a minute in release)"]
fn sensitivity_table() {
    let edits: Vec<(&str, Edit)> = vec![
        ("friction", |p, f| {
            let m = &mut p.mechanics;
            m.positive_kinetic_friction_nm *= f;
            m.negative_kinetic_friction_nm *= f;
            m.static_friction_nm *= f;
            m.viscous_friction_nm_s_per_rad *= f;
        }),
        ("arm inertia", |p, f| p.mechanics.base_inertia_kg_m2 *= f),
        ("payload mass (tracking)", |p, f| {
            p.mechanics.payload_mass_kg *= f
        }),
        ("valve conductance C", |p, f| {
            p.valves.sonic_conductance_m3_per_s_pa *= f
        }),
        ("critical ratio b", |p, f| {
            p.valves.critical_pressure_ratio *= f
        }),
        ("dead volumes V01, V02", |p, f| {
            p.cylinders.cg1_volume_at_zero_m3 *= f;
            p.cylinders.cg2_volume_at_zero_m3 *= f;
        }),
        ("supply pressure", |p, f| p.air.supply_pressure_pa *= f),
    ];
    let mut jobs: Vec<(String, PlantParams)> = vec![("nominal".into(), PlantParams::paper())];
    for (name, edit) in &edits {
        for f in [0.8, 1.2] {
            let mut p = PlantParams::paper();
            edit(&mut p, f);
            jobs.push((format!("{name} x{f}"), p));
        }
    }
    let rows: Vec<(String, Result<[f64; 9], String>)> = jobs
        .par_iter()
        .map(|(n, p)| (n.clone(), headline(p)))
        .collect();
    println!("| parameter | RMSE pneumatic, deg | RMSE hybrid, deg | hybrid RMSE cut | full peak pneumatic, N | full peak hybrid, N | locked-valve K_air, N/m | 50 % delay, 1 N m step, ms | 5 N m | 10 N m |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (n, r) in rows {
        match r {
            Ok(v) => println!(
                "| {n} | {:.4} | {:.4} | {:.1} % | {:.2} | {:.2} | {:.1} | {:.2} | {:.2} | {:.2} |",
                v[0],
                v[1],
                100.0 * v[2],
                v[3],
                v[4],
                v[5],
                v[6],
                v[7],
                v[8]
            ),
            Err(e) => println!("| {n} | error: {e} |"),
        }
    }
}
