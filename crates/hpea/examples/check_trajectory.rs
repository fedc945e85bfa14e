//! The trajectory check in code: the UR5e-class arm (`robots/ur5e.urdf`) turns its shoulder
//! pan towards a worker standing at a table (the `standing-at-table` posture) and stops short
//! of the worker's right forearm; every sample from which a link could still reach a region
//! within the reach horizon (reaction plus stopping time) is a contact, judged against
//! ISO/TS 15066: free regions by Annex A's two-body model with the cover, constrained ones
//! (the hands on the table) by the lumped impact model.
//!
//! `hpea check-trajectory SCENARIO --out DIR` does the same from a scenario file
//! (`scenarios/ur5e-cell.toml`) and writes the rows, the summary and the figures.
//!
//! `cargo run --release -p hpea --example check_trajectory`

use hpea::cell::{
    ActuatorInertia, BrakingParams, Cell, Check, CoverParams, PostureKind, PostureParams,
    StopParams,
};
use hpea::contact::{ContactSurface, PressureMeasure};
use hpea::impact::{Actuator, ImpactParams, Lumped};
use hpea::iso15066::LimitSet;
use hpea::robot::{Robot, Trajectory};

const UR5E: &str = include_str!("../../../robots/ur5e.urdf");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::from_urdf_str(UR5E, &[])?;
    let h = std::f64::consts::FRAC_PI_2;
    // The pan turns from 0.8 to 0.25 rad in 1.2 s, the wrist low over the table beside the
    // worker: 61 samples, 20 ms apart.
    let q = |pan: f64| vec![pan, -0.9, 1.85, -2.52, -h, 0.0];
    let trajectory = Trajectory {
        time_s: (0..61).map(|k| k as f64 * 0.02).collect(),
        q: (0..61).map(|k| q(0.8 - 0.55 * k as f64 / 60.0)).collect(),
        segment: vec!["sweep".to_string(); 61],
    };
    let regions = hpea::cell::posture::regions(&PostureParams {
        kind: PostureKind::StandingAtTable,
        position_m: [-0.8, 0.0],
        facing_deg: 0.0,
        height_m: 1.75,
        table_height_m: 0.9,
        floor_z_m: -0.9,
    })?;
    let covers = [CoverParams {
        link: "*".into(),
        thickness_m: 0.01,
        stiffness_n_per_m: 25_000.0,
        contact_radius_m: None,
    }];
    let cell = Cell::new(&robot, &covers, &regions)?;
    let stop = StopParams {
        category: 1,
        reaction_time_s: 0.1,
        braking: BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: Some(0.25),
            table: None,
        },
    };
    let check = Check {
        robot: &robot,
        cell: &cell,
        stop: &stop,
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Electric],
        link_surfaces: vec![ContactSurface::NotGiven; robot.links.len()],
        pressure_measure: PressureMeasure::default(),
        limits: LimitSet::default_shared(),
        search: hpea::sweep::SpeedSearch::MAX_SPEED,
        actuator_inertia: ActuatorInertia::Added,
        whole_arm: Default::default(),
    };
    let result = check.run(&trajectory, &Lumped::default(), &|| {})?;
    let s = &result.summary;
    println!(
        "{} samples, {} contacts: verdict {} ({})",
        s.samples, s.contacts, s.verdict, s.note
    );
    for (region, worst) in &s.regions {
        if let Some(w) = worst {
            let r = &result.rows[w.worst_row];
            println!(
                "  {region:16} {:>3} rows, worst {} at t = {:.2} s on {}: {:.1} N (limit {}), speed scale {}",
                w.rows,
                w.verdict,
                r.time_s,
                r.link,
                r.peak_force_n.unwrap_or(f64::NAN),
                r.limit_n.map_or("none".into(), |l| format!("{l} N")),
                w.speed_scale.map_or("none passes".into(), |x| format!("{x:.3}"))
            );
        }
    }
    Ok(())
}
