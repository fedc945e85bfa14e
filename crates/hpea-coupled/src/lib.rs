//! Constrained head impacts driven by the full HPEA plant and control loop.
//!
//! The paper's pneumatic and hybrid impact models (section VII, eqs. 36-44) replace the whole
//! pneumatic actuator by a linear spring `K_air` and a pure delay `t_d`. Here the arm of the
//! full plant (`hpea-plant`: chambers, valves, sensors, motor) under the paper's controller
//! (`hpea-control`: pressure loops, position controllers) runs into the constrained head:
//!
//! * the head sits at `impact_angle_deg` (90 deg, where the paper computes `K_air`) at the
//!   contact distance `d_i`; the cover and skull springs in series act on the link through
//!   the shared contact law (`hpea-contact`), as a joint torque `-F_i d_i`;
//! * the desired trajectory accelerates smoothly to `omega_0 = v / d_i` and then moves at
//!   constant speed into the head; the controller does not know the head is there; the run
//!   reaches steady state before contact (`approach_s` at constant speed);
//! * `t = 0` is the start of the controller sample in which the cover first touches;
//! * the electric actuator in this mode is the motor + harmonic drive of Table 1 under the
//!   eq. 32 controller: a rigid transmission, so its "full" model is exactly the lumped model
//!   of `hpea-impact` (inertia, friction, sampling and saturation included) and is run as
//!   such.
//!
//! [`identify_air`] estimates the effective air stiffness at the contact point (a
//! small-displacement locked-valve test and the linearisation of eq. 6 at the same state)
//! and the effective pneumatic force delay (the delivered torque's response to a step in
//! desired torque), to be set beside the paper's 490 N/m and 5 ms.

#![warn(missing_docs)]

pub mod robustness;

use hpea_contact::ContactModel;
use hpea_control::trajectory::Setpoint;
use std::collections::{BTreeMap, HashMap};
use std::sync::Mutex;

use hpea_control::{
    ControlError, Controller, ControllerParams, IdentificationParams, MomentumObserver, ValveModels,
};
use hpea_impact::{
    simulate, Actuator, AfterStop, ContactPointModel, ImpactError, ImpactParams, ImpactResult,
    Observation, RunOptions, SettledBy, Settling, SimulationError, Simulator, StopCategory, Trace,
};
use hpea_plant::{Inputs, JointContact, Plant, PlantError, PlantParams};
use serde::{Deserialize, Serialize};

/// Why a full-model run failed.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum CoupledError {
    /// A parameter of this crate is out of range.
    #[error(transparent)]
    InvalidParameter(#[from] hpea_fmt::InvalidParameter),
    /// The impact parameters.
    #[error(transparent)]
    Impact(#[from] ImpactError),
    /// The controller or the valve identification.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The plant.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The arm never reached the head.
    #[error("the arm did not reach the head within {0} s of run-up (tracking lost?)")]
    NoContact(f64),
    /// [`FullModel`] was asked for a payload whose valve models it has not identified.
    #[error("no valve models for this payload")]
    NoValveModels {
        /// The payload asked for.
        payload_kg: f64,
    },
}

fn invalid(field: &str, value: f64, allowed: &str) -> CoupledError {
    hpea_fmt::InvalidParameter::new(field, value, allowed).into()
}

/// Parameters of the full-model impact (`[full]` in a scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FullImpactParams {
    /// Link angle at which the cover touches the head (90 deg, as section VII assumes).
    pub impact_angle_deg: f64,
    /// Hold at the start angle before the approach (0.5 s).
    pub settle_s: f64,
    /// Smooth acceleration to the approach speed (0.3 s).
    pub accel_s: f64,
    /// Time at constant speed before the cover reaches the head (1 s).
    pub approach_s: f64,
}

impl Default for FullImpactParams {
    fn default() -> Self {
        FullImpactParams {
            impact_angle_deg: 90.0,
            settle_s: 0.5,
            accel_s: 0.3,
            approach_s: 1.0,
        }
    }
}

impl FullImpactParams {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), CoupledError> {
        for (f, v, lo, hi) in [
            ("full.impact_angle_deg", self.impact_angle_deg, -90.0, 270.0),
            ("full.settle_s", self.settle_s, 0.0, 60.0),
            ("full.accel_s", self.accel_s, 1e-3, 60.0),
            ("full.approach_s", self.approach_s, 0.0, 60.0),
        ] {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(invalid(f, v, &format!("a number in [{lo}, {hi}]")));
            }
        }
        Ok(())
    }
}

/// The desired approach: rest at `theta0`, a smooth speed-up over `accel_s` (velocity
/// `omega0 (s - sin(2 pi s)/(2 pi))`, `s = t/accel_s`), then constant `omega0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Approach {
    /// Start angle.
    pub theta0_rad: f64,
    /// Approach speed.
    pub omega0_rad_per_s: f64,
    /// Acceleration time.
    pub accel_s: f64,
}

impl Approach {
    /// The desired setpoint at `t_s` (`t < 0`: at rest at `theta0`).
    pub fn at(&self, t_s: f64) -> Setpoint {
        let (w, ta) = (self.omega0_rad_per_s, self.accel_s);
        if t_s <= 0.0 {
            return Setpoint::at_rest(self.theta0_rad);
        }
        let tau = std::f64::consts::TAU;
        if t_s < ta {
            let s = t_s / ta;
            Setpoint {
                angle_rad: self.theta0_rad
                    + w * ta * (0.5 * s * s + ((tau * s).cos() - 1.0) / (tau * tau)),
                velocity_rad_per_s: w * (s - (tau * s).sin() / tau),
                acceleration_rad_per_s2: w / ta * (1.0 - (tau * s).cos()),
            }
        } else {
            Setpoint {
                angle_rad: self.theta0_rad + w * (0.5 * ta + (t_s - ta)),
                velocity_rad_per_s: w,
                acceleration_rad_per_s2: 0.0,
            }
        }
    }
}

/// A full-model impact result: the common impact summary plus what the full model adds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullImpactResult {
    /// The summary, in the same form as the lumped model's. `model` holds the lumped
    /// contact-point quantities for reference; `air_stiffness_n_per_m` is `None` (there is
    /// no linear spring in the full model).
    pub result: ImpactResult,
    /// Speed of the contact point when the cover touched, `d_i theta'`.
    pub measured_approach_speed_m_per_s: f64,
    /// Contact-point quantities of the air: the locked-valve stiffness at the impact state.
    pub effective_air_stiffness_n_per_m: Option<f64>,
    /// With a venting stop (category 0 or 1, or `after = "vent"`): the time from the
    /// start of venting until the pneumatic torque has fallen to 5 % of its value then,
    /// set by the exhaust valves' flow (ISO 6358); `None` if it did not within the
    /// observation, or nothing vented.
    pub vent_time_s: Option<f64>,
    /// With a momentum-observer stop: the observer's estimate and the true contact torque at
    /// every controller sample from contact onset.
    #[serde(skip)]
    pub observer_trace: Option<ObserverTrace>,
}

/// The momentum observer against the truth, one row per controller sample (the type both
/// impact models share).
pub use hpea_impact::ObserverTrace;

/// The plant parameters for the impact: the scenario's HPEA plant with the impact's payload.
pub fn impact_plant(impact: &ImpactParams, plant: &PlantParams) -> PlantParams {
    let mut p = plant.clone();
    p.mechanics.payload_mass_kg = impact.payload.mass_kg;
    p.mechanics.payload_distance_m = impact.payload.distance_m;
    p
}

/// The controller parameters for the impact: motor on for the hybrid, off for pneumatic
/// only, and the payload model equal to the plant's (the payload is known; no estimator)
/// unless the controller's model (`controller.model.base_inertia_kg_m2`,
/// `controller.model.payload_mass_kg`) states other nominal values.
pub fn impact_controller(
    controller: &ControllerParams,
    plant: &PlantParams,
    actuator: Actuator,
) -> ControllerParams {
    let mut c = controller.clone();
    let nominal = c.model.applied_to(plant);
    c.motor_enabled = actuator == Actuator::Hybrid;
    c.nominal_inertia_kg_m2 = nominal.total_inertia_kg_m2();
    c.nominal_payload_mass_kg = nominal.mechanics.payload_mass_kg;
    c.nominal_payload_distance_m = nominal.mechanics.payload_distance_m;
    c
}

/// The plant and controller at contact onset, ready to run the impact window.
#[derive(Debug, Clone)]
pub struct PreparedImpact {
    plant: Plant,
    controller: Controller,
    approach: Approach,
    onset_s: f64,
    measured_speed_m_per_s: f64,
    contact: JointContact,
    impact_angle_rad: f64,
    actuator: Actuator,
    params: ImpactParams,
    observer: Option<MomentumObserver>,
    motor_torque_nm: f64,
}

/// The momentum observer of a stop that asks for one (`stop.observer_threshold_nm`).
fn observer_for(
    impact: &ImpactParams,
    ctrl: &Controller,
    plant: &PlantParams,
) -> Option<MomentumObserver> {
    observer_gain_per_s(impact).map(|gain| MomentumObserver::new(gain, ctrl, plant))
}

/// The gain of the momentum observer the stop asks for, if it asks for one.
fn observer_gain_per_s(impact: &ImpactParams) -> Option<f64> {
    impact
        .stop
        .as_ref()
        .filter(|s| s.effective_observer_threshold_nm().is_some())
        .map(|s| s.observer_gain_per_s)
}

/// Runs the approach of the full model up to contact onset.
pub fn prepare(
    impact: &ImpactParams,
    plant_params: &PlantParams,
    controller: &ControllerParams,
    full: &FullImpactParams,
    valves: &ValveModels,
    actuator: Actuator,
) -> Result<PreparedImpact, CoupledError> {
    let (ctx, mut start) =
        approach_setup(impact, plant_params, controller, full, valves, actuator)?;
    start.plant.set_contact(Some(ctx.contact));
    match approach_loop(&ctx, start, false)? {
        Approached::Onset(p) => Ok(*p),
        Approached::Touch(_) => unreachable!("the loop with the contact in place ends at onset"),
        Approached::Ended => ctx.at_rest_or_no_contact(valves),
    }
}

/// What the approach of one impact is run with (from [`approach_setup`]).
struct ApproachContext<'a> {
    impact: &'a ImpactParams,
    plant_params: PlantParams,
    ctrl_params: ControllerParams,
    full: &'a FullImpactParams,
    actuator: Actuator,
    approach: Approach,
    contact: JointContact,
    theta_c: f64,
    d_i: f64,
    v: f64,
    period: f64,
    steps: usize,
    settle_n: i64,
    max_n: i64,
    max_t: f64,
}

/// The approach's state at the start of a controller sample: the loop resumes from here.
#[derive(Debug, Clone)]
struct ApproachState {
    plant: Plant,
    ctrl: Controller,
    observer: Option<MomentumObserver>,
    tau_m: f64,
    /// The sample's index, counted from the start of the settling hold.
    k: i64,
}

/// How an approach loop ended.
enum Approached {
    /// Contact began in a sample (the loop with the contact in place).
    Onset(Box<PreparedImpact>),
    /// Without the contact: the state at the start of the first sample in which the cover
    /// could touch the head (some step starts beyond the surface angle, or the sample ends
    /// at or beyond it). Before it, no step saw a contact force whatever the contact law.
    Touch(Box<ApproachState>),
    /// The loop ran out (zero speed at `t = 0`, or no contact within the time allowed).
    Ended,
}

/// The checks of [`prepare`] and the approach's start: the plant at rest at the start
/// angle (no contact yet), the controller and the observer.
fn approach_setup<'a>(
    impact: &'a ImpactParams,
    plant_params: &PlantParams,
    controller: &ControllerParams,
    full: &'a FullImpactParams,
    valves: &ValveModels,
    actuator: Actuator,
) -> Result<(ApproachContext<'a>, ApproachState), CoupledError> {
    impact.validate_for(actuator)?;
    full.validate()?;
    if actuator == Actuator::Electric {
        return Err(invalid(
            "actuator",
            f64::NAN,
            "pneumatic or hybrid (the electric actuator's full model is the lumped one)",
        ));
    }
    let plant_params = impact_plant(impact, plant_params);
    let ctrl_params = impact_controller(controller, &plant_params, actuator);
    let d_i = impact.simulation.contact_distance_m;
    let v = impact.simulation.speed_m_per_s;
    let omega0 = v / d_i;
    let theta_c = full.impact_angle_deg.to_radians();
    let travel = omega0 * (0.5 * full.accel_s + full.approach_s);
    let theta0 = theta_c - travel;
    let (lo, hi) = plant_params.cylinders.angle_limits_rad();
    if theta0 < lo || theta_c > hi {
        return Err(invalid(
            "full.approach_s",
            full.approach_s,
            &format!(
                "an approach that starts within the stroke (start {:.1} deg, limit {:.1} deg)",
                theta0.to_degrees(),
                lo.to_degrees()
            ),
        ));
    }
    let plant = Plant::at_rest(&plant_params, theta0)?;
    let contact = JointContact {
        surface_angle_rad: theta_c,
        distance_m: d_i,
        model: impact.contact.model(),
    };
    let ctrl = Controller::new(&ctrl_params, &plant_params, valves.clone().into_array())?;
    let period = ctrl_params.period_s;
    let steps = (period / plant_params.integration.dt_s).round() as usize;
    let approach = Approach {
        theta0_rad: theta0,
        omega0_rad_per_s: omega0,
        accel_s: full.accel_s,
    };
    // Settle, then approach until the cover touches.
    let settle_n = (full.settle_s / period).round() as i64;
    let max_t = full.accel_s + 3.0 * full.approach_s + 1.0;
    let max_n = ((max_t + full.settle_s) / period).round() as i64;
    // The momentum observer runs from the start, so its transient is over at contact.
    let observer = observer_for(impact, &ctrl, &plant_params);
    let start = ApproachState {
        plant,
        ctrl,
        observer,
        tau_m: 0.0,
        k: 0,
    };
    let ctx = ApproachContext {
        impact,
        plant_params,
        ctrl_params,
        full,
        actuator,
        approach,
        contact,
        theta_c,
        d_i,
        v,
        period,
        steps,
        settle_n,
        max_n,
        max_t,
    };
    Ok((ctx, start))
}

/// The approach from `s` on, one controller sample at a time. With the contact in the
/// plant (`until_touch` false) it ends at contact onset; without it (`until_touch` true),
/// at the start of the first sample in which a contact could act ([`Approached::Touch`]).
fn approach_loop(
    ctx: &ApproachContext,
    mut s: ApproachState,
    until_touch: bool,
) -> Result<Approached, CoupledError> {
    let (v, theta_c, period) = (ctx.v, ctx.theta_c, ctx.period);
    while s.k < ctx.max_n {
        let at_start = until_touch.then(|| s.clone());
        let ApproachState {
            plant,
            ctrl,
            observer,
            tau_m,
            k,
        } = &mut s;
        let t = (*k - ctx.settle_n) as f64 * period;
        let sp = ctx.approach.at(t);
        let sensed = plant.sense();
        let before_observer = (observer.clone(), *tau_m);
        if let Some(o) = observer.as_mut() {
            o.update(&sensed, *tau_m);
        }
        let cmd = ctrl.update(&sp, &sensed);
        *tau_m = cmd.desired_motor_torque_nm;
        if let Some(at_start) = at_start {
            plant.set_inputs(cmd.inputs());
            // A sample that failed (a non-finite state) may have touched the head too: the
            // run with its contact in place repeats it and says what happened.
            let touched = plant
                .advance_watching_angle(ctx.steps)
                .map_or(true, |largest| {
                    largest > theta_c || (v > 0.0 && plant.state().theta_rad >= theta_c)
                });
            if touched {
                return Ok(Approached::Touch(Box::new(at_start)));
            }
        } else {
            let before = plant.clone();
            let before_ctrl = ctrl.clone();
            plant.set_inputs(cmd.inputs());
            plant.advance(ctx.steps)?;
            if v > 0.0 && plant.state().theta_rad >= theta_c {
                // Contact began in this sample: restart the window from its start.
                return Ok(Approached::Onset(Box::new(PreparedImpact {
                    measured_speed_m_per_s: ctx.d_i * before.state().omega_rad_per_s,
                    plant: before,
                    controller: before_ctrl,
                    approach: ctx.approach,
                    onset_s: t,
                    contact: ctx.contact,
                    impact_angle_rad: theta_c,
                    actuator: ctx.actuator,
                    params: ctx.impact.clone(),
                    observer: before_observer.0,
                    motor_torque_nm: before_observer.1,
                })));
            }
        }
        *k += 1;
        if v == 0.0 && t >= 0.0 {
            break;
        }
    }
    Ok(Approached::Ended)
}

impl ApproachContext<'_> {
    /// The end of an approach that ran out: at zero speed the arm rests with the cover just
    /// touching the head; otherwise the cover never reached it.
    fn at_rest_or_no_contact(&self, valves: &ValveModels) -> Result<PreparedImpact, CoupledError> {
        if self.v != 0.0 {
            return Err(CoupledError::NoContact(self.max_t));
        }
        let theta_c = self.theta_c;
        let mut p = Plant::at_rest(&self.plant_params, theta_c)?;
        p.set_contact(Some(self.contact));
        let c = Controller::new(
            &self.ctrl_params,
            &self.plant_params,
            valves.clone().into_array(),
        )?;
        let observer = observer_for(self.impact, &c, &self.plant_params);
        Ok(PreparedImpact {
            observer,
            motor_torque_nm: 0.0,
            plant: p,
            controller: c,
            approach: Approach {
                theta0_rad: theta_c,
                omega0_rad_per_s: 0.0,
                accel_s: self.full.accel_s,
            },
            onset_s: 0.0,
            measured_speed_m_per_s: 0.0,
            contact: self.contact,
            impact_angle_rad: theta_c,
            actuator: self.actuator,
            params: self.impact.clone(),
        })
    }
}

/// One controller sample as the full model's settling test saw it.
#[derive(Debug, Clone, Copy)]
struct HoldSample {
    /// The drive could not push harder (set point fixed, drive off or locked, or the demand
    /// saturated in the pushing direction).
    drive_fixed: bool,
    /// The arm's speed at the contact point.
    speed_m_per_s: f64,
    /// The least and largest contact force over the sample's plant steps.
    min_force_n: f64,
    max_force_n: f64,
    /// The force band at the sample (`SettlingParams::band_n` of the peak so far).
    band_n: f64,
}

/// Why a full-model run did not settle, from the last hold time (`hold_s`) of the
/// observation: which part of the band-and-hold test failed, with the numbers, and, with
/// pressure-sensor noise, that the noise keeps the drive moving. The test itself is not
/// changed by this: it only says what it saw.
fn unsettled_why(
    watch: &[HoldSample],
    cfg: &hpea_impact::SettlingParams,
    period_s: f64,
    pressure_noise_pa: f64,
) -> String {
    let n = ((cfg.hold_s / period_s).round() as usize).clamp(1, watch.len().max(1));
    let Some(last) = watch.get(watch.len().saturating_sub(n)..) else {
        return "nothing was observed".into();
    };
    if last.is_empty() {
        return "nothing was observed".into();
    }
    let fixed = last.iter().filter(|w| w.drive_fixed).count();
    let (lo, hi) = last
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| {
            (a.min(w.min_force_n), b.max(w.max_force_n))
        });
    let fastest = last.iter().map(|w| w.speed_m_per_s).fold(0.0, f64::max);
    let band = last.last().map_or(cfg.force_band_n, |w| w.band_n);
    let hold = cfg.hold_s;
    let mut parts = Vec::new();
    if fixed < last.len() {
        parts.push(format!(
            "the drive could still push harder at {} of the {} samples (the set point moved with the demand below its limits)",
            last.len() - fixed,
            last.len()
        ));
    }
    if hi - lo > band {
        parts.push(format!(
            "the force ranged {lo:.2}-{hi:.2} N, by {:.2} N, more than the {band:.2} N band (simulation.settling.force_band_n, force_band_fraction)",
            hi - lo
        ));
    }
    if fastest > cfg.velocity_band_m_per_s {
        parts.push(format!(
            "the arm moved at up to {:.2} mm/s, above the {:.2} mm/s band (simulation.settling.velocity_band_m_per_s)",
            1e3 * fastest,
            1e3 * cfg.velocity_band_m_per_s
        ));
    }
    if parts.is_empty() {
        parts.push(format!(
            "the force ranged {lo:.2}-{hi:.2} N with the drive fixed, but no hold of {hold} s in a row stayed within the {band:.2} N band"
        ));
    }
    let mut text = format!(
        "over the last {hold} s (simulation.settling.hold_s) {}",
        parts.join("; ")
    );
    if pressure_noise_pa > 0.0 && fixed == last.len() {
        text.push_str(&format!(
            "; the drive was saturated throughout, so what moved it is the pressure-sensor noise ({pressure_noise_pa:.0} Pa, 1 sigma) that the pressure loop follows"
        ));
    } else if pressure_noise_pa > 0.0 {
        text.push_str(&format!(
            "; the pressure sensors are noisy ({pressure_noise_pa:.0} Pa, 1 sigma)"
        ));
    }
    text
}

impl PreparedImpact {
    /// Measured speed of the contact point at onset.
    pub fn measured_speed_m_per_s(&self) -> f64 {
        self.measured_speed_m_per_s
    }

    /// Runs the impact from contact onset, observed as `simulation.observation` says (until
    /// settled, or the fixed `simulation.window_s`), with the
    /// protective stop of the impact parameters if any.
    pub fn run(&self, options: RunOptions) -> Result<FullImpactResult, CoupledError> {
        let p = &self.params;
        let sim = &p.simulation;
        let mut plant = self.plant.clone();
        let mut ctrl = self.controller.clone();
        let period = ctrl.params().period_s;
        let dt = plant.params().integration.dt_s;
        let steps = (period / dt).round() as usize;
        let observe_s = match sim.observation {
            Observation::Settled => sim.settling.max_observation_s,
            Observation::Window => sim.window_s,
        };
        let mut n_samples = ((observe_s / period) - 1e-9).ceil().max(1.0) as usize;
        // Settling (hpea_impact::settle, the band-and-hold test): the full plant has no
        // energy bound, so a run settles when the contact force stayed within the band and
        // the arm within the velocity band for the hold time, and the drive could not push
        // harder at any sample of the hold (`drive_fixed`): the set point fixed (after a
        // stop), the drive off or locked, or the demand saturated in the pushing direction
        // (pressures at supply and atmosphere and, for the hybrid, the motor at its peak
        // torque) while the set point moves on into the contact, so that the demand can only
        // grow. A force that is still creeping up under a moving, unsaturated set point is
        // never settled, however slowly it rises.
        //
        // "Saturated" is the controller's own limit: the desired pressures are clamped to the
        // supply and atmospheric pressures of the controller's model and the motor torque to
        // its model's peak (`controller.model`, the nominal machine), which differ from the
        // plant's true values when the model does not match the plant (the Monte Carlo's
        // drawn supply pressure). Compared with the true supply instead, a demand clamped at
        // a nominal supply below the true one never counted as saturated, and such runs never
        // settled.
        let cfg = &sim.settling;
        let model = ctrl.params().model.applied_to(plant.params());
        let supply = model.air.supply();
        let pressure_tol_pa = 1e-9 * supply.supply_pressure_pa;
        let motor_peak_nm = model.motor.peak_torque_nm;
        let motor_enabled = ctrl.params().motor_enabled;
        let pushes_forward = self.approach.omega0_rad_per_s > 0.0;
        let mut drive_fixed = false;
        let mut candidate: Option<usize> = None;
        let (mut run_min, mut run_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut settled_at: Option<f64> = None;
        let mut unbounded: Option<String> = None;
        // Per sample while not settled: what the settling test saw (the reason of a run
        // that does not settle names the part of the test that failed).
        let mut watch: Vec<HoldSample> = Vec::new();
        let d_i = self.contact.distance_m;
        let theta_c = self.impact_angle_rad;
        let stop = p.stop.as_ref();
        // Every step is recorded; decimated to `max_trace_rows` at the end (keeping the peak).
        let mut trace = options.record_trace.then(Trace::default);
        let (mut peak, mut t_peak, mut first_peak, mut t_first_peak) = (0.0_f64, 0.0, 0.0_f64, 0.0);
        let (mut in_contact, mut contact_made, mut contacts) = (false, false, 0_u32);
        let mut lost: Option<f64> = None;
        let mut detection: Option<f64> = None;
        let mut stop_at: Option<f64> = None;
        let mut frozen: Option<(f64, AfterStop)> = None;
        let mut observer = self.observer.clone();
        let mut tau_m = self.motor_torque_nm;
        let mut observer_trace = observer.as_ref().map(|_| ObserverTrace::default());
        let mut torque_sum = 0.0_f64;
        let category = stop.and_then(|s| s.category);
        let decel = stop.map_or(1.0, |s| s.deceleration_rad_per_s2);
        // (time, desired angle, desired velocity) when the stop took effect.
        let mut stop_motion: Option<(f64, f64, f64)> = None;
        let mut theta_d_rate = self.approach.at(self.onset_s).velocity_rad_per_s;
        // (time venting began, pneumatic torque then) and the vent time.
        let mut venting: Option<(f64, f64)> = None;
        let mut vent_time: Option<f64> = None;
        let mut peak_after = 0.0_f64;
        let mut saturated = false;
        let mut theta_d = self.approach.at(self.onset_s).angle_rad;
        let mut x_prev = d_i * (plant.state().theta_rad - theta_c);
        if let Some(tr) = trace.as_mut() {
            let (st, out) = (plant.state(), plant.outputs());
            tr.time_s.push(0.0);
            tr.desired_position_m.push(d_i * (theta_d - theta_c));
            tr.arm_position_m.push(x_prev);
            tr.arm_velocity_m_per_s.push(d_i * st.omega_rad_per_s);
            tr.impact_force_n.push(out.contact_force_n);
            tr.actuator_force_n.push(out.pneumatic_torque_nm / d_i);
            tr.motor_force_n.push(out.motor_torque_nm / d_i);
            tr.friction_force_n.push(out.friction_torque_nm / d_i);
        }
        let mut k = 0;
        while k < n_samples {
            let t = k as f64 * period;
            let f_now = plant.outputs().contact_force_n;
            if settled_at.is_none() {
                let x = d_i * (plant.state().theta_rad - theta_c);
                let v = d_i * plant.state().omega_rad_per_s;
                if x.abs() > cfg.max_excursion_m {
                    unbounded = Some(format!(
                        "the response grows without bound (unstable): at {t:.3} s the arm is {x:.3} m from the contact surface, beyond simulation.settling.max_excursion_m = {} m",
                        cfg.max_excursion_m
                    ));
                    n_samples = k;
                    break;
                }
                let band = cfg.band_n(peak);
                watch.push(HoldSample {
                    drive_fixed,
                    speed_m_per_s: v.abs(),
                    min_force_n: f_now,
                    max_force_n: f_now,
                    band_n: band,
                });
                let at_rest = drive_fixed && v.abs() <= cfg.velocity_band_m_per_s;
                let holds = at_rest && run_max - run_min <= band;
                match candidate {
                    Some(since) if holds => {
                        if (k - since) as f64 * period >= cfg.hold_s - 0.5 * dt {
                            settled_at = Some(t);
                            if sim.observation == Observation::Settled {
                                n_samples = k;
                                break;
                            }
                        }
                    }
                    _ => {
                        candidate = at_rest.then_some(k);
                        run_min = f_now;
                        run_max = f_now;
                    }
                }
            }
            // What the sensors read at this sample (a copy: the plant's own reading below
            // draws the same noise).
            let sensed_now = (observer.is_some() || (stop.is_some() && detection.is_none()))
                .then(|| plant.clone().sense());
            let estimate = match (observer.as_mut(), sensed_now.as_ref()) {
                (Some(o), Some(sn)) => Some(o.update(sn, tau_m)),
                _ => None,
            };
            if let (Some(tr), Some(r)) = (observer_trace.as_mut(), estimate) {
                tr.time_s.push(t);
                tr.estimate_nm.push(r);
                tr.contact_torque_nm.push(if k == 0 {
                    0.0
                } else {
                    torque_sum / steps as f64
                });
            }
            torque_sum = 0.0;
            if let (Some(s), None, Some(sn)) = (stop, detection, sensed_now.as_ref()) {
                // The position error the controller sees: sensed angle against the
                // desired one, at the contact point.
                let sensed = sn.theta_rad;
                if s.fires(f_now, d_i * (sensed - theta_d))
                    || estimate.is_some_and(|r| s.observer_fires(r))
                {
                    detection = Some(t);
                    let samples = (s.reaction_time_s / period - 1e-9).ceil().max(0.0);
                    stop_at = Some(t + samples * period);
                }
            }
            if frozen.is_none() && stop_at.is_some_and(|ts| t >= ts - 1e-12) {
                // A stop category states its final reaction: 0 and 1 remove power (vent,
                // or lock the chambers with `after = "hold"`), 2 keeps it.
                let after = stop.map_or(AfterStop::Track, |s| s.final_reaction());
                frozen = Some((theta_d, after));
                stop_motion = Some((t, theta_d, theta_d_rate));
                peak_after = f_now;
            }
            // Categories 1 and 2: the desired motion decelerates to rest first; at rest,
            // category 2 holds the rest angle (track), category 1 removes power.
            let decel_sp = match (category, stop_motion) {
                (Some(StopCategory::One | StopCategory::Two), Some((t0, th0, w0))) => {
                    let tau = t - t0;
                    let t_rest = w0.abs() / decel;
                    let a = -decel * w0.signum();
                    if tau < t_rest {
                        Some(Setpoint {
                            angle_rad: th0 + w0 * tau + 0.5 * a * tau * tau,
                            velocity_rad_per_s: w0 + a * tau,
                            acceleration_rad_per_s2: a,
                        })
                    } else {
                        if let Some((th, _)) = frozen.as_mut() {
                            *th = th0 + w0 * t_rest + 0.5 * a * t_rest * t_rest;
                        }
                        None
                    }
                }
                _ => None,
            };

            let (inputs, motor_nm) = match (frozen, decel_sp) {
                (Some(_), Some(sp)) => {
                    // Decelerating to rest (stop categories 1 and 2): the set point moves.
                    drive_fixed = false;
                    theta_d = sp.angle_rad;
                    let cmd = ctrl.update(&sp, &plant.sense());
                    (cmd.inputs(), cmd.desired_motor_torque_nm)
                }
                (None, _) => {
                    let sp = self.approach.at(self.onset_s + t);
                    theta_d = sp.angle_rad;
                    theta_d_rate = sp.velocity_rad_per_s;
                    let cmd = ctrl.update(&sp, &plant.sense());
                    saturated |= cmd.desired_motor_torque_nm.abs() >= motor_peak_nm - 1e-12;
                    let pneumatic_saturated = cmd.desired_p1_pa
                        >= supply.supply_pressure_pa - pressure_tol_pa
                        && cmd.desired_p2_pa <= supply.atmospheric_pressure_pa + pressure_tol_pa;
                    let motor_saturated =
                        !motor_enabled || cmd.desired_motor_torque_nm >= motor_peak_nm - 1e-12;
                    drive_fixed = pushes_forward && pneumatic_saturated && motor_saturated;
                    (cmd.inputs(), cmd.desired_motor_torque_nm)
                }
                (Some((th, AfterStop::Track)), None) => {
                    drive_fixed = true;
                    let cmd = ctrl.update(&Setpoint::at_rest(th), &plant.sense());
                    (cmd.inputs(), cmd.desired_motor_torque_nm)
                }
                (Some((_, AfterStop::Hold)), None) => {
                    drive_fixed = true;
                    (
                        Inputs {
                            shut_all_valves: true,
                            ..Default::default()
                        },
                        0.0,
                    )
                }
                (Some((_, AfterStop::Vent)), None) => {
                    drive_fixed = true;
                    if venting.is_none() {
                        venting = Some((t, plant.outputs().pneumatic_torque_nm));
                    }
                    (Inputs::default(), 0.0)
                }
            };
            tau_m = motor_nm;
            plant.set_inputs(inputs);
            for j in 0..steps {
                plant.step();
                let n = k * steps + j + 1;
                let tn = n as f64 * dt;
                let x = d_i * (plant.state().theta_rad - theta_c);
                let f = plant.outputs().contact_force_n;
                torque_sum -= f * d_i;
                if let (Some((t0, tau0)), None) = (venting, vent_time) {
                    if plant.outputs().pneumatic_torque_nm.abs() <= 0.05 * tau0.abs() {
                        vent_time = Some(tn - t0);
                    }
                }
                run_min = run_min.min(f);
                run_max = run_max.max(f);
                if settled_at.is_none() {
                    if let Some(w) = watch.last_mut() {
                        w.min_force_n = w.min_force_n.min(f);
                        w.max_force_n = w.max_force_n.max(f);
                    }
                }
                if x > 0.0 {
                    if !in_contact {
                        in_contact = true;
                        contact_made = true;
                        contacts += 1;
                    }
                    if f > peak {
                        peak = f;
                        t_peak = tn;
                    }
                    if lost.is_none() && f > first_peak {
                        first_peak = f;
                        t_first_peak = tn;
                    }
                    if frozen.is_some() {
                        peak_after = peak_after.max(f);
                    }
                } else if in_contact {
                    in_contact = false;
                    if lost.is_none() {
                        lost = Some(tn - dt + dt * x_prev / (x_prev - x));
                    }
                }
                x_prev = x;
                if let Some(tr) = trace.as_mut() {
                    let out = plant.outputs();
                    let st = plant.state();
                    tr.time_s.push(tn);
                    tr.desired_position_m.push(d_i * (theta_d - theta_c));
                    tr.arm_position_m.push(x);
                    tr.arm_velocity_m_per_s.push(d_i * st.omega_rad_per_s);
                    tr.impact_force_n.push(f);
                    tr.actuator_force_n.push(out.pneumatic_torque_nm / d_i);
                    tr.motor_force_n.push(out.motor_torque_nm / d_i);
                    tr.friction_force_n.push(out.friction_torque_nm / d_i);
                }
            }
            let s = plant.state();
            if ![s.theta_rad, s.omega_rad_per_s, s.p1_pa, s.p2_pa]
                .iter()
                .all(|v| v.is_finite())
            {
                return Err(CoupledError::Plant(PlantError::NonFinite {
                    time_s: t + period,
                    theta_rad: s.theta_rad,
                    omega_rad_per_s: s.omega_rad_per_s,
                    p1_pa: s.p1_pa,
                    p2_pa: s.p2_pa,
                }));
            }
            k += 1;
        }
        let observed_s = n_samples as f64 * period;
        let settling = Settling {
            settled: settled_at.is_some(),
            settled_by: settled_at.map(|_| SettledBy::Stationary),
            settled_at_s: settled_at,
            force_bound_n: None,
            reason: if settled_at.is_some() {
                None
            } else {
                Some(unbounded.unwrap_or_else(|| match sim.observation {
                    Observation::Settled => format!(
                        "the contact had not settled after {observed_s:.3} s (simulation.settling.max_observation_s): {}",
                        unsettled_why(
                            &watch,
                            cfg,
                            period,
                            plant.params().sensors.pressure_noise_pa
                        )
                    ),
                    Observation::Window => format!(
                        "observed for a fixed window of {observed_s:.3} s (simulation.observation = \"window\"), and the contact had not settled by its end"
                    ),
                }))
            },
        };
        let trace = trace.map(|t| t.decimated(options.max_trace_rows));
        let model = ContactPointModel::new(p, self.actuator)?;
        let contact: ContactModel = self.contact.model;
        let final_force = plant.outputs().contact_force_n;
        let result = ImpactResult {
            actuator: self.actuator,
            speed_m_per_s: sim.speed_m_per_s,
            contact_distance_m: d_i,
            observation: sim.observation,
            observed_s,
            settled: settling.settled,
            settling,
            dt_s: dt,
            controller_period_s: period,
            peak_force_n: peak,
            time_of_peak_s: t_peak,
            first_contact_peak_force_n: first_peak,
            time_of_first_contact_peak_s: t_first_peak,
            max_body_deflection_m: contact.body_deflection_m(peak),
            max_cover_deflection_m: contact.cover_deflection_m(peak),
            cover_bottomed_out: contact.bottomed_out(peak),
            contact_made,
            contact_lost: lost.is_some(),
            contact_lost_time_s: lost,
            contact_count: contacts,
            final_force_n: final_force,
            actuator_saturated: saturated,
            air_stiffness_n_per_m: None,
            air_stiffness_model: None,
            detection_time_s: detection,
            stop_time_s: frozen.and(stop_at),
            peak_force_after_stop_n: frozen.map(|_| peak_after),
            after_stop: frozen.map(|(_, a)| a),
            detector: stop.and_then(|s| s.detector()),
            stop_category: category,
            model,
            trace,
            observer_trace: None,
        };
        let k_joint = locked_valve_stiffness_nm_per_rad(&self.plant, 1e-4)?;
        Ok(FullImpactResult {
            result,
            measured_approach_speed_m_per_s: self.measured_speed_m_per_s,
            effective_air_stiffness_n_per_m: Some(k_joint / (d_i * d_i)),
            vent_time_s: vent_time,
            observer_trace,
        })
    }
}

/// One impact with the full model: pneumatic and hybrid through the full plant; electric
/// through the lumped model, which is its full model (see the crate docs).
pub fn simulate_full(
    impact: &ImpactParams,
    plant_params: &PlantParams,
    controller: &ControllerParams,
    full: &FullImpactParams,
    valves: &ValveModels,
    actuator: Actuator,
    options: RunOptions,
) -> Result<FullImpactResult, CoupledError> {
    if actuator == Actuator::Electric {
        return electric(impact, actuator, options);
    }
    prepare(impact, plant_params, controller, full, valves, actuator)?.run(options)
}

/// The electric actuator's full model: the lumped model (see the crate docs).
fn electric(
    impact: &ImpactParams,
    actuator: Actuator,
    options: RunOptions,
) -> Result<FullImpactResult, CoupledError> {
    let result = simulate(impact, actuator, options)?;
    Ok(FullImpactResult {
        measured_approach_speed_m_per_s: impact.simulation.speed_m_per_s,
        effective_air_stiffness_n_per_m: None,
        vent_time_s: None,
        observer_trace: None,
        result,
    })
}

/// The full model as a sweep's [`Simulator`]: pneumatic and hybrid runs through the plant
/// and controller ([`simulate_full`]) with the valve models identified once per payload,
/// electric runs through the lumped model (its full model, see the crate docs).
///
/// What it computes once and reuses, exactly:
///
/// * the valve models, per payload ([`FullModel::identify_valves`]): the identification
///   runs on the plant with the payload (its initial pressures balance the payload's
///   gravity torque, so the models differ from payload to payload) and on nothing else a
///   sweep varies;
/// * the approach, when [`FullModel::reuse_approaches`] is on (the default): the approach
///   depends on the plant with the payload, the controller, the actuator, the valve models,
///   `[full]`, the momentum observer of the stop, and the speed and contact distance only
///   through the desired joint speed `omega_0 = v / d_i` (so it is **not** shared between
///   speeds: each speed starts from its own angle `theta_0` and accelerates to its own
///   `omega_0`). Until the first controller sample in which the cover could touch the head
///   no step sees a contact force, whatever the contact law (compression only: exactly zero
///   at `theta <= theta_c`). The approach up to the start of that sample is therefore run
///   once, without the contact, per (configuration, `omega_0`, observer) and shared between
///   the body regions and covers of a sweep (and contact distances with the same
///   `omega_0`); each run continues from it with its own contact, so every result is bit
///   for bit the one [`simulate_full`] gives.
#[derive(Debug, Clone)]
pub struct FullModel {
    /// The plant (`[plant]`); each run applies the impact parameters to it ([`impact_plant`]).
    pub plant: PlantParams,
    /// The controller (`[controller]`).
    pub controller: ControllerParams,
    /// The full-model impact parameters (`[full]`).
    pub full: FullImpactParams,
    /// The valve models per payload mass (keyed by `f64::to_bits` of the mass in kg).
    pub valves: BTreeMap<u64, ValveModels>,
    /// Share the approach up to the first possible touch between runs that differ only in
    /// their contact (see [`FullModel`]); `true` by [`FullModel::new`]. The results are the
    /// same either way; off, every run runs its whole approach ([`simulate_full`]).
    pub reuse_approaches: bool,
    approaches: ApproachCache,
}

/// At most this many shared approach states are kept by one [`FullModel`] (a few kB each);
/// beyond it, runs whose approach is not kept run it whole.
pub const MAX_KEPT_APPROACHES: usize = 4096;

/// The approach states of a [`FullModel`]: per configuration (the JSON of everything the
/// approach depends on except `omega_0` and the observer: the plant with the payload, the
/// controller, `[full]`, the valve models, the actuator), per (`omega_0`, observer gain)
/// bits. A clone starts empty.
#[derive(Default)]
struct ApproachCache {
    /// The number of states kept, and the states.
    states: Mutex<(usize, KeptApproaches)>,
}

/// Approach states per configuration JSON, per (`omega_0` bits, observer gain bits).
type KeptApproaches = HashMap<String, HashMap<(u64, Option<u64>), ApproachState>>;

impl Clone for ApproachCache {
    fn clone(&self) -> Self {
        ApproachCache::default()
    }
}

impl std::fmt::Debug for ApproachCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kept = self.states.lock().map_or(0, |s| s.0);
        write!(f, "ApproachCache {{ kept: {kept} }}")
    }
}

impl FullModel {
    /// A full model without valve models (enough for electric runs); add them with
    /// [`FullModel::identify_valves`].
    pub fn new(plant: PlantParams, controller: ControllerParams, full: FullImpactParams) -> Self {
        FullModel {
            plant,
            controller,
            full,
            valves: BTreeMap::new(),
            reuse_approaches: true,
            approaches: ApproachCache::default(),
        }
    }

    /// The number of approach states kept (see [`FullModel::reuse_approaches`]).
    pub fn kept_approaches(&self) -> usize {
        self.approaches.states.lock().map_or(0, |s| s.0)
    }

    /// The approach of `params` up to contact onset, from the kept state up to the first
    /// possible touch when there is one (see [`FullModel`]), else run and kept.
    fn prepare_reusing(
        &self,
        params: &ImpactParams,
        plant: &PlantParams,
        valves: &ValveModels,
        actuator: Actuator,
    ) -> Result<PreparedImpact, CoupledError> {
        let (ctx, start) = approach_setup(
            params,
            plant,
            &self.controller,
            &self.full,
            valves,
            actuator,
        )?;
        // The approach run whole, as `simulate_full` runs it.
        let whole = || {
            prepare(
                params,
                plant,
                &self.controller,
                &self.full,
                valves,
                actuator,
            )
        };
        if ctx.v <= 0.0 {
            // Zero speed: no approach to share.
            return whole();
        }
        let Ok(config) = serde_json::to_string(&(
            &ctx.plant_params,
            &ctx.ctrl_params,
            &self.full,
            valves,
            actuator,
        )) else {
            return whole();
        };
        let observer = observer_gain_per_s(params).map(f64::to_bits);
        let key = (ctx.approach.omega0_rad_per_s.to_bits(), observer);
        let kept = self
            .approaches
            .states
            .lock()
            .ok()
            .and_then(|s| s.1.get(&config).and_then(|m| m.get(&key)).cloned());
        let mut touch = match kept {
            Some(s) => s,
            None => match approach_loop(&ctx, start, true)? {
                Approached::Touch(s) => {
                    let s = *s;
                    if let Ok(mut kept) = self.approaches.states.lock() {
                        if kept.0 < MAX_KEPT_APPROACHES {
                            let fresh = kept
                                .1
                                .entry(config)
                                .or_default()
                                .insert(key, s.clone())
                                .is_none();
                            kept.0 += usize::from(fresh);
                        }
                    }
                    s
                }
                // Never within reach of the head: the run with the contact ends the same way.
                Approached::Onset(_) | Approached::Ended => return whole(),
            },
        };
        touch.plant.set_contact(Some(ctx.contact));
        match approach_loop(&ctx, touch, false)? {
            Approached::Onset(p) => Ok(*p),
            Approached::Touch(_) => {
                unreachable!("the loop with the contact in place ends at onset")
            }
            Approached::Ended => ctx.at_rest_or_no_contact(valves),
        }
    }

    /// Identifies the valve models ([`hpea_control::identify_valves`]) of the plant that
    /// carries each of `payloads_kg` (the rest of the plant from `base` and `self.plant`).
    pub fn identify_valves(
        &mut self,
        base: &ImpactParams,
        identification: &IdentificationParams,
        payloads_kg: &[f64],
    ) -> Result<(), ControlError> {
        for &m in payloads_kg {
            let mut p = base.clone();
            p.payload.mass_kg = m;
            let plant = impact_plant(&p, &self.plant);
            let v = hpea_control::identify_valves(&plant, identification)?;
            self.valves.insert(m.to_bits(), v);
        }
        Ok(())
    }

    /// One run (see [`FullModel`]).
    pub fn run(
        &self,
        params: &ImpactParams,
        actuator: Actuator,
        options: RunOptions,
    ) -> Result<FullImpactResult, CoupledError> {
        if !actuator.is_pneumatic() {
            return electric(params, actuator, options);
        }
        let valves = self.valves.get(&params.payload.mass_kg.to_bits()).ok_or(
            CoupledError::NoValveModels {
                payload_kg: params.payload.mass_kg,
            },
        )?;
        let plant = impact_plant(params, &self.plant);
        if self.reuse_approaches {
            return self
                .prepare_reusing(params, &plant, valves, actuator)?
                .run(options);
        }
        simulate_full(
            params,
            &plant,
            &self.controller,
            &self.full,
            valves,
            actuator,
            options,
        )
    }
}

impl Simulator for FullModel {
    fn simulate(
        &self,
        params: &ImpactParams,
        actuator: Actuator,
    ) -> Result<ImpactResult, SimulationError> {
        self.run(params, actuator, RunOptions::default())
            .map(|r| r.result)
            .map_err(SimulationError::model)
    }
}

/// The joint stiffness of the locked air: from `plant`'s state (pressures, angle), all
/// valves shut, the arm is moved by `delta_rad` (kinematically, over 10 ms so the
/// compression is adiabatic as eq. 6 says) and the pneumatic torque change is measured:
/// `K = -d tau_p / d theta`.
///
/// The torques are those of the chamber pressures in the plant's state (eq. 2). A plant
/// step updates the pressures with the speed at the start of the step, so the step after
/// the motion is stopped completes the compression of the last step of the motion.
pub fn locked_valve_stiffness_nm_per_rad(
    plant: &Plant,
    delta_rad: f64,
) -> Result<f64, CoupledError> {
    let mut p = plant.clone();
    p.set_contact(None);
    let dt = p.params().integration.dt_s;
    let duration = 0.01;
    let n = (duration / dt).round() as usize;
    let omega = delta_rad / (n as f64 * dt);
    let geometry = p.params().cylinders.rack_and_pinion();
    let torque_nm = |p: &Plant| geometry.torque_nm(p.state().p1_pa, p.state().p2_pa);
    p.set_inputs(Inputs {
        shut_all_valves: true,
        ..Default::default()
    });
    p.prescribe_motion(Some(0.0));
    p.step();
    let tau0 = torque_nm(&p);
    p.prescribe_motion(Some(omega));
    p.advance(n)?;
    p.prescribe_motion(Some(0.0));
    p.step();
    let tau1 = torque_nm(&p);
    Ok(-(tau1 - tau0) / delta_rad)
}

/// The linearisation of eq. 6 with shut valves at a state: `dP_j/P_j = -n dV_j/V_j`, so
/// `K = n A_g^2 r_p^2 (P1/V1 + P2/V2)` at the joint (`n` = k, adiabatic): the one
/// description of it, `hpea_pneumatics::RackAndPinion::locked_air_stiffness_nm_per_rad`,
/// which the lumped model's `impact-point` air stiffness uses too.
pub fn linearised_stiffness_nm_per_rad(
    params: &PlantParams,
    theta_rad: f64,
    p1_pa: f64,
    p2_pa: f64,
) -> f64 {
    params
        .cylinders
        .rack_and_pinion()
        .locked_air_stiffness_nm_per_rad(theta_rad, params.air.volume_change_index(), p1_pa, p2_pa)
}

/// What [`identify_air`] finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AirIdentification {
    /// Arm angle.
    pub theta_deg: f64,
    /// Contact distance the stiffnesses are mapped to.
    pub contact_distance_m: f64,
    /// CG pressures at the state (both at the mid pressure, no gravity load).
    pub p1_pa: f64,
    /// CG2 pressure.
    pub p2_pa: f64,
    /// Locked-valve test (simulated), at the contact point.
    pub locked_valve_n_per_m: f64,
    /// Linearisation of eq. 6 at the same state, at the contact point.
    pub linearised_n_per_m: f64,
    /// Eq. 49 as printed (absolute mid pressure), for comparison.
    pub eq49_printed_n_per_m: f64,
    /// Table 2.
    pub paper_n_per_m: f64,
    /// Time for the delivered torque to cover 50 % of a step in desired torque: the
    /// pure delay that best matches the response (the effective `t_d`).
    pub delay_50_s: Option<f64>,
    /// Time to 63 %.
    pub delay_63_s: Option<f64>,
    /// 10-90 % rise time.
    pub rise_10_90_s: Option<f64>,
    /// Table 2's `t_d`.
    pub paper_delay_s: f64,
    /// Size of the torque step used.
    pub step_torque_nm: f64,
}

/// Identifies the effective air stiffness and force delay of the full plant at `theta_rad`.
pub fn identify_air(
    plant_params: &PlantParams,
    controller: &ControllerParams,
    valves: &ValveModels,
    theta_rad: f64,
    contact_distance_m: f64,
    step_torque_nm: f64,
) -> Result<AirIdentification, CoupledError> {
    if !(contact_distance_m.is_finite() && contact_distance_m > 0.0) {
        return Err(invalid(
            "contact distance",
            contact_distance_m,
            "a finite number > 0",
        ));
    }
    if !(step_torque_nm.is_finite() && step_torque_nm.abs() > 0.0 && step_torque_nm.abs() < 30.0) {
        return Err(invalid(
            "step torque",
            step_torque_nm,
            "a non-zero torque below 30 N m",
        ));
    }
    let mut params = plant_params.clone();
    params.mechanics.payload_mass_kg = 0.0;
    let a = &params.air;
    let mid = a.supply().mid_pressure_pa();
    let plant = Plant::new(&params, theta_rad, mid, mid)?;
    let d2 = contact_distance_m * contact_distance_m;
    let locked = locked_valve_stiffness_nm_per_rad(&plant, 1e-4)? / d2;
    let linear = linearised_stiffness_nm_per_rad(&params, theta_rad, mid, mid) / d2;
    let air = hpea_impact::params::AirParams::from_hardware(
        params.cylinders.rack_and_pinion(),
        a.supply(),
        theta_rad.to_degrees(),
    );
    let eq49 = hpea_impact::air::eq49_printed_n_per_m(&air, contact_distance_m);

    // Delay: arm locked, both pressure loops regulating; a step in desired torque.
    let mut p = plant.clone();
    p.lock(Some(theta_rad))?;
    let mut ctrl_params = controller.clone();
    ctrl_params.motor_enabled = false;
    let mut ctrl = Controller::new(&ctrl_params, &params, valves.clone().into_array())?;
    let period = ctrl_params.period_s;
    let steps = (period / params.integration.dt_s).round() as usize;
    let pre = (0.2 / period).round() as usize;
    let post = (0.2 / period).round() as usize;
    let mut torque = Vec::with_capacity(post);
    let mut tau_before = 0.0;
    for k in 0..pre + post {
        let tau_d = if k < pre { 0.0 } else { step_torque_nm };
        let (p1d, p2d) = ctrl.desired_pressures_pa(tau_d);
        let s = p.sense();
        let u1 = ctrl.pressure_only_update(0, (p1d, 0.0, 0.0), s.p1_pa, theta_rad);
        let u2 = ctrl.pressure_only_update(1, (p2d, 0.0, 0.0), s.p2_pa, theta_rad);
        p.set_inputs(Inputs {
            duty_cg1: u1,
            duty_cg2: u2,
            ..Default::default()
        });
        for _ in 0..steps {
            p.step();
            if k >= pre {
                torque.push(p.outputs().pneumatic_torque_nm);
            }
        }
        if k + 1 == pre {
            tau_before = p.outputs().pneumatic_torque_nm;
        }
    }
    let dt = params.integration.dt_s;
    let change = step_torque_nm - tau_before;
    let crossing = |frac: f64| {
        torque
            .iter()
            .position(|&t| (t - tau_before) / change >= frac)
            .map(|i| (i + 1) as f64 * dt)
    };
    let (d50, d63, d10, d90) = (crossing(0.5), crossing(0.632), crossing(0.1), crossing(0.9));
    Ok(AirIdentification {
        theta_deg: theta_rad.to_degrees(),
        contact_distance_m,
        p1_pa: mid,
        p2_pa: mid,
        locked_valve_n_per_m: locked,
        linearised_n_per_m: linear,
        eq49_printed_n_per_m: eq49,
        paper_n_per_m: 490.0,
        delay_50_s: d50,
        delay_63_s: d63,
        rise_10_90_s: d10.zip(d90).map(|(a, b)| b - a),
        paper_delay_s: 0.005,
        step_torque_nm,
    })
}
