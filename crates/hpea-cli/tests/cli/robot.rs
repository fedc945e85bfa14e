//! `hpea robot info` and `hpea robot reflected-mass` on the shipped robots and on messy URDFs.

use crate::common::*;
use serde_json::Value;

fn robot_file(name: &str) -> String {
    format!("{}/../../robots/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn json(args: &[&str]) -> Value {
    let out = hpea(args);
    assert_success(args, &out);
    serde_json::from_str(&stdout(&out)).expect("JSON on stdout")
}

/// A UR10e-like messy description: a massless fixed frame, a gripper with a mimic joint, a
/// prismatic jaw moving a massless pad, a mesh under package://.
const MESSY: &str = r#"<robot name="messy">
  <link name="base_link"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <collision><geometry><mesh filename="package://messy_description/meshes/arm.stl"/></geometry></collision></link>
  <link name="flange"/>
  <link name="finger_a"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <link name="finger_b"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <link name="pad"/>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="arm_to_flange" type="fixed"><parent link="arm"/><child link="flange"/><origin xyz="0.4 0 0"/></joint>
  <joint name="finger_a_joint" type="prismatic"><parent link="flange"/><child link="finger_a"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.1"/></joint>
  <joint name="finger_b_joint" type="prismatic"><parent link="flange"/><child link="finger_b"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.1"/><mimic joint="finger_a_joint"/></joint>
  <joint name="pad_joint" type="prismatic"><parent link="finger_a"/><child link="pad"/><axis xyz="1 0 0"/><limit lower="0" upper="0.01" effort="1" velocity="0.1"/><mimic joint="finger_a_joint" multiplier="0.25"/></joint>
</robot>"#;

#[test]
fn info_lists_free_locked_and_mimic_joints() {
    let v = json(&[
        "robot",
        "info",
        &robot_file("ur5e.urdf"),
        "--format",
        "json",
    ]);
    assert_eq!(v["dof"], 6);
    let masses: f64 = [3.761, 8.058, 2.846, 1.37, 1.3, 0.365].iter().sum();
    assert!((num(&v, "total_mass_kg") - masses).abs() < 1e-12);
    let joints = field(&v, "joints").as_array().unwrap();
    assert_eq!(joints[0]["name"], "shoulder_pan_joint");
    assert_eq!(joints[0]["role"], "free");
    assert_eq!(joints[6]["role"], "fixed");
    assert_eq!(field(&v, "links").as_array().unwrap().len(), 8);

    let sb = Sandbox::new("messy");
    sb.write("messy.urdf", MESSY);
    let args = [
        "robot",
        "info",
        "messy.urdf",
        "--lock",
        "finger_a_joint=0.02",
        "--format",
        "json",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let v: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["dof"], 1);
    assert_eq!(v["free_joints"], serde_json::json!(["shoulder"]));
    let role = |name: &str| {
        v["joints"]
            .as_array()
            .unwrap()
            .iter()
            .find(|j| j["name"] == name)
            .unwrap()["role"]
            .clone()
    };
    assert_eq!(role("finger_a_joint"), "locked");
    assert_eq!(role("finger_b_joint"), "mimic");
    // The moving massless pad is named in a warning; the massless fixed flange is not.
    let err = stderr(&out);
    assert!(err.contains("warning: link `pad`"), "{err}");
    assert!(!err.contains("`flange`"), "{err}");
    // The mesh is not found, and info still works (mass properties do not need it).
    assert_eq!(v["meshes"][0]["resolved"], Value::Null);
    std::fs::create_dir_all(sb.path("ws/messy_description/meshes")).unwrap();
    sb.write(
        "ws/messy_description/meshes/arm.stl",
        "solid a\nendsolid a\n",
    );
    let args = [
        "robot",
        "info",
        "messy.urdf",
        "--package-path",
        "ws",
        "--format",
        "json",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let v: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert!(
        v["meshes"][0]["resolved"]
            .as_str()
            .unwrap()
            .ends_with("arm.stl"),
        "{v:#}"
    );
    assert_eq!(v["dof"], 2, "without --lock the finger is free");
}

#[test]
fn reflected_mass_of_the_paper_arm_is_eq_30() {
    let v = json(&[
        "robot",
        "reflected-mass",
        &robot_file("hpea-paper-arm.urdf"),
        "--q",
        "1.5707963267948966",
        "--link",
        "arm",
        "--point",
        "0,0,-0.7",
        "--direction",
        "0,0,-1",
        "--format",
        "json",
    ]);
    // eq. 30 with Table 1-2 values: (I_actuator + I_link) / d_i^2.
    let eq30 = (0.018 + 0.068) / (0.7 * 0.7);
    assert!((num(&v, "reflected_mass_kg") - eq30).abs() < 1e-12, "{v:#}");
    let p: Vec<f64> = v["point_base_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (p[0] + 0.7).abs() < 1e-12 && p[1].abs() < 1e-12 && p[2].abs() < 1e-12,
        "{p:?}"
    );
    assert!((v["mass_matrix"][0][0].as_f64().unwrap() - 0.086).abs() < 1e-12);
    // With a point payload of 1.4 kg at the tip (the paper's nominal payload, section VIII).
    let v = json(&[
        "robot",
        "reflected-mass",
        &robot_file("hpea-paper-arm.urdf"),
        "--q",
        "1.5707963267948966",
        "--link",
        "arm",
        "--point",
        "0,0,-0.7",
        "--direction",
        "0,0,1",
        "--payload-kg",
        "1.4",
        "--payload-link",
        "arm",
        "--payload-com",
        "0,0,-0.7",
        "--format",
        "json",
    ]);
    assert!(
        (num(&v, "reflected_mass_kg") - (eq30 + 1.4)).abs() < 1e-12,
        "{v:#}"
    );
}

#[test]
fn reflected_mass_table_and_a_7_joint_arm() {
    let args = [
        "robot",
        "reflected-mass",
        &robot_file("panda.urdf"),
        "--q",
        "0,-0.785,0,-2.356,0,1.571,0.785",
        "--link",
        "panda_link8",
        "--point",
        "0,0,0",
        "--direction",
        "1,0,0",
    ];
    let out = hpea(&args);
    assert_success(&args, &out);
    let s = stdout(&out);
    assert!(s.starts_with("reflected mass "), "{s}");
    assert_eq!(s.lines().count(), 2 + 7, "{s}");
}

#[test]
fn bad_robot_input_is_exit_2_naming_the_joint_or_link() {
    let ur = robot_file("ur5e.urdf");
    let base = |q: &'static str| {
        vec![
            "robot",
            "reflected-mass",
            ur.as_str(),
            "--q",
            q,
            "--link",
            "tool0",
            "--point",
            "0,0,0",
            "--direction",
            "1,0,0",
        ]
    };
    assert_one_line_bad_input_in(
        &Sandbox::new("q"),
        &base("0,0,4,0,0,0"),
        &["--q[elbow_joint]", "4"],
    );
    assert_one_line_bad_input_in(&Sandbox::new("n"), &base("0,0,0"), &["--q", "6 values"]);
    let mut a = base("0,0,0,0,0,0");
    a[6] = "wrist_9";
    assert_one_line_bad_input_in(&Sandbox::new("l"), &a, &["`wrist_9`"]);
    let mut a = base("0,0,0,0,0,0");
    a[10] = "0,0,0";
    assert_one_line_bad_input_in(&Sandbox::new("u"), &a, &["direction"]);
    let mut a = base("0,0,0,0,0,0");
    a[8] = "0,0";
    assert_one_line_bad_input_in(&Sandbox::new("p"), &a, &["--point"]);
    assert_one_line_bad_input_in(
        &Sandbox::new("lock"),
        &["robot", "info", &ur, "--lock", "elbow_joint"],
        &["--lock", "NAME=VALUE"],
    );
    assert_one_line_bad_input_in(
        &Sandbox::new("lock2"),
        &["robot", "info", &ur, "--lock", "elbow_joint=9"],
        &["elbow_joint", "9"],
    );
    assert_one_line_bad_input_in(
        &Sandbox::new("missing"),
        &["robot", "info", "nope.urdf"],
        &["nope.urdf"],
    );

    let sb = Sandbox::new("bad-urdf");
    for (name, text, needles) in [
        ("axis.urdf", MESSY.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#), vec!["`shoulder`", "zero length"]),
        ("type.urdf", MESSY.replace(r#"type="revolute""#, r#"type="screw""#), vec!["`shoulder`", "`screw`"]),
        ("inertia.urdf", MESSY.replace(r#"iyy="0.05""#, r#"iyy="-0.05""#), vec!["`arm`", "positive definite"]),
        ("nomass.urdf", MESSY.replace(r#"<mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>"#, r#"<mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>"#), vec!["`finger_a_joint`", "moves no mass", "--lock"]),
        ("loop.urdf", MESSY.replace(r#"<parent link="flange"/><child link="finger_b"/>"#, r#"<parent link="flange"/><child link="finger_a"/>"#), vec!["`finger_a`", "`finger_a_joint`", "`finger_b_joint`"]),
    ] {
        sb.write(name, &text);
        assert_one_line_bad_input_in(&sb, &["robot", "info", name], &needles);
    }
}

/// `hpea robot info` on URDFs that used to be misreported (issue 24 items 3 and 12): a
/// negative collision size names the link and field, no links says so, a NaN axis is "not
/// finite", a non-finite limit names the field; all exit 2.
#[test]
fn bad_sizes_empty_robots_and_non_finite_joints_are_exit_2() {
    let sb = Sandbox::new("issue24");
    let ur = std::fs::read_to_string(robot_file("ur5e.urdf")).unwrap();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "empty.urdf",
            r#"<robot name="nothing"></robot>"#.to_string(),
            vec!["robot `nothing` has no links"],
        ),
        (
            "axis.urdf",
            MESSY.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="NaN 0 1"/>"#),
            vec!["`shoulder`", "axis xyz = NaN 0 1: not finite"],
        ),
        (
            "limit.urdf",
            MESSY.replacen(r#"lower="-3""#, r#"lower="NaN""#, 1),
            vec!["limit lower = NaN: must be a finite number"],
        ),
    ];
    let mut cases = cases;
    // The UR5e's forearm is a cylinder: its radius made negative.
    let forearm = ur.find("<link name=\"forearm_link\">").unwrap();
    let at =
        forearm + ur[forearm..].find("<cylinder radius=\"").unwrap() + "<cylinder radius=\"".len();
    let mut negative = ur.clone();
    negative.insert(at, '-');
    cases.push((
        "negative.urdf",
        negative,
        vec![
            "link `forearm_link`: collision cylinder radius = -",
            "must be a finite number > 0 m",
        ],
    ));
    for (name, text, needles) in cases {
        sb.write(name, &text);
        assert_one_line_bad_input_in(&sb, &["robot", "info", name], &needles);
    }
}
