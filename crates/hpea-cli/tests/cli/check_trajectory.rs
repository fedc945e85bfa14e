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
    // Not used, not stated: the summary is the one without the option.
    assert!(
        v["robot"].get("collision_from_visual").is_none(),
        "{}",
        v["robot"]
    );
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
        // Free regions are the whole arm's impacts too, with the drive on until the same
        // stop takes effect (issue 23).
        for r in rows
            .iter()
            .filter(|r| r[col("constrained")] == "false" && !r[col("peak_force_n")].is_empty())
        {
            assert_eq!(r[col("detector")], detector, "{name}: a free region's stop");
            assert_eq!(r[col("stop_category")], robot_category, "{name}");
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

/// Issue 23's free-chest edit of the shipped cell: a free chest box (Table A.3: 40 kg,
/// 25 N/mm, 280 N transient) where the right hand is. The verdict comes from the whole arm
/// with the drive on, not from Annex A's closed form (which passed these rows at half the
/// force): the t = 3.56 s wrist_3_link row has a speed scale of at most 1.5, the
/// wrist_1_link rows at 3.64-3.70 s do not pass, and no chest row passes where its
/// simulated force is above the transient limit; the closed form stays beside as the
/// standard's figure, below the simulated force.
#[test]
fn a_free_chest_where_the_hand_is_is_judged_with_the_drive_on() {
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let shipped = shipped.canonicalize().unwrap();
    let posture = hpea_cell::PostureParams {
        kind: hpea_cell::PostureKind::StandingAtTable,
        position_m: [-0.95, 0.0],
        facing_deg: 0.0,
        height_m: 1.75,
        table_height_m: 0.9,
        floor_z_m: -0.9,
    };
    let hand = hpea_cell::posture::regions(&posture)
        .unwrap()
        .into_iter()
        .find(|r| r.name == "right-hand")
        .unwrap();
    let c = hand.center_m.unwrap();
    let h = hand.half_extents_m.unwrap();
    let text = std::fs::read_to_string(shipped.join("ur5e-cell.toml"))
        .unwrap()
        .replace(
            "urdf = \"../robots/ur5e.urdf\"",
            &format!("urdf = {:?}", shipped.join("../robots/ur5e.urdf")),
        )
        .replace(
            "trajectory = \"ur5e-cell-trajectory.csv\"",
            &format!(
                "trajectory = {:?}",
                shipped.join("ur5e-cell-trajectory.csv")
            ),
        );
    let chest = format!(
        "\n[[person.regions]]\nname = \"free-chest\"\nregion = \"chest\"\nconstrained = false\nshape = \"box\"\ncenter_m = [{}, {}, {}]\nhalf_extents_m = [{}, {}, {}]\nyaw_deg = {}\n",
        c[0],
        c[1],
        c[2],
        h[0],
        h[1],
        h[2],
        hand.yaw_deg.unwrap_or(0.0)
    );
    let sb = Sandbox::new("free-chest");
    sb.write("cell.toml", &(text + &chest));
    let out = sb.hpea(&["check-trajectory", "cell.toml", "--out", "out"]);
    assert!(out.status.code().is_some(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(sb.path("out/results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| {
            // Notes hold commas: split the fixed columns before them only.
            l.splitn(header.len(), ',').map(str::to_string).collect()
        })
        .collect();
    let chest_rows: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| r[col("region")] == "free-chest")
        .collect();
    assert!(chest_rows.len() > 10, "{} chest rows", chest_rows.len());
    let f = |r: &Vec<String>, c: &str| r[col(c)].parse::<f64>().ok();
    let mut seen_356 = false;
    let mut wrist_1 = 0;
    for r in &chest_rows {
        if r[col("model")] == "none" {
            // A pose inside the chest at no approach speed: INCONCLUSIVE, never simulated.
            assert_eq!(r[col("verdict")], "INCONCLUSIVE");
            continue;
        }
        assert_eq!(r[col("model")], "whole-arm");
        let verdict = r[col("verdict")].as_str();
        let peak = f(r, "peak_force_n");
        if let (Some(p), Some(two)) = (peak, f(r, "two_body_force_n")) {
            assert!(
                p >= two * (1.0 - 1e-6),
                "drive on {p} below the closed form {two}"
            );
        }
        if peak.is_some_and(|p| p > 280.0) {
            assert_ne!(verdict, "PASS", "{r:?}");
        }
        let t = f(r, "time_s").unwrap();
        if (t - 3.56).abs() < 1e-9 && r[col("link")] == "wrist_3_link" {
            seen_356 = true;
            let s = f(r, "speed_scale").unwrap_or(0.0);
            assert!(s <= 1.5, "t = 3.56 s: speed scale {s}");
        }
        if (3.64 - 1e-9..=3.70 + 1e-9).contains(&t) && r[col("link")] == "wrist_1_link" {
            wrist_1 += 1;
            assert_ne!(verdict, "PASS", "{r:?}");
        }
    }
    assert!(seen_356, "no t = 3.56 s wrist_3_link row on the chest");
    assert!(
        wrist_1 >= 1,
        "no wrist_1_link rows at 3.64-3.70 s on the chest"
    );
}

/// A bad collision size in the URDF is bad input naming the link and the field, exit 2,
/// nothing written: a negative cylinder radius or length used to panic in parry3d (exit
/// 101), a negative box side or sphere radius smaller than the cover was accepted (issue 24
/// item 3).
#[test]
fn bad_collision_sizes_are_exit_2_naming_the_link_and_field() {
    let cylinder = r#"<cylinder radius="0.02" length="0.7"/>"#;
    assert!(ARM.contains(cylinder));
    for (geometry, needle) in [
        (
            r#"<cylinder radius="-0.045" length="0.12"/>"#,
            "link `arm`: collision cylinder radius = -0.045: must be a finite number > 0 m",
        ),
        (
            r#"<cylinder radius="0.045" length="-0.12"/>"#,
            "collision cylinder length = -0.12",
        ),
        (
            r#"<box size="-0.005 0.1 0.1"/>"#,
            "collision box size x = -0.005",
        ),
        (
            r#"<sphere radius="-0.005"/>"#,
            "collision sphere radius = -0.005",
        ),
    ] {
        let sb = sandbox("size", &cell("", ""));
        sb.write("arm.urdf", &ARM.replace(cylinder, geometry));
        assert_bad_input_in(
            &sb,
            &["check-trajectory", "cell.toml", "--out", "out"],
            &[needle],
        );
        assert!(
            !sb.path("out").exists(),
            "{geometry}: nothing may be written"
        );
    }
}

/// A trajectory faster than the URDF's velocity limits is bad input naming the row, the
/// sample and its time, the joint, its speed and the limit (issue 24 item 4: a 3 rad jump of
/// a joint in 0.02 s was accepted without a word).
#[test]
fn a_motion_above_the_velocity_limits_is_exit_2_naming_the_row() {
    let sb = Sandbox::new("jump");
    sb.write(
        "jump.csv",
        "time_s,shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint\n\
         0,0,-1.5708,1.5708,-1.5708,-1.5708,0\n\
         0.5,0,-1.5708,1.5708,-1.5708,-1.5708,0\n\
         0.52,0,-1.5708,1.5708,1.4292,-1.5708,0\n",
    );
    assert_bad_input_in(
        &sb,
        &[
            "check-trajectory",
            &scenario("ur5e-cell.toml"),
            "--trajectory",
            "jump.csv",
            "--out",
            "out",
        ],
        &[
            "jump.csv: row 4 (sample 2, t = 0.52 s)",
            "wrist_1_joint",
            "150 rad/s",
            "at most 3.141592653589793 rad/s, the URDF velocity limit",
        ],
    );
    assert!(!sb.path("out").exists());
}

/// Runs `hpea` in `sb`, killed after `limit`: a run that hangs fails the test.
fn hpea_within(sb: &Sandbox, args: &[&str], limit: std::time::Duration) -> std::process::Output {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hpea"))
        .args(args)
        .current_dir(sb.path(""))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            child.kill().unwrap();
            panic!("hpea {args:?} still running after {limit:?}: it hangs");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    child.wait_with_output().unwrap()
}

/// The shipped UR5e motion retimed 10^5 times faster, with a URDF that states no velocity
/// limits (so that nothing refuses it on reading), used to run for minutes in parry's shape
/// cast printing nothing. Now it finishes: the contacts the cast cannot follow are ERROR rows
/// saying so (exit 3), never a hang and never a PASS (issue 24 item 4).
#[test]
fn a_motion_too_fast_to_cast_finishes_with_error_rows() {
    let sb = Sandbox::new("fast");
    std::fs::create_dir(sb.path("robots")).unwrap();
    std::fs::create_dir(sb.path("scenarios")).unwrap();
    let urdf = std::fs::read_to_string(format!(
        "{}/../../robots/ur5e.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let unlimited = urdf.replace(r#"velocity="3.141592653589793""#, r#"velocity="0""#);
    assert_ne!(unlimited, urdf);
    sb.write("robots/ur5e.urdf", &unlimited);
    sb.write(
        "scenarios/cell.toml",
        &std::fs::read_to_string(scenario("ur5e-cell.toml")).unwrap(),
    );
    let motion = std::fs::read_to_string(scenario("ur5e-cell-trajectory.csv")).unwrap();
    let fast: Vec<String> = motion
        .lines()
        .map(|l| match l.split_once(',') {
            Some((t, rest)) if !l.starts_with('#') && t != "time_s" => {
                format!("{},{rest}", t.parse::<f64>().unwrap() / 1e5)
            }
            _ => l.to_string(),
        })
        .collect();
    sb.write("scenarios/fast.csv", &(fast.join("\n") + "\n"));
    let args = [
        "check-trajectory",
        "scenarios/cell.toml",
        "--trajectory",
        "scenarios/fast.csv",
        "--out",
        "out",
    ];
    let out = hpea_within(&sb, &args, std::time::Duration::from_secs(300));
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let (header, rows) = rows_of(&sb);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let unresolved = rows
        .iter()
        .filter(|r| r[col("note")].contains("shape cast did not converge within 10000 steps"))
        .count();
    assert!(
        unresolved > rows.len() / 2,
        "{unresolved} of {}",
        rows.len()
    );
    for r in &rows {
        if r[col("note")].contains("shape cast did not converge") {
            assert_eq!(r[col("verdict")], "ERROR");
        }
    }
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(sb.path("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(v["verdict"], "ERROR");
}

/// A 7-joint arm whose links carry only visual geometry (cylinders, a box, a sphere and one
/// STL mesh on the last link), stretched along +x from 0 to 0.7 m. Joint 1 turns it about z
/// into a chest 0.65 m out at 0.8 rad ([`seven_joint_cell`]).
const SEVEN: &str = r#"<robot name="seven">
  <link name="base">
    <visual><origin xyz="0 0 -0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></visual>
  </link>
  LINKS
  JOINTS
</robot>"#;

fn seven_joint_urdf() -> String {
    let mut links = String::new();
    let mut joints = String::new();
    let axes = [
        "0 0 1", "0 1 0", "1 0 0", "0 1 0", "1 0 0", "0 1 0", "1 0 0",
    ];
    for i in 1..=7 {
        let visual = match i {
            7 => r#"<visual><geometry><mesh filename="meshes/hand.stl"/></geometry></visual>"#
                .to_string(),
            4 => r#"<visual><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.06 0.06"/></geometry></visual>"#
                .to_string(),
            6 => r#"<visual><origin xyz="0.05 0 0"/><geometry><sphere radius="0.04"/></geometry></visual>"#
                .to_string(),
            _ => r#"<visual><origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.1"/></geometry></visual>"#
                .to_string(),
        };
        links.push_str(&format!(
            r#"<link name="link{i}"><inertial><origin xyz="0.05 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>{visual}</link>
  "#
        ));
        let (parent, x) = if i == 1 {
            ("base".to_string(), 0.0)
        } else {
            (format!("link{}", i - 1), 0.1)
        };
        joints.push_str(&format!(
            r#"<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="link{i}"/><origin xyz="{x} 0 0"/><axis xyz="{}"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  "#,
            axes[i - 1]
        ));
    }
    SEVEN.replace("LINKS", &links).replace("JOINTS", &joints)
}

fn seven_joint_cell(flag: &str) -> String {
    let (x, y) = (0.65 * 0.8f64.cos(), 0.65 * 0.8f64.sin());
    format!(
        r#"[scenario]
name = "seven-joint-visual"
actuators = ["electric"]

[robot]
urdf = "seven.urdf"
{flag}
[robot.motion]
waypoints = [[0.0, 0, 0, 0, 0, 0, 0], [1.2, 0, 0, 0, 0, 0, 0]]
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

[[person.regions]]
name = "chest"
region = "chest"
constrained = false
shape = "sphere"
center_m = [{x}, {y}, 0.0]
radius_m = 0.05
"#
    )
}

/// A URDF with visual geometry only: refused by default ("no collision geometry", with the
/// way out), checked with `[robot] collision_from_visual = true`, which the summary (JSON and
/// text) and the report name with the links it was used for (issue 24 item 15).
#[test]
fn collision_from_visual_checks_a_visual_only_seven_joint_arm() {
    let make = |name: &str, flag: &str| {
        let sb = Sandbox::new(name);
        sb.write("seven.urdf", &seven_joint_urdf());
        std::fs::create_dir(sb.path("meshes")).unwrap();
        sb.write(
            "meshes/hand.stl",
            &stl_box([0.05, 0.0, 0.0], [0.05, 0.03, 0.03]),
        );
        sb.write("cell.toml", &seven_joint_cell(flag));
        sb
    };
    let args = ["check-trajectory", "cell.toml", "--out", "out"];
    let without = make("novisual", "");
    assert_bad_input_in(
        &without,
        &args,
        &["no collision geometry", "collision_from_visual = true"],
    );
    assert!(!without.path("out").exists());

    let with = make("visual", "collision_from_visual = true");
    let out = with.hpea(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    let links: Vec<String> = std::iter::once("base".to_string())
        .chain((1..=7).map(|i| format!("link{i}")))
        .collect();
    assert!(
        text.contains(&format!(
            "collision geometry from visual elements ([robot] collision_from_visual) for links: {}",
            links.join(", ")
        )),
        "{text}"
    );
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(with.path("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(v["robot"]["dof"].as_u64(), Some(7));
    assert_eq!(
        v["robot"]["collision_from_visual"]["links"],
        serde_json::json!(links)
    );
    let (header, rows) = rows_of(&with);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert!(!rows.is_empty(), "the chest is reached");
    // The chest is 0.65 m out: the last link, cast as the hull of its STL mesh, reaches it.
    let touched: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r[col("link")].as_str()).collect();
    assert!(touched.contains("link7"), "{touched:?}");
    for r in &rows {
        assert_ne!(r[col("verdict")], "ERROR", "{}", r[col("note")]);
    }
    // The report states it too.
    let out = with.hpea(&["report", "cell.toml", "--out", "rep"]);
    assert!(
        matches!(out.status.code(), Some(0) | Some(3)),
        "{}",
        stderr(&out)
    );
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(with.path("rep/report.json")).unwrap())
            .unwrap();
    assert_eq!(
        r["trajectory"]["collision_from_visual"],
        serde_json::json!(links)
    );
    let html = std::fs::read_to_string(with.path("rep/index.html")).unwrap();
    assert!(
        html.contains("collision_from_visual"),
        "the HTML report says it"
    );
}
