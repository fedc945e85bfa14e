//! The pressure policy: how a contact's peak force, pressed through a contact surface,
//! becomes a pressure verdict, and the one rule that combines it with the force verdict
//! ([`PressureAssessment::combined_with`]). Used by `hpea impact`, sweeps, the scenario's
//! assessment and the report.
//!
//! # Rules (conservative by construction)
//! 1. No contact surface: the pressure is **not assessed** (`verdict: None`), never passed;
//!    the verdict is then force only and [`verdict_label`] says so wherever it is shown.
//! 2. The pressure of the force the force verdict uses (the assessed force: the peak or
//!    its energy bound) is checked against the region's lowest pressure limit.
//! 3. A contact wider than the cover is thick is outside the Hertz half-space model: its
//!    PASS is at best INCONCLUSIVE.
//! 4. The contact's verdict is the worse of the force and the pressure verdicts.

use hpea_contact::{ContactPressure, ContactSurface, PressureMeasure};

use crate::{BodyRegion, ContactType, IsoError, LimitSet, Outcome};

/// The note of a result whose pressure is not assessed.
pub const PRESSURE_NOT_ASSESSED: &str = "pressure not assessed: no contact surface given";

/// The pressure check of one contact.
#[derive(Debug, Clone, PartialEq)]
pub struct PressureAssessment {
    /// The contact pressure (None: not assessed).
    pub pressure: Option<ContactPressure>,
    /// The pressure limit that applies (None: not permissible).
    pub limit_pa: Option<f64>,
    /// Limit - checked pressure.
    pub margin_pa: Option<f64>,
    /// The verdict of the pressure alone; None: not assessed (never a pass).
    pub verdict: Option<Outcome>,
    /// Why the pressure verdict is not PASS, or that it was not assessed.
    pub note: Option<String>,
}

impl PressureAssessment {
    /// The pressure checked against the limit ([`ContactPressure::reported_pa`]).
    pub fn checked_pa(&self) -> Option<f64> {
        self.pressure.map(|p| p.reported_pa)
    }

    /// The verdict of one contact: the force verdict (peak, settling and clamping, from
    /// [`crate::assess_force`]) combined with this pressure check by the one rule
    /// used everywhere (impact, sweep point, report): the worse of the two. A pressure that
    /// was not assessed adds nothing here; the verdict is then force only, and
    /// [`verdict_label`] says so wherever it is shown.
    pub fn combined_with(&self, force_verdict: Outcome) -> Outcome {
        self.verdict
            .map_or(force_verdict, |p| force_verdict.worse(p))
    }
}

/// The ISO/TS 15066 pressure check of a peak force `peak_force_n` (the one the force verdict
/// uses) pressed through `surface`: the pressure `measure` says against the region's limit
/// (its lowest spot). A contact larger than the cover is thick is outside the Hertz model:
/// at best INCONCLUSIVE. No surface: not assessed (`verdict: None`).
pub fn assess_pressure(
    limits: &LimitSet,
    surface: &ContactSurface,
    measure: PressureMeasure,
    region: BodyRegion,
    contact_type: ContactType,
    peak_force_n: f64,
) -> Result<PressureAssessment, IsoError> {
    let mut out = PressureAssessment {
        pressure: None,
        limit_pa: limits.pressure_limit_pa(region, contact_type),
        margin_pa: None,
        verdict: None,
        note: Some(PRESSURE_NOT_ASSESSED.into()),
    };
    let Some(p) = surface.pressure(peak_force_n, measure)? else {
        return Ok(out);
    };
    let check = limits.check_peak_pressure(region, contact_type, p.reported_pa, None)?;
    let mut verdict = check.verdict();
    out.note = None;
    if verdict == Outcome::Fail {
        out.note = Some("pressure above its limit".into());
    }
    if !p.within_half_space && verdict == Outcome::Pass {
        verdict = Outcome::Inconclusive;
        out.note = Some(format!(
            "contact {:.1} mm wide exceeds the cover thickness: Hertz underestimates a thin cover's pressure",
            2e3 * p.contact_size_m
        ));
    }
    out.pressure = Some(p);
    out.margin_pa = check.margin_pa();
    out.verdict = Some(verdict);
    Ok(out)
}

/// A verdict with what it covers: `PASS (force only; pressure not assessed: no contact
/// surface given)` when no point's pressure was assessed, a count when some were not.
pub fn verdict_label(verdict: Outcome, points: u64, pressure_not_assessed: u64) -> String {
    if pressure_not_assessed == 0 {
        verdict.to_string()
    } else if pressure_not_assessed >= points {
        format!("{verdict} (force only; {PRESSURE_NOT_ASSESSED})")
    } else {
        format!(
            "{verdict} (pressure not assessed at {pressure_not_assessed} of {points} points: no contact surface given)"
        )
    }
}
