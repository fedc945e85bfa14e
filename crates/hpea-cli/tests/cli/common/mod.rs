//! Helpers shared by the end-to-end tests of the `hpea` binary (`tests/cli/*.rs`).
//!
//! Every topic module of the one test binary (`tests/cli/main.rs`) uses them with
//! `use crate::common::*;`.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

/// The actuators `hpea impact` compares, in the order it reports them.
pub const ACTUATORS: [&str; 3] = ["electric", "pneumatic", "hybrid"];

/// A temporary working directory (`tempfile`), removed when dropped.
pub struct Sandbox {
    dir: tempfile::TempDir,
}

impl Sandbox {
    /// A fresh, empty directory named after the test file and `name`.
    pub fn new(name: &str) -> Sandbox {
        let dir = tempfile::Builder::new()
            .prefix(&format!(
                "hpea-{}-test-{name}-",
                env!("CARGO_CRATE_NAME").replace('_', "-")
            ))
            .tempdir()
            .expect("create the test directory");
        Sandbox { dir }
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// Writes `text` to `name` in this directory.
    pub fn write(&self, name: &str, text: &str) {
        std::fs::write(self.path(name), text).expect("write a test input file");
    }

    /// Runs `hpea` with `args` in this directory.
    pub fn hpea(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_hpea"))
            .args(args)
            .current_dir(self.dir.path())
            .output()
            .expect("run hpea")
    }
}

/// Runs `hpea` with `args` in a fresh temporary directory.
pub fn hpea(args: &[&str]) -> Output {
    Sandbox::new("run").hpea(args)
}

pub fn stdout(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).expect("stdout is UTF-8")
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8(out.stderr.clone()).expect("stderr is UTF-8")
}

/// Panics with both streams unless the run exited 0.
pub fn assert_success(args: &[&str], out: &Output) {
    assert!(
        out.status.success(),
        "hpea {args:?} failed with {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        stdout(out),
        stderr(out)
    );
}

/// A scenario file shipped with the workspace (`scenarios/`).
pub fn scenario(name: &str) -> String {
    format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The object of `actuator` in a JSON result array.
pub fn row<'a>(rows: &'a [Value], actuator: &str) -> &'a Value {
    rows.iter()
        .find(|r| r["actuator"] == actuator)
        .unwrap_or_else(|| panic!("no `{actuator}` object in {rows:#?}"))
}

/// A field that must be present (`v[key]` alone cannot tell a null from a missing field).
pub fn field<'a>(v: &'a Value, key: &str) -> &'a Value {
    v.as_object()
        .unwrap_or_else(|| panic!("not a JSON object: {v:#}"))
        .get(key)
        .unwrap_or_else(|| panic!("no field `{key}` in {v:#}"))
}

/// A field that must be a finite number.
pub fn num(v: &Value, key: &str) -> f64 {
    let x = field(v, key)
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v:#}"));
    assert!(x.is_finite(), "`{key}` = {x} is not finite in {v:#}");
    x
}

/// Bad input, run in `sb`: exit status 2, nothing on stdout, one `error:` message on stderr
/// that contains every one of `needles`, and never a panic. Returns stderr.
pub fn assert_bad_input_in(sb: &Sandbox, args: &[&str], needles: &[&str]) -> String {
    let out = sb.hpea(args);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "hpea {args:?}: want exit status 2\nstdout:\n{}\nstderr:\n{err}",
        stdout(&out)
    );
    assert!(
        out.stdout.is_empty(),
        "hpea {args:?}: bad input must print nothing on stdout, got:\n{}",
        stdout(&out)
    );
    assert!(!err.contains("panicked"), "hpea {args:?} panicked:\n{err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "hpea {args:?}: want exactly one error message, got:\n{err}"
    );
    for needle in needles {
        assert!(
            err.contains(needle),
            "hpea {args:?}: the message should mention `{needle}`:\n{err}"
        );
    }
    err
}

/// [`assert_bad_input_in`] in a fresh directory.
pub fn assert_bad_input(args: &[&str], needles: &[&str]) -> String {
    assert_bad_input_in(&Sandbox::new("bad"), args, needles)
}

/// [`assert_bad_input_in`], and stderr holds nothing but that one `error:` line (clap adds
/// a usage block to its errors, so those are checked with [`assert_bad_input_in`]).
pub fn assert_one_line_bad_input_in(sb: &Sandbox, args: &[&str], needles: &[&str]) -> String {
    let err = assert_bad_input_in(sb, args, needles);
    assert_eq!(
        err.lines().filter(|l| !l.trim().is_empty()).count(),
        1,
        "hpea {args:?}: want one line on stderr, got:\n{err}"
    );
    err
}
