//! The parsers under mutated inputs (issue 24): every shipped scenario (`scenarios/*.toml`,
//! with the cell a `[robot]` section loads), limit set (`scenarios/limits/*.toml`), URDF
//! (`robots/*.urdf`) and the trajectory CSV (`scenarios/ur5e-cell-trajectory.csv`), mutated
//! (see `fuzz_support`), either loads or fails with an error that locates the problem; it
//! never panics and never runs past a time bound ([`LIMIT`] per case).
//!
//! The cases are drawn from a fixed seed, so CI runs the same ones every time. Run more, or
//! others, locally:
//!
//! ```text
//! HPEA_FUZZ_CASES=100000 cargo test --release -p hpea-scenario --test fuzz
//! HPEA_FUZZ_CASES=5000 HPEA_FUZZ_SEED=7 cargo test -p hpea-scenario --test fuzz urdf
//! ```
//!
//! A failure names the file and the mutations; the same seed and case count reproduce it.
//! `HPEA_FUZZ_SHOW=1` (with `-- --nocapture`) prints every refusal's message, to read them.

mod fuzz_support;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use fuzz_support::*;
use hpea_iso15066::LimitSet;
use hpea_robot::{Robot, Trajectory};
use hpea_scenario::cell::CellSetup;
use hpea_scenario::Scenario;
use proptest::test_runner::TestCaseError;

/// The time bound of one case (a debug build on a loaded 2-core machine; a case takes
/// milliseconds).
const LIMIT: Duration = Duration::from_secs(20);

/// Cases per parser unless `HPEA_FUZZ_CASES` says otherwise.
const CASES: u32 = 1000;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The files of `dir` ending in `ext`, sorted, with their text.
fn shipped(dir: &str, ext: &str) -> Vec<(String, String)> {
    let dir = root().join(dir);
    let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("read {}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (
                name,
                std::fs::read_to_string(&p).expect("read a shipped file"),
            )
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .{ext} files in {}", dir.display());
    files
}

/// What one case did: loaded, or failed with this message.
type Outcome = Result<(), String>;

/// How many cases loaded and how many were refused (printed: `-- --nocapture`), to see
/// that the mutations reach past the first check.
#[derive(Default)]
struct Tally {
    loaded: AtomicUsize,
    refused: AtomicUsize,
}

impl Tally {
    fn report(&self, what: &str) {
        println!(
            "{what}: {} cases loaded, {} refused with a located error",
            self.loaded.load(Ordering::Relaxed),
            self.refused.load(Ordering::Relaxed)
        );
    }
}

/// Checks a guarded case: no panic, no timeout, and an error that locates the problem
/// (naming `origin` when the parser is given one).
fn judge(
    tally: &Tally,
    what: &str,
    case: &dyn std::fmt::Debug,
    outcome: Result<Outcome, Failure>,
    origin: Option<&str>,
) -> Result<(), TestCaseError> {
    match outcome {
        Ok(Ok(())) => {
            tally.loaded.fetch_add(1, Ordering::Relaxed);
            Ok(())
        }
        Ok(Err(message)) => {
            tally.refused.fetch_add(1, Ordering::Relaxed);
            if std::env::var_os("HPEA_FUZZ_SHOW").is_some() {
                println!("{what} {case:?}:\n    {message}");
            }
            located(&message, origin)
                .map_err(|why| TestCaseError::fail(format!("{what} {case:?}: {why}")))
        }
        Err(Failure::Panicked(message)) => Err(TestCaseError::fail(format!(
            "{what} {case:?} panicked: {message}"
        ))),
        Err(Failure::TimedOut(limit)) => Err(TestCaseError::fail(format!(
            "{what} {case:?} ran longer than {limit:?}"
        ))),
    }
}

/// Parses a scenario as `hpea` does (limit sets and the URDF relative to `scenarios/`), and
/// for a scenario with a `[robot]`, loads its cell (URDF, trajectory, person).
fn load_scenario(text: &str, origin: &str) -> Outcome {
    let s = Scenario::from_toml_str_in(text, origin, &root().join("scenarios"))
        .map_err(|e| e.to_string())?;
    s.validated_params().map_err(|e| e.to_string())?;
    if s.robot.is_some() {
        CellSetup::load(&s, None).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Loads a URDF; what loads must be usable (asserted: a broken promise fails the case as a
/// panic does): a finite mass, and at mid-range a mass matrix that is finite or refused.
fn load_urdf(text: &str) -> Outcome {
    let robot = Robot::from_urdf_str(text, &[]).map_err(|e| e.to_string())?;
    let mass = robot.total_mass_kg();
    assert!(mass.is_finite(), "loaded with a total mass of {mass} kg");
    let q: Vec<f64> = robot
        .free_joints()
        .map(|j| match &j.limits {
            Some(l) if l.lower.is_finite() && l.upper.is_finite() => 0.5 * (l.lower + l.upper),
            _ => 0.0,
        })
        .collect();
    if let Ok(m) = robot.mass_matrix(&q) {
        assert!(
            m.iter().all(|x| x.is_finite()),
            "loaded with a non-finite mass matrix at q = {q:?}: {m}"
        );
    }
    Ok(())
}

/// The shipped inputs load unmutated: a mutation's error is the mutation's.
#[test]
fn shipped_inputs_load() {
    for (name, text) in shipped("scenarios", "toml") {
        load_scenario(&text, &name).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for (name, text) in shipped("scenarios/limits", "toml") {
        LimitSet::from_toml_str(&text, &name).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for (name, text) in shipped("robots", "urdf") {
        load_urdf(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let (robot, csv) = trajectory_inputs();
    Trajectory::from_csv_str(&csv, &robot, "t.csv").expect("the shipped trajectory");
}

/// The mutators rewrite the shipped inputs (TOML re-serialized, CSV re-joined) and what
/// they write unmutated still loads: a refusal is the mutation's, not the rewriting's.
#[test]
fn unmutated_rewrites_load() {
    for (name, text) in shipped("scenarios", "toml") {
        load_scenario(&mutate_toml(&text, &[]), &name).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for (name, text) in shipped("scenarios/limits", "toml") {
        LimitSet::from_toml_str(&mutate_toml(&text, &[]), &name)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for (name, text) in shipped("robots", "urdf") {
        load_urdf(&mutate_urdf(&text, &[])).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let (robot, csv) = trajectory_inputs();
    Trajectory::from_csv_str(&mutate_csv(&csv, &[]), &robot, "t.csv")
        .expect("the shipped trajectory, rewritten");
}

/// The guard reports a panic and a hang: the harness can fail.
#[test]
fn the_guard_catches_panics_and_hangs() {
    let panicked = guarded(LIMIT, || -> () { panic!("boom") });
    assert!(matches!(panicked, Err(Failure::Panicked(m)) if m == "boom"));
    let hung = guarded(Duration::from_millis(50), || {
        std::thread::sleep(Duration::from_secs(2))
    });
    assert!(matches!(hung, Err(Failure::TimedOut(_))));
    let t = Tally::default();
    assert!(judge(&t, "x", &0, Ok(Err(" \n".into())), None).is_err());
    assert!(judge(&t, "x", &0, Ok(Err("field a".into())), Some("f.toml")).is_err());
    assert!(judge(
        &t,
        "x",
        &0,
        Ok(Err("f.toml: field a".into())),
        Some("f.toml")
    )
    .is_ok());
}

#[test]
fn mutated_scenarios_load_or_fail_located() {
    let files = Arc::new(shipped("scenarios", "toml"));
    let n = files.len();
    let tally = Tally::default();
    runner(cases(CASES))
        .run(&(0..n, toml_mutations()), |(f, muts)| {
            let (name, text) = &files[f];
            let mutated = mutate_toml(text, &muts);
            let origin = format!("fuzz-{name}");
            let o = origin.clone();
            let outcome = guarded(LIMIT, move || load_scenario(&mutated, &o));
            judge(
                &tally,
                &format!("scenario {name}"),
                &muts,
                outcome,
                Some(&origin),
            )
        })
        .unwrap();
    tally.report("scenarios");
}

#[test]
fn mutated_limit_sets_load_or_fail_located() {
    let files = Arc::new(shipped("scenarios/limits", "toml"));
    let n = files.len();
    let tally = Tally::default();
    runner(cases(CASES))
        .run(&(0..n, toml_mutations()), |(f, muts)| {
            let (name, text) = &files[f];
            let mutated = mutate_toml(text, &muts);
            let origin = format!("fuzz-{name}");
            let o = origin.clone();
            let outcome = guarded(LIMIT, move || {
                LimitSet::from_toml_str(&mutated, &o)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            });
            judge(
                &tally,
                &format!("limit set {name}"),
                &muts,
                outcome,
                Some(&origin),
            )
        })
        .unwrap();
    tally.report("limit sets");
}

#[test]
fn mutated_urdfs_load_or_fail_located() {
    let files = Arc::new(shipped("robots", "urdf"));
    let n = files.len();
    let tally = Tally::default();
    runner(cases(CASES))
        .run(&(0..n, urdf_mutations()), |(f, muts)| {
            let (name, text) = &files[f];
            let mutated = mutate_urdf(text, &muts);
            let outcome = guarded(LIMIT, move || load_urdf(&mutated));
            judge(&tally, &format!("URDF {name}"), &muts, outcome, None)
        })
        .unwrap();
    tally.report("URDFs");
}

/// The UR5e of `scenarios/ur5e-cell.toml` and its trajectory.
fn trajectory_inputs() -> (Robot, String) {
    let robot = Robot::load(&root().join("robots/ur5e.urdf"), &[]).expect("the UR5e");
    let csv = std::fs::read_to_string(root().join("scenarios/ur5e-cell-trajectory.csv"))
        .expect("the shipped trajectory");
    (robot, csv)
}

#[test]
fn mutated_trajectories_load_or_fail_located() {
    let (robot, csv) = trajectory_inputs();
    let robot = Arc::new(robot);
    let tally = Tally::default();
    runner(cases(CASES))
        .run(&csv_mutations(), |muts| {
            let mutated = mutate_csv(&csv, &muts);
            let robot = Arc::clone(&robot);
            let origin = "fuzz-ur5e-cell-trajectory.csv";
            let outcome = guarded(LIMIT, move || {
                let t = Trajectory::from_csv_str(&mutated, &robot, origin)
                    .map_err(|e| e.to_string())?;
                // What loads keeps the reader's promise: times finite, strictly increasing.
                assert!(
                    t.time_s.iter().all(|x| x.is_finite())
                        && t.time_s.windows(2).all(|w| w[0] < w[1]),
                    "loaded times that are not finite and increasing: {:?}",
                    t.time_s
                );
                Ok(())
            });
            judge(&tally, "trajectory", &muts, outcome, Some(origin))
        })
        .unwrap();
    tally.report("trajectories");
}
