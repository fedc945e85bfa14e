//! `[robot]` cells loaded from scenario files, on inputs that used to break them (issue 24).

use std::sync::mpsc;
use std::time::Duration;

use hpea_iso15066::Outcome;
use hpea_robot::Trajectory;
use hpea_scenario::cell::CellSetup;
use hpea_scenario::Scenario;

fn shipped(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

/// `f` on another thread, or a failure after `limit` (a hang fails the test, not the run).
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("no answer within {limit:?}: the check hangs"))
}

/// Two samples of the shipped UR5e motion retimed 10^5 times faster (samples 13 and 14 of
/// `ur5e-cell-trajectory.csv`, 0.2 us apart: the base turns at 5e4 rad/s). The URDF's
/// velocity limits refuse such a motion when it is read; given as values it used to loop in
/// parry's nonlinear shape cast for minutes. Now its contacts are ERROR rows that say the
/// cast did not converge within its budget, at once.
#[test]
fn a_motion_faster_than_the_cast_can_follow_is_error_rows_not_a_hang() {
    let scenario = Scenario::load(&shipped("ur5e-cell.toml")).unwrap();
    let setup = CellSetup::load(&scenario, None).unwrap();
    let fast = Trajectory {
        time_s: vec![2.6e-6, 2.8e-6],
        q: vec![
            vec![0.047371, -1.556162, 1.571953, -1.586559, -1.570800, 0.0],
            vec![0.057829, -1.552931, 1.572207, -1.590038, -1.570800, 0.0],
        ],
        segment: vec!["approach".into(); 2],
    };
    let limits = fast.check_joint_speeds(&setup.robot, &|k| format!("sample {k}"));
    assert!(
        limits
            .as_ref()
            .is_err_and(|e| e.to_string().contains("velocity limit")),
        "{limits:?}"
    );
    let rows = within(Duration::from_secs(120), move || {
        let check = setup.check(&scenario).unwrap();
        let result = check
            .run(&fast, &hpea_impact::Lumped::default(), &|| {})
            .unwrap();
        result
            .rows
            .iter()
            .map(|r| (r.verdict, r.note.clone()))
            .collect::<Vec<_>>()
    });
    assert!(!rows.is_empty());
    for (verdict, note) in &rows {
        assert_eq!(*verdict, Outcome::Error, "{note}");
        assert!(
            note.contains("shape cast did not converge within 10000 steps"),
            "{note}"
        );
    }
}
