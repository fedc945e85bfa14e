//! The trajectory CSV and the velocities it implies.

use hpea_robot::{Robot, Trajectory, Vector3};

const UR5E: &str = include_str!("../../../robots/ur5e.urdf");
const HEADER: &str = "time_s,shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint";

#[test]
fn a_csv_trajectory_is_read_in_the_urdf_order_and_gives_segment_velocities() {
    let r = Robot::from_urdf_str(UR5E, &[]).unwrap();
    // Columns in another order than the URDF: reordered by name.
    let text = "# a comment\ntime_s,elbow_joint,shoulder_pan_joint,shoulder_lift_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint\n\
                0.0, 1.0, 0.0, -1.0, 0, 0, 0\n\
                0.5, 1.0, 0.25, -1.0, 0, 0, 0\n";
    let t = Trajectory::from_csv_str(text, &r, "motion.csv").unwrap();
    assert_eq!(t.segments(), 1);
    assert_eq!(t.q[1], vec![0.25, -1.0, 1.0, 0.0, 0.0, 0.0]);
    let qd = t.segment_velocity(0);
    assert_eq!(qd, vec![0.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // Only the base turns: the flange moves at omega x r, horizontally.
    let v = r
        .point_velocity(&t.q[0], &qd, "tool0", &Vector3::zeros())
        .unwrap();
    let p = r.link_poses(&t.q[0]).unwrap()[r.link_index("tool0").unwrap()]
        .translation
        .vector;
    let expected = Vector3::z().cross(&p) * 0.5;
    assert!((v - expected).norm() < 1e-12, "{v} {expected}");
}

#[test]
fn bad_trajectories_name_the_row_and_column() {
    let r = Robot::from_urdf_str(UR5E, &[]).unwrap();
    let cases = [
        ("t,a\n0,1\n", vec!["header column 1", "time_s"]),
        (
            "time_s,shoulder_pan_joint\n0,1\n1,2\n",
            vec!["no column `shoulder_lift_joint`"],
        ),
        (
            &format!("{HEADER},extra\n0,0,0,0,0,0,0,0\n") as &str,
            vec!["header column 8", "extra"],
        ),
        (
            &format!("{HEADER}\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n"),
            vec!["row 3, time_s", "after the previous"],
        ),
        (
            &format!("{HEADER}\n0,0,0,0,0,0,0\n1,0,0,4,0,0,0\n"),
            vec!["row 3, elbow_joint", "4"],
        ),
        (
            &format!("{HEADER}\n0,0,0,0,0,0,0\n1,0,0,x,0,0,0\n"),
            vec!["row 3, elbow_joint", "finite number"],
        ),
        (
            &format!("{HEADER}\n0,0,0,0,0,0,0\n"),
            vec!["at least two samples"],
        ),
        (
            &format!("{HEADER}\n0,0,0,0,0,0\n"),
            vec!["row 2", "6 columns"],
        ),
    ];
    for (text, needles) in cases {
        let e = Trajectory::from_csv_str(text, &r, "m.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.csv"), "{e}");
        for n in needles {
            assert!(e.contains(n), "`{n}` not in: {e}");
        }
    }
}

/// A motion faster than the URDF's velocity limit (3.14 rad/s for every UR5e joint) is
/// refused, naming the row, the sample and its time, the joint, its speed and the limit
/// (issue 24 item 4: a 3 rad jump in 0.02 s was accepted); at the limit it is accepted.
#[test]
fn joint_speeds_above_the_urdf_velocity_limit_are_refused() {
    let r = Robot::from_urdf_str(UR5E, &[]).unwrap();
    let limit = r.free_joints().nth(3).unwrap().limits.unwrap().velocity;
    assert!((limit - std::f64::consts::PI).abs() < 1e-12);
    let jump = format!("{HEADER}\n0,0,0,0,0,0,0\n0.5,0,0,0,0,0,0\n0.52,0,0,0,-3,0,0\n");
    let e = Trajectory::from_csv_str(&jump, &r, "m.csv")
        .unwrap_err()
        .to_string();
    for n in [
        "m.csv: row 4",
        "sample 2, t = 0.52 s",
        "wrist_1_joint",
        "150",
        "rad/s",
        "3.14159",
    ] {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
    // The same jump over 1 s (3 rad/s) is within the limit; at exactly the limit too.
    let slow = jump.replace("0.52,", "1.5,");
    Trajectory::from_csv_str(&slow, &r, "m.csv").unwrap();
    let waypoints = vec![vec![0.0; 6], vec![0.0, 0.0, 0.0, -3.0, 0.0, 0.0]];
    Trajectory::from_waypoints(&r, &waypoints, limit, 0.01).unwrap();
    let e = Trajectory::from_waypoints(&r, &waypoints, limit * 1.01, 0.01)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("robot.motion") && e.contains("wrist_1_joint"),
        "{e}"
    );
}
