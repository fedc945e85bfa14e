//! End-to-end tests of the collision detectors and stop categories of issue 14:
//! `hpea impact --model full --detector momentum-observer|force|position-error
//! --stop-category 0|1|2`, and the same in a scenario's `[stop]`.

use crate::common::*;
use serde_json::Value;

fn impact_json(sb: &Sandbox, args: &[&str]) -> Vec<Value> {
    let mut all = vec!["impact", "--format", "json"];
    all.extend_from_slice(args);
    let out = sb.hpea(&all);
    assert_success(&all, &out);
    match serde_json::from_str(&stdout(&out)) {
        Ok(Value::Array(rows)) => rows,
        other => panic!("hpea {all:?}: stdout is not a JSON array: {other:?}"),
    }
}

#[test]
fn a_stop_category_alone_detects_with_the_momentum_observer_and_says_so() {
    let sb = Sandbox::new("stop-category");
    let args = [
        "impact",
        "--model",
        "full",
        "--actuator",
        "hybrid",
        "--stop-category",
        "1",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    assert!(
        text.contains("momentum-observer detector, detected at")
            && text.contains("category 1, vent"),
        "{text}"
    );
    // The same stop from a scenario's [stop] section gives the same numbers.
    sb.write(
        "cat1.toml",
        "[scenario]\nactuators = [\"hybrid\"]\n\n[stop]\ncategory = 1\n",
    );
    let a = impact_json(
        &sb,
        &[
            "--model",
            "full",
            "--actuator",
            "hybrid",
            "--stop-category",
            "1",
        ],
    );
    let b = impact_json(
        &sb,
        &[sb.path("cat1.toml").to_str().unwrap(), "--model", "full"],
    );
    let (a, b) = (row(&a, "hybrid"), row(&b, "hybrid"));
    assert_eq!(field(a, "detector"), &Value::from("momentum-observer"));
    assert_eq!(field(a, "stop_category"), &Value::from(1));
    for key in ["detection_time_s", "peak_force_n", "final_force_n"] {
        assert_eq!(num(a, key), num(b, key), "{key}");
    }
    // Detected from the robot's own signals within a few samples of contact, and vented.
    let td = num(a, "detection_time_s");
    assert!(td > 0.0 && td < 0.02, "detection at {td} s");
    assert_eq!(field(a, "after_stop"), &Value::from("vent"));
}

#[test]
fn the_categories_differ_as_iec_60204_1_says() {
    let sb = Sandbox::new("categories");
    let run = |c: &str| {
        let rows = impact_json(
            &sb,
            &[
                "--model",
                "full",
                "--actuator",
                "pneumatic",
                "--detector",
                "momentum-observer",
                "--stop-category",
                c,
            ],
        );
        row(&rows, "pneumatic").clone()
    };
    let (c0, c2) = (run("0"), run("2"));
    // Category 0 removes power: the chambers vent and the force left is small; category 2
    // keeps power and holds the rest position, so the arm keeps pressing.
    assert_eq!(field(&c0, "after_stop"), &Value::from("vent"));
    assert_eq!(field(&c2, "after_stop"), &Value::from("track"));
    assert!(
        num(&c0, "final_force_n") < num(&c2, "final_force_n"),
        "category 0 left {} N, category 2 {} N",
        num(&c0, "final_force_n"),
        num(&c2, "final_force_n")
    );
}

#[test]
fn bad_detector_and_category_options_are_one_clear_error() {
    assert_bad_input(&["impact", "--detector", "force"], &["--stop-threshold-n"]);
    assert_bad_input(
        &[
            "impact",
            "--stop-threshold-n",
            "10",
            "--stop-observer-threshold-nm",
            "1",
        ],
        &["choose one collision detector"],
    );
    assert_bad_input(
        &[
            "impact",
            "--detector",
            "force",
            "--stop-position-error-m",
            "0.01",
        ],
        &["--detector"],
    );
    assert_bad_input(
        &["impact", "--observer-gain", "10"],
        &["--observer-gain", "protective stop"],
    );
    assert_bad_input(&["impact", "--stop-category", "3"], &["--stop-category"]);
    assert_bad_input(
        &[
            "impact",
            "--model",
            "lumped",
            "--stop-category",
            "1",
            "--stop-deceleration",
            "0",
        ],
        &["stop.deceleration_rad_per_s2"],
    );
    assert_bad_input(
        &[
            "impact",
            "--model",
            "full",
            "--actuator",
            "hybrid",
            "--detector",
            "momentum-observer",
            "--stop-observer-threshold-nm",
            "-1",
        ],
        &["stop.observer_threshold_nm"],
    );
    let sb = Sandbox::new("bad-category");
    sb.write("bad.toml", "[stop]\ncategory = 7\n");
    assert_bad_input_in(
        &sb,
        &["impact", sb.path("bad.toml").to_str().unwrap()],
        &["category"],
    );
}

/// The lumped model takes a stop category too (issue 14: every actuator, the electric one
/// included): a category alone detects with the momentum observer and says so, and the
/// categories react as IEC 60204-1 says (0 and 1 remove power: `vent`; 2 keeps it: `track`).
#[test]
fn the_lumped_model_takes_a_stop_category_for_every_actuator() {
    let sb = Sandbox::new("lumped-category");
    let run = |c: &str| impact_json(&sb, &["--model", "lumped", "--stop-category", c]);
    let (c0, c1, c2) = (run("0"), run("1"), run("2"));
    for a in ["electric", "pneumatic", "hybrid"] {
        for (rows, c, after) in [(&c0, 0, "vent"), (&c1, 1, "vent"), (&c2, 2, "track")] {
            let r = row(rows, a);
            assert_eq!(
                field(r, "detector"),
                &Value::from("momentum-observer"),
                "{a}"
            );
            assert_eq!(field(r, "stop_category"), &Value::from(c), "{a}");
            assert_eq!(field(r, "after_stop"), &Value::from(after), "{a} {c}");
            let td = num(r, "detection_time_s");
            assert!(td > 0.0 && td < 0.02, "{a}: detected at {td} s");
        }
    }
    // Category 2 keeps the drive on: the electric arm keeps pressing.
    let (e0, e2) = (row(&c0, "electric"), row(&c2, "electric"));
    assert!(
        num(e2, "final_force_n") > 0.0 && num(e0, "peak_force_n") > 0.0,
        "category 0: {e0:?}, category 2: {e2:?}"
    );
    // The table says it too.
    let args = ["impact", "--actuator", "electric", "--stop-category", "1"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    assert!(
        text.contains("momentum-observer detector, detected at") && text.contains("category 1"),
        "{text}"
    );
}
