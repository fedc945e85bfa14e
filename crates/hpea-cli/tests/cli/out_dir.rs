//! `--out` into a directory that holds files hpea did not write (issue 24, item 7): every
//! command that writes a directory refuses it (exit status 2, naming the directory and a
//! file in the way, nothing changed) unless `--force`; a new, empty, or earlier hpea output
//! directory is written as before.

use std::collections::BTreeMap;

use crate::common::*;

/// Every file under `dir` (one level) and its bytes.
fn files(sb: &Sandbox, dir: &str) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(sb.path(dir))
        .expect("list the directory")
        .map(|e| {
            let e = e.expect("a directory entry");
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap_or_default(),
            )
        })
        .collect()
}

/// A directory of someone else's: their own results.csv and summary.json.
fn foreign(sb: &Sandbox, dir: &str) {
    std::fs::create_dir_all(sb.path(dir)).expect("mkdir");
    sb.write(&format!("{dir}/results.csv"), "mine,not hpea's\n1,2\n");
    sb.write(
        &format!("{dir}/summary.json"),
        "{\"owner\": \"someone else\"}\n",
    );
}

fn sandbox() -> Sandbox {
    let sb = Sandbox::new("out-dir");
    sb.write("arm.urdf", crate::check_trajectory::ARM);
    sb.write("cell.toml", &crate::check_trajectory::cell("", ""));
    for k in ["1", "2"] {
        let args = [
            "sweep",
            "--out",
            &format!("shard{k}"),
            "--speeds",
            "0.2,0.3",
            "--contact-distances",
            "0.5",
            "--actuators",
            "electric",
            "--shard",
            &format!("{k}/2"),
        ];
        let o = sb.hpea(&args);
        assert_success(&args, &o);
    }
    sb
}

/// The commands that write a directory, each with `{out}` for its output directory, and
/// whether it is quick enough to run to the end here (the report runs every validation
/// case: only its refusal is checked).
fn commands() -> Vec<(Vec<&'static str>, bool)> {
    vec![
        (
            vec![
                "sweep",
                "--out",
                "{out}",
                "--speeds",
                "0.2",
                "--contact-distances",
                "0.5",
                "--actuators",
                "electric",
            ],
            true,
        ),
        (vec!["merge", "shard1", "shard2", "--out", "{out}"], true),
        (
            vec!["check-trajectory", "cell.toml", "--out", "{out}"],
            true,
        ),
        (vec!["robustness", "--samples", "1", "--out", "{out}"], true),
        (vec!["report", "--out", "{out}"], false),
    ]
}

fn with_out<'a>(args: &[&'a str], out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v: Vec<&str> = args
        .iter()
        .map(|a| if *a == "{out}" { out } else { a })
        .collect();
    v.extend_from_slice(extra);
    v
}

fn completed(args: &[&str], out: &std::process::Output) {
    assert!(
        matches!(out.status.code(), Some(0) | Some(3)),
        "hpea {args:?}: {:?}\n{}",
        out.status,
        stderr(out)
    );
}

#[test]
fn a_directory_with_foreign_files_is_refused_unless_forced() {
    let sb = sandbox();
    for (i, (args, quick)) in commands().into_iter().enumerate() {
        let out = format!("theirs{i}");
        foreign(&sb, &out);
        let before = files(&sb, &out);
        let run = with_out(&args, &out, &[]);
        let err = assert_one_line_bad_input_in(&sb, &run, &[&out, "--force"]);
        assert!(
            err.contains("results.csv") || err.contains("summary.json"),
            "hpea {run:?}: name a file in the way: {err}"
        );
        assert!(files(&sb, &out) == before, "hpea {run:?} changed {out}");
        if quick {
            let forced = with_out(&args, &out, &["--force"]);
            completed(&forced, &sb.hpea(&forced));
            assert!(files(&sb, &out) != before, "hpea {forced:?} wrote nothing");
        }
    }
    // A file where the directory should be: refused, --force or not.
    sb.write("a-file", "x");
    for (args, _) in commands() {
        for extra in [&[][..], &["--force"]] {
            let run = with_out(&args, "a-file", extra);
            assert_one_line_bad_input_in(&sb, &run, &["a-file", "not a directory"]);
        }
    }
}

#[test]
fn new_empty_and_earlier_hpea_directories_are_written() {
    let sb = sandbox();
    for (i, (args, quick)) in commands().into_iter().enumerate() {
        if !quick {
            continue;
        }
        let (new, empty) = (format!("new{i}"), format!("empty{i}"));
        std::fs::create_dir(sb.path(&empty)).expect("mkdir");
        for out in [&new, &empty, &new] {
            // The last: the earlier run's output, recognised by what it wrote.
            let run = with_out(&args, out, &[]);
            completed(&run, &sb.hpea(&run));
        }
        // Each command's output is recognised as hpea's by every other one.
        let other = with_out(&commands()[0].0, &new, &[]);
        completed(&other, &sb.hpea(&other));
    }
}

/// The run without a command always writes `hpea-out`: one with foreign files is refused
/// (before anything is simulated).
#[test]
fn the_default_run_refuses_a_foreign_hpea_out() {
    let sb = Sandbox::new("default-out");
    foreign(&sb, "hpea-out");
    let before = files(&sb, "hpea-out");
    assert_one_line_bad_input_in(&sb, &[], &["hpea-out", "move that directory away"]);
    assert!(files(&sb, "hpea-out") == before);
}
