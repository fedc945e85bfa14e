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
