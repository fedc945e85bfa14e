//! The report's content: everything the HTML shows, serialised as `report.json`. Units are
//! in the field names (SI); verdicts are `PASS`, `FAIL`, `NOT-PERMISSIBLE`, `INCONCLUSIVE`
//! or `ERROR`. The JSON Schema of this structure is [`crate::schema`].

use hpea_impact::Actuator;
use hpea_iso15066::{BodyRegion, ContactType, Outcome};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Version of the report format.
pub const SCHEMA_VERSION: &str = "2";

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Report {
    /// Report format version.
    pub schema_version: String,
    /// Who, what, when.
    pub header: Header,
    /// The worst of every verdict the report shows (`hpea_iso15066::worst`): the operating
    /// point, the design-space sweep, the trajectory check when the scenario has a `[robot]`,
    /// and INCONCLUSIVE while a validation case fails. PASS
    /// only if every one of them passed.
    pub overall_verdict: String,
    /// The worst verdict at the scenario's operating point (the summary rows, the impacts
    /// and, with `[report] percentile`, the Monte Carlo's verdict at that percentile and
    /// its nominal run).
    pub operating_point_verdict: String,
    /// The sweep's own verdict: the worst of its points.
    pub design_space_verdict: String,
    /// What the verdicts cover: `force and pressure`, or `force only; pressure not
    /// assessed: no contact surface given` (a PASS then says nothing about pressure).
    pub verdict_scope: String,
    /// The verdict summary, per actuator and body region.
    pub summary: Vec<SummaryRow>,
    /// The impacts at the scenario's speed and contact distance (Fig. 7).
    pub impacts: Vec<ImpactRow>,
    /// With `[report] percentile`: the impact verdict at that percentile of a Monte Carlo
    /// over the machine's spread (full model), beside the nominal run's.
    pub robustness: Option<RobustnessPart>,
    /// The design-space sweep behind the heat maps.
    pub sweep: SweepPart,
    /// Closed-loop tracking runs the scenario asked for.
    pub tracking: Vec<TrackingRow>,
    /// Assumptions and limitations of the options actually used.
    pub assumptions: Vec<String>,
    /// `hpea validate`.
    pub validation: ValidationPart,
    /// The figures, in order.
    pub figures: Vec<Figure>,
    /// The trajectory check of the scenario's `[robot]` in its cell (absent without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<crate::trajectory::TrajectoryPart>,
}

/// The header of the sign-off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Scenario name.
    pub scenario_name: String,
    /// Scenario file (or `<built-in paper-fig7>`).
    pub scenario_file: String,
    /// Scenario description.
    pub description: String,
    /// hpea version.
    pub tool_version: String,
    /// Git commit hpea was built from.
    pub git_commit: String,
    /// SHA-256 of the fully resolved parameter set (canonical JSON).
    pub parameter_hash_sha256: String,
    /// The limit set every verdict of the report was checked against.
    pub limits: LimitSetPart,
    /// When the report was made (UTC, ISO 8601).
    pub generated_utc: String,
    /// Project (scenario `[scenario] project`).
    pub project: Option<String>,
    /// Reviewer (scenario `[scenario] reviewer`).
    pub reviewer: Option<String>,
    /// Notes (scenario `[scenario] notes`).
    pub notes: Option<String>,
}

/// The limit set of the verdicts (`hpea_iso15066::LimitSet`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitSetPart {
    /// Name, for example `iso-ts-15066-2016`.
    pub name: String,
    /// Version.
    pub version: String,
    /// Where the values come from.
    pub source: String,
    /// How they were gathered and what to cross-check.
    pub gathered_from: String,
    /// The file it was loaded from, or `<built-in NAME>`.
    pub origin: String,
    /// SHA-256 of its canonical content.
    pub sha256: String,
}

/// One row of the verdict summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SummaryRow {
    /// Actuator.
    #[schemars(with = "String")]
    pub actuator: Actuator,
    /// Body region.
    #[schemars(with = "String")]
    pub body_region: BodyRegion,
    /// The `[scene]` body touched (absent without a scene: the row is the body region at the
    /// scenario's contact distance).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<String>,
    /// quasi-static (constrained) or transient (free).
    #[schemars(with = "String")]
    pub contact_type: ContactType,
    /// Approach speed.
    pub speed_m_per_s: f64,
    /// Contact distance (with a `[scene]`: the lever arm of its contact).
    pub contact_distance_m: f64,
    /// Peak force.
    pub peak_force_n: Option<f64>,
    /// Force limit (None: not permissible).
    pub force_limit_n: Option<f64>,
    /// Force margin.
    pub force_margin_n: Option<f64>,
    /// Peak pressure.
    pub peak_pressure_pa: Option<f64>,
    /// Pressure limit.
    pub pressure_limit_pa: Option<f64>,
    /// Pressure margin.
    pub pressure_margin_pa: Option<f64>,
    /// The pressure check alone (None: not assessed, no contact surface).
    #[schemars(with = "Option<String>")]
    pub pressure_verdict: Option<Outcome>,
    /// Outcome.
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// Why not PASS.
    pub note: String,
    /// Largest permissible speed: every speed from the search start up to it passes in the
    /// simulation (`hpea_sweep::largest_passing_speed`: a scan, then bisection to 0.1 %).
    pub max_speed_m_per_s: Option<f64>,
    /// ISO/TS 15066 Annex A `F/sqrt(mu k)` with the region's Table A.3 `k` alone, `m_H` and
    /// the transient limit for a free region, `mu = m_R` and the quasi-static limit for a
    /// constrained one (`hpea_sweep::MaxSpeed::annex_a_max_speed_m_per_s`).
    pub annex_a_max_speed_m_per_s: Option<f64>,
    /// The same two-body formula with the cover and region springs in series: what the
    /// simulation equals with controllers and friction off; not the standard's figure.
    pub two_body_with_cover_max_speed_m_per_s: Option<f64>,
    /// Why there is no largest permissible speed.
    pub max_speed_note: String,
}

/// One impact at the scenario's own speed and distance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImpactRow {
    /// Actuator.
    #[schemars(with = "String")]
    pub actuator: Actuator,
    /// Approach speed.
    pub speed_m_per_s: f64,
    /// Contact distance.
    pub contact_distance_m: f64,
    /// How long the verdict's run was observed (until settled, at most
    /// `simulation.settling.max_observation_s`).
    pub observed_s: f64,
    /// Whether that run had settled (only a settled run can PASS).
    pub settled: bool,
    /// The energy bound on every later force, when the run settled by it.
    pub force_bound_n: Option<f64>,
    /// The paper's fixed window of the Fig. 7 comparison.
    pub window_s: f64,
    /// Peak force within that window (the Fig. 7 comparison; not the verdict's).
    pub window_peak_force_n: f64,
    /// Peak force of the verdict's (settled) run.
    pub peak_force_n: f64,
    /// Its time.
    pub time_of_peak_s: f64,
    /// Peak before the first loss of contact.
    pub first_contact_peak_force_n: f64,
    /// Largest skull deflection.
    pub max_body_deflection_m: f64,
    /// Whether contact was lost.
    pub contact_lost: bool,
    /// Force at the end of the window.
    pub final_force_n: f64,
    /// K_air used (pneumatic and hybrid).
    pub air_stiffness_n_per_m: Option<f64>,
    /// The ISO check's verdict for the scenario's region and contact type (force, and
    /// pressure where a contact surface is given).
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// The pressure checked (None: not assessed).
    pub peak_pressure_pa: Option<f64>,
    /// The pressure check alone (None: not assessed, no contact surface).
    #[schemars(with = "Option<String>")]
    pub pressure_verdict: Option<Outcome>,
    /// The protective stop's collision detector (None: no stop).
    pub detector: Option<String>,
    /// When the stop's detector fired, from contact onset (None: no stop, or it never
    /// fired).
    pub detection_time_s: Option<f64>,
    /// Why not PASS.
    pub note: String,
}

/// The Monte Carlo of `[report] percentile` (`hpea_coupled::robustness`, the rule of
/// `hpea_scenario::robustness`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobustnessPart {
    /// The percentile of the verdict, in (0, 100].
    pub percentile: f64,
    /// Samples per actuator.
    pub samples: u64,
    /// Seed of the draws (sample i: ChaCha8 stream i; the same draws as `hpea robustness`
    /// with this seed).
    pub seed: u64,
    /// The Table 5 trajectory every sample tracks.
    pub trajectory: String,
    /// The spread drawn, in words.
    pub spread: String,
    /// The rule of the verdict at the percentile.
    pub rule: String,
    /// The worst of the actuators' verdicts at the percentile.
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// One per pneumatic or hybrid actuator of the scenario.
    pub actuators: Vec<RobustnessActuator>,
    /// What was left out (the electric actuator has no pneumatic spread).
    pub note: String,
}

impl RobustnessPart {
    /// Every verdict this part shows: the verdict at the percentile and each actuator's
    /// nominal one (the report's operating-point verdict takes the worst of them with the
    /// rest).
    pub fn verdicts(&self) -> Vec<Outcome> {
        std::iter::once(self.verdict)
            .chain(self.actuators.iter().map(|a| a.nominal.verdict))
            .collect()
    }
}

/// The Monte Carlo of one actuator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobustnessActuator {
    /// pneumatic or hybrid.
    #[schemars(with = "String")]
    pub actuator: Actuator,
    /// The impact verdict at the percentile.
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// The peak force at the percentile (the sample at the nearest rank; None: its peak is
    /// not known).
    pub peak_force_n: Option<f64>,
    /// The nearest rank, 1-based.
    pub rank: u64,
    /// The sample at that rank.
    pub sample_at_rank: u64,
    /// Samples whose peak is not known (INCONCLUSIVE or ERROR).
    pub unknown_samples: u64,
    /// How the verdict was reached, and why not PASS.
    pub note: String,
    /// The nominal machine, run as every sample is (every factor 1).
    pub nominal: MonteCarloRun,
    /// Every sample, in index order.
    pub sample_runs: Vec<MonteCarloRun>,
}

/// One full-model run of the Monte Carlo: a sample, or the nominal machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloRun {
    /// Sample index (0 for the nominal run).
    pub index: u64,
    /// RMS tracking error of the trajectory (None: the run failed).
    pub tracking_rmse_deg: Option<f64>,
    /// Peak contact force (None: the impact failed).
    pub peak_force_n: Option<f64>,
    /// Whether the impact settled (only a settled run can PASS).
    pub settled: bool,
    /// Its ISO/TS 15066 verdict (ERROR: a run failed).
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// The protective stop's collision detector (None: no stop).
    pub detector: Option<String>,
    /// When it fired, from contact onset.
    pub detection_time_s: Option<f64>,
    /// The IEC 60204-1 stop category, when one was asked for.
    pub stop_category: Option<u8>,
    /// After a venting stop: the time until the pneumatic torque had fallen to 5 % of its
    /// value when venting began (`hpea_coupled::FullImpactResult::vent_time_s`; None:
    /// nothing vented, or not within the observation).
    pub vent_time_s: Option<f64>,
    /// Why a run failed.
    pub error: Option<String>,
}

/// The sweep behind the heat maps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepPart {
    /// Points simulated.
    pub points: u64,
    /// Speeds on the grid.
    pub speeds_m_per_s: Vec<f64>,
    /// Contact distances on the grid.
    pub contact_distances_m: Vec<f64>,
    /// Payloads on the grid.
    pub payloads_kg: Vec<f64>,
    /// Per actuator and region.
    pub groups: Vec<SweepGroup>,
    /// The worst verdict of all points.
    #[schemars(with = "String")]
    pub verdict: Outcome,
    /// Points whose evaluation failed (ERROR).
    pub error_points: u64,
    /// Points whose pressure was not assessed (no contact surface).
    pub pressure_not_assessed_points: u64,
    /// The CSV file with every point.
    pub results_csv: String,
}

/// Sweep results of one actuator and region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepGroup {
    /// Actuator.
    #[schemars(with = "String")]
    pub actuator: Actuator,
    /// Body region.
    #[schemars(with = "String")]
    pub body_region: BodyRegion,
    /// Points.
    pub points: u64,
    /// PASS points.
    pub pass: u64,
    /// FAIL points.
    pub fail: u64,
    /// NOT-PERMISSIBLE points.
    pub not_permissible: u64,
    /// INCONCLUSIVE points.
    pub inconclusive: u64,
    /// ERROR points.
    pub error: u64,
    /// Largest peak force.
    pub max_peak_force_n: Option<f64>,
    /// Smallest margin.
    pub min_margin_n: Option<f64>,
}

/// One tracking run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrackingRow {
    /// Trajectory.
    pub trajectory: String,
    /// pneumatic or hybrid.
    pub actuator: String,
    /// RMS error.
    pub rmse_deg: f64,
    /// Largest error.
    pub max_abs_error_deg: f64,
    /// Steady-state error.
    pub steady_state_error_deg: Option<f64>,
}

/// The validation run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ValidationPart {
    /// Gated cases within tolerance.
    pub passed: u64,
    /// Gated cases outside tolerance.
    pub failed: u64,
    /// Cases reported beside the paper only.
    pub reported: u64,
    /// Every case.
    pub cases: Vec<ValidationRow>,
}

/// One validation case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ValidationRow {
    /// Case id.
    pub id: String,
    /// PASS, FAIL or INFO.
    pub status: String,
    /// Computed value.
    pub value: Option<f64>,
    /// Reference.
    pub reference: Option<f64>,
    /// Tolerance, in words.
    pub tolerance: String,
    /// Unit.
    pub unit: String,
    /// Details.
    pub detail: String,
    /// Source of the reference.
    pub source: String,
}

/// A figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Figure {
    /// Element id in the HTML.
    pub id: String,
    /// Title.
    pub title: String,
    /// The SVG file beside index.html (also inlined in the HTML).
    pub file: String,
    /// Caption.
    pub caption: String,
}
