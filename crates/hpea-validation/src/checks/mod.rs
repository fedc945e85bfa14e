//! The checks, one module per family, and what they share (the paper preset, the cached
//! closed-loop and full-model set-ups).

pub(crate) mod annex_a_formulas;
pub(crate) mod closed_form;
pub(crate) mod fig7;
pub(crate) mod full_impact;
pub(crate) mod hertz;
pub(crate) mod noisy;
pub(crate) mod robot;
pub(crate) mod stop;
pub(crate) mod sweep;
pub(crate) mod table2;
pub(crate) mod tracking;
pub(crate) mod trajectory;
pub(crate) mod whole_arm;

pub(crate) use std::fmt;

pub(crate) use hpea_impact::air::{eq49_printed_n_per_m, mid_pressure_pa};
pub(crate) use hpea_impact::params::FrictionParams;
pub(crate) use hpea_impact::{simulate, Actuator, ContactPointModel, ImpactParams, RunOptions};
pub(crate) use hpea_iso15066::{annex_a, force_limit_n, region_data, BodyRegion, ContactType};

pub(crate) use crate::{Case, Check, Value};

/// An error as the message of a failed case.
pub(crate) fn err(e: &dyn fmt::Display) -> String {
    e.to_string()
}

/// The paper's parameters observed over the paper's fixed window (`observation = "window"`,
/// 0.1 s unless the case sets `window_s`): the published curves are 0.1 s long. Cases about
/// verdicts and speeds set the default settled observation themselves.
fn paper() -> ImpactParams {
    let mut p = ImpactParams::paper();
    p.simulation.observation = hpea_impact::Observation::Window;
    p
}

fn paper_with_window(case: &Case) -> ImpactParams {
    let mut p = paper();
    if let Some(w) = case.window_s {
        p.simulation.window_s = w;
    }
    p
}

fn need_actuator(case: &Case) -> Result<Actuator, String> {
    case.actuator
        .ok_or_else(|| format!("case `{}` needs `actuator`", case.id))
}

/// The undamped, uncontrolled electric arm: a mass on the series spring `K_hc`.
fn closed_form_params() -> ImpactParams {
    let mut p = paper();
    p.simulation.controllers_enabled = false;
    p.electric.friction = FrictionParams {
        kinetic_torque_nm: 0.0,
        static_torque_nm: 0.0,
        viscous_nm_s_per_rad: 0.0,
    };
    p
}

/// The closed loop of the HPEA with inverse valve models identified once per process.
fn hpea_setup() -> Result<&'static hpea_control::ClosedLoop, String> {
    static SETUP: std::sync::OnceLock<Result<hpea_control::ClosedLoop, String>> =
        std::sync::OnceLock::new();
    SETUP
        .get_or_init(|| {
            let plant = hpea_plant::PlantParams::paper();
            let valves = hpea_control::identify_valves(&plant, &Default::default())
                .map_err(|e| e.to_string())?;
            Ok(hpea_control::ClosedLoop {
                plant,
                controller: Default::default(),
                valves,
            })
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// A tracking run, computed once per process for each distinct set of options.
fn tracked(
    kind: hpea_control::trajectory::TrajectoryKind,
    mode: hpea_control::Mode,
    payload_inertia_change: f64,
    estimator: bool,
) -> Result<hpea_control::TrackingResult, String> {
    type Key = (String, &'static str, u64, bool);
    static CACHE: std::sync::OnceLock<
        std::sync::Mutex<std::collections::BTreeMap<Key, hpea_control::TrackingResult>>,
    > = std::sync::OnceLock::new();
    let key = (
        kind.name().to_string(),
        mode.name(),
        payload_inertia_change.to_bits(),
        estimator,
    );
    let cache = CACHE.get_or_init(Default::default);
    if let Some(r) = cache.lock().map_err(|e| e.to_string())?.get(&key) {
        return Ok(r.clone());
    }
    let setup = hpea_setup()?;
    let r = hpea_control::track(
        setup,
        &hpea_control::trajectory::Trajectory::new(kind),
        &hpea_control::TrackingOptions {
            mode,
            payload_inertia_change,
            estimator: estimator.then(Default::default),
            record_trace: true,
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())?;
    cache
        .lock()
        .map_err(|e| e.to_string())?
        .insert(key, r.clone());
    Ok(r)
}

fn fig8(
    group: hpea_control::ChamberGroup,
) -> Result<hpea_control::experiment::PressureTrackingResult, String> {
    hpea_control::pressure_tracking(hpea_setup()?, group, 8.0, false).map_err(|e| e.to_string())
}

fn need_tracking(
    case: &Case,
) -> Result<(hpea_control::trajectory::TrajectoryKind, hpea_control::Mode), String> {
    Ok((
        case.trajectory
            .ok_or_else(|| format!("case `{}` needs `trajectory`", case.id))?,
        case.mode.unwrap_or(hpea_control::Mode::Hybrid),
    ))
}

/// The impact plant (no payload) with its valve models, identified once per process.
fn full_setup() -> Result<&'static (hpea_plant::PlantParams, hpea_control::ValveModels), String> {
    static SETUP: std::sync::OnceLock<
        Result<(hpea_plant::PlantParams, hpea_control::ValveModels), String>,
    > = std::sync::OnceLock::new();
    SETUP
        .get_or_init(|| {
            let plant = hpea_coupled::impact_plant(&paper(), &hpea_plant::PlantParams::paper());
            let valves = hpea_control::identify_valves(&plant, &Default::default())
                .map_err(|e| e.to_string())?;
            Ok((plant, valves))
        })
        .as_ref()
        .map_err(Clone::clone)
}

fn full_run(
    p: &ImpactParams,
    a: Actuator,
    plant: Option<&hpea_plant::PlantParams>,
) -> Result<hpea_coupled::FullImpactResult, String> {
    let (base, valves) = full_setup()?;
    hpea_coupled::simulate_full(
        p,
        plant.unwrap_or(base),
        &Default::default(),
        &Default::default(),
        valves,
        a,
        RunOptions::default(),
    )
    .map_err(|e| e.to_string())
}

fn air_at_impact() -> Result<hpea_coupled::AirIdentification, String> {
    let (plant, valves) = full_setup()?;
    hpea_coupled::identify_air(
        plant,
        &Default::default(),
        valves,
        std::f64::consts::FRAC_PI_2,
        0.7,
        5.0,
    )
    .map_err(|e| e.to_string())
}

pub(crate) fn compute(case: &Case) -> Result<Value, String> {
    match case.check {
        Check::PeakForce | Check::FirstContactPeakForce | Check::SkullDeflection => {
            fig7::peak(case)
        }
        Check::ContactLost => fig7::contact_lost(case),
        Check::PeakOrder => fig7::peak_order(case),
        Check::WindowToReach => fig7::window_to_reach(case),
        Check::ClosedFormPeak | Check::ClosedFormDuration | Check::ClosedFormEnergy => {
            closed_form::closed_form(case)
        }
        Check::FreeSpaceInstability => tracking::free_space_instability(case),
        Check::TrackingRmse | Check::TrackingMaxError | Check::TrackingSteadyStateError => {
            tracking::tracking(case)
        }
        Check::HybridRmseReduction => tracking::hybrid_rmse_reduction(case),
        Check::StepTracked => tracking::step_tracked(case),
        Check::EstimatorRmseRatio => tracking::estimator_rmse_ratio(case),
        Check::PressureRmsePercent | Check::PressureRmse | Check::PressureMaxError => {
            tracking::pressure(case)
        }
        Check::ValveFitRmse => tracking::valve_fit_rmse(case),
        Check::NoisyValveFitRatio | Check::NoisyValvePredictionRatio => noisy::fit_ratio(case),
        Check::NoisyTrackingRatio => noisy::tracking_ratio(case),
        Check::MonteCarloReproducible => noisy::monte_carlo_reproducible(case),
        Check::FullPeakForce | Check::FullFirstContactPeakForce => full_impact::full_peak(case),
        Check::FullElectricHighest => full_impact::full_electric_highest(case),
        Check::AirLockedVsLinearised => full_impact::air_locked_vs_linearised(),
        Check::AirFullVsImpactPoint => full_impact::air_full_vs_impact_point(),
        Check::AirLockedValve => full_impact::air_locked_valve(),
        Check::ForceDelay => full_impact::force_delay(),
        Check::StopFinalOverPeak => stop::stop_final_over_peak(case),
        Check::ObserverEstimateError => stop::observer_estimate_error(case),
        Check::ObserverDetectionTime => stop::observer_detection_time(case),
        Check::LumpedObserverEstimateError => stop::lumped_observer_estimate_error(case),
        Check::Category0FreeOscillation => stop::category_0_free_oscillation(),
        Check::FullZeroSpeed => full_impact::full_zero_speed(case),
        Check::FullQuasiStatic => full_impact::full_quasi_static(case),
        Check::FullDtHalving => full_impact::full_dt_halving(case),
        Check::SweepPaperPoint => sweep::sweep_paper_point(case),
        Check::HertzSphereContactRadius
        | Check::HertzSpherePeakPressure
        | Check::HertzLinePeakPressure
        | Check::HertzSphereMeanOver1cm2 => hertz::hertz(case),
        Check::MaxSpeedClosedForm => sweep::max_speed_closed_form(case),
        Check::ReflectedMassSingleLink => robot::single_link(),
        Check::ReflectedMassTwoLink => robot::two_link(case),
        Check::MassMatrixKineticEnergy => robot::kinetic_energy(case),
        Check::ReflectedMassPaperArm => robot::paper_arm(),
        Check::TrajectoryCheckLumpedPeak => trajectory::lumped_peak(),
        Check::TrajectoryTwoBodyAnnexA => trajectory::two_body_annex_a(),
        Check::WholeArmN1EqualsLumped => whole_arm::n1_equals_lumped(),
        Check::WholeArmStaticClamp => whole_arm::static_clamp(case),
        Check::WholeArmTwoBodyDrivesOff => whole_arm::two_body_drives_off(case),
        Check::WholeArmEnergy => whole_arm::energy(case),
        Check::WholeArmStick => whole_arm::stick(case),
        Check::DtHalving => fig7::dt_halving(case),
        Check::Table2 => table2::table2(case),
        Check::AirStiffness => table2::air_stiffness(case),
        Check::AnnexAReducedMass | Check::AnnexAMaxSpeed | Check::AnnexAEnergy => {
            annex_a_formulas::annex_a(case)
        }
    }
}
