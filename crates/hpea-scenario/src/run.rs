//! Running a scenario's impacts and the shape of their JSON result: the one implementation
//! behind `hpea impact` (table, `--format json`, CSV) and the Python bindings
//! (`hpea.impact`), so that both give the same keys and numbers.
//!
//! [`run_impacts`] simulates every actuator observed until the contact has settled (the
//! verdict, [`Scenario::assess`]) and, when asked, again over the fixed window
//! `simulation.window_s` (the paper's Fig. 7 comparison, never a verdict). [`impact_json`]
//! is one result as the serialisable object of `hpea impact --format json`.
//!
//! A sweep of a scenario (`hpea sweep`, `hpea max-speed` and Python's `hpea.sweep`,
//! `hpea.max_speed`) is built here too, so that the command line and Python share one rule:
//! the grid ([`sweep_spec`], [`scenario_sweep_spec`]), the `[scene]`'s contact points
//! ([`scene_contacts`]), the impact model ([`sweep_simulator`], [`sweep_run`]) and the one
//! contact point of a largest-permissible-speed search ([`max_speed_spec`]).

use hpea_impact::{simulate, Actuator, ImpactParams, ImpactResult, InitialState, RunOptions};
use serde::Serialize;

use crate::{Assessment, Scenario, ScenarioError};

/// Rows kept per actuator in recorded traces (CSV files, plots, Python arrays): every
/// k-th step, the peak and the last step ([`hpea_impact::Trace::decimated`]).
pub const TRACE_ROWS: usize = 20_000;

/// Which impact model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImpactModel {
    /// The paper's lumped models (section VII).
    #[default]
    Lumped,
    /// The full HPEA plant and control loop (electric: the lumped model is its full model).
    Full,
}

impl ImpactModel {
    /// `lumped` or `full`.
    pub fn name(self) -> &'static str {
        match self {
            ImpactModel::Lumped => "lumped",
            ImpactModel::Full => "full",
        }
    }
}

impl std::str::FromStr for ImpactModel {
    type Err = hpea_fmt::InvalidParameter;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "lumped" => Ok(ImpactModel::Lumped),
            "full" => Ok(ImpactModel::Full),
            _ => Err(hpea_fmt::InvalidParameter {
                field: "model".into(),
                value: s.into(),
                allowed: "lumped or full".into(),
            }),
        }
    }
}

/// Why [`run_impacts`] gave no result. Every variant but a non-finite run
/// ([`RunError::is_non_finite`]) is bad input: a value out of range, named with its field.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario (a value out of range, a bad contact surface, a check that cannot be made).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The lumped impact engine.
    #[error(transparent)]
    Impact(#[from] hpea_impact::ImpactError),
    /// The full model's run or air identification.
    #[error(transparent)]
    Coupled(#[from] hpea_coupled::CoupledError),
    /// The full model's valve identification.
    #[error(transparent)]
    Control(#[from] hpea_control::ControlError),
    /// A sweep's axes or its evaluation.
    #[error(transparent)]
    Sweep(#[from] hpea_sweep::SweepError),
    /// A value given to a run out of range (field, value, allowed range).
    #[error(transparent)]
    InvalidParameter(#[from] hpea_fmt::InvalidParameter),
    /// The `[scene]`: a value out of range, or an arm that starts inside a body.
    #[error("[scene] {0}")]
    Scene(#[from] hpea_scene::SceneError),
    /// A scene was needed and the scenario has none.
    #[error("scenario {origin}: no [scene] section")]
    NoScene {
        /// Where the scenario came from (its file, `<dict>`, `built-in`).
        origin: String,
    },
    /// The scene's swept arm reaches none of its bodies: a sweep over it has no point.
    #[error("[scene]: the swept arm reaches none of the bodies")]
    SceneUnreached,
}

impl RunError {
    /// Whether the simulation itself went non-finite (not bad input).
    pub fn is_non_finite(&self) -> bool {
        use hpea_coupled::CoupledError as C;
        use hpea_impact::ImpactError as I;
        matches!(
            self,
            RunError::Impact(I::NonFinite { .. })
                | RunError::Coupled(C::Impact(I::NonFinite { .. }))
                | RunError::Coupled(C::Plant(hpea_plant::PlantError::NonFinite { .. }))
        )
    }
}

/// How [`run_impacts`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ImpactRunOptions {
    /// Record the traces (at most [`TRACE_ROWS`] rows per actuator).
    pub traces: bool,
    /// Lumped or full model.
    pub model: ImpactModel,
    /// Also run over the fixed window `simulation.window_s` (the paper comparison).
    pub window: bool,
    /// Record the traces of the window runs instead of the settled ones.
    pub window_traces: bool,
}

/// One actuator's run with its ISO/TS 15066 assessment.
#[derive(Debug, Clone)]
pub struct Evaluated {
    /// The run observed until settled (the verdict's run).
    pub result: ImpactResult,
    /// Its ISO/TS 15066 assessment ([`Scenario::assess`]).
    pub assessment: Assessment,
    /// `lumped` or `full`.
    pub model: ImpactModel,
    /// The linear spring (lumped) or the locked-valve stiffness at the impact (full).
    pub effective_air_stiffness_n_per_m: Option<f64>,
    /// `t_d` (lumped) or the identified 50 % delay of the delivered torque (full).
    pub effective_delay_s: Option<f64>,
    /// Contact-point speed when the cover touched.
    pub measured_approach_speed_m_per_s: f64,
    /// The same impact over the fixed window `simulation.window_s` (the paper comparison),
    /// when asked for. Never the basis of the verdict.
    pub window: Option<ImpactResult>,
    /// Full model with a venting stop (category 0 or 1, or `stop.after = "vent"`): the
    /// time from the start of venting until the pneumatic torque has fallen to 5 % of its
    /// value then ([`hpea_coupled::FullImpactResult::vent_time_s`]); `None` when nothing
    /// vented, it did not fall that far within the observation, or the model is lumped.
    pub vent_time_s: Option<f64>,
}

impl Evaluated {
    /// The verdict of force (peak and clamping) and pressure together; a pressure that is
    /// not assessed adds nothing, and [`Evaluated::verdict_label`] says so.
    pub fn verdict(&self) -> hpea_iso15066::Outcome {
        self.assessment.contact_verdict()
    }

    /// The verdict with what it covers (`PASS (force only; ...)` without a contact surface).
    pub fn verdict_label(&self) -> String {
        hpea_sweep::verdict_label(
            self.verdict(),
            1,
            u64::from(self.assessment.pressure.verdict.is_none()),
        )
    }
}

/// Runs every actuator observed until settled (the verdict) and, with `options.window`,
/// again over the fixed window `simulation.window_s` (the paper comparison). Traces come
/// from the settled run, or from the window run with `options.window_traces`. Everything
/// is validated before anything is simulated.
pub fn run_impacts(
    scenario: &Scenario,
    actuators: &[Actuator],
    options: ImpactRunOptions,
) -> Result<Vec<Evaluated>, RunError> {
    scenario.validated_params()?;
    let traced = RunOptions {
        record_trace: options.traces,
        max_trace_rows: TRACE_ROWS,
    };
    let p = &scenario.params;
    // A bad contact surface is bad input: rejected before anything is simulated.
    scenario.contact_surface()?;
    // The full model's valve models and air identification, once for all actuators.
    let full = if options.model == ImpactModel::Full && actuators.iter().any(|a| a.is_pneumatic()) {
        scenario.validated_hpea()?;
        let h = &scenario.hpea;
        let plant = hpea_coupled::impact_plant(p, &h.plant);
        let valves = hpea_control::identify_valves(&plant, &h.identification)?;
        let air = hpea_coupled::identify_air(
            &plant,
            &h.controller,
            &valves,
            h.full.impact_angle_deg.to_radians(),
            p.simulation.contact_distance_m,
            5.0,
        )?;
        Some((plant, valves, air))
    } else {
        None
    };
    let mut windowed = p.clone();
    windowed.simulation.observation = hpea_impact::Observation::Window;
    let no_trace = RunOptions::default();
    let run_one = |params: &ImpactParams, a: Actuator, options: RunOptions| {
        Ok::<_, RunError>(match (&full, a.is_pneumatic()) {
            (Some((plant, valves, air)), true) => {
                let r = hpea_coupled::simulate_full(
                    params,
                    plant,
                    &scenario.hpea.controller,
                    &scenario.hpea.full,
                    valves,
                    a,
                    options,
                )?;
                let speed = r.measured_approach_speed_m_per_s;
                (
                    r.result,
                    r.effective_air_stiffness_n_per_m,
                    air.delay_50_s,
                    speed,
                    r.vent_time_s,
                )
            }
            _ => {
                let r = simulate(params, a, options)?;
                let k = r.air_stiffness_n_per_m;
                let d = r.model.force_delay_s;
                (r, k, d, params.simulation.speed_m_per_s, None)
            }
        })
    };
    actuators
        .iter()
        .map(|&a| {
            let settled_options = if options.window_traces {
                no_trace
            } else {
                traced
            };
            let (result, k_eff, delay, speed, vent_time_s) = run_one(p, a, settled_options)?;
            let window = if options.window {
                let window_options = if options.window_traces {
                    traced
                } else {
                    no_trace
                };
                Some(run_one(&windowed, a, window_options)?.0)
            } else {
                None
            };
            let assessment = scenario.assess(&result)?;
            Ok(Evaluated {
                result,
                assessment,
                model: options.model,
                effective_air_stiffness_n_per_m: k_eff,
                effective_delay_s: delay,
                measured_approach_speed_m_per_s: speed,
                window,
                vent_time_s,
            })
        })
        .collect()
}

/// The clamping check after a protective stop, in [`IsoJson`].
#[derive(Debug, Clone, Serialize)]
pub struct ClampingJson<'a> {
    /// Always quasi-static.
    pub contact_type: &'a str,
    /// The force left on the body.
    pub force_n: f64,
    /// The quasi-static limit (null: not permissible).
    pub limit_n: Option<f64>,
    /// Limit - force.
    pub margin_n: Option<f64>,
    /// The clamping verdict.
    pub verdict: &'a str,
}

/// The ISO/TS 15066 part of [`ImpactJson`].
#[derive(Debug, Clone, Serialize)]
pub struct IsoJson<'a> {
    /// Body region (kebab case).
    pub body_region: &'a str,
    /// quasi-static or transient.
    pub contact_type: &'a str,
    /// The force limit (null: not permissible).
    pub limit_n: Option<f64>,
    /// Limit - assessed force.
    pub margin_n: Option<f64>,
    /// The worse of the peak check and, after a protective stop, the clamping check.
    pub verdict: &'a str,
    /// The peak check alone.
    pub peak_verdict: &'a str,
    /// Why the verdict is not PASS.
    pub note: Option<&'a str>,
    /// After a protective stop: the force left on the body, checked as clamping.
    pub clamping: Option<ClampingJson<'a>>,
    /// Whether the pressure was checked.
    pub pressure_checked: bool,
    /// The pressure checked (null: not assessed, no contact surface).
    pub peak_pressure_pa: Option<f64>,
    /// The pressure limit.
    pub pressure_limit_pa: Option<f64>,
    /// Limit - pressure.
    pub pressure_margin_pa: Option<f64>,
    /// The pressure check alone (null: not assessed, never a pass).
    pub pressure_verdict: Option<&'a str>,
    /// `peak` or `mean-over-1cm2`.
    pub pressure_measure: &'a str,
    /// The contact surface's shape.
    pub contact_surface: &'a str,
    /// Why the pressure verdict is not PASS, or that it was not assessed.
    pub pressure_note: Option<&'a str>,
    /// The verdict with what it covers (`PASS (force only; ...)`).
    pub verdict_label: String,
}

/// The fixed-window run of [`ImpactJson`] (the paper comparison).
#[derive(Debug, Clone, Serialize)]
pub struct WindowJson {
    /// The window.
    pub window_s: f64,
    /// Peak within the window.
    pub peak_force_n: f64,
    /// When.
    pub time_of_peak_s: f64,
    /// Peak of the first contact.
    pub first_contact_peak_force_n: f64,
    /// Force at the end of the window.
    pub final_force_n: f64,
    /// Whether it had settled by then.
    pub settled: bool,
}

/// One result of `hpea impact --format json` (and of the Python `hpea.impact`): the field
/// order is the key order.
#[derive(Debug, Clone, Serialize)]
pub struct ImpactJson<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// electric, pneumatic or hybrid.
    pub actuator: &'a str,
    /// lumped or full.
    pub model: &'a str,
    /// Approach speed.
    pub speed_m_per_s: f64,
    /// Lever arm of the contact.
    pub contact_distance_m: f64,
    /// `settled` (the default) or `window`.
    pub observation: hpea_impact::Observation,
    /// How long the verdict's run was observed.
    pub observed_s: f64,
    /// Whether it had settled (only a settled run can PASS).
    pub settled: bool,
    /// How it settled, when, the energy bound on every later force, or why not.
    pub settling: &'a hpea_impact::Settling,
    /// The force the verdict was taken on: `max(peak, energy bound)`.
    pub assessed_force_n: f64,
    /// The same impact over the fixed window (the paper comparison), when it was run.
    pub window: Option<WindowJson>,
    /// Integration step.
    pub dt_s: f64,
    /// Controller period.
    pub controller_period_s: f64,
    /// Initial state at contact onset.
    pub initial_state: InitialState,
    /// Peak contact force.
    pub peak_force_n: f64,
    /// When.
    pub time_of_peak_s: f64,
    /// Peak of the first contact.
    pub first_contact_peak_force_n: f64,
    /// When.
    pub time_of_first_contact_peak_s: f64,
    /// Largest body (skull) deflection.
    pub max_body_deflection_m: f64,
    /// Largest cover deflection (capped at the cover's thickness plus the link's share once
    /// it bottoms out).
    pub max_cover_deflection_m: f64,
    /// Whether the peak bottomed the cover out (`F > K_c t_c`); absent without a cover
    /// thickness (`contact.cover_thickness_m` unset: the cover never bottoms out).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cover_bottomed_out: Option<bool>,
    /// Whether contact was made.
    pub contact_made: bool,
    /// Whether contact was lost after the first impact.
    pub contact_lost: bool,
    /// When.
    pub contact_lost_time_s: Option<f64>,
    /// Number of contacts.
    pub contact_count: u32,
    /// Force at the end of the observation.
    pub final_force_n: f64,
    /// Whether the actuator saturated.
    pub actuator_saturated: bool,
    /// Reflected mass at the contact point (eq. 30).
    pub equivalent_mass_kg: f64,
    /// The air spring of the lumped pneumatic and hybrid models.
    pub air_stiffness_n_per_m: Option<f64>,
    /// Its variant.
    pub air_stiffness_model: Option<&'a str>,
    /// See [`Evaluated::effective_air_stiffness_n_per_m`].
    pub effective_air_stiffness_n_per_m: Option<f64>,
    /// See [`Evaluated::effective_delay_s`].
    pub effective_delay_s: Option<f64>,
    /// Contact-point speed when the cover touched.
    pub measured_approach_speed_m_per_s: f64,
    /// Protective stop: when the collision was detected.
    pub detection_time_s: Option<f64>,
    /// When the stop took effect.
    pub stop_time_s: Option<f64>,
    /// Peak after the stop.
    pub peak_force_after_stop_n: Option<f64>,
    /// What the arm did after the stop.
    pub after_stop: Option<&'a str>,
    /// The collision detector of the stop (`force`, `position-error`, `momentum-observer`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detector: Option<&'a str>,
    /// The IEC 60204-1 stop category, when one was asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_category: Option<u8>,
    /// See [`Evaluated::vent_time_s`] (null: nothing vented, not within the observation, or
    /// not applicable).
    pub vent_time_s: Option<f64>,
    /// The ISO/TS 15066 check.
    pub iso15066: IsoJson<'a>,
    /// The limit set of the verdict: name, version, source, SHA-256.
    pub limits: hpea_iso15066::LimitSetId,
}

/// The name of the scenario's contact surface (`invalid` when it does not validate).
pub fn surface_name(scenario: &Scenario) -> &'static str {
    scenario
        .contact_surface()
        .map_or("invalid", |s| s.shape_name())
}

/// One run as the object of `hpea impact --format json`.
pub fn impact_json<'a>(scenario: &'a Scenario, run: &'a Evaluated) -> ImpactJson<'a> {
    let r = &run.result;
    let f = &run.assessment.force;
    ImpactJson {
        scenario: &scenario.meta.name,
        actuator: r.actuator.name(),
        model: run.model.name(),
        speed_m_per_s: r.speed_m_per_s,
        contact_distance_m: r.contact_distance_m,
        observation: r.observation,
        observed_s: r.observed_s,
        settled: r.settled,
        settling: &r.settling,
        assessed_force_n: r.assessed_force_n(),
        window: run.window.as_ref().map(|w| WindowJson {
            window_s: w.observed_s,
            peak_force_n: w.peak_force_n,
            time_of_peak_s: w.time_of_peak_s,
            first_contact_peak_force_n: w.first_contact_peak_force_n,
            final_force_n: w.final_force_n,
            settled: w.settled,
        }),
        dt_s: r.dt_s,
        controller_period_s: r.controller_period_s,
        initial_state: scenario.params.simulation.initial_state,
        peak_force_n: r.peak_force_n,
        time_of_peak_s: r.time_of_peak_s,
        first_contact_peak_force_n: r.first_contact_peak_force_n,
        time_of_first_contact_peak_s: r.time_of_first_contact_peak_s,
        max_body_deflection_m: r.max_body_deflection_m,
        max_cover_deflection_m: r.max_cover_deflection_m,
        cover_bottomed_out: r.cover_bottomed_out,
        contact_made: r.contact_made,
        contact_lost: r.contact_lost,
        contact_lost_time_s: r.contact_lost_time_s,
        contact_count: r.contact_count,
        final_force_n: r.final_force_n,
        actuator_saturated: r.actuator_saturated,
        equivalent_mass_kg: r.model.equivalent_mass_kg,
        air_stiffness_n_per_m: r.air_stiffness_n_per_m,
        air_stiffness_model: r.air_stiffness_model.map(|m| m.name()),
        effective_air_stiffness_n_per_m: run.effective_air_stiffness_n_per_m,
        effective_delay_s: run.effective_delay_s,
        measured_approach_speed_m_per_s: run.measured_approach_speed_m_per_s,
        detection_time_s: r.detection_time_s,
        stop_time_s: r.stop_time_s,
        peak_force_after_stop_n: r.peak_force_after_stop_n,
        after_stop: r.after_stop.map(|a| a.name()),
        detector: r.detector.map(|d| d.name()),
        stop_category: r.stop_category.map(u8::from),
        vent_time_s: run.vent_time_s,
        iso15066: IsoJson {
            body_region: f.body_region().as_str(),
            contact_type: f.contact_type().as_str(),
            limit_n: f.limit_n(),
            margin_n: f.margin_n(),
            verdict: run.verdict().as_str(),
            peak_verdict: f.verdict().as_str(),
            note: f.note(),
            clamping: run.assessment.clamping.as_ref().map(|c| ClampingJson {
                contact_type: c.contact_type().as_str(),
                force_n: c.peak_force_n(),
                limit_n: c.limit_n(),
                margin_n: c.margin_n(),
                verdict: c.verdict().as_str(),
            }),
            pressure_checked: run.assessment.pressure.verdict.is_some(),
            peak_pressure_pa: run.assessment.pressure.checked_pa(),
            pressure_limit_pa: run.assessment.pressure.limit_pa,
            pressure_margin_pa: run.assessment.pressure.margin_pa,
            pressure_verdict: run.assessment.pressure.verdict.map(|v| v.as_str()),
            pressure_measure: scenario.contact_surface.pressure_measure.as_str(),
            contact_surface: surface_name(scenario),
            pressure_note: run.assessment.pressure.note.as_deref(),
            verdict_label: run.verdict_label(),
        },
        limits: scenario.check.limits.id(),
    }
}

/// The axes of a sweep over a scenario (`hpea sweep`'s options, Python's `hpea.sweep`); an
/// axis left `None` is the scenario's `[sweep]` axis, else its single value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepAxes {
    /// Actuators [default: `[sweep] actuators`, else `scenario.actuators`].
    pub actuators: Option<Vec<Actuator>>,
    /// Approach speeds [default: `[sweep] speeds_m_per_s`, else `simulation.speed_m_per_s`].
    pub speeds_m_per_s: Option<Vec<f64>>,
    /// Lever arms [default: `[sweep] contact_distances_m`, else
    /// `simulation.contact_distance_m`].
    pub contact_distances_m: Option<Vec<f64>>,
    /// Payloads [default: `[sweep] payloads_kg`, else `payload.mass_kg`].
    pub payloads_kg: Option<Vec<f64>>,
    /// Body regions [default: `[sweep] body_regions`, else `check.body_region`].
    pub body_regions: Option<Vec<hpea_iso15066::BodyRegion>>,
    /// Constrained (quasi-static) or free (transient) regions [default: `[sweep]
    /// constrained`, else whether `check.contact_type` is quasi-static].
    pub constrained: Option<bool>,
    /// Observation window `simulation.window_s` of every point.
    pub window_s: Option<f64>,
}

/// Contact points that replace the grid of body regions x contact distances (a `[scene]`'s
/// first contacts, with the driven inertia of its arm).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneContacts {
    /// `link.inertia_kg_m2` of the scene's arm.
    pub driven_inertia_kg_m2: f64,
    /// One per body the swept arm reaches.
    pub contact_points: Vec<hpea_sweep::ContactPoint>,
}

/// The scenario's `[scene]` built (rapier3d multibody, parry3d shapes).
pub fn build_scene(scenario: &Scenario) -> Result<hpea_scene::Scene, RunError> {
    let params = scenario.scene.as_ref().ok_or_else(|| RunError::NoScene {
        origin: scenario.origin.clone(),
    })?;
    Ok(hpea_scene::Scene::new(params)?)
}

/// The driven joint's turn that a scene's first contacts are searched over: positive
/// (`+1`), up to a full turn (2 pi rad). `hpea scene`, the cell plot and every scene sweep
/// use this one search.
pub const SCENE_SWEEP: (f64, f64) = (1.0, std::f64::consts::TAU);

/// The first contact with each body of `scene` as the driven joint turns ([`SCENE_SWEEP`],
/// [`hpea_scene::Scene::first_contacts`]).
pub fn first_contacts(scene: &hpea_scene::Scene) -> Result<Vec<hpea_scene::ContactInfo>, RunError> {
    let (direction, max_sweep_rad) = SCENE_SWEEP;
    Ok(scene.first_contacts(direction, max_sweep_rad)?)
}

/// The contact points of a sweep over the scenario's `[scene]`: one per body the swept arm
/// reaches ([`first_contacts`]), each with the lever arm `d_i` of the contact, its body
/// region, whether the body is constrained, the scenario's contact surface and the cover
/// stiffness and thickness of the link that touches; and the scene arm's driven inertia,
/// which replaces `link.inertia_kg_m2` (so the reflected mass, eq. 30, is the scene's). An
/// arm that reaches no body is an error ([`RunError::SceneUnreached`]), never an empty sweep.
pub fn scene_contacts(scenario: &Scenario) -> Result<SceneContacts, RunError> {
    let surface = scenario.contact_surface()?;
    let scene = build_scene(scenario)?;
    let contacts = first_contacts(&scene)?;
    if contacts.is_empty() {
        return Err(RunError::SceneUnreached);
    }
    let links = scenario.scene.as_ref().map_or(&[][..], |p| &p.links[..]);
    Ok(SceneContacts {
        driven_inertia_kg_m2: scene.driven_inertia_kg_m2(),
        contact_points: contacts
            .into_iter()
            .map(|c| hpea_sweep::ContactPoint {
                label: c.body.clone(),
                contact_distance_m: c.lever_arm_m,
                body_region: c.region,
                constrained: c.constrained,
                surface,
                cover_stiffness_n_per_m: Some(c.cover_stiffness_n_per_m),
                // The touching link's cover (the payload's is the last link's, as its
                // stiffness is): it bottoms out past K_c t_c (`hpea_contact`).
                cover_thickness_m: links
                    .get(c.link_index.unwrap_or(links.len().wrapping_sub(1)))
                    .map(|l| l.cover_thickness_m),
            })
            .collect(),
    })
}

/// Whether a sweep of `scenario` takes its contact points from the `[scene]`: the scenario
/// has one, and no contact distances are given (neither by the caller,
/// `contact_distances_given`, nor by `[sweep] contact_distances_m`).
pub fn sweep_uses_scene(scenario: &Scenario, contact_distances_given: bool) -> bool {
    scenario.scene.is_some()
        && !contact_distances_given
        && scenario.sweep.contact_distances_m.is_none()
}

/// The validated sweep spec of `scenario` over `axes` with the scene's contact points when
/// the sweep takes them from the scene ([`sweep_uses_scene`], [`scene_contacts`]): the rule
/// of `hpea sweep` and Python's `hpea.sweep`.
pub fn scenario_sweep_spec(
    scenario: &Scenario,
    axes: &SweepAxes,
) -> Result<hpea_sweep::SweepSpec, RunError> {
    let scene = if sweep_uses_scene(scenario, axes.contact_distances_m.is_some()) {
        scenario.validated_shared_params()?;
        Some(scene_contacts(scenario)?)
    } else {
        None
    };
    sweep_spec(scenario, axes, scene)
}

/// The impact model of a sweep or a speed search: the lumped model, or the full model with
/// the valve models identified once per payload of `payloads_kg` (when a pneumatic actuator
/// is among `actuators`; electric runs need none).
pub fn sweep_simulator(
    scenario: &Scenario,
    model: ImpactModel,
    payloads_kg: &[f64],
    actuators: &[Actuator],
) -> Result<Box<dyn hpea_sweep::Simulator + Send>, RunError> {
    if model == ImpactModel::Lumped {
        return Ok(Box::new(hpea_sweep::Lumped::default()));
    }
    let h = &scenario.hpea;
    let mut full =
        hpea_coupled::FullModel::new(h.plant.clone(), h.controller.clone(), h.full.clone());
    if actuators.iter().any(|a| a.is_pneumatic()) {
        let h = scenario.validated_hpea()?;
        full.identify_valves(&scenario.params, &h.identification, payloads_kg)?;
    }
    Ok(Box::new(full))
}

/// The model's name and the inputs of the model that the sweep spec does not hold (the full
/// model's plant, controller, identification and `[full]` sections), for the manifest's
/// hash; the whole sweep, rayon's default threads.
pub fn sweep_run(scenario: &Scenario, model: ImpactModel) -> hpea_sweep::SweepRun {
    let mut run = hpea_sweep::SweepRun::lumped();
    if model == ImpactModel::Full {
        let h = &scenario.hpea;
        run.model = model.name().into();
        run.model_params = serde_json::json!({
            "plant": h.plant,
            "controller": h.controller,
            "identification": h.identification,
            "full": h.full,
        });
    }
    run
}

/// The one contact point of a largest-permissible-speed search (`hpea max-speed`, Python's
/// `hpea.max_speed`): `actuator` at lever arm `contact_distance_m` on `region`, payload
/// `payload_kg`, constrained or not [default: whether `check.contact_type` is
/// quasi-static], the scenario's contact surface, label `d={d}`. The `[scene]` and `[sweep]`
/// sections do not enter: the point is the one given.
pub fn max_speed_spec(
    scenario: &Scenario,
    actuator: Actuator,
    region: hpea_iso15066::BodyRegion,
    contact_distance_m: f64,
    payload_kg: f64,
    constrained: Option<bool>,
) -> Result<hpea_sweep::SweepSpec, RunError> {
    let p = scenario.validated_params_for(&[actuator])?;
    let d = contact_distance_m;
    let constrained = constrained
        .unwrap_or(scenario.check.contact_type == hpea_iso15066::ContactType::QuasiStatic);
    let spec = hpea_sweep::SweepSpec {
        base: p.clone(),
        actuators: vec![actuator],
        contact_points: vec![hpea_sweep::ContactPoint {
            label: format!("d={d}"),
            contact_distance_m: d,
            body_region: region,
            constrained,
            surface: scenario.contact_surface()?,
            cover_stiffness_n_per_m: None,
            cover_thickness_m: None,
        }],
        payloads_kg: vec![payload_kg],
        speeds_m_per_s: vec![0.0],
        pressure_measure: scenario.contact_surface.pressure_measure,
        limits: scenario.check.limits.clone(),
    };
    spec.validate()?;
    Ok(spec)
}

/// The validated sweep spec of `scenario` over `axes` (the rule of `hpea sweep`): contact
/// points body region by body region, each at every distance (label `d={d}`), or the
/// scene's contacts; a value listed twice or out of range is an error naming the option.
/// With a scene, body regions and whether they are constrained come from its bodies: giving
/// them in `axes` too is an error.
pub fn sweep_spec(
    scenario: &Scenario,
    axes: &SweepAxes,
    scene: Option<SceneContacts>,
) -> Result<hpea_sweep::SweepSpec, RunError> {
    let sw = &scenario.sweep;
    let actuators = axes
        .actuators
        .clone()
        .or_else(|| sw.actuators.clone())
        .unwrap_or_else(|| scenario.meta.actuators.clone());
    let p = scenario.validated_params_for(&actuators)?;
    if scene.is_some() && (axes.body_regions.is_some() || axes.constrained.is_some()) {
        return Err(hpea_fmt::InvalidParameter::new(
            "body_regions / constrained",
            "given with a [scene]",
            "none: with a [scene] the body regions and whether they are constrained come from the scene's bodies",
        )
        .into());
    }
    let pick = |given: &Option<Vec<f64>>, file: &Option<Vec<f64>>, default: f64| {
        given
            .clone()
            .or_else(|| file.clone())
            .unwrap_or_else(|| vec![default])
    };
    let speeds = pick(
        &axes.speeds_m_per_s,
        &sw.speeds_m_per_s,
        p.simulation.speed_m_per_s,
    );
    let distances = pick(
        &axes.contact_distances_m,
        &sw.contact_distances_m,
        p.simulation.contact_distance_m,
    );
    let payloads = pick(&axes.payloads_kg, &sw.payloads_kg, p.payload.mass_kg);
    let regions = axes
        .body_regions
        .clone()
        .or_else(|| sw.body_regions.clone())
        .unwrap_or_else(|| vec![scenario.check.body_region]);
    let constrained = axes
        .constrained
        .or(sw.constrained)
        .unwrap_or(scenario.check.contact_type == hpea_iso15066::ContactType::QuasiStatic);
    let surface = scenario.contact_surface()?;
    let mut base = p.clone();
    let contact_points = match scene {
        Some(s) => {
            base.link.inertia_kg_m2 = s.driven_inertia_kg_m2;
            s.contact_points
        }
        None => {
            hpea_sweep::check_contact_axes(&regions, &distances)?;
            let mut points = Vec::new();
            for &region in &regions {
                for &d in &distances {
                    points.push(hpea_sweep::ContactPoint {
                        label: format!("d={d}"),
                        contact_distance_m: d,
                        body_region: region,
                        constrained,
                        surface,
                        cover_stiffness_n_per_m: None,
                        cover_thickness_m: None,
                    });
                }
            }
            points
        }
    };
    if let Some(w) = axes.window_s {
        base.simulation.window_s = w;
    }
    let spec = hpea_sweep::SweepSpec {
        base,
        actuators,
        contact_points,
        payloads_kg: payloads,
        speeds_m_per_s: speeds,
        pressure_measure: scenario.contact_surface.pressure_measure,
        limits: scenario.check.limits.clone(),
    };
    spec.validate()?;
    Ok(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_non_finite_run_is_a_simulation_error() {
        let nan = hpea_impact::ImpactError::NonFinite {
            actuator: Actuator::Electric,
            time_s: 0.01,
            variable: "arm_position_m",
            value: f64::NAN,
        };
        assert!(RunError::from(nan).is_non_finite());
        let bad = hpea_impact::ImpactError::invalid("simulation.dt_s", -1.0, "positive");
        assert!(!RunError::from(bad).is_non_finite());
    }

    fn scene_scenario() -> Scenario {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper-single-link-scene.toml"
        );
        Scenario::load(std::path::Path::new(path)).unwrap()
    }

    #[test]
    fn a_scene_sweep_takes_the_scenes_contacts() {
        let s = scene_scenario();
        assert!(sweep_uses_scene(&s, false));
        assert!(!sweep_uses_scene(&s, true));
        assert!(!sweep_uses_scene(&Scenario::paper(), false));
        let c = scene_contacts(&s).unwrap();
        assert_eq!(c.contact_points.len(), 1);
        let p = &c.contact_points[0];
        assert_eq!(p.label, "head");
        assert!(p.constrained);
        assert_eq!(p.cover_stiffness_n_per_m, Some(25e3));
        // the head touches the 0.7 m link at its tip (the sphere sits at (-0.14, 0.7, 0))
        assert!(
            (p.contact_distance_m - 0.7).abs() < 1e-3,
            "{}",
            p.contact_distance_m
        );
        let spec = scenario_sweep_spec(&s, &SweepAxes::default()).unwrap();
        assert_eq!(spec.contact_points, c.contact_points);
        assert_eq!(spec.base.link.inertia_kg_m2, c.driven_inertia_kg_m2);
        assert_eq!(spec.len(), 3 * 7);
        // contact distances given: the grid, not the scene
        let axes = SweepAxes {
            contact_distances_m: Some(vec![0.5]),
            ..SweepAxes::default()
        };
        let grid = scenario_sweep_spec(&s, &axes).unwrap();
        assert_eq!(grid.contact_points[0].label, "d=0.5");
        // regions come from the scene's bodies
        let axes = SweepAxes {
            constrained: Some(false),
            ..SweepAxes::default()
        };
        let e = scenario_sweep_spec(&s, &axes).unwrap_err().to_string();
        assert!(e.contains("body_regions / constrained"), "{e}");
        let e = build_scene(&Scenario::paper()).unwrap_err().to_string();
        assert!(e.contains("no [scene] section"), "{e}");
    }

    #[test]
    fn the_full_model_is_named_in_the_manifest() {
        let s = Scenario::paper();
        assert_eq!(
            sweep_run(&s, ImpactModel::Lumped),
            hpea_sweep::SweepRun::lumped()
        );
        let full = sweep_run(&s, ImpactModel::Full);
        assert_eq!(full.model, "full");
        assert!(full.model_params.get("plant").is_some());
        // electric only: no identification needed, and the full model is the lumped one
        let sim = sweep_simulator(&s, ImpactModel::Full, &[0.0], &[Actuator::Electric]).unwrap();
        let lumped =
            sweep_simulator(&s, ImpactModel::Lumped, &[0.0], &[Actuator::Electric]).unwrap();
        let p = s.validated_params().unwrap();
        assert_eq!(
            sim.simulate(p, Actuator::Electric).unwrap().peak_force_n,
            lumped.simulate(p, Actuator::Electric).unwrap().peak_force_n
        );
    }

    #[test]
    fn the_max_speed_point_is_the_one_given() {
        let s = scene_scenario();
        let spec = max_speed_spec(
            &s,
            Actuator::Hybrid,
            hpea_iso15066::BodyRegion::Chest,
            0.5,
            1.0,
            None,
        )
        .unwrap();
        assert_eq!(spec.contact_points.len(), 1);
        assert_eq!(spec.contact_points[0].label, "d=0.5");
        // the scenario's contact type decides (the paper's: quasi-static)
        assert!(spec.contact_points[0].constrained);
        assert_eq!(spec.payloads_kg, vec![1.0]);
        let bad = max_speed_spec(
            &s,
            Actuator::Hybrid,
            hpea_iso15066::BodyRegion::Chest,
            -1.0,
            0.0,
            None,
        );
        assert!(bad.is_err());
    }

    #[test]
    fn model_names_parse_back() {
        for m in [ImpactModel::Lumped, ImpactModel::Full] {
            assert_eq!(m.name().parse::<ImpactModel>().unwrap(), m);
        }
        assert!("quantum"
            .parse::<ImpactModel>()
            .unwrap_err()
            .to_string()
            .contains("model"));
    }
}
