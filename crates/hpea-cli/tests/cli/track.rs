//! End-to-end tests of `hpea track` and `hpea identify-valves`: the full simulated HPEA
//! (plant, controller, inverse valve models, payload estimator) in closed loop.
//!
//! Every test runs the binary in a fresh temporary directory of its own, so tests can run
//! in parallel and leave nothing behind in the workspace.
//!
//! Identifying the inverse valve models takes a noticeable fraction of a second per run, so
//! they are identified once per test process ([`valve_models`]) and passed to most runs
//! with `--valve-models`. The runs that must identify on the fly (the determinism check and
//! the explicit-switching plant) say so.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use crate::common::*;
use serde_json::Value;

// ---------------------------------------------------------------------------------------
// Helpers (the shared ones are in tests/common/mod.rs)
// ---------------------------------------------------------------------------------------

/// The inverse valve models of the paper's plant, identified once per test process with
/// `hpea identify-valves --out` into Cargo's temporary directory for integration tests
/// (`target/tmp`). The file is named after the process id, so concurrent test runs (of
/// possibly different builds) never share one; files left by runs more than an hour old
/// are removed first, so they do not pile up.
fn valve_models() -> &'static Path {
    static MODELS: OnceLock<PathBuf> = OnceLock::new();
    MODELS.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hpea-track-test");
        std::fs::create_dir_all(&dir).expect("create the valve models directory");
        remove_stale_models(&dir);
        let file = dir.join(format!("valves-{}.json", std::process::id()));
        let file_arg = file.to_str().expect("temporary path is UTF-8");
        let args = ["identify-valves", "--out", file_arg];
        let out = Command::new(env!("CARGO_BIN_EXE_hpea"))
            .args(args)
            .current_dir(&dir)
            .output()
            .expect("run hpea identify-valves");
        assert_success(&args, &out);
        assert!(file.is_file(), "identify-valves did not write {file_arg}");
        file
    })
}

/// Removes `valves-*.json` files in `dir` last written more than an hour ago.
fn remove_stale_models(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let stale = entry
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age.as_secs() > 3600);
        if name.starts_with("valves-") && name.ends_with(".json") && stale {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

fn valve_models_arg() -> &'static str {
    valve_models().to_str().expect("temporary path is UTF-8")
}

/// Parses stdout as exactly one JSON object.
fn json_object(args: &[&str], out: &Output) -> Value {
    match serde_json::from_str::<Value>(&stdout(out)) {
        Ok(v @ Value::Object(_)) => v,
        other => panic!("hpea {args:?}: stdout is not one JSON object: {other:?}"),
    }
}

/// `hpea track --format json --valve-models <shared models> <args>` in a fresh directory,
/// parsed; the run must succeed.
fn track_json(args: &[&str]) -> Value {
    let mut all = vec![
        "track",
        "--format",
        "json",
        "--valve-models",
        valve_models_arg(),
    ];
    all.extend_from_slice(args);
    let out = Sandbox::new("track").hpea(&all);
    assert_success(&all, &out);
    json_object(&all, &out)
}

/// The metrics every tracking result reports as numbers.
const METRICS: [&str; 6] = [
    "rmse_deg",
    "max_abs_error_deg",
    "max_pressure_error_pa",
    "pressure_rmse_pa",
    "motor_torque_rms_nm",
    "pneumatic_torque_rms_nm",
];

/// Every metric is present, a finite number and not negative.
fn assert_finite_metrics(r: &Value) {
    for key in METRICS {
        let v = num(r, key);
        assert!(v.is_finite() && v >= 0.0, "`{key}` = {v} in {r:#}");
    }
    let rmse = num(r, "rmse_deg");
    let max = num(r, "max_abs_error_deg");
    assert!(rmse <= max, "RMSE {rmse} above MaxAE {max}: {r:#}");
}

/// `hpea track --trajectory sine-1hz --valve-models <shared> <extra>`, which must be
/// rejected as bad input.
fn assert_bad_track(extra: &[&str], needles: &[&str]) -> String {
    let mut args = vec![
        "track",
        "--trajectory",
        "sine-1hz",
        "--valve-models",
        valve_models_arg(),
    ];
    args.extend_from_slice(extra);
    assert_bad_input(&args, needles)
}

/// A scenario file `name` with `text` in a fresh directory must be rejected by `hpea track`.
fn assert_bad_scenario(name: &str, text: &str, needles: &[&str]) -> String {
    let sb = Sandbox::new("bad-scenario");
    sb.write(name, text);
    let args = [
        "track",
        name,
        "--trajectory",
        "sine-1hz",
        "--valve-models",
        valve_models_arg(),
    ];
    let mut all = vec![name];
    all.extend_from_slice(needles);
    assert_bad_input_in(&sb, &args, &all)
}

/// The shared valve models file as JSON.
fn valve_models_value() -> Value {
    let text = std::fs::read_to_string(valve_models()).expect("read the valve models file");
    serde_json::from_str(&text).expect("the valve models file is JSON")
}

// ---------------------------------------------------------------------------------------
// 1. `hpea track --format json`
// ---------------------------------------------------------------------------------------

#[test]
fn json_summary_has_every_metric_and_defaults_to_hybrid() {
    let r = track_json(&["--trajectory", "multicycloidal-fast"]);
    assert_eq!(r["trajectory"], "multicycloidal-fast", "{r:#}");
    assert_eq!(r["actuator"], "hybrid", "default actuator: {r:#}");
    assert_eq!(r["estimator"], false, "{r:#}");
    assert_eq!(r["valve_switching"], "averaged", "{r:#}");
    assert!(r["payload_estimate"].is_null(), "{r:#}");
    assert_finite_metrics(&r);
    // The multicycloidal trajectory has dwells, so a steady-state error is reported.
    let sse = num(&r, "steady_state_error_deg");
    assert!(sse.is_finite() && sse >= 0.0, "{r:#}");
    // The default duration is the trajectory's (Table 5 no. 3: 6.5 s).
    assert_eq!(num(&r, "duration_s"), 6.5, "{r:#}");
    let rmse = num(&r, "rmse_deg");
    assert!(rmse < 0.1, "hybrid multicycloidal-fast RMSE {rmse} deg");
}

// ---------------------------------------------------------------------------------------
// 2-4. Hybrid against pneumatic, steady state
// ---------------------------------------------------------------------------------------

#[test]
fn hybrid_tracks_the_slow_sine_at_least_twice_as_well_as_pneumatic() {
    let hybrid = track_json(&["--trajectory", "sine-0.5hz", "--actuator", "hybrid"]);
    let pneumatic = track_json(&["--trajectory", "sine-0.5hz", "--actuator", "pneumatic"]);
    assert_eq!(hybrid["actuator"], "hybrid");
    assert_eq!(pneumatic["actuator"], "pneumatic");
    let (h, p) = (num(&hybrid, "rmse_deg"), num(&pneumatic, "rmse_deg"));
    assert!(
        h < 0.5 * p,
        "sine-0.5hz: hybrid RMSE {h} deg is not below half the pneumatic {p} deg"
    );
}

#[test]
fn pneumatic_actuator_uses_no_motor_torque() {
    let r = track_json(&["--trajectory", "sine-0.5hz", "--actuator", "pneumatic"]);
    assert_eq!(r["actuator"], "pneumatic", "{r:#}");
    assert_finite_metrics(&r);
    assert_eq!(num(&r, "motor_torque_rms_nm"), 0.0, "{r:#}");
    assert!(num(&r, "pneumatic_torque_rms_nm") > 0.0, "{r:#}");
}

#[test]
fn slow_step_steady_state_error_is_within_two_encoder_counts() {
    let r = track_json(&["--trajectory", "multicycloidal-slow-step"]);
    assert_eq!(r["actuator"], "hybrid", "{r:#}");
    assert_finite_metrics(&r);
    // One encoder count is 360 / 80000 = 0.0045 deg.
    let sse = num(&r, "steady_state_error_deg");
    assert!(sse <= 0.009, "steady-state error {sse} deg");
}

// ---------------------------------------------------------------------------------------
// 5. Payload estimator (Table 6)
// ---------------------------------------------------------------------------------------

#[test]
fn estimator_recovers_a_lighter_payload_and_improves_tracking() {
    let base = [
        "--trajectory",
        "multicycloidal-fast",
        "--payload-inertia-change",
        "-0.53",
    ];
    let on = track_json(&[&base[..], &["--estimator", "on"]].concat());
    let off = track_json(&[&base[..], &["--estimator", "off"]].concat());
    assert_eq!(on["estimator"], true, "{on:#}");
    assert_eq!(off["estimator"], false, "{off:#}");
    assert_eq!(num(&on, "payload_inertia_change"), -0.53, "{on:#}");
    assert_finite_metrics(&on);
    assert_finite_metrics(&off);
    assert!(off["payload_estimate"].is_null(), "{off:#}");

    let (with, without) = (num(&on, "rmse_deg"), num(&off, "rmse_deg"));
    assert!(
        with < without,
        "RMSE with the estimator {with} deg, without {without} deg"
    );

    let e = &on["payload_estimate"];
    assert!(e.is_object(), "no payload_estimate object: {on:#}");
    assert_eq!(e["accepted"], true, "{e:#}");
    let m = num(e, "raw_payload_mass_kg");
    let truth = 1.4 * 0.47;
    assert!(
        (m - truth).abs() <= 0.15 * truth,
        "raw payload mass {m} kg, true {truth} kg"
    );
}

// ---------------------------------------------------------------------------------------
// 6. CSV and table formats
// ---------------------------------------------------------------------------------------

#[test]
fn csv_format_prints_a_header_and_one_row() {
    let args = [
        "track",
        "--trajectory",
        "sine-1hz",
        "--format",
        "csv",
        "--valve-models",
        valve_models_arg(),
    ];
    let out = Sandbox::new("csv").hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "want a header and one row:\n{text}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let row: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(header.len(), row.len(), "{text}");
    for col in ["trajectory", "actuator", "rmse_deg", "motor_torque_rms_nm"] {
        assert!(header.contains(&col), "no `{col}` column: {header:?}");
    }
    let field = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(field("trajectory"), "sine-1hz");
    assert_eq!(field("actuator"), "hybrid");
    let rmse: f64 = field("rmse_deg").parse().expect("rmse_deg is a number");
    assert!(rmse.is_finite() && rmse > 0.0, "{text}");
}

#[test]
fn table_format_prints_the_rmse() {
    let args = [
        "track",
        "--trajectory",
        "sine-1hz",
        "--valve-models",
        valve_models_arg(),
    ];
    let out = Sandbox::new("table").hpea(&args);
    assert_success(&args, &out);
    let text = stdout(&out);
    let line = text
        .lines()
        .find(|l| l.starts_with("RMSE"))
        .unwrap_or_else(|| panic!("no RMSE line in:\n{text}"));
    assert!(line.contains("deg"), "{line}");
    assert!(text.contains("sine-1hz"), "{text}");
}

// ---------------------------------------------------------------------------------------
// 7. Trace and plot files
// ---------------------------------------------------------------------------------------

#[test]
fn trace_csv_and_png_plot_are_written() {
    let sb = Sandbox::new("trace-png");
    let args = [
        "track",
        "--trajectory",
        "multicycloidal-fast",
        "--format",
        "json",
        "--trace",
        "t.csv",
        "--plot",
        "p.png",
        "--valve-models",
        valve_models_arg(),
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let r = json_object(&args, &out);

    let trace = std::fs::read_to_string(sb.path("t.csv")).expect("t.csv written");
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().expect("trace header").split(',').collect();
    assert_eq!(header[0], "time_s", "{header:?}");
    for col in ["time_s", "desired_angle_rad", "sensed_angle_rad", "p1_pa"] {
        assert!(header.contains(&col), "no `{col}` column: {header:?}");
    }
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse::<f64>().expect("trace fields are numbers"))
                .collect()
        })
        .collect();
    // One row per 1 ms controller sample over the tracked duration.
    let expected = (num(&r, "duration_s") / 1e-3).round() as usize;
    assert_eq!(rows.len(), expected, "trace rows");
    for row in &rows {
        assert_eq!(row.len(), header.len());
        assert!(row.iter().all(|x| x.is_finite()), "{row:?}");
    }
    assert!(
        rows.windows(2).all(|w| w[1][0] > w[0][0]),
        "time_s is not increasing"
    );

    let png = std::fs::read(sb.path("p.png")).expect("p.png written");
    assert!(
        png.starts_with(b"\x89PNG\r\n\x1a\n"),
        "p.png has no PNG signature"
    );
}

#[test]
fn svg_plot_shows_the_pressures() {
    let sb = Sandbox::new("svg");
    let args = [
        "track",
        "--trajectory",
        "sine-1hz",
        "--plot",
        "p.svg",
        "--valve-models",
        valve_models_arg(),
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let svg = std::fs::read_to_string(sb.path("p.svg")).expect("p.svg written");
    assert!(svg.contains("<svg"), "p.svg is not an SVG");
    assert!(svg.contains("pressure"), "no pressure panel in p.svg");
}

// ---------------------------------------------------------------------------------------
// 8. `hpea identify-valves` and the valve models file
// ---------------------------------------------------------------------------------------

#[test]
fn identify_valves_json_lists_two_well_fitted_models_and_writes_a_loadable_file() {
    let sb = Sandbox::new("identify");
    let args = ["identify-valves", "--format", "json", "--out", "m.json"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let models: Vec<Value> = match serde_json::from_str(&stdout(&out)) {
        Ok(Value::Array(rows)) => rows,
        other => panic!("stdout is not a JSON array: {other:?}"),
    };
    assert_eq!(models.len(), 2, "{models:#?}");
    for (m, group) in models.iter().zip([1, 2]) {
        assert_eq!(m["chamber_group"], group, "{m:#}");
        let rmse = num(m, "fit_rmse_percent");
        assert!((0.0..10.0).contains(&rmse), "{m:#}");
        let samples = m["samples"].as_u64().expect("samples is an integer");
        assert!(samples > 1000, "CG{group}: {samples} samples");
        let c = m["coefficients"].as_array().expect("coefficients array");
        assert_eq!(c.len(), 32, "CG{group}: {} coefficients", c.len());
        assert!(
            c.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)),
            "CG{group}: a coefficient is not a finite number: {c:?}"
        );
    }

    // The file is loadable, and identification is deterministic across processes.
    let written = std::fs::read(sb.path("m.json")).expect("m.json written");
    let shared = std::fs::read(valve_models()).expect("shared models file");
    assert!(
        written == shared,
        "two identifications of the same plant wrote different files"
    );
    let track = [
        "track",
        "--trajectory",
        "sine-1hz",
        "--duration",
        "1",
        "--format",
        "json",
        "--valve-models",
        "m.json",
    ];
    let out = sb.hpea(&track);
    assert_success(&track, &out);
    let r = json_object(&track, &out);
    assert_finite_metrics(&r);
    // The fit errors reported by track are those of the file.
    for (i, m) in models.iter().enumerate() {
        assert_eq!(
            r["valve_fit_rmse_percent"][i].as_f64(),
            m["fit_rmse_percent"].as_f64(),
            "{r:#}"
        );
    }
}

/// The one `hpea track` run of the suite that identifies the valves on the fly.
#[test]
fn valve_models_file_reproduces_on_the_fly_identification() {
    let base = [
        "track",
        "--trajectory",
        "multicycloidal-fast",
        "--format",
        "json",
    ];
    let sb = Sandbox::new("determinism");
    let fly = sb.hpea(&base);
    assert_success(&base, &fly);
    let from_file_args = [&base[..], &["--valve-models", valve_models_arg()]].concat();
    let from_file = sb.hpea(&from_file_args);
    assert_success(&from_file_args, &from_file);
    assert!(!fly.stdout.is_empty());
    assert!(
        fly.stdout == from_file.stdout,
        "identified on the fly:\n{}\n---\nloaded from the file:\n{}",
        stdout(&fly),
        stdout(&from_file)
    );
}

// ---------------------------------------------------------------------------------------
// 9. Bad input: exit status 2, no result, one clear message
// ---------------------------------------------------------------------------------------

#[test]
fn unknown_trajectory_lists_the_four_names() {
    assert_bad_input(
        &[
            "track",
            "--trajectory",
            "square",
            "--valve-models",
            valve_models_arg(),
        ],
        &[
            "square",
            "--trajectory",
            "sine-0.5hz",
            "sine-1hz",
            "multicycloidal-fast",
            "multicycloidal-slow-step",
        ],
    );
}

#[test]
fn zero_duration_is_rejected() {
    assert_bad_track(&["--duration", "0"], &["duration_s", ": 0 ", "(0, 3600]"]);
}

#[test]
fn negative_duration_is_rejected() {
    assert_bad_track(&["--duration", "-1"], &["duration_s", "-1"]);
}

#[test]
fn nan_duration_is_rejected() {
    assert_bad_track(&["--duration", "NaN"], &["duration_s", "NaN"]);
}

#[test]
fn payload_inertia_change_of_minus_one_is_rejected() {
    assert_bad_track(
        &["--payload-inertia-change", "-1"],
        &["payload_inertia_change", "-1", "(-1, 10]"],
    );
}

#[test]
fn infinite_payload_inertia_change_is_rejected() {
    assert_bad_track(
        &["--payload-inertia-change", "inf"],
        &["payload_inertia_change", "inf"],
    );
}

#[test]
fn electric_actuator_is_not_allowed_for_track() {
    assert_bad_track(
        &["--actuator", "electric"],
        &["electric", "--actuator", "pneumatic", "hybrid"],
    );
}

#[test]
fn missing_valve_models_file_is_rejected() {
    assert_bad_input(
        &[
            "track",
            "--trajectory",
            "sine-1hz",
            "--valve-models",
            "missing.json",
        ],
        &["--valve-models", "missing.json", "cannot read"],
    );
}

#[test]
fn valve_models_file_with_invalid_json_is_rejected() {
    let sb = Sandbox::new("bad-json");
    sb.write("bad.json", "{ \"cg1\": [1, 2,");
    assert_bad_input_in(
        &sb,
        &[
            "track",
            "--trajectory",
            "sine-1hz",
            "--valve-models",
            "bad.json",
        ],
        &["--valve-models", "bad.json"],
    );
}

#[test]
fn valve_models_file_with_a_missing_coefficient_is_rejected() {
    let mut models = valve_models_value();
    let c = models["cg2"]["coefficients"]
        .as_array_mut()
        .expect("cg2.coefficients is an array");
    assert_eq!(c.len(), 32);
    c.pop();
    let sb = Sandbox::new("short-coefficients");
    sb.write(
        "short.json",
        &serde_json::to_string_pretty(&models).unwrap(),
    );
    assert_bad_input_in(
        &sb,
        &[
            "track",
            "--trajectory",
            "sine-1hz",
            "--valve-models",
            "short.json",
        ],
        &["--valve-models", "short.json", "31 coefficients", "32"],
    );
}

#[test]
fn pwm_period_not_a_multiple_of_the_plant_step_is_rejected() {
    assert_bad_scenario(
        "pwm.toml",
        "[plant.valves]\npwm_period_s = 0.0000123\n",
        &["pwm_period_s", "0.0000123", "integration.dt_s"],
    );
}

#[test]
fn negative_base_inertia_is_rejected() {
    assert_bad_scenario(
        "inertia.toml",
        "[plant.mechanics]\nbase_inertia_kg_m2 = -1.0\n",
        &["mechanics.base_inertia_kg_m2", "-1", "> 0"],
    );
}

#[test]
fn negative_position_gain_is_rejected() {
    assert_bad_scenario(
        "gain.toml",
        "[controller]\nposition_gain_nm_per_rad = -5.0\n",
        &["controller.position_gain_nm_per_rad", "-5", ">= 0"],
    );
}

#[test]
fn unknown_plant_field_is_rejected() {
    assert_bad_scenario(
        "unknown.toml",
        "[plant]\nbase_inertia = 0.087\n",
        &["unknown field `base_inertia`", "line 2"],
    );
}

#[test]
fn unsupported_plot_extension_is_rejected_and_nothing_is_written() {
    let sb = Sandbox::new("gif");
    assert_bad_input_in(
        &sb,
        &[
            "track",
            "--trajectory",
            "sine-1hz",
            "--trace",
            "t.csv",
            "--plot",
            "x.gif",
            "--valve-models",
            valve_models_arg(),
        ],
        &["--plot", "x.gif", ".svg", ".png"],
    );
    assert!(!sb.path("x.gif").exists(), "x.gif was written");
    assert!(!sb.path("t.csv").exists(), "a rejected run wrote its trace");
}

// ---------------------------------------------------------------------------------------
// 10. Explicit valve switching
// ---------------------------------------------------------------------------------------

/// The explicit-switching plant differs from the averaged one, so its valves are
/// identified on the fly (no `--valve-models`); this run takes a second or two.
#[test]
fn explicit_valve_switching_runs_and_reports_finite_metrics() {
    let args = [
        "track",
        "--trajectory",
        "sine-1hz",
        "--valve-switching",
        "explicit",
        "--duration",
        "1",
        "--format",
        "json",
    ];
    let out = Sandbox::new("explicit").hpea(&args);
    assert_success(&args, &out);
    let r = json_object(&args, &out);
    assert_eq!(r["valve_switching"], "explicit", "{r:#}");
    assert_eq!(num(&r, "duration_s"), 1.0, "{r:#}");
    assert_finite_metrics(&r);
    for fit in r["valve_fit_rmse_percent"].as_array().expect("fit array") {
        let fit = fit.as_f64().expect("fit RMSE is a number");
        assert!(fit.is_finite() && fit < 10.0, "{r:#}");
    }
    let rmse = num(&r, "rmse_deg");
    assert!(rmse < 1.0, "explicit switching RMSE {rmse} deg");
}

// ---------------------------------------------------------------------------------------
// Regressions: bugs found while writing these tests
// ---------------------------------------------------------------------------------------

/// `--duration` below half a controller period passes the `(0, 3600]` check, rounds to zero
/// samples and yields a "perfect" result (duration_s 0, every metric 0) with exit status 0.
#[test]
fn duration_shorter_than_one_controller_sample_is_rejected() {
    assert_bad_track(&["--duration", "0.0001"], &["duration_s", "0.0001"]);
}

/// The steady-state error is the largest mean error over the dwell windows that were
/// tracked. When `--duration` ends before the first window, no window was observed, yet
/// 0.0 is reported (a perfect steady state) instead of null.
#[test]
fn steady_state_error_is_null_when_no_dwell_window_was_tracked() {
    // The first dwell window of multicycloidal-slow-step is 1.0..2.0 s.
    let r = track_json(&[
        "--trajectory",
        "multicycloidal-slow-step",
        "--duration",
        "0.2",
    ]);
    assert!(
        r["steady_state_error_deg"].is_null(),
        "no dwell window was tracked, yet steady_state_error_deg = {}",
        r["steady_state_error_deg"]
    );
}

/// `controller.period_s` is not checked against `plant.integration.dt_s` (only
/// `valves.pwm_period_s` is): the loop advances the plant by `round(period / dt)` steps,
/// which is 0 for a period below half a step, so the plant never moves while the run
/// succeeds with finite metrics.
#[test]
fn controller_period_not_a_multiple_of_the_plant_step_is_rejected() {
    let sb = Sandbox::new("controller-period");
    sb.write("period.toml", "[controller]\nperiod_s = 0.000001\n");
    assert_bad_input_in(
        &sb,
        &[
            "track",
            "period.toml",
            "--trajectory",
            "sine-1hz",
            "--duration",
            "0.01",
            "--valve-models",
            valve_models_arg(),
        ],
        &["period.toml", "controller.period_s"],
    );
}
