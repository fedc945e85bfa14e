//! The collaborative cell of hpea-safety and the power-and-force-limiting check of a whole
//! robot trajectory (issue 10).
//!
//! * [`params`]: what a scenario states: the covers of the robot's links, its stop
//!   behaviour, the person's body regions (or a [`posture`] that places them), the check's
//!   options.
//! * [`Cell`] ([`geometry`]): the robot's collision shapes with their covers and the
//!   regions as parry3d shapes, and the first touch of each link with each region along the
//!   link's instantaneous motion (nonlinear shape casting).
//! * [`Check`] ([`check`]): every sample's contacts (point, normal, approach speed, reflected
//!   mass, driving joint), each judged by this project's impact model and verdict policy
//!   (`hpea-sweep`'s evaluation and largest permissible speed), with the speed scale that
//!   makes it pass; the worst case per segment and per region.
//!
//! No I/O: the robot, the motion and the parameters come in as values.

#![warn(missing_docs)]

pub mod arm;
mod arm_row;
pub mod check;
mod error;
pub mod geometry;
mod lumped_row;
pub mod params;
pub mod posture;

pub use check::{ActuatorInertia, Check, CheckResult, Contact, Row, Summary, Worst};
pub use error::CellError;
pub use geometry::{Cell, MeshPoints, Touch};
pub use params::{
    BrakingParams, CheckOptions, CoverParams, PersonParams, PostureKind, PostureParams,
    RegionParams, RegionShapeKind, StopParams, StoppingTable,
};
