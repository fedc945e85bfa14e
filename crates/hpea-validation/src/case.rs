//! The case format: `validation/cases.toml`.

use hpea_impact::Actuator;
use hpea_iso15066::BodyRegion;
use serde::{Deserialize, Serialize};

/// The cases file, embedded so that `hpea validate` works from any directory.
pub const CASES_TOML: &str = include_str!("../../../validation/cases.toml");

/// What a case computes.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Check {
    /// Peak contact force over the window.
    PeakForce,
    /// Peak before the first loss of contact.
    FirstContactPeakForce,
    /// Largest skull deflection.
    SkullDeflection,
    /// Whether contact is lost.
    ContactLost,
    /// hybrid < pneumatic < electric.
    PeakOrder,
    /// Window at which the running peak reaches the reference.
    WindowToReach,
    /// Closed-form peak of the undamped impact.
    ClosedFormPeak,
    /// Closed-form contact duration.
    ClosedFormDuration,
    /// Energy conservation over the undamped contact.
    ClosedFormEnergy,
    /// Peak change when dt is halved.
    DtHalving,
    /// A Table 2 quantity.
    Table2,
    /// An air stiffness variant.
    AirStiffness,
    /// Annex A reduced mass.
    AnnexAReducedMass,
    /// Annex A maximum permissible speed.
    AnnexAMaxSpeed,
    /// Annex A transient energy limit.
    AnnexAEnergy,
    /// The linear pneumatic model's tracking error grows in free space.
    FreeSpaceInstability,
    /// Table 5: RMS tracking error of a trajectory and mode (deg).
    TrackingRmse,
    /// Table 5: largest absolute tracking error (deg).
    TrackingMaxError,
    /// Table 5: steady-state error (deg).
    TrackingSteadyStateError,
    /// Relative RMSE reduction of the hybrid against pneumatic-only, `1 - hybrid/pneumatic`.
    HybridRmseReduction,
    /// The 0.045 deg step of trajectory 4 as tracked (deg).
    StepTracked,
    /// Table 6: RMSE with the estimator on divided by RMSE with it off.
    EstimatorRmseRatio,
    /// Fig. 8: pressure RMSE in % of the largest desired pressure.
    PressureRmsePercent,
    /// Fig. 8: pressure RMSE (Pa).
    PressureRmse,
    /// Fig. 8: largest pressure error (Pa).
    PressureMaxError,
    /// Inverse valve fit RMSE (% of the duty range) of a chamber group.
    ValveFitRmse,
    /// Noisy `windowed-fit` identification: its fit RMSE over the noise-free fit's.
    NoisyValveFitRatio,
    /// Noisy against noise-free `windowed-fit` models on the same noise-free samples.
    NoisyValvePredictionRatio,
    /// Table 5 tracking with valve models from a noisy identification: the worst RMSE ratio.
    NoisyTrackingRatio,
    /// `hpea robustness`: the same seed gives the same numbers on one and on two threads.
    MonteCarloReproducible,
    /// Full-model peak force (the lumped one in the detail).
    FullPeakForce,
    /// Full-model first-contact peak.
    FullFirstContactPeakForce,
    /// Full model: the electric peak above both pneumatic peaks.
    FullElectricHighest,
    /// Locked-valve stiffness over the linearisation of eq. 6, minus 1.
    AirLockedVsLinearised,
    /// Locked-valve stiffness against the lumped `impact-point` variant.
    AirFullVsImpactPoint,
    /// Locked-valve stiffness (reported against the paper's 490 N/m).
    AirLockedValve,
    /// Identified 50 % force delay (reported against the paper's 5 ms).
    ForceDelay,
    /// With a protective stop: final force over the peak force.
    StopFinalOverPeak,
    /// Momentum observer: largest difference from the ideal observer's response to the true
    /// contact torque, over the largest contact torque.
    ObserverEstimateError,
    /// Momentum observer at its default threshold: detection time from contact onset (s).
    ObserverDetectionTime,
    /// Lumped model: the momentum observer's largest difference from the ideal observer's
    /// response to the true contact torque before the joint first sticks, over the largest
    /// contact torque.
    LumpedObserverEstimateError,
    /// Lumped model, electric, no friction, stop category 0: the largest difference of the
    /// contact force after the stop from the free mass-spring oscillation that starts from
    /// the state at the stop, over its amplitude.
    #[serde(rename = "category-0-free-oscillation")]
    Category0FreeOscillation,
    /// Full model at zero speed: peak force against the friction compensator's bound.
    FullZeroSpeed,
    /// Full model at a tiny speed: final force against the quasi-static force.
    FullQuasiStatic,
    /// Full model: relative peak change when dt is halved (valve models fixed).
    FullDtHalving,
    /// A sweep point with the paper's set-up against the impact engine (relative difference).
    SweepPaperPoint,
    /// Largest permissible speed (scan, then bisection), controllers and friction off, against
    /// the two-body speed with the cover spring in series.
    MaxSpeedClosedForm,
    /// Hertz sphere contact radius (`force_n`, `radius_m`, `contact_modulus_pa`).
    HertzSphereContactRadius,
    /// Hertz sphere peak pressure `p0`.
    HertzSpherePeakPressure,
    /// Hertz line-contact (edge) peak pressure (`length_m` too).
    HertzLinePeakPressure,
    /// Hertz sphere: mean pressure over a centred 1 cm^2 measuring area.
    #[serde(rename = "hertz-sphere-mean-over-1cm2")]
    HertzSphereMeanOver1cm2,
    /// Reflected mass of a single link (URDF, hpea-robot) against `(I_c + m c^2) / d^2`.
    ReflectedMassSingleLink,
    /// Reflected mass at the tip of a planar two-link arm (URDF) at `q_rad` against the
    /// textbook closed form of `M(q)` and `J(q)`.
    ReflectedMassTwoLink,
    /// Largest relative difference between `qdot^T M(q) qdot / 2` (CRBA) and the kinetic
    /// energy from finite differences of the link poses, for a shipped robot (`robot`).
    MassMatrixKineticEnergy,
    /// Reflected mass of `robots/hpea-paper-arm.urdf` against eq. 30 (`hpea-impact`).
    ReflectedMassPaperArm,
    /// The trajectory check of a trivial motion (one joint, a constrained region straight
    /// ahead), judged by the whole arm, against the lumped impact at the same point.
    TrajectoryCheckLumpedPeak,
    /// The trajectory check's transient peak on the UR5e-class arm against the two-body
    /// formula of ISO/TS 15066 Annex A with the cover, written out by hand.
    #[serde(rename = "trajectory-two-body-annex-a")]
    TrajectoryTwoBodyAnnexA,
    /// The whole-arm model on the paper's one joint against the lumped model: the largest
    /// relative difference of peak, first peak and final force over a grid (`hpea-arm`).
    #[serde(rename = "whole-arm-n1-equals-lumped")]
    WholeArmN1EqualsLumped,
    /// The whole arm's settled clamping force with the binding drive saturated at the UR5e
    /// pose `q_rad`, against the torque box with gravity written out in the check.
    WholeArmStaticClamp,
    /// The whole arm with its drives off on a free chest against the two-body closed form.
    WholeArmTwoBodyDrivesOff,
    /// The whole arm's energy with drives, friction, gravity and damping off, over 1 s.
    WholeArmEnergy,
    /// A stuck whole arm's largest joint displacement between 5 s and 10 s.
    WholeArmStick,
}

/// One-sided comparison for cases whose reference is a bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bound {
    /// Pass when value >= reference.
    AtLeast,
    /// Pass when value <= reference.
    AtMost,
}

/// One reference case.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Unique id.
    pub id: String,
    /// What is compared.
    pub description: String,
    /// What is computed.
    pub check: Check,
    /// Actuator for simulation checks.
    pub actuator: Option<Actuator>,
    /// Reference number.
    pub reference: Option<f64>,
    /// Reference for boolean checks.
    pub expected: Option<bool>,
    /// Relative tolerance.
    pub tolerance_rel: Option<f64>,
    /// Absolute tolerance.
    pub tolerance_abs: Option<f64>,
    /// Unit of value and reference.
    pub unit: String,
    /// Where the reference comes from.
    pub source: String,
    /// Whether the case passes or fails (default) or is only reported.
    #[serde(default = "yes")]
    pub gate: bool,
    /// For `table2` and `air-stiffness`.
    pub quantity: Option<String>,
    /// Observation window override.
    pub window_s: Option<f64>,
    /// For Annex A cases.
    pub body_region: Option<BodyRegion>,
    /// For Annex A cases.
    pub robot_mass_kg: Option<f64>,
    /// For tracking cases.
    pub trajectory: Option<hpea_control::trajectory::TrajectoryKind>,
    /// For tracking cases: pneumatic or hybrid.
    pub mode: Option<hpea_control::Mode>,
    /// For payload cases (Table 6).
    pub payload_inertia_change: Option<f64>,
    /// Chamber group for valve and pressure cases.
    pub chamber_group: Option<hpea_control::ChamberGroup>,
    /// A one-sided reference.
    pub bound: Option<Bound>,
    /// For stop cases.
    pub after_stop: Option<hpea_impact::AfterStop>,
    /// For stop cases: the detector.
    pub detector: Option<hpea_impact::Detector>,
    /// Speed override.
    pub speed_m_per_s: Option<f64>,
    /// Body region constrained (quasi-static) or free (transient).
    pub constrained: Option<bool>,
    /// For contact-pressure cases: the force.
    pub force_n: Option<f64>,
    /// For contact-pressure cases: the surface's radius.
    pub radius_m: Option<f64>,
    /// For line-contact cases: the contact length.
    pub length_m: Option<f64>,
    /// For contact-pressure cases: the contact modulus `E*` of the pair.
    pub contact_modulus_pa: Option<f64>,
    /// For noisy-identification cases: the pressure noise (1 sigma).
    pub pressure_noise_pa: Option<f64>,
    /// For robot cases: the free joint positions.
    pub q_rad: Option<Vec<f64>>,
    /// For robot cases: a shipped robot under `robots/` (`ur5e`, `panda`).
    pub robot: Option<String>,
}

fn yes() -> bool {
    true
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CasesFile {
    case: Vec<Case>,
}

/// A broken cases file (a bug in the repository, not in user input).
#[derive(Debug, thiserror::Error)]
#[error("validation/cases.toml: {0}")]
pub struct CasesError(String);

/// Parses the embedded cases.
pub fn cases() -> Result<Vec<Case>, CasesError> {
    parse_cases(CASES_TOML)
}

/// Parses a cases file.
pub fn parse_cases(text: &str) -> Result<Vec<Case>, CasesError> {
    let file: CasesFile = toml::from_str(text).map_err(|e| CasesError(e.to_string()))?;
    let mut ids = std::collections::BTreeSet::new();
    for c in &file.case {
        if !ids.insert(c.id.clone()) {
            return Err(CasesError(format!("duplicate case id `{}`", c.id)));
        }
    }
    Ok(file.case)
}
