//! The Rust side of `benches/peer/run.sh`: the electric lumped impact over the grid of
//! `electric_sweep.py` (speeds 0.05-1.0 m/s x contact distances 0.3-0.9 m, the paper
//! parameters, a fixed window), on the calling thread, through `simulate_batch` (lanes) and
//! `simulate` (one impact after the other). Prints nanoseconds per point and step.
//!
//! `cargo bench -p hpea-benches --bench peer_rust -- [POINTS_PER_AXIS] [WINDOW_S] [LANES]`

use std::time::Instant;

/// Nanoseconds this thread has run on a processor (`/proc/thread-self/schedstat`, Linux):
/// unlike the wall clock, not inflated by other jobs sharing the core. None elsewhere.
fn on_cpu_ns() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

use hpea_impact::{
    simulate, simulate_batch, simulate_lanes, Actuator, ImpactParams, Observation, RunOptions,
};

fn main() {
    // `cargo bench` passes `--bench`; the numbers are the arguments that parse.
    let nums: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n_axis = nums.first().map_or(316, |&n| n as usize);
    let window_s = nums.get(1).copied().unwrap_or(0.03);
    let lin = |a: f64, b: f64, i: usize| a + (b - a) * i as f64 / (n_axis - 1) as f64;
    let params: Vec<ImpactParams> = (0..n_axis)
        .flat_map(|i| (0..n_axis).map(move |j| (i, j)))
        .map(|(i, j)| {
            let mut p = ImpactParams::paper();
            p.simulation.observation = Observation::Window;
            p.simulation.window_s = window_s;
            p.simulation.contact_distance_m = lin(0.3, 0.9, i);
            p.simulation.speed_m_per_s = lin(0.05, 1.0, j);
            p
        })
        .collect();
    let steps = (window_s / 1e-5 - 1e-9).ceil() as f64;
    let point_steps = params.len() as f64 * steps;
    let jobs: Vec<(&ImpactParams, Actuator)> =
        params.iter().map(|p| (p, Actuator::Electric)).collect();
    let (t, c) = (Instant::now(), on_cpu_ns());
    // An optional third number: the lane count (default `hpea_impact::batch::LANES`).
    let batch = match nums.get(2).map(|&n| n as usize) {
        Some(4) => simulate_lanes::<4>(&jobs, RunOptions::default()),
        Some(16) => simulate_lanes::<16>(&jobs, RunOptions::default()),
        _ => simulate_batch(&jobs, RunOptions::default()),
    };
    let batch_ns = t.elapsed().as_secs_f64() * 1e9 / point_steps;
    let batch_cpu = on_cpu_ns().zip(c).map(|(b, a)| (b - a) / point_steps);
    let (t, c) = (Instant::now(), on_cpu_ns());
    let scalar: Vec<_> = jobs
        .iter()
        .map(|&(p, a)| simulate(p, a, RunOptions::default()))
        .collect();
    let scalar_ns = t.elapsed().as_secs_f64() * 1e9 / point_steps;
    let scalar_cpu = on_cpu_ns().zip(c).map(|(b, a)| (b - a) / point_steps);
    let mean = |rs: &[Result<hpea_impact::ImpactResult, hpea_impact::ImpactError>]| {
        rs.iter()
            .map(|r| r.as_ref().unwrap().peak_force_n)
            .sum::<f64>()
            / rs.len() as f64
    };
    assert_eq!(format!("{batch:?}"), format!("{scalar:?}"));
    println!("points {} steps {}", params.len(), steps);
    println!("rust_batch_ns_per_point_step {batch_ns:.3}");
    println!("rust_scalar_ns_per_point_step {scalar_ns:.3}");
    if let (Some(b), Some(s)) = (batch_cpu, scalar_cpu) {
        println!("rust_batch_on_cpu_ns_per_point_step {b:.3}");
        println!("rust_scalar_on_cpu_ns_per_point_step {s:.3}");
    }
    println!("mean_peak_force_n {:.3}", mean(&batch));
}
