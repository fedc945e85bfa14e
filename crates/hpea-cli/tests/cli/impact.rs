//! End-to-end tests of the `hpea` binary.
//!
//! Every test runs the binary in a fresh temporary directory of its own (the default run
//! writes `hpea-out/` into the working directory), so tests can run in parallel and leave
//! nothing behind in the workspace.

use crate::common::*;
use serde_json::Value;

// ---------------------------------------------------------------------------------------
// Helpers (the shared ones are in tests/cli/common/mod.rs)
// ---------------------------------------------------------------------------------------

/// `hpea impact --format json <args>`, parsed; the run must succeed.
fn impact_json(args: &[&str]) -> Vec<Value> {
    let mut all = vec!["impact", "--format", "json"];
    all.extend_from_slice(args);
    let out = hpea(&all);
    assert_success(&all, &out);
    match serde_json::from_str(&stdout(&out)) {
        Ok(Value::Array(rows)) => rows,
        other => panic!("hpea {all:?}: stdout is not a JSON array: {other:?}"),
    }
}

fn electric_peak(args: &[&str]) -> f64 {
    num(row(&impact_json(args), "electric"), "peak_force_n")
}

/// A scenario file shipped with these tests.
fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The paper scenario shipped with the workspace.
fn paper_scenario() -> String {
    scenario("paper-fig7.toml")
}

// ---------------------------------------------------------------------------------------
// 1. The default run
// ---------------------------------------------------------------------------------------

#[test]
fn default_run_prints_the_table_and_writes_every_file() {
    let sb = Sandbox::new("default");
    let out = sb.hpea(&[]);
    assert_success(&[], &out);
    let text = stdout(&out);

    let header = text
        .lines()
        .find(|l| l.starts_with("actuator"))
        .unwrap_or_else(|| panic!("no table header in:\n{text}"));
    assert!(header.contains("peak N"), "{header}");
    assert!(header.trim_end().ends_with("verdict"), "{header}");
    for a in ACTUATORS {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(a))
            .unwrap_or_else(|| panic!("no `{a}` row in:\n{text}"));
        let verdict = line.split_whitespace().last().unwrap();
        assert!(
            ["PASS", "FAIL", "INCONCLUSIVE", "NOT-PERMISSIBLE"].contains(&verdict),
            "`{a}` row does not end with a verdict: {line}"
        );
    }
    for f in ["fig7.svg", "fig7.png", "trace.csv", "results.json"] {
        assert!(
            text.contains(&format!("wrote hpea-out/{f}")),
            "no `wrote` line for {f}:\n{text}"
        );
    }

    let svg = std::fs::read_to_string(sb.path("hpea-out/fig7.svg")).expect("fig7.svg");
    assert!(svg.contains("<svg"), "fig7.svg is not an SVG");
    let png = std::fs::read(sb.path("hpea-out/fig7.png")).expect("fig7.png");
    assert!(
        png.starts_with(b"\x89PNG\r\n\x1a\n"),
        "fig7.png has no PNG signature"
    );

    let trace = std::fs::read_to_string(sb.path("hpea-out/trace.csv")).expect("trace.csv");
    let mut lines = trace.lines();
    let columns: Vec<&str> = lines.next().expect("trace header").split(',').collect();
    assert_eq!(columns[0], "actuator");
    assert!(columns.contains(&"time_s"), "{columns:?}");
    assert!(columns.contains(&"impact_force_n"), "{columns:?}");
    for a in ACTUATORS {
        let rows = trace
            .lines()
            .filter(|l| l.split(',').next() == Some(a))
            .count();
        assert!(rows > 100, "trace.csv has {rows} rows for {a}");
    }
    assert!(lines.all(|l| l.split(',').count() == columns.len()));

    let results = std::fs::read_to_string(sb.path("hpea-out/results.json")).expect("results");
    let results: Vec<Value> = serde_json::from_str(&results).expect("results.json parses");
    assert_eq!(results.len(), 3);
    for (r, a) in results.iter().zip(ACTUATORS) {
        assert!(r.is_object());
        assert_eq!(r["actuator"], a);
    }
}

// ---------------------------------------------------------------------------------------
// 2. `hpea impact --format json`
// ---------------------------------------------------------------------------------------

#[test]
fn json_has_one_object_per_actuator_with_every_field() {
    let rows = impact_json(&[]);
    assert_eq!(rows.len(), 3);
    for (r, a) in rows.iter().zip(ACTUATORS) {
        assert_eq!(r["actuator"], a);
        for key in [
            "speed_m_per_s",
            "contact_distance_m",
            "observed_s",
            "assessed_force_n",
            "peak_force_n",
            "time_of_peak_s",
            "first_contact_peak_force_n",
            "max_body_deflection_m",
        ] {
            num(r, key);
        }
        assert!(r["contact_lost"].is_boolean(), "{a}: {r:#}");
        assert!(r["settled"].is_boolean(), "{a}: {r:#}");
        assert_eq!(r["observation"], "settled", "{a}");
        assert!(
            r.get("air_stiffness_n_per_m").is_some(),
            "{a}: no air_stiffness_n_per_m"
        );
        let iso = &r["iso15066"];
        assert_eq!(iso["body_region"], "skull-and-forehead", "{a}");
        assert_eq!(iso["contact_type"], "quasi-static", "{a}");
        for key in ["limit_n", "margin_n"] {
            assert!(iso.get(key).is_some(), "{a}: no iso15066.{key}");
        }
        assert!(iso["verdict"].is_string(), "{a}: {iso:#}");
    }
}

#[test]
fn json_reproduces_the_paper_fig7_results() {
    let rows = impact_json(&[]);
    let e = row(&rows, "electric");
    let peak = num(e, "peak_force_n");
    assert!(
        (peak - 63.1).abs() <= 0.015 * 63.1,
        "electric peak {peak} N, paper 63.1 N"
    );
    assert_eq!(e["contact_lost"], false);
    assert!(e["air_stiffness_n_per_m"].is_null(), "{e:#}");
    assert_eq!(num(e, "speed_m_per_s"), 0.25);
    assert_eq!(num(e, "contact_distance_m"), 0.7);

    let iso = &e["iso15066"];
    assert_eq!(iso["verdict"], "PASS");
    assert_eq!(num(iso, "limit_n"), 130.0);
    let margin = num(iso, "margin_n");
    assert!(
        (margin - (130.0 - peak)).abs() < 1e-9,
        "margin {margin} != 130 - {peak}"
    );

    for a in ["pneumatic", "hybrid"] {
        let r = row(&rows, a);
        assert_eq!(r["contact_lost"], true, "{a}");
        assert_eq!(num(r, "air_stiffness_n_per_m"), 490.0, "{a}");
    }
}

// ---------------------------------------------------------------------------------------
// 3. Flags override the paper's values
// ---------------------------------------------------------------------------------------

#[test]
fn lower_speed_gives_a_lower_electric_peak() {
    let slow = electric_peak(&["--speed", "0.1"]);
    let paper = electric_peak(&["--speed", "0.25"]);
    assert!(slow < paper, "0.1 m/s: {slow} N, 0.25 m/s: {paper} N");
}

#[test]
fn contact_distance_flag_is_used() {
    let rows = impact_json(&["--contact-distance", "0.5"]);
    for r in &rows {
        assert_eq!(num(r, "contact_distance_m"), 0.5, "{r:#}");
    }
    let at_07 = electric_peak(&[]);
    assert_ne!(num(row(&rows, "electric"), "peak_force_n"), at_07);
}

#[test]
fn payload_raises_the_electric_peak() {
    let loaded = electric_peak(&["--payload-kg", "1.4", "--payload-distance", "0.7"]);
    let empty = electric_peak(&[]);
    assert!(loaded > empty, "with payload {loaded} N, without {empty} N");
}

#[test]
fn window_flag_adds_a_fixed_window_run_but_the_verdict_is_on_the_settled_run() {
    for r in impact_json(&["--window", "0.05"]) {
        let w = &r["window"];
        assert_eq!(num(w, "window_s"), 0.05, "{r:#}");
        assert!(num(w, "time_of_peak_s") <= 0.05 + 1e-12, "{r:#}");
        // The verdict's run is observed until settled, never cut at the window.
        assert_eq!(r["observation"], "settled", "{r:#}");
        assert!(num(&r, "peak_force_n") >= num(w, "peak_force_n"), "{r:#}");
    }
}

/// Issue 9: `--actuator hybrid --speed 0.5 --contact-distance 0.5` was PASS at 120.6 N
/// over the 0.1 s window and FAIL at 143.3 N over 0.2 s; the window no longer decides.
#[test]
fn a_pass_does_not_depend_on_the_window() {
    let base = [
        "--actuator",
        "hybrid",
        "--speed",
        "0.5",
        "--contact-distance",
        "0.5",
    ];
    let mut verdicts = Vec::new();
    for w in [None, Some("0.1"), Some("0.2"), Some("1.0")] {
        let mut args = base.to_vec();
        if let Some(w) = w {
            args.extend_from_slice(&["--window", w]);
        }
        let r = &impact_json(&args)[0];
        verdicts.push(r["iso15066"]["verdict"].as_str().unwrap().to_string());
        assert!(num(r, "peak_force_n") > 143.0, "{r:#}");
    }
    assert!(verdicts.iter().all(|v| v == "FAIL"), "{verdicts:?}");
}

#[test]
fn actuator_flag_selects_one_actuator() {
    let rows = impact_json(&["--actuator", "hybrid"]);
    assert_eq!(rows.len(), 1, "{rows:#?}");
    assert_eq!(rows[0]["actuator"], "hybrid");
}

#[test]
fn impact_point_air_stiffness_is_about_41_n_per_m() {
    let rows = impact_json(&["--air-stiffness", "impact-point"]);
    for a in ["pneumatic", "hybrid"] {
        let r = row(&rows, a);
        let k = num(r, "air_stiffness_n_per_m");
        assert!((k - 41.4).abs() < 0.1, "{a}: K_air = {k} N/m");
        assert_eq!(r["air_stiffness_model"], "impact-point", "{a}");
    }
    assert!(row(&rows, "electric")["air_stiffness_n_per_m"].is_null());
}

#[test]
fn csv_format_prints_a_header_and_one_row_per_actuator() {
    let args = ["impact", "--format", "csv"];
    let out = hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], "actuator");
    assert!(header.contains(&"peak_force_n"), "{header:?}");
    assert!(header.contains(&"iso15066_verdict"), "{header:?}");
    for (line, a) in lines[1..].iter().zip(ACTUATORS) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[0], a, "{line}");
        assert_eq!(fields.len(), header.len(), "{line}");
    }
}

// ---------------------------------------------------------------------------------------
// 4. Scenario files
// ---------------------------------------------------------------------------------------

#[test]
fn shipped_paper_scenario_gives_the_built_in_results() {
    let from_file = impact_json(&[&paper_scenario()]);
    let built_in = impact_json(&[]);
    assert_eq!(from_file, built_in);
}

#[test]
fn scenario_speed_is_honoured() {
    let rows = impact_json(&[&data("speed-0.15.toml")]);
    assert_eq!(rows.len(), 3);
    for r in &rows {
        assert_eq!(num(r, "speed_m_per_s"), 0.15, "{r:#}");
        assert_eq!(r["scenario"], "slow-approach");
    }
    // The scenario only changes the speed: same numbers as the flag.
    let by_flag = impact_json(&["--speed", "0.15"]);
    for (file, flag) in rows.iter().zip(&by_flag) {
        assert_eq!(file["peak_force_n"], flag["peak_force_n"]);
    }
    assert_ne!(
        num(row(&rows, "electric"), "peak_force_n"),
        electric_peak(&[])
    );
}

#[test]
fn flags_override_the_scenario() {
    let scenario = data("speed-0.15.toml");
    let rows = impact_json(&[&scenario, "--speed", "0.2"]);
    for r in &rows {
        assert_eq!(num(r, "speed_m_per_s"), 0.2, "{r:#}");
    }
    assert_eq!(
        num(row(&rows, "electric"), "peak_force_n"),
        electric_peak(&["--speed", "0.2"])
    );
}

// ---------------------------------------------------------------------------------------
// 5. Bad input: exit status 2, no result, one clear message
// ---------------------------------------------------------------------------------------

#[test]
fn negative_speed_is_rejected() {
    assert_bad_input(
        &["impact", "--speed", "-0.1"],
        &["simulation.speed_m_per_s", "-0.1"],
    );
}

#[test]
fn zero_dt_is_rejected() {
    assert_bad_input(
        &["impact", "--dt", "0"],
        &["simulation.dt_s", ": 0 ", "> 0"],
    );
}

#[test]
fn dt_larger_than_the_controller_period_is_rejected() {
    assert_bad_input(
        &["impact", "--dt", "0.01"],
        &["simulation.dt_s", "0.01", "controller_period_s"],
    );
}

#[test]
fn zero_window_is_rejected() {
    assert_bad_input(
        &["impact", "--window", "0"],
        &["simulation.window_s", ": 0 ", "[1e-6, 60]"],
    );
}

#[test]
fn negative_window_is_rejected() {
    assert_bad_input(
        &["impact", "--window", "-1"],
        &["simulation.window_s", "-1"],
    );
}

#[test]
fn nan_speed_is_rejected() {
    assert_bad_input(
        &["impact", "--speed", "NaN"],
        &["simulation.speed_m_per_s", "NaN", "finite"],
    );
}

#[test]
fn infinite_speed_is_rejected() {
    assert_bad_input(
        &["impact", "--speed", "inf"],
        &["simulation.speed_m_per_s", "inf", "finite"],
    );
}

#[test]
fn zero_contact_distance_is_rejected() {
    assert_bad_input(
        &["impact", "--contact-distance", "0"],
        &["simulation.contact_distance_m", ": 0 ", "[0.001, 10]"],
    );
}

#[test]
fn negative_payload_is_rejected() {
    assert_bad_input(
        &["impact", "--payload-kg", "-1"],
        &["payload.mass_kg", "-1"],
    );
}

#[test]
fn unknown_actuator_is_rejected_by_clap() {
    assert_bad_input(
        &["impact", "--actuator", "steam"],
        &["steam", "--actuator", "electric, pneumatic, hybrid"],
    );
}

#[test]
fn scenario_with_an_unknown_field_is_rejected() {
    assert_bad_input(
        &["impact", &data("unknown-field.toml")],
        &[
            "unknown-field.toml",
            "unknown field",
            "speed_m_per_sec",
            "line 3",
        ],
    );
}

#[test]
fn scenario_with_a_negative_stiffness_is_rejected() {
    assert_bad_input(
        &["impact", &data("negative-head-stiffness.toml")],
        &["contact.body_stiffness_n_per_m", "-5", "> 0"],
    );
}

#[test]
fn missing_scenario_file_is_rejected() {
    assert_bad_input(
        &["impact", "no-such-scenario.toml"],
        &["cannot read scenario file", "no-such-scenario.toml"],
    );
}

#[test]
fn scenario_that_is_not_toml_is_rejected() {
    assert_bad_input(
        &["impact", &data("not-toml.toml")],
        &["not-toml.toml", "TOML parse error", "line 1"],
    );
}

#[test]
fn unknown_body_region_lists_the_allowed_names() {
    assert_bad_input(
        &["impact", "--body-region", "knee"],
        &[
            "--body-region",
            "knee",
            "allowed",
            "skull-and-forehead",
            "thigh-and-knee",
            "hand-and-fingers",
        ],
    );
}

#[test]
fn unknown_contact_type_lists_the_allowed_names() {
    assert_bad_input(
        &["impact", "--contact-type", "sideways"],
        &["--contact-type", "sideways", "quasi-static", "transient"],
    );
}

#[test]
fn piston_heavier_than_the_arm_is_an_error_not_a_panic() {
    assert_bad_input(
        &["impact", &data("heavy-piston.toml")],
        &["pneumatic.piston_equivalent_mass_kg", "5", "M_r"],
    );
}

/// An unsupported plot extension is an output error: exit status 1 (main.rs: "an output
/// file that could not be written"), a message naming the file and the allowed
/// extensions, and no file written under that name.
#[test]
fn unsupported_plot_extension_is_rejected_before_anything_runs() {
    let sb = Sandbox::new("gif");
    let out = sb.hpea(&[
        "impact", "--format", "json", "--trace", "t.csv", "--plot", "out.gif",
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "stderr:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for needle in ["--plot", "out.gif", ".svg", ".png"] {
        assert!(err.contains(needle), "should mention `{needle}`:\n{err}");
    }
    assert!(
        out.stdout.is_empty(),
        "a failed command printed a result:\n{}",
        stdout(&out)
    );
    assert!(
        !sb.path("t.csv").exists(),
        "a failed command wrote its trace"
    );
    assert!(!sb.path("out.gif").exists());
}

#[test]
fn unsupported_trace_extension_is_rejected() {
    let sb = Sandbox::new("trace-ext");
    let out = sb.hpea(&["impact", "--trace", "t.json"]);
    assert_eq!(out.status.code(), Some(2), "stderr:\n{}", stderr(&out));
    assert!(stderr(&out).contains("--trace"));
    assert!(out.stdout.is_empty());
}

// ---------------------------------------------------------------------------------------
// 6. ISO/TS 15066 contact type
// ---------------------------------------------------------------------------------------

#[test]
fn transient_head_contact_is_not_permissible() {
    let rows = impact_json(&["--contact-type", "transient"]);
    assert_eq!(rows.len(), 3);
    for r in &rows {
        let iso = &r["iso15066"];
        assert_eq!(iso["body_region"], "skull-and-forehead", "{r:#}");
        assert_eq!(iso["contact_type"], "transient", "{r:#}");
        assert_eq!(iso["verdict"], "NOT-PERMISSIBLE", "{r:#}");
        assert!(iso["limit_n"].is_null(), "{r:#}");
        assert!(iso["margin_n"].is_null(), "{r:#}");
    }
}

// ---------------------------------------------------------------------------------------
// 7. `hpea validate`
// ---------------------------------------------------------------------------------------

#[test]
fn validate_passes_and_prints_a_summary() {
    let out = hpea(&["validate"]);
    assert_success(&["validate"], &out);
    let text = stdout(&out);
    let summary = text
        .lines()
        .find(|l| l.contains(" cases: "))
        .unwrap_or_else(|| panic!("no summary line in:\n{text}"));
    assert!(summary.contains("0 failed"), "{summary}");
}

#[test]
fn validate_json_has_no_failure() {
    let args = ["validate", "--format", "json"];
    let out = hpea(&args);
    assert_success(&args, &out);
    let cases: Vec<Value> = serde_json::from_str(&stdout(&out)).expect("JSON array");
    assert!(!cases.is_empty());
    for c in &cases {
        let status = c["status"].as_str().unwrap_or_default();
        assert!(
            ["PASS", "FAIL", "INFO"].contains(&status),
            "bad status: {c:#}"
        );
        assert_ne!(status, "FAIL", "{c:#}");
    }
}

// ---------------------------------------------------------------------------------------
// 8. Trace and plot files
// ---------------------------------------------------------------------------------------

#[test]
fn trace_and_plot_flags_write_both_files() {
    let sb = Sandbox::new("trace-plot");
    let args = ["impact", "--trace", "t.csv", "--plot", "p.svg"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    assert!(text.contains("wrote t.csv"), "{text}");
    assert!(text.contains("wrote p.svg"), "{text}");

    let trace = std::fs::read_to_string(sb.path("t.csv")).expect("t.csv written");
    let header = trace.lines().next().unwrap_or_default();
    assert!(header.starts_with("actuator,time_s,"), "{header}");
    assert!(header.contains("impact_force_n"), "{header}");
    for a in ACTUATORS {
        assert!(
            trace.lines().any(|l| l.starts_with(&format!("{a},"))),
            "no {a} rows in t.csv"
        );
    }

    let svg = std::fs::read_to_string(sb.path("p.svg")).expect("p.svg written");
    assert!(svg.contains("<svg"));
    assert!(
        svg.contains("impact force"),
        "no impact-force axis in p.svg"
    );
}

// ---------------------------------------------------------------------------------------
// 9. Determinism
// ---------------------------------------------------------------------------------------

#[test]
fn json_output_is_deterministic() {
    let args = ["impact", "--format", "json"];
    let first = hpea(&args);
    let second = hpea(&args);
    assert_success(&args, &first);
    assert_success(&args, &second);
    assert!(!first.stdout.is_empty());
    assert!(
        first.stdout == second.stdout,
        "two runs differ:\n{}\n---\n{}",
        stdout(&first),
        stdout(&second)
    );
}
