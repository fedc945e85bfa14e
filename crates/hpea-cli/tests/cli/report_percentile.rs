//! End-to-end tests of the report's impact verdict at a percentile (issue 14,
//! `[report] percentile`): `hpea report` runs the Monte Carlo over the machine's spread,
//! states the verdict at the percentile beside the nominal one, recomputable from the
//! per-sample results it writes, the same bytes whatever the thread count, and never a PASS
//! while a sample's peak is not known.

use crate::common::*;
use serde_json::Value;

/// A small report: the hybrid arm only, one sweep point.
fn scenario(extra: &str, percentile: &str, samples: u32, seed: u32) -> String {
    format!(
        "[scenario]\nactuators = [\"hybrid\"]\n{extra}\n[report]\npercentile = {percentile}\nsamples = {samples}\nseed = {seed}\n\n[sweep]\nspeeds_m_per_s = [0.25]\ncontact_distances_m = [0.7]\n"
    )
}

fn report(sb: &Sandbox, toml: &str, dir: &str, threads: &str) -> (String, Value) {
    let args = ["report", toml, "--out", dir, "--threads", threads];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let text = std::fs::read_to_string(sb.path(dir).join("report.json")).unwrap();
    (stdout(&out), serde_json::from_str(&text).unwrap())
}

fn verdict(v: &Value) -> &str {
    v.as_str()
        .unwrap_or_else(|| panic!("a verdict string, got {v}"))
}

/// Severity of a verdict, mildest first (the order of `hpea_iso15066::Outcome`).
fn severity(v: &str) -> usize {
    ["PASS", "INCONCLUSIVE", "FAIL", "NOT-PERMISSIBLE", "ERROR"]
        .iter()
        .position(|s| *s == v)
        .unwrap_or_else(|| panic!("unknown verdict {v}"))
}

/// The verdict at percentile `p` recomputed here from the per-sample rows of report.json,
/// by the rule the report states: known peaks (a settled run with a decided verdict)
/// ascending, samples without one above them; nearest rank `ceil(p/100 N)`; the verdict the
/// worst of the samples up to the rank and of every sample without a known peak.
fn recomputed(samples: &[Value], p: f64) -> (Option<f64>, String) {
    let known = |s: &Value| {
        let v = verdict(&s["verdict"]);
        let decided = matches!(v, "PASS" | "FAIL" | "NOT-PERMISSIBLE");
        s["peak_force_n"].as_f64().filter(|_| decided)
    };
    let mut peaks: Vec<(f64, &Value)> = samples
        .iter()
        .filter_map(|s| known(s).map(|f| (f, s)))
        .collect();
    peaks.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let unknown: Vec<&Value> = samples.iter().filter(|s| known(s).is_none()).collect();
    let rank = ((p / 100.0) * samples.len() as f64).ceil() as usize;
    let below: Vec<&Value> = peaks
        .iter()
        .map(|(_, s)| *s)
        .chain(unknown.iter().copied())
        .take(rank)
        .collect();
    let peak = peaks.get(rank - 1).map(|(f, _)| *f);
    let worst = below
        .iter()
        .chain(unknown.iter())
        .map(|s| verdict(&s["verdict"]))
        .max_by_key(|v| severity(v))
        .unwrap()
        .to_string();
    (peak, worst)
}

#[test]
fn the_p95_verdict_is_the_nearest_rank_of_the_samples_and_the_same_on_one_or_two_threads() {
    let sb = Sandbox::new("report-p95");
    // A force-detected stop that vents: the report states detector, detection and venting
    // time of the full-model runs.
    let stop = "[stop]\nthreshold_n = 30.0\nafter = \"vent\"\n";
    sb.write("p95.toml", &scenario(stop, "95", 3, 7));
    let (text, one) = report(&sb, "p95.toml", "t1", "1");
    let (_, two) = report(&sb, "p95.toml", "t2", "2");
    let strip = |mut v: Value| {
        v["header"].as_object_mut().unwrap().remove("generated_utc");
        v
    };
    assert_eq!(
        strip(one.clone()),
        strip(two),
        "report.json must not depend on --threads"
    );
    assert_eq!(one["schema_version"], "2");
    let m = &one["robustness"];
    assert_eq!(
        (
            m["percentile"].as_f64(),
            m["samples"].as_u64(),
            m["seed"].as_u64()
        ),
        (Some(95.0), Some(3), Some(7))
    );
    let a = &m["actuators"][0];
    assert_eq!(a["actuator"], "hybrid");
    let samples = a["sample_runs"].as_array().unwrap();
    assert_eq!(samples.len(), 3);
    let (peak, worst) = recomputed(samples, 95.0);
    assert_eq!(a["peak_force_n"].as_f64(), peak, "{a:#}");
    assert_eq!(verdict(&a["verdict"]), worst, "{a:#}");
    assert_eq!(a["rank"], 3);
    // p95 of 3 samples is the largest known peak: no sample's is above it.
    for s in samples {
        if let (Some(f), Some(p)) = (s["peak_force_n"].as_f64(), peak) {
            assert!(f <= p, "sample peak {f} above the p95 peak {p}");
        }
    }
    // The nominal run beside it, with its stop.
    let n = &a["nominal"];
    assert!(n["peak_force_n"].as_f64().unwrap() > 0.0);
    assert_eq!(n["detector"], "force");
    assert!(n["detection_time_s"].as_f64().unwrap() > 0.0);
    let vent = n["vent_time_s"]
        .as_f64()
        .expect("a venting stop has a venting time");
    assert!(vent > 0.0 && vent < 5.0, "vent time {vent} s");
    // The operating point is never better than the verdict at the percentile or the
    // nominal one.
    let op = verdict(&one["operating_point_verdict"]);
    assert!(severity(op) >= severity(verdict(&m["verdict"])));
    assert!(severity(op) >= severity(verdict(&n["verdict"])));
    // Stated in the summary line and the HTML.
    assert!(
        text.contains("impact verdict at p95 of 3 samples, seed 7:") && text.contains("nominal"),
        "{text}"
    );
    let html = std::fs::read_to_string(sb.path("t1").join("index.html")).unwrap();
    for needle in [
        "Impact verdict at p95 of 3 samples, seed 7",
        "id=\"percentile-table\"",
        "vent time [s]",
        "data-run=\"nominal\"",
    ] {
        assert!(html.contains(needle), "index.html lacks {needle}");
    }
    assert!(
        html.contains(&format!("{vent:.3}")),
        "the vent time in the HTML"
    );
    // The schema knows the new part.
    let schema = std::fs::read_to_string(sb.path("t1").join("report.schema.json")).unwrap();
    assert!(schema.contains("RobustnessPart") && schema.contains("vent_time_s"));
}

#[test]
fn a_sample_without_a_known_peak_above_the_rank_keeps_the_percentile_verdict_from_passing() {
    let sb = Sandbox::new("report-partial");
    // Pressure-sensor noise up to 60 kPa (`[robustness]`, 60 times the built-in bound):
    // seed 2 draws 4 machines of which one (58 kPa) does not settle, the noisy sensors
    // keeping the pressure loop moving: its peak is not known. (With the built-in spread
    // every sample of the paper's scenario settles.)
    sb.write(
        "p50.toml",
        &scenario("[robustness]\nmax_pressure_noise_pa = 60000\n", "50", 4, 2),
    );
    let (_, r) = report(&sb, "p50.toml", "r", "2");
    let a = &r["robustness"]["actuators"][0];
    let samples = a["sample_runs"].as_array().unwrap();
    let verdicts: Vec<&str> = samples.iter().map(|s| verdict(&s["verdict"])).collect();
    // The case this test is for: samples without a known peak, and so few that ranking the
    // verdicts by severity alone would put them above the rank and call the median a PASS.
    let unknown = verdicts
        .iter()
        .filter(|v| matches!(**v, "INCONCLUSIVE" | "ERROR"))
        .count();
    let mut by_severity = verdicts.clone();
    by_severity.sort_by_key(|v| severity(v));
    assert!(
        unknown > 0 && by_severity[1] == "PASS",
        "seed 2 no longer draws the case this test needs: {verdicts:?}"
    );
    let (peak, worst) = recomputed(samples, 50.0);
    assert_eq!(a["peak_force_n"].as_f64(), peak);
    assert_eq!(verdict(&a["verdict"]), worst);
    assert_ne!(verdict(&a["verdict"]), "PASS", "{a:#}");
    assert_ne!(verdict(&r["overall_verdict"]), "PASS");
    assert_eq!(a["unknown_samples"].as_u64(), Some(unknown as u64));
    assert!(a["note"].as_str().unwrap().contains("partial"));
    // The report states the spread it drew: the section's, the rest built in.
    let spread = r["robustness"]["spread"].as_str().unwrap();
    assert!(
        spread.contains("[0, 60000 Pa]") && spread.contains("friction f = 0.3"),
        "{spread}"
    );
    let html = std::fs::read_to_string(sb.path("r").join("index.html")).unwrap();
    assert!(html.contains("[0, 60000 Pa]"), "the spread in the HTML");
    // The same draws as `hpea robustness` with the scenario's samples and seed.
    let args = ["robustness", "p50.toml", "--out", "mc"];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let csv = std::fs::read_to_string(sb.path("mc").join("samples.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(csv.as_bytes());
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), samples.len());
    let col = rd
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "peak_force_n")
        .unwrap();
    for (row, s) in rows.iter().zip(samples) {
        let f: f64 = row[col].parse().unwrap();
        assert_eq!(Some(f), s["peak_force_n"].as_f64());
    }
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(sb.path("mc").join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["verdict"], a["verdict"]);
    assert_eq!(summary["verdict_percentile"], 50.0);
}

#[test]
fn a_bad_percentile_or_monte_carlo_setting_in_a_report_is_one_clear_error() {
    let sb = Sandbox::new("report-percentile-bad");
    for (name, toml, needles) in [
        (
            "zero.toml",
            scenario("", "0", 3, 7),
            vec!["report.percentile", "(0, 100]"],
        ),
        (
            "big.toml",
            scenario("", "150", 3, 7),
            vec!["report.percentile", "150"],
        ),
        (
            "nan.toml",
            scenario("", "nan", 3, 7),
            vec!["report.percentile"],
        ),
        (
            "none.toml",
            scenario("", "95", 0, 7),
            vec!["report.samples", "0"],
        ),
        (
            "spread.toml",
            scenario("[robustness]\nfriction = 2\n", "95", 3, 7),
            vec!["robustness.friction", "0.9"],
        ),
        (
            "electric.toml",
            "[scenario]\nactuators = [\"electric\"]\n[report]\npercentile = 95\n".to_string(),
            vec!["report.percentile", "pneumatic or hybrid"],
        ),
    ] {
        sb.write(name, &toml);
        assert_bad_input_in(&sb, &["report", name, "--out", "r"], &needles);
        assert!(
            !sb.path("r").exists(),
            "{name}: bad input must write nothing"
        );
    }
    sb.write("ok.toml", &scenario("", "95", 3, 7));
    assert_bad_input_in(
        &sb,
        &["report", "ok.toml", "--out", "r", "--threads", "0"],
        &["--threads", "1 to 1024"],
    );
    assert!(!sb.path("r").exists());
}

#[test]
fn the_full_model_states_the_venting_time_of_a_category_0_stop_and_null_otherwise() {
    let sb = Sandbox::new("vent-time");
    let run = |args: &[&str]| {
        let mut all = vec!["impact", "--actuator", "hybrid"];
        all.extend_from_slice(args);
        let out = sb.hpea(&all);
        assert_success(&all, &out);
        stdout(&out)
    };
    let json = |args: &[&str]| -> Value {
        let mut all = vec!["--format", "json"];
        all.extend_from_slice(args);
        let v: Value = serde_json::from_str(&run(&all)).unwrap();
        v.as_array().map_or(v.clone(), |a| a[0].clone())
    };
    let vented = json(&["--model", "full", "--stop-category", "0"]);
    let t = vented["vent_time_s"]
        .as_f64()
        .unwrap_or_else(|| panic!("no vent_time_s: {vented:#}"));
    // The chambers empty through the exhaust valves in a fraction of a second to seconds,
    // not instantly and not never.
    assert!(t > 0.01 && t < 5.0, "vent time {t} s");
    let table = run(&["--model", "full", "--stop-category", "0"]);
    assert!(
        table.contains(&format!("vented to 5 % in {t:.3} s")),
        "{table}"
    );
    // Category 2 keeps power, nothing vents; the lumped model has no chambers; no stop, no
    // venting: the key is there and null.
    for args in [
        &["--model", "full", "--stop-category", "2"][..],
        &["--model", "full"][..],
        &["--stop-threshold-n", "30", "--after-stop", "vent"][..],
    ] {
        let v = json(args);
        assert!(
            v.get("vent_time_s").is_some_and(Value::is_null),
            "{args:?}: {v:#}"
        );
    }
    // CSV has the column too.
    let csv = run(&["--model", "full", "--stop-category", "0", "--format", "csv"]);
    let header = csv.lines().next().unwrap();
    assert!(header.split(',').any(|h| h == "vent_time_s"), "{header}");
}
