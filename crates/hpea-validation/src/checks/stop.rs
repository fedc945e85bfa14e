//! Protective stops.

use super::*;

/// `Check::StopFinalOverPeak`.
pub(crate) fn stop_final_over_peak(case: &Case) -> Result<Value, String> {
    let a = need_actuator(case)?;
    let mut p = paper_with_window(case);
    let detector = case.detector.unwrap_or(hpea_impact::Detector::Force);
    let mut stop = match detector {
        hpea_impact::Detector::Force => hpea_impact::ProtectiveStopParams::force(10.0),
        hpea_impact::Detector::PositionError => {
            hpea_impact::ProtectiveStopParams::position_error(0.002)
        }
        hpea_impact::Detector::MomentumObserver => {
            hpea_impact::ProtectiveStopParams::momentum_observer(1.0)
        }
    };
    stop.reaction_time_s = 0.01;
    stop.after = case.after_stop.unwrap_or_default();
    p.stop = Some(stop);
    let r = full_run(&p, a, None)?.result;
    Ok(Value::Number(
            r.final_force_n / r.peak_force_n,
            format!(
                "stop at {}, 10 ms reaction, {}: detected {:?} s, peak {:.2} N, after the stop {:.2} N, left {:.2} N after {:.2} s",
                match detector {
                    hpea_impact::Detector::Force => "10 N",
                    hpea_impact::Detector::PositionError => "2 mm position error",
                    hpea_impact::Detector::MomentumObserver => "1 N m observed",
                },
                r.after_stop.map_or("-", |x| x.name()),
                r.detection_time_s,
                r.peak_force_n,
                r.peak_force_after_stop_n.unwrap_or(f64::NAN),
                r.final_force_n,
                r.observed_s
            ),
        ))
}

/// The momentum observer in a full-model impact of the paper's set-up (0.25 m/s, no
/// payload), its detector never firing (threshold 1e6 N m) so the whole contact is observed.
fn observed(case: &Case) -> Result<hpea_coupled::FullImpactResult, String> {
    let a = need_actuator(case)?;
    let mut p = paper();
    p.simulation.observation = hpea_impact::Observation::Settled;
    p.stop = Some(hpea_impact::ProtectiveStopParams::momentum_observer(1e6));
    full_run(&p, a, None)
}

/// `Check::ObserverEstimateError`: the largest difference between the observer's estimate
/// and the ideal observer's response to the true contact torque, over the largest true
/// contact torque. The ideal response is computed here from the true contact torque alone
/// (the plant's contact force, averaged over each sample interval): De Luca and Mattone's
/// residual obeys `r' = K_O (tau_ext - r)`, integrated by the rectangle rule over the
/// sample period `T` as the observer integrates, `r_k = r_{k-1} + K_O T (tau_ext - r_{k-1})`.
pub(crate) fn observer_estimate_error(case: &Case) -> Result<Value, String> {
    let r = observed(case)?;
    let tr = r
        .observer_trace
        .as_ref()
        .ok_or("the run recorded no observer trace")?;
    let gain = hpea_impact::DEFAULT_OBSERVER_GAIN_PER_S;
    let period = r.result.controller_period_s;
    let mut ideal = tr.estimate_nm.first().copied().unwrap_or(0.0);
    let (mut max_err, mut max_tau) = (0.0_f64, 0.0_f64);
    for (k, (&est, &tau)) in tr.estimate_nm.iter().zip(&tr.contact_torque_nm).enumerate() {
        if k > 0 {
            ideal += gain * period * (tau - ideal);
        }
        max_err = max_err.max((est - ideal).abs());
        max_tau = max_tau.max(tau.abs());
    }
    if max_tau <= 0.0 {
        return Err("no contact torque in the run".into());
    }
    Ok(Value::Number(
        max_err / max_tau,
        format!(
            "K_O = {gain} 1/s, {} samples: largest |r - r_ideal| {max_err:.3} N m against the largest contact torque {max_tau:.2} N m (peak force {:.2} N); the estimate before contact {:.4} N m",
            tr.time_s.len(),
            r.result.peak_force_n,
            tr.estimate_nm.first().copied().unwrap_or(f64::NAN)
        ),
    ))
}

/// `Check::ObserverDetectionTime`: the detection time (from contact onset) of the momentum
/// observer at its default threshold.
pub(crate) fn observer_detection_time(case: &Case) -> Result<Value, String> {
    let a = need_actuator(case)?;
    let mut p = paper();
    p.simulation.observation = hpea_impact::Observation::Settled;
    p.stop = Some(hpea_impact::ProtectiveStopParams::momentum_observer(
        hpea_impact::DEFAULT_OBSERVER_THRESHOLD_NM,
    ));
    let r = full_run(&p, a, None)?.result;
    let t = r.detection_time_s.ok_or("the observer never fired")?;
    Ok(Value::Number(
        t,
        format!(
            "threshold {} N m, 10 ms reaction, track: peak {:.2} N, after the stop {:.2} N",
            hpea_impact::DEFAULT_OBSERVER_THRESHOLD_NM,
            r.peak_force_n,
            r.peak_force_after_stop_n.unwrap_or(f64::NAN)
        ),
    ))
}

/// `Check::LumpedObserverEstimateError`: the lumped model's momentum observer (threshold
/// 1e6 N m: it never fires, so the whole contact is observed) against the ideal observer's
/// response to the true contact torque, `r' = K_O (tau_ext - r)` discretised exactly for the
/// torque averaged over each sample interval; the largest difference from one time constant
/// `1/K_O` after contact onset until the joint first sticks (`|x_r'| <=` the zero-velocity
/// band at a sample: from then on the static friction, which the nominal friction model
/// cannot know, is in the estimate), over the largest contact torque.
pub(crate) fn lumped_observer_estimate_error(case: &Case) -> Result<Value, String> {
    let a = need_actuator(case)?;
    let mut p = ImpactParams::paper();
    p.stop = Some(hpea_impact::ProtectiveStopParams::momentum_observer(1e6));
    let r = simulate(
        &p,
        a,
        RunOptions {
            record_trace: true,
            max_trace_rows: 0,
        },
    )
    .map_err(|e| err(&e))?;
    let tr = r
        .observer_trace
        .as_ref()
        .ok_or("the run recorded no observer trace")?;
    let full = r.trace.as_ref().ok_or("the run recorded no trace")?;
    let gain = p.stop.as_ref().map_or(0.0, |s| s.observer_gain_per_s);
    let period = p.simulation.controller_period_s;
    let sps = (period / p.simulation.dt_s).round() as usize;
    let band = p.simulation.zero_velocity_band_m_per_s;
    let skip = (1.0 / (gain * period)).ceil() as usize;
    let g = 1.0 - (-gain * period).exp();
    let (mut ideal, mut max_err, mut max_tau) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut until = tr.time_s.len();
    for (k, (&est, &tau)) in tr.estimate_nm.iter().zip(&tr.contact_torque_nm).enumerate() {
        ideal += g * (tau - ideal);
        max_tau = max_tau.max(tau.abs());
        if until == tr.time_s.len() && full.arm_velocity_m_per_s[k * sps].abs() <= band {
            until = k;
        }
        if k >= skip && k < until {
            max_err = max_err.max((est - ideal).abs());
        }
    }
    if max_tau <= 0.0 {
        return Err("no contact torque in the run".into());
    }
    Ok(Value::Number(
        max_err / max_tau,
        format!(
            "K_O = {gain} 1/s: largest |r - r_ideal| {max_err:.3} N m from {skip} ms until the joint first sticks at {:.3} s, against the largest contact torque {max_tau:.2} N m (peak force {:.2} N)",
            tr.time_s.get(until).copied().unwrap_or(r.observed_s),
            r.peak_force_n
        ),
    ))
}

/// `Check::Category0FreeOscillation`: the paper's electric impact without friction and a
/// category 0 stop (the momentum observer detects, 10 ms reaction), observed for 0.3 s:
/// once the drive is off the arm is a free mass `M_r` on the contact spring `K_hc`, so from
/// the state `(x_s, v_s)` at the stop the force is `K_hc (x_s cos(w tau) + v_s/w
/// sin(w tau))` while positive and zero once the arm has left (it flies off at constant
/// speed), `w = sqrt(K_hc/M_r)`: the largest difference over the amplitude.
pub(crate) fn category_0_free_oscillation() -> Result<Value, String> {
    let mut p = ImpactParams::paper();
    p.electric.friction = FrictionParams {
        kinetic_torque_nm: 0.0,
        static_torque_nm: 0.0,
        viscous_nm_s_per_rad: 0.0,
    };
    p.simulation.observation = hpea_impact::Observation::Window;
    p.simulation.window_s = 0.3;
    p.stop = Some(hpea_impact::ProtectiveStopParams::with_category(
        hpea_impact::StopCategory::Zero,
    ));
    let r = simulate(
        &p,
        Actuator::Electric,
        RunOptions {
            record_trace: true,
            max_trace_rows: 0,
        },
    )
    .map_err(|e| err(&e))?;
    let tr = r.trace.as_ref().ok_or("the run recorded no trace")?;
    let s = (r.stop_time_s.ok_or("the stop never took effect")? / r.dt_s).round() as usize;
    let (x_s, v_s) = (tr.arm_position_m[s], tr.arm_velocity_m_per_s[s]);
    let c = &p.contact;
    let k = c.body_stiffness_n_per_m * c.cover_stiffness_n_per_m
        / (c.body_stiffness_n_per_m + c.cover_stiffness_n_per_m);
    let m = (p.electric.actuator_inertia_kg_m2 + p.link.inertia_kg_m2)
        / p.simulation.contact_distance_m.powi(2);
    let w = (k / m).sqrt();
    let amp = k * (x_s * x_s + (v_s / w).powi(2)).sqrt();
    let (mut left, mut worst) = (false, 0.0_f64);
    for j in s + 1..tr.time_s.len() {
        let tau = (j - s) as f64 * r.dt_s;
        let x = x_s * (w * tau).cos() + v_s / w * (w * tau).sin();
        left |= x <= 0.0 || w * tau > std::f64::consts::PI;
        let f = if left { 0.0 } else { k * x };
        worst = worst.max((tr.impact_force_n[j] - f).abs());
    }
    if !left {
        return Err("the arm never left the head after the drive was cut".into());
    }
    Ok(Value::Number(
        worst / amp,
        format!(
            "detected at {:.1} ms, drive off at {:.1} ms with the arm {:.3} mm in at {:.4} m/s: amplitude {amp:.2} N, largest difference {worst:.2e} N; velocity Verlet's bound (w dt)^2 (1 + pi) = {:.1e}",
            r.detection_time_s.unwrap_or(f64::NAN) * 1e3,
            r.stop_time_s.unwrap_or(f64::NAN) * 1e3,
            x_s * 1e3,
            v_s,
            (w * r.dt_s).powi(2) * (1.0 + std::f64::consts::PI)
        ),
    ))
}
