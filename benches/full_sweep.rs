//! A 100-point sweep with the full HPEA model (issue 13, the full loop): pneumatic and
//! hybrid x 10 speeds (0.05-0.5 m/s) x 5 constrained body regions (skull and forehead,
//! face, chest, abdomen, hand and fingers) at `d = 0.7 m`, no payload, observed until
//! settled (the default), through `hpea_sweep::evaluate_points` on one thread: each point
//! runs the approach (0.5 s hold, 0.3 s speed-up, 1 s at speed) and the impact until settled
//! (about 1.2-1.7 s), 2x10^5 to 3.5x10^5 plant steps.
//!
//! `speeds_only_*`: the same 100 points' worth with nothing to share: pneumatic and hybrid x
//! 50 speeds (0.05-1.0 m/s), skull and forehead only; it measures what keeping the approach
//! costs when no other run uses it.
//!
//! `whole_approaches`: every point runs its whole approach (`FullModel::reuse_approaches`
//! off, the path before issue 13); `reused_approaches`: the approach up to the first
//! possible touch is run once per (actuator, speed) and shared between the five regions
//! (the default). The two give the same rows bit for bit (checked here before timing). The
//! valve identification (once per payload in both) is done outside the timing.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use hpea_control::ControllerParams;
use hpea_coupled::{FullImpactParams, FullModel};
use hpea_impact::{Actuator, ImpactParams};
use hpea_iso15066::{BodyRegion, LimitSet};
use hpea_plant::PlantParams;
use hpea_sweep::{evaluate_points, ContactPoint, Shard, SweepSpec};

/// Pneumatic and hybrid x 50 speeds, one region: no two points share an approach.
fn speeds_only() -> SweepSpec {
    let mut s = five_regions();
    s.contact_points.truncate(1);
    s.speeds_m_per_s = (0..50).map(|i| 0.05 + 0.95 * i as f64 / 49.0).collect();
    s
}

fn five_regions() -> SweepSpec {
    let regions = [
        BodyRegion::SkullAndForehead,
        BodyRegion::Face,
        BodyRegion::Chest,
        BodyRegion::Abdomen,
        BodyRegion::HandAndFingers,
    ];
    SweepSpec {
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Pneumatic, Actuator::Hybrid],
        contact_points: regions
            .into_iter()
            .map(|r| ContactPoint {
                label: format!("{r}"),
                contact_distance_m: 0.7,
                body_region: r,
                constrained: true,
                surface: hpea_sweep::ContactSurface::NotGiven,
                cover_stiffness_n_per_m: None,
                cover_thickness_m: None,
            })
            .collect(),
        payloads_kg: vec![0.0],
        speeds_m_per_s: (0..10).map(|i| 0.05 + 0.05 * i as f64).collect(),
        pressure_measure: Default::default(),
        limits: LimitSet::default_shared(),
    }
}

fn bench(c: &mut Criterion) {
    for (name, spec) in [("", five_regions()), ("speeds_only_", speeds_only())] {
        bench_one(c, name, spec);
    }
}

fn bench_one(c: &mut Criterion, name: &str, spec: SweepSpec) {
    assert_eq!(spec.len(), 100);
    let mut model = FullModel::new(
        PlantParams::paper(),
        ControllerParams::default(),
        FullImpactParams::default(),
    );
    model
        .identify_valves(&spec.base, &Default::default(), &spec.payloads_kg)
        .expect("identification");
    let mut whole = model.clone();
    whole.reuse_approaches = false;
    // One untimed run of each: the rows must be the same, every point a verdict.
    let run = |m: &FullModel| evaluate_points(&spec, m, Shard::ALL, Some(1)).expect("sweep");
    let (a, b) = (run(&whole), run(&model.clone()));
    assert_eq!(a, b, "reusing the approach changed a row");
    assert!(a.iter().all(|r| r.peak_force_n.is_some_and(f64::is_finite)));

    let mut group = c.benchmark_group("full_sweep");
    // About a second per iteration: ten samples of one iteration each.
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.warm_up_time(Duration::from_secs(1));
    group.throughput(Throughput::Elements(spec.len()));
    group.bench_function(format!("{name}whole_approaches_100_points"), |bch| {
        bch.iter(|| evaluate_points(black_box(&spec), &whole, Shard::ALL, Some(1)).unwrap())
    });
    group.bench_function(format!("{name}reused_approaches_100_points"), |bch| {
        // A fresh model (no approach kept) every iteration: the sharing within one sweep.
        bch.iter(|| {
            let m = model.clone();
            evaluate_points(black_box(&spec), &m, Shard::ALL, Some(1)).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
