//! `hpea`: constrained head-impact simulation for electric, pneumatic and hybrid
//! pneumatic-electric actuators, checked against ISO/TS 15066.
//!
//! Exit status: 0 success (whatever the verdicts: read them); 1 a validation case outside its
//! tolerance, or an output file that could not be written; 2 bad input (arguments, scenario
//! file, parameter out of range, shards that cannot be merged) or a simulation that went
//! non-finite; 3 a sweep, merge or report that completed but holds ERROR points. Bad input
//! never yields a result.

/// `print!` to stdout through [`term::write_stdout`]: a failed write returns a [`Failure`]
/// from the enclosing function (`print!` would panic).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::term::write_stdout(format_args!($($arg)*))?
    };
}

/// `println!` to stdout through [`term::write_stdout`], as [`out!`].
macro_rules! outln {
    () => {
        $crate::term::write_stdout(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::term::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// `eprintln!` through [`term::write_stderr`]: a failed write is dropped (`eprintln!` would
/// panic).
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::term::write_stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

mod check_trajectory;
mod commands;
mod grid;
mod output;
mod robot;
mod scene;
mod sweep;
mod term;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use hpea_impact::{Actuator, AirStiffnessModel, ImpactParams, InitialState};
use hpea_iso15066::{BodyRegion, ContactType, Outcome};
use hpea_scenario::Scenario;

/// Directory the default run writes to.
const DEFAULT_OUT_DIR: &str = "hpea-out";
/// Exit status of a run that completed and wrote its outputs but holds ERROR points (a
/// simulation or check that failed: no verdict for those points).
pub(crate) const EXIT_ERROR_POINTS: u8 = 3;

#[derive(Parser)]
#[command(
    name = "hpea",
    version,
    about = "Robot-head impact forces for electric, pneumatic and hybrid (HPEA) actuators, checked against ISO/TS 15066",
    long_about = "Robot-head impact forces for electric, pneumatic and hybrid (HPEA) actuators, checked against ISO/TS 15066.\n\nWith no command: the paper's Fig. 7 comparison at 0.25 m/s (table on stdout, plot and traces under hpea-out/)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a constrained impact and check it against ISO/TS 15066.
    Impact(Box<ImpactArgs>),
    /// Closed-loop position tracking with the full HPEA plant and controller (Table 5-6).
    Track(Box<commands::track::TrackArgs>),
    /// Identify and fit the inverse valve models (section VIII-A).
    IdentifyValves(commands::identify_valves::IdentifyArgs),
    /// Pressure control of one chamber group with the arm fixed (Fig. 8).
    PressureTrack(commands::pressure_track::PressureArgs),
    /// Identify the effective air stiffness and force delay of the full plant.
    IdentifyAir(commands::identify_air::AirArgs),
    /// Monte Carlo over the spread of the real machine: tracking RMSE, impact peak and
    /// verdict per sample, percentiles with plots.
    Robustness(Box<commands::robustness::RobustnessArgs>),
    /// Sweep speeds x contact points x payloads x body regions in parallel.
    Sweep(Box<sweep::SweepArgs>),
    /// Join the outputs of sharded sweeps.
    Merge(sweep::MergeArgs),
    /// The largest permissible speed for an actuator, contact point and body region.
    MaxSpeed(Box<sweep::MaxSpeedArgs>),
    /// What a scenario's scene holds and where the swept arm touches the person.
    Scene(scene::SceneArgs),
    /// Write the safety sign-off report (HTML with plots, JSON, CSV).
    Report(ReportArgs),
    /// Robot arms from URDF: joints and masses, the reflected mass at a point.
    Robot(robot::RobotArgs),
    /// Check a URDF robot's whole trajectory in a cell with a person against ISO/TS 15066:
    /// contacts, reflected masses, peak forces, verdicts and speed scales per segment.
    CheckTrajectory(Box<check_trajectory::CheckTrajectoryArgs>),
    /// Run every reference case under validation/ and compare with its tolerance.
    Validate {
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableJson::Table)]
        format: TableJson,
    },
}

/// `--format table|json`, for the commands that have no CSV output.
#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum TableJson {
    Table,
    Json,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Format {
    Table,
    Json,
    Csv,
}

#[derive(Clone, Copy, ValueEnum)]
enum ActuatorChoice {
    Electric,
    Pneumatic,
    Hybrid,
    All,
}

#[derive(Clone, Copy, ValueEnum)]
enum AirChoice {
    PaperTable,
    Eq49Printed,
    ImpactPoint,
}

#[derive(Args)]
struct ReportArgs {
    /// Scenario file (TOML). Without it, the paper's scenario.
    scenario: Option<PathBuf>,
    /// Output directory (index.html, report.json, CSV files, SVG figures).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write into --out even if it holds files that hpea did not write (those of the same
    /// names are replaced) [default: refuse such a directory].
    #[arg(long)]
    force: bool,
    /// Also print index.html to report.pdf with headless Chromium, where it is installed.
    #[arg(long)]
    pdf: bool,
    /// Worker threads of the Monte Carlo of `[report] percentile` [default: one per core];
    /// the report does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    limits: LimitsArg,
}

/// `--limits`, shared by every command that gives verdicts.
#[derive(Args)]
pub(crate) struct LimitsArg {
    /// Limit set for the verdicts: a built-in name (iso-ts-15066-2016) or a limit-set TOML
    /// file [default: the scenario's `[check] limits`, else iso-ts-15066-2016].
    #[arg(long = "limits", value_name = "NAME|FILE.toml")]
    spec: Option<String>,
}

impl LimitsArg {
    /// Replaces the scenario's limit set by the one given on the command line (a relative
    /// path is relative to the working directory).
    pub(crate) fn apply(&self, scenario: &mut Scenario) -> Result<(), Failure> {
        if let Some(spec) = &self.spec {
            scenario.check.limits = hpea_iso15066::LimitSet::resolve(spec, Path::new("."))
                .map_err(|e| Failure::input(format!("--limits: {e}")))?;
        }
        Ok(())
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum AfterStopChoice {
    Track,
    Hold,
    Vent,
}

/// `--detector`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum DetectorChoice {
    /// The generalized-momentum observer on the joint's own signals (De Luca and Mattone).
    MomentumObserver,
    /// An ideal force sensor at the contact (needs --stop-threshold-n).
    Force,
    /// The position error at the contact point (needs --stop-position-error-m).
    PositionError,
}

/// `--stop-category`.
#[derive(Clone, Copy, ValueEnum)]
enum CategoryChoice {
    /// IEC 60204-1 category 0: power off at once (motor off; valves vent, or lock with
    /// --after-stop hold).
    #[value(name = "0")]
    Zero,
    /// Category 1: controlled deceleration, then power off.
    #[value(name = "1")]
    One,
    /// Category 2: controlled deceleration, power kept (the rest position held).
    #[value(name = "2")]
    Two,
}

#[derive(Clone, Copy, ValueEnum)]
enum InitialChoice {
    ZeroError,
    SteadyLag,
}

#[derive(Args)]
struct ImpactArgs {
    /// Scenario file (TOML). Without it, the paper's parameters are used.
    scenario: Option<PathBuf>,
    /// Actuator(s) to simulate [default: the scenario's list, all three for the paper].
    #[arg(long, value_enum)]
    actuator: Option<ActuatorChoice>,
    /// Approach speed at the contact point, m/s.
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    speed: Option<f64>,
    /// Distance d_i from the joint axis to the contact point, m.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    contact_distance: Option<f64>,
    /// Payload mass, kg.
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    payload_kg: Option<f64>,
    /// Distance of the payload from the joint axis, m.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    payload_distance: Option<f64>,
    /// A fixed observation window, s, for comparing with published curves (the paper's
    /// Fig. 7: 0.1 s). Shown beside the verdict, which always comes from the run observed
    /// until the contact has settled.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    window: Option<f64>,
    /// Integration step, s.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    dt: Option<f64>,
    /// Air stiffness variant of the pneumatic and hybrid models.
    #[arg(long, value_enum)]
    air_stiffness: Option<AirChoice>,
    /// Initial state at contact onset.
    #[arg(long, value_enum)]
    initial_state: Option<InitialChoice>,
    /// ISO/TS 15066 body region (kebab case, e.g. skull-and-forehead).
    #[arg(long, value_name = "REGION")]
    body_region: Option<String>,
    /// ISO/TS 15066 contact type: quasi-static or transient.
    #[arg(long, value_name = "TYPE")]
    contact_type: Option<String>,
    #[command(flatten)]
    limits: LimitsArg,
    /// Impact model: the paper's lumped models, or the full HPEA plant and control loop.
    #[arg(long, value_enum, default_value_t = ModelChoice::Lumped)]
    model: ModelChoice,
    /// Protective stop with a force detector: the contact force at which it fires, N.
    /// Replaces the scenario's detector; not together with --stop-position-error-m.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    stop_threshold_n: Option<f64>,
    /// Protective stop with a position-error detector instead: the error at the contact
    /// point at which it fires, m.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    stop_position_error_m: Option<f64>,
    /// Protective stop: time from detection until the stop takes effect, s [default 0.01].
    /// Needs a detector (--stop-threshold-n, --stop-position-error-m or the scenario's [stop]).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    reaction_time: Option<f64>,
    /// Protective stop: after the stop, keep tracking the stopped trajectory, hold the
    /// chamber pressures (valves shut, motor off) or vent both chamber groups (motor off)
    /// [default: track]. Needs a detector, as --reaction-time.
    #[arg(long, value_enum)]
    after_stop: Option<AfterStopChoice>,
    /// Protective stop: the collision detector. momentum-observer watches the joint's own
    /// signals (threshold --stop-observer-threshold-nm, default 1 N m); force (an ideal force
    /// sensor at the contact) and position-error need their thresholds. A stop asked for
    /// with --stop-category alone uses the momentum observer.
    #[arg(long, value_enum)]
    detector: Option<DetectorChoice>,
    /// Protective stop with the momentum-observer detector: the external joint torque
    /// estimate at which it fires, N m [default 1].
    #[arg(long, value_name = "NM", allow_hyphen_values = true)]
    stop_observer_threshold_nm: Option<f64>,
    /// Protective stop: the momentum observer's gain K_O, 1/s [default 50].
    #[arg(long, value_name = "PER_S", allow_hyphen_values = true)]
    observer_gain: Option<f64>,
    /// Protective stop: the stop category of IEC 60204-1 (lumped and full model): 0, 1 or 2.
    #[arg(long, value_enum)]
    stop_category: Option<CategoryChoice>,
    /// Protective stop: the deceleration of categories 1 and 2, rad/s^2 [default 10].
    #[arg(long, value_name = "RAD_PER_S2", allow_hyphen_values = true)]
    stop_deceleration: Option<f64>,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the time traces to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    trace: Option<PathBuf>,
    /// Write a Fig. 7-style plot (.svg or .png).
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    surface: SurfaceArgs,
}

/// The robot's contact surface for the pressure check (overrides `[contact_surface]`).
#[derive(Args)]
pub(crate) struct SurfaceArgs {
    /// Radius of the robot's contact surface with its cover, m: a sphere (or the scenario's
    /// cylinder or edge) pressed with the scenario's cover, Hertz contact. Without it or an
    /// area (here or in [contact_surface]) the pressure is not assessed.
    #[arg(
        long,
        value_name = "M",
        allow_negative_numbers = true,
        conflicts_with = "contact_area_m2"
    )]
    contact_radius_m: Option<f64>,
    /// A given contact area (pressure film, CAD), m^2: pressure = force / area.
    #[arg(long, value_name = "M2", allow_negative_numbers = true)]
    contact_area_m2: Option<f64>,
}

impl SurfaceArgs {
    /// Applies the options to the scenario and checks the resulting surface.
    pub(crate) fn apply(&self, scenario: &mut Scenario) -> Result<(), Failure> {
        if let Some(r) = self.contact_radius_m {
            scenario.contact_surface.set_radius_m(r);
        }
        if let Some(a) = self.contact_area_m2 {
            scenario.contact_surface.set_area_m2(a);
        }
        let flag = match (self.contact_radius_m, self.contact_area_m2) {
            (Some(_), _) => "--contact-radius-m: ",
            (_, Some(_)) => "--contact-area-m2: ",
            _ => "",
        };
        scenario
            .contact_surface()
            .map(|_| ())
            .map_err(|e| Failure::input(format!("{flag}{e}")))
    }
}

/// Refuses an output directory that holds files hpea did not write
/// ([`hpea_sweep::check_out_dir`], the rule of every command that writes a directory):
/// `force` is the command's `--force` (`None`: the run without a command, which has none and
/// always writes `hpea-out`).
pub(crate) fn check_out_dir(dir: &Path, force: Option<bool>) -> Result<(), Failure> {
    hpea_sweep::check_out_dir(dir, force == Some(true)).map_err(|e| match e {
        hpea_sweep::SweepError::Io { .. } => Failure::output(format!("--out {e}")),
        hpea_sweep::SweepError::OutDir {
            forceable: false, ..
        } => Failure::input(format!("--out {e}")),
        _ if force.is_none() => Failure::input(format!(
            "{e}; the run without a command writes {DEFAULT_OUT_DIR}: move that directory away, or run it in another directory"
        )),
        _ => Failure::input(format!(
            "--out {e}; choose a new or empty directory, or --force to write into it anyway"
        )),
    })
}

/// An error and the exit status it maps to.
pub(crate) struct Failure {
    message: String,
    status: u8,
}

impl Failure {
    pub(crate) fn input(message: impl std::fmt::Display) -> Self {
        Failure {
            message: message.to_string(),
            status: 2,
        }
    }
    pub(crate) fn output(message: impl std::fmt::Display) -> Self {
        Failure {
            message: message.to_string(),
            status: 1,
        }
    }
    /// An exit status with nothing to say (a closed pipe).
    pub(crate) fn quiet(status: u8) -> Self {
        Failure {
            message: String::new(),
            status,
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Usage errors: clap's message on stderr (a failed write there is dropped), status 2.
        Err(e) if e.use_stderr() => e.exit(),
        Err(e) => return exit(help(&e)),
    };
    if let Some(f) = term::closed_stdout() {
        return exit(Err(f));
    }
    let result = match cli.command {
        None => default_run(),
        Some(Command::Impact(args)) => impact(&args),
        Some(Command::Track(args)) => commands::track::track(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::IdentifyValves(args)) => {
            commands::identify_valves::identify(&args).map(|()| ExitCode::SUCCESS)
        }
        Some(Command::PressureTrack(args)) => {
            commands::pressure_track::pressure(&args).map(|()| ExitCode::SUCCESS)
        }
        Some(Command::IdentifyAir(args)) => {
            commands::identify_air::identify(&args).map(|()| ExitCode::SUCCESS)
        }
        Some(Command::Robustness(args)) => {
            commands::robustness::robustness(&args).map(|()| ExitCode::SUCCESS)
        }
        Some(Command::Sweep(args)) => sweep::sweep(&args),
        Some(Command::Merge(args)) => sweep::merge(&args),
        Some(Command::MaxSpeed(args)) => sweep::max_speed(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::Scene(args)) => scene::scene(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::Report(args)) => report(&args),
        Some(Command::Robot(args)) => robot::robot(&args).map(|()| ExitCode::SUCCESS),
        Some(Command::CheckTrajectory(args)) => check_trajectory::check_trajectory(&args),
        Some(Command::Validate { format }) => validate(format),
    };
    // What is still buffered must reach stdout too, or the run fails.
    exit(result.and_then(|code| {
        term::flush_stdout()?;
        Ok(code)
    }))
}

/// `--help` and `--version`: clap's text, on a terminal as clap prints it (in colour), else
/// through [`term::write_stdout`], so that a stdout that cannot be written fails the run
/// (clap's own printing ignores the error).
fn help(e: &clap::Error) -> Result<ExitCode, Failure> {
    use std::io::IsTerminal;
    if let Some(f) = term::closed_stdout() {
        return Err(f);
    }
    if std::io::stdout().is_terminal() {
        e.exit();
    }
    out!("{}", e.render());
    term::flush_stdout()?;
    Ok(ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(1)))
}

/// The exit status of a run, its error (if any) told on stderr.
fn exit(result: Result<ExitCode, Failure>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(f) => {
            if !f.message.is_empty() {
                errln!("error: {}", f.message);
            }
            ExitCode::from(f.status)
        }
    }
}

pub(crate) use hpea_scenario::run::Evaluated;

/// Which impact model.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub(crate) enum ModelChoice {
    /// The paper's lumped models (section VII).
    #[default]
    Lumped,
    /// The full HPEA plant and control loop (electric: the lumped model is its full model).
    Full,
}

impl From<ModelChoice> for hpea_scenario::run::ImpactModel {
    fn from(m: ModelChoice) -> Self {
        match m {
            ModelChoice::Lumped => hpea_scenario::run::ImpactModel::Lumped,
            ModelChoice::Full => hpea_scenario::run::ImpactModel::Full,
        }
    }
}

/// Runs every actuator observed until settled (the verdict) and, with `window`, again over
/// the fixed window `simulation.window_s` (the paper comparison): [`hpea_scenario::run::run_impacts`].
/// Traces come from the settled run, or from the window run with `window_traces`.
fn run_scenario(
    scenario: &Scenario,
    actuators: &[Actuator],
    traces: bool,
    model: ModelChoice,
    window: bool,
    window_traces: bool,
) -> Result<Vec<Evaluated>, Failure> {
    let options = hpea_scenario::run::ImpactRunOptions {
        traces,
        model: model.into(),
        window,
        window_traces,
    };
    hpea_scenario::run::run_impacts(scenario, actuators, options).map_err(Failure::input)
}

fn default_run() -> Result<ExitCode, Failure> {
    let scenario = Scenario::paper();
    check_out_dir(Path::new(DEFAULT_OUT_DIR), None)?;
    // The verdict from the settled runs; the Fig. 7 figure and trace from the paper's window.
    let runs = run_scenario(
        &scenario,
        &Actuator::ALL,
        true,
        ModelChoice::Lumped,
        true,
        true,
    )?;
    out!("{}", output::table(&scenario, &runs));
    let out = Path::new(DEFAULT_OUT_DIR);
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::output(format!("cannot create {}: {e}", out.display())))?;
    let written = [
        out.join("fig7.svg"),
        out.join("fig7.png"),
        out.join("trace.csv"),
        out.join("results.json"),
    ];
    output::plot(&scenario, &runs, &written[0], true)?;
    output::plot(&scenario, &runs, &written[1], true)?;
    output::write_trace_csv(&runs, &written[2], true)?;
    std::fs::write(&written[3], output::json(&scenario, &runs)? + "\n")
        .map_err(|e| Failure::output(format!("cannot write {}: {e}", written[3].display())))?;
    outln!();
    for w in &written {
        outln!("wrote {}", w.display());
    }
    write_report(&scenario, &out.join("report"), false, None)
}

fn impact(args: &ImpactArgs) -> Result<ExitCode, Failure> {
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::load(path).map_err(Failure::input)?,
        None => Scenario::paper(),
    };
    apply_overrides(&mut scenario, args)?;
    args.surface.apply(&mut scenario)?;
    // Output paths are arguments too: reject a bad one before anything is simulated.
    check_extension(args.trace.as_deref(), "--trace", &["csv"])?;
    check_extension(
        args.plot.as_deref(),
        "--plot",
        hpea_plot::ALLOWED_EXTENSIONS,
    )?;
    let actuators: Vec<Actuator> = match args.actuator {
        None => scenario.meta.actuators.clone(),
        Some(ActuatorChoice::All) => Actuator::ALL.to_vec(),
        Some(ActuatorChoice::Electric) => vec![Actuator::Electric],
        Some(ActuatorChoice::Pneumatic) => vec![Actuator::Pneumatic],
        Some(ActuatorChoice::Hybrid) => vec![Actuator::Hybrid],
    };
    scenario.meta.actuators = actuators.clone();
    let want_traces = args.trace.is_some() || args.plot.is_some();
    let runs = run_scenario(
        &scenario,
        &actuators,
        want_traces,
        args.model,
        args.window.is_some() || scenario.params == ImpactParams::paper(),
        false,
    )?;
    match args.format {
        Format::Table => out!("{}", output::table(&scenario, &runs)),
        Format::Json => outln!("{}", output::json(&scenario, &runs)?),
        Format::Csv => out!("{}", output::csv_summary(&runs)?),
    }
    if let Some(path) = &args.trace {
        output::write_trace_csv(&runs, path, false)?;
        if args.format == Format::Table {
            outln!("wrote {}", path.display());
        }
    }
    if let Some(path) = &args.plot {
        output::plot(&scenario, &runs, path, false)?;
        if args.format == Format::Table {
            outln!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn check_extension(
    path: Option<&Path>,
    flag: &str,
    allowed: &[&str],
) -> Result<(), Failure> {
    let Some(path) = path else {
        return Ok(());
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref().is_some_and(|e| allowed.contains(&e)) {
        Ok(())
    } else {
        Err(Failure::input(format!(
            "{flag}: unsupported file {} (allowed extensions: {})",
            path.display(),
            allowed
                .iter()
                .map(|e| format!(".{e}"))
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }
}

fn apply_overrides(scenario: &mut Scenario, args: &ImpactArgs) -> Result<(), Failure> {
    let p = &mut scenario.params;
    if let Some(v) = args.speed {
        p.simulation.speed_m_per_s = v;
    }
    if let Some(v) = args.contact_distance {
        p.simulation.contact_distance_m = v;
    }
    if let Some(v) = args.payload_kg {
        p.payload.mass_kg = v;
    }
    if let Some(v) = args.payload_distance {
        p.payload.distance_m = v;
    }
    if let Some(v) = args.window {
        p.simulation.window_s = v;
    }
    if let Some(v) = args.dt {
        p.simulation.dt_s = v;
    }
    if let Some(a) = args.air_stiffness {
        p.pneumatic.air.model = match a {
            AirChoice::PaperTable => AirStiffnessModel::PaperTable,
            AirChoice::Eq49Printed => AirStiffnessModel::Eq49Printed,
            AirChoice::ImpactPoint => AirStiffnessModel::ImpactPoint,
        };
    }
    if let Some(i) = args.initial_state {
        p.simulation.initial_state = match i {
            InitialChoice::ZeroError => InitialState::ZeroError,
            InitialChoice::SteadyLag => InitialState::SteadyLag,
        };
    }
    apply_stop_overrides(&mut p.stop, args)?;
    if let Some(r) = &args.body_region {
        scenario.check.body_region = r
            .parse::<BodyRegion>()
            .map_err(|e| Failure::input(format!("--body-region: {e}")))?;
    }
    if let Some(c) = &args.contact_type {
        scenario.check.contact_type = c
            .parse::<ContactType>()
            .map_err(|e| Failure::input(format!("--contact-type: {e}")))?;
    }
    args.limits.apply(scenario)
}

/// The `--stop-*` options onto the scenario's `[stop]`: a detector option replaces the
/// scenario's detector; `--reaction-time` and `--after-stop` change a stop that a detector
/// option or the scenario defines, and are rejected without one. Two detectors are rejected.
fn apply_stop_overrides(
    stop: &mut Option<hpea_impact::ProtectiveStopParams>,
    args: &ImpactArgs,
) -> Result<(), Failure> {
    use hpea_impact::ProtectiveStopParams as Stop;
    let (f, e, o) = (
        args.stop_threshold_n,
        args.stop_position_error_m,
        args.stop_observer_threshold_nm,
    );
    if [f.is_some(), e.is_some(), o.is_some()]
        .iter()
        .filter(|&&g| g)
        .count()
        > 1
    {
        return Err(Failure::input(
            "--stop-threshold-n, --stop-position-error-m and --stop-observer-threshold-nm: choose one collision detector (force, position error or momentum observer)",
        ));
    }
    let detector = match (args.detector, f, e, o) {
        (Some(DetectorChoice::Force) | None, Some(f), None, None) => Some(Stop::force(f)),
        (Some(DetectorChoice::PositionError) | None, None, Some(e), None) => {
            Some(Stop::position_error(e))
        }
        (Some(DetectorChoice::MomentumObserver) | None, None, None, Some(o)) => {
            Some(Stop::momentum_observer(o))
        }
        (Some(DetectorChoice::MomentumObserver), None, None, None) => Some(
            Stop::momentum_observer(hpea_impact::DEFAULT_OBSERVER_THRESHOLD_NM),
        ),
        (Some(DetectorChoice::Force), None, None, None) => {
            return Err(Failure::input(
                "--detector force needs its threshold: --stop-threshold-n N (there is no default)",
            ))
        }
        (Some(DetectorChoice::PositionError), None, None, None) => {
            return Err(Failure::input(
                "--detector position-error needs its threshold: --stop-position-error-m M (there is no default)",
            ))
        }
        (None, None, None, None) => None,
        _ => {
            return Err(Failure::input(
                "--detector names another detector than the threshold given (--stop-threshold-n: force, --stop-position-error-m: position-error, --stop-observer-threshold-nm: momentum-observer)",
            ))
        }
    };
    if let Some(d) = detector {
        let s = stop.get_or_insert_with(|| d.clone());
        s.threshold_n = d.threshold_n;
        s.position_error_threshold_m = d.position_error_threshold_m;
        s.observer_threshold_nm = d.observer_threshold_nm;
    }
    if let (None, Some(c)) = (stop.as_ref(), args.stop_category) {
        *stop = Some(Stop::with_category(category(c)));
    }
    let Some(s) = stop.as_mut() else {
        if args.reaction_time.is_some()
            || args.after_stop.is_some()
            || args.observer_gain.is_some()
            || args.stop_deceleration.is_some()
        {
            return Err(Failure::input(
                "--reaction-time, --after-stop, --observer-gain and --stop-deceleration need a protective stop: --detector, --stop-category, --stop-threshold-n N or --stop-position-error-m M (or a [stop] section in the scenario)",
            ));
        }
        return Ok(());
    };
    if let Some(c) = args.stop_category {
        s.category = Some(category(c));
    }
    if let Some(g) = args.observer_gain {
        s.observer_gain_per_s = g;
    }
    if let Some(a) = args.stop_deceleration {
        s.deceleration_rad_per_s2 = a;
    }
    if let Some(v) = args.reaction_time {
        s.reaction_time_s = v;
    }
    if let Some(a) = args.after_stop {
        s.after = match a {
            AfterStopChoice::Track => hpea_impact::AfterStop::Track,
            AfterStopChoice::Hold => hpea_impact::AfterStop::Hold,
            AfterStopChoice::Vent => hpea_impact::AfterStop::Vent,
        };
    }
    Ok(())
}

fn category(c: CategoryChoice) -> hpea_impact::StopCategory {
    match c {
        CategoryChoice::Zero => hpea_impact::StopCategory::Zero,
        CategoryChoice::One => hpea_impact::StopCategory::One,
        CategoryChoice::Two => hpea_impact::StopCategory::Two,
    }
}

fn write_report(
    scenario: &Scenario,
    out: &Path,
    pdf: bool,
    threads: Option<usize>,
) -> Result<ExitCode, Failure> {
    let progress = |step: &str| errln!("report: {step}");
    let options = hpea_report::ReportOptions { threads };
    let written =
        hpea_report::write_report_with(scenario, out, options, &progress).map_err(|e| match e {
            hpea_report::ReportError::Input(m) => Failure::input(m),
            other => Failure::output(other),
        })?;
    outln!(
        "report: {} (overall verdict {}: operating point {}, design-space sweep {}{}), with report.json and CSV tables",
        out.join("index.html").display(),
        written.report.overall_verdict,
        written.report.operating_point_verdict,
        written.report.design_space_verdict,
        written
            .report
            .trajectory
            .as_ref()
            .map_or(String::new(), |t| format!(", trajectory check {}", t.verdict))
    );
    if let Some(m) = &written.report.robustness {
        let each: Vec<String> = m
            .actuators
            .iter()
            .map(|a| {
                format!(
                    "{} {} at {} (nominal {} at {})",
                    a.actuator,
                    a.verdict,
                    a.peak_force_n
                        .map_or("an unknown peak".to_string(), |f| format!("{f:.2} N")),
                    a.nominal.verdict,
                    a.nominal
                        .peak_force_n
                        .map_or("no peak".to_string(), |f| format!("{f:.2} N"))
                )
            })
            .collect();
        outln!(
            "report: impact verdict at p{} of {} samples, seed {}: {} ({})",
            hpea_fmt::short(m.percentile),
            m.samples,
            m.seed,
            m.verdict,
            each.join("; ")
        );
    }
    if pdf {
        match hpea_report::write_pdf(out).map_err(Failure::output)? {
            Some(p) => outln!("report: {}", p.display()),
            None => errln!(
                "report: no PDF written: Chromium is not installed (Debian: apt-get install chromium); open index.html in a browser and print it to PDF (the page has an A4 print style)"
            ),
        }
    }
    let r = &written.report;
    let monte_carlo = r.robustness.iter().flat_map(|m| m.verdicts());
    let operating_errors = r
        .summary
        .iter()
        .map(|row| row.verdict)
        .chain(r.impacts.iter().map(|row| row.verdict))
        .chain(monte_carlo)
        .filter(|&v| v == Outcome::Error)
        .count();
    if r.sweep.error_points > 0 || operating_errors > 0 {
        errln!(
            "error: the report holds ERROR points ({} of {} sweep points, {operating_errors} operating-point rows): no verdict for them; exit status {EXIT_ERROR_POINTS}",
            r.sweep.error_points, r.sweep.points
        );
        return Ok(ExitCode::from(EXIT_ERROR_POINTS));
    }
    Ok(ExitCode::SUCCESS)
}

fn report(args: &ReportArgs) -> Result<ExitCode, Failure> {
    let mut scenario = match &args.scenario {
        Some(p) => Scenario::load(p).map_err(Failure::input)?,
        None => Scenario::paper(),
    };
    args.limits.apply(&mut scenario)?;
    check_out_dir(&args.out, Some(args.force))?;
    write_report(&scenario, &args.out, args.pdf, args.threads)
}

fn validate(format: TableJson) -> Result<ExitCode, Failure> {
    let outcomes = hpea_validation::run_all().map_err(Failure::output)?;
    match format {
        TableJson::Table => out!("{}", output::validation_table(&outcomes)),
        TableJson::Json => outln!(
            "{}",
            serde_json::to_string_pretty(&outcomes).map_err(Failure::output)?
        ),
    }
    Ok(if hpea_validation::all_passed(&outcomes) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
