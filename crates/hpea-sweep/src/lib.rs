//! Design-space sweeps: actuators x contact points x payloads x speeds, every point simulated
//! and checked against ISO/TS 15066 (force and pressure, quasi-static for constrained body
//! regions and transient for free ones), and the largest permissible speed (a scan, then bisection: [`largest_passing_speed`]).
//!
//! * **Deterministic.** Points are numbered in a fixed order (actuator slowest, then contact
//!   point, payload, speed fastest); each is simulated independently and rows are written in
//!   index order, so the output is byte for byte the same whatever the thread count.
//! * **Streaming.** Points are evaluated in chunks of [`CHUNK`] in parallel (rayon) and written
//!   to `results.csv` as each chunk completes: memory does not grow with the sweep.
//! * **Sharded.** `--shard K/N` evaluates the points with `index % N == K - 1`; [`merge`]
//!   joins shard outputs by index into the same `results.csv` a single run would write.
//!   Every output records what it belongs to in the [`Manifest`] of its `summary.json` (the
//!   SHA-256 of the sweep spec and model, the shard, the point counts, the SHA-256 of
//!   `results.csv`, the files written), and [`merge`] refuses anything that does not add up.
//! * **All or nothing.** A run writes into a hidden staging directory inside the output
//!   directory ([`Staging`]) and moves its files into place only when every one is written,
//!   `summary.json` last: an interrupted run leaves the earlier run's files as they were, and
//!   a finished run replaces every file the earlier run's manifest lists.
//! * **Conservative.** A point whose simulation fails or goes non-finite is `ERROR`, a peak
//!   still rising at the end of the window is `INCONCLUSIVE`, a transient contact with the
//!   head or face is `NOT-PERMISSIBLE`; only a point within both its force and its pressure
//!   limit is `PASS`.
//!
//! Contact pressure needs the robot's contact surface ([`ContactPoint::surface`]): Hertz
//! contact of a sphere, cylinder or edge with the cover's and the body's moduli, or a given
//! area ([`hpea_contact::pressure`]), from the peak force the force verdict uses. Without a
//! surface the pressure is **not assessed**: the row's pressure fields are empty, its note
//! says so, and a PASS is a force-only PASS ([`verdict_label`]), never a pressure pass.

#![warn(missing_docs)]

use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use hpea_contact::{ContactPressure, ContactSurface, HertzMaterial, PressureMeasure};

/// The largest approach speed a sweep point may have, m/s (the range the lumped model is
/// checked over; a faster contact is not simulated, never clipped to this).
pub const MAX_SPEED_M_PER_S: f64 = 10.0;
use hpea_impact::{Actuator, ContactPointModel, ImpactParams, ImpactResult};
pub use hpea_impact::{Lumped, SimulationError, Simulator};
use hpea_iso15066::{
    annex_a, assess_force, BodyRegion, ContactType, LimitSet, LimitSetId, Outcome,
};
// The pressure policy lives with the typed verdict (hpea-iso15066); re-exported here, where
// sweeps and the scenario's assessment have always found it.
pub use hpea_iso15066::{
    assess_pressure, verdict_label, PressureAssessment, PRESSURE_NOT_ASSESSED,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

pub mod search;
pub mod sink;
pub use search::{
    largest_passing_speed, largest_passing_speed_many, Evaluation, SpeedSample, SpeedSearch,
    SpeedSearchResult,
};
pub use sink::{CsvSink, Sink, SummarySink};

/// Points evaluated per parallel chunk before they are written.
pub const CHUNK: usize = 4096;

/// The largest sweep: at most this many design points (the product of the axis lengths),
/// checked by [`check_grid_size`] before any axis is expanded. A point's row is about 200
/// bytes, so the bound is a `results.csv` of about 200 GB.
pub const MAX_POINTS: u64 = 1_000_000_000;

/// Why a sweep could not run.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A sweep parameter is out of range.
    #[error(transparent)]
    InvalidParameter(#[from] hpea_fmt::InvalidParameter),
    /// Shard outputs that cannot be merged (different sweeps, missing or duplicated shards,
    /// rows that do not parse or do not belong): the shard directory and what is wrong.
    #[error("merge: {what}: {message}")]
    Merge {
        /// The shard directory or file at fault, or the missing shard.
        what: String,
        /// What differs or is wrong.
        message: String,
    },
    /// The impact engine failed other than on a bad parameter (a bad parameter is an
    /// [`SweepError::InvalidParameter`] of its own, not wrapped).
    #[error(transparent)]
    Impact(hpea_impact::ImpactError),
    /// The caller stopped the sweep between two chunks (a [`Sink`] returned it: the Python
    /// bindings on Ctrl-C). Nothing of a partial sweep is a result.
    #[error("the sweep was cancelled")]
    Cancelled,
    /// An output directory that holds files hpea did not write and no earlier hpea output
    /// ([`check_out_dir`]): writing into it could replace a `results.csv` or `summary.json`
    /// of someone else's.
    #[error("{dir}: {problem}")]
    OutDir {
        /// The directory.
        dir: String,
        /// What is in the way (names a file that is not hpea's).
        problem: String,
        /// Whether it is only in the way unless forced (a directory holding files hpea did
        /// not write), not a path that cannot be an output directory at all.
        forceable: bool,
    },
    /// Reading or writing files.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong (an `std::io::Error`, a CSV or JSON error).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

fn invalid(field: &str, value: impl hpea_fmt::Shown, allowed: &str) -> SweepError {
    hpea_fmt::InvalidParameter::new(field, value, allowed).into()
}

fn refuse(what: &Path, message: impl std::fmt::Display) -> SweepError {
    SweepError::Merge {
        what: what.display().to_string(),
        message: message.to_string(),
    }
}

/// The number of points of a grid with these axes (name, length), or the one "too many
/// points" error: more than [`MAX_POINTS`], or a product that overflows. Call it with the
/// axis lengths before expanding the axes, so that nothing large is allocated.
pub fn check_grid_size(axes: &[(&str, u64)]) -> Result<u64, SweepError> {
    let product = axes
        .iter()
        .try_fold(1u64, |n, &(_, len)| n.checked_mul(len));
    let shape = axes
        .iter()
        .map(|(name, len)| format!("{len} {name}"))
        .collect::<Vec<_>>()
        .join(" x ");
    match product {
        Some(n) if n <= MAX_POINTS => Ok(n),
        _ => Err(invalid(
            "sweep size",
            format!(
                "{} points ({shape})",
                product.map_or("more than 2^64".to_string(), |n| n.to_string())
            ),
            &format!("at most {MAX_POINTS} points"),
        )),
    }
}

/// Rejects an axis that lists a value twice (it would be simulated and counted twice).
/// `key` maps a value to something ordered whose equality is the values' (for `f64`:
/// [`f64_key`]).
pub fn check_distinct<T: std::fmt::Display, K: Ord>(
    axis: &str,
    values: &[T],
    key: impl Fn(&T) -> K,
) -> Result<(), SweepError> {
    let mut keyed: Vec<(K, usize)> = values
        .iter()
        .enumerate()
        .map(|(i, v)| (key(v), i))
        .collect();
    keyed.sort();
    match keyed.windows(2).find(|w| w[0].0 == w[1].0) {
        Some(w) => Err(invalid(
            axis,
            values[w[0].1].to_string(),
            "each value once (this one is listed more than once)",
        )),
        None => Ok(()),
    }
}

/// Rejects a body region or a contact distance listed twice (the contact points of a sweep
/// without a scene are their product).
pub fn check_contact_axes(regions: &[BodyRegion], distances_m: &[f64]) -> Result<(), SweepError> {
    check_distinct(
        "body regions (--body-regions, sweep.body_regions)",
        regions,
        |r| r.as_str(),
    )?;
    check_distinct(
        "contact distances (--contact-distances, sweep.contact_distances_m)",
        distances_m,
        f64_key,
    )
}

/// A key for [`check_distinct`] on finite `f64` values: equal keys exactly for equal values
/// (`-0.0` and `0.0` are one value).
pub fn f64_key(v: &f64) -> u64 {
    (v + 0.0).to_bits()
}

/// An impact-engine error as a sweep error: a bad parameter stays one message, unwrapped.
fn from_impact(e: hpea_impact::ImpactError) -> SweepError {
    match e {
        hpea_impact::ImpactError::InvalidParameter(p) => SweepError::InvalidParameter(p),
        other => SweepError::Impact(other),
    }
}

/// Where the arm touches the person: a body region at a contact distance (the lever arm
/// of the normal force about the driven joint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactPoint {
    /// Name (the scene body, or `d=0.7` for a plain distance).
    pub label: String,
    /// Lever arm of the contact normal about the driven joint, the impact model's `d_i`.
    pub contact_distance_m: f64,
    /// ISO/TS 15066 body region.
    pub body_region: BodyRegion,
    /// Backed by a wall or table (quasi-static, clamping) or free (transient).
    pub constrained: bool,
    /// The robot's contact surface, for the pressure ([`ContactSurface::NotGiven`]: the
    /// pressure is not assessed).
    pub surface: ContactSurface,
    /// The cover's stiffness at this contact (None: the base parameters').
    pub cover_stiffness_n_per_m: Option<f64>,
    /// The cover's thickness at this contact, the most it compresses before the link
    /// carries the load (`hpea_contact`; None: the base parameters' `contact.cover_thickness_m`).
    /// Not serialised when None, so a sweep without it keeps its manifest hash.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cover_thickness_m: Option<f64>,
}

impl ContactPoint {
    /// The contact type whose limits apply.
    pub fn contact_type(&self) -> ContactType {
        if self.constrained {
            ContactType::QuasiStatic
        } else {
            ContactType::Transient
        }
    }
}

/// A sweep: the base parameters and the axes. Serialised (canonical JSON) for the
/// [`Manifest`]'s hash, so every field is part of a sweep's identity.
#[derive(Debug, Clone, Serialize)]
pub struct SweepSpec {
    /// Everything not on an axis.
    pub base: ImpactParams,
    /// Actuators.
    pub actuators: Vec<Actuator>,
    /// Contact points (distance x region x constrained).
    pub contact_points: Vec<ContactPoint>,
    /// Payload masses (at `base.payload.distance_m`).
    pub payloads_kg: Vec<f64>,
    /// Approach speeds at the contact point.
    pub speeds_m_per_s: Vec<f64>,
    /// How the model's pressure maps onto the ISO/TS 15066 1 cm^2 measuring area.
    pub pressure_measure: PressureMeasure,
    /// The limit set: force and pressure limits, and the Annex A spring constant and
    /// effective mass of each body region (default in scenarios: `iso-ts-15066-2016`).
    /// Serialised (and so hashed into the manifest) as its name, version, source and hash.
    #[serde(serialize_with = "hpea_iso15066::serialize_limit_set_id")]
    pub limits: Arc<LimitSet>,
}

/// One design point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignPoint {
    /// Index in the full sweep.
    pub index: u64,
    /// Actuator.
    pub actuator: Actuator,
    /// Index into `contact_points`.
    pub contact: usize,
    /// Payload.
    pub payload_kg: f64,
    /// Speed.
    pub speed_m_per_s: f64,
}

impl SweepSpec {
    /// Checks the axes (values themselves are checked by the impact model per point).
    pub fn validate(&self) -> Result<(), SweepError> {
        let nonempty = |name: &str, n: usize| {
            if n == 0 {
                Err(invalid(name, "[]", "at least one value"))
            } else {
                Ok(())
            }
        };
        nonempty("actuators", self.actuators.len())?;
        nonempty("contact points", self.contact_points.len())?;
        nonempty("payloads", self.payloads_kg.len())?;
        nonempty("speeds", self.speeds_m_per_s.len())?;
        check_grid_size(&self.axis_lengths())?;
        check_distinct(
            "actuators (--actuators, sweep.actuators)",
            &self.actuators,
            |a| a.name(),
        )?;
        for &v in &self.speeds_m_per_s {
            if !(v.is_finite() && (0.0..=MAX_SPEED_M_PER_S).contains(&v)) {
                return Err(invalid(
                    "speeds (--speeds, sweep.speeds_m_per_s)",
                    v,
                    "finite speeds in [0, 10] m/s",
                ));
            }
        }
        check_distinct(
            "speeds (--speeds, sweep.speeds_m_per_s)",
            &self.speeds_m_per_s,
            f64_key,
        )?;
        for &m in &self.payloads_kg {
            if !(m.is_finite() && (0.0..=1000.0).contains(&m)) {
                return Err(invalid(
                    "payloads (--payloads-kg, sweep.payloads_kg)",
                    m,
                    "finite masses in [0, 1000] kg",
                ));
            }
        }
        check_distinct(
            "payloads (--payloads-kg, sweep.payloads_kg)",
            &self.payloads_kg,
            f64_key,
        )?;
        for c in &self.contact_points {
            if !(c.contact_distance_m.is_finite()
                && c.contact_distance_m > 0.0
                && c.contact_distance_m <= 10.0)
            {
                return Err(invalid(
                    "contact distances",
                    c.contact_distance_m,
                    "finite distances in (0, 10] m",
                ));
            }
            c.surface.validate()?;
            if let Some(t) = c.cover_thickness_m {
                if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
                    return Err(invalid(
                        &format!("cover_thickness_m of contact point {}", c.label),
                        t,
                        "a finite number in [0, 1] m",
                    ));
                }
            }
            // A point's own cover stiffness against the link behind it (the base's
            // contact.link_stiffness_n_per_m, checked against the base's cover there).
            if let (Some(k_c), Some(k_l)) = (
                c.cover_stiffness_n_per_m,
                self.base.contact.link_stiffness_n_per_m,
            ) {
                if k_c.partial_cmp(&k_l) == Some(std::cmp::Ordering::Greater) || k_c.is_nan() {
                    return Err(invalid(
                        &format!("cover_stiffness_n_per_m of contact point {}", c.label),
                        k_c,
                        &format!(
                            "at most contact.link_stiffness_n_per_m = {} N/m: the link behind the cover is at least as stiff as the cover",
                            hpea_fmt::short(k_l)
                        ),
                    ));
                }
            }
        }
        // The same region at the same distance twice (a body region or a contact distance
        // listed twice, or two scene bodies with one name).
        check_distinct(
            "contact points (body regions x contact distances, or the scene's bodies)",
            &self
                .contact_points
                .iter()
                .map(|c| format!("{} on {}", c.label, c.body_region))
                .collect::<Vec<_>>(),
            |l| l.clone(),
        )?;
        // What the swept actuators use: another actuator's section is not this sweep's.
        for &a in &self.actuators {
            self.base.validate_for(a).map_err(from_impact)?;
        }
        Ok(())
    }

    /// The axes' names and lengths, for [`check_grid_size`].
    pub fn axis_lengths(&self) -> [(&'static str, u64); 4] {
        [
            ("actuators", self.actuators.len() as u64),
            ("contact points", self.contact_points.len() as u64),
            ("payloads", self.payloads_kg.len() as u64),
            ("speeds", self.speeds_m_per_s.len() as u64),
        ]
    }

    fn len_checked(&self) -> Option<u64> {
        (self.actuators.len() as u64)
            .checked_mul(self.contact_points.len() as u64)?
            .checked_mul(self.payloads_kg.len() as u64)?
            .checked_mul(self.speeds_m_per_s.len() as u64)
    }

    /// Number of design points.
    pub fn len(&self) -> u64 {
        self.len_checked().unwrap_or(u64::MAX)
    }

    /// Whether the sweep is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The design point with this index (mixed radix: actuator, contact, payload, speed).
    pub fn point(&self, index: u64) -> DesignPoint {
        let ns = self.speeds_m_per_s.len() as u64;
        let np = self.payloads_kg.len() as u64;
        let nc = self.contact_points.len() as u64;
        let s = index % ns;
        let p = (index / ns) % np;
        let c = (index / (ns * np)) % nc;
        let a = index / (ns * np * nc);
        DesignPoint {
            index,
            actuator: self.actuators[a as usize],
            contact: c as usize,
            payload_kg: self.payloads_kg[p as usize],
            speed_m_per_s: self.speeds_m_per_s[s as usize],
        }
    }

    /// The design points of `shard` in index order (`index % n == k - 1`; [`Shard::ALL`]:
    /// every point).
    pub fn points(&self, shard: Shard) -> impl Iterator<Item = DesignPoint> + '_ {
        let total = self.len();
        let mut next = Some(shard.k - 1).filter(|&i| i < total);
        std::iter::from_fn(move || {
            let i = next?;
            next = i.checked_add(shard.n).filter(|&j| j < total);
            Some(self.point(i))
        })
    }

    /// The impact parameters of a design point: speed, contact distance, payload, and the
    /// body region's spring constant in place of `K_h` (and its effective mass when free).
    pub fn params_for(&self, point: &DesignPoint) -> ImpactParams {
        let c = &self.contact_points[point.contact];
        let data = self.limits.region(c.body_region);
        let mut p = self.base.clone();
        p.simulation.speed_m_per_s = point.speed_m_per_s;
        p.simulation.contact_distance_m = c.contact_distance_m;
        p.payload.mass_kg = point.payload_kg;
        p.contact.body_stiffness_n_per_m = data.spring_constant_n_per_m;
        p.contact.body_mass_kg = (!c.constrained).then_some(data.effective_mass_kg);
        if let Some(k) = c.cover_stiffness_n_per_m {
            p.contact.cover_stiffness_n_per_m = k;
        }
        if let Some(t) = c.cover_thickness_m {
            p.contact.cover_thickness_m = Some(t);
        }
        p
    }
}

/// One evaluated design point: a row of `results.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Index in the full sweep.
    pub index: u64,
    /// Actuator (serialised `electric`, `pneumatic`, `hybrid`).
    pub actuator: Actuator,
    /// Approach speed at the contact.
    pub speed_m_per_s: f64,
    /// Lever arm of the contact.
    pub contact_distance_m: f64,
    /// Payload.
    pub payload_kg: f64,
    /// ISO/TS 15066 region (serialised kebab-case, e.g. `skull-and-forehead`).
    pub body_region: BodyRegion,
    /// Contact point label.
    pub contact_point: String,
    /// quasi-static (constrained) or transient (free).
    pub contact_type: ContactType,
    /// Peak contact force observed.
    pub peak_force_n: Option<f64>,
    /// Whether the contact had settled when observation ended (only a settled point can
    /// PASS; `hpea_impact::settle`).
    pub settled: bool,
    /// How long the point was observed after contact onset.
    pub observed_s: Option<f64>,
    /// The energy bound on every later force, when the run settled by it; the verdict and
    /// the margin are then taken on `max(peak, bound)`.
    pub force_bound_n: Option<f64>,
    /// The force limit that applies (empty: not permissible).
    pub limit_n: Option<f64>,
    /// limit - peak.
    pub margin_n: Option<f64>,
    /// Peak contact pressure.
    pub peak_pressure_pa: Option<f64>,
    /// The pressure limit that applies.
    pub pressure_limit_pa: Option<f64>,
    /// Pressure limit - peak pressure.
    pub pressure_margin_pa: Option<f64>,
    /// The pressure check alone; empty when the pressure is not assessed (no contact
    /// surface), which is never a pressure pass.
    pub pressure_verdict: Option<Outcome>,
    /// PASS, INCONCLUSIVE, FAIL, NOT-PERMISSIBLE or ERROR.
    pub verdict: Outcome,
    /// Why a verdict is not PASS, or the error.
    pub note: String,
}

/// Evaluates one design point. Never panics; a failed simulation is an `ERROR` row.
pub fn evaluate(spec: &SweepSpec, point: &DesignPoint, sim: &dyn Simulator) -> PointResult {
    let params = spec.params_for(point);
    assess_point(spec, point, sim.simulate(&params, point.actuator))
}

/// Evaluates several design points with one [`Simulator::simulate_many`] call (the lumped
/// model integrates them side by side in lanes, [`hpea_impact::batch`]); every row is the
/// one [`evaluate`] gives, in the order of `points`. A simulator that returns another number
/// of results than points gives an ERROR row for every point ([`hpea_impact::simulate_each`]).
pub fn evaluate_many(
    spec: &SweepSpec,
    points: &[DesignPoint],
    sim: &dyn Simulator,
) -> Vec<PointResult> {
    let params: Vec<ImpactParams> = points.iter().map(|p| spec.params_for(p)).collect();
    let jobs: Vec<(&ImpactParams, Actuator)> = params
        .iter()
        .zip(points)
        .map(|(p, pt)| (p, pt.actuator))
        .collect();
    hpea_impact::simulate_each(sim, &jobs)
        .into_iter()
        .zip(points)
        .map(|(r, pt)| assess_point(spec, pt, r))
        .collect()
}

/// The row of one design point from its simulation: the force and pressure verdicts.
/// [`evaluate`] is `assess_point(spec, point, sim.simulate(..))`; a caller that needs more
/// of the simulation than the row holds (the trajectory check: the stop's detection time)
/// simulates itself and assesses here.
pub fn assess_point(
    spec: &SweepSpec,
    point: &DesignPoint,
    simulated: Result<ImpactResult, SimulationError>,
) -> PointResult {
    let c = &spec.contact_points[point.contact];
    let mut row = PointResult::unassessed(
        &spec.limits,
        c,
        point.index,
        point.actuator,
        point.speed_m_per_s,
        point.payload_kg,
    );
    let r = match simulated {
        Ok(r) => r,
        Err(e) => {
            row.note = e.to_string();
            return row;
        }
    };
    row.observed_s = Some(r.observed_s);
    assess_observed(
        &spec.limits,
        c,
        spec.pressure_measure,
        &r.observed_contact(),
        r.assessed_force_n(),
        &mut row,
    );
    row
}

/// The verdict of one observed contact, into `row` (its verdict, force, margin, pressure
/// and notes): the one composition of a contact's verdict, used by every simulated
/// contact (a sweep's points through [`assess_point`], the whole-arm contacts of the
/// trajectory check). `assessed_force_n` is the force the verdict is taken on (the peak,
/// or the energy bound when that is larger); the pressure is that of the same force.
pub fn assess_observed(
    limits: &LimitSet,
    c: &ContactPoint,
    pressure_measure: PressureMeasure,
    observed: &hpea_iso15066::ObservedContact,
    assessed_force_n: f64,
    row: &mut PointResult,
) {
    let contact_type = c.contact_type();
    row.settled = observed.settled;
    row.force_bound_n = observed.force_bound_n;
    // The one assessment policy (hpea_iso15066::assess_force): unsettled is never a PASS.
    let assessed = match assess_force(limits, c.body_region, contact_type, observed) {
        Ok(f) => f,
        Err(e) => {
            row.note = e.to_string();
            return;
        }
    };
    // The pressure of the same peak force the force verdict uses.
    let pressure = match assess_pressure(
        limits,
        &c.surface,
        pressure_measure,
        c.body_region,
        contact_type,
        assessed_force_n,
    ) {
        Ok(p) => p,
        Err(e) => {
            row.note = e.to_string();
            return;
        }
    };
    let force = &assessed.force;
    row.peak_force_n = Some(observed.peak_force_n);
    row.margin_n = force.margin_n();
    row.peak_pressure_pa = pressure.checked_pa();
    row.pressure_limit_pa = pressure.limit_pa;
    row.pressure_margin_pa = pressure.margin_pa;
    row.pressure_verdict = pressure.verdict;
    // Not assessed adds nothing to the verdict: it is a force-only verdict, labelled so.
    let verdict = pressure.combined_with(assessed.verdict);
    let mut notes = Vec::new();
    if verdict == Outcome::NotPermissible {
        notes.push(format!(
            "transient contact with {} is not permissible",
            c.body_region
        ));
    }
    if let Some(n) = force.note() {
        notes.push(n.to_string());
    } else if let Some(reason) = observed
        .unsettled_reason
        .as_ref()
        .filter(|_| !observed.settled)
    {
        notes.push(format!("not settled: {reason}"));
    }
    if let Some(c) = assessed
        .clamping
        .as_ref()
        .filter(|c| !c.verdict().is_pass())
    {
        notes.push(format!(
            "clamped: {:.1} N left on the body is above the quasi-static limit",
            c.peak_force_n()
        ));
    }
    notes.extend(pressure.note);
    row.verdict = verdict;
    row.note = notes.join("; ");
}

impl PointResult {
    /// The row of a point at contact `c` before its impact is assessed: its limits, and an
    /// ERROR verdict until [`assess_observed`] fills it in.
    pub fn unassessed(
        limits: &LimitSet,
        c: &ContactPoint,
        index: u64,
        actuator: Actuator,
        speed_m_per_s: f64,
        payload_kg: f64,
    ) -> PointResult {
        let contact_type = c.contact_type();
        PointResult {
            index,
            actuator,
            speed_m_per_s,
            contact_distance_m: c.contact_distance_m,
            payload_kg,
            body_region: c.body_region,
            contact_point: c.label.clone(),
            contact_type,
            peak_force_n: None,
            settled: false,
            observed_s: None,
            force_bound_n: None,
            limit_n: limits.force_limit_n(c.body_region, contact_type),
            margin_n: None,
            peak_pressure_pa: None,
            pressure_limit_pa: limits.pressure_limit_pa(c.body_region, contact_type),
            pressure_margin_pa: None,
            pressure_verdict: None,
            verdict: Outcome::Error,
            note: String::new(),
        }
    }
}

/// Which slice of the sweep this run evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` (1 <= K <= N), the syntax of `hpea sweep --shard`; `field` names the
    /// option in the error.
    pub fn parse(field: &str, text: &str) -> Result<Shard, SweepError> {
        let bad = || invalid(field, text, "K/N with 1 <= K <= N, e.g. 3/8");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether this shard owns `index`.
    pub fn owns(&self, index: u64) -> bool {
        index % self.n == self.k - 1
    }

    /// How many of `total` points this shard owns.
    pub fn points(&self, total: u64) -> u64 {
        total / self.n + u64::from(total % self.n > self.k - 1)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// Per actuator and body region: how many points of each verdict and the worst case.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GroupSummary {
    /// Points.
    pub points: u64,
    /// PASS points.
    pub pass: u64,
    /// FAIL points.
    pub fail: u64,
    /// NOT-PERMISSIBLE points.
    pub not_permissible: u64,
    /// INCONCLUSIVE points.
    pub inconclusive: u64,
    /// ERROR points.
    pub error: u64,
    /// Largest peak force.
    pub max_peak_force_n: Option<f64>,
    /// Smallest force margin.
    pub min_margin_n: Option<f64>,
    /// The fastest speed at which every point of this group passed (None if none did).
    pub max_all_pass_speed_m_per_s: Option<f64>,
}

/// What a sweep output belongs to and what it holds: the `manifest` of `summary.json`.
/// [`merge`] joins only outputs whose manifests agree and whose files match them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The version of hpea-sweep that wrote it.
    pub tool_version: String,
    /// SHA-256 (hex) of the canonical JSON (keys sorted, no spaces) of the [`SweepSpec`]
    /// (base parameters and every axis), the model's name and its further parameters
    /// ([`SweepRun`]): equal exactly for shards of one sweep.
    pub spec_sha256: String,
    /// The impact model (`lumped` or `full`).
    pub model: String,
    /// This output's shard K (1-based) ...
    pub shard_k: u64,
    /// ... of N (`1/1`: the whole sweep, also after a merge).
    pub shard_n: u64,
    /// Rows in `results.csv`.
    pub points: u64,
    /// Points in the whole sweep.
    pub total_points: u64,
    /// Whether `results.csv` holds every point of the shard (false only for a merge with
    /// `--allow-incomplete` that lacked shards); [`merge`] refuses incomplete inputs.
    pub complete: bool,
    /// SHA-256 (hex) of `results.csv` as written.
    pub results_sha256: String,
    /// The files this run wrote in its directory (plain names, `summary.json` last): the
    /// files the next run into the same directory removes.
    pub files: Vec<String>,
}

impl Manifest {
    /// The shard this output is.
    pub fn shard(&self) -> Shard {
        Shard {
            k: self.shard_k,
            n: self.shard_n,
        }
    }
}

/// `summary.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// What this output belongs to.
    pub manifest: Manifest,
    /// Points in the whole sweep.
    pub total_points: u64,
    /// Points in this output.
    pub points: u64,
    /// Shards merged (1 for a single run).
    pub shards: Vec<String>,
    /// The worst verdict of all points ([`hpea_iso15066::worst`]); INCONCLUSIVE when there
    /// are none, and at best INCONCLUSIVE when points are missing. PASS only if every point
    /// of the sweep is here and passed.
    pub overall_verdict: Outcome,
    /// Points of the sweep not in this output (a merge with `--allow-incomplete`).
    pub missing_points: u64,
    /// The shards whose outputs were not merged (`K/N`).
    pub missing_shards: Vec<String>,
    /// The indices of the missing points, ascending (the first [`MISSING_LISTED`]).
    pub missing_indices: Vec<u64>,
    /// Keyed `actuator/body_region`.
    pub groups: BTreeMap<String, GroupSummary>,
    /// The limit set every point was checked against (name, version, source, hash); `None`
    /// only in a summary written before limit sets existed.
    #[serde(default)]
    pub limits: Option<LimitSetId>,
    /// Points whose pressure was not assessed (no contact surface): their verdicts are force
    /// only ([`Summary::verdict_label`]).
    #[serde(default)]
    pub pressure_not_assessed_points: u64,
}

/// At most this many missing indices are listed in `summary.json` (`missing_points` has
/// the count).
pub const MISSING_LISTED: u64 = 100_000;

impl Summary {
    /// ERROR points in this output.
    pub fn error_points(&self) -> u64 {
        self.groups.values().map(|g| g.error).sum()
    }

    /// The overall verdict with what it covers ([`verdict_label`]).
    pub fn verdict_label(&self) -> String {
        verdict_label(
            self.overall_verdict,
            self.points,
            self.pressure_not_assessed_points,
        )
    }
}

pub(crate) fn io_err(
    path: &Path,
    e: impl Into<Box<dyn std::error::Error + Send + Sync>>,
) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        source: e.into(),
    }
}

/// How a sweep is run: the impact model (named in the manifest and hashed with the spec),
/// the shard and the worker threads.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// The impact model's name (`lumped` or `full`).
    pub model: String,
    /// The model's inputs that the [`SweepSpec`] does not hold (the full model's plant and
    /// controller parameters), hashed with it; `Null` for none.
    pub model_params: serde_json::Value,
    /// The slice of the sweep to evaluate.
    pub shard: Shard,
    /// Worker threads (None: rayon's default, one per core).
    pub threads: Option<usize>,
}

impl SweepRun {
    /// The lumped model over the whole sweep with rayon's default threads.
    pub fn lumped() -> Self {
        SweepRun {
            model: "lumped".into(),
            model_params: serde_json::Value::Null,
            shard: Shard::ALL,
            threads: None,
        }
    }

    /// Checks the thread count.
    pub fn validate(&self) -> Result<(), SweepError> {
        check_threads(self.threads)
    }
}

/// A thread count is 1 to 1024 (None: one per core).
fn check_threads(threads: Option<usize>) -> Result<(), SweepError> {
    match threads {
        Some(t) if t == 0 || t > 1024 => Err(invalid("--threads", t, "1 to 1024")),
        _ => Ok(()),
    }
}

/// SHA-256 (hex) of the canonical JSON (object keys sorted, no spaces) of the spec, the
/// model's name and its parameters: the identity of a sweep in its [`Manifest`].
pub fn spec_sha256(
    spec: &SweepSpec,
    model: &str,
    model_params: &serde_json::Value,
) -> Result<String, SweepError> {
    let value = serde_json::json!({
        "spec": spec,
        "model": model,
        "model_params": model_params,
    });
    let mut text = String::new();
    canonical_json(&value, &mut text);
    Ok(format!("{:x}", Sha256::digest(text.as_bytes())))
}

fn canonical_json(v: &serde_json::Value, out: &mut String) {
    use serde_json::Value;
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(k.clone()).to_string());
                out.push(':');
                canonical_json(&map[k], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical_json(item, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

/// A reader or writer that hashes (SHA-256) the bytes passing through.
pub(crate) struct Hashing<T> {
    pub(crate) inner: T,
    hasher: Sha256,
}

impl<T> Hashing<T> {
    pub(crate) fn new(inner: T) -> Self {
        Hashing {
            inner,
            hasher: Sha256::new(),
        }
    }

    pub(crate) fn hex(&self) -> String {
        format!("{:x}", self.hasher.clone().finalize())
    }
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.update(&buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

impl<R: Read> Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hasher.update(&buf[..n]);
        Ok(n)
    }
}

/// Prefix of the staging directories inside an output directory.
const STAGING_PREFIX: &str = ".hpea-staging-";

/// The files of one run, written into a hidden staging directory inside the output
/// directory and moved into place together by [`Staging::commit`]: first the earlier run's
/// `summary.json` and every file its manifest lists are removed, then the new files are
/// moved in, `summary.json` last. An interrupted run leaves the earlier run as it was (and
/// a staging directory that the next run removes); a failed one removes its staging
/// directory. Only plain `.csv`, `.json`, `.svg` and `.png` names that a manifest lists
/// are ever removed. Two runs into one directory at the same time are not supported.
#[derive(Debug)]
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    files: Vec<String>,
    committed: bool,
    // Whether `begin` created the output directory (removed again, if empty, on failure).
    created_out: bool,
}

impl Staging {
    /// Creates `out_dir` (if needed) and a fresh staging directory in it, removing the
    /// staging directories of interrupted runs.
    pub fn begin(out_dir: &Path) -> Result<Staging, SweepError> {
        let created_out = !out_dir.exists();
        std::fs::create_dir_all(out_dir).map_err(|e| io_err(out_dir, e))?;
        for entry in std::fs::read_dir(out_dir).map_err(|e| io_err(out_dir, e))? {
            let entry = entry.map_err(|e| io_err(out_dir, e))?;
            let stale = entry
                .file_name()
                .to_string_lossy()
                .starts_with(STAGING_PREFIX)
                && entry.file_type().is_ok_and(|t| t.is_dir());
            if stale {
                std::fs::remove_dir_all(entry.path()).map_err(|e| io_err(&entry.path(), e))?;
            }
        }
        let dir = out_dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        std::fs::create_dir(&dir).map_err(|e| io_err(&dir, e))?;
        Ok(Staging {
            out: out_dir.to_path_buf(),
            dir,
            files: Vec::new(),
            committed: false,
            created_out,
        })
    }

    /// The staging directory: write the run's files here.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Records a file written into [`Staging::path`] (a plain name).
    pub fn add_file(&mut self, name: &str) {
        if !self.files.iter().any(|f| f == name) {
            self.files.push(name.to_string());
        }
    }

    /// Writes `summary.json` (with the list of files in its manifest) and moves every
    /// file into the output directory, replacing the earlier run's.
    pub fn commit(mut self, summary: &mut Summary) -> Result<(), SweepError> {
        self.files.retain(|f| f != "summary.json");
        self.files.push("summary.json".into());
        summary.manifest.files = self.files.clone();
        write_summary(&self.dir, summary)?;
        let earlier = earlier_files(&self.out);
        let remove = |name: &str| {
            let path = self.out.join(name);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_err(&path, e)),
                _ => Ok(()),
            }
        };
        remove("summary.json")?;
        for name in earlier.iter().filter(|n| is_own_file_name(n)) {
            remove(name)?;
        }
        for name in &self.files {
            let (from, to) = (self.dir.join(name), self.out.join(name));
            std::fs::rename(&from, &to).map_err(|e| io_err(&to, e))?;
        }
        std::fs::remove_dir(&self.dir).map_err(|e| io_err(&self.dir, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
            if self.created_out {
                // Only if empty: nothing else is ever removed.
                let _ = std::fs::remove_dir(&self.out);
            }
        }
    }
}

/// Whether a command may write its files into `dir` (issue 24, item 7): `--out` into a
/// directory of someone else's silently replaced their `results.csv` or `summary.json`. It
/// may when the directory does not exist, is empty (but for the staging directories of
/// interrupted runs), holds an earlier hpea output ([`is_hpea_output`]), or with `force`.
/// Otherwise, or when `dir` is not a directory, a [`SweepError::OutDir`] naming the directory
/// and the first entry (by name) that is in the way; one that cannot be read is an
/// [`SweepError::Io`]. The one rule of every command that writes a directory (`hpea sweep`,
/// `merge`, `report`, `check-trajectory`, `robustness` and the default run's `hpea-out`).
pub fn check_out_dir(dir: &Path, force: bool) -> Result<(), SweepError> {
    let out_dir = |problem: String, forceable: bool| SweepError::OutDir {
        dir: dir.display().to_string(),
        problem,
        forceable,
    };
    let meta = match std::fs::metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io_err(dir, e)),
        Ok(m) => m,
    };
    if !meta.is_dir() {
        return Err(out_dir(
            "exists and is not a directory: give a directory for the outputs".into(),
            false,
        ));
    }
    if force || is_hpea_output(dir) {
        return Ok(());
    }
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| io_err(dir, e))? {
        let name = entry.map_err(|e| io_err(dir, e))?.file_name();
        if !name.to_string_lossy().starts_with(STAGING_PREFIX) {
            names.push(name);
        }
    }
    match names.iter().min() {
        None => Ok(()),
        Some(first) => Err(out_dir(format!(
            "holds {} and no earlier hpea output (a summary.json or report.json that hpea wrote): hpea would replace files it did not write",
            first.to_string_lossy()
        ), true)),
    }
}

/// Whether `dir` holds the output of an earlier hpea run, recognised by the file each
/// command writes last with what it is: a `summary.json` with a sweep's [`Manifest`]
/// (`hpea sweep`, `merge`, and a report's sweep), the `summary.json` of `hpea
/// check-trajectory` (the robot, the rows and the list of its files) or of `hpea robustness`
/// (samples, seed, spread, the verdict's percentile), a `report.json` of `hpea report`
/// (schema version, header with the tool's version), or the default run's `hpea-out`, whose
/// report is in `report/`.
pub fn is_hpea_output(dir: &Path) -> bool {
    let object = |name: &str| {
        std::fs::read_to_string(dir.join(name))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .filter(serde_json::Value::is_object)
    };
    let has = |v: &serde_json::Value, keys: &[&str]| keys.iter().all(|k| v.get(k).is_some());
    let report = |v: &serde_json::Value| {
        has(v, &["schema_version", "overall_verdict"])
            && v.get("header").is_some_and(|h| has(h, &["tool_version"]))
    };
    if let Some(s) = object("summary.json") {
        let sweep = s
            .get("manifest")
            .is_some_and(|m| has(m, &["tool_version", "spec_sha256", "files"]));
        let trajectory = has(&s, &["robot", "samples", "contacts", "rows", "files"]);
        let robustness = has(&s, &["samples", "seed", "spread", "verdict_percentile"]);
        if sweep || trajectory || robustness {
            return true;
        }
    }
    object("report.json").is_some_and(|r| report(&r))
        || object("report/report.json").is_some_and(|r| report(&r))
}

/// The files the earlier run in `out` wrote, from its manifest (none without one).
fn earlier_files(out: &Path) -> Vec<String> {
    #[derive(Deserialize)]
    struct Earlier {
        manifest: EarlierManifest,
    }
    #[derive(Deserialize)]
    struct EarlierManifest {
        files: Vec<String>,
    }
    std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Earlier>(&t).ok())
        .map(|e| e.manifest.files)
        .unwrap_or_default()
}

/// A name a run may have written: a plain file name (no directory, not hidden) with one of
/// the extensions the tool writes.
fn is_own_file_name(name: &str) -> bool {
    let p = Path::new(name);
    p.file_name().and_then(|n| n.to_str()) == Some(name)
        && !name.starts_with('.')
        && matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("csv" | "json" | "svg" | "png")
        )
}

/// The worker pool of a run (`None`: rayon's default, one thread per core).
fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, SweepError> {
    check_threads(threads)?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| {
            invalid(
                "--threads",
                e.to_string(),
                "a thread pool that can be built",
            )
        })
}

/// Evaluates the points of `shard` ([`SweepSpec::points`]) in parallel on `threads` workers,
/// in chunks of [`CHUNK`], and hands every chunk's rows, in index order, to each sink in
/// turn: the rows (and so what the sinks see) are the same whatever the thread count. No
/// file is touched here; `progress(done, total)` is called after every chunk. The spec is
/// validated first.
pub fn evaluate_into(
    spec: &SweepSpec,
    sim: &dyn Simulator,
    shard: Shard,
    threads: Option<usize>,
    sinks: &mut [&mut dyn Sink],
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(), SweepError> {
    spec.validate()?;
    let pool = thread_pool(threads)?;
    let mine = shard.points(spec.len());
    let mut points = spec.points(shard).peekable();
    let mut done = 0u64;
    let mut batch: Vec<DesignPoint> = Vec::with_capacity(CHUNK);
    while points.peek().is_some() {
        batch.clear();
        batch.extend(points.by_ref().take(CHUNK));
        // Tasks of a few lane vectors each (at least four tasks per worker); the rows do not
        // depend on how the points are split.
        let per_task = (batch.len() / (4 * pool.current_num_threads()))
            .clamp(hpea_impact::batch::LANES, 8 * hpea_impact::batch::LANES);
        let rows: Vec<PointResult> = pool.install(|| {
            batch
                .par_chunks(per_task)
                .map(|points| evaluate_many(spec, points, sim))
                .collect::<Vec<_>>()
                .into_iter()
                .flatten()
                .collect()
        });
        for sink in sinks.iter_mut() {
            sink.add(&rows)?;
        }
        done += rows.len() as u64;
        progress(done, mine);
    }
    Ok(())
}

/// Every row of `shard`, in index order, in memory ([`evaluate_into`] into a `Vec`): a
/// sweep as a library call, without files.
pub fn evaluate_points(
    spec: &SweepSpec,
    sim: &dyn Simulator,
    shard: Shard,
    threads: Option<usize>,
) -> Result<Vec<PointResult>, SweepError> {
    let mut rows = Vec::new();
    evaluate_into(spec, sim, shard, threads, &mut [&mut rows], &|_, _| {})?;
    Ok(rows)
}

/// Runs the points of `run.shard` into `out_dir/results.csv` and `out_dir/summary.json`
/// through a [`Staging`] directory (all or nothing). Everything is validated before the
/// first write. `progress(done, total)` is called after every chunk.
pub fn run_sweep(
    spec: &SweepSpec,
    sim: &dyn Simulator,
    run: &SweepRun,
    out_dir: &Path,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Summary, SweepError> {
    spec.validate()?;
    run.validate()?;
    let mut stage = Staging::begin(out_dir)?;
    let mut summary = sweep_into(spec, sim, run, &mut stage, progress)?;
    stage.commit(&mut summary)?;
    Ok(summary)
}

/// Evaluates the points of `run.shard` into `results.csv` in `stage` and returns the
/// summary with its manifest; [`Staging::commit`] then puts it in place (callers may add
/// files, such as plots, in between).
pub fn sweep_into(
    spec: &SweepSpec,
    sim: &dyn Simulator,
    run: &SweepRun,
    stage: &mut Staging,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Summary, SweepError> {
    spec.validate()?;
    run.validate()?;
    let shard = run.shard;
    let spec_sha256 = spec_sha256(spec, &run.model, &run.model_params)?;
    let total = spec.len();
    let mut csv = CsvSink::create(&stage.path().join("results.csv"))?;
    let mut acc = SummarySink::default();
    evaluate_into(
        spec,
        sim,
        shard,
        run.threads,
        &mut [&mut csv, &mut acc],
        progress,
    )?;
    let results_sha256 = csv.finish()?;
    stage.add_file("results.csv");
    let mut summary = acc.finish();
    if summary.points < total {
        // A shard is part of a sweep: the sweep's verdict comes from `merge`.
        summary.overall_verdict = summary.overall_verdict.worse(Outcome::Inconclusive);
    }
    summary.total_points = total;
    summary.shards = vec![shard.to_string()];
    summary.manifest = Manifest {
        tool_version: env!("CARGO_PKG_VERSION").into(),
        spec_sha256,
        model: run.model.clone(),
        shard_k: shard.k,
        shard_n: shard.n,
        points: summary.points,
        total_points: total,
        complete: true,
        results_sha256,
        files: Vec::new(),
    };
    summary.limits = Some(spec.limits.id());
    Ok(summary)
}

fn write_summary(out_dir: &Path, summary: &Summary) -> Result<(), SweepError> {
    let path = out_dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary).map_err(|e| io_err(&path, e))?;
    let mut f = std::fs::File::create(&path).map_err(|e| io_err(&path, e))?;
    writeln!(f, "{text}").map_err(|e| io_err(&path, e))?;
    f.sync_all().map_err(|e| io_err(&path, e))
}

/// Joins the shard outputs in `dirs` into `out_dir` (rows in index order, streaming k-way
/// merge, through a [`Staging`] directory: a refused merge writes nothing). Refused (a
/// [`SweepError::Merge`] naming the directory and what differs): an output without a
/// manifest or marked incomplete; shards of different sweeps (spec hash, model, tool
/// version, point count, number of slices); a shard given twice; a missing shard (unless
/// `allow_incomplete`); and, row by row, a row that does not parse or has an unknown
/// verdict, an index out of range or of another shard, a duplicated or out-of-order index,
/// more or fewer rows than the manifest says, or a `results.csv` whose SHA-256 differs
/// from its manifest's. With `allow_incomplete` a merge that lacks shards is written with
/// `complete: false`, the missing shards and indices, an overall verdict of at best
/// INCONCLUSIVE and no "all pass up to" speeds.
pub fn merge(
    dirs: &[PathBuf],
    out_dir: &Path,
    allow_incomplete: bool,
) -> Result<Summary, SweepError> {
    if dirs.is_empty() {
        return Err(invalid(
            "merge inputs",
            "none",
            "at least one shard directory",
        ));
    }
    refuse_out_dir_among_inputs(dirs, out_dir)?;
    // Every input's manifest, checked against the first one's before anything is written.
    let mut inputs: Vec<(PathBuf, Manifest)> = Vec::new();
    for d in dirs {
        let m = read_manifest(d)?;
        if let Some((d0, m0)) = inputs.first() {
            let differs =
                |what: &str, here: &dyn std::fmt::Display, there: &dyn std::fmt::Display| {
                    refuse(
                        d,
                        format!(
                        "a shard of a different sweep than {}: {what} {here} here, {there} there",
                        d0.display()
                    ),
                    )
                };
            if m.tool_version != m0.tool_version {
                return Err(differs("tool_version", &m.tool_version, &m0.tool_version));
            }
            if m.model != m0.model {
                return Err(differs("model", &m.model, &m0.model));
            }
            if m.total_points != m0.total_points {
                return Err(differs("total_points", &m.total_points, &m0.total_points));
            }
            if m.spec_sha256 != m0.spec_sha256 {
                return Err(differs("spec_sha256", &m.spec_sha256, &m0.spec_sha256));
            }
            if m.shard_n != m0.shard_n {
                return Err(refuse(
                    d,
                    format!(
                        "shard {} does not split the sweep like {} (shard {}): merge the shards of one --shard K/N split",
                        m.shard(),
                        d0.display(),
                        m0.shard()
                    ),
                ));
            }
        }
        if let Some((other, _)) = inputs.iter().find(|(_, o)| o.shard_k == m.shard_k) {
            return Err(refuse(
                d,
                format!(
                    "shard {} is given twice (also {})",
                    m.shard(),
                    other.display()
                ),
            ));
        }
        inputs.push((d.clone(), m));
    }
    inputs.sort_by_key(|(_, m)| m.shard_k);
    let first = inputs[0].1.clone();
    let (n, total) = (first.shard_n, first.total_points);
    let present: std::collections::BTreeSet<u64> = inputs.iter().map(|(_, m)| m.shard_k).collect();
    let merged_points: u64 = inputs.iter().map(|(_, m)| m.points).sum();
    let missing_points = total - merged_points;
    // The missing shards that own points, the first `MISSING_LISTED` of them.
    let missing_ks: Vec<u64> = (1..=n.min(total))
        .filter(|k| !present.contains(k))
        .take(MISSING_LISTED as usize)
        .collect();
    if missing_points > 0 && !allow_incomplete {
        let names: Vec<String> = missing_ks
            .iter()
            .take(8)
            .map(|&k| Shard { k, n }.to_string())
            .collect();
        return Err(SweepError::Merge {
            what: format!("shard {}", names.join(", ")),
            message: format!(
                "missing ({missing_points} of {total} points not merged); give every shard's directory, or --allow-incomplete for a partial merge whose verdict is at best INCONCLUSIVE"
            ),
        });
    }
    let mut readers = inputs
        .iter()
        .map(|(d, m)| ShardRows::open(d, m))
        .collect::<Result<Vec<_>, _>>()?;
    let mut stage = Staging::begin(out_dir)?;
    let (mut summary, results_sha256) = merge_into(&mut readers, stage.path())?;
    stage.add_file("results.csv");
    summary.total_points = total;
    summary.shards = inputs.iter().map(|(_, m)| m.shard().to_string()).collect();
    // The limit set the shards were checked against (equal for all: it is part of the spec
    // hash compared above).
    summary.limits = std::fs::read_to_string(inputs[0].0.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Summary>(&t).ok())
        .and_then(|s| s.limits);
    if missing_points > 0 {
        summary.overall_verdict = summary.overall_verdict.worse(Outcome::Inconclusive);
        for g in summary.groups.values_mut() {
            // A missing point could be a failure below any speed that passed here.
            g.max_all_pass_speed_m_per_s = None;
        }
        summary.missing_points = missing_points;
        summary.missing_shards = missing_ks
            .iter()
            .map(|&k| Shard { k, n }.to_string())
            .collect();
        summary.missing_indices = missing_indices(total, n, &missing_ks, MISSING_LISTED);
    }
    summary.manifest = Manifest {
        shard_k: 1,
        shard_n: 1,
        points: summary.points,
        complete: missing_points == 0,
        results_sha256,
        files: Vec::new(),
        ..first
    };
    stage.commit(&mut summary)?;
    Ok(summary)
}

/// The first `limit` indices, ascending, of the points owned by the shards `missing_ks`
/// (ascending) of an `n`-way split of `total` points.
fn missing_indices(total: u64, n: u64, missing_ks: &[u64], limit: u64) -> Vec<u64> {
    let mut out = Vec::new();
    let mut base = 0u64;
    while base < total {
        for &k in missing_ks {
            let i = base + (k - 1);
            if i >= total || out.len() as u64 >= limit {
                return out;
            }
            out.push(i);
        }
        base = match base.checked_add(n) {
            Some(b) => b,
            None => break,
        };
    }
    out
}

/// The manifest of a shard directory, checked on its own.
fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    if !dir.join("results.csv").is_file() {
        return Err(refuse(
            dir,
            "no results.csv: not the output of a finished `hpea sweep` (interrupted, or the wrong directory)",
        ));
    }
    let text = std::fs::read_to_string(dir.join("summary.json")).map_err(|e| {
        refuse(
            dir,
            format!(
                "no summary.json ({e}): not the output of a finished `hpea sweep` (interrupted?)"
            ),
        )
    })?;
    let s: Summary = serde_json::from_str(&text).map_err(|e| {
        refuse(
            dir,
            format!("summary.json is not a sweep summary with a manifest ({e}); rerun this shard"),
        )
    })?;
    let m = s.manifest;
    if !m.complete {
        return Err(refuse(
            dir,
            format!(
                "marked incomplete (complete: false; {} of {} points): merge the shards themselves, not a partial merge",
                m.points, m.total_points
            ),
        ));
    }
    if m.shard_k == 0 || m.shard_k > m.shard_n {
        return Err(refuse(
            dir,
            format!(
                "shard {}/{} in the manifest is not a shard (1 <= K <= N)",
                m.shard_k, m.shard_n
            ),
        ));
    }
    let owned = m.shard().points(m.total_points);
    if m.points != owned {
        return Err(refuse(
            dir,
            format!(
                "the manifest says {} points, but shard {} of {} points has {owned}",
                m.points,
                m.shard(),
                m.total_points
            ),
        ));
    }
    Ok(m)
}

/// The rows of one shard's `results.csv`, each checked against the shard's manifest.
struct ShardRows {
    path: PathBuf,
    manifest: Manifest,
    reader: csv::Reader<Hashing<std::fs::File>>,
    headers: csv::StringRecord,
    verdict_column: Option<usize>,
    record: csv::StringRecord,
    rows: u64,
    last: Option<u64>,
}

impl ShardRows {
    fn open(dir: &Path, manifest: &Manifest) -> Result<ShardRows, SweepError> {
        let path = dir.join("results.csv");
        let file = std::fs::File::open(&path).map_err(|e| refuse(&path, e))?;
        let mut reader = csv::Reader::from_reader(Hashing::new(file));
        let headers = reader.headers().map_err(|e| refuse(&path, e))?.clone();
        let verdict_column = headers.iter().position(|h| h == "verdict");
        Ok(ShardRows {
            path,
            manifest: manifest.clone(),
            reader,
            headers,
            verdict_column,
            record: csv::StringRecord::new(),
            rows: 0,
            last: None,
        })
    }

    /// The next row, or None at the end (where the row count and the file's SHA-256 are
    /// checked against the manifest).
    fn next_row(&mut self) -> Result<Option<PointResult>, SweepError> {
        let m = &self.manifest;
        let more = self
            .reader
            .read_record(&mut self.record)
            .map_err(|e| refuse(&self.path, format!("row {}: {e}", self.rows + 1)))?;
        if !more {
            if self.rows != m.points {
                return Err(refuse(
                    &self.path,
                    format!(
                        "{} rows, but its summary.json says {}: truncated or changed after the run",
                        self.rows, m.points
                    ),
                ));
            }
            if self.reader.get_ref().hex() != m.results_sha256 {
                return Err(refuse(
                    &self.path,
                    "its SHA-256 differs from the one in its summary.json: changed after the run",
                ));
            }
            return Ok(None);
        }
        self.rows += 1;
        let at = |msg: String| {
            refuse(
                &self.path,
                format!("row {} (line {}): {msg}", self.rows, self.rows + 1),
            )
        };
        let verdict = self.verdict_column.and_then(|c| self.record.get(c));
        match verdict {
            Some(v) => v.parse::<Outcome>().map(|_| ()).map_err(at)?,
            None => return Err(at("no verdict column".into())),
        }
        let row: PointResult = self
            .record
            .deserialize(Some(&self.headers))
            .map_err(|e| at(format!("does not parse: {e}")))?;
        let i = row.index;
        if i >= m.total_points {
            return Err(at(format!(
                "index {i} is out of range (the sweep has {} points)",
                m.total_points
            )));
        }
        if !m.shard().owns(i) {
            return Err(at(format!(
                "index {i} does not belong to shard {} (it is shard {}'s)",
                m.shard(),
                Shard {
                    k: i % m.shard_n + 1,
                    n: m.shard_n
                }
            )));
        }
        match self.last {
            Some(l) if l == i => return Err(at(format!("index {i} appears twice"))),
            Some(l) if l > i => return Err(at(format!("index {i} after {l}: rows out of order"))),
            _ => {}
        }
        self.last = Some(i);
        Ok(Some(row))
    }
}

/// Refuses an output directory that is one of the inputs, lies inside one or contains one
/// (issue 24, item 6): the merge streams the inputs' rows while it writes, and its commit
/// replaces the files of the directory it writes to, so `merge s1 s2 s3 --out s1` overwrote
/// shard 1 with the merged result (and `--out .` around the shards would leave them beside
/// a merge that removes their names). Paths are compared canonicalised, symbolic links
/// resolved, the output's not-yet-existing part by its nearest existing ancestor
/// ([`canonical_as_far_as_it_exists`]).
fn refuse_out_dir_among_inputs(dirs: &[PathBuf], out_dir: &Path) -> Result<(), SweepError> {
    let out = canonical_as_far_as_it_exists(out_dir).map_err(|e| io_err(out_dir, e))?;
    for d in dirs {
        // An input that does not exist is refused when its manifest is read.
        let Ok(input) = d.canonicalize() else {
            continue;
        };
        let how = if out == input {
            "is the input"
        } else if out.starts_with(&input) {
            "lies inside the input"
        } else if input.starts_with(&out) {
            "contains the input"
        } else {
            continue;
        };
        return Err(refuse(
            out_dir,
            format!(
                "the output directory {how} {}: a merge must not write where it reads (the shard's files would be replaced); write it to a directory of its own",
                d.display()
            ),
        ));
    }
    Ok(())
}

/// `path` absolute and canonical: its nearest existing ancestor canonicalised (symbolic
/// links resolved), the components that do not exist yet appended, `..` among them taken
/// lexically (a directory that does not exist is no link).
pub fn canonical_as_far_as_it_exists(path: &Path) -> std::io::Result<PathBuf> {
    let absolute = std::path::absolute(path)?;
    let mut base = absolute.as_path();
    let mut rest = Vec::new();
    let canonical = loop {
        match base.canonicalize() {
            Ok(c) => break c,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let (Some(parent), Some(last)) = (base.parent(), base.components().next_back())
                else {
                    return Err(e);
                };
                rest.push(last.as_os_str().to_os_string());
                base = parent;
            }
            Err(e) => return Err(e),
        }
    };
    let mut out = canonical;
    for name in rest.iter().rev() {
        match name.to_str() {
            Some("..") => {
                out.pop();
            }
            Some(".") => {}
            _ => out.push(name),
        }
    }
    Ok(out)
}

/// The k-way merge of checked shard rows into `dir/results.csv`: the summary of the union
/// and the SHA-256 of the file.
fn merge_into(readers: &mut [ShardRows], dir: &Path) -> Result<(Summary, String), SweepError> {
    let mut w = CsvSink::create(&dir.join("results.csv"))?;
    let mut heads: Vec<Option<PointResult>> = Vec::new();
    for r in readers.iter_mut() {
        heads.push(r.next_row()?);
    }
    let mut acc = SummarySink::default();
    let mut last: Option<u64> = None;
    while let Some((i, _)) = heads
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.as_ref().map(|r| (i, r.index)))
        .min_by_key(|&(_, idx)| idx)
    {
        let Some(row) = heads[i].take() else { break };
        if last == Some(row.index) {
            return Err(refuse(
                &readers[i].path,
                format!("index {} is in more than one shard", row.index),
            ));
        }
        last = Some(row.index);
        w.write(&row)?;
        acc.add(&row);
        heads[i] = readers[i].next_row()?;
    }
    let sha = w.finish()?;
    Ok((acc.finish(), sha))
}

/// The largest permissible speed of one actuator at one contact point, beside the Annex A
/// speed and the two-body speed with the cover.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaxSpeed {
    /// Actuator.
    pub actuator: Actuator,
    /// Body region.
    pub body_region: BodyRegion,
    /// quasi-static or transient.
    pub contact_type: ContactType,
    /// Lever arm.
    pub contact_distance_m: f64,
    /// Payload.
    pub payload_kg: f64,
    /// The largest speed for which every evaluated speed from the search start up passes
    /// ([`largest_passing_speed`]: a scan, then bisection); `None` when the smallest speed
    /// searched does not pass or contact is not permissible. It equals the search end (a
    /// lower bound, `converged` false) when every scan speed passes.
    pub max_speed_m_per_s: Option<f64>,
    /// Whether the bracket above `max_speed_m_per_s` is narrower than the tolerance.
    pub converged: bool,
    /// Bisection steps of the refinement.
    pub iterations: u32,
    /// Scan evaluations made (the scan stops after the chunk with its first non-PASS).
    pub scan_evaluations: usize,
    /// The grid and tolerance searched.
    pub search: SpeedSearch,
    /// Relative width of the final bracket (NaN, serialised `null`, without one).
    pub relative_bracket: f64,
    /// The lowest evaluated speed that does not pass (the bracket's upper end).
    pub lowest_non_pass_m_per_s: Option<f64>,
    /// Its verdict: FAIL, or an INCONCLUSIVE or ERROR that bounds the answer like a FAIL.
    pub lowest_non_pass_verdict: Option<Outcome>,
    /// Which limit the lowest non-pass exceeds, `force` or `pressure`; empty when it is not
    /// a FAIL.
    pub limiting: String,
    /// ISO/TS 15066 Annex A: `F_max / sqrt(mu k)` with the body region's Table A.3 spring
    /// constant `k` alone (no cover). Free (transient) contact: `mu = (1/m_H + 1/m_R)^-1`
    /// with Table A.3 `m_H`, and the transient limit (twice Table A.2's quasi-static force).
    /// Constrained (quasi-static) contact: the region is backed and cannot recoil, the
    /// two-body formula's `m_H -> infinity`, so `mu = m_R` (with `m_H` the speed would be
    /// higher, e.g. 0.288 instead of 0.239 m/s for the paper's head, unsafe for a clamped
    /// body), and the quasi-static limit, the one a clamped peak is checked against. `m_R`
    /// is the reflected robot mass (eq. 30). Force only: the pressure form needs a contact
    /// area. `None` where contact is not permissible.
    pub annex_a_max_speed_m_per_s: Option<f64>,
    /// The same two-body formula with the cover and region springs in series
    /// (`k = K_c K_h / (K_c + K_h)`, the simulation's spring; past a cover's bottoming the
    /// hardening spring's energy, `hpea_contact::ContactModel::two_body_max_speed_m_per_s`)
    /// and the same `mu` and limit:
    /// what the simulation equals with controllers and friction off. Not the standard's
    /// figure (the softer spring gives a higher speed).
    pub two_body_with_cover_max_speed_m_per_s: Option<f64>,
    /// Whether the pressure was checked (a contact surface was given); false: the speed is
    /// permissible by force only.
    pub pressure_assessed: bool,
    /// `m_R` used.
    pub robot_mass_kg: f64,
    /// Why there is no value, or what bounds it.
    pub note: String,
    /// The limit set of the force and pressure limits and of the Annex A `k` and `m_H`.
    pub limits: LimitSetId,
}

impl Evaluation for PointResult {
    fn outcome(&self) -> Outcome {
        self.verdict
    }
    fn note(&self) -> &str {
        &self.note
    }
}

/// Largest permissible speed of one actuator at one contact point: [`largest_passing_speed`]
/// over the approach speed with `search` ([`SpeedSearch::MAX_SPEED`] by default), each speed
/// judged by [`evaluate`] (force and pressure; an INCONCLUSIVE or ERROR is not a pass and
/// bounds the answer like a FAIL).
pub fn max_speed(
    spec: &SweepSpec,
    actuator: Actuator,
    contact: usize,
    payload_kg: f64,
    sim: &dyn Simulator,
    search: &SpeedSearch,
) -> Result<MaxSpeed, SweepError> {
    search.validate()?;
    let c = spec
        .contact_points
        .get(contact)
        .ok_or_else(|| invalid("contact point", contact, "an existing contact point"))?;
    let mut probe = spec.clone();
    probe.actuators = vec![actuator];
    probe.contact_points = vec![c.clone()];
    probe.payloads_kg = vec![payload_kg];
    probe.speeds_m_per_s = vec![0.0];
    probe.validate()?;
    let ct = c.contact_type();
    let base_params = probe.params_for(&probe.point(0));
    let model = ContactPointModel::new(&base_params, actuator).map_err(from_impact)?;
    let m_r = model.equivalent_mass_kg;
    let data = spec.limits.region(c.body_region);
    let f_lim = spec.limits.force_limit_n(c.body_region, ct);
    let mu = if c.constrained {
        Some(m_r)
    } else {
        annex_a::reduced_mass_kg(data.effective_mass_kg, m_r).ok()
    };
    let two_body = |k: f64| match (f_lim, mu) {
        (Some(f), Some(mu)) => annex_a::max_permissible_speed_from_force_m_per_s(f, mu, k).ok(),
        _ => None,
    };
    let mut out = MaxSpeed {
        actuator,
        body_region: c.body_region,
        contact_type: ct,
        contact_distance_m: c.contact_distance_m,
        payload_kg,
        max_speed_m_per_s: None,
        converged: false,
        iterations: 0,
        scan_evaluations: 0,
        search: *search,
        relative_bracket: f64::NAN,
        lowest_non_pass_m_per_s: None,
        lowest_non_pass_verdict: None,
        limiting: String::new(),
        annex_a_max_speed_m_per_s: two_body(data.spring_constant_n_per_m),
        // The cover's law, bottoming included (`v = F / sqrt(mu K_hc)` below the knee).
        two_body_with_cover_max_speed_m_per_s: {
            let cover = base_params.contact.model();
            two_body(cover.series_stiffness_n_per_m)
                .and(f_lim.zip(mu))
                .map(|(f, mu)| cover.two_body_max_speed_m_per_s(f, mu))
        },
        pressure_assessed: c.surface.is_given(),
        robot_mass_kg: m_r,
        note: String::new(),
        limits: spec.limits.id(),
    };
    if f_lim.is_none() {
        out.note = format!(
            "{} contact with {} is not permissible at any speed",
            ct, c.body_region
        );
        return Ok(out);
    }
    let eval = |v: f64| {
        let mut s = probe.clone();
        s.speeds_m_per_s = vec![v];
        evaluate(&s, &s.point(0), sim)
    };
    // The scan's speeds several at a time (in lanes, for the lumped model).
    let eval_many = |speeds: &[f64]| {
        let mut s = probe.clone();
        s.speeds_m_per_s = speeds.to_vec();
        // Numbered 0 each, as `eval` numbers its one point.
        let points: Vec<DesignPoint> = (0..speeds.len() as u64)
            .map(|i| DesignPoint {
                index: 0,
                ..s.point(i)
            })
            .collect();
        evaluate_many(&s, &points, sim)
    };
    let r = largest_passing_speed_many(eval, eval_many, search)?;
    out.max_speed_m_per_s = r.largest_passing;
    out.converged = r.converged;
    out.iterations = r.refinement.len() as u32;
    out.scan_evaluations = r.scan.len();
    out.relative_bracket = r.relative_bracket;
    out.note = r.note;
    if let Some(u) = &r.lowest_non_pass {
        let row = &u.evaluation;
        out.lowest_non_pass_m_per_s = Some(u.speed);
        out.lowest_non_pass_verdict = Some(row.verdict);
        if row.verdict == Outcome::Fail {
            let ratio = |x: Option<f64>, lim: Option<f64>| match (x, lim) {
                (Some(x), Some(l)) if l > 0.0 => x / l,
                _ => f64::NEG_INFINITY,
            };
            let fr = ratio(row.peak_force_n, row.limit_n);
            let pr = ratio(row.peak_pressure_pa, row.pressure_limit_pa);
            out.limiting = if pr > fr { "pressure" } else { "force" }.into();
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    /// An I/O failure keeps the `std::io::Error` as its source (issue 11: no strings in
    /// place of the error), with the path and the error's text in the message.
    #[test]
    fn an_io_error_keeps_its_source() {
        let e = super::io_err(
            std::path::Path::new("out/results.csv"),
            std::io::Error::from(std::io::ErrorKind::PermissionDenied),
        );
        let source = std::error::Error::source(&e).expect("the io::Error is the source");
        let io = source
            .downcast_ref::<std::io::Error>()
            .expect("an std::io::Error");
        assert_eq!(io.kind(), std::io::ErrorKind::PermissionDenied);
        assert!(e.to_string().starts_with("out/results.csv: "), "{e}");
    }

    use super::*;
    use hpea_iso15066::worst;

    fn paper_point(region: BodyRegion, constrained: bool) -> ContactPoint {
        ContactPoint {
            label: "d=0.7".into(),
            contact_distance_m: 0.7,
            body_region: region,
            constrained,
            surface: ContactSurface::NotGiven,
            cover_stiffness_n_per_m: None,
            cover_thickness_m: None,
        }
    }

    /// A rigid body under a 1 MPa, incompressible cover.
    fn cover() -> hpea_contact::HertzMaterial {
        hpea_contact::HertzMaterial::new(1e6, 0.5, None, 0.5, None).unwrap()
    }

    fn lumped(p: &ImpactParams, a: Actuator) -> Result<ImpactResult, SimulationError> {
        Lumped::default().simulate(p, a)
    }

    /// The largest permissible speed of the electric arm at the first contact point.
    fn electric_max_speed(s: &SweepSpec, sim: &dyn Simulator) -> MaxSpeed {
        max_speed(s, Actuator::Electric, 0, 0.0, sim, &SpeedSearch::MAX_SPEED).unwrap()
    }

    fn spec() -> SweepSpec {
        SweepSpec {
            base: ImpactParams::paper(),
            actuators: Actuator::ALL.to_vec(),
            contact_points: vec![paper_point(BodyRegion::SkullAndForehead, true)],
            payloads_kg: vec![0.0],
            speeds_m_per_s: vec![0.25],
            pressure_measure: PressureMeasure::Peak,
            limits: LimitSet::default_shared(),
        }
    }

    /// A simulator whose `simulate_many` drops a result gives every point of the call an
    /// ERROR row (`simulate_each`), none a verdict from another point's impact: not one row
    /// is missing and not one is a PASS, where the whole simulator passes the electric point.
    #[test]
    fn a_miscounting_simulator_gives_error_rows_not_verdicts() {
        struct DropsOne;
        impl Simulator for DropsOne {
            fn simulate(
                &self,
                p: &ImpactParams,
                a: Actuator,
            ) -> Result<hpea_impact::ImpactResult, hpea_impact::SimulationError> {
                hpea_impact::Lumped::default().simulate(p, a)
            }
            fn simulate_many(
                &self,
                jobs: &[(&ImpactParams, Actuator)],
            ) -> Vec<Result<hpea_impact::ImpactResult, hpea_impact::SimulationError>> {
                let mut r = hpea_impact::Lumped::default().simulate_many(jobs);
                let _dropped = r.remove(0);
                r
            }
        }
        let mut s = spec();
        s.speeds_m_per_s = vec![0.1, 0.25];
        let points: Vec<DesignPoint> = (0..s.len()).map(|i| s.point(i)).collect();
        let whole = evaluate_many(&s, &points, &hpea_impact::Lumped::default());
        assert!(
            whole.iter().any(|r| r.verdict == Outcome::Pass),
            "{whole:?}"
        );
        let rows = evaluate_many(&s, &points, &DropsOne);
        assert_eq!(rows.len(), points.len());
        for r in &rows {
            assert_eq!(r.verdict, Outcome::Error, "{r:?}");
            assert!(
                r.note.contains("so none of them can be booked"),
                "{}",
                r.note
            );
        }
    }

    #[test]
    fn the_paper_point_equals_the_impact_engine() {
        let s = spec();
        for i in 0..3 {
            let pt = s.point(i);
            let row = evaluate(&s, &pt, &lumped);
            let direct =
                hpea_impact::simulate(&ImpactParams::paper(), pt.actuator, Default::default())
                    .unwrap();
            let rel = (row.peak_force_n.unwrap() - direct.peak_force_n).abs() / direct.peak_force_n;
            assert!(rel < 1e-3, "{}: {rel}", pt.actuator);
        }
    }

    #[test]
    fn transient_head_contact_is_never_a_pass() {
        let mut s = spec();
        s.contact_points = vec![paper_point(BodyRegion::SkullAndForehead, false)];
        for i in 0..3 {
            let row = evaluate(&s, &s.point(i), &lumped);
            assert_eq!(row.verdict, Outcome::NotPermissible);
        }
    }

    #[test]
    fn failed_simulations_are_errors_not_verdicts() {
        let s = spec();
        let failing = |_: &ImpactParams, _: Actuator| -> Result<ImpactResult, SimulationError> {
            Err(SimulationError::model(std::io::Error::other("boom")))
        };
        let row = evaluate(&s, &s.point(0), &failing);
        assert_eq!(row.verdict, Outcome::Error);
        assert_eq!(row.note, "boom");
    }

    #[test]
    fn an_unsettled_or_failing_simulation_gives_no_speed() {
        // A simulation that never settles never resolves: there is no largest permissible
        // speed, only a note.
        let s = spec();
        let rising = |p: &ImpactParams, a: Actuator| -> Result<ImpactResult, SimulationError> {
            let mut r = lumped(p, a)?;
            r.settled = false;
            r.settling.settled = false;
            r.settling.reason = Some("synthetic: never settles".into());
            Ok(r)
        };
        let m = electric_max_speed(&s, &rising);
        assert_eq!(m.max_speed_m_per_s, None);
        assert!(!m.converged);
        assert!(m.note.contains("INCONCLUSIVE"), "{}", m.note);
        // And a failing simulation (every speed an ERROR) gives no speed either.
        let failing = |_: &ImpactParams, _: Actuator| -> Result<ImpactResult, SimulationError> {
            Err(SimulationError::model(std::io::Error::other("boom")))
        };
        let m = electric_max_speed(&s, &failing);
        assert_eq!(m.max_speed_m_per_s, None);
        assert!(!m.converged);
        assert_eq!(m.lowest_non_pass_verdict, Some(Outcome::Error));
        assert!(
            m.note.contains("ERROR") && m.note.contains("boom"),
            "{}",
            m.note
        );
    }

    #[test]
    fn points_are_numbered_speed_fastest() {
        let mut s = spec();
        s.speeds_m_per_s = vec![0.1, 0.2];
        s.payloads_kg = vec![0.0, 1.0];
        assert_eq!(s.len(), 3 * 2 * 2);
        let p = s.point(5);
        assert_eq!(
            (p.actuator, p.payload_kg, p.speed_m_per_s),
            (Actuator::Pneumatic, 0.0, 0.2)
        );
    }

    #[test]
    fn shards_partition_the_points() {
        let shards: Vec<Shard> = (1..=3).map(|k| Shard { k, n: 3 }).collect();
        for i in 0..100 {
            assert_eq!(shards.iter().filter(|s| s.owns(i)).count(), 1);
        }
    }

    #[test]
    fn points_of_the_shards_partition_the_sweep_in_index_order() {
        let mut s = spec();
        s.speeds_m_per_s = vec![0.1, 0.2, 0.3, 0.4, 0.5];
        let all: Vec<u64> = s.points(Shard::ALL).map(|p| p.index).collect();
        assert_eq!(all, (0..15).collect::<Vec<_>>());
        let mut union: Vec<u64> = (1..=4)
            .flat_map(|k| s.points(Shard { k, n: 4 }).map(|p| p.index))
            .collect();
        assert_eq!(
            s.points(Shard { k: 2, n: 4 })
                .map(|p| p.index)
                .collect::<Vec<_>>(),
            vec![1, 5, 9, 13]
        );
        union.sort();
        assert_eq!(union, all);
        assert_eq!(s.points(Shard { k: 16, n: 16 }).count(), 0);
    }

    #[test]
    fn evaluated_points_are_the_same_rows_whatever_the_threads() {
        let mut s = spec();
        s.speeds_m_per_s = vec![0.1, 0.3, 0.5];
        let one = evaluate_points(&s, &Lumped::default(), Shard::ALL, Some(1)).unwrap();
        let two = evaluate_points(&s, &Lumped::default(), Shard::ALL, Some(2)).unwrap();
        assert_eq!(one.len(), 9);
        assert_eq!(one, two);
        let direct: Vec<PointResult> = s
            .points(Shard::ALL)
            .map(|p| evaluate(&s, &p, &Lumped::default()))
            .collect();
        assert_eq!(one, direct);
        assert!(evaluate_points(&s, &Lumped::default(), Shard::ALL, Some(0)).is_err());
    }

    /// The example set shipped in `scenarios/limits/`: ISO/TS 15066 with the chest's
    /// quasi-static force lowered from 140 N to 100 N.
    fn example_custom() -> Arc<LimitSet> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/limits/example-custom.toml");
        Arc::new(LimitSet::load(&path).unwrap())
    }

    /// An electric chest impact whose peak force lies between 100 N and 140 N, with a large
    /// given contact area so that pressure does not decide.
    fn chest_spec() -> SweepSpec {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        s.contact_points = vec![paper_point(BodyRegion::Chest, true)];
        s.speeds_m_per_s = vec![0.5];
        s.contact_points[0].surface = ContactSurface::given_area(0.01).unwrap();
        s
    }

    #[test]
    fn a_lower_custom_chest_limit_turns_a_pass_into_a_fail() {
        let mut s = chest_spec();
        let iso = evaluate(&s, &s.point(0), &lumped);
        let peak = iso.peak_force_n.unwrap();
        assert!(peak > 100.0 && peak <= 140.0, "peak {peak} N");
        assert_eq!(
            (iso.limit_n, iso.verdict),
            (Some(140.0), Outcome::Pass),
            "{}",
            iso.note
        );
        s.limits = example_custom();
        let custom = evaluate(&s, &s.point(0), &lumped);
        assert_eq!(custom.peak_force_n, Some(peak));
        assert_eq!(
            (custom.limit_n, custom.verdict),
            (Some(100.0), Outcome::Fail)
        );
        // The Annex A closed form scales with the force limit: v = F / sqrt(mu k).
        let search = SpeedSearch::MAX_SPEED;
        let m_iso = max_speed(&chest_spec(), Actuator::Electric, 0, 0.0, &lumped, &search).unwrap();
        let m_custom = max_speed(&s, Actuator::Electric, 0, 0.0, &lumped, &search).unwrap();
        let (c_iso, c_custom) = (
            m_iso.annex_a_max_speed_m_per_s.unwrap(),
            m_custom.annex_a_max_speed_m_per_s.unwrap(),
        );
        assert!(
            (c_custom / c_iso - 100.0 / 140.0).abs() < 1e-12,
            "{c_custom} vs {c_iso}"
        );
        assert!(m_custom.max_speed_m_per_s.unwrap() < m_iso.max_speed_m_per_s.unwrap());
        assert_eq!(m_iso.limits.name, "iso-ts-15066-2016");
        assert_eq!(m_custom.limits.name, "example-custom");
    }

    #[test]
    fn the_limit_set_gives_the_body_spring_and_mass() {
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/limits/example-custom.toml"),
        )
        .unwrap()
        .replacen("spring_constant_n_per_mm = 25.0", "spring_constant_n_per_mm = 20.0", 1)
        .replacen("effective_mass_kg = 40.0\ntransient_permissible = true\nspots = [\n    { name = \"sternum\"", "effective_mass_kg = 30.0\ntransient_permissible = true\nspots = [\n    { name = \"sternum\"", 1);
        let set = LimitSet::from_toml_str(&text, "<t>").unwrap();
        let mut s = chest_spec();
        s.contact_points[0].constrained = false;
        let p = s.params_for(&s.point(0));
        assert_eq!(p.contact.body_stiffness_n_per_m, 25.0e3);
        assert_eq!(p.contact.body_mass_kg, Some(40.0));
        s.limits = Arc::new(set);
        let p = s.params_for(&s.point(0));
        assert_eq!(p.contact.body_stiffness_n_per_m, 20.0e3);
        assert_eq!(p.contact.body_mass_kg, Some(30.0));
    }

    #[test]
    fn summaries_name_the_limit_set_and_merge_refuses_mixed_sets() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let mut s = chest_spec();
        s.speeds_m_per_s = vec![0.4, 0.5];
        let shard = |s: &SweepSpec, k: u64, out: &str| {
            let run = SweepRun {
                shard: Shard { k, n: 2 },
                threads: Some(1),
                ..SweepRun::lumped()
            };
            run_sweep(s, &lumped, &run, &dir.join(out), &|_, _| {}).unwrap()
        };
        let a = shard(&s, 1, "a");
        assert_eq!(a.limits, Some(s.limits.id()));
        let text = std::fs::read_to_string(dir.join("a/summary.json")).unwrap();
        assert!(text.contains("\"name\": \"iso-ts-15066-2016\""), "{text}");
        assert!(text.contains(s.limits.sha256()), "{text}");
        s.limits = example_custom();
        shard(&s, 2, "b");
        // Shards checked against different sets are shards of different sweeps (the set is
        // part of the spec hash).
        let err = merge(&[dir.join("a"), dir.join("b")], &dir.join("m"), false).unwrap_err();
        assert!(err.to_string().contains("spec_sha256"), "{err}");
        shard(&s, 1, "a");
        let m = merge(&[dir.join("a"), dir.join("b")], &dir.join("m"), false).unwrap();
        assert_eq!(m.limits, Some(s.limits.id()));
    }

    #[test]
    fn the_annex_a_speed_is_the_standards_and_the_two_body_speed_has_the_cover() {
        // Issue 9, item 3, by hand. The paper's electric arm at d = 0.7 m without payload has
        // the reflected mass (eq. 30) m_R = (I_a + I_l) / d^2 = (0.90 + 0.068) / 0.7^2
        // = 1.975510 kg; the cover is K_c = 25 kN/m (Table 2).
        // Free chest: Table A.3 k = 25 N/mm = 25 000 N/m, m_H = 40 kg; Table A.2 140 N, so the
        //   transient limit is 2 x 140 = 280 N; mu = (1/40 + 1/1.975510)^-1 = 1.882536 kg;
        //   Annex A: v = 280 / sqrt(1.882536 x 25 000) = 280 / 216.94 = 1.29067 m/s
        //   (issue: 1.291); with the cover in series, k = 25 000 x 25 000 / 50 000 = 12 500 N/m:
        //   v = 280 / sqrt(1.882536 x 12 500) = 1.82529 m/s (the 1.825 printed before).
        // Constrained head: Table A.3 k = 150 N/mm = 150 000 N/m, Table A.2 130 N quasi-static,
        //   mu = m_R (the backed head cannot recoil); Annex A: v = 130 / sqrt(1.975510 x 150 000)
        //   = 130 / 544.36 = 0.238813 m/s (issue: 0.239); with the cover,
        //   k = 150 000 x 25 000 / 175 000 = 21 428.57 N/m: v = 130 / 205.75 = 0.631840 m/s
        //   (the 0.632 printed before).
        // Tolerance 1e-5 relative: the hand figures are rounded to six digits.
        let cases = [
            (BodyRegion::Chest, false, 1.29067, 1.82529),
            (BodyRegion::SkullAndForehead, true, 0.238813, 0.631840),
        ];
        let mut s = spec();
        for (region, constrained, annex, cover) in cases {
            s.contact_points = vec![paper_point(region, constrained)];
            let m = electric_max_speed(&s, &lumped);
            assert!(
                (m.robot_mass_kg - 1.975510).abs() < 1e-6,
                "{}",
                m.robot_mass_kg
            );
            let a = m.annex_a_max_speed_m_per_s.unwrap();
            let c = m.two_body_with_cover_max_speed_m_per_s.unwrap();
            assert!(
                (a - annex).abs() / annex < 1e-5,
                "{region}: Annex A {a} vs {annex}"
            );
            assert!(
                (c - cover).abs() / cover < 1e-5,
                "{region}: with cover {c} vs {cover}"
            );
            // The cover's softer spring gives the higher, non-standard speed.
            assert!(a < c);
        }
        // Transient contact with the head is not permissible: no Annex A speed either.
        s.contact_points = vec![paper_point(BodyRegion::SkullAndForehead, false)];
        let m = electric_max_speed(&s, &lumped);
        assert_eq!(m.annex_a_max_speed_m_per_s, None);
        assert_eq!(m.max_speed_m_per_s, None);
    }

    #[test]
    fn with_controllers_and_friction_off_the_search_finds_the_two_body_speed_with_cover() {
        // Controllers and friction off: a mass on the series spring, F = v sqrt(mu k), so the
        // simulated limit is the two-body speed with the cover (not the Annex A speed, whose
        // spring is the region's alone).
        let mut s = spec();
        s.base.simulation.controllers_enabled = false;
        s.base.electric.friction = hpea_impact::params::FrictionParams {
            kinetic_torque_nm: 0.0,
            static_torque_nm: 0.0,
            viscous_nm_s_per_rad: 0.0,
        };
        for constrained in [true, false] {
            let region = if constrained {
                BodyRegion::SkullAndForehead
            } else {
                BodyRegion::Chest
            };
            s.contact_points = vec![paper_point(region, constrained)];
            let m = electric_max_speed(&s, &lumped);
            let (v, c) = (
                m.max_speed_m_per_s.unwrap(),
                m.two_body_with_cover_max_speed_m_per_s.unwrap(),
            );
            assert!(m.converged, "{}", m.note);
            assert_eq!(m.lowest_non_pass_verdict, Some(Outcome::Fail));
            assert_eq!(m.limiting, "force");
            assert!(
                (v - c).abs() / c < 5e-3,
                "{region}: {v} vs {c} ({})",
                m.note
            );
        }
    }

    /// The lumped model observed until settled (the default; at most 5 s).
    fn lumped_5s(p: &ImpactParams, a: Actuator) -> Result<ImpactResult, SimulationError> {
        let mut p = p.clone();
        p.simulation.observation = hpea_impact::Observation::Settled;
        lumped(&p, a)
    }

    #[test]
    fn the_pneumatic_arm_at_0_4_m_is_not_monotone_and_the_answer_is_below_every_non_pass() {
        // The pneumatic arm at d = 0.4 m, observed for 5 s, searched from 0.02 to 1 m/s.
        // Against the clamped head the peak force is a saw tooth between 100 and 104 N from
        // 0.02 to 0.06 m/s (drops of 1.5 to 4 %, e.g. 0.039 -> 0.040, 0.048 -> 0.049,
        // 0.057 -> 0.058 m/s) and FAILs from 0.163 m/s. Against the free hand the verdict is
        // FAIL from 0.02 m/s (the linear air spring's growing mode), PASS again from 0.05 to
        // 0.12 m/s, FAIL, PASS from 0.51 m/s, FAIL from 1.2 m/s: the old search (bracket by
        // doubling from 0.05 m/s, then bisect) returns about 0.12 m/s, above the failing
        // band. A dense, independent scan (every 1 mm/s, each speed simulated) gives the first
        // non-pass; the search's answer must be below it and its bracket no higher.
        // (Below 0.02 m/s the 5 s run still ends with a creeping force at some speeds,
        // INCONCLUSIVE, which the search finds and stops at, rightly.)
        let mut s = spec();
        s.actuators = vec![Actuator::Pneumatic];
        let search = SpeedSearch {
            start: 0.02,
            stop: 1.0,
            ..SpeedSearch::MAX_SPEED
        };
        for (region, constrained) in [
            (BodyRegion::SkullAndForehead, true),
            (BodyRegion::HandAndFingers, false),
        ] {
            s.contact_points = vec![ContactPoint {
                label: "d=0.4".into(),
                contact_distance_m: 0.4,
                ..paper_point(region, constrained)
            }];
            let dense: Vec<(f64, PointResult)> = (0..=280)
                .map(|i| search.start + 0.001 * f64::from(i))
                .map(|v| {
                    let mut p = s.clone();
                    p.speeds_m_per_s = vec![v];
                    (v, evaluate(&p, &p.point(0), &lumped_5s))
                })
                .collect();
            let first_bad = dense
                .iter()
                .find(|(_, r)| r.verdict != Outcome::Pass)
                .map(|(v, _)| *v)
                .unwrap();
            let m = max_speed(&s, Actuator::Pneumatic, 0, 0.0, &lumped_5s, &search).unwrap();
            let bound = m.lowest_non_pass_m_per_s.unwrap();
            assert!(
                bound <= first_bad,
                "{region}: bracket top {bound} vs {first_bad}"
            );
            if constrained {
                let v = m.max_speed_m_per_s.unwrap();
                assert!(v < first_bad, "{region}: {v} m/s not below {first_bad} m/s");
                assert!(m.converged, "{region}: {}", m.note);
                let peaks: Vec<f64> = dense
                    .iter()
                    .filter(|(v, _)| (0.02..0.06).contains(v))
                    .map(|(_, r)| r.peak_force_n.unwrap())
                    .collect();
                // A drop: a run of decreasing peaks losing more than 1 % from the last top.
                let (mut drops, mut top) = (0, peaks[0]);
                for w in peaks.windows(2) {
                    if w[1] >= w[0] {
                        top = w[1];
                    } else if w[1] < 0.99 * top && w[0] >= 0.99 * top {
                        drops += 1;
                    }
                }
                assert!(drops >= 4, "{region}: {drops} drops of the peak force");
            } else {
                // Fails at the start (the linear air spring's growing mode, never settled or
                // settled above the limit): no permissible speed, whatever passes above.
                assert_eq!(first_bad, search.start);
                assert_eq!(m.max_speed_m_per_s, None, "{region}: {}", m.note);
            }
        }
    }

    #[test]
    fn the_contact_verdict_is_the_worse_of_force_and_pressure_and_not_assessed_adds_nothing() {
        let with = |v: Option<Outcome>| PressureAssessment {
            pressure: None,
            limit_pa: None,
            margin_pa: None,
            verdict: v,
            note: None,
        };
        for force in hpea_iso15066::OUTCOMES {
            assert_eq!(with(None).combined_with(force), force);
            for p in hpea_iso15066::OUTCOMES {
                assert_eq!(with(Some(p)).combined_with(force), force.worse(p));
            }
        }
        // A passing force never hides a failing pressure.
        assert_eq!(
            with(Some(Outcome::Fail)).combined_with(Outcome::Pass),
            Outcome::Fail
        );
    }

    #[test]
    fn too_many_points_is_one_error_before_anything_is_expanded() {
        let msg = |axes: &[(&str, u64)]| check_grid_size(axes).unwrap_err().to_string();
        assert_eq!(
            check_grid_size(&[("a", 1000), ("b", 1_000_000)]).unwrap(),
            MAX_POINTS
        );
        let over = msg(&[("a", 1000), ("b", 1_000_001)]);
        assert!(
            over.contains("1000001000 points (1000 a x 1000001 b)"),
            "{over}"
        );
        let overflow = msg(&[("a", u64::MAX), ("b", 2)]);
        assert!(overflow.contains("more than 2^64 points"), "{overflow}");
        for m in [over, overflow] {
            assert!(m.contains("at most 1000000000 points"), "{m}");
        }
    }

    #[test]
    fn duplicate_axis_values_are_rejected_naming_the_axis_and_the_value() {
        let err = |s: SweepSpec| s.validate().unwrap_err().to_string();
        let mut s = spec();
        s.speeds_m_per_s = vec![0.1, 0.2, 0.1];
        let e = err(s);
        assert!(
            e.contains("speeds") && e.contains("0.1") && e.contains("more than once"),
            "{e}"
        );
        let mut s = spec();
        s.payloads_kg = vec![0.0, -0.0];
        assert!(err(s).contains("payloads"));
        let mut s = spec();
        s.actuators = vec![Actuator::Hybrid, Actuator::Electric, Actuator::Hybrid];
        let e = err(s);
        assert!(e.contains("actuators") && e.contains("hybrid"), "{e}");
        let mut s = spec();
        s.contact_points = vec![paper_point(BodyRegion::Chest, true); 2];
        let e = err(s);
        assert!(
            e.contains("contact points") && e.contains("d=0.7 on chest"),
            "{e}"
        );
        let e = check_contact_axes(&[BodyRegion::Chest, BodyRegion::Chest], &[0.5])
            .unwrap_err()
            .to_string();
        assert!(e.contains("body regions") && e.contains("chest"), "{e}");
        let e = check_contact_axes(&[BodyRegion::Chest], &[0.5, 0.7, 0.5])
            .unwrap_err()
            .to_string();
        assert!(e.contains("contact distances") && e.contains("0.5"), "{e}");
    }

    #[test]
    fn missing_indices_of_missing_shards_are_listed_in_order() {
        assert_eq!(missing_indices(10, 4, &[2, 4], 100), vec![1, 3, 5, 7, 9]);
        assert_eq!(missing_indices(10, 4, &[2, 4], 3), vec![1, 3, 5]);
        assert_eq!(missing_indices(3, 8, &[2, 3], 100), vec![1, 2]);
    }

    /// The lumped model, with the peak force times 10 at 1.5 m/s (a certain FAIL).
    fn fails_at_1_5(p: &ImpactParams, a: Actuator) -> Result<ImpactResult, SimulationError> {
        let mut r = lumped(p, a)?;
        if p.simulation.speed_m_per_s == 1.5 {
            r.peak_force_n *= 10.0;
        }
        Ok(r)
    }

    fn four_point_spec() -> SweepSpec {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        s.speeds_m_per_s = vec![0.4, 0.45, 0.5, 1.5];
        s
    }

    fn run_shards(s: &SweepSpec, root: &Path, n: u64) -> Vec<PathBuf> {
        (1..=n)
            .map(|k| {
                let dir = root.join(format!("s{k}"));
                let mut run = SweepRun::lumped();
                run.shard = Shard { k, n };
                run_sweep(s, &fails_at_1_5, &run, &dir, &|_, _| {}).unwrap();
                dir
            })
            .collect()
    }

    #[test]
    fn a_merge_without_a_failing_shard_is_refused_or_at_best_inconclusive() {
        let tmp = tempfile::tempdir().unwrap();
        let s = four_point_spec();
        let dirs = run_shards(&s, tmp.path(), 4);
        let out = tmp.path().join("m");
        let whole = merge(&dirs, &out, false).unwrap();
        assert_eq!(whole.overall_verdict, Outcome::Fail);
        assert!(whole.manifest.complete);
        let three = &dirs[..3];
        let e = merge(three, &tmp.path().join("m3"), false).unwrap_err();
        assert!(
            matches!(&e, SweepError::Merge { what, .. } if what == "shard 4/4"),
            "{e}"
        );
        assert!(!tmp.path().join("m3").exists());
        let partial = merge(three, &tmp.path().join("m3"), true).unwrap();
        let rows = worst(
            csv::Reader::from_path(tmp.path().join("m3/results.csv"))
                .unwrap()
                .deserialize::<PointResult>()
                .map(|r| r.unwrap().verdict),
        )
        .unwrap();
        assert_eq!(partial.overall_verdict, rows.worse(Outcome::Inconclusive));
        assert_ne!(partial.overall_verdict, Outcome::Pass);
        assert_eq!(partial.missing_indices, vec![3]);
        assert_eq!(partial.missing_shards, vec!["4/4".to_string()]);
        assert!(!partial.manifest.complete);
        // A shard's own summary is never the sweep's PASS either.
        let one: Summary =
            serde_json::from_str(&std::fs::read_to_string(dirs[0].join("summary.json")).unwrap())
                .unwrap();
        assert_ne!(one.overall_verdict, Outcome::Pass);
    }

    #[test]
    fn the_spec_hash_covers_the_base_parameters_and_the_model() {
        let s = spec();
        let h = |s: &SweepSpec, m: &str| spec_sha256(s, m, &serde_json::Value::Null).unwrap();
        assert_eq!(h(&s, "lumped"), h(&s.clone(), "lumped"));
        assert_ne!(h(&s, "lumped"), h(&s, "full"));
        let mut t = s.clone();
        t.base.simulation.dt_s *= 0.5;
        assert_ne!(h(&s, "lumped"), h(&t, "lumped"));
        let full = |v| spec_sha256(&s, "full", &v).unwrap();
        assert_ne!(
            full(serde_json::json!({"a": 1})),
            full(serde_json::json!({"a": 2}))
        );
        // Canonical: the order of an object's keys does not matter.
        assert_eq!(
            full(serde_json::json!({"a": 1, "b": 2})),
            full(serde_json::from_str(r#"{"b": 2, "a": 1}"#).unwrap())
        );
    }

    #[test]
    fn staging_replaces_the_earlier_run_and_nothing_else() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("o");
        std::fs::create_dir(&out).unwrap();
        // An earlier run that wrote a plot, and whose manifest (tampered) also lists files
        // outside its directory or of kinds it never writes.
        std::fs::write(tmp.path().join("outside.csv"), "keep").unwrap();
        for f in ["old.svg", "notes.txt", "results.csv"] {
            std::fs::write(out.join(f), "old").unwrap();
        }
        let earlier = serde_json::json!({"manifest": {"files":
            ["old.svg", "notes.txt", "../outside.csv", ".hidden.csv", "results.csv", "summary.json"]}});
        std::fs::write(out.join("summary.json"), earlier.to_string()).unwrap();
        // An interrupted run's staging directory.
        std::fs::create_dir(out.join(".hpea-staging-1")).unwrap();
        std::fs::write(out.join(".hidden.csv"), "keep").unwrap();
        // A failed run changes nothing.
        let stage = Staging::begin(&out).unwrap();
        std::fs::write(stage.path().join("results.csv"), "new").unwrap();
        drop(stage);
        assert_eq!(std::fs::read_to_string(out.join("old.svg")).unwrap(), "old");
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "old"
        );
        let s = spec();
        run_sweep(&s, &lumped, &SweepRun::lumped(), &out, &|_, _| {}).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [".hidden.csv", "notes.txt", "results.csv", "summary.json"]
        );
        assert!(tmp.path().join("outside.csv").exists());
        // A failed run into a directory it created leaves no directory.
        let fresh = tmp.path().join("fresh");
        drop(Staging::begin(&fresh).unwrap());
        assert!(!fresh.exists());
    }

    #[test]
    fn without_a_surface_the_pressure_is_not_assessed_and_the_pass_is_force_only() {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        let row = evaluate(&s, &s.point(0), &lumped);
        assert_eq!(row.verdict, Outcome::Pass, "{row:?}");
        assert_eq!((row.peak_pressure_pa, row.pressure_verdict), (None, None));
        assert!(row.note.contains(PRESSURE_NOT_ASSESSED), "{}", row.note);
        let mut acc = SummarySink::default();
        acc.add(&row);
        let summary = acc.finish();
        assert_eq!(summary.pressure_not_assessed_points, 1);
        assert_eq!(
            summary.verdict_label(),
            "PASS (force only; pressure not assessed: no contact surface given)"
        );
        // With a surface the label is the bare verdict.
        s.contact_points[0].surface = ContactSurface::sphere(0.04, None, cover()).unwrap();
        let row = evaluate(&s, &s.point(0), &lumped);
        assert_eq!(row.pressure_verdict, Some(Outcome::Pass), "{row:?}");
        let mut acc = SummarySink::default();
        acc.add(&row);
        assert_eq!(acc.finish().verdict_label(), "PASS");
    }

    #[test]
    fn the_pressure_grows_with_the_speed() {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        s.contact_points[0].surface = ContactSurface::sphere(0.04, None, cover()).unwrap();
        s.speeds_m_per_s = vec![0.3, 0.5, 0.8, 1.2];
        let rows: Vec<PointResult> = (0..s.len())
            .map(|i| evaluate(&s, &s.point(i), &lumped))
            .collect();
        for w in rows.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            assert!(b.peak_force_n > a.peak_force_n, "{a:?} {b:?}");
            assert!(
                b.peak_pressure_pa.unwrap() > a.peak_pressure_pa.unwrap(),
                "{a:?} {b:?}"
            );
        }
        // And it is the Hertz peak of the row's own peak force (Johnson eq. 4.22-4.23).
        let r = &rows[3];
        let (_, p0) =
            hpea_contact::pressure::hertz_sphere(r.peak_force_n.unwrap(), 0.04, 1e6 / 0.75);
        assert!((r.peak_pressure_pa.unwrap() - p0).abs() < 1e-9 * p0);
    }

    #[test]
    fn a_sharp_edge_fails_on_pressure_where_a_round_cover_passes() {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        s.contact_points[0].surface = ContactSurface::sphere(0.04, None, cover()).unwrap();
        let round = evaluate(&s, &s.point(0), &lumped);
        assert_eq!(round.verdict, Outcome::Pass, "{round:?}");
        s.contact_points[0].surface = ContactSurface::edge(0.5e-3, 0.01, cover()).unwrap();
        let edge = evaluate(&s, &s.point(0), &lumped);
        assert_eq!(edge.peak_force_n, round.peak_force_n);
        assert_eq!(edge.margin_n.map(|m| m > 0.0), Some(true), "force passes");
        assert_eq!(edge.pressure_verdict, Some(Outcome::Fail), "{edge:?}");
        assert_eq!(edge.verdict, Outcome::Fail);
        assert!(
            edge.note.contains("pressure above its limit"),
            "{}",
            edge.note
        );
    }

    #[test]
    fn a_given_area_is_force_over_area() {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        s.contact_points[0].surface = ContactSurface::given_area(1e-4).unwrap();
        let row = evaluate(&s, &s.point(0), &lumped);
        let f = row.peak_force_n.unwrap();
        assert_eq!(row.peak_pressure_pa, Some(f / 1e-4));
        // 1.1e6 Pa: the temple, the region's lowest spot (Table A.2, 110 N/cm^2).
        assert_eq!(row.pressure_limit_pa, Some(1.1e6));
        assert_eq!(row.pressure_margin_pa, Some(1.1e6 - f / 1e-4));
    }

    #[test]
    fn a_contact_wider_than_the_cover_is_thick_is_not_a_pass() {
        let mut s = spec();
        s.actuators = vec![Actuator::Electric];
        let thin = hpea_contact::HertzMaterial::new(1e6, 0.5, None, 0.5, Some(1e-3)).unwrap();
        s.contact_points[0].surface = ContactSurface::sphere(0.04, None, thin).unwrap();
        let row = evaluate(&s, &s.point(0), &lumped);
        assert_eq!(row.pressure_verdict, Some(Outcome::Inconclusive), "{row:?}");
        assert_eq!(row.verdict, Outcome::Inconclusive);
    }

    #[test]
    fn a_bad_surface_is_a_parameter_error_naming_the_field() {
        let mut s = spec();
        s.contact_points[0].surface = ContactSurface::GivenArea { area_m2: -1.0 };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("contact_surface.area_m2"), "{e}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        #[test]
        fn no_panic_and_no_non_finite_output_for_valid_points(
            speed in 0.0f64..2.0,
            distance in 0.2f64..1.5,
            payload in 0.0f64..5.0,
            region in 0usize..12,
            constrained in proptest::bool::ANY,
            actuator in 0usize..3,
        ) {
            let mut s = spec();
            s.actuators = vec![Actuator::ALL[actuator]];
            s.contact_points = vec![ContactPoint {
                label: "p".into(),
                contact_distance_m: distance,
                body_region: BodyRegion::ALL[region],
                constrained,
                surface: ContactSurface::sphere(0.04, None, cover()).unwrap(),
                cover_stiffness_n_per_m: None,
                cover_thickness_m: None,
            }];
            s.payloads_kg = vec![payload];
            s.speeds_m_per_s = vec![speed];
            let row = evaluate(&s, &s.point(0), &lumped);
            proptest::prop_assert!(["PASS", "FAIL", "NOT-PERMISSIBLE", "INCONCLUSIVE", "ERROR"].contains(&row.verdict.as_str()));
            for v in [row.peak_force_n, row.margin_n, row.peak_pressure_pa, row.pressure_margin_pa].into_iter().flatten() {
                proptest::prop_assert!(v.is_finite(), "{row:?}");
            }
            if row.verdict == Outcome::Pass {
                proptest::prop_assert!(row.margin_n.unwrap() >= 0.0 && row.pressure_margin_pa.unwrap() >= 0.0);
            }
        }

        // Above about 0.25 m/s the electric peak is the impact itself and grows with speed.
        // Below it the peak is set by the saturated controller pressing the clamped head
        // (56.4 N plus what friction holds, 61.5 N over a long window) and is flat in speed,
        // with the 0.1 s window cutting it short: not a monotone regime (validation/README.md).
        #[test]
        fn peak_force_grows_with_speed_for_the_electric_actuator(v in 0.25f64..2.0) {
            let mut s = spec();
            s.actuators = vec![Actuator::Electric];
            s.speeds_m_per_s = vec![v, v * 1.2];
            let a = evaluate(&s, &s.point(0), &lumped).peak_force_n.unwrap();
            let b = evaluate(&s, &s.point(1), &lumped).peak_force_n.unwrap();
            proptest::prop_assert!(b > a);
        }
    }
}
