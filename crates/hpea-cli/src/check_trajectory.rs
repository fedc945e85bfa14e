//! `hpea check-trajectory`: the power-and-force-limiting check of a URDF robot's motion in
//! a cell with a person (issue 10; the physics and the verdicts are `hpea-cell`'s).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};

use clap::Args;
use hpea_cell::CheckResult;
use hpea_report::trajectory;
use hpea_scenario::cell::CellSetup;
use hpea_scenario::Scenario;

use crate::{Failure, LimitsArg};

/// `hpea check-trajectory`.
#[derive(Args)]
pub struct CheckTrajectoryArgs {
    /// Scenario file (TOML) with `[robot]` and `[person]`.
    scenario: PathBuf,
    /// The motion (CSV: `time_s`, the free joints, optional `segment`) instead of the
    /// scenario's `[robot] trajectory`.
    #[arg(long, value_name = "FILE.csv")]
    trajectory: Option<PathBuf>,
    /// Output directory (results.csv, summary.json, speed_scale.svg, cell.svg, cell_3d.svg).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write into --out even if it holds files that hpea did not write (those of the same
    /// names are replaced) [default: refuse such a directory].
    #[arg(long)]
    force: bool,
    /// Worker threads (default: all cores); the output is the same for any count.
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    limits: LimitsArg,
}

fn report_failure(e: hpea_report::ReportError) -> Failure {
    match e {
        hpea_report::ReportError::Input(_) => Failure::input(e),
        _ => Failure::output(e),
    }
}

/// Runs `hpea check-trajectory`.
pub fn check_trajectory(args: &CheckTrajectoryArgs) -> Result<ExitCode, Failure> {
    let mut scenario = Scenario::load(&args.scenario).map_err(Failure::input)?;
    args.limits.apply(&mut scenario)?;
    crate::check_out_dir(&args.out, Some(args.force))?;
    if let Some(t) = args.threads.filter(|&t| t == 0 || t > 1024) {
        return Err(Failure::input(format!(
            "invalid value for `--threads`: {t} (allowed: 1 to 1024)"
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(Failure::output)?;
    let bar = indicatif::ProgressBar::new_spinner();
    let started = std::time::Instant::now();
    let done = AtomicU64::new(0);
    let progress = || {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if started.elapsed().as_secs_f64() > 1.0 {
            bar.set_message(format!("{n} samples and contacts checked"));
            bar.tick();
        }
    };
    let (setup, result) = pool
        .install(|| trajectory::run(&scenario, args.trajectory.as_deref(), &progress))
        .map_err(report_failure)?;
    bar.finish_and_clear();
    let files =
        trajectory::write_outputs(&scenario, &setup, &result, &args.out).map_err(report_failure)?;
    print_summary(&setup, &result)?;
    for f in files {
        outln!("wrote {}", args.out.join(f).display());
    }
    let errors = result
        .rows
        .iter()
        .filter(|r| r.verdict == hpea_iso15066::Outcome::Error)
        .count();
    if errors > 0 {
        errln!(
            "error: {errors} of {} rows are ERROR (no verdict: see their `note` in results.csv); exit status {}",
            result.rows.len(),
            crate::EXIT_ERROR_POINTS
        );
        return Ok(ExitCode::from(crate::EXIT_ERROR_POINTS));
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(setup: &CellSetup, result: &CheckResult) -> Result<(), Failure> {
    let s = &result.summary;
    let scale = |x: Option<f64>| x.map_or("none passes".to_string(), |v| format!("{v:.3}"));
    outln!(
        "{}: {} samples, {} contacts, {} rows; verdict {}; speed scale {} ({})",
        setup.robot.name,
        s.samples,
        s.contacts,
        s.rows,
        s.verdict,
        scale(s.speed_scale),
        s.note
    );
    if !setup.collision_from_visual.is_empty() {
        outln!(
            "  collision geometry from visual elements ([robot] collision_from_visual) for links: {}",
            setup.collision_from_visual.join(", ")
        );
    }
    for (name, w) in &s.segments {
        match w {
            None => outln!("  segment {name}: no contact reachable"),
            Some(w) => outln!(
                "  segment {name}: {} ({} rows), speed scale {}",
                w.verdict,
                w.rows,
                scale(w.speed_scale)
            ),
        }
    }
    for (name, w) in &s.regions {
        if let Some(w) = w {
            let r = &result.rows[w.worst_row];
            outln!(
                "  region {name}: {} ({} rows), speed scale {}; worst at t = {} s, {} on {}, {} N (limit {})",
                w.verdict,
                w.rows,
                scale(w.speed_scale),
                r.time_s,
                r.actuator,
                r.link,
                r.peak_force_n.map_or("-".into(), |f| format!("{f:.1}")),
                r.limit_n.map_or("none".into(), |f| format!("{f:.0} N"))
            );
        }
    }
    Ok(())
}
