//! Scenario files: what a safety engineer writes, turned into validated parameters and the
//! ISO/TS 15066 check that applies.
//!
//! A scenario is a TOML file. Every section is optional; what it leaves out is the paper's
//! value (Rouzbeh et al. 2019, Tables 2-4). Unknown fields are rejected with the field name
//! and the line, so a typo never silently falls back to a default. A scenario file is at
//! most [`MAX_SCENARIO_BYTES`] (1 MiB) and a regular file (or a pipe).
//!
//! ```toml
//! [scenario]
//! name = "my-cell"
//! actuators = ["electric", "hybrid"]
//!
//! [check]
//! body_region = "skull-and-forehead"
//! contact_type = "quasi-static"
//! limits = "iso-ts-15066-2016"   # or a limit-set file, relative to this file
//!
//! [simulation]
//! speed_m_per_s = 0.3
//! ```
//!
//! The sections `[simulation]`, `[contact]`, `[link]`, `[payload]`, `[electric]`,
//! `[pneumatic]` (with `[pneumatic.friction]`, `[pneumatic.air]`) and `[hybrid]` are the
//! fields of [`hpea_impact::ImpactParams`]; `scenarios/paper-fig7.toml` spells out all of
//! them.
//!
//! Data flows one way: scenario -> [`ImpactParams`] -> simulation -> [`ImpactResult`] ->
//! [`Scenario::assess`] (the ISO check) -> report.

#![warn(missing_docs)]

pub mod cell;
pub mod robustness;
pub mod run;

use std::path::Path;
use std::sync::Arc;

use hpea_control::{ControllerParams, EstimatorParams, IdentificationParams};
use hpea_impact::params::{
    ContactParams, ElectricParams, HybridParams, LinkParams, PayloadParams, PneumaticParams,
    SimulationParams,
};
use hpea_impact::{Actuator, ImpactError, ImpactParams, ImpactResult};
use hpea_iso15066::{
    assess_force, BodyRegion, ContactType, ForceCheck, IsoError, LimitSet, Outcome,
};
use hpea_plant::PlantParams;
use serde::{Deserialize, Serialize};

/// The largest scenario file [`Scenario::load`] reads: 1 MiB. The shipped scenarios are a few
/// kB; the limit keeps a wrong path (`/dev/zero`, a log file) from filling the memory.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Why a scenario could not be used.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid TOML or has unknown or mistyped fields.
    #[error("scenario {origin}: {message}")]
    Parse {
        /// File name or `<built-in>`.
        origin: String,
        /// The parser's message (names the field and the line).
        message: String,
    },
    /// A value is out of range.
    #[error("scenario {origin}: {source}")]
    Invalid {
        /// File name or `<built-in>`.
        origin: String,
        /// The offending field, value and allowed range.
        source: ImpactError,
    },
    /// The file is larger than [`MAX_SCENARIO_BYTES`].
    #[error("scenario file {path} is larger than {limit_bytes} bytes (the limit for a scenario file); is it the right file?")]
    TooLarge {
        /// The path as given.
        path: String,
        /// [`MAX_SCENARIO_BYTES`].
        limit_bytes: u64,
    },
    /// The path is a directory or a device, not a file with a scenario in it.
    #[error("scenario file {path} is {kind}, not a regular file")]
    NotAFile {
        /// The path as given.
        path: String,
        /// What it is instead (`a directory`, `a device or socket`).
        kind: &'static str,
    },
    /// The ISO check could not be made (e.g. a non-finite force).
    #[error("ISO/TS 15066 check: {0}")]
    Iso(#[from] IsoError),
    /// The pressure check could not be made (e.g. a non-finite force on the contact surface).
    #[error(transparent)]
    Pressure(hpea_iso15066::IsoError),
    /// `[check] limits` names no built-in set and no valid limit-set file.
    #[error("scenario {origin}: check.limits: {source}")]
    Limits {
        /// File name or `<built-in>`.
        origin: String,
        /// Why the limit set could not be used (names the field, value and range).
        source: IsoError,
    },
    /// A plant or controller value is out of range.
    #[error("scenario {origin}: {message}")]
    InvalidHpea {
        /// File name or `<built-in>`.
        origin: String,
        /// The offending field (prefixed by its section), value and allowed range.
        message: String,
    },
}

/// The full HPEA (sections IV-VI, VIII): plant, controller, payload estimator and valve
/// identification; `[plant]`, `[controller]`, `[estimator]`, `[identification]` in a
/// scenario file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HpeaParams {
    /// The simulated actuator.
    pub plant: PlantParams,
    /// The controller (Table 4).
    pub controller: ControllerParams,
    /// The offline payload estimator.
    pub estimator: EstimatorParams,
    /// The inverse valve identification.
    pub identification: IdentificationParams,
    /// Impacts driven by the full loop (`[full]`).
    pub full: hpea_coupled::FullImpactParams,
}

/// The longest name a scenario may give (its own, a region's, a URDF link's shown with it),
/// in characters: names head tables and lines of the terminal output and of the report, and
/// a name of thousands of characters (issue 24, item 11) buries them.
pub const MAX_NAME_CHARS: usize = 200;

/// Refuses a name longer than [`MAX_NAME_CHARS`], the message showing its first 40
/// characters and its length (the whole would be the long line the limit prevents).
pub fn check_name(origin: &str, field: &str, name: &str) -> Result<(), ScenarioError> {
    let n = name.chars().count();
    if n <= MAX_NAME_CHARS {
        return Ok(());
    }
    let head: String = name.chars().take(40).collect();
    Err(ScenarioError::InvalidHpea {
        origin: origin.to_string(),
        message: hpea_fmt::InvalidParameter::new(
            field,
            format!("\"{head}...\" ({n} characters)"),
            format!("at most {MAX_NAME_CHARS} characters"),
        )
        .to_string(),
    })
}

/// Descriptive fields of a scenario, carried into results and reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioMeta {
    /// Short name.
    pub name: String,
    /// What the scenario is about.
    pub description: String,
    /// Actuators to run, in order.
    pub actuators: Vec<Actuator>,
    /// Project (for sign-off).
    pub project: Option<String>,
    /// Reviewer (for sign-off).
    pub reviewer: Option<String>,
    /// Free-form notes.
    pub notes: Option<String>,
}

impl Default for ScenarioMeta {
    fn default() -> Self {
        ScenarioMeta {
            name: "paper-fig7".into(),
            description:
                "Constrained head impact at 0.25 m/s, d_i = 0.7 m (Rouzbeh et al. 2019, Fig. 7)"
                    .into(),
            actuators: Actuator::ALL.to_vec(),
            project: None,
            reviewer: None,
            notes: None,
        }
    }
}

/// Which limit applies to the simulated contact: body region, contact type and the limit
/// set (`[check]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckSpec {
    /// Body region (default: the paper's constrained head, `skull-and-forehead`).
    pub body_region: BodyRegion,
    /// Contact type (default `quasi-static`: the head is clamped against a wall).
    pub contact_type: ContactType,
    /// The limit set whose values the checks use (default: the built-in
    /// `iso-ts-15066-2016`). In a file: `limits = "NAME"` or `limits = "PATH.toml"`, a path
    /// relative to the scenario file. Serialised as its name, version, source and hash.
    #[serde(serialize_with = "hpea_iso15066::serialize_limit_set_id")]
    pub limits: Arc<LimitSet>,
}

impl Default for CheckSpec {
    fn default() -> Self {
        CheckSpec {
            body_region: BodyRegion::SkullAndForehead,
            contact_type: ContactType::QuasiStatic,
            limits: LimitSet::default_shared(),
        }
    }
}

/// `[check]` as written: the limit set is a name or a path until it is resolved.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckFile {
    #[serde(default = "default_region")]
    body_region: BodyRegion,
    #[serde(default = "default_contact")]
    contact_type: ContactType,
    #[serde(default)]
    limits: Option<String>,
}

fn default_region() -> BodyRegion {
    CheckSpec::default().body_region
}

fn default_contact() -> ContactType {
    CheckSpec::default().contact_type
}

impl Default for CheckFile {
    fn default() -> Self {
        CheckFile {
            body_region: default_region(),
            contact_type: default_contact(),
            limits: None,
        }
    }
}

/// Sweep axes and options (`[sweep]`); command-line flags override them. The contact
/// surface for the pressure is `[contact_surface]` ([`ContactSurfaceSection`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepSection {
    /// Actuators (default: `scenario.actuators`).
    pub actuators: Option<Vec<Actuator>>,
    /// Approach speeds (default: `simulation.speed_m_per_s`).
    pub speeds_m_per_s: Option<Vec<f64>>,
    /// Contact distances (default: `simulation.contact_distance_m`).
    pub contact_distances_m: Option<Vec<f64>>,
    /// Payload masses at `payload.distance_m` (default: `payload.mass_kg`).
    pub payloads_kg: Option<Vec<f64>>,
    /// Body regions (default: `check.body_region`).
    pub body_regions: Option<Vec<BodyRegion>>,
    /// Whether the regions are constrained (default: `check.contact_type` is quasi-static).
    pub constrained: Option<bool>,
}

/// The shape of the robot's contact surface (`[contact_surface] shape`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceShape {
    /// A measured or CAD area (`area_m2`).
    GivenArea,
    /// A doubly curved surface (`radius_m`, optional `body_radius_m`).
    Sphere,
    /// A cylinder pressed along its length (`radius_m`, `length_m`).
    Cylinder,
    /// An edge rounded to `radius_m`, pressed along `length_m`.
    Edge,
}

impl SurfaceShape {
    /// The name used in scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            SurfaceShape::GivenArea => "given-area",
            SurfaceShape::Sphere => "sphere",
            SurfaceShape::Cylinder => "cylinder",
            SurfaceShape::Edge => "edge",
        }
    }
}

/// The robot's contact surface for the pressure check (`[contact_surface]`); unset `shape`,
/// `radius_m` and `area_m2`: the pressure is not assessed (force-only verdicts).
/// `hpea_contact::pressure` documents the model and every default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSurfaceSection {
    /// The shape; unset: `given-area` with `area_m2`, `sphere` with `radius_m`.
    pub shape: Option<SurfaceShape>,
    /// Radius of the robot's surface with its cover (sphere, cylinder; edge: its rounding).
    pub radius_m: Option<f64>,
    /// Contact length (cylinder, edge).
    pub length_m: Option<f64>,
    /// A given contact area (measured with pressure film, or from CAD).
    pub area_m2: Option<f64>,
    /// Convex radius of the body surface (sphere; unset: flat).
    pub body_radius_m: Option<f64>,
    /// Young's modulus of the cover (1 MPa: a soft elastomer of about Shore 30A, Gent 1958
    /// gives 1.14 MPa; a harder cover must give its own, a stiffer cover means more pressure).
    pub cover_modulus_pa: f64,
    /// Poisson ratio of the cover (0.5, incompressible: the largest contact modulus).
    pub cover_poisson_ratio: f64,
    /// Cover thickness (unset: a half-space; set: a contact wider than it is INCONCLUSIVE).
    pub cover_thickness_m: Option<f64>,
    /// Young's modulus of the body region (unset: rigid, an upper bound on the pressure).
    pub body_modulus_pa: Option<f64>,
    /// Poisson ratio of the body region (0.5).
    pub body_poisson_ratio: f64,
    /// How the model's pressure maps onto the ISO 1 cm^2 measuring area (`peak`, the
    /// conservative default, or `mean-over-1cm2`).
    pub pressure_measure: hpea_contact::PressureMeasure,
}

impl Default for ContactSurfaceSection {
    fn default() -> Self {
        ContactSurfaceSection {
            shape: None,
            radius_m: None,
            length_m: None,
            area_m2: None,
            body_radius_m: None,
            cover_modulus_pa: 1.0e6,
            cover_poisson_ratio: hpea_contact::pressure::DEFAULT_POISSON_RATIO,
            cover_thickness_m: None,
            body_modulus_pa: None,
            body_poisson_ratio: hpea_contact::pressure::DEFAULT_POISSON_RATIO,
            pressure_measure: hpea_contact::PressureMeasure::Peak,
        }
    }
}

impl ContactSurfaceSection {
    /// `--contact-radius-m`: the radius of the robot's surface, with this section's cover
    /// (a sphere unless the section says cylinder or edge); replaces a given area.
    pub fn set_radius_m(&mut self, radius_m: f64) {
        self.radius_m = Some(radius_m);
        self.area_m2 = None;
        if !matches!(
            self.shape,
            Some(SurfaceShape::Cylinder | SurfaceShape::Edge)
        ) {
            self.shape = Some(SurfaceShape::Sphere);
        }
    }

    /// `--contact-area-m2`: a given area; replaces a radius.
    pub fn set_area_m2(&mut self, area_m2: f64) {
        self.shape = Some(SurfaceShape::GivenArea);
        self.area_m2 = Some(area_m2);
        self.radius_m = None;
        self.length_m = None;
        self.body_radius_m = None;
    }

    /// The validated surface; errors name the field (`contact_surface.*`), the value and
    /// the allowed range.
    pub fn surface(&self) -> Result<hpea_contact::ContactSurface, hpea_contact::PressureError> {
        use hpea_contact::{ContactSurface, HertzMaterial, PressureError};
        let err = |field: &str, value: &str, allowed: &str| PressureError {
            field: format!("contact_surface.{field}"),
            value: value.into(),
            allowed: allowed.into(),
        };
        let shape = match (self.shape, self.radius_m, self.area_m2) {
            (Some(s), _, _) => s,
            (None, None, None) => return Ok(ContactSurface::NotGiven),
            (None, Some(_), None) => SurfaceShape::Sphere,
            (None, None, Some(_)) => SurfaceShape::GivenArea,
            (None, Some(_), Some(_)) => {
                return Err(err(
                    "area_m2",
                    "given with radius_m",
                    "either a radius (a curved surface) or an area, not both",
                ))
            }
        };
        let need = |field: &str, v: Option<f64>| {
            v.ok_or_else(|| {
                err(
                    field,
                    "unset",
                    &format!("required with shape = {}", shape.as_str()),
                )
            })
        };
        let unused = |field: &str, v: Option<f64>| match v {
            Some(x) => Err(err(
                field,
                &format!("{x:e}"),
                &format!("unset with shape = {}", shape.as_str()),
            )),
            None => Ok(()),
        };
        if shape == SurfaceShape::GivenArea {
            unused("radius_m", self.radius_m)?;
            unused("length_m", self.length_m)?;
            unused("body_radius_m", self.body_radius_m)?;
            return ContactSurface::given_area(need("area_m2", self.area_m2)?);
        }
        unused("area_m2", self.area_m2)?;
        let material = HertzMaterial::new(
            self.cover_modulus_pa,
            self.cover_poisson_ratio,
            self.body_modulus_pa,
            self.body_poisson_ratio,
            self.cover_thickness_m,
        )?;
        let radius = need("radius_m", self.radius_m)?;
        match shape {
            SurfaceShape::Sphere => {
                unused("length_m", self.length_m)?;
                ContactSurface::sphere(radius, self.body_radius_m, material)
            }
            SurfaceShape::Cylinder | SurfaceShape::Edge => {
                unused("body_radius_m", self.body_radius_m)?;
                let length = need("length_m", self.length_m)?;
                if shape == SurfaceShape::Cylinder {
                    ContactSurface::cylinder(radius, length, material)
                } else {
                    ContactSurface::edge(radius, length, material)
                }
            }
            SurfaceShape::GivenArea => unreachable!("handled above"),
        }
    }
}

/// What the sign-off report adds (`[report]`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportSection {
    /// Closed-loop tracking runs of the full HPEA to include (Table 5 trajectories), each
    /// with the pneumatic-only and the hybrid actuator.
    pub tracking: Vec<hpea_control::trajectory::TrajectoryKind>,
    /// The percentile (in (0, 100]) of the Monte Carlo samples at which the impact verdict
    /// is taken: given, `hpea report` runs the Monte Carlo over the machine's spread
    /// ([`robustness`]) and states its verdict beside the nominal one; `hpea robustness`
    /// uses it without `--percentile` (default there: 95).
    pub percentile: Option<f64>,
    /// Samples of that Monte Carlo (1 to 1000000; default 20), for `hpea report` and for
    /// `hpea robustness` without `--samples`.
    pub samples: Option<u64>,
    /// Seed of its draws (default 15066), for `hpea report` and for `hpea robustness`
    /// without `--seed`.
    pub seed: Option<u64>,
}

/// The file layout; flattened sections of `ImpactParams` (serde's `flatten` cannot be
/// combined with `deny_unknown_fields`, so they are listed).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct ScenarioFile {
    scenario: ScenarioMeta,
    check: CheckFile,
    simulation: SimulationParams,
    contact: ContactParams,
    link: LinkParams,
    payload: PayloadParams,
    electric: ElectricParams,
    pneumatic: PneumaticParams,
    hybrid: HybridParams,
    stop: Option<hpea_impact::ProtectiveStopParams>,
    plant: PlantParams,
    controller: ControllerParams,
    estimator: EstimatorParams,
    identification: IdentificationParams,
    full: hpea_coupled::FullImpactParams,
    sweep: SweepSection,
    contact_surface: ContactSurfaceSection,
    scene: Option<hpea_scene::SceneParams>,
    robot: Option<cell::RobotSection>,
    person: Option<hpea_cell::PersonParams>,
    report: ReportSection,
    robustness: Option<hpea_coupled::robustness::Spread>,
}

/// A loaded scenario: descriptive fields, the check to apply and the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from (file path or `<built-in paper-fig7>`).
    pub origin: String,
    /// Name, description, actuators, sign-off fields.
    pub meta: ScenarioMeta,
    /// The ISO/TS 15066 check.
    pub check: CheckSpec,
    /// The physics parameters (validated by [`Scenario::validated_params`]).
    pub params: ImpactParams,
    /// The full HPEA's parameters (validated by [`Scenario::validated_hpea`]).
    pub hpea: HpeaParams,
    /// Sweep axes.
    pub sweep: SweepSection,
    /// The robot's contact surface for the pressure check (`[contact_surface]`).
    pub contact_surface: ContactSurfaceSection,
    /// The arm and the person in the cell (`[scene]`), for sweeps over contact points.
    pub scene: Option<hpea_scene::SceneParams>,
    /// A URDF robot in the cell (`[robot]`), for `hpea check-trajectory`.
    pub robot: Option<cell::RobotSection>,
    /// The person in the cell (`[person]`: a posture and/or regions).
    pub person: Option<hpea_cell::PersonParams>,
    /// Where the scenario's relative paths start (its file's directory).
    pub base_dir: std::path::PathBuf,
    /// What the report adds.
    pub report: ReportSection,
    /// The machine's spread for the Monte Carlo (`[robustness]`: each parameter's spread
    /// and distribution, [`hpea_coupled::robustness::Spread`]); `None`: the built-in
    /// spreads ([`Scenario::spread`]).
    pub robustness: Option<hpea_coupled::robustness::Spread>,
}

/// The ISO/TS 15066 verdict on one simulated impact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    /// The force check of the peak (limit used, contact type, margin, verdict, note).
    pub force: ForceCheck,
    /// After a protective stop, or when the settled contact still presses on the body, the
    /// force left at the end of the observation is a clamping (quasi-static) contact,
    /// checked against the quasi-static limit.
    pub clamping: Option<ForceCheck>,
    /// The force verdict of both phases together: the worse of the two.
    pub verdict: Outcome,
    /// The pressure check of the force the verdict was taken on, with the scenario's
    /// `[contact_surface]` (not assessed without one).
    #[serde(skip)]
    pub pressure: hpea_sweep::PressureAssessment,
}

impl Assessment {
    /// The verdict of the contact: force and pressure by the one rule
    /// ([`hpea_sweep::PressureAssessment::combined_with`]); force only where the pressure
    /// was not assessed.
    pub fn contact_verdict(&self) -> Outcome {
        self.pressure.combined_with(self.verdict)
    }
}

impl Scenario {
    /// The paper's Fig. 7 set-up (the built-in default scenario).
    pub fn paper() -> Self {
        Scenario {
            origin: "<built-in paper-fig7>".into(),
            meta: ScenarioMeta::default(),
            check: CheckSpec::default(),
            params: ImpactParams::paper(),
            hpea: HpeaParams::default(),
            sweep: SweepSection::default(),
            contact_surface: ContactSurfaceSection::default(),
            scene: None,
            robot: None,
            person: None,
            base_dir: std::path::PathBuf::from("."),
            report: ReportSection::default(),
            robustness: None,
        }
    }

    /// Parses a scenario from TOML text. `origin` names it in messages. A limit-set path
    /// in `[check] limits` is resolved against the working directory; [`Scenario::load`]
    /// resolves it against the scenario file's directory.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::from_toml_str_in(text, origin, Path::new("."))
    }

    /// As [`Scenario::from_toml_str`], with limit-set paths relative to `base_dir` (what
    /// [`Scenario::load`] does with the file's directory; the Python bindings with a scenario
    /// file and overrides).
    pub fn from_toml_str_in(
        text: &str,
        origin: &str,
        base_dir: &Path,
    ) -> Result<Self, ScenarioError> {
        let mut file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        if let Some(robot) = file.robot.as_mut() {
            // Whether [stop] states a deceleration (its value alone cannot say: the default
            // may be stated). The text parsed as a scenario, so it is TOML.
            robot.stop_deceleration_stated = text.parse::<toml::Table>().is_ok_and(|t| {
                t.get("stop")
                    .and_then(|s| s.get("deceleration_rad_per_s2"))
                    .is_some()
            });
        }
        let limits = match &file.check.limits {
            None => LimitSet::default_shared(),
            Some(spec) => {
                LimitSet::resolve(spec, base_dir).map_err(|source| ScenarioError::Limits {
                    origin: origin.to_string(),
                    source,
                })?
            }
        };
        let scenario = Scenario {
            origin: origin.to_string(),
            meta: file.scenario,
            check: CheckSpec {
                body_region: file.check.body_region,
                contact_type: file.check.contact_type,
                limits,
            },
            params: ImpactParams {
                simulation: file.simulation,
                contact: file.contact,
                link: file.link,
                payload: file.payload,
                electric: file.electric,
                pneumatic: file.pneumatic,
                hybrid: file.hybrid,
                stop: file.stop,
            },
            hpea: HpeaParams {
                plant: file.plant,
                controller: file.controller,
                estimator: file.estimator,
                identification: file.identification,
                full: file.full,
            },
            sweep: file.sweep,
            contact_surface: file.contact_surface,
            scene: file.scene,
            robot: file.robot,
            person: file.person,
            base_dir: base_dir.to_path_buf(),
            report: file.report,
            robustness: file.robustness,
        };
        check_name(origin, "scenario.name", &scenario.meta.name)?;
        if let Some(person) = &scenario.person {
            for r in &person.regions {
                check_name(origin, "person.regions.name", &r.name)?;
            }
        }
        if scenario.person.is_some() && scenario.robot.is_none() {
            return Err(ScenarioError::InvalidHpea {
                origin: origin.to_string(),
                message: "[person] places body regions for a [robot]: give the [robot] section, or remove [person]".into(),
            });
        }
        if let Some(sc) = &scenario.scene {
            sc.validate().map_err(|e| ScenarioError::InvalidHpea {
                origin: origin.to_string(),
                message: format!("[scene] {e}"),
            })?;
        }
        // What every actuator uses; each actuator's own sections when it is run
        // (`validated_params` after the overrides that choose the actuators: `--actuator`).
        scenario.validated_shared_params()?;
        scenario.validated_hpea()?;
        scenario.contact_surface()?;
        if let Some(p) = scenario.report.percentile {
            if !(p.is_finite() && p > 0.0 && p <= 100.0) {
                return Err(ScenarioError::InvalidHpea {
                    origin: origin.to_string(),
                    message: format!(
                        "[report] {}",
                        ImpactError::invalid("report.percentile", p, "a number in (0, 100]")
                    ),
                });
            }
        }
        if let Some(spread) = &scenario.robustness {
            spread.validate().map_err(|e| ScenarioError::InvalidHpea {
                origin: origin.to_string(),
                message: format!("[robustness] {e}"),
            })?;
        }
        if let Some(n) = scenario.report.samples {
            if !(1..=hpea_coupled::robustness::MAX_SAMPLES).contains(&n) {
                return Err(ScenarioError::InvalidHpea {
                    origin: origin.to_string(),
                    message: format!(
                        "[report] {}",
                        ImpactError::invalid("report.samples", n, "1 to 1000000")
                    ),
                });
            }
        }
        Ok(scenario)
    }

    /// Reads and parses a scenario file: a regular file (or a pipe) of at most
    /// [`MAX_SCENARIO_BYTES`]; a directory, a device (`/dev/zero`) or a larger file is an
    /// error, and no more than the limit is ever read.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        use std::io::Read;
        let name = path.display().to_string();
        let io = |source| ScenarioError::Io {
            path: name.clone(),
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let kind = file.metadata().map_err(io)?.file_type();
        #[cfg(unix)]
        let pipe = std::os::unix::fs::FileTypeExt::is_fifo(&kind);
        #[cfg(not(unix))]
        let pipe = false;
        if !(kind.is_file() || pipe) {
            return Err(ScenarioError::NotAFile {
                path: name,
                kind: if kind.is_dir() {
                    "a directory"
                } else {
                    "a device or socket"
                },
            });
        }
        let mut text = String::new();
        file.take(MAX_SCENARIO_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(io)?;
        if text.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(ScenarioError::TooLarge {
                path: name,
                limit_bytes: MAX_SCENARIO_BYTES,
            });
        }
        let base_dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str_in(&text, &name, base_dir)
    }

    /// The spread the Monte Carlo draws (`hpea robustness`, `[report] percentile`): the
    /// `[robustness]` section, or the built-in spreads without one.
    pub fn spread(&self) -> hpea_coupled::robustness::Spread {
        self.robustness.clone().unwrap_or_default()
    }

    /// Checks every value a run of the scenario's actuators (`scenario.actuators`, after
    /// any command-line overrides) uses and returns the parameters.
    pub fn validated_params(&self) -> Result<&ImpactParams, ScenarioError> {
        self.validated_params_for(&self.meta.actuators)
    }

    /// Checks every value a run of `actuators` uses ([`ImpactParams::validate_for`] and the
    /// contact-point reduction's own check, `M_r - M_p > 0`), and returns the parameters: a
    /// field of an actuator that is not run is never what is reported.
    pub fn validated_params_for(
        &self,
        actuators: &[Actuator],
    ) -> Result<&ImpactParams, ScenarioError> {
        let invalid = |source| ScenarioError::Invalid {
            origin: self.origin.clone(),
            source,
        };
        self.validated_shared_params()?;
        for &a in actuators {
            hpea_impact::ContactPointModel::new(&self.params, a).map_err(invalid)?;
        }
        Ok(&self.params)
    }

    /// Checks the values every actuator uses ([`ImpactParams::validate_shared`]) and that
    /// `scenario.actuators` is not empty; the actuators' own sections are checked by
    /// [`Scenario::validated_params_for`] for the actuators that are run.
    pub fn validated_shared_params(&self) -> Result<&ImpactParams, ScenarioError> {
        let invalid = |source| ScenarioError::Invalid {
            origin: self.origin.clone(),
            source,
        };
        if self.meta.actuators.is_empty() {
            return Err(invalid(ImpactError::invalid(
                "scenario.actuators",
                "[]",
                "a non-empty list of electric, pneumatic, hybrid",
            )));
        }
        self.params.validate_shared().map_err(invalid)?;
        Ok(&self.params)
    }

    /// The validated contact surface of `[contact_surface]` (after any command-line
    /// overrides); `NotGiven` when the section gives no geometry.
    pub fn contact_surface(&self) -> Result<hpea_contact::ContactSurface, ScenarioError> {
        self.contact_surface
            .surface()
            .map_err(|e| ScenarioError::InvalidHpea {
                origin: self.origin.clone(),
                message: e.to_string(),
            })
    }

    /// Checks the plant and controller values (sections prefixed to the field names).
    pub fn validated_hpea(&self) -> Result<&HpeaParams, ScenarioError> {
        let invalid = |message: String| ScenarioError::InvalidHpea {
            origin: self.origin.clone(),
            message,
        };
        self.hpea
            .plant
            .validate()
            .map_err(|e| invalid(format!("[plant] {e}")))?;
        self.hpea
            .controller
            .validate()
            .map_err(|e| invalid(format!("[controller] {e}")))?;
        self.hpea
            .controller
            .validate_with_plant(&self.hpea.plant)
            .map_err(|e| invalid(e.to_string()))?;
        self.hpea
            .full
            .validate()
            .map_err(|e| invalid(e.to_string()))?;
        let (lo, hi) = self.hpea.plant.cylinders.angle_limits_rad();
        let angle = self.hpea.full.impact_angle_deg;
        if !(angle.to_radians() >= lo && angle.to_radians() <= hi) {
            return Err(invalid(format!(
                "invalid value for `full.impact_angle_deg`: {angle} (allowed: within the actuator's stroke, {:.1} to {:.1} deg)",
                lo.to_degrees(),
                hi.to_degrees()
            )));
        }
        Ok(&self.hpea)
    }

    /// The ISO/TS 15066 check of one simulated impact against this scenario's region and
    /// contact type, with the scenario's limit set (`check.limits`), by the one assessment policy ([`hpea_iso15066::assess_force`]): a run
    /// that had not settled is at best INCONCLUSIVE, never a PASS; a non-finite peak is an
    /// error. The pressure of the same force is checked with the scenario's contact
    /// surface ([`hpea_sweep::assess_pressure`]).
    pub fn assess(&self, result: &ImpactResult) -> Result<Assessment, ScenarioError> {
        let a = assess_force(
            &self.check.limits,
            self.check.body_region,
            self.check.contact_type,
            &result.observed_contact(),
        )?;
        let pressure = hpea_sweep::assess_pressure(
            &self.check.limits,
            &self.contact_surface()?,
            self.contact_surface.pressure_measure,
            self.check.body_region,
            self.check.contact_type,
            result.assessed_force_n(),
        )
        .map_err(ScenarioError::Pressure)?;
        Ok(Assessment {
            force: a.force,
            clamping: a.clamping,
            verdict: a.verdict,
            pressure,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robustness_section_round_trips_and_rejects_bad_values_with_the_field() {
        use hpea_coupled::robustness::{Distribution, Spread};
        let s = Scenario::paper();
        assert_eq!(s.robustness, None);
        assert_eq!(s.spread(), Spread::default());
        let text = "[robustness]\nfriction = 0.1\nmax_pressure_noise_pa = 0\ndistribution = \"truncated-normal\"\ntruncated_normal_sigmas = 2\n[robustness.distributions]\npayload = \"uniform\"\n";
        let s = Scenario::from_toml_str(text, "<test>").unwrap();
        let spread = s.spread();
        assert_eq!(spread.friction, 0.1);
        assert_eq!(
            spread.inertia,
            Spread::default().inertia,
            "unset keeps the default"
        );
        assert_eq!(spread.max_pressure_noise_pa, 0.0);
        assert_eq!(spread.distribution, Distribution::TruncatedNormal);
        assert_eq!(spread.distributions.payload, Some(Distribution::Uniform));
        // Written back as TOML and read again: the same spread.
        let back = format!(
            "[robustness]\n{}",
            toml::to_string(&spread)
                .unwrap()
                .replace("[distributions]", "[robustness.distributions]")
        );
        let again = Scenario::from_toml_str(&back, "<test>").unwrap();
        assert_eq!(again.spread(), spread, "{back}");
        for (bad, needle) in [
            ("[robustness]\nfriction = 1.5\n", "robustness.friction"),
            (
                "[robustness]\nsupply_pressure = -0.1\n",
                "robustness.supply_pressure",
            ),
            (
                "[robustness]\nmax_pressure_noise_pa = 2e5\n",
                "robustness.max_pressure_noise_pa",
            ),
            (
                "[robustness]\ntruncated_normal_sigmas = 9\n",
                "robustness.truncated_normal_sigmas",
            ),
            ("[robustness]\nfricton = 0.1\n", "fricton"),
            ("[robustness]\ndistribution = \"normal\"\n", "distribution"),
            ("[robustness.distributions]\nnoise = \"uniform\"\n", "noise"),
        ] {
            let e = Scenario::from_toml_str(bad, "<test>")
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }

    #[test]
    fn empty_file_is_the_paper() {
        let s = Scenario::from_toml_str("", "<test>").unwrap();
        assert_eq!(s.params, ImpactParams::paper());
        assert_eq!(s.meta, ScenarioMeta::default());
    }

    #[test]
    fn unknown_field_is_rejected_with_its_name() {
        let err =
            Scenario::from_toml_str("[simulation]\nspeed_m_per_sec = 0.3\n", "<test>").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("speed_m_per_sec"), "{msg}");
        assert!(matches!(err, ScenarioError::Parse { .. }));
    }

    #[test]
    fn unknown_section_is_rejected() {
        let err = Scenario::from_toml_str("[simulaton]\n", "<test>").unwrap_err();
        assert!(err.to_string().contains("simulaton"), "{err}");
    }

    #[test]
    fn out_of_range_value_names_field_value_and_range() {
        let err = Scenario::from_toml_str("[contact]\nhead_stiffness_n_per_m = -5.0\n", "<test>")
            .unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("contact.body_stiffness_n_per_m"), "{msg}");
        assert!(msg.contains("-5"), "{msg}");
        assert!(msg.contains("> 0"), "{msg}");
    }

    #[test]
    fn unknown_actuator_and_region_are_rejected() {
        let err =
            Scenario::from_toml_str("[scenario]\nactuators = [\"steam\"]\n", "<test>").unwrap_err();
        assert!(err.to_string().contains("steam"), "{err}");
        let err =
            Scenario::from_toml_str("[check]\nbody_region = \"knee\"\n", "<test>").unwrap_err();
        assert!(err.to_string().contains("knee"), "{err}");
    }

    /// The actuators' own sections are checked for the actuators that are run (after the
    /// overrides that choose them, `--actuator`), not when the file is read.
    #[test]
    fn pneumatic_mass_larger_than_arm_is_an_error_not_a_panic() {
        let mut s =
            Scenario::from_toml_str("[pneumatic]\npiston_equivalent_mass_kg = 5.0\n", "<test>")
                .unwrap();
        let err = s.validated_params().unwrap_err();
        assert!(
            err.to_string()
                .contains("pneumatic.piston_equivalent_mass_kg"),
            "{err}"
        );
        s.meta.actuators = vec![Actuator::Electric];
        s.validated_params().unwrap();
        assert!(s.validated_params_for(&[Actuator::Hybrid]).is_err());
    }

    /// Issue 24, item 8: a link without inertia is no reason to refuse an electric run;
    /// the pneumatic run that it does break names the link.
    #[test]
    fn a_massless_link_is_reported_for_the_pneumatic_run_only() {
        let mut s = Scenario::from_toml_str("[link]\ninertia_kg_m2 = 0.0\n", "<test>").unwrap();
        let err = s.validated_params().unwrap_err().to_string();
        assert!(err.contains("`link.inertia_kg_m2`: 0 (allowed: "), "{err}");
        s.meta.actuators = vec![Actuator::Electric];
        assert_eq!(s.validated_params().unwrap().link.inertia_kg_m2, 0.0);
    }

    #[test]
    fn shipped_paper_scenario_equals_the_built_in_preset() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig7.toml");
        let s = Scenario::load(&path).unwrap();
        assert_eq!(s.params, ImpactParams::paper());
        assert_eq!(s.check, CheckSpec::default());
        assert_eq!(s.meta.actuators, Actuator::ALL.to_vec());
    }

    fn repo_path(rel: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(rel)
    }

    #[test]
    fn limits_default_to_the_builtin_set_and_resolve_relative_to_the_file() {
        let s = Scenario::paper();
        assert_eq!(s.check.limits.name(), "iso-ts-15066-2016");
        let s =
            Scenario::from_toml_str("[check]\nlimits = \"iso-ts-15066-2016\"\n", "<t>").unwrap();
        assert_eq!(s.check, CheckSpec::default());
        // A scenario in scenarios/ names the example file relative to itself.
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        std::fs::create_dir_all(dir.join("limits")).unwrap();
        std::fs::copy(
            repo_path("scenarios/limits/example-custom.toml"),
            dir.join("limits/custom.toml"),
        )
        .unwrap();
        let scen = dir.join("cell.toml");
        std::fs::write(&scen, "[check]\nlimits = \"limits/custom.toml\"\n").unwrap();
        let s = Scenario::load(&scen).unwrap();
        assert_eq!(s.check.limits.name(), "example-custom");
        assert_eq!(
            s.check
                .limits
                .force_limit_n(BodyRegion::Chest, ContactType::QuasiStatic),
            Some(100.0)
        );
        std::fs::write(&scen, "[check]\nlimits = \"limits/none.toml\"\n").unwrap();
        let err = Scenario::load(&scen).unwrap_err();
        assert!(matches!(err, ScenarioError::Limits { .. }), "{err:?}");
        assert!(
            err.to_string().contains("check.limits") && err.to_string().contains("none.toml"),
            "{err}"
        );
        let err = Scenario::from_toml_str("[check]\nlimits = \"dguv\"\n", "<t>").unwrap_err();
        assert!(
            err.to_string().contains("unknown limit set `dguv`"),
            "{err}"
        );
        let err = Scenario::from_toml_str("[check]\nlimit = \"x\"\n", "<t>").unwrap_err();
        assert!(err.to_string().contains("unknown field `limit`"), "{err}");
    }

    #[test]
    fn assess_uses_the_scenario_limit_set() {
        // A chest impact whose peak lies between the custom (100 N) and the ISO/TS 15066
        // (140 N) quasi-static limits: PASS with the built-in set, FAIL with the custom one.
        let mut s = Scenario::paper();
        s.check.body_region = BodyRegion::Chest;
        s.meta.actuators = vec![Actuator::Electric];
        s.params.simulation.speed_m_per_s = 0.5;
        s.params.contact.body_stiffness_n_per_m = 25.0e3;
        let r = hpea_impact::simulate(&s.params, Actuator::Electric, Default::default()).unwrap();
        assert!(
            r.peak_force_n > 100.0 && r.peak_force_n <= 140.0,
            "peak {} N is not between the two limits: choose another speed",
            r.peak_force_n
        );
        let iso = s.assess(&r).unwrap();
        assert_eq!(iso.force.limit_set(), "iso-ts-15066-2016");
        assert_eq!(iso.force.limit_n(), Some(140.0));
        s.check.limits =
            Arc::new(LimitSet::load(&repo_path("scenarios/limits/example-custom.toml")).unwrap());
        let custom = s.assess(&r).unwrap();
        assert_eq!(custom.force.limit_set(), "example-custom");
        assert_eq!(custom.force.limit_n(), Some(100.0));
        assert_eq!(custom.verdict, Outcome::Fail);
        assert_eq!(iso.verdict, Outcome::Pass, "{:?}", iso.force.note());
    }

    #[test]
    fn no_contact_surface_is_not_given() {
        let s = Scenario::from_toml_str("", "<test>").unwrap();
        assert_eq!(
            s.contact_surface().unwrap(),
            hpea_contact::ContactSurface::NotGiven
        );
    }

    #[test]
    fn contact_surface_section_parses_and_is_validated() {
        let s = Scenario::from_toml_str(
            "[contact_surface]\nradius_m = 0.04\ncover_thickness_m = 0.01\n",
            "<test>",
        )
        .unwrap();
        assert!(matches!(
            s.contact_surface().unwrap(),
            hpea_contact::ContactSurface::Sphere { radius_m, .. } if radius_m == 0.04
        ));
        let s = Scenario::from_toml_str(
            "[contact_surface]\nshape = \"edge\"\nradius_m = 0.001\nlength_m = 0.02\npressure_measure = \"mean-over-1cm2\"\n",
            "<test>",
        )
        .unwrap();
        assert_eq!(s.contact_surface().unwrap().shape_name(), "edge");
        for (text, needle) in [
            (
                "radius_m = 0.04\narea_m2 = 1e-4\n",
                "contact_surface.area_m2",
            ),
            (
                "shape = \"cylinder\"\nradius_m = 0.04\n",
                "contact_surface.length_m",
            ),
            ("shape = \"given-area\"\n", "contact_surface.area_m2"),
            ("radius_m = -0.04\n", "contact_surface.radius_m"),
            ("area_m2 = inf\n", "contact_surface.area_m2"),
            (
                "radius_m = 0.04\ncover_modulus_pa = 0.0\n",
                "contact_surface.cover_modulus_pa",
            ),
            ("radius_mm = 40\n", "radius_mm"),
            ("shape = \"cube\"\n", "cube"),
        ] {
            let err = Scenario::from_toml_str(&format!("[contact_surface]\n{text}"), "<test>")
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn command_line_radius_and_area_replace_each_other() {
        let mut c = ContactSurfaceSection {
            area_m2: Some(1e-4),
            ..Default::default()
        };
        c.set_radius_m(0.02);
        assert_eq!(c.surface().unwrap().shape_name(), "sphere");
        c.set_area_m2(2e-4);
        assert_eq!(
            c.surface().unwrap(),
            hpea_contact::ContactSurface::GivenArea { area_m2: 2e-4 }
        );
        let mut c = ContactSurfaceSection {
            shape: Some(SurfaceShape::Cylinder),
            length_m: Some(0.1),
            ..Default::default()
        };
        c.set_radius_m(0.03);
        assert_eq!(c.surface().unwrap().shape_name(), "cylinder");
    }

    proptest::proptest! {
        #[test]
        fn parsing_arbitrary_text_never_panics(text in "\\PC{0,200}") {
            let _ = Scenario::from_toml_str(&text, "<proptest>");
        }

        #[test]
        fn parsing_arbitrary_simulation_numbers_never_panics(
            speed in proptest::num::f64::ANY,
            dt in proptest::num::f64::ANY,
            window in proptest::num::f64::ANY,
        ) {
            let text = format!(
                "[simulation]\nspeed_m_per_s = {speed:?}\ndt_s = {dt:?}\nwindow_s = {window:?}\n"
            );
            let _ = Scenario::from_toml_str(&text, "<proptest>");
        }
    }
}
