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
//! # A cover that bottoms out
//!
//! A cover of thickness `t_c` can only be compressed by `t_c`; past that the link behind it
//! carries the load. The cover is modelled as a spring `K_c` up to the compression `t_c`,
//! reached at the force `F_b = K_c t_c`, and beyond it as a spring of the link's own stiffness
//! `K_link`: the cover's deflection (its own and the link's behind it) is
//!
//! ```text
//! x_c(F) = F / K_c                       F <= F_b
//! x_c(F) = t_c + (F - F_b) / K_link      F >  F_b
//! ```
//!
//! In series with the body, `x = F/K_h + x_c(F)`, which inverts to the continuous,
//! piecewise-linear, hardening law
//!
//! ```text
//! F_s(x) = K_hc x                        x <= x_b = F_b / K_hc = t_c (K_h + K_c) / K_h
//! F_s(x) = F_b + K_hl (x - x_b)          x >  x_b,   K_hl = K_h K_link / (K_h + K_link)
//! ```
//!
//! (at `x_b` both give `F_b`: `x_b = F_b/K_h + t_c`; it is computed as `K_hc x + (K_hl -
//! K_hc)(x - x_b)`, [`real::ContactLaw::spring_force_n`]). Below `F_b` this is eqs. 40-41
//! unchanged; an infinite thickness (the default: the paper's head impacts state none) is
//! that law bit for bit, and a zero thickness is the bare link, `K_hl x` (to the rounding
//! of the sum). The damping is applied to
//! `F_s(x)` as it was to `K_hc x`. A link softer than its cover (`K_link < K_c`, refused by
//! the parameter checks) is taken as `K_c`: bottoming never lowers the force.
//!
//! [`DEFAULT_LINK_STIFFNESS_N_PER_M`] is the link's stiffness when none is given: rigid
//! (infinite), so that past the knee the body's own stiffness `K_h` acts alone, the model of
//! ISO/TS 15066:2016 Annex A (the effective spring constant of a contact is the body region's,
//! Table A.3; the robot is rigid). That is the stiffest, so the largest force, a link can give.
//!
//! The stored energy of the spring ([`Bottoming::energy_j`]) is `K_hc x^2/2` up to `x_b` and
//! `K_hc x^2/2 + (K_hl - K_hc)(x - x_b)^2/2` past it: for a given energy the force of
//! the hardening spring is larger than the soft slope's, which the lumped model's settling
//! bound and the two-body peak ([`ContactModel::two_body_peak_force_n`]) account for
//! ([`Bottoming::largest_force_n`]).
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

/// The link stiffness behind a cover when none is given: rigid. ISO/TS 15066:2016 Annex A
/// takes the robot as rigid and the body region's effective spring constant (Table A.3) as
/// the contact's stiffness; a finite link stiffness can only lower the force past the
/// cover's bottoming, so rigid is the conservative choice (crate docs).
pub const DEFAULT_LINK_STIFFNESS_N_PER_M: f64 = f64::INFINITY;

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
    /// The cover's thickness `t_c`, the most it can be compressed, m; infinite: a cover that
    /// never bottoms out (the paper's law).
    pub cover_thickness_m: f64,
    /// `K_link`, the stiffness of the link behind the cover once it has bottomed out, N/m
    /// (infinite: rigid, [`DEFAULT_LINK_STIFFNESS_N_PER_M`]).
    pub link_stiffness_n_per_m: f64,
}

/// Where the cover bottoms out and the spring past it (crate docs): the knee `x_b`, the force
/// `F_b` there and the stiffness `K_hl - K_hc` the link adds beyond. [`Bottoming::NEVER`]: an
/// infinite thickness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bottoming {
    /// `F_b = K_c t_c`, N.
    pub force_n: f64,
    /// `x_b = F_b / K_hc`, the penetration of the knee, m.
    pub penetration_m: f64,
    /// `K_hl - K_hc >= 0` with `K_hl = K_h K_link / (K_h + K_link)` (`K_h` for a rigid
    /// link), N/m.
    pub hardening_stiffness_n_per_m: f64,
}

impl Bottoming {
    /// A cover that never bottoms out.
    pub const NEVER: Bottoming = Bottoming {
        force_n: f64::INFINITY,
        penetration_m: f64::INFINITY,
        hardening_stiffness_n_per_m: f64::INFINITY,
    };

    /// The energy stored in the spring at penetration `x_m >= 0` (`k` = `K_hc`), the integral
    /// of the law's force: `k x^2/2` up to the knee (the same bits as the paper's law), `k
    /// x^2/2 + (K_hl - K_hc) (x - x_b)^2/2` past it.
    #[inline]
    pub fn energy_j(&self, k: f64, x_m: f64) -> f64 {
        if x_m > self.penetration_m {
            let y = x_m - self.penetration_m;
            0.5 * k * x_m * x_m + 0.5 * self.hardening_stiffness_n_per_m * y * y
        } else {
            0.5 * k * x_m * x_m
        }
    }

    /// An upper bound of the spring force of every state with `U(x) - f x <= e` (`U` the
    /// stored energy, [`Bottoming::energy_j`]; `f` a constant force pushing into the body;
    /// `k` = `K_hc`). With the soft slope alone, `x` solves `k x^2/2 - f x = e`:
    ///
    /// ```text
    /// F_soft = max(f, 0) + sqrt(f^2 + 2 k e)
    /// ```
    ///
    /// (the bound of the lumped model's settling test, kept bit for bit). Where `F_soft` is
    /// not past the knee it bounds the hardening spring too (its energy is at least the soft
    /// one's at every `x`, so no state further in is reachable). Past it, with `d = K_hl -
    /// K_hc` and `K_hl = k + d`, the root of `k x^2/2 + d (x - x_b)^2/2 - f x = e` gives the
    /// force `F = K_hl x - d x_b`:
    ///
    /// ```text
    /// F_stiff = f' + sqrt((f' + d x_b)^2 - K_hl (d x_b^2 - 2 e))
    /// ```
    ///
    /// with `f' = max(f, 0)` (a force pulling out of the body only lowers the reach). The
    /// bound is `max(F_soft, F_stiff)` there: each holds in its own case.
    #[inline]
    pub fn largest_force_n(&self, k: f64, f: f64, e: f64) -> f64 {
        let soft = f.max(0.0) + (f * f + 2.0 * k * e).max(0.0).sqrt();
        if soft <= self.force_n {
            return soft;
        }
        let fp = f.max(0.0);
        let (x_b, d) = (self.penetration_m, self.hardening_stiffness_n_per_m);
        let a = fp + d * x_b;
        let stiff = fp
            + (a * a - (k + d) * (d * x_b * x_b - 2.0 * e))
                .max(0.0)
                .sqrt();
        soft.max(stiff)
    }

    /// The penetration at which the law's spring force is `f_n >= 0` (`k` = `K_hc`): `f/k`
    /// up to the knee, `(f + d x_b) / K_hl` past it.
    #[inline]
    pub fn penetration_m(&self, k: f64, f_n: f64) -> f64 {
        let x = f_n / k;
        if x > self.penetration_m {
            let d = self.hardening_stiffness_n_per_m;
            (f_n + d * self.penetration_m) / (k + d)
        } else {
            x
        }
    }
}

impl ContactModel {
    /// The model for head and cover stiffnesses (both positive; the callers validate), with
    /// a cover that never bottoms out (the paper's law; [`ContactModel::with_cover`] gives
    /// it a thickness).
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
            cover_thickness_m: f64::INFINITY,
            link_stiffness_n_per_m: DEFAULT_LINK_STIFFNESS_N_PER_M,
        }
    }

    /// The same law with a cover of thickness `cover_thickness_m` (>= 0, infinite: never
    /// bottoms out) on a link of stiffness `link_stiffness_n_per_m` (> 0, infinite: rigid);
    /// the callers validate.
    pub fn with_cover(self, cover_thickness_m: f64, link_stiffness_n_per_m: f64) -> Self {
        ContactModel {
            cover_thickness_m,
            link_stiffness_n_per_m,
            ..self
        }
    }

    /// The link's stiffness as the law uses it: at least the cover's (crate docs).
    fn effective_link_stiffness_n_per_m(&self) -> f64 {
        self.link_stiffness_n_per_m
            .max(self.cover_stiffness_n_per_m)
    }

    /// The knee and the spring past it (crate docs).
    pub fn bottoming(&self) -> Bottoming {
        if self.cover_thickness_m == f64::INFINITY {
            return Bottoming::NEVER;
        }
        let k_h = self.body_stiffness_n_per_m;
        let k_l = self.effective_link_stiffness_n_per_m();
        let force_n = self.cover_stiffness_n_per_m * self.cover_thickness_m;
        // K_h alone for a rigid link.
        let k_hl = if k_l == f64::INFINITY {
            k_h
        } else {
            k_h * k_l / (k_h + k_l)
        };
        let d = (k_hl - self.series_stiffness_n_per_m).max(0.0);
        Bottoming {
            force_n,
            // A link no stiffer than the cover adds nothing: no knee in the law (so that an
            // infinite penetration is not `inf + 0 inf`).
            penetration_m: if d > 0.0 {
                force_n / self.series_stiffness_n_per_m
            } else {
                f64::INFINITY
            },
            hardening_stiffness_n_per_m: d,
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
        let b = self.bottoming();
        real::ContactLaw {
            series_stiffness_n_per_m: self.series_stiffness_n_per_m,
            bottoming_penetration_m: b.penetration_m,
            hardening_stiffness_n_per_m: b.hardening_stiffness_n_per_m,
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

    /// Cover deflection for a contact force, m: `F / K_c` up to the bottoming force `F_b`,
    /// past it the thickness plus the link's share, `t_c + (F - F_b) / K_link` (crate docs;
    /// `t_c` for a rigid link).
    pub fn cover_deflection_m(&self, force_n: f64) -> f64 {
        let f_b = self.bottoming().force_n;
        if force_n > f_b {
            self.cover_thickness_m + (force_n - f_b) / self.effective_link_stiffness_n_per_m()
        } else {
            force_n / self.cover_stiffness_n_per_m
        }
    }

    /// Whether a contact force bottoms the cover out (`F > F_b = K_c t_c`); `None` for a
    /// cover without a thickness (never).
    pub fn bottomed_out(&self, force_n: f64) -> Option<bool> {
        (self.cover_thickness_m != f64::INFINITY).then(|| force_n > self.bottoming().force_n)
    }

    /// The peak force of the undamped two-body impact (ISO/TS 15066 Annex A, eq. A.4 with
    /// this law's spring): the kinetic energy `mu v^2/2` of the relative motion stored in the
    /// spring. Up to the knee `v sqrt(mu K_hc)` (the same bits as eq. A.4 with `k = K_hc`);
    /// past it the hardening spring's force for that energy ([`Bottoming::largest_force_n`]
    /// with no constant force).
    pub fn two_body_peak_force_n(&self, reduced_mass_kg: f64, speed_m_per_s: f64) -> f64 {
        let k = self.series_stiffness_n_per_m;
        let soft = speed_m_per_s * (reduced_mass_kg * k).sqrt();
        let b = self.bottoming();
        if soft <= b.force_n {
            return soft;
        }
        let e = 0.5 * reduced_mass_kg * speed_m_per_s * speed_m_per_s;
        b.largest_force_n(k, 0.0, e)
    }

    /// The inverse of [`ContactModel::two_body_peak_force_n`]: the largest relative speed
    /// whose two-body peak is `max_force_n`. Up to the knee `F / sqrt(mu K_hc)` (eq. A.6 with
    /// `k = K_hc`, the same bits); past it `sqrt(2 U(x(F)) / mu)` with the energy `U` of the
    /// hardening spring at the penetration `x(F)` of that force.
    pub fn two_body_max_speed_m_per_s(&self, max_force_n: f64, reduced_mass_kg: f64) -> f64 {
        let k = self.series_stiffness_n_per_m;
        let b = self.bottoming();
        if max_force_n <= b.force_n {
            return max_force_n / (reduced_mass_kg * k).sqrt();
        }
        let u = b.energy_j(k, b.penetration_m(k, max_force_n));
        (2.0 * u / reduced_mass_kg).sqrt()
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

    fn dampings() -> [ContactDamping; 3] {
        [
            ContactDamping::None,
            ContactDamping::Linear {
                coefficient_n_s_per_m: 50.0,
            },
            ContactDamping::HuntCrossley { alpha_s_per_m: 0.5 },
        ]
    }

    /// Penetrations either side of any knee used here (0-10 mm covers), and the edge cases.
    fn penetrations() -> Vec<f64> {
        let mut x: Vec<f64> = (0..=400).map(|i| f64::from(i) * 1e-4 - 1e-3).collect();
        x.extend([1e-310, 0.5, 3.0, f64::INFINITY, f64::NAN, -0.0]);
        x
    }

    /// An unset (infinite) thickness is eqs. 40-41 as the paper wrote them, written out here
    /// (`K_hc x`, `+ c x'`, `(1 + alpha x')`), bit for bit: the head impacts and Fig. 7 keep
    /// their numbers. Fails if the knee is applied to an infinite thickness (a NaN knee).
    #[test]
    fn an_unbounded_cover_is_the_papers_law_bit_for_bit() {
        for d in dampings() {
            let c = ContactModel::new(150e3, 25e3, d);
            assert_eq!(c.cover_thickness_m, f64::INFINITY);
            let k = c.series_stiffness_n_per_m;
            for x in penetrations() {
                for v in [-2.0, 0.0, 0.3, 7.0] {
                    let paper = if x > 0.0 {
                        match d {
                            ContactDamping::None => k * x,
                            ContactDamping::Linear {
                                coefficient_n_s_per_m: cc,
                            } => k * x + cc * v,
                            ContactDamping::HuntCrossley { alpha_s_per_m: a } => {
                                k * x * (1.0 + a * v)
                            }
                        }
                        .max(0.0)
                    } else {
                        0.0
                    };
                    let paper = if paper.is_nan() { 0.0 } else { paper };
                    assert_eq!(
                        c.force_n(x, v).to_bits(),
                        paper.to_bits(),
                        "{d:?} x {x} v {v}"
                    );
                }
            }
            for f in [0.0, 10.0, 500.0, 1e6] {
                assert_eq!(c.cover_deflection_m(f).to_bits(), (f / 25e3).to_bits());
                assert_eq!(c.bottomed_out(f), None);
            }
        }
    }

    /// A zero-thickness cover is the bare link: the law of a "cover" of the link's stiffness
    /// in series with the body, damping included, to the rounding of `K_hc x + (K_hl -
    /// K_hc) x` (a few ulps). Fails on a law that keeps the cover spring whatever its
    /// thickness (the old law: K_c = 25 kN/m in series, 6 times softer than a bare link).
    #[test]
    fn a_bare_link_is_a_cover_of_the_links_stiffness() {
        for d in dampings() {
            for k_link in [25e3, 1e5, 2e6, 5e8] {
                let bare = ContactModel::new(150e3, k_link, d);
                let zero = ContactModel::new(150e3, 25e3, d).with_cover(0.0, k_link);
                for x in penetrations() {
                    for v in [-2.0, 0.0, 0.3] {
                        let (z, b) = (zero.force_n(x, v), bare.force_n(x, v));
                        // Equal, or within 4 ulps of the spring force (the damping is
                        // added to the same spring force in both).
                        let scale = bare.law().spring_force_n(x).abs();
                        let close = z == b || (z - b).abs() <= 4.0 * f64::EPSILON * scale;
                        assert!(close, "{d:?} K_link {k_link} x {x} v {v}: {z} vs {b}");
                    }
                }
            }
        }
        // A rigid link: the body's own stiffness alone (ISO/TS 15066 Annex A).
        let rigid =
            ContactModel::new(150e3, 25e3, ContactDamping::None).with_cover(0.0, f64::INFINITY);
        assert_eq!(rigid.force_n(2e-3, 0.0), 150e3 * 2e-3);
    }

    /// The piecewise law is the series of the body and the bottoming cover: at every force
    /// the body's and the cover's deflections add up to the penetration, on both sides of
    /// the knee; the cover's own compression never exceeds its thickness (with a rigid link
    /// it stops at it). Fails if the law or the deflection keep the soft slope past the knee.
    #[test]
    fn the_deflections_add_up_to_the_penetration_on_both_sides_of_the_knee() {
        for (t, k_link) in [
            (0.002, f64::INFINITY),
            (0.002, 3e5),
            (0.01, 1e6),
            (0.0, 2e5),
        ] {
            let c = ContactModel::new(150e3, 25e3, ContactDamping::None).with_cover(t, k_link);
            let f_b = 25e3 * t;
            let mut past = false;
            for i in 1..=300 {
                let x = f64::from(i) * 1e-4;
                let f = c.force_n(x, 0.0);
                let sum = c.body_deflection_m(f) + c.cover_deflection_m(f);
                assert!(
                    (sum - x).abs() <= 1e-12,
                    "t {t} K_link {k_link} x {x}: {sum}"
                );
                if k_link == f64::INFINITY {
                    assert!(c.cover_deflection_m(f) <= t + 1e-15 || f <= f_b);
                }
                assert_eq!(c.bottomed_out(f), Some(f > f_b));
                past |= f > f_b;
            }
            assert!(past, "the grid reaches past the knee");
        }
    }

    /// Pointwise, a thinner cover of the same stiffness never gives a smaller force: the
    /// hardening starts earlier. (The max in the stiff branch covers the rounding at the
    /// knee.) Fails on a law whose stiff branch is below the soft one anywhere.
    #[test]
    fn a_thinner_cover_never_gives_a_smaller_force() {
        let thicknesses = [0.0, 1e-4, 1e-3, 2e-3, 5e-3, 0.01, 0.05, f64::INFINITY];
        for d in dampings() {
            for k_link in [25e3, 4e5, f64::INFINITY] {
                for w in thicknesses.windows(2) {
                    let thin = ContactModel::new(75e3, 25e3, d).with_cover(w[0], k_link);
                    let thick = ContactModel::new(75e3, 25e3, d).with_cover(w[1], k_link);
                    for x in penetrations() {
                        for v in [0.0, 0.3] {
                            let (a, b) = (thin.force_n(x, v), thick.force_n(x, v));
                            assert!(a >= b, "{d:?} {w:?} K_link {k_link} x {x}: {a} < {b}");
                        }
                    }
                }
            }
        }
    }

    /// The largest reachable spring force for a constant push `f` and an energy budget `e`
    /// bounds every state with `U(x) - f x <= e`, found by brute force on a fine grid from
    /// the law itself (the energy is integrated from the force, not taken from
    /// `energy_j`), and is tight. The soft slope's bound (`F_soft`) is exceeded by the true
    /// force once the energy bottoms the cover out: the test fails if it is kept.
    #[test]
    fn largest_force_bounds_every_reachable_state_and_the_soft_slope_does_not() {
        let mut soft_exceeded = false;
        for (t, k_link) in [
            (0.002, f64::INFINITY),
            (0.004, 4e5),
            (0.0, 2e6),
            (f64::INFINITY, 1e6),
        ] {
            let c = ContactModel::new(150e3, 25e3, ContactDamping::None).with_cover(t, k_link);
            let (k, b) = (c.series_stiffness_n_per_m, c.bottoming());
            for f in [-20.0, 0.0, 30.0, 120.0] {
                for e in [0.0, 0.01, 0.1, 0.5, 2.0] {
                    // Brute force: integrate the law's force along x (trapezoids).
                    let dx = 1e-6;
                    let (mut u, mut x, mut f_prev, mut f_max) =
                        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
                    loop {
                        let x1 = x + dx;
                        let f1 = c.force_n(x1, 0.0);
                        u += 0.5 * (f_prev + f1) * dx;
                        if u - f * x1 > e {
                            break;
                        }
                        f_max = f_max.max(f1);
                        (x, f_prev) = (x1, f1);
                    }
                    let bound = b.largest_force_n(k, f, e);
                    assert!(
                        bound >= f_max - 1e-9 * f_max.max(1.0),
                        "t {t} f {f} e {e}: {bound} < {f_max}"
                    );
                    // Tight (a push into the body; one pulling out is bounded loosely, as the
                    // paper's bound always was): within two grid steps of the stiffest slope.
                    if f >= 0.0 {
                        let tol = 2.0 * dx * 150e3 + 1e-9;
                        assert!(
                            bound <= f_max + tol,
                            "t {t} f {f} e {e}: {bound} vs {f_max}"
                        );
                    }
                    let soft = f.max(0.0) + (f * f + 2.0 * k * e).max(0.0).sqrt();
                    soft_exceeded |= f_max > soft + 1e-6;
                }
            }
        }
        assert!(
            soft_exceeded,
            "some case bottoms out past the soft slope's bound"
        );
    }

    /// The stored energy is the integral of the law's force (checked on a grid).
    #[test]
    fn energy_is_the_integral_of_the_force() {
        let c = ContactModel::new(150e3, 25e3, ContactDamping::None).with_cover(0.003, 5e5);
        let (k, b) = (c.series_stiffness_n_per_m, c.bottoming());
        let dx = 1e-7;
        let mut u = 0.0;
        for i in 1..=100_000 {
            let x = f64::from(i) * dx;
            u += 0.5 * (c.force_n(x - dx, 0.0) + c.force_n(x, 0.0)) * dx;
            if i % 5000 == 0 {
                let e = b.energy_j(k, x);
                assert!((u - e).abs() <= 1e-9 * e.max(1e-6), "x {x}: {u} vs {e}");
            }
        }
    }

    /// The two-body peak stores the kinetic energy `mu v^2/2` in the spring (the energy at
    /// the peak force's penetration), and the largest speed inverts it; below the knee both
    /// are eq. A.4/A.6 with `K_hc`, bit for bit. Fails if the peak keeps `v sqrt(mu K_hc)`
    /// past the knee (it is then below the hardening spring's).
    #[test]
    fn the_two_body_peak_stores_the_kinetic_energy() {
        let mu = 0.6;
        for (t, k_link) in [
            (0.002, f64::INFINITY),
            (0.01, 3e5),
            (0.0, 1e6),
            (f64::INFINITY, 1e6),
        ] {
            let c = ContactModel::new(75e3, 25e3, ContactDamping::None).with_cover(t, k_link);
            let (k, b) = (c.series_stiffness_n_per_m, c.bottoming());
            for v in [0.05, 0.2, 0.5, 1.0, 2.0] {
                let f = c.two_body_peak_force_n(mu, v);
                let soft = v * (mu * k).sqrt();
                // The penetration of force f on the law, and the energy stored there.
                // From the law's deflections: body + cover (crate docs).
                let x = c.body_deflection_m(f) + c.cover_deflection_m(f);
                let e = 0.5 * mu * v * v;
                assert!((b.energy_j(k, x) - e).abs() <= 1e-9 * e, "t {t} v {v}");
                assert!(f >= soft);
                if soft <= b.force_n {
                    assert_eq!(f.to_bits(), soft.to_bits());
                } else {
                    assert!(
                        f > soft * (1.0 + 1e-6),
                        "t {t} v {v}: the hardening spring hits harder"
                    );
                }
                let v_back = c.two_body_max_speed_m_per_s(f, mu);
                assert!((v_back - v).abs() <= 1e-9 * v, "t {t} v {v}: {v_back}");
            }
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
