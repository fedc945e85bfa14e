//! Monte Carlo over the spread of the real machine (issue 14): each sample draws the
//! plant's true parameters around the nominal ones, keeps the controller's model and the
//! valve models at the nominal (data-sheet) values, and runs a tracking trajectory and a
//! full-model impact.
//!
//! Sample `i` draws from its own ChaCha8 stream (`seed`, stream `i`), so a sample's numbers
//! do not depend on which thread runs it or how many there are; [`monte_carlo`] runs the
//! samples in parallel (rayon) and returns them in index order.
//!
//! The distributions are this project's choice where the issue gives only the spread, and
//! a scenario's `[robustness]` section states them ([`Spread`]): by default every factor is
//! uniform in `[1 - f, 1 + f]` (no tails beyond the stated spread); a factor can instead be
//! a normal distribution truncated to the same interval, with the spread a stated number of
//! standard deviations ([`Distribution::TruncatedNormal`], `sigma = f / k`,
//! `truncated_normal_sigmas = k`, default 3). The sensor noise (1 sigma) is uniform in
//! `[0, max_pressure_noise_pa]` and replaces the plant's own `sensors.pressure_noise_pa`.
//!
//! Every factor takes exactly one uniform number `u` in `[0, 1)` from the sample's stream,
//! in the order of [`Draw`]'s fields, whatever its distribution: uniform is
//! `1 + f (2 u - 1)`; truncated normal is the inverse CDF,
//! `1 + f z / k` with `z = Phi^-1(Phi(-k) + u (Phi(k) - Phi(-k)))` (exact truncation, no
//! rejection), so changing one factor's distribution leaves every other draw unchanged.

use hpea_control::trajectory::{Trajectory, TrajectoryKind};
use hpea_control::{track, ClosedLoop, ControllerParams, Mode, TrackingOptions, ValveModels};
use hpea_impact::{Actuator, ImpactParams, ImpactResult, RunOptions};
use hpea_plant::PlantParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{impact_plant, invalid, simulate_full, CoupledError, FullImpactParams};

/// Samples of a Monte Carlo when none are asked for (`hpea robustness --samples`,
/// `[report] samples`).
pub const DEFAULT_SAMPLES: u64 = 20;
/// Seed of the draws when none is given (`--seed`, `[report] seed`).
pub const DEFAULT_SEED: u64 = 15066;
/// The percentile of the impact verdict when none is given (`--percentile`, `[report]
/// percentile` is then what turns the report's Monte Carlo on).
pub const DEFAULT_PERCENTILE: f64 = 95.0;
/// The largest number of samples of one Monte Carlo.
pub const MAX_SAMPLES: u64 = 1_000_000;

/// How a factor is drawn within its spread `f` (`[robustness] distribution`, or per
/// parameter in `[robustness.distributions]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Uniform in `[1 - f, 1 + f]`: every value of the stated tolerance equally likely (the
    /// default; the issue states only the spread).
    #[default]
    Uniform,
    /// A normal distribution around 1 with `sigma = f / k` (`k` =
    /// [`Spread::truncated_normal_sigmas`]), truncated to `[1 - f, 1 + f]`: a tolerance
    /// stated as `k` sigma, with no value beyond it.
    TruncatedNormal,
}

impl Distribution {
    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Uniform => "uniform",
            Distribution::TruncatedNormal => "truncated-normal",
        }
    }
}

/// Per-parameter distributions (`[robustness.distributions]`): unset, the parameter takes
/// [`Spread::distribution`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Distributions {
    /// Friction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Distribution>,
    /// Inertia of the arm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Distribution>,
    /// Payload mass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload: Option<Distribution>,
    /// Valve sonic conductance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valve_conductance: Option<Distribution>,
    /// Valve critical pressure ratio.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_pressure_ratio: Option<Distribution>,
    /// Dead volumes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dead_volume: Option<Distribution>,
    /// Supply pressure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supply_pressure: Option<Distribution>,
}

impl Distributions {
    fn is_empty(&self) -> bool {
        *self == Distributions::default()
    }
}

/// The default of [`Spread::truncated_normal_sigmas`]: a tolerance read as 3 sigma (about
/// 0.27 % of an untruncated normal would lie beyond it).
pub const DEFAULT_TRUNCATED_NORMAL_SIGMAS: f64 = 3.0;

fn is_uniform(d: &Distribution) -> bool {
    *d == Distribution::Uniform
}

fn is_default_sigmas(k: &f64) -> bool {
    *k == DEFAULT_TRUNCATED_NORMAL_SIGMAS
}

/// The stated spread of each parameter (fractions of the nominal value, `+/-`) and how it
/// is drawn: a scenario's `[robustness]` section (unknown fields rejected; unset fields
/// keep these defaults, the issue's spreads).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Spread {
    /// Friction (kinetic both ways, breakaway, viscous): +/-30 %.
    pub friction: f64,
    /// Inertia of the arm without payload: +/-20 %.
    pub inertia: f64,
    /// Payload mass: +/-20 %.
    pub payload: f64,
    /// Valve sonic conductance `C`: +/-20 %.
    pub valve_conductance: f64,
    /// Valve critical pressure ratio `b`: +/-20 %.
    pub critical_pressure_ratio: f64,
    /// Dead volumes `V_01`, `V_02`: +/-20 %.
    pub dead_volume: f64,
    /// Supply pressure: +/-5 %.
    pub supply_pressure: f64,
    /// Largest pressure-sensor noise (1 sigma), drawn uniform in `[0, this]`: 1 kPa.
    pub max_pressure_noise_pa: f64,
    /// The distribution of every factor not named in [`Spread::distributions`]: uniform.
    #[serde(skip_serializing_if = "is_uniform")]
    pub distribution: Distribution,
    /// With [`Distribution::TruncatedNormal`]: how many standard deviations the spread is
    /// (`sigma = f / k`), 1 to 6; default 3.
    #[serde(skip_serializing_if = "is_default_sigmas")]
    pub truncated_normal_sigmas: f64,
    /// Per-parameter distributions (unset: [`Spread::distribution`]).
    #[serde(skip_serializing_if = "Distributions::is_empty")]
    pub distributions: Distributions,
}

impl Default for Spread {
    fn default() -> Self {
        Spread {
            friction: 0.3,
            inertia: 0.2,
            payload: 0.2,
            valve_conductance: 0.2,
            critical_pressure_ratio: 0.2,
            dead_volume: 0.2,
            supply_pressure: 0.05,
            max_pressure_noise_pa: 1000.0,
            distribution: Distribution::Uniform,
            truncated_normal_sigmas: DEFAULT_TRUNCATED_NORMAL_SIGMAS,
            distributions: Distributions::default(),
        }
    }
}

impl Spread {
    /// Each factor in [`Draw`]'s order: (name, spread `f`, distribution).
    pub fn factors(&self) -> [(&'static str, f64, Distribution); 7] {
        let d = &self.distributions;
        let law = |o: Option<Distribution>| o.unwrap_or(self.distribution);
        [
            ("friction", self.friction, law(d.friction)),
            ("inertia", self.inertia, law(d.inertia)),
            ("payload", self.payload, law(d.payload)),
            (
                "valve_conductance",
                self.valve_conductance,
                law(d.valve_conductance),
            ),
            (
                "critical_pressure_ratio",
                self.critical_pressure_ratio,
                law(d.critical_pressure_ratio),
            ),
            ("dead_volume", self.dead_volume, law(d.dead_volume)),
            (
                "supply_pressure",
                self.supply_pressure,
                law(d.supply_pressure),
            ),
        ]
    }

    /// Whether every factor is uniform (the built-in draws).
    pub fn all_uniform(&self) -> bool {
        self.factors()
            .iter()
            .all(|(_, _, d)| *d == Distribution::Uniform)
    }

    /// Checks the fractions (each in `[0, 0.9]`), the noise bound (`[0, 1e5]` Pa) and the
    /// number of sigmas (`[1, 6]`); errors name the field (`robustness.*`), the value and
    /// the allowed range.
    pub fn validate(&self) -> Result<(), CoupledError> {
        for (f, v, _) in self.factors() {
            hpea_fmt::within(format_args!("robustness.{f}"), v, 0.0, 0.9)?;
        }
        hpea_fmt::within(
            "robustness.max_pressure_noise_pa",
            self.max_pressure_noise_pa,
            0.0,
            1e5,
        )?;
        hpea_fmt::within(
            "robustness.truncated_normal_sigmas",
            self.truncated_normal_sigmas,
            1.0,
            6.0,
        )?;
        Ok(())
    }

    /// How the factors are drawn, in words (summary.json's `distributions`).
    pub fn describe(&self) -> String {
        let factors = if self.all_uniform() {
            "every factor uniform in [1 - f, 1 + f]".to_string()
        } else {
            let named = |want: Distribution| {
                self.factors()
                    .iter()
                    .filter(|(_, _, d)| *d == want)
                    .map(|(n, _, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let (u, t) = (
                named(Distribution::Uniform),
                named(Distribution::TruncatedNormal),
            );
            let mut text = format!(
                "{t}: normal around 1 with sigma = f / {}, truncated to [1 - f, 1 + f]",
                hpea_fmt::short(self.truncated_normal_sigmas)
            );
            if !u.is_empty() {
                text.push_str(&format!("; {u}: uniform in [1 - f, 1 + f]"));
            }
            text
        };
        format!("{factors}; sensor noise uniform in [0, max_pressure_noise_pa]; controller model and valve models nominal")
    }

    /// The spread in words for the report (report.json's `robustness.spread`, the HTML).
    pub fn describe_for_report(&self) -> String {
        let names = [
            "friction f =",
            "arm inertia",
            "payload",
            "valve conductance",
            "critical pressure ratio",
            "dead volumes",
            "supply pressure",
        ];
        let uniform = self.all_uniform();
        let sigmas = hpea_fmt::short(self.truncated_normal_sigmas);
        let list: Vec<String> = self
            .factors()
            .iter()
            .zip(names)
            .map(|((_, f, d), name)| match (uniform, d) {
                (true, _) => format!("{name} {f}"),
                (false, Distribution::Uniform) => format!("{name} {f} (uniform)"),
                (false, Distribution::TruncatedNormal) => {
                    format!("{name} {f} (truncated normal, sigma = f / {sigmas})")
                }
            })
            .collect();
        let how = if uniform {
            "uniform in [1 - f, 1 + f]"
        } else {
            "within [1 - f, 1 + f]"
        };
        format!(
            "the plant's true values drawn {how} of the nominal ones: {}; pressure-sensor noise uniform in [0, {} Pa]; the controller's model and the valve models stay nominal",
            list.join(", "),
            self.max_pressure_noise_pa
        )
    }
}

/// The standard normal CDF, `Phi(x) = erfc(-x / sqrt 2) / 2` (libm's erfc: the same bits
/// on every platform).
fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The standard normal quantile `Phi^-1(p)`, `p` in (0, 1): Acklam's rational
/// approximation (relative error 1.15e-9) refined by one Halley step on [`normal_cdf`]
/// (then about 1e-15).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    const P_LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - P_LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    };
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// A factor of spread `f` from one uniform number `u` in `[0, 1)` (module docs).
fn factor_from_uniform(u: f64, f: f64, law: Distribution, sigmas: f64) -> f64 {
    match law {
        Distribution::Uniform => 1.0 + f * (2.0 * u - 1.0),
        Distribution::TruncatedNormal => {
            let lo = normal_cdf(-sigmas);
            let z = normal_quantile(lo + u * (normal_cdf(sigmas) - lo)).clamp(-sigmas, sigmas);
            1.0 + f * z / sigmas
        }
    }
}

/// What one sample drew: the factors on the nominal values and the sensor noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Draw {
    /// Sample index.
    pub index: u64,
    /// Factor on the friction.
    pub friction: f64,
    /// Factor on the arm's inertia.
    pub inertia: f64,
    /// Factor on the payload mass.
    pub payload: f64,
    /// Factor on the valve conductance.
    pub valve_conductance: f64,
    /// Factor on the critical pressure ratio.
    pub critical_pressure_ratio: f64,
    /// Factor on the dead volumes.
    pub dead_volume: f64,
    /// Factor on the supply pressure.
    pub supply_pressure: f64,
    /// Pressure-sensor noise, Pa (1 sigma).
    pub pressure_noise_pa: f64,
    /// The sensor noise's seed.
    pub noise_seed: u64,
}

impl Draw {
    /// The factors in [`Spread::factors`]' order: friction, inertia, payload, valve
    /// conductance, critical pressure ratio, dead volume, supply pressure.
    pub fn factors(&self) -> [f64; 7] {
        [
            self.friction,
            self.inertia,
            self.payload,
            self.valve_conductance,
            self.critical_pressure_ratio,
            self.dead_volume,
            self.supply_pressure,
        ]
    }
}

/// Sample `index` of the Monte Carlo with `seed`: its own ChaCha8 stream.
pub fn draw(seed: u64, index: u64, spread: &Spread) -> Draw {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    let k = spread.truncated_normal_sigmas;
    let [friction, inertia, payload, valve_conductance, critical_pressure_ratio, dead_volume, supply_pressure] =
        spread
            .factors()
            .map(|(_, f, law)| factor_from_uniform(rng.random::<f64>(), f, law, k));
    Draw {
        index,
        friction,
        inertia,
        payload,
        valve_conductance,
        critical_pressure_ratio,
        dead_volume,
        supply_pressure,
        pressure_noise_pa: spread.max_pressure_noise_pa * rng.random::<f64>(),
        noise_seed: rng.random::<u64>(),
    }
}

/// The nominal machine: the scenario's plant, controller, impact and full-model parameters
/// and the valve models identified on the nominal plant (the controller's data sheet).
#[derive(Debug, Clone)]
pub struct Nominal {
    /// The plant as specified.
    pub plant: PlantParams,
    /// The controller.
    pub controller: ControllerParams,
    /// The impact.
    pub impact: ImpactParams,
    /// The full-model approach.
    pub full: FullImpactParams,
    /// Valve models for tracking (identified on `plant`).
    pub tracking_valves: ValveModels,
    /// Valve models for the impact (identified on the impact's plant).
    pub impact_valves: ValveModels,
    /// The trajectory tracked.
    pub trajectory: TrajectoryKind,
    /// The actuator (pneumatic or hybrid) of both runs.
    pub actuator: Actuator,
}

/// The nominal machine as a draw: every factor 1 and the plant's own sensor noise and
/// seed, so that [`run_sample`] on it runs the machine as specified, the same way as every
/// sample (index 0; it is not one of the samples).
pub fn nominal_draw(n: &Nominal) -> Draw {
    Draw {
        index: 0,
        friction: 1.0,
        inertia: 1.0,
        payload: 1.0,
        valve_conductance: 1.0,
        critical_pressure_ratio: 1.0,
        dead_volume: 1.0,
        supply_pressure: 1.0,
        pressure_noise_pa: n.plant.sensors.pressure_noise_pa,
        noise_seed: n.plant.sensors.noise_seed,
    }
}

/// The true plant of a draw, the controller that keeps the nominal model, and the impact.
pub fn perturbed(n: &Nominal, d: &Draw) -> (PlantParams, ControllerParams, ImpactParams) {
    let mut p = n.plant.clone();
    let m = &mut p.mechanics;
    m.positive_kinetic_friction_nm *= d.friction;
    m.negative_kinetic_friction_nm *= d.friction;
    m.static_friction_nm *= d.friction;
    m.viscous_friction_nm_s_per_rad *= d.friction;
    m.base_inertia_kg_m2 *= d.inertia;
    m.payload_mass_kg *= d.payload;
    p.valves.sonic_conductance_m3_per_s_pa *= d.valve_conductance;
    p.valves.critical_pressure_ratio *= d.critical_pressure_ratio;
    p.cylinders.cg1_volume_at_zero_m3 *= d.dead_volume;
    p.cylinders.cg2_volume_at_zero_m3 *= d.dead_volume;
    p.air.supply_pressure_pa *= d.supply_pressure;
    p.sensors.pressure_noise_pa = d.pressure_noise_pa;
    p.sensors.noise_seed = d.noise_seed;
    // The controller keeps its nominal model of everything drawn (unless the scenario
    // already states a model value).
    let mut c = n.controller.clone();
    let model = &mut c.model;
    let nominal = &n.plant;
    model
        .cg1_volume_at_zero_m3
        .get_or_insert(nominal.cylinders.cg1_volume_at_zero_m3);
    model
        .cg2_volume_at_zero_m3
        .get_or_insert(nominal.cylinders.cg2_volume_at_zero_m3);
    model
        .supply_pressure_pa
        .get_or_insert(nominal.air.supply_pressure_pa);
    model
        .base_inertia_kg_m2
        .get_or_insert(nominal.mechanics.base_inertia_kg_m2);
    model
        .payload_mass_kg
        .get_or_insert(n.impact.payload.mass_kg);
    let mut i = n.impact.clone();
    i.payload.mass_kg *= d.payload;
    (p, c, i)
}

/// One sample's results. A run that failed (diverged, no contact) is `None` with the
/// reason in `error`: such a sample has no PASS.
#[derive(Debug, Clone)]
pub struct SampleResult {
    /// What was drawn.
    pub draw: Draw,
    /// RMS tracking error of the trajectory, deg.
    pub tracking_rmse_deg: Option<f64>,
    /// The full-model impact.
    pub impact: Option<ImpactResult>,
    /// The impact's venting time after a venting stop
    /// ([`crate::FullImpactResult::vent_time_s`]).
    pub vent_time_s: Option<f64>,
    /// Why a run failed.
    pub error: Option<String>,
}

/// Runs one sample.
pub fn run_sample(n: &Nominal, d: &Draw) -> SampleResult {
    let (plant, controller, impact) = perturbed(n, d);
    let mut error = None;
    let mode = if n.actuator == Actuator::Hybrid {
        Mode::Hybrid
    } else {
        Mode::Pneumatic
    };
    let setup = ClosedLoop {
        plant: plant.clone(),
        controller: controller.clone(),
        valves: n.tracking_valves.clone(),
    };
    let tracking = track(
        &setup,
        &Trajectory::new(n.trajectory),
        &TrackingOptions {
            mode,
            ..Default::default()
        },
    );
    let tracking_rmse_deg = match tracking {
        Ok(r) if r.rmse_deg.is_finite() => Some(r.rmse_deg),
        Ok(r) => {
            error = Some(format!("tracking RMSE {} is not finite", r.rmse_deg));
            None
        }
        Err(e) => {
            error = Some(format!("tracking: {e}"));
            None
        }
    };
    let impact_plant = impact_plant(&impact, &plant);
    let mut vent_time_s = None;
    let impact = match simulate_full(
        &impact,
        &impact_plant,
        &controller,
        &n.full,
        &n.impact_valves,
        n.actuator,
        RunOptions::default(),
    ) {
        Ok(r) => {
            vent_time_s = r.vent_time_s;
            Some(r.result)
        }
        Err(e) => {
            let msg = format!("impact: {e}");
            error = Some(error.map_or(msg.clone(), |t| format!("{t}; {msg}")));
            None
        }
    };
    SampleResult {
        draw: *d,
        tracking_rmse_deg,
        impact,
        vent_time_s,
        error,
    }
}

/// `samples` samples from `seed`, in parallel on `threads` worker threads (default: one
/// per core), in index order. The results do not depend on `threads`.
pub fn monte_carlo(
    n: &Nominal,
    spread: &Spread,
    seed: u64,
    samples: u64,
    threads: Option<usize>,
) -> Result<Vec<SampleResult>, CoupledError> {
    spread.validate()?;
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(invalid("samples", samples as f64, "1 to 1000000"));
    }
    if let Some(t) = threads {
        if !(1..=1024).contains(&t) {
            return Err(invalid("threads", t as f64, "1 to 1024"));
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| {
            invalid(
                "threads",
                threads.unwrap_or(0) as f64,
                &format!("a thread count the system can start ({e})"),
            )
        })?;
    Ok(pool.install(|| {
        (0..samples)
            .into_par_iter()
            .map(|i| run_sample(n, &draw(seed, i, spread)))
            .collect()
    }))
}

/// The nearest rank of percentile `p` (in (0, 100]) among `len` sorted values, 1-based:
/// `ceil(p / 100 * len)`, at least 1. `None` for no values or a `p` out of range.
pub fn nearest_rank(len: usize, p: f64) -> Option<usize> {
    if len == 0 || !(p > 0.0 && p <= 100.0) {
        return None;
    }
    let rank = ((p / 100.0) * len as f64).ceil() as usize;
    Some(rank.clamp(1, len))
}

/// The nearest-rank percentile `p` (in (0, 100]) of `values`: the smallest value with at
/// least `p` % of the values at or below it (never an interpolation below a sample).
/// `None` for no values or a `p` out of range.
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    let rank = nearest_rank(values.len(), p)?;
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Some(v[rank - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_rank_is_the_ceiling_and_never_below_one() {
        assert_eq!(nearest_rank(20, 95.0), Some(19));
        assert_eq!(nearest_rank(20, 100.0), Some(20));
        assert_eq!(nearest_rank(3, 95.0), Some(3));
        assert_eq!(nearest_rank(20, 1.0), Some(1));
        assert_eq!(nearest_rank(20, 0.0), None);
        assert_eq!(nearest_rank(0, 50.0), None);
        let v: Vec<f64> = (1..=20).rev().map(f64::from).collect();
        assert_eq!(percentile(&v, 95.0), Some(19.0));
        assert_eq!(percentile(&v, 50.0), Some(10.0));
    }

    #[test]
    fn the_normal_quantile_inverts_the_cdf_to_near_machine_precision() {
        // Reference values of Phi^-1 (Abramowitz and Stegun, Table 26.5; R's qnorm).
        for (p, z) in [
            (0.975, 1.959963984540054),
            (0.5, 0.0),
            (0.8413447460685429, 1.0),
            (0.001349898031630095, -3.0),
            (1e-9, -5.997807015007686),
        ] {
            let q = normal_quantile(p);
            assert!((q - z).abs() < 1e-12 * (1.0 + z.abs()), "{p}: {q} vs {z}");
        }
    }

    #[test]
    fn truncated_normal_draws_stay_within_the_spread_with_the_stated_sigma() {
        let spread = Spread {
            distribution: Distribution::TruncatedNormal,
            ..Spread::default()
        };
        let n = 4000;
        let x: Vec<f64> = (0..n).map(|i| draw(7, i, &spread).friction).collect();
        assert!(x.iter().all(|v| (0.7..=1.3).contains(v)), "outside +/-30 %");
        let mean = x.iter().sum::<f64>() / n as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        // sigma = 0.3 / 3 = 0.1, times 0.9866 for the truncation at 3 sigma; a uniform draw
        // would give 0.3 / sqrt 3 = 0.173.
        assert!((mean - 1.0).abs() < 0.006, "mean {mean}");
        assert!((sd - 0.0987).abs() < 0.004, "sd {sd}");
        // One uniform per factor whatever the law: the other factors are unchanged.
        let mixed = Spread {
            distributions: Distributions {
                inertia: Some(Distribution::TruncatedNormal),
                ..Default::default()
            },
            ..Spread::default()
        };
        let (a, b) = (draw(3, 5, &Spread::default()), draw(3, 5, &mixed));
        assert_ne!(a.inertia, b.inertia);
        assert_eq!(
            (a.friction, a.payload, a.supply_pressure, a.noise_seed),
            (b.friction, b.payload, b.supply_pressure, b.noise_seed)
        );
    }

    #[test]
    fn a_zero_spread_draws_the_nominal_factors_and_bad_values_name_the_field() {
        let zero = Spread {
            friction: 0.0,
            inertia: 0.0,
            payload: 0.0,
            valve_conductance: 0.0,
            critical_pressure_ratio: 0.0,
            dead_volume: 0.0,
            supply_pressure: 0.0,
            max_pressure_noise_pa: 0.0,
            distribution: Distribution::TruncatedNormal,
            ..Spread::default()
        };
        let d = draw(1, 2, &zero);
        assert_eq!(
            [d.friction, d.inertia, d.payload, d.valve_conductance],
            [1.0; 4]
        );
        assert_eq!(
            [d.critical_pressure_ratio, d.dead_volume, d.supply_pressure],
            [1.0; 3]
        );
        assert_eq!(d.pressure_noise_pa, 0.0);
        for (bad, field) in [
            (
                Spread {
                    payload: 0.95,
                    ..Spread::default()
                },
                "robustness.payload",
            ),
            (
                Spread {
                    truncated_normal_sigmas: 0.5,
                    ..Spread::default()
                },
                "robustness.truncated_normal_sigmas",
            ),
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }

    /// Without a `[robustness]` section every output is what it was before the section
    /// existed: the draws are the old formula bit for bit and the texts the old texts.
    #[test]
    fn the_built_in_spread_draws_and_states_what_it_did_before_the_section() {
        let spread = Spread::default();
        for i in 0..50 {
            let mut rng = ChaCha8Rng::seed_from_u64(15066);
            rng.set_stream(i);
            let mut old = |f: f64| 1.0 + f * (2.0 * rng.random::<f64>() - 1.0);
            let want = [
                old(0.3),
                old(0.2),
                old(0.2),
                old(0.2),
                old(0.2),
                old(0.2),
                old(0.05),
            ];
            let noise = 1000.0 * rng.random::<f64>();
            let seed = rng.random::<u64>();
            let d = draw(15066, i, &spread);
            assert_eq!(d.factors().map(f64::to_bits), want.map(f64::to_bits));
            assert_eq!(
                (d.pressure_noise_pa.to_bits(), d.noise_seed),
                (noise.to_bits(), seed)
            );
        }
        assert_eq!(
            spread.describe(),
            "every factor uniform in [1 - f, 1 + f]; sensor noise uniform in [0, max_pressure_noise_pa]; controller model and valve models nominal"
        );
        assert_eq!(
            spread.describe_for_report(),
            "the plant's true values drawn uniform in [1 - f, 1 + f] of the nominal ones: friction f = 0.3, arm inertia 0.2, payload 0.2, valve conductance 0.2, critical pressure ratio 0.2, dead volumes 0.2, supply pressure 0.05; pressure-sensor noise uniform in [0, 1000 Pa]; the controller's model and the valve models stay nominal"
        );
        assert_eq!(
            serde_json::to_string(&spread).unwrap(),
            r#"{"friction":0.3,"inertia":0.2,"payload":0.2,"valve_conductance":0.2,"critical_pressure_ratio":0.2,"dead_volume":0.2,"supply_pressure":0.05,"max_pressure_noise_pa":1000.0}"#
        );
    }
}
