//! Regression tests for issue 9, item 1: a PASS must not depend on how long the run is
//! watched. The default (settled) verdict of every point of a sweep across actuators,
//! speeds, contact points and body regions is compared with the verdict on the peak of a
//! 5 s observation of the same impact; a settled PASS that the longer look overturns fails
//! the test.

use hpea_impact::{
    simulate, Actuator, ImpactParams, ImpactResult, Lumped, Observation, RunOptions,
    SimulationError, Simulator,
};
use hpea_iso15066::{BodyRegion, Outcome};
use hpea_sweep::{evaluate, ContactPoint, SweepSpec};

fn lumped(p: &ImpactParams, a: Actuator) -> Result<ImpactResult, SimulationError> {
    Lumped::default().simulate(p, a)
}

fn point(region: BodyRegion, d: f64, constrained: bool) -> ContactPoint {
    ContactPoint {
        label: format!("{region}@{d}"),
        contact_distance_m: d,
        body_region: region,
        constrained,
        surface: hpea_sweep::ContactSurface::NotGiven,
        cover_stiffness_n_per_m: None,
        cover_thickness_m: None,
    }
}

/// Face, skull and abdomen at three lever arms, 0.1-0.5 m/s, all three actuators
/// (constrained), plus the abdomen free (transient): 3 x (9 + 3) x 5 = 180 points.
fn spec() -> SweepSpec {
    let mut contact_points = Vec::new();
    for region in [
        BodyRegion::Face,
        BodyRegion::SkullAndForehead,
        BodyRegion::Abdomen,
    ] {
        for d in [0.4, 0.5, 0.7] {
            contact_points.push(point(region, d, true));
        }
    }
    for d in [0.4, 0.5, 0.7] {
        contact_points.push(point(BodyRegion::Abdomen, d, false));
    }
    SweepSpec {
        base: ImpactParams::paper(),
        actuators: Actuator::ALL.to_vec(),
        contact_points,
        payloads_kg: vec![0.0],
        speeds_m_per_s: vec![0.1, 0.2, 0.3, 0.4, 0.5],
        pressure_measure: Default::default(),
        limits: hpea_iso15066::LimitSet::default_shared(),
    }
}

#[test]
fn settled_verdict_equals_the_verdict_of_a_five_second_look() {
    let s = spec();
    let (mut passes, mut compared, mut inconclusive) = (0, 0, 0);
    let mut wrong = Vec::new();
    for i in 0..s.len() {
        let pt = s.point(i);
        let row = evaluate(&s, &pt, &lumped);
        let c = &s.contact_points[pt.contact];
        let mut long = s.params_for(&pt);
        long.simulation.observation = Observation::Window;
        long.simulation.window_s = 5.0;
        let truth = match simulate(&long, pt.actuator, RunOptions::default()) {
            Ok(r) => s
                .limits
                .check_peak_force(c.body_region, c.contact_type(), r.peak_force_n)
                .map(|f| f.verdict())
                .unwrap_or(Outcome::Error),
            Err(_) => Outcome::Error,
        };
        compared += 1;
        match row.verdict {
            Outcome::Pass => {
                passes += 1;
                if truth != Outcome::Pass {
                    wrong.push(format!(
                        "{} {} {:.1} m/s: settled PASS, 5 s look {truth} ({})",
                        pt.actuator, c.label, pt.speed_m_per_s, row.note
                    ));
                }
            }
            Outcome::Inconclusive => inconclusive += 1,
            v => {
                if v != truth && truth != Outcome::Error {
                    wrong.push(format!(
                        "{} {} {:.1} m/s: settled {v}, 5 s look {truth} ({})",
                        pt.actuator, c.label, pt.speed_m_per_s, row.note
                    ));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {compared}:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
    // The test must exercise PASS verdicts, not only refusals.
    assert!(
        passes >= 40,
        "only {passes} PASS points of {compared} ({inconclusive} INCONCLUSIVE)"
    );
    eprintln!("{compared} points: {passes} PASS, {inconclusive} INCONCLUSIVE, rest FAIL/NOT-PERMISSIBLE; all agree with a 5 s look");
}

#[test]
fn issue_reproduction_hybrid_half_metre_per_second_is_not_a_pass() {
    // Issue 9: PASS at 120.6 N over 0.1 s; 143.3 N over 0.2 s (skull limit 130 N).
    let mut s = spec();
    s.actuators = vec![Actuator::Hybrid];
    s.contact_points = vec![point(BodyRegion::SkullAndForehead, 0.5, true)];
    s.speeds_m_per_s = vec![0.5];
    let row = evaluate(&s, &s.point(0), &lumped);
    assert_eq!(row.verdict, Outcome::Fail, "{row:?}");
    assert!(row.peak_force_n.unwrap() > 143.0, "{row:?}");
}

#[test]
fn an_unstable_free_space_mode_is_never_a_pass() {
    // Issue 9: the pneumatic arm at 0.1 m/s, d = 0.4 m on the free abdomen leaves the body
    // and diverges (4359 N at 3 s with the arm at x = -9.8 m).
    let mut s = spec();
    s.actuators = vec![Actuator::Pneumatic];
    s.contact_points = vec![point(BodyRegion::Abdomen, 0.4, false)];
    s.speeds_m_per_s = vec![0.1];
    let row = evaluate(&s, &s.point(0), &lumped);
    assert_ne!(row.verdict, Outcome::Pass, "{row:?}");
    eprintln!("{row:?}");
}
