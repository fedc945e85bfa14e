//! End-to-end tests of `hpea robustness` (issue 14): the Monte Carlo over the machine's
//! spread is reproducible from its seed whatever the thread count, and bad input is one
//! clear message.

use crate::common::*;

fn files(sb: &Sandbox, dir: &str) -> Vec<Vec<u8>> {
    ["samples.csv", "summary.json", "percentiles.svg"]
        .iter()
        .map(|f| std::fs::read(sb.path(dir).join(f)).unwrap_or_else(|e| panic!("{dir}/{f}: {e}")))
        .collect()
}

/// `hpea robustness [scenario] --samples N --seed S --threads T --out DIR` in `sb`, which
/// must succeed; its stdout.
fn robustness(
    sb: &Sandbox,
    scenario: Option<&str>,
    samples: &str,
    seed: &str,
    threads: &str,
    dir: &str,
) -> String {
    let out = sb.path(dir);
    let mut args = vec!["robustness"];
    args.extend(scenario);
    args.extend([
        "--samples",
        samples,
        "--seed",
        seed,
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = sb.hpea(&args);
    assert_success(&args, &o);
    stdout(&o)
}

#[test]
fn the_same_seed_gives_byte_identical_files_on_one_or_two_threads_and_another_seed_differs() {
    let sb = Sandbox::new("monte-carlo");
    for (dir, threads, seed) in [("a", "1", "7"), ("b", "2", "7"), ("c", "2", "8")] {
        let text = robustness(&sb, None, "3", seed, threads, dir);
        assert!(
            text.contains("impact verdict at the 95th percentile:"),
            "{text}"
        );
    }
    let (a, b, c) = (files(&sb, "a"), files(&sb, "b"), files(&sb, "c"));
    assert_eq!(a, b, "one and two threads must write the same bytes");
    assert_ne!(a[0], c[0], "another seed must draw other samples");
    let summary: serde_json::Value = serde_json::from_slice(&a[1]).unwrap();
    assert_eq!(summary["samples"], 3);
    assert_eq!(summary["verdict_percentile"], 95.0);
    for key in ["tracking_rmse_deg", "peak_force_n"] {
        let p50 = summary[key]["p50"].as_f64().unwrap();
        let p99 = summary[key]["p99"].as_f64().unwrap();
        assert!(p50 > 0.0 && p50 <= p99, "{key}: {p50} {p99}");
    }
    let csv = String::from_utf8(a[0].clone()).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
}

#[test]
fn bad_monte_carlo_input_is_one_clear_error() {
    let sb = Sandbox::new("monte-carlo-bad");
    let out = sb.path("o");
    let o = out.to_str().unwrap();
    assert_bad_input_in(
        &sb,
        &["robustness", "--samples", "0", "--out", o],
        &["--samples"],
    );
    assert_bad_input_in(
        &sb,
        &["robustness", "--threads", "0", "--out", o],
        &["--threads"],
    );
    assert_bad_input_in(
        &sb,
        &["robustness", "--percentile", "0", "--out", o],
        &["--percentile", "(0, 100]"],
    );
    assert_bad_input_in(
        &sb,
        &["robustness", "--actuator", "electric", "--out", o],
        &["--actuator"],
    );
    assert_bad_input_in(
        &sb,
        &["robustness", "--trajectory", "zigzag", "--out", o],
        &["--trajectory"],
    );
    sb.write("p.toml", "[report]\npercentile = 120\n");
    assert_bad_input_in(
        &sb,
        &[
            "robustness",
            sb.path("p.toml").to_str().unwrap(),
            "--out",
            o,
        ],
        &["report.percentile"],
    );
    assert!(!out.exists(), "bad input must write nothing");
}

/// The columns of one samples.csv line (fields in double quotes may hold commas).
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// samples.csv as (header, rows), each row by column name.
fn table(csv: &[u8]) -> Vec<std::collections::BTreeMap<String, String>> {
    let text = String::from_utf8(csv.to_vec()).unwrap();
    let mut lines = text.lines();
    let header = fields(lines.next().unwrap());
    lines
        .map(|l| {
            let f = fields(l);
            assert_eq!(f.len(), header.len(), "{l}");
            header.iter().cloned().zip(f).collect()
        })
        .collect()
}

const SECTION: &str = "[robustness]\nfriction = 0.25\nsupply_pressure = 0.04\nmax_pressure_noise_pa = 500\ndistribution = \"truncated-normal\"\ntruncated_normal_sigmas = 2\n[robustness.distributions]\ninertia = \"uniform\"\n[stop]\ncategory = 0\n";

#[test]
fn a_robustness_section_is_drawn_reproducibly_and_stated_with_the_stop_columns() {
    let sb = Sandbox::new("monte-carlo-section");
    sb.write("s.toml", SECTION);
    let scenario = sb.path("s.toml");
    for (dir, threads) in [("a", "1"), ("b", "2")] {
        robustness(&sb, scenario.to_str(), "2", "5", threads, dir);
    }
    let (a, b) = (files(&sb, "a"), files(&sb, "b"));
    assert_eq!(a, b, "one and two threads must write the same bytes");
    let summary: serde_json::Value = serde_json::from_slice(&a[1]).unwrap();
    let spread = &summary["spread"];
    assert_eq!(spread["friction"], 0.25);
    assert_eq!(spread["inertia"], 0.2, "unset keeps the built-in spread");
    assert_eq!(spread["distribution"], "truncated-normal");
    assert_eq!(spread["truncated_normal_sigmas"], 2.0);
    assert_eq!(spread["distributions"]["inertia"], "uniform");
    let d = summary["distributions"].as_str().unwrap();
    assert!(
        d.contains("sigma = f / 2") && d.contains("inertia: uniform"),
        "{d}"
    );
    assert_eq!(summary["detector"], "momentum-observer");
    assert_eq!(summary["stop_category"], 0);
    assert_eq!(summary["detection_time_s"]["count"], 2);
    let rows = table(&a[0]);
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let friction: f64 = r["friction"].parse().unwrap();
        let supply: f64 = r["supply_pressure"].parse().unwrap();
        let noise: f64 = r["pressure_noise_pa"].parse().unwrap();
        assert!((0.75..=1.25).contains(&friction), "{r:?}");
        assert!((0.96..=1.04).contains(&supply), "{r:?}");
        assert!((0.0..=500.0).contains(&noise), "{r:?}");
        assert_eq!(r["detector"], "momentum-observer", "{r:?}");
        assert_eq!(r["stop_category"], "0", "{r:?}");
        let detected: f64 = r["detection_time_s"].parse().unwrap();
        assert!(detected > 0.0 && detected < 0.1, "{r:?}");
        // Settled with its test named, or not settled with the reason.
        match r["settled"].as_str() {
            "true" => assert!(!r["settled_by"].is_empty() && r["settling_reason"].is_empty()),
            _ => assert!(r["settled_by"].is_empty() && !r["settling_reason"].is_empty()),
        }
    }
}

#[test]
fn a_zero_spread_draws_every_sample_equal() {
    let sb = Sandbox::new("monte-carlo-zero");
    sb.write(
        "z.toml",
        "[robustness]\nfriction = 0\ninertia = 0\npayload = 0\nvalve_conductance = 0\ncritical_pressure_ratio = 0\ndead_volume = 0\nsupply_pressure = 0\nmax_pressure_noise_pa = 0\n",
    );
    let scenario = sb.path("z.toml");
    robustness(&sb, scenario.to_str(), "2", "15066", "2", "z");
    let rows = table(&files(&sb, "z")[0]);
    for r in &rows {
        for f in ["friction", "inertia", "supply_pressure"] {
            assert_eq!(r[f], "1", "{f}: {r:?}");
        }
        assert_eq!(r["pressure_noise_pa"], "0");
        assert_eq!(r["settled"], "true", "{r:?}");
    }
    let strip = |r: &std::collections::BTreeMap<String, String>| {
        let mut r = r.clone();
        r.remove("sample");
        r
    };
    assert_eq!(strip(&rows[0]), strip(&rows[1]));
}

#[test]
fn a_bad_robustness_section_is_one_clear_error_and_writes_nothing() {
    let sb = Sandbox::new("monte-carlo-section-bad");
    let out = sb.path("o");
    let o = out.to_str().unwrap();
    for (text, needles) in [
        (
            "[robustness]\nfriction = 1.5\n",
            &["robustness.friction", "1.5", "0.9"][..],
        ),
        (
            "[robustness]\nmax_pressure_noise_pa = -1\n",
            &["robustness.max_pressure_noise_pa"][..],
        ),
        (
            "[robustness]\ntruncated_normal_sigmas = 0\n",
            &["robustness.truncated_normal_sigmas"][..],
        ),
        ("[robustness]\nfricton = 0.1\n", &["fricton"][..]),
        ("[robustness]\ndistribution = \"gauss\"\n", &["gauss"][..]),
    ] {
        sb.write("bad.toml", text);
        let bad = sb.path("bad.toml");
        assert_bad_input_in(
            &sb,
            &["robustness", bad.to_str().unwrap(), "--out", o],
            needles,
        );
        assert!(!out.exists(), "bad input must write nothing: {text}");
    }
}
