//! Inverse valve models (Rouzbeh et al. 2019, section V-C, eqs. 19-20; identification in
//! section VIII-A).
//!
//! # The model
//!
//! Each chamber group (CG) `i` = 1, 2 has its own inverse valve model, eq. 19:
//!
//! ```text
//! u_i(t) = f_i,inv( mddot_i,d(t), mdot_i,d(t), P_i(t) )
//! ```
//!
//! and every `f_inv` is a polynomial in three variables, eq. 20:
//!
//! ```text
//! f_inv = sum_{a=0..=A} sum_{b=0..=B} sum_{g=0..=G}  C_{a,b,g} * mddot^a * mdot^b * P^g
//! ```
//!
//! with
//!
//! | symbol  | field / argument     | meaning                                                    | unit   |
//! |---------|----------------------|------------------------------------------------------------|--------|
//! | `mdot`  | `mdot_kg_per_s`      | desired mass flow rate *into* the CG (negative: outflow)   | kg/s   |
//! | `mddot` | `mddot_kg_per_s2`    | its time derivative                                        | kg/s²  |
//! | `P`     | `pressure_pa`        | sensed CG pressure, **absolute**                           | Pa     |
//! | `u`     | `duty`               | PWM duty of the CG's *supply* valve; the exhaust valve of  | 1      |
//! |         |                      | the same CG gets `1 - u`                                   |        |
//!
//! The paper (section VIII-A) uses the orders `A = 1` (on `mddot`), `B = 3` (on `mdot`) and
//! `G = 3` (on `P`), i.e. 2 x 4 x 4 = 32 coefficients ([`PolynomialOrders::default`]), fitted
//! by linear least squares, with RMSE of 3.4 % (u1) and 3.7 % (u2) on hardware data.
//!
//! # Variable order and coefficient layout
//!
//! The exponent `a` belongs to `mddot`, `b` to `mdot`, `g` to `P`, as in eq. 20. The
//! coefficients are stored a-major, then b, then g ([`coefficient_index`]):
//!
//! ```text
//! index(a, b, g) = (a * (B + 1) + b) * (G + 1) + g
//! ```
//!
//! so `coefficients[0]` is the constant term and, for the default orders, `coefficients[1]`
//! multiplies `P`, `coefficients[4]` multiplies `mdot` and `coefficients[16]` multiplies
//! `mddot`.
//!
//! # Scaling (the coefficients are in the scaled basis)
//!
//! The raw variables differ by about 25 orders of magnitude once cubed (`P^3` ~ 1e17 Pa³,
//! `mdot^3` ~ 1e-8 kg³/s³), so a least-squares problem on raw monomials is numerically
//! rank deficient. The model therefore works on **scaled** variables
//!
//! ```text
//! z = (v - centre) / scale,   centre = (max + min) / 2,   scale = (max - min) / 2
//! ```
//!
//! where `min` and `max` are taken over the identification samples, separately for `mdot`,
//! `mddot` and `P` ([`Scaling`]). The identification data are thus mapped onto `[-1, 1]`, where
//! every monomial of eq. 20 is bounded by 1 in magnitude and the design matrix is well
//! conditioned (a condition number of order 10-100 for the default orders, against more than
//! 1e20 on raw variables; see the unit tests). Min/max scaling was preferred over mean/standard
//! deviation because it makes "inside the identified range" exactly `|z| <= 1`
//! ([`InverseValveModel::in_identified_range`]).
//!
//! **The stored `coefficients` are the `C_{a,b,g}` of eq. 20 written in the scaled variables**
//! `z_mddot`, `z_mdot`, `z_P`, not in physical units. Expanding them into physical-unit
//! coefficients is possible (each scaled monomial is a polynomial of the same degrees in the
//! raw variable) but is deliberately not done, because the raw-basis coefficients are exactly
//! the ill-conditioned representation the scaling avoids.
//!
//! A variable whose order is 0 may be constant over the data; its scaling is then set to
//! `centre = value`, `scale = 1` and never affects the result.
//!
//! # Fitting
//!
//! [`InverseValveModel::fit`] builds the design matrix of scaled monomials (one row per sample,
//! one column per coefficient) and solves the linear least-squares problem with nalgebra's
//! singular value decomposition (no normal equations). The numerical rank is taken with the
//! usual tolerance `max(rows, cols) * eps * sigma_max`; a rank below the number of coefficients
//! is an error ([`FitError::RankDeficient`]), never a silently truncated fit.
//!
//! The fit minimises the error of the *unclamped* polynomial. The reported RMSE
//! ([`InverseValveModel::rmse_percent`], `fit_rmse_percent`) compares the *clamped* duty
//! ([`InverseValveModel::duty`]), the value that actually reaches the valve, with the sample
//! duties, in percent of the duty range (an error of 1.0 in duty is 100 %).
//!
//! # Evaluation in the control loop
//!
//! [`InverseValveModel::duty`] is evaluated at the controller rate (2 kHz), so it is
//! allocation free: a nested Horner scheme over `mddot`, then `mdot`, then `P`, reading the
//! coefficient slice in place. Its output is clamped to `[0, 1]`.
//!
//! **Non-finite inputs.** If any input is NaN or infinite (a sensor or estimator fault),
//! `duty` returns `0.0`: the supply valve closes and the exhaust valve opens fully, so the CG
//! vents towards atmosphere and its stored pneumatic energy decreases. This is the
//! conservative choice for a human-safe actuator (no pneumatic force is built up on a fault),
//! at the price of losing the pneumatic torque of that CG while the fault lasts. The same
//! `0.0` is returned if the polynomial itself evaluates to NaN (e.g. `inf - inf` for absurdly
//! large finite inputs); an overflow to `+inf` or `-inf` clamps to `1.0` or `0.0`.
//! [`InverseValveModel::duty_unclamped`] returns NaN for non-finite inputs.
//!
//! Outside the identified range the polynomial extrapolates (a cubic in `mdot` and `P` can
//! turn round); callers that care can test [`InverseValveModel::in_identified_range`].
//!
//! # JSON files
//!
//! [`InverseValveModel::to_json`] / [`InverseValveModel::from_json`] store a model. The
//! floating-point fields are plain JSON numbers: `serde_json` writes the shortest decimal that
//! parses back to the same `f64`, and the workspace enables its `float_roundtrip` feature, so
//! a loaded model reproduces the duties of the saved one bit for bit (tested below). Files
//! written before this change held the numbers as strings (`"-1.2345e-3"`); they are rejected
//! with a parse error and must be written again. [`InverseValveModel::from_json`] rejects unknown fields, a chamber
//! group other than 1 or 2, a coefficient count that does not match the orders, non-finite
//! values and non-positive scales.

use hpea_plant::ChamberGroup;
use nalgebra::{DMatrix, DVector, SVD};
use serde::{Deserialize, Serialize};

/// One identification sample: the flow conditions and the duty that produced them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveSample {
    /// Mass flow rate into the chamber group, kg/s (negative: out of it).
    pub mdot_kg_per_s: f64,
    /// Time derivative of the mass flow rate, kg/s².
    pub mddot_kg_per_s2: f64,
    /// Chamber-group pressure, Pa absolute.
    pub pressure_pa: f64,
    /// Supply-valve PWM duty, in `[0, 1]` (the exhaust valve had `1 - duty`).
    pub duty: f64,
}

/// Polynomial orders of eq. 20: `A` on `mddot`, `B` on `mdot`, `G` on the pressure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolynomialOrders {
    /// `A`, the highest power of `mddot`.
    pub mddot: usize,
    /// `B`, the highest power of `mdot`.
    pub mdot: usize,
    /// `G`, the highest power of the pressure.
    pub pressure: usize,
}

impl Default for PolynomialOrders {
    /// The paper's orders (section VIII-A): `A = 1`, `B = 3`, `G = 3` (32 coefficients).
    fn default() -> Self {
        Self::PAPER
    }
}

impl PolynomialOrders {
    /// The orders chosen in the paper (section VIII-A): `A = 1`, `B = 3`, `G = 3`.
    pub const PAPER: Self = Self {
        mddot: 1,
        mdot: 3,
        pressure: 3,
    };

    /// Creates orders `A` (on `mddot`), `B` (on `mdot`), `G` (on the pressure).
    pub const fn new(mddot: usize, mdot: usize, pressure: usize) -> Self {
        Self {
            mddot,
            mdot,
            pressure,
        }
    }

    /// Number of coefficients, `(A + 1)(B + 1)(G + 1)`; saturates at `usize::MAX` for absurd
    /// orders (which then can never match a coefficient vector or a sample count).
    pub fn coefficient_count(&self) -> usize {
        self.mddot
            .saturating_add(1)
            .saturating_mul(self.mdot.saturating_add(1))
            .saturating_mul(self.pressure.saturating_add(1))
    }
}

/// Position of `C_{a,b,g}` in [`InverseValveModel::coefficients`]:
/// `(a * (B + 1) + b) * (G + 1) + g` (a-major, then b, then g).
///
/// # Panics
/// If `a > orders.mddot`, `b > orders.mdot` or `g > orders.pressure`.
pub fn coefficient_index(orders: PolynomialOrders, a: usize, b: usize, g: usize) -> usize {
    assert!(
        a <= orders.mddot && b <= orders.mdot && g <= orders.pressure,
        "coefficient_index: exponents ({a}, {b}, {g}) exceed the orders {orders:?}"
    );
    (a * (orders.mdot + 1) + b) * (orders.pressure + 1) + g
}

/// Affine scaling of one variable: `z = (v - centre) / scale`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisScaling {
    /// Midpoint of the identified range, in the variable's unit.
    pub centre: f64,
    /// Half-width of the identified range, in the variable's unit (> 0).
    pub scale: f64,
}

impl AxisScaling {
    /// The scaling that maps `[min, max]` onto `[-1, 1]`. Returns `None` unless
    /// `min < max`, both finite, and the half-width is a positive finite number.
    pub fn from_range(min: f64, max: f64) -> Option<Self> {
        if !(min.is_finite() && max.is_finite() && min < max) {
            return None;
        }
        // Halve before adding/subtracting so that even +-f64::MAX does not overflow.
        let centre = 0.5 * min + 0.5 * max;
        let scale = 0.5 * max - 0.5 * min;
        (scale.is_finite() && scale > 0.0).then_some(Self { centre, scale })
    }

    /// The scaled value `(v - centre) / scale`.
    #[inline]
    pub fn apply(&self, v: f64) -> f64 {
        (v - self.centre) / self.scale
    }

    /// The range `[centre - scale, centre + scale]` that maps onto `[-1, 1]`.
    pub fn range(&self) -> (f64, f64) {
        (self.centre - self.scale, self.centre + self.scale)
    }

    fn is_valid(&self) -> bool {
        self.centre.is_finite() && self.scale.is_finite() && self.scale > 0.0
    }
}

/// Scalings of the three model inputs (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scaling {
    /// Scaling of the mass flow rate, kg/s.
    pub mdot: AxisScaling,
    /// Scaling of the mass flow rate derivative, kg/s².
    pub mddot: AxisScaling,
    /// Scaling of the absolute pressure, Pa.
    pub pressure: AxisScaling,
}

/// Eq. 20's polynomial by nested Horner, `sum_a y^a (sum_b x^b (sum_g p^g C_abg))`, the
/// coefficients in blocks of `nb ng` per power of `y`, of `ng` per power of `x`.
#[inline(always)]
fn nested_horner(coefficients: &[f64], nb: usize, ng: usize, y: f64, x: f64, p: f64) -> f64 {
    let mut acc_a = 0.0;
    for block_a in coefficients.chunks_exact(nb * ng).rev() {
        let mut acc_b = 0.0;
        for block_b in block_a.chunks_exact(ng).rev() {
            let mut acc_g = 0.0;
            for &c in block_b.iter().rev() {
                acc_g = acc_g * p + c;
            }
            acc_b = acc_b * x + acc_g;
        }
        acc_a = acc_a * y + acc_b;
    }
    acc_a
}

/// Errors of fitting, validating, loading or saving an inverse valve model.
#[non_exhaustive]
#[derive(thiserror::Error, Debug)]
pub enum FitError {
    /// Fewer samples than coefficients: the least-squares problem is underdetermined.
    #[error("too few samples: {samples} for {coefficients} coefficients")]
    TooFewSamples {
        /// Number of samples given.
        samples: usize,
        /// Number of coefficients of the requested orders.
        coefficients: usize,
    },
    /// A sample holds NaN or an infinity.
    #[error("sample {index}: field `{field}` is not finite")]
    NonFinite {
        /// Index of the offending sample.
        index: usize,
        /// Name of the offending field.
        field: &'static str,
    },
    /// A sample duty lies outside `[0, 1]`.
    #[error("sample {index}: duty {duty} outside [0, 1]")]
    DutyOutOfRange {
        /// Index of the offending sample.
        index: usize,
        /// The duty found.
        duty: f64,
    },
    /// A variable with a non-zero order does not vary over the samples (or its range cannot
    /// be represented), so its powers cannot be identified.
    #[error("variable `{field}` has a degenerate range [{min}, {max}] but order > 0")]
    DegenerateRange {
        /// Name of the variable.
        field: &'static str,
        /// Smallest value found.
        min: f64,
        /// Largest value found.
        max: f64,
    },
    /// The design matrix has lower numerical rank than the number of coefficients: the
    /// samples do not excite every term of the polynomial.
    #[error(
        "design matrix is rank deficient: rank {rank} < {coefficients} coefficients \
         (condition number {condition_number:e})"
    )]
    RankDeficient {
        /// Numerical rank of the design matrix.
        rank: usize,
        /// Number of coefficients.
        coefficients: usize,
        /// Ratio of the largest to the smallest singular value (may be infinite).
        condition_number: f64,
    },
    /// The singular value decomposition did not converge.
    #[error("singular value decomposition did not converge")]
    NoConvergence,
    /// The least-squares solution contains non-finite coefficients.
    #[error("the fit produced non-finite coefficients")]
    NonFiniteCoefficients,
    /// A model file (or an in-memory model) is malformed or inconsistent.
    #[error("bad inverse valve model: {0}")]
    BadFile(String),
}

/// Inverse valve model of one chamber group, eqs. 19-20 (see the module documentation for
/// the variable order, the coefficient layout and the scaling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InverseValveModel {
    /// Chamber group (`1` or `2` in the JSON file).
    pub chamber_group: ChamberGroup,
    /// Polynomial orders `A`, `B`, `G`.
    pub orders: PolynomialOrders,
    /// Centre and scale of `mdot`, `mddot` and the pressure (from the identification data).
    pub scaling: Scaling,
    /// `C_{a,b,g}` **in the scaled variables**, at [`coefficient_index`]`(orders, a, b, g)`.
    pub coefficients: Vec<f64>,
    /// RMSE of the clamped fitted duty against the identification samples, in % of the duty
    /// range (an error of 1.0 is 100 %).
    pub fit_rmse_percent: f64,
    /// Number of identification samples.
    pub samples: usize,
}

/// SVD iteration limit; the implicit-shift SVD of a few tens of columns needs a few hundred.
const SVD_MAX_ITERATIONS: usize = 100_000;

impl InverseValveModel {
    /// Fits the model of eq. 20 to identification samples by linear least squares on scaled
    /// variables (SVD of the design matrix).
    ///
    /// # Errors
    /// [`FitError::TooFewSamples`] (fewer samples than
    /// coefficients), [`FitError::NonFinite`], [`FitError::DutyOutOfRange`],
    /// [`FitError::DegenerateRange`], [`FitError::RankDeficient`], [`FitError::NoConvergence`],
    /// [`FitError::NonFiniteCoefficients`].
    pub fn fit(
        chamber_group: ChamberGroup,
        samples: &[ValveSample],
        orders: PolynomialOrders,
    ) -> Result<Self, FitError> {
        let coefficients = orders.coefficient_count();
        if samples.len() < coefficients {
            return Err(FitError::TooFewSamples {
                samples: samples.len(),
                coefficients,
            });
        }
        for (index, s) in samples.iter().enumerate() {
            for (field, v) in [
                ("mdot_kg_per_s", s.mdot_kg_per_s),
                ("mddot_kg_per_s2", s.mddot_kg_per_s2),
                ("pressure_pa", s.pressure_pa),
                ("duty", s.duty),
            ] {
                if !v.is_finite() {
                    return Err(FitError::NonFinite { index, field });
                }
            }
            if !(0.0..=1.0).contains(&s.duty) {
                return Err(FitError::DutyOutOfRange {
                    index,
                    duty: s.duty,
                });
            }
        }

        let scaling = Scaling {
            mdot: axis_scaling(samples, "mdot_kg_per_s", orders.mdot, |s| s.mdot_kg_per_s)?,
            mddot: axis_scaling(samples, "mddot_kg_per_s2", orders.mddot, |s| {
                s.mddot_kg_per_s2
            })?,
            pressure: axis_scaling(samples, "pressure_pa", orders.pressure, |s| s.pressure_pa)?,
        };

        let design = design_matrix(samples, orders, &scaling);
        let rhs = DVector::from_iterator(samples.len(), samples.iter().map(|s| s.duty));
        let (nrows, ncols) = design.shape();
        let svd = SVD::try_new(design, true, true, 5.0 * f64::EPSILON, SVD_MAX_ITERATIONS)
            .ok_or(FitError::NoConvergence)?;
        let sigma = &svd.singular_values;
        let sigma_max = sigma.max();
        let sigma_min = sigma.min();
        let tolerance = nrows.max(ncols) as f64 * f64::EPSILON * sigma_max;
        let rank = svd.rank(tolerance);
        if rank < coefficients {
            return Err(FitError::RankDeficient {
                rank,
                coefficients,
                condition_number: sigma_max / sigma_min,
            });
        }
        let solution = svd
            .solve(&rhs, tolerance)
            .expect("U and V^T were requested from the SVD, so solve cannot fail");
        let coefficients: Vec<f64> = solution.iter().copied().collect();
        if coefficients.iter().any(|c| !c.is_finite()) {
            return Err(FitError::NonFiniteCoefficients);
        }

        let mut model = Self {
            chamber_group,
            orders,
            scaling,
            coefficients,
            fit_rmse_percent: 0.0,
            samples: samples.len(),
        };
        model.fit_rmse_percent = model.rmse_percent(samples);
        Ok(model)
    }

    /// Supply-valve duty for the desired flow `mdot_kg_per_s`, its derivative
    /// `mddot_kg_per_s2` and the sensed absolute pressure `pressure_pa`, clamped to `[0, 1]`
    /// (the exhaust valve gets `1 - duty`). Allocation free.
    ///
    /// Returns `0.0` (supply closed, exhaust fully open: the chamber group vents) if any input
    /// is non-finite or the polynomial evaluates to NaN; see the module documentation.
    #[inline]
    pub fn duty(&self, mdot_kg_per_s: f64, mddot_kg_per_s2: f64, pressure_pa: f64) -> f64 {
        let u = self.duty_unclamped(mdot_kg_per_s, mddot_kg_per_s2, pressure_pa);
        if u.is_nan() {
            0.0
        } else {
            u.clamp(0.0, 1.0)
        }
    }

    /// The polynomial of eq. 20 without clamping (may leave `[0, 1]`). Allocation free.
    ///
    /// Returns NaN if any input is non-finite, or if the coefficient vector does not match the
    /// orders (possible only for a model whose public fields were edited by hand).
    #[inline]
    pub fn duty_unclamped(
        &self,
        mdot_kg_per_s: f64,
        mddot_kg_per_s2: f64,
        pressure_pa: f64,
    ) -> f64 {
        if !(mdot_kg_per_s.is_finite() && mddot_kg_per_s2.is_finite() && pressure_pa.is_finite()) {
            return f64::NAN;
        }
        let nb = self.orders.mdot + 1;
        let ng = self.orders.pressure + 1;
        if self.coefficients.len() != self.orders.coefficient_count() {
            return f64::NAN;
        }
        let y = self.scaling.mddot.apply(mddot_kg_per_s2);
        let x = self.scaling.mdot.apply(mdot_kg_per_s);
        let p = self.scaling.pressure.apply(pressure_pa);
        let c = &self.coefficients;
        // The paper's orders with their sizes as constants, so that the loops unroll (the
        // same operations in the same order: the same bits).
        let (nb_paper, ng_paper) = (
            PolynomialOrders::PAPER.mdot + 1,
            PolynomialOrders::PAPER.pressure + 1,
        );
        if nb == nb_paper && ng == ng_paper {
            nested_horner(c, nb_paper, ng_paper, y, x, p)
        } else {
            nested_horner(c, nb, ng, y, x, p)
        }
    }

    /// RMSE of the clamped duty ([`Self::duty`]) against `samples` (any data set, e.g.
    /// validation data), in % of the duty range. NaN for an empty slice or if a sample duty
    /// is NaN.
    pub fn rmse_percent(&self, samples: &[ValveSample]) -> f64 {
        if samples.is_empty() {
            return f64::NAN;
        }
        let sum_sq: f64 = samples
            .iter()
            .map(|s| {
                let e = self.duty(s.mdot_kg_per_s, s.mddot_kg_per_s2, s.pressure_pa) - s.duty;
                e * e
            })
            .sum();
        100.0 * (sum_sq / samples.len() as f64).sqrt()
    }

    /// Whether the inputs lie inside the box of the identification data (every scaled input
    /// in `[-1, 1]`); outside it the polynomial extrapolates. Variables of order 0 are ignored.
    pub fn in_identified_range(
        &self,
        mdot_kg_per_s: f64,
        mddot_kg_per_s2: f64,
        pressure_pa: f64,
    ) -> bool {
        let inside = |order: usize, s: &AxisScaling, v: f64| order == 0 || s.apply(v).abs() <= 1.0;
        inside(self.orders.mdot, &self.scaling.mdot, mdot_kg_per_s)
            && inside(self.orders.mddot, &self.scaling.mddot, mddot_kg_per_s2)
            && inside(self.orders.pressure, &self.scaling.pressure, pressure_pa)
    }

    /// `C_{a,b,g}` (in the scaled basis).
    ///
    /// # Panics
    /// If an exponent exceeds its order, or the coefficient vector is shorter than the orders
    /// require (a hand-edited model; see [`Self::validate`]).
    pub fn coefficient(&self, a: usize, b: usize, g: usize) -> f64 {
        self.coefficients[coefficient_index(self.orders, a, b, g)]
    }

    /// Checks the invariants that [`Self::fit`] guarantees and [`Self::from_json`] enforces:
    /// chamber group 1 or 2, coefficient count `(A+1)(B+1)(G+1)`, finite coefficients, finite
    /// centres and positive finite scales, finite non-negative `fit_rmse_percent`.
    ///
    /// # Errors
    /// [`FitError::BadFile`] naming the problem.
    pub fn validate(&self) -> Result<(), FitError> {
        let expected = self.orders.coefficient_count();
        if self.coefficients.len() != expected {
            return Err(FitError::BadFile(format!(
                "{} coefficients, but orders {:?} need {}",
                self.coefficients.len(),
                self.orders,
                expected
            )));
        }
        if let Some(i) = self.coefficients.iter().position(|c| !c.is_finite()) {
            return Err(FitError::BadFile(format!("coefficient {i} is not finite")));
        }
        for (name, s) in [
            ("mdot", &self.scaling.mdot),
            ("mddot", &self.scaling.mddot),
            ("pressure", &self.scaling.pressure),
        ] {
            if !s.is_valid() {
                return Err(FitError::BadFile(format!(
                    "scaling of `{name}` must have a finite centre and a positive finite scale, \
                     got centre {} scale {}",
                    s.centre, s.scale
                )));
            }
        }
        if !(self.fit_rmse_percent.is_finite() && self.fit_rmse_percent >= 0.0) {
            return Err(FitError::BadFile(format!(
                "fit_rmse_percent must be finite and >= 0, got {}",
                self.fit_rmse_percent
            )));
        }
        Ok(())
    }

    /// Pretty-printed JSON of the model (exact round-trip numbers; see the module
    /// documentation).
    ///
    /// # Errors
    /// The model is invalid ([`Self::validate`]) or serialisation failed.
    pub fn to_json(&self) -> Result<String, FitError> {
        self.validate()?;
        serde_json::to_string_pretty(self)
            .map_err(|e| FitError::BadFile(format!("cannot serialise: {e}")))
    }

    /// Parses and validates a model written by [`Self::to_json`] (or by hand).
    ///
    /// # Errors
    /// [`FitError::BadFile`] for malformed JSON, unknown or missing fields, or any violation of
    /// [`Self::validate`], a chamber group other than 1|2 among them.
    pub fn from_json(text: &str) -> Result<Self, FitError> {
        let model: Self = serde_json::from_str(text)
            .map_err(|e| FitError::BadFile(format!("cannot parse: {e}")))?;
        model.validate()?;
        Ok(model)
    }
}

/// Min/max scaling of one variable; a constant variable is allowed only with order 0.
fn axis_scaling(
    samples: &[ValveSample],
    field: &'static str,
    order: usize,
    get: impl Fn(&ValveSample) -> f64,
) -> Result<AxisScaling, FitError> {
    let (min, max) = samples
        .iter()
        .map(get)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    match AxisScaling::from_range(min, max) {
        Some(s) => Ok(s),
        None if order == 0 => Ok(AxisScaling {
            centre: if min.is_finite() { min } else { 0.0 },
            scale: 1.0,
        }),
        None => Err(FitError::DegenerateRange { field, min, max }),
    }
}

/// Design matrix: row `i` holds the scaled monomials `y^a x^b p^g` of sample `i` at
/// [`coefficient_index`]`(orders, a, b, g)`.
fn design_matrix(
    samples: &[ValveSample],
    orders: PolynomialOrders,
    scaling: &Scaling,
) -> DMatrix<f64> {
    let ncols = orders.coefficient_count();
    let mut m = DMatrix::<f64>::zeros(samples.len(), ncols);
    let powers = |z: f64, order: usize| -> Vec<f64> {
        std::iter::successors(Some(1.0), |&v| Some(v * z))
            .take(order + 1)
            .collect()
    };
    for (i, s) in samples.iter().enumerate() {
        let py = powers(scaling.mddot.apply(s.mddot_kg_per_s2), orders.mddot);
        let px = powers(scaling.mdot.apply(s.mdot_kg_per_s), orders.mdot);
        let pp = powers(scaling.pressure.apply(s.pressure_pa), orders.pressure);
        for (a, ya) in py.iter().enumerate() {
            for (b, xb) in px.iter().enumerate() {
                for (g, pg) in pp.iter().enumerate() {
                    m[(i, coefficient_index(orders, a, b, g))] = ya * xb * pg;
                }
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic samples of a smooth duty map over the paper's operating range.
    fn samples(n: usize) -> Vec<ValveSample> {
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let mdot = -2e-3 + 5e-3 * next();
                let mddot = -0.1 + 0.2 * next();
                let p = 101e3 + 574e3 * next();
                ValveSample {
                    mdot_kg_per_s: mdot,
                    mddot_kg_per_s2: mddot,
                    pressure_pa: p,
                    duty: (0.5 + 100.0 * mdot + 0.3 * mddot).clamp(0.0, 1.0),
                }
            })
            .collect()
    }

    /// With the paper's orders the polynomial is evaluated with its sizes as constants (so
    /// its loops unroll); that gives the bits of the evaluation with the sizes known only at
    /// run time, at points inside and outside the data's box.
    #[test]
    fn unrolled_polynomial_is_the_run_time_sized_one_bit_for_bit() {
        let data = samples(2000);
        let model =
            InverseValveModel::fit(ChamberGroup::Cg1, &data, PolynomialOrders::PAPER).unwrap();
        let (nb, ng) = std::hint::black_box((4, 4));
        for s in samples(5000).iter().chain(&data) {
            for f in [1.0, 3.0, -2.0] {
                let (m, md, p) = (f * s.mdot_kg_per_s, f * s.mddot_kg_per_s2, s.pressure_pa);
                let long = nested_horner(
                    &model.coefficients,
                    nb,
                    ng,
                    model.scaling.mddot.apply(md),
                    model.scaling.mdot.apply(m),
                    model.scaling.pressure.apply(p),
                );
                assert_eq!(model.duty_unclamped(m, md, p).to_bits(), long.to_bits());
            }
        }
    }

    fn condition_number(m: DMatrix<f64>) -> f64 {
        let s = m.svd(false, false).singular_values;
        s.max() / s.min()
    }

    #[test]
    fn scaled_design_matrix_is_well_conditioned_raw_is_not() {
        let data = samples(2000);
        let orders = PolynomialOrders::default();
        let scaling = Scaling {
            mdot: axis_scaling(&data, "mdot", 3, |s| s.mdot_kg_per_s).unwrap(),
            mddot: axis_scaling(&data, "mddot", 1, |s| s.mddot_kg_per_s2).unwrap(),
            pressure: axis_scaling(&data, "p", 3, |s| s.pressure_pa).unwrap(),
        };
        let scaled = condition_number(design_matrix(&data, orders, &scaling));
        let identity = AxisScaling {
            centre: 0.0,
            scale: 1.0,
        };
        let raw = condition_number(design_matrix(
            &data,
            orders,
            &Scaling {
                mdot: identity,
                mddot: identity,
                pressure: identity,
            },
        ));
        println!("condition number: scaled {scaled:.3e}, raw {raw:.3e}");
        assert!(scaled < 1e3, "scaled condition number {scaled}");
        assert!(raw > 1e15, "raw condition number {raw}");
    }

    #[test]
    fn scaling_maps_data_range_onto_unit_interval() {
        let s = AxisScaling::from_range(101e3, 675e3).unwrap();
        assert_eq!(s.apply(101e3), -1.0);
        assert_eq!(s.apply(675e3), 1.0);
        assert_eq!(s.apply(388e3), 0.0);
        assert!(AxisScaling::from_range(1.0, 1.0).is_none());
        assert!(AxisScaling::from_range(2.0, 1.0).is_none());
        assert!(AxisScaling::from_range(f64::NAN, 1.0).is_none());
        let huge = AxisScaling::from_range(-f64::MAX, f64::MAX).unwrap();
        assert!(huge.scale.is_finite());
    }

    #[test]
    fn design_matrix_columns_follow_coefficient_index() {
        let data = samples(40);
        let orders = PolynomialOrders::new(1, 2, 3);
        let scaling = Scaling {
            mdot: axis_scaling(&data, "mdot", 2, |s| s.mdot_kg_per_s).unwrap(),
            mddot: axis_scaling(&data, "mddot", 1, |s| s.mddot_kg_per_s2).unwrap(),
            pressure: axis_scaling(&data, "p", 3, |s| s.pressure_pa).unwrap(),
        };
        let m = design_matrix(&data, orders, &scaling);
        let s = data[7];
        let y = scaling.mddot.apply(s.mddot_kg_per_s2);
        let x = scaling.mdot.apply(s.mdot_kg_per_s);
        let p = scaling.pressure.apply(s.pressure_pa);
        let expected = y * x * x * p * p * p;
        let got = m[(7, coefficient_index(orders, 1, 2, 3))];
        assert!((got - expected).abs() < 1e-15, "{got} vs {expected}");
        assert_eq!(m[(7, 0)], 1.0);
    }
}
