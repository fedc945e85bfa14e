//! Properties of the Table 5 trajectories and of `Trajectory::from_segments`.

use hpea_control::trajectory::{
    cycloid, Segment, Setpoint, Trajectory, TrajectoryError, TrajectoryKind,
};
use proptest::prelude::*;
use std::f64::consts::PI;

const H: f64 = 1e-5;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// Segment boundary times, 0 and the end included (just those two for the sines).
fn boundaries(tr: &Trajectory) -> Vec<f64> {
    if tr.segments().is_empty() {
        return vec![0.0, tr.duration_s()];
    }
    let mut t = 0.0;
    let mut out = vec![0.0];
    for s in tr.segments() {
        t += s.duration_s();
        out.push(t);
    }
    out
}

fn near_boundary(tr: &Trajectory, t: f64) -> bool {
    boundaries(tr).iter().any(|&b| (t - b).abs() < 3.0 * H)
}

fn all() -> Vec<Trajectory> {
    TrajectoryKind::ALL
        .into_iter()
        .map(Trajectory::new)
        .collect()
}

/// Check of velocity and acceleration at `t` against the five-point central difference
/// (fourth order: truncation error `H^4 f^(5) / 30`). The three-point difference used before
/// has a truncation error `H^2 f''' / 6`, which for a 50 ms cycloid of 1 rad is 3e-5 of the
/// velocity and made the 1e-6 tolerance fail for short segments; with five points it is
/// below 1e-11, and rounding (`eps |theta| / H`, about 3e-11) stays far below the tolerance.
fn check_derivatives(tr: &Trajectory, t: f64) {
    let (m2, m1, p1, p2, c) = (
        tr.at(t - 2.0 * H),
        tr.at(t - H),
        tr.at(t + H),
        tr.at(t + 2.0 * H),
        tr.at(t),
    );
    let d5 = |f: &dyn Fn(&hpea_control::trajectory::Setpoint) -> f64| {
        (-f(&p2) + 8.0 * f(&p1) - 8.0 * f(&m1) + f(&m2)) / (12.0 * H)
    };
    let dv = d5(&|s| s.angle_rad);
    let da = d5(&|s| s.velocity_rad_per_s);
    let tol = |x: f64| 1e-6 * x.abs().max(1.0);
    assert!(
        (dv - c.velocity_rad_per_s).abs() < tol(c.velocity_rad_per_s),
        "{:?} t={t}: dtheta/dt {dv} vs {}",
        tr.kind(),
        c.velocity_rad_per_s
    );
    assert!(
        (da - c.acceleration_rad_per_s2).abs() < tol(c.acceleration_rad_per_s2),
        "{:?} t={t}: domega/dt {da} vs {}",
        tr.kind(),
        c.acceleration_rad_per_s2
    );
}

#[test]
fn names_round_trip() {
    let expected = [
        "sine-0.5hz",
        "sine-1hz",
        "multicycloidal-fast",
        "multicycloidal-slow-step",
    ];
    for (i, (kind, name)) in TrajectoryKind::ALL.into_iter().zip(expected).enumerate() {
        assert_eq!(kind.to_string(), name);
        assert_eq!(name.parse::<TrajectoryKind>().unwrap(), kind);
        assert_eq!(usize::from(kind.table5_number()), i + 1);
        let json = serde_json::to_string(&kind).unwrap();
        assert_eq!(json, format!("\"{name}\""));
        assert_eq!(serde_json::from_str::<TrajectoryKind>(&json).unwrap(), kind);
        assert_eq!(Trajectory::new(kind).kind(), Some(kind));
    }
    assert!("sine-2hz".parse::<TrajectoryKind>().is_err());
}

#[test]
fn durations() {
    let d: Vec<f64> = all().iter().map(Trajectory::duration_s).collect();
    assert_eq!(d[0], 8.0);
    assert_eq!(d[1], 8.0);
    assert!((d[2] - 6.5).abs() < 1e-12);
    assert!((d[3] - 15.0).abs() < 1e-12);
}

#[test]
fn ranges() {
    for tr in all() {
        let (lo, hi) = tr.angle_range_rad();
        assert_eq!(tr.start_angle_rad(), 0.0);
        assert!(lo.abs() < 1e-12, "{:?}", tr.kind());
        let top = match tr.kind() {
            Some(TrajectoryKind::MulticycloidalSlowStep) => deg(90.045),
            Some(TrajectoryKind::Sine1Hz) => deg(30.0),
            _ => deg(90.0),
        };
        assert!((hi - top).abs() < 1e-12, "{:?}: {hi}", tr.kind());
        // The sampled angles stay inside the range and reach both ends.
        let n = 150_000;
        let (mut smin, mut smax) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=n {
            let a = tr
                .at(tr.duration_s() * f64::from(i) / f64::from(n))
                .angle_rad;
            assert!(a >= lo - 1e-12 && a <= hi + 1e-12);
            smin = smin.min(a);
            smax = smax.max(a);
        }
        assert!(smin - lo < 1e-9 && hi - smax < 1e-9);
        // Starts and ends at rest at 0.
        assert_eq!(tr.at(0.0).velocity_rad_per_s, 0.0);
        assert!(tr.at(tr.duration_s()).angle_rad.abs() < 1e-12);
        assert!(tr.at(tr.duration_s()).velocity_rad_per_s.abs() < 1e-12);
    }
}

#[test]
fn sines_accelerate_at_start() {
    let tr = Trajectory::new(TrajectoryKind::Sine1Hz);
    let a = tr.at(0.0).acceleration_rad_per_s2;
    assert!((a - deg(15.0) * (2.0 * std::f64::consts::PI).powi(2)).abs() < 1e-9);
    assert!(tr.dwell_windows().is_empty());
    assert!(tr.step_window().is_none());
    assert!(tr.segments().is_empty());
}

#[test]
fn continuity_at_boundaries() {
    for tr in all() {
        for &b in &boundaries(&tr) {
            let eps = 1e-16_f64.max(b * f64::EPSILON * 4.0);
            let (l, r) = (tr.at(b - eps), tr.at(b + eps));
            assert!(
                (l.angle_rad - r.angle_rad).abs() < 1e-12,
                "{:?} t={b}",
                tr.kind()
            );
            assert!(
                (l.velocity_rad_per_s - r.velocity_rad_per_s).abs() < 1e-12,
                "{:?} t={b}",
                tr.kind()
            );
            assert!(tr.at(b).velocity_rad_per_s.abs() < 1e-12);
            // Cycloids and dwells meet with zero acceleration (the sines do not, see docs).
            if !tr.segments().is_empty() {
                assert!(tr.at(b).acceleration_rad_per_s2.abs() < 1e-12);
            }
        }
    }
}

#[test]
fn derivatives_on_a_grid() {
    for tr in all() {
        let n = 20_000;
        for i in 1..n {
            let t = tr.duration_s() * f64::from(i) / f64::from(n);
            if !near_boundary(&tr, t) {
                check_derivatives(&tr, t);
            }
        }
    }
}

#[test]
fn dwell_windows_are_at_rest() {
    for tr in all() {
        for (a, b) in tr.dwell_windows() {
            assert!(a < b && a >= 0.0 && b <= tr.duration_s() + 1e-12);
            let theta = tr.at(a).angle_rad;
            for i in 0..=1000 {
                let s = tr.at(a + (b - a) * f64::from(i) / 1000.0);
                assert_eq!(s.velocity_rad_per_s, 0.0, "{:?}", tr.kind());
                assert_eq!(s.acceleration_rad_per_s2, 0.0);
                assert_eq!(s.angle_rad, theta);
            }
        }
    }
    let slow = Trajectory::new(TrajectoryKind::MulticycloidalSlowStep).dwell_windows();
    let expect = [
        (1.0, 2.0),
        (3.5, 4.0),
        (5.5, 6.0),
        (7.75, 8.5),
        (9.85, 11.0),
        (14.0, 15.0),
    ];
    assert_eq!(slow.len(), expect.len());
    for ((a, b), (ea, eb)) in slow.into_iter().zip(expect) {
        assert!((a - ea).abs() < 1e-12 && (b - eb).abs() < 1e-12, "{a}..{b}");
    }
}

#[test]
fn the_small_step() {
    let tr = Trajectory::new(TrajectoryKind::MulticycloidalSlowStep);
    let (a, b) = tr.step_window().unwrap();
    assert!((a - 8.5).abs() < 1e-12 && (b - 11.0).abs() < 1e-12);
    let (sa, sb) = (tr.at(a), tr.at(b));
    assert!((sa.angle_rad - deg(90.0)).abs() < 1e-12);
    assert!((sb.angle_rad - sa.angle_rad - deg(0.045)).abs() < 1e-12);
    // The move takes 0.2 s, then the angle is held.
    assert!(tr.at(a + 0.1).velocity_rad_per_s > 0.0);
    assert_eq!(tr.at(a + 0.2 + 1e-9).velocity_rad_per_s, 0.0);
    for kind in [
        TrajectoryKind::Sine05Hz,
        TrajectoryKind::Sine1Hz,
        TrajectoryKind::MulticycloidalFast,
    ] {
        assert!(Trajectory::new(kind).step_window().is_none());
    }
}

#[test]
fn clamped_outside_the_run() {
    for tr in all() {
        let end = tr.at(tr.duration_s()).angle_rad;
        for t in [-1e3, -1.0, -1e-9] {
            assert_eq!(tr.at(t), Setpoint::at_rest(tr.start_angle_rad()));
        }
        for t in [tr.duration_s() + 1e-9, tr.duration_s() + 1.0, 1e6] {
            assert_eq!(tr.at(t), Setpoint::at_rest(end));
        }
    }
}

#[test]
fn from_segments_rejects_bad_input() {
    let d = |duration_s| Segment::Dwell { duration_s };
    assert_eq!(
        Trajectory::from_segments(0.0, &[]),
        Err(TrajectoryError::Empty)
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = Trajectory::from_segments(0.0, &[d(1.0), d(bad)]).unwrap_err();
        assert!(matches!(err, TrajectoryError::BadDuration { index: 1, .. }));
    }
    let bad_move = Segment::Cycloid {
        dtheta_rad: f64::NAN,
        duration_s: 1.0,
    };
    assert!(Trajectory::from_segments(0.0, &[bad_move]).is_err());
    assert!(Trajectory::from_segments(f64::INFINITY, &[d(1.0)]).is_err());
    let tr = Trajectory::from_segments(0.2, &[d(1.0)]).unwrap();
    assert_eq!(tr.kind(), None);
    assert_eq!(tr.dwell_windows(), vec![(0.5, 1.0)]);
    assert_eq!(tr.angle_range_rad(), (0.2, 0.2));
}

fn segment() -> impl Strategy<Value = Segment> {
    prop_oneof![
        (0.01..3.0f64).prop_map(|duration_s| Segment::Dwell { duration_s }),
        (-2.0..2.0f64, 0.05..3.0f64).prop_map(|(dtheta_rad, duration_s)| Segment::Cycloid {
            dtheta_rad,
            duration_s
        }),
    ]
}

proptest! {
    #[test]
    fn cycloid_properties(theta0 in -3.0..3.0f64, dtheta in -2.0..2.0f64, dur in 0.05..3.0f64, s in 0.0..1.0f64) {
        let start = cycloid(theta0, dtheta, dur, 0.0);
        let end = cycloid(theta0, dtheta, dur, dur);
        prop_assert_eq!(start, Setpoint::at_rest(theta0));
        prop_assert_eq!(end, Setpoint::at_rest(theta0 + dtheta));
        // Just inside the ends velocity and acceleration tend to 0 (relative to their peaks).
        let e = 1e-9 * dur;
        let (v_peak, a_peak) = (2.0 * dtheta.abs() / dur, 2.0 * PI * dtheta.abs() / (dur * dur));
        for p in [cycloid(theta0, dtheta, dur, e), cycloid(theta0, dtheta, dur, dur - e)] {
            prop_assert!(p.velocity_rad_per_s.abs() <= 1e-12 * v_peak.max(1.0));
            prop_assert!(p.acceleration_rad_per_s2.abs() <= 1e-7 * a_peak.max(1.0));
        }
        // Monotonic, inside [theta0, theta0 + dtheta].
        let p = cycloid(theta0, dtheta, dur, s * dur);
        prop_assert!(p.velocity_rad_per_s * dtheta >= 0.0);
        let (lo, hi) = (theta0.min(theta0 + dtheta), theta0.max(theta0 + dtheta));
        prop_assert!(p.angle_rad >= lo - 1e-12 && p.angle_rad <= hi + 1e-12);
    }

    #[test]
    fn segment_lists(start in -1.0..1.0f64, segs in prop::collection::vec(segment(), 1..8), u in 0.0..1.0f64) {
        let tr = Trajectory::from_segments(start, &segs).unwrap();
        let total: f64 = segs.iter().map(Segment::duration_s).sum();
        prop_assert!((tr.duration_s() - total).abs() < 1e-12);
        let end = start + segs.iter().map(Segment::dtheta_rad).sum::<f64>();
        prop_assert!((tr.at(total).angle_rad - end).abs() < 1e-12);
        for &b in &boundaries(&tr) {
            let eps = 1e-13;
            let (l, r) = (tr.at(b - eps), tr.at(b + eps));
            prop_assert!((l.angle_rad - r.angle_rad).abs() < 1e-12);
            prop_assert!((l.velocity_rad_per_s - r.velocity_rad_per_s).abs() < 1e-12);
        }
        let t = u * total;
        if !near_boundary(&tr, t) && t > 3.0 * H && t < total - 3.0 * H {
            check_derivatives(&tr, t);
        }
        let (lo, hi) = tr.angle_range_rad();
        prop_assert!(tr.at(t).angle_rad >= lo - 1e-12 && tr.at(t).angle_rad <= hi + 1e-12);
        for (a, b) in tr.dwell_windows() {
            prop_assert_eq!(tr.at(0.5 * (a + b)).velocity_rad_per_s, 0.0);
            prop_assert_eq!(tr.at(b).velocity_rad_per_s, 0.0);
        }
    }
}
