//! `hpea sweep`, `hpea merge` and `hpea max-speed`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use hpea_impact::Actuator;
use hpea_iso15066::BodyRegion;
use hpea_scenario::run::SweepAxes;
use hpea_scenario::Scenario;
use hpea_sweep::{Shard, Simulator, SpeedSearch, Summary, SweepSpec};

use crate::grid::{axis_len, parse_axis, parse_shard};
use crate::output::limits_line;
use crate::scene::build_scene;
use crate::{Failure, LimitsArg, ModelChoice, TableJson};

#[derive(Args)]
pub struct SweepArgs {
    /// Scenario file (TOML); its [sweep] section gives the axes.
    scenario: Option<PathBuf>,
    /// Output directory (results.csv, summary.json, plots).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write into --out even if it holds files that hpea did not write (those of the same
    /// names are replaced) [default: refuse such a directory].
    #[arg(long)]
    force: bool,
    /// Actuators, comma-separated.
    #[arg(long, value_name = "LIST")]
    actuators: Option<String>,
    /// Approach speeds, m/s: a list or START:STOP:N.
    #[arg(long, value_name = "LIST|START:STOP:N", allow_hyphen_values = true)]
    speeds: Option<String>,
    /// Contact distances, m: a list or START:STOP:N.
    #[arg(long, value_name = "LIST|START:STOP:N", allow_hyphen_values = true)]
    contact_distances: Option<String>,
    /// Payload masses, kg: a list or START:STOP:N.
    #[arg(long, value_name = "LIST|START:STOP:N", allow_hyphen_values = true)]
    payloads_kg: Option<String>,
    /// Body regions, comma-separated kebab-case names.
    #[arg(long, value_name = "LIST")]
    body_regions: Option<String>,
    /// Whether the body regions are constrained (quasi-static limits) or free (transient).
    #[arg(long, value_name = "BOOL")]
    constrained: Option<bool>,
    /// Impact model.
    #[arg(long, value_enum, default_value_t = ModelChoice::Lumped)]
    model: ModelChoice,
    /// Observation window after contact onset, s.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    window: Option<f64>,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Evaluate only the K-th of N deterministic slices.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    #[command(flatten)]
    limits: LimitsArg,
    #[command(flatten)]
    surface: crate::SurfaceArgs,
}

#[derive(Args)]
pub struct MergeArgs {
    /// Shard output directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write into --out even if it holds files that hpea did not write (those of the same
    /// names are replaced) [default: refuse such a directory].
    #[arg(long)]
    force: bool,
    /// Write a partial merge when shards are missing: marked incomplete, overall verdict
    /// at best INCONCLUSIVE, the missing indices listed in summary.json.
    #[arg(long)]
    allow_incomplete: bool,
}

#[derive(Args)]
pub struct MaxSpeedArgs {
    /// Scenario file (TOML).
    scenario: Option<PathBuf>,
    /// Actuator.
    #[arg(long)]
    actuator: String,
    /// Body region (kebab case).
    #[arg(long)]
    body_region: String,
    /// Contact distance (lever arm), m [default: the scenario's].
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    contact_distance: Option<f64>,
    /// Payload mass, kg [default: the scenario's].
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    payload_kg: Option<f64>,
    /// Constrained (quasi-static) or free (transient) region [default: from the scenario's
    /// contact type].
    #[arg(long, value_name = "BOOL")]
    constrained: Option<bool>,
    /// Impact model.
    #[arg(long, value_enum, default_value_t = ModelChoice::Lumped)]
    model: ModelChoice,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableJson::Table)]
    format: TableJson,
    #[command(flatten)]
    limits: LimitsArg,
    #[command(flatten)]
    surface: crate::SurfaceArgs,
}

fn load(path: &Option<PathBuf>, limits: &LimitsArg) -> Result<Scenario, Failure> {
    let mut scenario = match path {
        Some(p) => Scenario::load(p).map_err(Failure::input)?,
        None => Scenario::paper(),
    };
    limits.apply(&mut scenario)?;
    Ok(scenario)
}

fn parse_actuators(text: &str) -> Result<Vec<Actuator>, Failure> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<Actuator>()
                .map_err(|e| Failure::input(format!("--actuators: {e}")))
        })
        .collect()
}

fn parse_regions(text: &str) -> Result<Vec<BodyRegion>, Failure> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<BodyRegion>()
                .map_err(|e| Failure::input(format!("--body-regions: {e}")))
        })
        .collect()
}

/// The simulation for a sweep point: [`hpea_scenario::run::sweep_simulator`].
fn simulator(
    scenario: &Scenario,
    model: ModelChoice,
    payloads: &[f64],
    actuators: &[Actuator],
) -> Result<Box<dyn Simulator>, Failure> {
    let sim = hpea_scenario::run::sweep_simulator(scenario, model.into(), payloads, actuators)
        .map_err(Failure::input)?;
    Ok(sim)
}

fn build_spec(scenario: &Scenario, args: &SweepArgs) -> Result<SweepSpec, Failure> {
    let sw = &scenario.sweep;
    let use_scene =
        hpea_scenario::run::sweep_uses_scene(scenario, args.contact_distances.is_some());
    // The grid's size, from the axes' lengths, before any axis is expanded.
    let len = |name: &str, flag: &Option<String>, file: &Option<Vec<f64>>| match flag {
        Some(t) => axis_len(name, t).map_err(Failure::input),
        None => Ok(file.as_ref().map_or(1, |v| v.len() as u64)),
    };
    let mut lengths = vec![
        (
            "actuators",
            match &args.actuators {
                Some(t) => t.split(',').count() as u64,
                None => sw
                    .actuators
                    .as_ref()
                    .map_or(scenario.meta.actuators.len(), Vec::len) as u64,
            },
        ),
        (
            "payloads",
            len("--payloads-kg", &args.payloads_kg, &sw.payloads_kg)?,
        ),
        ("speeds", len("--speeds", &args.speeds, &sw.speeds_m_per_s)?),
    ];
    if !use_scene {
        lengths.push((
            "body regions",
            match &args.body_regions {
                Some(t) => t.split(',').count() as u64,
                None => sw.body_regions.as_ref().map_or(1, Vec::len) as u64,
            },
        ));
        lengths.push((
            "contact distances",
            len(
                "--contact-distances",
                &args.contact_distances,
                &sw.contact_distances_m,
            )?,
        ));
    }
    hpea_sweep::check_grid_size(&lengths).map_err(Failure::input)?;
    let axis = |name: &str, flag: &Option<String>| -> Result<Option<Vec<f64>>, Failure> {
        flag.as_ref()
            .map(|t| parse_axis(name, t).map_err(Failure::input))
            .transpose()
    };
    let axes = SweepAxes {
        actuators: args.actuators.as_deref().map(parse_actuators).transpose()?,
        speeds_m_per_s: axis("--speeds", &args.speeds)?,
        contact_distances_m: axis("--contact-distances", &args.contact_distances)?,
        payloads_kg: axis("--payloads-kg", &args.payloads_kg)?,
        body_regions: args
            .body_regions
            .as_deref()
            .map(parse_regions)
            .transpose()?,
        constrained: args.constrained,
        window_s: args.window,
    };
    if use_scene && (args.body_regions.is_some() || args.constrained.is_some()) {
        return Err(Failure::input(
            "--body-regions / --constrained: with a [scene] the body regions and whether they are constrained come from the scene's bodies",
        ));
    }
    // With a scene, the scene decides where the arm touches the person, the lever arm
    // (d_i), the reflected mass (through the driven inertia) and the cover at each contact.
    hpea_scenario::run::scenario_sweep_spec(scenario, &axes).map_err(Failure::input)
}

/// Prints the ERROR count and maps it to the exit status: 0, or 3 when the output holds
/// ERROR points (a simulation or check that failed: the run completed, the sign-off not).
fn error_status(summary: &Summary) -> ExitCode {
    match summary.error_points() {
        0 => ExitCode::SUCCESS,
        n => {
            errln!(
                "error: {n} of {} points are ERROR (no verdict: see their `note` in results.csv); exit status 3",
                summary.points
            );
            ExitCode::from(crate::EXIT_ERROR_POINTS)
        }
    }
}

/// Runs `hpea sweep`.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode, Failure> {
    let mut scenario = load(&args.scenario, &args.limits)?;
    crate::check_out_dir(&args.out, Some(args.force))?;
    args.surface.apply(&mut scenario)?;
    // The actuators' own sections are checked with the spec, for the actuators it runs.
    scenario.validated_shared_params().map_err(Failure::input)?;
    let spec = build_spec(&scenario, args)?;
    let shard = match &args.shard {
        Some(t) => parse_shard(t).map_err(Failure::input)?,
        None => Shard::ALL,
    };
    let mut run = hpea_scenario::run::sweep_run(&scenario, args.model.into());
    run.shard = shard;
    run.threads = args.threads;
    run.validate().map_err(Failure::input)?;
    let scene = match (&scenario.scene, shard == Shard::ALL) {
        (Some(_), true) => Some(build_scene(&scenario)?),
        _ => None,
    };
    let sim = simulator(&scenario, args.model, &spec.payloads_kg, &spec.actuators)?;
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} points ({eta} left)",
        )
        .map_err(Failure::output)?,
    );
    let started = std::time::Instant::now();
    let progress = |done: u64, total: u64| {
        // Only runs that take a while show the bar.
        if started.elapsed().as_secs_f64() > 1.0 {
            bar.set_length(total);
            bar.set_position(done);
        }
    };
    let sweep_err = |e: hpea_sweep::SweepError| match e {
        hpea_sweep::SweepError::InvalidParameter(_) => Failure::input(e),
        _ => Failure::output(e),
    };
    // Everything is written into a staging directory and moved into place at the end.
    let mut stage = hpea_sweep::Staging::begin(&args.out).map_err(sweep_err)?;
    let mut summary = hpea_sweep::sweep_into(&spec, sim.as_ref(), &run, &mut stage, &progress)
        .map_err(sweep_err)?;
    bar.finish_and_clear();
    if shard == Shard::ALL {
        for file in write_plots(&spec, stage.path(), sim.as_ref())? {
            stage.add_file(&file);
        }
        if let Some(scene) = &scene {
            crate::scene::plot_cell(scene, &stage.path().join("cell.svg"))?;
            stage.add_file("cell.svg");
        }
    }
    stage.commit(&mut summary).map_err(sweep_err)?;
    outln!(
        "{} of {} points ({}), overall verdict {}",
        summary.points,
        summary.total_points,
        summary.shards.join(", "),
        summary.verdict_label()
    );
    outln!("{}", limits_line(&spec.limits));
    for (k, g) in &summary.groups {
        outln!(
            "  {k}: {} PASS, {} FAIL, {} NOT-PERMISSIBLE, {} INCONCLUSIVE, {} ERROR; max peak {} N; all pass up to {} m/s",
            g.pass,
            g.fail,
            g.not_permissible,
            g.inconclusive,
            g.error,
            g.max_peak_force_n.map_or("-".into(), |f| format!("{f:.2}")),
            g.max_all_pass_speed_m_per_s.map_or("-".into(), |v| format!("{v}"))
        );
    }
    if summary.points < summary.total_points {
        outln!(
            "shard {shard}: the verdict of the whole sweep comes from `hpea merge` of every shard"
        );
    }
    outln!("wrote {}", args.out.join("results.csv").display());
    Ok(error_status(&summary))
}

/// The sweep's plots, into `out`; the names of the files written.
fn write_plots(spec: &SweepSpec, out: &Path, sim: &dyn Simulator) -> Result<Vec<String>, Failure> {
    hpea_report::plots::sweep_plots(spec, out, sim)
        .map(|figs| figs.into_iter().map(|f| f.file).collect())
        .map_err(|e| Failure::output(e.to_string()))
}

/// Runs `hpea merge`.
pub fn merge(args: &MergeArgs) -> Result<ExitCode, Failure> {
    crate::check_out_dir(&args.out, Some(args.force))?;
    let s = hpea_sweep::merge(&args.dirs, &args.out, args.allow_incomplete).map_err(|e| {
        match e {
            // Writing the merged output failed; everything else is about the inputs.
            hpea_sweep::SweepError::Io { .. } => Failure::output(e),
            _ => Failure::input(e),
        }
    })?;
    outln!(
        "merged {} of {} points from shards {}, overall verdict {}",
        s.points,
        s.total_points,
        s.shards.join(", "),
        s.overall_verdict
    );
    if s.missing_points > 0 {
        let first: Vec<String> = s
            .missing_indices
            .iter()
            .take(10)
            .map(u64::to_string)
            .collect();
        outln!(
            "INCOMPLETE (--allow-incomplete): {} points missing (shards {}{}), indices {}{}; listed in summary.json",
            s.missing_points,
            s.missing_shards.iter().take(10).cloned().collect::<Vec<_>>().join(", "),
            if s.missing_shards.len() > 10 { ", ..." } else { "" },
            first.join(", "),
            if s.missing_points > 10 { ", ..." } else { "" },
        );
    }
    outln!("wrote {}", args.out.join("results.csv").display());
    Ok(error_status(&s))
}

/// Runs `hpea max-speed`.
pub fn max_speed(args: &MaxSpeedArgs) -> Result<(), Failure> {
    let mut scenario = load(&args.scenario, &args.limits)?;
    args.surface.apply(&mut scenario)?;
    // The actuators' own sections are checked with the spec, for the actuators it runs.
    scenario.validated_shared_params().map_err(Failure::input)?;
    let actuator: Actuator = args
        .actuator
        .parse()
        .map_err(|e| Failure::input(format!("--actuator: {e}")))?;
    let region: BodyRegion = args
        .body_region
        .parse()
        .map_err(|e| Failure::input(format!("--body-region: {e}")))?;
    let p = &scenario.params;
    let d = args
        .contact_distance
        .unwrap_or(p.simulation.contact_distance_m);
    let payload = args.payload_kg.unwrap_or(p.payload.mass_kg);
    let spec = hpea_scenario::run::max_speed_spec(
        &scenario,
        actuator,
        region,
        d,
        payload,
        args.constrained,
    )
    .map_err(Failure::input)?;
    let sim = simulator(&scenario, args.model, &[payload], &[actuator])?;
    let m = hpea_sweep::max_speed(
        &spec,
        actuator,
        0,
        payload,
        sim.as_ref(),
        &SpeedSearch::MAX_SPEED,
    )
    .map_err(Failure::input)?;
    match args.format {
        TableJson::Json => outln!(
            "{}",
            serde_json::to_string_pretty(&m).map_err(Failure::output)?
        ),
        TableJson::Table => {
            let speed = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.4} m/s"));
            outln!(
                "largest permissible speed: {} at d = {} m on {} ({}), payload {} kg",
                m.actuator,
                m.contact_distance_m,
                m.body_region,
                m.contact_type,
                m.payload_kg
            );
            outln!(
                "  simulated (every speed from {} m/s up to it passes; {} scan speeds, then bisection to {} %): {}{}",
                m.search.start,
                m.scan_evaluations,
                m.search.rel_tol * 100.0,
                speed(m.max_speed_m_per_s),
                if m.limiting.is_empty() {
                    String::new()
                } else {
                    format!(" (limited by {})", m.limiting)
                }
            );
            if !m.pressure_assessed {
                outln!("  force only: {}", hpea_sweep::PRESSURE_NOT_ASSESSED);
            }
            outln!(
                "  ISO/TS 15066 Annex A, F/sqrt(mu k) with the region's k: {} (m_R = {:.4} kg)",
                speed(m.annex_a_max_speed_m_per_s),
                m.robot_mass_kg
            );
            outln!(
                "  two-body with the cover (cover and region springs in series, not the standard's): {}",
                speed(m.two_body_with_cover_max_speed_m_per_s)
            );
            outln!("  {}", limits_line(&spec.limits));
            if !m.note.is_empty() {
                outln!("  note: {}", m.note);
            }
        }
    }
    Ok(())
}
