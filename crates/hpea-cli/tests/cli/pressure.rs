//! End-to-end tests of the pressure check: `--contact-radius-m`, `--contact-area-m2` and
//! `[contact_surface]` on `hpea impact`, `hpea sweep` and `hpea max-speed`, and the
//! "force only" label where no contact surface is given.

use crate::common::*;
use serde_json::Value;

fn impact_json(sb: &Sandbox, extra: &[&str]) -> Value {
    let mut args = vec!["impact", "--actuator", "electric", "--format", "json"];
    args.extend_from_slice(extra);
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    serde_json::from_str::<Value>(&stdout(&out)).expect("impact JSON")[0].clone()
}

#[test]
fn without_a_contact_surface_the_pressure_is_not_assessed_and_pass_says_force_only() {
    let sb = Sandbox::new("pressure-none");
    let args = ["impact", "--actuator", "electric"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let table = stdout(&out);
    assert!(
        table.contains(
            "overall verdict: PASS (force only; pressure not assessed: no contact surface given)"
        ),
        "{table}"
    );
    let iso = field(&impact_json(&sb, &[]), "iso15066").clone();
    assert!(field(&iso, "peak_pressure_pa").is_null(), "{iso:#}");
    assert!(field(&iso, "pressure_verdict").is_null(), "{iso:#}");
    assert_eq!(field(&iso, "pressure_checked"), &Value::Bool(false));
    assert_eq!(field(&iso, "verdict"), "PASS");
    assert_eq!(num(&iso, "pressure_limit_pa"), 1.1e6);
}

#[test]
fn a_sharp_edge_fails_on_pressure_where_a_round_cover_passes() {
    let sb = Sandbox::new("pressure-edge");
    // The same 63.1 N peak (within the 130 N force limit) through a 40 mm round cover and a
    // 0.5 mm radius: Hertz p0 = 3F/(2 pi a^2) is 0.24 MPa and 4.4 MPa against 1.1 MPa.
    let round = field(
        &impact_json(&sb, &["--contact-radius-m", "0.04"]),
        "iso15066",
    )
    .clone();
    let sharp = field(
        &impact_json(&sb, &["--contact-radius-m", "0.0005"]),
        "iso15066",
    )
    .clone();
    for iso in [&round, &sharp] {
        assert_eq!(field(iso, "peak_verdict"), "PASS", "force passes: {iso:#}");
        assert_eq!(field(iso, "pressure_checked"), &Value::Bool(true));
    }
    assert_eq!(field(&round, "pressure_verdict"), "PASS", "{round:#}");
    assert_eq!(field(&round, "verdict"), "PASS");
    assert_eq!(field(&sharp, "pressure_verdict"), "FAIL", "{sharp:#}");
    assert_eq!(field(&sharp, "verdict"), "FAIL");
    assert!(num(&sharp, "peak_pressure_pa") > num(&round, "peak_pressure_pa"));
    assert!(num(&sharp, "pressure_margin_pa") < 0.0);
}

#[test]
fn a_given_area_is_force_over_area_in_json_and_csv() {
    let sb = Sandbox::new("pressure-area");
    let r = impact_json(&sb, &["--contact-area-m2", "2e-4"]);
    let f = num(&r, "peak_force_n");
    let iso = field(&r, "iso15066");
    assert!((num(iso, "peak_pressure_pa") - f / 2e-4).abs() < 1e-9 * f / 2e-4);
    assert_eq!(field(iso, "contact_surface"), "given-area");
    let args = [
        "impact",
        "--actuator",
        "electric",
        "--format",
        "csv",
        "--contact-area-m2",
        "2e-4",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let header = rd.headers().unwrap().clone();
    let row = rd.records().next().unwrap().unwrap();
    let col = |k: &str| {
        &row[header
            .iter()
            .position(|h| h == k)
            .unwrap_or_else(|| panic!("{k}"))]
    };
    assert_eq!(col("pressure_verdict"), "PASS");
    assert_eq!(col("pressure_limit_pa"), "1100000");
    let p: f64 = col("peak_pressure_pa").parse().unwrap();
    assert!((p - f / 2e-4).abs() < 1e-9 * p);
}

#[test]
fn radius_and_area_together_are_rejected_and_nothing_is_written() {
    let sb = Sandbox::new("pressure-both");
    for cmd in [
        vec!["impact", "--trace", "t.csv"],
        vec!["sweep", "--out", "out"],
        vec![
            "max-speed",
            "--actuator",
            "electric",
            "--body-region",
            "chest",
        ],
    ] {
        let mut args = cmd.clone();
        args.extend(["--contact-radius-m", "0.04", "--contact-area-m2", "1e-4"]);
        assert_bad_input_in(&sb, &args, &["--contact-radius-m", "--contact-area-m2"]);
    }
    assert!(!sb.path("t.csv").exists() && !sb.path("out").exists());
    for bad in ["-0.04", "nan", "inf", "0"] {
        assert_one_line_bad_input_in(
            &sb,
            &["impact", "--contact-radius-m", bad],
            &["--contact-radius-m", "contact_surface.radius_m", "allowed"],
        );
        assert_one_line_bad_input_in(
            &sb,
            &["sweep", "--out", "out", "--contact-area-m2", bad],
            &["--contact-area-m2", "contact_surface.area_m2", "allowed"],
        );
    }
    assert!(!sb.path("out").exists());
}

#[test]
fn the_pressure_grows_with_the_speed_in_a_sweep() {
    let sb = Sandbox::new("pressure-sweep");
    let args = [
        "sweep",
        "--out",
        "out",
        "--actuators",
        "electric",
        "--speeds",
        "0.3,0.5,0.8,1.2",
        "--contact-radius-m",
        "0.04",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let mut rd = csv::Reader::from_path(sb.path("out/results.csv")).unwrap();
    let header = rd.headers().unwrap().clone();
    let idx = |k: &str| header.iter().position(|h| h == k).unwrap();
    let rows: Vec<(f64, f64)> = rd
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[idx("peak_force_n")].parse().unwrap(),
                r[idx("peak_pressure_pa")].parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(rows.len(), 4);
    for w in rows.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 > w[0].1, "{rows:?}");
    }
    let summary = stdout(&out);
    assert!(!summary.contains("force only"), "{summary}");
    // The same sweep without a surface says so.
    let args = [
        "sweep",
        "--out",
        "out2",
        "--actuators",
        "electric",
        "--speeds",
        "0.3",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    assert!(
        stdout(&out).contains("PASS (force only; pressure not assessed: no contact surface given)"),
        "{}",
        stdout(&out)
    );
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(sb.path("out2/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["pressure_not_assessed_points"], 1);
}

#[test]
fn a_scenario_contact_surface_is_used_and_its_unknown_fields_are_rejected() {
    let sb = Sandbox::new("pressure-scenario");
    sb.write(
        "edge.toml",
        "[contact_surface]\nshape = \"edge\"\nradius_m = 0.0005\nlength_m = 0.01\n",
    );
    let iso = field(&impact_json(&sb, &["edge.toml"]), "iso15066").clone();
    assert_eq!(field(&iso, "contact_surface"), "edge");
    assert_eq!(field(&iso, "pressure_verdict"), "FAIL", "{iso:#}");
    sb.write("typo.toml", "[contact_surface]\nradius_mm = 40\n");
    assert_bad_input_in(&sb, &["impact", "typo.toml"], &["radius_mm"]);
    sb.write("old.toml", "[sweep]\ncover_radius_m = 0.04\n");
    assert_bad_input_in(&sb, &["impact", "old.toml"], &["cover_radius_m"]);
}

#[test]
fn max_speed_of_a_sharp_edge_is_limited_by_pressure() {
    let sb = Sandbox::new("pressure-max-speed");
    let base = [
        "max-speed",
        "--actuator",
        "electric",
        "--body-region",
        "chest",
        "--constrained",
        "false",
        "--format",
        "json",
    ];
    let run = |extra: &[&str]| -> Value {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let out = sb.hpea(&args);
        assert_success(&args, &out);
        serde_json::from_str(&stdout(&out)).unwrap()
    };
    let force_only = run(&[]);
    assert_eq!(force_only["pressure_assessed"], false);
    let sharp = run(&["--contact-radius-m", "0.002"]);
    assert_eq!(sharp["pressure_assessed"], true);
    assert_eq!(sharp["limiting"], "pressure");
    assert!(num(&sharp, "max_speed_m_per_s") < num(&force_only, "max_speed_m_per_s"));
}
