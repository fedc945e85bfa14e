//! End-to-end tests of `hpea impact --model lumped|full`, the protective stop
//! (`--stop-threshold-n`, `--reaction-time`, `--after-stop`) and `hpea identify-air`.
//!
//! Every test runs the binary in a fresh temporary directory of its own. A `--model full`
//! run identifies the valve models first (about a second), so the number of full runs is
//! kept small and their outputs are reused within a test.

use crate::common::*;
use serde_json::Value;

// ---------------------------------------------------------------------------------------
// Helpers (the shared ones are in tests/common/mod.rs)
// ---------------------------------------------------------------------------------------

impl Sandbox {
    /// `hpea impact --format json <args>` in this directory, parsed; the run must succeed.
    fn impact_json(&self, args: &[&str]) -> Vec<Value> {
        let mut all = vec!["impact", "--format", "json"];
        all.extend_from_slice(args);
        let out = self.hpea(&all);
        assert_success(&all, &out);
        match serde_json::from_str(&stdout(&out)) {
            Ok(Value::Array(rows)) => rows,
            other => panic!("hpea {all:?}: stdout is not a JSON array: {other:?}"),
        }
    }
}

/// `hpea impact --format json <args>` in a fresh temporary directory.
fn impact_json(args: &[&str]) -> Vec<Value> {
    Sandbox::new("impact").impact_json(args)
}

/// A field that must be present and null.
fn assert_null(v: &Value, key: &str) {
    assert!(field(v, key).is_null(), "`{key}` should be null in {v:#}");
}

/// A string field.
fn text<'a>(v: &'a Value, key: &str) -> &'a str {
    field(v, key)
        .as_str()
        .unwrap_or_else(|| panic!("`{key}` is not a string in {v:#}"))
}

fn rel_close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// Severity of an ISO/TS 15066 verdict, in the order the combined verdict takes the worse.
fn severity(verdict: &str) -> u8 {
    match verdict {
        "PASS" => 0,
        "INCONCLUSIVE" => 1,
        "FAIL" => 2,
        "NOT-PERMISSIBLE" => 3,
        other => panic!("unknown verdict `{other}`"),
    }
}

/// `iso15066.verdict` is the worse of `peak_verdict` and (after a stop) `clamping.verdict`.
fn assert_combined_verdict(r: &Value) {
    let iso = field(r, "iso15066");
    let peak = text(iso, "peak_verdict");
    let combined = text(iso, "verdict");
    let clamping = field(iso, "clamping");
    let want = if clamping.is_null() {
        peak
    } else {
        let c = text(clamping, "verdict");
        if severity(c) > severity(peak) {
            c
        } else {
            peak
        }
    };
    assert_eq!(
        combined, want,
        "iso15066.verdict should be the worse of peak_verdict and clamping.verdict in {r:#}"
    );
}

/// The fields every protective-stop result has, for a stop that took effect with
/// `--reaction-time 0.01` and `--after-stop after`.
fn assert_stop_took_effect(r: &Value, after: &str) {
    let period = num(r, "controller_period_s");
    let detected = num(r, "detection_time_s");
    assert!(
        (0.0..0.01).contains(&detected),
        "detection_time_s = {detected} should be in [0, 10 ms) in {r:#}"
    );
    let stopped = num(r, "stop_time_s");
    assert!(
        (stopped - (detected + 0.01)).abs() <= period + 1e-12,
        "stop_time_s = {stopped} should be detection_time_s + 0.01 s = {} within one controller period ({period} s)",
        detected + 0.01
    );
    assert!(
        stopped >= detected + 0.01 - 1e-9,
        "the reaction time is rounded up, not down: {r:#}"
    );
    let peak = num(r, "peak_force_n");
    let after_peak = num(r, "peak_force_after_stop_n");
    assert!(
        (0.0..=peak + 1e-9).contains(&after_peak),
        "peak_force_after_stop_n = {after_peak} should be in [0, peak_force_n = {peak}]"
    );
    assert_eq!(text(r, "after_stop"), after, "{r:#}");
    let final_force = num(r, "final_force_n");
    assert!(
        final_force >= 0.0 && final_force <= peak + 1e-9,
        "final_force_n = {final_force} should be in [0, peak_force_n = {peak}] in {r:#}"
    );
    let clamping = field(field(r, "iso15066"), "clamping");
    assert!(
        clamping.is_object(),
        "iso15066.clamping should be an object after a stop: {r:#}"
    );
    assert_eq!(text(clamping, "contact_type"), "quasi-static", "{r:#}");
    let clamp_force = num(clamping, "force_n");
    assert!(
        rel_close(clamp_force, final_force, 1e-12) || clamp_force == final_force,
        "the clamping check should be of the force left at the end ({final_force} N), got {clamp_force} N"
    );
    assert_combined_verdict(r);
}

// ---------------------------------------------------------------------------------------
// 1-2: the full and lumped models' JSON
// ---------------------------------------------------------------------------------------

#[test]
fn full_model_json_has_the_full_model_fields() {
    let sandbox = Sandbox::new("full-json");
    let full = sandbox.impact_json(&["--model", "full"]);
    assert_eq!(full.len(), 3, "one object per actuator: {full:#?}");
    for a in ACTUATORS {
        let r = row(&full, a);
        assert_eq!(text(r, "model"), "full", "{a}");
        assert_null(r, "detection_time_s");
        assert_null(r, "stop_time_s");
        assert_null(r, "peak_force_after_stop_n");
        assert_null(r, "after_stop");
        assert!(
            field(field(r, "iso15066"), "clamping").is_null(),
            "{a}: {r:#}"
        );
        let peak = num(r, "peak_force_n");
        let final_force = num(r, "final_force_n");
        assert!(peak > 0.0, "{a}: peak_force_n = {peak}");
        assert!(
            (0.0..=peak + 1e-9).contains(&final_force),
            "{a}: final_force_n = {final_force} should be in [0, peak {peak}]"
        );
        assert!(field(r, "contact_lost").is_boolean(), "{a}: {r:#}");
        assert!(text(field(r, "iso15066"), "verdict").len() > 1, "{a}");
        assert_combined_verdict(r);
    }

    let electric = row(&full, "electric");
    assert_null(electric, "effective_air_stiffness_n_per_m");
    assert_null(electric, "effective_delay_s");
    for a in ["pneumatic", "hybrid"] {
        let r = row(&full, a);
        let k = num(r, "effective_air_stiffness_n_per_m");
        assert!(
            (20.0..=100.0).contains(&k),
            "{a}: effective_air_stiffness_n_per_m = {k} should be in [20, 100] N/m"
        );
        let d = num(r, "effective_delay_s");
        assert!(
            (1e-3..=0.1).contains(&d),
            "{a}: effective_delay_s = {d} should be in [1 ms, 100 ms]"
        );
        assert_eq!(
            field(r, "contact_lost"),
            &Value::Bool(true),
            "{a}: the full model's pneumatic/hybrid arm should bounce off: {r:#}"
        );
        // No linear spring in the full model.
        assert_null(r, "air_stiffness_n_per_m");
    }

    // The electric actuator's full model is the lumped one.
    let lumped = sandbox.impact_json(&["--model", "lumped"]);
    let (pf, pl) = (
        num(electric, "peak_force_n"),
        num(row(&lumped, "electric"), "peak_force_n"),
    );
    assert!(
        rel_close(pf, pl, 1e-9),
        "electric peak: full {pf} N, lumped {pl} N: should be the same run"
    );
    let (ff, fl) = (
        num(electric, "final_force_n"),
        num(row(&lumped, "electric"), "final_force_n"),
    );
    assert!(
        rel_close(ff, fl, 1e-9),
        "electric final force: full {ff}, lumped {fl}"
    );
}

#[test]
fn lumped_model_json_reports_the_paper_air_stiffness_and_delay() {
    let rows = impact_json(&["--model", "lumped"]);
    assert_eq!(rows.len(), 3);
    for a in ACTUATORS {
        assert_eq!(text(row(&rows, a), "model"), "lumped", "{a}");
    }
    let electric = row(&rows, "electric");
    assert_null(electric, "effective_air_stiffness_n_per_m");
    assert_null(electric, "effective_delay_s");
    for a in ["pneumatic", "hybrid"] {
        let r = row(&rows, a);
        assert_eq!(num(r, "effective_air_stiffness_n_per_m"), 490.0, "{a}");
        assert!(
            (num(r, "effective_delay_s") - 0.005).abs() < 1e-12,
            "{a}: effective_delay_s should be t_d = 5 ms: {r:#}"
        );
    }
    // `--model lumped` is the default.
    let default = impact_json(&[]);
    for a in ACTUATORS {
        assert_eq!(text(row(&default, a), "model"), "lumped", "{a}");
        assert_eq!(
            num(row(&default, a), "peak_force_n"),
            num(row(&rows, a), "peak_force_n"),
            "{a}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 3-5: the protective stop
// ---------------------------------------------------------------------------------------

#[test]
fn lumped_protective_stop_with_vent() {
    let sandbox = Sandbox::new("lumped-stop");
    let stopped = sandbox.impact_json(&[
        "--stop-threshold-n",
        "10",
        "--reaction-time",
        "0.01",
        "--after-stop",
        "vent",
        "--window",
        "0.3",
    ]);
    assert_eq!(stopped.len(), 3);
    for a in ACTUATORS {
        let r = row(&stopped, a);
        assert_eq!(text(r, "model"), "lumped", "{a}");
        assert_stop_took_effect(r, "vent");
    }
    let free = sandbox.impact_json(&["--window", "0.3"]);
    for a in ACTUATORS {
        assert_null(row(&free, a), "detection_time_s");
        assert!(field(field(row(&free, a), "iso15066"), "clamping").is_null());
    }
    let (with_stop, without) = (
        num(row(&stopped, "electric"), "final_force_n"),
        num(row(&free, "electric"), "final_force_n"),
    );
    assert!(
        with_stop < without,
        "electric: the force left after a vent stop ({with_stop} N) should be below the force without a stop ({without} N)"
    );
}

#[test]
fn full_protective_stop_track_hold_vent() {
    let sandbox = Sandbox::new("full-stop");
    let mut finals = Vec::new();
    for after in ["track", "hold", "vent"] {
        let mut args = vec![
            "--model",
            "full",
            "--actuator",
            "hybrid",
            "--stop-threshold-n",
            "10",
            "--reaction-time",
            "0.01",
            "--after-stop",
            after,
            "--window",
            "0.3",
        ];
        if after == "track" {
            args.extend_from_slice(&["--trace", "track.csv"]);
        }
        let rows = sandbox.impact_json(&args);
        assert_eq!(rows.len(), 1, "{after}: {rows:#?}");
        let r = row(&rows, "hybrid");
        assert_eq!(text(r, "model"), "full", "{after}");
        assert_stop_took_effect(r, after);
        finals.push(num(r, "final_force_n"));

        if after == "track" {
            // After the stop the desired position stays where it was.
            let stop_time = num(r, "stop_time_s");
            let desired = desired_positions_after(&sandbox.path("track.csv"), "hybrid", stop_time);
            assert!(desired.len() > 100, "too few trace rows after the stop");
            let first = desired[0];
            assert!(
                desired.iter().all(|&x| x == first),
                "full model, track: the desired position should be frozen after the stop at {stop_time} s"
            );
        }
    }
    assert!(
        !(finals[0] == finals[1] && finals[1] == finals[2]),
        "--after-stop should change the full model's result: final forces {finals:?}"
    );
}

/// `desired_position_m` of `actuator` in a trace CSV, from `from_s` on.
fn desired_positions_after(path: &std::path::Path, actuator: &str, from_s: f64) -> Vec<f64> {
    let text = std::fs::read_to_string(path).expect("read the trace");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no `{name}` column in {header:?}"))
    };
    let (c_act, c_t, c_xd) = (col("actuator"), col("time_s"), col("desired_position_m"));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[c_act] == actuator)
        .filter(|f| f[c_t].parse::<f64>().expect("a time") >= from_s + 1e-3)
        .map(|f| f[c_xd].parse::<f64>().expect("a desired position"))
        .collect()
}

#[test]
fn combined_verdict_is_the_worse_of_peak_and_clamping_when_they_differ() {
    // Face, transient: the peak check is NOT-PERMISSIBLE (no transient face contact),
    // the clamping check (always quasi-static) has a finite limit.
    let rows = impact_json(&[
        "--stop-threshold-n",
        "10",
        "--after-stop",
        "vent",
        "--body-region",
        "face",
        "--contact-type",
        "transient",
    ]);
    for a in ACTUATORS {
        let r = row(&rows, a);
        let iso = field(r, "iso15066");
        let clamping = field(iso, "clamping");
        assert!(clamping.is_object(), "{a}: {r:#}");
        assert_eq!(text(clamping, "contact_type"), "quasi-static", "{a}");
        assert_ne!(
            text(iso, "peak_verdict"),
            text(clamping, "verdict"),
            "{a}: this case should have different peak and clamping verdicts: {r:#}"
        );
        assert_combined_verdict(r);
    }
}

#[test]
fn stop_threshold_above_every_force_never_fires() {
    let sandbox = Sandbox::new("no-fire");
    let rows = sandbox.impact_json(&["--stop-threshold-n", "1000"]);
    let free = sandbox.impact_json(&[]);
    assert_eq!(rows.len(), 3);
    for a in ACTUATORS {
        let r = row(&rows, a);
        assert!(num(r, "peak_force_n") < 1000.0, "{a}");
        assert_null(r, "detection_time_s");
        assert_null(r, "stop_time_s");
        assert_null(r, "peak_force_after_stop_n");
        assert_null(r, "after_stop");
        assert!(
            field(field(r, "iso15066"), "clamping").is_null(),
            "{a}: no clamping check without a stop: {r:#}"
        );
        assert_combined_verdict(r);
        // A detector that never fires changes nothing.
        assert_eq!(
            num(r, "peak_force_n"),
            num(row(&free, a), "peak_force_n"),
            "{a}"
        );
        assert_eq!(
            num(r, "final_force_n"),
            num(row(&free, a), "final_force_n"),
            "{a}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 6: bad input
// ---------------------------------------------------------------------------------------

#[test]
fn zero_stop_threshold_is_rejected() {
    assert_bad_input(
        &["impact", "--stop-threshold-n", "0"],
        &["stop.threshold_n"],
    );
}

#[test]
fn negative_stop_threshold_is_rejected() {
    assert_bad_input(
        &["impact", "--stop-threshold-n", "-5"],
        &["stop.threshold_n", "-5"],
    );
}

#[test]
fn negative_reaction_time_is_rejected() {
    assert_bad_input(
        &[
            "impact",
            "--stop-threshold-n",
            "10",
            "--reaction-time",
            "-0.1",
        ],
        &["stop.reaction_time_s", "-0.1"],
    );
}

#[test]
fn nan_reaction_time_is_rejected() {
    assert_bad_input(
        &[
            "impact",
            "--stop-threshold-n",
            "10",
            "--reaction-time",
            "NaN",
        ],
        &["stop.reaction_time_s"],
    );
}

/// Both detectors at once used to keep the position-error detector and drop the force
/// threshold without a word.
#[test]
fn two_stop_detectors_are_rejected() {
    assert_bad_input(
        &[
            "impact",
            "--stop-threshold-n",
            "50",
            "--stop-position-error-m",
            "0.01",
        ],
        &["--stop-threshold-n", "--stop-position-error-m", "one"],
    );
}

/// `--reaction-time` or `--after-stop` alone used to switch on a 20 N force detector that
/// nobody asked for (and turned the hybrid's INCONCLUSIVE into PASS).
#[test]
fn stop_reaction_without_a_detector_is_rejected() {
    for args in [
        &["impact", "--reaction-time", "0.01"][..],
        &["impact", "--after-stop", "vent"][..],
        &["impact", "--actuator", "hybrid", "--after-stop", "vent"][..],
    ] {
        assert_bad_input(
            args,
            &["detector", "--stop-threshold-n", "--stop-position-error-m"],
        );
    }
}

/// The same rules in a scenario's `[stop]`: no default detector, not two.
#[test]
fn scenario_stop_needs_exactly_one_detector() {
    let sandbox = Sandbox::new("stop-detector");
    for (name, text, needles) in [
        (
            "none.toml",
            "[stop]\nreaction_time_s = 0.01\n",
            &[
                "`stop`",
                "no detector",
                "threshold_n",
                "position_error_threshold_m",
            ][..],
        ),
        (
            "after.toml",
            "[stop]\nafter = \"vent\"\n",
            &["`stop`", "no detector"][..],
        ),
        (
            "both.toml",
            "[stop]\nthreshold_n = 50.0\nposition_error_threshold_m = 0.01\n",
            &["`stop`", "two detectors"][..],
        ),
        (
            "old.toml",
            "[stop]\ndetector = \"force\"\n",
            &["detector", "threshold_n"][..],
        ),
    ] {
        sandbox.write(name, text);
        assert_bad_input_in(&sandbox, &["impact", name], needles);
    }
    // A scenario's detector with the command line's reaction: allowed, and the stop runs.
    sandbox.write("force.toml", "[stop]\nthreshold_n = 10.0\n");
    let rows = sandbox.impact_json(&[
        "force.toml",
        "--actuator",
        "electric",
        "--after-stop",
        "vent",
    ]);
    assert_eq!(text(&rows[0], "after_stop"), "vent");
    // The command line's detector replaces the scenario's (not two detectors).
    let rows = sandbox.impact_json(&[
        "force.toml",
        "--actuator",
        "electric",
        "--stop-position-error-m",
        "0.002",
    ]);
    assert!(num(&rows[0], "detection_time_s") > 0.0);
}

#[test]
fn unknown_model_is_rejected() {
    assert_bad_input(
        &["impact", "--model", "foo"],
        &["--model", "foo", "lumped", "full"],
    );
}

#[test]
fn unknown_after_stop_is_rejected() {
    assert_bad_input(
        &["impact", "--after-stop", "foo"],
        &["--after-stop", "foo", "track", "hold", "vent"],
    );
}

#[test]
fn identify_air_angle_outside_the_stroke_is_rejected() {
    assert_bad_input(
        &["identify-air", "--theta-deg", "400"],
        &["--theta-deg", "400", "stroke"],
    );
}

#[test]
fn identify_air_nan_angle_is_rejected() {
    assert_bad_input(&["identify-air", "--theta-deg", "NaN"], &["--theta-deg"]);
}

#[test]
fn negative_full_approach_time_is_rejected() {
    let sandbox = Sandbox::new("approach");
    sandbox.write("s.toml", "[full]\napproach_s = -1.0\n");
    assert_bad_input_in(
        &sandbox,
        &["impact", "s.toml", "--model", "full"],
        &["full.approach_s", "s.toml"],
    );
}

#[test]
fn unknown_field_under_stop_is_rejected() {
    let sandbox = Sandbox::new("stop-field");
    sandbox.write("s.toml", "[stop]\nthreshold_n = 10.0\nbogus = 1\n");
    assert_bad_input_in(
        &sandbox,
        &["impact", "s.toml"],
        &["bogus", "threshold_n", "s.toml"],
    );
}

/// `[full] impact_angle_deg` passes its own range check ([-90, 270] deg) but 250 deg is
/// outside the stroke (-48.2 to 228.2 deg). The error should name the scenario field.
#[test]
fn full_impact_angle_outside_the_stroke_names_the_field() {
    let sandbox = Sandbox::new("impact-angle");
    sandbox.write("s.toml", "[full]\nimpact_angle_deg = 250.0\n");
    assert_bad_input_in(
        &sandbox,
        &[
            "impact",
            "s.toml",
            "--model",
            "full",
            "--actuator",
            "pneumatic",
        ],
        &["impact_angle_deg"],
    );
    let err = assert_bad_input_in(&sandbox, &["identify-air", "s.toml"], &["impact_angle_deg"]);
    assert!(
        !err.contains("--theta-deg"),
        "--theta-deg was not given, so the message should not blame it:\n{err}"
    );
}

// ---------------------------------------------------------------------------------------
// 7: identify-air
// ---------------------------------------------------------------------------------------

#[test]
fn identify_air_json_reports_stiffness_and_delay() {
    let args = ["identify-air", "--format", "json"];
    let out = Sandbox::new("air").hpea(&args);
    assert_success(&args, &out);
    let v: Value = serde_json::from_str(&stdout(&out)).expect("stdout is JSON");
    let at = field(&v, "at");
    assert!(
        (num(at, "theta_deg") - 90.0).abs() < 1e-9,
        "default angle 90 deg: {at:#}"
    );
    let locked = num(at, "locked_valve_n_per_m");
    let linear = num(at, "linearised_n_per_m");
    assert!(
        rel_close(locked, linear, 0.01),
        "locked-valve {locked} N/m and linearised {linear} N/m should agree within 1 %"
    );
    for k in [locked, linear] {
        assert!(
            (30.0..=60.0).contains(&k),
            "stiffness {k} N/m should be in [30, 60]"
        );
    }
    assert_eq!(num(at, "paper_n_per_m"), 490.0);
    let d = num(at, "delay_50_s");
    assert!(
        (1e-3..=0.1).contains(&d),
        "delay_50_s = {d} should be in [1, 100] ms"
    );

    let sweep = field(&v, "across_theta")
        .as_array()
        .expect("across_theta is an array");
    assert!(sweep.len() >= 5, "several angles: {sweep:#?}");
    let points: Vec<(f64, f64)> = sweep
        .iter()
        .map(|s| (num(s, "theta_deg"), num(s, "locked_valve_n_per_m")))
        .collect();
    assert!(
        points.windows(2).all(|w| w[1].0 > w[0].0),
        "across_theta should be in increasing angle: {points:?}"
    );
    let (theta_min, k_min) = points
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a minimum");
    assert!(
        (theta_min - 90.0).abs() <= 15.0 + 1e-9,
        "the stiffness should be lowest near 90 deg, is lowest at {theta_min} deg: {points:?}"
    );
    let (first, last) = (points[0], points[points.len() - 1]);
    assert!(
        first.1 > 1.2 * k_min && last.1 > 1.2 * k_min,
        "the stiffness should be higher at the ends ({first:?}, {last:?}) than at the minimum {k_min} N/m"
    );
    // The sweep's 90 deg point is the `at` identification.
    if let Some(p) = points.iter().find(|p| (p.0 - 90.0).abs() < 1e-6) {
        assert!(rel_close(p.1, locked, 1e-9), "{p:?} vs {locked}");
    }
}

// ---------------------------------------------------------------------------------------
// 8-9: determinism, traces and plots of the full model
// ---------------------------------------------------------------------------------------

#[test]
fn full_model_is_deterministic() {
    let args = [
        "impact",
        "--model",
        "full",
        "--actuator",
        "pneumatic",
        "--format",
        "json",
    ];
    let a = Sandbox::new("det-a").hpea(&args);
    let b = Sandbox::new("det-b").hpea(&args);
    assert_success(&args, &a);
    assert_success(&args, &b);
    assert!(!a.stdout.is_empty());
    assert!(
        a.stdout == b.stdout,
        "two identical full-model runs differ:\n{}\n---\n{}",
        stdout(&a),
        stdout(&b)
    );
}

#[test]
fn full_model_writes_trace_and_plot() {
    let sandbox = Sandbox::new("full-files");
    let rows = sandbox.impact_json(&["--model", "full", "--trace", "t.csv", "--plot", "p.svg"]);
    let svg = std::fs::read_to_string(sandbox.path("p.svg")).expect("p.svg written");
    assert!(svg.contains("<svg"), "p.svg is not an SVG");
    let trace = std::fs::read_to_string(sandbox.path("t.csv")).expect("t.csv written");
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    assert_eq!(header[0], "actuator");
    let c_f = header
        .iter()
        .position(|h| *h == "impact_force_n")
        .expect("an impact_force_n column");
    let mut count = [0_usize; 3];
    let mut max_force = [0.0_f64; 3];
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len(), "ragged trace row: {line}");
        let i = ACTUATORS
            .iter()
            .position(|a| *a == f[0])
            .unwrap_or_else(|| panic!("unknown actuator in trace row: {line}"));
        count[i] += 1;
        let force: f64 = f[c_f].parse().expect("a force");
        assert!(force.is_finite());
        max_force[i] = max_force[i].max(force);
    }
    for (i, a) in ACTUATORS.iter().enumerate() {
        assert!(count[i] > 100, "{a}: {} trace rows", count[i]);
        // The trace is not decimated here (10^4 steps), so its largest force is the peak.
        let peak = num(row(&rows, a), "peak_force_n");
        assert!(
            rel_close(max_force[i], peak, 1e-9),
            "{a}: trace max {} N vs peak_force_n {peak} N",
            max_force[i]
        );
    }
}

/// The lumped model freezes the desired position at the stop (`x_d0 + v0 t_stop`), but its
/// trace keeps writing the moving `x_d0 + v0 t` (the full model's trace is frozen).
#[test]
fn lumped_trace_desired_position_is_frozen_after_a_stop() {
    let sandbox = Sandbox::new("lumped-trace-stop");
    let rows = sandbox.impact_json(&[
        "--actuator",
        "electric",
        "--stop-threshold-n",
        "10",
        "--reaction-time",
        "0.01",
        "--after-stop",
        "track",
        "--window",
        "0.05",
        "--trace",
        "t.csv",
    ]);
    let stop_time = num(row(&rows, "electric"), "stop_time_s");
    let desired = desired_positions_after(&sandbox.path("t.csv"), "electric", stop_time);
    assert!(desired.len() > 100, "too few trace rows after the stop");
    let first = desired[0];
    let last = desired[desired.len() - 1];
    assert!(
        desired.iter().all(|&x| x == first),
        "lumped model, track: the desired position should be frozen after the stop at {stop_time} s, goes from {first} m to {last} m"
    );
}

#[test]
fn position_error_detector_fires_later_than_a_force_sensor_and_still_bounds_the_force() {
    let base = [
        "--actuator",
        "hybrid",
        "--after-stop",
        "vent",
        "--window",
        "0.3",
        "--model",
        "full",
    ];
    let by_force = impact_json(&[&base[..], &["--stop-threshold-n", "10"]].concat());
    let by_error = impact_json(&[&base[..], &["--stop-position-error-m", "0.002"]].concat());
    let (f, e) = (&by_force[0], &by_error[0]);
    let (tf, te) = (num(f, "detection_time_s"), num(e, "detection_time_s"));
    assert!(
        te > tf,
        "position error {te} s should see the collision after the force sensor {tf} s"
    );
    assert!(num(e, "final_force_n") <= num(e, "peak_force_n"));
    assert_eq!(text(e, "after_stop"), "vent");
}

#[test]
fn zero_position_error_threshold_is_rejected() {
    assert_bad_input(
        &["impact", "--stop-position-error-m", "0"],
        &["stop.position_error_threshold_m"],
    );
}
