//! The terminal the binary writes to (issue 24, item 5): a stdout or stderr that is closed
//! (`>&-`) or full (`/dev/full`) never makes it panic (exit status 101). A stdout that cannot
//! be written fails the run (exit status 1, said on stderr); a stderr that cannot be written
//! loses the messages but not the exit status (bad input still exits 2).

use std::fs::File;
use std::process::{Command, Output, Stdio};

use crate::common::*;

/// How one of the standard streams is broken.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Broken {
    StdoutClosed,
    StderrClosed,
    StdoutFull,
    StderrFull,
}

const ALL: [Broken; 4] = [
    Broken::StdoutClosed,
    Broken::StderrClosed,
    Broken::StdoutFull,
    Broken::StderrFull,
];

fn dev_full() -> Stdio {
    Stdio::from(
        File::options()
            .write(true)
            .open("/dev/full")
            .expect("open /dev/full"),
    )
}

/// Runs `hpea args` in `sb` with `broken`; the other stream is captured.
fn run(sb: &Sandbox, args: &[&str], broken: Broken) -> Output {
    let bin = env!("CARGO_BIN_EXE_hpea");
    let mut cmd = match broken {
        // The shell closes the descriptor and then becomes hpea (`exec`), so hpea starts
        // with it closed.
        Broken::StdoutClosed | Broken::StderrClosed => {
            let close = if broken == Broken::StdoutClosed {
                ">&-"
            } else {
                "2>&-"
            };
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("exec \"$0\" \"$@\" {close}"))
                .arg(bin);
            c
        }
        _ => Command::new(bin),
    };
    cmd.args(args).current_dir(sb.path("")).stdin(Stdio::null());
    match broken {
        Broken::StdoutFull => {
            cmd.stdout(dev_full()).stderr(Stdio::piped());
        }
        Broken::StderrFull => {
            cmd.stdout(Stdio::piped()).stderr(dev_full());
        }
        _ => {
            cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
        }
    }
    cmd.output().expect("run hpea")
}

/// `hpea args` with `broken`: never a panic; exit status 1 when stdout cannot be written,
/// else one of `ok` (the statuses of a completed run).
fn check(sb: &Sandbox, args: &[&str], broken: Broken, ok: &[i32]) {
    let out = run(sb, args, broken);
    let (o, e) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    let code = out.status.code();
    let what = format!(
        "hpea {args:?} with {broken:?}: {:?}\nstdout:\n{o}\nstderr:\n{e}",
        code
    );
    assert!(code.is_some(), "killed by a signal: {what}");
    assert_ne!(code, Some(101), "a panic: {what}");
    assert!(
        !o.contains("panicked") && !e.contains("panicked"),
        "a panic: {what}"
    );
    match broken {
        Broken::StdoutClosed | Broken::StdoutFull => {
            assert_eq!(code, Some(1), "stdout cannot be written: want 1: {what}");
            assert!(
                e.contains("cannot write to stdout"),
                "the failure must be told on stderr: {what}"
            );
            if broken == Broken::StdoutClosed {
                assert!(e.contains("closed"), "say that stdout is closed: {what}");
            }
        }
        Broken::StderrClosed | Broken::StderrFull => {
            assert!(
                code.is_some_and(|c| ok.contains(&c)),
                "want one of {ok:?}: {what}"
            );
            if broken == Broken::StderrClosed {
                assert!(!o.is_empty(), "the results still reach stdout: {what}");
            }
        }
    }
}

/// Every subcommand with small valid arguments, with each stream closed and full. The
/// default run (no command: the paper's comparison and a whole report into hpea-out) is
/// left out: it takes minutes in a debug build; `report` runs its code paths.
#[test]
fn no_subcommand_panics_when_stdout_or_stderr_is_closed_or_full() {
    let sb = Sandbox::new("terminal");
    sb.write("arm.urdf", crate::check_trajectory::ARM);
    sb.write("cell.toml", &crate::check_trajectory::cell("", ""));
    sb.write(
        "report.toml",
        "[scenario]\nname = \"io-report\"\nactuators = [\"electric\"]\n\n[sweep]\nspeeds_m_per_s = [0.2]\ncontact_distances_m = [0.5]\n",
    );
    let shard = |k: &str| {
        let out = format!("shard{k}");
        let args = [
            "sweep",
            "--out",
            &out,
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
    };
    shard("1");
    shard("2");
    let scene = scenario("paper-single-link-scene.toml");
    let urdf = format!("{}/../../robots/ur5e.urdf", env!("CARGO_MANIFEST_DIR"));
    // (arguments with `{out}` for a fresh output directory, which streams, exit statuses
    // of a completed run)
    let cases: Vec<(Vec<&str>, &[Broken], &[i32])> = vec![
        (vec!["impact", "--actuator", "electric"], &ALL, &[0]),
        (
            vec![
                "track",
                "--trajectory",
                "sine-1hz",
                "--actuator",
                "hybrid",
                "--duration",
                "0.2",
            ],
            &ALL,
            &[0],
        ),
        (vec!["identify-valves"], &ALL, &[0]),
        (vec!["pressure-track", "--duration", "0.2"], &ALL, &[0]),
        (vec!["identify-air"], &ALL, &[0]),
        (
            vec!["robustness", "--samples", "1", "--out", "{out}"],
            &ALL,
            &[0],
        ),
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
            &ALL,
            &[0],
        ),
        (
            vec!["merge", "shard1", "shard2", "--out", "{out}"],
            &ALL,
            &[0],
        ),
        (
            vec![
                "max-speed",
                "--actuator",
                "electric",
                "--body-region",
                "chest",
                "--contact-distance",
                "0.5",
            ],
            &ALL,
            &[0],
        ),
        (vec!["scene", &scene], &ALL, &[0]),
        (vec!["robot", "info", &urdf], &ALL, &[0]),
        (
            vec!["check-trajectory", "cell.toml", "--out", "{out}"],
            &ALL,
            &[0, 3],
        ),
        // Both run every validation case (tens of seconds in a debug build): once with the
        // stream they write the most to full (validate: the table; report: its progress),
        // and refused at once with stdout closed.
        (
            vec!["validate"],
            &[Broken::StdoutFull, Broken::StdoutClosed],
            &[0],
        ),
        (
            vec!["report", "report.toml", "--out", "{out}"],
            &[Broken::StderrFull, Broken::StdoutClosed],
            &[0],
        ),
    ];
    std::thread::scope(|s| {
        for (i, (args, streams, ok)) in cases.iter().enumerate() {
            for &broken in *streams {
                let sb = &sb;
                s.spawn(move || {
                    let out = format!("out-{i}-{broken:?}");
                    let args: Vec<&str> = args
                        .iter()
                        .map(|a| if *a == "{out}" { out.as_str() } else { a })
                        .collect();
                    check(sb, &args, broken, ok);
                });
            }
        }
    });
}

/// Bad input with stderr full or closed still exits 2 (the message is lost, not the status):
/// `eprintln!` panicked on the full stderr (101).
#[test]
fn bad_input_exits_2_whatever_stderr_is() {
    let sb = Sandbox::new("terminal-bad");
    for args in [
        &["impact", "--speed", "-1"][..],
        &["sweep", "--out", "o", "--speeds", "-1"],
        &["no-such-command"],
    ] {
        for broken in [Broken::StderrFull, Broken::StderrClosed] {
            let out = run(&sb, args, broken);
            assert_eq!(
                out.status.code(),
                Some(2),
                "hpea {args:?} with {broken:?}: {:?}\n{}",
                out.status,
                String::from_utf8_lossy(&out.stdout)
            );
            assert!(out.stdout.is_empty(), "hpea {args:?}: nothing on stdout");
        }
    }
    assert!(!sb.path("o").exists(), "bad input writes nothing");
}
