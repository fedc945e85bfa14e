//! What goes into the report: the impacts, a sweep, the largest permissible speeds, the
//! validation run and the assumptions, computed from a scenario.

use std::path::Path;

use hpea_coupled::robustness::{
    monte_carlo, nominal_draw, run_sample, SampleResult, DEFAULT_SAMPLES, DEFAULT_SEED, MAX_SAMPLES,
};
use hpea_impact::Actuator;
use hpea_impact::{
    simulate, AirStiffnessModel, ImpactParams, ImpactResult, InitialState, Lumped, RunOptions,
};
use hpea_iso15066::{worst, ContactType, Outcome};
use hpea_scenario::robustness::{self, sample_verdict, RankedSample};
use hpea_scenario::Scenario;
use hpea_sweep::{ContactSurface, SweepSpec};
use sha2::{Digest, Sha256};

use crate::model::*;
use crate::ReportError;

/// SHA-256 of the fully resolved scenario, as canonical JSON: every input that can change a
/// number in the report. That is every field of [`Scenario`] but its `origin` (the path it
/// was read from: the same scenario hashes the same wherever it lies): the descriptive
/// fields and actuators (`[scenario]`), the check, the impact parameters (with `[stop]`), the
/// plant, controller, estimator, identification and full-model settings, `[sweep]`,
/// `[scene]` and `[report]` (the tracking runs).
///
/// The structs are destructured without `..`: a field added to [`Scenario`] or
/// [`hpea_scenario::HpeaParams`] (a limit set, say) does not compile here until it is
/// hashed too.
pub fn parameter_hash(scenario: &Scenario) -> Result<String, ReportError> {
    let Scenario {
        origin: _,
        meta,
        check,
        contact_surface,
        params,
        hpea,
        sweep,
        scene,
        robot,
        person,
        base_dir: _,
        report,
        robustness,
    } = scenario;
    let hpea_scenario::HpeaParams {
        plant,
        controller,
        estimator,
        identification,
        full,
    } = hpea;
    #[derive(serde::Serialize)]
    struct Resolved<'a> {
        scenario: &'a hpea_scenario::ScenarioMeta,
        check: &'a hpea_scenario::CheckSpec,
        impact: &'a ImpactParams,
        plant: &'a hpea_plant::PlantParams,
        controller: &'a hpea_control::ControllerParams,
        estimator: &'a hpea_control::EstimatorParams,
        identification: &'a hpea_control::IdentificationParams,
        full: &'a hpea_coupled::FullImpactParams,
        sweep: &'a hpea_scenario::SweepSection,
        contact_surface: &'a hpea_scenario::ContactSurfaceSection,
        scene: &'a Option<hpea_scene::SceneParams>,
        report: &'a hpea_scenario::ReportSection,
        // Absent (not null) without a robot, so that the hash of a scenario without one is
        // what it was before `[robot]` existed. The URDF's and the trajectory's contents are
        // hashed by the trajectory section of the report itself.
        #[serde(skip_serializing_if = "Option::is_none")]
        robot: &'a Option<hpea_scenario::cell::RobotSection>,
        #[serde(skip_serializing_if = "Option::is_none")]
        person: &'a Option<hpea_cell::PersonParams>,
        // Absent without `[robustness]`, as for `[robot]`.
        #[serde(skip_serializing_if = "Option::is_none")]
        robustness: &'a Option<hpea_coupled::robustness::Spread>,
    }
    let r = Resolved {
        scenario: meta,
        check,
        contact_surface,
        impact: params,
        plant,
        controller,
        estimator,
        identification,
        full,
        sweep,
        scene,
        report,
        robot,
        person,
        robustness,
    };
    let text = serde_json::to_string(&r).map_err(|e| ReportError::Internal(e.to_string()))?;
    let digest = Sha256::digest(text.as_bytes());
    Ok(format!("{digest:x}"))
}

/// The scenario's limit set, for the header.
pub fn limits(scenario: &Scenario) -> LimitSetPart {
    let set = &scenario.check.limits;
    LimitSetPart {
        name: set.name().into(),
        version: set.version().into(),
        source: set.source().into(),
        gathered_from: set.provenance().gathered_from.clone(),
        origin: set.origin().into(),
        sha256: set.sha256().into(),
    }
}

/// UTC now as ISO 8601 (`YYYY-MM-DDTHH:MM:SSZ`, whole seconds), from the system clock.
pub fn utc_now() -> String {
    jiff::Timestamp::now()
        .strftime("%Y-%m-%dT%H:%M:%SZ")
        .to_string()
}

fn constrained(scenario: &Scenario) -> bool {
    scenario
        .sweep
        .constrained
        .unwrap_or(scenario.check.contact_type == ContactType::QuasiStatic)
}

/// The scenario's contact surface (`[contact_surface]`), the same for every point.
fn surface(scenario: &Scenario) -> Result<ContactSurface, ReportError> {
    scenario
        .contact_surface()
        .map_err(|e| ReportError::Input(e.to_string()))
}

/// The impacts at the scenario's speed and distance: the verdict from the settled
/// observation, and beside it the paper's fixed window (`simulation.window_s`) with its trace
/// for the Fig. 7-style figure.
pub fn impacts(scenario: &Scenario) -> Result<Vec<(ImpactResult, ImpactRow)>, ReportError> {
    let p = scenario
        .validated_params()
        .map_err(|e| ReportError::Input(e.to_string()))?;
    let mut windowed = p.clone();
    windowed.simulation.observation = hpea_impact::Observation::Window;
    // A bad contact surface is bad input: rejected before anything is simulated.
    surface(scenario)?;
    let mut out = Vec::new();
    for &a in &scenario.meta.actuators {
        let r =
            simulate(p, a, RunOptions::default()).map_err(|e| ReportError::Input(e.to_string()))?;
        let w = simulate(
            &windowed,
            a,
            RunOptions {
                record_trace: true,
                max_trace_rows: 4000,
            },
        )
        .map_err(|e| ReportError::Input(e.to_string()))?;
        let check = scenario
            .assess(&r)
            .map_err(|e| ReportError::Input(e.to_string()))?;
        let pressure = &check.pressure;
        let verdict = check.contact_verdict();
        let note = [
            check.force.note().map(str::to_string),
            pressure.note.clone(),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>()
        .join("; ");
        let row = ImpactRow {
            actuator: r.actuator,
            speed_m_per_s: r.speed_m_per_s,
            contact_distance_m: r.contact_distance_m,
            observed_s: r.observed_s,
            settled: r.settled,
            force_bound_n: r.settling.force_bound_n,
            window_s: w.observed_s,
            window_peak_force_n: w.peak_force_n,
            peak_force_n: r.peak_force_n,
            time_of_peak_s: r.time_of_peak_s,
            first_contact_peak_force_n: r.first_contact_peak_force_n,
            max_body_deflection_m: r.max_body_deflection_m,
            contact_lost: r.contact_lost,
            final_force_n: r.final_force_n,
            air_stiffness_n_per_m: r.air_stiffness_n_per_m,
            verdict,
            peak_pressure_pa: pressure.checked_pa(),
            pressure_verdict: pressure.verdict,
            detector: r.detector.map(|d| d.name().to_string()),
            detection_time_s: r.detection_time_s,
            note,
        };
        out.push((w, row));
    }
    Ok(out)
}

/// The actuators of the report's Monte Carlo (`[report] percentile`): the scenario's
/// pneumatic and hybrid ones. Checks what the Monte Carlo needs before anything is written:
/// the HPEA sections, at least one such actuator, the number of samples and `threads`.
/// Empty without `[report] percentile`.
pub fn robustness_actuators(
    scenario: &Scenario,
    threads: Option<usize>,
) -> Result<Vec<Actuator>, ReportError> {
    let input = |m: String| ReportError::Input(m);
    if let Some(t) = threads.filter(|t| !(1..=1024).contains(t)) {
        return Err(input(format!(
            "invalid value for `--threads`: {t} (allowed: 1 to 1024)"
        )));
    }
    let Some(p) = scenario.report.percentile else {
        return Ok(Vec::new());
    };
    if !(p.is_finite() && p > 0.0 && p <= 100.0) {
        return Err(input(format!(
            "invalid value for `report.percentile`: {} (allowed: a number in (0, 100])",
            hpea_fmt::short(p)
        )));
    }
    let samples = scenario.report.samples.unwrap_or(DEFAULT_SAMPLES);
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(input(format!(
            "invalid value for `report.samples`: {samples} (allowed: 1 to 1000000)"
        )));
    }
    scenario
        .validated_hpea()
        .map_err(|e| input(e.to_string()))?;
    let actuators: Vec<Actuator> = scenario
        .meta
        .actuators
        .iter()
        .copied()
        .filter(|a| a.is_pneumatic())
        .collect();
    if actuators.is_empty() {
        return Err(input(format!(
            "invalid value for `report.percentile`: {} (allowed: only with a pneumatic or hybrid actuator in `scenario.actuators`: the Monte Carlo draws the spread of the full HPEA model; the electric actuator has none)",
            hpea_fmt::short(p)
        )));
    }
    Ok(actuators)
}

/// One full-model run of the Monte Carlo as the report shows it.
fn monte_carlo_run(scenario: &Scenario, r: &SampleResult) -> MonteCarloRun {
    let imp = r.impact.as_ref();
    MonteCarloRun {
        index: r.draw.index,
        tracking_rmse_deg: r.tracking_rmse_deg,
        peak_force_n: imp.map(|i| i.peak_force_n),
        settled: imp.is_some_and(|i| i.settled),
        verdict: sample_verdict(scenario, r),
        detector: imp.and_then(|i| i.detector).map(|d| d.name().to_string()),
        detection_time_s: imp.and_then(|i| i.detection_time_s),
        stop_category: imp.and_then(|i| i.stop_category).map(u8::from),
        vent_time_s: r.vent_time_s,
        error: r.error.clone(),
    }
}

/// With `[report] percentile = P`: per pneumatic and hybrid actuator, `[report] samples`
/// (default 20) samples of the Monte Carlo over the machine's spread from `[report] seed`
/// (default 15066; `hpea_coupled::robustness::monte_carlo`, parallel on `threads`, the
/// same numbers for any thread count), the impact verdict at the P-th percentile
/// (`hpea_scenario::robustness::verdict_at_percentile`) and the nominal machine run the
/// same way. `None` without `[report] percentile`.
pub fn robustness(
    scenario: &Scenario,
    threads: Option<usize>,
    progress: &dyn Fn(&str),
) -> Result<Option<RobustnessPart>, ReportError> {
    let actuators = robustness_actuators(scenario, threads)?;
    let Some(p) = scenario.report.percentile else {
        return Ok(None);
    };
    let input = |e: &dyn std::fmt::Display| ReportError::Input(e.to_string());
    let samples = scenario.report.samples.unwrap_or(DEFAULT_SAMPLES);
    let seed = scenario.report.seed.unwrap_or(DEFAULT_SEED);
    let spread = scenario.spread();
    let mut parts = Vec::new();
    for &a in &actuators {
        progress(&format!(
            "Monte Carlo: {samples} samples of the {a} actuator, seed {seed}"
        ));
        let n = robustness::nominal(scenario, a, robustness::DEFAULT_TRAJECTORY)
            .map_err(|e| input(&e))?;
        let results = monte_carlo(&n, &spread, seed, samples, threads).map_err(|e| input(&e))?;
        let ranked: Vec<RankedSample> = results
            .iter()
            .map(|r| RankedSample::new(r, sample_verdict(scenario, r)))
            .collect();
        let at = robustness::verdict_at_percentile(&ranked, p)
            .ok_or_else(|| ReportError::Internal("no samples".into()))?;
        let nominal = run_sample(&n, &nominal_draw(&n));
        parts.push(RobustnessActuator {
            actuator: a,
            verdict: at.verdict,
            peak_force_n: at.peak_force_n,
            rank: at.rank,
            sample_at_rank: at.sample_at_rank,
            unknown_samples: at.unknown_samples,
            note: at.note,
            nominal: monte_carlo_run(scenario, &nominal),
            sample_runs: results
                .iter()
                .map(|r| monte_carlo_run(scenario, r))
                .collect(),
        });
    }
    let verdict = worst(parts.iter().map(|r| r.verdict)).unwrap_or(Outcome::Error);
    let left_out = scenario.meta.actuators.iter().any(|a| !a.is_pneumatic());
    Ok(Some(RobustnessPart {
        percentile: p,
        samples,
        seed,
        trajectory: robustness::DEFAULT_TRAJECTORY.name().to_string(),
        spread: spread.describe_for_report(),
        rule: "samples ranked by their peak force, a sample whose peak is not known (INCONCLUSIVE or ERROR) above every known one; the percentile's peak is the sample's at the nearest rank ceil(P/100 N); the verdict is the worst of the samples at or below that rank and of every sample whose peak is not known (a partial Monte Carlo is never a PASS); each sample checked as every run is (Scenario::assess)".to_string(),
        verdict,
        actuators: parts,
        note: if left_out {
            "the electric actuator is not in the Monte Carlo: it has no pneumatic spread, and its full model is the lumped one (its nominal verdict is in the impacts)".to_string()
        } else {
            String::new()
        },
    }))
}

/// The verdict summary: per actuator and region, the point at the scenario's speed and
/// distance (force and pressure) and the largest permissible speed beside the Annex A speed
/// and the two-body speed with the cover.
pub fn summary(
    scenario: &Scenario,
    progress: &dyn Fn(&str),
) -> Result<Vec<SummaryRow>, ReportError> {
    let p = scenario
        .validated_params()
        .map_err(|e| ReportError::Input(e.to_string()))?;
    // Every contact point at the scenario's speed and payload: the body regions at its
    // contact distance, or the [scene]'s contacts.
    let all = report_spec(
        scenario,
        vec![p.simulation.speed_m_per_s],
        vec![p.simulation.contact_distance_m],
    )?;
    let mut rows = Vec::new();
    for &a in &scenario.meta.actuators {
        for cp in &all.contact_points {
            let region = cp.body_region;
            progress(&format!("largest permissible speed: {a} on {region}"));
            let spec = SweepSpec {
                actuators: vec![a],
                contact_points: vec![cp.clone()],
                payloads_kg: vec![p.payload.mass_kg],
                ..all.clone()
            };
            let row = hpea_sweep::evaluate(&spec, &spec.point(0), &Lumped::default());
            let m = hpea_sweep::max_speed(
                &spec,
                a,
                0,
                p.payload.mass_kg,
                &Lumped::default(),
                &hpea_sweep::SpeedSearch::MAX_SPEED,
            )
            .map_err(|e| ReportError::Input(e.to_string()))?;
            rows.push(SummaryRow {
                actuator: a,
                body_region: region,
                contact: uses_scene(scenario).then(|| cp.label.clone()),
                contact_type: cp.contact_type(),
                speed_m_per_s: p.simulation.speed_m_per_s,
                contact_distance_m: cp.contact_distance_m,
                peak_force_n: row.peak_force_n,
                force_limit_n: row.limit_n,
                force_margin_n: row.margin_n,
                peak_pressure_pa: row.peak_pressure_pa,
                pressure_limit_pa: row.pressure_limit_pa,
                pressure_margin_pa: row.pressure_margin_pa,
                pressure_verdict: row.pressure_verdict,
                verdict: row.verdict,
                note: row.note,
                max_speed_m_per_s: m.max_speed_m_per_s,
                annex_a_max_speed_m_per_s: m.annex_a_max_speed_m_per_s,
                two_body_with_cover_max_speed_m_per_s: m.two_body_with_cover_max_speed_m_per_s,
                max_speed_note: m.note,
            });
        }
    }
    Ok(rows)
}

/// Whether the report's contact points are the `[scene]`'s first contacts (a scene and no
/// `[sweep] contact_distances_m`: the rule of `hpea sweep`,
/// [`hpea_scenario::run::sweep_uses_scene`]).
pub fn uses_scene(scenario: &Scenario) -> bool {
    hpea_scenario::run::sweep_uses_scene(scenario, false)
}

/// The report's contact points over `speeds` by the rule of `hpea sweep`
/// ([`hpea_scenario::run::scenario_sweep_spec`], one implementation): the `[scene]`'s first
/// contacts, each with its lever arm, region, constraint and cover and the scene arm's
/// driven inertia ([`uses_scene`]); else every body region (`[sweep] body_regions`, else
/// the check's) at each of `[sweep] contact_distances_m`, else of `distances`. Actuators and
/// payloads are `[sweep]`'s, else the scenario's.
fn report_spec(
    scenario: &Scenario,
    speeds: Vec<f64>,
    distances: Vec<f64>,
) -> Result<SweepSpec, ReportError> {
    let scene = uses_scene(scenario);
    let axes = hpea_scenario::run::SweepAxes {
        speeds_m_per_s: Some(speeds),
        contact_distances_m: (!scene).then(|| {
            scenario
                .sweep
                .contact_distances_m
                .clone()
                .unwrap_or(distances)
        }),
        ..Default::default()
    };
    hpea_scenario::run::scenario_sweep_spec(scenario, &axes)
        .map_err(|e| ReportError::Input(e.to_string()))
}

/// The sweep of the report, checked, by the rule of `hpea sweep`
/// ([`hpea_scenario::run::scenario_sweep_spec`]): the scenario's axes, or a default grid
/// around them (speeds 0.1-1.0 m/s; contact distances 0.3-0.9 m unless the contact points
/// are the `[scene]`'s). A body region or contact distance listed twice, or any
/// value out of range, is bad input (called before the report writes anything).
pub fn validated_sweep_spec(scenario: &Scenario) -> Result<SweepSpec, ReportError> {
    let speeds = scenario
        .sweep
        .speeds_m_per_s
        .clone()
        .unwrap_or_else(|| (1..=10).map(|i| f64::from(i) / 10.0).collect());
    let distances = (3..=9).map(|i| f64::from(i) / 10.0).collect();
    report_spec(scenario, speeds, distances)
}

/// Runs the sweep into `dir` and summarises it.
pub fn sweep(scenario: &Scenario, dir: &Path) -> Result<(SweepSpec, SweepPart), ReportError> {
    let spec = validated_sweep_spec(scenario)?;
    let s = hpea_sweep::run_sweep(
        &spec,
        &Lumped::default(),
        &hpea_sweep::SweepRun::lumped(),
        dir,
        &|_, _| {},
    )
    .map_err(|e| match e {
        hpea_sweep::SweepError::InvalidParameter(_) => ReportError::Input(e.to_string()),
        other => ReportError::Io {
            path: dir.display().to_string(),
            source: Box::new(other),
        },
    })?;
    let groups = s
        .groups
        .iter()
        .map(|(k, g)| {
            // Summary groups are keyed `actuator/body-region` by the sweep (hpea-sweep).
            let bad_key = || ReportError::Internal(format!("sweep group key `{k}`"));
            let (a, r) = k.split_once('/').ok_or_else(bad_key)?;
            Ok(SweepGroup {
                actuator: a.parse().map_err(|_| bad_key())?,
                body_region: r.parse().map_err(|_| bad_key())?,
                points: g.points,
                pass: g.pass,
                fail: g.fail,
                not_permissible: g.not_permissible,
                inconclusive: g.inconclusive,
                error: g.error,
                max_peak_force_n: g.max_peak_force_n,
                min_margin_n: g.min_margin_n,
            })
        })
        .collect::<Result<Vec<_>, ReportError>>()?;
    let mut distances: Vec<f64> = spec
        .contact_points
        .iter()
        .map(|c| c.contact_distance_m)
        .collect();
    distances.dedup();
    let part = SweepPart {
        points: s.points,
        speeds_m_per_s: spec.speeds_m_per_s.clone(),
        contact_distances_m: distances,
        payloads_kg: spec.payloads_kg.clone(),
        groups,
        verdict: s.overall_verdict,
        error_points: s.error_points(),
        pressure_not_assessed_points: s.pressure_not_assessed_points,
        results_csv: "results.csv".into(),
    };
    Ok((spec, part))
}

/// The validation run.
pub fn validation() -> Result<ValidationPart, ReportError> {
    let outcomes = hpea_validation::run_all().map_err(|e| ReportError::Internal(e.to_string()))?;
    let count =
        |s: hpea_validation::Status| outcomes.iter().filter(|o| o.status == s).count() as u64;
    Ok(ValidationPart {
        passed: count(hpea_validation::Status::Pass),
        failed: count(hpea_validation::Status::Fail),
        reported: count(hpea_validation::Status::Info),
        cases: outcomes
            .into_iter()
            .map(|o| ValidationRow {
                id: o.id,
                status: o.status.to_string(),
                value: o.value.filter(|v| v.is_finite()),
                reference: o.reference.filter(|v| v.is_finite()),
                tolerance: o.tolerance,
                unit: o.unit,
                detail: o.detail,
                source: o.source,
            })
            .collect(),
    })
}

/// Assumptions and limitations of the options actually used.
pub fn assumptions(scenario: &Scenario) -> Vec<String> {
    let p = &scenario.params;
    let s = &p.simulation;
    let mut out = vec![
        "Impact model: the lumped constrained-impact models of Rouzbeh et al. 2019, section VII (linear cover and skull springs in series, Karnopp friction, controllers sampled with a zero-order hold). The paper's numbers for the impacts are simulations; its control results (Tables 5-6) are hardware measurements, which this tool reproduces only in simulation.".to_string(),
        format!(
            "Observation window {:.3} s after contact onset: the pneumatic and hybrid peaks depend on it (the desired position keeps advancing into a constrained body); a peak at the end of the window is INCONCLUSIVE, never PASS.",
            s.window_s
        ),
        format!(
            "Initial state at contact onset: {} ({}).",
            match s.initial_state {
                InitialState::ZeroError => "zero-error",
                InitialState::SteadyLag => "steady-lag",
            },
            match s.initial_state {
                InitialState::ZeroError => "zero tracking error, every body at the approach speed: reproduces the paper's 63.1 N",
                InitialState::SteadyLag => "the steady pre-contact tracking lag: about 7 % higher electric peaks than zero-error",
            }
        ),
        format!(
            "Karnopp zero-velocity band {} m/s; integration step {} s; controller period {} s.",
            s.zero_velocity_band_m_per_s, s.dt_s, s.controller_period_s
        ),
        format!(
            "Air stiffness of the pneumatic and hybrid models: {} ({}).",
            p.pneumatic.air.model.name(),
            match p.pneumatic.air.model {
                AirStiffnessModel::PaperTable => "Table 2's 490 N/m; the full plant identifies 41 N/m at 90 deg (hpea identify-air), so this value is about 12 times stiffer than the hardware's air",
                AirStiffnessModel::Eq49Printed => "eq. 49 as printed, with the absolute mid pressure",
                AirStiffnessModel::ImpactPoint => "derived consistently at the impact point; agrees with the full plant's locked-valve stiffness",
                AirStiffnessModel::Given => "a value given in the scenario",
            }
        ),
        if uses_scene(scenario) {
            format!(
                "Contact points, body regions, lever arms, covers and whether each body is constrained (quasi-static limits) or free (transient limits, {}) are the [scene]'s: the first contact with each body as the driven joint turns, with the scene arm's driven inertia in eq. 30; the region's effective spring constant (Table A.3) replaces the paper's K_h in each check.",
                scenario.check.limits.provenance().transient_rule
            )
        } else {
            format!(
                "Body regions are {} ({} limits of the limit set); the region's effective spring constant (Table A.3) replaces the paper's K_h in each check.",
                if constrained(scenario) { "constrained (clamped against a wall or table)" } else { "free (two-body model with the Table A.3 effective mass)" },
                if constrained(scenario) { "quasi-static".to_string() } else { format!("transient ({})", scenario.check.limits.provenance().transient_rule) }
            )
        },
        pressure_assumption(scenario),
        format!(
            "Limit set `{}` ({}), sha256 {}: {} {}",
            scenario.check.limits.name(),
            scenario.check.limits.version(),
            scenario.check.limits.sha256(),
            scenario.check.limits.source(),
            scenario.check.limits.provenance().gathered_from
        ),
        format!("The largest permissible speed is the largest simulated speed for which {}; a failing band narrower than the scan step could be missed. The peak force is not monotone in speed, so a bisection alone could land above a failing speed.", hpea_sweep::SpeedSearch::MAX_SPEED.describe()),
        "The Annex A speed is ISO/TS 15066 Annex A's F/sqrt(mu k) with the body region's Table A.3 spring constant k alone and the reflected robot mass m_R: for a free region mu = (1/m_H + 1/m_R)^-1 and the transient limit (twice Table A.2); for a constrained region mu = m_R (the backed region cannot recoil; with m_H the speed would be higher) and the quasi-static limit, the one a clamped peak is checked against. Force only. The two-body speed with the cover is the same formula with the cover and region springs in series: what the simulation gives with controllers and friction off, higher than the standard's figure and not a limit.".to_string(),
    ];
    if p.stop.is_some() {
        out.push("A protective stop is configured: the force left after the stop is checked as a clamping (quasi-static) contact.".into());
    }
    if p.contact.damping != hpea_impact::ContactDamping::None {
        out.push("Contact damping is on (the paper's model has none).".into());
    }
    if let Some(robot) = &scenario.robot {
        out.push(format!(
            "Trajectory check of {}: each sample is judged at its configuration and with the velocity of the segment that starts there; a region counts as reachable if a link's collision shape (inflated by its cover; an STL mesh as its convex hull) meets it along the link's instantaneous screw motion within the reach horizon (reaction plus stopping time, [robot.stop]); free regions by ISO/TS 15066 Annex A's two-body model with the cover in series, constrained ones by the lumped model with the scenario's actuator on the driving joint (the joint contributing most to the approach; the other joints rigid, their links in the reflected mass); the speed scale is not re-checked for the farther reach of a faster motion.",
            robot.urdf.display()
        ));
        if robot.armature_kg_m2.is_empty()
            && robot.actuator_inertia == hpea_cell::ActuatorInertia::Added
        {
            out.push("Trajectory check: no joint armature is given ([robot] armature_kg_m2): the URDF's reflected masses leave out the rotor inertias of the joints other than the driving one (whose actuator the impact model adds), so they are lower bounds for a geared arm.".to_string());
        }
    }
    out
}

/// What the pressure check assumes, for the scenario's `[contact_surface]`.
fn pressure_assumption(scenario: &Scenario) -> String {
    let cs = &scenario.contact_surface;
    let measure = match cs.pressure_measure {
        hpea_sweep::PressureMeasure::Peak => "the local Hertz peak p0, checked as the ISO/TS 15066 pressure (the peak over a 1 cm^2 measuring area; p0 is never below it: conservative)",
        hpea_sweep::PressureMeasure::MeanOver1Cm2 => "the mean over a centred 1 cm^2 measuring area, checked as the ISO/TS 15066 pressure",
    };
    let material = format!(
        "cover E = {:e} Pa, nu = {}; body {}; cover thickness {}",
        cs.cover_modulus_pa,
        cs.cover_poisson_ratio,
        cs.body_modulus_pa.map_or(
            "rigid (an upper bound on the pressure)".to_string(),
            |e| format!("E = {e:e} Pa, nu = {}", cs.body_poisson_ratio)
        ),
        cs.cover_thickness_m.map_or(
            "not given (the cover is treated as a half-space)".to_string(),
            |h| format!("{h} m (a wider contact is INCONCLUSIVE)")
        ),
    );
    match scenario.contact_surface() {
        Ok(ContactSurface::NotGiven) | Err(_) => "Force only: no contact surface is given ([contact_surface], --contact-radius-m or --contact-area-m2), so the pressure is not assessed and a PASS says nothing about pressure.".to_string(),
        Ok(ContactSurface::GivenArea { area_m2 }) => format!("Contact pressure = peak force / {area_m2} m^2 (a given contact area: uniform pressure)."),
        Ok(s) => format!(
            "Contact pressure from the peak force by Hertz contact ({} of radius {} m{}; Johnson 1985, ch. 4): the area grows slower than the force. Reported: {measure}. Elastic pair: {material}.",
            s.shape_name(),
            cs.radius_m.unwrap_or(f64::NAN),
            cs.length_m.map_or(String::new(), |l| format!(", length {l} m")),
        ),
    }
}

/// The tracking runs the scenario asks for: each trajectory with pneumatic-only and hybrid,
/// valve models identified once from the scenario's plant.
pub fn tracking(
    scenario: &Scenario,
) -> Result<
    Vec<(
        hpea_control::trajectory::TrajectoryKind,
        Vec<hpea_control::TrackingResult>,
    )>,
    ReportError,
> {
    let h = scenario
        .validated_hpea()
        .map_err(|e| ReportError::Input(e.to_string()))?;
    let valves = hpea_control::identify_valves(&h.plant, &h.identification)
        .map_err(|e| ReportError::Input(e.to_string()))?;
    let setup = hpea_control::ClosedLoop {
        plant: h.plant.clone(),
        controller: h.controller.clone(),
        valves,
    };
    let mut out = Vec::new();
    for &kind in &scenario.report.tracking {
        let traj = hpea_control::trajectory::Trajectory::new(kind);
        let mut results = Vec::new();
        for mode in [hpea_control::Mode::Pneumatic, hpea_control::Mode::Hybrid] {
            let r = hpea_control::track(
                &setup,
                &traj,
                &hpea_control::TrackingOptions {
                    mode,
                    record_trace: true,
                    ..Default::default()
                },
            )
            .map_err(|e| ReportError::Input(e.to_string()))?;
            results.push(r);
        }
        out.push((kind, results));
    }
    Ok(out)
}

#[cfg(test)]
mod hash_tests {
    use super::*;

    type Change = (&'static str, fn(&mut Scenario));

    /// One change per section of the scenario; each must change the hash.
    const CHANGES: &[Change] = &[
        ("scenario.name", |s| s.meta.name = "other".into()),
        ("scenario.actuators", |s| {
            s.meta.actuators = vec![hpea_impact::Actuator::Hybrid]
        }),
        ("scenario.reviewer", |s| s.meta.reviewer = Some("R".into())),
        ("check.body_region", |s| {
            s.check.body_region = hpea_iso15066::BodyRegion::Chest
        }),
        ("check.contact_type", |s| {
            s.check.contact_type = ContactType::Transient
        }),
        ("simulation.speed_m_per_s", |s| {
            s.params.simulation.speed_m_per_s = 0.3
        }),
        ("simulation.window_s", |s| {
            s.params.simulation.window_s = 0.2
        }),
        ("stop", |s| {
            s.params.stop = Some(hpea_impact::ProtectiveStopParams::force(10.0))
        }),
        ("pneumatic.force_delay_s", |s| {
            s.params.pneumatic.force_delay_s = 0.006
        }),
        ("plant.air.supply_pressure_pa", |s| {
            s.hpea.plant.air.supply_pressure_pa = 6e5
        }),
        ("controller.position_gain_nm_per_rad", |s| {
            s.hpea.controller.position_gain_nm_per_rad = 400.0
        }),
        ("estimator.c_f", |s| s.hpea.estimator.c_f = 0.8),
        ("identification.duration_s", |s| {
            s.hpea.identification.duration_s = 30.0
        }),
        ("full.impact_angle_deg", |s| {
            s.hpea.full.impact_angle_deg = 80.0
        }),
        ("sweep.speeds_m_per_s", |s| {
            s.sweep.speeds_m_per_s = Some(vec![0.1, 0.2])
        }),
        ("contact_surface.radius_m", |s| {
            s.contact_surface.set_radius_m(0.05)
        }),
        ("check.limits", |s| {
            s.check.limits = std::sync::Arc::new(
                hpea_iso15066::LimitSet::load(
                    &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                        .join("../../scenarios/limits/example-custom.toml"),
                )
                .unwrap(),
            )
        }),
        ("scene", |s| {
            s.scene = Some(hpea_scene::presets::paper_single_link())
        }),
        ("report.tracking", |s| {
            s.report.tracking = vec![hpea_control::trajectory::TrajectoryKind::Sine1Hz]
        }),
    ];

    #[test]
    fn changing_any_one_input_changes_the_hash() {
        let base = parameter_hash(&Scenario::paper()).unwrap();
        let mut seen = std::collections::BTreeMap::new();
        seen.insert(base.clone(), "base");
        for (name, change) in CHANGES {
            let mut s = Scenario::paper();
            change(&mut s);
            assert_ne!(
                s,
                Scenario::paper(),
                "{name}: the change must change something"
            );
            let h = parameter_hash(&s).unwrap();
            if let Some(other) = seen.insert(h, name) {
                panic!("{name}: same hash as {other}");
            }
        }
    }

    #[test]
    fn the_path_of_the_file_does_not_change_the_hash() {
        let mut s = Scenario::paper();
        s.origin = "elsewhere/cell.toml".into();
        assert_eq!(
            parameter_hash(&s).unwrap(),
            parameter_hash(&Scenario::paper()).unwrap()
        );
    }
}
