//! The lumped engine in lanes (`hpea_impact::simulate_batch`) against the scalar path it is
//! bit-identical to (`hpea_impact::simulate`, one impact after the other), in the same run so
//! that the ratio holds on a loaded machine. Per integration step and impact.
//!
//! * `lanes/{electric,pneumatic,hybrid}_{scalar,batch}`: 64 paper impacts over the fixed
//!   0.1 s window (10^4 steps each), speeds 0.05-1.0 m/s;
//! * `lanes/electric_sweep_10k_{scalar,batch}`: the electric sweep of the issue on a tenth of
//!   its grid (316 speeds 0.05-1.0 m/s x 32 contact distances 0.3-0.9 m = 10 112 points),
//!   observed until settled (today's model), through `hpea_sweep::evaluate_points` on one
//!   thread: design points, simulation, ISO checks, rows. Throughput: the steps simulated.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hpea_benches::{steps_per_run, ACTUATORS};
use hpea_impact::{
    simulate, simulate_batch, simulate_lanes, Actuator, ImpactParams, ImpactResult, RunOptions,
    SimulationError,
};
use hpea_iso15066::{BodyRegion, LimitSet};
use hpea_sweep::{evaluate_points, ContactPoint, Shard, SweepSpec};

const IMPACTS: usize = 64;

fn per_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("lanes");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(4));
    for (name, actuator) in ACTUATORS {
        let params: Vec<ImpactParams> = (0..IMPACTS)
            .map(|i| {
                let mut p = hpea_benches::paper_window();
                p.simulation.speed_m_per_s = 0.05 + 0.95 * i as f64 / (IMPACTS - 1) as f64;
                p
            })
            .collect();
        let steps: u64 = params.iter().map(steps_per_run).sum();
        let jobs: Vec<(&ImpactParams, Actuator)> = params.iter().map(|p| (p, actuator)).collect();
        // The two paths agree (the property test checks it bit for bit).
        let batch = simulate_batch(&jobs, RunOptions::default());
        for (&(p, a), b) in jobs.iter().zip(&batch) {
            let s = simulate(p, a, RunOptions::default()).unwrap();
            assert_eq!(format!("{s:?}"), format!("{:?}", b.as_ref().unwrap()));
        }
        group.throughput(Throughput::Elements(steps));
        group.bench_function(format!("{name}_scalar"), |b| {
            b.iter(|| {
                black_box(&jobs)
                    .iter()
                    .map(|&(p, a)| simulate(p, a, RunOptions::default()).unwrap())
                    .collect::<Vec<_>>()
            })
        });
        group.bench_function(format!("{name}_batch"), |b| {
            b.iter(|| simulate_batch(black_box(&jobs), RunOptions::default()))
        });
        group.bench_function(format!("{name}_batch_4_lanes"), |b| {
            b.iter(|| simulate_lanes::<4>(black_box(&jobs), RunOptions::default()))
        });
        group.bench_function(format!("{name}_batch_16_lanes"), |b| {
            b.iter(|| simulate_lanes::<16>(black_box(&jobs), RunOptions::default()))
        });
    }
    group.finish();
}

fn sweep_spec() -> SweepSpec {
    SweepSpec {
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Electric],
        contact_points: (0..32)
            .map(|i| {
                let d = 0.3 + 0.6 * i as f64 / 31.0;
                ContactPoint {
                    label: format!("d={d}"),
                    contact_distance_m: d,
                    body_region: BodyRegion::SkullAndForehead,
                    constrained: true,
                    surface: hpea_sweep::ContactSurface::NotGiven,
                    cover_stiffness_n_per_m: None,
                    cover_thickness_m: None,
                }
            })
            .collect(),
        payloads_kg: vec![0.0],
        speeds_m_per_s: (0..316).map(|i| 0.05 + 0.95 * i as f64 / 315.0).collect(),
        pressure_measure: Default::default(),
        limits: LimitSet::default_shared(),
    }
}

/// Today's path: one scalar `simulate` per point (a closure simulator runs the points one by
/// one).
fn scalar(p: &ImpactParams, a: Actuator) -> Result<ImpactResult, SimulationError> {
    Ok(simulate(p, a, RunOptions::default())?)
}

fn sweep(c: &mut Criterion) {
    let spec = sweep_spec();
    let lumped = hpea_impact::Lumped::default();
    let rows = evaluate_points(&spec, &lumped, Shard::ALL, Some(1)).unwrap();
    let before = evaluate_points(&spec, &scalar, Shard::ALL, Some(1)).unwrap();
    assert_eq!(format!("{rows:?}"), format!("{before:?}"));
    let steps: u64 = rows
        .iter()
        .map(|r| (r.observed_s.unwrap() / 1e-5).round() as u64)
        .sum();
    let mut group = c.benchmark_group("lanes");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(10));
    group.throughput(Throughput::Elements(steps));
    group.bench_function("electric_sweep_10k_scalar", |b| {
        b.iter(|| evaluate_points(black_box(&spec), &scalar, Shard::ALL, Some(1)).unwrap())
    });
    group.bench_function("electric_sweep_10k_batch", |b| {
        b.iter(|| evaluate_points(black_box(&spec), &lumped, Shard::ALL, Some(1)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, per_step, sweep);
criterion_main!(benches);
