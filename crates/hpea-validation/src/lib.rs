//! The validation runner: every case of `validation/cases.toml` (embedded at build time)
//! computed from the models and compared with its reference value and tolerance.
//!
//! A case names a `check`, which says what is computed:
//!
//! | check | value |
//! |---|---|
//! | `peak-force` | peak contact force over the window (paper preset) |
//! | `first-contact-peak-force` | peak before the first loss of contact |
//! | `skull-deflection` | `max F_i / K_h` |
//! | `contact-lost` | whether contact is lost (compared with `expected`) |
//! | `peak-order` | `hybrid < pneumatic < electric` (compared with `expected`) |
//! | `window-to-reach` | first time at which the running peak reaches `reference` |
//! | `closed-form-peak` | simulated peak with friction and controllers off; reference `v sqrt(M_r K_hc)` |
//! | `closed-form-duration` | first contact duration; reference `pi sqrt(M_r / K_hc)` |
//! | `closed-form-energy` | largest relative energy error over the contact |
//! | `dt-halving` | relative change of the peak when `dt` is halved |
//! | `table2` | a contact-point quantity (`quantity = "actuator.field"`) |
//! | `air-stiffness` | `eq49-printed` or `eq49-gauge` |
//! | `free-space-instability` | whether the linear pneumatic model's tracking error grows tenfold between the first and the last 0.5 s of a free-space run (`expected`) |
//! | `hertz-sphere-contact-radius`, `hertz-sphere-peak-pressure`, `hertz-line-peak-pressure`, `hertz-sphere-mean-over-1cm2` | the contact-pressure model (`hpea_contact::pressure`) for `force_n`, `radius_m`, `length_m`, `contact_modulus_pa` |
//! | `annex-a-reduced-mass`, `annex-a-max-speed`, `annex-a-energy` | ISO/TS 15066 Annex A formulas with the region's table data and transient force limit |
//! | `reflected-mass-single-link` | reflected mass of one link from its URDF (`hpea-robot`); reference `(I_c + m c^2)/d^2` |
//! | `reflected-mass-two-link` | reflected mass at the tip of a planar two-link URDF at `q_rad`; reference from the textbook `M(q)`, `J(q)` |
//! | `mass-matrix-kinetic-energy` | largest relative difference between `qdot^T M qdot / 2` and the kinetic energy from finite differences of the link poses (`robot`) |
//! | `reflected-mass-paper-arm` | `robots/hpea-paper-arm.urdf` at `d_i`; reference eq. 30 from `hpea-impact` |
//!
//! A case with `gate = false` is reported beside its reference but neither passes nor
//! fails: the model is known to differ and `validation/README.md` says why.

#![warn(missing_docs)]

mod case;
mod checks;
mod compare;

pub use case::*;
pub use compare::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checks::compute;

    #[test]
    fn cases_file_parses_and_ids_are_unique() {
        let c = cases().unwrap();
        assert!(c.len() >= 30, "{} cases", c.len());
    }

    #[test]
    fn duplicate_ids_are_rejected() {
        let text = "[[case]]\nid='a'\ndescription='x'\ncheck='peak-order'\nunit='-'\nsource='s'\n"
            .repeat(2);
        assert!(parse_cases(&text).is_err());
    }

    #[test]
    fn a_wrong_reference_fails() {
        // The runner must be able to fail: the same electric peak against a wrong number.
        let mut c = cases()
            .unwrap()
            .into_iter()
            .find(|c| c.id == "fig7-electric-peak")
            .unwrap();
        c.reference = Some(70.0);
        assert_eq!(run_case(&c).status, Status::Fail);
    }

    /// The larger of the case's tolerances at `reference` (either one passes a case).
    fn tolerance_at(case: &Case, reference: f64) -> Option<f64> {
        let abs = case.tolerance_abs;
        let rel = case.tolerance_rel.map(|r| r * reference.abs());
        abs.into_iter().chain(rel).reduce(f64::max)
    }

    /// Every gated case can fail: its reference moved by three tolerances either way (a
    /// computed reference too), a boolean's `expected` flipped, or a one-sided bound moved
    /// past the value by three times the margin, makes it FAIL. A case that passes all the
    /// same tests nothing (the old `stop-*-final-force-bounded`: a final force against a peak
    /// over a window that contains it) and must be reported, not gated.
    #[test]
    fn every_gated_case_fails_when_its_reference_is_moved() {
        let mut weak = Vec::new();
        let mut tried = 0;
        for case in cases().unwrap().into_iter().filter(|c| c.gate) {
            let computed = compute(&case);
            let base = judge(&case, computed.clone(), 0.0);
            assert_eq!(base.status, Status::Pass, "{}: {}", case.id, base.detail);
            let value = base.value.unwrap();
            let reference = base.reference.unwrap();
            let mut moved = Vec::new();
            if let Some(expected) = case.expected {
                let mut flipped = case.clone();
                flipped.expected = Some(!expected);
                moved.push((flipped, 0.0));
            } else if case.bound.is_some() {
                // Mirror the bound through the value, three margins beyond it.
                moved.push((
                    case.clone(),
                    3.0 * (value - reference) + (value - reference),
                ));
            } else {
                let tol = tolerance_at(&case, reference)
                    .unwrap_or_else(|| panic!("{}: gated without a tolerance", case.id));
                moved.push((case.clone(), 3.0 * tol));
                moved.push((case.clone(), -3.0 * tol));
            }
            for (c, shift) in moved {
                tried += 1;
                let o = judge(&c, computed.clone(), shift);
                if o.status != Status::Fail {
                    weak.push(format!(
                        "{} (reference moved by {shift:+e}): {}",
                        c.id, o.detail
                    ));
                }
            }
        }
        assert!(tried > 50, "only {tried} perturbations");
        assert!(
            weak.is_empty(),
            "cases that cannot fail:\n{}",
            weak.join("\n")
        );
    }

    /// A final force over a peak taken over a window that contains it is at most 1 by
    /// construction: such a case may be reported, never gated.
    #[test]
    fn no_gated_case_is_true_by_construction() {
        for c in cases().unwrap() {
            if c.check == Check::StopFinalOverPeak {
                assert!(!c.gate, "{}: final / peak <= 1 always holds", c.id);
            }
        }
    }

    #[test]
    fn a_wrong_hertz_reference_fails() {
        // Three times the tolerance off: each Hertz case must fail.
        for c in cases()
            .unwrap()
            .into_iter()
            .filter(|c| c.id.starts_with("hertz-"))
        {
            assert_eq!(run_case(&c).status, Status::Pass, "{}", c.id);
            let mut bad = c.clone();
            bad.reference = Some(c.reference.unwrap() * (1.0 + 3.0 * c.tolerance_rel.unwrap()));
            assert_eq!(run_case(&bad).status, Status::Fail, "{}", c.id);
        }
    }

    #[test]
    fn a_wrong_boolean_fails() {
        let mut c = cases()
            .unwrap()
            .into_iter()
            .find(|c| c.id == "fig7-electric-contact-kept")
            .unwrap();
        c.expected = Some(true);
        assert_eq!(run_case(&c).status, Status::Fail);
    }
}
