//! The lanes of [`crate::batch`] in AVX2 registers: [`Avx`] is `4 R` real numbers in `R`
//! 256-bit registers, [`AvxMask`] one truth value per lane, each operation one AVX
//! instruction per register (`vaddpd`, `vcmppd`, `vblendvpd`, `vmovmskpd`, ...). The lane
//! segment of [`crate::batch`] runs on it when the processor has AVX2: the same
//! description of the step ([`crate::sim`], generic over [`Real`]) and the same IEEE-754
//! operations in the same order as the `f64` path (no fused multiply-add), so the same bits;
//! the property tests of [`crate::batch`] hold every lane equal to [`crate::simulate`].
//!
//! Why not the plain lane arrays alone: LLVM vectorises them, but turns every mask it tests
//! into a vector of booleans and back (`vpackssdw`, `vpmovmskb`, `vpsllq` sequences) and
//! keeps more of the state on the stack; written with the instructions themselves, the
//! electric step takes about half the instructions.
//!
//! # Safety
//! A value of [`Avx`] or [`AvxMask`] is only made by [`segment`], which is only called on a
//! processor with AVX2 (`crate::batch` checks it at run time before it calls its AVX2
//! segment), so every AVX instruction in this module runs where it exists. The values do
//! not leave [`segment`].

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

use hpea_contact::real::Real;

use crate::batch::{Chunk, LaneMask, Lanes};
use crate::sim::{Eval, Forces, Observer, State};

/// `4 R` real numbers in `R` AVX registers.
#[derive(Clone, Copy)]
#[repr(C)]
pub(crate) struct Avx<const R: usize>([__m256d; R]);

/// One truth value per lane of an [`Avx`]: all bits set (true) or clear (false).
#[derive(Clone, Copy)]
#[repr(C)]
pub(crate) struct AvxMask<const R: usize>([__m256d; R]);

// SAFETY (every `unsafe` block below): an `Avx`/`AvxMask` exists only on a processor with
// AVX2 (the module documentation); the intrinsics only need AVX.
macro_rules! per_register {
    ($n:expr, |$i:ident| $e:expr) => {{
        let mut r = [unsafe { _mm256_setzero_pd() }; R];
        #[allow(clippy::needless_range_loop)]
        for $i in 0..$n {
            r[$i] = unsafe { $e };
        }
        r
    }};
}

macro_rules! avx_op {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl<const R: usize> $tr for Avx<R> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Avx(per_register!(R, |i| $intr(self.0[i], o.0[i])))
            }
        }
    };
}
avx_op!(Add, add, _mm256_add_pd);
avx_op!(Sub, sub, _mm256_sub_pd);
avx_op!(Mul, mul, _mm256_mul_pd);
avx_op!(Div, div, _mm256_div_pd);

macro_rules! mask_op {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl<const R: usize> $tr for AvxMask<R> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                AvxMask(per_register!(R, |i| $intr(self.0[i], o.0[i])))
            }
        }
    };
}
mask_op!(BitAnd, bitand, _mm256_and_pd);
mask_op!(BitOr, bitor, _mm256_or_pd);

impl<const R: usize> Not for AvxMask<R> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        AvxMask(per_register!(R, |i| _mm256_xor_pd(
            self.0[i],
            _mm256_castsi256_pd(_mm256_set1_epi64x(-1))
        )))
    }
}

/// The sign bit of an `f64`.
const SIGN: f64 = -0.0;

impl<const R: usize> Avx<R> {
    #[inline(always)]
    fn cmp<const P: i32>(self, o: Self) -> AvxMask<R> {
        AvxMask(per_register!(R, |i| _mm256_cmp_pd::<P>(self.0[i], o.0[i])))
    }
}

impl<const R: usize> Real for Avx<R> {
    type Mask = AvxMask<R>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Avx(per_register!(R, |_i| _mm256_set1_pd(v)))
    }
    /// Ordered, quiet: false with a NaN, as `>` on `f64`.
    #[inline(always)]
    fn gt(self, o: Self) -> AvxMask<R> {
        self.cmp::<_CMP_GT_OQ>(o)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> AvxMask<R> {
        self.cmp::<_CMP_LT_OQ>(o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> AvxMask<R> {
        self.cmp::<_CMP_LE_OQ>(o)
    }
    /// The sign bit cleared, as [`f64::abs`].
    #[inline(always)]
    fn abs(self) -> Self {
        Avx(per_register!(R, |i| _mm256_andnot_pd(
            _mm256_set1_pd(SIGN),
            self.0[i]
        )))
    }
    /// The magnitude's bits with the sign's sign bit, as [`f64::copysign`].
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        Avx(per_register!(R, |i| {
            let s = _mm256_set1_pd(SIGN);
            _mm256_or_pd(_mm256_andnot_pd(s, self.0[i]), _mm256_and_pd(s, sign.0[i]))
        }))
    }
    /// [`f64::max`]: the other operand where one is NaN (`vmaxpd` gives its second operand
    /// when either is NaN, so a NaN second operand is replaced by the first).
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Avx(per_register!(R, |i| {
            let m = _mm256_max_pd(self.0[i], o.0[i]);
            _mm256_blendv_pd(m, self.0[i], _mm256_cmp_pd::<_CMP_UNORD_Q>(o.0[i], o.0[i]))
        }))
    }
    /// [`f64::min`], as [`Avx::max`].
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Avx(per_register!(R, |i| {
            let m = _mm256_min_pd(self.0[i], o.0[i]);
            _mm256_blendv_pd(m, self.0[i], _mm256_cmp_pd::<_CMP_UNORD_Q>(o.0[i], o.0[i]))
        }))
    }
    /// `vmaxpd a, b` is `a > b ? a : b`, exactly the ordered maximum.
    #[inline(always)]
    fn max_ordered(self, o: Self) -> Self {
        Avx(per_register!(R, |i| _mm256_max_pd(self.0[i], o.0[i])))
    }
    /// `vminpd a, b` is `a < b ? a : b`.
    #[inline(always)]
    fn min_ordered(self, o: Self) -> Self {
        Avx(per_register!(R, |i| _mm256_min_pd(self.0[i], o.0[i])))
    }
    /// `vblendvpd` takes the lane of `t` where the mask's sign bit is set (the mask's lanes
    /// are all ones or all zeros).
    #[inline(always)]
    fn select(m: AvxMask<R>, t: Self, f: Self) -> Self {
        Avx(per_register!(R, |i| _mm256_blendv_pd(
            f.0[i], t.0[i], m.0[i]
        )))
    }
    #[inline(always)]
    fn any(m: AvxMask<R>) -> bool {
        let mut acc = m.0[0];
        for i in 1..R {
            acc = unsafe { _mm256_or_pd(acc, m.0[i]) };
        }
        (unsafe { _mm256_movemask_pd(acc) }) != 0
    }
}

/// Lanes to registers: `N = 4 R` numbers.
#[inline(always)]
fn load<const N: usize, const R: usize>(l: Lanes<N>) -> Avx<R> {
    // Folded away; keeps the pointer arithmetic below within the array.
    assert!(N == 4 * R);
    Avx(per_register!(R, |i| _mm256_loadu_pd(
        l.0.as_ptr().add(4 * i)
    )))
}

#[inline(always)]
fn store<const N: usize, const R: usize>(a: Avx<R>) -> Lanes<N> {
    assert!(N == 4 * R);
    let mut l = Lanes([0.0; N]);
    for i in 0..R {
        unsafe { _mm256_storeu_pd(l.0.as_mut_ptr().add(4 * i), a.0[i]) };
    }
    l
}

#[inline(always)]
fn load_mask<const N: usize, const R: usize>(m: LaneMask<N>) -> AvxMask<R> {
    assert!(N == 4 * R);
    AvxMask(per_register!(R, |i| _mm256_castsi256_pd(
        _mm256_loadu_si256(m.0.as_ptr().add(4 * i).cast())
    )))
}

#[inline(always)]
fn store_mask<const N: usize, const R: usize>(a: AvxMask<R>) -> LaneMask<N> {
    assert!(N == 4 * R);
    let mut m = LaneMask([0; N]);
    for i in 0..R {
        unsafe {
            _mm256_storeu_si256(
                m.0.as_mut_ptr().add(4 * i).cast(),
                _mm256_castpd_si256(a.0[i]),
            )
        };
    }
    m
}

/// Every number of an [`Eval`] through `f`.
#[inline(always)]
fn map_eval<A: Copy, B>(e: &Eval<A>, f: impl Fn(A) -> B) -> Eval<B> {
    Eval {
        a_r: f(e.a_r),
        a_p: f(e.a_p),
        a_h: f(e.a_h),
        f_i: f(e.f_i),
        f_f: f(e.f_f),
    }
}

/// Every number of a [`State`] through `f`.
#[inline(always)]
fn map_state<A: Copy, B>(s: &State<A>, f: impl Fn(A) -> B) -> State<B> {
    State {
        x_r: f(s.x_r),
        v_r: f(s.v_r),
        x_p: f(s.x_p),
        v_p: f(s.v_p),
        x_h: f(s.x_h),
        v_h: f(s.v_h),
        ev: map_eval(&s.ev, f),
    }
}

/// Every number and flag of an [`Observer`] through `f` and `m`.
#[inline(always)]
fn map_observer<A: Real, B: Real>(
    o: &Observer<A>,
    f: impl Fn(A) -> B,
    m: impl Fn(A::Mask) -> B::Mask,
) -> Observer<B> {
    Observer {
        peak: f(o.peak),
        n_peak: f(o.n_peak),
        first_peak: f(o.first_peak),
        n_first_peak: f(o.n_first_peak),
        in_contact: m(o.in_contact),
        lost: m(o.lost),
        lost_time: f(o.lost_time),
        contacts: f(o.contacts),
        after_stop: m(o.after_stop),
        peak_after_stop: f(o.peak_after_stop),
        run_min: f(o.run_min),
        run_max: f(o.run_max),
    }
}

/// Every number of a [`Forces`] through `f`.
#[inline(always)]
fn map_forces<A: Copy, B>(o: &Forces<A>, f: impl Fn(A) -> B) -> Forces<B> {
    Forces {
        contact: o.contact.map(&f),
        inv_m_body: f(o.inv_m_body),
        inv_m_arm: f(o.inv_m_arm),
        inv_m_piston: f(o.inv_m_piston),
        k_air: f(o.k_air),
        f_k: f(o.f_k),
        f_s: f(o.f_s),
        k_v: f(o.k_v),
        band: f(o.band),
    }
}

/// [`crate::batch`]'s lane segment on `N = 4 R` lanes in AVX registers: the lanes are
/// loaded into registers, integrated by the same segment as the plain lanes
/// (`crate::batch::segment_in_chunks`), and stored back.
///
/// # Safety
/// Only on a processor with AVX2; `N == 4 R`.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn segment<
    const N: usize,
    const R: usize,
    const PNEUMATIC: bool,
    const FREE: bool,
>(
    forces: &Forces<Lanes<N>>,
    st: &mut State<Lanes<N>>,
    obs: &mut Observer<Lanes<N>>,
    held: (Lanes<N>, Lanes<N>),
    n0: Lanes<N>,
    steps: u64,
    dt: Lanes<N>,
    chunk: &mut Chunk<Lanes<N>>,
) {
    // Checked at run time (folded away): the caller's `match` instantiates every `R` for
    // every `N`, and only the matching one runs.
    assert!(N == 4 * R);
    assert!(std::mem::size_of::<Chunk<Lanes<N>>>() == std::mem::size_of::<Chunk<Avx<R>>>());
    assert!(std::mem::align_of::<Chunk<Lanes<N>>>() >= std::mem::align_of::<Chunk<Avx<R>>>());
    let f = map_forces(forces, load::<N, R>);
    let mut s = map_state(st, load::<N, R>);
    let mut o = map_observer(obs, load::<N, R>, load_mask::<N, R>);
    // SAFETY: `Chunk` is `repr(C)` of two arrays of `CHUNK` lanes; `Lanes<N>` and `Avx<R>`
    // are both `4 R` `f64` (repr(C), 32-byte aligned, no padding: the size and alignment
    // are asserted above), and every bit pattern is a valid `f64` and `__m256d`.
    let buffer = unsafe { &mut *(chunk as *mut Chunk<Lanes<N>>).cast::<Chunk<Avx<R>>>() };
    crate::batch::segment_in_chunks::<Avx<R>, PNEUMATIC, FREE>(
        &f,
        &mut s,
        &mut o,
        (load(held.0), load(held.1)),
        load(n0),
        steps,
        load(dt),
        buffer,
    );
    *st = map_state(&s, store::<N, R>);
    *obs = map_observer(&o, store::<N, R>, store_mask::<N, R>);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each operation of [`Avx`] against the `f64` operation, lane by lane, bit for bit, on
    /// numbers with NaNs, both zeros and infinities (the step itself is held equal to the
    /// scalar run by `crate::batch`'s property tests).
    #[test]
    fn each_register_operation_computes_what_f64_computes() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let xs = [1.5, -0.0, f64::NAN, 3.0, 0.0, -2.5, f64::INFINITY, 1e-310];
        let ys = [0.5, 0.0, 1.0, f64::NAN, -0.0, -2.5, 7.0, -1e-310];
        let a: Avx<2> = load(Lanes(xs));
        let b: Avx<2> = load(Lanes(ys));
        let bits = |v: Avx<2>| store::<8, 2>(v).0.map(f64::to_bits);
        let mask = |m: AvxMask<2>| store_mask::<8, 2>(m).0.map(|w| w != 0);
        for i in 0..8 {
            let (x, y) = (xs[i], ys[i]);
            let same = |v: Avx<2>, want: f64| assert_eq!(bits(v)[i], want.to_bits(), "lane {i}");
            same(a + b, x + y);
            same(a - b, x - y);
            same(a * b, x * y);
            same(a / b, x / y);
            same(a.abs(), x.abs());
            same(a.copysign(b), x.copysign(y));
            same(a.max_ordered(b), if x > y { x } else { y });
            same(a.min_ordered(b), if x < y { x } else { y });
            // f64::max and f64::min leave the sign of a zero result open.
            if !(x == 0.0 && y == 0.0) {
                same(a.max(b), x.max(y));
                same(a.min(b), x.min(y));
            }
            same(Avx::select(a.gt(b), a, b), if x > y { x } else { y });
            assert_eq!(mask(a.gt(b))[i], x > y);
            assert_eq!(mask(a.lt(b))[i], x < y);
            assert_eq!(mask(a.le(b))[i], x <= y);
            assert_eq!(
                mask(!a.le(b))[i],
                x.partial_cmp(&y).is_none_or(|o| o.is_gt())
            );
            assert!(!mask(a.gt(b) & a.lt(b))[i]);
            assert_eq!(mask(a.gt(b) | a.le(b))[i], x > y || x <= y);
        }
        assert!(Avx::any(a.gt(b)));
        assert!(!Avx::any(a.gt(b) & a.lt(b)));
        // Only the last lane.
        let last: AvxMask<2> = load_mask(LaneMask::<8>(std::array::from_fn(|i| {
            0u64.wrapping_sub((i == 7) as u64)
        })));
        assert!(Avx::any(last));
        same_lanes(Avx::<2>::splat(2.5), [2.5; 8]);
    }

    fn same_lanes(v: Avx<2>, want: [f64; 8]) {
        assert_eq!(store::<8, 2>(v).0.map(f64::to_bits), want.map(f64::to_bits));
    }
}
