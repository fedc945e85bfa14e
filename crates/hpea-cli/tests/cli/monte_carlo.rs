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

#[test]
fn the_same_seed_gives_byte_identical_files_on_one_or_two_threads_and_another_seed_differs() {
    let sb = Sandbox::new("monte-carlo");
    for (dir, threads, seed) in [("a", "1", "7"), ("b", "2", "7"), ("c", "2", "8")] {
        let out = sb.path(dir);
        let args = [
            "robustness",
            "--samples",
            "3",
            "--seed",
            seed,
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ];
        let o = sb.hpea(&args);
        assert_success(&args, &o);
        let text = stdout(&o);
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
