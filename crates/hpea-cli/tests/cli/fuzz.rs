//! Short runs of the binary on mutated inputs (issue 24): the shipped scenarios, mutated (see
//! `crates/hpea-scenario/tests/fuzz_support`), through `hpea impact` and `hpea sweep` (one
//! grid point), and a one-link cell (its scenario, URDF or trajectory CSV mutated) through
//! `hpea check-trajectory`. Every run exits 0, 1, 2 or 3 (never 101, the status of a panic,
//! nor a signal), never prints "panicked", and ends within [`LIMIT`] (else it is killed and
//! the case fails); a run that refuses its input (2) says why in an `error:` line.
//!
//! The cases are drawn from a fixed seed ([`fuzz_support::SEED`]), [`CASES`] per command to
//! keep CI short. Run more, or others, locally:
//!
//! ```text
//! HPEA_FUZZ_CLI_CASES=500 cargo test -p hpea-cli --test cli fuzz::
//! HPEA_FUZZ_CLI_CASES=200 HPEA_FUZZ_SEED=7 cargo test -p hpea-cli --test cli fuzz::sweep
//! ```
//!
//! `HPEA_FUZZ_SHOW=1` (with `-- --nocapture`) prints every run's exit status and stderr.
//!
//! The in-process harness of the parsers, with many more cases, is
//! `crates/hpea-scenario/tests/fuzz.rs`.

#[path = "../../../hpea-scenario/tests/fuzz_support/mod.rs"]
mod fuzz_support;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fuzz_support::*;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::check_trajectory::{cell, ARM};
use crate::common::*;

/// One edit per case (more would mostly be refused by the parser: its harness has them).
/// Runs per command unless `HPEA_FUZZ_CLI_CASES` says otherwise.
const CASES: u32 = 64;

/// The wall-clock bound of one run (a debug binary on a loaded 2-core machine; a run takes
/// 0.1 to 2 s).
const LIMIT: Duration = Duration::from_secs(60);

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped scenarios, sorted, with their text.
fn scenarios() -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(root().join("scenarios"))
        .expect("the scenarios directory")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (
                name,
                std::fs::read_to_string(&p).expect("a shipped scenario"),
            )
        })
        .collect();
    files.sort();
    files
}

/// A sandbox holding copies of `scenarios/` (with `limits/`) and `robots/`, so that the
/// shipped scenarios' relative paths resolve, and `text` as `scenarios/fuzz.toml`.
fn shipped_sandbox(text: &str) -> Sandbox {
    let sb = Sandbox::new("fuzz");
    for dir in ["scenarios", "scenarios/limits", "robots"] {
        std::fs::create_dir_all(sb.path(dir)).expect("a sandbox directory");
        for e in std::fs::read_dir(root().join(dir)).expect("a shipped directory") {
            let p = e.expect("a directory entry").path();
            if p.is_file() {
                std::fs::copy(&p, sb.path(dir).join(p.file_name().unwrap())).expect("copy");
            }
        }
    }
    sb.write("scenarios/fuzz.toml", text);
    sb
}

/// Runs `hpea args` in `sb` with stdout and stderr to files (no pipe to fill), killed at
/// [`LIMIT`]; checks the exit status, the absence of a panic and, for bad input, an
/// `error:` line. Returns the exit status.
fn run_bounded(
    sb: &Sandbox,
    args: &[&str],
    case: &dyn std::fmt::Debug,
) -> Result<i32, TestCaseError> {
    let out = std::fs::File::create(sb.path("fuzz.stdout")).expect("a stdout file");
    let err = std::fs::File::create(sb.path("fuzz.stderr")).expect("a stderr file");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hpea"))
        .args(args)
        .current_dir(sb.path(""))
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("run hpea");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for hpea") {
            break status;
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!(
                "hpea {args:?} {case:?}: still running after {LIMIT:?} (killed)"
            )));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stderr = std::fs::read_to_string(sb.path("fuzz.stderr")).unwrap_or_default();
    let fail = |why: String| {
        TestCaseError::fail(format!("hpea {args:?} {case:?}: {why}\nstderr:\n{stderr}"))
    };
    let code = status
        .code()
        .ok_or_else(|| fail(format!("ended by a signal ({status:?})")))?;
    if !(0..=3).contains(&code) {
        return Err(fail(format!("exit status {code} (want 0, 1, 2 or 3)")));
    }
    if stderr.contains("panicked") {
        return Err(fail("panicked".into()));
    }
    if std::env::var_os("HPEA_FUZZ_SHOW").is_some() {
        println!("hpea {args:?} {case:?}: exit {code}\n{stderr}");
    }
    if code == 2 {
        let line = stderr
            .lines()
            .find(|l| l.starts_with("error:"))
            .ok_or_else(|| fail("exit status 2 without an `error:` line".into()))?;
        located(line.trim_start_matches("error:"), None).map_err(fail)?;
    }
    Ok(code)
}

/// Exit statuses seen, printed with `-- --nocapture`: that the cases reach past the parser.
fn report(what: &str, codes: &[i32]) {
    let count = |c| codes.iter().filter(|&&x| x == c).count();
    println!(
        "{what}: {} runs, exit 0: {}, 1: {}, 2: {}, 3: {}",
        codes.len(),
        count(0),
        count(1),
        count(2),
        count(3)
    );
}

#[test]
fn impact_on_mutated_scenarios_exits_cleanly() {
    let files = scenarios();
    let codes = std::sync::Mutex::new(Vec::new());
    runner(cases_from("HPEA_FUZZ_CLI_CASES", CASES))
        .run(&(0..files.len(), toml_mutations_in(1..=1)), |(f, muts)| {
            let sb = shipped_sandbox(&mutate_toml(&files[f].1, &muts));
            let case = (&files[f].0, &muts);
            let code = run_bounded(
                &sb,
                &["impact", "scenarios/fuzz.toml", "--window", "0.05"],
                &case,
            )?;
            codes.lock().unwrap().push(code);
            Ok(())
        })
        .unwrap();
    report("impact", &codes.into_inner().unwrap());
}

#[test]
fn sweep_on_mutated_scenarios_exits_cleanly() {
    let files = scenarios();
    let codes = std::sync::Mutex::new(Vec::new());
    runner(cases_from("HPEA_FUZZ_CLI_CASES", CASES))
        .run(&(0..files.len(), toml_mutations_in(1..=1)), |(f, muts)| {
            let sb = shipped_sandbox(&mutate_toml(&files[f].1, &muts));
            let case = (&files[f].0, &muts);
            // One grid point: the scenario's own [sweep] axes may be large.
            let code = run_bounded(
                &sb,
                &[
                    "sweep",
                    "scenarios/fuzz.toml",
                    "--out",
                    "out",
                    "--speeds",
                    "0.5",
                    "--contact-distances",
                    "0.5",
                    "--payloads-kg",
                    "0",
                    "--threads",
                    "1",
                ],
                &case,
            )?;
            codes.lock().unwrap().push(code);
            Ok(())
        })
        .unwrap();
    report("sweep", &codes.into_inner().unwrap());
}

/// The one-link arm's motion of `check_trajectory::cell` as a CSV: 0 to 2.4 rad at
/// 0.8 rad/s, every 0.1 s.
fn arm_csv() -> String {
    let mut s = String::from("time_s,j\n");
    for k in 0..=30 {
        let t = 0.1 * k as f64;
        s.push_str(&format!("{t:.1},{:.2}\n", 0.8 * t));
    }
    s
}

/// Which input of the one-link cell a case mutates.
#[derive(Clone, Debug)]
enum CellMutation {
    Scenario(Vec<TomlMutation>),
    Urdf(Vec<UrdfMutation>),
    Csv(Vec<CsvMutation>),
}

#[test]
fn check_trajectory_on_a_mutated_cell_exits_cleanly() {
    // The cell of check_trajectory.rs, its motion read from a CSV (also mutated).
    let with_csv = cell("trajectory = \"arm.csv\"\n", "");
    let motion = "[robot.motion]\nwaypoints = [[0.0], [2.4]]\njoint_speed_rad_per_s = 0.8\nsample_period_s = 0.1\n";
    assert!(with_csv.contains(motion), "the cell's motion block");
    let scenario = with_csv.replace(motion, "");
    let csv = arm_csv();
    let strategy = prop_oneof![
        toml_mutations_in(1..=1).prop_map(CellMutation::Scenario),
        urdf_mutations_in(1..=1).prop_map(CellMutation::Urdf),
        csv_mutations_in(1..=1).prop_map(CellMutation::Csv),
    ];
    let codes = std::sync::Mutex::new(Vec::new());
    runner(cases_from("HPEA_FUZZ_CLI_CASES", CASES))
        .run(&strategy, |m| {
            let sb = Sandbox::new("fuzz-cell");
            let (toml_text, urdf, traj) = match &m {
                CellMutation::Scenario(muts) => {
                    (mutate_toml(&scenario, muts), ARM.to_string(), csv.clone())
                }
                CellMutation::Urdf(muts) => (scenario.clone(), mutate_urdf(ARM, muts), csv.clone()),
                CellMutation::Csv(muts) => {
                    (scenario.clone(), ARM.to_string(), mutate_csv(&csv, muts))
                }
            };
            sb.write("cell.toml", &toml_text);
            sb.write("arm.urdf", &urdf);
            sb.write("arm.csv", &traj);
            let code = run_bounded(&sb, &["check-trajectory", "cell.toml", "--out", "out"], &m)?;
            codes.lock().unwrap().push(code);
            Ok(())
        })
        .unwrap();
    report("check-trajectory", &codes.into_inner().unwrap());
}

/// The unmutated inputs run (exit 0 or 3, a verdict): the refusals are the mutations'.
#[test]
fn unmutated_inputs_run() {
    for (name, text) in scenarios() {
        let sb = shipped_sandbox(&mutate_toml(&text, &[]));
        let code = run_bounded(
            &sb,
            &["impact", "scenarios/fuzz.toml", "--window", "0.05"],
            &name,
        )
        .unwrap();
        assert!(matches!(code, 0 | 3), "{name}: exit status {code}");
    }
    let with_csv = cell("trajectory = \"arm.csv\"\n", "");
    let motion = "[robot.motion]\nwaypoints = [[0.0], [2.4]]\njoint_speed_rad_per_s = 0.8\nsample_period_s = 0.1\n";
    let sb = Sandbox::new("fuzz-cell");
    sb.write(
        "cell.toml",
        &mutate_toml(&with_csv.replace(motion, ""), &[]),
    );
    sb.write("arm.urdf", &mutate_urdf(ARM, &[]));
    sb.write("arm.csv", &mutate_csv(&arm_csv(), &[]));
    let code = run_bounded(
        &sb,
        &["check-trajectory", "cell.toml", "--out", "out"],
        &"cell",
    )
    .unwrap();
    assert!(
        matches!(code, 0 | 3),
        "the one-link cell: exit status {code}"
    );
}
