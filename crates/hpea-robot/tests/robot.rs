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
