//! `hpea check-trajectory`: a URDF robot's motion in a cell with a person (issue 10).

use crate::common::*;
use serde_json::Value;

/// One revolute joint about z, a 0.7 m link along +x, I = 0.068 kg m^2 about the axis.
pub(crate) const ARM: &str = r#"<robot name="one-link">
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

/// A cell: the arm sweeping from 0 to 2.4 rad at 0.8 rad/s, a hand on a table a quarter turn
/// ahead (constrained) and a chest beyond it (free); a coarse speed search keeps it quick.
pub(crate) fn cell(extra_robot: &str, extra: &str) -> String {
    format!(
        r#"[scenario]
name = "one-link-cell"
actuators = ["electric"]

[robot]
urdf = "arm.urdf"
{extra_robot}
[robot.motion]
waypoints = [[0.0], [2.4]]
joint_speed_rad_per_s = 0.8
sample_period_s = 0.1

[[robot.covers]]
link = "*"
thickness_m = 0.01
stiffness_n_per_m = 25000.0

[robot.stop]
category = 1
reaction_time_s = 0.1
braking = {{ stopping_time_s = 0.3 }}

[robot.check]
search_scan_points = 40
search_rel_tol = 0.02

[[person.regions]]
name = "hand"
region = "hand-and-fingers"
constrained = true
shape = "box"
center_m = [0.0, 0.5, 0.0]
half_extents_m = [0.05, 0.05, 0.02]

[[person.regions]]
name = "chest"
region = "chest"
constrained = false
shape = "sphere"
center_m = [-0.45, 0.3, 0.0]
radius_m = 0.1
{extra}"#
    )
}

fn sandbox(name: &str, scenario: &str) -> Sandbox {
    let sb = Sandbox::new(name);
    sb.write("arm.urdf", ARM);
    sb.write("cell.toml", scenario);
    sb
}

fn run(sb: &Sandbox, args: &[&str]) -> Value {
    let out = sb.hpea(args);
    assert!(
        matches!(out.status.code(), Some(0) | Some(3)),
        "hpea {args:?}: {}\n{}",
        stdout(&out),
        stderr(&out)
    );
    let text = std::fs::read_to_string(sb.path(&format!("{}/summary.json", args[3]))).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The results have the columns the issue names, one row per sample x link x region, the
/// configuration in URDF order; the summary has the verdict and the speed scale per segment.
#[test]
fn writes_rows_summary_and_plots() {
    let sb = sandbox("rows", &cell("", ""));
    let v = run(&sb, &["check-trajectory", "cell.toml", "--out", "out"]);
    for f in [
        "results.csv",
        "summary.json",
        "speed_scale.svg",
        "cell.svg",
        "cell_3d.svg",
    ] {
        assert!(sb.path(&format!("out/{f}")).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(sb.path("out/results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in [
        "time_s",
        "link",
        "point_x_m",
        "point_y_m",
        "point_z_m",
        "normal_x",
        "normal_y",
        "normal_z",
        "body_region",
        "constrained",
        "approach_speed_m_per_s",
        "reflected_mass_kg",
        "peak_force_n",
        "limit_n",
        "peak_pressure_pa",
        "verdict",
        "speed_scale",
        "q1",
    ] {
        assert!(header.contains(&c), "column {c} in {header:?}");
    }
    let rows: Vec<&str> = lines.collect();
    assert!(!rows.is_empty(), "the sweep reaches the hand");
    assert!(csv.contains(",hand,hand-and-fingers,true,"), "{csv}");
    assert!(csv.contains(",chest,chest,false,"), "{csv}");
    assert_eq!(v["samples"].as_u64(), Some(31));
    let verdict = v["verdict"].as_str().unwrap();
    assert!(["PASS", "FAIL", "INCONCLUSIVE", "NOT-PERMISSIBLE", "ERROR"].contains(&verdict));
    let seg = &v["segments"][0];
    assert_eq!(seg["segment"], "leg-1");
    assert!(seg["result"]["rows"].as_u64().unwrap() as usize == rows.len());
    // The reflected mass of this one-link arm is I / d^2 at every contact.
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Rows inside the hand with no approach speed (the sweep passes through it) have no
    // driving joint: INCONCLUSIVE, checked in hpea-cell's tests.
    for r in rows.iter().filter(|r| !r.contains(",INCONCLUSIVE,")) {
        let f: Vec<&str> = r.split(',').collect();
        let m: f64 = f[col("reflected_mass_kg")].parse().unwrap();
        let d: f64 = f[col("lever_arm_m")].parse().unwrap();
        assert!((m - 0.068 / (d * d)).abs() < 1e-9 * m, "{m} vs 0.068/{d}^2");
    }
}

/// Byte-identical outputs whatever the thread count.
#[test]
fn outputs_do_not_depend_on_the_thread_count() {
    let sb = sandbox("threads", &cell("", ""));
    run(
        &sb,
        &[
            "check-trajectory",
            "cell.toml",
            "--out",
            "one",
            "--threads",
            "1",
        ],
    );
    run(
        &sb,
        &[
            "check-trajectory",
            "cell.toml",
            "--out",
            "two",
            "--threads",
            "2",
        ],
    );
    for f in [
        "results.csv",
        "summary.json",
        "speed_scale.svg",
        "cell.svg",
        "cell_3d.svg",
    ] {
        let a = std::fs::read(sb.path(&format!("one/{f}"))).unwrap();
        let b = std::fs::read(sb.path(&format!("two/{f}"))).unwrap();
        assert!(a == b, "{f} differs between 1 and 2 threads");
    }
}

/// A CSV trajectory given with --trajectory replaces the scenario's motion, segments and all.
#[test]
fn a_trajectory_file_replaces_the_motion() {
    let sb = sandbox("csv", &cell("", ""));
    sb.write(
        "m.csv",
        "time_s,segment,j\n0,fast,0.0\n0.5,fast,1.0\n1.0,slow,1.3\n2.0,slow,1.6\n",
    );
    let v = run(
        &sb,
        &[
            "check-trajectory",
            "cell.toml",
            "--out",
            "out",
            "--trajectory",
            "m.csv",
        ],
    );
    assert_eq!(v["samples"].as_u64(), Some(4));
    let names: Vec<&str> = v["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["segment"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["fast", "slow"]);
}

/// Bad input: exit status 2, one message naming the field, nothing written.
#[test]
fn bad_cells_are_refused_and_nothing_is_written() {
    let cases: [(&str, String, &[&str]); 9] = [
        ("unknown", cell("colour = \"red\"\n", ""), &["colour"]),
        ("region", cell("", "[[person.regions]]\nname = \"knee\"\nregion = \"knee\"\nconstrained = false\nshape = \"sphere\"\ncenter_m = [1, 0, 0]\nradius_m = 0.1\n"), &["knee"]),
        ("radius", cell("", "[[person.regions]]\nname = \"x\"\nregion = \"neck\"\nconstrained = false\nshape = \"sphere\"\ncenter_m = [1, 0, 0]\nradius_m = -0.1\n"), &["person.regions[2].radius_m"]),
        ("twice", cell("", "[[person.regions]]\nname = \"hand\"\nregion = \"neck\"\nconstrained = false\nshape = \"sphere\"\ncenter_m = [1, 0, 0]\nradius_m = 0.1\n"), &["person.regions[2].name"]),
        ("reaction", cell("", "[stop]\nthreshold_n = 50.0\nreaction_time_s = 0.2\n"), &["reaction_time_s"]),
        // The robot has one stop: a [stop] may not state another category or deceleration.
        ("category", cell("", "[stop]\nthreshold_n = 50.0\nreaction_time_s = 0.1\ncategory = 2\n"), &["stop.category", "robot.stop.category = 1"]),
        ("deceleration", cell("", "[stop]\nthreshold_n = 50.0\nreaction_time_s = 0.1\ndeceleration_rad_per_s2 = 3.0\n"), &["stop.deceleration_rad_per_s2", "robot.stop.braking"]),
        // Stated, even at the default's value: two decelerations given, one would be ignored.
        ("default deceleration", cell("", "[stop]\nthreshold_n = 50.0\nreaction_time_s = 0.1\ndeceleration_rad_per_s2 = 10.0\n"), &["stop.deceleration_rad_per_s2 = 10 rad/s^2", "robot.stop.braking"]),
        ("urdf", cell("", "").replace("arm.urdf", "missing.urdf"), &["missing.urdf"]),
    ];
    for (name, text, needles) in cases {
        let sb = sandbox(name, &text);
        assert_bad_input_in(
            &sb,
            &["check-trajectory", "cell.toml", "--out", "out"],
            needles,
        );
        assert!(!sb.path("out").exists(), "{name}: nothing may be written");
    }
    let sb = sandbox(
        "nocover",
        &cell("", "").replace("link = \"*\"", "link = \"base\""),
    );
    assert_bad_input_in(
        &sb,
        &["check-trajectory", "cell.toml", "--out", "out"],
        &["arm", "cover"],
    );
    let sb = sandbox("threads0", &cell("", ""));
    assert_bad_input_in(
        &sb,
        &[
            "check-trajectory",
            "cell.toml",
            "--out",
            "out",
            "--threads",
            "0",
        ],
        &["--threads"],
    );
}

/// The shipped worked example runs as the README shows and finds the clamped hand.
#[test]
fn the_shipped_ur5e_cell_runs() {
    let sb = Sandbox::new("ur5e");
    let scenario = scenario("ur5e-cell.toml");
    let out = sb.hpea(&["check-trajectory", &scenario, "--out", "out"]);
    assert!(matches!(out.status.code(), Some(0)), "{}", stderr(&out));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(sb.path("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(v["robot"]["dof"].as_u64(), Some(6));
    let transfer = v["segments"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["segment"] == "transfer")
        .unwrap();
    assert!(
        transfer["result"]["rows"].as_u64().unwrap() > 0,
        "{transfer}"
    );
    let approach = v["segments"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["segment"] == "approach")
        .unwrap();
    assert!(approach["result"].is_null(), "{approach}");
}

/// `hpea report` on a scenario with a `[robot]` includes the trajectory check: the same
/// verdict and speed scale as `hpea check-trajectory`, the same rows, and an overall verdict
/// no better than it.
#[test]
fn the_report_includes_the_trajectory_check() {
    let sb = sandbox("report", &cell("", "[sweep]\nspeeds_m_per_s = [0.2]\n"));
    let v = run(&sb, &["check-trajectory", "cell.toml", "--out", "out"]);
    let out = sb.hpea(&["report", "cell.toml", "--out", "rep"]);
    assert!(
        matches!(out.status.code(), Some(0) | Some(3)),
        "{}",
        stderr(&out)
    );
    assert!(
        stdout(&out).contains("trajectory check"),
        "{}",
        stdout(&out)
    );
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(sb.path("rep/report.json")).unwrap())
            .unwrap();
    let t = &r["trajectory"];
    assert_eq!(t["verdict"], v["verdict"]);
    assert_eq!(t["speed_scale"], v["speed_scale"]);
    assert_eq!(t["rows"], v["rows"]);
    let rank = |s: &str| {
        ["PASS", "INCONCLUSIVE", "FAIL", "NOT-PERMISSIBLE", "ERROR"]
            .iter()
            .position(|x| *x == s)
            .unwrap()
    };
    assert!(rank(r["overall_verdict"].as_str().unwrap()) >= rank(t["verdict"].as_str().unwrap()));
    let a = std::fs::read(sb.path("out/results.csv")).unwrap();
    let b = std::fs::read(sb.path("rep/trajectory_results.csv")).unwrap();
    assert!(a == b, "the report's rows are the check's");
    let html = std::fs::read_to_string(sb.path("rep/index.html")).unwrap();
    assert!(html.contains("id=\"trajectory-segments\"") && html.contains("fig-trajectory-cell"));
}

/// A stopping table per joint sets the reach horizon: a longer stopping time at speed reaches
/// the hand from farther away (more contacts), and a table that misses a free joint is refused.
#[test]
fn a_stopping_table_sets_the_reach_horizon() {
    let with = |table: &str| {
        cell("", "").replace(
            "braking = { stopping_time_s = 0.3 }",
            &format!("braking = {{ table = [{table}] }}"),
        )
    };
    let short = sandbox(
        "short",
        &with("{ joint = \"j\", speed_rad_per_s = [0.0, 1.0], stopping_time_s = [0.05, 0.1] }"),
    );
    let long = sandbox(
        "long",
        &with("{ joint = \"j\", speed_rad_per_s = [0.0, 1.0], stopping_time_s = [0.5, 1.0] }"),
    );
    let a = run(&short, &["check-trajectory", "cell.toml", "--out", "out"]);
    let b = run(&long, &["check-trajectory", "cell.toml", "--out", "out"]);
    assert!(
        b["contacts"].as_u64() > a["contacts"].as_u64(),
        "{} vs {}",
        a["contacts"],
        b["contacts"]
    );
    let h = b["stop"]["reach_horizon_s"][1].as_f64().unwrap();
    // 0.8 rad/s: 0.5 + 0.8 * 0.5 = 0.9 s stopping, plus the 0.1 s reaction.
    assert!((h - 1.0).abs() < 1e-9, "{h}");
    let bad = sandbox(
        "missing",
        &with("{ joint = \"k\", speed_rad_per_s = [0.0], stopping_time_s = [0.1] }"),
    );
    assert_bad_input_in(
        &bad,
        &["check-trajectory", "cell.toml", "--out", "out"],
        &["robot.stop.braking.table[0].joint"],
    );
}

/// An ASCII STL of a box, `half` the half extents, centred at `c`.
fn stl_box(c: [f64; 3], half: [f64; 3]) -> String {
    let v = |i: usize| {
        let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
        [
            c[0] + s(0) * half[0],
            c[1] + s(1) * half[1],
            c[2] + s(2) * half[2],
        ]
    };
    // Two triangles per face; the normals are not used.
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut out = String::from("solid box\n");
    for f in faces {
        for tri in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            out.push_str("facet normal 0 0 0\nouter loop\n");
            for i in tri {
                let p = v(i);
                out.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            out.push_str("endloop\nendfacet\n");
        }
    }
    out + "endsolid box\n"
}

/// A collision mesh (STL) is cast as its convex hull: a box mesh gives the contacts of the
/// same `<box>` primitive; a mesh that is not STL is refused by name.
#[test]
fn an_stl_mesh_is_cast_as_its_hull() {
    let geometry = |g: &str| {
        ARM.replace(
            r#"<collision><origin xyz="0.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.7"/></geometry></collision>"#,
            g,
        )
    };
    let boxed = geometry(
        r#"<collision><origin xyz="0.35 0 0"/><geometry><box size="0.7 0.04 0.04"/></geometry></collision>"#,
    );
    let meshed = geometry(
        r#"<collision><geometry><mesh filename="meshes/arm.stl"/></geometry></collision>"#,
    );
    assert_ne!(boxed, ARM, "the collision element was replaced");
    let a = sandbox("box", &cell("", ""));
    a.write("arm.urdf", &boxed);
    let b = sandbox("mesh", &cell("", ""));
    b.write("arm.urdf", &meshed);
    std::fs::create_dir(b.path("meshes")).unwrap();
    b.write(
        "meshes/arm.stl",
        &stl_box([0.35, 0.0, 0.0], [0.35, 0.02, 0.02]),
    );
    run(&a, &["check-trajectory", "cell.toml", "--out", "out"]);
    run(&b, &["check-trajectory", "cell.toml", "--out", "out"]);
    let rows = |sb: &Sandbox| -> Vec<Vec<String>> {
        let text = std::fs::read_to_string(sb.path("out/results.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (ra, rb) = (rows(&a), rows(&b));
    assert!(!ra.is_empty());
    assert_eq!(ra.len(), rb.len());
    let header: Vec<String> = std::fs::read_to_string(a.path("out/results.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!(x[col("verdict")], y[col("verdict")]);
        assert_eq!(x[col("region")], y[col("region")]);
        for n in [
            "approach_speed_m_per_s",
            "reflected_mass_kg",
            "lever_arm_m",
            "peak_force_n",
        ] {
            if x[col(n)].is_empty() || y[col(n)].is_empty() {
                assert_eq!(x[col(n)], y[col(n)], "{n}");
                continue;
            }
            let (p, q): (f64, f64) = (x[col(n)].parse().unwrap(), y[col(n)].parse().unwrap());
            assert!(
                (p - q).abs() <= 1e-6 * p.abs().max(1.0),
                "{n}: box {p}, mesh {q}"
            );
        }
    }
    let c = sandbox("dae", &cell("", ""));
    c.write("arm.urdf", &meshed.replace("arm.stl", "arm.dae"));
    std::fs::create_dir(c.path("meshes")).unwrap();
    c.write("meshes/arm.dae", "<COLLADA/>");
    assert_bad_input_in(
        &c,
        &["check-trajectory", "cell.toml", "--out", "out"],
        &["arm.dae", "only STL"],
    );
}

fn rows_of(sb: &Sandbox) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(sb.path("out/results.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    // The note (with commas) is quoted; the columns before it are plain.
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// `[robot]` payload and armature enter the reflected mass as eq. 30 says: a 1 kg point mass
/// 0.7 m out adds 0.49 kg m^2 and a 0.1 kg m^2 armature adds 0.1 to the link's 0.068, over
/// the lever arm squared.
#[test]
fn payload_and_armature_raise_the_reflected_mass() {
    let sb = sandbox(
        "payload",
        &cell(
            "payload = { link = \"arm\", mass_kg = 1.0, com_m = [0.7, 0.0, 0.0] }\narmature_kg_m2 = { j = 0.1 }\n",
            "",
        ),
    );
    run(&sb, &["check-trajectory", "cell.toml", "--out", "out"]);
    let (h, rows) = rows_of(&sb);
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    assert!(!rows.is_empty());
    for r in rows
        .iter()
        .filter(|r| !r[col("lever_arm_m")].is_empty() && r[col("verdict")] != "INCONCLUSIVE")
    {
        let m: f64 = r[col("reflected_mass_kg")].parse().unwrap();
        let d: f64 = r[col("lever_arm_m")].parse().unwrap();
        let want = (0.068 + 0.49 + 0.1) / (d * d);
        assert!((m - want).abs() < 1e-9 * want, "{m} vs {want}");
    }
}

/// A cover's contact radius gives the pressure (Hertz, with the scenario's cover material);
/// without one and without a [contact_surface], the pressure is not assessed.
#[test]
fn a_cover_radius_gives_the_pressure() {
    let with = sandbox(
        "radius",
        &cell("", "").replace(
            "stiffness_n_per_m = 25000.0",
            "stiffness_n_per_m = 25000.0\ncontact_radius_m = 0.03",
        ),
    );
    let without = sandbox("noradius", &cell("", ""));
    run(&with, &["check-trajectory", "cell.toml", "--out", "out"]);
    let v = run(&without, &["check-trajectory", "cell.toml", "--out", "out"]);
    let (h, a) = rows_of(&with);
    let (_, b) = rows_of(&without);
    let col = h.iter().position(|x| x == "peak_pressure_pa").unwrap();
    let force = h.iter().position(|x| x == "peak_force_n").unwrap();
    let judged: Vec<_> = a.iter().filter(|r| !r[force].is_empty()).collect();
    assert!(!judged.is_empty());
    for r in &judged {
        assert!(
            r[col].parse::<f64>().is_ok_and(|p| p > 0.0),
            "pressure given: {r:?}"
        );
    }
    assert!(
        b.iter().all(|r| r[col].is_empty()),
        "no pressure without a surface"
    );
    if v["verdict"] == "PASS" {
        assert!(
            v["note"].as_str().unwrap().contains("force only"),
            "{}",
            v["note"]
        );
    }
}

/// The clamped contacts react by the robot's stop (issue 14): `[robot.stop]`'s category and
/// reaction time and, from its stopping time `T = 0.3 s`, the driving joint's deceleration
/// `w / (2T)` at its 0.8 rad/s; without a `[stop]` the category alone detects with the
/// momentum observer, with one its detector. Each clamped row states detector, detection
/// time, category and deceleration; the free (transient) rows have no stop.
#[test]
fn clamped_rows_react_by_the_robots_stop() {
    for (name, robot_category, extra, detector) in [
        ("robot-stop", "1", "", "momentum-observer"),
        ("robot-stop-2", "2", "", "momentum-observer"),
        (
            "robot-stop-force",
            "1",
            "[stop]\nthreshold_n = 50.0\nreaction_time_s = 0.1\n",
            "force",
        ),
    ] {
        let text = cell("", extra).replace("category = 1", &format!("category = {robot_category}"));
        let sb = sandbox(name, &text);
        let v = run(&sb, &["check-trajectory", "cell.toml", "--out", "out"]);
        let (header, rows) = rows_of(&sb);
        let col = |c: &str| {
            header
                .iter()
                .position(|h| h == c)
                .unwrap_or_else(|| panic!("column {c} in {header:?}"))
        };
        let clamped: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| r[col("constrained")] == "true" && !r[col("peak_force_n")].is_empty())
            .collect();
        assert!(!clamped.is_empty(), "{name}: no simulated clamped row");
        for r in &clamped {
            assert_eq!(r[col("detector")], detector, "{name}");
            assert_eq!(r[col("stop_category")], robot_category, "{name}");
            let a: f64 = r[col("stop_deceleration_rad_per_s2")].parse().unwrap();
            assert!((a - 0.8 / 0.6).abs() < 1e-9, "{name}: deceleration {a}");
            let td: f64 = r[col("detection_time_s")].parse().unwrap();
            assert!((0.0..0.05).contains(&td), "{name}: detected at {td} s");
        }
        for r in rows.iter().filter(|r| r[col("constrained")] == "false") {
            assert_eq!(r[col("detector")], "", "{name}: a free region has no stop");
            assert_eq!(r[col("stop_category")], "", "{name}");
        }
        let stop = &v["stop"]["clamped_contacts"];
        assert_eq!(stop["detector"], detector, "{name}");
        assert_eq!(
            stop["category"].as_u64(),
            robot_category.parse().ok(),
            "{name}"
        );
    }
}
