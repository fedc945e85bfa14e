//! Offline payload estimation (section VI). **This project's design**: the paper names the
//! tuning parameters `C_f`, `S_threshold` and `tau_e,threshold` but refers the algorithm to
//! earlier work; what follows keeps those names with the meanings given here.
//!
//! # Test move
//! Before tracking, with the nominal payload model, the controller follows a documented test
//! move from the start angle `theta_0`: a cycloidal move to 90 deg (maximum gravity torque)
//! in `move_s` (1 s), a dwell of `dwell_s` (1 s), a cycloidal move back in `move_s` and a
//! dwell of `dwell_s / 2`. At every 1 kHz sample the sensed angle, the pneumatic torque from
//! the sensed pressures (eq. 2) and the motor torque from the command (eq. 9) are recorded.
//!
//! # Estimation
//! Offline (non-causal filtering is allowed): the acceleration is the central second
//! difference, over `smoothing_s`, of the encoder angle after a zero-phase moving average
//! over `smoothing_s`.
//! The measured torque less the friction model of eq. 8 (`tau_f^+` or `tau_f^-` by the sign
//! of the desired velocity, zero at rest) is modelled as `I_total theta'' + m_p d_p g sin
//! theta` (eqs. 1 and 10). The payload mass `m_p` is fitted by least squares on the samples
//! whose acceleration is below `S_threshold` times the largest (gravity dominates); the
//! inertia `I_total` is then fitted on the samples at or above it, with the fitted gravity
//! torque removed. Both are one-parameter least-squares problems solved with nalgebra's SVD.
//!
//! # Acceptance
//! * `tau_e,threshold` (0.5 N m): the estimate replaces the nominal model only if it lowers
//!   the RMS torque prediction error on the test data by more than this (the payload is then
//!   significantly off-nominal; a smaller gain is within the model's own error floor).
//! * `C_f` (0.9): the model used is `nominal + C_f (estimate - nominal)`, a confidence factor
//!   that keeps a part of the nominal model against estimation error.

use hpea_plant::params::GRAVITY_M_PER_S2;
use hpea_plant::Plant;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::controller::Controller;
use crate::error::ControlError;
use crate::experiment::run_loop;
use crate::trajectory::{Segment, Trajectory};

/// Estimator parameters (Table 4 names; meanings of this project's design, see the module).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorParams {
    /// `C_f`: confidence factor applied to the estimated change (Table 4: 0.9).
    pub c_f: f64,
    /// `S_threshold`: fraction of the largest acceleration separating gravity samples from
    /// inertia samples (Table 4: 0.2).
    pub s_threshold: f64,
    /// `tau_e,threshold`: reduction of the RMS torque prediction error the estimate must
    /// achieve to be used (Table 4: 0.5 N m).
    pub tau_e_threshold_nm: f64,
    /// Length of each cycloidal move of the test (1 s).
    pub move_s: f64,
    /// Dwell at 90 deg (1 s).
    pub dwell_s: f64,
    /// Zero-phase smoothing window of the angle before differentiation (20 ms).
    pub smoothing_s: f64,
}

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams {
            c_f: 0.9,
            s_threshold: 0.2,
            tau_e_threshold_nm: 0.5,
            move_s: 1.0,
            dwell_s: 1.0,
            smoothing_s: 0.02,
        }
    }
}

/// What the estimator found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PayloadEstimate {
    /// `I_total` to use (after `C_f`; the nominal value when not accepted).
    pub inertia_kg_m2: f64,
    /// `m_p` to use (after `C_f`; the nominal value when not accepted).
    pub payload_mass_kg: f64,
    /// The raw least-squares `I_total`.
    pub raw_inertia_kg_m2: f64,
    /// The raw least-squares `m_p`.
    pub raw_payload_mass_kg: f64,
    /// RMS torque prediction error of the nominal model on the test data.
    pub nominal_torque_error_rms_nm: f64,
    /// The same with the raw estimate.
    pub estimated_torque_error_rms_nm: f64,
    /// Whether the estimate replaced the nominal model.
    pub accepted: bool,
    /// Samples used.
    pub samples: usize,
}

fn one_parameter_ls(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    let a = DMatrix::from_column_slice(x.len(), 1, x);
    let b = DVector::from_column_slice(y);
    let sol = a.svd(true, true).solve(&b, 1e-12).ok()?;
    sol[0].is_finite().then_some(sol[0])
}

/// Runs the test move on `plant` with `ctrl` (nominal model) and estimates the payload. The
/// plant ends back at `start_rad`.
pub fn estimate_payload(
    plant: &mut Plant,
    ctrl: &mut Controller,
    p: &EstimatorParams,
    start_rad: f64,
) -> Result<PayloadEstimate, ControlError> {
    for (field, v, lo, hi) in [
        ("estimator.c_f", p.c_f, 0.0, 1.0),
        ("estimator.s_threshold", p.s_threshold, 0.0, 1.0),
        (
            "estimator.tau_e_threshold_nm",
            p.tau_e_threshold_nm,
            0.0,
            100.0,
        ),
        ("estimator.move_s", p.move_s, 0.05, 60.0),
        ("estimator.dwell_s", p.dwell_s, 0.05, 60.0),
        ("estimator.smoothing_s", p.smoothing_s, 0.0, 1.0),
    ] {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(ControlError::invalid(
                field,
                v,
                &format!("a number in [{lo}, {hi}]"),
            ));
        }
    }
    let target = std::f64::consts::FRAC_PI_2;
    let d = target - start_rad;
    let test = Trajectory::from_segments(
        start_rad,
        &[
            Segment::Dwell {
                duration_s: 0.5 * p.dwell_s,
            },
            Segment::Cycloid {
                dtheta_rad: d,
                duration_s: p.move_s,
            },
            Segment::Dwell {
                duration_s: p.dwell_s,
            },
            Segment::Cycloid {
                dtheta_rad: -d,
                duration_s: p.move_s,
            },
            Segment::Dwell {
                duration_s: 0.5 * p.dwell_s,
            },
        ],
    )?;
    let period = ctrl.params().period_s;
    let n = (test.duration_s() / period).round() as usize;
    let geometry = plant.params().cylinders.rack_and_pinion();
    let map = plant.motor_map().clone();
    let (mut theta, mut dp, mut motor, mut vel_d) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    run_loop(plant, ctrl, &test, 0.0, n, |_, sp, _, cmd| {
        // What the controller can know: sensed angle and pressures, its own motor command.
        let Some(s) = cmd.sensed else { return };
        theta.push(s.theta_rad);
        dp.push(s.p1_pa - s.p2_pa);
        motor.push(map.torque_nm(cmd.motor_command_v));
        vel_d.push(sp.velocity_rad_per_s);
    })?;
    // Undo the known first-order pressure-sensor filter (P = P_hat + tau P_hat'), as the
    // valve identification does, so the torque is not measured late.
    let tau_filter = 1.0 / (2.0 * std::f64::consts::PI * plant.params().sensors.pressure_filter_hz);
    let torque: Vec<f64> = crate::signal::undo_first_order_filter(&dp, tau_filter, period)
        .iter()
        .zip(&motor)
        .map(|(p, m)| geometry.torque_nm(*p, 0.0) + m)
        .collect();

    // Zero-phase moving average, then central second difference.
    let half = ((p.smoothing_s / period) / 2.0).round() as usize;
    let smooth = crate::signal::moving_average(&theta, half);
    let f = &ctrl.params().friction;
    let d_p = ctrl.params().nominal_payload_distance_m;
    let (mut acc, mut gsin, mut y) = (Vec::new(), Vec::new(), Vec::new());
    // The second difference is taken over `h` samples, not one: a single encoder count
    // (7.9e-5 rad) over (1 ms)^2 would be 79 rad/s^2 of noise, which would swamp the
    // inertia fit and bias it low (noise in a regressor attenuates its coefficient).
    let h = (2 * half).max(1);
    let hs = h as f64 * period;
    for i in (half + h)..theta.len().saturating_sub(half + h) {
        let a = (smooth[i + h] - 2.0 * smooth[i] + smooth[i - h]) / (hs * hs);
        let friction = if vel_d[i] > 0.0 {
            f.positive_torque_nm
        } else if vel_d[i] < 0.0 {
            f.negative_torque_nm
        } else {
            0.0
        };
        acc.push(a);
        gsin.push(d_p * GRAVITY_M_PER_S2 * smooth[i].sin());
        y.push(torque[i] - friction);
    }
    let a_max = acc.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    let split = p.s_threshold * a_max;
    let (mut gx, mut gy) = (Vec::new(), Vec::new());
    for i in 0..acc.len() {
        if acc[i].abs() < split {
            gx.push(gsin[i]);
            gy.push(y[i]);
        }
    }
    let (nominal_i, nominal_m) = ctrl.payload_model();
    let m_est = one_parameter_ls(&gx, &gy).unwrap_or(nominal_m);
    let (mut ix, mut iy) = (Vec::new(), Vec::new());
    for i in 0..acc.len() {
        if acc[i].abs() >= split && split > 0.0 {
            ix.push(acc[i]);
            iy.push(y[i] - m_est * gsin[i]);
        }
    }
    let i_est = one_parameter_ls(&ix, &iy).unwrap_or(nominal_i);
    let err = |i_tot: f64, m: f64| {
        let s: f64 = (0..acc.len())
            .map(|k| (y[k] - i_tot * acc[k] - m * gsin[k]).powi(2))
            .sum();
        (s / acc.len().max(1) as f64).sqrt()
    };
    let nominal_err = err(nominal_i, nominal_m);
    let est_err = err(i_est, m_est);
    let accepted = i_est > 0.0 && m_est >= 0.0 && nominal_err - est_err > p.tau_e_threshold_nm;
    let (inertia, mass) = if accepted {
        (
            nominal_i + p.c_f * (i_est - nominal_i),
            nominal_m + p.c_f * (m_est - nominal_m),
        )
    } else {
        (nominal_i, nominal_m)
    };
    Ok(PayloadEstimate {
        inertia_kg_m2: inertia,
        payload_mass_kg: mass,
        raw_inertia_kg_m2: i_est,
        raw_payload_mass_kg: m_est,
        nominal_torque_error_rms_nm: nominal_err,
        estimated_torque_error_rms_nm: est_err,
        accepted,
        samples: acc.len(),
    })
}
