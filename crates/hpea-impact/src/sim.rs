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
use crate::params::{AfterStop, AirStiffnessModel, ImpactParams, InitialState, StopCategory};
use crate::settle::{energy_bound, EnergyBound, Observation, SettledBy, Settling, Snapshot};
use hpea_contact::real::{ContactLaw, Real};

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
    /// Largest cover deflection at the peak force: `F / K_c`, or past the cover's bottoming
    /// its thickness plus the link's share ([`hpea_contact::ContactModel::cover_deflection_m`]).
    pub max_cover_deflection_m: f64,
    /// Whether the peak force bottomed the cover out (`F > K_c t_c`); `None` without a cover
    /// thickness (`contact.cover_thickness_m` unset: never). Not serialised when `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cover_bottomed_out: Option<bool>,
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
    /// With a momentum-observer stop and a trace asked for: the observer's estimate and the
    /// true contact torque at every controller sample (not serialised).
    #[serde(skip)]
    pub observer_trace: Option<ObserverTrace>,
}

/// The momentum observer against the truth, one row per controller sample (both models).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ObserverTrace {
    /// Time of the sample from contact onset.
    pub time_s: Vec<f64>,
    /// The observer's external-torque estimate `r` at the sample, N m.
    pub estimate_nm: Vec<f64>,
    /// The true external (contact) torque `-F_i d_i`, averaged over the sample interval
    /// that ends at this sample (zero at the first row), N m.
    pub contact_torque_nm: Vec<f64>,
}

/// The generalized-momentum observer of De Luca and Mattone (2005) in the lumped model's
/// coordinates (the contact point, force units; the torque is the force times `d_i`), as
/// `hpea_control::MomentumObserver` is on the full model's joint.
///
/// With the momentum `p = M_r x_r'` (`M_r` the equivalent mass of eq. 30, arm and piston),
/// the residual
///
/// ```text
/// r_k = K_O [ p_k - p_0 - sum_{j<k} T_s (F_a,j - F_f(v_j) + r_j) ]
/// ```
///
/// obeys `r' = K_O (F_ext - r)` up to the rectangle rule: a first-order estimate of the
/// external force `F_ext = -F_i` with the time constant `1/K_O`. It sees what the
/// controller sees at each sample `j`: the sampled arm velocity `v_j`, and the actuator
/// force over the sample interval that starts there, `F_a,j`: the electric command after
/// clipping (held), the delivered pneumatic force `F_p` (what the sensed chamber pressures
/// give by eq. 2: the pressures act on the pistons, eq. 43) plus the hybrid's motor
/// command. Its friction model is the controller's nominal one, the moving branch of eq. 31
/// (`f_k sign(v) + k_v v` outside the zero-velocity band, zero inside it, where the static
/// friction is indeterminate: a joint stuck against the body is estimated with an error up
/// to `f_s`). With the piston, `p' = F_p + F'_e - F_f - F_i - M_p (x_p'' - x_r'')`: the
/// piston's motion relative to the arm is the model error the air spring adds.
///
/// The rectangle rule makes the response to a step in the external force
/// `r_k = F (1 - (1 - K_O T_s)^k)` instead of `F (1 - exp(-K_O k T_s))`: at most
/// `K_O T_s / (2 e)` of the step apart (0.9 % at the default 50 1/s and 1 ms).
#[derive(Debug, Clone, Copy)]
struct MomentumObserver {
    gain_per_s: f64,
    period_s: f64,
    mass_kg: f64,
    f_k: f64,
    k_v: f64,
    band: f64,
    p0: f64,
    integral: f64,
    /// The velocity at the last sample.
    v: f64,
    /// The force held over the interval from the last sample (`F_a - F_f(v) + r` there).
    rate: f64,
    residual_n: f64,
}

impl MomentumObserver {
    /// The sample at arm velocity `v`: the external force estimate, N.
    fn sample(&mut self, v: f64) -> f64 {
        self.integral += self.period_s * self.rate;
        self.residual_n = self.gain_per_s * (self.mass_kg * v - self.p0 - self.integral);
        self.v = v;
        self.residual_n
    }

    /// The actuator force `f_a` the controller holds from the last sample on.
    fn hold(&mut self, f_a: f64) {
        let v = self.v;
        let f_f = if v.abs() > self.band {
            self.f_k.copysign(v) + self.k_v * v
        } else {
            0.0
        };
        self.rate = f_a - f_f + self.residual_n;
    }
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

/// The parameters the force law needs, reduced to numbers: one impact (`T = f64`) or one
/// per lane ([`crate::batch`]).
#[derive(Clone, Copy)]
pub(crate) struct Forces<T> {
    pub(crate) contact: ContactLaw<T>,
    /// `1/m_H` of a free (unconstrained) body region; unused when the head is constrained.
    pub(crate) inv_m_body: T,
    pub(crate) inv_m_arm: T,
    pub(crate) inv_m_piston: T,
    pub(crate) k_air: T,
    pub(crate) f_k: T,
    pub(crate) f_s: T,
    pub(crate) k_v: T,
    pub(crate) band: T,
}

/// Accelerations and the forces behind them.
#[derive(Clone, Copy, Default)]
pub(crate) struct Eval<T> {
    pub(crate) a_r: T,
    pub(crate) a_p: T,
    pub(crate) a_h: T,
    pub(crate) f_i: T,
    pub(crate) f_f: T,
}

impl<T: Real> Forces<T> {
    /// Karnopp friction (eq. 31; Karnopp 1985). `f_drive = F_cont - F_i` is the net force on
    /// the arm other than friction. Inside the zero-velocity band the joint sticks while the
    /// net force stays below `f_s`: friction then cancels it exactly, and the returned mask
    /// says so (the step then sets the arm's velocity and acceleration to zero, so that a
    /// stuck arm keeps its position and friction does no work: [`Forces::step`]).
    #[inline(always)]
    fn friction(&self, v: T, f_drive: T) -> (T, T::Mask) {
        // Each arm only when some lane takes it: for `f64` a branch, for lanes a test of the
        // lanes (one arm when every lane slides or every lane is in the band). The same
        // value either way: the select picks the arm each lane takes.
        let slip = v.abs().gt(self.band);
        let holds = f_drive.abs().lt(self.f_s);
        let mut f_f = T::splat(0.0);
        if T::any(slip) {
            f_f = self.f_k.copysign(v) + self.k_v * v;
        }
        if T::any(!slip) {
            let stick = T::pick(holds, || f_drive, || self.f_s.copysign(f_drive));
            f_f = T::select(slip, f_f, stick);
        }
        (f_f, !slip & holds)
    }

    /// Eqs. 39-44. `f_act` is the held `F_e` (electric) or delivered `F_p`; `f_m` the held
    /// hybrid motor force. `PNEUMATIC` selects eqs. 42-44 (air spring and piston mass).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn eval<const PNEUMATIC: bool, const FREE: bool>(
        &self,
        x_r: T,
        v_r: T,
        x_p: T,
        x_h: T,
        v_h: T,
        f_act: T,
        f_m: T,
    ) -> (Eval<T>, T::Mask) {
        let zero = T::splat(0.0);
        // Penetration of the cover into the body: against a constrained head `x_r` itself,
        // against a free body the relative displacement (two-body model of Annex A).
        let (pen, pen_rate) = if FREE {
            (x_r - x_h, v_r - v_h)
        } else {
            (x_r, v_r)
        };
        let f_i = self.contact.force_n(pen, pen_rate);
        let a_h = if FREE { f_i * self.inv_m_body } else { zero };
        if PNEUMATIC {
            let f_spring = self.k_air * (x_p - x_r);
            let f_cont = f_spring + f_m;
            let (f_f, stuck) = self.friction(v_r, f_cont - f_i);
            let ev = Eval {
                a_r: T::select(stuck, zero, (f_cont - f_f - f_i) * self.inv_m_arm),
                a_p: (f_act - f_spring) * self.inv_m_piston,
                a_h,
                f_i,
                f_f,
            };
            (ev, stuck)
        } else {
            let (f_f, stuck) = self.friction(v_r, f_act - f_i);
            let ev = Eval {
                a_r: T::select(stuck, zero, (f_act - f_f - f_i) * self.inv_m_arm),
                a_p: zero,
                a_h,
                f_i,
                f_f,
            };
            (ev, stuck)
        }
    }

    pub(crate) fn eval_for(
        &self,
        pneumatic: bool,
        free: bool,
        st: &State<T>,
        f_act: T,
        f_m: T,
    ) -> Eval<T> {
        let (x_r, v_r, x_p, x_h, v_h) = (st.x_r, st.v_r, st.x_p, st.x_h, st.v_h);
        match (pneumatic, free) {
            (true, true) => self.eval::<true, true>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
            (true, false) => self.eval::<true, false>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
            (false, true) => self.eval::<false, true>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
            (false, false) => self.eval::<false, false>(x_r, v_r, x_p, x_h, v_h, f_act, f_m),
        }
        .0
    }

    /// One velocity-Verlet step of the state `s` with the actuator forces held; returns the
    /// penetration after it (`x_r`, or `x_r - x_h` against a free body). The one
    /// description of the step: the scalar run ([`Forces::segment`]) and the lanes of
    /// [`crate::batch`] both integrate here.
    #[inline(always)]
    pub(crate) fn step<const PNEUMATIC: bool, const FREE: bool>(
        &self,
        s: &mut State<T>,
        held: (T, T),
        half_dt: T,
        dt: T,
    ) -> T {
        let (f_act, f_m) = held;
        let zero = T::splat(0.0);
        // x_{n+1} = x_n + dt (v_n + a_n dt/2); v* = v_n + a_n dt;
        // v_{n+1} = v_n + (a_n + a_{n+1}) dt/2, written with the half-step velocity.
        let vh_r = s.v_r + s.ev.a_r * half_dt;
        s.x_r = s.x_r + vh_r * dt;
        let v_pred = vh_r + s.ev.a_r * half_dt;
        let mut vh_p = zero;
        if PNEUMATIC {
            vh_p = s.v_p + s.ev.a_p * half_dt;
            s.x_p = s.x_p + vh_p * dt;
        }
        let (mut vh_h, mut vh_pred) = (zero, zero);
        if FREE {
            vh_h = s.v_h + s.ev.a_h * half_dt;
            s.x_h = s.x_h + vh_h * dt;
            vh_pred = vh_h + s.ev.a_h * half_dt;
        }
        let (next, stuck) =
            self.eval::<PNEUMATIC, FREE>(s.x_r, v_pred, s.x_p, s.x_h, vh_pred, f_act, f_m);
        // Karnopp's stuck branch: the arm is at rest (velocity and acceleration zero), not
        // creeping inside the zero-velocity band.
        s.v_r = T::select(stuck, zero, vh_r + next.a_r * half_dt);
        if PNEUMATIC {
            s.v_p = vh_p + next.a_p * half_dt;
        }
        if FREE {
            s.v_h = vh_h + next.a_h * half_dt;
        }
        s.ev = next;
        penetration::<T, FREE>(s)
    }

    /// `steps` velocity-Verlet steps ([`Forces::step`]) from step number `n0` (as a
    /// number) with the actuator forces held, updating the state and the contact
    /// bookkeeping step by step. No controller events happen inside a segment. The scalar
    /// run integrates here; the lanes of [`crate::batch`] take the same steps and keep the
    /// bookkeeping per chunk of steps.
    #[inline(always)]
    pub(crate) fn segment<const PNEUMATIC: bool, const FREE: bool>(
        &self,
        st: &mut State<T>,
        obs: &mut Observer<T>,
        held: (T, T),
        n0: T,
        steps: u64,
        dt: T,
    ) {
        let half_dt = T::splat(0.5) * dt;
        let one = T::splat(1.0);
        let mut s = *st;
        let mut n = n0;
        let mut pen_prev = penetration::<T, FREE>(&s);
        for _ in 0..steps {
            let pen = self.step::<PNEUMATIC, FREE>(&mut s, held, half_dt, dt);
            obs.observe(n, dt, pen_prev, pen, s.ev.f_i);
            pen_prev = pen;
            n = n + one;
        }
        *st = s;
    }
}

/// The penetration of the cover into the body: against a constrained head `x_r` itself,
/// against a free body the relative displacement (two-body model of Annex A).
#[inline(always)]
pub(crate) fn penetration<T: Real, const FREE: bool>(s: &State<T>) -> T {
    if FREE {
        s.x_r - s.x_h
    } else {
        s.x_r
    }
}

/// The scalar segment, kept out of line so the hot loop holds its state in registers.
#[inline(never)]
fn scalar_segment<const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<f64>,
    st: &mut State<f64>,
    obs: &mut Observer<f64>,
    held: (f64, f64),
    steps: (u64, u64),
    dt: f64,
) {
    forces.segment::<PNEUMATIC, FREE>(st, obs, held, steps.0 as f64, steps.1 - steps.0, dt);
}

/// The integrated state: positions, velocities and the accelerations at the current step.
#[derive(Clone, Copy, Default)]
pub(crate) struct State<T> {
    pub(crate) x_r: T,
    pub(crate) v_r: T,
    pub(crate) x_p: T,
    pub(crate) v_p: T,
    /// Position of a free body region (zero and unused for a constrained head).
    pub(crate) x_h: T,
    pub(crate) v_h: T,
    pub(crate) ev: Eval<T>,
}

/// Contact bookkeeping, one impact or one per lane. Flags are masks; the number of contacts
/// is counted in `T` (exact far beyond any step count).
#[derive(Clone, Copy)]
pub(crate) struct Observer<T: Real> {
    pub(crate) peak: T,
    /// The step whose end saw the peak, as a number (its time is `(n + 1) dt`, computed
    /// once at the end: `n dt + dt`); -1 before any (time 0).
    pub(crate) n_peak: T,
    pub(crate) first_peak: T,
    /// The same for the first contact's peak.
    pub(crate) n_first_peak: T,
    pub(crate) in_contact: T::Mask,
    /// Whether contact has been lost (then `lost_time` holds when).
    pub(crate) lost: T::Mask,
    pub(crate) lost_time: T,
    pub(crate) contacts: T,
    pub(crate) after_stop: T::Mask,
    pub(crate) peak_after_stop: T,
    /// Smallest and largest contact force since the settling tracker last reset them.
    pub(crate) run_min: T,
    pub(crate) run_max: T,
}

impl Default for Observer<f64> {
    fn default() -> Self {
        Observer {
            peak: 0.0,
            n_peak: -1.0,
            first_peak: 0.0,
            n_first_peak: -1.0,
            in_contact: false,
            lost: false,
            lost_time: 0.0,
            contacts: 0.0,
            after_stop: false,
            peak_after_stop: 0.0,
            run_min: 0.0,
            run_max: 0.0,
        }
    }
}

impl<T: Real> Observer<T> {
    /// Records the step from `t = n dt` to `t + dt` that moved the arm from `x_prev` to `x`.
    /// The rare events (a new contact, a stop in effect, a loss of contact) are skipped
    /// when no lane has them.
    #[inline(always)]
    pub(crate) fn observe(&mut self, n: T, dt: T, x_prev: T, x: T, f_i: T) {
        // The contact force is never NaN (`ContactLaw::force_n`), nor are `run_min` and
        // `run_max` (zero or a contact force), so the ordered min and max are f64::min and
        // f64::max here.
        self.run_min = f_i.min_ordered(self.run_min);
        self.run_max = f_i.max_ordered(self.run_max);
        let touching = x.gt(T::splat(0.0));
        if T::likely(touching) {
            // Contact onset: a new contact.
            let onset = touching & !self.in_contact;
            if T::any(onset) {
                self.contacts = T::select(onset, self.contacts + T::splat(1.0), self.contacts);
            }
            let up = touching & f_i.gt(self.peak);
            if T::likely(up) {
                self.peak = T::select(up, f_i, self.peak);
                self.n_peak = T::select(up, n, self.n_peak);
            }
            let up_first = touching & !self.lost & f_i.gt(self.first_peak);
            if T::likely(up_first) {
                self.first_peak = T::select(up_first, f_i, self.first_peak);
                self.n_first_peak = T::select(up_first, n, self.n_first_peak);
            }
            if T::any(self.after_stop) {
                let up_after = touching & self.after_stop & f_i.gt(self.peak_after_stop);
                self.peak_after_stop = T::select(up_after, f_i, self.peak_after_stop);
            }
        }
        // First loss of contact, interpolated linearly between the steps.
        // (Rare: the division only when some lane needs it.)
        let first_loss = !touching & self.in_contact & !self.lost;
        if T::any(first_loss) {
            let t = n * dt;
            self.lost_time = T::select(first_loss, t + dt * x_prev / (x_prev - x), self.lost_time);
            self.lost = self.lost | first_loss;
        }
        self.in_contact = touching;
    }
}

impl<T: Real> Observer<T> {
    /// [`Observer::observe`] over a chunk of steps, the first from `t = n dt`: `pen[j]` and
    /// `f_i[j]` are the penetration and the contact force after step `j`, `pen_prev` the
    /// penetration before the first. The same bookkeeping as observing step by step: a chunk
    /// in which some lane makes or loses contact is observed step by step; in any other
    /// chunk (every lane touches at every step exactly when it was in contact before it)
    /// the bookkeeping is the chunk's largest force, the step of its first occurrence and
    /// its smallest force.
    ///
    /// Why that is the same: in such a chunk there is no onset and no loss, so `contacts`,
    /// `lost`, `lost_time` and `in_contact` stay. Step by step, a maximum (the peak, the
    /// first contact's peak while not lost, the peak after the stop) is replaced by a force
    /// strictly above it: after the chunk it is the chunk's largest force when that is above
    /// the old value, reached first at the step where the largest force first occurs (no
    /// later force exceeds it; an equal one does not replace it), and unchanged otherwise. A
    /// lane out of contact has a contact force of exactly zero, which exceeds none of these
    /// (all >= 0), so the masks of `observe` reduce to `!lost` and `after_stop`. The contact
    /// force is never NaN (`ContactLaw::force_n`), so the chunk's extremes are exact whatever
    /// the order they are taken in, up to the sign of a zero result; `run_min` and
    /// `run_max` only enter the settling test as `run_max - run_min <= band` and
    /// `run_max == 0.0`, which do not see that sign, and the largest force is never a
    /// negative zero (a force is `+0.0` or positive).
    #[inline(always)]
    pub(crate) fn observe_chunk(&mut self, n: T, dt: T, pen_prev: T, pen: &[T], f_i: &[T]) {
        let zero = T::splat(0.0);
        let one = T::splat(1.0);
        let len = pen.len().min(f_i.len());
        // The largest force, the step number of its first occurrence, the smallest force.
        let (mut hi, mut n_hi, mut lo) = (f_i[0], n, f_i[0]);
        let mut all = pen[0].gt(zero);
        let mut some = all;
        let mut n_j = n;
        for j in 1..len {
            // Step numbers are whole numbers far below 2^53: exact, as in `observe`'s count.
            n_j = n_j + one;
            let up = f_i[j].gt(hi);
            hi = T::select(up, f_i[j], hi);
            n_hi = T::select(up, n_j, n_hi);
            lo = f_i[j].min_ordered(lo);
            let touching = pen[j].gt(zero);
            all = all & touching;
            some = some | touching;
        }
        let contact_changes = (self.in_contact & !all) | (!self.in_contact & some);
        if !T::any(contact_changes) {
            let up = hi.gt(self.peak);
            self.peak = T::select(up, hi, self.peak);
            self.n_peak = T::select(up, n_hi, self.n_peak);
            let up_first = !self.lost & hi.gt(self.first_peak);
            self.first_peak = T::select(up_first, hi, self.first_peak);
            self.n_first_peak = T::select(up_first, n_hi, self.n_first_peak);
            if T::any(self.after_stop) {
                let up_after = self.after_stop & hi.gt(self.peak_after_stop);
                self.peak_after_stop = T::select(up_after, hi, self.peak_after_stop);
            }
            self.run_min = lo.min_ordered(self.run_min);
            self.run_max = hi.max_ordered(self.run_max);
            return;
        }
        let (mut n, mut prev) = (n, pen_prev);
        for (&p, &f) in pen.iter().zip(f_i) {
            self.observe(n, dt, prev, p, f);
            prev = p;
            n = n + one;
        }
    }
}

/// The controller laws at the contact point, eqs. 32, 36 and 38 (with `x_d'' = 0`: the
/// desired trajectory moves at constant speed into the head, except while a stop of
/// category 1 or 2 decelerates it, [`Controller::main_decelerating`]).
struct Controller {
    on: bool,
    /// `M^_r`, the nominal equivalent mass of the `M^_r x_d''` term of eqs. 32 and 36.
    mass_kg: f64,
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

    /// [`Controller::main`] with the desired acceleration `a_d` (the term `M^_r x_d''` of
    /// eqs. 32 and 36), while a stop of category 1 or 2 decelerates the desired motion.
    #[inline(always)]
    fn main_decelerating(&self, e: f64, de: f64, a_d: f64) -> (f64, bool) {
        if !self.on {
            return (0.0, false);
        }
        clip(
            self.mass_kg * a_d + self.feedforward - self.kp * e - self.kd * de,
            self.limit,
        )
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
    let mut run = Run::new(params, actuator, options)?;
    while let Some(end) = run.events()? {
        let (n, dt, held) = (run.n, run.dt, (run.f_act, run.f_m));
        let (f, st, obs) = (&run.forces, &mut run.st, &mut run.obs);
        match (run.pneumatic, run.free) {
            (true, false) => scalar_segment::<true, false>(f, st, obs, held, (n, end), dt),
            (false, false) => scalar_segment::<false, false>(f, st, obs, held, (n, end), dt),
            (true, true) => scalar_segment::<true, true>(f, st, obs, held, (n, end), dt),
            (false, true) => scalar_segment::<false, true>(f, st, obs, held, (n, end), dt),
        }
        run.advance(end);
    }
    run.finish()
}

/// One impact run between its controller events: everything but the held-force steps,
/// which [`Forces::segment`] integrates (for one run here, for several in lockstep in
/// [`crate::batch`]). The sequence is [`Run::new`], then [`Run::events`] and a segment up
/// to the step it returns, [`Run::advance`], until `events` returns `None`, then
/// [`Run::finish`].
pub(crate) struct Run<'a> {
    params: &'a ImpactParams,
    actuator: Actuator,
    options: RunOptions,
    model: ContactPointModel,
    pub(crate) dt: f64,
    v0: f64,
    steps_per_sample: u64,
    delay_steps: u64,
    /// The step of the next controller sample (a multiple of `steps_per_sample`, at least
    /// the current step: every sample ends a segment, so no step passes one unseen).
    next_sample: u64,
    /// The step of the next delayed-force update, `delay_steps + k steps_per_sample`, and
    /// its `k` (the sample whose command it delivers); pneumatic only.
    next_delayed: (u64, usize),
    n_steps: u64,
    pub(crate) forces: Forces<f64>,
    ctrl: Controller,
    x_d0: f64,
    /// Commanded pneumatic forces, one per sample (delivered `t_d` later).
    history: Vec<f64>,
    /// Held `F_e`, or delivered `F_p`.
    pub(crate) f_act: f64,
    /// Held hybrid motor force.
    pub(crate) f_m: f64,
    saturated: bool,
    pub(crate) pneumatic: bool,
    pub(crate) free: bool,
    pub(crate) st: State<f64>,
    pub(crate) obs: Observer<f64>,
    trace: Option<Trace>,
    bound_consts: EnergyBound,
    /// Protective stop: detection at a sample, effect a whole number of samples later.
    detection_time: Option<f64>,
    /// The momentum observer of a stop that asks for one (updated at each sample in
    /// `events`).
    observer: Option<MomentumObserver>,
    /// Its estimate against the contact torque, when a trace is recorded.
    observer_trace: Option<ObserverTrace>,
    /// The contact torque summed over the steps since the last sample (for the trace).
    torque_sum: f64,
    stop_step: Option<u64>,
    /// (frozen x_d, final reaction): the stop in effect. Under a category 1 or 2 stop that
    /// is still decelerating (`ramp`), the reaction once at rest.
    stopped_at: Option<(f64, AfterStop)>,
    /// The stop category (IEC 60204-1), when the stop states one.
    category: Option<StopCategory>,
    /// The controlled deceleration of categories 1 and 2 at the contact point,
    /// `stop.deceleration_rad_per_s2 d_i`, m/s^2.
    decel_m_per_s2: f64,
    /// Categories 1 and 2 while the desired motion decelerates to rest: (the step the stop
    /// took effect, `x_d` and `x_d'` then).
    ramp: Option<(u64, f64, f64)>,
    /// The step the final reaction began: the stop's step, or the end of the deceleration
    /// of categories 1 and 2.
    reaction_step: Option<u64>,
    main_at_limit: u64,
    motor_at_limit: bool,
    last_sat: bool,
    /// Settling (crate::settle): the candidate window of the stationary and separated tests.
    candidate: Option<(u64, SettledBy)>,
    settling: Option<Settling>,
    unbounded: Option<String>,
    /// The latest energy bound while the drive is fixed (None while it is not).
    bound_now: Option<f64>,
    last_recorded: u64,
    /// The current step.
    pub(crate) n: u64,
}

impl<'a> Run<'a> {
    /// The initial state at contact onset.
    pub(crate) fn new(
        params: &'a ImpactParams,
        actuator: Actuator,
        options: RunOptions,
    ) -> Result<Self, ImpactError> {
        let model = ContactPointModel::new(params, actuator)?;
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
        let n_steps = (observe_s / dt - 1e-9).ceil().max(1.0) as u64;

        let contact = params.contact.model();
        let forces = Forces {
            contact: contact.law(),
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
            mass_kg: model.equivalent_mass_kg,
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
        let history: Vec<f64> = Vec::with_capacity(if actuator.is_pneumatic() {
            n_samples
        } else {
            0
        });
        let f_act = pre_force;
        let f_m = 0.0;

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

        // Every step is recorded; the trace is decimated to `max_trace_rows` once the length
        // of the observation is known (Trace::decimated keeps the peak).
        let trace = options.record_trace.then(|| {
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
        let bound_consts = EnergyBound {
            k_contact: contact.series_stiffness_n_per_m,
            bottoming: contact.bottoming(),
            k_air: forces.k_air,
            m_arm: model.arm_mass_kg,
            m_piston: model.piston_mass_kg.unwrap_or(1.0),
            damping: match contact.damping {
                hpea_contact::ContactDamping::None => (0.0, 0.0),
                hpea_contact::ContactDamping::Linear {
                    coefficient_n_s_per_m,
                } => (coefficient_n_s_per_m, 0.0),
                hpea_contact::ContactDamping::HuntCrossley { alpha_s_per_m } => {
                    (0.0, alpha_s_per_m)
                }
            },
        };
        // The stop's momentum observer, at rest in its own terms at contact onset: p_0 is the
        // momentum then, nothing integrated yet.
        let observer = params
            .stop
            .as_ref()
            .filter(|p| p.effective_observer_threshold_nm().is_some())
            .map(|p| MomentumObserver {
                gain_per_s: p.observer_gain_per_s,
                period_s: sim.controller_period_s,
                mass_kg: model.equivalent_mass_kg,
                f_k: forces.f_k,
                k_v: forces.k_v,
                band: sim.zero_velocity_band_m_per_s,
                p0: model.equivalent_mass_kg * v_r,
                integral: 0.0,
                v: v_r,
                rate: 0.0,
                residual_n: 0.0,
            });
        // Categories 1 and 2 decelerate the joint at `deceleration_rad_per_s2`: at the contact
        // point, `x = d_i theta`, that is `d_i` times it.
        let decel_m_per_s2 = params.stop.as_ref().map_or(0.0, |s| {
            s.deceleration_rad_per_s2 * model.contact_distance_m
        });
        let mut run = Run {
            params,
            actuator,
            options,
            model,
            dt,
            v0,
            steps_per_sample,
            delay_steps,
            next_sample: 0,
            next_delayed: (delay_steps, 0),
            n_steps,
            forces,
            ctrl,
            x_d0,
            history,
            f_act,
            f_m,
            saturated: false,
            pneumatic,
            free,
            st,
            obs: Observer::default(),
            trace,
            bound_consts,
            detection_time: None,
            observer,
            observer_trace: observer
                .filter(|_| options.record_trace)
                .map(|_| ObserverTrace::default()),
            torque_sum: 0.0,
            stop_step: None,
            stopped_at: None,
            category: params.stop.as_ref().and_then(|s| s.category),
            decel_m_per_s2,
            ramp: None,
            reaction_step: None,
            main_at_limit: 0,
            motor_at_limit: actuator != Actuator::Hybrid,
            last_sat: false,
            candidate: None,
            settling: None,
            unbounded: None,
            bound_now: None,
            last_recorded: 0,
            n: 0,
        };
        run.record(0.0, x_d0);
        Ok(run)
    }

    /// The desired motion of a category 1 or 2 stop (`ramp`: the step `n0` it took effect,
    /// `x_0`, `w_0`) at time
    /// `t`: `x_d`, `x_d'`, `x_d''` and whether it is at rest. From `x_d` and `x_d' = w_0`
    /// then, `x_d'' = -a sign(w_0)` until `x_d' = 0` at `tau = |w_0|/a`, then rest there.
    fn ramp_at(&self, (n0, x0, w0): (u64, f64, f64), t: f64) -> (f64, f64, f64, bool) {
        let a_stop = self.decel_m_per_s2;
        let tau = t - n0 as f64 * self.dt;
        let t_rest = w0.abs() / a_stop;
        let a = -a_stop.copysign(w0);
        if tau < t_rest {
            (x0 + w0 * tau + 0.5 * a * tau * tau, w0 + a * tau, a, false)
        } else {
            (x0 + w0 * t_rest + 0.5 * a * t_rest * t_rest, 0.0, 0.0, true)
        }
    }

    /// The set point at time `t`: `x_d`, `x_d'`, `x_d''` and the reaction of a stop in
    /// effect (None before the stop, and while categories 1 and 2 decelerate).
    fn set_point(&self, t: f64) -> (f64, f64, f64, Option<AfterStop>) {
        match (self.ramp, self.stopped_at) {
            (Some(ramp), _) => {
                let (x, v, a, _) = self.ramp_at(ramp, t);
                (x, v, a, None)
            }
            (None, Some((x, after))) => (x, 0.0, 0.0, Some(after)),
            (None, None) => (self.x_d0 + self.v0 * t, self.v0, 0.0, None),
        }
    }

    /// Appends the current state to the trace (when one is recorded).
    fn record(&mut self, t: f64, x_d: f64) {
        let (st, f_act, f_m) = (&self.st, self.f_act, self.f_m);
        if let Some(tr) = self.trace.as_mut() {
            tr.time_s.push(t);
            tr.desired_position_m.push(x_d);
            tr.arm_position_m.push(st.x_r);
            tr.arm_velocity_m_per_s.push(st.v_r);
            if self.pneumatic {
                tr.piston_position_m.push(st.x_p);
            }
            tr.impact_force_n.push(st.ev.f_i);
            tr.actuator_force_n.push(f_act);
            tr.motor_force_n.push(f_m);
            tr.friction_force_n.push(st.ev.f_f);
        }
    }

    fn non_finite(&self, t: f64) -> Option<ImpactError> {
        let st = &self.st;
        [
            ("x_r", st.x_r),
            ("x_r'", st.v_r),
            ("x_p", st.x_p),
            ("x_p'", st.v_p),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(variable, value)| ImpactError::NonFinite {
            actuator: self.actuator,
            time_s: t,
            variable,
            value,
        })
    }

    /// The controller events at the current step (a new sample, the delayed pneumatic
    /// force, the settling test) and the end of the next segment of held forces: `None`
    /// when the observation is over. Of the state it changes only the accelerations and
    /// forces (`st.ev`), of the observer only the settling test's force extremes and the
    /// stop's flag and peak: the lanes copy only those back after it (`batch`'s
    /// `each_eval_field`, `each_event_written_observer_field`); a new write here belongs
    /// there too.
    pub(crate) fn events(&mut self) -> Result<Option<u64>, ImpactError> {
        let n = self.n;
        if n >= self.n_steps {
            return Ok(None);
        }
        let (dt, v0, x_d0) = (self.dt, self.v0, self.x_d0);
        let params: &'a ImpactParams = self.params;
        let sim = &params.simulation;
        let steps_per_sample = self.steps_per_sample;
        let delay_steps = self.delay_steps;
        let pneumatic = self.pneumatic;
        let free = self.free;
        let actuator = self.actuator;
        let stop = params.stop.as_ref();
        let t = n as f64 * dt;
        if self.observer_trace.is_some() && n > 0 {
            // With a trace every step ends here: the contact torque at its end.
            self.torque_sum -= self.st.ev.f_i * self.model.contact_distance_m;
        }
        // Controller events at step n: a new sample, and the delayed pneumatic force. The
        // steps of the next ones are kept (the same as `n % steps_per_sample == 0` and
        // `(n - delay_steps) % steps_per_sample == 0`, without a division per event).
        // Every sample and delayed-force update ends a segment, so none is ever passed.
        debug_assert!(
            n <= self.next_sample && (!pneumatic || n <= self.next_delayed.0),
            "step {n} passed a controller event (next sample {}, next delayed force {})",
            self.next_sample,
            self.next_delayed.0
        );
        let at_sample = n == self.next_sample;
        if at_sample {
            self.next_sample += steps_per_sample;
        }
        let (delayed_step, delayed_k) = self.next_delayed;
        let at_delayed = pneumatic && n == delayed_step;
        if at_delayed {
            self.next_delayed = (delayed_step + steps_per_sample, delayed_k + 1);
        }
        let mut changed = false;
        if at_sample {
            if let Some(e) = self.non_finite(t) {
                return Err(e);
            }
            // The momentum observer's estimate at this sample (before the controller acts).
            let estimate_nm = self
                .observer
                .as_mut()
                .map(|o| o.sample(self.st.v_r) * self.model.contact_distance_m);
            if let (Some(tr), Some(r)) = (self.observer_trace.as_mut(), estimate_nm) {
                tr.time_s.push(t);
                tr.estimate_nm.push(r);
                tr.contact_torque_nm
                    .push(self.torque_sum / steps_per_sample as f64);
                self.torque_sum = 0.0;
            }
            if let (Some(p), None) = (stop, self.detection_time) {
                if p.fires(self.st.ev.f_i, self.st.x_r - (x_d0 + v0 * t))
                    || estimate_nm.is_some_and(|r| p.observer_fires(r))
                {
                    self.detection_time = Some(t);
                    let samples = (p.reaction_time_s / sim.controller_period_s - 1e-9)
                        .ceil()
                        .max(0.0) as u64;
                    self.stop_step = Some(n + samples * steps_per_sample);
                }
            }
            if self.stopped_at.is_none() && self.stop_step == Some(n) {
                let after = stop.map_or(AfterStop::Track, |p| p.final_reaction());
                let x_s = x_d0 + v0 * t;
                self.stopped_at = Some((x_s, after));
                self.obs.after_stop = true;
                self.obs.peak_after_stop = self.st.ev.f_i;
                if matches!(self.category, Some(StopCategory::One | StopCategory::Two)) {
                    // The desired motion decelerates from where it is, at its speed.
                    self.ramp = Some((n, x_s, v0));
                } else {
                    self.reaction_step = Some(n);
                }
            }
            // Categories 1 and 2: at the first sample at rest the desired position stays
            // where the deceleration ended, and the final reaction begins (as the full model).
            if let Some(ramp) = self.ramp {
                let (x_rest, _, _, at_rest) = self.ramp_at(ramp, t);
                if at_rest {
                    self.ramp = None;
                    self.reaction_step = Some(n);
                    if let Some((x, _)) = self.stopped_at.as_mut() {
                        *x = x_rest;
                    }
                }
            }
            let (x_d, v_d, a_d, after) = self.set_point(t);
            let e = self.st.x_r - x_d;
            let de = self.st.v_r - v_d;
            let (cmd, sat) = match after {
                // Power removed: the electric motor's torque is cut; a vented pneumatic
                // actuator is commanded to zero force (delivered after t_d).
                Some(AfterStop::Vent) => (0.0, false),
                Some(AfterStop::Hold) if !pneumatic => (0.0, false),
                // Hold: the pressures (the delivered force) stay as they are.
                Some(AfterStop::Hold) => (self.f_act, false),
                _ if a_d != 0.0 => self.ctrl.main_decelerating(e, de, a_d),
                _ => self.ctrl.main(e, de),
            };
            self.saturated |= sat;
            // Consecutive samples commanding the main actuator's positive limit.
            self.main_at_limit = if sat && cmd > 0.0 {
                self.main_at_limit + 1
            } else {
                0
            };
            self.last_sat = sat;
            if pneumatic {
                self.history.push(cmd);
            } else {
                self.f_act = cmd;
            }
            if actuator == Actuator::Hybrid {
                let (m, sat_m) = match after {
                    Some(AfterStop::Hold | AfterStop::Vent) => (0.0, false),
                    _ => self.ctrl.motor(e, de),
                };
                self.saturated |= sat_m;
                self.motor_at_limit = sat_m && m > 0.0;
                self.last_sat |= sat_m;
                self.f_m = m;
            }
            changed = true;
        }
        let holding = self.ramp.is_none() && matches!(self.stopped_at, Some((_, AfterStop::Hold)));
        if at_delayed && !holding {
            if let Some(&f) = self.history.get(delayed_k) {
                self.f_act = f;
                changed = true;
            }
        }
        if changed {
            self.st.ev = self
                .forces
                .eval_for(pneumatic, free, &self.st, self.f_act, self.f_m);
        }
        if at_sample {
            // The force the observer takes as held until the next sample.
            let f_a = self.f_act + self.f_m;
            if let Some(o) = self.observer.as_mut() {
                o.hold(f_a);
            }
        }
        if at_sample && self.settling.is_none() {
            let v_ramp = self.set_point(n as f64 * dt).1;
            let cfg = &sim.settling;
            let ctrl = &self.ctrl;
            let (st, obs) = (&self.st, &mut self.obs);
            let (f_act, f_m) = (self.f_act, self.f_m);
            let t = n as f64 * dt;
            let band = cfg.band_n(obs.peak);
            let rel_r = st.x_r - st.x_h;
            if rel_r.abs() > cfg.max_excursion_m
                || (pneumatic && (st.x_p - st.x_r).abs() > cfg.max_excursion_m)
            {
                self.unbounded = Some(format!(
                    "the response grows without bound (unstable): at {t:.3} s the arm is {rel_r:.3} m from the contact surface, beyond simulation.settling.max_excursion_m = {} m",
                    cfg.max_excursion_m
                ));
                self.n_steps = n;
                return Ok(None);
            }
            // While categories 1 and 2 decelerate, the set point moves: as tracking.
            let ramping = self.ramp.is_some();
            let after = if ramping {
                Some(AfterStop::Track)
            } else {
                self.stopped_at.map(|(_, a)| a)
            };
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
                                    || n >= self.reaction_step.unwrap_or(0)
                                        + delay_steps
                                        + steps_per_sample)
                        }
                        Some(AfterStop::Track) => false,
                        // A configured detector that has not fired may still change the
                        // drive, unless it can never fire (checked against the bound below).
                        None => {
                            v0 > 0.0
                                && self.main_at_limit * steps_per_sample
                                    >= delay_steps + steps_per_sample
                                && f_act == ctrl.limit
                                && self.motor_at_limit
                        }
                    }
                };
            if !fixed {
                self.bound_now = None;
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
                // A stuck arm (Karnopp's stuck branch: velocity and acceleration exactly
                // zero, and a piston at rest) under a drive fixed for good is at a fixed
                // point: the same state every later step, so its force is every later force.
                let stuck_rest = st.v_r == 0.0
                    && st.ev.a_r == 0.0
                    && (!pneumatic || (st.v_p == 0.0 && st.ev.a_p == 0.0));
                let (f_bound, x_max, v_max) = if stuck_rest {
                    (st.ev.f_i, st.x_r, 0.0)
                } else {
                    energy_bound(&self.bound_consts, &snap)
                };
                // Saturation that stays: the lower bound of every later unclipped command.
                // A detector that has not fired must be one that never can: a force
                // threshold above every later force.
                let detector_quiet = match (stop, self.detection_time) {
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
                self.bound_now = stays.then_some(f_bound);
                // Settled when nothing later can exceed the peak by more than the band, and
                // the peak itself has been seen: the force has come down from it, or the
                // system rests at its equilibrium (the bound within the band of the static
                // force F_a + F_m).
                let past_peak = st.ev.f_i < obs.peak - band || f_bound - (f_act + f_m) <= band;
                if stays && f_bound <= obs.peak + band && past_peak {
                    self.settling = Some(Settling {
                        settled: true,
                        settled_by: Some(SettledBy::EnergyBound),
                        settled_at_s: Some(t),
                        force_bound_n: Some(f_bound),
                        reason: None,
                    });
                }
            }
            // 2. Stationary against a fixed set point; 3. a free body moving away.
            if self.settling.is_none() {
                let vb = cfg.velocity_band_m_per_s;
                let set_point_fixed = !ctrl.on || (!ramping && (v0 == 0.0 || after.is_some()));
                let at_rest =
                    (st.v_r - st.v_h).abs() <= vb && (!pneumatic || (st.v_p - st.v_h).abs() <= vb);
                let stationary = set_point_fixed && at_rest && obs.run_max - obs.run_min <= band;
                // The speed the arm's set point moves at (none without controllers).
                let v_d = if ramping {
                    v_ramp
                } else if after.is_some() || !ctrl.on {
                    0.0
                } else {
                    v0
                };
                let separated = free
                    && !obs.in_contact
                    && obs.run_max == 0.0
                    && !self.last_sat
                    && st.v_h - st.v_r > vb
                    && st.v_h >= v_d;
                let holds = match self.candidate {
                    Some((_, SettledBy::Stationary)) => stationary,
                    Some((_, SettledBy::Separated)) => separated,
                    _ => false,
                };
                if !holds {
                    self.candidate = if stationary {
                        Some((n, SettledBy::Stationary))
                    } else if separated {
                        Some((n, SettledBy::Separated))
                    } else {
                        None
                    };
                    obs.run_min = st.ev.f_i;
                    obs.run_max = st.ev.f_i;
                } else if let Some((since, by)) = self.candidate {
                    if (n - since) as f64 * dt >= cfg.hold_s - 0.5 * dt {
                        self.settling = Some(Settling {
                            settled: true,
                            settled_by: Some(by),
                            settled_at_s: Some(t),
                            force_bound_n: None,
                            reason: None,
                        });
                    }
                }
            }
            if self.settling.is_some() && sim.observation == Observation::Settled {
                self.n_steps = n;
                return Ok(None);
            }
        }
        // The next event: a sample, a delayed-force update, or the end of the window.
        let next_delayed = if pneumatic {
            self.next_delayed.0
        } else {
            u64::MAX
        };
        let mut end = self.next_sample.min(next_delayed).min(self.n_steps);
        if self.trace.is_some() {
            // Record every step: segments end there.
            end = end.min(n + 1);
        }
        Ok(Some(end))
    }

    /// The segment that [`Run::events`] asked for has been integrated up to step `end`.
    pub(crate) fn advance(&mut self, end: u64) {
        self.n = end;
        if self.trace.is_some() {
            let t_rec = end as f64 * self.dt;
            let x_d = self.set_point(t_rec).0;
            self.record(t_rec, x_d);
            self.last_recorded = end;
        }
    }

    /// The summary of the run, once [`Run::events`] has returned `None`.
    pub(crate) fn finish(mut self) -> Result<ImpactResult, ImpactError> {
        let (dt, v0) = (self.dt, self.v0);
        let sim = &self.params.simulation;
        let n_steps = self.n_steps;
        let observed_s = n_steps as f64 * dt;
        if self.trace.is_some() && self.last_recorded != n_steps {
            // Observation ended early (settled or unbounded): the state it ended in.
            let x_d = self.set_point(observed_s).0;
            self.record(observed_s, x_d);
        }
        if let Some(e) = self.non_finite(observed_s) {
            return Err(e);
        }
        let trace = self
            .trace
            .take()
            .map(|t| t.decimated(self.options.max_trace_rows));
        let mut settling = self.settling.take();
        if settling.is_none() && self.unbounded.is_none() {
            if let Some(b) = self.bound_now {
                // The drive stayed fixed but the energy had not decayed to the peak: every
                // later force is still bounded, by more than the peak. The verdict is taken
                // on the bound.
                settling = Some(Settling {
                    settled: true,
                    settled_by: Some(SettledBy::EnergyBound),
                    settled_at_s: Some(observed_s),
                    force_bound_n: Some(b),
                    reason: None,
                });
            }
        }
        let unbounded = self.unbounded.take();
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
            n_peak,
            first_peak,
            n_first_peak,
            lost,
            lost_time,
            contacts,
            peak_after_stop,
            ..
        } = self.obs;
        let lost_time = lost.then_some(lost_time);
        let stopped_at = self.stopped_at;
        let model = self.model;

        let contact = self.params.contact.model();
        Ok(ImpactResult {
            actuator: self.actuator,
            speed_m_per_s: v0,
            contact_distance_m: model.contact_distance_m,
            observation: sim.observation,
            observed_s,
            settled: settling.settled,
            settling,
            dt_s: dt,
            controller_period_s: sim.controller_period_s,
            peak_force_n: peak,
            // The time at the end of the step: t = n dt, then t + dt, as it was recorded.
            time_of_peak_s: n_peak * dt + dt,
            first_contact_peak_force_n: first_peak,
            time_of_first_contact_peak_s: n_first_peak * dt + dt,
            max_body_deflection_m: contact.body_deflection_m(peak),
            max_cover_deflection_m: contact.cover_deflection_m(peak),
            cover_bottomed_out: contact.bottomed_out(peak),
            // A contact was made exactly when one was counted.
            contact_made: contacts > 0.0,
            contact_lost: lost_time.is_some(),
            contact_lost_time_s: lost_time,
            contact_count: contacts as u32,
            final_force_n: self.st.ev.f_i,
            actuator_saturated: self.saturated,
            air_stiffness_n_per_m: model.air_stiffness_n_per_m,
            air_stiffness_model: model.air_stiffness_model,
            detection_time_s: self.detection_time,
            stop_time_s: stopped_at.map(|_| self.stop_step.unwrap_or(0) as f64 * dt),
            peak_force_after_stop_n: stopped_at.map(|_| peak_after_stop),
            after_stop: stopped_at.map(|(_, a)| a),
            detector: self.params.stop.as_ref().and_then(|s| s.detector()),
            stop_category: self.category,
            model,
            trace,
            observer_trace: self.observer_trace.take(),
        })
    }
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
