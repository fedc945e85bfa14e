//! Joint-level parameters of the impact models, with the paper's values as defaults.
//!
//! Everything here is stated at the joint (torques in N m, inertias in kg m^2, gains in
//! N m/rad) so that moving the contact point (`simulation.contact_distance_m`) maps every
//! quantity consistently, as eq. 30 and the `K_PL = K_P / d_i^2` rule of eq. 36 do. The
//! Table 2 values (given at `d_i = 0.7 m`) are recovered exactly at the paper's contact
//! distance: e.g. the electric kinetic friction 4.9 N is stored as 4.9 N x 0.7 m = 3.43 N m.
//!
//! Every struct deserialises from a scenario file with unknown fields rejected and every
//! missing field taken from the paper preset, so a scenario only states what it changes.

use serde::{Deserialize, Serialize};

use hpea_contact::{ContactDamping, ContactModel};

use crate::error::{non_negative, positive, within, ImpactError};
use crate::settle::{Observation, SettlingParams};

/// The full parameter set of one impact study (Tables 1-4 of the paper by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ImpactParams {
    /// Run control: speed, contact distance, time steps, window.
    pub simulation: SimulationParams,
    /// The constrained head and the robot's compliant cover.
    pub contact: ContactParams,
    /// The link.
    pub link: LinkParams,
    /// An optional point payload on the link.
    pub payload: PayloadParams,
    /// Motor + 100:1 harmonic drive (Table 1, last column).
    pub electric: ElectricParams,
    /// The pneumatic actuator (four cylinders, rack and pinion), also the pneumatic half of
    /// the hybrid.
    pub pneumatic: PneumaticParams,
    /// The hybrid's direct-drive motor (SM3430D).
    pub hybrid: HybridParams,
    /// An optional protective stop (`[stop]`; none in the paper's runs).
    pub stop: Option<ProtectiveStopParams>,
}

/// What the actuators do once a protective stop takes effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AfterStop {
    /// The desired trajectory stops where it is and the controllers keep tracking it (the
    /// arm keeps pressing by the error that is left).
    #[default]
    Track,
    /// Pneumatic: all valves shut, the chamber pressures (the force) held; the motor off.
    Hold,
    /// Pneumatic: both chamber groups vented (the force decays); the motor off.
    Vent,
}

impl AfterStop {
    /// Kebab-case name.
    pub fn name(self) -> &'static str {
        match self {
            AfterStop::Track => "track",
            AfterStop::Hold => "hold",
            AfterStop::Vent => "vent",
        }
    }
}

/// What the collision detector watches: the kind of a [`ProtectiveStopParams`] detector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Detector {
    /// The contact force (an idealised force sensor at the contact) reaches `threshold_n`.
    Force,
    /// The position error at the contact point, `|x_r - x_d|` (from the sensed position in
    /// the full model), reaches `position_error_threshold_m`: what a robot without a force
    /// sensor can see.
    PositionError,
    /// The generalized-momentum observer (De Luca and Mattone 2005,
    /// `hpea_control::MomentumObserver`) on the joint's own signals: fires when the
    /// magnitude of its external-torque estimate reaches `observer_threshold_nm`. In the
    /// full model on the sensed angle, motor torque and chamber pressures; in the lumped
    /// model on the sampled arm velocity and the actuator force the controller knows
    /// (`crate::sim`'s observer: the torque is the force times `d_i`).
    MomentumObserver,
}

impl Detector {
    /// Kebab-case name.
    pub fn name(self) -> &'static str {
        match self {
            Detector::Force => "force",
            Detector::PositionError => "position-error",
            Detector::MomentumObserver => "momentum-observer",
        }
    }
}

/// Stop categories of IEC 60204-1 (9.2.2), as a protective stop's reaction (`category = 0`,
/// `1` or `2` in `[stop]`), with the same meaning in the full and the lumped model
/// ([`ProtectiveStopParams::final_reaction`]). In the lumped model the deceleration of
/// categories 1 and 2 at the contact point is `deceleration_rad_per_s2 d_i` (`x = d_i
/// theta`), the controllers (eqs. 32, 36, 38) track the decelerating set point with its
/// `M^_r x_d''` term, and power removed is the electric drive's force zero (no holding
/// brake is modelled: the joint is then free but for its friction, eq. 31), the pneumatic
/// command zero (delivered `t_d` later, eq. 37: `after = "vent"`) or the delivered force
/// held (`after = "hold"`: the chambers locked); the hybrid's motor off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub enum StopCategory {
    /// Category 0, an uncontrolled stop: power removed at once. The motor's torque is zero
    /// (no holding brake is modelled, in either model);
    /// the valves vent both chamber groups (`after = "vent"`, the default for a category;
    /// the force decays as fast as the exhaust valves' ISO 6358 flow lets the air out) or
    /// lock the chambers (`after = "hold"`: all valves shut, the force held).
    Zero,
    /// Category 1: a controlled deceleration of the desired motion at
    /// `deceleration_rad_per_s2` to rest, then power removed as in category 0 (vent, or
    /// lock with `after = "hold"`).
    One,
    /// Category 2: the same controlled deceleration, then rest with power kept: the
    /// controllers hold the rest position.
    Two,
}

impl TryFrom<u8> for StopCategory {
    type Error = String;
    fn try_from(v: u8) -> Result<Self, String> {
        match v {
            0 => Ok(StopCategory::Zero),
            1 => Ok(StopCategory::One),
            2 => Ok(StopCategory::Two),
            _ => Err(format!(
                "stop.category = {v}: allowed are 0, 1, 2 (IEC 60204-1)"
            )),
        }
    }
}

impl From<StopCategory> for u8 {
    fn from(c: StopCategory) -> u8 {
        match c {
            StopCategory::Zero => 0,
            StopCategory::One => 1,
            StopCategory::Two => 2,
        }
    }
}

/// Gain `K_O` of the momentum observer when `observer_gain_per_s` is not stated: 50 1/s
/// (a time constant of 20 ms, 20 controller samples).
pub const DEFAULT_OBSERVER_GAIN_PER_S: f64 = 50.0;

/// Threshold of the momentum observer when a stop asks for it without stating one (a stop
/// category alone, or `--detector momentum-observer`): 1 N m at the joint, 1.4 N at the
/// paper's 0.7 m contact distance. Before contact the paper's arm approaching at 0.25 m/s
/// shows a residual of about 0.03 N m (model and sensor-lag errors), so 1 N m is some 30
/// times that; the observer then detects the head 5 ms after contact onset (validation
/// case `observer-detection-time`).
pub const DEFAULT_OBSERVER_THRESHOLD_NM: f64 = 1.0;

/// Deceleration of the stop categories 1 and 2 when `deceleration_rad_per_s2` is not
/// stated: 10 rad/s^2 (the approach speed of 0.36 rad/s at 0.25 m/s stops in 36 ms).
pub const DEFAULT_STOP_DECELERATION_RAD_PER_S2: f64 = 10.0;

fn default_observer_gain_per_s() -> f64 {
    DEFAULT_OBSERVER_GAIN_PER_S
}

fn default_deceleration_rad_per_s2() -> f64 {
    DEFAULT_STOP_DECELERATION_RAD_PER_S2
}

/// Reaction time of a protective stop when `reaction_time_s` is not stated: 10 ms.
pub const DEFAULT_REACTION_TIME_S: f64 = 0.01;

fn default_reaction_time_s() -> f64 {
    DEFAULT_REACTION_TIME_S
}

/// A protective stop: a collision detector and a reaction (`[stop]` in a scenario, the
/// `--stop-*` options on the command line).
///
/// The detector is the threshold that is stated: `threshold_n` (force) or
/// `position_error_threshold_m` (position error), exactly one of them. There is no default
/// detector: a stop that names neither, or both, is rejected by
/// [`ProtectiveStopParams::validate`] (and so by [`ImpactParams::validate`]), never run
/// with a threshold nobody chose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtectiveStopParams {
    /// Force detector: fires at the first controller sample at which the contact force
    /// reaches this.
    #[serde(default)]
    pub threshold_n: Option<f64>,
    /// Position-error detector: fires at the first controller sample at which the position
    /// error at the contact point reaches this.
    #[serde(default)]
    pub position_error_threshold_m: Option<f64>,
    /// Momentum-observer detector: fires at the first controller sample at which the
    /// magnitude of the observer's external-torque estimate reaches this (N m at the
    /// joint). Both models.
    #[serde(default)]
    pub observer_threshold_nm: Option<f64>,
    /// The observer's gain `K_O` (default [`DEFAULT_OBSERVER_GAIN_PER_S`]).
    #[serde(default = "default_observer_gain_per_s")]
    pub observer_gain_per_s: f64,
    /// The stop category (IEC 60204-1: 0, 1 or 2; none: the reaction is `after` alone, as
    /// before). Both models.
    #[serde(default)]
    pub category: Option<StopCategory>,
    /// Deceleration of the desired motion in categories 1 and 2 (default
    /// [`DEFAULT_STOP_DECELERATION_RAD_PER_S2`]).
    #[serde(default = "default_deceleration_rad_per_s2")]
    pub deceleration_rad_per_s2: f64,
    /// Time from detection until the stop takes effect (rounded up to a controller sample;
    /// default [`DEFAULT_REACTION_TIME_S`]).
    #[serde(default = "default_reaction_time_s")]
    pub reaction_time_s: f64,
    /// What happens then (default `track`).
    #[serde(default)]
    pub after: AfterStop,
}

impl ProtectiveStopParams {
    /// A force detector at `threshold_n`, the default reaction time, `track` after the stop.
    pub fn force(threshold_n: f64) -> Self {
        ProtectiveStopParams {
            threshold_n: Some(threshold_n),
            position_error_threshold_m: None,
            reaction_time_s: DEFAULT_REACTION_TIME_S,
            after: AfterStop::Track,
            ..Self::none()
        }
    }

    /// A position-error detector at `threshold_m`, the default reaction time, `track`.
    pub fn position_error(threshold_m: f64) -> Self {
        ProtectiveStopParams {
            threshold_n: None,
            position_error_threshold_m: Some(threshold_m),
            reaction_time_s: DEFAULT_REACTION_TIME_S,
            after: AfterStop::Track,
            ..Self::none()
        }
    }

    /// A stop with no detector (invalid until one is set), the default reaction time and
    /// gains, `track` after the stop, no category.
    fn none() -> Self {
        ProtectiveStopParams {
            threshold_n: None,
            position_error_threshold_m: None,
            observer_threshold_nm: None,
            observer_gain_per_s: DEFAULT_OBSERVER_GAIN_PER_S,
            category: None,
            deceleration_rad_per_s2: DEFAULT_STOP_DECELERATION_RAD_PER_S2,
            reaction_time_s: DEFAULT_REACTION_TIME_S,
            after: AfterStop::Track,
        }
    }

    /// A stop of `category` with no detector stated: the momentum observer at
    /// [`DEFAULT_OBSERVER_THRESHOLD_NM`] detects.
    pub fn with_category(category: StopCategory) -> Self {
        ProtectiveStopParams {
            category: Some(category),
            ..Self::none()
        }
    }

    /// A momentum-observer detector at `threshold_nm` (joint torque), the default gain and
    /// reaction time, `track` after the stop.
    pub fn momentum_observer(threshold_nm: f64) -> Self {
        ProtectiveStopParams {
            observer_threshold_nm: Some(threshold_nm),
            ..Self::none()
        }
    }

    /// The observer's threshold in force: the stated `observer_threshold_nm`, or
    /// [`DEFAULT_OBSERVER_THRESHOLD_NM`] for a stop that states a category and no detector
    /// (the ideal force sensor is never the default).
    pub fn effective_observer_threshold_nm(&self) -> Option<f64> {
        match (
            self.threshold_n,
            self.position_error_threshold_m,
            self.observer_threshold_nm,
        ) {
            (_, _, Some(t)) => Some(t),
            (None, None, None) if self.category.is_some() => Some(DEFAULT_OBSERVER_THRESHOLD_NM),
            _ => None,
        }
    }

    /// The detector, when exactly one threshold is stated (or none with a category: the
    /// momentum observer at its default threshold).
    pub fn detector(&self) -> Option<Detector> {
        match (
            self.threshold_n,
            self.position_error_threshold_m,
            self.effective_observer_threshold_nm(),
        ) {
            (Some(_), None, None) => Some(Detector::Force),
            (None, Some(_), None) => Some(Detector::PositionError),
            (None, None, Some(_)) => Some(Detector::MomentumObserver),
            _ => None,
        }
    }

    /// Whether the momentum observer fires for this external-torque estimate.
    pub fn observer_fires(&self, external_torque_estimate_nm: f64) -> bool {
        self.effective_observer_threshold_nm()
            .is_some_and(|t| external_torque_estimate_nm.abs() >= t)
    }

    /// What the actuators do once the stop is in effect (after the deceleration of
    /// categories 1 and 2): `after` without a category; with one, as IEC 60204-1 states it:
    /// categories 0 and 1 remove power (the chambers vent, or lock with `after = "hold"`;
    /// the electric drive's force is zero either way), category 2 keeps it (`track`: the
    /// controllers hold the rest position). The one rule of both impact models.
    pub fn final_reaction(&self) -> AfterStop {
        match self.category {
            None => self.after,
            Some(StopCategory::Two) => AfterStop::Track,
            Some(_) if self.after == AfterStop::Hold => AfterStop::Hold,
            Some(_) => AfterStop::Vent,
        }
    }

    /// Checks the stop: exactly one detector with a finite threshold > 0, and a reaction
    /// time in [0, 10] s. Fields are named as in a scenario's `[stop]` section.
    pub fn validate(&self) -> Result<Detector, ImpactError> {
        let given = [
            self.threshold_n.is_some(),
            self.position_error_threshold_m.is_some(),
            self.observer_threshold_nm.is_some(),
        ]
        .iter()
        .filter(|&&g| g)
        .count();
        let detector = match (
            self.threshold_n,
            self.position_error_threshold_m,
            self.effective_observer_threshold_nm(),
        ) {
            (Some(f), None, None) => {
                positive("stop.threshold_n", f)?;
                Detector::Force
            }
            (None, Some(e), None) => {
                positive("stop.position_error_threshold_m", e)?;
                Detector::PositionError
            }
            (None, None, Some(r)) => {
                positive("stop.observer_threshold_nm", r)?;
                Detector::MomentumObserver
            }
            _ => return Err(ImpactError::invalid(
                "stop",
                if given > 1 {
                    "two detectors (more than one of threshold_n, position_error_threshold_m, observer_threshold_nm)"
                } else {
                    "no detector"
                },
                "exactly one detector: threshold_n (force, N), position_error_threshold_m (m) or observer_threshold_nm (momentum observer, N m)",
            )),
        };
        within("stop.reaction_time_s", self.reaction_time_s, 0.0, 10.0)?;
        within(
            "stop.observer_gain_per_s",
            self.observer_gain_per_s,
            1e-3,
            1e4,
        )?;
        positive("stop.deceleration_rad_per_s2", self.deceleration_rad_per_s2)?;
        Ok(detector)
    }

    /// Whether the detector fires for this contact force and position error. A stop
    /// without a threshold never fires ([`ProtectiveStopParams::validate`] rejects it).
    pub fn fires(&self, contact_force_n: f64, position_error_m: f64) -> bool {
        self.threshold_n.is_some_and(|t| contact_force_n >= t)
            || self
                .position_error_threshold_m
                .is_some_and(|t| position_error_m.abs() >= t)
    }
}

/// How the run starts at contact onset (the paper does not say; see `paper-notes.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum InitialState {
    /// Every body at the approach speed, zero tracking error (`x_r = x_d = 0`) and the
    /// pneumatic force history equal to the force commanded at zero error. This is the state
    /// that reproduces the published electric peak of 63.1 N.
    #[default]
    ZeroError,
    /// The steady pre-contact tracking lag: `x_d` ahead of `x_r` by the error at which the
    /// proportional terms balance the kinetic + viscous friction not covered by feedforward.
    SteadyLag,
}

/// Run control. `t = 0` is contact onset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationParams {
    /// Approach speed of the arm at the contact point before impact (Fig. 7: 0.25 m/s).
    pub speed_m_per_s: f64,
    /// Distance `d_i` from the joint axis to the contact point (Table 2: 0.7 m).
    pub contact_distance_m: f64,
    /// How long the run is observed: `settled` (default: until the contact has settled, see
    /// [`crate::settle`]) or `window` (exactly `window_s`, for the paper's Fig. 7 curves).
    pub observation: Observation,
    /// The fixed observation window of `observation = "window"`.
    ///
    /// Default 0.1 s, the paper's Fig. 7: the electric peak has long passed by then, and the
    /// pneumatic and hybrid runs have bounced and pushed back in once (see
    /// `validation/README.md` for the window dependence of their peaks). Not used by the
    /// default `settled` observation, and never the basis of a PASS unless the run settled
    /// within it.
    pub window_s: f64,
    /// The settling criterion's thresholds (`[simulation.settling]`, [`crate::settle`]).
    pub settling: SettlingParams,
    /// Integration step (Table 2: 0.01 ms). Must divide `controller_period_s`.
    pub dt_s: f64,
    /// Controller sampling period `T_s` (Table 2: 1 ms); the controller output is held
    /// between samples (zero-order hold).
    pub controller_period_s: f64,
    /// Zero-velocity band of the discrete-time Karnopp friction model (eq. 31): speeds with
    /// `|v| <= band` count as `x_r' = 0`. Default 1e-3 m/s, i.e. 1 mm/s at the contact point.
    pub zero_velocity_band_m_per_s: f64,
    /// Initial state at contact onset.
    pub initial_state: InitialState,
    /// Controllers active (default). Off, the actuator forces are zero: with friction also
    /// zero this is the closed-form mass-spring impact used for validation.
    pub controllers_enabled: bool,
}

impl Default for SimulationParams {
    fn default() -> Self {
        SimulationParams {
            speed_m_per_s: 0.25,
            contact_distance_m: 0.7,
            observation: Observation::Settled,
            window_s: 0.1,
            settling: SettlingParams::default(),
            dt_s: 1e-5,
            controller_period_s: 1e-3,
            zero_velocity_band_m_per_s: 1e-3,
            initial_state: InitialState::ZeroError,
            controllers_enabled: true,
        }
    }
}

/// The constrained head and the robot's cover; in series they give `K_hc` (eq. 41).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Compliant cover stiffness `K_c` (Table 2: 25 kN/m).
    pub cover_stiffness_n_per_m: f64,
    /// Stiffness of the body region hit, `K_h` (Table 2: 150 kN/m, the ISO/TS 15066
    /// skull/forehead value; a sweep sets the region's Table A.3 value, e.g. the chest's).
    /// Formerly `head_stiffness_n_per_m`, still accepted in scenario files.
    #[serde(alias = "head_stiffness_n_per_m")]
    pub body_stiffness_n_per_m: f64,
    /// Contact damping (`[contact.damping]`, `kind = "none" | "linear" | "hunt-crossley"`);
    /// none to reproduce the paper.
    pub damping: ContactDamping,
    /// Unset (the paper): the body region is constrained (clamped against a wall). Set: the
    /// region is free and moves with this effective mass (ISO/TS 15066 Table A.3 `m_H`), the
    /// two-body model of Annex A.
    pub body_mass_kg: Option<f64>,
    /// The cover's thickness `t_c`, the most it can be compressed (`hpea_contact`: past
    /// `F_b = K_c t_c` the link behind it carries the load). Unset (the paper's head
    /// impacts): a cover that never bottoms out, eqs. 40-41 as published; 0: a bare link.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cover_thickness_m: Option<f64>,
    /// The link's own stiffness `K_link` behind a bottomed-out cover, at least
    /// `cover_stiffness_n_per_m`. Unset: rigid
    /// ([`hpea_contact::DEFAULT_LINK_STIFFNESS_N_PER_M`], the ISO/TS 15066 Annex A model:
    /// past the knee the body region's own stiffness acts alone, the largest force).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub link_stiffness_n_per_m: Option<f64>,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            cover_stiffness_n_per_m: 25e3,
            body_stiffness_n_per_m: 150e3,
            damping: ContactDamping::None,
            body_mass_kg: None,
            cover_thickness_m: None,
            link_stiffness_n_per_m: None,
        }
    }
}

impl ContactParams {
    /// The contact law these parameters describe (an unset thickness: infinite, an unset
    /// link stiffness: rigid).
    pub fn model(&self) -> ContactModel {
        ContactModel::new(
            self.body_stiffness_n_per_m,
            self.cover_stiffness_n_per_m,
            self.damping,
        )
        .with_cover(
            self.cover_thickness_m.unwrap_or(f64::INFINITY),
            self.link_stiffness_n_per_m
                .unwrap_or(hpea_contact::DEFAULT_LINK_STIFFNESS_N_PER_M),
        )
    }
}

/// The link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinkParams {
    /// Link moment of inertia about the joint axis, `I_link` (Table 2: 0.068 kg m^2).
    pub inertia_kg_m2: f64,
}

impl Default for LinkParams {
    fn default() -> Self {
        LinkParams {
            inertia_kg_m2: 0.068,
        }
    }
}

/// A point payload on the link; it adds `m d^2` to the inertia of eq. 30. The impact
/// simulations of the paper use no payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadParams {
    /// Payload mass (default 0 kg).
    pub mass_kg: f64,
    /// Distance of the payload's centre of mass from the joint axis (default 0.7 m, the
    /// paper's `d_p`).
    pub distance_m: f64,
}

impl Default for PayloadParams {
    fn default() -> Self {
        PayloadParams {
            mass_kg: 0.0,
            distance_m: 0.7,
        }
    }
}

/// Joint friction of eq. 31, stated as torques at the joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionParams {
    /// Kinetic (Coulomb) friction torque, `f_k d_i`.
    pub kinetic_torque_nm: f64,
    /// Static (breakaway) friction torque, `f_s d_i`.
    pub static_torque_nm: f64,
    /// Viscous friction coefficient at the joint, `k_v d_i^2`.
    pub viscous_nm_s_per_rad: f64,
}

/// Motor + 100:1 harmonic drive under the PD + feedforward controller of eq. 32.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ElectricParams {
    /// Actuator inertia at the output (Table 1: 0.90 kg m^2 = 9.0e-5 x 100^2).
    pub actuator_inertia_kg_m2: f64,
    /// Friction (Table 2 at 0.7 m: f_k = f_s = 4.9 N, k_v = 0.69 N s/m).
    pub friction: FrictionParams,
    /// Desired closed-loop bandwidth `f_bw` of eq. 33 (Table 2: 19.4 Hz).
    pub bandwidth_hz: f64,
    /// Desired damping ratio `zeta` of eqs. 33, 35 (section VII: 0.7).
    pub damping_ratio: f64,
    /// Largest controller torque (Table 1: 39.5 N m; 56.4 N at 0.7 m).
    pub max_torque_nm: f64,
}

impl Default for ElectricParams {
    fn default() -> Self {
        ElectricParams {
            actuator_inertia_kg_m2: 0.90,
            friction: FrictionParams {
                // 4.9 N x 0.7 m, 4.9 N x 0.7 m, 0.69 N s/m x (0.7 m)^2 (Table 2).
                kinetic_torque_nm: 3.43,
                static_torque_nm: 3.43,
                viscous_nm_s_per_rad: 0.3381,
            },
            bandwidth_hz: 19.4,
            damping_ratio: 0.7,
            max_torque_nm: 39.5,
        }
    }
}

/// Which air stiffness `K_air` the pneumatic and hybrid models use (eqs. 45-49).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AirStiffnessModel {
    /// The Table 2 value (`pneumatic.air.table_stiffness_n_per_m`, 490 N/m), used as given
    /// whatever the contact distance. Reproduces the paper's simulations.
    #[default]
    PaperTable,
    /// Eq. 49 as printed, `P_mid A_g^2 r_p (V1 + V2) / (d_i V1 V2)`, with the absolute mid
    /// pressure `(P_0 + P_s)/2`: 657 N/m at 90 deg and 0.7 m. It divides the piston-group
    /// force (not the force at the impact point) by the impact-point displacement.
    Eq49Printed,
    /// A derivation consistent at the impact point: the chamber force mapped to the impact
    /// point (`x r_p/d_i`) and the gas compressed with the polytropic index `n`:
    /// `n P_mid A_g^2 r_p^2 (V1 + V2) / (d_i^2 V1 V2)` (41 N/m at 90 deg, 0.7 m, n = 1.4).
    ImpactPoint,
    /// `pneumatic.air.given_stiffness_n_per_m`, as given.
    Given,
}

impl AirStiffnessModel {
    /// The kebab-case name used in files and printed with every result.
    pub fn name(self) -> &'static str {
        match self {
            AirStiffnessModel::PaperTable => "paper-table",
            AirStiffnessModel::Eq49Printed => "eq49-printed",
            AirStiffnessModel::ImpactPoint => "impact-point",
            AirStiffnessModel::Given => "given",
        }
    }
}

/// The chamber-group data the air stiffness is derived from (Table 3) and the variant used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AirParams {
    /// Which `K_air` to use.
    pub model: AirStiffnessModel,
    /// The Table 2 value, 490 N/m.
    pub table_stiffness_n_per_m: f64,
    /// Used with `model = "given"`.
    pub given_stiffness_n_per_m: Option<f64>,
    /// Area of each chamber group `A_g = 4 A_p - 2 A_r` (Table 3: 0.0022 m^2).
    pub chamber_area_m2: f64,
    /// Pinion pitch radius `r_p` (Table 3: 0.0315 m).
    pub pinion_radius_m: f64,
    /// CG1 volume at theta = 0, `V_01` (Table 3: 1.50e-4 m^3).
    pub cg1_volume_at_zero_m3: f64,
    /// CG2 volume at theta = 0, `V_02` (Table 3: 3.65e-4 m^3).
    pub cg2_volume_at_zero_m3: f64,
    /// Supply pressure, absolute (Table 3: 675 kPa).
    pub supply_pressure_pa: f64,
    /// Atmospheric pressure, absolute (101.325 kPa).
    pub atmospheric_pressure_pa: f64,
    /// Arm angle at impact (section VII: 90 deg), which sets V1 and V2 through eq. 7.
    pub arm_angle_deg: f64,
    /// Polytropic index of the compression for `impact-point` (1.4: adiabatic, as eq. 6;
    /// 1.0 would be the isothermal law that eqs. 46-47 use).
    pub polytropic_index: f64,
}

impl AirParams {
    /// The air of a given pneumatic hardware (geometry and supply, e.g. the full plant's,
    /// `hpea_plant::CylinderParams::rack_and_pinion`) at `arm_angle_deg`; the other fields
    /// keep their defaults.
    pub fn from_hardware(
        geometry: hpea_pneumatics::RackAndPinion,
        supply: hpea_pneumatics::Supply,
        arm_angle_deg: f64,
    ) -> Self {
        AirParams {
            chamber_area_m2: geometry.chamber_area_m2,
            pinion_radius_m: geometry.pinion_radius_m,
            cg1_volume_at_zero_m3: geometry.cg1_volume_at_zero_m3,
            cg2_volume_at_zero_m3: geometry.cg2_volume_at_zero_m3,
            supply_pressure_pa: supply.supply_pressure_pa,
            atmospheric_pressure_pa: supply.atmospheric_pressure_pa,
            arm_angle_deg,
            ..Default::default()
        }
    }

    /// The chamber groups on the rack and pinion these parameters describe.
    pub fn rack_and_pinion(&self) -> hpea_pneumatics::RackAndPinion {
        hpea_pneumatics::RackAndPinion {
            chamber_area_m2: self.chamber_area_m2,
            pinion_radius_m: self.pinion_radius_m,
            cg1_volume_at_zero_m3: self.cg1_volume_at_zero_m3,
            cg2_volume_at_zero_m3: self.cg2_volume_at_zero_m3,
        }
    }

    /// The supply these parameters describe.
    pub fn supply(&self) -> hpea_pneumatics::Supply {
        hpea_pneumatics::Supply {
            supply_pressure_pa: self.supply_pressure_pa,
            atmospheric_pressure_pa: self.atmospheric_pressure_pa,
        }
    }
}

impl Default for AirParams {
    fn default() -> Self {
        AirParams {
            model: AirStiffnessModel::PaperTable,
            table_stiffness_n_per_m: 490.0,
            given_stiffness_n_per_m: None,
            chamber_area_m2: 0.0022,
            pinion_radius_m: 0.0315,
            cg1_volume_at_zero_m3: 1.50e-4,
            cg2_volume_at_zero_m3: 3.65e-4,
            supply_pressure_pa: 675e3,
            atmospheric_pressure_pa: 101_325.0,
            arm_angle_deg: 90.0,
            polytropic_index: 1.4,
        }
    }
}

/// The pneumatic actuator under the model-based position controller of eq. 12, reduced to
/// the contact point as eq. 36, with the force delay of eq. 37.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PneumaticParams {
    /// Actuator inertia at the output (Table 2 note: 0.018 kg m^2, motor included).
    pub actuator_inertia_kg_m2: f64,
    /// Equivalent mass of the pistons and rods `M_p` at the contact point (Table 2:
    /// 0.052 kg, used as given: it does not scale with `d_i`; see `paper-notes.md`).
    pub piston_equivalent_mass_kg: f64,
    /// Friction (Table 2 at 0.7 m: f_k = f_s = 0.33 N, k_v = 0.047 N s/m).
    pub friction: FrictionParams,
    /// Position gain `K_P` (Table 4: 500 N m/rad).
    pub position_gain_nm_per_rad: f64,
    /// Derivative gain `K_D` (Table 4: 6 N m s/rad).
    pub derivative_gain_nm_s_per_rad: f64,
    /// Friction compensation `tau_f*` while moving forward (eq. 13 with theta_d' > 0:
    /// `tau_f^+` = 0.2 N m, Table 3).
    pub friction_compensation_torque_nm: f64,
    /// Force delay `t_d` of eq. 37 (Table 2: 5 ms). Must be a multiple of `dt_s`.
    pub force_delay_s: f64,
    /// Largest pneumatic torque. Unset: the physical limit `A_g r_p (P_s - P_0)` (39.8 N m,
    /// 56.8 N at 0.7 m), which the paper's model does not state but the hardware imposes.
    pub max_torque_nm: Option<f64>,
    /// Air stiffness.
    pub air: AirParams,
}

impl Default for PneumaticParams {
    fn default() -> Self {
        PneumaticParams {
            actuator_inertia_kg_m2: 0.018,
            piston_equivalent_mass_kg: 0.052,
            friction: FrictionParams {
                // 0.33 N x 0.7 m, 0.33 N x 0.7 m, 0.047 N s/m x (0.7 m)^2 (Table 2).
                kinetic_torque_nm: 0.231,
                static_torque_nm: 0.231,
                viscous_nm_s_per_rad: 0.02303,
            },
            position_gain_nm_per_rad: 500.0,
            derivative_gain_nm_s_per_rad: 6.0,
            friction_compensation_torque_nm: 0.2,
            force_delay_s: 0.005,
            max_torque_nm: None,
            air: AirParams::default(),
        }
    }
}

/// The hybrid's motor: PD of eq. 17 reduced to the contact point as eq. 38, saturated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HybridParams {
    /// Motor position gain `K_P,m` (Table 4: 700 N m/rad).
    pub motor_position_gain_nm_per_rad: f64,
    /// Motor derivative gain `K_D,m` (Table 4: 5 N m s/rad).
    pub motor_derivative_gain_nm_s_per_rad: f64,
    /// Motor peak torque (SM3430D: 3.25 N m, 4.64 N at 0.7 m).
    pub motor_peak_torque_nm: f64,
}

impl Default for HybridParams {
    fn default() -> Self {
        HybridParams {
            motor_position_gain_nm_per_rad: 700.0,
            motor_derivative_gain_nm_s_per_rad: 5.0,
            motor_peak_torque_nm: 3.25,
        }
    }
}

impl FrictionParams {
    fn validate(&self, prefix: &str) -> Result<(), ImpactError> {
        non_negative(
            format_args!("{prefix}.kinetic_torque_nm"),
            self.kinetic_torque_nm,
        )?;
        non_negative(
            format_args!("{prefix}.static_torque_nm"),
            self.static_torque_nm,
        )?;
        non_negative(
            format_args!("{prefix}.viscous_nm_s_per_rad"),
            self.viscous_nm_s_per_rad,
        )?;
        // Karnopp's model (eq. 31) holds the joint while the net force stays within f_s and
        // opposes motion with f_k once it slips: with f_k > f_s a joint that breaks away
        // would be pushed back harder than it was held, which no friction does (Karnopp
        // 1985, ASME J. Dyn. Syst. Meas. Control 107(1); Olsson et al. 1998, Eur. J.
        // Control 4(3), where f_k <= f_s is the Stribeck curve's premise).
        if self.kinetic_torque_nm > self.static_torque_nm {
            return Err(ImpactError::invalid(
                &format!("{prefix}.kinetic_torque_nm"),
                self.kinetic_torque_nm,
                &format!(
                    "a finite number in [0, {}] N m: at most {prefix}.static_torque_nm = {} N m (Karnopp's friction model, eq. 31, needs static >= kinetic)",
                    hpea_fmt::short(self.static_torque_nm),
                    hpea_fmt::short(self.static_torque_nm),
                ),
            ));
        }
        Ok(())
    }
}

impl ImpactParams {
    /// The paper's parameter set (Tables 2-4); the same as `Default`.
    pub fn paper() -> Self {
        Self::default()
    }

    /// Checks every number, those of all three actuators included. The first problem found
    /// is returned, naming the field. A run of one actuator checks what it uses instead
    /// ([`ImpactParams::validate_for`]).
    pub fn validate(&self) -> Result<(), ImpactError> {
        self.validate_shared()?;
        self.validate_electric()?;
        self.validate_pneumatic()?;
        self.validate_hybrid()
    }

    /// Checks what a run of `actuator` uses: the sections every actuator shares
    /// ([`ImpactParams::validate_shared`]) and the actuator's own (`[electric]`;
    /// `[pneumatic]`; `[pneumatic]` and `[hybrid]`). A value of an actuator that is not run
    /// is never what this run reports (issue 24, item 8: an electric run was refused for
    /// `pneumatic.piston_equivalent_mass_kg`).
    pub fn validate_for(&self, actuator: crate::Actuator) -> Result<(), ImpactError> {
        self.validate_shared()?;
        match actuator {
            crate::Actuator::Electric => self.validate_electric(),
            crate::Actuator::Pneumatic => self.validate_pneumatic(),
            crate::Actuator::Hybrid => {
                self.validate_pneumatic()?;
                self.validate_hybrid()
            }
        }
    }

    /// Checks the sections every actuator uses: `[simulation]`, `[contact]`, `[stop]`,
    /// `[link]` and `[payload]`.
    pub fn validate_shared(&self) -> Result<(), ImpactError> {
        let s = &self.simulation;
        within("simulation.speed_m_per_s", s.speed_m_per_s, 0.0, 10.0)?;
        within(
            "simulation.contact_distance_m",
            s.contact_distance_m,
            1e-3,
            10.0,
        )?;
        within("simulation.window_s", s.window_s, 1e-6, 60.0)?;
        positive("simulation.dt_s", s.dt_s)?;
        positive("simulation.controller_period_s", s.controller_period_s)?;
        s.settling.validate("simulation.settling")?;
        // The step's range follows from the other fields: at most one controller period (the
        // zero-order hold is sampled on the step grid), and at least the longest
        // observation over `MAX_STEPS` (a run's step count, and its time, stay bounded).
        // Both observation times have ranges of their own (at most 60 s), so a run that
        // would need more steps has a step that is too small: the step is what is named
        // (issue 24, item 9, named `max_observation_s` for `dt_s = 1e-12`).
        const MAX_STEPS: f64 = 1e9;
        let longest_s = s.settling.max_observation_s.max(s.window_s);
        if s.dt_s > s.controller_period_s || longest_s / s.dt_s > MAX_STEPS {
            return Err(ImpactError::invalid(
                "simulation.dt_s",
                s.dt_s,
                &format!(
                    "a finite number in [{lo}, {hi}] s that divides simulation.controller_period_s into whole steps: at least max(simulation.settling.max_observation_s, simulation.window_s) / {steps} = {lo} s (at most {steps} integration steps), at most simulation.controller_period_s = {hi} s",
                    lo = hpea_fmt::rounded(longest_s / MAX_STEPS),
                    hi = hpea_fmt::short(s.controller_period_s),
                    steps = hpea_fmt::short(MAX_STEPS),
                ),
            ));
        }
        whole_multiple(
            "simulation.controller_period_s",
            s.controller_period_s,
            s.dt_s,
        )?;
        if s.window_s < s.dt_s {
            return Err(ImpactError::invalid(
                "simulation.window_s",
                s.window_s,
                &format!("at least simulation.dt_s = {} s", s.dt_s),
            ));
        }
        non_negative(
            "simulation.zero_velocity_band_m_per_s",
            s.zero_velocity_band_m_per_s,
        )?;

        positive(
            "contact.cover_stiffness_n_per_m",
            self.contact.cover_stiffness_n_per_m,
        )?;
        positive(
            "contact.body_stiffness_n_per_m",
            self.contact.body_stiffness_n_per_m,
        )?;
        match self.contact.damping {
            ContactDamping::None => {}
            ContactDamping::Linear {
                coefficient_n_s_per_m,
            } => non_negative(
                "contact.damping.coefficient_n_s_per_m",
                coefficient_n_s_per_m,
            )
            .map(drop)?,
            ContactDamping::HuntCrossley { alpha_s_per_m } => {
                non_negative("contact.damping.alpha_s_per_m", alpha_s_per_m).map(drop)?
            }
        }
        if let Some(m) = self.contact.body_mass_kg {
            positive("contact.body_mass_kg", m)?;
        }
        if let Some(t) = self.contact.cover_thickness_m {
            within("contact.cover_thickness_m", t, 0.0, 1.0)?;
        }
        if let Some(k) = self.contact.link_stiffness_n_per_m {
            // A link softer than its cover would make bottoming soften the contact.
            let k_c = self.contact.cover_stiffness_n_per_m;
            if !(k.is_finite() && k >= k_c) {
                return Err(ImpactError::invalid(
                    "contact.link_stiffness_n_per_m",
                    k,
                    &format!(
                        "a finite number >= contact.cover_stiffness_n_per_m = {} N/m: the link behind the cover is at least as stiff as the cover; leave it unset for a rigid link",
                        hpea_fmt::short(k_c)
                    ),
                ));
            }
        }
        if let Some(stop) = &self.stop {
            stop.validate()?;
        }
        non_negative("link.inertia_kg_m2", self.link.inertia_kg_m2)?;
        non_negative("payload.mass_kg", self.payload.mass_kg)?;
        non_negative("payload.distance_m", self.payload.distance_m)?;
        Ok(())
    }

    /// Checks `[electric]`.
    fn validate_electric(&self) -> Result<(), ImpactError> {
        let e = &self.electric;
        positive("electric.actuator_inertia_kg_m2", e.actuator_inertia_kg_m2)?;
        e.friction.validate("electric.friction")?;
        positive("electric.bandwidth_hz", e.bandwidth_hz)?;
        within("electric.damping_ratio", e.damping_ratio, 1e-3, 10.0)?;
        positive("electric.max_torque_nm", e.max_torque_nm)?;
        Ok(())
    }

    /// Checks `[pneumatic]` (the pneumatic actuator, and the hybrid's pneumatic half).
    fn validate_pneumatic(&self) -> Result<(), ImpactError> {
        let s = &self.simulation;
        let p = &self.pneumatic;
        positive("pneumatic.actuator_inertia_kg_m2", p.actuator_inertia_kg_m2)?;
        positive(
            "pneumatic.piston_equivalent_mass_kg",
            p.piston_equivalent_mass_kg,
        )?;
        p.friction.validate("pneumatic.friction")?;
        non_negative(
            "pneumatic.position_gain_nm_per_rad",
            p.position_gain_nm_per_rad,
        )?;
        non_negative(
            "pneumatic.derivative_gain_nm_s_per_rad",
            p.derivative_gain_nm_s_per_rad,
        )?;
        if !p.friction_compensation_torque_nm.is_finite() {
            return Err(ImpactError::invalid(
                "pneumatic.friction_compensation_torque_nm",
                p.friction_compensation_torque_nm,
                "a finite number",
            ));
        }
        // At most 10 s, as a stop's reaction time: the paper's delay is 5 ms (Table 2), and a
        // delay of 1e300 s is a whole multiple of any step, but not a step count (it
        // saturates, and the sums of step counts overflowed in the simulation: issue 24's
        // fuzz harness).
        within("pneumatic.force_delay_s", p.force_delay_s, 0.0, 10.0)?;
        whole_multiple("pneumatic.force_delay_s", p.force_delay_s, s.dt_s)?;
        if let Some(t) = p.max_torque_nm {
            positive("pneumatic.max_torque_nm", t)?;
        }
        let a = &p.air;
        positive(
            "pneumatic.air.table_stiffness_n_per_m",
            a.table_stiffness_n_per_m,
        )?;
        if let Some(k) = a.given_stiffness_n_per_m {
            positive("pneumatic.air.given_stiffness_n_per_m", k)?;
        } else if a.model == AirStiffnessModel::Given {
            return Err(ImpactError::invalid(
                "pneumatic.air.given_stiffness_n_per_m",
                "unset",
                "a finite number > 0 when pneumatic.air.model = \"given\"",
            ));
        }
        positive("pneumatic.air.chamber_area_m2", a.chamber_area_m2)?;
        positive("pneumatic.air.pinion_radius_m", a.pinion_radius_m)?;
        positive(
            "pneumatic.air.cg1_volume_at_zero_m3",
            a.cg1_volume_at_zero_m3,
        )?;
        positive(
            "pneumatic.air.cg2_volume_at_zero_m3",
            a.cg2_volume_at_zero_m3,
        )?;
        positive(
            "pneumatic.air.atmospheric_pressure_pa",
            a.atmospheric_pressure_pa,
        )?;
        positive("pneumatic.air.supply_pressure_pa", a.supply_pressure_pa)?;
        if a.supply_pressure_pa <= a.atmospheric_pressure_pa {
            return Err(ImpactError::invalid(
                "pneumatic.air.supply_pressure_pa",
                a.supply_pressure_pa,
                &format!(
                    "above pneumatic.air.atmospheric_pressure_pa = {} Pa (absolute)",
                    a.atmospheric_pressure_pa
                ),
            ));
        }
        within(
            "pneumatic.air.arm_angle_deg",
            a.arm_angle_deg,
            -360.0,
            360.0,
        )?;
        within(
            "pneumatic.air.polytropic_index",
            a.polytropic_index,
            1.0,
            1.67,
        )?;
        let (v1, v2) = crate::air::chamber_volumes_m3(a);
        if v1 <= 0.0 || v2 <= 0.0 {
            return Err(ImpactError::invalid(
                "pneumatic.air.arm_angle_deg",
                a.arm_angle_deg,
                &format!(
                    "an angle at which both chamber volumes of eq. 7 are positive (here V1 = {v1:.3e} m^3, V2 = {v2:.3e} m^3)"
                ),
            ));
        }
        Ok(())
    }

    /// Checks `[hybrid]` (the hybrid's motor).
    fn validate_hybrid(&self) -> Result<(), ImpactError> {
        let h = &self.hybrid;
        non_negative(
            "hybrid.motor_position_gain_nm_per_rad",
            h.motor_position_gain_nm_per_rad,
        )?;
        non_negative(
            "hybrid.motor_derivative_gain_nm_s_per_rad",
            h.motor_derivative_gain_nm_s_per_rad,
        )?;
        positive("hybrid.motor_peak_torque_nm", h.motor_peak_torque_nm)?;
        Ok(())
    }
}

/// `value` must be a whole multiple of `step` (to 1e-6 of a step).
fn whole_multiple(field: &str, value: f64, step: f64) -> Result<(), ImpactError> {
    let ratio = value / step;
    if (ratio - ratio.round()).abs() > 1e-6 {
        return Err(ImpactError::invalid(
            field,
            value,
            &format!("a whole multiple of simulation.dt_s = {step} s"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod stop_tests {
    use super::*;

    /// The friction fields' names are written out only for an error (`format_args!`):
    /// each bad value names its own field under its actuator.
    #[test]
    fn a_bad_friction_value_names_its_actuator_and_field() {
        type Set = fn(&mut FrictionParams);
        let cases: [(&str, Set); 3] = [
            ("kinetic_torque_nm", |f| f.kinetic_torque_nm = -1.0),
            ("static_torque_nm", |f| f.static_torque_nm = f64::NAN),
            ("viscous_nm_s_per_rad", |f| {
                f.viscous_nm_s_per_rad = f64::NEG_INFINITY
            }),
        ];
        type Friction = fn(&mut ImpactParams) -> &mut FrictionParams;
        let actuators: [(&str, Friction); 2] = [
            ("electric", |p| &mut p.electric.friction),
            ("pneumatic", |p| &mut p.pneumatic.friction),
        ];
        for ((field, set), (actuator, friction)) in cases
            .into_iter()
            .flat_map(|c| actuators.into_iter().map(move |a| (c, a)))
        {
            let mut p = ImpactParams::paper();
            set(friction(&mut p));
            let e = p.validate().unwrap_err().to_string();
            assert!(
                e.starts_with(&format!(
                    "invalid value for `{actuator}.friction.{field}`: "
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn a_stop_without_a_detector_or_with_two_is_rejected() {
        let none = ProtectiveStopParams {
            threshold_n: None,
            ..ProtectiveStopParams::force(20.0)
        };
        assert_eq!(none.detector(), None);
        assert!(
            !none.fires(1e9, 1e9),
            "a stop without a detector never fires"
        );
        let e = none.validate().unwrap_err().to_string();
        assert!(e.contains("`stop`") && e.contains("no detector"), "{e}");
        let mut both = ProtectiveStopParams::force(50.0);
        both.position_error_threshold_m = Some(0.01);
        let e = both.validate().unwrap_err().to_string();
        assert!(e.contains("two detectors"), "{e}");
        let mut p = ImpactParams::paper();
        p.stop = Some(none);
        assert!(p.validate().is_err());
    }

    #[test]
    fn the_momentum_observer_is_a_third_detector_and_the_default_of_a_category() {
        let o = ProtectiveStopParams::momentum_observer(2.0);
        assert_eq!(o.validate(), Ok(Detector::MomentumObserver));
        assert!(o.observer_fires(-2.0) && !o.observer_fires(1.99));
        assert!(
            !o.fires(1e9, 1e9),
            "the observer ignores force and position error"
        );
        let mut two = ProtectiveStopParams::force(10.0);
        two.observer_threshold_nm = Some(1.0);
        assert!(two
            .validate()
            .unwrap_err()
            .to_string()
            .contains("two detectors"));
        // A category alone: the observer at its default threshold, never the force sensor.
        let c = ProtectiveStopParams::with_category(StopCategory::One);
        assert_eq!(c.validate(), Ok(Detector::MomentumObserver));
        assert_eq!(
            c.effective_observer_threshold_nm(),
            Some(DEFAULT_OBSERVER_THRESHOLD_NM)
        );
        let mut bad = o.clone();
        bad.observer_gain_per_s = 0.0;
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("stop.observer_gain_per_s"));
        assert!(StopCategory::try_from(3).unwrap_err().contains("0, 1, 2"));
        assert_eq!(StopCategory::try_from(2), Ok(StopCategory::Two));
        assert_eq!(u8::from(StopCategory::One), 1);
    }

    #[test]
    fn the_stated_detector_is_the_one_that_fires() {
        let f = ProtectiveStopParams::force(50.0);
        assert_eq!(f.validate(), Ok(Detector::Force));
        assert!(f.fires(50.0, 0.0) && !f.fires(49.9, 1.0));
        let e = ProtectiveStopParams::position_error(0.01);
        assert_eq!(e.validate(), Ok(Detector::PositionError));
        assert!(e.fires(0.0, -0.01) && !e.fires(1e6, 0.009));
        assert_eq!(e.reaction_time_s, DEFAULT_REACTION_TIME_S);
    }
}
