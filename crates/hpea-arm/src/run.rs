//! The integration of a whole-arm contact.
//!
//! # Scheme
//! Velocity Verlet at the step `dt`, as the lumped model (`hpea_impact::sim`), over the joint
//! displacement `dq = q - q_0`, the free body's position `x_h` and, for the contact's
//! friction across the normal, the tangential anchor:
//!
//! ```text
//! w*     = w_n + a_n dt/2;   dq_{n+1} = dq_n + w* dt;   w~ = w* + a_n dt/2
//! a_{n+1} = a(dq_{n+1}, w~, held torques);            w_{n+1} = w* + a_{n+1} dt/2
//! ```
//!
//! with a stuck joint's velocity and acceleration set to zero (Karnopp 1985: it is at rest,
//! not creeping inside the zero-velocity band).
//!
//! # Forces
//! The indentation along the normal is `x = n^T J dq - x_h` (`x_h = 0` against a clamped
//! body), the contact force `F_n = law(x, x')` of `hpea-contact` (compression only). Across
//! the normal, the contact point's displacement `s = T dq` (the tangent rows of `J`) pulls
//! on an elastic-Coulomb contact: `F_t = -k_t (s - s_0)`, capped at `mu F_n` by moving the
//! anchor `s_0` (sliding); `k_t` is [`crate::model::TANGENTIAL_STIFFNESS_RATIO`] times the
//! series stiffness. The generalized force other than joint friction is
//!
//! ```text
//! Q = tau_m - g(q_0) - (J^T n) F_n + T^T F_t
//! ```
//!
//! # Joint friction (Karnopp, coupled)
//! A joint outside its zero-velocity band has the kinetic friction `f_k sign(w) + k_v w`. The
//! joints inside it are candidates to stick: with the stuck set `S` held at zero
//! acceleration, the others' accelerations solve `M_FF a_F = Q_F - f_F`, and the torque
//! that holds joint `i` of `S` is `lambda_i = Q_i - (M a)_i`. A joint whose `|lambda_i|`
//! reaches `f_s` breaks away with the friction `f_s sign(lambda_i)`; the partition is solved
//! again until no joint breaks away (at most `n` times). With one joint this is eq. 31 of
//! the lumped model exactly.
//!
//! # Drives
//! At each controller sample, every joint's command
//! `tau = g^(q_0) + tau_ff + sum_j M_ij qd''_j - K_P e - K_D e'` (`e = dq - dq_d`), clipped to the
//! joint's torque limit (the limit applies to the whole motor torque, gravity compensation
//! included), held until the next sample. The desired motion continues the programmed joint
//! velocity into the body (`dq_d = w_0 t - e_0`).
//!
//! # Stop
//! As the lumped model (`hpea_impact::ProtectiveStopParams`): the detector is watched at
//! every sample (the contact force; the position error along the normal; or the momentum
//! observer of De Luca and Mattone 2005 on every joint, firing when any joint's
//! external-torque estimate reaches the threshold), the stop takes effect a whole number of
//! samples after the reaction time, categories 1 and 2 decelerate every joint's desired
//! motion at its own braking deceleration, then the final reaction: power removed
//! (categories 0 and 1: every motor torque zero, gravity compensation gone, each joint's
//! holding brake engaged: [`crate::JointDrive::brake_torque_nm`] adds to its static and
//! kinetic friction; zero is the lumped model's joint without a brake) or the rest position
//! held (category 2).
//!
//! # When a run has settled
//! At a controller sample the run has settled when the stop's final reaction has begun (or
//! no stop is configured and every moving joint's command is saturated towards the body),
//! and over a whole controller period nothing changed: every joint is stuck (velocity
//! exactly zero) at both samples, the joint positions, the body and the held torques are
//! the same bit for bit, and a free body is out of contact and not moving back. The
//! dynamics from then on are time invariant, so the state is a fixed point: the force
//! left on the body is final and no later force exceeds it. A run that has not settled by
//! the end of its observation is not settled, and its verdict is at best INCONCLUSIVE.

// The loops over joints index several parallel arrays at once, as the equations do.
#![allow(clippy::needless_range_loop)]

use hpea_contact::real::ContactLaw;
use hpea_impact::{AfterStop, Detector, InitialState, StopCategory};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::model::{
    ArmContact, ArmError, ArmSimulation, BodySupport, Observe, TANGENTIAL_STIFFNESS_RATIO,
};

/// The time trace of a run, one row per step.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ArmTrace {
    /// Time from contact onset, s.
    pub time_s: Vec<f64>,
    /// Contact force along the normal, N.
    pub force_n: Vec<f64>,
    /// Indentation along the normal (cover and body), m.
    pub indentation_m: Vec<f64>,
    /// The joint displacements from onset, rad (one vector per row).
    pub joint_displacement_rad: Vec<Vec<f64>>,
    /// The joint velocities, rad/s (one vector per row).
    pub joint_velocity_rad_per_s: Vec<Vec<f64>>,
}

/// What a whole-arm run observed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArmImpactResult {
    /// The approach speed along the normal at onset, m/s.
    pub approach_speed_m_per_s: f64,
    /// How long the run was watched, s.
    pub observed_s: f64,
    /// Whether it came to rest for good (module docs); only then can it PASS.
    pub settled: bool,
    /// Why it has not, when it has not.
    pub unsettled_reason: Option<String>,
    /// Largest contact force, N.
    pub peak_force_n: f64,
    /// When, s.
    pub time_of_peak_s: f64,
    /// Largest force before contact was first lost, N.
    pub first_contact_peak_force_n: f64,
    /// Largest indentation (cover and body), m.
    pub max_indentation_m: f64,
    /// Whether contact was lost after it was made.
    pub contact_lost: bool,
    /// The contact force when the observation ended: with a settled run, the force left on
    /// the body, N.
    pub final_force_n: f64,
    /// When the detector fired, s.
    pub detection_time_s: Option<f64>,
    /// When the stop took effect, s.
    pub stop_time_s: Option<f64>,
    /// Largest force from the stop on, N.
    pub peak_force_after_stop_n: Option<f64>,
    /// The stop's final reaction, once it began.
    pub after_stop: Option<AfterStop>,
    /// The detector (None without a stop).
    pub detector: Option<Detector>,
    /// The joints whose command reached the torque limit at some sample.
    pub saturated_joints: Vec<String>,
    /// The time trace, when asked for.
    pub trace: Option<ArmTrace>,
}

impl ArmImpactResult {
    /// What the assessment policy (`hpea_iso15066::assess_force`) needs of the run. The
    /// whole-arm run has no energy bound: it settles only at a fixed point, where the
    /// final force is every later force.
    pub fn observed_contact(&self) -> hpea_iso15066::ObservedContact {
        hpea_iso15066::ObservedContact {
            peak_force_n: self.peak_force_n,
            settled: self.settled,
            unsettled_reason: self.unsettled_reason.clone(),
            force_bound_n: None,
            final_force_n: self.final_force_n,
            stopped: self.after_stop.is_some(),
        }
    }
}

/// The partition of the joints into stuck (`S`) and free (`F`) for a stuck set: `M_FF^-1`
/// (in full-size coordinates, zero outside `F x F`).
struct Partition {
    inv_ff: Vec<f64>,
}

/// The per-run constants of the force evaluation.
struct Forces<'a> {
    n: usize,
    m: &'a [f64],
    g: Vec<f64>,
    a: Vec<f64>,
    t: [Vec<f64>; 2],
    law: ContactLaw<f64>,
    inv_m_body: Option<f64>,
    mu: f64,
    k_t: f64,
    fk: Vec<f64>,
    fs: Vec<f64>,
    kv: Vec<f64>,
    band: Vec<f64>,
    /// Cached partitions, indexed by the stuck set's bit mask.
    parts: Vec<Option<Partition>>,
    /// Work space: the generalized force `Q` and the joint friction torques.
    q: Vec<f64>,
    fric: Vec<f64>,
}

/// The integrated state.
#[derive(Clone)]
struct State {
    dq: Vec<f64>,
    w: Vec<f64>,
    acc: Vec<f64>,
    x_h: f64,
    v_h: f64,
    a_h: f64,
    /// Tangential anchor `s_0`.
    anchor: [f64; 2],
    f_n: f64,
    pen: f64,
    stuck: u64,
}

impl Forces<'_> {
    /// Computes `M_FF^-1` for the stuck set `stuck` once.
    fn ensure_partition(&mut self, stuck: u64) {
        let idx = stuck as usize;
        if self.parts[idx].is_some() {
            return;
        }
        let n = self.n;
        let free: Vec<usize> = (0..n).filter(|i| stuck & (1 << i) == 0).collect();
        let k = free.len();
        let mut inv_ff = vec![0.0; n * n];
        if k > 0 {
            let sub = DMatrix::from_fn(k, k, |r, c| self.m[free[r] * n + free[c]]);
            // `M` is positive definite (validated), so is every principal submatrix.
            let inv = sub
                .cholesky()
                .map(|c| c.inverse())
                .unwrap_or_else(|| DMatrix::zeros(k, k));
            for r in 0..k {
                for c in 0..k {
                    inv_ff[free[r] * n + free[c]] = inv[(r, c)];
                }
            }
        }
        self.parts[idx] = Some(Partition { inv_ff });
    }

    /// The accelerations and forces at `s.dq`, the (predicted) velocities `w`, `s.x_h` and
    /// the body's (predicted) velocity `v_h`, with the held torques `tau`; updates `s.acc`,
    /// `s.a_h`, `s.f_n`, `s.pen`, `s.stuck` and the tangential anchor (module docs).
    fn eval(&mut self, s: &mut State, w: &[f64], v_h: f64, tau: &[f64]) {
        let n = self.n;
        let mut pen = 0.0;
        let mut rate = 0.0;
        for i in 0..n {
            pen += self.a[i] * s.dq[i];
            rate += self.a[i] * w[i];
        }
        if self.inv_m_body.is_some() {
            pen -= s.x_h;
            rate -= v_h;
        }
        let f_n = self.law.force_n(pen, rate);
        s.pen = pen;
        s.f_n = f_n;
        s.a_h = self.inv_m_body.map_or(0.0, |inv| f_n * inv);
        // Friction across the normal: elastic up to mu F_n, then sliding.
        let mut f_t = [0.0; 2];
        if self.mu > 0.0 {
            let mut d = [0.0; 2];
            for (k, dk) in d.iter_mut().enumerate() {
                let mut sk = 0.0;
                for i in 0..n {
                    sk += self.t[k][i] * s.dq[i];
                }
                *dk = sk;
            }
            if f_n > 0.0 {
                let mut ft = [
                    -self.k_t * (d[0] - s.anchor[0]),
                    -self.k_t * (d[1] - s.anchor[1]),
                ];
                let mag = (ft[0] * ft[0] + ft[1] * ft[1]).sqrt();
                let cap = self.mu * f_n;
                if mag > cap {
                    let r = cap / mag;
                    ft = [ft[0] * r, ft[1] * r];
                    s.anchor = [d[0] + ft[0] / self.k_t, d[1] + ft[1] / self.k_t];
                }
                f_t = ft;
            } else {
                // Out of contact: nothing across the normal; the next touch starts unloaded.
                s.anchor = d;
            }
        }
        // Q = tau - g - a F_n + T^T F_t.
        let q = &mut self.q;
        for i in 0..n {
            q[i] = tau[i] - self.g[i] - self.a[i] * f_n
                + self.t[0][i] * f_t[0]
                + self.t[1][i] * f_t[1];
        }
        // Karnopp, coupled (module docs).
        let fric = &mut self.fric;
        let mut stuck: u64 = 0;
        for i in 0..n {
            if w[i].abs() > self.band[i] {
                fric[i] = self.fk[i].copysign(w[i]) + self.kv[i] * w[i];
            } else {
                fric[i] = 0.0;
                stuck |= 1 << i;
            }
        }
        loop {
            let idx = stuck as usize;
            if self.parts[idx].is_none() {
                self.ensure_partition(stuck);
            }
            let part = self.parts[idx].as_ref().expect("computed above");
            let (q, fric) = (&self.q, &mut self.fric);
            for r in 0..n {
                s.acc[r] = 0.0;
                if stuck & (1 << r) != 0 {
                    continue;
                }
                let row = &part.inv_ff[r * n..(r + 1) * n];
                let mut sum = 0.0;
                for c in 0..n {
                    if stuck & (1 << c) == 0 {
                        sum += row[c] * (q[c] - fric[c]);
                    }
                }
                s.acc[r] = sum;
            }
            let mut released = false;
            for i in 0..n {
                if stuck & (1 << i) == 0 {
                    continue;
                }
                let mut lambda = q[i];
                for j in 0..n {
                    lambda -= self.m[i * n + j] * s.acc[j];
                }
                if lambda.abs() < self.fs[i] {
                    fric[i] = lambda;
                } else {
                    fric[i] = self.fs[i].copysign(lambda);
                    stuck &= !(1 << i);
                    released = true;
                }
            }
            if !released {
                break;
            }
        }
        s.stuck = stuck;
    }
}

/// The controller's set point of one joint under a decelerating stop: from `x0`, `w0` at
/// `tau` after the stop took effect, deceleration `a`: position, velocity, acceleration and
/// whether it is at rest (as `hpea_impact::sim`'s ramp, per joint).
fn ramp_at(x0: f64, w0: f64, a_stop: f64, tau: f64) -> (f64, f64, f64, bool) {
    let t_rest = w0.abs() / a_stop;
    let a = -a_stop.copysign(w0);
    if tau < t_rest {
        (x0 + w0 * tau + 0.5 * a * tau * tau, w0 + a * tau, a, false)
    } else {
        (x0 + w0 * t_rest + 0.5 * a * t_rest * t_rest, 0.0, 0.0, true)
    }
}

fn clip(f: f64, limit: f64) -> (f64, bool) {
    if f > limit {
        (limit, true)
    } else if f < -limit {
        (-limit, true)
    } else {
        (f, false)
    }
}

/// Simulates the contact `arm` with `sim` (module docs).
///
/// # Errors
/// [`ArmError::InvalidParameter`] for inputs out of range; [`ArmError::NonFinite`] if the
/// integration blows up.
pub fn simulate(arm: &ArmContact, sim: &ArmSimulation) -> Result<ArmImpactResult, ArmError> {
    arm.validate()?;
    sim.validate()?;
    let n = arm.joints();
    let dt = sim.dt_s;
    let half_dt = 0.5 * dt;
    let sps = (sim.controller_period_s / dt).round() as u64;
    let observe_s = match sim.observe {
        Observe::Window(t) | Observe::Settled(t) => t,
    };
    let settle = matches!(sim.observe, Observe::Settled(_));
    let mut n_steps = (observe_s / dt - 1e-9).ceil().max(1.0) as u64;
    let m: Vec<f64> = (0..n * n)
        .map(|k| arm.mass_matrix_kg_m2[(k / n, k % n)])
        .collect();
    let drives = &arm.drives;
    let mut forces = Forces {
        n,
        m: &m,
        g: arm.gravity_torque_nm.iter().copied().collect(),
        a: arm.normal_jacobian_m.iter().copied().collect(),
        t: [
            arm.tangent_jacobian_m[0].iter().copied().collect(),
            arm.tangent_jacobian_m[1].iter().copied().collect(),
        ],
        law: arm.contact.law(),
        inv_m_body: match arm.body {
            BodySupport::Clamped => None,
            BodySupport::Free { effective_mass_kg } => Some(1.0 / effective_mass_kg),
        },
        mu: arm.tangential_friction_coefficient,
        k_t: TANGENTIAL_STIFFNESS_RATIO * arm.contact.series_stiffness_n_per_m,
        fk: drives.iter().map(|d| d.kinetic_friction_nm).collect(),
        fs: drives.iter().map(|d| d.static_friction_nm).collect(),
        kv: drives
            .iter()
            .map(|d| d.viscous_friction_nm_s_per_rad)
            .collect(),
        band: drives
            .iter()
            .map(|d| d.zero_velocity_band_rad_per_s)
            .collect(),
        parts: (0..1usize << n).map(|_| None).collect(),
        q: vec![0.0; n],
        fric: vec![0.0; n],
    };
    let on = sim.controllers_enabled;
    let g_hat: Vec<f64> = if on && arm.gravity_compensation {
        forces.g.clone()
    } else {
        vec![0.0; n]
    };
    let w0: Vec<f64> = arm.joint_velocity_rad_per_s.iter().copied().collect();
    // The initial tracking error (as the lumped model's steady lag, per joint).
    let e0: Vec<f64> = (0..n)
        .map(|i| {
            let d = &drives[i];
            match sim.initial_state {
                InitialState::SteadyLag if on && d.position_gain_nm_per_rad > 0.0 => {
                    let resist = if w0[i].abs() > d.zero_velocity_band_rad_per_s {
                        d.kinetic_friction_nm.copysign(w0[i])
                            + d.viscous_friction_nm_s_per_rad * w0[i]
                    } else {
                        0.0
                    };
                    -(resist - d.feedforward_torque_nm) / d.position_gain_nm_per_rad
                }
                _ => 0.0,
            }
        })
        .collect();
    let command = |i: usize, e: f64, de: f64, a_ff: f64| -> (f64, bool) {
        if !on {
            return (0.0, false);
        }
        let d = &drives[i];
        clip(
            g_hat[i] + a_ff + d.feedforward_torque_nm
                - d.position_gain_nm_per_rad * e
                - d.derivative_gain_nm_s_per_rad * de,
            d.torque_limit_nm,
        )
    };
    let mut tau: Vec<f64> = (0..n).map(|i| command(i, e0[i], 0.0, 0.0).0).collect();
    let mut st = State {
        dq: vec![0.0; n],
        w: w0.clone(),
        acc: vec![0.0; n],
        x_h: 0.0,
        v_h: 0.0,
        a_h: 0.0,
        anchor: [0.0; 2],
        f_n: 0.0,
        pen: 0.0,
        stuck: 0,
    };
    {
        let (w, v_h) = (st.w.clone(), st.v_h);
        forces.eval(&mut st, &w, v_h, &tau);
    }
    let stop = sim.stop.as_ref();
    let observer_threshold = stop.and_then(|s| s.effective_observer_threshold_nm());
    // The momentum observer per joint (`p = M w`, frozen M).
    let p_of = |w: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| (0..n).map(|j| m[i * n + j] * w[j]).sum())
            .collect()
    };
    let p0 = p_of(&w0);
    let mut obs_integral = vec![0.0; n];
    let mut obs_rate = vec![0.0; n];
    let mut residual = vec![0.0; n];
    let mut detection: Option<f64> = None;
    let mut stop_step: Option<u64> = None;
    let mut stopped: Option<(Vec<f64>, AfterStop)> = None;
    let mut ramp: Option<(u64, Vec<f64>)> = None;
    let mut reaction_began = false;
    let mut brakes_on = false;
    let mut peak_after_stop: Option<f64> = None;
    let mut saturated = vec![false; n];
    let mut trace = sim.record_trace.then(ArmTrace::default);
    let record = |trace: &mut Option<ArmTrace>, t: f64, st: &State| {
        if let Some(tr) = trace.as_mut() {
            tr.time_s.push(t);
            tr.force_n.push(st.f_n);
            tr.indentation_m.push(st.pen);
            tr.joint_displacement_rad.push(st.dq.clone());
            tr.joint_velocity_rad_per_s.push(st.w.clone());
        }
    };
    record(&mut trace, 0.0, &st);
    let (mut peak, mut t_peak, mut first_peak) = (st.f_n, 0.0, st.f_n);
    let mut max_pen = st.pen.max(0.0);
    let (mut in_contact, mut lost) = (st.pen > 0.0, false);
    let mut settled_at: Option<u64> = None;
    let mut separated_since: Option<u64> = None;
    // The largest contact force since the last sample (zero: no contact in between).
    let mut peak_in_sample = 0.0f64;
    let mut unstable: Option<String> = None;
    // The previous sample's joint positions and held torques, when it passed the rest test.
    let mut last: Option<(Vec<f64>, [f64; 2], Vec<f64>)> = None;
    let mut step: u64 = 0;
    let mut wp = vec![0.0; n];
    let mut vh = vec![0.0; n];
    while step < n_steps {
        let t = step as f64 * dt;
        if step % sps == 0 {
            // Non-finite state.
            if let Some((k, v)) = st
                .dq
                .iter()
                .chain(st.w.iter())
                .enumerate()
                .find(|(_, v)| !v.is_finite())
            {
                return Err(ArmError::NonFinite {
                    time_s: t,
                    variable: if k < n {
                        format!("q[{k}]")
                    } else {
                        format!("q'[{}]", k - n)
                    },
                    value: *v,
                });
            }
            // The observer's estimate at this sample.
            if observer_threshold.is_some() {
                let p = p_of(&st.w);
                for i in 0..n {
                    obs_integral[i] += sim.controller_period_s * obs_rate[i];
                    residual[i] = stop.map_or(0.0, |s| s.observer_gain_per_s)
                        * (p[i] - p0[i] - obs_integral[i]);
                }
            }
            if let (Some(p), None) = (stop, detection) {
                let mut pe = 0.0;
                for i in 0..n {
                    pe += forces.a[i] * (st.dq[i] - (-e0[i] + w0[i] * t));
                }
                if p.fires(st.f_n, pe) || residual.iter().any(|&r| p.observer_fires(r)) {
                    detection = Some(t);
                    let samples = (p.reaction_time_s / sim.controller_period_s - 1e-9)
                        .ceil()
                        .max(0.0) as u64;
                    stop_step = Some(step + samples * sps);
                    // Watch the stop to its end: the deceleration of categories 1 and 2
                    // lasts until the slowest joint's desired motion is at rest.
                    if settle {
                        let ramp_s =
                            if matches!(p.category, Some(StopCategory::One | StopCategory::Two)) {
                                (0..n)
                                    .map(|i| w0[i].abs() / drives[i].stop_deceleration_rad_per_s2)
                                    .fold(0.0, f64::max)
                            } else {
                                0.0
                            };
                        let end_s = (t
                            + samples as f64 * sim.controller_period_s
                            + ramp_s
                            + crate::model::STOP_SETTLE_MARGIN_S)
                            .min(crate::model::MAX_OBSERVATION_S);
                        n_steps = n_steps.max((end_s / dt).ceil() as u64);
                    }
                }
            }
            if stopped.is_none() && stop_step == Some(step) {
                let after = stop.map_or(AfterStop::Track, |p| p.final_reaction());
                let x_s: Vec<f64> = (0..n).map(|i| -e0[i] + w0[i] * t).collect();
                peak_after_stop = Some(st.f_n);
                if matches!(
                    stop.and_then(|s| s.category),
                    Some(StopCategory::One | StopCategory::Two)
                ) {
                    ramp = Some((step, x_s.clone()));
                } else {
                    reaction_began = true;
                }
                stopped = Some((x_s, after));
            }
            // Categories 1 and 2: once every joint's desired motion is at rest, the final
            // reaction begins there.
            if let Some((n0, x0)) = &ramp {
                let tau_s = t - *n0 as f64 * dt;
                let rest: Vec<(f64, bool)> = (0..n)
                    .map(|i| {
                        let (x, _, _, r) =
                            ramp_at(x0[i], w0[i], drives[i].stop_deceleration_rad_per_s2, tau_s);
                        (x, r || w0[i] == 0.0)
                    })
                    .collect();
                if rest.iter().all(|r| r.1) {
                    ramp = None;
                    reaction_began = true;
                    if let Some((x, _)) = stopped.as_mut() {
                        *x = rest.iter().map(|r| r.0).collect();
                    }
                }
            }
            // Set points and commands.
            let mut new_tau = vec![0.0; n];
            let mut a_d = vec![0.0; n];
            let mut x_d = vec![0.0; n];
            let mut v_d = vec![0.0; n];
            let mut power_off = false;
            let mut sat_now = false;
            match (&ramp, &stopped) {
                (Some((n0, x0)), _) => {
                    let tau_s = t - *n0 as f64 * dt;
                    for i in 0..n {
                        let (x, v, a, _) =
                            ramp_at(x0[i], w0[i], drives[i].stop_deceleration_rad_per_s2, tau_s);
                        (x_d[i], v_d[i], a_d[i]) = (x, v, a);
                    }
                }
                (None, Some((x, after))) => {
                    x_d.clone_from(x);
                    power_off = matches!(after, AfterStop::Vent | AfterStop::Hold);
                }
                (None, None) => {
                    for i in 0..n {
                        x_d[i] = -e0[i] + w0[i] * t;
                        v_d[i] = w0[i];
                    }
                }
            }
            // Power removed: the holding brakes engage (they add to every joint's friction).
            if power_off && !brakes_on {
                brakes_on = true;
                for (i, d) in drives.iter().enumerate() {
                    forces.fk[i] += d.brake_torque_nm;
                    forces.fs[i] += d.brake_torque_nm;
                }
            }
            let any_a = a_d.iter().any(|&a| a != 0.0);
            for i in 0..n {
                if power_off {
                    new_tau[i] = 0.0;
                    continue;
                }
                let a_ff = if any_a {
                    (0..n).map(|j| m[i * n + j] * a_d[j]).sum()
                } else {
                    0.0
                };
                let (c, sat) = command(i, st.dq[i] - x_d[i], st.w[i] - v_d[i], a_ff);
                saturated[i] |= sat;
                sat_now |= sat;
                new_tau[i] = c;
            }
            tau = new_tau;
            // Re-evaluated at every sample with the velocities of the state (as the lumped
            // model does), not the predicted ones of the last step.
            {
                let (w, v_h) = (st.w.clone(), st.v_h);
                forces.eval(&mut st, &w, v_h, &tau);
            }
            // The force the observer takes as held until the next sample.
            if observer_threshold.is_some() {
                for i in 0..n {
                    let d = &drives[i];
                    let f_nom = if st.w[i].abs() > d.zero_velocity_band_rad_per_s {
                        d.kinetic_friction_nm.copysign(st.w[i])
                            + d.viscous_friction_nm_s_per_rad * st.w[i]
                    } else {
                        0.0
                    };
                    obs_rate[i] = tau[i] - forces.g[i] - f_nom + residual[i];
                }
            }
            // The rest test (module docs).
            if settle {
                let drive_fixed = if stop.is_some() {
                    reaction_began && ramp.is_none()
                } else {
                    // No stop: the set point keeps moving; the drive is fixed only where
                    // every moving joint's command is saturated in its direction of motion.
                    (0..n).all(|i| {
                        w0[i] == 0.0 || !on || tau[i] == drives[i].torque_limit_nm.copysign(w0[i])
                    })
                };
                let all_stuck = st.w.iter().all(|&w| w == 0.0);
                // A free body out of contact and not moving back never returns: nothing acts
                // on it.
                let body_ok = match arm.body {
                    BodySupport::Clamped => true,
                    BodySupport::Free { .. } => st.pen <= 0.0 && st.v_h >= 0.0,
                };
                // A free body that has separated and moves away faster than the arm's
                // set point and the arm itself approach, with no drive saturated, for the
                // hold time: it is gone for good (as the lumped model's `separated`).
                if let BodySupport::Free { .. } = arm.body {
                    let mut arm_rate = 0.0;
                    let mut set_rate = 0.0;
                    for i in 0..n {
                        arm_rate += forces.a[i] * st.w[i];
                        set_rate += forces.a[i] * v_d[i];
                    }
                    let gone = st.pen <= 0.0
                        && peak_in_sample == 0.0
                        && !sat_now
                        && st.v_h > arm_rate + 1e-3
                        && st.v_h >= set_rate;
                    if gone {
                        let since = *separated_since.get_or_insert(step);
                        if (step - since) as f64 * dt >= sim.hold_s - 0.5 * dt {
                            settled_at = Some(step);
                            break;
                        }
                    } else {
                        separated_since = None;
                    }
                }
                if drive_fixed && all_stuck && body_ok {
                    if last.as_ref().is_some_and(|(dq, anchor, held)| {
                        *dq == st.dq && *anchor == st.anchor && *held == tau
                    }) {
                        settled_at = Some(step);
                        break;
                    }
                    last = Some((st.dq.clone(), st.anchor, tau.clone()));
                } else {
                    last = None;
                }
            }
            // Unbounded response.
            if st.pen.abs() > sim.max_excursion {
                unstable = Some(format!(
                    "the response grows without bound (unstable): at {t:.3} s the indentation is {:.3} m, beyond simulation.settling.max_excursion_m = {}",
                    st.pen, sim.max_excursion
                ));
                break;
            }
            if let Some(i) = st
                .dq
                .iter()
                .position(|x| x.abs() > sim.max_joint_excursion_rad)
            {
                unstable = Some(format!(
                    "at {t:.3} s joint `{}` has moved {:.3} rad from the contact pose, beyond the {} rad the geometry frozen at onset describes (the arm slides along or yields to the body)",
                    drives[i].name, st.dq[i], sim.max_joint_excursion_rad
                ));
                break;
            }
            peak_in_sample = 0.0;
        }
        // One step (module docs).
        for i in 0..n {
            vh[i] = st.w[i] + st.acc[i] * half_dt;
            st.dq[i] += vh[i] * dt;
            wp[i] = vh[i] + st.acc[i] * half_dt;
        }
        let vh_h = st.v_h + st.a_h * half_dt;
        st.x_h += vh_h * dt;
        let vp_h = vh_h + st.a_h * half_dt;
        forces.eval(&mut st, &wp, vp_h, &tau);
        for i in 0..n {
            st.w[i] = if st.stuck & (1 << i) != 0 {
                0.0
            } else {
                vh[i] + st.acc[i] * half_dt
            };
        }
        st.v_h = vh_h + st.a_h * half_dt;
        step += 1;
        let t1 = step as f64 * dt;
        record(&mut trace, t1, &st);
        let touching = st.pen > 0.0;
        peak_in_sample = peak_in_sample.max(st.f_n);
        if touching {
            if st.f_n > peak {
                peak = st.f_n;
                t_peak = t1;
            }
            if !lost && st.f_n > first_peak {
                first_peak = st.f_n;
            }
            max_pen = max_pen.max(st.pen);
            if let Some(p) = peak_after_stop.as_mut() {
                *p = p.max(st.f_n);
            }
        } else if in_contact {
            lost = true;
        }
        in_contact = touching;
    }
    let observed_s = step as f64 * dt;
    let settled = settle && settled_at.is_some();
    let unsettled_reason = if settled || !settle {
        None
    } else if let Some(u) = unstable {
        Some(u)
    } else {
        Some(format!(
            "the whole arm had not come to rest within {} s (simulation.settling.max_observation_s){}",
            hpea_fmt::short(observe_s),
            match (stop, stopped.is_some()) {
                (Some(_), false) => ": the protective stop never took effect",
                _ => "",
            }
        ))
    };
    Ok(ArmImpactResult {
        approach_speed_m_per_s: arm.approach_speed_m_per_s(),
        observed_s,
        settled,
        unsettled_reason,
        peak_force_n: peak,
        time_of_peak_s: t_peak,
        first_contact_peak_force_n: first_peak,
        max_indentation_m: max_pen,
        contact_lost: lost,
        final_force_n: st.f_n,
        detection_time_s: detection,
        stop_time_s: stop_step
            .filter(|_| stopped.is_some())
            .map(|s| s as f64 * dt),
        peak_force_after_stop_n: peak_after_stop,
        after_stop: stopped.as_ref().map(|s| s.1),
        detector: stop.and_then(|s| s.detector()),
        saturated_joints: drives
            .iter()
            .zip(&saturated)
            .filter(|(_, &s)| s)
            .map(|(d, _)| d.name.clone())
            .collect(),
        trace,
    })
}
