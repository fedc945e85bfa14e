//! Loading, the mass matrix, the Jacobian and the reflected mass of hpea-robot.

use hpea_robot::{DMatrix, MassProperties, Matrix3, Payload, Robot, RobotError, Vector3};
use proptest::prelude::*;

const UR5E: &str = include_str!("../../../robots/ur5e.urdf");
const PANDA: &str = include_str!("../../../robots/panda.urdf");
const PAPER_ARM: &str = include_str!("../../../robots/hpea-paper-arm.urdf");

fn link(name: &str, inertial: &str) -> String {
    format!("<link name=\"{name}\">{inertial}</link>")
}

fn inertial(mass: f64, xyz: &str, rpy: &str, diag: [f64; 3]) -> String {
    format!(
        "<inertial><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><mass value=\"{mass}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>",
        diag[0], diag[1], diag[2]
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, xyz: &str, axis: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"{xyz}\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>"
    )
}

fn robot(body: &str) -> String {
    format!("<robot name=\"t\">{body}</robot>")
}

/// `M = sum_l m_l J_c,l^T J_c,l + J_w,l^T I_l J_w,l` from the point Jacobians of each centre
/// of mass and finite-difference angular Jacobians: an assembly independent of the CRBA.
fn mass_matrix_by_bodies(r: &Robot, q: &[f64]) -> DMatrix<f64> {
    let n = r.dof();
    let mut m = DMatrix::zeros(n, n);
    let poses = r.link_poses(q).unwrap();
    for (l, lk) in r.links.iter().enumerate() {
        if lk.mass.is_zero() {
            continue;
        }
        let jc = r.point_jacobian(q, &lk.name, &lk.mass.com_m).unwrap();
        // Angular Jacobian by central differences of the link orientation.
        let mut jw = DMatrix::zeros(3, n);
        let h = 1e-6;
        for i in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[i] += h;
            qm[i] -= h;
            let rp = r.link_poses(&qp).unwrap()[l].rotation;
            let rm = r.link_poses(&qm).unwrap()[l].rotation;
            let w = (rp * rm.inverse()).scaled_axis() / (2.0 * h);
            jw.set_column(i, &w);
        }
        let rot = poses[l].rotation.to_rotation_matrix().into_inner();
        let iw = rot * lk.mass.inertia_kg_m2 * rot.transpose();
        let jc = DMatrix::from_iterator(3, n, jc.iter().copied());
        let iw = DMatrix::from_iterator(3, 3, iw.iter().copied());
        m += jc.transpose() * &jc * lk.mass.mass_kg + jw.transpose() * iw * &jw;
    }
    m
}

fn assert_close(a: &DMatrix<f64>, b: &DMatrix<f64>, rel: f64) {
    let scale = a.norm().max(b.norm());
    assert!(
        (a - b).norm() <= rel * scale,
        "matrices differ by {} (scale {scale}):\n{a}\n{b}",
        (a - b).norm()
    );
}

#[test]
fn single_link_reflected_mass_is_i_over_d_squared() {
    let text = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link(
            "arm",
            &inertial(2.0, "0.3 0 0", "0 0 0", [0.001, 0.02, 0.02])
        ),
        joint("j", "revolute", "base", "arm", "0 0 0", "0 0 1")
    ));
    let r = Robot::from_urdf_str(&text, &[]).unwrap();
    // I about the axis = 0.02 + 2 * 0.3^2 = 0.2 kg m^2; d = 0.8 m.
    let m = r
        .reflected_mass(
            &[0.4],
            "arm",
            &Vector3::new(0.8, 0.0, 0.0),
            &Vector3::new(-0.4f64.sin(), 0.4f64.cos(), 0.0),
        )
        .unwrap();
    assert!(
        (m.reflected_mass_kg - 0.2 / 0.64).abs() < 1e-12,
        "{}",
        m.reflected_mass_kg
    );
    // Along the arm the point cannot move: no finite reflected mass.
    let along = r.reflected_mass(&[0.0], "arm", &Vector3::new(0.8, 0.0, 0.0), &Vector3::x());
    assert!(
        matches!(along, Err(RobotError::CannotMoveAlong { .. })),
        "{along:?}"
    );
}

#[test]
fn paper_arm_urdf_equals_eq_30() {
    let r = Robot::from_urdf_str(PAPER_ARM, &[]).unwrap();
    let params = hpea_impact::ImpactParams::paper();
    let model =
        hpea_impact::ContactPointModel::new(&params, hpea_impact::Actuator::Hybrid).unwrap();
    let m = r
        .reflected_mass(
            &[std::f64::consts::FRAC_PI_2],
            "arm",
            &Vector3::new(0.0, 0.0, -params.simulation.contact_distance_m),
            &Vector3::z(),
        )
        .unwrap();
    assert!(
        (m.reflected_mass_kg - model.equivalent_mass_kg).abs() < 1e-12,
        "URDF {} kg, eq. 30 {} kg",
        m.reflected_mass_kg,
        model.equivalent_mass_kg
    );
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn the_paper_arm_with_the_motor_armature_equals_eq_30_for_the_electric_actuator() {
    // The electric actuator's inertia at the output is 0.90 kg m^2 (Table 1); the URDF
    // carries the pneumatic actuator's 0.018, so the armature adds the difference.
    let params = hpea_impact::ImpactParams::paper();
    let electric =
        hpea_impact::ContactPointModel::new(&params, hpea_impact::Actuator::Electric).unwrap();
    let extra = params.electric.actuator_inertia_kg_m2 - params.pneumatic.actuator_inertia_kg_m2;
    let r = Robot::from_urdf_str(PAPER_ARM, &[])
        .unwrap()
        .with_armature("hpea_joint", extra)
        .unwrap();
    let d = params.simulation.contact_distance_m;
    let m = r
        .reflected_mass(
            &[1.0],
            "arm",
            &Vector3::new(0.0, 0.0, -d),
            &Vector3::new(1.0f64.cos(), 0.0, -1.0f64.sin()),
        )
        .unwrap();
    assert!(
        (m.reflected_mass_kg - electric.equivalent_mass_kg).abs() < 1e-12,
        "{} {}",
        m.reflected_mass_kg,
        electric.equivalent_mass_kg
    );
    // Not on a fixed joint, not negative.
    assert!(r.with_armature("output_to_arm", 0.1).is_err());
    assert!(r
        .with_armature("hpea_joint", -0.1)
        .unwrap_err()
        .to_string()
        .contains("armature of hpea_joint"));
}

#[test]
fn crba_equals_the_sum_over_bodies_for_the_shipped_arms() {
    let ur = Robot::from_urdf_str(UR5E, &[]).unwrap();
    let panda = Robot::from_urdf_str(PANDA, &[]).unwrap();
    assert_eq!(ur.dof(), 6);
    assert_eq!(panda.dof(), 7);
    for q in [
        vec![0.0, -1.2, 1.1, -0.5, 1.3, 0.2],
        vec![0.7, -0.3, -2.0, 1.0, -0.4, 2.9],
    ] {
        assert_close(
            &ur.mass_matrix(&q).unwrap(),
            &mass_matrix_by_bodies(&ur, &q),
            1e-8,
        );
    }
    let q = [0.1, -0.5, 0.3, -2.0, 0.4, 1.8, -0.7];
    assert_close(
        &panda.mass_matrix(&q).unwrap(),
        &mass_matrix_by_bodies(&panda, &q),
        1e-8,
    );
    assert!(ur.warnings.is_empty() && panda.warnings.is_empty());
}

const GRIPPER: &str = r#"<robot name="g">
  <link name="base"/>
  <link name="palm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="left"><inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="right"><inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="jaw_pad"/>
  <link name="tool0"/>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="palm"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="finger_right" type="prismatic"><parent link="palm"/><child link="right"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="finger_left" multiplier="1" offset="0"/></joint>
  <joint name="finger_left" type="prismatic"><parent link="palm"/><child link="left"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="pad" type="prismatic"><parent link="left"/><child link="jaw_pad"/><axis xyz="1 0 0"/><limit lower="0" upper="0.01" effort="1" velocity="1"/><mimic joint="finger_left" multiplier="0.5"/></joint>
  <joint name="flange" type="fixed"><parent link="palm"/><child link="tool0"/></joint>
</robot>"#;

#[test]
fn mimic_joints_follow_their_leader_and_locks_hold() {
    let r = Robot::from_urdf_str(GRIPPER, &[]).unwrap();
    // Free joints in file order: lift, then finger_left (finger_right and pad are mimics).
    let names: Vec<&str> = r.free_joints().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["lift", "finger_left"]);
    // The massless pad moves with the left finger: a warning names it.
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(r.warnings[0].contains("jaw_pad"), "{:?}", r.warnings);
    let m = r.mass_matrix(&[0.2, 0.01]).unwrap();
    // Lift moves everything (1.2 kg); the fingers both move with finger_left (0.2 kg); the
    // directions are orthogonal, so no coupling.
    assert!((m[(0, 0)] - 1.2).abs() < 1e-12, "{m}");
    assert!((m[(1, 1)] - 0.2).abs() < 1e-12, "{m}");
    assert!(m[(0, 1)].abs() < 1e-12, "{m}");
    // Mimic positions: the right finger at the leader's value.
    let poses = r.link_poses(&[0.2, 0.01]).unwrap();
    let right = r.link_index("right").unwrap();
    assert!((poses[right].translation.vector - Vector3::new(0.0, -0.01, 0.2)).norm() < 1e-12);
    // Locking the fingers leaves the lift, with the same inertia.
    let locked = Robot::from_urdf_str(GRIPPER, &[("finger_left".into(), 0.02)]).unwrap();
    assert_eq!(locked.dof(), 1);
    assert!((locked.mass_matrix(&[0.2]).unwrap()[(0, 0)] - 1.2).abs() < 1e-12);
    // A lock outside the limits, of a mimic, of an unknown joint: rejected by name.
    for (name, v) in [
        ("finger_left", 0.5),
        ("finger_right", 0.0),
        ("nope", 0.0),
        ("flange", 0.0),
    ] {
        let e = Robot::from_urdf_str(GRIPPER, &[(name.into(), v)]).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn locking_a_joint_keeps_the_rest_of_the_mass_matrix() {
    let full = Robot::from_urdf_str(UR5E, &[]).unwrap();
    let locked = Robot::from_urdf_str(UR5E, &[("wrist_2_joint".into(), 0.7)]).unwrap();
    let q = [0.3, -1.0, 1.2, -0.4, 0.7, 0.5];
    let m = full.mass_matrix(&q).unwrap();
    let ml = locked.mass_matrix(&[0.3, -1.0, 1.2, -0.4, 0.5]).unwrap();
    let keep = [0, 1, 2, 3, 5];
    let sub = DMatrix::from_fn(5, 5, |i, j| m[(keep[i], keep[j])]);
    assert_close(&ml, &sub, 1e-14);
}

#[test]
fn inertial_rpy_rotates_the_tensor() {
    // diag(0.01, 0.02, 0.03) rotated by yaw = pi/2 is diag(0.02, 0.01, 0.03).
    let a = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link(
            "arm",
            &inertial(
                1.0,
                "0.1 0.2 0",
                "0 0 1.5707963267948966",
                [0.01, 0.02, 0.03]
            )
        ),
        joint("j", "revolute", "base", "arm", "0 0 0", "1 0 0")
    ));
    let b = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link(
            "arm",
            &inertial(1.0, "0.1 0.2 0", "0 0 0", [0.02, 0.01, 0.03])
        ),
        joint("j", "revolute", "base", "arm", "0 0 0", "1 0 0")
    ));
    let ra = Robot::from_urdf_str(&a, &[]).unwrap();
    let rb = Robot::from_urdf_str(&b, &[]).unwrap();
    let (ia, ib) = (
        &ra.links[1].mass.inertia_kg_m2,
        &rb.links[1].mass.inertia_kg_m2,
    );
    assert!((ia - ib).norm() < 1e-15, "{ia} {ib}");
    // About the x axis: 0.02 + 1 kg * 0.2^2.
    assert!((ra.mass_matrix(&[0.0]).unwrap()[(0, 0)] - 0.06).abs() < 1e-12);
}

#[test]
fn a_payload_adds_its_inertia() {
    let r = Robot::from_urdf_str(PAPER_ARM, &[]).unwrap();
    let with = r
        .with_payload(&Payload {
            link: "arm".into(),
            mass: MassProperties {
                mass_kg: 1.4,
                com_m: Vector3::new(0.0, 0.0, -0.7),
                inertia_kg_m2: Matrix3::zeros(),
            },
        })
        .unwrap();
    let q = [1.0];
    let p = Vector3::new(0.0, 0.0, -0.7);
    let u = Vector3::new(1.0f64.cos(), 0.0, -1.0f64.sin());
    let m = with
        .reflected_mass(&q, "arm", &p, &u)
        .unwrap()
        .reflected_mass_kg;
    // eq. 30 with the payload term: (0.018 + 0.068 + 1.4 * 0.7^2) / 0.7^2.
    assert!((m - (0.086 + 1.4 * 0.49) / 0.49).abs() < 1e-12, "{m}");
    assert!(r
        .with_payload(&Payload {
            link: "nope".into(),
            mass: MassProperties::zero()
        })
        .is_err());
}

fn err_of(text: &str) -> String {
    Robot::from_urdf_str(text, &[]).unwrap_err().to_string()
}

#[test]
fn bad_urdfs_name_the_link_or_joint() {
    let arm = link(
        "arm",
        &inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
    );
    let zero_axis = robot(&format!(
        "<link name=\"base\"/>{arm}{}",
        joint("j0", "revolute", "base", "arm", "0 0 0", "0 0 0")
    ));
    assert!(
        err_of(&zero_axis).contains("`j0` has an axis of zero length"),
        "{}",
        err_of(&zero_axis)
    );
    let bad_inertia = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link("arm", &inertial(1.0, "0 0 0", "0 0 0", [0.01, -0.01, 0.01])),
        joint("j", "revolute", "base", "arm", "0 0 0", "0 0 1")
    ));
    assert!(
        err_of(&bad_inertia).contains("`arm`")
            && err_of(&bad_inertia).contains("positive definite"),
        "{}",
        err_of(&bad_inertia)
    );
    let triangle = robot(&format!(
        "<link name=\"base\"/>{}{}",
        link("arm", &inertial(1.0, "0 0 0", "0 0 0", [0.01, 0.01, 0.05])),
        joint("j", "revolute", "base", "arm", "0 0 0", "0 0 1")
    ));
    assert!(
        err_of(&triangle).contains("triangle"),
        "{}",
        err_of(&triangle)
    );
    let two_parents = robot(&format!(
        "<link name=\"base\"/>{arm}{}{}",
        joint("j1", "revolute", "base", "arm", "0 0 0", "0 0 1"),
        joint("j2", "revolute", "base", "arm", "0 0 0", "0 0 1")
    ));
    let e = err_of(&two_parents);
    assert!(
        e.contains("`arm`") && e.contains("`j1`") && e.contains("`j2`"),
        "{e}"
    );
    let cycle = robot(&format!(
        "{}{}{}{}",
        link("a", &inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01])),
        link("b", &inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01])),
        joint("ab", "revolute", "a", "b", "0 0 0", "0 0 1"),
        joint("ba", "revolute", "b", "a", "0 0 0", "0 0 1")
    ));
    assert!(err_of(&cycle).contains("loop"), "{}", err_of(&cycle));
    let unknown = robot(&format!(
        "<link name=\"base\"/>{arm}{}",
        joint("wobbly", "bendy", "base", "arm", "0 0 0", "0 0 1")
    ));
    let e = err_of(&unknown);
    assert!(e.contains("`wobbly`") && e.contains("`bendy`"), "{e}");
    let floating = robot(&format!(
        "<link name=\"base\"/>{arm}{}",
        joint("float", "floating", "base", "arm", "0 0 0", "0 0 1")
    ));
    assert!(
        err_of(&floating).contains("`float`"),
        "{}",
        err_of(&floating)
    );
    let massless = robot(&format!(
        "<link name=\"base\"/><link name=\"ghost\"/>{}",
        joint("jg", "revolute", "base", "ghost", "0 0 0", "0 0 1")
    ));
    let e = err_of(&massless);
    assert!(e.contains("`jg` moves no mass"), "{e}");
    let unknown_link = robot(&format!(
        "<link name=\"base\"/>{}",
        joint("jx", "revolute", "base", "nowhere", "0 0 0", "0 0 1")
    ));
    let e = err_of(&unknown_link);
    assert!(e.contains("`jx`") && e.contains("`nowhere`"), "{e}");
    let missing = Robot::load(std::path::Path::new("/nonexistent/robot.urdf"), &[]).unwrap_err();
    assert!(
        missing.to_string().contains("/nonexistent/robot.urdf"),
        "{missing}"
    );
}

#[test]
fn a_fixed_frame_without_inertial_is_silent_and_q_is_checked() {
    let r = Robot::from_urdf_str(UR5E, &[]).unwrap();
    assert!(r.warnings.is_empty());
    assert_eq!(r.links[r.link_index("tool0").unwrap()].mass.mass_kg, 0.0);
    let e = r
        .mass_matrix(&[0.0, 0.0, 4.0, 0.0, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("q[elbow_joint]") && e.contains("[-3.141592653589793, 3.141592653589793]"),
        "{e}"
    );
    let e = r.mass_matrix(&[0.0; 5]).unwrap_err().to_string();
    assert!(e.contains("6 values"), "{e}");
    let e = r
        .reflected_mass(&[0.0; 6], "wrist_9", &Vector3::zeros(), &Vector3::x())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`wrist_9`"), "{e}");
}

#[test]
fn meshes_resolve_against_package_paths_only_where_geometry_is_needed() {
    let dir = tempfile::tempdir().unwrap();
    let pkg = dir.path().join("my_robot_description");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(pkg.join("meshes/arm.stl"), "solid arm\nendsolid arm\n").unwrap();
    let text = |file: &str| {
        robot(&format!(
            "<link name=\"base\"/><link name=\"arm\">{}<collision><geometry><mesh filename=\"{file}\"/></geometry></collision></link>{}",
            inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
            joint("j", "revolute", "base", "arm", "0 0 0", "0 0 1")
        ))
    };
    let found =
        Robot::from_urdf_str(&text("package://my_robot_description/meshes/arm.stl"), &[]).unwrap();
    let locator =
        hpea_robot::MeshLocator::new(dir.path().join("urdf"), vec![dir.path().to_path_buf()]);
    let c = found.resolved_collision(&locator).unwrap();
    assert_eq!(
        c[0].2.as_deref(),
        Some(pkg.join("meshes/arm.stl").as_path())
    );
    // A relative mesh is relative to the URDF's directory.
    let rel = Robot::from_urdf_str(&text("meshes/arm.stl"), &[]).unwrap();
    let c = rel
        .resolved_collision(&hpea_robot::MeshLocator::new(&pkg, vec![]))
        .unwrap();
    assert!(c[0].2.is_some());
    // Missing: mass properties work, geometry is an error naming link and file.
    let missing = Robot::from_urdf_str(&text("package://other_pkg/meshes/arm.stl"), &[]).unwrap();
    assert!(missing.mass_matrix(&[0.0]).is_ok());
    let e = missing
        .resolved_collision(&locator)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`arm`") && e.contains("package://other_pkg/meshes/arm.stl"),
        "{e}"
    );
}

fn ur_q() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-3.0..3.0f64, 6)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q in ur_q()) {
        let r = Robot::from_urdf_str(UR5E, &[]).unwrap();
        let m = r.mass_matrix(&q).unwrap();
        prop_assert!((&m - m.transpose()).norm() <= 1e-12 * m.norm());
        let eig = m.clone().symmetric_eigen().eigenvalues;
        prop_assert!(eig.iter().all(|&e| e > 0.0), "{}", eig);
    }

    #[test]
    fn reflected_mass_ignores_the_sign_and_length_of_u_and_grows_with_payload(
        q in ur_q(),
        u in prop::collection::vec(-1.0..1.0f64, 3),
        scale in 0.1..10.0f64,
        payload in 0.0..5.0f64,
    ) {
        let r = Robot::from_urdf_str(UR5E, &[]).unwrap();
        let u = Vector3::new(u[0], u[1], u[2]);
        prop_assume!(u.norm() > 0.1);
        let p = Vector3::new(0.0, 0.0, 0.05);
        let a = r.reflected_mass(&q, "wrist_3_link", &p, &u);
        prop_assume!(a.is_ok());
        let a = a.unwrap().reflected_mass_kg;
        let b = r.reflected_mass(&q, "wrist_3_link", &p, &(-u * scale)).unwrap().reflected_mass_kg;
        prop_assert!((a - b).abs() <= 1e-9 * a, "{} {}", a, b);
        prop_assert!(a > 0.0 && a.is_finite());
        let heavier = r.with_payload(&Payload {
            link: "wrist_3_link".into(),
            mass: MassProperties { mass_kg: payload, com_m: Vector3::new(0.0, 0.0, 0.1), inertia_kg_m2: Matrix3::zeros() },
        }).unwrap();
        let c = heavier.reflected_mass(&q, "wrist_3_link", &p, &u).unwrap().reflected_mass_kg;
        prop_assert!(c >= a * (1.0 - 1e-12), "{} < {}", c, a);
    }
}

/// A one-link robot whose link carries `geometry` as its collision element.
fn with_collision(geometry: &str) -> String {
    robot(&format!(
        "<link name=\"base\"/><link name=\"forearm_link\">{}<collision><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><geometry>{geometry}</geometry></collision></link>{}",
        inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        joint("j", "revolute", "base", "forearm_link", "0 0 0", "0 0 1")
    ))
}

/// Every collision dimension is a finite number above 0, checked when the URDF is loaded:
/// the error names the link, the shape's field and its value (issue 24 item 3: a negative
/// cylinder radius panicked in parry3d, a negative box side below the cover was accepted).
#[test]
fn collision_sizes_must_be_finite_and_positive() {
    let cases = [
        (
            r#"<cylinder radius="-0.045" length="0.12"/>"#,
            "collision cylinder radius = -0.045: must be a finite number > 0 m",
        ),
        (
            r#"<cylinder radius="0.045" length="-0.12"/>"#,
            "collision cylinder length = -0.12",
        ),
        (
            r#"<box size="-0.005 0.1 0.1"/>"#,
            "collision box size x = -0.005",
        ),
        (r#"<box size="0.1 0 0.1"/>"#, "collision box size y = 0"),
        (
            r#"<sphere radius="-0.005"/>"#,
            "collision sphere radius = -0.005",
        ),
        (r#"<sphere radius="NaN"/>"#, "collision sphere radius = NaN"),
        (
            r#"<capsule radius="0.02" length="inf"/>"#,
            "collision capsule length = inf",
        ),
        (
            r#"<mesh filename="m.stl" scale="1 -1 1"/>"#,
            "collision mesh `m.stl` scale y = -1",
        ),
    ];
    for (geometry, needle) in cases {
        let text = with_collision(geometry);
        assert!(text.contains(geometry));
        let e = err_of(&text);
        assert!(
            e.contains("link `forearm_link`") && e.contains(needle),
            "{geometry}: `{needle}` not in: {e}"
        );
    }
    let bad_origin = with_collision(r#"<sphere radius="0.1"/>"#).replace(
        r#"<origin xyz="0 0 0" rpy="0 0 0"/><geometry>"#,
        r#"<origin xyz="0 NaN 0" rpy="0 0 0"/><geometry>"#,
    );
    let e = err_of(&bad_origin);
    assert!(
        e.contains("`forearm_link`") && e.contains("collision origin xyz = 0 NaN 0"),
        "{e}"
    );
    // The same shapes with positive sizes load.
    for geometry in [
        r#"<cylinder radius="0.045" length="0.12"/>"#,
        r#"<box size="0.005 0.1 0.1"/>"#,
        r#"<sphere radius="0.005"/>"#,
    ] {
        Robot::from_urdf_str(&with_collision(geometry), &[]).unwrap();
    }
}

/// A URDF without links says so (not "a loop"); a non-finite joint axis is "not finite"
/// (not "zero length"); non-finite origins and limits name the field (issue 24 item 12).
#[test]
fn empty_robots_and_non_finite_joints_say_what_is_wrong() {
    let e = err_of(r#"<robot name="nothing"></robot>"#);
    assert!(e.contains("no links"), "{e}");
    assert!(!e.contains("loop"), "{e}");
    let arm = link(
        "arm",
        &inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
    );
    let with_joint = |j: String| robot(&format!("<link name=\"base\"/>{arm}{j}"));
    let nan_axis = with_joint(joint("j0", "revolute", "base", "arm", "0 0 0", "NaN 0 1"));
    let e = err_of(&nan_axis);
    assert!(
        e.contains("`j0`") && e.contains("axis xyz = NaN 0 1") && e.contains("not finite"),
        "{e}"
    );
    assert!(!e.contains("zero length"), "{e}");
    let nan_origin = with_joint(joint("j0", "revolute", "base", "arm", "0 inf 0", "0 0 1"));
    let e = err_of(&nan_origin);
    assert!(
        e.contains("`j0`") && e.contains("origin xyz = 0 inf 0"),
        "{e}"
    );
    let base = joint("j0", "revolute", "base", "arm", "0 0 0", "0 0 1");
    for (from, to, needle) in [
        (r#"rpy="0 0 0""#, r#"rpy="0 NaN 0""#, "origin rpy = 0 NaN 0"),
        (r#"lower="-3""#, r#"lower="NaN""#, "limit lower = NaN"),
        (r#"upper="3""#, r#"upper="inf""#, "limit upper = inf"),
        (
            r#"velocity="1""#,
            r#"velocity="NaN""#,
            "limit velocity = NaN",
        ),
        (r#"velocity="1""#, r#"velocity="-1""#, "limit velocity = -1"),
        (r#"effort="1""#, r#"effort="inf""#, "limit effort = inf"),
    ] {
        let j = base.replace(from, to);
        assert_ne!(j, base, "{from}");
        let e = err_of(&with_joint(j));
        assert!(
            e.contains("`j0`") && e.contains(needle),
            "`{needle}` not in: {e}"
        );
    }
}

/// Visual geometry becomes collision geometry only on request, only where a link has no
/// collision element, and is checked as collision geometry is.
#[test]
fn collision_from_visual_fills_only_links_without_collision() {
    let visual =
        |g: &str| format!("<visual><origin xyz=\"0 0 0.1\"/><geometry>{g}</geometry></visual>");
    let text = robot(&format!(
        "<link name=\"base\">{}</link><link name=\"arm\">{}{}<collision><geometry><sphere radius=\"0.05\"/></geometry></collision></link><link name=\"hand\">{}{}</link>{}{}",
        visual(r#"<box size="0.2 0.2 0.1"/>"#),
        inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        visual(r#"<cylinder radius="0.04" length="0.3"/>"#),
        inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01]),
        visual(r#"<mesh filename="hand.stl" scale="0.001 0.001 0.001"/>"#),
        joint("j1", "revolute", "base", "arm", "0 0 0", "0 0 1"),
        joint("j2", "revolute", "arm", "hand", "0 0 0.3", "0 1 0"),
    ));
    let r = Robot::from_urdf_str(&text, &[]).unwrap();
    assert!(r.links[0].collision.is_empty() && r.links[2].collision.is_empty());
    let (v, used) = r.with_collision_from_visual().unwrap();
    assert_eq!(used, vec!["base".to_string(), "hand".to_string()]);
    assert_eq!(v.links[0].collision, r.links[0].visual);
    assert_eq!(
        v.links[1].collision, r.links[1].collision,
        "its own collision kept"
    );
    assert!(matches!(
        v.links[2].collision[0].shape,
        hpea_robot::Shape::Mesh { .. }
    ));
    let bad = text.replace(
        r#"<box size="0.2 0.2 0.1"/>"#,
        r#"<box size="0.2 -0.2 0.1"/>"#,
    );
    let r = Robot::from_urdf_str(&bad, &[]).expect("an unused visual is not checked");
    let e = r.with_collision_from_visual().unwrap_err().to_string();
    assert!(
        e.contains("link `base`") && e.contains("visual box size y = -0.2"),
        "{e}"
    );
}

/// A finite joint origin too large for the arithmetic (1e300 m: its square is infinite) loads,
/// but its mass matrix is NaN: refused, never returned (issue 24's fuzz harness found it in
/// robots/panda.urdf with one origin coordinate set to 1e300).
#[test]
fn a_mass_matrix_that_overflows_is_refused() {
    let urdf = r#"<robot name="far">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.3 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j" type="revolute"><origin xyz="1e300 0 0"/><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="5"/></joint>
</robot>"#;
    let robot = Robot::from_urdf_str(urdf, &[]).expect("finite values load");
    let err = robot.mass_matrix(&[0.0]).unwrap_err().to_string();
    assert!(err.contains("mass matrix") && err.contains("far"), "{err}");
}
