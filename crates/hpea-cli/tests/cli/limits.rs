//! `--limits` and `[check] limits`: every command that gives verdicts names the limit set it
//! used, a custom set changes the verdict, and a bad limit file is bad input (exit status 2,
//! the field named, nothing on stdout).

use crate::common::*;
use serde_json::Value;

/// The example limit set shipped in `scenarios/limits/`: ISO/TS 15066:2016 with the chest's
/// quasi-static force lowered from 140 N to 100 N.
fn example() -> String {
    scenario("limits/example-custom.toml")
}

fn example_text() -> String {
    std::fs::read_to_string(example()).expect("the shipped example limit set")
}

/// The electric arm on the clamped chest at 0.45 m/s peaks at about 110 N (paper scenario):
/// between the two chest limits.
const CHEST: [&str; 6] = [
    "--actuator",
    "electric",
    "--body-region",
    "chest",
    "--speed",
    "0.45",
];

fn impact_json_in(sb: &Sandbox, extra: &[&str]) -> Value {
    let mut args = vec!["impact", "--format", "json"];
    args.extend_from_slice(&CHEST);
    args.extend_from_slice(extra);
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let rows: Vec<Value> = serde_json::from_str(&stdout(&out)).expect("a JSON array");
    row(&rows, "electric").clone()
}

#[test]
fn impact_names_the_default_set_and_a_custom_set_turns_pass_into_fail() {
    let sb = Sandbox::new("impact");
    let iso = impact_json_in(&sb, &[]);
    let peak = num(&iso, "peak_force_n");
    assert!(peak > 100.0 && peak <= 140.0, "peak {peak} N");
    assert_eq!(iso["iso15066"]["verdict"], "PASS", "{iso:#}");
    assert_eq!(iso["iso15066"]["limit_n"], 140.0);
    let limits = field(&iso, "limits");
    assert_eq!(limits["name"], "iso-ts-15066-2016");
    assert!(limits["source"]
        .as_str()
        .unwrap()
        .contains("ISO/TS 15066:2016"));
    let sha = limits["sha256"].as_str().unwrap();
    assert!(
        sha.len() == 64 && sha.bytes().all(|b| b.is_ascii_hexdigit()),
        "{sha}"
    );
    // Naming the built-in set explicitly is the default.
    let named = impact_json_in(&sb, &["--limits", "iso-ts-15066-2016"]);
    assert_eq!(named["limits"], iso["limits"]);

    let custom = impact_json_in(&sb, &["--limits", &example()]);
    assert_eq!(num(&custom, "peak_force_n"), peak);
    assert_eq!(custom["iso15066"]["verdict"], "FAIL", "{custom:#}");
    assert_eq!(custom["iso15066"]["limit_n"], 100.0);
    assert_eq!(custom["limits"]["name"], "example-custom");
    assert_ne!(custom["limits"]["sha256"], iso["limits"]["sha256"]);

    // The table names the set in one line.
    let mut args = vec!["impact", "--limits", "iso-ts-15066-2016"];
    args.extend_from_slice(&CHEST);
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("limits: ")).collect();
    assert_eq!(lines.len(), 1, "{text}");
    assert!(
        lines[0].contains("iso-ts-15066-2016") && lines[0].contains(sha),
        "{text}"
    );
}

#[test]
fn a_scenario_names_its_limit_set_relative_to_itself() {
    let sb = Sandbox::new("scenario");
    std::fs::create_dir_all(sb.path("cell/limits")).unwrap();
    std::fs::write(sb.path("cell/limits/mine.toml"), example_text()).unwrap();
    sb.write(
        "cell/cell.toml",
        "[check]\nbody_region = \"chest\"\nlimits = \"limits/mine.toml\"\n",
    );
    let out = sb.hpea(&[
        "impact",
        "cell/cell.toml",
        "--format",
        "json",
        "--actuator",
        "electric",
        "--speed",
        "0.45",
    ]);
    assert_success(&["impact", "cell/cell.toml"], &out);
    let rows: Vec<Value> = serde_json::from_str(&stdout(&out)).unwrap();
    let r = row(&rows, "electric");
    assert_eq!(r["limits"]["name"], "example-custom");
    assert_eq!(r["iso15066"]["verdict"], "FAIL");
    // The command line overrides the scenario.
    let r = impact_json_in(&sb, &["cell/cell.toml", "--limits", "iso-ts-15066-2016"]);
    assert_eq!(r["limits"]["name"], "iso-ts-15066-2016");
    assert_eq!(r["iso15066"]["verdict"], "PASS");
}

#[test]
fn sweep_and_max_speed_name_the_set_and_use_it() {
    let sb = Sandbox::new("sweep");
    let sweep = |limits: &str, name: &str, out: &str| {
        let args = [
            "sweep",
            "--out",
            out,
            "--actuators",
            "electric",
            "--body-regions",
            "chest",
            "--speeds",
            "0.55",
            "--constrained",
            "true",
            "--limits",
            limits,
        ];
        let o = sb.hpea(&args);
        assert_success(&args, &o);
        let text = stdout(&o);
        assert!(
            text.lines()
                .any(|l| l.starts_with("limits: ") && l.contains(name)),
            "{text}"
        );
        let s: Value = serde_json::from_str(
            &std::fs::read_to_string(sb.path(out).join("summary.json")).unwrap(),
        )
        .unwrap();
        s
    };
    let iso = sweep("iso-ts-15066-2016", "iso-ts-15066-2016", "iso");
    assert_eq!(iso["limits"]["name"], "iso-ts-15066-2016");
    let custom = sweep(&example(), "example-custom", "custom");
    assert_eq!(custom["limits"]["name"], "example-custom");
    // In a sweep the chest's own spring (25 N/mm) replaces K_h: at 0.55 m/s the peak lies
    // between the two chest limits.
    let peak = num(&iso["groups"]["electric/chest"], "max_peak_force_n");
    assert!(peak > 100.0 && peak <= 140.0, "peak {peak} N");
    let g = |s: &Value| s["groups"]["electric/chest"].clone();
    assert_eq!(g(&iso)["points"], 1);
    assert_eq!(g(&custom)["fail"], 1, "{custom:#}");
    assert!(num(&g(&custom), "min_margin_n") < 0.0);
    assert!(num(&g(&iso), "min_margin_n") > 0.0);

    let max = |limits: &str| {
        let args = [
            "max-speed",
            "--actuator",
            "electric",
            "--body-region",
            "chest",
            "--constrained",
            "true",
            "--format",
            "json",
            "--limits",
            limits,
        ];
        let o = sb.hpea(&args);
        assert_success(&args, &o);
        serde_json::from_str::<Value>(&stdout(&o)).unwrap()
    };
    let (m_iso, m_custom) = (max("iso-ts-15066-2016"), max(&example()));
    assert_eq!(m_iso["limits"]["name"], "iso-ts-15066-2016");
    assert_eq!(m_custom["limits"]["name"], "example-custom");
    // Annex A closed form v = F / sqrt(mu k): proportional to the force limit.
    let ratio =
        num(&m_custom, "annex_a_max_speed_m_per_s") / num(&m_iso, "annex_a_max_speed_m_per_s");
    assert!((ratio - 100.0 / 140.0).abs() < 1e-9, "{ratio}");
}

#[test]
fn bad_limit_files_are_bad_input_naming_the_field() {
    let sb = Sandbox::new("bad");
    let good = example_text();
    let edit = |from: &str, to: &str| {
        assert!(good.contains(from), "`{from}` not in the example");
        good.replacen(from, to, 1)
    };
    let lower_leg = good.find("[[region]]\nname = \"lower-leg\"").unwrap();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown.toml",
            edit(
                "effective_mass_kg = 40.0",
                "effective_mass_kg = 40.0\nmass_kg = 1.0",
            ),
            vec!["unknown field `mass_kg`", "unknown.toml"],
        ),
        (
            "negative.toml",
            edit(
                "max_quasi_static_force_n = 100.0",
                "max_quasi_static_force_n = -100.0",
            ),
            vec!["region.chest.max_quasi_static_force_n", "-100", "> 0"],
        ),
        (
            "nan.toml",
            edit("effective_mass_kg = 0.6", "effective_mass_kg = nan"),
            vec!["region.hand-and-fingers.effective_mass_kg", "NaN", "finite"],
        ),
        (
            "short.toml",
            good[..lower_leg].to_string(),
            vec!["missing region `lower-leg`"],
        ),
    ];
    for (name, text, needles) in &cases {
        sb.write(name, text);
        let mut with_flag = needles.clone();
        with_flag.push("--limits");
        assert_bad_input_in(&sb, &["impact", "--limits", name], &with_flag);
        assert_bad_input_in(&sb, &["sweep", "--out", "o", "--limits", name], &with_flag);
        assert!(!sb.path("o").exists(), "a rejected sweep wrote its output");
        assert_bad_input_in(
            &sb,
            &[
                "max-speed",
                "--actuator",
                "electric",
                "--body-region",
                "chest",
                "--limits",
                name,
            ],
            &with_flag,
        );
        assert_bad_input_in(&sb, &["report", "--out", "r", "--limits", name], &with_flag);
        assert!(!sb.path("r").exists(), "a rejected report wrote its output");
        // The same file named by a scenario.
        sb.write("scen.toml", &format!("[check]\nlimits = \"{name}\"\n"));
        let mut in_scenario = needles.clone();
        in_scenario.push("check.limits");
        assert_bad_input_in(&sb, &["impact", "scen.toml"], &in_scenario);
    }
    assert_bad_input_in(
        &sb,
        &["impact", "--limits", "missing.toml"],
        &["--limits", "cannot read limit set file", "missing.toml"],
    );
    assert_bad_input_in(
        &sb,
        &["impact", "--limits", "dguv-2025"],
        &["unknown limit set `dguv-2025`", "iso-ts-15066-2016"],
    );
}

#[test]
fn the_report_header_names_the_limit_set() {
    let sb = Sandbox::new("report");
    let args = ["report", "--out", "r", "--limits", &example()];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(sb.path("r/report.json")).unwrap()).unwrap();
    let limits = &report["header"]["limits"];
    assert_eq!(limits["name"], "example-custom", "{limits:#}");
    let sha = limits["sha256"].as_str().unwrap();
    assert_eq!(sha.len(), 64);
    let html = std::fs::read_to_string(sb.path("r/index.html")).unwrap();
    assert!(html.contains("example-custom") && html.contains(sha));
}
