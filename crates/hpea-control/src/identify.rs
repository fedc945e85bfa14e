//! Identification of the inverse valve models (section VIII-A), generated from the plant.
//!
//! The arm is held at 90 deg, as in the paper. For each chamber group in turn the supply
//! duty follows a deterministic pseudo-random sequence of levels in [0, 1] held for 10 to
//! 150 ms (ChaCha8 from a fixed seed), while the other group is vented (duty 0). At every
//! 1 kHz sample the sensed (95 Hz filtered) pressure and the applied duty are recorded.
//! Offline, the sensed pressure is optionally smoothed by a zero-phase moving average
//! (`smoothing_s`, off by default), the true pressure is recovered from the first-order sensor
//! filter (`P = P_hat + tau P_hat'`, central differences), the mass flow during each sample
//! interval from eq. 3 with the volume fixed (`mdot = V P' / (k R T)`), and its derivative
//! by central differences. The samples `(mdot, mddot, P_hat) -> u` are fitted by
//! [`InverseValveModel::fit`] with the paper's orders A = 1, B = 3, G = 3.

use hpea_plant::{ChamberGroup, Inputs, Plant, PlantParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::ControlError;
use crate::inverse_valve::{InverseValveModel, PolynomialOrders, ValveSample};

/// How the mass flow and its derivative are recovered from the sensed pressure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum IdentificationMethod {
    /// Sample by sample (the default, unchanged): the sensor filter undone by central
    /// differences, `mdot` from the difference of consecutive samples, `mddot` from central
    /// differences of `mdot`. Exact on noise-free data, but it differentiates the noise
    /// twice: it fails from about 100-200 Pa of pressure noise (validation/README.md).
    #[default]
    SampleDifference,
    /// Filtered-derivative least squares with the sensor lag compensated: inside every hold
    /// of a constant duty (after `settle_s`, the sensor filter's transient), a quadratic is
    /// fitted by least squares to the sensed pressure over each window of `window_s`; the
    /// window is taken a sensor time constant `tau = 1/(2 pi f_c)` later than the flow it
    /// measures (a first-order filter passes a ramp with a delay `tau`:
    /// `P_hat(t + tau) = P(t) + O(tau^2 P'')`). The fitted slope and curvature at the
    /// window's centre give `mdot = V P'/(k R T)` and `mddot = V P''/(k R T)` (eq. 3 with the
    /// volume fixed), the quadratic's value the sensed pressure the controller would read.
    /// The least-squares slope over `N` samples has a noise `sigma sqrt(12/(N (N^2 - 1)))/T`,
    /// 1/40 of the sample difference's for `N = 21`; the price is that the fast transients
    /// right after a duty step are not in the data.
    WindowedFit,
}

/// How the identification experiment is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentificationParams {
    /// Length of the duty sequence per chamber group (40 s).
    pub duration_s: f64,
    /// Shortest hold of a duty level (10 ms).
    pub min_hold_s: f64,
    /// Longest hold of a duty level (150 ms).
    pub max_hold_s: f64,
    /// Arm angle while identifying (90 deg).
    pub arm_angle_deg: f64,
    /// Sample period (1 ms, the controller's).
    pub period_s: f64,
    /// Seed of the duty sequence.
    pub seed: u64,
    /// Polynomial orders (A = 1, B = 3, G = 3).
    pub orders: PolynomialOrders,
    /// Width of an optional zero-phase moving average applied to the sensed pressure before
    /// it is differentiated (default 0: none). With noisy pressure sensors the
    /// sample-to-sample derivative swamps the mass-flow estimate (1 kPa of noise
    /// differentiated at 1 kHz is about 1 g/s, a third of the valve's range) and the fit
    /// fails; smoothing helps against noise but blurs the duty steps, and the fit then
    /// predicts fast transients worse (see validation/README.md).
    pub smoothing_s: f64,
    /// How `mdot` and `mddot` are recovered from the sensed pressure (default
    /// `sample-difference`, the method of the results in validation/README.md;
    /// `windowed-fit` for noisy sensors).
    pub method: IdentificationMethod,
    /// `windowed-fit`: the length of each least-squares window (20 ms: 21 samples at 1 kHz).
    pub window_s: f64,
    /// `windowed-fit`: time after each duty step left out while the sensor filter settles
    /// (6 ms, about 3.6 time constants of the 95 Hz filter).
    pub settle_s: f64,
}

impl Default for IdentificationParams {
    fn default() -> Self {
        IdentificationParams {
            duration_s: 40.0,
            min_hold_s: 0.01,
            max_hold_s: 0.15,
            arm_angle_deg: 90.0,
            period_s: 1e-3,
            seed: 2019,
            orders: PolynomialOrders::default(),
            smoothing_s: 0.0,
            method: IdentificationMethod::SampleDifference,
            window_s: 0.02,
            settle_s: 0.006,
        }
    }
}

/// The two fitted models, as written to and read from a coefficient file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveModels {
    /// CG1's model.
    pub cg1: InverseValveModel,
    /// CG2's model.
    pub cg2: InverseValveModel,
}

impl ValveModels {
    /// JSON text of both models.
    pub fn to_json(&self) -> Result<String, ControlError> {
        serde_json::to_string_pretty(self)
            .map_err(|e| ControlError::Fit(crate::inverse_valve::FitError::BadFile(e.to_string())))
    }

    /// Reads and checks both models from JSON text.
    pub fn from_json(text: &str) -> Result<Self, ControlError> {
        let m: ValveModels = serde_json::from_str(text).map_err(|e| {
            ControlError::Fit(crate::inverse_valve::FitError::BadFile(e.to_string()))
        })?;
        m.cg1.validate()?;
        m.cg2.validate()?;
        if m.cg1.chamber_group != ChamberGroup::Cg1 || m.cg2.chamber_group != ChamberGroup::Cg2 {
            return Err(ControlError::Fit(crate::inverse_valve::FitError::BadFile(
                "`cg1` must hold chamber group 1 and `cg2` chamber group 2".into(),
            )));
        }
        Ok(m)
    }

    /// Both models as an array, CG1 first.
    pub fn into_array(self) -> [InverseValveModel; 2] {
        [self.cg1, self.cg2]
    }
}

/// Runs the identification experiment for chamber group `group` and returns the samples.
pub fn identification_samples(
    plant_params: &PlantParams,
    id: &IdentificationParams,
    group: ChamberGroup,
) -> Result<Vec<ValveSample>, ControlError> {
    let check = |f: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ControlError::invalid(f, v, "a finite number > 0"))
        }
    };
    check("identification.duration_s", id.duration_s)?;
    check("identification.min_hold_s", id.min_hold_s)?;
    check("identification.max_hold_s", id.max_hold_s)?;
    check("identification.period_s", id.period_s)?;
    if id.max_hold_s < id.min_hold_s {
        return Err(ControlError::invalid(
            "identification.max_hold_s",
            id.max_hold_s,
            "at least identification.min_hold_s",
        ));
    }
    let theta = id.arm_angle_deg.to_radians();
    let mut plant = Plant::at_rest(plant_params, theta)?;
    plant.lock(Some(theta))?;
    let steps = (id.period_s / plant_params.integration.dt_s).round() as usize;
    let n = (id.duration_s / id.period_s).round() as usize;
    let mut rng = ChaCha8Rng::seed_from_u64(id.seed + u64::from(group.number()));
    let mut duties = Vec::with_capacity(n);
    let mut sensed = Vec::with_capacity(n + 1);
    let mut level = 0.5;
    let mut left = 0usize;
    for _ in 0..n {
        if left == 0 {
            level = rng.random::<f64>();
            let hold = id.min_hold_s + (id.max_hold_s - id.min_hold_s) * rng.random::<f64>();
            left = ((hold / id.period_s).round() as usize).max(1);
        }
        left -= 1;
        let s = plant.sense();
        sensed.push(group.pick(s.p1_pa, s.p2_pa));
        let inputs = Inputs::one_group(group, level);
        plant.set_inputs(inputs);
        duties.push(level);
        plant.advance(steps)?;
    }
    let s = plant.sense();
    sensed.push(group.pick(s.p1_pa, s.p2_pa));
    if !(id.smoothing_s.is_finite() && id.smoothing_s >= 0.0 && id.smoothing_s <= 1.0) {
        return Err(ControlError::invalid(
            "identification.smoothing_s",
            id.smoothing_s,
            "a number in [0, 1] s",
        ));
    }
    let (v1, v2) = plant_params.cylinders.volumes_m3(theta);
    let v = group.pick(v1, v2);
    let a = &plant_params.air;
    let krt = a.heat_capacity_ratio * a.gas_constant_j_per_kg_k * a.temperature_k;
    let tau = 1.0 / (2.0 * std::f64::consts::PI * plant_params.sensors.pressure_filter_hz);
    if id.method == IdentificationMethod::WindowedFit {
        return windowed_samples(&sensed, &duties, id, tau, v / krt);
    }
    // Offline zero-phase smoothing of the sensed pressure (used for the derivatives only).
    let half = ((id.smoothing_s / id.period_s) / 2.0).round() as usize;
    let smooth = crate::signal::moving_average(&sensed, half);

    // Offline: undo the sensor filter, then eq. 3 with V' = 0.
    let t = id.period_s;
    let p_true = crate::signal::undo_first_order_filter(&smooth, tau, t);
    // mdot during sample interval k: from P(k) to P(k+1).
    let mdot: Vec<f64> = (0..n)
        .map(|k| v * (p_true[k + 1] - p_true[k]) / t / krt)
        .collect();
    let mut samples = Vec::with_capacity(n.saturating_sub(2));
    for k in 1..n.saturating_sub(1) {
        samples.push(ValveSample {
            mdot_kg_per_s: mdot[k],
            mddot_kg_per_s2: (mdot[k + 1] - mdot[k - 1]) / (2.0 * t),
            pressure_pa: sensed[k],
            duty: duties[k],
        });
    }
    Ok(samples)
}

/// The `windowed-fit` samples ([`IdentificationMethod::WindowedFit`]) from the sensed
/// pressures `sensed` (one more than the duties: the reading before each interval and after
/// the last) and the duty held over each interval; `v_over_krt_s2_per_m2` is
/// `V / (k R T)` (s^2/m^2), so that `mdot = V/(kRT) P'`.
fn windowed_samples(
    sensed: &[f64],
    duties: &[f64],
    id: &IdentificationParams,
    tau_s: f64,
    v_over_krt: f64,
) -> Result<Vec<ValveSample>, ControlError> {
    let t = id.period_s;
    if !(id.window_s.is_finite() && id.window_s >= 4.0 * t && id.window_s <= 1.0) {
        return Err(ControlError::invalid(
            "identification.window_s",
            id.window_s,
            &format!(
                "a number in [{}, 1] s (at least four sample periods)",
                4.0 * t
            ),
        ));
    }
    if !(id.settle_s.is_finite() && id.settle_s >= 0.0 && id.settle_s <= 1.0) {
        return Err(ControlError::invalid(
            "identification.settle_s",
            id.settle_s,
            "a number in [0, 1] s",
        ));
    }
    let half = ((id.window_s / t) / 2.0).round() as usize;
    // The window's sample offsets j = -half..=half; sum of j^2 and of j^4 for the
    // least-squares quadratic with orthogonal terms 1, j, j^2 - mean(j^2).
    let offsets: Vec<f64> = (-(half as i64)..=half as i64).map(|j| j as f64).collect();
    let n = offsets.len() as f64;
    let s2: f64 = offsets.iter().map(|j| j * j).sum();
    let m2 = s2 / n;
    let s4c: f64 = offsets.iter().map(|j| (j * j - m2).powi(2)).sum();
    let lag = tau_s / t;
    let settle = id.settle_s / t;
    let mut samples = Vec::new();
    let mut start = 0usize;
    while start < duties.len() {
        let mut end = start + 1;
        while end < duties.len() && duties[end] == duties[start] {
            end += 1;
        }
        // The hold covers the true-time intervals [start, end). A window of sensed samples
        // centred at m shows the true pressure around m - lag; its true span
        // [m - half - lag, m + half - lag] must lie in [start + settle, end].
        let first = (start as f64 + settle + lag + half as f64).ceil() as usize;
        let last_f = end as f64 + lag - half as f64;
        let last = if last_f >= 0.0 {
            (last_f.floor() as usize).min(sensed.len().saturating_sub(half + 1))
        } else {
            0
        };
        let mut m = first.max(half);
        while m <= last && m + half < sensed.len() {
            let w = &sensed[m - half..=m + half];
            let mean = w.iter().sum::<f64>() / n;
            let b = offsets.iter().zip(w).map(|(j, p)| j * p).sum::<f64>() / s2;
            let c = offsets
                .iter()
                .zip(w)
                .map(|(j, p)| (j * j - m2) * p)
                .sum::<f64>()
                / s4c;
            let c0 = mean - c * m2;
            // Slope and curvature at the centre (per sample, then per second); the sensed
            // pressure at the true time of the centre, m - lag.
            let rate = b / t;
            let accel = 2.0 * c / (t * t);
            let x = -lag;
            samples.push(ValveSample {
                mdot_kg_per_s: v_over_krt * rate,
                mddot_kg_per_s2: v_over_krt * accel,
                pressure_pa: c0 + b * x + c * x * x,
                duty: duties[start],
            });
            m += 1;
        }
        start = end;
    }
    Ok(samples)
}

/// Identifies both chamber groups and fits their models.
pub fn identify_valves(
    plant_params: &PlantParams,
    id: &IdentificationParams,
) -> Result<ValveModels, ControlError> {
    let s1 = identification_samples(plant_params, id, ChamberGroup::Cg1)?;
    let s2 = identification_samples(plant_params, id, ChamberGroup::Cg2)?;
    Ok(ValveModels {
        cg1: InverseValveModel::fit(ChamberGroup::Cg1, &s1, id.orders)?,
        cg2: InverseValveModel::fit(ChamberGroup::Cg2, &s2, id.orders)?,
    })
}
