//! Lumped-parameter constrained head-impact models for a robot joint driven by an electric
//! actuator (motor + harmonic drive), a pneumatic actuator, or the hybrid pneumatic-electric
//! actuator (HPEA).
//!
//! Reference: S. Rouzbeh, D. W. Bone, G. Ashby, E. Li, "Design, Implementation and Control of
//! an Improved Hybrid Pneumatic-Electric Actuator for Robot Arms", IEEE Access 7, 2019,
//! section VII (Fig. 6 a-c, eqs. 30-49, Table 2).
//!
//! * [`params`]: joint-level parameters with the paper's values as defaults;
//! * [`model`]: the reduction to the contact point (eq. 30, `K_PL = K_P/d_i^2`, eqs. 33-35);
//! * [`air`]: the air stiffness variants (eqs. 45-49);
//! * [`sim`]: the velocity-Verlet integration with sampled controllers, force delay,
//!   saturation and Karnopp friction (eq. 31);
//! * [`batch`]: many impacts of one kind integrated in lockstep (lanes), bit-identical to
//!   [`simulate`];
//! * [`settle`]: when a run has been observed long enough (the settling criterion every
//!   verdict depends on).
//!
//! ```
//! use hpea_impact::{simulate, Actuator, ImpactParams, RunOptions};
//! // The paper's Fig. 7: a fixed 0.1 s window.
//! let mut p = ImpactParams::paper();
//! p.simulation.observation = hpea_impact::Observation::Window;
//! let r = simulate(&p, Actuator::Electric, RunOptions::default()).unwrap();
//! assert!((r.peak_force_n - 63.1).abs() < 0.03 * 63.1);
//! // The default observes until the contact has settled.
//! let r = simulate(&ImpactParams::paper(), Actuator::Electric, RunOptions::default()).unwrap();
//! assert!(r.settled);
//! ```

#![warn(missing_docs)]

pub mod air;
#[cfg(target_arch = "x86_64")]
mod avx2;
pub mod batch;
pub mod error;
pub mod model;
pub mod params;
pub mod settle;
pub mod sim;
pub mod simulator;

pub use batch::{simulate_batch, simulate_lanes};
pub use error::ImpactError;
pub use hpea_contact::{ContactDamping, ContactModel};
pub use model::{Actuator, ContactPointModel};
pub use params::{
    AfterStop, AirStiffnessModel, Detector, ImpactParams, InitialState, ProtectiveStopParams,
    StopCategory, DEFAULT_OBSERVER_GAIN_PER_S, DEFAULT_OBSERVER_THRESHOLD_NM,
    DEFAULT_STOP_DECELERATION_RAD_PER_S2,
};
pub use settle::{Observation, SettledBy, Settling, SettlingParams};
pub use sim::{simulate, simulate_all, ImpactResult, ObserverTrace, RunOptions, Trace};
pub use simulator::{simulate_each, Lumped, ResultCountMismatch, SimulationError, Simulator};
