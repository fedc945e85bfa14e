//! Biomechanical limits of ISO/TS 15066:2016 *Robots and robotic devices —
//! Collaborative robots*, Annex A, and checks of simulated contact peaks
//! against them.
//!
//! # What is in here
//!
//! * The body-region table: Table A.2 (maximum quasi-static force per body
//!   region and maximum quasi-static pressure per body spot, including the
//!   non-dominant-hand values) and Table A.3 (effective spring constant `K`
//!   and effective mass `m_H`), for the twelve [`BodyRegion`]s. It is
//!   embedded from `data/annex-a.toml` (stored in the tables' own units,
//!   N/cm^2, N and N/mm, with its provenance) and converted to SI units once,
//!   on first use: see [`region_data`] and [`provenance`].
//! * Limit sets as versioned data: a [`LimitSet`] holds one such table with its name,
//!   version, source and the SHA-256 of its canonical content. The built-in set
//!   `iso-ts-15066-2016` ([`LimitSet::iso_ts_15066_2016`]) is the table above; other sets
//!   (ISO 10218-2:2025, DGUV/IFA FB HM-080, ...) are files of the same schema
//!   ([`LimitSet::load`]). Its methods give the limits and the checks; the free functions
//!   below are the built-in set.
//! * Limits: [`force_limit_n`], [`pressure_limit_pa`] and
//!   [`pressure_limit_for_spot_pa`]. For [`ContactType::Transient`] contact
//!   the permissible force and pressure are **twice** the quasi-static values
//!   (footnote of Table A.2), **except** for skull-and-forehead and face: the
//!   standard gives no transient value for the head, so transient head
//!   contact is not permissible and the limit is `None`.
//! * The Annex A two-body energy-transfer model in [`annex_a`]: reduced
//!   mass, effective robot mass, transferred energy and maximum permissible
//!   relative speed.
//! * The assessment policy, [`assess_force`]: how an observed contact (peak, settled or
//!   not, energy bound, clamping) becomes a verdict; every command uses it.
//! * Checks: [`check_peak_force`] and [`check_peak_pressure`] give a
//!   [`Outcome`] (`PASS`, `FAIL`, `NOT-PERMISSIBLE`, `INCONCLUSIVE` after
//!   a caller downgrades an untrustworthy result).
//!
//! Every quantity is in SI units (N, Pa, N/m, kg, m/s, J, m^2) and every
//! public name carries its unit. Invalid numeric input is an [`IsoError`],
//! never a verdict.
//!
//! # Provenance — cross-check before release
//!
//! The values were gathered from **public secondary sources** that quote the
//! standard (robotics papers and open-source safety controllers), not from
//! the standard itself. Cross-check every value against ISO/TS 15066:2016
//! before a release.
//!
//! # Example
//!
//! ```
//! use hpea_iso15066::{check_peak_force, BodyRegion, ContactType, Outcome};
//!
//! let check = check_peak_force(BodyRegion::Chest, ContactType::Transient, 250.0)?;
//! assert_eq!(check.limit_n(), Some(280.0)); // 2 x 140 N
//! assert_eq!(check.verdict(), Outcome::Pass);
//!
//! let head = check_peak_force(BodyRegion::Face, ContactType::Transient, 1.0)?;
//! assert_eq!(head.verdict(), Outcome::NotPermissible);
//! # Ok::<(), hpea_iso15066::IsoError>(())
//! ```

#![warn(missing_docs)]

pub mod annex_a;
mod assess;
mod check;
mod error;
mod limits;
mod pressure_assess;
mod region;
mod table;

pub use assess::{assess_force, ForceAssessment, ObservedContact};
pub use check::{
    check_peak_force, check_peak_pressure, worst, ForceCheck, Outcome, PressureCheck, OUTCOMES,
};
pub use error::IsoError;
pub use limits::{bounds, serialize_limit_set_id, LimitSet, LimitSetId};
pub use pressure_assess::{
    assess_pressure, verdict_label, PressureAssessment, PRESSURE_NOT_ASSESSED,
};
pub use region::{BodyRegion, ContactType};
pub use table::{
    force_limit_n, pressure_limit_for_spot_pa, pressure_limit_pa, provenance, region_data,
    Provenance, RegionData, Spot,
};
