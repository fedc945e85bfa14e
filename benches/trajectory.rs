//! Issue 10's speed target: a 1000-sample trajectory of a 6-joint arm against 5 body regions.
//! The UR5e-class arm (`robots/ur5e.urdf`) runs the shipped pick-and-place of
//! `scenarios/ur5e-cell.toml` resampled to 1000 samples, against five regions of the
//! standing-at-table posture of that cell (skull, chest and right forearm free; both hands
//! constrained on the table).
//!
//! * `trajectory/ur5e_contacts_1000x5`: the reach of every link to every region along its
//!   instantaneous motion (parry3d nonlinear shape casting), the contact point, normal,
//!   approach speed, reflected mass and driving joint: what every row needs.
//! * `trajectory/ur5e_free_regions_1000x3`: the whole check (contacts, verdicts, speed
//!   scales) against the three free regions, whose rows are the Annex A two-body model.
//!
//! The clamped (constrained) rows run the lumped impact model and `hpea max-speed`'s search
//! per row; their cost is measured with the command line and listed in README.md.

// The joint values are the shipped script's literals (1.5708 rad, as in the CSV), not pi/2.
#![allow(clippy::approx_constant)]

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hpea_cell::{
    ActuatorInertia, BrakingParams, Cell, Check, CoverParams, PostureKind, PostureParams,
    StopParams,
};
use hpea_impact::{Actuator, ImpactParams, Lumped};
use hpea_iso15066::LimitSet;
use hpea_robot::{Payload, Robot, Trajectory, Vector3};

const UR5E: &str = include_str!("../robots/ur5e.urdf");
const SAMPLES: usize = 1000;

/// The legs of `scenarios/make-ur5e-cell-trajectory.py`, each a quintic in joint space.
fn motion() -> Trajectory {
    let h = [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0];
    let aa = [1.2, -1.2, 1.6, -1.97, -1.5708, 0.0];
    let ad = [1.2, -0.8, 1.9, -2.67, -1.5708, 0.0];
    let m = [0.0, -0.75, 1.95, -2.77, -1.5708, 0.0];
    let ba = [-1.2, -1.2, 1.6, -1.97, -1.5708, 0.0];
    let bd = [-1.2, -0.8, 1.9, -2.67, -1.5708, 0.0];
    let legs = [
        ("approach", h, aa, 1.5),
        ("pick", aa, ad, 0.8),
        ("pick", ad, aa, 0.8),
        ("transfer", aa, m, 1.2),
        ("transfer", m, ba, 1.2),
        ("place", ba, bd, 0.8),
        ("place", bd, ba, 0.8),
        ("retract", ba, h, 1.5),
    ];
    let total: f64 = legs.iter().map(|l| l.3).sum();
    let mut t = Trajectory {
        time_s: Vec::new(),
        q: Vec::new(),
        segment: Vec::new(),
    };
    for k in 0..SAMPLES {
        let time = total * k as f64 / (SAMPLES - 1) as f64;
        let mut t0 = 0.0;
        for (name, a, b, d) in &legs {
            if time <= t0 + d + 1e-12 || *name == "retract" {
                let s = ((time - t0) / d).clamp(0.0, 1.0);
                let h = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                t.time_s.push(time);
                t.q.push(a.iter().zip(b).map(|(x, y)| x + (y - x) * h).collect());
                t.segment.push(name.to_string());
                break;
            }
            t0 += d;
        }
    }
    t
}

fn cell(robot: &Robot, free_only: bool) -> Cell {
    let posture = PostureParams {
        kind: PostureKind::StandingAtTable,
        position_m: [-0.95, 0.0],
        facing_deg: 0.0,
        height_m: 1.75,
        table_height_m: 0.9,
        floor_z_m: -0.9,
    };
    let keep: &[&str] = if free_only {
        &["skull", "chest", "right-forearm"]
    } else {
        &["skull", "chest", "right-forearm", "right-hand", "left-hand"]
    };
    let regions: Vec<_> = hpea_cell::posture::regions(&posture)
        .expect("the posture is valid")
        .into_iter()
        .filter(|r| keep.contains(&r.name.as_str()))
        .collect();
    let covers = [CoverParams {
        link: "*".into(),
        thickness_m: 0.01,
        stiffness_n_per_m: 25_000.0,
        contact_radius_m: None,
    }];
    Cell::new(robot, &covers, &regions).expect("the cell builds")
}

fn trajectory(c: &mut Criterion) {
    let robot = Robot::from_urdf_str(UR5E, &[])
        .and_then(|r| r.with_payload(&Payload::point("tool0", 1.0, Vector3::new(0.0, 0.0, 0.05))))
        .expect("the shipped UR5e loads");
    let traj = motion();
    let stop = StopParams {
        category: 1,
        reaction_time_s: 0.1,
        braking: BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: Some(0.25),
            table: None,
        },
    };
    let mut group = c.benchmark_group("trajectory");
    group.sample_size(10);
    group.throughput(Throughput::Elements((SAMPLES * 5) as u64));
    for (name, free_only) in [
        ("ur5e_contacts_1000x5", false),
        ("ur5e_free_regions_1000x3", true),
    ] {
        let cell = cell(&robot, free_only);
        let check = Check {
            robot: &robot,
            cell: &cell,
            stop: &stop,
            base: ImpactParams::paper(),
            actuators: vec![Actuator::Electric],
            link_surfaces: vec![hpea_contact::ContactSurface::NotGiven; robot.links.len()],
            pressure_measure: Default::default(),
            limits: Arc::clone(&LimitSet::default_shared()),
            search: hpea_sweep::SpeedSearch::MAX_SPEED,
            actuator_inertia: ActuatorInertia::Added,
            whole_arm: Default::default(),
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                if free_only {
                    let r = check
                        .run(black_box(&traj), &Lumped::default(), &|| {})
                        .expect("the check runs");
                    black_box(r.rows.len())
                } else {
                    let (c, _) = check
                        .contacts(black_box(&traj), &|| {})
                        .expect("the contacts");
                    black_box(c.len())
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, trajectory);
criterion_main!(benches);
