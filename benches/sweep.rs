//! Lumped impacts through the sweep machinery (`hpea_sweep::run_sweep`: design points,
//! parallel chunks, ISO checks, CSV streamed to disk) with 1 and 2 threads. The sweep issue's
//! target: 10^5 lumped impacts (100 ms window, dt = 10 us) in at most 10 s on 2 cores, with a
//! parallel efficiency of at least 85 % from 1 to 2 threads. One iteration here is 10^4
//! impacts; the 10^5 figure is 10 x the 2-thread time (the work is the same per point).

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hpea_impact::Actuator;
use hpea_iso15066::{BodyRegion, LimitSet};
use hpea_sweep::{run_sweep, ContactPoint, SweepRun, SweepSpec};

const POINTS: u64 = 10_000;

fn spec() -> SweepSpec {
    SweepSpec {
        base: hpea_benches::paper_window(),
        actuators: Actuator::ALL.to_vec(),
        contact_points: (1..=10)
            .map(|i| ContactPoint {
                label: format!("d{i}"),
                contact_distance_m: 0.3 + 0.05 * i as f64,
                body_region: BodyRegion::SkullAndForehead,
                constrained: true,
                surface: hpea_sweep::ContactSurface::NotGiven,
                cover_stiffness_n_per_m: None,
                cover_thickness_m: None,
            })
            .collect(),
        payloads_kg: vec![0.0, 0.5, 1.0, 1.5],
        // 3 x 10 x 4 x 84 = 10 080; trimmed by the shard below to exactly 10^4 is not
        // possible, so the iteration is 10 080 impacts and the throughput says so.
        speeds_m_per_s: (0..84).map(|i| 0.05 + 0.01 * i as f64).collect(),
        pressure_measure: Default::default(),
        limits: LimitSet::default_shared(),
    }
}

fn bench(c: &mut Criterion) {
    let spec = spec();
    let n = spec.len();
    assert!(n >= POINTS);
    let out = std::env::temp_dir().join(format!("hpea-bench-sweep-{}", std::process::id()));
    let sim = hpea_impact::Lumped::default();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(12));
    group.warm_up_time(Duration::from_secs(1));
    group.throughput(Throughput::Elements(n));
    for threads in [1usize, 2] {
        group.bench_function(format!("lumped_{n}_impacts_{threads}_threads"), |b| {
            let run = SweepRun {
                threads: Some(threads),
                ..SweepRun::lumped()
            };
            b.iter(|| run_sweep(&spec, &sim, &run, &out, &|_, _| {}).unwrap())
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, bench);
criterion_main!(benches);
