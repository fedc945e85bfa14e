//! The number type the contact law and the lumped impact step are written over: `f64` for
//! one impact, or a vector of lanes (`hpea_impact::batch`) for several impacts integrated in
//! lockstep. One description of the physics serves both: every operation is lane-wise and
//! IEEE-754 exact in the same order, so a lane gives the bits the scalar path gives.
//!
//! Branches are written as masks and selects ([`Real::select`]); both arms are evaluated, the
//! mask picks one per lane.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// A real number, or several side by side (lanes). Every operation is lane-wise and rounds as
/// the `f64` operation of the same name does.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// One truth value per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// `self > other`, per lane (false with a NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// `self < other`, per lane (false with a NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`, per lane (false with a NaN).
    fn le(self, other: Self) -> Self::Mask;
    /// `|self|`.
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign of `sign` ([`f64::copysign`]).
    fn copysign(self, sign: Self) -> Self;
    /// [`f64::max`]: the larger, and the other operand when one is NaN.
    fn max(self, other: Self) -> Self;
    /// [`f64::min`]: the smaller, and the other operand when one is NaN.
    fn min(self, other: Self) -> Self;
    /// `self` where `self > other`, else `other`, per lane: [`f64::max`] when `other` is not
    /// NaN (a NaN `self` gives `other`, as `f64::max` does; of two zeros it gives `other`,
    /// where `f64::max` leaves the sign of a zero result open). One instruction (`maxpd`)
    /// instead of `f64::max`'s NaN fix-up.
    #[inline(always)]
    fn max_ordered(self, other: Self) -> Self {
        Self::select(self.gt(other), self, other)
    }
    /// `self` where `self < other`, else `other`, per lane: [`f64::min`] when `other` is not
    /// NaN (as [`Real::max_ordered`]).
    #[inline(always)]
    fn min_ordered(self, other: Self) -> Self {
        Self::select(self.lt(other), self, other)
    }
    /// `t` where `mask` holds, else `f`, per lane.
    fn select(mask: Self::Mask, t: Self, f: Self) -> Self;
    /// Whether `mask` holds in any lane (to skip work no lane needs).
    fn any(mask: Self::Mask) -> bool;
    /// Whether to do work guarded by a mask that often holds: for `f64` the mask itself (a
    /// branch), for lanes always (a select costs less than the test). Masked work must be
    /// selects, so that the result is the same either way.
    #[inline(always)]
    fn likely(mask: Self::Mask) -> bool {
        let _ = mask;
        true
    }
    /// [`Real::select`] of two computations: for `f64` a branch that computes only the arm
    /// taken (a predictable branch keeps the compare off the step's dependency chain), for
    /// lanes both arms and a select. The same value either way.
    #[inline(always)]
    fn pick(mask: Self::Mask, t: impl FnOnce() -> Self, f: impl FnOnce() -> Self) -> Self {
        Self::select(mask, t(), f())
    }
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn select(mask: bool, t: Self, f: Self) -> Self {
        if mask {
            t
        } else {
            f
        }
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn likely(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn pick(mask: bool, t: impl FnOnce() -> Self, f: impl FnOnce() -> Self) -> Self {
        if mask {
            t()
        } else {
            f()
        }
    }
}

/// The contact law of [`crate::ContactModel::force_n`] over any [`Real`]: `k = K_hc`, the
/// cover's bottoming (the knee and the stiffness past it, [`crate::ContactModel`]) and the
/// damping's coefficient per lane, one damping kind for all lanes.
#[derive(Debug, Clone, Copy)]
pub struct ContactLaw<T> {
    /// `K_hc`, eq. 41, N/m.
    pub series_stiffness_n_per_m: T,
    /// `x_b = F_b / K_hc`: the penetration at which the cover bottoms out, m (infinite: a
    /// cover that never does, the paper's law).
    pub bottoming_penetration_m: T,
    /// `K_hl - K_hc >= 0`: the stiffness the link adds past `x_b`, N/m.
    pub hardening_stiffness_n_per_m: T,
    /// The damping kind and its coefficient.
    pub damping: DampingLaw<T>,
}

/// [`crate::ContactDamping`] with its coefficient as a [`Real`].
#[derive(Debug, Clone, Copy)]
pub enum DampingLaw<T> {
    /// No damping.
    None,
    /// `F = F_s(x) + c x'` with `c` in N s/m.
    Linear(T),
    /// `F = F_s(x) (1 + alpha x')` with `alpha` in s/m.
    HuntCrossley(T),
}

impl ContactLaw<f64> {
    /// The law of an empty lane: every number zero, no damping (no force).
    pub const ZERO: ContactLaw<f64> = ContactLaw {
        series_stiffness_n_per_m: 0.0,
        bottoming_penetration_m: 0.0,
        hardening_stiffness_n_per_m: 0.0,
        damping: DampingLaw::None,
    };
}

impl<T: Copy> ContactLaw<T> {
    /// Every number of the law through `f` (lanes from scalars and back), the damping kind
    /// kept.
    #[inline(always)]
    pub fn map<B>(&self, f: impl Fn(T) -> B) -> ContactLaw<B> {
        ContactLaw {
            series_stiffness_n_per_m: f(self.series_stiffness_n_per_m),
            bottoming_penetration_m: f(self.bottoming_penetration_m),
            hardening_stiffness_n_per_m: f(self.hardening_stiffness_n_per_m),
            damping: match self.damping {
                DampingLaw::None => DampingLaw::None,
                DampingLaw::Linear(c) => DampingLaw::Linear(f(c)),
                DampingLaw::HuntCrossley(a) => DampingLaw::HuntCrossley(f(a)),
            },
        }
    }

    /// The same number `z` everywhere, with the damping kind `damping` (the lanes of a
    /// group before its runs are loaded).
    #[inline(always)]
    pub fn uniform(z: T, damping: DampingLaw<T>) -> ContactLaw<T> {
        ContactLaw {
            series_stiffness_n_per_m: z,
            bottoming_penetration_m: z,
            hardening_stiffness_n_per_m: z,
            damping,
        }
    }

    /// The spring's numbers, in a fixed order (the damping coefficient apart): to load
    /// one lane of a lane law from a scalar one, zipped with [`ContactLaw::springs_mut`].
    #[inline(always)]
    pub fn springs(&self) -> [T; 3] {
        [
            self.series_stiffness_n_per_m,
            self.bottoming_penetration_m,
            self.hardening_stiffness_n_per_m,
        ]
    }

    /// [`ContactLaw::springs`], to be written.
    #[inline(always)]
    pub fn springs_mut(&mut self) -> [&mut T; 3] {
        [
            &mut self.series_stiffness_n_per_m,
            &mut self.bottoming_penetration_m,
            &mut self.hardening_stiffness_n_per_m,
        ]
    }
}

impl<T: Real> ContactLaw<T> {
    /// The spring force `F_s(x)` of the cover bottoming out (crate docs): `K_hc x` up to the
    /// knee `x_b`, past it `K_hc x + (K_hl - K_hc)(x - x_b)`, which is `F_b + K_hl (x - x_b)`
    /// written so that the rounding keeps it monotone: the added term is `>= 0` and grows
    /// as `x_b` shrinks, so past the knee the force is never below `K_hc x`, and a thinner
    /// cover never gives a smaller force, in floating point too.
    ///
    /// With an infinite thickness (`x_b = inf`) `x > x_b` never holds and the force is
    /// `K_hc x`, the bits of the paper's law (the lanes' unused arm is `-inf` or NaN and is
    /// not selected).
    #[inline(always)]
    pub fn spring_force_n(&self, x_m: T) -> T {
        let k = self.series_stiffness_n_per_m;
        let x_b = self.bottoming_penetration_m;
        T::pick(
            x_m.gt(x_b),
            || k * x_m + self.hardening_stiffness_n_per_m * (x_m - x_b),
            || k * x_m,
        )
    }

    /// Eqs. 40-41 with the cover's bottoming and the optional damping: the force for
    /// penetration `x_m` (positive into the body) and its rate; zero out of contact
    /// (`x_m <= 0`), never negative. The damping acts on the spring force as it did on
    /// `K_hc x`: `F_s(x) + c x'` or `F_s(x) (1 + alpha x')`.
    #[inline(always)]
    pub fn force_n(&self, x_m: T, v_m_per_s: T) -> T {
        let zero = T::splat(0.0);
        // In contact where not `x_m <= 0` (a NaN penetration too, whose force is then zero).
        // The force is computed only when some lane is in contact: for `f64` a branch, for
        // lanes a test of the lanes (no closure, so that the arm inlines into the segment).
        let touching = !x_m.le(zero);
        let mut force = zero;
        if T::any(touching) {
            let s = self.spring_force_n(x_m);
            let f = match self.damping {
                DampingLaw::None => s,
                DampingLaw::Linear(c) => s + c * v_m_per_s,
                DampingLaw::HuntCrossley(alpha) => s * (T::splat(1.0) + alpha * v_m_per_s),
            };
            // Never NaN: a NaN force (a NaN or infinite penetration) gives zero, as
            // `f64::max` would; so the contact force is a number, >= 0, in every lane.
            force = T::select(touching, f.max_ordered(zero), zero);
        }
        force
    }
}
