//! The contact between the robot's compliant cover and a constrained head (Rouzbeh et al.
//! 2019, eqs. 40-41), shared by the lumped impact models (`hpea-impact`) and the impacts
//! driven by the full HPEA plant (`hpea-coupled`).
//!
//! The cover (`K_c`) and the skull (`K_h`) are springs in series, `K_hc = K_h K_c/(K_h + K_c)`
//! (eq. 41). With the penetration `x` (positive into the head) the force is `K_hc x` for
//! `x > 0` and zero otherwise (eq. 40): contact only in compression. Optional damping (off to
//! reproduce the paper):
//!
//! * `linear`: `F = K_hc x + c x'`;
//! * `hunt-crossley`: `F = K_hc x (1 + alpha x')` (Hunt and Crossley 1975, with the
//!   exponent 1 of a linear spring), whose damping vanishes with the penetration so the force
//!   is continuous at first contact.
//!
//! The force is never negative: a separating head is not pulled back.
//!
//! [`pressure`]: the contact pressure from the force and the robot's contact surface (Hertz
//! contact of a sphere, cylinder or edge, or a given area), for the ISO/TS 15066 pressure
//! check.

#![warn(missing_docs)]

use serde::{Deserialize, Serialize};

pub mod pressure;
pub mod real;
pub use pressure::{
    ContactPressure, ContactSurface, HertzMaterial, PressureError, PressureMeasure,
};

/// Damping of the contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", deny_unknown_fields, tag = "kind")]
pub enum ContactDamping {
    /// No damping (the paper's model).
    #[default]
    None,
    /// `F = K_hc x + c x'`.
    Linear {
        /// `c`, N s/m.
        coefficient_n_s_per_m: f64,
    },
    /// `F = K_hc x (1 + alpha x')`.
    HuntCrossley {
        /// `alpha`, s/m.
        alpha_s_per_m: f64,
    },
}

/// The contact law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// `K_h`, the stiffness of the body region hit (the head in the paper).
    pub body_stiffness_n_per_m: f64,
    /// `K_c`.
    pub cover_stiffness_n_per_m: f64,
    /// `K_hc`, eq. 41.
    pub series_stiffness_n_per_m: f64,
    /// Damping.
    pub damping: ContactDamping,
}

impl ContactModel {
    /// The model for head and cover stiffnesses (both positive; the callers validate).
    pub fn new(
        body_stiffness_n_per_m: f64,
        cover_stiffness_n_per_m: f64,
        damping: ContactDamping,
    ) -> Self {
        ContactModel {
            body_stiffness_n_per_m,
            cover_stiffness_n_per_m,
            series_stiffness_n_per_m: body_stiffness_n_per_m * cover_stiffness_n_per_m
                / (body_stiffness_n_per_m + cover_stiffness_n_per_m),
            damping,
        }
    }

    /// Contact force for penetration `x_m` (positive into the head) and penetration rate
    /// `v_m_per_s`; zero out of contact, never negative.
    #[inline(always)]
    pub fn force_n(&self, x_m: f64, v_m_per_s: f64) -> f64 {
        self.law().force_n(x_m, v_m_per_s)
    }

    /// The law over any [`real::Real`] (here `f64`); lanes of several contacts are built
    /// from it ([`real::ContactLaw`]).
    pub fn law(&self) -> real::ContactLaw<f64> {
        real::ContactLaw {
            series_stiffness_n_per_m: self.series_stiffness_n_per_m,
            damping: match self.damping {
                ContactDamping::None => real::DampingLaw::None,
                ContactDamping::Linear {
                    coefficient_n_s_per_m,
                } => real::DampingLaw::Linear(coefficient_n_s_per_m),
                ContactDamping::HuntCrossley { alpha_s_per_m } => {
                    real::DampingLaw::HuntCrossley(alpha_s_per_m)
                }
            },
        }
    }

    /// Deflection of the body region for a contact force (the body spring's share), m.
    pub fn body_deflection_m(&self, force_n: f64) -> f64 {
        force_n / self.body_stiffness_n_per_m
    }

    /// Cover deflection for a contact force, m.
    pub fn cover_deflection_m(&self, force_n: f64) -> f64 {
        force_n / self.cover_stiffness_n_per_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_stiffness_is_eq41() {
        let c = ContactModel::new(150e3, 25e3, ContactDamping::None);
        assert!((c.series_stiffness_n_per_m - 21_428.571_428_571_43).abs() < 1e-9);
    }

    #[test]
    fn compression_only_and_never_pulling() {
        for d in [
            ContactDamping::None,
            ContactDamping::Linear {
                coefficient_n_s_per_m: 50.0,
            },
            ContactDamping::HuntCrossley { alpha_s_per_m: 0.5 },
        ] {
            let c = ContactModel::new(150e3, 25e3, d);
            assert_eq!(c.force_n(-1e-3, 1.0), 0.0);
            assert_eq!(c.force_n(0.0, 1.0), 0.0);
            assert!(c.force_n(1e-6, -100.0) >= 0.0);
            assert!(c.force_n(1e-3, 0.0) > 0.0);
        }
    }

    #[test]
    fn deflections_share_the_force_between_the_springs() {
        let c = ContactModel::new(150e3, 25e3, ContactDamping::None);
        let f = c.force_n(1e-3, 0.0);
        let total = c.body_deflection_m(f) + c.cover_deflection_m(f);
        assert!((total - 1e-3).abs() < 1e-15);
    }
}
