//! The momentum observer and the stop categories in full-model impacts (issue 14).

use hpea_coupled::{impact_plant, simulate_full, FullImpactResult, ObserverTrace};
use hpea_impact::{
    Actuator, AfterStop, ImpactParams, ProtectiveStopParams, RunOptions, StopCategory,
};
use hpea_plant::PlantParams;

fn run(stop: ProtectiveStopParams, actuator: Actuator) -> FullImpactResult {
    let mut p = ImpactParams::paper();
    p.stop = Some(stop);
    let plant = impact_plant(&p, &PlantParams::paper());
    let valves = hpea_control::identify_valves(&plant, &Default::default()).unwrap();
    simulate_full(
        &p,
        &plant,
        &Default::default(),
        &Default::default(),
        &valves,
        actuator,
        RunOptions::default(),
    )
    .unwrap()
}

/// The ideal observer's response, computed from the true contact torque alone: De Luca and
/// Mattone's residual obeys `r' = K_O (tau_ext - r)`; discretised as the observer
/// integrates (rectangle rule, one sample period `T`):
/// `r_k = r_{k-1} + K_O T (mean tau_ext over the last interval - r_{k-1})`.
fn ideal(trace: &ObserverTrace, gain_per_s: f64, period_s: f64, r0: f64) -> Vec<f64> {
    let mut r = r0;
    trace
        .contact_torque_nm
        .iter()
        .enumerate()
        .map(|(k, &tau)| {
            if k > 0 {
                r += gain_per_s * period_s * (tau - r);
            }
            r
        })
        .collect()
}

/// The largest difference between the observer and the ideal response, over the largest
/// true contact torque.
fn observer_error(r: &FullImpactResult, gain: f64) -> (f64, f64) {
    let tr = r.observer_trace.as_ref().expect("observer trace");
    let ideal = ideal(tr, gain, 1e-3, tr.estimate_nm[0]);
    let max_tau = tr
        .contact_torque_nm
        .iter()
        .fold(0.0_f64, |m, t| m.max(t.abs()));
    let max_err = tr
        .estimate_nm
        .iter()
        .zip(&ideal)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    (max_err / max_tau, max_tau)
}

#[test]
#[ignore = "exploration"]
fn explore_observer() {
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        let mut s = ProtectiveStopParams::momentum_observer(1e6);
        s.reaction_time_s = 0.01;
        let r = run(s, a);
        let tr = r.observer_trace.as_ref().unwrap();
        let (e, m) = observer_error(&r, 50.0);
        println!(
            "{a}: r0 {:.4} N m, max |tau| {m:.3} N m, error {:.2} %, peak {:.2} N",
            tr.estimate_nm[0],
            100.0 * e,
            r.result.peak_force_n
        );
        for k in (0..tr.time_s.len()).step_by(10).take(15) {
            println!(
                "  {:.3} r {:.3} tau {:.3}",
                tr.time_s[k], tr.estimate_nm[k], tr.contact_torque_nm[k]
            );
        }
        for th in [0.5, 1.0, 2.0] {
            for cat in [
                None,
                Some(StopCategory::Zero),
                Some(StopCategory::One),
                Some(StopCategory::Two),
            ] {
                let mut s = ProtectiveStopParams::momentum_observer(th);
                s.category = cat;
                let r = run(s, a);
                println!(
                    "  threshold {th} N m, cat {:?}: detected {:?}, stop {:?}, peak {:.2} N, after {:?}, final {:.2} N, vent {:?}, settled {}",
                    cat.map(u8::from),
                    r.result.detection_time_s,
                    r.result.stop_time_s,
                    r.result.peak_force_n,
                    r.result.after_stop.map(AfterStop::name),
                    r.result.final_force_n,
                    r.vent_time_s,
                    r.result.settled
                );
            }
        }
    }
}

#[test]
fn category_0_detected_by_the_observer_vents_and_reports_the_vent_time() {
    let r = run(
        ProtectiveStopParams::with_category(StopCategory::Zero),
        Actuator::Hybrid,
    );
    let res = &r.result;
    assert_eq!(res.detector, Some(hpea_impact::Detector::MomentumObserver));
    assert_eq!(res.stop_category, Some(StopCategory::Zero));
    assert_eq!(res.after_stop, Some(AfterStop::Vent));
    let td = res.detection_time_s.expect("detected");
    assert!(td > 0.0 && td < 0.02, "{td}");
    let vent = r.vent_time_s.expect("vented to 5 %");
    assert!(vent > 0.05 && vent < 5.0, "{vent}");
    assert!(res.final_force_n < res.peak_force_n);
    // The observer's estimate was near zero before contact. (How closely it follows the
    // contact torque is the validation case observer-estimate-*, without a stop: while the
    // chambers vent, the pressure sensors' lag makes the difference grow to about 5 %.)
    let tr = r.observer_trace.as_ref().unwrap();
    assert!(tr.estimate_nm[0].abs() < 0.2, "{}", tr.estimate_nm[0]);
    let (err, _) = observer_error(&r, hpea_impact::DEFAULT_OBSERVER_GAIN_PER_S);
    assert!(err.is_finite());
}

/// The lumped and the full model mean the same by a stop category: for the paper's
/// pneumatic impact with a category 1 stop and no detector stated, both detect with the
/// momentum observer at its default threshold within the same order of magnitude of time
/// (within a factor 3 of each other; the full model's observer sees sensor lags and the
/// plant's nonlinear air, the lumped one the linear air spring), and both end with the
/// chambers vented.
///
/// Catches: a lumped model that detects with the ideal force sensor, or with another
/// threshold or gain, a torque that is not the force times `d_i`, and a category mapped to
/// another reaction in one of the models.
#[test]
fn lumped_and_full_models_agree_on_a_category_1_stop() {
    let stop = ProtectiveStopParams::with_category(StopCategory::One);
    let full = run(stop.clone(), Actuator::Pneumatic).result;
    let mut p = ImpactParams::paper();
    p.stop = Some(stop);
    let lumped = hpea_impact::simulate(&p, Actuator::Pneumatic, RunOptions::default()).unwrap();
    for r in [&full, &lumped] {
        assert_eq!(r.detector, Some(hpea_impact::Detector::MomentumObserver));
        assert_eq!(r.stop_category, Some(StopCategory::One));
        assert_eq!(r.after_stop, Some(AfterStop::Vent));
    }
    let (tf, tl) = (
        full.detection_time_s.expect("full model detects"),
        lumped.detection_time_s.expect("lumped model detects"),
    );
    println!("detection: full {tf} s, lumped {tl} s");
    assert!(
        tl / tf <= 3.0 && tf / tl <= 3.0,
        "detection: full model {tf} s, lumped model {tl} s"
    );
}
