//! End-to-end tests of `hpea sweep`, `hpea merge`, `hpea max-speed` and `hpea scene`.
//!
//! Every test runs the binary in a fresh temporary directory of its own, so tests can run in
//! parallel and leave nothing behind in the workspace. The sweeps are small (tens of points
//! of the lumped model) so the whole file runs in a few seconds.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::*;
use serde_json::Value;

// ---------------------------------------------------------------------------------------
// Helpers (the shared ones are in tests/common/mod.rs)
// ---------------------------------------------------------------------------------------

impl Sandbox {
    /// Runs `hpea` with `args` in this directory; the run must succeed. Returns stdout.
    fn ok(&self, args: &[&str]) -> String {
        let out = self.hpea(args);
        assert_success(args, &out);
        stdout(&out)
    }

    fn read(&self, name: &str) -> String {
        std::fs::read_to_string(self.path(name))
            .unwrap_or_else(|e| panic!("cannot read {name}: {e}"))
    }

    fn bytes(&self, name: &str) -> Vec<u8> {
        std::fs::read(self.path(name)).unwrap_or_else(|e| panic!("cannot read {name}: {e}"))
    }

    fn json(&self, name: &str) -> Value {
        serde_json::from_str(&self.read(name)).unwrap_or_else(|e| panic!("{name} is not JSON: {e}"))
    }

    fn csv(&self, name: &str) -> Table {
        Table::read(&self.path(name))
    }

    /// The file exists and is an SVG.
    fn assert_svg(&self, name: &str) {
        let text = self.read(name);
        assert!(text.contains("<svg"), "{name} is not an SVG");
    }
}

/// A parsed `results.csv`: the header and one map per row.
struct Table {
    header: Vec<String>,
    rows: Vec<BTreeMap<String, String>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let mut r = csv::Reader::from_path(path)
            .unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()));
        let header: Vec<String> = r
            .headers()
            .unwrap_or_else(|e| panic!("{}: no header: {e}", path.display()))
            .iter()
            .map(str::to_string)
            .collect();
        let rows = r
            .records()
            .map(|rec| {
                let rec = rec.unwrap_or_else(|e| panic!("{}: bad row: {e}", path.display()));
                assert_eq!(rec.len(), header.len(), "{}: ragged row", path.display());
                header
                    .iter()
                    .cloned()
                    .zip(rec.iter().map(str::to_string))
                    .collect()
            })
            .collect();
        Table { header, rows }
    }
}

/// A text cell of a row.
fn cell<'a>(row: &'a BTreeMap<String, String>, key: &str) -> &'a str {
    row.get(key)
        .unwrap_or_else(|| panic!("no column `{key}` in {row:?}"))
}

/// A numeric cell of a row; `None` when empty.
fn opt(row: &BTreeMap<String, String>, key: &str) -> Option<f64> {
    let t = cell(row, key);
    (!t.is_empty()).then(|| {
        t.parse()
            .unwrap_or_else(|e| panic!("`{key}` = `{t}` is not a number ({e}) in {row:?}"))
    })
}

/// A numeric cell that must be present.
fn val(row: &BTreeMap<String, String>, key: &str) -> f64 {
    opt(row, key).unwrap_or_else(|| panic!("`{key}` is empty in {row:?}"))
}

const VERDICTS: [&str; 5] = ["PASS", "FAIL", "NOT-PERMISSIBLE", "INCONCLUSIVE", "ERROR"];

/// A 60-point sweep of the paper's arm: 3 actuators x 2 distances x 2 payloads x 5 speeds.
const SWEEP_60: [&str; 6] = [
    "--speeds",
    "0.1:0.5:5",
    "--contact-distances",
    "0.4,0.7",
    "--payloads-kg",
    "0,2",
];

fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["sweep", "--out", out];
    args.extend_from_slice(extra);
    args
}

// ---------------------------------------------------------------------------------------
// 1. A plain sweep of the paper's arm
// ---------------------------------------------------------------------------------------

#[test]
fn sweep_writes_every_point_in_index_order_with_consistent_verdicts() {
    let sb = Sandbox::new("basic");
    let speeds = [0.1, 0.25, 0.5];
    let distances = [0.5, 0.7];
    let args = [
        "sweep",
        "--out",
        "out",
        "--speeds",
        "0.1,0.25,0.5",
        "--contact-distances",
        "0.5,0.7",
    ];
    let text = sb.ok(&args);
    assert!(text.contains("18 of 18 points"), "{text}");

    let t = sb.csv("out/results.csv");
    for col in [
        "index",
        "actuator",
        "speed_m_per_s",
        "contact_distance_m",
        "payload_kg",
        "body_region",
        "peak_force_n",
        "limit_n",
        "margin_n",
        "verdict",
    ] {
        assert!(
            t.header.iter().any(|h| h == col),
            "no `{col}` in {:?}",
            t.header
        );
    }
    assert_eq!(t.rows.len(), 18, "3 actuators x 2 distances x 3 speeds");

    // Fixed numbering: actuator slowest, then contact point, payload, speed fastest.
    for (i, r) in t.rows.iter().enumerate() {
        assert_eq!(cell(r, "index"), i.to_string(), "row {i}: {r:?}");
        assert_eq!(cell(r, "actuator"), ACTUATORS[i / 6], "row {i}: {r:?}");
        assert_eq!(
            val(r, "contact_distance_m"),
            distances[(i / 3) % 2],
            "row {i}"
        );
        assert_eq!(val(r, "speed_m_per_s"), speeds[i % 3], "row {i}");
        assert_eq!(val(r, "payload_kg"), 0.0, "row {i}");
        assert_eq!(cell(r, "body_region"), "skull-and-forehead", "row {i}");
        assert_eq!(cell(r, "contact_type"), "quasi-static", "row {i}");
    }

    // Margins and verdicts.
    for r in &t.rows {
        let verdict = cell(r, "verdict");
        assert!(VERDICTS.contains(&verdict), "{r:?}");
        if let (Some(limit), Some(observed)) = (opt(r, "limit_n"), opt(r, "peak_force_n")) {
            // The margin is taken on the assessed force: max(peak, energy bound).
            let peak = opt(r, "force_bound_n").map_or(observed, |b| b.max(observed));
            let margin = val(r, "margin_n");
            // A PASS is judged on max(peak, bound); a FAIL or an INCONCLUSIVE keeps the
            // observed peak's margin.
            let judged = if verdict == "PASS" { peak } else { observed };
            assert!(
                (margin - (limit - judged)).abs() <= 1e-9 * limit.max(1.0),
                "margin {margin} != {limit} - {judged}: {r:?}"
            );
            if margin < 0.0 {
                assert_eq!(verdict, "FAIL", "force above its limit: {r:?}");
            }
        }
        if verdict == "PASS" {
            let m = opt(r, "margin_n").unwrap_or(f64::NAN);
            assert!(m >= 0.0, "PASS with a negative margin: {r:?}");
            // No contact surface here: the pressure is not assessed, never a pressure pass.
            assert_eq!(opt(r, "peak_pressure_pa"), None, "{r:?}");
            assert_eq!(cell(r, "pressure_verdict"), "", "{r:?}");
        }
    }
    // The grid spans the limit: both verdicts occur (else the checks above prove little).
    assert!(t.rows.iter().any(|r| cell(r, "verdict") == "PASS"));
    assert!(t.rows.iter().any(|r| cell(r, "verdict") == "FAIL"));

    // The paper's point equals `hpea impact`.
    let e = t
        .rows
        .iter()
        .find(|r| {
            cell(r, "actuator") == "electric"
                && val(r, "speed_m_per_s") == 0.25
                && val(r, "contact_distance_m") == 0.7
        })
        .expect("the electric row at 0.25 m/s, 0.7 m");
    let impact_args = ["impact", "--actuator", "electric", "--format", "json"];
    let impact: Value = serde_json::from_str(&sb.ok(&impact_args)).expect("impact JSON");
    let direct = num(&impact[0], "peak_force_n");
    let swept = val(e, "peak_force_n");
    assert!(
        (swept - direct).abs() <= 1e-3 * direct,
        "sweep {swept} N vs impact {direct} N"
    );

    // The summary agrees with the rows.
    let s = sb.json("out/summary.json");
    assert_eq!(s["total_points"], 18, "{s:#}");
    assert_eq!(s["points"], 18, "{s:#}");
    let groups = s["groups"].as_object().expect("groups");
    assert_eq!(groups.len(), 3, "{s:#}");
    for a in ACTUATORS {
        let g = &groups[&format!("{a}/skull-and-forehead")];
        let count = |v: &str| {
            t.rows
                .iter()
                .filter(|r| cell(r, "actuator") == a && cell(r, "verdict") == v)
                .count() as u64
        };
        assert_eq!(g["points"], 6, "{a}: {g:#}");
        for (key, v) in [
            ("pass", "PASS"),
            ("fail", "FAIL"),
            ("not_permissible", "NOT-PERMISSIBLE"),
            ("inconclusive", "INCONCLUSIVE"),
            ("error", "ERROR"),
        ] {
            assert_eq!(g[key].as_u64(), Some(count(v)), "{a} {key}: {g:#}");
        }
    }

    sb.assert_svg("out/peak_force.svg");
    sb.assert_svg("out/max_passing_speed.svg");
}

// ---------------------------------------------------------------------------------------
// 2. Determinism
// ---------------------------------------------------------------------------------------

#[test]
fn results_are_byte_identical_whatever_the_thread_count() {
    let sb = Sandbox::new("threads");
    let mut one = sweep_args("t1", &SWEEP_60);
    one.extend(["--threads", "1"]);
    let mut two = sweep_args("t2", &SWEEP_60);
    two.extend(["--threads", "2"]);
    sb.ok(&one);
    sb.ok(&two);
    assert_eq!(sb.csv("t1/results.csv").rows.len(), 60);
    assert!(
        sb.bytes("t1/results.csv") == sb.bytes("t2/results.csv"),
        "results.csv differs between --threads 1 and 2"
    );
    assert!(
        sb.bytes("t1/summary.json") == sb.bytes("t2/summary.json"),
        "summary.json differs between --threads 1 and 2"
    );
}

// ---------------------------------------------------------------------------------------
// 3. Shards and merge
// ---------------------------------------------------------------------------------------

/// Runs the 60-point sweep whole into `single` and as three shards into `d1`..`d3`.
fn single_and_shards(sb: &Sandbox) {
    sb.ok(&sweep_args("single", &SWEEP_60));
    for k in 1..=3 {
        let dir = format!("d{k}");
        let shard = format!("{k}/3");
        let mut args = sweep_args(&dir, &SWEEP_60);
        args.extend(["--shard", &shard]);
        let text = sb.ok(&args);
        assert!(text.contains("20 of 60 points"), "{text}");
        let t = sb.csv(&format!("{dir}/results.csv"));
        assert_eq!(t.rows.len(), 20, "shard {shard}");
        for r in &t.rows {
            let i: u64 = cell(r, "index").parse().expect("index");
            assert_eq!(i % 3, k - 1, "shard {shard} holds index {i}");
        }
    }
}

#[test]
fn merged_shards_equal_a_single_run() {
    let sb = Sandbox::new("shards");
    single_and_shards(&sb);
    let text = sb.ok(&["merge", "d1", "d2", "d3", "--out", "m"]);
    assert!(text.contains("60 of 60"), "{text}");
    assert!(!text.contains("missing"), "{text}");
    assert!(
        sb.bytes("m/results.csv") == sb.bytes("single/results.csv"),
        "merged results.csv differs from the single run's"
    );
    // The summaries agree but for the list of shards and the files written (the single run
    // also wrote its plots).
    let mut merged = sb.json("m/summary.json");
    let mut single = sb.json("single/summary.json");
    assert_eq!(merged["shards"], serde_json::json!(["1/3", "2/3", "3/3"]));
    assert_eq!(
        merged["manifest"]["files"],
        serde_json::json!(["results.csv", "summary.json"])
    );
    for s in [&mut merged, &mut single] {
        s["shards"] = Value::Null;
        s["manifest"]["files"] = Value::Null;
    }
    assert_eq!(merged, single);
}

#[test]
fn merging_some_shards_is_refused_and_allowed_only_as_incomplete() {
    let sb = Sandbox::new("partial");
    single_and_shards(&sb);
    assert_one_line_bad_input_in(
        &sb,
        &["merge", "d1", "d3", "--out", "m"],
        &[
            "shard 2/3",
            "missing",
            "20 of 60 points",
            "--allow-incomplete",
        ],
    );
    assert!(!sb.path("m").join("results.csv").exists());
    let text = sb.ok(&["merge", "d1", "d3", "--out", "m", "--allow-incomplete"]);
    assert!(text.contains("INCOMPLETE"), "{text}");
    assert!(text.contains("20 points missing (shards 2/3)"), "{text}");
    let t = sb.csv("m/results.csv");
    assert_eq!(t.rows.len(), 40);
    let indices: Vec<u64> = t
        .rows
        .iter()
        .map(|r| cell(r, "index").parse().expect("index"))
        .collect();
    assert!(indices.windows(2).all(|w| w[0] < w[1]), "{indices:?}");
    assert!(indices.iter().all(|i| i % 3 != 1), "{indices:?}");
    let s = sb.json("m/summary.json");
    assert_eq!(s["points"], 40, "{s:#}");
    assert_eq!(s["total_points"], 60, "{s:#}");
    assert_eq!(s["manifest"]["complete"], false, "{s:#}");
    assert_eq!(s["missing_points"], 20, "{s:#}");
    let missing: Vec<u64> = (0..60).filter(|i| i % 3 == 1).collect();
    assert_eq!(s["missing_indices"], serde_json::json!(missing), "{s:#}");
    // A partial merge is not a shard: it cannot be merged again.
    assert_one_line_bad_input_in(
        &sb,
        &["merge", "m", "d2", "--out", "m2"],
        &["m", "marked incomplete"],
    );
}

#[test]
fn merging_a_shard_twice_is_an_error() {
    let sb = Sandbox::new("twice");
    single_and_shards(&sb);
    assert_one_line_bad_input_in(
        &sb,
        &["merge", "d1", "d2", "d3", "d1", "--out", "m"],
        &["d1", "shard 1/3 is given twice"],
    );
}

#[test]
fn rejected_merge_writes_no_results() {
    let sb = Sandbox::new("twice-partial");
    single_and_shards(&sb);
    let out = sb.hpea(&["merge", "d1", "d1", "--out", "m"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        !sb.path("m/results.csv").exists(),
        "bad input must not yield a result, but m/results.csv holds:\n{}",
        sb.read("m/results.csv")
    );
}

/// Every file of `dir` and its bytes.
fn snapshot(sb: &Sandbox, dir: &str) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    for e in std::fs::read_dir(sb.path(dir)).expect("list the directory") {
        let e = e.expect("a directory entry");
        let name = e.file_name().to_string_lossy().into_owned();
        files.insert(name.clone(), sb.bytes(&format!("{dir}/{name}")));
    }
    files
}

/// `merge d1 d2 d3 --out d1` overwrote shard 1 with the merged result (exit 0). An output
/// that is an input, lies inside one or contains one is refused, however it is spelt (a
/// symbolic link, `..` through a directory that does not exist), also with `--force`, and
/// the shards are left as they were.
#[test]
fn merging_into_or_around_an_input_is_refused_and_changes_nothing() {
    let sb = Sandbox::new("into-input");
    single_and_shards(&sb);
    std::os::unix::fs::symlink(sb.path("d1"), sb.path("link")).expect("symlink");
    let before: Vec<_> = ["d1", "d2", "d3"].map(|d| snapshot(&sb, d)).into();
    for (out, how) in [
        ("d1", "is the input d1"),
        ("link", "is the input d1"),
        ("nothing/../d1", "is the input d1"),
        ("d2/new", "lies inside the input d2"),
        (".", "contains the input d1"),
    ] {
        let mut args = vec!["merge", "d1", "d2", "d3", "--out", out];
        if out == "." {
            // The sandbox holds other files: past the refusal of a foreign directory.
            args.push("--force");
        }
        assert_one_line_bad_input_in(&sb, &args, &[how, "write it to a directory of its own"]);
        let after: Vec<_> = ["d1", "d2", "d3"].map(|d| snapshot(&sb, d)).into();
        assert!(before == after, "merge --out {out} changed a shard");
    }
    assert!(
        !sb.path("d2/new").exists(),
        "a refused merge made its output"
    );
}

// ---------------------------------------------------------------------------------------
// 4. Body regions and contact types
// ---------------------------------------------------------------------------------------

#[test]
fn free_head_is_not_permissible_and_free_chest_has_the_transient_limit() {
    let sb = Sandbox::new("regions");
    let args = [
        "sweep",
        "--out",
        "out",
        "--speeds",
        "0.1,0.25",
        "--body-regions",
        "skull-and-forehead,chest",
        "--constrained",
        "false",
    ];
    sb.ok(&args);
    let t = sb.csv("out/results.csv");
    assert_eq!(
        t.rows.len(),
        3 * 2 * 2,
        "3 actuators x 2 regions x 2 speeds"
    );
    let (mut skull, mut chest) = (0, 0);
    for r in &t.rows {
        assert_eq!(cell(r, "contact_type"), "transient", "{r:?}");
        match cell(r, "body_region") {
            "skull-and-forehead" => {
                skull += 1;
                assert_eq!(cell(r, "verdict"), "NOT-PERMISSIBLE", "{r:?}");
                assert_eq!(cell(r, "limit_n"), "", "{r:?}");
                assert_eq!(cell(r, "margin_n"), "", "{r:?}");
                assert!(cell(r, "note").contains("not permissible"), "{r:?}");
            }
            "chest" => {
                chest += 1;
                assert_eq!(val(r, "limit_n"), 280.0, "2 x 140 N: {r:?}");
                assert_ne!(cell(r, "verdict"), "NOT-PERMISSIBLE", "{r:?}");
            }
            other => panic!("unexpected region {other}: {r:?}"),
        }
    }
    assert_eq!((skull, chest), (6, 6));
    let s = sb.json("out/summary.json");
    for a in ACTUATORS {
        let g = &s["groups"][format!("{a}/skull-and-forehead")];
        assert_eq!(g["not_permissible"], 2, "{a}: {g:#}");
        assert_eq!(g["pass"], 0, "{a}: {g:#}");
    }
    assert_ne!(s["overall_verdict"], "PASS", "{s:#}");
}

// ---------------------------------------------------------------------------------------
// 5. A sweep over a scene's contact points
// ---------------------------------------------------------------------------------------

#[test]
fn scene_sweep_uses_the_scene_contacts() {
    let sb = Sandbox::new("scene-sweep");
    let file = scenario("two-link-payload.toml");
    let args = [
        "sweep",
        &file,
        "--out",
        "s",
        "--speeds",
        "0.1,0.3",
        "--payloads-kg",
        "0",
    ];
    sb.ok(&args);
    let t = sb.csv("s/results.csv");
    assert_eq!(
        t.rows.len(),
        3 * 3 * 2,
        "3 actuators x 3 contacts x 2 speeds"
    );
    let mut labels: Vec<&str> = t.rows.iter().map(|r| cell(r, "contact_point")).collect();
    labels.sort_unstable();
    labels.dedup();
    assert_eq!(labels, ["chest", "hand", "head"]);
    for r in &t.rows {
        let (region, contact_type) = match cell(r, "contact_point") {
            "head" => ("skull-and-forehead", "quasi-static"),
            "hand" => ("hand-and-fingers", "transient"),
            "chest" => ("chest", "transient"),
            other => panic!("unexpected contact point {other}"),
        };
        assert_eq!(cell(r, "body_region"), region, "{r:?}");
        assert_eq!(cell(r, "contact_type"), contact_type, "{r:?}");
        assert_eq!(val(r, "payload_kg"), 0.0, "{r:?}");
    }
    sb.assert_svg("s/cell.svg");

    // The lever arms are the scene's.
    let scene: Value =
        serde_json::from_str(&sb.ok(&["scene", &file, "--format", "json"])).expect("scene JSON");
    for c in scene["first_contacts"].as_array().expect("first_contacts") {
        let body = c["body"].as_str().expect("body");
        let d = num(c, "lever_arm_m");
        for r in t.rows.iter().filter(|r| cell(r, "contact_point") == body) {
            let swept = val(r, "contact_distance_m");
            assert!((swept - d).abs() <= 1e-12, "{body}: {swept} vs {d}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// 6. `hpea scene`
// ---------------------------------------------------------------------------------------

#[test]
fn scene_lists_the_first_contacts_and_plots_the_cell() {
    let sb = Sandbox::new("scene");
    let file = scenario("two-link-payload.toml");
    let v: Value =
        serde_json::from_str(&sb.ok(&["scene", &file, "--format", "json"])).expect("scene JSON");
    let contacts = v["first_contacts"].as_array().expect("first_contacts");
    let names: Vec<&str> = contacts
        .iter()
        .map(|c| c["body"].as_str().expect("body"))
        .collect();
    assert_eq!(names, ["hand", "chest", "head"], "{v:#}");
    let angles: Vec<f64> = contacts.iter().map(|c| num(c, "sweep_angle_rad")).collect();
    assert!(angles.windows(2).all(|w| w[0] <= w[1]), "{angles:?}");
    let arms: Vec<f64> = contacts.iter().map(|c| num(c, "lever_arm_m")).collect();
    assert!(arms.iter().all(|&d| d.is_finite() && d > 0.0), "{arms:?}");
    assert!(
        arms[2] < arms[0] && arms[2] < arms[1],
        "head not the shortest: {arms:?}"
    );
    assert_eq!(contacts[2]["constrained"], true, "{v:#}");

    let text = sb.ok(&["scene", &file, "--plot", "cell.svg"]);
    assert!(text.contains("wrote cell.svg"), "{text}");
    sb.assert_svg("cell.svg");
}

// ---------------------------------------------------------------------------------------
// 7. `hpea max-speed`
// ---------------------------------------------------------------------------------------

#[test]
fn max_speed_of_the_clamped_head_beside_the_annex_a_and_two_body_speeds() {
    let sb = Sandbox::new("max-speed");
    // Every speed is observed until settled (the default).
    let args = [
        "max-speed",
        "--actuator",
        "electric",
        "--body-region",
        "skull-and-forehead",
        "--format",
        "json",
    ];
    let m: Value = serde_json::from_str(&sb.ok(&args)).expect("max-speed JSON");
    let v = num(&m, "max_speed_m_per_s");
    let annex = num(&m, "annex_a_max_speed_m_per_s");
    let cover = num(&m, "two_body_with_cover_max_speed_m_per_s");
    assert!(m.get("closed_form_max_speed_m_per_s").is_none(), "{m:#}");
    assert!(v.is_finite() && v > 0.0, "{m:#}");
    assert_eq!(m["converged"], true, "{m:#}");
    assert_eq!(m["contact_type"], "quasi-static", "{m:#}");
    assert_eq!(m["lowest_non_pass_verdict"], "FAIL", "{m:#}");
    // Annex A for the clamped head, by hand: 130 N / sqrt(m_R k), m_R = 0.968/0.49 kg,
    // k = 150 000 N/m: 0.23881 m/s; with the 25 kN/m cover in series 0.63184 m/s.
    assert!((annex - 0.23881).abs() < 1e-4, "{m:#}");
    assert!((cover - 0.63184).abs() < 1e-4, "{m:#}");
    // The controller keeps pushing: the simulated limit is below the free two-body mass's.
    assert!(
        v < cover,
        "simulated {v} m/s, two-body with cover {cover} m/s"
    );
    let table = sb.ok(&args[..args.len() - 2]);
    assert!(
        table.contains("ISO/TS 15066 Annex A") && table.contains("two-body with the cover"),
        "{table}"
    );
}

#[test]
fn max_speed_of_a_free_head_is_none() {
    let sb = Sandbox::new("max-speed-free");
    let args = [
        "max-speed",
        "--actuator",
        "electric",
        "--body-region",
        "skull-and-forehead",
        "--constrained",
        "false",
        "--format",
        "json",
    ];
    let m: Value = serde_json::from_str(&sb.ok(&args)).expect("max-speed JSON");
    assert!(m["max_speed_m_per_s"].is_null(), "{m:#}");
    assert_eq!(m["contact_type"], "transient", "{m:#}");
    let note = m["note"].as_str().expect("note");
    assert!(note.contains("not permissible"), "{m:#}");
}

// ---------------------------------------------------------------------------------------
// 8. Bad input
// ---------------------------------------------------------------------------------------

#[test]
fn bad_sweep_options_are_rejected_before_anything_is_written() {
    // (extra arguments, what the message must mention)
    let cases: [(&[&str], &[&str]); 20] = [
        // A value listed twice would be simulated and counted twice.
        (
            &["--speeds", "0.1,0.1,0.2"],
            &["--speeds", "0.1", "more than once"],
        ),
        (
            &["--speeds", "0.1:0.1:3"],
            &["--speeds", "0.1", "more than once"],
        ),
        (
            &["--actuators", "electric,electric"],
            &["actuators", "electric", "more than once"],
        ),
        (
            &["--body-regions", "chest,chest"],
            &["body regions", "chest", "more than once"],
        ),
        (
            &["--contact-distances", "0.5,0.5"],
            &["--contact-distances", "0.5", "more than once"],
        ),
        (
            &["--payloads-kg", "0,1,0"],
            &["--payloads-kg", "0", "more than once"],
        ),
        // Too many points: one bound and one message, checked before an axis is expanded.
        (
            &["--speeds", "0:1:100000000000"],
            &["sweep size", "at most 1000000000 points"],
        ),
        (
            &[
                "--speeds",
                "0:1:100000",
                "--contact-distances",
                "0.1:1:100000",
            ],
            &[
                "sweep size",
                "30000000000 points",
                "at most 1000000000 points",
            ],
        ),
        (
            &[
                "--speeds",
                "0:1:18446744073709551615",
                "--payloads-kg",
                "0:1:3",
            ],
            &[
                "sweep size",
                "more than 2^64 points",
                "at most 1000000000 points",
            ],
        ),
        (&["--speeds", "0.1,abc"], &["--speeds", "0.1,abc"]),
        (&["--speeds", "1:0:0"], &["--speeds", "1:0:0"]),
        (&["--speeds", "-1"], &["speeds", "-1"]),
        (&["--contact-distances", "0"], &["contact distances", "0"]),
        (&["--payloads-kg", "-1"], &["payloads", "-1"]),
        (
            &["--actuators", "electric,steam"],
            &["--actuators", "steam"],
        ),
        (&["--body-regions", "knee"], &["--body-regions", "knee"]),
        (&["--threads", "0"], &["--threads", "0"]),
        (&["--shard", "0/2"], &["--shard", "0/2"]),
        (&["--shard", "4/3"], &["--shard", "4/3"]),
        (&["--shard", "abc"], &["--shard", "abc"]),
    ];
    for (extra, needles) in cases {
        let sb = Sandbox::new("bad-sweep");
        let mut args = vec!["sweep", "--out", "bad"];
        args.extend_from_slice(extra);
        assert_one_line_bad_input_in(&sb, &args, needles);
        assert!(
            !sb.path("bad").exists(),
            "hpea {args:?}: bad input created the output directory"
        );
    }
}

#[test]
fn duplicate_values_in_a_scenario_sweep_are_rejected() {
    for (section, needles) in [
        ("speeds_m_per_s = [0.1, 0.2, 0.1]", ["speeds", "0.1"]),
        ("payloads_kg = [1.0, 1.0]", ["payloads", "1"]),
        (
            "actuators = [\"hybrid\", \"hybrid\"]",
            ["actuators", "hybrid"],
        ),
        (
            "body_regions = [\"chest\", \"chest\"]",
            ["body regions", "chest"],
        ),
        (
            "contact_distances_m = [0.5, 0.5]",
            ["contact distances", "0.5"],
        ),
    ] {
        let sb = Sandbox::new("dup-file");
        sb.write("s.toml", &format!("[sweep]\n{section}\n"));
        assert_one_line_bad_input_in(&sb, &["sweep", "s.toml", "--out", "o"], &needles);
        assert!(
            !sb.path("o").exists(),
            "{section}: bad input created the output directory"
        );
    }
}

#[test]
fn sweep_without_out_is_a_usage_error() {
    let sb = Sandbox::new("no-out");
    assert_bad_input_in(&sb, &["sweep", "--speeds", "0.25"], &["--out"]);
}

#[test]
fn merge_of_a_directory_without_results_is_rejected() {
    let sb = Sandbox::new("merge-empty");
    std::fs::create_dir_all(sb.path("empty")).expect("mkdir");
    assert_one_line_bad_input_in(&sb, &["merge", "empty", "--out", "m"], &["results.csv"]);
    assert!(!sb.path("m/results.csv").exists());
}

#[test]
fn scene_of_a_scenario_without_a_scene_is_rejected() {
    let sb = Sandbox::new("no-scene");
    assert_one_line_bad_input_in(
        &sb,
        &["scene", &scenario("paper-fig7.toml")],
        &["no [scene] section"],
    );
}

#[test]
fn max_speed_with_an_unknown_region_is_rejected() {
    let sb = Sandbox::new("max-speed-knee");
    assert_one_line_bad_input_in(
        &sb,
        &[
            "max-speed",
            "--actuator",
            "electric",
            "--body-region",
            "knee",
        ],
        &["--body-region", "knee"],
    );
}

// ---------------------------------------------------------------------------------------
// 8. Merges lose nothing and invent nothing; runs are all or nothing
// ---------------------------------------------------------------------------------------

/// A small sweep: one actuator, 3 speeds x 2 distances = 6 points.
const SWEEP_6: [&str; 6] = [
    "--actuators",
    "electric",
    "--speeds",
    "0.3,0.5,0.7",
    "--contact-distances",
    "0.5,0.7",
];

/// Runs `grid` as shards `1/n`..`n/n` into `{prefix}1`..`{prefix}n`.
fn shards(sb: &Sandbox, prefix: &str, n: u64, grid: &[&str]) {
    for k in 1..=n {
        let (dir, shard) = (format!("{prefix}{k}"), format!("{k}/{n}"));
        let mut args = sweep_args(&dir, grid);
        args.extend(["--shard", &shard]);
        sb.ok(&args);
    }
}

/// Copies the files of directory `from` into a new directory `to`.
fn copy_dir(sb: &Sandbox, from: &str, to: &str) {
    std::fs::create_dir_all(sb.path(to)).expect("mkdir");
    for e in std::fs::read_dir(sb.path(from)).expect("read_dir") {
        let e = e.expect("entry");
        std::fs::copy(e.path(), sb.path(to).join(e.file_name())).expect("copy");
    }
}

/// Rewrites `file` (CSV) with `edit` applied to its rows (the header is row 0).
fn edit_csv(sb: &Sandbox, file: &str, edit: impl FnOnce(&mut Vec<Vec<String>>)) {
    let mut rows: Vec<Vec<String>> = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(sb.path(file))
        .expect("open")
        .records()
        .map(|r| r.expect("row").iter().map(str::to_string).collect())
        .collect();
    edit(&mut rows);
    let mut w = csv::Writer::from_path(sb.path(file)).expect("create");
    for r in rows {
        w.write_record(r).expect("write");
    }
    w.flush().expect("flush");
}

fn column(rows: &[Vec<String>], name: &str) -> usize {
    rows[0].iter().position(|h| h == name).expect("column")
}

/// The files in `dir` (names, sorted), hidden ones included.
fn listing(sb: &Sandbox, dir: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(sb.path(dir))
        .expect("read_dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn merging_three_of_four_shards_is_refused_and_a_partial_merge_is_never_a_pass() {
    // The reproduction of issue 9: the missing point is a FAIL (1.5 m/s on the clamped
    // head: 337 N against 130 N), the merged ones are not.
    let sb = Sandbox::new("three-of-four");
    let grid = ["--actuators", "electric", "--speeds", "0.4,0.45,0.5,1.5"];
    let single = sb.hpea(&sweep_args("single", &grid));
    assert_success(&grid, &single);
    let t = sb.csv("single/results.csv");
    assert_eq!(cell(&t.rows[3], "verdict"), "FAIL");
    for k in 1..=4 {
        let (dir, shard) = (format!("s{k}"), format!("{k}/4"));
        let mut args = sweep_args(&dir, &grid);
        args.extend(["--shard", &shard]);
        let text = sb.ok(&args);
        // A shard alone is never the sweep's PASS.
        assert!(!text.contains("overall verdict PASS"), "{text}");
    }
    assert_one_line_bad_input_in(
        &sb,
        &["merge", "s1", "s2", "s3", "--out", "m"],
        &["shard 4/4", "missing", "1 of 4 points"],
    );
    assert!(
        !sb.path("m").exists(),
        "a refused merge created its output directory"
    );
    let text = sb.ok(&[
        "merge",
        "s1",
        "s2",
        "s3",
        "--out",
        "m",
        "--allow-incomplete",
    ]);
    assert!(
        text.contains("1 points missing (shards 4/4), indices 3"),
        "{text}"
    );
    let s = sb.json("m/summary.json");
    let merged: Vec<String> = sb
        .csv("m/results.csv")
        .rows
        .iter()
        .map(|r| cell(r, "verdict").to_string())
        .collect();
    // At best INCONCLUSIVE: the worse of the merged rows' worst and INCONCLUSIVE.
    let order = ["PASS", "INCONCLUSIVE", "FAIL", "NOT-PERMISSIBLE", "ERROR"];
    let rank = |v: &str| order.iter().position(|o| *o == v).expect("verdict");
    let want = merged
        .iter()
        .map(|v| rank(v.as_str()))
        .max()
        .unwrap_or(1)
        .max(1);
    assert_eq!(s["overall_verdict"], order[want], "{s:#}");
    assert!(
        text.contains(&format!("overall verdict {}", order[want])),
        "{text}"
    );
    assert_eq!(s["missing_indices"], serde_json::json!([3]), "{s:#}");
    assert_eq!(s["missing_shards"], serde_json::json!(["4/4"]), "{s:#}");
    assert_eq!(s["manifest"]["complete"], false, "{s:#}");
    for g in s["groups"].as_object().expect("groups").values() {
        assert!(g["max_all_pass_speed_m_per_s"].is_null(), "{s:#}");
    }
    // With the fourth shard the merge is the single run.
    sb.ok(&["merge", "s1", "s2", "s3", "s4", "--out", "all"]);
    assert!(sb.bytes("all/results.csv") == sb.bytes("single/results.csv"));
    assert_eq!(sb.json("all/summary.json")["overall_verdict"], "FAIL");
}

#[test]
fn shards_of_different_sweeps_are_refused() {
    let sb = Sandbox::new("different");
    shards(&sb, "a", 2, &SWEEP_6);
    // The same number of points, another speed grid.
    let mut other = SWEEP_6;
    other[3] = "0.3,0.5,0.8";
    shards(&sb, "b", 2, &other);
    other[3] = "0.3,0.5";
    shards(&sb, "c", 2, &other);
    let mut window = SWEEP_6.to_vec();
    window.extend(["--window", "0.2"]);
    shards(&sb, "w", 2, &window);
    shards(&sb, "t", 3, &SWEEP_6);
    for (dirs, needles) in [
        (["a1", "b2"], ["b2", "different sweep", "spec_sha256"]),
        (["a1", "c2"], ["c2", "different sweep", "total_points"]),
        (["a1", "w2"], ["w2", "different sweep", "spec_sha256"]),
        (["a1", "t2"], ["t2", "shard 2/3", "split"]),
    ] {
        let args = ["merge", dirs[0], dirs[1], "--out", "m"];
        assert_one_line_bad_input_in(&sb, &args, &needles);
        assert!(
            !sb.path("m").exists(),
            "{dirs:?}: a refused merge wrote its output"
        );
    }
    sb.ok(&["merge", "a1", "a2", "--out", "m"]);
}

#[test]
fn tampered_truncated_or_unfinished_shards_are_refused() {
    let sb = Sandbox::new("tamper");
    shards(&sb, "d", 2, &SWEEP_6);
    // Shard 2/2 holds indices 1, 3, 5 (rows 1-3 of its results.csv).
    type Edit = Box<dyn Fn(&Sandbox, &str)>;
    let csv_edit = |f: fn(&mut Vec<Vec<String>>)| -> Edit {
        Box::new(move |sb: &Sandbox, dir: &str| edit_csv(sb, &format!("{dir}/results.csv"), f))
    };
    let set = |row: usize, col: &'static str, value: &'static str| -> Edit {
        Box::new(move |sb: &Sandbox, dir: &str| {
            edit_csv(sb, &format!("{dir}/results.csv"), |r| {
                let c = column(r, col);
                r[row][c] = value.into();
            })
        })
    };
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "index out of range",
            set(1, "index", "1001"),
            &["row 1", "index 1001 is out of range", "6 points"],
        ),
        (
            "index of another shard",
            set(2, "index", "2"),
            &["row 2", "index 2 does not belong to shard 2/2"],
        ),
        (
            "unknown verdict",
            set(1, "verdict", "MAYBE"),
            &["row 1", "unknown verdict `MAYBE`", "PASS, INCONCLUSIVE"],
        ),
        (
            "unparsable number",
            set(3, "peak_force_n", "lots"),
            &["row 3", "does not parse"],
        ),
        (
            "duplicated row",
            csv_edit(|r| {
                let row = r[1].clone();
                r.insert(2, row);
            }),
            &["results.csv", "row 2", "index 1 appears twice"],
        ),
        (
            "truncated",
            csv_edit(|r| {
                r.pop();
            }),
            &["results.csv", "2 rows", "says 3", "truncated"],
        ),
        (
            "changed number",
            csv_edit(|r| {
                let c = column(r, "peak_force_n");
                r[1][c] = format!("{}1", r[1][c]);
            }),
            &["results.csv", "SHA-256 differs"],
        ),
        (
            "no summary (an interrupted run)",
            Box::new(|sb: &Sandbox, dir: &str| {
                std::fs::remove_file(sb.path(&format!("{dir}/summary.json"))).expect("rm")
            }),
            &["no summary.json", "interrupted"],
        ),
        (
            "marked incomplete",
            Box::new(|sb: &Sandbox, dir: &str| {
                let path = format!("{dir}/summary.json");
                let mut s = sb.json(&path);
                s["manifest"]["complete"] = Value::Bool(false);
                sb.write(&path, &s.to_string());
            }),
            &["marked incomplete"],
        ),
    ];
    for (i, (what, edit, needles)) in cases.iter().enumerate() {
        let dir = format!("t{i}");
        copy_dir(&sb, "d2", &dir);
        edit(&sb, &dir);
        let out = format!("m{i}");
        let err = assert_one_line_bad_input_in(&sb, &["merge", "d1", &dir, "--out", &out], needles);
        assert!(
            err.contains(&dir),
            "{what}: the message must name the shard: {err}"
        );
        assert!(
            !sb.path(&out).exists(),
            "{what}: a refused merge wrote {out}"
        );
    }
}

#[test]
fn a_rerun_into_the_same_directory_leaves_no_stale_file() {
    let sb = Sandbox::new("rerun");
    sb.ok(&sweep_args("o", &SWEEP_60));
    let first = listing(&sb, "o");
    assert!(
        first.contains(&"max_passing_speed.svg".to_string()),
        "{first:?}"
    );
    // A file the tool did not write stays.
    sb.write("o/notes.txt", "mine");
    sb.write("o/.keep", "");
    // A shard writes no plots: every plot of the earlier run goes.
    let mut args = sweep_args("o", &SWEEP_6);
    args.extend(["--shard", "1/2"]);
    sb.ok(&args);
    assert_eq!(
        listing(&sb, "o"),
        [".keep", "notes.txt", "results.csv", "summary.json"],
        "stale files of the earlier run"
    );
    assert_eq!(
        sb.json("o/summary.json")["manifest"]["files"],
        serde_json::json!(["results.csv", "summary.json"])
    );
}

#[test]
fn a_rerun_into_a_scene_directory_removes_the_cell_plot() {
    let sb = Sandbox::new("rerun-scene");
    let scene = scenario("paper-single-link-scene.toml");
    sb.ok(&["sweep", &scene, "--out", "o", "--speeds", "0.25"]);
    assert!(sb.path("o/cell.svg").exists());
    sb.ok(&sweep_args(
        "o",
        &["--speeds", "0.25", "--actuators", "electric"],
    ));
    assert!(!sb.path("o/cell.svg").exists(), "{:?}", listing(&sb, "o"));
}

#[test]
fn an_interrupted_rerun_leaves_the_earlier_run_as_it_was() {
    let sb = Sandbox::new("interrupted");
    sb.ok(&sweep_args("o", &SWEEP_6));
    let (results, summary) = (sb.bytes("o/results.csv"), sb.bytes("o/summary.json"));
    // 600 000 points: minutes of work, killed after a second.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hpea"))
        .args(["sweep", "--out", "o", "--speeds", "0.01:1:10000"])
        .args(["--contact-distances", "0.3:0.9:20"])
        .current_dir(sb.path(""))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn hpea");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(
        child.try_wait().expect("wait").is_none(),
        "the big sweep ended early"
    );
    child.kill().expect("kill");
    child.wait().expect("wait");
    assert!(sb.bytes("o/results.csv") == results, "results.csv changed");
    assert!(
        sb.bytes("o/summary.json") == summary,
        "summary.json changed"
    );
    sb.ok(&["merge", "o", "--out", "m"]);
    // The next run clears the staging directory the killed one left.
    sb.ok(&sweep_args("o", &SWEEP_6));
    let mut files: Vec<String> =
        serde_json::from_value(sb.json("o/summary.json")["manifest"]["files"].clone())
            .expect("files");
    files.sort();
    assert_eq!(listing(&sb, "o"), files, "a stale or hidden file is left");
}

#[test]
fn a_sweep_or_merge_with_error_points_exits_3_and_says_how_many() {
    // At d = 3 m the reflected mass of the pneumatic arm is below its piston's (eq. 42):
    // the model does not apply there and the point is ERROR.
    let sb = Sandbox::new("error-points");
    let grid = [
        "--actuators",
        "pneumatic",
        "--contact-distances",
        "0.7,3",
        "--speeds",
        "0.25",
    ];
    let out = sb.hpea(&sweep_args("o", &grid));
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("1 of 2 points are ERROR"),
        "{}",
        stderr(&out)
    );
    assert!(
        stdout(&out).contains("overall verdict ERROR"),
        "{}",
        stdout(&out)
    );
    let t = sb.csv("o/results.csv");
    assert_eq!(cell(&t.rows[1], "verdict"), "ERROR");
    for k in 1..=2 {
        let (dir, shard) = (format!("s{k}"), format!("{k}/2"));
        let mut args = sweep_args(&dir, &grid);
        args.extend(["--shard", &shard]);
        let code = sb.hpea(&args).status.code();
        assert_eq!(code, Some(if k == 2 { 3 } else { 0 }), "shard {shard}");
    }
    let out = sb.hpea(&["merge", "s1", "s2", "--out", "m"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("1 of 2 points are ERROR"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_report_with_a_bad_sweep_value_writes_nothing() {
    for (section, needles) in [
        ("speeds_m_per_s = [0.1, 20.0]", ["speeds", "20"]),
        (
            "body_regions = [\"chest\", \"chest\"]",
            ["body regions", "chest"],
        ),
        (
            "contact_distances_m = [0.5, 0.5]",
            ["contact distances", "0.5"],
        ),
    ] {
        let sb = Sandbox::new("report-bad");
        sb.write("s.toml", &format!("[sweep]\n{section}\n"));
        assert_bad_input_in(&sb, &["report", "s.toml", "--out", "r"], &needles);
        assert!(!sb.path("r").exists(), "{section}: {:?}", listing(&sb, "r"));
    }
}
