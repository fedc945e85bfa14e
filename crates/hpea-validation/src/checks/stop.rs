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
