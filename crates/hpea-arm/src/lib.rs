//! The whole arm in every contact (issue 23): a joint-space model of an n-joint arm pressing
//! on a person,
//!
//! ```text
//! M(q) q'' + g(q) + tau_f(q') = tau_m + J_c(q)^T F_c
//! ```
//!
//! with every free joint's drive (the scenario's electric actuator at joint level: PD plus
//! feedforward tracking the programmed motion, gravity compensation, sampled at the
//! controller period and held, the torque limit on the whole motor torque), Karnopp
//! stick-slip friction per joint (a stuck joint is at rest: velocity and acceleration zero),
//! the contact law of `hpea-contact` along the contact normal (the cover and body springs in
//! series; the body clamped against a support, or free with its effective mass `m_H`),
//! Coulomb friction across the normal (a named coefficient), and the robot's protective stop
//! on every joint (detector, reaction time, IEC 60204-1 category 0/1/2 with each joint's
//! braking deceleration).
//!
//! * [`model`]: the inputs ([`ArmContact`], [`JointDrive`], [`ArmSimulation`]) and their checks.
//! * [`run`]: the integration ([`simulate`]) and its result ([`ArmImpactResult`]).
//! * [`clamp`]: the static clamp bound, the largest force the arm can press along the normal
//!   at rest with every drive within its limit, gravity included (the torque box).
//!
//! # Geometry frozen at contact onset
//! `M`, `J_c` and `g` are evaluated once, at the configuration where the contact begins
//! (Featherstone 2008 for `M`; `hpea-robot` computes them). Over an impact of 0.1-1 s the
//! configuration moves by millimetres (the indentation of the cover and the body); the
//! model is then linear in the joint displacement apart from the contact law, friction,
//! saturation and the stop. With one joint, no gravity torque and no tangential friction it
//! is the lumped model of `hpea-impact` (section VII of Rouzbeh et al. 2019) exactly: the
//! contact point moves `d q`, the drive's force is `tau/d`, the rotational gains over `d^2`
//! are eq. 30's `K_PL = K_P/d^2` (validation case `whole_arm_n1_equals_lumped`).
//!
//! References: R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008; O. Khatib,
//! "Inertial properties in robotic manipulation", IJRR 1995; D. Karnopp, "Computer
//! simulation of stick-slip friction in mechanical dynamic systems", 1985; S. Haddadin,
//! A. Albu-Schaeffer, G. Hirzinger, "Requirements for safe robots", IJRR 2009.

pub mod clamp;
pub mod lumped;
pub mod model;
pub mod run;

pub use clamp::{static_clamp_force, StaticClamp};
pub use model::{ArmContact, ArmError, ArmSimulation, BodySupport, JointDrive, Observe};
pub use run::{simulate, ArmImpactResult, ArmTrace};
