//! The reflected mass of the UR5e-class arm (`robots/ur5e.urdf`) along a 1000-sample
//! trajectory at 5 contact points: 5000 evaluations of `M(q)` (composite-rigid-body), the
//! point Jacobian and `1/(u^T J M^-1 J^T u)`. This is the dynamics part of issue 10's speed
//! target (a 1000-sample trajectory of a 6-joint arm against 5 body regions in under 2 s on
//! 2 cores); shape casting and the impact model come on top. See README.md.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hpea_robot::{Robot, Vector3};

const UR5E: &str = include_str!("../robots/ur5e.urdf");
const SAMPLES: usize = 1000;

/// A contact point: the link, the point in its frame, the direction in the base frame.
type Contact = (&'static str, Vector3<f64>, Vector3<f64>);

fn workload() -> (Robot, Vec<Vec<f64>>, Vec<Contact>) {
    let robot = Robot::from_urdf_str(UR5E, &[]).expect("the shipped UR5e loads");
    // A smooth motion of every joint (rad), inside the limits.
    let q = (0..SAMPLES)
        .map(|k| {
            let s = k as f64 / SAMPLES as f64;
            (0..6)
                .map(|j| 1.2 * (std::f64::consts::TAU * s + 0.7 * j as f64).sin())
                .collect()
        })
        .collect();
    let points = vec![
        ("tool0", Vector3::zeros(), Vector3::x()),
        ("wrist_3_link", Vector3::new(0.0, 0.0, 0.05), Vector3::y()),
        ("wrist_2_link", Vector3::new(0.0, 0.0, 0.07), Vector3::z()),
        (
            "forearm_link",
            Vector3::new(-0.2, 0.0, 0.01),
            Vector3::new(1.0, 1.0, 0.0),
        ),
        (
            "upper_arm_link",
            Vector3::new(-0.2, 0.0, 0.14),
            Vector3::new(0.0, 1.0, 1.0),
        ),
    ];
    (robot, q, points)
}

fn reflected_mass(c: &mut Criterion) {
    let (robot, q, points) = workload();
    let run = |robot: &Robot| -> f64 {
        let mut sum = 0.0;
        for qk in &q {
            for (link, p, u) in &points {
                // A configuration where the point cannot move along u has no finite mass:
                // counted as 0 here, as the check would report it (never a pass).
                sum += robot
                    .reflected_mass(black_box(qk), link, p, u)
                    .map_or(0.0, |r| r.reflected_mass_kg);
            }
        }
        sum
    };
    assert!(run(&robot).is_finite() && run(&robot) > 0.0);
    let mut group = c.benchmark_group("robot");
    group.throughput(Throughput::Elements((SAMPLES * points.len()) as u64));
    group.bench_function("ur5e_reflected_mass_1000x5", |b| {
        b.iter(|| run(black_box(&robot)))
    });
    group.finish();
}

criterion_group!(benches, reflected_mass);
criterion_main!(benches);
