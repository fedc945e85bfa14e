//! 10 s of closed-loop hybrid tracking with explicit valve switching (the HPEA-loop issue's
//! benchmark). Target: at least 200x faster than real time on one core, i.e. at most 50 ms
//! of wall time per run. The inverse valve models are identified once, outside the timing.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hpea_control::trajectory::{Trajectory, TrajectoryKind};
use hpea_control::{identify_valves, ClosedLoop, ControllerParams, Mode, TrackingOptions};
use hpea_plant::{PlantParams, Switching};

/// Simulated length of one run.
const SIMULATED_S: f64 = 10.0;

fn bench(c: &mut Criterion) {
    let mut plant = PlantParams::paper();
    plant.valves.switching = Switching::Explicit {
        opening_delay_s: 3e-4,
        closing_delay_s: 2e-4,
    };
    let valves = identify_valves(&plant, &Default::default()).expect("identification");
    let setup = ClosedLoop {
        plant,
        controller: ControllerParams::default(),
        valves,
    };
    let trajectory = Trajectory::new(TrajectoryKind::MulticycloidalFast);
    let options = TrackingOptions {
        mode: Mode::Hybrid,
        duration_s: Some(SIMULATED_S),
        settle_s: 0.0,
        ..Default::default()
    };
    // One untimed run: the workload must be what it claims.
    let r = hpea_control::track(&setup, &trajectory, &options).expect("tracking");
    assert!((r.duration_s - SIMULATED_S).abs() < 1e-9 && r.rmse_deg.is_finite());

    let mut group = c.benchmark_group("track");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    group.warm_up_time(Duration::from_secs(1));
    // Elements = simulated controller samples (1 kHz).
    group.throughput(Throughput::Elements((SIMULATED_S * 1e3) as u64));
    group.bench_function("hybrid_explicit_10s", |b| {
        b.iter(|| hpea_control::track(black_box(&setup), &trajectory, black_box(&options)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
