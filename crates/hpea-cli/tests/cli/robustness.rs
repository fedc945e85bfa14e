//! Output that cannot be written, inputs too large to read, and the wording of bad-input
//! messages (issue 9, item 7).

use std::process::{Command, Stdio};

use crate::common::*;

/// Runs `hpea args` in `sb` with stdout on `/dev/full` (every write fails with ENOSPC).
/// `None` where the system has no `/dev/full`.
fn run_into_dev_full(sb: &Sandbox, args: &[&str]) -> Option<std::process::Output> {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .ok()?;
    Some(
        Command::new(env!("CARGO_BIN_EXE_hpea"))
            .args(args)
            .current_dir(sb.path(""))
            .stdout(Stdio::from(full))
            .stderr(Stdio::piped())
            .output()
            .expect("run hpea"),
    )
}

/// `hpea impact > /dev/full` used to panic (exit status 101).
#[test]
fn a_failed_write_to_stdout_is_exit_1_with_a_message() {
    let sb = Sandbox::new("dev-full");
    for args in [
        &["impact"][..],
        &["impact", "--format", "json"][..],
        &["impact", "--format", "csv", "--actuator", "electric"][..],
        &["validate"][..],
        &["validate", "--format", "json"][..],
        &[
            "sweep",
            "--out",
            "sw",
            "--actuators",
            "electric",
            "--speeds",
            "0.1,0.2",
        ][..],
    ] {
        let Some(out) = run_into_dev_full(&sb, args) else {
            eprintln!("no /dev/full on this system: skipped");
            return;
        };
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "hpea {args:?}:\n{err}");
        assert!(!err.contains("panicked"), "hpea {args:?} panicked:\n{err}");
        assert!(
            err.lines()
                .any(|l| l.starts_with("error:") && l.contains("stdout")),
            "hpea {args:?}: want one error naming stdout, got:\n{err}"
        );
    }
}

/// `hpea impact /dev/zero` used to read until the memory ran out (8.5 GB and growing).
#[test]
fn a_device_or_directory_is_not_read_as_a_scenario() {
    let sb = Sandbox::new("not-a-file");
    if std::path::Path::new("/dev/zero").exists() {
        assert_bad_input_in(
            &sb,
            &["impact", "/dev/zero"],
            &["/dev/zero", "not a regular file"],
        );
    }
    std::fs::create_dir(sb.path("dir")).unwrap();
    assert_bad_input_in(&sb, &["impact", "dir"], &["dir", "a directory"]);
}

/// A file over the 1 MiB limit is refused; one just under it is read (and parsed).
#[test]
fn a_scenario_file_over_the_size_limit_is_refused() {
    let sb = Sandbox::new("too-large");
    let limit = 1 << 20;
    let comment_line = format!("#{}\n", "x".repeat(62)); // 64 bytes
    let big = comment_line.repeat(limit / 64) + "#\n";
    assert!(big.len() > limit);
    sb.write("big.toml", &big);
    let err = assert_bad_input_in(
        &sb,
        &["impact", "big.toml"],
        &["big.toml", "larger than 1048576 bytes"],
    );
    assert!(!err.contains("TOML"), "refused before parsing: {err}");
    let fits = comment_line.repeat(limit / 64 - 1) + "[scenario]\nname = \"fits\"\n";
    assert!(fits.len() <= limit);
    sb.write("fits.toml", &fits);
    let out = sb.hpea(&["impact", "fits.toml", "--actuator", "electric"]);
    assert_success(&["impact", "fits.toml"], &out);
    assert!(stdout(&out).contains("`fits`"), "{}", stdout(&out));
}

/// `--speed 1e308` used to print the value as 309 digits.
#[test]
fn a_huge_value_is_printed_short() {
    let err = assert_bad_input(
        &["impact", "--speed", "1e308"],
        &["`simulation.speed_m_per_s`: 1e308 (allowed:"],
    );
    assert!(err.len() < 200, "message too long: {err}");
    let err = assert_bad_input(&["sweep", "--out", "o", "--speeds", "1e308"], &["1e308"]);
    assert!(err.len() < 200, "message too long: {err}");
    let err = assert_bad_input(&["identify-air", "--theta-deg", "1e300"], &["1e300"]);
    assert!(err.len() < 200, "message too long: {err}");
}

/// `--speed -1` used to say ">= 0" while the check is [0, 10].
#[test]
fn the_range_printed_is_the_range_checked() {
    for (flag, value, range) in [
        ("--speed", "-1", "[0, 10]"),
        ("--speed", "11", "[0, 10]"),
        ("--contact-distance", "-1", "[0.001, 10]"),
        ("--window", "-1", "[1e-6, 60]"),
    ] {
        let err = assert_bad_input(&["impact", flag, value], &[value, range]);
        assert!(!err.contains(">= 0") && !err.contains("> 0"), "{err}");
    }
}

/// `--speed -inf` used to be taken for an unknown flag `-i`.
#[test]
fn a_negative_infinity_is_a_value_not_a_flag() {
    for flag in ["--speed", "--window", "--stop-threshold-n", "--payload-kg"] {
        let err = assert_bad_input(&["impact", flag, "-inf"], &["invalid value for `", "-inf"]);
        assert!(!err.contains("unexpected argument"), "{flag}: {err}");
    }
    assert_bad_input(
        &["impact", "--speed", "-inf"],
        &["`simulation.speed_m_per_s`: -inf"],
    );
}

/// A bad parameter is one message: a nested one used to end in "(allowed: valid)".
#[test]
fn a_bad_parameter_is_one_message_not_nested() {
    let sb = Sandbox::new("nested");
    sb.write(
        "s.toml",
        "[scenario]\nactuators = [\"electric\"]\n[pneumatic]\npiston_equivalent_mass_kg = 1000.0\n",
    );
    let runs: [&[&str]; 3] = [
        &[
            "max-speed",
            "s.toml",
            "--actuator",
            "pneumatic",
            "--body-region",
            "chest",
        ],
        &["impact", "s.toml", "--actuator", "pneumatic"],
        &["sweep", "s.toml", "--out", "o", "--speeds", "-1"],
    ];
    for args in runs {
        let err = assert_bad_input_in(&sb, args, &["invalid value for `"]);
        assert!(!err.contains("(allowed: valid)"), "{args:?}: {err}");
        assert_eq!(
            err.matches("invalid value").count(),
            1,
            "{args:?}: one level of message: {err}"
        );
    }
}
