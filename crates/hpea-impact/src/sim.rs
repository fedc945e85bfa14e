//! Time integration of the constrained head impact (section VII).
//!
//! # Scheme
//! Velocity Verlet (the velocity form of Stormer-Verlet) at the step `dt`:
//!
//! ```text
//! x_{n+1} = x_n + v_n dt + a_n dt^2 / 2
//! v*      = v_n + a_n dt                       (predictor, for velocity-dependent forces)
//! a_{n+1} = a(x_{n+1}, v*, held controller outputs)
//! v_{n+1} = v_n + (a_n + a_{n+1}) dt / 2
//! ```
//!
//! With friction and controllers off the force is conservative and the scheme is the
//! symplectic Stormer-Verlet method (second order, bounded energy error). Friction (eq. 31)
//! and the derivative terms of the controllers only enter through sampled or predicted
//! velocities, so the scheme stays explicit.
//!
//! # Controllers
//! The controllers are sampled every `T_s` (a whole number of steps) with the state at the
//! sample instant and held in between (zero-order hold). The pneumatic force is the
//! commanded force delayed by `t_d` (eq. 37): the force delivered at `t` is the sample
//! commanded at `t - t_d`; before `t_d` has passed it is the force commanded in the initial
//! state. Outputs are clipped to the actuator limits.
//!
//! # Contact
//! `x_r` is the arm's position at the contact point relative to the undeformed head surface,
//! positive into the head. The contact force is `F_i = K_hc x_r` for `x_r > 0`, else 0
//! (eqs. 40-41); the skull deflection is `F_i/K_h` and the cover deflection `F_i/K_c`.
//! `t = 0` is contact onset (`x_r = 0`, every body moving at the approach speed).

use serde::Serialize;

use crate::error::ImpactError;
use crate::model::{Actuator, ContactPointModel};
use crate::params::{AfterStop, AirStiffnessModel, ImpactParams, InitialState};
use crate::settle::{energy_bound, EnergyBound, Observation, SettledBy, Settling, Snapshot};

/// What to record besides the summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Record the time trace.
    pub record_trace: bool,
    /// Keep at most this many trace rows (the trace is decimated evenly); 0 means every step.
    pub max_trace_rows: usize,
}

/// The time trace of one run. Every column has one row per recorded instant. SI units.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trace {
    /// Time since contact onset.
    pub time_s: Vec<f64>,
    /// Desired position `x_d` at the contact point.
    pub desired_position_m: Vec<f64>,
    /// Arm position `x_r` at the contact point (positive into the head).
    pub arm_position_m: Vec<f64>,
    /// Arm velocity.
    pub arm_velocity_m_per_s: Vec<f64>,
    /// Piston position `x_p` (pneumatic and hybrid; empty for electric).
    pub piston_position_m: Vec<f64>,
    /// Contact force `F_i`.
    pub impact_force_n: Vec<f64>,
    /// The main actuator's force acting now: `F_e` (electric) or the delivered `F_p`.
    pub actuator_force_n: Vec<f64>,
    /// The hybrid's motor force `F'_e` (zero otherwise).
    pub motor_force_n: Vec<f64>,
    /// Friction force `F_f` of eq. 31.
    pub friction_force_n: Vec<f64>,
}

impl Trace {
    /// At most about `max_rows` rows (0: all): every k-th row, the row of the largest
    /// contact force (so that the trace shows the peak the summary reports) and the last row.
    pub fn decimated(self, max_rows: usize) -> Trace {
        let n = self.time_s.len();
        if max_rows == 0 || n <= max_rows {
            return self;
        }
        let k = n.div_ceil(max_rows).max(1);
        let peak = self
            .impact_force_n
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(i0, f0), (i, &f)| {
                if f > f0 {
                    (i, f)
                } else {
                    (i0, f0)
                }
            })
            .0;
        let keep: Vec<usize> = (0..n)
            .filter(|&i| i % k == 0 || i == peak || i == n - 1)
            .collect();
        let pick = |v: &[f64]| -> Vec<f64> {
            if v.is_empty() {
                Vec::new()
            } else {
                keep.iter().map(|&i| v[i]).collect()
            }
        };
        Trace {
            time_s: pick(&self.time_s),
            desired_position_m: pick(&self.desired_position_m),
            arm_position_m: pick(&self.arm_position_m),
            arm_velocity_m_per_s: pick(&self.arm_velocity_m_per_s),
            piston_position_m: pick(&self.piston_position_m),
            impact_force_n: pick(&self.impact_force_n),
            actuator_force_n: pick(&self.actuator_force_n),
            motor_force_n: pick(&self.motor_force_n),
            friction_force_n: pick(&self.friction_force_n),
        }
    }
}

/// The summary of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactResult {
    /// Actuator.
    pub actuator: Actuator,
    /// Approach speed at the contact point.
    pub speed_m_per_s: f64,
    /// `d_i`.
    pub contact_distance_m: f64,
    /// How the run was observed (`settled` or `window`).
    pub observation: Observation,
    /// How long the run was observed after contact onset: until it settled, the fixed
    /// window, or the upper bound of the observation.
    pub observed_s: f64,
    /// Whether the contact had settled when observation ended ([`crate::settle`]). Only a
    /// settled run can PASS.
    pub settled: bool,
    /// The settling criterion's outcome: how and when it settled, the energy bound on every
    /// later force, or why it did not settle.
    pub settling: Settling,
    /// Integration step.
    pub dt_s: f64,
    /// Controller period.
    pub controller_period_s: f64,
    /// Largest contact force observed.
    pub peak_force_n: f64,
    /// When it occurred.
    pub time_of_peak_s: f64,
    /// Largest contact force before the first loss of contact (the whole window when
    /// contact is kept).
    pub first_contact_peak_force_n: f64,
    /// When it occurred.
    pub time_of_first_contact_peak_s: f64,
    /// Largest deflection of the body region hit (the skull in the paper), `max F_i / K_h`.
    pub max_body_deflection_m: f64,
    /// Largest cover deflection, `max F_i / K_c`.
    pub max_cover_deflection_m: f64,
    /// Whether contact was ever made (not with zero speed from zero error).
    pub contact_made: bool,
    /// Whether contact was lost after it was made.
    pub contact_lost: bool,
    /// Time of the first loss of contact (linear interpolation between steps).
    pub contact_lost_time_s: Option<f64>,
    /// Number of separate contacts observed.
    pub contact_count: u32,
    /// Contact force at the end of the observation.
    pub final_force_n: f64,
    /// True when the main actuator's (or the hybrid's motor) force hit its limit.
    pub actuator_saturated: bool,
    /// `K_air` used (pneumatic and hybrid).
    pub air_stiffness_n_per_m: Option<f64>,
    /// Which variant produced it.
    pub air_stiffness_model: Option<AirStiffnessModel>,
    /// When the protective stop's detector fired (None: no stop configured, or never).
    pub detection_time_s: Option<f64>,
    /// When the stop took effect (detection + reaction time, at a controller sample).
    pub stop_time_s: Option<f64>,
    /// Largest contact force from the moment the stop took effect to the end of the
    /// observation.
    pub peak_force_after_stop_n: Option<f64>,
    /// What the actuators did after the stop.
    pub after_stop: Option<AfterStop>,
    /// The protective stop's collision detector (None: no stop configured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detector: Option<crate::Detector>,
    /// The stop category (IEC 60204-1) of the stop, when one was stated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_category: Option<crate::StopCategory>,
    /// The contact-point model the run used (Table 2 quantities).
    pub model: ContactPointModel,
    /// The time trace, when asked for.
    pub trace: Option<Trace>,
}

impl ImpactResult {
    /// What the assessment policy ([`hpea_iso15066::assess_force`]) needs of this run: the
    /// peak, whether and how it settled, the force left on the body, and whether a
    /// protective stop took effect.
    pub fn observed_contact(&self) -> hpea_iso15066::ObservedContact {
        hpea_iso15066::ObservedContact {
            peak_force_n: self.peak_force_n,
            settled: self.settled,
            unsettled_reason: self.settling.reason.clone(),
            force_bound_n: self.settling.force_bound_n,
            final_force_n: self.final_force_n,
            stopped: self.after_stop.is_some(),
        }
    }

    /// The force a verdict is taken on: the observed peak, or the energy bound on every later
    /// force when that is larger ([`crate::settle`]). Conservative by construction.
    pub fn assessed_force_n(&self) -> f64 {
        self.settling
            .force_bound_n
            .map_or(self.peak_force_n, |b| b.max(self.peak_force_n))
    }
}

/// Held controller outputs and the parameters the force law needs, reduced to numbers.
struct Forces {
    contact: hpea_contact::ContactModel,
    /// `1/m_H` of a free (unconstrained) body region; unused when the head is constrained.
    inv_m_body: f64,
    inv_m_arm: f64,
    inv_m_piston: f64,
    k_air: f64,
    f_k: f64,
    f_s: f64,
    k_v: f64,
    band: f64,
}

/// Accelerations and the forces behind them.
#[derive(Clone, Copy, Default)]
struct Eval {
    a_r: f64,
    a_p: f64,
    a_h: f64,
    f_i: f64,
    f_f: f64,
}

impl Forces {
    /// Karnopp friction (eq. 31). `f_drive = F_cont - F_i` is the net force on the arm
    /// other than friction. Inside the zero-velocity band the joint sticks while the net
    /// force stays below `f_s`: friction then cancels it exactly.
    #[inline(always)]
    fn friction(&self, v: f64, f_drive: f64) -> f64 {
        if v.abs() > self.band {
            self.f_k.copysign(v) + self.k_v * v
        } else if f_drive.abs() < self.f_s {
            f_drive
        } else {
            self.f_s.copysign(f_drive)
        }
    }

    /// Eqs. 39-44. `f_act` is the held `F_e` (electric) or delivered `F_p`; `f_m` the held
    /// hybrid motor force. `PNEUMATIC` selects eqs. 42-44 (air spring and piston mass).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn eval<const PNEUMATIC: bool, const FREE: bool>(
        &self,
        x_r: f64,
        v_r: f64,
        x_p: f64,
        x_h: f64,
        v_h: f64,
        f_act: f64,
        f_m: f64,
    ) -> Eval {
        // Penetration of the cover into the body: against a constrained head `x_r` itself,
        // against a free body the relative displacement (two-body model of Annex A).
        let (pen, pen_rate) = if FREE {
            (x_r - x_h, v_r - v_h)
        } else {
            (x_r, v_r)
        };
        let f_i = self.contact.force_n(pen, pen_rate);
        let a_h = if FREE { f_i * self.inv_m_body } else { 0.0 };
        if PNEUMATIC {
            let f_spring = self.k_air * (x_p - x_r);
            let f_cont = f_spring + f_m;
            let f_f = self.friction(v_r, f_cont - f_i);
            Eval {
                a_r: (f_cont - f_f - f_i) * self.inv_m_arm,
                a_p: (f_act - f_spring) * self.inv_m_piston,
                a_h,
                f_i,
                f_f,
            }
        } else {
            let f_f = self.friction(v_r, f_act - f_i);
            Eval {
                a_r: (f_act - f_f - f_i) * self.inv_m_arm,
                a_p: 0.0,
                a_h,
                f_i,
                f_f,
            }
        }
    }

    fn eval_for(&self, pneumatic: bool, free: bool, st: &State, f_act: f64, f_m: f64) -> Eval {
        let (x_r, v_r, x_p, x_h, v_h) = (st.x_r, st.v_r, st.x_p, st.x_h, st.v_h);
        match (pneumatic, free) {
            (true, true) => self.eval::<true, true>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
            (true, false) => self.eval::<true, false>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
            (false, true) => self.eval::<false, true>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
            (false, false) => self.eval::<false, false>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
        }
    }

    /// Velocity-Verlet steps `n0..n1` with the actuator forces held, updating the state and
    /// the contact bookkeeping. Kept out of line so the hot loop holds its state in
    /// registers; no controller events happen inside a segment.
    #[inline(never)]
    fn segment<const PNEUMATIC: bool, const FREE: bool>(
        &self,
        st: &mut State,
        obs: &mut Observer,
        held: (f64, f64),
        steps: (u64, u64),
        dt: f64,
    ) {
        let (f_act, f_m) = held;
        let half_dt = 0.5 * dt;
        let mut s = *st;
        for n in steps.0..steps.1 {
            // x_{n+1} = x_n + dt (v_n + a_n dt/2); v* = v_n + a_n dt;
            // v_{n+1} = v_n + (a_n + a_{n+1}) dt/2, written with the half-step velocity.
            let pen_prev = if FREE { s.x_r - s.x_h } else { s.x_r };
            let vh_r = s.v_r + s.ev.a_r * half_dt;
            s.x_r += vh_r * dt;
            let v_pred = vh_r + s.ev.a_r * half_dt;
            let mut vh_p = 0.0;
            if PNEUMATIC {
                vh_p = s.v_p + s.ev.a_p * half_dt;
                s.x_p += vh_p * dt;
            }
            let (mut vh_h, mut vh_pred) = (0.0, 0.0);
            if FREE {
                vh_h = s.v_h + s.ev.a_h * half_dt;
                s.x_h += vh_h * dt;
                vh_pred = vh_h + s.ev.a_h * half_dt;
            }
            let next =
                self.eval::<PNEUMATIC, FREE>(s.x_r, v_pred, s.x_p, s.x_h, vh_pred, f_act, f_m);
            s.v_r = vh_r + next.a_r * half_dt;
            if PNEUMATIC {
                s.v_p = vh_p + next.a_p * half_dt;
            }
            if FREE {
                s.v_h = vh_h + next.a_h * half_dt;
            }
            s.ev = next;
            let pen = if FREE { s.x_r - s.x_h } else { s.x_r };
            obs.observe(n, dt, pen_prev, pen, next.f_i);
        }
        *st = s;
    }
}

/// The integrated state: positions, velocities and the accelerations at the current step.
#[derive(Clone, Copy)]
struct State {
    x_r: f64,
    v_r: f64,
    x_p: f64,
    v_p: f64,
    /// Position of a free body region (zero and unused for a constrained head).
    x_h: f64,
    v_h: f64,
    ev: Eval,
}

/// Contact bookkeeping.
#[derive(Clone, Copy, Default)]
struct Observer {
    peak: f64,
    t_peak: f64,
    first_peak: f64,
    t_first_peak: f64,
    contact_made: bool,
    in_contact: bool,
    lost_time: Option<f64>,
    contacts: u32,
    after_stop: bool,
    peak_after_stop: f64,
    /// Smallest and largest contact force since the settling tracker last reset them.
    run_min: f64,
    run_max: f64,
}

impl Observer {
    /// Records the step from `t` to `t + dt` that moved the arm from `x_prev` to `x`.
    #[inline(always)]
    fn observe(&mut self, n: u64, dt: f64, x_prev: f64, x: f64, f_i: f64) {
        // The time is only needed when something is recorded.
        let t = || n as f64 * dt;
        self.run_min = self.run_min.min(f_i);
        self.run_max = self.run_max.max(f_i);
        if x > 0.0 {
            if !self.in_contact {
                self.in_contact = true;
                self.contact_made = true;
                self.contacts += 1;
            }
            if f_i > self.peak {
                self.peak = f_i;
                self.t_peak = t() + dt;
            }
            if self.lost_time.is_none() && f_i > self.first_peak {
                self.first_peak = f_i;
                self.t_first_peak = t() + dt;
            }
            if self.after_stop && f_i > self.peak_after_stop {
                self.peak_after_stop = f_i;
            }
        } else if self.in_contact {
            self.in_contact = false;
            if self.lost_time.is_none() {
                self.lost_time = Some(t() + dt * x_prev / (x_prev - x));
            }
        }
    }
}

/// The controller laws at the contact point, eqs. 32, 36 and 38 (with `x_d'' = 0`: the
/// desired trajectory moves at constant speed into the head).
struct Controller {
    on: bool,
    kp: f64,
    kd: f64,
    feedforward: f64,
    limit: f64,
    kpm: f64,
    kdm: f64,
    motor_limit: f64,
}

impl Controller {
    /// Main actuator command: `F_e` (eq. 32) or `F_p,d` (eq. 36), clipped; and whether the
    /// clip was active.
    #[inline(always)]
    fn main(&self, e: f64, de: f64) -> (f64, bool) {
        if !self.on {
            return (0.0, false);
        }
        clip(self.feedforward - self.kp * e - self.kd * de, self.limit)
    }

    /// Hybrid motor command `F'_e` (eq. 38), clipped.
    #[inline(always)]
    fn motor(&self, e: f64, de: f64) -> (f64, bool) {
        if !self.on {
            return (0.0, false);
        }
        clip(-self.kpm * e - self.kdm * de, self.motor_limit)
    }
}

#[inline(always)]
fn clip(f: f64, limit: f64) -> (f64, bool) {
    if f > limit {
        (limit, true)
    } else if f < -limit {
        (-limit, true)
    } else {
        (f, false)
    }
}

/// Runs one constrained head impact for `actuator` with `params`.
///
/// # Errors
/// [`ImpactError::InvalidParameter`] for a parameter out of range, and
/// [`ImpactError::NonFinite`] if the integration blows up.
pub fn simulate(
    params: &ImpactParams,
    actuator: Actuator,
    options: RunOptions,
) -> Result<ImpactResult, ImpactError> {
    let model = ContactPointModel::new(params, actuator)?;
    if let Some(c) = params.stop.as_ref().and_then(|s| s.category) {
        return Err(ImpactError::invalid(
            "stop.category",
            u8::from(c),
            "none in the lumped model (and the electric actuator, whose full model is the lumped one): stop categories 0-2 need the full HPEA model, --model full with --actuator pneumatic or hybrid; the lumped model reacts as stop.after says",
        ));
    }
    let sim = &params.simulation;
    let dt = sim.dt_s;
    let v0 = sim.speed_m_per_s;
    let steps_per_sample = (sim.controller_period_s / dt).round() as u64;
    let delay_steps = model
        .force_delay_s
        .map_or(0, |t_d| (t_d / dt).round() as u64);
    let observe_s = match sim.observation {
        Observation::Settled => sim.settling.max_observation_s,
        Observation::Window => sim.window_s,
    };
    let mut n_steps = (observe_s / dt - 1e-9).ceil().max(1.0) as u64;

    let forces = Forces {
        contact: params.contact.model(),
        inv_m_body: params.contact.body_mass_kg.map_or(0.0, |m| 1.0 / m),
        inv_m_arm: 1.0 / model.arm_mass_kg,
        inv_m_piston: 1.0 / model.piston_mass_kg.unwrap_or(1.0),
        k_air: model.air_stiffness_n_per_m.unwrap_or(0.0),
        f_k: model.kinetic_friction_n,
        f_s: model.static_friction_n,
        k_v: model.viscous_friction_n_s_per_m,
        band: sim.zero_velocity_band_m_per_s,
    };
    let ctrl = Controller {
        on: sim.controllers_enabled,
        kp: model.position_gain_n_per_m,
        kd: model.derivative_gain_n_s_per_m,
        feedforward: model.friction_compensation_n,
        limit: model.actuator_force_limit_n,
        kpm: model.motor_position_gain_n_per_m,
        kdm: model.motor_derivative_gain_n_s_per_m,
        motor_limit: model.motor_force_limit_n.unwrap_or(0.0),
    };

    // Initial tracking error e0 = x_r - x_d at contact onset.
    let e0 = match sim.initial_state {
        InitialState::ZeroError => 0.0,
        InitialState::SteadyLag if ctrl.on => {
            // The proportional terms balance kinetic + viscous friction less feedforward.
            let resist = if v0 > sim.zero_velocity_band_m_per_s {
                forces.f_k + forces.k_v * v0
            } else {
                0.0
            };
            let gain = ctrl.kp + ctrl.kpm;
            if gain > 0.0 {
                -(resist - ctrl.feedforward) / gain
            } else {
                0.0
            }
        }
        InitialState::SteadyLag => 0.0,
    };
    let x_d0 = -e0;

    // State.
    let x_r = 0.0_f64;
    let v_r = v0;
    let (pre_force, _) = ctrl.main(e0, 0.0);
    let x_p = if actuator.is_pneumatic() {
        // Air spring pre-loaded by the force the actuator delivers before contact.
        x_r + pre_force / forces.k_air
    } else {
        0.0
    };
    let v_p = v0;

    let n_samples = (n_steps / steps_per_sample + 2) as usize;
    let mut history: Vec<f64> = Vec::with_capacity(if actuator.is_pneumatic() {
        n_samples
    } else {
        0
    });
    let mut f_act = pre_force; // held F_e, or delivered F_p
    let mut f_m = 0.0; // held hybrid motor force
    let mut saturated = false;

    let pneumatic = actuator.is_pneumatic();
    let free = params.contact.body_mass_kg.is_some();
    let mut st = State {
        x_r,
        v_r,
        x_p,
        v_p,
        x_h: 0.0,
        v_h: 0.0,
        ev: Eval::default(),
    };
    st.ev = forces.eval_for(pneumatic, free, &st, f_act, f_m);
    let mut obs = Observer::default();

    // Every step is recorded; the trace is decimated to `max_trace_rows` once the length of
    // the observation is known (Trace::decimated keeps the peak).
    let mut trace = options.record_trace.then(|| {
        // Capped: a settled run usually ends long before the observation's upper bound.
        let rows = ((n_steps + 2) as usize).min(1 << 16);
        Trace {
            time_s: Vec::with_capacity(rows),
            desired_position_m: Vec::with_capacity(rows),
            arm_position_m: Vec::with_capacity(rows),
            arm_velocity_m_per_s: Vec::with_capacity(rows),
            piston_position_m: Vec::with_capacity(if pneumatic { rows } else { 0 }),
            impact_force_n: Vec::with_capacity(rows),
            actuator_force_n: Vec::with_capacity(rows),
            motor_force_n: Vec::with_capacity(rows),
            friction_force_n: Vec::with_capacity(rows),
        }
    });
    let record = |trace: &mut Option<Trace>, t: f64, x_d: f64, st: &State, f_act, f_m| {
        if let Some(tr) = trace.as_mut() {
            tr.time_s.push(t);
            tr.desired_position_m.push(x_d);
            tr.arm_position_m.push(st.x_r);
            tr.arm_velocity_m_per_s.push(st.v_r);
            if pneumatic {
                tr.piston_position_m.push(st.x_p);
            }
            tr.impact_force_n.push(st.ev.f_i);
            tr.actuator_force_n.push(f_act);
            tr.motor_force_n.push(f_m);
            tr.friction_force_n.push(st.ev.f_f);
        }
    };
    record(&mut trace, 0.0, x_d0, &st, f_act, f_m);

    let non_finite = |st: &State, t: f64| {
        [
            ("x_r", st.x_r),
            ("x_r'", st.v_r),
            ("x_p", st.x_p),
            ("x_p'", st.v_p),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(variable, value)| ImpactError::NonFinite {
            actuator,
            time_s: t,
            variable,
            value,
        })
    };
    // Protective stop: detection at a sample, effect a whole number of samples later.
    let stop = params.stop.as_ref();
    let mut detection_time: Option<f64> = None;
    let mut observer_nm = 0.0_f64;
    let mut stop_step: Option<u64> = None;
    let mut stopped_at: Option<(f64, AfterStop)> = None; // (frozen x_d, reaction)
                                                         // Settling (crate::settle): the candidate window of the stationary and separated tests.
    let cfg = &sim.settling;
    let bound_consts = EnergyBound {
        k_contact: forces.contact.series_stiffness_n_per_m,
        k_air: forces.k_air,
        m_arm: model.arm_mass_kg,
        m_piston: model.piston_mass_kg.unwrap_or(1.0),
        damping: match forces.contact.damping {
            hpea_contact::ContactDamping::None => (0.0, 0.0),
            hpea_contact::ContactDamping::Linear {
                coefficient_n_s_per_m,
            } => (coefficient_n_s_per_m, 0.0),
            hpea_contact::ContactDamping::HuntCrossley { alpha_s_per_m } => (0.0, alpha_s_per_m),
        },
    };
    let mut main_at_limit = 0_u64;
    let mut motor_at_limit = actuator != Actuator::Hybrid;
    let mut last_sat = false;
    let mut candidate: Option<(u64, SettledBy)> = None;
    let mut settling: Option<Settling> = None;
    let mut unbounded: Option<String> = None;
    // The latest energy bound while the drive is fixed (None while it is not).
    let mut bound_now: Option<f64> = None;
    let mut last_recorded = 0_u64;
    let mut n = 0_u64;
    while n < n_steps {
        let t = n as f64 * dt;
        // Controller events at step n: a new sample, and the delayed pneumatic force.
        let mut changed = false;
        if n % steps_per_sample == 0 {
            if let Some(e) = non_finite(&st, t) {
                return Err(e);
            }
            // The momentum observer of the lumped model: with its exact model and
            // noise-free signals, De Luca and Mattone's residual is the first-order lag
            // `r' = K_O (tau_ext - r)` of the external (contact) torque `F_i d_i`,
            // discretised exactly for a torque held over the sample.
            if let Some(p) = stop.filter(|p| p.effective_observer_threshold_nm().is_some()) {
                let g = 1.0 - (-p.observer_gain_per_s * sim.controller_period_s).exp();
                observer_nm += g * (st.ev.f_i * model.contact_distance_m - observer_nm);
            }
            if let (Some(p), None) = (stop, detection_time) {
                if p.fires(st.ev.f_i, st.x_r - (x_d0 + v0 * t)) || p.observer_fires(observer_nm) {
                    detection_time = Some(t);
                    let samples = (p.reaction_time_s / sim.controller_period_s - 1e-9)
                        .ceil()
                        .max(0.0) as u64;
                    stop_step = Some(n + samples * steps_per_sample);
                }
            }
            if stopped_at.is_none() && stop_step == Some(n) {
                let after = stop.map_or(AfterStop::Track, |p| p.after);
                stopped_at = Some((x_d0 + v0 * t, after));
                obs.after_stop = true;
                obs.peak_after_stop = st.ev.f_i;
            }
            let (x_d, v_d, after) = match stopped_at {
                Some((x, after)) => (x, 0.0, Some(after)),
                None => (x_d0 + v0 * t, v0, None),
            };
            let e = st.x_r - x_d;
            let de = st.v_r - v_d;
            let (cmd, sat) = match after {
                // Power removed: the electric motor's torque is cut; a vented pneumatic
                // actuator is commanded to zero force (delivered after t_d).
                Some(AfterStop::Vent) => (0.0, false),
                Some(AfterStop::Hold) if !pneumatic => (0.0, false),
                // Hold: the pressures (the delivered force) stay as they are.
                Some(AfterStop::Hold) => (f_act, false),
                _ => ctrl.main(e, de),
            };
            saturated |= sat;
            // Consecutive samples commanding the main actuator's positive limit.
            main_at_limit = if sat && cmd > 0.0 {
                main_at_limit + 1
            } else {
                0
            };
            last_sat = sat;
            if pneumatic {
                history.push(cmd);
            } else {
                f_act = cmd;
            }
            if actuator == Actuator::Hybrid {
                let (m, sat_m) = match after {
                    Some(AfterStop::Hold | AfterStop::Vent) => (0.0, false),
                    _ => ctrl.motor(e, de),
                };
                saturated |= sat_m;
                motor_at_limit = sat_m && m > 0.0;
                last_sat |= sat_m;
                f_m = m;
            }
            changed = true;
        }
        let holding = matches!(stopped_at, Some((_, AfterStop::Hold)));
        if pneumatic && !holding && n >= delay_steps && (n - delay_steps) % steps_per_sample == 0 {
            let k = ((n - delay_steps) / steps_per_sample) as usize;
            if let Some(&f) = history.get(k) {
                f_act = f;
                changed = true;
            }
        }
        if changed {
            st.ev = forces.eval_for(pneumatic, free, &st, f_act, f_m);
        }
        if n % steps_per_sample == 0 && settling.is_none() {
            let t = n as f64 * dt;
            let band = cfg.band_n(obs.peak);
            let rel_r = st.x_r - st.x_h;
            if rel_r.abs() > cfg.max_excursion_m
                || (pneumatic && (st.x_p - st.x_r).abs() > cfg.max_excursion_m)
            {
                unbounded = Some(format!(
                    "the response grows without bound (unstable): at {t:.3} s the arm is {rel_r:.3} m from the contact surface, beyond simulation.settling.max_excursion_m = {} m",
                    cfg.max_excursion_m
                ));
                n_steps = n;
                break;
            }
            let after = stopped_at.map(|(_, a)| a);
            // 1. Energy bound: the drive is fixed for good (constrained body only).
            let fixed = !free
                && if !ctrl.on {
                    true
                } else {
                    match after {
                        Some(AfterStop::Hold) => true,
                        Some(AfterStop::Vent) => {
                            f_act == 0.0
                                && f_m == 0.0
                                && (!pneumatic
                                    || n >= stop_step.unwrap_or(0) + delay_steps + steps_per_sample)
                        }
                        Some(AfterStop::Track) => false,
                        // A configured detector that has not fired may still change the
                        // drive, unless it can never fire (checked against the bound below).
                        None => {
                            v0 > 0.0
                                && main_at_limit * steps_per_sample
                                    >= delay_steps + steps_per_sample
                                && f_act == ctrl.limit
                                && motor_at_limit
                        }
                    }
                };
            if !fixed {
                bound_now = None;
            }
            if fixed {
                let snap = Snapshot {
                    x_r: st.x_r,
                    v_r: st.v_r,
                    x_p: st.x_p,
                    v_p: st.v_p,
                    f_a: f_act,
                    f_m,
                    pneumatic,
                };
                let (f_bound, x_max, v_max) = energy_bound(&bound_consts, &snap);
                // Saturation that stays: the lower bound of every later unclipped command.
                // A detector that has not fired must be one that never can: a force
                // threshold above every later force.
                let detector_quiet = match (stop, detection_time) {
                    (Some(p), None) => p.threshold_n.is_some_and(|t| f_bound < t),
                    _ => true,
                };
                let stays = detector_quiet
                    && if ctrl.on && after.is_none() {
                        let x_d = x_d0 + v0 * t;
                        let main_lo =
                            ctrl.feedforward - ctrl.kp * (x_max - x_d) - ctrl.kd * (v_max - v0);
                        let motor_lo = -ctrl.kpm * (x_max - x_d) - ctrl.kdm * (v_max - v0);
                        main_lo >= ctrl.limit
                            && (actuator != Actuator::Hybrid || motor_lo >= ctrl.motor_limit)
                    } else {
                        true
                    };
                bound_now = stays.then_some(f_bound);
                // Settled when nothing later can exceed the peak by more than the band, and
                // the peak itself has been seen: the force has come down from it, or the
                // system rests at its equilibrium (the bound within the band of the static
                // force F_a + F_m).
                let past_peak = st.ev.f_i < obs.peak - band || f_bound - (f_act + f_m) <= band;
                if stays && f_bound <= obs.peak + band && past_peak {
                    settling = Some(Settling {
                        settled: true,
                        settled_by: Some(SettledBy::EnergyBound),
                        settled_at_s: Some(t),
                        force_bound_n: Some(f_bound),
                        reason: None,
                    });
                }
            }
            // 2. Stationary against a fixed set point; 3. a free body moving away.
            if settling.is_none() {
                let vb = cfg.velocity_band_m_per_s;
                let set_point_fixed = !ctrl.on || v0 == 0.0 || after.is_some();
                let at_rest =
                    (st.v_r - st.v_h).abs() <= vb && (!pneumatic || (st.v_p - st.v_h).abs() <= vb);
                let stationary = set_point_fixed && at_rest && obs.run_max - obs.run_min <= band;
                // The speed the arm's set point moves at (none without controllers).
                let v_d = if after.is_some() || !ctrl.on { 0.0 } else { v0 };
                let separated = free
                    && !obs.in_contact
                    && obs.run_max == 0.0
                    && !last_sat
                    && st.v_h - st.v_r > vb
                    && st.v_h >= v_d;
                let holds = match candidate {
                    Some((_, SettledBy::Stationary)) => stationary,
                    Some((_, SettledBy::Separated)) => separated,
                    _ => false,
                };
                if !holds {
                    candidate = if stationary {
                        Some((n, SettledBy::Stationary))
                    } else if separated {
                        Some((n, SettledBy::Separated))
                    } else {
                        None
                    };
                    obs.run_min = st.ev.f_i;
                    obs.run_max = st.ev.f_i;
                } else if let Some((since, by)) = candidate {
                    if (n - since) as f64 * dt >= cfg.hold_s - 0.5 * dt {
                        settling = Some(Settling {
                            settled: true,
                            settled_by: Some(by),
                            settled_at_s: Some(t),
                            force_bound_n: None,
                            reason: None,
                        });
                    }
                }
            }
            if settling.is_some() && sim.observation == Observation::Settled {
                n_steps = n;
                break;
            }
        }
        // The next event: a sample, a delayed-force update, or the end of the window.
        let next_sample = (n / steps_per_sample + 1) * steps_per_sample;
        let next_delayed = if !pneumatic {
            u64::MAX
        } else if n < delay_steps {
            delay_steps
        } else {
            delay_steps + ((n - delay_steps) / steps_per_sample + 1) * steps_per_sample
        };
        let mut end = next_sample.min(next_delayed).min(n_steps);
        if trace.is_some() {
            // Record every step: segments end there.
            end = end.min(n + 1);
        }
        let held = (f_act, f_m);
        match (pneumatic, free) {
            (true, false) => forces.segment::<true, false>(&mut st, &mut obs, held, (n, end), dt),
            (false, false) => forces.segment::<false, false>(&mut st, &mut obs, held, (n, end), dt),
            (true, true) => forces.segment::<true, true>(&mut st, &mut obs, held, (n, end), dt),
            (false, true) => forces.segment::<false, true>(&mut st, &mut obs, held, (n, end), dt),
        }
        n = end;
        if trace.is_some() {
            let t_rec = n as f64 * dt;
            let x_d = stopped_at.map_or(x_d0 + v0 * t_rec, |(x, _)| x);
            record(&mut trace, t_rec, x_d, &st, f_act, f_m);
            last_recorded = n;
        }
    }
    let observed_s = n_steps as f64 * dt;
    if trace.is_some() && last_recorded != n_steps {
        // Observation ended early (settled or unbounded): the state it ended in.
        let x_d = stopped_at.map_or(x_d0 + v0 * observed_s, |(x, _)| x);
        record(&mut trace, observed_s, x_d, &st, f_act, f_m);
    }
    if let Some(e) = non_finite(&st, observed_s) {
        return Err(e);
    }
    let trace = trace.map(|t| t.decimated(options.max_trace_rows));
    if settling.is_none() && unbounded.is_none() {
        if let Some(b) = bound_now {
            // The drive stayed fixed but the energy had not decayed to the peak: every later
            // force is still bounded, by more than the peak. The verdict is taken on the bound.
            settling = Some(Settling {
                settled: true,
                settled_by: Some(SettledBy::EnergyBound),
                settled_at_s: Some(observed_s),
                force_bound_n: Some(b),
                reason: None,
            });
        }
    }
    let settling = settling.unwrap_or_else(|| Settling {
        settled: false,
        settled_by: None,
        settled_at_s: None,
        force_bound_n: None,
        reason: Some(unbounded.unwrap_or_else(|| match sim.observation {
            Observation::Settled => format!(
                "the contact had not settled after {:.3} s (simulation.settling.max_observation_s): the force or the motion was still changing",
                observed_s
            ),
            Observation::Window => format!(
                "observed for a fixed window of {observed_s:.3} s (simulation.observation = \"window\"), and the contact had not settled by its end"
            ),
        })),
    });
    let Observer {
        peak,
        t_peak,
        first_peak,
        t_first_peak,
        contact_made,
        lost_time,
        contacts,
        peak_after_stop,
        ..
    } = obs;

    let k_h = params.contact.body_stiffness_n_per_m;
    let k_c = params.contact.cover_stiffness_n_per_m;
    Ok(ImpactResult {
        actuator,
        speed_m_per_s: v0,
        contact_distance_m: model.contact_distance_m,
        observation: sim.observation,
        observed_s,
        settled: settling.settled,
        settling,
        dt_s: dt,
        controller_period_s: sim.controller_period_s,
        peak_force_n: peak,
        time_of_peak_s: t_peak,
        first_contact_peak_force_n: first_peak,
        time_of_first_contact_peak_s: t_first_peak,
        max_body_deflection_m: peak / k_h,
        max_cover_deflection_m: peak / k_c,
        contact_made,
        contact_lost: lost_time.is_some(),
        contact_lost_time_s: lost_time,
        contact_count: contacts,
        final_force_n: st.ev.f_i,
        actuator_saturated: saturated,
        air_stiffness_n_per_m: model.air_stiffness_n_per_m,
        air_stiffness_model: model.air_stiffness_model,
        detection_time_s: detection_time,
        stop_time_s: stopped_at.map(|_| stop_step.unwrap_or(0) as f64 * dt),
        peak_force_after_stop_n: stopped_at.map(|_| peak_after_stop),
        after_stop: stopped_at.map(|(_, a)| a),
        detector: params.stop.as_ref().and_then(|s| s.detector()),
        stop_category: None,
        model,
        trace,
    })
}

/// Runs every actuator in `actuators` with the same parameters.
pub fn simulate_all(
    params: &ImpactParams,
    actuators: &[Actuator],
    options: RunOptions,
) -> Result<Vec<ImpactResult>, ImpactError> {
    actuators
        .iter()
        .map(|&a| simulate(params, a, options))
        .collect()
}
