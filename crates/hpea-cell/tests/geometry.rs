//! The cell's shapes and casts on inputs that used to break them (issue 24).

use std::sync::mpsc;
use std::time::Duration;

use hpea_cell::{
    ActuatorInertia, BrakingParams, Cell, Check, CoverParams, RegionParams, RegionShapeKind,
    StopParams,
};
use hpea_contact::{ContactSurface, PressureMeasure};
use hpea_impact::{Actuator, ImpactParams, Lumped};
use hpea_iso15066::{BodyRegion, LimitSet, Outcome};
use hpea_robot::{Robot, Shape, Trajectory};
use hpea_sweep::SpeedSearch;

/// One revolute joint about z, a 0.7 m link along +x (as in `tests/check.rs`).
const ARM: &str = r#"<robot name="one-link">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 0"/><mass value="0.416"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.068" iyz="0" izz="0.068"/></inertial>
    <collision><origin xyz="0.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.7"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="5"/></joint>
</robot>"#;

fn covers() -> Vec<CoverParams> {
    vec![CoverParams {
        link: "*".into(),
        thickness_m: 0.01,
        stiffness_n_per_m: 25_000.0,
        contact_radius_m: None,
    }]
}

/// A hand on a table 0.6 m along +y (a quarter turn ahead of the arm at q = 0).
fn hand() -> RegionParams {
    RegionParams {
        name: "hand".into(),
        region: BodyRegion::HandAndFingers,
        constrained: true,
        shape: RegionShapeKind::Sphere,
        center_m: Some([0.0, 0.6, 0.0]),
        radius_m: Some(0.05),
        a_m: None,
        b_m: None,
        half_extents_m: None,
        yaw_deg: None,
    }
}

/// A shape with a bad size that reaches the cell without the URDF loader (the fields are
/// public) is refused by name before parry builds it: no panic.
#[test]
fn bad_sizes_are_refused_before_any_shape_is_built() {
    let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
    let bad = [
        Shape::Cylinder {
            radius_m: -0.045,
            length_m: 0.12,
        },
        Shape::Cylinder {
            radius_m: 0.045,
            length_m: -0.12,
        },
        Shape::Box {
            size_m: [-0.005, 0.1, 0.1],
        },
        Shape::Sphere { radius_m: -0.005 },
        Shape::Capsule {
            radius_m: f64::NAN,
            length_m: 0.1,
        },
    ];
    for shape in bad {
        let mut r = robot.clone();
        r.links[1].collision[0].shape = shape.clone();
        let e = std::panic::catch_unwind(|| Cell::new(&r, &covers(), &[hand()]).err())
            .unwrap_or_else(|_| panic!("{shape:?}: the cell panicked"))
            .unwrap_or_else(|| panic!("{shape:?}: accepted"))
            .to_string();
        assert!(
            e.contains("link `arm`") && e.contains("must be a finite number > 0"),
            "{shape:?}: {e}"
        );
    }
}

/// `f` on another thread, or a failure after `limit` (a hang fails the test, not the run).
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("no answer within {limit:?}: the cast hangs"))
}

/// A motion far faster than the cast can follow (the arm at 10^5 rad/s, the hand ahead in
/// the reach horizon) is an unresolved touch and an ERROR row naming the cast's budget,
/// quickly: it used to loop in parry's nonlinear cast for minutes (issue 24 item 4).
#[test]
fn a_motion_too_fast_to_cast_is_an_error_row_not_a_hang() {
    let (touches, result) = within(Duration::from_secs(60), || {
        let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
        let cell = Cell::new(&robot, &covers(), &[hand()]).unwrap();
        let omega = 1e5;
        let config = robot.configuration(&[0.0], &[omega]).unwrap();
        let touches = cell.touches(&config, 0.35).unwrap();
        let stop = StopParams {
            category: 1,
            reaction_time_s: 0.1,
            braking: BrakingParams {
                deceleration_rad_per_s2: None,
                stopping_time_s: Some(0.25),
                table: None,
            },
        };
        let traj = Trajectory {
            time_s: vec![0.0, 1e-5],
            q: vec![vec![0.0], vec![omega * 1e-5]],
            segment: vec!["motion".into(); 2],
        };
        let check = Check {
            robot: &robot,
            cell: &cell,
            stop: &stop,
            base: ImpactParams::paper(),
            actuators: vec![Actuator::Electric],
            link_surfaces: vec![ContactSurface::NotGiven; robot.links.len()],
            pressure_measure: PressureMeasure::default(),
            limits: LimitSet::default_shared(),
            search: SpeedSearch {
                start: 0.01,
                stop: 4.0,
                scan_points: 20,
                rel_tol: 0.05,
                unit: "m/s",
            },
            actuator_inertia: ActuatorInertia::Added,
            whole_arm: Default::default(),
        };
        let result = check.run(&traj, &Lumped::default(), &|| {}).unwrap();
        (touches, result)
    });
    assert_eq!(touches.len(), 1, "{touches:?}");
    let reason = touches[0]
        .unresolved
        .as_deref()
        .expect("an unresolved touch");
    assert!(
        reason.contains(&format!(
            "did not converge within {} steps",
            hpea_cell::geometry::MAX_CAST_STEPS
        )),
        "{reason}"
    );
    assert!(touches[0].time_s.is_nan());
    assert_eq!(result.rows.len(), 2, "one contact per sample");
    for row in &result.rows {
        assert_eq!(row.verdict, Outcome::Error, "{}", row.note);
        assert!(
            row.note.contains("shape cast did not converge"),
            "{}",
            row.note
        );
    }
    assert_eq!(result.summary.verdict, Outcome::Error);
}

/// At the URDF's own velocity limit (5 rad/s) the same cell casts as before: a touch with a
/// time, no unresolved reason.
#[test]
fn a_motion_at_the_velocity_limit_is_cast() {
    let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
    let cell = Cell::new(&robot, &covers(), &[hand()]).unwrap();
    let config = robot.configuration(&[0.0], &[5.0]).unwrap();
    let touches = cell.touches(&config, 0.35).unwrap();
    assert_eq!(touches.len(), 1, "{touches:?}");
    assert!(touches[0].unresolved.is_none());
    assert!(
        touches[0].time_s > 0.0 && touches[0].time_s < 0.35,
        "{}",
        touches[0].time_s
    );
}
