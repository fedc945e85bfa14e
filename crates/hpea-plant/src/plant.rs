//! The simulated actuator: state, one integration step, sensors.
//!
//! # Scheme
//! Fixed step `dt` (default 10 us, a whole fraction of the PWM period). Each step:
//!
//! 1. valve flows from the pressures at the start of the step: averaged over the PWM period,
//!    or, for explicit switching, with each valve open or shut at the middle of the step;
//! 2. chamber pressures (eq. 6, or the polytropic variant) by forward Euler;
//! 3. rotational dynamics (eq. 1) by semi-implicit (symplectic) Euler, `omega` first, then
//!    `theta` with the new `omega`, with Karnopp friction: inside the zero-velocity band the
//!    joint sticks (`omega = 0` exactly) while the net torque stays below breakaway;
//! 4. the analogue 95 Hz pressure filters, integrated exactly for a piecewise-constant input.
//!
//! The stroke ends are inelastic stops. Pressures are not clamped: the valve laws drive them
//! towards atmosphere and supply, and adiabatic compression by a moving piston can push a
//! chamber above supply (by hundreds of kPa when the arm slams into a stroke end), which is
//! physical.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::PlantError;
use crate::motor::MotorMap;
use crate::params::{PlantParams, Switching, Thermodynamics, GRAVITY_M_PER_S2};
use crate::valve::{FlowFrom, FlowLaw, PwmValve};

/// What the controller commands: supply-valve duties (the exhaust valves get `1 - u`) and
/// the motor amplifier command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// CG1 supply-valve duty in [0, 1].
    pub duty_cg1: f64,
    /// CG2 supply-valve duty in [0, 1].
    pub duty_cg2: f64,
    /// Motor command in volts.
    pub motor_command_v: f64,
    /// Shut every valve (supply and exhaust of both groups): the air is locked in the
    /// chambers (used by protective stops that hold pressure and by the locked-valve
    /// stiffness test). Overrides the duties.
    pub shut_all_valves: bool,
}

impl Inputs {
    /// Duty `duty` on `group`'s supply valve (its exhaust gets `1 - duty`), the other group
    /// vented (duty 0), the motor off: how the valve identification and the pressure
    /// experiments drive one chamber group.
    pub fn one_group(group: crate::ChamberGroup, duty: f64) -> Inputs {
        let (duty_cg1, duty_cg2) = group.pick((duty, 0.0), (0.0, duty));
        Inputs {
            duty_cg1,
            duty_cg2,
            motor_command_v: 0.0,
            ..Default::default()
        }
    }
}

/// A constrained body (the head) in contact with the link's cover at `distance_m` from the
/// axis: the cover touches it when the link reaches `surface_angle_rad`; the penetration is
/// `d_i (theta - theta_s)` along the arc (small-displacement) and the contact torque
/// `-F d_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointContact {
    /// Link angle at which the cover touches the undeformed head.
    pub surface_angle_rad: f64,
    /// Contact distance `d_i` from the axis.
    pub distance_m: f64,
    /// The contact law (eqs. 40-41, optional damping).
    pub model: hpea_contact::ContactModel,
}

/// What the controller can measure at a sample instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    /// Encoder angle, quantised to whole counts.
    pub theta_rad: f64,
    /// Filtered (and, if configured, noisy) CG1 pressure, absolute.
    pub p1_pa: f64,
    /// Filtered CG2 pressure.
    pub p2_pa: f64,
}

/// The true state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Simulated time.
    pub time_s: f64,
    /// Link angle (0 down, positive clockwise).
    pub theta_rad: f64,
    /// Angular velocity.
    pub omega_rad_per_s: f64,
    /// CG1 pressure, absolute.
    pub p1_pa: f64,
    /// CG2 pressure, absolute.
    pub p2_pa: f64,
}

/// Torques and flows of the last step, for traces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    /// Pneumatic torque, eq. 2.
    pub pneumatic_torque_nm: f64,
    /// Motor torque, eq. 9 (after the peak limit).
    pub motor_torque_nm: f64,
    /// Gravity torque, eq. 10.
    pub gravity_torque_nm: f64,
    /// Friction torque.
    pub friction_torque_nm: f64,
    /// Net mass flow into CG1.
    pub mdot_cg1_kg_per_s: f64,
    /// Net mass flow into CG2.
    pub mdot_cg2_kg_per_s: f64,
    /// Contact force on the head (zero without a contact).
    pub contact_force_n: f64,
}

/// `sin(theta)` for the gravity torque `gravity_nm * sin(theta)` of eq. 10, evaluated near
/// an anchor angle `theta_a` whose sine and cosine are kept (the library's, computed when
/// the anchor is set): with `d = theta - theta_a`,
///
/// `sin(theta) = sin(theta_a) cos(d) + cos(theta_a) sin(d)
///             = sin(theta_a) + cos(theta_a) d - sin(theta_a) (1 - cos d) - cos(theta_a) (d - sin d)`,
///
/// with `1 - cos d` and `d - sin d` by their Taylor series to `d^6` and `d^7`: for
/// `|d| <= ANCHOR_SPAN_RAD` (1/64 rad) the first terms left out, `d^8/8!` and `d^9/9!`,
/// are below 1e-19, far below the rounding of the result (a few units in the last place,
/// against the library's one; the unit test holds it within 4e-16 of `sin`). An angle
/// farther than that from the anchor becomes the new anchor (its sine is then the
/// library's exactly); a moving arm re-anchors every 1/64 rad (every few hundred steps).
/// The point is the latency: the step's chain from one angle to the next then holds a few
/// multiplications instead of a library call.
///
/// Without a payload (`gravity_nm` zero) the product is a zero whose sign is the sign of
/// `sin(theta)`, which for `|theta| < pi` is the sign of `theta` (signed zeros included):
/// `theta` itself then gives the same product bit for bit, without evaluating the sine.
#[derive(Debug, Clone, Copy, PartialEq)]
struct GravitySine {
    /// `theta_a`.
    anchor_rad: f64,
    /// `sin(theta_a)`.
    sin_anchor: f64,
    /// `cos(theta_a)`.
    cos_anchor: f64,
}

/// How far from its anchor [`GravitySine`] evaluates the sine by the series.
const ANCHOR_SPAN_RAD: f64 = 1.0 / 64.0;

impl GravitySine {
    fn new(theta_rad: f64) -> Self {
        GravitySine {
            anchor_rad: theta_rad,
            sin_anchor: sine(theta_rad),
            cos_anchor: cosine(theta_rad),
        }
    }

    /// The factor that multiplies `gravity_nm` in eq. 10.
    #[inline(always)]
    fn factor(&mut self, gravity_nm: f64, theta_rad: f64) -> f64 {
        if gravity_nm == 0.0 && theta_rad.abs() < std::f64::consts::PI {
            theta_rad
        } else {
            self.sin(theta_rad)
        }
    }

    /// `sin(theta_rad)`, re-anchoring when `theta_rad` is too far from the anchor (or NaN).
    #[inline(always)]
    fn sin(&mut self, theta_rad: f64) -> f64 {
        let d = theta_rad - self.anchor_rad;
        if d.abs() > ANCHOR_SPAN_RAD || d.is_nan() {
            *self = GravitySine::new(theta_rad);
            return self.sin_anchor;
        }
        let u = d * d;
        let u2 = u * u;
        // 1 - cos d = d^2/2 - d^4/24 + d^6/720, d - sin d = d^3/6 - d^5/120 + d^7/5040.
        let one_minus_cos = u * 0.5 - u2 * (1.0 / 24.0 - u * (1.0 / 720.0));
        let d_minus_sin = (d * u) * ((1.0 / 6.0 - u * (1.0 / 120.0)) + u2 * (1.0 / 5040.0));
        let (s, c) = (self.sin_anchor, self.cos_anchor);
        s + (c * d - (s * one_minus_cos + c * d_minus_sin))
    }
}

/// Zero, the speed of a joint whose speed crosses zero within a step, behind a cold call:
/// the optimiser then keeps the crossing test a branch (crossings are rare) rather than a
/// select on the latency chain of the speed. The value is the same `0.0`.
#[cold]
#[inline(never)]
fn stopped_rad_per_s() -> f64 {
    0.0
}

/// `sin(x)` behind a call the optimiser does not inline: the sine intrinsic may be
/// executed speculatively, which would evaluate it on the payload-free path too.
#[inline(never)]
fn sine(x: f64) -> f64 {
    x.sin()
}

/// `cos(x)`, not inlined for the same reason as [`sine`].
#[inline(never)]
fn cosine(x: f64) -> f64 {
    x.cos()
}

/// A chamber group's pressure law, eq. 6 (adiabatic, `P' = (k R T mdot - k P V') / V`) or
/// the polytropic variant (`P' = (R T / V)(alpha_in mdot_in - alpha_out mdot_out) -
/// alpha P V' / V`; eq. 6 is `alpha_in = alpha_out = alpha = k`), in the form the
/// forward-Euler step `P(t + dt) = P + dt P'` takes when the terms are regrouped:
///
/// `P(t + dt) = P (1 - alpha dt V'/V) + (R T alpha_in dt / V) mdot_in - (R T alpha_out dt / V) mdot_out`.
///
/// The same step, rounded differently (a few units in the last place): what depends only on
/// the volume and its rate (`1/V` and the two factors) is computed off the latency chain
/// from one pressure to the next, which then holds no division.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ChamberLaw {
    /// `R T alpha_in dt` (eq. 6: `k R T dt`).
    inflow_pa_m3_per_kg: f64,
    /// `R T alpha_out dt` (eq. 6: `k R T dt`).
    outflow_pa_m3_per_kg: f64,
    /// `alpha dt` (eq. 6: `k dt`).
    compression_s: f64,
}

impl ChamberLaw {
    fn new(air: &crate::params::AirParams, dt_s: f64) -> Self {
        let rt = air.gas_constant_j_per_kg_k * air.temperature_k;
        let (alpha_in, alpha_out, alpha) = match air.thermodynamics {
            Thermodynamics::Adiabatic => {
                let k = air.heat_capacity_ratio;
                (k, k, k)
            }
            Thermodynamics::Polytropic {
                alpha_in,
                alpha_out,
                alpha,
            } => (alpha_in, alpha_out, alpha),
        };
        ChamberLaw {
            inflow_pa_m3_per_kg: rt * alpha_in * dt_s,
            outflow_pa_m3_per_kg: rt * alpha_out * dt_s,
            compression_s: alpha * dt_s,
        }
    }

    /// The factors of the step at the volume `v` and its rate `v_dot`
    /// ([`ChamberStep::pressure_pa`] takes the pressure and the flows).
    #[inline(always)]
    fn at_volume(&self, v: f64, v_dot: f64) -> ChamberStep {
        let per_volume = 1.0 / v;
        ChamberStep {
            kept: 1.0 - self.compression_s * v_dot * per_volume,
            gain_in: self.inflow_pa_m3_per_kg * per_volume,
            gain_out: self.outflow_pa_m3_per_kg * per_volume,
        }
    }
}

/// [`ChamberLaw`]'s step at one volume and volume rate: `P (1 - alpha dt V'/V)` is
/// `P kept`, `R T alpha_in dt / V` is `gain_in`, `R T alpha_out dt / V` is `gain_out`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ChamberStep {
    kept: f64,
    gain_in: f64,
    gain_out: f64,
}

impl ChamberStep {
    /// The pressure one step on, from the pressure `p` and the mass flows in and out.
    #[inline(always)]
    fn pressure_pa(&self, p: f64, m_in: f64, m_out: f64) -> f64 {
        p * self.kept + (self.gain_in * m_in - self.gain_out * m_out)
    }
}

/// What a step takes from the link angle and speed at its start alone: both chambers'
/// [`ChamberStep`] (eqs. 6, 7), the gravity factor and torque (eq. 10) and the contact's
/// force and torque. While the joint is held still (stuck, locked or against a stroke
/// end: the angle and the speed the same bits from one step to the next) these are the
/// same from step to step and [`Plant::run`] keeps them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FromAngle {
    chambers: [ChamberStep; 2],
    sin_theta: f64,
    tau_g: f64,
    contact_force: f64,
    tau_contact: f64,
}

/// `b` where it is larger than `a` (so NaN never), else `a`: one instruction (`maxsd`).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// A chamber group's valve states (supply, exhaust) and the time before which they hold.
type SwitchStates = ((bool, bool), f64);

/// How many runs [`Model::rest_run`] took in each pair of flow forms, `5 F1 + F2` (the
/// tests check that every form was met).
#[cfg(test)]
static REST_FORMS: [std::sync::atomic::AtomicUsize; 25] =
    [const { std::sync::atomic::AtomicUsize::new(0) }; 25];

/// How many runs [`Model::move_run`] took in each pair of flow forms, `5 F1 + F2` (the
/// tests check that every form was met).
#[cfg(test)]
static MOVE_FORMS: [std::sync::atomic::AtomicUsize; 25] =
    [const { std::sync::atomic::AtomicUsize::new(0) }; 25];

/// `$body` with the constants `$f1` and `$f2` the flow forms `$forms` (a pair of the forms
/// [`SHUT`], [`SUPPLY`], [`EXHAUST`], [`BOTH`], or else [`AVERAGED`] for both): one
/// instance of `$body` for each pair, chosen by one `match`.
macro_rules! by_flow_forms {
    ($forms:expr, $f1:ident, $f2:ident => $body:expr) => {
        by_flow_forms!(@pairs $forms, $f1, $f2, $body;
            (SHUT, SHUT), (SHUT, SUPPLY), (SHUT, EXHAUST), (SHUT, BOTH),
            (SUPPLY, SHUT), (SUPPLY, SUPPLY), (SUPPLY, EXHAUST), (SUPPLY, BOTH),
            (EXHAUST, SHUT), (EXHAUST, SUPPLY), (EXHAUST, EXHAUST), (EXHAUST, BOTH),
            (BOTH, SHUT), (BOTH, SUPPLY), (BOTH, EXHAUST), (BOTH, BOTH))
    };
    (@pairs $forms:expr, $f1:ident, $f2:ident, $body:expr; $(($a:ident, $b:ident)),*) => {
        match $forms {
            $(($a, $b) => {
                const $f1: u8 = $a;
                const $f2: u8 = $b;
                $body
            })*
            _ => {
                const $f1: u8 = AVERAGED;
                const $f2: u8 = AVERAGED;
                $body
            }
        }
    };
}

/// The instant before which neither valve pair's kept states need a look-up (averaged
/// switching: never).
#[inline(always)]
fn valves_until(c: &Carried) -> f64 {
    let [(_, a), (_, b)] = c.switch_states;
    if b < a {
        b
    } else {
        a
    }
}

/// [`Model::flow_of`]: every valve of the chamber group shut.
const SHUT: u8 = 0;
/// [`Model::flow_of`]: the supply valve open, the exhaust valve shut.
const SUPPLY: u8 = 1;
/// [`Model::flow_of`]: the exhaust valve open, the supply valve shut.
const EXHAUST: u8 = 2;
/// [`Model::flow_of`]: both valves open.
const BOTH: u8 = 3;
/// [`Model::flow_of`]: the valves averaged over the PWM period.
const AVERAGED: u8 = 4;

/// What one step hands to the next: the state, the filters, the sine's anchor, the valve
/// states and the last step's outputs. [`Plant::run`] keeps it in locals for a run of
/// steps and stores it in the plant at the end.
#[derive(Debug, Clone, Copy)]
struct Carried {
    state: PlantState,
    filtered: (f64, f64),
    gravity_sine: GravitySine,
    switch_states: [SwitchStates; 2],
    out: Outputs,
    /// The joint held still: what the next step takes from its angle and speed (the same
    /// bits as this step's), with the gravity factor the next evaluation of
    /// [`GravitySine::factor`] gives, and whether the step that held it rested (locked, or
    /// stuck by the stick test: [`Plant::rest_step`]); `None` when it moves. The inputs
    /// ([`Plant::set_inputs`]) change neither: what the angle gives does not depend on them,
    /// and the stick test is made at every step with the torques of that step.
    still: Option<(FromAngle, bool)>,
}

/// The plant's parameters, what is computed from them, and what the caller sets between
/// runs of steps (inputs, valve commands, lock, prescribed motion, contact): what a step
/// reads and does not change.
#[derive(Debug, Clone)]
struct Model {
    p: PlantParams,
    /// The cylinders' geometry (eqs. 2, 7), computed once.
    geometry: hpea_pneumatics::RackAndPinion,
    /// The valves' ISO 6358 law at the air temperature, its constant factors computed once.
    flow: FlowLaw,
    /// The same law from the supply pressure (the supply valves), its products kept.
    supply_flow: FlowFrom,
    /// `r_p A_g` of eq. 2 (the pneumatic torque per pascal of `P1 - P2`).
    torque_per_pa_nm: f64,
    /// Eq. 6 (or the polytropic variant) as the forward-Euler step uses it, its constant
    /// factors computed once.
    chamber: ChamberLaw,
    /// `d_p m_p g` of eq. 10, so that the gravity torque is `gravity_nm * sin(theta)`.
    gravity_nm: f64,
    inertia_kg_m2: f64,
    /// `dt / I_total`: the step's change of `omega` per newton metre of net torque.
    dt_per_inertia_s_per_kg_m2: f64,
    /// `d_p m_p g dt / I_total`: the step's change of `omega` per unit of `sin(theta)`.
    gravity_dt_per_inertia_rad_per_s: f64,
    limits_rad: (f64, f64),
    /// The Karnopp breakaway torques, positive and negative: the static friction, or the
    /// kinetic one where that is larger.
    breakaway_nm: (f64, f64),
    filter_gain: f64,
    encoder_step_rad: f64,
    motor: MotorMap,
    noise: Option<(ChaCha8Rng, Normal<f64>)>,
    inputs: Inputs,
    /// The motor torque of `inputs` (eq. 9, within the peak torque): constant between two
    /// commands, so computed when they are set.
    motor_torque_nm: f64,
    /// The PWM command of each group's supply valve (CG1, CG2); each exhaust valve is its
    /// complement (commanded open for `1 - u`).
    valves: [PwmValve; 2],
    /// Explicit switching: the opening and closing delays (zero for averaged switching).
    switching_delays_s: (f64, f64),
    locked_at_rad: Option<f64>,
    prescribed_omega: Option<f64>,
    contact: Option<JointContact>,
}

/// The simulated HPEA.
#[derive(Debug, Clone)]
pub struct Plant {
    /// What a step reads.
    m: Model,
    /// What a step changes (a run of steps keeps it in locals).
    c: Carried,
}

impl Plant {
    /// A plant at `theta0_rad`, at rest, with the chamber pressures that balance gravity
    /// symmetrically about the mid pressure (eqs. 14-16 with the gravity torque).
    pub fn at_rest(params: &PlantParams, theta0_rad: f64) -> Result<Self, PlantError> {
        params.validate()?;
        let m = &params.mechanics;
        let tau_g = m.payload_distance_m * m.payload_mass_kg * GRAVITY_M_PER_S2 * theta0_rad.sin();
        let dp = params
            .cylinders
            .rack_and_pinion()
            .pressure_difference_pa(tau_g);
        let mid = params.air.supply().mid_pressure_pa();
        Self::new(params, theta0_rad, mid + 0.5 * dp, mid - 0.5 * dp)
    }

    /// A plant at rest at `theta0_rad` with the given chamber pressures.
    pub fn new(
        params: &PlantParams,
        theta0_rad: f64,
        p1_pa: f64,
        p2_pa: f64,
    ) -> Result<Self, PlantError> {
        params.validate()?;
        let limits = params.cylinders.angle_limits_rad();
        if !(theta0_rad.is_finite() && theta0_rad >= limits.0 && theta0_rad <= limits.1) {
            return Err(PlantError::invalid(
                "initial angle",
                theta0_rad,
                &format!("within the stroke, [{:.4}, {:.4}] rad", limits.0, limits.1),
            ));
        }
        let a = &params.air;
        for (name, p) in [
            ("initial CG1 pressure", p1_pa),
            ("initial CG2 pressure", p2_pa),
        ] {
            if !(p.is_finite() && p >= a.atmospheric_pressure_pa && p <= a.supply_pressure_pa) {
                return Err(PlantError::invalid(
                    name,
                    p,
                    &format!(
                        "between atmosphere {} Pa and supply {} Pa",
                        a.atmospheric_pressure_pa, a.supply_pressure_pa
                    ),
                ));
            }
        }
        let s = &params.sensors;
        let noise = (s.pressure_noise_pa > 0.0).then(|| {
            (
                ChaCha8Rng::seed_from_u64(s.noise_seed),
                Normal::new(0.0, s.pressure_noise_pa).expect("validated standard deviation"),
            )
        });
        let dt = params.integration.dt_s;
        let motor = MotorMap::new(&params.motor.calibration_v_nm)?;
        let mech = &params.mechanics;
        let m = Model {
            geometry: params.cylinders.rack_and_pinion(),
            flow: FlowLaw::new(&params.valves, params.air.temperature_k),
            supply_flow: FlowFrom::new(
                FlowLaw::new(&params.valves, params.air.temperature_k),
                params.air.supply_pressure_pa,
            ),
            torque_per_pa_nm: {
                let g = params.cylinders.rack_and_pinion();
                g.pinion_radius_m * g.chamber_area_m2
            },
            chamber: ChamberLaw::new(&params.air, dt),
            dt_per_inertia_s_per_kg_m2: dt / params.total_inertia_kg_m2(),
            gravity_dt_per_inertia_rad_per_s: params.mechanics.payload_distance_m
                * params.mechanics.payload_mass_kg
                * GRAVITY_M_PER_S2
                * (dt / params.total_inertia_kg_m2()),
            gravity_nm: params.mechanics.payload_distance_m
                * params.mechanics.payload_mass_kg
                * GRAVITY_M_PER_S2,
            inertia_kg_m2: params.total_inertia_kg_m2(),
            limits_rad: limits,
            breakaway_nm: (
                mech.static_friction_nm
                    .max(mech.positive_kinetic_friction_nm),
                mech.static_friction_nm
                    .max(mech.negative_kinetic_friction_nm),
            ),
            filter_gain: 1.0 - (-2.0 * std::f64::consts::PI * s.pressure_filter_hz * dt).exp(),
            encoder_step_rad: 2.0 * std::f64::consts::PI / s.encoder_counts_per_rev,
            motor_torque_nm: motor
                .torque_nm(Inputs::default().motor_command_v)
                .clamp(-params.motor.peak_torque_nm, params.motor.peak_torque_nm),
            motor,
            noise,
            inputs: Inputs::default(),
            // Before the first command the valves are as `Inputs::default()` says: supply
            // shut, exhaust open (duty 0).
            valves: [PwmValve::new(false, 0.0), PwmValve::new(false, 0.0)],
            switching_delays_s: match params.valves.switching {
                Switching::Averaged => (0.0, 0.0),
                Switching::Explicit {
                    opening_delay_s,
                    closing_delay_s,
                } => (opening_delay_s, closing_delay_s),
            },
            locked_at_rad: None,
            prescribed_omega: None,
            contact: None,
            p: params.clone(),
        };
        let c = Carried {
            state: PlantState {
                time_s: 0.0,
                theta_rad: theta0_rad,
                omega_rad_per_s: 0.0,
                p1_pa,
                p2_pa,
            },
            filtered: (p1_pa, p2_pa),
            gravity_sine: GravitySine::new(theta0_rad),
            switch_states: [((false, false), f64::NEG_INFINITY); 2],
            out: Outputs::default(),
            still: None,
        };
        Ok(Plant { m, c })
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.m.p
    }

    /// The true state.
    pub fn state(&self) -> &PlantState {
        &self.c.state
    }

    /// Torques and flows of the last step.
    pub fn outputs(&self) -> &Outputs {
        &self.c.out
    }

    /// `A_g` from the cylinder geometry.
    pub fn chamber_area_m2(&self) -> f64 {
        self.m.geometry.chamber_area_m2
    }

    /// `I_total` with the configured payload.
    pub fn inertia_kg_m2(&self) -> f64 {
        self.m.inertia_kg_m2
    }

    /// Holds the arm at `theta_rad` (the identification and pressure-tuning set-up of
    /// section VIII-A/B: "the arm fixed at 90 deg"); `None` releases it.
    pub fn lock(&mut self, theta_rad: Option<f64>) -> Result<(), PlantError> {
        if let Some(th) = theta_rad {
            let (lo, hi) = self.m.limits_rad;
            if !(th.is_finite() && th >= lo && th <= hi) {
                return Err(PlantError::invalid(
                    "locked angle",
                    th,
                    &format!("within the stroke, [{lo:.4}, {hi:.4}] rad"),
                ));
            }
            self.c.state.theta_rad = th;
            self.c.state.omega_rad_per_s = 0.0;
        }
        self.m.locked_at_rad = theta_rad;
        self.c.still = None;
        Ok(())
    }

    /// Moves the arm kinematically at `omega_rad_per_s` (the pressures see the volume
    /// change, eq. 6; the dynamics of eq. 1 are overridden), or releases it with `None`.
    /// Used by the locked-valve air-stiffness test.
    pub fn prescribe_motion(&mut self, omega_rad_per_s: Option<f64>) {
        self.m.prescribed_omega = omega_rad_per_s.filter(|w| w.is_finite());
        self.m.locked_at_rad = None;
        self.c.still = None;
    }

    /// Places a constrained head against the link (`None` removes it).
    pub fn set_contact(&mut self, contact: Option<JointContact>) {
        self.m.contact = contact;
        self.c.still = None;
    }

    /// Applies new commands and starts a PWM period now (the controller calls this at each
    /// sample; with the default PWM period equal to the controller period, one command per
    /// period). Duties are clipped to [0, 1] and the motor command to its range; a NaN duty
    /// is taken as 0 (supply shut, exhaust open) and a NaN motor command as 0 V.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        let clip = |u: f64| if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
        let lim = self.m.p.motor.command_limit_v;
        self.m.inputs = Inputs {
            shut_all_valves: inputs.shut_all_valves,
            duty_cg1: clip(inputs.duty_cg1),
            duty_cg2: clip(inputs.duty_cg2),
            motor_command_v: if inputs.motor_command_v.is_nan() {
                0.0
            } else {
                inputs.motor_command_v.clamp(-lim, lim)
            },
        };
        self.m.motor_torque_nm = self.m.motor.torque_nm(self.m.inputs.motor_command_v).clamp(
            -self.m.p.motor.peak_torque_nm,
            self.m.p.motor.peak_torque_nm,
        );
        let t = self.c.state.time_s;
        self.m.valves[0].start_period(t, self.m.inputs.duty_cg1);
        self.m.valves[1].start_period(t, self.m.inputs.duty_cg2);
        for cached in &mut self.c.switch_states {
            cached.1 = f64::NEG_INFINITY;
        }
    }

    /// The inputs in force.
    pub fn inputs(&self) -> &Inputs {
        &self.m.inputs
    }

    /// Reads the sensors: encoder quantised to whole counts, pressures through the 95 Hz
    /// filter plus optional noise (`sensors.pressure_noise_pa`, seeded) and quantisation
    /// (`sensors.pressure_resolution_pa`).
    pub fn sense(&mut self) -> Sensed {
        let q = self.m.encoder_step_rad;
        let (mut p1, mut p2) = self.c.filtered;
        if let Some((rng, normal)) = self.m.noise.as_mut() {
            p1 += normal.sample(rng);
            p2 += normal.sample(rng);
        }
        let res = self.m.p.sensors.pressure_resolution_pa;
        if res > 0.0 {
            p1 = (p1 / res).round() * res;
            p2 = (p2 / res).round() * res;
        }
        Sensed {
            theta_rad: (self.c.state.theta_rad / q).round() * q,
            p1_pa: p1,
            p2_pa: p2,
        }
    }

    /// [`Plant::run_on`] on a local copy of what the steps change, behind a call (runs of
    /// many steps).
    #[inline(never)]
    fn run<
        const EXPLICIT: bool,
        const CONTACT: bool,
        const CONSTRAINED: bool,
        const EVERY_STEP: bool,
    >(
        &mut self,
        n: usize,
    ) -> f64 {
        let mut c = self.c;
        let largest =
            Self::run_on::<EXPLICIT, CONTACT, CONSTRAINED, EVERY_STEP, true>(&self.m, &mut c, n);
        self.c = c;
        largest
    }

    /// `n` steps of the form `step_carried` takes with these constants on `c` (a local copy
    /// for runs of steps, whose state then stays in registers; the plant's own for a single
    /// step, which then writes only what it changes); returns the largest link angle at the
    /// start of a step (NaN ignored, of equal ones the first, `-inf` for `n = 0`).
    #[inline(always)]
    fn run_on<
        const EXPLICIT: bool,
        const CONTACT: bool,
        const CONSTRAINED: bool,
        const EVERY_STEP: bool,
        const HOLD: bool,
    >(
        m: &Model,
        c: &mut Carried,
        n: usize,
    ) -> f64 {
        let mut largest = f64::NEG_INFINITY;
        // The outputs are those of the last step: the others do not write them.
        let mut k = 1;
        while k < n {
            largest = larger(largest, c.state.theta_rad);
            if let (Some((at, true)), false) = (c.still, EVERY_STEP) {
                // Resting: the steps start at the same angle, which `largest` holds. Each
                // run of resting steps starts with one that looks the valves' states up
                // where they may have changed; the steps after it, until the next instant
                // at which they may change, take them as they are ([`Model::rest_run`]).
                while k < n && m.rest_step::<EXPLICIT, CONSTRAINED>(c, &at) {
                    k += 1;
                    if k == n {
                        break;
                    }
                    let (state, filtered, taken, broke_away) = m.rest_run::<EXPLICIT, CONSTRAINED>(
                        c.state,
                        c.filtered,
                        [c.switch_states[0].0, c.switch_states[1].0],
                        &at,
                        n - k,
                        valves_until(c),
                    );
                    (c.state, c.filtered) = (state, filtered);
                    k += taken;
                    if broke_away {
                        break;
                    }
                }
                if k == n {
                    break;
                }
            }
            if !EVERY_STEP && !CONSTRAINED && c.still.is_none() {
                // Moving: the steps up to the next instant at which either pair's states
                // may change take them as they are, until the joint is held still
                // ([`Model::move_run`]).
                if EXPLICIT {
                    m.look_up_valves::<false>(c);
                }
                let taken = m.move_run::<EXPLICIT, CONTACT>(c, n - k, &mut largest);
                k += taken;
                if taken > 0 {
                    continue;
                }
            }
            m.step_carried::<EXPLICIT, CONTACT, CONSTRAINED, EVERY_STEP, false, true>(c);
            k += 1;
        }
        if n > 0 {
            largest = larger(largest, c.state.theta_rad);
            m.step_carried::<EXPLICIT, CONTACT, CONSTRAINED, EVERY_STEP, true, HOLD>(c);
        }
        largest
    }

    /// `n` steps (one with `ONE`, inlined) in the form that what holds now allows (chosen
    /// once for all of them: the inputs, the contact, a lock or a prescribed motion change
    /// only between runs); returns what [`Plant::run`] returns.
    #[inline(always)]
    fn steps<const ONE: bool>(&mut self, n: usize) -> f64 {
        let explicit = matches!(self.m.p.valves.switching, Switching::Explicit { .. });
        let contact = self.m.contact.is_some();
        let constrained = self.m.prescribed_omega.is_some()
            || self.m.locked_at_rad.is_some()
            || self.m.inputs.shut_all_valves;
        match (explicit, contact, constrained) {
            (false, false, false) => self.run_as::<false, false, false, ONE>(n),
            (false, false, true) => self.run_as::<false, false, true, ONE>(n),
            (false, true, false) => self.run_as::<false, true, false, ONE>(n),
            (false, true, true) => self.run_as::<false, true, true, ONE>(n),
            (true, false, false) => self.run_as::<true, false, false, ONE>(n),
            (true, false, true) => self.run_as::<true, false, true, ONE>(n),
            (true, true, false) => self.run_as::<true, true, false, ONE>(n),
            (true, true, true) => self.run_as::<true, true, true, ONE>(n),
        }
    }

    /// [`Plant::run`], or with `ONE` one step inlined.
    #[inline(always)]
    fn run_as<
        const EXPLICIT: bool,
        const CONTACT: bool,
        const CONSTRAINED: bool,
        const ONE: bool,
    >(
        &mut self,
        n: usize,
    ) -> f64 {
        if ONE {
            Self::run_on::<EXPLICIT, CONTACT, CONSTRAINED, false, false>(&self.m, &mut self.c, 1)
        } else {
            self.run::<EXPLICIT, CONTACT, CONSTRAINED, false>(n)
        }
    }

    /// One integration step.
    pub fn step(&mut self) {
        self.steps::<true>(1);
    }

    /// Advances `n` steps and checks that the state is finite.
    pub fn advance(&mut self, n: usize) -> Result<(), PlantError> {
        self.steps::<false>(n);
        self.check_finite()
    }

    /// Advances `n` steps as [`Plant::advance`] does and returns the largest link angle at
    /// the start of a step (the angle each step's contact law sees; NaN angles ignored,
    /// `-inf` for `n = 0`). The full model's approach uses it to tell the periods in which
    /// a contact could have acted from those in which it could not.
    pub fn advance_watching_angle(&mut self, n: usize) -> Result<f64, PlantError> {
        let largest = self.steps::<false>(n);
        self.check_finite().map(|()| largest)
    }

    /// The error of a state that is not finite.
    fn check_finite(&self) -> Result<(), PlantError> {
        let s = self.c.state;
        if [s.theta_rad, s.omega_rad_per_s, s.p1_pa, s.p2_pa]
            .iter()
            .all(|v| v.is_finite())
        {
            Ok(())
        } else {
            Err(PlantError::NonFinite {
                time_s: s.time_s,
                theta_rad: s.theta_rad,
                omega_rad_per_s: s.omega_rad_per_s,
                p1_pa: s.p1_pa,
                p2_pa: s.p2_pa,
            })
        }
    }

    /// The motor's calibration map (the controller inverts a copy of it, eq. 18).
    pub fn motor_map(&self) -> &MotorMap {
        &self.m.motor
    }
}

impl Model {
    /// Net mass flow into a chamber group at pressure `p` with supply duty `u`, valves
    /// averaged or explicitly switched (`open` = supply, exhaust states), or none with every
    /// valve shut (`shut`).
    #[inline(always)]
    fn chamber_flow(&self, p: f64, u: f64, open: Option<(bool, bool)>, shut: bool) -> (f64, f64) {
        if shut {
            return (0.0, 0.0);
        }
        let a = &self.p.air;
        let supply = || self.supply_flow.mass_flow_kg_per_s(p);
        let exhaust = || self.flow.mass_flow_kg_per_s(p, a.atmospheric_pressure_pa);
        match open {
            None => (u * supply(), (1.0 - u) * exhaust()),
            // A shut valve passes nothing: its flow is not evaluated.
            Some((s, e)) => (
                if s { supply() } else { 0.0 },
                if e { exhaust() } else { 0.0 },
            ),
        }
    }

    /// One integration step (the scheme of the module documentation), from the state in
    /// `c` to the next one in `c`.
    ///
    /// The form is chosen by constants, once per run of steps ([`Plant::run`]), from what
    /// holds for the whole run:
    ///
    /// * `EXPLICIT`: explicit switching (the valves' states), else averaged;
    /// * `CONTACT`: a head is placed ([`Plant::set_contact`]); without one the contact force
    ///   is 0 and its torque `-0 * 0 = -0`, and `x + (-0)` is `x` for every `x`, so the sum
    ///   of eq. 1 without the term is the same bits;
    /// * `CONSTRAINED`: the arm is locked or moved kinematically, or every valve is shut;
    ///   without, those cases are not tested at every step;
    /// * `EVERY_STEP`: the long form for the tests, the valves' states looked up at every
    ///   step instead of at their switching instants only (the same states,
    ///   [`PwmValve::states_until`]), what the angle gives computed at every step;
    /// * `OUTPUTS`: the step writes its [`Outputs`] (the last step of a run; the others'
    ///   are overwritten unread);
    /// * `HOLD`: whether the held-still cache is used and kept (runs of steps); without
    ///   (single steps, [`Plant::step`], which the full model's impacts take one by one
    ///   while the joint moves) the step takes everything from the angle and leaves the
    ///   cache empty.
    ///
    /// Every form does the same floating-point operations in the same order for the cases
    /// it covers, so each gives the same bits as the long form (`CONTACT`, `CONSTRAINED`
    /// and `EVERY_STEP` all set); a unit test holds them equal.
    #[inline(always)]
    fn step_carried<
        const EXPLICIT: bool,
        const CONTACT: bool,
        const CONSTRAINED: bool,
        const EVERY_STEP: bool,
        const OUTPUTS: bool,
        const HOLD: bool,
    >(
        &self,
        c: &mut Carried,
    ) {
        let flows = self.valve_flows::<EXPLICIT, CONSTRAINED, EVERY_STEP>(c);
        self.step_with_flows::<CONTACT, CONSTRAINED, EVERY_STEP, OUTPUTS, HOLD>(c, flows);
    }

    /// [`Model::step_carried`] from the valves' mass flows in and out of each chamber group
    /// at the start of the step (CG1, CG2: what [`Model::valve_flows`] gives), with
    /// `FROM_ANGLE` what the angle gives computed at this step even where the held-still
    /// cache holds it (the long form; [`Model::move_run`], whose steps start with the cache
    /// empty).
    #[inline(always)]
    fn step_with_flows<
        const CONTACT: bool,
        const CONSTRAINED: bool,
        const FROM_ANGLE: bool,
        const OUTPUTS: bool,
        const HOLD: bool,
    >(
        &self,
        c: &mut Carried,
        [(in1, out1), (in2, out2)]: [(f64, f64); 2],
    ) {
        let dt = self.p.integration.dt_s;
        let st = c.state;
        let contact = if CONTACT { self.contact } else { None };
        let (prescribed_omega, locked_at_rad) = if CONSTRAINED {
            (self.prescribed_omega, self.locked_at_rad)
        } else {
            (None, None)
        };
        let at = match c.still {
            Some((at, _)) if HOLD && !FROM_ANGLE => at,
            _ => self.at_angle(
                contact,
                st.theta_rad,
                st.omega_rad_per_s,
                &mut c.gravity_sine,
            ),
        };
        let [ch1, ch2] = at.chambers;
        let p1 = ch1.pressure_pa(st.p1_pa, in1, out1);
        let p2 = ch2.pressure_pa(st.p2_pa, in2, out2);

        // Rotational dynamics, eq. 1.
        let m = &self.p.mechanics;
        let tau_m = self.motor_torque_nm;
        let (sin_theta, tau_g) = (at.sin_theta, at.tau_g);
        let (tau_p, rest, net) = self.torques_nm(&st, &at);
        let w = st.omega_rad_per_s;
        let mut omega;
        let tau_f;
        // Whether the joint rests: locked, or stuck by the stick test (`omega = 0`).
        let rests;
        if let Some(w_p) = prescribed_omega {
            tau_f = 0.0;
            omega = w_p;
            rests = false;
        } else if locked_at_rad.is_some() {
            tau_f = net;
            omega = 0.0;
            rests = true;
        } else if w.abs() > m.zero_velocity_band_rad_per_s {
            tau_f = if w > 0.0 {
                m.positive_kinetic_friction_nm
            } else {
                -m.negative_kinetic_friction_nm
            } + m.viscous_friction_nm_s_per_rad * w;
            // `w + (net - tau_f) dt / I` with the gravity term taken out of the bracket, so
            // that the sine is followed by one product and one difference only.
            omega = (w + (rest - tau_f) * self.dt_per_inertia_s_per_kg_m2)
                - self.gravity_dt_per_inertia_rad_per_s * sin_theta;
            // Crossing zero speed within a step: stop there; the stick test of the next step
            // decides whether the joint breaks away in the other direction. A branch, not a
            // select ([`stopped_rad_per_s`] is cold): the test then stays off the chain from
            // one speed to the next, which a select would lengthen by its product,
            // comparison and mask.
            if omega * w < 0.0 {
                omega = stopped_rad_per_s();
            }
            rests = false;
        } else {
            let breakaway = self.breakaway_nm(net);
            rests = net.abs() <= breakaway;
            if rests {
                tau_f = net;
                omega = 0.0;
            } else {
                tau_f = breakaway * net.signum();
                omega = w + (net - tau_f) * self.dt_per_inertia_s_per_kg_m2;
            }
        }
        let mut theta = st.theta_rad + omega * dt;
        if let Some(th) = locked_at_rad {
            theta = th;
        } else if theta < self.limits_rad.0 {
            theta = self.limits_rad.0;
            omega = omega.max(0.0);
        } else if theta > self.limits_rad.1 {
            theta = self.limits_rad.1;
            omega = omega.min(0.0);
        }

        let g = self.filter_gain;
        c.filtered.0 += g * (st.p1_pa - c.filtered.0);
        c.filtered.1 += g * (st.p2_pa - c.filtered.1);
        c.state = PlantState {
            time_s: st.time_s + dt,
            theta_rad: theta,
            omega_rad_per_s: omega,
            p1_pa: p1,
            p2_pa: p2,
        };
        if OUTPUTS {
            c.out = Outputs {
                pneumatic_torque_nm: tau_p,
                motor_torque_nm: tau_m,
                gravity_torque_nm: tau_g,
                friction_torque_nm: tau_f,
                mdot_cg1_kg_per_s: in1 - out1,
                mdot_cg2_kg_per_s: in2 - out2,
                contact_force_n: at.contact_force,
            };
        }
        if !HOLD {
            c.still = None;
            return;
        }
        // Held still: the next step starts at this step's angle and speed (the same bits),
        // so it takes the same from them, but for the gravity factor, whose next
        // evaluation may differ from this one (it may have set a new anchor here; the next
        // one sets none, and so neither does any after it while the angle stays).
        let held = theta.to_bits() == st.theta_rad.to_bits()
            && omega.to_bits() == w.to_bits()
            && !theta.is_nan();
        c.still = match (held, c.still) {
            (false, _) => None,
            (true, Some((kept, _))) => Some((kept, rests)),
            (true, None) => {
                let sin_theta = c.gravity_sine.factor(self.gravity_nm, theta);
                Some((
                    FromAngle {
                        sin_theta,
                        tau_g: self.gravity_nm * sin_theta,
                        ..at
                    },
                    rests,
                ))
            }
        };
    }

    /// A step of a joint that rests (held still by a step that rested: locked, or stuck
    /// by the stick test) while the lock or the stick test holds: the same as
    /// [`Plant::step_carried`], which for it computes the same flows, pressures and
    /// torques (`at` is what it takes from the angle), finds the lock or the stick test
    /// holding again and so ends where it starts, which is where the step that rested
    /// ended. Returns `false`, having changed nothing but the valves' looked-up states
    /// (looked up again the same), when the stick test fails: that step is
    /// [`Plant::step_carried`]'s. Writes no outputs.
    #[inline(always)]
    fn rest_step<const EXPLICIT: bool, const CONSTRAINED: bool>(
        &self,
        c: &mut Carried,
        at: &FromAngle,
    ) -> bool {
        let st = c.state;
        let [(in1, out1), (in2, out2)] = self.valve_flows::<EXPLICIT, CONSTRAINED, false>(c);
        let (_, _, net) = self.torques_nm(&st, at);
        let locked = CONSTRAINED && self.locked_at_rad.is_some();
        if !(locked || net.abs() <= self.breakaway_nm(net)) {
            return false;
        }
        let [ch1, ch2] = at.chambers;
        let g = self.filter_gain;
        c.filtered.0 += g * (st.p1_pa - c.filtered.0);
        c.filtered.1 += g * (st.p2_pa - c.filtered.1);
        c.state = PlantState {
            time_s: st.time_s + self.p.integration.dt_s,
            p1_pa: ch1.pressure_pa(st.p1_pa, in1, out1),
            p2_pa: ch2.pressure_pa(st.p2_pa, in2, out2),
            ..st
        };
        true
    }

    /// Up to `max_steps` steps of a joint that rests, each as [`Model::rest_step`] takes it,
    /// from `state` and the filters `filtered`, with the valves' states `valve_states`
    /// (CG1, CG2: explicit switching) that the step before looked up or kept, while the
    /// middle of the step is before `until` (the instant before which they hold, so a
    /// look-up would give them again). Returns the state and filters, the steps taken and
    /// whether it stopped at a step whose stick test failed (that step not taken: it is
    /// [`Model::step_carried`]'s). Averaged switching: `until` is ignored.
    ///
    /// The states are constant over the run, so it is dispatched once to a loop in which
    /// each chamber group's flow has one form (shut, supply, exhaust, both or averaged:
    /// [`Model::flow_of`]), the same operations as [`Model::chamber_flow`] without the
    /// per-step tests of the states. Inlined into the run loop (as [`Model::move_run`]):
    /// behind a call, each run paid the call and the copies of the state in and out
    /// (inlining it took about 3 % off `track`'s processor time, `benches/README.md`).
    #[inline(always)]
    fn rest_run<const EXPLICIT: bool, const CONSTRAINED: bool>(
        &self,
        state: PlantState,
        filtered: (f64, f64),
        valve_states: [(bool, bool); 2],
        at: &FromAngle,
        max_steps: usize,
        until: f64,
    ) -> (PlantState, (f64, f64), usize, bool) {
        let forms = self.flow_forms::<EXPLICIT, CONSTRAINED>(valve_states);
        #[cfg(test)]
        REST_FORMS[usize::from(forms.0) * 5 + usize::from(forms.1)]
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        by_flow_forms!(forms, F1, F2 => self.rest_loop::<EXPLICIT, CONSTRAINED, F1, F2>(
            state, filtered, at, max_steps, until,
        ))
    }

    /// The flow forms ([`Model::flow_of`]) of the chamber groups (CG1, CG2) with the valves'
    /// states `valve_states` (explicit switching).
    #[inline(always)]
    fn flow_forms<const EXPLICIT: bool, const CONSTRAINED: bool>(
        &self,
        valve_states: [(bool, bool); 2],
    ) -> (u8, u8) {
        let form = |states: (bool, bool)| -> u8 {
            if CONSTRAINED && self.inputs.shut_all_valves {
                SHUT
            } else if !EXPLICIT {
                AVERAGED
            } else {
                match states {
                    (false, false) => SHUT,
                    (true, false) => SUPPLY,
                    (false, true) => EXHAUST,
                    (true, true) => BOTH,
                }
            }
        };
        (form(valve_states[0]), form(valve_states[1]))
    }

    /// Up to `max_steps` steps of a joint that moves, each as [`Model::step_carried`] takes
    /// it with the held-still cache empty (the runs' form, `HOLD`, without outputs), from
    /// the state in `c` with the valves' states kept in it (explicit switching: looked up
    /// for the first step, [`Model::look_up_valves`]), while the middle of the step is
    /// before the instant at which either pair's states may change ([`valves_until`]), and
    /// until a step holds the joint still (that step taken: the cache then set). Tracks the
    /// largest angle at the start of a step in `largest`; returns the steps taken.
    ///
    /// The states are constant over the run, so, as [`Model::rest_run`], it is dispatched
    /// once to a loop in which each chamber group's flow has one form: the same operations
    /// as [`Model::valve_flows`] without the per-step tests of the states and of each
    /// pair's look-up time. Inlined into the run loop, with the carried state in the loop's
    /// locals (behind a call, the call, the dispatch and the copy of the carried state in
    /// and out cost more than the loop saved: moving runs are 7.7 steps long on average in
    /// `track`, ended by a switching instant or by the joint coming to rest).
    #[inline(always)]
    fn move_run<const EXPLICIT: bool, const CONTACT: bool>(
        &self,
        c: &mut Carried,
        max_steps: usize,
        largest: &mut f64,
    ) -> usize {
        let forms =
            self.flow_forms::<EXPLICIT, false>([c.switch_states[0].0, c.switch_states[1].0]);
        #[cfg(test)]
        MOVE_FORMS[usize::from(forms.0) * 5 + usize::from(forms.1)]
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        by_flow_forms!(forms, F1, F2 => self.move_loop::<EXPLICIT, CONTACT, F1, F2>(
            c, max_steps, largest,
        ))
    }

    /// [`Model::move_run`] with the chamber groups' flow forms `F1` and `F2`.
    #[inline(always)]
    fn move_loop<const EXPLICIT: bool, const CONTACT: bool, const F1: u8, const F2: u8>(
        &self,
        carried: &mut Carried,
        max_steps: usize,
        largest: &mut f64,
    ) -> usize {
        let mut c = *carried;
        let mut big = *largest;
        let dt = self.p.integration.dt_s;
        let until = valves_until(&c);
        let (u1, u2) = (self.inputs.duty_cg1, self.inputs.duty_cg2);
        let mut taken = 0;
        // Stops at a NaN time too (`until` is never NaN): that step is not taken here.
        while taken < max_steps && (!EXPLICIT || c.state.time_s + 0.5 * dt < until) {
            // The caller took the first step's angle already; taking it again changes nothing.
            big = larger(big, c.state.theta_rad);
            let flows = [
                self.flow_of::<F1>(c.state.p1_pa, u1),
                self.flow_of::<F2>(c.state.p2_pa, u2),
            ];
            self.step_with_flows::<CONTACT, false, true, false, true>(&mut c, flows);
            taken += 1;
            if c.still.is_some() {
                break;
            }
        }
        *carried = c;
        *largest = big;
        taken
    }

    /// [`Model::rest_run`] with the chamber groups' flow forms `F1` and `F2`.
    // `!(t < until)` is meant: it is true for a NaN time as well.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    #[inline(always)]
    fn rest_loop<const EXPLICIT: bool, const CONSTRAINED: bool, const F1: u8, const F2: u8>(
        &self,
        mut st: PlantState,
        (mut f1, mut f2): (f64, f64),
        at: &FromAngle,
        max_steps: usize,
        until: f64,
    ) -> (PlantState, (f64, f64), usize, bool) {
        let dt = self.p.integration.dt_s;
        let g = self.filter_gain;
        let [ch1, ch2] = at.chambers;
        let locked = CONSTRAINED && self.locked_at_rad.is_some();
        let (u1, u2) = (self.inputs.duty_cg1, self.inputs.duty_cg2);
        let mut taken = 0;
        let broke_away = loop {
            // Stops at a NaN time too (`until` is never NaN): that step is not taken here.
            if taken == max_steps || (EXPLICIT && !(st.time_s + 0.5 * dt < until)) {
                break false;
            }
            let (in1, out1) = self.flow_of::<F1>(st.p1_pa, u1);
            let (in2, out2) = self.flow_of::<F2>(st.p2_pa, u2);
            let (_, _, net) = self.torques_nm(&st, at);
            if !(locked || net.abs() <= self.breakaway_nm(net)) {
                break true;
            }
            f1 += g * (st.p1_pa - f1);
            f2 += g * (st.p2_pa - f2);
            st = PlantState {
                time_s: st.time_s + dt,
                p1_pa: ch1.pressure_pa(st.p1_pa, in1, out1),
                p2_pa: ch2.pressure_pa(st.p2_pa, in2, out2),
                ..st
            };
            taken += 1;
        };
        (st, (f1, f2), taken, broke_away)
    }

    /// A chamber group's mass flows in and out at pressure `p` in the form `F`: every valve
    /// shut ([`SHUT`]), the supply valve open ([`SUPPLY`]), the exhaust valve open
    /// ([`EXHAUST`]), both ([`BOTH`]), or averaged over the PWM period at supply duty `u`
    /// ([`AVERAGED`]): [`Model::chamber_flow`] for those states, which the constant `F`
    /// folds to the one form.
    #[inline(always)]
    fn flow_of<const F: u8>(&self, p: f64, u: f64) -> (f64, f64) {
        let open = match F {
            SHUT => Some((false, false)),
            SUPPLY => Some((true, false)),
            EXHAUST => Some((false, true)),
            BOTH => Some((true, true)),
            _ => None,
        };
        self.chamber_flow(p, u, open, false)
    }

    /// The valves' states (explicit switching: looked up at their switching instants, or
    /// at every step with `EVERY_STEP`) and the mass flows in and out of each chamber group
    /// at the start of the step in `c` (CG1, CG2).
    #[inline(always)]
    fn valve_flows<const EXPLICIT: bool, const CONSTRAINED: bool, const EVERY_STEP: bool>(
        &self,
        c: &mut Carried,
    ) -> [(f64, f64); 2] {
        let st = c.state;
        let shut = CONSTRAINED && self.inputs.shut_all_valves;
        let (open1, open2) = if EXPLICIT {
            self.look_up_valves::<EVERY_STEP>(c);
            (Some(c.switch_states[0].0), Some(c.switch_states[1].0))
        } else {
            (None, None)
        };
        [
            self.chamber_flow(st.p1_pa, self.inputs.duty_cg1, open1, shut),
            self.chamber_flow(st.p2_pa, self.inputs.duty_cg2, open2, shut),
        ]
    }

    /// Explicit switching: the valves' states at the middle of the step that starts in `c`,
    /// looked up where the kept ones may have changed (at their switching instants), or at
    /// every step with `EVERY_STEP`.
    #[inline(always)]
    fn look_up_valves<const EVERY_STEP: bool>(&self, c: &mut Carried) {
        let tm = c.state.time_s + 0.5 * self.p.integration.dt_s;
        let per = self.p.valves.pwm_period_s;
        let (d_on, d_off) = self.switching_delays_s;
        for (cached, valve) in c.switch_states.iter_mut().zip(&self.valves) {
            // False for `tm >= until` and for a NaN `tm` (`until` is never NaN).
            let holds = tm < cached.1;
            if EVERY_STEP {
                cached.0 = valve.is_open_with_complement(tm, per, d_on, d_off);
            } else if !holds {
                // Looked up at this valve's switching instants only: the same states as
                // a look-up at every step (`PwmValve::unchanged_before_s`).
                *cached = valve.states_until(tm, per, d_on, d_off);
            }
        }
    }

    /// The pneumatic torque (eq. 2, `(r_p A_g)(P1 - P2)` as `RackAndPinion::torque_nm`
    /// computes it), the sum of eq. 1 without gravity and without friction
    /// (`tau_m + tau_p + tau_contact`) and the net torque before friction (that sum less
    /// gravity) at the start of the step `st`. Gravity last: its sine is the latest term of
    /// the step (the sum is eq. 1's, in another order).
    #[inline(always)]
    fn torques_nm(&self, st: &PlantState, at: &FromAngle) -> (f64, f64, f64) {
        let tau_p = self.torque_per_pa_nm * (st.p1_pa - st.p2_pa);
        let rest = self.motor_torque_nm + tau_p + at.tau_contact;
        (tau_p, rest, rest - at.tau_g)
    }

    /// The Karnopp breakaway torque for a net torque `net_nm` (of its sign).
    #[inline(always)]
    fn breakaway_nm(&self, net_nm: f64) -> f64 {
        if net_nm > 0.0 {
            self.breakaway_nm.0
        } else {
            self.breakaway_nm.1
        }
    }

    /// What a step at `theta_rad` and `omega_rad_per_s` takes from them alone: the
    /// volumes (eq. 7) and their rate in the chambers' step, the gravity factor (one
    /// evaluation of [`GravitySine::factor`]) and torque of eq. 10, the contact's force
    /// and torque (`-F d_i`; without a contact 0 and `-0`).
    #[inline(always)]
    fn at_angle(
        &self,
        contact: Option<JointContact>,
        theta_rad: f64,
        omega_rad_per_s: f64,
        gravity_sine: &mut GravitySine,
    ) -> FromAngle {
        let g = &self.geometry;
        let (v1, v2) = g.volumes_m3(theta_rad);
        let swept_rate = g.displacement_m3_per_rad() * omega_rad_per_s;
        let sin_theta = gravity_sine.factor(self.gravity_nm, theta_rad);
        let contact_force = contact.map_or(0.0, |c| {
            c.model.force_n(
                c.distance_m * (theta_rad - c.surface_angle_rad),
                c.distance_m * omega_rad_per_s,
            )
        });
        FromAngle {
            chambers: [
                self.chamber.at_volume(v1, swept_rate),
                self.chamber.at_volume(v2, -swept_rate),
            ],
            sin_theta,
            tau_g: self.gravity_nm * sin_theta,
            contact_force,
            tau_contact: -contact_force * contact.map_or(0.0, |c| c.distance_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{GravitySine, Inputs, JointContact, Plant, ANCHOR_SPAN_RAD};
    use crate::params::{PlantParams, Switching, Thermodynamics};
    use rand::{Rng, SeedableRng};

    /// The long form of a step: every case (contact, lock, prescribed motion, shut
    /// valves) tested at the step, the valves' states looked up at every step.
    fn long_step(plant: &mut Plant) -> f64 {
        if matches!(plant.m.p.valves.switching, Switching::Explicit { .. }) {
            plant.run::<true, true, true, true>(1)
        } else {
            plant.run::<false, true, true, true>(1)
        }
    }

    /// Everything a step hands on, as bits: the state, the filters and the outputs.
    fn bits(plant: &Plant) -> Vec<u64> {
        let (s, o) = (plant.c.state, plant.c.out);
        [
            s.time_s,
            s.theta_rad,
            s.omega_rad_per_s,
            s.p1_pa,
            s.p2_pa,
            plant.c.filtered.0,
            plant.c.filtered.1,
            o.pneumatic_torque_nm,
            o.motor_torque_nm,
            o.gravity_torque_nm,
            o.friction_torque_nm,
            o.mdot_cg1_kg_per_s,
            o.mdot_cg2_kg_per_s,
            o.contact_force_n,
        ]
        .iter()
        .map(|v| v.to_bits())
        .collect()
    }

    /// The forms a run of steps takes (chosen once per `advance`, `step`,
    /// `advance_watching_angle`) give the long form's state, filters and outputs bit for
    /// bit, and the same largest angle: averaged and explicit switching (opening delays
    /// longer, shorter and equal to the closing ones), with and without a payload,
    /// adiabatic and polytropic, over random duties (0, 1 and NaN included) and motor
    /// commands that drive the arm into both stroke ends, with contacts placed and
    /// removed, locks, prescribed motions and shut valves switched on and off between runs
    /// of random lengths (a run may end in the middle of a PWM period).
    #[test]
    fn every_form_of_the_step_is_the_long_form_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(600);
        let switchings = [
            Switching::Averaged,
            Switching::Explicit {
                opening_delay_s: 3e-4,
                closing_delay_s: 2e-4,
            },
            Switching::Explicit {
                opening_delay_s: 1e-4,
                closing_delay_s: 4e-4,
            },
            Switching::Explicit {
                opening_delay_s: 0.0,
                closing_delay_s: 0.0,
            },
        ];
        let mut steps_checked = 0usize;
        // Steps that start where the one before started (the joint held still: stuck,
        // locked, at a stroke end), which the fast forms take in part from that one.
        let mut held_steps = 0usize;
        let mut contact_force_seen = false;
        let mut limits_seen = (false, false);
        for switching in switchings {
            for payload_kg in [0.0, 1.4] {
                for polytropic in [false, true] {
                    let mut params = PlantParams::paper();
                    params.valves.switching = switching;
                    params.mechanics.payload_mass_kg = payload_kg;
                    if polytropic {
                        params.air.thermodynamics = Thermodynamics::Polytropic {
                            alpha_in: 1.4,
                            alpha_out: 1.2,
                            alpha: 1.3,
                        };
                    }
                    let (lo, hi) = params.cylinders.angle_limits_rad();
                    // Started near one stroke end or the other, and driven into it first.
                    let (start, first) = if polytropic {
                        (lo + 0.02, -1.0)
                    } else {
                        (hi - 0.02, 1.0)
                    };
                    let mut fast = Plant::at_rest(&params, start).unwrap();
                    let mut long = fast.clone();
                    for k in 0..600 {
                        let duty = |rng: &mut rand_chacha::ChaCha8Rng| match rng.random_range(0..8)
                        {
                            0 => 0.0,
                            1 => 1.0,
                            2 => f64::NAN,
                            _ => rng.random_range(0.0..1.0),
                        };
                        // Driven towards one stroke end, then the other, for 50 runs each,
                        // in half of the runs; random commands in the others.
                        let towards = if (k / 50) % 2 == 0 { first } else { -first };
                        let inputs = if rng.random_range(0..2) == 0 {
                            Inputs {
                                duty_cg1: 0.5 + 0.5 * towards,
                                duty_cg2: 0.5 - 0.5 * towards,
                                motor_command_v: 12.0 * towards,
                                shut_all_valves: false,
                            }
                        } else {
                            Inputs {
                                duty_cg1: duty(&mut rng),
                                duty_cg2: duty(&mut rng),
                                motor_command_v: rng.random_range(-12.0..12.0),
                                shut_all_valves: rng.random_range(0..10) == 0,
                            }
                        };
                        if k % 7 == 3 {
                            let theta = fast.c.state.theta_rad;
                            // A head in a quarter of the runs only (it stops the arm).
                            let placed = (k / 25) % 4 == 3 && rng.random_range(0..3) > 0;
                            let contact = placed.then(|| JointContact {
                                surface_angle_rad: theta + rng.random_range(-0.02..0.02),
                                distance_m: 0.5,
                                model: hpea_contact::ContactModel::new(
                                    1.5e5,
                                    2e4,
                                    hpea_contact::ContactDamping::None,
                                ),
                            });
                            fast.set_contact(contact);
                            long.set_contact(contact);
                        }
                        match rng.random_range(0..40) {
                            0 => {
                                let th = fast.c.state.theta_rad.clamp(lo, hi);
                                fast.lock(Some(th)).unwrap();
                                long.lock(Some(th)).unwrap();
                            }
                            1 => {
                                let w = rng.random_range(-1.0..1.0);
                                fast.prescribe_motion(Some(w));
                                long.prescribe_motion(Some(w));
                            }
                            2 | 3 => {
                                fast.lock(None).unwrap();
                                long.lock(None).unwrap();
                                fast.prescribe_motion(None);
                                long.prescribe_motion(None);
                            }
                            _ => {}
                        }
                        fast.set_inputs(inputs);
                        long.set_inputs(inputs);
                        // Runs of 100 steps (one period), shorter ones and single steps.
                        let n = [100, 100, 37, 63, 1][k % 5];
                        let largest_fast = match k % 3 {
                            0 => {
                                fast.advance(n).unwrap();
                                None
                            }
                            1 => Some(fast.advance_watching_angle(n).unwrap()),
                            _ => {
                                (0..n).for_each(|_| fast.step());
                                None
                            }
                        };
                        let mut largest_long = f64::NEG_INFINITY;
                        for _ in 0..n {
                            let before = long.c.state;
                            largest_long = super::larger(largest_long, long_step(&mut long));
                            held_steps += usize::from(
                                long.c.state.theta_rad.to_bits() == before.theta_rad.to_bits()
                                    && long.c.state.omega_rad_per_s.to_bits()
                                        == before.omega_rad_per_s.to_bits(),
                            );
                            contact_force_seen |= long.c.out.contact_force_n > 0.0;
                            limits_seen.0 |= long.c.state.theta_rad == lo;
                            limits_seen.1 |= long.c.state.theta_rad == hi;
                        }
                        steps_checked += n;
                        assert_eq!(
                            bits(&fast),
                            bits(&long),
                            "{switching:?}, payload {payload_kg} kg, polytropic {polytropic}, run {k}"
                        );
                        if let Some(l) = largest_fast {
                            assert_eq!(l.to_bits(), largest_long.to_bits(), "run {k}");
                        }
                    }
                }
            }
        }
        // The cases the forms leave out were met.
        assert!(
            contact_force_seen && limits_seen.0 && limits_seen.1,
            "{contact_force_seen} {limits_seen:?}"
        );
        assert!(steps_checked > 500_000, "{steps_checked}");
        // Every flow form of the resting and of the moving runs was met, for each chamber
        // group.
        for (runs, counts) in [
            ("resting", &super::REST_FORMS),
            ("moving", &super::MOVE_FORMS),
        ] {
            let forms: Vec<usize> = counts
                .iter()
                .map(|n| n.load(std::sync::atomic::Ordering::Relaxed))
                .collect();
            let met = |f: usize| {
                (0..5).any(|o| forms[f * 5 + o] > 0) && (0..5).any(|o| forms[o * 5 + f] > 0)
            };
            assert!((0..5).all(met), "{runs} runs by flow forms: {forms:?}");
        }
        assert!(
            held_steps > steps_checked / 10 && held_steps < steps_checked * 9 / 10,
            "{held_steps} of {steps_checked} steps held still"
        );
    }

    /// Without a payload the shortcut gives the gravity torque of `0 * sin(theta)` bit for
    /// bit (its sign included) over the whole range it is used in; with a payload, and
    /// beyond `|theta| < pi`, it is the sine (to rounding, the series near the anchor).
    #[test]
    fn gravity_shortcut_is_the_sine_product_bit_for_bit() {
        // The doubles next to pi: the largest the shortcut takes, and pi itself (not taken).
        let below_pi = f64::from_bits(std::f64::consts::PI.to_bits() - 1);
        let mut thetas = vec![0.0, -0.0, 1e-310, -1e-310, 1e-300, below_pi, -below_pi];
        let n = 20_000;
        for i in 0..=n {
            thetas.push(-7.0 + 14.0 * i as f64 / n as f64);
        }
        thetas.extend([
            std::f64::consts::PI,
            -std::f64::consts::PI,
            f64::NAN,
            f64::INFINITY,
        ]);
        for g in [0.0, -0.0, 6.867, -2.5] {
            let mut sine = GravitySine::new(0.3);
            for &th in &thetas {
                let fast = g * sine.factor(g, th);
                let exact = g * th.sin();
                if g == 0.0 || !th.is_finite() {
                    assert_eq!(fast.to_bits(), exact.to_bits(), "g {g}, theta {th}");
                } else {
                    assert!((fast - exact).abs() <= 4e-16 * g.abs(), "g {g}, theta {th}");
                }
            }
        }
    }

    /// The series about the anchor is the sine to within 4e-16 (a few units in the last
    /// place of a value up to 1) over the whole span, on both sides, at anchors across
    /// several turns; at the anchor itself it is the library's sine bit for bit.
    #[test]
    fn sine_near_the_anchor_is_the_sine_to_rounding() {
        let mut largest = 0.0_f64;
        for k in -400..=400 {
            let anchor = k as f64 * 0.0173;
            for j in -1000..=1000 {
                let mut s = GravitySine::new(anchor);
                let th = anchor + ANCHOR_SPAN_RAD * j as f64 / 1000.0;
                let err = (s.sin(th) - th.sin()).abs();
                largest = largest.max(err);
                assert!(err <= 4e-16, "anchor {anchor}, theta {th}: {err:e}");
                assert_eq!(s.anchor_rad, anchor, "within the span: no new anchor");
            }
            let mut s = GravitySine::new(anchor);
            assert_eq!(s.sin(anchor).to_bits(), anchor.sin().to_bits());
            // Beyond the span: a new anchor, the library's sine.
            let far = anchor + 1.5 * ANCHOR_SPAN_RAD;
            assert_eq!(s.sin(far).to_bits(), far.sin().to_bits());
            assert_eq!(s.anchor_rad, far);
        }
        assert!(largest > 0.0);
    }
}
