//! The HPEA controller (Rouzbeh et al. 2019, sections V-VI) and the experiments of
//! section VIII, run against the simulated plant of `hpea-plant`.

#![warn(missing_docs)]

pub mod controller;
pub mod error;
pub mod estimator;
pub mod experiment;
pub mod identify;
pub mod inverse_valve;
pub mod observer;
pub mod signal;
pub mod trajectory;

pub use controller::{Command, Controller, ControllerParams, NominalModelParams};
pub use error::ControlError;
pub use estimator::{EstimatorParams, PayloadEstimate};
pub use experiment::{pressure_tracking, track, ClosedLoop, Mode, TrackingOptions, TrackingResult};
pub use hpea_plant::ChamberGroup;
pub use identify::{identify_valves, IdentificationMethod, IdentificationParams, ValveModels};
pub use observer::MomentumObserver;
