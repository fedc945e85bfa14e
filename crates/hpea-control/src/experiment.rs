//! The experiments of section VIII in simulation: position tracking (Table 5, Figs. 9-13),
//! unknown payloads (Table 6, Fig. 14) and pressure tracking (Fig. 8).
//!
//! Every run starts with the arm at rest at the trajectory's start angle, chamber pressures
//! balancing gravity, and a settling period (`settle_s`, default 1 s) in which the
//! controller holds the start angle; metrics are taken over the trajectory only. The
//! position error is the *sensed* error `theta_hat - theta_d` (encoder counts), as measured
//! on hardware.

use hpea_plant::{ChamberGroup, Inputs, Plant, PlantParams};
use serde::{Deserialize, Serialize};

use crate::controller::{Controller, ControllerParams};
use crate::error::ControlError;
use crate::estimator::{estimate_payload, EstimatorParams, PayloadEstimate};
use crate::identify::ValveModels;
use crate::trajectory::{Setpoint, Trajectory};

/// Pneumatic-only (motor off) or hybrid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Motor off.
    Pneumatic,
    /// Motor on.
    Hybrid,
}

impl Mode {
    /// Kebab-case name.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Pneumatic => "pneumatic",
            Mode::Hybrid => "hybrid",
        }
    }
}

/// Options of a tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingOptions {
    /// Pneumatic-only or hybrid.
    pub mode: Mode,
    /// Relative change of the payload's inertia `m_p d_p^2` in the plant (Table 6: -0.53 and
    /// +0.347); the payload mass changes by the same fraction at the same distance, and the
    /// controller is not told.
    pub payload_inertia_change: f64,
    /// Run the offline payload estimator before tracking.
    pub estimator: Option<EstimatorParams>,
    /// Simulated length of the tracking (default: the trajectory's).
    pub duration_s: Option<f64>,
    /// Hold at the start angle before the trajectory (1 s).
    pub settle_s: f64,
    /// Record a trace at every controller sample.
    pub record_trace: bool,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        TrackingOptions {
            mode: Mode::Hybrid,
            payload_inertia_change: 0.0,
            estimator: None,
            duration_s: None,
            settle_s: 1.0,
            record_trace: false,
        }
    }
}

/// A tracking trace, one row per controller sample.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TrackingTrace {
    /// Time from the trajectory start.
    pub time_s: Vec<f64>,
    /// Desired angle.
    pub desired_angle_rad: Vec<f64>,
    /// Sensed (encoder) angle.
    pub sensed_angle_rad: Vec<f64>,
    /// True angle.
    pub angle_rad: Vec<f64>,
    /// Pneumatic torque from the true pressures, eq. 2.
    pub pneumatic_torque_nm: Vec<f64>,
    /// Motor torque, eq. 9.
    pub motor_torque_nm: Vec<f64>,
    /// CG1 pressure (true).
    pub p1_pa: Vec<f64>,
    /// CG2 pressure (true).
    pub p2_pa: Vec<f64>,
    /// Desired CG1 pressure.
    pub desired_p1_pa: Vec<f64>,
    /// Desired CG2 pressure.
    pub desired_p2_pa: Vec<f64>,
    /// CG1 duty.
    pub duty_cg1: Vec<f64>,
    /// CG2 duty.
    pub duty_cg2: Vec<f64>,
}

/// Metrics of a tracking run (Table 5's columns and more).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingResult {
    /// Trajectory name.
    pub trajectory: String,
    /// Mode.
    pub actuator: Mode,
    /// Tracked length.
    pub duration_s: f64,
    /// Payload inertia change in the plant.
    pub payload_inertia_change: f64,
    /// Whether the estimator ran.
    pub estimator: bool,
    /// RMS of the sensed position error.
    pub rmse_deg: f64,
    /// Largest absolute sensed position error.
    pub max_abs_error_deg: f64,
    /// Steady-state error: the largest mean absolute error over the trajectory's dwell
    /// windows (the last half of each dwell); `None` for trajectories without dwells.
    pub steady_state_error_deg: Option<f64>,
    /// Largest absolute error of either chamber pressure against its desired value.
    pub max_pressure_error_pa: f64,
    /// RMS pressure error over both groups.
    pub pressure_rmse_pa: f64,
    /// RMS motor torque (compare with the 1.09 N m continuous rating).
    pub motor_torque_rms_nm: f64,
    /// RMS pneumatic torque.
    pub pneumatic_torque_rms_nm: f64,
    /// Payload estimate, when the estimator ran.
    pub payload_estimate: Option<PayloadEstimate>,
    /// Trace, when asked for.
    pub trace: Option<TrackingTrace>,
}

/// The plant and controller parameters of a closed-loop run, with the fitted valve models.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// Plant (nominal payload).
    pub plant: PlantParams,
    /// Controller.
    pub controller: ControllerParams,
    /// Inverse valve models.
    pub valves: ValveModels,
}

/// Runs the controller against the plant through `trajectory` starting at time 0, calling
/// `each` after every sample with the time, setpoint, plant and command.
pub(crate) fn run_loop(
    plant: &mut Plant,
    ctrl: &mut Controller,
    trajectory: &Trajectory,
    t_start_s: f64,
    n_samples: usize,
    mut each: impl FnMut(f64, &Setpoint, &Plant, &crate::controller::Command),
) -> Result<(), ControlError> {
    let period = ctrl.params().period_s;
    let steps = (period / plant.params().integration.dt_s).round() as usize;
    for k in 0..n_samples {
        let t = t_start_s + k as f64 * period;
        let sp = trajectory.at(t);
        let sensed = plant.sense();
        let cmd = ctrl.update(&sp, &sensed);
        plant.set_inputs(cmd.inputs());
        plant.advance(steps)?;
        each(t, &sp, plant, &cmd);
    }
    Ok(())
}

fn rms(sum_sq: f64, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sum_sq / n as f64).sqrt()
    }
}

/// Tracks `trajectory` in closed loop and reports Table 5's metrics.
pub fn track(
    setup: &ClosedLoop,
    trajectory: &Trajectory,
    options: &TrackingOptions,
) -> Result<TrackingResult, ControlError> {
    let f = options.payload_inertia_change;
    if !(f.is_finite() && f > -1.0 && f <= 10.0) {
        return Err(ControlError::invalid(
            "payload_inertia_change",
            f,
            "a fraction in (-1, 10]",
        ));
    }
    if !(options.settle_s.is_finite() && options.settle_s >= 0.0) {
        return Err(ControlError::invalid(
            "settle_s",
            options.settle_s,
            "a finite number >= 0",
        ));
    }
    let duration = options.duration_s.unwrap_or(trajectory.duration_s());
    if !(duration.is_finite() && duration > 0.0 && duration <= 3600.0) {
        return Err(ControlError::invalid(
            "duration_s",
            duration,
            "a number in (0, 3600] s",
        ));
    }
    let (lo, hi) = trajectory.angle_range_rad();
    let (min_rad, max_rad) = setup.plant.cylinders.angle_limits_rad();
    if lo < min_rad || hi > max_rad {
        return Err(ControlError::invalid(
            "trajectory",
            format!("{:.2}..{:.2} deg", lo.to_degrees(), hi.to_degrees()),
            &format!(
                "within the actuator's stroke, {:.2}..{:.2} deg",
                min_rad.to_degrees(),
                max_rad.to_degrees()
            ),
        ));
    }
    let mut plant_params = setup.plant.clone();
    plant_params.mechanics.payload_mass_kg *= 1.0 + f;
    let mut ctrl_params = setup.controller.clone();
    ctrl_params.motor_enabled = options.mode == Mode::Hybrid;
    let mut ctrl = Controller::new(
        &ctrl_params,
        &plant_params,
        setup.valves.clone().into_array(),
    )?;
    let start = trajectory.start_angle_rad();
    let mut plant = Plant::at_rest(&plant_params, start)?;
    let period = ctrl_params.period_s;

    let payload_estimate = match &options.estimator {
        Some(est) => {
            let e = estimate_payload(&mut plant, &mut ctrl, est, start)?;
            if e.accepted {
                ctrl.set_payload_model(e.inertia_kg_m2, e.payload_mass_kg);
            }
            Some(e)
        }
        None => None,
    };

    // Settle at the start angle.
    let hold = Trajectory::from_segments(
        start,
        &[crate::trajectory::Segment::Dwell { duration_s: 1.0 }],
    )?;
    let settle_n = (options.settle_s / period).round() as usize;
    run_loop(&mut plant, &mut ctrl, &hold, 0.0, settle_n, |_, _, _, _| {})?;

    let n = (duration / period).round() as usize;
    if n == 0 {
        return Err(ControlError::invalid(
            "duration_s",
            duration,
            &format!("at least one controller period ({period} s)"),
        ));
    }
    let dwell = trajectory.dwell_windows();
    let mut dwell_sum = vec![(0.0_f64, 0usize); dwell.len()];
    let (mut e2, mut emax) = (0.0_f64, 0.0_f64);
    let (mut pe2, mut pemax, mut pn) = (0.0_f64, 0.0_f64, 0usize);
    let (mut tm2, mut tp2) = (0.0_f64, 0.0_f64);
    let mut trace = options.record_trace.then(TrackingTrace::default);
    let q = 2.0 * std::f64::consts::PI / plant_params.sensors.encoder_counts_per_rev;
    run_loop(
        &mut plant,
        &mut ctrl,
        trajectory,
        0.0,
        n,
        |t, sp, pl, cmd| {
            let st = pl.state();
            let sensed = (st.theta_rad / q).round() * q;
            // Error at the end of the sample interval against the setpoint there.
            let t_end = t + period;
            let sp_end = trajectory.at(t_end);
            let e = sensed - sp_end.angle_rad;
            e2 += e * e;
            emax = emax.max(e.abs());
            for (i, &(a, b)) in dwell.iter().enumerate() {
                if t_end > a && t_end <= b {
                    dwell_sum[i].0 += e.abs();
                    dwell_sum[i].1 += 1;
                }
            }
            for (p, pd) in [(st.p1_pa, cmd.desired_p1_pa), (st.p2_pa, cmd.desired_p2_pa)] {
                let d = p - pd;
                pe2 += d * d;
                pemax = pemax.max(d.abs());
                pn += 1;
            }
            let out = pl.outputs();
            tm2 += out.motor_torque_nm * out.motor_torque_nm;
            tp2 += out.pneumatic_torque_nm * out.pneumatic_torque_nm;
            if let Some(tr) = trace.as_mut() {
                tr.time_s.push(t_end);
                tr.desired_angle_rad.push(sp_end.angle_rad);
                tr.sensed_angle_rad.push(sensed);
                tr.angle_rad.push(st.theta_rad);
                tr.pneumatic_torque_nm.push(out.pneumatic_torque_nm);
                tr.motor_torque_nm.push(out.motor_torque_nm);
                tr.p1_pa.push(st.p1_pa);
                tr.p2_pa.push(st.p2_pa);
                tr.desired_p1_pa.push(cmd.desired_p1_pa);
                tr.desired_p2_pa.push(cmd.desired_p2_pa);
                tr.duty_cg1.push(cmd.duty_cg1);
                tr.duty_cg2.push(cmd.duty_cg2);
            }
            let _ = sp;
        },
    )?;
    // Only dwell windows the run reached count; none reached means no steady-state error
    // was measured (None), not zero.
    let sse = dwell_sum
        .iter()
        .filter(|(_, c)| *c > 0)
        .map(|(s, c)| s / *c as f64)
        .reduce(f64::max)
        .map(f64::to_degrees);
    Ok(TrackingResult {
        trajectory: trajectory
            .kind()
            .map_or_else(|| "custom".to_string(), |k| k.name().to_string()),
        actuator: options.mode,
        duration_s: n as f64 * period,
        payload_inertia_change: f,
        estimator: options.estimator.is_some(),
        rmse_deg: rms(e2, n).to_degrees(),
        max_abs_error_deg: emax.to_degrees(),
        steady_state_error_deg: sse,
        max_pressure_error_pa: pemax,
        pressure_rmse_pa: rms(pe2, pn),
        motor_torque_rms_nm: rms(tm2, n),
        pneumatic_torque_rms_nm: rms(tp2, n),
        payload_estimate,
        trace,
    })
}

/// Result of the Fig. 8 pressure-tracking experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PressureTrackingResult {
    /// Chamber group tracked.
    pub chamber_group: ChamberGroup,
    /// RMS pressure error.
    pub rmse_pa: f64,
    /// Largest absolute pressure error.
    pub max_abs_error_pa: f64,
    /// Largest desired pressure.
    pub max_desired_pa: f64,
    /// RMS error in % of the largest desired pressure (paper: 0.3 %).
    pub rmse_percent_of_max: f64,
    /// Largest error in % of the largest desired pressure (paper: 0.8 %).
    pub max_abs_error_percent_of_max: f64,
    /// Whether the duty saturated at 0 or 1.
    pub duty_saturated: bool,
    /// Trace, when asked for.
    pub trace: Option<PressureTrace>,
}

/// Trace of the Fig. 8 experiment, one row per controller sample.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PressureTrace {
    /// Time.
    pub time_s: Vec<f64>,
    /// Desired pressure.
    pub desired_pa: Vec<f64>,
    /// True pressure.
    pub pressure_pa: Vec<f64>,
    /// Supply-valve duty.
    pub duty: Vec<f64>,
}

/// The desired pressure of the Fig. 8 experiment: a smooth swing between 150 and 630 kPa
/// (absolute) at 0.5 Hz, `P_d = 150 kPa + 480 kPa (1 - cos(2 pi 0.5 t))/2` (this project's
/// definition; the paper shows but does not define its trajectory). Returns (P, P', P'').
pub fn fig8_desired_pressure(t_s: f64) -> (f64, f64, f64) {
    let (lo, hi, f) = (150e3, 630e3, 0.5);
    let w = 2.0 * std::f64::consts::PI * f;
    let a = 0.5 * (hi - lo);
    (
        lo + a * (1.0 - (w * t_s).cos()),
        a * w * (w * t_s).sin(),
        a * w * w * (w * t_s).cos(),
    )
}

/// Fig. 8: the arm fixed at 90 deg, chamber group `group` tracks
/// [`fig8_desired_pressure`] for `duration_s` while the other group is vented.
pub fn pressure_tracking(
    setup: &ClosedLoop,
    group: ChamberGroup,
    duration_s: f64,
    record_trace: bool,
) -> Result<PressureTrackingResult, ControlError> {
    if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= 3600.0) {
        return Err(ControlError::invalid(
            "duration_s",
            duration_s,
            "a number in (0, 3600] s",
        ));
    }
    let theta = std::f64::consts::FRAC_PI_2;
    let a = &setup.plant.air;
    let p0 = fig8_desired_pressure(0.0).0;
    let (p1, p2) = if group == ChamberGroup::Cg1 {
        (p0, a.atmospheric_pressure_pa)
    } else {
        (a.atmospheric_pressure_pa, p0)
    };
    let mut plant = Plant::new(&setup.plant, theta, p1, p2)?;
    plant.lock(Some(theta))?;
    let mut ctrl = Controller::new(
        &setup.controller,
        &setup.plant,
        setup.valves.clone().into_array(),
    )?;
    let period = setup.controller.period_s;
    let steps = (period / setup.plant.integration.dt_s).round() as usize;
    let n = (duration_s / period).round() as usize;
    if n == 0 {
        return Err(ControlError::invalid(
            "duration_s",
            duration_s,
            &format!("at least one controller period ({period} s)"),
        ));
    }
    let idx = group.index();
    let (mut e2, mut emax, mut pmax) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut saturated = false;
    let mut trace = record_trace.then(PressureTrace::default);
    for k in 0..n {
        let t = k as f64 * period;
        let s = plant.sense();
        let sensed = group.pick(s.p1_pa, s.p2_pa);
        let u = ctrl.pressure_only_update(idx, fig8_desired_pressure(t), sensed, theta);
        saturated |= u <= 0.0 || u >= 1.0;
        plant.set_inputs(Inputs::one_group(group, u));
        plant.advance(steps)?;
        let t_end = t + period;
        let (pd, _, _) = fig8_desired_pressure(t_end);
        let st = plant.state();
        let p = if group == ChamberGroup::Cg1 {
            st.p1_pa
        } else {
            st.p2_pa
        };
        let e = p - pd;
        e2 += e * e;
        emax = emax.max(e.abs());
        pmax = pmax.max(pd);
        if let Some(tr) = trace.as_mut() {
            tr.time_s.push(t_end);
            tr.desired_pa.push(pd);
            tr.pressure_pa.push(p);
            tr.duty.push(u);
        }
    }
    let rmse = rms(e2, n);
    Ok(PressureTrackingResult {
        chamber_group: group,
        rmse_pa: rmse,
        max_abs_error_pa: emax,
        max_desired_pa: pmax,
        rmse_percent_of_max: 100.0 * rmse / pmax,
        max_abs_error_percent_of_max: 100.0 * emax / pmax,
        duty_saturated: saturated,
        trace,
    })
}
